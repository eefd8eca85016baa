"""Optimisers over gridded design spaces: Culling (paper, section II), cell culling, exhaustive search.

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
from .cells import CellCulling, cell_culling, has_design_enclosure
from .culling import Culling, cull
from .exhaustive import ExhaustiveSearch, exhaustive_search
from .result import OptimizeResult

__all__ = [
    "METHODS",
    "METHOD_NAMES",
    "CellCulling",
    "Culling",
    "ExhaustiveSearch",
    "IntermediateResult",
    "OptimizeResult",
    "cell_culling",
    "cull",
    "exhaustive_search",
    "optimize",
    "resolve_method",
]

#: The optimisers by name: with "auto", the methods study files and :func:`optimize` accept.
METHODS: dict[str, type[Culling] | type[CellCulling] | type[ExhaustiveSearch]] = {
    "culling": Culling,
    "cells": CellCulling,
    "exhaustive": ExhaustiveSearch,
}
#: Every method name: "auto" is cell culling where it applies, else Culling (:func:`resolve_method`).
METHOD_NAMES = ("auto", *METHODS)

# Options only per-design Culling takes: it runs by blocks (a cluster, a checkpoint), as the
# paper writes it, or with the compiled pass switched off.
_CULLING_ONLY = ("client", "checkpoint", "block_size", "checkpoint_interval", "paper", "compiled")


def _culling_options(options: dict[str, Any]) -> list[str]:
    """The options among ``options`` whose values ask for per-design Culling (not its defaults)."""
    asked = [k for k in ("client", "checkpoint", "block_size") if options.get(k) is not None]
    if options.get("paper"):
        asked.append("paper")
    if options.get("compiled") is False:
        asked.append("compiled")
    return asked


def resolve_method(method: str, problem: DesignProblem, options: dict[str, Any] | None = None) -> str:
    """The method ``"auto"`` stands for: ``"cells"`` when ``problem``'s model has a design
    enclosure (:func:`has_design_enclosure`), prefers cells (``Model.prefers_cells``: where the
    benchmarks show them faster) and no option asks for Culling's own (a cluster, a checkpoint,
    ...), else ``"culling"``; any other name is checked and returned."""
    check_name(method, METHOD_NAMES, "optimisation method")
    if method != "auto":
        return method
    given = _culling_options(options or {})
    cells = not given and problem.model.prefers_cells and has_design_enclosure(problem)
    return "cells" if cells else "culling"


def optimize(
    problem: DesignProblem, method: str = "auto", *, callback: Callback | None = None, **options: Any
) -> OptimizeResult:
    """The design of greatest GII in ``problem``'s design space (eq. 5).

    Parameters
    ----------
    problem : DesignProblem
    method : str
        ``"auto"`` (the default: ``"cells"`` where the model has a design enclosure and prefers
        cells, else ``"culling"``, see :func:`resolve_method`) or a key of :data:`METHODS`: ``"culling"``
        (:class:`Culling`), ``"cells"`` (:class:`CellCulling`) or ``"exhaustive"``
        (:class:`ExhaustiveSearch`); all give the same design and GII.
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
    method = resolve_method(method, problem, options)
    if method == "cells":
        given = _culling_options(options)
        if given:
            raise ValueError(
                f"method 'cells' runs in one process and takes no {', '.join(given)}: "
                f"use method 'culling' (or 'auto') for them"
            )
        options = {k: v for k, v in options.items() if k not in _CULLING_ONLY}  # their defaults
    return METHODS[method](problem, callback=callback, **options).solve()
