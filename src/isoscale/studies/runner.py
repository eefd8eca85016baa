"""Run a study: optimise, evaluate one design, or sweep a study value.

The command line is a thin layer over these functions.
"""

from __future__ import annotations

import copy
import hashlib
import re
import sys
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..evaluation import DesignEvaluation, evaluate_design
from ..formatting import shown
from ..grids import PoseList
from ..numerics.validation import check_name
from ..optimizers import OptimizeResult, optimizer, resolve_method
from ..optimizers.blocks import CheckpointRun
from ..optimizers.checkpoint import Checkpoint, problem_fingerprint
from ..optimizers.progress import Progress
from ..optimizers.result import ONE_DESIGN, no_allowed_design_result, one_design_result
from ..problem import DesignProblem
from .study import Study, StudyError, parse_study
from .units import convert_quantity, parse_quantity

if TYPE_CHECKING:
    from ..certification import Certificate
    from ..models.serial_chain import SerialChain

# A chain's class was imported with this module: where it is not, the model is no chain, and
# the chains' notes need not import it to find that out.
_SERIAL_CHAIN = f"{__package__.rpartition('.')[0]}.models.serial_chain"

__all__ = [
    "SweepResult",
    "Variation",
    "certify_study",
    "design_warnings",
    "entry_unit",
    "evaluate_study",
    "has_one_design",
    "limit_notes",
    "mimic_notes",
    "optimize_study",
    "parse_design_values",
    "parse_variation",
    "rate_study_design",
    "set_path",
    "sweep_study",
]


def optimize_study(
    study: Study,
    *,
    progress: bool | Progress = False,
    client: Any = None,
    checkpoint: str | Path | CheckpointRun | None = None,
    block_size: int | None = None,
) -> OptimizeResult:
    """The optimum of a study with its ``optimizer.method``.

    ``client`` (a Dask client), ``checkpoint`` (a file) and ``block_size`` run Culling or cell
    culling block by block (see :class:`~isoscale.optimizers.Culling`,
    :class:`~isoscale.optimizers.CellCulling`; ``"auto"`` picks as without them); exhaustive
    search takes none of them (a :class:`StudyError`).
    """
    blocks = {"client": client, "checkpoint": checkpoint, "block_size": block_size}
    problem = study.problem()
    try:  # the method checks its options before any work
        solver = optimizer(problem, study.method, progress=progress, **blocks)
    except ValueError as error:
        raise StudyError(f"{study.source} (optimizer.method = {study.method!r}): {error}") from None
    if problem.size == 1:  # nothing to search (and no grid axis, maybe): the design is rated as given
        return _rate_one_design(problem)
    return solver.solve()


def has_one_design(study: Study) -> bool:
    """Whether a study's design space is one design: no [design] axis with several values."""
    return all(len(axis) == 1 for axis in study.design.values())


def _rate_one_design(problem: DesignProblem) -> OptimizeResult:
    """The :class:`OptimizeResult` of a problem of one design: that design rated over the workspace."""
    start = time.perf_counter()
    if not problem.satisfies_constraints(np.array([0]))[0]:
        return no_allowed_design_result(
            problem, nfev=0, nit=0, candidates=0, seconds=time.perf_counter() - start, method=ONE_DESIGN
        )
    design, _ = problem.designs(np.array([0]))
    rated = evaluate_design(
        problem.model,
        dict(zip(problem.model.design_names, design[0].tolist(), strict=True)),
        problem.workspace,
        *problem.scalings(0),
        labels=problem.params(0),
    )
    return one_design_result(problem, rated, time.perf_counter() - start, rated.local_isotropy)


def _one_design(
    study: Study, values: Mapping[str, float] | None, what: str
) -> tuple[DesignProblem, dict[str, float]]:
    """The study's problem at ``values`` and its one design's model parameters."""
    problem = study.problem(values)
    several = [axis.name for axis in problem.design_space.axes if len(axis) > 1]
    if several:
        raise StudyError(
            f"{study.source}: {what} needs one value for each design parameter; "
            f"{several} have several in [design] (give each one value)"
        )
    design, _ = problem.designs(np.array([0]))
    return problem, dict(zip(problem.model.design_names, design[0].tolist(), strict=True))


