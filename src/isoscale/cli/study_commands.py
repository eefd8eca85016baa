"""The study commands: optimize, evaluate, sweep, validate."""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import math
import sys
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..formatting import shown
from ..optimizers.result import ONE_DESIGN
from . import pictures
from .base import NO_FEASIBLE_DESIGN, Command, InputError, input_checks
from .cluster import cluster_arguments, dask_client, run_options
from .output import (
    check_distinct,
    check_writable_file,
    check_writable_folder,
    evaluation_json,
    result_json,
    write_json,
)

if TYPE_CHECKING:
    from ..certification import Certificate
    from ..evaluation import RatedDesign
    from ..optimizers import OptimizeResult
    from ..sizing import ActuatorSizing
    from ..studies import ModelNotImported, Study

__all__ = ["CertifyCommand", "EvaluateCommand", "OptimizeCommand", "SweepCommand", "ValidateCommand"]

# Pairs per second of the compiled pass and of the NumPy path on a 2-core machine
# (benchmarks/bench_culling.py), for validate's run-time estimate.
_COMPILED_PAIRS_PER_SECOND = 25e6
_NUMPY_PAIRS_PER_SECOND = 0.5e6


def _study_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("study", type=Path, help="the study file (TOML)")


def _set_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="a design parameter's value, a number in the study's units or a quantity "
        "('t2=1 N*m'); repeat for each",
    )


def _output_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", type=Path, metavar="OUT.json", help="write the result as JSON")
    parser.add_argument("--plot", type=Path, metavar="DIR", help="write pictures (PNG) to DIR")


def _picture_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--map",
        nargs=2,
        metavar=("AXIS", "AXIS"),
        help="the two workspace axes of the isotropy map (the others held at the pose of sigma_min)",
    )
    parser.add_argument(
        "--plane",
        nargs=2,
        metavar=("COORD", "COORD"),
        help="the two task coordinates whose plane cuts the force ellipses (default: the first two)",
    )


def _picture_options(args: argparse.Namespace, study: Study) -> pictures.PictureOptions:
    """What ``--plot`` draws (with ``--map`` and ``--plane``, checked even without ``--plot``),
    checked against the study before any work."""
    return pictures.check_pictures(study, args.map, args.plane)


def _check_certifiable(study: Study, tolerance: float, option: str = "") -> None:
    """Refuse, before any work, a certificate the study's model cannot give (``option``: the flag asking)."""
    from ..certification import has_pose_enclosure, pose_list_refusal
    from ..grids import PoseList

    if isinstance(study.workspace, PoseList):
        raise InputError(f"{option + ': ' if option else ''}{pose_list_refusal(study.workspace)}")
    if not has_pose_enclosure(study.model):
        raise InputError(
            f"{option + ': ' if option else ''}model {study.model.name!r} has no pose_enclosure(): its GII "
            f"can be certified only on grid poses (the README lists the models with a pose enclosure)"
        )
    if not 0 < tolerance < math.inf:
        raise InputError(f"--tolerance must be a positive finite number, got {tolerance}")


def _load_checked(args: argparse.Namespace, picture_names: tuple[str, ...] = ()) -> Study:
    """The study of ``args.study`` (with ``--method`` if given), none of its inputs an output.

    Every output path (``--json``, the ``--plot`` folder and the ``picture_names`` it will
    hold, ``--checkpoint``) is compared with the study's
    :meth:`~isoscale.studies.Study.input_files` and with the others; a model module beside
    the study, before it is imported (refused outputs: exit 2 with nothing run). Whether the
    outputs can be written is checked by :func:`_outputs`, after the command's other checks.
    """
    from ..studies import ModelNotImported, load_study

    try:
        study = load_study(args.study, import_modules=False)
    except ModelNotImported as skipped:
        module = {f"the model module of {skipped.spec!r}": skipped.path}
        _check_distinct_outputs(args, {"the study file": Path(args.study)} | module, picture_names)
        study = load_study(args.study)
    _check_distinct_outputs(args, study.input_files(), picture_names)
    if getattr(args, "method", None) is not None:
        study = study.with_method(args.method)
    return study


