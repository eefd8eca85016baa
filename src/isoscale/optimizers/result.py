"""The result of an optimisation, in the manner of SciPy's ``OptimizeResult``."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ..evaluation import RatedDesign
from ..formatting import format_values
from ..numerics.isotropy import STATUS_MESSAGES, UNREACHABLE
from ..sizing import ActuatorSizing, actuator_sizing
from .infeasible import InfeasibleDesigns, infeasible_designs

if TYPE_CHECKING:
    from ..numerics.isotropy import GlobalIsotropy
    from ..problem import DesignProblem

__all__ = [
    "ONE_DESIGN",
    "OptimizeResult",
    "best_design_result",
    "no_allowed_design_result",
    "one_design_result",
    "stopped_by_callback",
]

#: The ``method`` of a result whose design space is one design: rated, not searched.
ONE_DESIGN = "one design"


@dataclass
class OptimizeResult:
    """The best design of a gridded design space and how it was found.

    Attributes
    ----------
    best : RatedDesign
        The best design (design-space parameters, then fixed ones), its GII
        (eq. 4, the maximum over the design space, eq. 5), extreme singular
        values and their poses.
    index : int
        Its flat index in the design space; ties in GII go to the lowest index.
    success : bool
        False when no design is feasible (every GII is 0).
    message : str
    nfev : int
        Matrix evaluations (design-pose pairs) made.
    brute_force_evaluations : int
        |P| x |W|, what exhaustive search of the unconstrained space costs.
    nit : int
        Iterations: Culling's rounds of candidate evaluation after the first
        pass; for exhaustive search, the blocks of designs evaluated.
    n_designs, n_poses : int
        |P| and |W|.
    candidates : int
        Designs evaluated over the whole workspace.
    survivors : list of int
        Designs left after each iteration (the first entry after the first pass).
    seconds : float
        Wall time: ``load_seconds`` and the search's seconds.
    load_seconds : float
        Of ``seconds``, the time spent loading the compiled kernels from the disk cache (or
        compiling them, on first use) before the search.
    method : str
    infeasible : InfeasibleDesigns or None
        When no design is feasible: the designs counted by reason.
    on_boundary : list of str
        Design-space parameters whose best value is the first or last of its
        axis: the optimum may lie beyond the range searched.
    blocks : int
        Blocks the design grid was culled in (0: in one piece).
    resumed : int
        Blocks taken from a checkpoint instead of computed (0 for a fresh run).
    interval_evaluations : int
        Enclosures of a cell of designs at one pose (cell culling; 0 for the other methods).
        ``nfev`` counts point evaluations only.
    local_isotropy : ndarray of shape (n_poses,), or None
        The best design's ``sigma_min / sigma_max`` at each workspace pose (0 where invalid),
        kept from the run that found it (for an isotropy map; not in :meth:`to_dict`); None
        when the run did not hold it.
    objective : str
        What was maximised: ``"gii"`` or another index (:mod:`isoscale.objectives`).
    value : float or None
        The best design's value of the objective (None: the GII, ``best.gii``).
    sizing : ActuatorSizing or None
        What the best design's actuators deliver of the task (:mod:`isoscale.sizing`): its
        capability and the actuator maxima that just do the task; None when infeasible.
    """

    best: RatedDesign
    index: int
    success: bool
    message: str
    nfev: int
    brute_force_evaluations: int
    nit: int
    n_designs: int
    n_poses: int
    candidates: int
    survivors: list[int] = field(default_factory=list)
    seconds: float = 0.0
    load_seconds: float = 0.0
    method: str = ""
    infeasible: InfeasibleDesigns | None = None
    on_boundary: list[str] = field(default_factory=list)
    blocks: int = 0
    resumed: int = 0
    interval_evaluations: int = 0
    local_isotropy: NDArray[np.float64] | None = field(default=None, repr=False, compare=False)
    objective: str = "gii"
    value: float | None = None
    sizing: ActuatorSizing | None = field(default=None, repr=False, compare=False)

    @property
    def x(self) -> dict[str, float]:
        """The best design by parameter name."""
        return self.best.params

    @property
    def fun(self) -> float:
        """Its value of the objective: the GII unless another was asked for."""
        return self.best.gii if self.value is None else self.value

    @property
    def search_seconds(self) -> float:
        """``seconds`` without ``load_seconds``: the search itself."""
        return max(self.seconds - self.load_seconds, 0.0)

    @property
    def evaluation_fraction(self) -> float:
        """``nfev / brute_force_evaluations``."""
        return self.nfev / self.brute_force_evaluations

    def stats(self) -> dict[str, Any]:
        """How the optimum was found (the ``stats`` of result files)."""
        return {
            "method": self.method,
            "designs": self.n_designs,
            "poses": self.n_poses,
            "evaluations": self.nfev,
            "interval_evaluations": self.interval_evaluations,
            "brute_force_evaluations": self.brute_force_evaluations,
            "evaluation_fraction": self.evaluation_fraction,
            "iterations": self.nit,
            "candidates": self.candidates,
            "survivors": list(self.survivors),
            "seconds": self.seconds,
            "load_seconds": self.load_seconds,
            "search_seconds": self.search_seconds,
            "infeasible": self.infeasible.to_dict() if self.infeasible is not None else None,
            "blocks": self.blocks,
            "resumed": self.resumed,
        }

    def to_dict(self) -> dict[str, Any]:
        """``{"success": ..., "best": ..., "stats": ...}``, the keys of result files.

        The top-level ``success`` (as ``best.success``) is true when an optimum was found.
        """
        best = self.best.to_dict() | {
            "index": self.index,
            "success": self.success,
            "message": self.message,
            "on_boundary": list(self.on_boundary),
            "objective": self.objective,
            "objective_value": self.fun,
        }
        if self.sizing is not None:
            best |= self.sizing.as_dict()
        return {"success": self.success, "best": best, "stats": self.stats()}

    def __str__(self) -> str:
        design = format_values(self.x, "g")
        return (
            f"{self.method}: {self.objective} {self.fun:.4f} at {design}\n"
            f"  {self.nfev:,} matrix evaluations of {self.brute_force_evaluations:,} "
            f"({100 * self.evaluation_fraction:.3f} %), {self.nit} iterations, "
            f"{self.seconds:.2f} s; {self.message}"
        )


def no_allowed_design_result(problem: DesignProblem, **stats: Any) -> OptimizeResult:
    """The result when no design of ``problem`` satisfies its constraints: nothing was evaluated."""
    infeasible = InfeasibleDesigns(problem.size, 0, 0, 0)
    message = f"no feasible design: no design satisfies the constraints ({infeasible})"
    return OptimizeResult(
        best=RatedDesign({}, 0.0, 0.0, 0.0, {}, message),
        index=-1,
        success=False,
        message=message,
        brute_force_evaluations=problem.brute_force_evaluations,
        n_designs=problem.size,
        n_poses=problem.workspace.size,
        infeasible=infeasible,
        **stats,
    )


def one_design_result(
    problem: DesignProblem,
    rated: RatedDesign,
    seconds: float,
    local_isotropy: NDArray[np.float64] | None = None,
) -> OptimizeResult:
    """The result of a ``problem`` of one design (``problem.size == 1``), rated over its workspace.

    ``rated`` is that design's record (its ``params`` as :meth:`DesignProblem.params`), with its
    ``local_isotropy`` at each pose if known; nothing was searched, so the counts are those of
    one design and ``method`` is :data:`ONE_DESIGN`.
    """
    value = rated.gii
    if problem.objective.name != "gii" or problem.requirements:
        from .evaluator import PairEvaluator  # (the NumPy path: one design compiles nothing)

        value = float(PairEvaluator(problem, compiled=False).over_workspace(np.array([0]))[0].value[0])
    feasible = value > 0
    unreachable = rated.status == STATUS_MESSAGES[UNREACHABLE]
    singular = rated.gii == 0 and not unreachable
    requirement = rated.gii > 0 and not feasible
    infeasible = (
        None if feasible else InfeasibleDesigns(0, int(unreachable), int(singular), 0, int(requirement))
    )
    return OptimizeResult(
        best=rated,
        index=0,
        success=feasible,
        message="the one design rated" if feasible else f"no feasible design: {infeasible}",
        nfev=problem.workspace.size,
        brute_force_evaluations=problem.brute_force_evaluations,
        nit=0,
        n_designs=1,
        n_poses=problem.workspace.size,
        candidates=1,
        survivors=[1 if feasible else 0],
        seconds=seconds,
        method=ONE_DESIGN,
        infeasible=infeasible,
        local_isotropy=local_isotropy,
        objective=problem.objective.name,
        value=None if problem.objective.name == "gii" else value,
        sizing=actuator_sizing(problem, 0) if feasible else None,
    )


def stopped_by_callback(result: OptimizeResult) -> OptimizeResult:
    """``result`` (the best design found so far) marked as not an optimum: the callback stopped the run."""
    result.success = False
    result.message = f"stopped by the callback after {result.nit} iterations: the best design found so far"
    return result


def on_boundary(problem: DesignProblem, index: int) -> list[str]:
    """The design-space axes (of more than one value) on whose first or last value design ``index`` lies.

    An end the parameter cannot go beyond (its :attr:`~isoscale.models.Coordinate.minimum` or
    ``maximum``, such as a spread of 0) does not count: no wider range could hold a better design.
    """
    position = np.unravel_index(index, problem.design_space.shape)
    limits = {c.name: (c.minimum, c.maximum) for c in problem.model.design_parameters}
    names = []
    for axis, k in zip(problem.design_space.axes, position, strict=True):
        if len(axis) == 1 or k not in (0, len(axis) - 1):
            continue
        low, high = limits.get(axis.name, (None, None))
        value = axis.values[k]
        if not ((low is not None and value <= low) or (high is not None and value >= high)):
            names.append(axis.name)
    return names


def best_design_result(
    problem: DesignProblem,
    isotropy: GlobalIsotropy,
    index: int,
    *,
    value: float | None = None,
    analyse_infeasible: bool = True,
    local_isotropy: NDArray[np.float64] | None = None,
    **stats: Any,
) -> OptimizeResult:
    """An :class:`OptimizeResult` for design ``index`` of ``problem``.

    ``isotropy`` is the :class:`~isoscale.numerics.isotropy.GlobalIsotropy` of
    that one design (batch shape (1,)), ``value`` its value of the problem's objective (default:
    its GII), ``local_isotropy`` its GII's local values at each pose if known; ``stats`` fill the
    counting fields.
    When that design is infeasible and ``analyse_infeasible`` (the search was
    complete, so no design is feasible), the designs are counted by reason.
    """
    best = RatedDesign(
        problem.params(index), **RatedDesign.fields_from(isotropy, problem.poses, problem.model.pose_names)
    )
    value = best.gii if value is None else value
    feasible = value > 0
    infeasible = infeasible_designs(problem) if not feasible and analyse_infeasible else None
    if feasible:
        message = "optimum found"
    else:
        message = (
            f"no feasible design: {infeasible}" if infeasible is not None else "no feasible design found"
        )
    return OptimizeResult(
        best=best,
        index=int(index),
        success=feasible,
        message=message,
        infeasible=infeasible,
        on_boundary=on_boundary(problem, index) if feasible else [],
        objective=problem.objective.name,
        value=None if problem.objective.name == "gii" else value,
        sizing=actuator_sizing(problem, int(index)) if feasible else None,
        brute_force_evaluations=problem.brute_force_evaluations,
        n_designs=problem.size,
        n_poses=problem.workspace.size,
        local_isotropy=local_isotropy,
        **stats,
    )
