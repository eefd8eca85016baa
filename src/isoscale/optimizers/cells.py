"""Cell culling: Culling that prunes whole boxes of designs with certified bounds.

Per-design Culling evaluates every design at least once. Cell culling starts as Culling does
(the coarse pre-pass gives the incumbent and the probe poses), then searches the design grid
depth first in cells, boxes of neighbouring designs: at a few poses the model encloses its
matrix over the whole cell (:meth:`~isoscale.Model.design_enclosure`), and singular-vector bounds
of the normalised enclosure bound every design's GII from above (see :mod:`isoscale.numerics._cell_bounds`), and
as well its worst isotropy and its capability (see :mod:`._cell_search`). A cell whose bound of the
objective is below the incumbent's value, or whose bound of an index with a ``>=`` requirement is
below the requirement, is pruned with all its designs; others are halved.
One-design cells are evaluated at a few poses, as Culling's first pass does (2 x 2 and 3 x 3
matrices without constraints; otherwise they go on as they are); the designs left go to ordinary
Culling against the incumbent. The bounds hold for the exact real functions (interval
arithmetic rounded outward, and a relative margin of 1e-10 for the point evaluators' rounding),
so the answer is exhaustive search's: the same design and value, ties to the lowest flat index.

Cells bound the minimum indices only (the GII, ``worst_isotropy``, ``capability``): their bound over
a cell comes from a few poses, and a minimum is at most its value at any one of them. A mean
over the poses (``gci``) is bounded only by bounding every pose of the workspace, which costs a
cell more than its designs' Culling; a product of singular values (``manipulability``,
``manipulability_root``) needs an upper bound of every singular value, which the cells' bounds
(of the least and the greatest) do not give; a user's index is a function the search cannot
bound. Those objectives, and requirements other than ``>=`` on a minimum index, run as Culling.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..constraints import RELATIVE_TOLERANCE
from ..models.base import Model
from ..numerics.indices import ACTUATORS_TO_TASK
from ..numerics.scaling import Relation
from ..problem import DesignProblem
from .base import Callback, Stopped, check_problem, refuse_culling_options
from .blocks import BlockOptions, BlockRun, Blocks, CheckpointRun, _evaluator, by_blocks
from .culling import Culling
from .engine import CullingEngine, NoAllowedDesign, Rounds, RunState, run_result
from .evaluator import CELLS_COMPILE_SECONDS, DesignRecord, PairEvaluator, announce_compiling
from .progress import Progress, percent
from .result import OptimizeResult, no_allowed_design_result

__all__ = [
    "CELL_BLOCK_SIZE",
    "CellBlocks",
    "CellCulling",
    "cell_block",
    "cell_culling",
    "has_design_enclosure",
]

#: Designs per block of cell culling unless told otherwise (a block is a root cell of about this
#: many designs): cells decide most designs without evaluating them, so a block holds more than
#: Culling's (:data:`~isoscale.optimizers.blocks.DEFAULT_BLOCK_SIZE`) for as little work (Fig. 5a,
#: 11.5 million designs: 4 blocks, about 0.1 s each on two cores).
CELL_BLOCK_SIZE = 1 << 22

# A cell is pruned when its bound is below the incumbent's value (or a requirement) times this:
# the evaluators' singular values carry relative errors far below it.
_MARGIN = 1 - 1e-10
# Survivors kept per root cell by the compiled search (beyond: the root's designs all go to Culling).
_CAPACITY = 1 << 14
# Root cells per thread: the depth-first searches of very different cost balance out.
_ROOTS_PER_THREAD = 64
# The count of survivors of a root not searched yet (the search writes each root's when done).
_PENDING = -2


def normalized_shape(problem: DesignProblem) -> tuple[int, int]:
    """The shape of ``problem``'s normalised matrix (eq. 10, 29, 27)."""
    n, m = len(problem.model.task_coordinates), len(problem.model.actuator_coordinates)
    return (m, n) if problem.model.relation is Relation.SERIAL else (n, m)