def _check_distinct_outputs(
    args: argparse.Namespace, inputs: Mapping[str, Path], picture_names: tuple[str, ...]
) -> None:
    """No output path is an input or another output (:func:`~.output.check_distinct`)."""
    json_path, plot, checkpoint = (getattr(args, key, None) for key in ("json", "plot", "checkpoint"))
    outputs = {"--json": json_path, "--checkpoint": checkpoint, "the --plot folder": plot}
    if plot is not None:
        outputs |= {f"the --plot picture {name}": plot / name for name in picture_names}
    check_distinct({label: path for label, path in outputs.items() if path is not None}, inputs)


def _outputs(args: argparse.Namespace) -> tuple[Path | None, Path | None]:
    """Check, before any work, that the output paths can be written; returns ``--json`` and
    the ``--plot`` folder. The folder is made, so this is a command's last check (bad input,
    exit 2, then leaves no folder it made)."""
    json_path, plot, checkpoint = (getattr(args, key, None) for key in ("json", "plot", "checkpoint"))
    with input_checks():
        # (The folder first: --json may name a file inside the --plot folder it makes.)
        made = [path for path in (plot, *plot.parents) if _missing(path)] if plot is not None else []
        folder = check_writable_folder(plot, "--plot") if plot is not None else None
        try:
            json_path = check_writable_file(json_path, "--json") if json_path is not None else None
            if checkpoint is not None:
                check_writable_file(checkpoint, "--checkpoint")
        except ValueError:
            for path in made:  # (the folder, then the parents made for it: each only if empty)
                with contextlib.suppress(OSError):
                    path.rmdir()
            raise
    return json_path, folder


def _missing(path: Path) -> bool:
    """Whether nothing is at ``path`` (False where that cannot be told: a name too long, say)."""
    try:
        return not path.exists()
    except OSError:
        return False


def _write_outputs(
    json_path: Path | None,
    document: Callable[[], Any],
    folder: Path | None,
    draw: Callable[[Path], Iterable[Path]],
) -> None:
    """Write the JSON result (``document()``) and the pictures (``draw(folder)``) if asked for."""
    if json_path is not None:
        write_json(json_path, document())
        print(f"  wrote        {json_path}")
    if folder is not None:
        for path in draw(folder):
            print(f"  wrote        {path}")


def _header(study: Study) -> None:
    from ..grids import PoseList

    print(f"{shown(study.title, quote=False)}  ({study.source})")
    print(f"  model        {study.model.name}")
    _print_mimics(study)
    print(f"  units        {study.units_read()}")
    if isinstance(study.workspace, PoseList):  # (a grid's axes are in the file, a list's count is not)
        print(f"  workspace    {study.workspace_summary()}")


def _print_mimics(study: Study) -> None:
    """The mimic joints of a URDF chain, one line each (they follow their leaders, no axis of their own)."""
    from ..studies import mimic_notes

    for note in mimic_notes(study):
        print(f"  mimic        {note}")


def _print_extremes(study: Study, rated: RatedDesign) -> None:
    for key in ("sigma_min", "sigma_max"):
        print(f"  {key:<12} {getattr(rated, key):.5g} at {study.format_values(rated.worst_poses[key])}")


def _sizing_line(study: Study, sizing: ActuatorSizing) -> str:
    """One line: the factor on the given actuator maxima that just does the task everywhere, and
    the maxima it makes, each in its unit."""
    kinds = {c.name: c.kind for c in study.model.actuator_coordinates}
    needed = ", ".join(
        f"{name} = {value:.3g} {study.units.unit_of(kinds[name])}".rstrip()
        for name, value in sizing.needed.items()
    )
    if not math.isfinite(sizing.actuator_scale):
        return "  actuators    no scale of the actuators does the task (a pose is unreachable or singular)"
    scale = sizing.actuator_scale
    verdict = (
        f"deliver the task everywhere; {scale:.3g} x the given maxima would do"
        if scale <= 1
        else f"fall short: the task needs {scale:.3g} x the given maxima"
    )
    return f"  actuators    {verdict}: {needed}"


def _warn(message: str) -> None:
    print(f"  warning      {message}")


