"""Reproduce the design examples of the paper from its study files.

Each example is optimised on a grid (never evaluated at the published design
and reported as found): the study files ship in ``isoscale/studies/paper``
(copy and edit them), the published values sit beside them in
:data:`EXAMPLES`, and :func:`reproduce` compares the two and records what the
report needs. ``quick=True`` runs coarser grids for a check in minutes.
"""

from __future__ import annotations

import math
import time
import tomllib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, field
from importlib import resources
from typing import Any

import numpy as np

from ..numerics.validation import check_name
from .runner import optimize_study, set_path
from .study import Study, parse_study

__all__ = ["EXAMPLES", "Check", "ExampleResult", "PaperExample", "Target", "reproduce", "study_data"]

GII_TOLERANCE = 0.005
RATIO_TOLERANCE = 0.10


def study_data(name: str) -> dict[str, Any]:
    """The contents of the shipped study file ``name`` (without ``.toml``)."""
    path = resources.files("isoscale.studies") / "paper" / f"{name}.toml"
    return tomllib.loads(path.read_text(encoding="utf-8"))


def study_path(name: str) -> str:
    """Where the shipped study file ``name`` is, for messages and copying."""
    return str(resources.files("isoscale.studies") / "paper" / f"{name}.toml")


@dataclass(frozen=True)
class Target:
    """A published optimum.

    Attributes
    ----------
    label : str
    study : str
        The shipped study file that reproduces it.
    params : dict
        The published design (design-space parameters).
    gii : float
    ratios : tuple of str
        Actuator ratios, compared within 10 % instead of one grid step.
    mirror : (pairs, negated) or None
        For a task symmetric about the base's j axis the mirror image of a
        design is the same design: ``pairs`` of parameters swap and
        ``negated`` ones change sign. The optimum is compared with whichever of
        the published design and its mirror image is closer.
    """

    label: str
    study: str
    params: Mapping[str, float]
    gii: float
    ratios: tuple[str, ...] = ()
    mirror: tuple[tuple[tuple[str, str], ...], tuple[str, ...]] | None = None

    def mirrored(self) -> dict[str, float]:
        """The published design's mirror image."""
        pairs, negated = self.mirror
        image = dict(self.params)
        for a, b in pairs:
            image[a], image[b] = self.params[b], self.params[a]
        for name in negated:
            image[name] = -self.params[name]
        return image


@dataclass(frozen=True)
class Sweep:
    """A curve of the paper: optima along tau_k/f (``task.max[2]``, in cm).

    ``scale`` names design axes whose min, max and step are multiplied by the
    swept value (Fig. 4: the platform size grows with tau_k/f).
    """

    study: str
    values: Sequence[float]
    quick_values: Sequence[float]
    path: str = "task.max[2]"
    scale: tuple[str, ...] = ()


@dataclass(frozen=True)
class PaperExample:
    """One design example of the paper, with its quick-run grid changes."""

    name: str
    title: str
    source: str
    targets: tuple[Target, ...] = ()
    sweep: Sweep | None = None
    quick: Mapping[str, Any] = field(default_factory=dict)


@dataclass
class Check:
    """One comparison with the paper."""

    what: str
    published: str
    reproduced: str
    passed: bool
    note: str = ""
    informational: bool = False  # reported only, not counted as a check


@dataclass
class ExampleResult:
    """What reproducing one example found."""

    name: str
    title: str
    source: str
    rows: list[dict[str, Any]] = field(default_factory=list)
    sweep: dict[str, Any] | None = None
    checks: list[Check] = field(default_factory=list)
    seconds: float = 0.0
    figures: list[str] = field(default_factory=list)

    @property
    def passed(self) -> bool:
        return all(check.passed for check in self.checks if not check.informational)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self) | {"passed": self.passed}


_CURVE = tuple(np.round(np.geomspace(0.1, 10, 13), 4))
_CURVE_QUICK = tuple(np.round(np.geomspace(0.1, 10, 7), 4))
# Coarser 3-RPR workspace for --quick: 5 x 5 x 5 poses.
_RPR3_QUICK = {"workspace.x.num": 5, "workspace.y.num": 5, "workspace.theta.num": 5}
_SERIAL_QUICK = {"workspace.x.num": 11, "workspace.y.num": 11, "workspace.theta.step": 20}

