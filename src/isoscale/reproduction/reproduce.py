"""Reproduce the design examples of the paper from its study files.

Each example is optimised on a grid (never evaluated at the published design
and reported as found): the study files ship in ``isoscale/reproduction/studies``
(copy and edit them), the published values are the table of
:mod:`~isoscale.reproduction.published`, and :func:`reproduce` compares the two
and records what the report needs. ``quick=True`` runs coarser grids for a
check in minutes.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from ..numerics.validation import check_name
from ..optimizers.progress import Progress
from ..studies.runner import optimize_study, set_path
from ..studies.study import Study, parse_study
from .published import PublishedDesign, published_curves, published_designs, study_data, study_path

__all__ = ["EXAMPLES", "Check", "ExampleResult", "PaperExample", "Target", "reproduce"]

GII_TOLERANCE = 0.005
RATIO_TOLERANCE = 0.10


@dataclass(frozen=True)
class Target:
    """A published optimum to reproduce, and how to compare with it.

    Attributes
    ----------
    name : str
        The published design (a key of :func:`published_designs`), also its study.
    ratios : tuple of str
        Actuator ratios, compared within 10 % instead of one grid step.
    mirror : (pairs, negated) or None
        For a task symmetric about the base's j axis the mirror image of a
        design is the same design: ``pairs`` of parameters swap and
        ``negated`` ones change sign. The optimum is compared with whichever of
        the published design and its mirror image is closer.
    """

    name: str
    ratios: tuple[str, ...] = ()
    mirror: tuple[tuple[tuple[str, str], ...], tuple[str, ...]] | None = None

    @property
    def published(self) -> PublishedDesign:
        return published_designs()[self.name]

    def mirrored(self) -> dict[str, float]:
        """The published design's mirror image."""
        assert self.mirror is not None
        pairs, negated = self.mirror
        params = self.published.params
        image = dict(params)
        for a, b in pairs:
            image[a], image[b] = params[b], params[a]
        for name in negated:
            image[name] = -params[name]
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
    targets: tuple[Target, ...] = ()
    sweep: Sweep | None = None
    quick: Mapping[str, Any] = field(default_factory=dict)

    @property
    def source(self) -> str:
        """Where in the paper it is."""
        if self.sweep is not None:
            return published_curves()[self.name].source
        return self.targets[0].published.source


@dataclass
class Check:
    """One comparison with the paper."""

    what: str
    published: str
    reproduced: str
    passed: bool
    note: str = ""
    informational: bool = False  # reported only, not counted as a check
    agrees: bool = True  # for an informational check: whether it matches the paper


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
            "fig4",
            "3-RPR optimum against tau_k/f",
            sweep=Sweep("fig4", _CURVE, _CURVE_QUICK, scale=("l1", "l2", "l3")),
            quick={
                "design.l1.step": 0.1,
                "design.l2.step": 0.1,
                "design.l3.step": 0.1,
                "design.theta0.step": 6,
            },
        ),
        PaperExample("fig5a", "3-RPR, asymmetric task", (Target("fig5a"),), quick=_RPR3_QUICK),
        PaperExample("fig5b", "3-RPR, mirrored task", (Target("fig5b"),), quick=_RPR3_QUICK),
        PaperExample(
            "fig5c",
            "3-RPR, unrotated task",
            (Target("fig5c", mirror=((("l2", "l3"),), ("theta0",))),),
            quick=_RPR3_QUICK,
        ),
        PaperExample(
            "fig5d",
            "3-RPR with free actuator sizes",
            (Target("fig5d", ratios=("f2", "f3")),),
            quick={
                "design.l1.step": 1.0,
                "design.l2.step": 1.0,
                "design.l3.step": 1.0,
                "design.l1.min": 0.5,
                "design.l2.min": 0.5,
                "design.l3.min": 0.5,
                "design.theta0.step": 4,
                "design.f2.step": 0.2,
                "design.f3.step": 0.2,
            },
        ),
        PaperExample(
            "fig7",
            "RRR with homogeneous actuators against tau_k/f",
            sweep=Sweep("fig7", _CURVE, _CURVE_QUICK),
            quick={
                "design.l1.step": 0.25,
                "design.l2.step": 0.25,
                "design.l3.step": 0.25,
                "workspace.theta.step": 20,
            },
        ),
        PaperExample(
            "fig8",
            "RRR with free actuator sizes against tau_k/f",
            sweep=Sweep("fig8", _CURVE, _CURVE_QUICK),
            quick={
                "design.l1.step": 1.0,
                "design.l2.step": 1.0,
                "design.l3.step": 1.0,
                "design.t1.num": 26,
                "design.t2.num": 26,
                **_SERIAL_QUICK,
            },
        ),
        PaperExample(
            "eq42",
            "RRR with fixed actuator ratios",
            (Target("eq42"),),
            quick={"design.l1.step": 0.2, "design.l2.step": 0.2, "design.l3.step": 0.2, **_SERIAL_QUICK},
        ),
        PaperExample(
            "rpr",
            "RPR with free actuator sizes",
            (Target("rpr", ratios=("t1", "f2")),),
            quick={
                "design.l.step": 0.5,
                "design.t1.step": 0.2,
                "design.t1.min": 0.2,
                "design.f2.step": 0.05,
                "design.f2.max": 2,
                **_SERIAL_QUICK,
            },
        ),
        PaperExample(
            "table1",
            "RR mass matrix",
            (Target("table1-uniform"), Target("table1-light-i"), Target("table1-light-j")),
            quick={"workspace.x.num": 11, "workspace.y.num": 11},
        ),
    )
}


