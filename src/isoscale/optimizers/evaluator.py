"""Matrix evaluations for the optimisers: compiled when the model allows, counted always."""

from __future__ import annotations

import copy
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ..evaluation import normalized_design_matrices
from ..numerics.isotropy import SINGULAR_RTOL, GlobalIsotropy, isotropy_from_extremes, local_isotropy
from ..numerics.scaling import Relation, joint_scaling
from ..numerics.singular_values import COMPILED_MAX_SIZE, extreme_singular_values
from ..objectives import Objective, Requirement
from ..problem import DesignProblem

if TYPE_CHECKING:
    from .progress import Progress

__all__ = [
    "DesignRecord",
    "PairEvaluator",
    "Scores",
    "WorkspaceValues",
    "announce_compiling",
    "may_beat",
]

# Pairs per NumPy chunk: bounds the temporary (pairs, n, m) arrays of the fallback.
_NUMPY_CHUNK = 1 << 16
# Matrix entries per compiled block (2.4 MB): its matrices stay in cache between the two passes.
_COMPILED_BLOCK_ENTRIES = 9 << 15
# Seconds to compile the fused pass and the cell search of one model (benchmarks/bench_first_run.py,
# an idle 2-core machine): what the line before compiling and validate's estimate say.
_FUSED_COMPILE_SECONDS = 8.0
CELLS_COMPILE_SECONDS = 25.0


@dataclass(frozen=True)
class DesignRecord:
    """One design's extreme singular values at every workspace pose: its whole record.

    Attributes
    ----------
    index : int
        Its flat index in the design space.
    sigma_min, sigma_max : ndarray, shape (n_poses,)
    valid : ndarray of bool, shape (n_poses,)
    local : dict of str to ndarray, shape (n_poses,) each
        The local values of the problem's objective and requirements other than the GII
        (:mod:`isoscale.objectives`), by index name.
    """

    index: int
    sigma_min: NDArray[np.float64]
    sigma_max: NDArray[np.float64]
    valid: NDArray[np.bool_]
    local: dict[str, NDArray[np.float64]] = field(default_factory=dict)

    def isotropy(self) -> GlobalIsotropy:
        """Its GII and extremes, batch shape (1,): as :meth:`PairEvaluator.global_isotropy` gives them."""
        return isotropy_from_extremes(self.sigma_min[None], self.sigma_max[None], self.valid[None])

    def local_isotropy(self) -> NDArray[np.float64]:
        """``sigma_min / sigma_max`` at each pose, 0 where invalid (as an isotropy map draws it)."""
        return np.where(self.valid, local_isotropy(self.sigma_min, self.sigma_max), 0.0)


@dataclass(frozen=True)
class WorkspaceValues:
    """Designs' extreme singular values (and local index values) at every workspace pose, shape (k, n_poses) each."""

    sigma_min: NDArray[np.float64]
    sigma_max: NDArray[np.float64]
    valid: NDArray[np.bool_]
    local: dict[str, NDArray[np.float64]] = field(default_factory=dict)

    def row(self, k: int, index: int) -> DesignRecord:
        """Design ``k`` of the batch (flat index ``index``), copied out of it."""
        return DesignRecord(
            index,
            self.sigma_min[k].copy(),
            self.sigma_max[k].copy(),
            self.valid[k].copy(),
            {name: values[k].copy() for name, values in self.local.items()},
        )


@dataclass(frozen=True)
class Scores:
    """Designs' values of their problem's objective over the whole workspace, shape (k,) each.

    Attributes
    ----------
    value : ndarray
        The objective (the GII by default); 0 for a design unreachable or singular at a pose,
        or breaking a requirement.
    feasible : ndarray of bool
    first_pose, second_pose : ndarray of int
        The poses that bound other designs best (the GII's: where sigma_min and sigma_max occur).
    """

    value: NDArray[np.float64]
    feasible: NDArray[np.bool_]
    first_pose: NDArray[np.intp]
    second_pose: NDArray[np.intp]