def has_design_enclosure(problem: DesignProblem) -> bool:
    """Whether cell culling can bound ``problem``'s designs in cells (else it is plain Culling):
    the model has a compiled matrix and a design enclosure, its normalised matrix at most 7 x 7."""
    model = problem.model
    if type(model).design_enclosure is Model.design_enclosure or model.compiled() is None:
        return False
    return model.design_enclosure() is not None and max(normalized_shape(problem)) <= 7


#: The objectives cells bound (the search's ``mode``): the minimum indices.
CELL_MODES = {"gii": 0, "worst_isotropy": 1, "capability": 2}
_BOUNDED = ", ".join(CELL_MODES)


def cells_refusal(problem: DesignProblem) -> str | None:
    """Why cell culling runs as plain Culling on ``problem`` (None: it runs as cells).

    The cells bound the minimum indices (:data:`CELL_MODES`): a minimum over the workspace is
    at most its bound at any one pose. A mean over the poses (``gci``) needs every pose's
    bound, and a product of singular values (``manipulability``) an upper bound of every
    singular value, which the cells' bounds (of the least and the greatest) do not give; a
    user's index cannot be bounded at all. Those objectives, and requirements other than
    ``>=`` on a minimum index (a ``<=`` needs a lower bound), are Culling's, which is exact
    for every index."""
    if not has_design_enclosure(problem):
        # (A serial chain has one in joint space only: task-space poses go through its inverse kinematics.)
        where = " at task-space poses" if getattr(problem.model, "task_space", False) else ""
        return f"model {problem.model.name!r} has no design enclosure for cells{where}"
    if problem.objective.name not in CELL_MODES:
        return f"cells bound minimum indices ({_BOUNDED}), not {problem.objective.name!r}"
    for requirement in problem.requirements:
        if requirement.index.name not in CELL_MODES:
            return f"cells bound minimum indices ({_BOUNDED}), not the requirement {requirement.text!r}"
        if requirement.operator != ">=":
            return f"cells bound indices from above, not the requirement {requirement.text!r}"
    return None


def capability_kind(problem: DesignProblem) -> int:
    """How the cell search bounds the capability (see :mod:`._cell_search`): 0 by the least
    singular value's upper bound (actuators to task), 1 by one over the greatest's lower bound
    (task to actuators), 2 by 0 (fewer actuators than task coordinates: the capability is 0)."""
    model = problem.model
    if model.relation not in ACTUATORS_TO_TASK:
        return 1
    return 0 if len(model.actuator_coordinates) >= len(model.task_coordinates) else 2


def required_thresholds(problem: DesignProblem) -> NDArray[np.float64]:
    """The thresholds the cell search prunes ``>=`` requirements with (GII, worst_isotropy,
    capability; -inf: none), each lowered by its tolerance (as
    :meth:`~isoscale.objectives.Requirement.broken_early`) and by the margin."""
    required = np.full(len(CELL_MODES), -np.inf)
    for requirement in problem.requirements:
        if requirement.operator == ">=" and requirement.index.name in CELL_MODES:
            threshold = requirement.threshold - RELATIVE_TOLERANCE * abs(requirement.threshold)
            mode = CELL_MODES[requirement.index.name]
            required[mode] = max(required[mode], threshold * _MARGIN if threshold > 0 else threshold)
    return required


