"""Exact Pareto fronts of the GII against a cost: what a better design costs.

The front of a gridded design space against a cost expression (``"l1 + l2 + l3"``, parsed as
constraints are, never run as code) is every design that no other design beats on both: no design
is as cheap and at least as good with one of the two strictly better. Ties: of designs of equal
cost (within :data:`~isoscale.constraints.RELATIVE_TOLERANCE` of their magnitude) the front keeps
the best, the lowest flat index among equals; a design no better than a cheaper one is not on it.

It is found without evaluating every design, as Culling finds the optimum (eq. 6-8): designs are
visited in order of cost, the best GII of the cheaper designs is the incumbent, and a design whose
GII bound (from the poses evaluated so far) cannot beat it is dominated and culled; only a design
that may beat it is evaluated over the whole workspace. The extreme poses of each new front design
are the probe poses of the designs after it.
"""

from __future__ import annotations

import copy
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..constraints import RELATIVE_TOLERANCE, Expression
from ..objectives import objective_for
from ..problem import DesignProblem
from .evaluator import PairEvaluator

__all__ = ["MAX_PARETO_DESIGNS", "ParetoPoint", "ParetoResult", "pareto"]

#: Costs of every design are held in memory (8 bytes each, and their order): at most this many.
MAX_PARETO_DESIGNS = 50_000_000
# At most this many probe poses: the extreme poses of the front designs found so far.
_MAX_PROBES = 8
# Designs bounded at the probe poses at a time (whole cost levels).
_CHUNK = 1 << 14


@dataclass(frozen=True)
class ParetoPoint:
    """One design of the front.

    Attributes
    ----------
    index : int
        Its flat index in the design space.
    params : dict of str to float
        The design by parameter name (design-space axes, then fixed values).
    cost : float
        The cost expression's value (with ``versus``: the second index's value).
    value : float
        Its value of the problem's objective over the workspace (the GII, eq. 4, by default).
    """

    index: int
    params: dict[str, float]
    cost: float
    value: float

    def as_dict(self) -> dict[str, Any]:
        return {"index": self.index, "params": self.params, "cost": self.cost, "value": self.value}


@dataclass
class ParetoResult:
    """The exact front of the objective (the GII by default) against a cost, cheapest first.

    Attributes
    ----------
    front : list of ParetoPoint
        Increasing in cost and in value.
    cost : str
        The cost expression.
    objective : str
        What the front maximises: the problem's objective.
    versus : str or None
        The second index maximised instead of a cost (each point's ``cost`` is then its value:
        the front runs up the second index, down the objective); None for a cost expression.
    nfev : int
        Matrix evaluations (design-pose pairs) made.
    brute_force_evaluations : int
        What evaluating every design would cost.
    candidates : int
        Designs evaluated over the whole workspace.
    n_designs : int
        Designs of the space; ``excluded`` of them broke a constraint or had no finite cost.
    seconds : float
    """

    front: list[ParetoPoint]
    cost: str
    objective: str
    nfev: int
    brute_force_evaluations: int
    candidates: int
    n_designs: int
    excluded: int
    seconds: float
    message: str = field(default="")
    versus: str | None = None

    @property
    def success(self) -> bool:
        """Whether the front has a design (a feasible one exists)."""
        return bool(self.front)

    def as_dict(self) -> dict[str, Any]:
        """The plain values a JSON result holds."""
        return {
            "cost": self.cost,
            "objective": self.objective,
            "versus": self.versus,
            "front": [point.as_dict() for point in self.front],
            "success": self.success,
            "message": self.message,
            "nfev": self.nfev,
            "brute_force_evaluations": self.brute_force_evaluations,
            "candidates": self.candidates,
            "n_designs": self.n_designs,
            "excluded": self.excluded,
            "seconds": self.seconds,
        }


def design_costs(problem: DesignProblem, cost: Expression, indices: NDArray[np.int64]) -> NDArray[np.float64]:
    """The cost of the designs at flat ``indices`` (design-space axes and fixed values by name)."""
    return np.broadcast_to(cost(problem.named_values(indices)), indices.shape).astype(np.float64)


def _negated_index(
    problem: DesignProblem, name: str, allowed: NDArray[np.bool_], compiled: bool | None
) -> tuple[NDArray[np.float64], int]:
    """Minus each design's value of index ``name`` (inf where it is 0, or the design is not
    ``allowed``: on no front), rated over the whole workspace, and the matrix evaluations it took."""
    other = copy.copy(problem)
    model = problem.model
    other.objective = objective_for(
        name, model.relation, len(model.task_coordinates), len(model.actuator_coordinates)
    )
    evaluator = PairEvaluator(other, compiled=compiled)
    values = np.zeros(allowed.size)
    for start in range(0, allowed.size, _CHUNK):
        rated = np.flatnonzero(allowed[start : start + _CHUNK]) + start
        if rated.size:
            values[rated] = evaluator.over_workspace(rated)[0].value
    return np.where(values > 0, -values, np.inf), evaluator.evaluations


def _levels(costs: NDArray[np.float64]) -> NDArray[np.int64]:
    """Start positions of the runs of equal cost in sorted ``costs`` (equal within the tolerance of
    constraints, so that a cost gives the same levels in metres or millimetres), and the end."""
    gaps = np.diff(costs) > RELATIVE_TOLERANCE * np.maximum(np.abs(costs[1:]), np.abs(costs[:-1]))
    return np.concatenate([[0], np.flatnonzero(gaps) + 1, [costs.size]]).astype(np.int64)