def _load(
    name: str, quick: bool, example: PaperExample, changes: Mapping[str, Any] | Iterable[tuple[str, Any]] = ()
) -> Study:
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
        "workspace": {name: describe(axis) for name, axis in study.workspace_axes().items()},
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
    published = target.published
    study = _load(target.name, quick, example)
    result = optimize_study(study, progress=progress)
    found = {name: result.x[name] for name in published.params}
    published_params, image = dict(published.params), ""
    if target.mirror is not None:
        mirrored = target.mirrored()
        if sum(abs(found[n] - mirrored[n]) for n in found) < sum(
            abs(found[n] - published_params[n]) for n in found
        ):
            published_params = mirrored
            image = (
                " (compared with the mirror image of the published design: the task is "
                "symmetric about the j axis, so both are optimal)"
            )
    checks = [
        Check(
            f"{published.label}: GII",
            f"{published.gii:g}",
            f"{result.fun:.4f}",
            abs(result.fun - published.gii) <= GII_TOLERANCE,
            f"tolerance {GII_TOLERANCE}; difference {result.fun - published.gii:+.4f}",
        )
    ]
    for name, value in published_params.items():
        if name in target.ratios:
            ok = abs(found[name] / value - 1) <= RATIO_TOLERANCE
            rule = f"within {RATIO_TOLERANCE:.0%}"
        else:
            ok, rule = _within_one_step(study, name, value, found[name])
        checks.append(Check(f"{published.label}: {name}", f"{value:g}", f"{found[name]:g}", ok, rule + image))
    row = {
        "label": published.label,
        "study": study.source,
        "published": {"params": dict(published.params), "gii": published.gii},
        "compared_with": published_params,
        "reproduced": {
            "params": found,
            "gii": result.fun,
            "design": result.x,
            "worst_poses": result.best.worst_poses,
        },
        "difference": {
            "gii": result.fun - published.gii,
            "params": {n: found[n] - p for n, p in published_params.items()},
        },
        "grid": _axis_summary(study),
        "evaluations": result.nfev,
        "brute_force_evaluations": result.brute_force_evaluations,
        "designs": result.n_designs,
        "poses": result.n_poses,
        "seconds": result.seconds,
    }
    return row, checks


def _sweep(example: PaperExample, quick: bool, progress: bool) -> dict[str, Any]:
    plan = example.sweep
    assert plan is not None  # called only for examples with a sweep
    values = list(plan.quick_values if quick else plan.values)
    base = study_data(plan.study)
    points = []
    display = Progress.of(progress)  # one for the sweep: its lines say which step
    for k, value in enumerate(values):
        changes: dict[str, Any] = {plan.path: value}
        for name in plan.scale:
            axis = dict(base["design"][name])
            if quick:
                for key in ("min", "max", "step"):
                    axis[key] = example.quick.get(f"design.{name}.{key}", axis[key])
            changes[f"design.{name}"] = {key: axis[key] * value for key in ("min", "max", "step")}
        study = _load(plan.study, quick, example, changes)
        with display.stage(f"{example.name} step {k + 1} of {len(values)}"):
            result = optimize_study(study, progress=display)
        points.append(
            {
                "value": value,
                "gii": result.fun,
                "params": result.x,
                "success": result.success,
                "evaluations": result.nfev,
                "brute_force_evaluations": result.brute_force_evaluations,
                "seconds": result.seconds,
                "grid": _axis_summary(study),
            }
        )
    return {"path": plan.path, "label": "tau_k / f [cm]", "log": True, "points": points}


def _point_at(sweep: dict[str, Any], value: float) -> dict[str, Any]:
    """The sweep point at the swept value nearest ``value``."""
    return min(sweep["points"], key=lambda p: abs(math.log(p["value"] / value)))


