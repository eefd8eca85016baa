"""Run a study: optimise, evaluate one design, or sweep a study value.

The command line is a thin layer over these functions.
"""

from __future__ import annotations

import copy
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..evaluation import DesignEvaluation, evaluate_design
from ..optimizers import OptimizeResult, cull, exhaustive_search
from .study import Study, StudyError, parse_study

__all__ = [
    "SweepResult",
    "Variation",
    "evaluate_study",
    "optimize_study",
    "parse_variation",
    "set_path",
    "sweep_study",
]


def optimize_study(study: Study, *, progress: bool = False) -> OptimizeResult:
    """The optimum of a study with its ``optimizer.method``."""
    problem = study.problem()
    if study.method == "exhaustive":
        return exhaustive_search(problem, progress=progress)
    return cull(problem, progress=progress)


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
    problem = study.problem(values)
    several = [axis.name for axis in problem.design_space.axes if len(axis) > 1]
    if several:
        raise StudyError(
            f"{study.source}: evaluate needs one value for each design parameter; "
            f"{several} have several in [design] (give them with --set NAME=VALUE)"
        )
    design, _ = problem.designs(np.array([0]))
    params = dict(zip(problem.model.design_names, design[0].tolist(), strict=True))
    return evaluate_design(
        problem.model, params, problem.workspace, *problem.scalings(0), labels=problem.params(0)
    )


_STEP = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)((?:\[\d+\])*)$")


@dataclass(frozen=True)
class Variation:
    """One study value to sweep: a path into the study file and its values.

    Attributes
    ----------
    path : str
        For example ``"task.max[2]"`` or ``"design.l1.max"``.
    values : ndarray, shape (k,)
    log : bool
        Whether the values are logarithmically spaced (for plotting).
    """

    path: str
    values: np.ndarray = field(repr=False)
    log: bool = False


def parse_variation(text: str) -> Variation:
    """Parse ``PATH=START:STOP:NUM[:log]`` or ``PATH=V1,V2,...``."""
    path, sep, spec = text.partition("=")
    path, spec = path.strip(), spec.strip()
    if not sep or not path or not spec:
        raise StudyError(f"--vary {text!r}: expected PATH=START:STOP:NUM[:log] or PATH=V1,V2,...")
    _split_path(path)
    try:
        if ":" in spec:
            parts = spec.split(":")
            if len(parts) not in (3, 4) or (len(parts) == 4 and parts[3] not in ("log", "lin")):
                raise ValueError("expected START:STOP:NUM or START:STOP:NUM:log")
            start, stop, num = float(parts[0]), float(parts[1]), int(parts[2])
            log = len(parts) == 4 and parts[3] == "log"
            if num < 1:
                raise ValueError(f"NUM must be at least 1, got {num}")
            if log and (start <= 0 or stop <= 0):
                raise ValueError("log spacing needs positive START and STOP")
            values = np.geomspace(start, stop, num) if log else np.linspace(start, stop, num)
            return Variation(path, values, log)
        values = np.array([float(v) for v in spec.split(",")])
    except ValueError as error:
        raise StudyError(f"--vary {text!r}: {error}") from None
    return Variation(path, values, False)


def _split_path(path: str) -> list[str | int]:
    steps: list[str | int] = []
    for part in path.split("."):
        match = _STEP.match(part)
        if not match:
            raise StudyError(
                f"--vary path {path!r}: cannot read {part!r} (use keys and [index], e.g. task.max[2])"
            )
        steps.append(match.group(1))
        steps.extend(int(i) for i in re.findall(r"\[(\d+)\]", match.group(2)))
    return steps


def set_path(data: dict[str, Any], path: str, value: Any) -> None:
    """Set the entry at ``path`` (e.g. ``"task.max[2]"``) of study data; it must exist."""
    steps = _split_path(path)
    node: Any = data
    for k, step in enumerate(steps):
        last = k == len(steps) - 1
        where = path if last else ".".join(str(s) for s in steps[: k + 1])
        if isinstance(step, int):
            if not isinstance(node, list) or step >= len(node):
                raise StudyError(f"--vary path {path!r}: {where!r} is not in the study file")
        elif not isinstance(node, dict) or step not in node:
            raise StudyError(f"--vary path {path!r}: {where!r} is not in the study file")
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


def sweep_study(study: Study, variations: Sequence[Variation], *, progress: bool = False) -> SweepResult:
    """Re-optimise a study along study values, as the paper does in Fig. 4, 7 and 8."""
    if not variations:
        raise StudyError("sweep needs at least one --vary")
    count = len(variations[0].values)
    if any(len(v.values) != count for v in variations):
        raise StudyError(
            f"--vary options must have the same number of values, got {[len(v.values) for v in variations]}"
        )
    results = []
    for k in range(count):
        data = copy.deepcopy(study.data)
        for variation in variations:
            set_path(data, variation.path, float(variation.values[k]))
        label = f"{study.source} with " + ", ".join(f"{v.path} = {v.values[k]:g}" for v in variations)
        results.append(optimize_study(parse_study(data, label, study.folder), progress=progress))
    return SweepResult(list(variations), results)