def _print_limits(study: Study, params: Mapping[str, float] | None) -> None:
    """The joint limits that make workspace poses unreachable (serial chains), one line each."""
    from ..studies import limit_notes

    for note in limit_notes(study, params):
        print(f"  limits       {note}")


def _one_design_line(study: Study, params: Mapping[str, float]) -> str:
    """The summary line of a study of one design (no [design] axis with several values)."""
    why = "the study has no free parameter" if not study.design else "every [design] value is fixed"
    values = study.format_values(params)
    return f"  design       one design: {why}" + (f" ({values})" if values else "")


def _requirements_text(study: Study) -> str:
    return ", ".join(f"{name} {rule}" for name, rule in study.requirements.items())


def _objective_line(result: OptimizeResult) -> str | None:
    """The summary line of an objective other than the GII (whose own line follows): its value."""
    if result.objective == "gii":
        return None
    return f"  objective    {result.objective} = {result.fun:.4f}"


def _search_line(result: OptimizeResult) -> str:
    if result.method == ONE_DESIGN:
        return (
            f"  rated        1 design x {result.n_poses:,} poses; {result.nfev:,} matrix evaluations; "
            f"{result.seconds:.2f} s"
        )
    resumed = f"; {result.resumed:,} blocks from the checkpoint" if result.resumed else ""
    cells = f" and {result.interval_evaluations:,} cell bounds" if result.interval_evaluations else ""
    return (
        f"  search       {result.method}: {result.n_designs:,} designs x {result.n_poses:,} poses; "
        f"{result.nfev:,} matrix evaluations{cells} = {100 * result.evaluation_fraction:.4f} % of "
        f"{result.brute_force_evaluations:,}; {result.nit} iterations; {result.search_seconds:.2f} s"
        f" (+ {result.load_seconds:.2f} s loading the compiled kernels){resumed}"
    )


def _sweep_entry(document: dict) -> dict:
    """One optimum of a sweep: its ``best`` entries, ``stats``, and as ``optimize`` writes them,
    ``success`` and the ``best`` record."""
    return document["best"] | {
        "stats": document["stats"],
        "success": document["success"],
        "best": document["best"],
    }


def _boundary_note(result: OptimizeResult) -> str:
    """The boundary warning of a sweep's row: the optimum at the end of a [design] range."""
    if not result.on_boundary:
        return ""
    return f"  (warning: {', '.join(result.on_boundary)} at the end of the [design] range)"


def _method_argument(parser: argparse.ArgumentParser) -> None:
    from ..optimizers import METHOD_NAMES

    # (checked with the study, as its optimizer.method is: Study.with_method)
    parser.add_argument(
        "--method",
        metavar="{" + ",".join(METHOD_NAMES) + "}",
        help="the optimiser, instead of the study's optimizer.method (auto: cells where the model "
        "has a design enclosure, else culling; all give the same optimum)",
    )