EXAMPLES: dict[str, PaperExample] = {
    example.name: example
    for example in (
        PaperExample(
            "fig4", "3-RPR optimum against tau_k/f", "Fig. 4, eq. 32-33",
            sweep=Sweep("fig4", _CURVE, _CURVE_QUICK, scale=("l1", "l2", "l3")),
            quick={"design.l1.step": 0.1, "design.l2.step": 0.1, "design.l3.step": 0.1,
                   "design.theta0.step": 6},
        ),
        PaperExample("fig5a", "3-RPR, asymmetric task", "Fig. 5a, eq. 34-37",
                     (Target("Fig. 5a", "fig5a", {"l1": 4.75, "l2": 1.75, "l3": 7.75, "theta0": 77}, 0.158),),
                     quick=_RPR3_QUICK),
        PaperExample("fig5b", "3-RPR, mirrored task", "Fig. 5b",
                     (Target("Fig. 5b", "fig5b", {"l1": 4.75, "l2": 7.75, "l3": 1.75, "theta0": -77}, 0.158),),
                     quick=_RPR3_QUICK),
        PaperExample("fig5c", "3-RPR, unrotated task", "Fig. 5c",
                     (Target("Fig. 5c", "fig5c", {"l1": 3.25, "l2": 8.5, "l3": 7.75, "theta0": 97}, 0.155,
                             mirror=((("l2", "l3"),), ("theta0",))),),
                     quick=_RPR3_QUICK),
        PaperExample("fig5d", "3-RPR with free actuator sizes", "Fig. 5d, eq. 38-39",
                     (Target("Fig. 5d", "fig5d", {"l1": 4.5, "l2": 1.0, "l3": 14.5, "theta0": 64,
                                                 "f2": 0.9, "f3": 0.5}, 0.22, ratios=("f2", "f3")),),
                     quick={"design.l1.step": 1.0, "design.l2.step": 1.0, "design.l3.step": 1.0,
                            "design.l1.min": 0.5, "design.l2.min": 0.5, "design.l3.min": 0.5,
                            "design.theta0.step": 4, "design.f2.step": 0.2, "design.f3.step": 0.2}),
        PaperExample("fig7", "RRR with homogeneous actuators against tau_k/f", "Fig. 7",
                     sweep=Sweep("fig7", _CURVE, _CURVE_QUICK),
                     quick={"design.l1.step": 0.25, "design.l2.step": 0.25, "design.l3.step": 0.25,
                            "workspace.theta.step": 20}),
        PaperExample("fig8", "RRR with free actuator sizes against tau_k/f", "Fig. 8, eq. 41",
                     sweep=Sweep("fig8", _CURVE, _CURVE_QUICK),
                     quick={"design.l1.step": 1.0, "design.l2.step": 1.0, "design.l3.step": 1.0,
                            "design.t1.num": 26, "design.t2.num": 26, **_SERIAL_QUICK}),
        PaperExample("eq42", "RRR with fixed actuator ratios", "eq. 42-43",
                     (Target("eq. 42-43", "eq42", {"l1": 9.6, "l2": 6.6, "l3": 0.0}, 0.104),),
                     quick={"design.l1.step": 0.2, "design.l2.step": 0.2, "design.l3.step": 0.2,
                            **_SERIAL_QUICK}),
        PaperExample("rpr", "RPR with free actuator sizes", "Fig. 9, eq. 46-47",
                     (Target("RPR", "rpr", {"l": 0.0, "t1": 3.6, "f2": 0.9}, 0.203, ratios=("t1", "f2")),),
                     quick={"design.l.step": 0.5, "design.t1.step": 0.2, "design.t1.min": 0.2,
                            "design.f2.step": 0.05, "design.f2.max": 2, **_SERIAL_QUICK}),
        PaperExample("table1", "RR mass matrix", "Table I, eq. 44-45", (
            Target("accelerations (1, 1)", "table1-uniform", {"l1": 7.9, "l2": 8.7}, 0.096),
            Target("accelerations (1.5, 1)", "table1-light-i", {"l1": 7.5, "l2": 8.9}, 0.069),
            Target("accelerations (1, 1.5)", "table1-light-j", {"l1": 8.7, "l2": 8.3}, 0.082),
        ), quick={"workspace.x.num": 11, "workspace.y.num": 11}),
    )
}


def _load(name: str, quick: bool, example: PaperExample, changes: Mapping[str, Any] = ()) -> Study:
    data = study_data(name)
    for path, value in {**(example.quick if quick else {}), **dict(changes)}.items():
        set_path(data, path, value)
    return parse_study(data, study_path(name) + (" (quick grid)" if quick else ""))


def _axis_summary(study: Study) -> dict[str, dict[str, Any]]:
    def describe(axis):
        values = axis.values
        summary = {"min": float(values[0]), "max": float(values[-1]), "num": int(values.size)}
        if axis.step is not None:
            summary["step"] = round(axis.step, 12)
        if axis.spacing == "log":
            summary["spacing"] = "log"
        return summary

    return {
        "design": {name: describe(axis) for name, axis in study.design.items()},
        "workspace": {name: describe(axis) for name, axis in study.workspace.items()},
    }


