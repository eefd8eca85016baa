"""Culling block by block: in one process or on a Dask cluster, with checkpoints.

The coarse pre-pass and the first candidate run first, once, where the run was started. The
design grid is then cut into blocks of consecutive flat indices; each block is culled against
the best design known when it starts (:func:`cull_block`) and returns its own best design if
that beats it. Blocks finish in any order; their results and the first candidate are merged with
the rule of exhaustive search (greater GII, ties to the lower flat index), so the answer is the
single-process answer whatever the order, the number of workers or the restarts. A resumed run
evaluates every design its checkpoint claims again before it trusts one. A better incumbent
found by one block prunes every block submitted after it: blocks are submitted a few per worker
at a time, each with the incumbent of that moment.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..problem import DesignProblem
from .base import IntermediateResult, notify
from .checkpoint import Checkpoint, CheckpointError, check_run, problem_fingerprint
from .engine import CullingEngine, Rounds, RunState
from .evaluator import DesignRecord, PairEvaluator

__all__ = [
    "DEFAULT_BLOCK_SIZE",
    "WORKER_CONFIG",
    "BlockOptions",
    "BlockRun",
    "Blocks",
    "CheckpointRun",
    "SchedulerLost",
    "by_blocks",
    "cull_block",
    "local_cluster",
]

#: Designs per block unless told otherwise: long enough (about a second of work on one core)
#: that scheduling costs little, short enough that a lost block is cheap and a better
#: incumbent reaches the next blocks soon.
DEFAULT_BLOCK_SIZE = 1 << 20
#: Blocks in flight per worker thread: one running, one queued, so no worker waits.
_BLOCKS_PER_WORKER = 2
#: How closely a GII a checkpoint claims must match its design's, evaluated again (GIIs lie in
#: [0, 1]): the same kernels give the same bits for the same design, and their rounding is below
#: 1e-13, so this admits rounding only and refuses any raised value that could change an answer.
CLAIM_TOLERANCE = 1e-9
#: Claimed designs evaluated again at a time (bounds the memory of a resume).
_CLAIMS_PER_PASS = 4096


#: The Dask configuration isoscale's workers run best with. A nanny's default environment
#: (``MALLOC_TRIM_THRESHOLD_=65536``, ``OMP_NUM_THREADS=1``) makes a block of the compiled pass
#: about 1.5 times slower (0.27 against 0.18 s for a Fig. 5d block on one core, measured here;
#: ``OMP_NUM_THREADS=1`` alone slows a plain process as much); the profiler costs a little more.
WORKER_CONFIG = {"distributed.nanny.pre-spawn-environ": {}, "distributed.worker.profile.enabled": False}


def local_cluster(workers: int, **options: Any) -> Any:
    """A Dask ``LocalCluster`` of ``workers`` processes of one thread each, set up for Culling.

    One Numba thread per process (each core runs one block) and :data:`WORKER_CONFIG`.
    ``options`` go to ``LocalCluster``.
    """
    import dask
    from distributed import LocalCluster

    settings: dict[str, Any] = {
        "n_workers": workers,
        "threads_per_worker": 1,
        "processes": True,
        "dashboard_address": None,
        "env": {"NUMBA_NUM_THREADS": "1"},
    }
    with dask.config.set(WORKER_CONFIG):  # read when the nannies are made
        return LocalCluster(**(settings | options))


class SchedulerLost(RuntimeError):
    """The Dask scheduler went away during a run."""


class CheckpointRun:
    """One run's record in a :class:`~isoscale.optimizers.checkpoint.Checkpoint` file."""

    def __init__(self, checkpoint: Checkpoint, name: str) -> None:
        self.checkpoint = checkpoint
        self.name = name
        self.record = checkpoint.run(name)

    @classmethod
    def for_problem(
        cls,
        path: str | Path,
        problem: DesignProblem,
        options: dict[str, Any],
        interval: float = 2.0,
        method: str = "culling",
    ) -> CheckpointRun:
        """The record of a single optimisation by ``method``, in a file of its own (the method is
        in the fingerprint and named in the file: a file of another method is refused)."""
        fingerprint = problem_fingerprint(problem, options | {"method": method})
        return cls(Checkpoint(path, fingerprint, interval, method=method), "optimize")

    def save(self, force: bool = False) -> None:
        self.checkpoint.save(force)

    @property
    def path(self) -> Path:
        return self.checkpoint.path


