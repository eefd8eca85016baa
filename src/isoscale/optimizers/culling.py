"""The Culling algorithm: the exact optimum of a gridded design space (paper, section II).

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
  of the best of them tightening the survivors.

Ties in GII go to the design of lowest flat index, as in exhaustive search:
a design whose bound equals the best GII survives only if its index is lower.
"""

from __future__ import annotations

import copy
import time
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..grids import Axis, Grid
from ..problem import DesignProblem
from .base import Callback, IntermediateResult, Stopped, notify
from .blocks import DEFAULT_BLOCK_SIZE, BlockRun, CheckpointRun
from .evaluator import PairEvaluator, announce_compiling, bound_ratio, may_beat
from .progress import Progress, percent
from .result import OptimizeResult, best_design_result, no_allowed_design_result, stopped_by_callback

__all__ = ["Culling", "NoAllowedDesign", "cull"]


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


class Culling:
    """The Culling optimiser.

    Parameters
    ----------
    problem : DesignProblem
    prepass : bool
        Start from the optimum of a coarse sub-grid (default True).
    max_candidates : int
        Most designs evaluated over the whole workspace per round.
    chunk_size : int
        Designs per block in the first pass over the design space (bounds memory).
    progress : bool or Progress
        Show a progress line on stderr (the fraction of designs decided, survivors, best GII,
        elapsed time), or on this :class:`~isoscale.optimizers.progress.Progress` (a sweep's,
        shared by its steps).
    compiled : bool, optional
        Force or forbid the fused compiled pass (default: when available).
    paper : bool
        Run the algorithm exactly as the paper writes it: the first design as
        the first candidate, one candidate per round, every survivor bounded
        at that candidate's two extreme poses each round. For comparison.
    callback : callable, optional
        ``callback(intermediate_result)`` after the first pass and after every
        round (an :class:`~isoscale.optimizers.base.IntermediateResult`);
        raising ``StopIteration`` ends the run with the best design so far and
        ``success=False``. Run by blocks: after every block.
    client : distributed.Client, optional
        Cull the design grid block by block on this Dask cluster (``pip install
        "isoscale[distributed]"``); the answer is the single-process one.
    checkpoint : str or Path, optional
        A file recording, atomically and at least every 2 s, the finished blocks and the
        incumbent; a run started again with the same file skips them (``stats.resumed``)
        and gives the same answer. A file of another run is refused, and so is one corrupted
        or edited (its checksum, its fields, its claimed designs evaluated again).
    block_size : int, optional
        Designs per block when run by blocks (with ``client`` or ``checkpoint``; default
        :data:`~isoscale.optimizers.blocks.DEFAULT_BLOCK_SIZE`).
    checkpoint_interval : float
        Seconds between writes of the checkpoint while blocks finish (default 2).
    """

    def __init__(
        self,
        problem: DesignProblem,
        *,
        prepass: bool = True,
        max_candidates: int = 16,
        chunk_size: int = 1 << 20,
        progress: bool | Progress = False,
        compiled: bool | None = None,
        paper: bool = False,
        callback: Callback | None = None,
        client: Any = None,
        checkpoint: str | Path | CheckpointRun | None = None,
        block_size: int | None = None,
        checkpoint_interval: float = 2.0,
    ) -> None:
        if not isinstance(problem, DesignProblem):
            raise ValueError(f"problem must be a DesignProblem, got {problem!r}")
        if int(max_candidates) < 1:
            raise ValueError(f"max_candidates must be at least 1, got {max_candidates!r}")
        if int(chunk_size) < 1:
            raise ValueError(f"chunk_size must be at least 1, got {chunk_size!r}")
        self.problem = problem
        self.prepass = prepass and not paper
        self.max_candidates = 1 if paper else int(max_candidates)
        self.chunk_size = int(chunk_size)
        self.progress = progress
        self.compiled = compiled
        self.paper = paper
        self.callback = callback
        if block_size is not None and (isinstance(block_size, bool) or int(block_size) < 1):
            raise ValueError(f"block_size must be a positive number of designs, got {block_size!r}")
        self.block_size = DEFAULT_BLOCK_SIZE if block_size is None else int(block_size)
        self.client = client
        self.checkpoint = checkpoint
        if not float(checkpoint_interval) >= 0:
            raise ValueError(
                f"checkpoint_interval must be a number of seconds >= 0, got {checkpoint_interval!r}"
            )
        self.checkpoint_interval = float(checkpoint_interval)

    def solve(self) -> OptimizeResult:
        """Run to the end (or until the callback stops it) and return the optimum."""
        start = time.perf_counter()
        evaluator = PairEvaluator(self.problem, compiled=self.compiled)
        display = Progress.of(self.progress)
        announce_compiling(display, self.problem.model.name, evaluator.kernels())
        evaluator.load()
        method = "culling (paper)" if self.paper else "culling"
        stats: dict[str, Any] = {"iterations": 0, "candidates": 0, "survivors": [], "prepass_evaluations": 0}
        stopped = False
        try:
            if self.client is not None or self.checkpoint is not None:
                BlockRun(self, self.client, self._checkpoint_run(), self.block_size).run(
                    evaluator, display, stats
                )
                method += f" by {stats['blocks']:,} blocks"
            else:
                self._run(evaluator, display, stats)
        except NoAllowedDesign:
            return no_allowed_design_result(
                self.problem,
                nfev=0,
                nit=0,
                candidates=0,
                seconds=time.perf_counter() - start,
                load_seconds=evaluator.load_seconds,
                method=method,
            )
        except Stopped:
            stopped = True
        finally:
            display.close()
        return self.result(
            evaluator,
            stats,
            start,
            stopped,
            method,
            blocks=stats.get("blocks", 0),
            resumed=stats.get("resumed", 0),
        )

    def result(
        self,
        evaluator: PairEvaluator,
        stats: dict[str, Any],
        start: float,
        stopped: bool,
        method: str,
        **extra,
    ) -> OptimizeResult:
        """The result of a run into ``stats`` (its incumbent ``stats["best"]``), timed from ``start``."""
        best = stats["best"]
        # Before the record's own pass; with blocks or cells, theirs too (made in other evaluators).
        nfev = (
            evaluator.evaluations
            + stats["prepass_evaluations"]
            + stats.get("block_evaluations", 0)
            + stats.get("cell_evaluations", 0)
        )
        result = best_design_result(
            self.problem,
            evaluator.global_isotropy(np.array([best[1]])),
            best[1],
            analyse_infeasible=not stopped,
            nfev=nfev,
            nit=stats["iterations"],
            candidates=stats["candidates"],
            survivors=stats["survivors"],
            seconds=time.perf_counter() - start,
            load_seconds=evaluator.load_seconds + stats.get("load_seconds", 0.0),
            method=method,
            **extra,
        )
        return stopped_by_callback(result) if stopped else result

    def _checkpoint_run(self) -> CheckpointRun | None:
        if self.checkpoint is None or isinstance(self.checkpoint, CheckpointRun):
            return self.checkpoint
        options = self.round_settings() | {"block_size": self.block_size, "prepass": self.prepass}
        return CheckpointRun.for_problem(self.checkpoint, self.problem, options, self.checkpoint_interval)

    def round_settings(self) -> dict[str, Any]:
        """The options that decide how designs are culled once the incumbent is known."""
        return {
            "max_candidates": self.max_candidates,
            "chunk_size": self.chunk_size,
            "compiled": self.compiled,
            "paper": self.paper,
        }

    def _notify(self, stats: dict[str, Any], evaluator: PairEvaluator) -> None:
        if self.callback is None:
            return
        gii, index = stats["best"]
        nfev = evaluator.evaluations + stats["prepass_evaluations"]
        state = IntermediateResult(
            self.problem.params(index), gii, index, stats["iterations"], nfev, stats["survivors"][-1]
        )
        notify(self.callback, state)

    # -- the algorithm ---------------------------------------------------------------
    def _run(self, evaluator: PairEvaluator, display: Progress, stats: dict[str, Any]) -> list[int]:
        """Culling into ``stats`` (its ``"best"`` is the incumbent (GII, index) throughout);
        returns the poses applied, in order."""
        probes = self._start(evaluator, display, stats)
        return self._cull_range(evaluator, 0, self.problem.size, probes, display, stats)

    def _start(self, evaluator: PairEvaluator, display: Progress, stats: dict[str, Any]) -> list[int]:
        """The first candidate (``stats["best"]``), evaluated over the workspace; returns the probe poses."""
        first, probes = self._first_candidate(stats, display)
        isotropy = evaluator.global_isotropy(np.array([first]))
        stats["candidates"] += 1
        stats["best"] = (float(isotropy.gii[0]), int(first))
        probes = _unique(
            [int(isotropy.sigma_min_pose_index[0]), int(isotropy.sigma_max_pose_index[0]), *probes]
        )
        return probes[: 2 if self.paper else _MAX_PROBE_POSES]

    def _cull_range(
        self,
        evaluator: PairEvaluator,
        start: int,
        stop: int,
        probes: list[int],
        display: Progress,
        stats: dict[str, Any],
    ) -> list[int]:
        """Cull the designs ``start <= index < stop`` against the incumbent ``stats["best"]``,
        raising it to the best of them that beats it; returns the poses applied, in order."""
        blocks = (
            np.arange(block, min(block + self.chunk_size, stop), dtype=np.int64)
            for block in range(start, stop, self.chunk_size)
        )
        outside = self.problem.size - (stop - start)
        return self.cull_designs(evaluator, blocks, probes, display, stats, decided=outside)

    def cull_designs(
        self,
        evaluator: PairEvaluator,
        blocks: Iterable[NDArray[np.int64]],
        probes: list[int],
        display: Progress,
        stats: dict[str, Any],
        decided: int = 0,
    ) -> list[int]:
        """Cull the designs of ``blocks`` (arrays of flat indices, increasing) against the
        incumbent ``stats["best"]``, raising it to the best of them that beats it; returns the
        poses applied, in order. ``decided``: the designs of the space already decided (not in
        ``blocks``), for the progress display."""
        problem = self.problem
        best = stats["best"]
        # First pass: every design at the probe poses, block by block.
        kept = []
        left, first_pass = 0, max(problem.size - decided, 1)
        for designs in blocks:
            decided += designs.size
            designs = designs[problem.satisfies_constraints(designs) & (designs != best[1])]
            upper, lower = np.full(designs.size, np.inf), np.zeros(designs.size)
            evaluator.tighten(designs, np.array(probes), upper, lower, self._early_exit(best))
            kept.append(_survivors(designs, upper, lower, best))
            left += kept[-1][0].size
            # the time left is that of the first pass, at its rate; the rounds' cannot be told
            self._status(display, decided - left, left, best, done=1 - (problem.size - decided) / first_pass)
        if not kept:
            kept.append((np.zeros(0, dtype=np.int64), np.zeros(0), np.zeros(0)))
        designs, upper, lower = (np.concatenate(parts) for parts in zip(*kept, strict=True))
        stats["survivors"].append(int(designs.size))
        applied = dict.fromkeys(probes)  # in order of application: the best bounds first
        self._notify(stats, evaluator)

        while designs.size:
            stats["iterations"] += 1
            count = min(designs.size, self._round_size(designs.size))
            ratio = bound_ratio(upper, lower)
            chosen = (
                np.argpartition(-ratio, count - 1)[:count]
                if count < designs.size
                else np.arange(designs.size)
            )
            chosen = np.sort(chosen)
            candidates = designs[chosen]
            isotropy = evaluator.global_isotropy(candidates)
            stats["candidates"] += count
            for k, index in enumerate(candidates.tolist()):
                gii = float(isotropy.gii[k])
                if gii > best[0] or (gii == best[0] and index < best[1]):
                    best = stats["best"] = (gii, index)
            keep = np.ones(designs.size, dtype=bool)
            keep[chosen] = False
            designs, upper, lower = designs[keep], upper[keep], lower[keep]
            # The extreme poses of the best candidates first: they bound the designs
            # that come closest to the optimum.
            order = np.argsort(-isotropy.gii, kind="stable")
            order = order[isotropy.feasible[order]]
            extremes = np.column_stack(
                [isotropy.sigma_min_pose_index[order], isotropy.sigma_max_pose_index[order]]
            )
            new = [p for p in _unique(extremes.ravel()) if p not in applied][:_MAX_NEW_POSES]
            evaluator.tighten(designs, np.array(new, dtype=np.int64), upper, lower, self._early_exit(best))
            applied.update(dict.fromkeys(new))
            designs, upper, lower = _survivors(designs, upper, lower, best)
            stats["survivors"].append(int(designs.size))
            self._status(display, problem.size - designs.size, designs.size, best)
            self._notify(stats, evaluator)
        return list(applied)

    def _early_exit(self, best: tuple[float, int]) -> tuple[float, int]:
        """What a design must beat to be evaluated at further poses of a pass.

        The paper evaluates every survivor at both poses of a round; the
        improved algorithm stops at the first pose that culls it.
        """
        return (-np.inf, 0) if self.paper else best

    def _round_size(self, survivors: int) -> int:
        """Candidates per round: more while evaluating them is cheap next to a survivors' pass."""
        return int(np.clip(survivors // (8 * self.problem.workspace.size), 1, self.max_candidates))

    def _first_candidate(self, stats: dict[str, Any], display: Progress) -> tuple[int, list[int]]:
        """The first candidate and probe poses: from a coarse pre-pass, or the first design."""
        problem = self.problem
        if self.prepass and problem.size >= _PREPASS_MIN_DESIGNS:
            coarse, strides = _coarse_problem(problem)
            if coarse is not None:
                solver = copy.copy(self)
                solver.problem, solver.progress, solver.callback = coarse, False, None
                evaluator = PairEvaluator(coarse, compiled=self.compiled)
                inner: dict[str, Any] = {
                    "iterations": 0,
                    "candidates": 0,
                    "survivors": [],
                    "prepass_evaluations": 0,
                }
                try:
                    with display.stage(f"pre-pass on {coarse.size:,} designs"):
                        applied = solver._run(evaluator, display, inner)
                    best = inner["best"]
                except NoAllowedDesign:  # the sub-grid misses every allowed design
                    best = None
                stats["prepass_evaluations"] += evaluator.evaluations
                if best is not None:
                    stats["prepass_evaluations"] += inner["prepass_evaluations"]
                    stats["candidates"] += inner["candidates"]
                    fine = np.ravel_multi_index(
                        tuple(np.array(np.unravel_index(best[1], coarse.design_space.shape)) * strides),
                        problem.design_space.shape,
                    )
                    return int(fine), list(applied)
        for block in range(0, problem.size, self.chunk_size):
            designs = np.arange(block, min(block + self.chunk_size, problem.size), dtype=np.int64)
            allowed = designs[problem.satisfies_constraints(designs)]
            if allowed.size:
                return int(allowed[0]), []
        raise NoAllowedDesign("no design satisfies the constraints")

    def _status(
        self,
        display: Progress,
        decided: int,
        survivors: int,
        best: tuple[float, int],
        done: float | None = None,
    ) -> None:
        """Show the fraction of the design space decided (culled, or the incumbent) and the
        survivors; ``done``: the fraction of the pass done, where its time left can be told."""
        display.update(
            f"culling: {percent(decided / self.problem.size)} of designs decided, {survivors:,} survivors",
            fraction=done,
            best=best[0],
        )


def cull(problem: DesignProblem, **options) -> OptimizeResult:
    """Maximise the GII over a gridded design space with the Culling algorithm.

    Parameters
    ----------
    problem : DesignProblem
    **options
        Passed to :class:`Culling` (``prepass``, ``max_candidates``,
        ``chunk_size``, ``progress``, ``compiled``, ``paper``, ``callback``).

    Returns
    -------
    OptimizeResult
        The same design and GII as :func:`~isoscale.optimizers.exhaustive_search`.
    """
    return Culling(problem, **options).solve()


def _survivors(designs: NDArray[np.int64], upper, lower, best):
    """Keep designs whose bound ratio may still beat the best (eq. 8, ties to lower index)."""
    keep = may_beat(designs, bound_ratio(upper, lower), best)
    return designs[keep], upper[keep], lower[keep]


def _unique(values) -> list[int]:
    """Distinct values in order of first appearance."""
    return list(dict.fromkeys(int(v) for v in values))


def _coarse_problem(problem: DesignProblem):
    """A sub-grid of about ``_PREPASS_FRACTION`` of the designs, and its per-axis strides."""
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
