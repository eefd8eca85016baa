"""Optimisers over gridded design spaces: Culling (paper, section II) and exhaustive search.

In the manner of :func:`scipy.optimize.minimize`: :func:`optimize` runs a
method by name; each method is a class taking the problem and keyword
options, whose ``solve()`` returns an :class:`OptimizeResult`; :func:`cull` and
:func:`exhaustive_search` are thin functions over them.
"""

from __future__ import annotations

from typing import Any

from ..numerics.validation import check_name
from ..problem import DesignProblem
from .base import Callback, IntermediateResult
from .culling import Culling, cull
from .exhaustive import ExhaustiveSearch, exhaustive_search
from .result import OptimizeResult

__all__ = [
    "METHODS",
    "Culling",
    "ExhaustiveSearch",
    "IntermediateResult",
    "OptimizeResult",
    "cull",
    "exhaustive_search",
    "optimize",
]

#: The optimisers by name: the one list study files and :func:`optimize` accept.
METHODS: dict[str, type[Culling] | type[ExhaustiveSearch]] = {
    "culling": Culling,
    "exhaustive": ExhaustiveSearch,
}


def optimize(
    problem: DesignProblem, method: str = "culling", *, callback: Callback | None = None, **options: Any
) -> OptimizeResult:
    """The design of greatest GII in ``problem``'s design space (eq. 5).

    Parameters
    ----------
    problem : DesignProblem
    method : str
        A key of :data:`METHODS`: ``"culling"`` (:class:`Culling`, the default)
        or ``"exhaustive"`` (:class:`ExhaustiveSearch`); both give the same
        design and GII.
    callback : callable, optional
        ``callback(intermediate_result)`` after every iteration once there is a
        best design (Culling: after its first pass, ``nit = 0``, and each round;
        exhaustive search: after each chunk) with an :class:`IntermediateResult`
        (the best design so far, its GII, the iterations and evaluations so
        far); raising ``StopIteration`` ends the run with that design and
        ``success=False``.
    **options
        The method's options (see its class).

    Returns
    -------
    OptimizeResult
    """
    check_name(method, METHODS, "optimisation method")
    return METHODS[method](problem, callback=callback, **options).solve()