class PairEvaluator:
    """Extreme singular values of a problem's normalised matrix at (design, pose) pairs.

    Uses the fused compiled pass of :mod:`._fused` when the model provides a
    compiled matrix function and the normalised matrix is at most 7 x 7;
    otherwise the model's NumPy ``design_matrix`` in chunks. Both give the same
    values to rounding; one run uses one of them throughout, so exhaustive
    search and Culling compare exactly.

    Attributes
    ----------
    evaluations : int
        Matrix evaluations made so far (one per design-pose pair).
    compiled : bool
        Whether the fused compiled pass is used.
    cached : bool
        Whether that pass is cached on disk (every kernel importable by name).
    load_seconds : float
        Seconds spent finding the compiled pass and, in :meth:`load`, loading (or compiling) it.
    fused : FusedProblem or None
        The problem's arrays for the compiled passes (:func:`._fused.fused_problem`), built once
        per evaluator: the cell search takes them too. None on the NumPy path.
    """

    def __init__(self, problem: DesignProblem, *, compiled: bool | None = None) -> None:
        start = time.perf_counter()
        self.problem = problem
        self.evaluations = 0
        model = problem.model
        n, m = len(model.task_coordinates), len(model.actuator_coordinates)
        kernel = model.compiled() if compiled is not False else None
        self.compiled = kernel is not None and max(n, m) <= COMPILED_MAX_SIZE
        self.fused: Any = None
        if compiled and not self.compiled:
            raise ValueError(f"model {model.name!r} has no compiled kernel for a {n} x {m} matrix")
        if self.compiled:
            assert kernel is not None  # self.compiled implies a kernel
            from . import _fused

            # The generated entry point binds the kernel itself; the uncached one takes it first.
            self.fused = fused = _fused.fused_problem(problem)
            layout = _fused.fused_layout(fused)
            self._kernel, self.cached = _fused.kernel_for(kernel[0], layout)
            options = np.asarray(kernel[1], dtype=np.float64)
            self._arguments: tuple[Any, ...] = (options,) if self.cached else (kernel[0], layout, options)
            self._arguments += (fused,)
            self._normalized_shape = (m, n) if model.relation is Relation.SERIAL else (n, m)
        self._poses = np.ascontiguousarray(problem.poses)
        self.objective: Objective = problem.objective
        self.requirements: tuple[Requirement, ...] = tuple(problem.requirements)
        # The indices whose local values the passes compute (the GII's bounds need none).
        indices = [self.objective] if self.objective.reduce != "gii" else []
        indices += [r.index for r in self.requirements]
        self._indices: dict[str, Objective] = {index.name: index for index in indices}
        self.load_seconds = time.perf_counter() - start

    def counting_apart(self) -> PairEvaluator:
        """This evaluator (its compiled pass, its problem's arrays) with a count of its own,
        from 0: for work counted apart from the run's, such as a block of designs."""
        other = copy.copy(self)
        other.evaluations = 0
        return other

    def kernels(self) -> list[tuple[Callable[..., Any], float]]:
        """The compiled functions the pass calls, each with about how long it takes to compile
        (seconds on an idle 2-core machine): empty for the NumPy path."""
        return _pass_functions(self._kernel, self._normalized_shape) if self.compiled else []

    def load(self) -> float:
        """Load the compiled pass from the disk cache, or compile it, before the search: one
        pair is evaluated, with the types the search uses (not counted in ``evaluations``).

        Returns the seconds it took (added to :attr:`load_seconds`)."""
        start = time.perf_counter()
        if self.compiled and self.problem.size and len(self._poses):
            rows, cols = self._normalized_shape
            out, valid = np.empty(rows * cols), np.empty(1, dtype=bool)
            first = np.zeros(1, dtype=np.int64)
            self._kernel(*self._arguments, first, first, out, valid)
            extreme_singular_values(out.reshape(1, rows, cols))
        seconds = time.perf_counter() - start
        self.load_seconds += seconds
        return seconds

    def at_poses(
        self, design_indices: NDArray[np.int64], pose_indices: NDArray[np.int64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_]]:
        """Every design at every pose.

        Parameters
        ----------
        design_indices : ndarray of int64, shape (k,)
            Flat design indices.
        pose_indices : ndarray of int64, shape (p,)
            Workspace pose indices.

        Returns
        -------
        sigma_min, sigma_max : ndarray, shape (k, p)
        valid : ndarray of bool, shape (k, p)
        """
        return self.pose_values(design_indices, pose_indices)[:3]

    def pose_values(
        self, design_indices: NDArray[np.int64], pose_indices: NDArray[np.int64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_], dict[str, NDArray[np.float64]]]:
        """:meth:`at_poses`, and the local values of the problem's objective and requirements
        other than the GII, by index name (each shape (k, p))."""
        design_indices = np.ascontiguousarray(design_indices, dtype=np.int64)
        pose_indices = np.ascontiguousarray(pose_indices, dtype=np.int64)
        shape = (design_indices.size, pose_indices.size)
        self.evaluations += design_indices.size * pose_indices.size
        if not self.compiled:
            return self._numpy_at_poses(design_indices, pose_indices)
        rows, cols = self._normalized_shape
        smin, smax = np.empty(shape), np.empty(shape)
        valid = np.empty(shape, dtype=bool)
        local = {name: np.empty(shape) for name in self._indices}
        # Blocks of designs whose matrices fit in cache between the two passes.
        step = max(1, _COMPILED_BLOCK_ENTRIES // (rows * cols) // max(pose_indices.size, 1))
        buffer = np.empty(min(step, design_indices.size) * pose_indices.size * rows * cols)
        for start in range(0, design_indices.size, step):
            block = design_indices[start : start + step]
            pairs = block.size * pose_indices.size
            out = buffer[: pairs * rows * cols]
            self._kernel(*self._arguments, block, pose_indices, out, valid[start : start + step].reshape(-1))
            matrices = out.reshape(pairs, rows, cols)
            low, high = extreme_singular_values(matrices)
            smin[start : start + step] = low.reshape(-1, pose_indices.size)
            smax[start : start + step] = high.reshape(-1, pose_indices.size)
            for name, index in self._indices.items():
                values = index.local(low, high, matrices if index.needs_matrices else None)
                local[name][start : start + step] = values.reshape(-1, pose_indices.size)
        return smin, smax, valid, local

    def bound(self, upper: NDArray[np.float64], lower: NDArray[np.float64]) -> NDArray[np.float64]:
        """The objective's upper bound of each design from its bound state (for the GII, eq. 6-8)."""
        return self.objective.bound(upper, lower, len(self._poses))

    def start_bounds(self, count: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The bound state of ``count`` designs before any pose (see :meth:`tighten`)."""
        return self.objective.start(count)

    def global_isotropy(self, design_indices: NDArray[np.int64]) -> GlobalIsotropy:
        """The GII of each design over the whole workspace, batch shape (k,)."""
        smin, smax, valid = self.at_poses(design_indices, np.arange(len(self._poses)))
        return isotropy_from_extremes(smin, smax, valid)

    def over_workspace(self, design_indices: NDArray[np.int64]) -> tuple[Scores, WorkspaceValues]:
        """The objective of each design over the whole workspace (batch shape (k,)) and the values it
        comes from, from which a design's record is kept without evaluating it again."""
        smin, smax, valid, local = self.pose_values(design_indices, np.arange(len(self._poses)))
        values = WorkspaceValues(smin, smax, valid, local)
        return self.scores(values), values

    def scores(self, values: WorkspaceValues) -> Scores:
        """The objective of designs from their values at every pose (requirements applied)."""
        smin, smax, valid, local = values.sigma_min, values.sigma_max, values.valid, values.local
        objective = self.objective
        value, feasible, first, second = objective.values(smin, smax, local.get(objective.name, smin), valid)
        met = np.ones(value.shape, dtype=bool)
        for requirement in self.requirements:
            index = requirement.index
            met &= requirement.met(index.values(smin, smax, local[index.name], valid)[0])
        return Scores(np.where(met, value, 0.0), feasible & met, first, second)

    def record_scores(self, record: DesignRecord) -> Scores:
        """:meth:`scores` of one design's record (batch shape (1,))."""
        values = WorkspaceValues(
            record.sigma_min[None],
            record.sigma_max[None],
            record.valid[None],
            {name: v[None] for name, v in record.local.items()},
        )
        return self.scores(values)

    def _numpy_at_poses(
        self, design_indices: NDArray[np.int64], pose_indices: NDArray[np.int64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_], dict[str, NDArray[np.float64]]]:
        problem = self.problem
        if design_indices.size == 0 or pose_indices.size == 0:
            shape = (design_indices.size, pose_indices.size)
            empty = {name: np.zeros(shape) for name in self._indices}
            return np.zeros(shape), np.zeros(shape), np.zeros(shape, dtype=bool), empty
        step = max(1, _NUMPY_CHUNK // pose_indices.size)
        poses = self._poses[pose_indices]
        parts = []
        for start in range(0, design_indices.size, step):
            designs, actuators = problem.designs(design_indices[start : start + step])
            matrices, valid = normalized_design_matrices(
                problem.model, designs, poses, problem.task_scaling, joint_scaling(actuators)
            )
            low, high = extreme_singular_values(matrices)
            local = {
                name: index.local(low, high, matrices if index.needs_matrices else None)
                for name, index in self._indices.items()
            }
            parts.append((low, high, valid, local))
        smin, smax, valid = (np.concatenate([part[k] for part in parts]) for k in range(3))
        local = {name: np.concatenate([part[3][name] for part in parts]) for name in self._indices}
        return smin, smax, valid, local

    def tighten(
        self,
        design_indices: NDArray[np.int64],
        pose_indices: NDArray[np.int64],
        upper_min: NDArray[np.float64],
        lower_max: NDArray[np.float64],
        best: tuple[float, int] = (-np.inf, 0),
    ) -> None:
        """Tighten the designs' bound state in place with their values at ``pose_indices``.

        ``design_indices`` (shape (k,)) are flat design indices, ``pose_indices`` (shape (p,))
        workspace pose indices, each applied once per design. For the GII the state is eq. 6-7's:
        ``upper_min`` (shape (k,)) is lowered to the smallest sigma_min seen and ``lower_max``
        raised to the largest sigma_max; for another objective it is that objective's
        (:meth:`.objective.Objective.update`). A design found infeasible (invalid or singular at a
        pose, or breaking a ``>=`` requirement on a least-value index there) gets the state of
        bound 0. A design stops early once its bound cannot beat ``best`` = (value, index)
        (eq. 8, ties to the lower index). Designs already proved infeasible are skipped.
        """
        objective, n_poses = self.objective, len(self._poses)
        live = np.flatnonzero(~objective.dead(upper_min))
        for pose in np.asarray(pose_indices, dtype=np.int64).ravel():
            if live.size == 0:
                break
            smins, smaxs, valids, locals_ = self.pose_values(design_indices[live], np.array([pose]))
            smin, smax, valid = smins[:, 0], smaxs[:, 0], valids[:, 0]
            infeasible = ~valid | (smin <= SINGULAR_RTOL * smax)
            for requirement in self.requirements:
                if requirement.index.reduce == "min":  # the least value can only fall
                    infeasible |= requirement.broken_early(locals_[requirement.index.name][:, 0])
            local = locals_[objective.name][:, 0] if objective.name in locals_ else smin
            upper, lower = objective.update(
                upper_min[live], lower_max[live], smin, smax, local, infeasible, n_poses
            )
            upper_min[live], lower_max[live] = upper, lower
            bound = objective.bound(upper, lower, n_poses)
            live = live[~infeasible & may_beat(design_indices[live], bound, best)]


def _pass_functions(
    entry: Callable[..., Any], shape: tuple[int, int]
) -> list[tuple[Callable[..., Any], float]]:
    """The fused ``entry`` and the singular-value kernel of ``shape``, with their compile seconds."""
    from ..numerics.singular_values import compiled_kernel

    return [(entry, _FUSED_COMPILE_SECONDS), compiled_kernel(*shape)]


def compile_seconds(problem: DesignProblem, *, cells: bool = False) -> float:
    """About how many seconds a run on ``problem`` compiles before it starts (with ``cells``,
    cell culling's search too): 0 when every kernel it calls is in the disk cache.

    Writes nothing: an entry point not generated yet counts as not compiled."""
    return sum(seconds for _, seconds in pending_compiles(problem, cells=cells))


def pending_compiles(
    problem: DesignProblem, *, cells: bool = False
) -> list[tuple[Callable[..., Any], float]]:
    """The compiled functions a run on ``problem`` will compile first, with their compile seconds
    (see :func:`compile_seconds`)."""
    model = problem.model
    n, m = len(model.task_coordinates), len(model.actuator_coordinates)
    kernel = model.compiled()
    if kernel is None or max(n, m) > COMPILED_MAX_SIZE:
        return []
    from . import _cell_search, _fused

    layout = _fused.fused_layout(_fused.fused_problem(problem))
    shape = (m, n) if model.relation is Relation.SERIAL else (n, m)
    kernels = _pass_functions(_fused.kernel_for(kernel[0], layout, create=False)[0], shape)
    enclosure = model.design_enclosure() if cells else None
    if enclosure is not None:
        search = _fused.entry_for(_cell_search.CELL_SEARCH, kernel[0], enclosure, create=False)[0]
        kernels.append((search, CELLS_COMPILE_SECONDS))
    return [(function, seconds) for function, seconds in kernels if not _fused.is_compiled(function)]


def announce_compiling(
    display: Progress, model_name: str, kernels: Sequence[tuple[Callable[..., Any], float]]
) -> None:
    """Say on ``display``, before anything compiles, that the kernels of a run will compile
    (those of ``kernels``, (compiled function, seconds to compile), not in the disk cache)."""
    from ._fused import is_compiled

    seconds = sum(estimate for function, estimate in kernels if not is_compiled(function))
    if seconds > 0:
        display.note(
            f"compiling the {model_name} kernels on first use, about {seconds:.0f} s; cached afterwards"
        )


def may_beat(
    design_indices: NDArray[np.int64], ratio: NDArray[np.float64], best: tuple[float, int]
) -> NDArray[np.bool_]:
    """Which designs may still beat ``best = (GII, index)``: a greater bound, or an equal
    bound and a lower flat index (ties go to the lowest index, as in exhaustive search)."""
    gii, index = best
    return (ratio > gii) | ((ratio == gii) & (design_indices < index))