class OptimizeCommand(Command):
    name = "optimize"
    help = "find the design of greatest GII in a study's design space"

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        _study_argument(parser)
        _output_arguments(parser)
        _picture_arguments(parser)
        cluster_arguments(parser)
        _method_argument(parser)
        parser.add_argument(
            "--certify",
            action="store_true",
            help="certify the optimum's GII over the continuous workspace box",
        )
        _tolerance_argument(parser)
        parser.add_argument("--quiet", action="store_true", help="no progress display")

    def run(self, args: argparse.Namespace) -> int:
        from ..studies import certify_study, optimize_study

        with input_checks():
            study = _load_checked(args, pictures.DESIGN_PICTURES)
            drawing = _picture_options(args, study)
            options = run_options(args)
            if args.certify:
                _check_certifiable(study, args.tolerance, "--certify")
        with dask_client(args) as client:
            json_path, folder = _outputs(args)  # (last: makes --plot)
            result = optimize_study(study, progress=not args.quiet, client=client, **options)
        _header(study)
        if result.method == ONE_DESIGN:
            print(_one_design_line(study, result.x))
        if not result.success:
            print(f"  result       {result.message}")
            print(_search_line(result))
            _print_limits(study, None)
            _write_outputs(json_path, lambda: result_json(result, study), None, lambda _: ())
            if folder is not None:
                print("  pictures     none: there is no feasible design to draw")
            return NO_FEASIBLE_DESIGN
        if result.method != ONE_DESIGN:
            print(f"  optimum      {study.format_values(result.x)}")
        objective = _objective_line(result)
        if objective is not None:
            print(objective)
        print(f"  GII          {result.best.gii:.4f}")
        _print_extremes(study, result.best)
        if result.sizing is not None:
            print(_sizing_line(study, result.sizing))
        print(_search_line(result))
        _print_limits(study, result.best.params)
        certificate = None
        if args.certify:
            certificate = certify_study(
                study, {name: result.x[name] for name in study.design}, tolerance=args.tolerance
            )
            _print_certificate(study, certificate)
        if result.on_boundary:
            _warn(
                f"{', '.join(result.on_boundary)} at the end of the [design] range: the optimum may lie "
                f"beyond it; widen the range to be sure"
            )
        _write_outputs(
            json_path,
            lambda: (
                result_json(result, study)
                | ({"certificate": certificate.to_dict()} if certificate is not None else {})
            ),
            folder,
            lambda folder: pictures.optimum_pictures(study, result, folder, drawing),
        )
        return 0


class EvaluateCommand(Command):
    name = "evaluate"
    help = "the GII of one design of a study, and where its extremes occur"

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        _study_argument(parser)
        _set_argument(parser)
        _output_arguments(parser)
        _picture_arguments(parser)

    def run(self, args: argparse.Namespace) -> int:
        from ..studies import (
            design_warnings,
            evaluate_study,
            parse_design_values,
            rate_study_design,
        )

        with input_checks():
            study = _load_checked(args, pictures.DESIGN_PICTURES)
            drawing = _picture_options(args, study)
            values = parse_design_values(study, args.set)
            missing = [name for name, axis in study.design.items() if len(axis) > 1 and name not in values]
            if missing:
                raise InputError(
                    f"{study.source}: {missing} have several values in [design]; give each with --set NAME=VALUE"
                )
            study.problem(values)  # the design's own checks (a value its model refuses)
            json_path, folder = _outputs(args)  # (last: makes --plot)
        evaluation = evaluate_study(study, values)
        _header(study)
        print(
            f"  design       {study.format_values(evaluation.params)}"
            if study.design
            else _one_design_line(study, evaluation.params)
        )
        objective_value = None
        if study.objective != "gii":  # (its value as optimize rates one design; requirements below)
            rated = rate_study_design(dataclasses.replace(study, requirements={}), values)
            objective_value = rated.fun
            print(_objective_line(rated))
        print(
            f"  GII          {evaluation.gii:.4f}"
            + ("" if evaluation.feasible else f"  ({evaluation.status})")
        )
        _print_extremes(study, evaluation)
        if evaluation.feasible:
            from ..sizing import actuator_sizing

            print(_sizing_line(study, actuator_sizing(study.problem(values), 0)))
        _print_limits(study, evaluation.params)
        if study.requirements and evaluation.feasible and not rate_study_design(study, values).success:
            _warn(f"the design breaks a requirement of the study ({_requirements_text(study)})")
        for warning in design_warnings(study, values):
            _warn(warning)
        _write_outputs(
            json_path,
            lambda: evaluation_json(evaluation, study, objective_value),
            folder,
            lambda folder: pictures.evaluation_pictures(study, evaluation, folder, drawing),
        )
        return 0


def _tolerance_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--tolerance",
        type=float,
        default=1e-3,
        metavar="TOL",
        help="the width of the certified GII interval to reach (default 1e-3)",
    )


def _print_certificate(study: Study, certificate: Certificate) -> None:
    print(f"  certified    GII in [{certificate.lower:.6f}, {certificate.upper:.6f}] over the workspace box")
    box = ", ".join(f"{name} in [{low:g}, {high:g}]" for name, (low, high) in certificate.box.items())
    print(f"  box          {box}")
    print(f"  cells        {certificate.cells:,}; {certificate.message}")
    if certificate.worst_pose:
        print(f"  lower from   {study.format_values(certificate.worst_pose, '.5g')}")