def evaluate_study(study: Study, values: Mapping[str, float] | None = None) -> DesignEvaluation:
    """The GII of one design of a study.

    Parameters
    ----------
    values : mapping of str to float
        Values for [design] parameters, in the study's units; every parameter
        not given must have a single value in the file.

    Returns
    -------
    DesignEvaluation
        Its ``params`` are the study's [design] parameters (free actuator
        sizes included), then the fixed ones.
    """
    problem, params = _one_design(study, values, "evaluate")
    return evaluate_design(
        problem.model, params, problem.workspace, *problem.scalings(0), labels=problem.params(0)
    )


def rate_study_design(study: Study, values: Mapping[str, float] | None = None) -> OptimizeResult:
    """One design of a study rated as :func:`optimize_study` rates a study of one design: its
    objective (``optimizer.objective``, in ``fun``), its requirements and its actuator sizing.

    ``values`` as for :func:`evaluate_study`.
    """
    problem, _ = _one_design(study, values, "evaluate")
    return _rate_one_design(problem)


def certify_study(
    study: Study, values: Mapping[str, float] | None = None, *, tolerance: float = 1e-3
) -> Certificate:
    """Certified bounds on one design's GII over the study's continuous workspace box.

    ``values`` as for :func:`evaluate_study`; see :func:`~isoscale.certification.certify_gii`.
    """
    from ..certification import certify_gii  # only when certifying: not at every command's start

    if isinstance(study.workspace, PoseList):
        from ..certification import pose_list_refusal

        raise StudyError(f"{study.source}: {pose_list_refusal(study.workspace)}")
    problem, params = _one_design(study, values, "certify")
    return certify_gii(problem.model, params, problem.workspace, *problem.scalings(0), tolerance=tolerance)


def parse_design_values(study: Study, items: Sequence[str]) -> dict[str, float]:
    """``["l1=4.75", "t2=1 N*m"]`` as [design] values in the study's units (for ``--set``)."""
    values = {}
    for item in items:
        name, sep, text = (part.strip() for part in item.partition("="))
        if not sep or not name or not text:
            raise StudyError(f"design value {shown(item)}: expected NAME=VALUE, e.g. 'l1=4.75' or 't2=1 N*m'")
        try:
            check_name(name, study.design, "design parameter (a [design] key)")
            try:
                magnitude, unit = parse_quantity(text)
            except ValueError:  # convert says why, with a suggestion for a misspelt unit
                study.units.convert(text, study.kind_of(name))
                raise
            # a plain number is in the study's unit; a quantity is converted into it
            values[name] = study.units.convert(text, study.kind_of(name)) if unit else magnitude
        except ValueError as error:
            raise StudyError(f"design value {shown(item)}: {error}") from None
    return values


def design_warnings(study: Study, values: Mapping[str, float]) -> list[str]:
    """What a designer should know of a design given by hand: off its axes, or breaking a constraint."""
    warnings = []
    for name, value in values.items():
        axis, unit = study.design[name], study.unit_of(name)
        low, high = float(axis.values[0]), float(axis.values[-1])
        slack = 1e-9 * max(abs(low), abs(high), 1e-300)
        if not low - slack <= value <= high + slack:
            warnings.append(
                f"{name} = {value:g} {unit} is outside its [design] axis, {low:g} to {high:g} {unit}"
            )
    problem = study.problem(values)
    params = problem.params(0)
    warnings += [f"the design breaks the constraint {c.text!r}" for c in problem.constraints if not c(params)]
    return warnings


