"""The study commands: optimize, evaluate, sweep, validate."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from . import pictures
from .base import Command
from .output import evaluation_json, format_params, result_json, write_json

if TYPE_CHECKING:
    from collections.abc import Callable, Iterable

    from ..evaluation import RatedDesign

__all__ = ["EvaluateCommand", "OptimizeCommand", "SweepCommand", "ValidateCommand"]


def _study_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("study", type=Path, help="the study file (TOML)")


def _output_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", type=Path, metavar="OUT.json", help="write the result as JSON")
    parser.add_argument("--plot", type=Path, metavar="DIR", help="write pictures (PNG) to DIR")


def _plot_folder(folder: Path | None) -> Path | None:
    """Check, before any work, where pictures go."""
    if folder is None:
        return None
    if folder.exists() and not folder.is_dir():
        raise ValueError(f"--plot: {str(folder)!r} exists and is not a folder")
    folder.mkdir(parents=True, exist_ok=True)
    return folder


def _write_outputs(
    json_path: Path | None, document, folder: Path | None, pictures: Callable[[Path], Iterable[Path]]
) -> None:
    """Write the JSON result (``document()``) and the pictures (``pictures(folder)``) if asked for."""
    if json_path is not None:
        write_json(json_path, document())
        print(f"  wrote        {json_path}")
    if folder is not None:
        for path in pictures(folder):
            print(f"  wrote        {path}")


def _print_extremes(rated: RatedDesign) -> None:
    for key in ("sigma_min", "sigma_max"):
        print(f"  {key:<12} {getattr(rated, key):.5g} at {format_params(rated.worst_poses[key])}")


def _sweep_entry(document: dict) -> dict:
    """One optimum of a sweep: its ``best`` entries with its ``stats``."""
    return document["best"] | {"stats": document["stats"]}


def _json_target(path: Path | None) -> Path | None:
    """Check, before any work, that a JSON result can be written to ``path``."""
    if path is None:
        return None
    if path.is_dir():
        raise ValueError(f"--json: {str(path)!r} is a folder; give a file name such as result.json")
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise ValueError(f"--json: folder {str(parent)!r} does not exist")
    return path


def _parse_sets(items: list[str]) -> dict[str, float]:
    values = {}
    for item in items:
        name, sep, text = item.partition("=")
        try:
            if not sep:
                raise ValueError
            values[name.strip()] = float(text)
        except ValueError:
            raise ValueError(f"--set {item!r}: expected NAME=NUMBER, e.g. --set l1=4.75") from None
    return values


class OptimizeCommand(Command):
    name = "optimize"
    help = "find the design of greatest GII in a study's design space"

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        _study_argument(parser)
        _output_arguments(parser)
        parser.add_argument("--quiet", action="store_true", help="no progress display")

    def run(self, args: argparse.Namespace) -> int:
        from ..studies import load_study, optimize_study

        study = load_study(args.study)
        _json_target(args.json)
        folder = _plot_folder(args.plot)
        result = optimize_study(study, progress=not args.quiet)
        print(f"{study.title}  ({study.source})")
        print(f"  model        {study.model.name}")
        print(f"  optimum      {format_params(result.x)}")
        print(f"  GII          {result.fun:.4f}" + ("" if result.success else f"  ({result.message})"))
        _print_extremes(result.best)
        print(
            f"  search       {result.method}: {result.n_designs:,} designs x {result.n_poses:,} poses; "
            f"{result.nfev:,} matrix evaluations = {100 * result.evaluation_fraction:.3f} % of "
            f"{result.brute_force_evaluations:,}; {result.nit} iterations; {result.seconds:.2f} s"
        )
        _write_outputs(
            args.json,
            lambda: result_json(result, study),
            folder,
            lambda folder: pictures.optimum_pictures(study, result, folder),
        )
        return 0


class EvaluateCommand(Command):
    name = "evaluate"
    help = "the GII of one design of a study, and where its extremes occur"

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        _study_argument(parser)
        parser.add_argument(
            "--set",
            action="append",
            default=[],
            metavar="NAME=VALUE",
            help="a design parameter's value (study units); repeat for each",
        )
        _output_arguments(parser)

    def run(self, args: argparse.Namespace) -> int:
        from ..studies import evaluate_study, load_study

        study = load_study(args.study)
        _json_target(args.json)
        folder = _plot_folder(args.plot)
        values = _parse_sets(args.set)
        evaluation = evaluate_study(study, values)
        print(f"{study.title}  ({study.source})")
        print(f"  design       {format_params(evaluation.params)}")
        print(
            f"  GII          {evaluation.gii:.4f}"
            + ("" if evaluation.feasible else f"  ({evaluation.status})")
        )
        _print_extremes(evaluation)
        _write_outputs(
            args.json,
            lambda: evaluation_json(evaluation, study),
            folder,
            lambda folder: pictures.evaluation_pictures(study, evaluation, folder),
        )
        return 0


class SweepCommand(Command):
    name = "sweep"
    help = "re-optimise along a study value (as the paper's Fig. 4, 7 and 8)"

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        _study_argument(parser)
        parser.add_argument(
            "--vary",
            action="append",
            required=True,
            metavar="PATH=START:STOP:NUM[:log]",
            help='e.g. "task.max[2]=0.1:10:50:log"; several are swept together',
        )
        _output_arguments(parser)
        parser.add_argument("--quiet", action="store_true", help="no progress display")

    def run(self, args: argparse.Namespace) -> int:
        from ..studies import load_study, parse_variation, sweep_study

        study = load_study(args.study)
        variations = [parse_variation(text) for text in args.vary]
        _json_target(args.json)
        folder = _plot_folder(args.plot)
        sweep = sweep_study(study, variations, progress=not args.quiet)
        names = [v.path for v in variations]
        print(f"{study.title}  ({study.source}): sweep of {', '.join(names)}")
        for k, result in enumerate(sweep.results):
            value = " ".join(f"{v.values[k]:<10.4g}" for v in variations)
            print(f"  {value}  GII {result.fun:.4f}  {format_params(result.x)}")

        def document():
            return {
                "variations": [{"path": v.path, "values": v.values, "log": v.log} for v in variations],
                "results": [_sweep_entry(result_json(r, study)) for r in sweep.results],
                "study": study.as_dict(),
            }

        _write_outputs(
            args.json, document, folder, lambda folder: pictures.sweep_pictures(study, sweep, folder)
        )
        return 0


class ValidateCommand(Command):
    name = "validate"
    help = "check a study file without running it"

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        _study_argument(parser)

    def run(self, args: argparse.Namespace) -> int:
        from ..studies import load_study

        study = load_study(args.study)
        problem = study.problem()
        print(
            f"{study.source}: valid. {study.model.name}, {problem.size:,} designs "
            f"({', '.join(f'{a.name}[{len(a)}]' for a in problem.design_space.axes)}) x "
            f"{problem.workspace.size:,} poses, method {study.method}"
        )
        if ":" in study.model_spec:
            module = study.model_spec.partition(":")[0]
            origin = getattr(sys.modules.get(module), "__file__", None) or "built in"
            print(f"  model        {study.model_spec}: imports module {module} ({origin})")
        return 0
