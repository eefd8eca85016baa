"""The Culling engine: the exact optimum of a gridded design space (paper, section II).

Every design ``p`` carries an upper bound on its smallest singular value over
the workspace (the least sigma_min seen at the poses evaluated so far, eq. 6)
and a lower bound on its largest (the greatest sigma_max seen, eq. 7). Their
ratio bounds the design's GII from above, so a design whose ratio falls below
the best GII found cannot be the optimum and is culled (eq. 8). The most
promising design is evaluated over the whole workspace; the poses where its
extremes occur tighten every survivor's bounds; this repeats until no design
is left. The answer is exactly that of exhaustive search, with far fewer
matrix evaluations.

Improvements over the paper, each keeping the result exact (measured in
``benchmarks/bench_culling.py``):

- a first candidate from a coarse pre-pass: Culling on a sub-grid (every few
  values of each axis), whose optimum is a design of the full grid with a GII
  close to the best, so that the first pass already culls most designs;
- probe poses learnt from the pre-pass: the poses that bounded the sub-grid
  best are the first poses every design is evaluated at;
- pose by pose: a design stops at the first pose after which its bound
  ratio is culled, so a design culled by its first pose costs one
  evaluation, not two;
- several candidates per round while many designs survive, the extreme poses
  of the best of them tightening the survivors;
- on a large workspace a candidate is first rated on an even sample of its poses, and
  only one that may still beat the incumbent there is rated over the whole workspace.

Ties in GII go to the design of lowest flat index, as in exhaustive search:
a design whose bound equals the best GII survives only if its index is lower.

This module is the machinery only: :class:`CullingEngine` runs the start (pre-pass and first
candidate) and the rounds into a :class:`RunState`, and :func:`run_result` makes the
:class:`~isoscale.optimizers.OptimizeResult` of a run. The optimisers (:class:`~.culling.Culling`,
:class:`~.cells.CellCulling`, the block runner of :mod:`.blocks`) are front-ends that own their
options and drive it.
"""

from __future__ import annotations

import copy
import dataclasses
import time
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..grids import Axis, Grid
from ..problem import DesignProblem
from .base import Callback, IntermediateResult, notify
from .evaluator import DesignRecord, PairEvaluator, Scores, WorkspaceValues, may_beat
from .progress import Progress, percent
from .result import OptimizeResult, best_design_result, stopped_by_callback

__all__ = ["CullingEngine", "NoAllowedDesign", "Rounds", "RunState", "run_result"]


class NoAllowedDesign(ValueError):
    """No design of the space satisfies the constraints."""


# Below this many designs no pre-pass is made: the plain algorithm is cheap.
_PREPASS_MIN_DESIGNS = 20_000
# The pre-pass grid has about this fraction of the designs (at least _PREPASS_MIN_DESIGNS / 10).
_PREPASS_FRACTION = 1 / 256
# At most this many probe poses are taken from the pre-pass.
_MAX_PROBE_POSES = 8
# At most this many new poses tighten the survivors per round.
_MAX_NEW_POSES = 4
# On a workspace of more than twice this many poses, a candidate is rated on this many first
# (see CullingEngine._rate_candidates).
_CANDIDATE_SAMPLE = 512
# Survivors taken through every pose at a time, for a mean (see CullingEngine._through_every_pose).
_THROUGH_BLOCK = 1 << 15


@dataclass(frozen=True)
class Rounds:
    """How designs are culled once the incumbent is known: all a block of designs needs.

    Attributes
    ----------
    max_candidates : int
        Most designs evaluated over the whole workspace per round (1 as the paper writes it).
    chunk_size : int
        Designs per block of the first pass (bounds memory).
    compiled : bool or None
        Force or forbid the fused compiled pass (None: when available).
    paper : bool
        As the paper writes it: one candidate per round, every survivor bounded at both of its
        extreme poses (no early exit).
    """

    max_candidates: int = 16
    chunk_size: int = 1 << 20
    compiled: bool | None = None
    paper: bool = False

    @classmethod
    def checked(
        cls,
        max_candidates: int = 16,
        chunk_size: int = 1 << 20,
        compiled: bool | None = None,
        paper: bool = False,
    ) -> Rounds:
        """The settings of these options, checked (``paper``: one candidate per round)."""
        if int(max_candidates) < 1:
            raise ValueError(f"max_candidates must be at least 1, got {max_candidates!r}")
        if int(chunk_size) < 1:
            raise ValueError(f"chunk_size must be at least 1, got {chunk_size!r}")
        return cls(1 if paper else int(max_candidates), int(chunk_size), compiled, paper)

    def as_dict(self) -> dict[str, Any]:
        """The settings by name (a checkpoint's fingerprint holds them)."""
        return dataclasses.asdict(self)