def by_blocks(count: int) -> str:
    """How a run by ``count`` blocks is named in ``stats.method``: ``"by 4 blocks"``, ``"by 1 block"``."""
    return f"by {count:,} block{'' if count == 1 else 's'}"


@dataclass(frozen=True)
class BlockOptions:
    """The block runner's options, checked when given (see :class:`~isoscale.optimizers.Culling`).

    Attributes
    ----------
    client : distributed.Client or None
        Run the blocks on its cluster.
    checkpoint : str, Path, CheckpointRun or None
        Record the finished blocks there.
    block_size : int or None
        Designs per block (None: :data:`DEFAULT_BLOCK_SIZE`).
    checkpoint_interval : float
        Seconds between writes of the checkpoint.
    """

    client: Any = None
    checkpoint: str | Path | CheckpointRun | None = None
    block_size: int | None = None
    checkpoint_interval: float = 2.0

    def __post_init__(self) -> None:
        size = self.block_size
        if size is not None and (isinstance(size, bool) or int(size) < 1):
            raise ValueError(f"block_size must be a positive number of designs, got {size!r}")
        if not float(self.checkpoint_interval) >= 0:
            raise ValueError(
                f"checkpoint_interval must be a number of seconds >= 0, got {self.checkpoint_interval!r}"
            )

    @property
    def wanted(self) -> bool:
        """Whether the run goes by blocks: on a cluster, or with a checkpoint."""
        return self.client is not None or self.checkpoint is not None

    @property
    def size(self) -> int:
        """Designs per block."""
        return self.size_or(DEFAULT_BLOCK_SIZE)

    def size_or(self, default: int) -> int:
        """Designs per block, ``default`` unless given."""
        return default if self.block_size is None else int(self.block_size)


# One evaluator per problem per process: a Dask worker keeps the scattered problem, so the
# blocks it runs share one compiled pass.
_EVALUATORS: dict[int, tuple[DesignProblem, PairEvaluator]] = {}


def _evaluator(problem: DesignProblem, compiled: bool | None) -> PairEvaluator:
    key = id(problem)
    if key not in _EVALUATORS or _EVALUATORS[key][0] is not problem:
        if len(_EVALUATORS) >= 4:
            _EVALUATORS.pop(next(iter(_EVALUATORS)))
        _EVALUATORS[key] = (problem, PairEvaluator(problem, compiled=compiled))
    return _EVALUATORS[key][1]


def _cull(
    engine: CullingEngine, block: int, start: int, stop: int, best: tuple[float, int], probes: list[int]
) -> tuple[dict[str, Any], DesignRecord | None]:
    """Cull block ``block`` (designs ``start <= index < stop``) with ``engine`` against ``best``:
    its result (see :func:`cull_block`) and, if it found a better design, that design's record."""
    before = engine.evaluator.evaluations
    state = RunState(best=(float(best[0]), int(best[1])))
    engine.cull_range(state, start, stop, list(probes))
    # The incumbent is raised only by a design of the block that beats it.
    own = state.incumbent != tuple(best)
    result = {
        "block": block,
        "best": [float(state.incumbent[0]), int(state.incumbent[1])] if own else None,
        "evaluations": engine.evaluator.evaluations - before,
        "candidates": state.candidates,
        "iterations": state.iterations,
        "survivors": state.survivors[0],
    }
    return result, state.record if own else None