def _fig4_checks(sweep: dict[str, Any]) -> list[Check]:
    paper = published_curves()["fig4"]
    points = sweep["points"]
    r = np.array([p["value"] for p in points])
    lengths = np.array([[p["params"][k] for k in ("l1", "l2", "l3")] for p in points])
    theta0 = np.array([p["params"]["theta0"] for p in points])
    gii = np.array([p["gii"] for p in points])
    radius = lengths.mean(axis=1)
    slope = float(np.sum(radius * r) / np.sum(r * r))  # least squares through the origin
    spread = float(np.max(lengths.max(axis=1) / lengths.min(axis=1)))
    peak = float(r[np.argmax(gii)])
    # theta0 is defined modulo 360
    off = float(np.max(np.abs((theta0 - paper["theta0"] + 180) % 360 - 180)))
    expected_slope = 1 / paper["radius_ratio"]
    return [
        Check(
            f"theta0 stays near {paper['theta0']:g} deg",
            f"about {paper['theta0']:g} deg",
            f"{theta0.min():g} to {theta0.max():g} deg",
            off <= 20,
            f"largest distance from {paper['theta0']:g} deg at most 20 deg",
        ),
        Check(
            "platform nearly equilateral",
            "nearly equilateral",
            f"largest l_max / l_min = {spread:.2f}",
            spread <= 1.5,
            "at most 1.5",
        ),
        Check(
            "mean platform radius linear in tau_k/f",
            f"slope 1/{paper['radius_ratio']:g} = {expected_slope:.3f}",
            f"slope {slope:.3f}",
            abs(slope - expected_slope) <= 0.15 * expected_slope,
            "least-squares slope through the origin within 15 %",
        ),
        Check(
            "GII curve nearly flat",
            f"flat ({paper['flat_from']:g} cm and {paper['flat_to']:g} cm platforms: same GII)",
            f"{gii.min():.4f} to {gii.max():.4f}",
            gii.min() >= 0.8 * gii.max(),
            "smallest at least 80 % of the largest",
        ),
        Check(
            "where the GII peaks",
            f"tau_k/f about {paper['peak_value']:g} cm",
            f"{peak:g} cm",
            True,
            "the curve is flat and sampled at the sweep values",
            informational=True,
            # within one step of the (log-spaced) sweep of the published peak
            agrees=abs(math.log(peak / paper["peak_value"])) <= math.log(r[1] / r[0]) * (1 + 1e-9),
        ),
    ]


def _fig7_checks(sweep: dict[str, Any]) -> list[Check]:
    paper = published_curves()["fig7"]
    gii = np.array([p["gii"] for p in sweep["points"]])
    low = _point_at(sweep, paper["low_value"])
    return [
        Check(
            "Fig. 7: peak GII",
            f"{paper['peak_gii']:g}",
            f"{gii.max():.4f}",
            abs(gii.max() - paper["peak_gii"]) <= GII_TOLERANCE,
            f"tolerance {GII_TOLERANCE}",
        ),
        Check(
            f"Fig. 7: GII at tau_k/f = {low['value']:g} cm",
            f"{paper['low_gii']:g}",
            f"{low['gii']:.4f}",
            abs(low["gii"] - paper["low_gii"]) <= 0.003,
            f"about {paper['low_gii']:g}: within 0.003",
        ),
    ]


def _fig8_checks(sweep: dict[str, Any], fig7: dict[str, Any] | None) -> list[Check]:
    paper = published_curves()["fig8"]
    gii = np.array([p["gii"] for p in sweep["points"]])
    best = int(np.argmax(gii))
    checks = [
        Check(
            "Fig. 8: GII range",
            f"{paper['min_gii']:g} to {paper['max_gii']:g}",
            f"{gii.min():.4f} to {gii.max():.4f}",
            abs(gii.min() - paper["min_gii"]) <= 0.03 and abs(gii.max() - paper["max_gii"]) <= 0.03,
            "each end within 0.03",
        ),
        Check(
            "Fig. 8: best at low tau_k/f",
            "best at low tau_k/f",
            f"best at {sweep['points'][best]['value']:g} cm",
            best <= len(gii) // 3,
            "the maximum in the lowest third of the sweep",
        ),
    ]
    low_value = published_curves()["fig7"]["low_value"]
    published = paper["gain_over_fig7"]
    what = f"Fig. 8 against Fig. 7 at tau_k/f = {low_value:g} cm"
    if fig7 is not None:
        gain = _point_at(sweep, low_value)["gii"] / max(_point_at(fig7, low_value)["gii"], 1e-300)
        checks.append(
            Check(
                what,
                f"up to {published:g} x",
                f"{gain:.0f} x",
                gain >= 0.85 * published,
                "at least 85 % of it",
            )
        )
    else:
        checks.append(
            Check(
                what,
                f"up to {published:g} x",
                "not run",
                True,
                "run fig7 with fig8 to compare",
                informational=True,
            )
        )
    return checks


def compile_seconds(names: Sequence[str] = ("all",), *, quick: bool = False) -> float:
    """About how many seconds :func:`reproduce` of ``names`` compiles on first use (0 when the
    disk cache holds every kernel): each kernel once, however many examples share it."""
    from ..optimizers.evaluator import pending_compiles

    chosen = set(EXAMPLES) if "all" in names else set(names)
    pending: dict[tuple[int, str], float] = {}
    for name in (n for n in EXAMPLES if n in chosen):
        example = EXAMPLES[name]
        for target in example.targets:
            problem = _load(target.name, quick, example).problem()
            for function, seconds in pending_compiles(problem):
                # The singular-value kernels serve every model of their shape; a pass is the model's
                # own (one not generated yet is the same uncached template for every model).
                shared = getattr(function, "__module__", "").startswith("isoscale.numerics")
                pending[id(function), "" if shared else problem.model.name] = seconds
    return sum(pending.values())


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