class CellCulling:
    """Cell culling: Culling that prunes boxes of designs (exact, multithreaded).

    Parameters
    ----------
    problem : DesignProblem
        A model without a design enclosure is solved by per-design :class:`Culling`
        (said in ``method``).
    cell_poses : int
        Poses a cell is bounded at beyond its parent's two extreme poses (default 4).
    leaf_poses : int
        Poses a one-design cell is evaluated at before it goes to Culling (default 8).
    prepass, max_candidates, chunk_size, progress, callback
        As for :class:`Culling`; the progress display shows the fraction of the design space
        decided as the cells are searched, then as Culling decides the designs they leave.
    client, checkpoint, block_size, checkpoint_interval
        As for :class:`Culling`: the design grid is cut into root cells of about ``block_size``
        designs (default :data:`CELL_BLOCK_SIZE`), the blocks, each cell-searched then culled
        against the incumbent of its start (:class:`CellBlocks`), on the cluster or recorded in
        the checkpoint (a checkpoint of Culling is refused, and a Culling run refuses one of cells).
        The answer is the single-process one.
    **culling_options
        Options of per-design Culling only (``paper``, ``compiled``): taken at their defaults,
        which ask for nothing; any other value is a ValueError.
    """

    def __init__(
        self,
        problem: DesignProblem,
        *,
        cell_poses: int = 4,
        leaf_poses: int = 8,
        prepass: bool = True,
        max_candidates: int = 16,
        chunk_size: int = 1 << 20,
        progress: bool | Progress = False,
        callback: Callback | None = None,
        client: Any = None,
        checkpoint: str | Path | CheckpointRun | None = None,
        block_size: int | None = None,
        checkpoint_interval: float = 2.0,
        **culling_options: Any,
    ) -> None:
        for name, value in (("cell_poses", cell_poses), ("leaf_poses", leaf_poses)):
            if isinstance(value, bool) or int(value) < 1:
                raise ValueError(f"{name} must be a positive number of poses, got {value!r}")
        refuse_culling_options("cells", culling_options)
        self.problem = check_problem(problem)
        self.rounds = Rounds.checked(max_candidates, chunk_size)
        self.prepass = prepass
        self.cell_poses = int(cell_poses)
        self.leaf_poses = int(leaf_poses)
        self.progress = progress
        self.callback = callback
        # (the block runner's options, checked by it)
        self.blocks = BlockOptions(client, checkpoint, block_size, checkpoint_interval)

    def solve(self) -> OptimizeResult:
        """Run to the end (or until the callback stops it) and return the optimum."""
        problem = self.problem
        why = cells_refusal(problem)
        if why is not None:
            result = Culling(
                problem,
                prepass=self.prepass,
                max_candidates=self.rounds.max_candidates,
                chunk_size=self.rounds.chunk_size,
                progress=self.progress,
                callback=self.callback,
                client=self.blocks.client,
                checkpoint=self.blocks.checkpoint,
                block_size=self.blocks.block_size,
                checkpoint_interval=self.blocks.checkpoint_interval,
            ).solve()
            result.method = f"{result.method} ({why})"
            return result
        started = time.perf_counter()
        evaluator = PairEvaluator(problem, compiled=True)
        display = Progress.of(self.progress)
        engine = CullingEngine(
            problem, evaluator, self.rounds, prepass=self.prepass, display=display, callback=self.callback
        )
        state = RunState()
        stopped, method = False, "cells"
        try:
            loading = time.perf_counter()
            search, _ = self._entry()
            kernels = [*evaluator.kernels(), (search, CELLS_COMPILE_SECONDS)]
            announce_compiling(display, problem.model.name, kernels)
            pass_seconds = evaluator.load()
            # Load (or compile) the search with the run's types (the pass's own loading is in
            # evaluator.load_seconds).
            required = required_thresholds(problem)
            self._search([], 0.0, required, dry=True, fused=evaluator.fused)
            state.load_seconds = time.perf_counter() - loading - pass_seconds
            if self.blocks.wanted:
                kind = CellBlocks(self, self.blocks.size_or(CELL_BLOCK_SIZE), evaluator.fused)
                BlockRun(engine, self.blocks, self._checkpoint_run(), kind).run(state)
                method = "cells " + by_blocks(state.blocks)
            else:
                self._run(engine, state, required, display)
        except NoAllowedDesign:
            return no_allowed_design_result(
                problem, nfev=0, nit=0, candidates=0, seconds=time.perf_counter() - started, method=method
            )
        except Stopped:
            stopped = True
        finally:
            display.close()
        return run_result(
            problem,
            evaluator,
            state,
            started,
            stopped,
            method,
            interval_evaluations=state.interval_evaluations,
            blocks=state.blocks,
            resumed=state.resumed,
        )

    def _run(
        self, engine: CullingEngine, state: RunState, required: NDArray[np.float64], display: Progress
    ) -> None:
        """The run in one process: the start, the cell search of the whole grid, Culling of its survivors."""
        problem = self.problem
        probes = engine.start(state)
        value, incumbent = state.incumbent
        with display.stage("cells"):
            blocks, counts = self._search(
                probes, value, required, display=display, fused=engine.evaluator.fused
            )
        state.interval_evaluations, state.cell_evaluations = counts
        if value <= 0.0 and np.any(required > 0.0):
            # A design pruned by a requirement is worth 0 then, as the incumbent: if no
            # design is feasible, the answer is the lowest allowed one (ties to the lowest
            # index), which Culling must see.
            blocks = _with_design(blocks, lowest_allowed(problem, self.rounds.chunk_size), incumbent)
        left = sum(block.size for block in blocks)
        engine.cull_designs(state, blocks, probes, decided=problem.size - left)

    def _checkpoint_run(self) -> CheckpointRun | None:
        checkpoint = self.blocks.checkpoint
        if checkpoint is None or isinstance(checkpoint, CheckpointRun):
            return checkpoint
        # What shapes the blocks and their answers: a file of other settings (or of Culling) is refused.
        options = self.rounds.as_dict() | {
            "block_size": self.blocks.size_or(CELL_BLOCK_SIZE),
            "prepass": self.prepass,
            "cell_poses": self.cell_poses,
            "leaf_poses": self.leaf_poses,
        }
        return CheckpointRun.for_problem(
            checkpoint, self.problem, options, self.blocks.checkpoint_interval, method="cells"
        )

    def _entry(self) -> tuple[Any, bool]:
        """The compiled cell search for the model's functions, and whether it is cached on disk."""
        from . import _cell_search, _fused

        model = self.problem.model
        kernel, _ = model.compiled()  # type: ignore[misc]
        enclosure = model.design_enclosure()
        assert enclosure is not None  # has_design_enclosure(problem)
        return _fused.entry_for(_cell_search.CELL_SEARCH, kernel, enclosure)

    def _search(
        self,
        probes: list[int],
        value: float,
        required: NDArray[np.float64],
        trace: int = 0,
        display: Progress | None = None,
        dry: bool = False,
        fused: Any = None,
        box: tuple[NDArray[np.int64], NDArray[np.int64]] | None = None,
    ) -> tuple[list[NDArray[np.int64]], tuple[int, int]]:
        """The compiled cell search against the incumbent's objective ``value`` and the
        ``required`` thresholds (:func:`required_thresholds`): the surviving designs (in
        increasing blocks) and the (interval, point) evaluations it made. With ``trace``, the
        first ``trace`` pruned cells of each root are kept in :attr:`pruned_cells` (for tests);
        an enabled ``display`` shows the fraction of the design space decided. ``dry`` searches
        no cell: it only loads (or compiles) the search for these types. ``fused``: the
        problem's :class:`~._fused.FusedProblem` (the run evaluator's; default: built here).
        ``box``: search the cell ``[lo, hi]`` of the grid only (default: the whole grid)."""
        import numba

        from . import _fused

        problem = self.problem
        model = problem.model
        kernel, options = model.compiled()  # type: ignore[misc]
        fused = fused if fused is not None else _fused.fused_problem(problem)
        shape = np.array(normalized_shape(problem), dtype=np.int64)
        # One-design cells are evaluated in the search where the closed forms serve (2 x 2,
        # 3 x 3); larger ones go to the batch kernels of Culling, as do all where constraints
        # must be checked first.
        evaluate_leaves = not problem.constraints and max(shape) <= 3
        weights = cell_weights(problem)
        threads = numba.get_num_threads()
        roots_lo, roots_hi = root_cells(problem, weights, _ROOTS_PER_THREAD * threads, box)
        # Shuffled (the same way every run): neighbouring roots cost alike, and each thread
        # takes the next root when it is done with one.
        shuffle = np.random.default_rng(0).permutation(len(roots_lo))
        roots_lo, roots_hi = roots_lo[shuffle], roots_hi[shuffle]
        if dry:
            roots_lo, roots_hi = roots_lo[:0], roots_hi[:0]
        probed = set(probes)
        rest = [p for p in range(problem.workspace.size) if p not in probed]
        order = np.array([*probes, *rest], dtype=np.int64)
        survivors = np.empty((len(roots_lo), _CAPACITY), dtype=np.int64)
        counts = np.empty(len(roots_lo), dtype=np.int64)
        tallies = np.zeros((len(roots_lo), 4), dtype=np.int64)
        traced = np.zeros((len(roots_lo), trace, 2 * len(weights) + 1))
        search, cached = self._entry()
        functions = () if cached else (kernel, model.design_enclosure())
        display = display if display is not None else Progress(False)
        root_sizes = np.prod(roots_hi - roots_lo + 1, axis=1)
        counts[:] = _PENDING
        # The parallel loop releases the GIL: a thread shows the roots finished while it runs.
        with (
            numba.parallel_chunksize(1),
            display.polling(lambda: self._show(display, root_sizes, counts, value)),
        ):
            search(
                *functions,
                np.asarray(options, dtype=np.float64),
                fused.values, fused.offsets, fused.sizes,
                fused.parameter_axis, fused.parameter_value, fused.actuator_axis, fused.actuator_value,
                fused.relation, fused.task, fused.task_inverse, fused.raw_shape, shape, fused.poses, order,
                weights, CELL_MODES[problem.objective.name], capability_kind(problem),
                value * _MARGIN, np.asarray(required, dtype=np.float64), self.cell_poses, self.leaf_poses,
                evaluate_leaves,
                roots_lo, roots_hi, survivors, counts, tallies, traced,
            )  # fmt: skip
        if trace:
            self.pruned_cells = np.concatenate(
                [traced[k, : min(tallies[k, 3], trace)] for k in range(len(roots_lo))]
            )
        kept = [survivors[k, : counts[k]] for k in range(len(counts)) if counts[k] > 0]
        # A root whose survivors overflowed: all its designs go to Culling.
        kept += [box_designs(problem, roots_lo[k], roots_hi[k]) for k in np.flatnonzero(counts < 0)]
        designs = np.unique(np.concatenate(kept)) if kept else np.zeros(0, dtype=np.int64)
        step = self.rounds.chunk_size
        blocks = [designs[i : i + step] for i in range(0, designs.size, step)]
        return blocks, (int(tallies[:, 0].sum()), int(tallies[:, 1].sum()))

    def _show(
        self, display: Progress, sizes: NDArray[np.int64], counts: NDArray[np.int64], value: float
    ) -> None:
        """The fraction of the design space decided by the roots searched so far (of ``sizes``
        designs; ``counts`` survivors each, -1 when they overflowed: all of the root's go to
        Culling, ``_PENDING`` while the root is searched)."""
        counts = counts.copy()  # as the search writes it
        done = counts != _PENDING
        searched = int(sizes[done].sum())
        left = int(np.where(counts[done] < 0, sizes[done], counts[done]).sum())
        # The time left at the rate of the designs searched (the roots are shuffled: alike in cost).
        display.update(
            f"{percent((searched - left) / self.problem.size)} of designs decided, {left:,} survivors",
            fraction=searched / self.problem.size,
            best=value,
        )