def _within_one_step(study: Study, name: str, published: float, found: float) -> tuple[bool, str]:
    axis = study.design[name]
    if axis.spacing == "log" and len(axis) > 1:
        ratio = axis.values[1] / axis.values[0]
        ok = abs(math.log(found / published)) <= math.log(ratio) * (1 + 1e-9)
        return ok, f"one log step (x{ratio:.3g})"
    step = axis.step if axis.step is not None else float(np.max(np.diff(axis.values), initial=0.0))
    return abs(found - published) <= step * (1 + 1e-9), f"one grid step ({step:g})"


def _optimum(example: PaperExample, target: Target, quick: bool, progress: bool) -> tuple[dict, list[Check]]:
    study = _load(target.study, quick, example)
    result = optimize_study(study, progress=progress)
    found = {name: result.x[name] for name in target.params}
    published_params, image = dict(target.params), ""
    if target.mirror is not None:
        mirrored = target.mirrored()
        if sum(abs(found[n] - mirrored[n]) for n in found) < sum(abs(found[n] - published_params[n]) for n in found):
            published_params = mirrored
            image = (" (compared with the mirror image of the published design: the task is "
                     "symmetric about the j axis, so both are optimal)")
    checks = [Check(
        f"{target.label}: GII", f"{target.gii:g}", f"{result.fun:.4f}",
        abs(result.fun - target.gii) <= GII_TOLERANCE,
        f"tolerance {GII_TOLERANCE}; difference {result.fun - target.gii:+.4f}",
    )]
    for name, published in published_params.items():
        if name in target.ratios:
            ok = abs(found[name] / published - 1) <= RATIO_TOLERANCE
            rule = f"within {RATIO_TOLERANCE:.0%}"
        else:
            ok, rule = _within_one_step(study, name, published, found[name])
        checks.append(Check(f"{target.label}: {name}", f"{published:g}", f"{found[name]:g}", ok, rule + image))
    row = {
        "label": target.label,
        "study": study.source,
        "published": {"params": dict(target.params), "gii": target.gii},
        "compared_with": published_params,
        "reproduced": {"params": found, "gii": result.fun, "design": result.x,
                       "worst_poses": result.worst_poses},
        "difference": {"gii": result.fun - target.gii,
                       "params": {n: found[n] - p for n, p in published_params.items()}},
        "grid": _axis_summary(study),
        "evaluations": result.nfev,
        "brute_force_evaluations": result.brute_force_evaluations,
        "designs": result.designs,
        "poses": result.poses,
        "seconds": result.seconds,
    }
    return row, checks


def _sweep(example: PaperExample, quick: bool, progress: bool) -> dict[str, Any]:
    plan = example.sweep
    values = list(plan.quick_values if quick else plan.values)
    base = study_data(plan.study)
    points = []
    for value in values:
        changes = {plan.path: value}
        for name in plan.scale:
            axis = dict(base["design"][name])
            if quick:
                for key in ("min", "max", "step"):
                    axis[key] = example.quick.get(f"design.{name}.{key}", axis[key])
            changes[f"design.{name}"] = {key: axis[key] * value for key in ("min", "max", "step")}
        study = _load(plan.study, quick, example, changes)
        result = optimize_study(study, progress=progress)
        points.append({
            "value": value, "gii": result.fun, "params": result.x, "success": result.success,
            "evaluations": result.nfev, "brute_force_evaluations": result.brute_force_evaluations,
            "seconds": result.seconds, "grid": _axis_summary(study),
        })
    return {"path": plan.path, "label": "tau_k / f [cm]", "log": True, "points": points}


