"""Exhaustive search: the reference every other optimiser must agree with."""

from __future__ import annotations

import time

import numpy as np

from ..problem import DesignProblem
from .evaluator import PairEvaluator
from .progress import Progress
from .result import OptimizeResult, best_design_result, no_allowed_design_result

__all__ = ["exhaustive_search"]


def exhaustive_search(
    problem: DesignProblem,
    *,
    chunk_size: int = 1024,
    progress: bool = False,
    compiled: bool | None = None,
    stop_after: int | None = None,
) -> OptimizeResult:
    """Evaluate every design at every pose and return the one of greatest GII (eq. 5).

    Parameters
    ----------
    problem : DesignProblem
    chunk_size : int
        Designs per pass (memory: about 90 bytes x chunk_size x |W|).
    progress : bool
        Show a progress line on stderr.
    compiled : bool, optional
        Force (True) or forbid (False) the fused compiled pass; default: use it
        when the model has one.
    stop_after : int, optional
        Search only the first ``stop_after`` designs (for timing a slice).

    Returns
    -------
    OptimizeResult
        Ties in GII go to the lowest flat index. Designs that violate a
        constraint are skipped, never evaluated.
    """
    start = time.perf_counter()
    evaluator = PairEvaluator(problem, compiled=compiled)
    display = Progress(progress)
    size = problem.size if stop_after is None else min(problem.size, int(stop_after))
    best_index, best_gii, iterations = -1, -np.inf, 0
    try:
        for first in range(0, size, chunk_size):
            indices = np.arange(first, min(first + chunk_size, size), dtype=np.int64)
            indices = indices[problem.satisfies_constraints(indices)]
            iterations += 1
            if indices.size == 0:
                continue
            gii = evaluator.global_isotropy(indices).gii
            k = int(np.argmax(gii))  # first of equal maxima: the lowest index
            if gii[k] > best_gii:
                best_index, best_gii = int(indices[k]), float(gii[k])
            display.update(f"exhaustive: {first + indices.size:,}/{size:,} designs, best GII {best_gii:.4f}")
    finally:
        display.close()
    if best_index < 0:
        return no_allowed_design_result(
            problem,
            nfev=0,
            nit=iterations,
            candidates=0,
            seconds=time.perf_counter() - start,
            method="exhaustive",
        )
    evaluations = evaluator.evaluations
    return best_design_result(
        problem,
        evaluator.global_isotropy(np.array([best_index])),
        best_index,
        nfev=evaluations,
        nit=iterations,
        candidates=evaluations // problem.workspace.size,
        survivors=[],
        seconds=time.perf_counter() - start,
        method="exhaustive",
    )