def pareto(
    problem: DesignProblem,
    cost: str | Expression | None = None,
    *,
    versus: str | None = None,
    compiled: bool | None = None,
) -> ParetoResult:
    """The exact Pareto front of ``problem``'s designs: the greatest objective (GII) at each cost.

    Parameters
    ----------
    problem : DesignProblem
    cost : str or Expression, optional
        An expression of the design-space axes and fixed parameters, e.g. ``"l1 + l2 + l3"``
        (the parameters' units are the study's), minimised.
    versus : str, optional
        Instead of a cost, a second index (a name of :mod:`isoscale.numerics.indices`, or
        ``"gii"``), maximised with the objective. It has no cheap exact value to order the designs
        by, so every allowed design is rated for it first (one exhaustive pass); the front of the
        objective against it is then found as against a cost (its negative).
    compiled : bool or None
        Force or forbid the compiled evaluation pass (None: when available).

    Returns
    -------
    ParetoResult
        Its front equals that of evaluating every design, design by design.
    """
    start = time.perf_counter()
    if (cost is None) == (versus is None):
        raise ValueError("a Pareto front needs a cost expression or a second index (versus), one of them")
    if problem.size > MAX_PARETO_DESIGNS:
        raise ValueError(
            f"a Pareto front holds every design's cost in memory: at most {MAX_PARETO_DESIGNS:,} designs, "
            f"got {problem.size:,}"
        )
    indices = np.arange(problem.size, dtype=np.int64)
    allowed = problem.satisfies_constraints(indices)
    first_pass = 0
    if versus is not None:
        costs, first_pass = _negated_index(problem, versus, allowed, compiled)
        label = f"{versus} (maximised)"
    else:
        assert cost is not None  # (checked above: one of the two)
        names = [*problem.design_space.names, *problem.fixed]
        expression = cost if isinstance(cost, Expression) else Expression(cost, names, what="cost")
        costs = design_costs(problem, expression, indices)
        label = expression.text
    allowed &= np.isfinite(costs)
    indices, costs = indices[allowed], costs[allowed]
    order = np.lexsort((indices, costs))
    indices, costs = indices[order], costs[order]
    levels = _levels(costs) if costs.size else np.zeros(1, dtype=np.int64)

    evaluator = PairEvaluator(problem, compiled=compiled)
    evaluator.load()
    front: list[ParetoPoint] = []
    best = 0.0  # an infeasible design (GII 0) is on no front
    probes: list[int] = []
    candidates = 0
    level = 0
    while level < len(levels) - 1:
        # A chunk of whole cost levels, bounded at the probe poses against the incumbent.
        last = int(np.searchsorted(levels, levels[level] + _CHUNK, side="right")) - 1
        last = max(last, level + 1)
        chunk = indices[levels[level] : levels[last]]
        upper, lower = evaluator.start_bounds(chunk.size)
        evaluator.tighten(chunk, np.array(probes, dtype=np.int64), upper, lower, (best, -1))
        for k in range(level, last):
            lo, hi = levels[k] - levels[level], levels[k + 1] - levels[level]
            maybe = np.flatnonzero(evaluator.bound(upper[lo:hi], lower[lo:hi]) > best) + lo
            if maybe.size == 0:
                continue
            scores, _ = evaluator.over_workspace(chunk[maybe])
            candidates += maybe.size
            gii = scores.value
            tied = np.flatnonzero(gii == gii.max())
            top = int(tied[np.argmin(chunk[maybe[tied]])])  # equals: the lowest flat index
            if not gii[top] > best:
                continue
            best = float(gii[top])
            index = int(chunk[maybe[top]])
            cost_value = float(costs[levels[level] + maybe[top]])
            cost_value = -cost_value if versus is not None else cost_value
            front.append(ParetoPoint(index, problem.params(index), cost_value, best))
            new = [int(scores.first_pose[top]), int(scores.second_pose[top])]
            new = [p for p in dict.fromkeys(new) if p not in probes]
            if new:  # the rest of the chunk is bounded at them too
                probes = (new + probes)[:_MAX_PROBES]
                rest = slice(hi, chunk.size)
                evaluator.tighten(
                    chunk[rest], np.array(new, dtype=np.int64), upper[rest], lower[rest], (best, -1)
                )
        level = last
    excluded = problem.size - int(indices.size)
    against = f"{versus} (both maximised)" if versus is not None else f"cost {label!r}"
    message = (
        f"{len(front)} designs on the front of {problem.objective.name} against {against}"
        if front
        else f"no feasible design: every allowed design has {problem.objective.name} 0"
    )
    if versus is not None:  # (found from the second index's greatest value down)
        front.reverse()
    return ParetoResult(
        front=front,
        cost=label,
        objective=problem.objective.name,
        versus=versus,
        nfev=evaluator.evaluations + first_pass,
        brute_force_evaluations=problem.brute_force_evaluations,
        candidates=candidates,
        n_designs=problem.size,
        excluded=excluded,
        seconds=time.perf_counter() - start,
        message=message,
    )