@dataclass
class RunState:
    """What a run knows: its incumbent and its counts, filled by the engine and its front-end.

    Attributes
    ----------
    best : (float, int) or None
        The incumbent (GII, flat index); None before the first candidate.
    record : DesignRecord or None
        The incumbent's singular values at every pose when the run evaluated it in this
        process (None: it came from elsewhere, a block on a cluster or a checkpoint).
    iterations, candidates : int
        Rounds made and designs evaluated over the whole workspace.
    survivors : list of int
        Designs left after the first pass and after each round.
    prepass_evaluations : int
        Matrix evaluations of the pre-pass (its own evaluator), or those a checkpoint's start
        recorded.
    block_evaluations, cell_evaluations : int
        Matrix evaluations made by blocks (the block runner) or by the cell search.
    interval_evaluations : int
        Enclosures of a cell of designs at one pose (the cell search).
    load_seconds : float
        Seconds loading compiled code beyond the run evaluator's (the cell search's).
    blocks, resumed : int
        Blocks the grid was culled in, and of them those taken from a checkpoint.
    """

    best: tuple[float, int] | None = None
    record: DesignRecord | None = None
    iterations: int = 0
    candidates: int = 0
    survivors: list[int] = field(default_factory=list)
    prepass_evaluations: int = 0
    block_evaluations: int = 0
    cell_evaluations: int = 0
    interval_evaluations: int = 0
    load_seconds: float = 0.0
    blocks: int = 0
    resumed: int = 0

    @property
    def incumbent(self) -> tuple[float, int]:
        """:attr:`best`, once there is one."""
        if self.best is None:
            raise RuntimeError("the run has no incumbent before its first candidate")
        return self.best

    def offer(self, gii: float, index: int, record: DesignRecord | None = None) -> bool:
        """Make design ``index`` (of GII ``gii``) the incumbent if it beats it (greater GII, ties
        to the lower index); ``record``: its values at every pose, if known. Returns whether it did."""
        best = self.best
        if best is not None and not (gii > best[0] or (gii == best[0] and index < best[1])):
            return False
        self.best, self.record = (gii, index), record
        return True

    def nfev(self, evaluator: PairEvaluator) -> int:
        """Matrix evaluations of the run: ``evaluator``'s and those made elsewhere."""
        return (
            evaluator.evaluations + self.prepass_evaluations + self.block_evaluations + self.cell_evaluations
        )


