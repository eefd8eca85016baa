"""``isoscale models``: the built-in and installed models and what they expect, in SI or in a study's units."""

from __future__ import annotations

import argparse
from collections.abc import Callable, Sequence
from pathlib import Path

from .base import Command, input_checks

__all__ = ["ModelsCommand"]


class ModelsCommand(Command):
    name = "models"
    help = "list the models with their parameters, poses, task and actuator coordinates and units"

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        parser.add_argument(
            "name", nargs="?", help="one model only: a model name, or a study file (its model, in its units)"
        )
        parser.add_argument(
            "--import",
            dest="import_modules",
            action="store_true",
            help="a study's model module beside it is imported (its code runs) to list its coordinates",
        )

    def run(self, args: argparse.Namespace) -> int:
        from ..models import KINDS, get_model, installed_models, model_class, model_names

        unit_of: Callable[[str], str] = KINDS.__getitem__
        plugins = installed_models()  # (read from the packages' metadata: nothing imported)
        if args.name and (args.name.endswith(".toml") or Path(args.name).is_file()):
            from ..studies import ModelNotImported, load_study

            with input_checks():
                try:
                    study = load_study(args.name, import_modules=args.import_modules)
                except ModelNotImported as skipped:  # (as validate: named, not run)
                    print(f"{args.name}: model {skipped.spec}, a module in the study's folder, not imported")
                    print(f"  would run    {skipped.path}")
                    print(
                        f"  its coordinates: read that file, or 'isoscale models --import {args.name}' (its code runs)"
                    )
                    return 0
            models = [study.model]

            def unit_of(kind: str) -> str:
                unit = study.units.unit_of(kind)
                return "" if unit == "dimensionless" else unit

            print(f"{study.model.name} as {study.source} uses it (units: {study.units_read()})")
        else:
            models = []
            with input_checks():
                if args.name and args.name not in model_names() and args.name in plugins:
                    from ..studies import installed_model

                    models.append(installed_model(args.name))  # (code the user installed)
                    classes = {}
                else:
                    names = [args.name] if args.name else model_names()
                    classes = {name: model_class(name) for name in names}
            for name, cls in classes.items():
                if cls.study_contract:  # built from a table in the study: explain the table
                    print(f"{cls.name}: {cls.summary}\n  relation             {cls.relation.value}")
                    print("  " + cls.study_contract.rstrip().replace("\n", "\n  ") + "\n")
                else:
                    models.append(get_model(name))

        for model in models:

            def show(coordinates: Sequence) -> str:
                parts = []
                for c in coordinates:
                    unit = unit_of(c.kind)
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
        listed = {name: point for name, point in plugins.items() if name not in model_names()}
        if not args.name and listed:  # (the installed ones after the built-in ones)
            print(
                "installed models (packages registering isoscale.models; 'isoscale models NAME' imports one):"
            )
            for name, point in listed.items():
                package = f" (package {point.dist.name})" if point.dist is not None else ""
                print(f"  {name:<20} {point.value}{package}")
        return 0
