"""Indices of a design on its normalised matrix: isotropy, conditioning, capability, manipulability.

Every index is computed on the normalised matrix ``Jhat`` (or ``Dhat``) of
:func:`~isoscale.numerics.scaling.normalized_matrix` at each workspace pose, so that it is
unitless and means the same for every mechanism: ``Jhat`` maps percentages of the actuators'
maxima to percentages of the task's demanded maxima (or back), and "percentages are always
unity bounded".

Local indices, at one pose, with ``sigma_1 >= ... >= sigma_k`` the singular values of the
normalised matrix (``k = min(n, m)``):

- local isotropy ``sigma_k / sigma_1`` (the inverse condition number, section II);
- capability (below);
- manipulability ``sigma_1 sigma_2 ... sigma_k`` (Yoshikawa 1985, on the normalised matrix),
  and its ``k``-th root, the geometric mean of the singular values.

**Capability.** The task demands every task vector ``t`` with ``|t| <= 1`` (the ``S_T``
ellipsoid, in percentages); the actuators give every ``a`` with ``|a| <= 1`` (the ``S_J``
ellipsoid). The capability ``c`` is the largest factor such that every demand scaled by ``c`` is
delivered: ``c >= 1`` means the actuators do the task at that pose, and ``1 / c`` is the factor
by which every actuator must be scaled to just do it. Which way the normalised matrix maps
decides its formula (see :class:`~isoscale.numerics.scaling.Relation`):

- PARALLEL, ``f_hat = Jhat^T tau_hat`` with ``Jhat^T = S_T^-1 J^T S_J`` (eq. 9-12), and
  VELOCITY, ``xdot_hat = Jhat qdot_hat`` (eq. 1): the matrix maps actuators to the task, the
  actuators' ball to an ellipsoid whose least semi-axis is ``sigma_n`` (``n`` task coordinates;
  0 with fewer actuators than task coordinates): ``c = sigma_n``.
- SERIAL, ``tau_hat = Jhat^T f_hat`` with ``Jhat^T = S_J^-1 J^T S_T`` (eq. 28-30), and MASS,
  ``f_hat = Dhat xddot_hat`` (eq. 25-27): the matrix maps the task to the actuators, and the
  largest actuator percentage any unit demand needs is ``sigma_1``: ``c = 1 / sigma_1``.

**Box capability.** Actuator limits are usually independent (each ``|a_i| <= 1``: a box, not a
ball), which the ellipsoidal capability treats conservatively. Exactly:

- task to actuators (SERIAL, MASS): the largest ``|a_i|`` over unit demands is the 2-norm of
  row ``i``, so ``c_box = 1 / max_i |row_i|``;
- actuators to task (PARALLEL, VELOCITY): the deliverable set is the zonotope ``A [-1, 1]^m``,
  and ``c_box`` is the radius of the largest ball about 0 inside it: the least distance to a
  facet, ``min_u sum_j |u . a_j|`` over the unit normals ``u`` of the facets (each normal to
  ``n - 1`` independent columns ``a_j``).

Global indices reduce the local values over the workspace: ``gii`` (eq. 4,
:func:`~isoscale.numerics.isotropy.global_isotropy_index`), ``gci`` the mean local isotropy,
``worst_isotropy`` its least value, and the least capability, box capability and manipulability.
A design that does not reach every pose has every index 0.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .isotropy import SINGULAR_RTOL
from .scaling import Relation
from .validation import check_finite

__all__ = [
    "INDEX_ENTRY_POINT_GROUP",
    "INDICES",
    "Index",
    "box_capability",
    "capability",
    "capability_from_extremes",
    "find_index",
    "global_index",
    "local_index",
    "manipulability",
    "register_index",
    "singular_values",
]

#: Relations whose normalised matrix maps the actuators' percentages to the task's.
ACTUATORS_TO_TASK = (Relation.PARALLEL, Relation.VELOCITY)


def singular_values(matrices: ArrayLike) -> NDArray[np.float64]:
    """All singular values of a stack of matrices, in descending order.

    Parameters
    ----------
    matrices : array_like, shape (..., n, m)

    Returns
    -------
    ndarray, shape (..., min(n, m))
    """
    matrices = check_finite(matrices, "matrices", ndim=2)
    return np.asarray(np.linalg.svd(matrices, compute_uv=False), dtype=np.float64)


def capability_from_extremes(
    sigma_min: ArrayLike, sigma_max: ArrayLike, relation: Relation | str, task_size: int, actuator_size: int
) -> NDArray[np.float64]:
    """:func:`capability` from the extreme singular values (``sigma_min`` the min(r, c)-th).

    An actuators-to-task matrix (task x actuators) has ``sigma_n`` as its least singular value
    when it has n of them (at least as many actuators as task coordinates), else 0; a
    task-to-actuators matrix gives ``1 / sigma_1``.
    """
    sigma_min, sigma_max = np.asarray(sigma_min, dtype=np.float64), np.asarray(sigma_max, dtype=np.float64)
    if Relation(relation) in ACTUATORS_TO_TASK:
        return sigma_min if actuator_size >= task_size else np.zeros_like(sigma_min)
    with np.errstate(divide="ignore"):
        return 1.0 / sigma_max


def capability(matrices: ArrayLike, relation: Relation | str) -> NDArray[np.float64]:
    """The capability of normalised matrices: the demand scale the actuators' ball delivers.

    Parameters
    ----------
    matrices : array_like, shape (..., r, c)
        Normalised matrices as :func:`~isoscale.numerics.scaling.normalized_matrix` returns them.
    relation : Relation or str

    Returns
    -------
    ndarray, shape (...)
        ``sigma_n`` (PARALLEL, VELOCITY; 0 with fewer actuators than task coordinates) or
        ``1 / sigma_1`` (SERIAL, MASS; infinite for a zero matrix). See the module notes.
    """
    from .singular_values import extreme_singular_values  # (imports Numba: on first use only)

    relation = Relation(relation)
    matrices = check_finite(matrices, "matrices", ndim=2)
    rows, columns = matrices.shape[-2:]
    # (Rows x columns: task x actuators from actuators to task, actuators x task the other way.)
    task, actuators = (rows, columns) if relation in ACTUATORS_TO_TASK else (columns, rows)
    return capability_from_extremes(*extreme_singular_values(matrices), relation, task, actuators)


def box_capability(matrices: ArrayLike, relation: Relation | str) -> NDArray[np.float64]:
    """The capability with independent actuator limits (each ``|a_i| <= 1``): exact, see the module notes.

    Parameters
    ----------
    matrices : array_like, shape (..., r, c)
    relation : Relation or str

    Returns
    -------
    ndarray, shape (...)
        Never below :func:`capability` (the box holds the ball).
    """
    relation = Relation(relation)
    matrices = check_finite(matrices, "matrices", ndim=2)
    if relation not in ACTUATORS_TO_TASK:  # rows: actuators; columns: task coordinates
        with np.errstate(divide="ignore"):
            return 1.0 / np.linalg.norm(matrices, axis=-1).max(axis=-1)
    n, m = matrices.shape[-2:]
    if m < n:
        return np.zeros(matrices.shape[:-2])
    if n == 1:
        return np.abs(matrices[..., 0, :]).sum(axis=-1)
    return _parallelepiped_inradius(matrices) if m == n else _zonotope_inradius(matrices)


def _zonotope_inradius(matrices: NDArray[np.float64]) -> NDArray[np.float64]:
    """The radius of the largest ball about 0 in ``A [-1, 1]^m``, ``(..., n, m)`` with ``m >= n``."""
    # Facets of the zonotope: normal to n - 1 independent columns; their distance from 0 is the
    # support sum_j |u . a_j| of the unit normal u.
    n, m = matrices.shape[-2:]
    radius = np.full(matrices.shape[:-2], np.inf)
    scale = np.abs(matrices).max(axis=(-2, -1), keepdims=True)[..., 0]
    for subset in itertools.combinations(range(m), n - 1):
        spanning = np.swapaxes(matrices[..., :, list(subset)], -1, -2)  # (..., n - 1, n)
        _, sigma, vt = np.linalg.svd(spanning)
        normal = vt[..., -1, :]  # (..., n): orthogonal to the subset's columns
        independent = sigma[..., -1] > SINGULAR_RTOL * np.maximum(sigma[..., 0], scale[..., 0])
        support = np.abs(np.einsum("...i,...ij->...j", normal, matrices)).sum(axis=-1)
        radius = np.where(independent, np.minimum(radius, support), radius)
    # No n - 1 independent columns: the zonotope is flat, holding no ball.
    return np.where(np.isfinite(radius), radius, 0.0)


def _parallelepiped_inradius(matrices: NDArray[np.float64]) -> NDArray[np.float64]:
    """The box capability of square matrices ``(..., n, n)``: the facet opposite column ``k`` of
    the parallelepiped ``A [-1, 1]^n`` lies ``1 / |row_k(A^-1)|`` from 0 (its normal is that row);
    0 for a singular ``A``. One inverse instead of ``n`` SVDs of the general facet enumeration
    (a million 6 x 6 matrices: about 4 s instead of 36 s)."""
    from .singular_values import extreme_singular_values  # (imports Numba: on first use only)

    n = matrices.shape[-1]
    sigma_min, sigma_max = extreme_singular_values(matrices)
    # (Flattened and einsum reductions: NumPy's reductions over the last two axes of a stack of
    # small matrices, and its norm over the last axis, are several times slower.)
    scale = np.abs(matrices.reshape(*matrices.shape[:-2], n * n)).max(axis=-1)
    regular = sigma_min > SINGULAR_RTOL * np.maximum(sigma_max, scale)
    radius = np.zeros(matrices.shape[:-2])
    # Each matrix scaled to largest entry 1: its inverse's squared row norms neither overflow
    # nor underflow, whatever its units.
    unit = scale[regular]
    inverse = np.linalg.inv(matrices[regular] / unit[:, None, None])
    rows = np.einsum("...ij,...ij->...i", inverse, inverse)  # (k, n): |row_i((A / s)^-1)|^2
    radius[regular] = unit / np.sqrt(rows.max(axis=-1))
    return radius


def manipulability(matrices: ArrayLike, root: bool = False) -> NDArray[np.float64]:
    """Yoshikawa's manipulability of normalised matrices: the product of their singular values.

    Parameters
    ----------
    matrices : array_like, shape (..., r, c)
    root : bool
        Its ``k``-th root instead (``k = min(r, c)``): the geometric mean of the singular values.

    Returns
    -------
    ndarray, shape (...)
    """
    sigma = singular_values(matrices)
    product = np.prod(sigma, axis=-1)
    return np.asarray(product ** (1.0 / sigma.shape[-1]) if root else product, dtype=np.float64)


def _isotropy(matrices: NDArray[np.float64], relation: Relation) -> NDArray[np.float64]:
    sigma = singular_values(matrices)
    high = sigma[..., 0]
    low = sigma[..., -1]
    return np.where(low > SINGULAR_RTOL * high, low / np.where(high > 0, high, 1.0), 0.0)


@dataclass(frozen=True)
class Index:
    """A global index: a local value at each pose, reduced over the workspace.

    Attributes
    ----------
    name : str
    local : callable
        ``local(matrices (..., r, c), relation) -> (...)``, on normalised matrices.
    reduce : {"min", "mean"}
        How the workspace's local values combine.
    description : str
        One line: the formula and its source.
    """

    name: str
    local: Callable[[NDArray[np.float64], Relation], NDArray[np.float64]]
    reduce: Literal["min", "mean"]
    description: str


#: The indices besides the GII (eq. 4), by the names study files use.
INDICES: dict[str, Index] = {
    index.name: index
    for index in (
        Index(
            "gci",
            _isotropy,
            "mean",
            "global conditioning index (Gosselin and Angeles 1991): the mean local isotropy "
            "sigma_min / sigma_max over the workspace's poses",
        ),
        Index(
            "worst_isotropy",
            _isotropy,
            "min",
            "the least local isotropy sigma_min / sigma_max: the inverse of the worst condition number",
        ),
        Index(
            "capability",
            lambda matrices, relation: capability(matrices, relation),
            "min",
            "the least demand scale the actuators deliver in every direction (>= 1: they do the task)",
        ),
        Index(
            "box_capability",
            lambda matrices, relation: box_capability(matrices, relation),
            "min",
            "capability with independent actuator limits (the actuator box, exact polytope test)",
        ),
        Index(
            "manipulability",
            lambda matrices, relation: manipulability(matrices),
            "min",
            "the least product of singular values (Yoshikawa 1985) of the normalised matrix",
        ),
        Index(
            "manipulability_root",
            lambda matrices, relation: manipulability(matrices, root=True),
            "min",
            "the least geometric mean of the singular values (manipulability's k-th root)",
        ),
    )
}
#: The built-in indices' names (a user's may not take one).
_BUILT_IN = frozenset(INDICES)


#: The entry-point group under which installed packages register their own indices.
INDEX_ENTRY_POINT_GROUP = "isoscale.indices"


def register_index(
    name: str, function: Callable[[NDArray[np.float64]], ArrayLike], description: str = ""
) -> None:
    """Register a user's index: a function of the singular values at one pose.

    The index of a design is its least local value over the workspace (so Culling stays exact:
    its bound is the least value seen). A study file names it by ``name`` (``[optimizer]
    objective``, ``[requirements]``); code is registered here or by an installed package's entry
    point (group :data:`INDEX_ENTRY_POINT_GROUP`, loaded when a study names it), never read from
    a study file.

    Parameters
    ----------
    name : str
        An identifier, not a built-in index's name.
    function : callable
        ``function(sigma)`` with ``sigma`` of shape (..., k), the singular values of the
        normalised matrices in descending order, returning the local values, shape (...).
    description : str
        One line for listings: its formula and source.
    """
    if not isinstance(name, str) or not name.isidentifier() or name == "gii":
        raise ValueError(f"an index's name must be an identifier other than 'gii', got {name!r}")
    if name in _BUILT_IN:
        raise ValueError(f"index {name!r} is built in; choose another name")
    if not callable(function):
        raise ValueError(f"index {name!r} needs a function of the singular values, got {function!r}")

    def local(matrices: NDArray[np.float64], relation: Relation) -> NDArray[np.float64]:
        values = np.asarray(function(singular_values(matrices)), dtype=np.float64)
        if values.shape != matrices.shape[:-2]:
            raise ValueError(
                f"index {name!r} must give one value per matrix, shape {matrices.shape[:-2]}, got {values.shape}"
            )
        return np.where(np.isfinite(values), values, 0.0)

    INDICES[name] = Index(name, local, "min", description or f"a user's index ({name})")


def find_index(name: str) -> Index:
    """The index ``name``: built in, registered, or registered by an installed package's entry point.

    Raises
    ------
    ValueError
        Naming the known indices when none has that name.
    """
    if name not in INDICES:
        from importlib.metadata import entry_points  # (only for a name not known yet)

        for point in entry_points(group=INDEX_ENTRY_POINT_GROUP):
            if point.name == name:
                register_index(name, point.load(), f"{point.value} (installed)")
                break
    if name not in INDICES:
        raise ValueError(f"index must be one of {['gii', *INDICES]}, got {name!r}")
    return INDICES[name]


def local_index(name: str, matrices: ArrayLike, relation: Relation | str) -> NDArray[np.float64]:
    """The local value of index ``name`` (a key of :data:`INDICES`) of normalised matrices.

    Parameters
    ----------
    name : str
    matrices : array_like, shape (..., r, c)
    relation : Relation or str

    Returns
    -------
    ndarray, shape (...)
    """
    return find_index(name).local(check_finite(matrices, "matrices", ndim=2), Relation(relation))


def global_index(
    name: str, matrices: ArrayLike, relation: Relation | str, valid: ArrayLike | None = None
) -> NDArray[np.float64]:
    """Index ``name`` of each design over its workspace.

    Parameters
    ----------
    name : str
        A key of :data:`INDICES`.
    matrices : array_like, shape (..., n_poses, r, c)
        Normalised matrices of each design (leading axes) at each pose.
    relation : Relation or str
    valid : array_like of bool, shape (..., n_poses), optional
        False where a pose is unreachable: the design's index is then 0.

    Returns
    -------
    ndarray, shape (...)
    """
    matrices = check_finite(matrices, "matrices", ndim=3)
    values = local_index(name, matrices, relation)
    valid = np.ones(values.shape, dtype=bool) if valid is None else np.asarray(valid, dtype=bool)
    if valid.shape != values.shape:
        raise ValueError(f"valid must have shape {values.shape}, got {valid.shape}")
    reduced = values.min(axis=-1) if find_index(name).reduce == "min" else values.mean(axis=-1)
    return np.where(valid.all(axis=-1), reduced, 0.0)