class CertifyCommand(Command):
    name = "certify"
    help = "certified bounds on one design's GII over the continuous workspace box"

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        _study_argument(parser)
        _set_argument(parser)
        _tolerance_argument(parser)
        parser.add_argument("--json", type=Path, metavar="OUT.json", help="write the result as JSON")

    def run(self, args: argparse.Namespace) -> int:
        from ..studies import certify_study, evaluate_study, parse_design_values

        with input_checks():
            study = _load_checked(args)
            _check_certifiable(study, args.tolerance)
            values = parse_design_values(study, args.set)
            study.problem(values)
            json_path, _ = _outputs(args)
        certificate = certify_study(study, values, tolerance=args.tolerance)
        evaluation = evaluate_study(study, values)
        _header(study)
        print(f"  design       {study.format_values(evaluation.params)}")
        print(f"  grid GII     {evaluation.gii:.6f}")
        _print_certificate(study, certificate)
        if json_path is not None:
            write_json(json_path, evaluation_json(evaluation, study) | {"certificate": certificate.to_dict()})
            print(f"  wrote        {json_path}")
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
            help='e.g. "task.max[2]=0.1:10:50:log" or "task.max[2]=0.5 N*m:5 N*m:3"; '
            "several are swept together",
        )
        _output_arguments(parser)
        cluster_arguments(parser)
        _method_argument(parser)
        parser.add_argument("--quiet", action="store_true", help="no progress display")

    def run(self, args: argparse.Namespace) -> int:
        from ..studies.runner import entry_unit, parse_variation, sweep_study

        with input_checks():
            study = _load_checked(args, pictures.SWEEP_PICTURES)
            variations = [parse_variation(text) for text in args.vary]
            options = run_options(args)
        with dask_client(args) as client:
            json_path, folder = _outputs(args)  # (last: makes --plot)
            sweep = sweep_study(study, variations, progress=not args.quiet, client=client, **options)
        print(
            f"{shown(study.title, quote=False)}  ({study.source}): sweep of {', '.join(v.label for v in variations)}"
        )
        print(f"  units        {study.units_read()}")
        if not isinstance(study.workspace, dict):  # a list of poses: how many, from where
            print(f"  workspace    {study.workspace_summary()}")
        for k, result in enumerate(sweep.results):
            value = " ".join(f"{v.values[k]:<10.4g}" for v in variations)
            if result.success:
                print(
                    f"  {value}  GII {result.fun:.4f}  {study.format_values(result.x)}{_boundary_note(result)}"
                )
            else:
                print(f"  {value}  {result.message}")
        edges = sum(bool(result.on_boundary) for result in sweep.results)
        if edges:
            _warn(
                f"{edges} of {len(sweep.results)} optima at the end of the [design] range: they may lie "
                f"beyond it; widen the range to be sure"
            )

        def document() -> dict[str, Any]:
            return {
                "variations": [
                    # (plain numbers are in the study's unit of the entry's kind: say which)
                    {
                        "path": v.path,
                        "values": v.values,
                        "log": v.log,
                        "unit": v.unit or entry_unit(study, v.path),
                    }
                    for v in variations
                ],
                "results": [_sweep_entry(result_json(r, study)) for r in sweep.results],
                "study": study.as_dict(),
                "success": found,
            }

        # (As optimize's: exit 3 when no step has a feasible design, nothing found at all.)
        found = any(result.success for result in sweep.results)
        _write_outputs(
            json_path, document, folder, lambda folder: pictures.sweep_pictures(study, sweep, folder)
        )
        return 0 if found else NO_FEASIBLE_DESIGN


