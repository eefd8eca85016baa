"""What the optimisers maximise (the GII, eq. 4, or another index) and require, with the bounds that keep them exact.

Culling stays exact for an index because, after any set of poses, it holds an upper bound of
each design's value over the whole workspace (eq. 6-8 for the GII):

- the GII: the least sigma_min seen over the greatest sigma_max seen (eq. 6-7);
- an index that is the least local value over the workspace (``worst_isotropy``,
  ``capability``, ``box_capability``, ``manipulability``): the least local value seen;
- an index that is the mean local value (``gci``, local values at most 1): the seen values'
  sum plus 1 for every pose not seen, over the number of poses.

Each objective keeps two numbers per design, ``(a, b)``, updated pose by pose, and says what
bound they give; the GII keeps eq. 6-7's pair. A design found infeasible at a pose (unreachable,
or singular: sigma_min <= 1e-12 sigma_max) is bounded by 0, as for the GII.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from .constraints import RELATIVE_TOLERANCE
from .formatting import shown
from .numerics.indices import INDICES, capability_from_extremes, find_index
from .numerics.isotropy import SINGULAR_RTOL, local_isotropy
from .numerics.scaling import Relation

__all__ = ["OBJECTIVES", "Objective", "Requirement", "objective_for", "requirement_for"]

#: The built-in objectives: the GII and the indices of :mod:`isoscale.numerics.indices` (a user's
#: registered index is one too, see :func:`~isoscale.numerics.indices.register_index`).
OBJECTIVES = ("gii", *INDICES)
# Objectives whose local value comes from the extreme singular values alone (the others: the matrix).
_FROM_EXTREMES = ("gii", "gci", "worst_isotropy", "capability")
#: What a mean's bound adds to the running sum's value (local values lie in [0, 1]).
_MEAN_MARGIN = 1e-12


@dataclass(frozen=True)
class Objective:
    """One objective of a problem: its local values and the bounds Culling prunes with.

    Attributes
    ----------
    name : str
        A name of :data:`OBJECTIVES`.
    reduce : {"gii", "min", "mean"}
        How the workspace's local values combine.
    relation : Relation
        The model's relation (capability's formula depends on it).
    task_size, actuator_size : int
        The numbers of task and actuator coordinates.
    """

    name: str
    reduce: Literal["gii", "min", "mean"]
    relation: Relation
    task_size: int
    actuator_size: int

    @property
    def needs_matrices(self) -> bool:
        """Whether the local value needs the whole normalised matrix, not only its extreme singular values."""
        return self.name not in _FROM_EXTREMES

    def local(
        self,
        sigma_min: NDArray[np.float64],
        sigma_max: NDArray[np.float64],
        matrices: NDArray[np.float64] | None = None,
    ) -> NDArray[np.float64]:
        """The local value at each pair, from its extreme singular values or its matrix.

        Parameters
        ----------
        sigma_min, sigma_max : ndarray, shape (...)
        matrices : ndarray, shape (..., r, c), optional
            The normalised matrices, for the indices that need them.

        Returns
        -------
        ndarray, shape (...)
            (Of the GII: the local isotropy, which the GII's bounds do not use.)
        """
        if self.name in ("gii", "gci", "worst_isotropy"):
            return local_isotropy(sigma_min, sigma_max)
        if self.name == "capability":
            return capability_from_extremes(
                sigma_min, sigma_max, self.relation, self.task_size, self.actuator_size
            )
        if matrices is None:
            raise ValueError(f"objective {self.name!r} needs the normalised matrices")
        # (A worker process loads an installed index here.)
        return find_index(self.name).local(matrices, self.relation)

    def start(self, count: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The bound state of ``count`` designs before any pose: ``(a, b)``, each shape (count,)."""
        # (The GII: sigma_min's upper bound, sigma_max's lower bound; a least value: no value
        # seen; a mean: no sum yet.)
        return np.full(count, 0.0 if self.reduce == "mean" else np.inf), np.zeros(count)

    def update(
        self,
        a: NDArray[np.float64],
        b: NDArray[np.float64],
        sigma_min: NDArray[np.float64],
        sigma_max: NDArray[np.float64],
        local: NDArray[np.float64],
        infeasible: NDArray[np.bool_],
        n_poses: int,
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The bound state after one more pose (each pose applied once per design).

        ``infeasible`` designs get the state whose bound is 0.
        """
        if self.reduce == "gii":
            return np.where(infeasible, 0.0, np.minimum(a, sigma_min)), np.maximum(b, sigma_max)
        if self.reduce == "min":
            return np.where(infeasible, 0.0, np.minimum(a, local)), b
        # The mean: a is the sum of (local - 1) over the poses seen (0 before any), -inf when infeasible.
        return np.where(infeasible, -np.inf, a + (local - 1.0)), b

    def bound(self, a: NDArray[np.float64], b: NDArray[np.float64], n_poses: int) -> NDArray[np.float64]:
        """An upper bound of each design's value over the whole workspace (0: infeasible)."""
        if self.reduce == "gii":
            with np.errstate(divide="ignore", invalid="ignore"):
                return np.where(b > 0, a / b, np.where(a > 0, np.inf, 0.0))
        if self.reduce == "min":
            return a
        # (A margin of 1e-12 over the rounding of the running sum: the bound never falls below
        # the mean as the values' own mean computes it.)
        return np.where(a == -np.inf, 0.0, np.maximum(1.0 + a / n_poses, 0.0) + _MEAN_MARGIN)

    def dead(self, a: NDArray[np.float64]) -> NDArray[np.bool_]:
        """Designs already proved infeasible (their state's bound is 0 whatever comes)."""
        return a == 0.0 if self.reduce != "mean" else a == -np.inf

    def values(
        self,
        sigma_min: NDArray[np.float64],
        sigma_max: NDArray[np.float64],
        local: NDArray[np.float64],
        valid: NDArray[np.bool_],
    ) -> tuple[NDArray[np.float64], NDArray[np.bool_], NDArray[np.intp], NDArray[np.intp]]:
        """Each design's value over the whole workspace, whether it is feasible, and the two poses
        that bound it best.

        Parameters
        ----------
        sigma_min, sigma_max, local : ndarray, shape (k, n_poses)
        valid : ndarray of bool, shape (k, n_poses)

        Returns
        -------
        values : ndarray, shape (k,)
            0 for a design unreachable or singular at a pose.
        feasible : ndarray of bool, shape (k,)
            Reachable and not singular at every pose.
        first, second : ndarray of int, shape (k,)
            Poses to bound other designs with: the GII's extreme poses; the least local value's
            pose (and the next least) for the other indices.
        """
        feasible = valid.all(axis=-1) & ~np.any(sigma_min <= SINGULAR_RTOL * sigma_max, axis=-1)
        if self.reduce == "gii":
            first, second = np.argmin(sigma_min, axis=-1), np.argmax(sigma_max, axis=-1)
            low = np.take_along_axis(sigma_min, first[..., None], -1)[..., 0]
            high = np.take_along_axis(sigma_max, second[..., None], -1)[..., 0]
            values = local_isotropy(low, high)
        else:
            order = np.argsort(local, axis=-1, kind="stable")
            first = order[..., 0]
            second = order[..., min(1, order.shape[-1] - 1)]
            values = local.min(axis=-1) if self.reduce == "min" else local.mean(axis=-1)
        return np.where(feasible, values, 0.0), feasible, first, second


def objective_for(name: str, relation: Relation, task_size: int, actuator_size: int) -> Objective:
    """The objective ``name`` (a key of :data:`OBJECTIVES`) of a model of ``relation`` and sizes."""
    if name != "gii":
        try:
            index = find_index(name)
        except ValueError:
            raise ValueError(f"objective must be one of {['gii', *INDICES]}, got {shown(name)}") from None
    reduce: Literal["gii", "min", "mean"] = "gii" if name == "gii" else index.reduce
    return Objective(name, reduce, Relation(relation), task_size, actuator_size)


@dataclass(frozen=True)
class Requirement:
    """A requirement on an index of a design: ``capability >= 1``, ``worst_isotropy >= 0.1``.

    A design that breaks one is infeasible (its value 0), counted with the reason
    ``"requirement"``. Comparisons allow for rounding as constraints do
    (:data:`~isoscale.constraints.RELATIVE_TOLERANCE` of the threshold's magnitude).

    Attributes
    ----------
    index : Objective
        The index required.
    operator : {">=", "<="}
    threshold : float
    """

    index: Objective
    operator: Literal[">=", "<="]
    threshold: float

    @property
    def text(self) -> str:
        return f"{self.index.name} {self.operator} {self.threshold:g}"

    def met(self, values: NDArray[np.float64]) -> NDArray[np.bool_]:
        """Where the index's values (over the whole workspace) meet it."""
        tolerance = RELATIVE_TOLERANCE * abs(self.threshold)
        if self.operator == ">=":
            return values >= self.threshold - tolerance
        return values <= self.threshold + tolerance

    def broken_early(self, bound: NDArray[np.float64]) -> NDArray[np.bool_]:
        """Designs whose upper bound (of the poses seen) already breaks a ``>=`` requirement."""
        if self.operator != ">=":
            return np.zeros(bound.shape, dtype=bool)
        return bound < self.threshold - RELATIVE_TOLERANCE * abs(self.threshold)


def requirement_for(
    name: str, rule: object, relation: Relation, task_size: int, actuator_size: int
) -> Requirement:
    """A requirement from an index name and a rule such as ``">= 1"`` (``[requirements]`` of a study).

    Raises
    ------
    ValueError
        Naming the index: an unknown index, a rule that is not ``>= number`` or ``<= number``.
    """
    if name != "gii":
        try:
            find_index(name)
        except ValueError:
            raise ValueError(f"requirement on {shown(name)}: the indices are {['gii', *INDICES]}") from None
    text = rule.strip() if isinstance(rule, str) else None
    operator = text[:2] if text is not None else None
    try:
        threshold = float(text[2:]) if text is not None and operator in (">=", "<=") else math.nan
    except ValueError:
        threshold = math.nan
    if operator not in (">=", "<=") or not math.isfinite(threshold):
        raise ValueError(
            f"requirement on {name!r} must be a string '>= number' or '<= number', got {shown(rule)}"
        )
    index = objective_for(name, relation, task_size, actuator_size)
    return Requirement(index, operator, threshold)  # type: ignore[arg-type]