def limit_notes(study: Study, params: Mapping[str, float] | None = None) -> list[str]:
    """Joint limits that make workspace poses unreachable: which joint, which limit, how many poses.

    For joint-space poses the workspace axes themselves are checked (no design needed); for
    task-space poses the joint values of the inverse kinematics at the design ``params``
    (model parameters; without them, nothing is said).
    """
    model = study.model
    if _SERIAL_CHAIN not in sys.modules:  # (serial chains only)
        return []
    from ..models.serial_chain import SerialChain, widened

    if not isinstance(model, SerialChain):
        return []
    mimics = _mimic_limit_notes(study)
    if not model.has_limits:
        return mimics

    grid = study.workspace_poses()
    total = grid.size
    if model.task_space:
        if params is None:
            return []
        design = model.single_design({n: params[n] for n in model.design_names})
        joints, reachable = model.inverse_kinematics(design, grid.points())
    notes = []
    for k, (low, high) in enumerate(model.joint_limits()):
        lower, upper = widened(low, high)
        if not (np.isfinite(low) or np.isfinite(high)):
            continue
        joint = model.joint_label(k)
        unit = study.unit_of(model.pose_names[k]) if not model.task_space else _joint_unit(study, model, k)
        limit = f"{low:g} to {high:g} {unit}".rstrip() + f" ({model.limit_entry(k)})"
        if not model.task_space:
            name = model.pose_names[k]
            if isinstance(grid, PoseList):  # every pose listed, repeats counted
                column = grid.points()[:, k]
                values = np.unique(column)
                count = int(np.count_nonzero((column < lower) | (column > upper)))
            else:
                values = grid.axes[k].values
                count = int(np.count_nonzero((values < lower) | (values > upper))) * (total // values.size)
            outside = values[(values < lower) | (values > upper)]
            if outside.size:
                shown_values = ", ".join(f"{v:g}" for v in outside[:3]) + (
                    ", ..." if outside.size > 3 else ""
                )
                notes.append(
                    f"workspace {name} = {shown_values} {unit} is beyond the limits of joint "
                    f"{joint}, {limit}: {count:,} of {total:,} poses unreachable"
                )
            continue
        beyond = reachable & ((joints[:, k] < lower) | (joints[:, k] > upper))
        if beyond.any():
            notes.append(
                f"joint {joint} is beyond its limits, {limit}, at {int(beyond.sum()):,} of {total:,} "
                f"poses (unreachable; it would need {joints[beyond, k].min():g} to "
                f"{joints[beyond, k].max():g} {unit})"
            )
    return notes + mimics


def _mimic_limit_notes(study: Study) -> list[str]:
    """The workspace values of a URDF chain's coordinates that put a mimic joint beyond its own
    limits (a mimic joint follows one coordinate: its leader's axis is checked)."""
    model = study.model
    if f"{_SERIAL_CHAIN}.urdf" not in sys.modules:
        return []
    from ..models.serial_chain import widened
    from ..models.serial_chain.urdf import UrdfChain

    if not isinstance(model, UrdfChain):
        return []
    grid = study.workspace_grid()
    records = {r["name"]: r for r in model.records}
    notes = []
    for name, leader, multiplier, offset in model.mimic_joints():
        low, high = records[name]["limits"]
        if not (np.isfinite(low) or np.isfinite(high)):
            continue
        lower, upper = widened(low, high)
        k = model.joint_names.index(leader)
        values = grid.axes[k].values
        follower = multiplier * values + offset
        outside = values[(follower < lower) | (follower > upper)]
        if outside.size:
            unit = study.units.unit_of("angle" if records[name]["type"] == "R" else "length")
            unit = "" if unit == "dimensionless" else unit
            shown_values = ", ".join(f"{v:g}" for v in outside[:3]) + (", ..." if outside.size > 3 else "")
            notes.append(
                f"workspace {grid.axes[k].name} = {shown_values} {study.unit_of(model.pose_names[k])} puts "
                f"mimic joint {name} beyond its limits, {low:g} to {high:g} {unit} "
                f"({model.limit_entry(k)}): {outside.size * (grid.size // values.size):,} of "
                f"{grid.size:,} poses unreachable"
            )
    return notes


def mimic_notes(study: Study) -> list[str]:
    """The mimic joints of a URDF chain, one line each: ``"finger_2 = 1 * finger_1 + 0 deg"``
    (the value, in the study's units, follows the leader; a leader outside the chain is said)."""
    model = study.model
    if f"{_SERIAL_CHAIN}.urdf" not in sys.modules:
        return []
    from ..models.serial_chain.urdf import UrdfChain

    if not isinstance(model, UrdfChain):
        return []
    types = {r["name"]: r["type"] for r in model.records}
    notes = []
    for name, leader, multiplier, offset in model.mimic_joints():
        unit = study.units.unit_of("angle" if types[name] == "R" else "length")
        unit = "" if unit == "dimensionless" else unit
        sign = "-" if offset < 0 else "+"
        line = f"{name} = {multiplier:g} * {leader} {sign} {abs(offset):g} {unit}".rstrip()
        if leader not in types:
            line += f" ({leader}: outside the chain, a workspace axis all the same)"
        notes.append(line)
    return notes


def _joint_unit(study: Study, model: SerialChain, k: int) -> str:
    """The unit of joint ``k``'s values in this study (task-space poses are not joint values)."""
    kind = "angle" if model.joints[k].type == "R" else "length"
    unit = study.units.unit_of(kind)
    return "" if unit == "dimensionless" else unit


_STEP = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)((?:\[\d+\])*)$")