def lowest_allowed(problem: DesignProblem, step: int) -> int:
    """The lowest flat index of a design that meets the constraints (one exists: the run has an incumbent)."""
    for block in range(0, problem.size, step):
        designs = np.arange(block, min(block + step, problem.size), dtype=np.int64)
        allowed = designs[problem.satisfies_constraints(designs)]
        if allowed.size:
            return int(allowed[0])
    raise AssertionError("no allowed design, yet an incumbent")


def _with_design(blocks: list[NDArray[np.int64]], design: int, incumbent: int) -> list[NDArray[np.int64]]:
    """``blocks`` (increasing flat indices) with ``design`` among them, unless it is the incumbent."""
    if design == incumbent or any(np.isin(design, block) for block in blocks):
        return blocks
    return [np.array([design], dtype=np.int64), *blocks]


def cell_weights(problem: DesignProblem) -> NDArray[np.float64]:
    """Per design axis, what a unit of its values weighs when choosing the axis to halve.

    Lengths per the problem's largest length, angles in radians, actuator sizes per their
    largest; parameters the model's enclosure needs single-valued are halved first.
    """
    model = problem.model
    kinds = {c.name: c.kind for c in model.design_parameters}
    lengths = [abs(v) for name, v in problem.fixed.items() if kinds.get(name) == "length"]
    lengths += [
        float(np.max(np.abs(a.values))) for a in problem.design_space.axes if kinds.get(a.name) == "length"
    ]
    reference = max(lengths, default=1.0) or 1.0
    weights = []
    for axis in problem.design_space.axes:
        kind = kinds.get(axis.name)
        if axis.name in model.single_valued_in_cells:
            weights.append(1e300)
        elif kind == "length":
            weights.append(1.0 / reference)
        elif kind == "angle":
            weights.append(np.pi / 180.0)
        else:  # an actuator size or another quantity: relative to its largest value
            weights.append(1.0 / max(float(np.max(np.abs(axis.values))), 1e-300))
    return np.array(weights, dtype=np.float64)


