"""Optimisers over gridded design spaces: Culling (paper, section II), cell culling, exhaustive search.

In the manner of :func:`scipy.optimize.minimize`: :func:`optimize` runs a
method by name; each method is a class taking the problem and keyword
options, whose ``solve()`` returns an :class:`OptimizeResult`; :func:`cull` and
:func:`exhaustive_search` are thin functions over them.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ..numerics.validation import check_choice, check_name
from ..problem import DesignProblem
from .base import Callback, IntermediateResult, culling_options_asked
from .cells import CellCulling, cell_culling, cells_refusal, has_design_enclosure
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
    "auto_method",
    "cell_culling",
    "check_method",
    "cull",
    "exhaustive_search",
    "optimize",
    "optimizer",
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


def check_method(method: str, key: str | None = None) -> str:
    """``method``, checked to be a name of :data:`METHOD_NAMES` (the one check of a method's name).

    Raises
    ------
    ValueError
        ``"unknown optimisation method ..."`` with the closest name; with ``key`` (where the
        name was read, e.g. ``"optimizer.method"``), ``"<key> must be one of [...]"``.
    """
    if key is not None:
        return check_choice(method, METHOD_NAMES, key)
    return check_name(method, METHOD_NAMES, "optimisation method")


def auto_method(problem: DesignProblem, options: Mapping[str, Any] | None = None) -> tuple[str, str]:
    """The method ``"auto"`` stands for on ``problem`` with ``options``, and why.

    ``"cells"`` when no option asks for per-design Culling's own (``paper``, ``compiled=False``),
    the model has a design enclosure (:func:`has_design_enclosure`) and prefers cells
    (``Model.prefers_cells``: where the benchmarks show them faster, from
    ``Model.cells_from_designs`` designs on); else ``"culling"``. A cluster or a checkpoint
    changes nothing: both methods run by blocks with them.
    """
    asked = culling_options_asked(options or {}, blocks=False)
    if asked:
        return "culling", f"{', '.join(asked)} ask for it"
    if not has_design_enclosure(problem):
        return "culling", "the model has no design enclosure"
    why = cells_refusal(problem)
    if why is not None:
        return "culling", why
    model = problem.model
    if not model.prefers_cells:
        return "culling", "Culling is faster for this model"
    if problem.size < model.cells_from_designs:
        return "culling", f"Culling is as fast for this model below {model.cells_from_designs:,} designs"
    return "cells", "the model has a design enclosure and prefers cells"


def resolve_method(method: str, problem: DesignProblem, options: Mapping[str, Any] | None = None) -> str:
    """The method ``method`` runs on ``problem`` with ``options``: for ``"auto"`` that of
    :func:`auto_method`; any other name is checked and returned."""
    check_method(method)
    return auto_method(problem, options)[0] if method == "auto" else method


def optimizer(
    problem: DesignProblem, method: str = "auto", *, callback: Callback | None = None, **options: Any
) -> Culling | CellCulling | ExhaustiveSearch:
    """The optimiser :func:`optimize` runs, made (its options checked) but not run."""
    return METHODS[resolve_method(method, problem, options)](problem, callback=callback, **options)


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
        The method's options (see its class; each method checks its own, and takes those of
        per-design Culling only at their defaults).

    Returns
    -------
    OptimizeResult
    """
    return optimizer(problem, method, callback=callback, **options).solve()
