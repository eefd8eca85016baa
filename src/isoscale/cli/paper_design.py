"""``isoscale paper-design``: the GII of a design published in the paper."""

from __future__ import annotations

import argparse

from ..formatting import format_values
from .base import Command

__all__ = ["PaperDesignCommand"]


class PaperDesignCommand(Command):
    name = "paper-design"
    help = "evaluate a design published in the paper at its published settings"

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        from ..paper import PAPER_DESIGNS

        parser.add_argument("design", nargs="?", default="fig5a", choices=list(PAPER_DESIGNS),
                            help="published design (default: fig5a)")
        parser.add_argument("--num", type=int, default=None, metavar="N",
                            help="workspace points per axis (default: 11 for x and y, "
                                 "7 for the 3-RPR's theta, 37 for a serial arm's theta)")

    def run(self, args: argparse.Namespace) -> int:
        from ..evaluation import evaluate_design
        from ..paper import PAPER_DESIGNS, default_workspace_num

        example = PAPER_DESIGNS[args.design]
        num = default_workspace_num(example)
        if args.num is not None:
            if args.num < 1:
                raise ValueError(f"--num must be a positive integer, got {args.num}")
            num = dict.fromkeys(num, args.num)
        workspace = example.workspace(num)
        task_scaling, joint_scaling = example.scalings()
        result = evaluate_design(example.make_model(), example.design, workspace,
                                 task_scaling, joint_scaling)
        grid = " x ".join(f"{axis.name}[{len(axis)}]" for axis in workspace)
        print(f"{example.name}: {example.title} ({example.source})")
        print(f"  model      {example.model}")
        print(f"  design     {format_values(result.params)}")
        print(f"  workspace  {grid} = {workspace.size} poses")
        print(f"  GII        {result.gii:.4f}   (published {example.published_gii})")
        print(f"  sigma_min  {result.sigma_min:.5g} at {format_values(result.pose_of_sigma_min)}")
        print(f"  sigma_max  {result.sigma_max:.5g} at {format_values(result.pose_of_sigma_max)}")
        if not result.feasible:
            print(f"  status     {result.status}")
        return 0