def root_cells(
    problem: DesignProblem,
    weights: NDArray[np.float64],
    count: int,
    box: tuple[NDArray[np.int64], NDArray[np.int64]] | None = None,
) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """About ``count`` cells covering the design grid (halving the widest weighted axis), for the
    threads; or covering the cell ``box`` (``[lo, hi]``, grid indices) of it."""
    axes = problem.design_space.axes
    if box is None:
        box = (np.zeros(len(axes), dtype=np.int64), np.array([len(a) - 1 for a in axes], dtype=np.int64))
    cells = [(np.asarray(box[0], dtype=np.int64), np.asarray(box[1], dtype=np.int64))]
    while len(cells) < count:
        split = []
        for lo, hi in cells:
            extents = [
                weights[k] * (axis.values[hi[k]] - axis.values[lo[k]]) if hi[k] > lo[k] else -1.0
                for k, axis in enumerate(axes)
            ]
            k = int(np.argmax(extents))
            if extents[k] < 0:
                split.append((lo, hi))
                continue
            middle = (lo[k] + hi[k]) // 2
            upper_lo, lower_hi = lo.copy(), hi.copy()
            upper_lo[k], lower_hi[k] = middle + 1, middle
            split += [(lo, lower_hi), (upper_lo, hi)]
        if len(split) == len(cells):
            break
        cells = split
    return np.array([c[0] for c in cells]), np.array([c[1] for c in cells])


