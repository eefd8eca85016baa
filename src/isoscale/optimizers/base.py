"""What every optimiser shares: the intermediate result its callback receives, and stopping."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from ..problem import DesignProblem

__all__ = ["Callback", "IntermediateResult", "Stopped", "check_problem", "notify"]


@dataclass(frozen=True)
class IntermediateResult:
    """The state of a run after an iteration, given to its ``callback``.

    Attributes
    ----------
    x : dict of str to float
        The best design so far (design-space parameters, then fixed ones).
    fun : float
        Its GII.
    index : int
        Its flat index in the design space.
    nit : int
        Iterations done.
    nfev : int
        Matrix evaluations made so far.
    survivors : int or None
        Designs not yet ruled out (Culling), None where the method has no such count.
    """

    x: dict[str, float]
    fun: float
    index: int
    nit: int
    nfev: int
    survivors: int | None = None


Callback = Callable[[IntermediateResult], object]


class Stopped(Exception):
    """Raised inside an optimiser when its callback raised StopIteration."""


def notify(callback: Callback, state: IntermediateResult) -> None:
    """Call ``callback(state)``; a StopIteration from it ends the run (as :class:`Stopped`)."""
    try:
        callback(state)
    except StopIteration:
        raise Stopped from None


def check_problem(problem: object) -> DesignProblem:
    """``problem``, checked to be a :class:`~isoscale.problem.DesignProblem` (every optimiser's first argument)."""
    if not isinstance(problem, DesignProblem):
        raise ValueError(f"problem must be a DesignProblem, got {problem!r}")
    return problem
