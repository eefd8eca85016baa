"""Culling: the exact optimum of a gridded design space (paper, section II), design by design.

The front-end over :mod:`.engine` (where the algorithm and its improvements are written): it
owns and checks Culling's options, and runs the engine in one piece or, with a cluster or a
checkpoint, block by block (:mod:`.blocks`).
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

from ..problem import DesignProblem
from .base import Callback, Stopped, check_problem
from .blocks import BlockOptions, BlockRun, CheckpointRun, by_blocks
from .engine import CullingEngine, NoAllowedDesign, Rounds, RunState, run_result
from .evaluator import PairEvaluator, announce_compiling
from .progress import Progress
from .result import OptimizeResult, no_allowed_design_result

__all__ = ["Culling", "NoAllowedDesign", "cull"]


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
        self.problem = check_problem(problem)
        self.prepass = prepass and not paper
        self.rounds = Rounds.checked(max_candidates, chunk_size, compiled, paper)
        self.progress = progress
        self.callback = callback
        # (the block runner's options, checked by it)
        self.blocks = BlockOptions(client, checkpoint, block_size, checkpoint_interval)

    def solve(self) -> OptimizeResult:
        """Run to the end (or until the callback stops it) and return the optimum."""
        started = time.perf_counter()
        evaluator = PairEvaluator(self.problem, compiled=self.rounds.compiled)
        display = Progress.of(self.progress)
        announce_compiling(display, self.problem.model.name, evaluator.kernels())
        evaluator.load()
        method = "culling (paper)" if self.rounds.paper else "culling"
        engine = CullingEngine(
            self.problem,
            evaluator,
            self.rounds,
            prepass=self.prepass,
            display=display,
            callback=self.callback,
        )
        state = RunState()
        stopped = False
        try:
            if self.blocks.wanted:
                BlockRun(engine, self.blocks, self._checkpoint_run()).run(state)
                method += " " + by_blocks(state.blocks)
            else:
                engine.run(state)
        except NoAllowedDesign:
            return no_allowed_design_result(
                self.problem,
                nfev=0,
                nit=0,
                candidates=0,
                seconds=time.perf_counter() - started,
                load_seconds=evaluator.load_seconds,
                method=method,
            )
        except Stopped:
            stopped = True
        finally:
            display.close()
        return run_result(
            self.problem,
            evaluator,
            state,
            started,
            stopped,
            method,
            blocks=state.blocks,
            resumed=state.resumed,
        )

    def _checkpoint_run(self) -> CheckpointRun | None:
        checkpoint = self.blocks.checkpoint
        if checkpoint is None or isinstance(checkpoint, CheckpointRun):
            return checkpoint
        # What shapes the blocks and their answers: a file of other settings is refused.
        options = self.rounds.as_dict() | {"block_size": self.blocks.size, "prepass": self.prepass}
        return CheckpointRun.for_problem(
            checkpoint, self.problem, options, self.blocks.checkpoint_interval, method="culling"
        )


def cull(problem: DesignProblem, **options: Any) -> OptimizeResult:
    """Maximise the GII over a gridded design space with the Culling algorithm.

    Parameters
    ----------
    problem : DesignProblem
    **options
        Passed to :class:`Culling` (``prepass``, ``max_candidates``,
        ``chunk_size``, ``progress``, ``compiled``, ``paper``, ``callback``, ...).

    Returns
    -------
    OptimizeResult
        The same design and GII as :func:`~isoscale.optimizers.exhaustive_search`.
    """
    return Culling(problem, **options).solve()
