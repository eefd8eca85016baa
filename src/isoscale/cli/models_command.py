"""``isoscale models``: the built-in models and what they expect."""

from __future__ import annotations

import argparse

from .base import Command

__all__ = ["ModelsCommand"]


class ModelsCommand(Command):
    name = "models"
    help = "list the built-in models with their parameters, poses, task and actuator coordinates"

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        parser.add_argument("name", nargs="?", help="show one model only")

    def run(self, args: argparse.Namespace) -> int:
        from ..models import KINDS, get_model, model_names

        names = [args.name] if args.name else list(model_names())
        for name in names:
            model = get_model(name)

            def show(coordinates):
                parts = []
                for c in coordinates:
                    unit = KINDS[c.kind]
                    default = (
                        ""
                        if c.default is None
                        else f", default {c.default:g} {c.default_unit or ''}".rstrip()
                    )
                    parts.append(f"{c.name} ({c.kind}{', ' + unit if unit else ''}{default})")
                return ", ".join(parts)

            print(f"{model.name}: {model.summary}")
            print(f"  relation             {model.relation.value}")
            print(f"  design parameters    {show(model.design_parameters)}")
            print(f"  pose coordinates     {show(model.pose_coordinates)}")
            print(f"  task (S_T order)     {show(model.task_coordinates)}")
            print(f"  actuators (S_J)      {show(model.actuator_coordinates)}")
            for option, choices in model.options.items():
                print(f"  option {option:<13} {' | '.join(choices)} (default {choices[0]})")
            print()
        return 0