def cull_block(
    problem: DesignProblem,
    block: int,
    start: int,
    stop: int,
    best: tuple[float, int],
    probes: list[int],
    rounds: Rounds,
    threads: int | None = None,
) -> dict[str, Any]:
    """Cull designs ``start <= index < stop`` against the incumbent ``best`` (a Dask task), on
    ``threads`` cores of the calling thread (None: as they are).

    Returns
    -------
    dict
        ``block``; ``best``: [GII, index] of the block's best design if it beats ``best``, else
        None (so every design recorded lies in its block and can be checked);
        ``evaluations``, ``candidates``, ``iterations``; ``survivors``: after the first pass.
    """
    import numba

    engine = CullingEngine(problem, _evaluator(problem, rounds.compiled), rounds, prepass=False)
    previous = numba.get_num_threads()
    if threads is not None:  # per calling thread: each worker thread runs its block on `threads` cores
        numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))  # type: ignore[attr-defined]
    try:
        return _cull(engine, block, start, stop, best, probes)[0]
    finally:
        numba.set_num_threads(previous)


class Blocks:
    """How a run is cut into blocks and how a block is run: Culling's, consecutive flat indices.

    A kind of blocks (cell culling's: :class:`~isoscale.optimizers.cells.CellBlocks`) gives the
    number of blocks, the designs of each (checked against a checkpoint's claims), the run's
    start (the first candidate and the probe poses), and a block's run, here or as a Dask task.
    """

    #: What the progress line calls the run.
    name = "culling"

    def __init__(self, problem: DesignProblem, size: int) -> None:
        self.problem = problem
        self.size = size
        self.count = -(-problem.size // size)  # exact beyond 2**53 designs

    def start(self, engine: CullingEngine, state: RunState) -> list[int]:
        """The run's first candidate into ``state``; returns the probe poses."""
        return engine.start(state)

    def range(self, block: int) -> tuple[int, int]:
        start = block * self.size
        return start, min(start + self.size, self.problem.size)

    def outside(self, block: int, index: int) -> str | None:
        """Why design ``index`` is not one of block ``block``'s (None: it is)."""
        start, stop = self.range(block)
        return None if start <= index < stop else f"designs {start:,} to {stop - 1:,}"

    def designs(self, block: int) -> int:
        """How many designs block ``block`` holds."""
        start, stop = self.range(block)
        return stop - start

    def run(
        self, engine: CullingEngine, block: int, best: tuple[float, int], probes: list[int]
    ) -> tuple[dict[str, Any], DesignRecord | None]:
        """Block ``block`` against ``best`` with ``engine`` (the run's, counting apart), here."""
        start, stop = self.range(block)
        return _cull(engine, block, start, stop, best, probes)

    def task(
        self, block: int, best: tuple[float, int], probes: list[int], rounds: Rounds
    ) -> tuple[Callable[..., dict[str, Any]], tuple[Any, ...]]:
        """The Dask task of block ``block`` (on one core): a function and its arguments after the problem."""
        start, stop = self.range(block)
        return cull_block, (block, start, stop, best, probes, rounds, 1)


class BlockRun:
    """Culling block by block (a ``client`` or a ``checkpoint``): the pre-pass and the first
    candidate with the run's ``engine``, then every block against the incumbent of its start.

    Parameters
    ----------
    engine : CullingEngine
        The run's: its problem, evaluator, rounds, display and callback.
    options : BlockOptions
    checkpoint : CheckpointRun or None
        The record of ``options.checkpoint``.
    kind : Blocks, optional
        The blocks and how each runs (default: Culling's, ``options.size`` designs each).
    """

    def __init__(
        self,
        engine: CullingEngine,
        options: BlockOptions,
        checkpoint: CheckpointRun | None,
        kind: Blocks | None = None,
    ) -> None:
        self.engine = engine
        self.problem = engine.problem
        self.client = options.client
        self.checkpoint = checkpoint
        self.kind = kind if kind is not None else Blocks(self.problem, options.size)
        self.blocks = self.kind.count

    def run(self, state: RunState) -> None:
        """Fill ``state`` as :meth:`CullingEngine.run` does, with ``blocks``, ``resumed`` and the
        evaluations made by the blocks (``block_evaluations``)."""
        evaluator = self.engine.evaluator
        record = self.checkpoint.record if self.checkpoint is not None else {"start": None, "blocks": {}}
        if self.checkpoint is not None:  # before anything runs or is written: a refused file stays as it is
            self._verify(record)
        if record["start"] is None:
            probes = self.kind.start(self.engine, state)
            record["start"] = {
                "best": list(state.incumbent),
                "probes": probes,
                "evaluations": evaluator.evaluations + state.prepass_evaluations,
                "candidates": state.candidates,
            }
            self._save(force=True)
        else:  # resumed: the pre-pass and the first candidate as recorded
            start = record["start"]
            probes = [int(p) for p in start["probes"]]
            state.best = (float(start["best"][0]), int(start["best"][1]))
            state.prepass_evaluations += int(start["evaluations"])
            state.candidates += int(start["candidates"])
        finished: dict[str, Any] = record["blocks"]
        state.blocks, state.resumed, state.block_evaluations, state.survivors = (
            self.blocks,
            len(finished),
            0,
            [0],
        )
        decided = 0  # the designs of the finished blocks (blocks of cells differ in size)
        for block, result in finished.items():
            self._merge(result, state)
            decided += self.kind.designs(int(block))
        # Lazily: memory independent of the number of blocks (10^9 blocks of a 10^12-design grid).
        pending = (k for k in range(self.blocks) if str(k) not in finished)

        def finish(result: dict[str, Any], found: DesignRecord | None = None) -> None:
            nonlocal decided
            finished[str(result["block"])] = result
            decided += self.kind.designs(int(result["block"]))
            self._merge(result, state, found)
            self._save()
            self._report(state, len(finished), decided)

        try:
            if self.client is None:
                # The blocks share the run's compiled pass, their evaluations counted apart.
                engine = CullingEngine(
                    self.problem, evaluator.counting_apart(), self.engine.rounds, prepass=False
                )
                for k in pending:
                    finish(*self.kind.run(engine, k, state.incumbent, probes))
            else:
                self._on_cluster(pending, probes, state, finish)
        finally:
            self._save(force=True)

    # -- checking a checkpoint --------------------------------------------------------------
    def _verify(self, record: dict[str, Any]) -> None:
        """Refuse (:class:`CheckpointError`, the file marked never to be written) a record whose
        fields are out of range, or whose claimed designs lie outside their block, break a
        constraint or do not rate the GII claimed when evaluated again over the workspace."""
        assert self.checkpoint is not None
        checkpoint = self.checkpoint.checkpoint
        where, name, problem = checkpoint.where, self.checkpoint.name, self.problem
        try:
            check_run(record, where, name, problem.size, problem.workspace.size, self.blocks)
            claims = self._claims(record, where, name)
            self._reevaluate(claims, where)
        except CheckpointError as error:
            raise checkpoint.refuse(error) from None

    def _claims(self, record: dict[str, Any], where: str, name: str) -> list[tuple[str, float, int]]:
        """``(key, GII, index)`` of every design the record claims, each checked to lie in its block."""
        claims = []
        if record["start"] is not None:
            gii, index = record["start"]["best"]
            claims.append((f"runs.{name}.start.best", float(gii), int(index)))
        for number, block in record["blocks"].items():
            if block["best"] is None:
                continue
            gii, index = block["best"]
            key = f"runs.{name}.blocks.{number}.best"
            outside = self.kind.outside(int(number), int(index))
            if outside is not None:
                raise CheckpointError(
                    f"{where}: {key} claims design {index:,}, which is not in block {number} "
                    f"({outside}); the file was edited: remove it to start afresh"
                )
            claims.append((key, float(gii), int(index)))
        return claims

    def _reevaluate(self, claims: list[tuple[str, float, int]], where: str) -> None:
        """Evaluate every claimed design again: it must satisfy the constraints and rate its GII
        to :data:`CLAIM_TOLERANCE` (one design per finished block that improved, and the start)."""
        evaluator = self.engine.evaluator.counting_apart()  # not counted in the run's nfev
        for first in range(0, len(claims), _CLAIMS_PER_PASS):
            chunk = claims[first : first + _CLAIMS_PER_PASS]
            indices = np.array([index for _, _, index in chunk], dtype=np.int64)
            allowed = self.problem.satisfies_constraints(indices)
            giis = evaluator.over_workspace(indices)[0].value  # (the problem's objective)
            for (key, claimed, index), ok, gii in zip(chunk, allowed, giis.tolist(), strict=True):
                if not ok:
                    raise CheckpointError(
                        f"{where}: {key} claims design {index:,}, which breaks a constraint; "
                        f"the file was edited: remove it to start afresh"
                    )
                if not abs(claimed - gii) <= CLAIM_TOLERANCE:
                    raise CheckpointError(
                        f"{where}: {key} claims GII {claimed!r} for design {index:,}, which rates "
                        f"{gii!r} evaluated again over the workspace (they must agree to "
                        f"{CLAIM_TOLERANCE:g}); the file was edited or corrupted, nothing was used: "
                        f"remove it to start afresh"
                    )

    # -- pieces ------------------------------------------------------------------------
    def _merge(self, result: dict[str, Any], state: RunState, found: DesignRecord | None = None) -> None:
        """Add a block's ``result`` (and the record of the design it ``found``, if known) to ``state``."""
        if result["best"] is not None:  # None: nothing in the block beat its incumbent
            state.offer(float(result["best"][0]), int(result["best"][1]), found)
        state.block_evaluations += int(result["evaluations"])
        state.interval_evaluations += int(result.get("interval_evaluations", 0))
        state.candidates += int(result["candidates"])
        state.iterations += int(result["iterations"])
        state.survivors[0] += int(result["survivors"])

    def _save(self, force: bool = False) -> None:
        if self.checkpoint is not None:
            self.checkpoint.save(force)

    def _report(self, state: RunState, done: int, decided: int) -> None:
        """Show ``done`` blocks finished, of ``decided`` designs in all."""
        pairs = max(1, decided * self.problem.workspace.size)
        pruned = 100 * (1 - min(1.0, state.block_evaluations / pairs))
        gii, index = state.incumbent
        self.engine.display.update(
            f"{self.kind.name}: blocks {done:,}/{self.blocks:,}, {pruned:.2f} % of pairs pruned",
            fraction=decided / self.problem.size,
            best=gii,
        )
        callback = self.engine.callback
        if callback is not None:
            nfev = state.prepass_evaluations + state.block_evaluations
            notify(callback, IntermediateResult(self.problem.params(index), gii, index, done, nfev, None))

    def _on_cluster(
        self,
        pending: Iterator[int],
        probes: list[int],
        state: RunState,
        finish: Callable[[dict[str, Any]], None],
    ) -> None:
        # Imported here: a run without a cluster (most runs) need not pay for asyncio's import.
        import asyncio
        import uuid

        from distributed import as_completed

        client = self.client
        # One core per block: a worker's tasks run on its threads side by side, and a worker
        # process that imported Numba before its environment was set would use every core.
        run = uuid.uuid4().hex[:12]
        try:
            [problem] = client.scatter([self.problem], broadcast=True, hash=False)
            workers = max(1, sum(client.nthreads().values()))
        except (TimeoutError, OSError, asyncio.CancelledError) as error:
            raise self._lost(error) from None
        queue = pending
        running = as_completed()

        def submit() -> None:
            block = next(queue, None)
            if block is not None:
                function, arguments = self.kind.task(block, state.incumbent, probes, self.engine.rounds)
                running.add(
                    client.submit(
                        function,
                        problem,
                        *arguments,
                        key=f"isoscale-block-{run}-{block}",
                        retries=2,
                    )
                )

        for _ in range(_BLOCKS_PER_WORKER * workers):
            submit()
        for future in running:
            try:
                result = future.result()
            except (Exception, asyncio.CancelledError) as error:
                if future.status == "error" and client.status == "running":
                    raise  # the block itself failed: its own error
                raise self._lost(error) from None
            finish(result)
            submit()

    def _lost(self, error: BaseException) -> SchedulerLost:
        kept = (
            f"; the checkpoint {str(self.checkpoint.path)!r} keeps the finished blocks: run again with it to resume"
            if self.checkpoint is not None
            else ""
        )
        return SchedulerLost(f"lost the Dask scheduler ({type(error).__name__}: {error}){kept}")
