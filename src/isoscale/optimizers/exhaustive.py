"""Exhaustive search: the reference every other optimiser must agree with."""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from ..problem import DesignProblem
from .base import Callback, IntermediateResult, Stopped, check_problem, notify, refuse_culling_options
from .evaluator import DesignRecord, PairEvaluator, announce_compiling
from .progress import Progress, percent
from .result import OptimizeResult, best_design_result, no_allowed_design_result, stopped_by_callback

__all__ = ["ExhaustiveSearch", "exhaustive_search"]


class ExhaustiveSearch:
    """Evaluate every design at every pose; the one of greatest GII wins (eq. 5).

    The reference every other optimiser must agree with: ties go to the lowest
    flat index, designs that violate a constraint are skipped, never evaluated.

    Parameters
    ----------
    problem : DesignProblem
    chunk_size : int
        Designs per iteration (memory: about 90 bytes x chunk_size x |W|).
    progress : bool or Progress
        Show a progress line on stderr (designs evaluated, best GII, elapsed time and ETA), or
        on this :class:`~isoscale.optimizers.progress.Progress` (a sweep's, shared by its steps).
    compiled : bool, optional
        Force (True) or forbid (False) the fused compiled pass; default: use it
        when the model has one.
    stop_after : int, optional
        Search only the first ``stop_after`` designs (for timing a slice).
    callback : callable, optional
        ``callback(intermediate_result)`` after every chunk of designs (an
        :class:`~isoscale.optimizers.base.IntermediateResult`); raising
        ``StopIteration`` ends the run with the best design so far and
        ``success=False``.
    **culling_options
        Options of per-design Culling only (``client``, ``checkpoint``, ``paper``, ...): taken
        at their defaults, which ask for nothing; any other value is a ValueError.
    """

    def __init__(
        self,
        problem: DesignProblem,
        *,
        chunk_size: int = 1024,
        progress: bool | Progress = False,
        compiled: bool | None = None,
        stop_after: int | None = None,
        callback: Callback | None = None,
        **culling_options: Any,
    ) -> None:
        refuse_culling_options("exhaustive", culling_options)
        self.problem = check_problem(problem)
        if int(chunk_size) < 1:
            raise ValueError(f"chunk_size must be at least 1, got {chunk_size!r}")
        self.chunk_size = int(chunk_size)
        self.progress = progress
        self.compiled = compiled
        self.stop_after = stop_after
        self.callback = callback

    def solve(self) -> OptimizeResult:
        """Run to the end (or until the callback stops it) and return the optimum."""
        problem = self.problem
        start = time.perf_counter()
        evaluator = PairEvaluator(problem, compiled=self.compiled)
        display = Progress.of(self.progress)
        announce_compiling(display, problem.model.name, evaluator.kernels())
        evaluator.load()
        size = problem.size if self.stop_after is None else min(problem.size, int(self.stop_after))
        best_index, best_gii, iterations, stopped = -1, -np.inf, 0, False
        record: DesignRecord | None = None  # the best design's, from its chunk
        try:
            for first in range(0, size, self.chunk_size):
                indices = np.arange(first, min(first + self.chunk_size, size), dtype=np.int64)
                indices = indices[problem.satisfies_constraints(indices)]
                iterations += 1
                if indices.size:
                    scores, values = evaluator.over_workspace(indices)
                    k = int(np.argmax(scores.value))  # first of equal maxima: the lowest index
                    if scores.value[k] > best_gii:
                        best_index, best_gii = int(indices[k]), float(scores.value[k])
                        record = values.row(k, best_index)
                done = min(first + self.chunk_size, size)
                display.update(
                    f"exhaustive: {percent(done / size)} of designs ({done:,}/{size:,})",
                    fraction=done / size,
                    best=best_gii if best_index >= 0 else None,
                )
                if self.callback is not None and best_index >= 0:
                    state = IntermediateResult(
                        problem.params(best_index), best_gii, best_index, iterations, evaluator.evaluations
                    )
                    notify(self.callback, state)
        except Stopped:
            stopped = True
        finally:
            display.close()
        stats = {
            "nfev": evaluator.evaluations,
            "nit": iterations,
            "candidates": evaluator.evaluations // problem.workspace.size,
            "survivors": [],
            "seconds": time.perf_counter() - start,
            "load_seconds": evaluator.load_seconds,
            "method": "exhaustive",
        }
        if record is None:
            return no_allowed_design_result(problem, **stats)
        result = best_design_result(
            problem,
            record.isotropy(),
            best_index,
            value=best_gii,
            analyse_infeasible=not stopped,
            local_isotropy=record.local_isotropy(),
            **stats,
        )
        return stopped_by_callback(result) if stopped else result


def exhaustive_search(problem: DesignProblem, **options: Any) -> OptimizeResult:
    """Evaluate every design at every pose and return the one of greatest GII (eq. 5).

    A thin function over :class:`ExhaustiveSearch`, which documents the options.

    Returns
    -------
    OptimizeResult
        Ties in GII go to the lowest flat index. Designs that violate a
        constraint are skipped, never evaluated.
    """
    return ExhaustiveSearch(problem, **options).solve()