def box_designs(problem: DesignProblem, lo: NDArray[np.int64], hi: NDArray[np.int64]) -> NDArray[np.int64]:
    """The flat indices of the designs of the cell ``[lo, hi]``, increasing."""
    ranges = np.meshgrid(*(np.arange(a, b + 1) for a, b in zip(lo, hi, strict=True)), indexing="ij")
    return np.ravel_multi_index(tuple(r.ravel() for r in ranges), problem.design_space.shape).astype(np.int64)


class CellBlocks(Blocks):
    """Cell culling's blocks: root cells of about ``size`` designs each (:func:`root_cells`),
    each cell-searched against the incumbent of its start, its survivors then culled.

    The cells are those of the grid and ``size`` only (not of the threads or the workers), so a
    checkpoint's blocks are the same in every run; within a block the search splits its cell
    again for the threads that run it.
    """

    name = "cells"

    def __init__(self, culling: CellCulling, size: int, fused: Any) -> None:
        problem = culling.problem
        self.problem, self.culling, self.fused, self.size = problem, culling, fused, size
        self.lo, self.hi = root_cells(problem, cell_weights(problem), -(-problem.size // size))
        self.count = len(self.lo)

    def start(self, engine: CullingEngine, state: RunState) -> list[int]:
        probes = engine.start(state)
        value, incumbent = state.incumbent
        if value <= 0.0 and np.any(required_thresholds(self.problem) > 0.0):
            # As in one process: the blocks prune designs of a broken requirement (worth 0, as
            # the incumbent), so the lowest allowed design, the answer when none is feasible,
            # is rated here.
            lowest = lowest_allowed(self.problem, engine.rounds.chunk_size)
            if lowest != incumbent:
                scores, values = engine.evaluator.over_workspace(np.array([lowest]))
                state.candidates += 1
                state.offer(float(scores.value[0]), lowest, values.row(0, lowest))
        return probes

    def outside(self, block: int, index: int) -> str | None:
        where = np.array(np.unravel_index(index, self.problem.design_space.shape))
        lo, hi = self.lo[block], self.hi[block]
        if np.all((lo <= where) & (where <= hi)):
            return None
        return f"the cell of grid indices {lo.tolist()} to {hi.tolist()}"

    def designs(self, block: int) -> int:
        return int(np.prod(self.hi[block] - self.lo[block] + 1))

    def run(
        self, engine: CullingEngine, block: int, best: tuple[float, int], probes: list[int]
    ) -> tuple[dict[str, Any], DesignRecord | None]:
        return _cell_block(
            self.culling, engine, self.fused, block, self.lo[block], self.hi[block], best, probes
        )

    def task(
        self, block: int, best: tuple[float, int], probes: list[int], rounds: Rounds
    ) -> tuple[Any, tuple[Any, ...]]:
        culling = self.culling
        arguments = (block, self.lo[block], self.hi[block], best, probes, rounds)
        return cell_block, (*arguments, culling.cell_poses, culling.leaf_poses, 1)


def _cell_block(
    culling: CellCulling,
    engine: CullingEngine,
    fused: Any,
    block: int,
    lo: NDArray[np.int64],
    hi: NDArray[np.int64],
    best: tuple[float, int],
    probes: list[int],
) -> tuple[dict[str, Any], DesignRecord | None]:
    """Block ``block``, the cell ``[lo, hi]``, against ``best``: the cell search, then Culling of
    its survivors with ``engine``. Its result (as :func:`~isoscale.optimizers.blocks.cull_block`'s,
    ``evaluations`` with the search's point evaluations, ``interval_evaluations`` beside them,
    ``survivors`` the designs the search left) and, if it found a better design, its record."""
    problem = culling.problem
    before = engine.evaluator.evaluations
    best = (float(best[0]), int(best[1]))
    designs, (intervals, points) = culling._search(
        list(probes), best[0], required_thresholds(problem), fused=fused, box=(lo, hi)
    )
    left = sum(chunk.size for chunk in designs)
    state = RunState(best=best)
    engine.cull_designs(state, designs, list(probes), decided=problem.size - left)
    own = state.incumbent != best  # raised only by a design of the block that beats it
    result = {
        "block": int(block),
        "best": [float(state.incumbent[0]), int(state.incumbent[1])] if own else None,
        "evaluations": engine.evaluator.evaluations - before + points,
        "interval_evaluations": intervals,
        "candidates": state.candidates,
        "iterations": state.iterations,
        "survivors": left,
    }
    return result, state.record if own else None


def cell_block(
    problem: DesignProblem,
    block: int,
    lo: NDArray[np.int64],
    hi: NDArray[np.int64],
    best: tuple[float, int],
    probes: list[int],
    rounds: Rounds,
    cell_poses: int,
    leaf_poses: int,
    threads: int | None = None,
) -> dict[str, Any]:
    """Cell culling of the cell ``[lo, hi]`` of ``problem``'s grid against the incumbent ``best``
    (a Dask task), on ``threads`` cores of the calling thread (None: as they are); its result
    as :func:`_cell_block`'s."""
    import numba

    evaluator = _evaluator(problem, True)
    culling = CellCulling(
        problem,
        cell_poses=cell_poses,
        leaf_poses=leaf_poses,
        max_candidates=rounds.max_candidates,
        chunk_size=rounds.chunk_size,
    )
    engine = CullingEngine(problem, evaluator, rounds, prepass=False)
    previous = numba.get_num_threads()
    if threads is not None:
        numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))  # type: ignore[attr-defined]
    try:
        return _cell_block(culling, engine, evaluator.fused, block, lo, hi, best, probes)[0]
    finally:
        numba.set_num_threads(previous)


def cell_culling(problem: DesignProblem, **options: Any) -> OptimizeResult:
    """Maximise the objective over a gridded design space by cell culling (:class:`CellCulling`).

    Returns
    -------
    OptimizeResult
        The same design and value as :func:`~isoscale.optimizers.exhaustive_search`;
        ``interval_evaluations`` beside ``nfev`` (point evaluations).
    """
    return CellCulling(problem, **options).solve()