class ValidateCommand(Command):
    name = "validate"
    help = "check a study file without running it (nor the code of a model module beside it)"

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        _study_argument(parser)
        parser.add_argument(
            "--import",
            dest="import_modules",
            action="store_true",
            help="also import the model module in the study's folder (its code runs) and check the rest",
        )

    def run(self, args: argparse.Namespace) -> int:
        from ..models import Model
        from ..optimizers import auto_method
        from ..studies import ModelNotImported, limit_notes, load_study
        from ..studies.runner import has_one_design

        with input_checks():
            try:
                study = load_study(args.study, import_modules=args.import_modules)
            except ModelNotImported as skipped:
                _print_not_imported(args.study, skipped)
                return 0
            problem = study.problem()
        axes = ", ".join(f"{a.name}[{len(a)}]" for a in problem.design_space.axes) or "no free parameter"
        print(f"{study.source}: valid")
        print(f"  model        {study.model.name}")
        _print_mimics(study)
        module = _model_module(study.model_spec)
        if module is not None:
            origin = getattr(sys.modules.get(module), "__file__", None) or "built in"
            print(f"  imports      module {module} ({origin}) for {study.model_spec}")
        print(f"  units        {study.units_read()}")
        print(f"  designs      {problem.size:,} ({axes})")
        print(f"  workspace    {study.workspace_summary()}")
        for note in limit_notes(study):  # (joint-space poses beyond a joint's limits)
            _warn(note)
        pairs = problem.brute_force_evaluations
        if has_one_design(study):  # (optimize rates it in NumPy, compiling nothing)
            print(f"  method       {ONE_DESIGN}: rated over the workspace, no search")
            print(
                f"  run time     {pairs:,} matrix evaluations, {_duration(pairs / _NUMPY_PAIRS_PER_SECOND)} here"
            )
            return 0
        # (the rule optimize follows, as it will run: no cluster option is known here)
        method, line = study.method, study.method
        if method == "auto":
            method, why = auto_method(problem)
            line = "auto: cells" if method == "cells" else f"auto: culling ({why})"
        print(f"  method       {line}")
        compiled = type(study.model).compiled is not Model.compiled
        rate = _COMPILED_PAIRS_PER_SECOND if compiled else _NUMPY_PAIRS_PER_SECOND
        estimate = f"exhaustive search {pairs:,} matrix evaluations, {_duration(pairs / rate)} here"
        if study.method in ("culling", "cells", "auto"):
            low, high = _duration(pairs / rate / 1000), _duration(pairs / rate / 100)
            estimate += "; Culling usually needs 0.1 to 1 % of them: " + (
                low if low == high else f"{low} to {high}"
            )
        compiling = _compile_estimate(problem, cells=method == "cells") if compiled else 0.0
        if compiling > 0:
            estimate += (
                f"; first compiling the {study.model.name} kernels, about {compiling:.0f} s "
                f"(not in the cache yet; cached afterwards)"
            )
        print(f"  run time     {estimate}")
        return 0


def _print_not_imported(path: Path, skipped: ModelNotImported) -> None:
    """What validate checked of a study whose model is a module beside it, and how to check the rest."""
    print(f"{path}: checked up to mechanism.model (TOML, sections, title, units, the model's name)")
    print(f"  model        {skipped.spec}: a module in the study's folder, not imported")
    module = skipped.spec.partition(":")[0]
    within = f" (package {module.partition('.')[0]}, then its module {module})" if "." in module else ""
    print(f"  would run    {skipped.path}{within}")
    print(
        "  the rest     the design, workspace, task and actuators need the model: read that file, then "
        f"'isoscale validate --import {path}' imports it (its code runs) and checks them"
    )


def _model_module(spec: str) -> str | None:
    """The module a study's ``mechanism.model`` imports: none for a built-in model."""
    from ..models import installed_models, model_names

    if ":" in spec:
        return spec.partition(":")[0]
    return None if spec in model_names() else installed_models()[spec].module


def _compile_estimate(problem: Any, *, cells: bool) -> float:
    """About how long a run compiles first: 0 when the disk cache holds its kernels."""
    from ..optimizers.cells import has_design_enclosure
    from ..optimizers.evaluator import compile_seconds

    return compile_seconds(problem, cells=cells and has_design_enclosure(problem))


def _duration(seconds: float) -> str:
    if seconds < 1:
        return "under a second"
    for unit, size in (("days", 86400), ("hours", 3600), ("minutes", 60)):
        if seconds >= 2 * size:
            return f"about {seconds / size:.0f} {unit}"
    return f"about {seconds:.0f} s"