#: The most values one sweep may have (each is a whole optimisation).
MAX_SWEEP_VALUES = 10_000


@dataclass(frozen=True)
class Variation:
    """One study value to sweep: a path into the study file and its values.

    Attributes
    ----------
    path : str
        For example ``"task.max[2]"`` or ``"design.l1.max"``.
    values : ndarray, shape (k,)
        In ``unit``.
    log : bool
        Whether the values are logarithmically spaced (for plotting).
    unit : str
        The unit the values were given in (``""``: plain numbers, in the study's units).
    """

    path: str
    values: np.ndarray = field(repr=False)
    log: bool = False
    unit: str = ""

    def entry(self, k: int) -> float | str:
        """Value ``k`` as a study-file entry: a number, or a quantity string."""
        value = float(self.values[k])
        return f"{value:.15g} {self.unit}" if self.unit else value

    @property
    def label(self) -> str:
        """``"task.max[2] [N*m]"``: the path with the unit of the values."""
        return f"{self.path} [{self.unit}]" if self.unit else self.path


def parse_variation(text: str) -> Variation:
    """Parse ``PATH=START:STOP:NUM[:log]`` or ``PATH=V1,V2,...``.

    The values may be quantities (``"task.max[2]=0.5 N*m:5 N*m:3"``): they
    are converted into the unit of the first one and set as quantity strings,
    which the study checks against the entry's kind.
    """
    path, sep, spec = text.partition("=")
    path, spec = path.strip(), spec.strip()
    if not sep or not path or not spec:
        raise StudyError(f"variation {shown(text)}: expected PATH=START:STOP:NUM[:log] or PATH=V1,V2,...")
    _split_path(path)
    try:
        if ":" in spec:
            parts = spec.split(":")
            if len(parts) not in (3, 4) or (len(parts) == 4 and parts[3] not in ("log", "lin")):
                raise ValueError("expected START:STOP:NUM or START:STOP:NUM:log")
            (start, stop), unit = _in_one_unit(parts[:2])
            try:
                num = int(parts[2])
            except ValueError:
                raise ValueError(f"NUM must be a whole number, got {parts[2]!r}") from None
            log = len(parts) == 4 and parts[3] == "log"
            if not 1 <= num <= MAX_SWEEP_VALUES:
                raise ValueError(f"NUM must be from 1 to {MAX_SWEEP_VALUES:,}, got {num:,}")
            if log and (start <= 0 or stop <= 0):
                raise ValueError("log spacing needs positive START and STOP")
            values = np.geomspace(start, stop, num) if log else np.linspace(start, stop, num)
            return Variation(path, values, log, unit)
        items = spec.split(",")
        if len(items) > MAX_SWEEP_VALUES:
            raise ValueError(f"at most {MAX_SWEEP_VALUES:,} values, got {len(items):,}")
        numbers, unit = _in_one_unit(items)
    except ValueError as error:
        raise StudyError(f"variation {shown(text)}: {error}") from None
    return Variation(path, np.array(numbers), False, unit)


def _in_one_unit(texts: Sequence[str]) -> tuple[list[float], str]:
    """Numbers or quantities as magnitudes in the unit of the first; all or none with units."""
    parsed = [parse_quantity(t.strip()) for t in texts]
    unit = parsed[0][1]
    if not unit:
        if any(u for _, u in parsed):
            raise ValueError("give every value with a unit, or none")
        return [m for m, _ in parsed], ""
    magnitudes = []
    for text, (magnitude, other) in zip(texts, parsed, strict=True):
        if not other:
            raise ValueError(f"give every value with a unit, or none (got {text.strip()!r})")
        magnitudes.append(convert_quantity(magnitude, other, unit))
    return magnitudes, unit


def _split_path(path: str) -> list[str | int]:
    steps: list[str | int] = []
    for part in path.split("."):
        match = _STEP.match(part)
        if not match:
            raise StudyError(
                f"study path {shown(path)}: cannot read {shown(part)} (use keys and [index], e.g. task.max[2])"
            )
        steps.append(match.group(1))
        steps.extend(int(i) for i in re.findall(r"\[(\d+)\]", match.group(2)))
    return steps