class CullingEngine:
    """Culling of one problem's designs with one evaluator, into a :class:`RunState`.

    Parameters
    ----------
    problem : DesignProblem
    evaluator : PairEvaluator
        Of ``problem``; every evaluation of the rounds is counted in it.
    rounds : Rounds
    prepass : bool
        Start from the optimum of a coarse sub-grid (where the grid is large enough).
    display : Progress, optional
        Where the progress line goes (default: nowhere).
    callback : callable, optional
        Notified after the first pass and after every round.
    """

    def __init__(
        self,
        problem: DesignProblem,
        evaluator: PairEvaluator,
        rounds: Rounds,
        *,
        prepass: bool = True,
        display: Progress | None = None,
        callback: Callback | None = None,
    ) -> None:
        self.problem = problem
        self.evaluator = evaluator
        self.rounds = rounds
        self.prepass = prepass
        self.display = display if display is not None else Progress(False)
        self.callback = callback

    def run(self, state: RunState) -> list[int]:
        """Culling of the whole design space; returns the poses applied, in order."""
        probes = self.start(state)
        return self.cull_range(state, 0, self.problem.size, probes)

    def start(self, state: RunState) -> list[int]:
        """The first candidate (``state.best``), evaluated over the workspace; returns the probe poses.

        Raises
        ------
        NoAllowedDesign
            No design satisfies the constraints.
        """
        first, probes = self._first_candidate(state)
        scores, values = self.evaluator.over_workspace(np.array([first]))
        state.candidates += 1
        state.best, state.record = (float(scores.value[0]), int(first)), values.row(0, int(first))
        probes = _unique([int(scores.first_pose[0]), int(scores.second_pose[0]), *probes])
        return probes[: 2 if self.rounds.paper else _MAX_PROBE_POSES]

    def cull_range(self, state: RunState, start: int, stop: int, probes: list[int]) -> list[int]:
        """Cull the designs ``start <= index < stop`` against the incumbent, raising it to the best
        of them that beats it; returns the poses applied, in order."""
        step = self.rounds.chunk_size
        blocks = (
            np.arange(block, min(block + step, stop), dtype=np.int64) for block in range(start, stop, step)
        )
        outside = self.problem.size - (stop - start)
        return self.cull_designs(state, blocks, probes, decided=outside)

    def cull_designs(
        self,
        state: RunState,
        blocks: Iterable[NDArray[np.int64]],
        probes: list[int],
        decided: int = 0,
    ) -> list[int]:
        """Cull the designs of ``blocks`` (arrays of flat indices, increasing) against the
        incumbent, raising it to the best of them that beats it; returns the poses applied, in
        order. ``decided``: the designs of the space already decided (not in ``blocks``), for
        the progress display."""
        problem, evaluator = self.problem, self.evaluator
        best = state.incumbent
        # First pass: every design at the probe poses, block by block.
        kept = []
        left, first_pass = 0, max(problem.size - decided, 1)
        for designs in blocks:
            decided += designs.size
            designs = designs[problem.satisfies_constraints(designs) & (designs != best[1])]
            upper, lower = evaluator.start_bounds(designs.size)
            evaluator.tighten(designs, np.array(probes), upper, lower, self._early_exit(best))
            kept.append(_survivors(evaluator, designs, upper, lower, best))
            left += kept[-1][0].size
            # the time left is that of the first pass, at its rate; the rounds' cannot be told
            self._status(decided - left, left, best, done=1 - (problem.size - decided) / first_pass)
        if not kept:
            kept.append((np.zeros(0, dtype=np.int64), np.zeros(0), np.zeros(0)))
        designs, upper, lower = (np.concatenate(parts) for parts in zip(*kept, strict=True))
        state.survivors.append(int(designs.size))
        applied = dict.fromkeys(probes)  # in order of application: the best bounds first
        self._notify(state)
        if evaluator.objective.reduce == "mean":
            self._through_every_pose(state, designs, upper, lower, applied)
            return list(applied)

        while designs.size:
            state.iterations += 1
            count = min(designs.size, self._round_size(designs.size))
            ratio = evaluator.bound(upper, lower)
            chosen = (
                np.argpartition(-ratio, count - 1)[:count]
                if count < designs.size
                else np.arange(designs.size)
            )
            chosen = np.sort(chosen)
            candidates = designs[chosen]
            scores, values, rated = self._rate_candidates(candidates, best)
            state.candidates += count
            for k, j in enumerate(rated.tolist()):
                value, index = float(scores.value[j]), int(candidates[j])
                if value > best[0] or (value == best[0] and index < best[1]):
                    state.offer(value, index, values.row(k, index))
                    best = state.incumbent
            keep = np.ones(designs.size, dtype=bool)
            keep[chosen] = False
            designs, upper, lower = designs[keep], upper[keep], lower[keep]
            # The extreme poses of the best candidates first: they bound the designs
            # that come closest to the optimum.
            order = np.argsort(-scores.value, kind="stable")
            order = order[scores.feasible[order]]
            extremes = np.column_stack([scores.first_pose[order], scores.second_pose[order]])
            new = [p for p in _unique(extremes.ravel()) if p not in applied][:_MAX_NEW_POSES]
            evaluator.tighten(designs, np.array(new, dtype=np.int64), upper, lower, self._early_exit(best))
            applied.update(dict.fromkeys(new))
            designs, upper, lower = _survivors(evaluator, designs, upper, lower, best)
            state.survivors.append(int(designs.size))
            self._status(problem.size - designs.size, designs.size, best)
            self._notify(state)
        return list(applied)

    def _through_every_pose(
        self,
        state: RunState,
        designs: NDArray[np.int64],
        upper: NDArray[np.float64],
        lower: NDArray[np.float64],
        applied: dict[int, None],
    ) -> None:
        """The survivors of the first pass taken through every other pose, most promising first.

        A mean's bound (:mod:`isoscale.objectives`) prunes only once most poses are seen, so
        rounds of candidates would cost more than exhaustive search: each survivor instead sees
        each remaining pose once, stopping as soon as it cannot beat the incumbent; one that
        sees them all may beat it and is rated over the whole workspace.
        """
        evaluator = self.evaluator
        rest = np.array([p for p in range(self.problem.workspace.size) if p not in applied], dtype=np.int64)
        order = np.argsort(-evaluator.bound(upper, lower), kind="stable")
        designs, upper, lower = designs[order], upper[order], lower[order]
        for start in range(0, designs.size, _THROUGH_BLOCK):
            state.iterations += 1
            best = state.incumbent
            block = slice(start, start + _THROUGH_BLOCK)
            chunk, low, high = designs[block], upper[block], lower[block]
            evaluator.tighten(chunk, rest, low, high, self._early_exit(best))
            winners = np.sort(chunk[may_beat(chunk, evaluator.bound(low, high), best)])
            if winners.size:
                scores, values = evaluator.over_workspace(winners)
                state.candidates += winners.size
                for k, index in enumerate(winners.tolist()):
                    state.offer(float(scores.value[k]), index, values.row(k, index))
            left = designs.size - start - chunk.size
            state.survivors.append(int(left))
            self._status(self.problem.size - left, left, state.incumbent)
            self._notify(state)

    # -- pieces ------------------------------------------------------------------------
    def _notify(self, state: RunState) -> None:
        if self.callback is None:
            return
        gii, index = state.incumbent
        # (the pre-pass's and the rounds' evaluations: the cell search's come after, in nfev)
        nfev = self.evaluator.evaluations + state.prepass_evaluations
        intermediate = IntermediateResult(
            self.problem.params(index), gii, index, state.iterations, nfev, state.survivors[-1]
        )
        notify(self.callback, intermediate)

    def _early_exit(self, best: tuple[float, int]) -> tuple[float, int]:
        """What a design must beat to be evaluated at further poses of a pass.

        The paper evaluates every survivor at both poses of a round; the
        improved algorithm stops at the first pose that culls it.
        """
        return (-np.inf, 0) if self.rounds.paper else best

    def _rate_candidates(
        self, candidates: NDArray[np.int64], best: tuple[float, int]
    ) -> tuple[Scores, WorkspaceValues, NDArray[np.int64]]:
        """The candidates' scores, their values at every pose for those rated over the whole
        workspace, and the positions of those in ``candidates``.

        On a large workspace a candidate is first rated on an even sample of
        :data:`_CANDIDATE_SAMPLE` poses: its value there bounds its value over the workspace from
        above (a least value over fewer poses), so one that cannot beat ``best`` there is culled
        as a survivor would be, its scores those of the sample (with the sample's extreme
        poses), and only the others are rated over the whole workspace. Only where a broken
        requirement on the sample is broken over the workspace too: ``>=`` requirements on least
        values (a ``<=`` one, or one on a mean, may hold over the workspace and not on a sample).
        """
        evaluator, poses = self.evaluator, self.problem.workspace.size
        bounded = all(r.operator == ">=" and r.index.reduce != "mean" for r in evaluator.requirements)
        if self.rounds.paper or poses <= 2 * _CANDIDATE_SAMPLE or not bounded:
            scores, values = evaluator.over_workspace(candidates)
            return scores, values, np.arange(candidates.size)
        sample = np.unique(np.linspace(0, poses - 1, _CANDIDATE_SAMPLE).astype(np.int64))
        partial = evaluator.scores(WorkspaceValues(*evaluator.pose_values(candidates, sample)))
        rated = np.flatnonzero(may_beat(candidates, partial.value, best))
        value, feasible = partial.value.copy(), partial.feasible.copy()
        first, second = sample[partial.first_pose], sample[partial.second_pose]
        whole, values = evaluator.over_workspace(candidates[rated])
        value[rated], feasible[rated] = whole.value, whole.feasible
        first[rated], second[rated] = whole.first_pose, whole.second_pose
        return Scores(value, feasible, first, second), values, rated

    def _round_size(self, survivors: int) -> int:
        """Candidates per round: more while evaluating them is cheap next to a survivors' pass."""
        return int(np.clip(survivors // (8 * self.problem.workspace.size), 1, self.rounds.max_candidates))

    def _first_candidate(self, state: RunState) -> tuple[int, list[int]]:
        """The first candidate and probe poses: from a coarse pre-pass, or the first allowed design."""
        problem = self.problem
        if self.prepass and problem.size >= _PREPASS_MIN_DESIGNS:
            found = self._prepass(state)
            if found is not None:
                return found
        step = self.rounds.chunk_size
        for block in range(0, problem.size, step):
            designs = np.arange(block, min(block + step, problem.size), dtype=np.int64)
            allowed = designs[problem.satisfies_constraints(designs)]
            if allowed.size:
                return int(allowed[0]), []
        raise NoAllowedDesign("no design satisfies the constraints")

    def _prepass(self, state: RunState) -> tuple[int, list[int]] | None:
        """Culling on a coarse sub-grid (itself with a pre-pass where large enough): its optimum
        as a design of the full grid and the poses it applied; None without a sub-grid, or
        where the sub-grid misses every allowed design."""
        problem = self.problem
        coarse, strides = coarse_problem(problem)
        if coarse is None:
            return None
        engine = CullingEngine(
            coarse, PairEvaluator(coarse, compiled=self.rounds.compiled), self.rounds, display=self.display
        )
        inner = RunState()
        try:
            with self.display.stage(f"pre-pass on {coarse.size:,} designs"):
                applied = engine.run(inner)
        except NoAllowedDesign:
            state.prepass_evaluations += engine.evaluator.evaluations
            return None
        state.prepass_evaluations += engine.evaluator.evaluations + inner.prepass_evaluations
        state.candidates += inner.candidates
        position = np.array(np.unravel_index(inner.incumbent[1], coarse.design_space.shape)) * strides
        fine = np.ravel_multi_index(tuple(position), problem.design_space.shape)
        return int(fine), list(applied)

    def _status(
        self, decided: int, survivors: int, best: tuple[float, int], done: float | None = None
    ) -> None:
        """Show the fraction of the design space decided (culled, or the incumbent) and the
        survivors; ``done``: the fraction of the pass done, where its time left can be told."""
        self.display.update(
            f"culling: {percent(decided / self.problem.size)} of designs decided, {survivors:,} survivors",
            fraction=done,
            best=best[0],
        )


def run_result(
    problem: DesignProblem,
    evaluator: PairEvaluator,
    state: RunState,
    started: float,
    stopped: bool,
    method: str,
    **extra: Any,
) -> OptimizeResult:
    """The :class:`OptimizeResult` of a run into ``state`` with ``evaluator``, timed from ``started``
    (:func:`time.perf_counter`); ``stopped``: the callback stopped it.

    The incumbent's record is the run's own (``state.record``); only an incumbent evaluated
    elsewhere (a block on a cluster, a checkpoint) is evaluated again over the workspace, after
    the counts are taken.
    """
    index = state.incumbent[1]
    nfev = state.nfev(evaluator)
    record = state.record if state.record is not None and state.record.index == index else None
    if record is None:
        record = evaluator.over_workspace(np.array([index]))[1].row(0, index)
    result = best_design_result(
        problem,
        record.isotropy(),
        index,
        value=float(evaluator.record_scores(record).value[0]),
        analyse_infeasible=not stopped,
        local_isotropy=record.local_isotropy(),
        nfev=nfev,
        nit=state.iterations,
        candidates=state.candidates,
        survivors=state.survivors,
        seconds=time.perf_counter() - started,
        load_seconds=evaluator.load_seconds + state.load_seconds,
        method=method,
        **extra,
    )
    return stopped_by_callback(result) if stopped else result


def _survivors(evaluator: PairEvaluator, designs: NDArray[np.int64], upper, lower, best):
    """Keep designs whose bound may still beat the best (eq. 8, ties to lower index)."""
    keep = may_beat(designs, evaluator.bound(upper, lower), best)
    return designs[keep], upper[keep], lower[keep]


def _unique(values) -> list[int]:
    """Distinct values in order of first appearance."""
    return list(dict.fromkeys(int(v) for v in values))


def coarse_problem(problem: DesignProblem) -> tuple[DesignProblem | None, NDArray[np.int64]]:
    """A sub-grid of about ``_PREPASS_FRACTION`` of the designs, and its per-axis strides
    (None when no axis can be thinned)."""
    shape = np.array(problem.design_space.shape)
    strides = np.ones(len(shape), dtype=np.int64)
    target = max(problem.size * _PREPASS_FRACTION, _PREPASS_MIN_DESIGNS / 10)
    while np.prod(-(-shape // strides)) > target:
        counts = -(-shape // strides)
        axis = int(np.argmax(counts))
        if counts[axis] < 4:
            break
        strides[axis] *= 2
    if np.all(strides == 1):
        return None, strides
    axes = [
        Axis.from_values(axis.name, axis.values[::stride])
        for axis, stride in zip(problem.design_space.axes, strides, strict=True)
    ]
    coarse = copy.copy(problem)
    coarse.design_space = Grid(axes)
    return coarse, strides
