"""``isoscale paper-design``: the GII of a design published in the paper, at its published settings."""

from __future__ import annotations

import argparse

from .base import Command

__all__ = ["PaperDesignCommand"]


class PaperDesignCommand(Command):
    name = "paper-design"
    help = "evaluate a design published in the paper with the settings of its shipped study"

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        from ..reproduction import published_designs

        parser.add_argument(
            "design",
            nargs="?",
            default="fig5a",
            choices=list(published_designs()),
            help="published design (default: fig5a)",
        )

    def run(self, args: argparse.Namespace) -> int:
        from ..reproduction import paper_design

        case = paper_design(args.design)
        published = case.published
        result = case.evaluate()
        workspace = case.workspace()
        grid = " x ".join(f"{axis.name}[{len(axis)}]" for axis in workspace)
        print(f"{published.name}: {case.study.title}")
        study = case.study
        print(
            f"  published  {published.source}: {study.format_values(published.params, 'g')}, GII {published.gii:g}"
        )
        print(f"  study      {case.study.source}")
        print(f"  model      {case.model.name}")
        print(f"  design     {study.format_values(result.params)}")
        print(f"  workspace  {grid} = {workspace.size} poses")
        print(f"  GII        {result.gii:.4f}   (published {published.gii:g})")
        for key in ("sigma_min", "sigma_max"):
            print(f"  {key:<10} {getattr(result, key):.5g} at {study.format_values(result.worst_poses[key])}")
        if not result.feasible:
            print(f"  status     {result.status}")
        return 0