def entry_unit(study: Study, path: str) -> str:
    """The unit a plain number at ``path`` of the study file is read in (``""`` if none or not known).

    ``"task.max[2]"`` is in the unit of the third task coordinate's kind (``"N*cm"`` in a
    ``length = "cm"`` study), ``"design.l1.max"`` in that of ``l1``, ``"task.rotation"`` in degrees.
    """
    model = study.model
    kind = None
    match _split_path(path):
        case ["task", "max", int(k)] if k < len(model.task_coordinates):
            kind = model.task_coordinates[k].kind
        case ["actuators", "max", int(k)] if k < len(model.actuator_coordinates):
            kind = model.actuator_coordinates[k].kind
        case ["design" | "workspace", str(name)] | ["mechanism", "fixed", str(name)]:
            kind = _kind_or_none(study, name)
        case ["design" | "workspace", str(name), "min" | "max" | "step" | int()]:
            kind = _kind_or_none(study, name)
        case ["task", "rotation"]:
            kind = "angle"
    unit = study.units.unit_of(kind) if kind is not None else ""
    return "" if unit == "dimensionless" else unit


def _kind_or_none(study: Study, name: str) -> str | None:
    try:
        return study.kind_of(name)
    except ValueError:  # not a coordinate of the model: a unit is not known
        return None


def set_path(data: dict[str, Any], path: str, value: Any) -> None:
    """Set the entry at ``path`` (e.g. ``"task.max[2]"``) of study data; it must exist."""
    steps = _split_path(path)
    node: Any = data
    for k, step in enumerate(steps):
        last = k == len(steps) - 1
        where = path if last else ".".join(str(s) for s in steps[: k + 1])
        if isinstance(step, int):
            if not isinstance(node, list) or step >= len(node):
                raise StudyError(f"study path {shown(path)}: {shown(where)} is not in the study file")
        elif not isinstance(node, dict) or step not in node:
            raise StudyError(f"study path {shown(path)}: {shown(where)} is not in the study file")
        if last:
            node[step] = value
        else:
            node = node[step]


@dataclass
class SweepResult:
    """Optima along one or more swept study values.

    Attributes
    ----------
    variations : list of Variation
        Swept together, value k of each at step k.
    results : list of OptimizeResult
        The optimum at each step.
    """

    variations: list[Variation]
    results: list[OptimizeResult]

    @property
    def values(self) -> np.ndarray:
        """The first variation's values (the x axis of a sweep plot)."""
        return self.variations[0].values


def sweep_study(
    study: Study,
    variations: Sequence[Variation],
    *,
    progress: bool | Progress = False,
    client: Any = None,
    checkpoint: str | Path | None = None,
    block_size: int | None = None,
) -> SweepResult:
    """Re-optimise a study along study values, as the paper does in Fig. 4, 7 and 8.

    With ``client``, each step's blocks run on the Dask cluster; with ``checkpoint``, one file
    keeps every step's finished blocks (a step done is not run again). The progress display's
    lines start with "step k of n".
    """
    if not variations:
        raise StudyError("a sweep needs at least one variation")
    count = len(variations[0].values)
    if any(len(v.values) != count for v in variations):
        raise StudyError(
            f"variations swept together need the same number of values, got {[len(v.values) for v in variations]}"
        )
    # Every step is checked before the first optimisation: a bad value fails at once, not midway.
    steps = []
    for k in range(count):
        data = copy.deepcopy(study.data)
        for variation in variations:
            set_path(data, variation.path, variation.entry(k))
        label = f"{study.source} with " + ", ".join(f"{v.path} = {v.entry(k)}" for v in variations)
        steps.append(parse_study(data, label, study.folder))
    runs: list[CheckpointRun | None] = [None] * len(steps)
    if checkpoint is not None:
        prints = []
        for step in steps:
            problem = step.problem()
            # (the method the step runs, as "auto" picks it)
            method = resolve_method(
                step.method, problem, {"checkpoint": checkpoint, "block_size": block_size}
            )
            prints.append(problem_fingerprint(problem, {"block_size": block_size, "method": method}))
        combined = Checkpoint(checkpoint, hashlib.sha256("".join(prints).encode()).hexdigest())
        runs = [CheckpointRun(combined, f"step-{k}") for k in range(len(steps))]
    # One display for the whole sweep: its lines say which step they are of, the time elapsed
    # is the sweep's.
    display = Progress.of(progress)
    results = []
    for k, (step, run) in enumerate(zip(steps, runs, strict=True)):
        with display.stage(f"step {k + 1} of {len(steps)}"):
            results.append(
                optimize_study(step, progress=display, client=client, checkpoint=run, block_size=block_size)
            )
    return SweepResult(list(variations), results)
