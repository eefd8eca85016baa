"""What every optimiser shares: the intermediate result its callback receives, stopping, and
the options that only per-design Culling takes (which the other methods refuse)."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from ..problem import DesignProblem

__all__ = [
    "CULLING_ONLY",
    "Callback",
    "IntermediateResult",
    "Stopped",
    "check_problem",
    "culling_options_asked",
    "notify",
    "refuse_culling_options",
]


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


#: The options only per-design Culling takes: it runs by blocks (a cluster, a checkpoint), as the
#: paper writes it, or with the compiled pass switched off. Cell culling takes the block options
#: too (it runs by blocks of root cells); exhaustive search takes none.
CULLING_ONLY = ("client", "checkpoint", "block_size", "checkpoint_interval", "paper", "compiled")
# Of them, those that run by blocks.
BLOCK_OPTIONS = ("client", "checkpoint", "block_size")


def culling_options_asked(options: Mapping[str, Any], blocks: bool = True) -> list[str]:
    """The options among ``options`` whose values ask for per-design Culling (not its defaults);
    without ``blocks``, only those no other method takes (``paper``, ``compiled``: not the block
    options, which cell culling takes)."""
    asked = [k for k in BLOCK_OPTIONS if options.get(k) is not None] if blocks else []
    if options.get("paper"):
        asked.append("paper")
    if options.get("compiled") is False:
        asked.append("compiled")
    return asked


def refuse_culling_options(method: str, options: Mapping[str, Any]) -> None:
    """Check ``options``, options of per-design Culling given to ``method``, which takes none of
    them: any other name is a TypeError, at their defaults they ask for nothing (ignored), other
    values are a ValueError."""
    unknown = [k for k in options if k not in CULLING_ONLY]
    if unknown:
        raise TypeError(f"method {method!r} got an unexpected keyword argument {unknown[0]!r}")
    asked = culling_options_asked(options)
    if asked:
        blocks = [k for k in asked if k in BLOCK_OPTIONS]
        why = (
            f" ({', '.join(blocks)} run Culling by blocks, and cell culling by root cells)" if blocks else ""
        )
        runs = " runs in one process and" if blocks else ""
        raise ValueError(
            f"method {method!r}{runs} takes no {', '.join(asked)}{why}: "
            f"use method 'culling' (or 'auto') for them"
        )