def _fig4_checks(sweep: dict[str, Any]) -> list[Check]:
    points = sweep["points"]
    r = np.array([p["value"] for p in points])
    lengths = np.array([[p["params"][k] for k in ("l1", "l2", "l3")] for p in points])
    theta0 = np.array([p["params"]["theta0"] for p in points])
    gii = np.array([p["gii"] for p in points])
    radius = lengths.mean(axis=1)
    slope = float(np.sum(radius * r) / np.sum(r * r))  # least squares through the origin
    spread = float(np.max(lengths.max(axis=1) / lengths.min(axis=1)))
    peak = float(r[np.argmax(gii)])
    # theta0 is defined modulo 360: distance to 90 deg
    off = float(np.max(np.abs((theta0 - 90 + 180) % 360 - 180)))
    return [
        Check("theta0 stays near 90 deg", "about 90 deg", f"{theta0.min():g} to {theta0.max():g} deg",
              off <= 20, "largest distance from 90 deg at most 20 deg"),
        Check("platform nearly equilateral", "nearly equilateral",
              f"largest l_max / l_min = {spread:.2f}", spread <= 1.5, "at most 1.5"),
        Check("mean platform radius linear in tau_k/f", "slope 1/1.27 = 0.787",
              f"slope {slope:.3f}", abs(slope - 1 / 1.27) <= 0.15 * (1 / 1.27),
              "least-squares slope through the origin within 15 %"),
        Check("GII curve nearly flat", "flat (0.4 cm and 5.3 cm platforms: same GII)",
              f"{gii.min():.4f} to {gii.max():.4f}", gii.min() >= 0.8 * gii.max(),
              "smallest at least 80 % of the largest"),
        Check("where the GII peaks", "tau_k/f about 0.7 cm", f"{peak:g} cm", True,
              "reported, not checked: the curve is flat and sampled at the sweep values", informational=True),
    ]


def _fig7_checks(sweep: dict[str, Any]) -> list[Check]:
    gii = np.array([p["gii"] for p in sweep["points"]])
    low = float(gii[0])
    return [
        Check("Fig. 7: peak GII", "0.163", f"{gii.max():.4f}", abs(gii.max() - 0.163) <= GII_TOLERANCE,
              f"tolerance {GII_TOLERANCE}"),
        Check("Fig. 7: GII at tau_k/f = 0.1 cm", "0.006", f"{low:.4f}", abs(low - 0.006) <= 0.003,
              "about 0.006: within 0.003"),
    ]


def _fig8_checks(sweep: dict[str, Any], fig7: dict[str, Any] | None) -> list[Check]:
    gii = np.array([p["gii"] for p in sweep["points"]])
    checks = [
        Check("Fig. 8: GII range", "0.17 to 0.28", f"{gii.min():.4f} to {gii.max():.4f}",
              abs(gii.min() - 0.17) <= 0.03 and abs(gii.max() - 0.28) <= 0.03, "each end within 0.03"),
        Check("Fig. 8: best at low tau_k/f", "best at low tau_k/f", f"best at {sweep['points'][int(np.argmax(gii))]['value']:g} cm",
              int(np.argmax(gii)) <= len(gii) // 3, "the maximum in the lowest third of the sweep"),
    ]
    what, published = "Fig. 8 against Fig. 7 at tau_k/f = 0.1 cm", "up to 46 x, at least 40 x"
    if fig7 is not None:
        gain = gii[0] / max(fig7["points"][0]["gii"], 1e-300)
        checks.append(Check(what, published, f"{gain:.0f} x", gain >= 40, "at least 40 x"))
    else:
        checks.append(Check(what, published, "not run", True, "run fig7 with fig8 to compare", informational=True))
    return checks


def reproduce(
    names: Sequence[str] = ("all",),
    *,
    quick: bool = False,
    progress: bool = False,
    on_result: Callable[[ExampleResult], None] | None = None,
) -> list[ExampleResult]:
    """Reproduce design examples of the paper.

    Parameters
    ----------
    names : sequence of str
        Example names (keys of :data:`EXAMPLES`) or ``"all"``.
    quick : bool
        Coarser grids and fewer sweep points.
    progress : bool
        Progress display of each optimisation.
    on_result : callable, optional
        Called with each example's result as soon as it is done.

    Returns
    -------
    list of ExampleResult
    """
    chosen = set(EXAMPLES) if "all" in names else {check_name(n, EXAMPLES, "example") for n in names}
    selected = [name for name in EXAMPLES if name in chosen]  # Fig. 8 compares with Fig. 7 run before it
    results: dict[str, ExampleResult] = {}
    for name in selected:
        example = EXAMPLES[name]
        start = time.perf_counter()
        result = ExampleResult(example.name, example.title, example.source)
        for target in example.targets:
            row, checks = _optimum(example, target, quick, progress)
            result.rows.append(row)
            result.checks.extend(checks)
        if example.sweep is not None:
            result.sweep = _sweep(example, quick, progress)
            if name == "fig4":
                result.checks.extend(_fig4_checks(result.sweep))
            elif name == "fig7":
                result.checks.extend(_fig7_checks(result.sweep))
            elif name == "fig8":
                fig7 = results.get("fig7")
                result.checks.extend(_fig8_checks(result.sweep, fig7.sweep if fig7 else None))
        result.seconds = time.perf_counter() - start
        results[name] = result
        if on_result is not None:
            on_result(result)
    return list(results.values())

