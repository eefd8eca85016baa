"""What the pictures draw, computed without a plotting library.

The functions here turn the library's results into plain arrays that
:mod:`isoscale.plots` (the only place matplotlib is imported) draws:

- :func:`workspace_outline`: the x-y rectangle of a workspace;
- :func:`isotropy_slices`: the local isotropy of a design on its workspace
  grid, one x-y map per orientation, with the poses of the extremes;
- :func:`isotropy_along`: the local isotropy of a design along a list of
  poses (a workspace that is no grid), with the poses of the extremes;
- :func:`force_ellipse`: the percentage force ellipse of one normalised matrix
  (the paper's Fig. 1d);
- :func:`isotropy_circles`: the inner and outer circles of the superimposed
  ellipses (Fig. 2), whose radius ratio is the GII;
- :func:`force_ellipses`: both, for a design at chosen poses.

The geometry of a mechanism at a pose is :meth:`isoscale.Model.geometry`
(a :class:`~isoscale.models.base.MechanismGeometry`).

Percentage ellipses
-------------------
A normalised matrix relates unity-bounded percentages: actuator percentages
``Δτ`` (``|Δτ| <= 1``: the actuators at their combined maximum) and task
percentages ``Δx`` (forces, torques, accelerations along the rotated task axes
i', j' of ``S_T = S'_R S'_T``). The *percentage force ellipse* is the set of
task percentages the actuators can deliver::

    E = {Δx : Δx = A Δτ, |Δτ| <= 1}

with ``A`` the map from actuator to task percentages:

- parallel relation: the normalised matrix itself, ``A = Jhat^T =
  S_T^-1 J^T S_J`` (n x m). ``E`` has semi-axes the singular values of ``A``
  along its left singular vectors;
- serial and mass relations: the normalised matrix ``M`` (``S_J^-1 J^T S_T``,
  ``S_J^-1 D S_T``) maps task to actuator percentages, so
  ``E = {Δx : |M Δx| <= 1}``, with semi-axes ``1 / sigma_i(M)`` along the right
  singular vectors of ``M``.

Either way ``E`` contains the ball of radius ``r_in`` and lies in the ball of
radius ``r_out`` with ``r_in / r_out = sigma_min / sigma_max``. Superimposed
over a workspace (Fig. 2), the inner radius over the outer radius is the GII.

For a 3-DOF planar task (f_i, f_j, tau_k) the drawn force ellipse is the
*section* of ``E`` at zero torque percentage: the forces the actuators can
deliver while holding the torque at zero. A central section of an ellipsoid
lies between its inner and outer balls, so the 2-D ellipses stay inside the
annulus of the circles, but touch them only where an extreme singular
direction lies in the force plane.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .evaluation import DesignEvaluation, normalized_design_matrices, pose_array
from .grids import Axis, Grid, PoseList
from .models.base import MechanismGeometry, Model
from .numerics.isotropy import SINGULAR_RTOL
from .numerics.scaling import Relation
from .numerics.singular_values import extreme_singular_values
from .numerics.validation import check_finite

__all__ = [
    "ForceEllipses",
    "IsotropyAlong",
    "IsotropyCircles",
    "IsotropySlices",
    "MechanismGeometry",
    "force_ellipse",
    "force_ellipses",
    "isotropy_along",
    "isotropy_circles",
    "isotropy_slices",
    "pose_array",
    "workspace_bounds",
    "workspace_outline",
]


# -- workspaces ---------------------------------------------------------------------
def workspace_bounds(
    workspace: Grid | PoseList | Mapping[str, Sequence[float]],
) -> dict[str, tuple[float, float]]:
    """The interval of each workspace coordinate.

    Parameters
    ----------
    workspace : Grid, PoseList or mapping of str to (min, max)
        A workspace grid, a list of poses (the least and greatest value of each
        coordinate), or bounds by coordinate name.

    Returns
    -------
    dict of str to (float, float)
        ``{name: (min, max)}`` in the workspace's order.
    """
    if isinstance(workspace, Grid):
        return {axis.name: (float(axis.values[0]), float(axis.values[-1])) for axis in workspace}
    if isinstance(workspace, PoseList):
        return workspace.bounds()
    if not isinstance(workspace, Mapping):
        raise ValueError(
            f"workspace must be a Grid or a mapping of coordinate names to (min, max), got {workspace!r}"
        )
    bounds = {}
    for name, interval in workspace.items():
        values = check_finite(interval, f"workspace[{name!r}]").ravel()
        if values.size == 0:
            raise ValueError(f"workspace[{name!r}] must hold (min, max), got {interval!r}")
        low, high = float(values.min()), float(values.max())
        if values.size == 2 and values[0] > values[1]:
            raise ValueError(f"workspace[{name!r}] is reversed: min {values[0]:g} > max {values[1]:g}")
        bounds[str(name)] = (low, high)
    return bounds


def workspace_outline(
    workspace: Grid | Mapping[str, Sequence[float]], names: tuple[str, str] = ("x", "y")
) -> NDArray[np.float64]:
    """The rectangle of a workspace in the plane of two coordinates.

    Parameters
    ----------
    workspace : Grid or mapping of str to (min, max)
        See :func:`workspace_bounds`.
    names : (str, str)
        The coordinates spanning the plane, default ``("x", "y")``.

    Returns
    -------
    ndarray, shape (5, 2)
        The corners ``(x_min, y_min), (x_max, y_min), (x_max, y_max),
        (x_min, y_max)`` and the first again (a closed polyline).
    """
    bounds = workspace_bounds(workspace)
    for name in names:
        if name not in bounds:
            raise ValueError(f"workspace has no coordinate {name!r} (it has {', '.join(bounds) or 'none'})")
    (x0, x1), (y0, y1) = bounds[names[0]], bounds[names[1]]
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1], [x0, y0]], dtype=np.float64)


# -- isotropy maps ----------------------------------------------------------------------
@dataclass(frozen=True)
class IsotropySlices:
    """The local isotropy of one design on its workspace grid, in x-y maps.

    Attributes
    ----------
    x_name, y_name : str
        The workspace's first two coordinates (the map axes).
    x, y : ndarray, shapes (nx,) and (ny,)
        Their grid values.
    values : ndarray, shape (n_slices, ny, nx)
        ``sigma_min / sigma_max`` at each pose (0 where the matrix does not
        exist), image order: row ``j`` is ``y[j]``, column ``i`` is ``x[i]``.
    slice_name : str or None
        The third coordinate (e.g. ``"theta"``), None for a 2-D workspace.
    slice_values : ndarray, shape (n_slices,), or None
        Its grid values, one per map; None for a 2-D workspace (one map).
    sigma_min_index, sigma_max_index : tuple of int
        Grid indices, one per workspace axis (``(ix, iy)`` or ``(ix, iy, itheta)``),
        of the poses where sigma_min and sigma_max occur.
    sigma_min_pose, sigma_max_pose : dict of str to float
        Those poses by coordinate name.
    gii, sigma_min, sigma_max : float
        From the evaluation.
    fixed : dict of str to float
        The workspace axes held at one value (not mapped).
    """

    x_name: str
    y_name: str
    x: NDArray[np.float64]
    y: NDArray[np.float64]
    values: NDArray[np.float64] = field(repr=False)
    slice_name: str | None
    slice_values: NDArray[np.float64] | None
    sigma_min_index: tuple[int, ...]
    sigma_max_index: tuple[int, ...]
    sigma_min_pose: dict[str, float]
    sigma_max_pose: dict[str, float]
    gii: float
    sigma_min: float
    sigma_max: float
    fixed: dict[str, float] = field(default_factory=dict)

    @property
    def n_slices(self) -> int:
        return self.values.shape[0]

    @property
    def maximum(self) -> float:
        """The largest local isotropy over all slices (the top of a shared colour scale)."""
        return float(self.values.max())

    @property
    def sigma_min_slice(self) -> int:
        """Index of the map holding the pose of sigma_min (0 for a 2-D workspace)."""
        return self.sigma_min_index[2] if len(self.sigma_min_index) > 2 else 0

    @property
    def sigma_max_slice(self) -> int:
        """Index of the map holding the pose of sigma_max (0 for a 2-D workspace)."""
        return self.sigma_max_index[2] if len(self.sigma_max_index) > 2 else 0

    def default_slices(self, limit: int = 5) -> list[int]:
        """At most ``limit`` evenly spread slice indices, always including both extremes' slices.

        All slices when there are at most ``limit``; otherwise ``limit`` indices
        from first to last, those nearest the extremes' slices replaced by them.
        """
        if limit < 2:
            raise ValueError(f"limit must be at least 2, got {limit!r}")
        count = self.n_slices
        if count <= limit:
            return list(range(count))
        required = sorted({self.sigma_min_slice, self.sigma_max_slice})
        spread = [round(v) for v in np.linspace(0, count - 1, limit)]
        # Drop the spread indices nearest a required one until the limit holds.
        chosen = set(required) | set(spread)
        while len(chosen) > limit:
            optional = [k for k in chosen if k not in required]
            gaps = [min(abs(k - r) for r in required) for k in optional]
            chosen.discard(optional[int(np.argmin(gaps))])
        return sorted(chosen)


def _grid_index(workspace: Grid, pose: Mapping[str, float], what: str) -> tuple[int, ...]:
    index = []
    for axis in workspace:
        value = pose[axis.name]
        k = int(np.argmin(np.abs(axis.values - value)))
        scale = max(1.0, float(np.max(np.abs(axis.values))))
        if abs(axis.values[k] - value) > 1e-9 * scale:
            raise ValueError(
                f"evaluation's pose of {what} ({axis.name} = {value:g}) is not on the workspace grid"
            )
        index.append(k)
    return tuple(index)


@dataclass(frozen=True)
class IsotropyAlong:
    """The local isotropy of one design along its list of poses (a workspace that is no grid).

    Attributes
    ----------
    index : ndarray of int, shape (k,)
        The pose numbers, 0 to k - 1, in list order.
    values : ndarray, shape (k,)
        ``sigma_min / sigma_max`` at each pose (0 where the matrix does not exist).
    names : tuple of str
        The pose coordinates.
    poses : ndarray, shape (k, n_pose)
        The poses.
    sigma_min_index, sigma_max_index : int
        The first pose of the list where sigma_min and sigma_max occur.
    sigma_min_pose, sigma_max_pose : dict of str to float
        Those poses by coordinate name.
    gii, sigma_min, sigma_max : float
        From the evaluation.
    """

    index: NDArray[np.intp] = field(repr=False)
    values: NDArray[np.float64] = field(repr=False)
    names: tuple[str, ...]
    poses: NDArray[np.float64] = field(repr=False)
    sigma_min_index: int
    sigma_max_index: int
    sigma_min_pose: dict[str, float]
    sigma_max_pose: dict[str, float]
    gii: float
    sigma_min: float
    sigma_max: float

    @property
    def maximum(self) -> float:
        """The largest local isotropy along the list."""
        return float(self.values.max())


def _first_row(poses: NDArray[np.float64], names: Sequence[str], pose: Mapping[str, float], what: str) -> int:
    target = np.array([pose[name] for name in names], dtype=np.float64)
    hits = np.flatnonzero(np.all(poses == target, axis=1))
    if not hits.size:
        raise ValueError(f"the evaluation's pose of {what} is not one of its poses")
    return int(hits[0])


def isotropy_along(evaluation: DesignEvaluation) -> IsotropyAlong:
    """The local isotropy of an evaluated design along its poses, in list order.

    For a workspace given as a list of poses (:class:`~isoscale.grids.PoseList`), where there
    is no grid to map: the picture is the local isotropy against the pose number.

    Parameters
    ----------
    evaluation : DesignEvaluation
        From :func:`isoscale.evaluate_design` (its ``poses`` and ``local_isotropy``).
    """
    poses = np.asarray(evaluation.poses, dtype=np.float64)
    values = np.asarray(evaluation.local_isotropy, dtype=np.float64)
    if poses.ndim != 2 or values.shape != (poses.shape[0],) or poses.shape[0] == 0:
        raise ValueError(
            f"the evaluation holds {values.shape} local isotropies for poses of shape {poses.shape}: "
            f"it must be one per pose (evaluate the design over its poses)"
        )
    worst = evaluation.worst_poses
    names = tuple(worst["sigma_min"])
    if len(names) != poses.shape[1]:
        raise ValueError(
            f"the evaluation's poses have {poses.shape[1]} coordinates, its extremes {len(names)} ({names})"
        )
    return IsotropyAlong(
        index=np.arange(poses.shape[0]),
        values=values,
        names=names,
        poses=poses,
        sigma_min_index=_first_row(poses, names, worst["sigma_min"], "sigma_min"),
        sigma_max_index=_first_row(poses, names, worst["sigma_max"], "sigma_max"),
        sigma_min_pose=dict(worst["sigma_min"]),
        sigma_max_pose=dict(worst["sigma_max"]),
        gii=evaluation.gii,
        sigma_min=evaluation.sigma_min,
        sigma_max=evaluation.sigma_max,
    )


def map_workspace(workspace: Grid, pose: Mapping[str, float], axes: Sequence[str] | None = None) -> Grid:
    """The workspace cut to two mapped axes, every other one fixed at its value in ``pose``.

    Parameters
    ----------
    workspace : Grid
    pose : mapping of str to float
        A pose on the grid (e.g. an evaluation's pose of sigma_min): the values of
        the fixed axes.
    axes : (str, str), optional
        The mapped axes; default the two with the most values (the first ones on a tie).

    Returns
    -------
    Grid
        The same axes in the same order, the fixed ones with one value each.
    """
    names = list(workspace.names)
    if axes is None:
        order = sorted(range(len(names)), key=lambda k: (-len(workspace.axes[k]), k))
        axes = [names[k] for k in sorted(order[:2])]
    mapped = list(axes)
    if len(mapped) != 2 or len(set(mapped)) != 2 or not set(mapped) <= set(names):
        raise ValueError(f"axes must be two distinct workspace axes of {names}, got {axes!r}")
    index = _grid_index(workspace, pose, "the fixed axes")
    return Grid(
        axis if axis.name in mapped else Axis.single(axis.name, float(axis.values[index[k]]))
        for k, axis in enumerate(workspace.axes)
    )


def isotropy_slices(evaluation: DesignEvaluation, workspace: Grid) -> IsotropySlices:
    """The local isotropy of an evaluated design as x-y maps on its workspace grid.

    Parameters
    ----------
    evaluation : DesignEvaluation
        From :func:`isoscale.evaluate_design` over ``workspace``.
    workspace : Grid
        The grid the evaluation was made on, with 2 axes of several values
        (mapped as x, y) or 3 (x, y and a third, sliced), in its order; axes with
        one value are fixed (see :func:`map_workspace`). Its points are the
        evaluation's poses in C order.

    Returns
    -------
    IsotropySlices
        One map for two mapped axes, one per value of the third otherwise.
    """
    if not isinstance(evaluation, DesignEvaluation):
        raise ValueError(f"evaluation must be a DesignEvaluation, got {type(evaluation).__name__}")
    if isinstance(workspace, PoseList):
        raise ValueError(
            "a list of poses is no grid to map: draw the local isotropy along it "
            "(isotropy_along, plots.plot_isotropy_along) or at its points (plots.plot_isotropy_points)"
        )
    if not isinstance(workspace, Grid):
        raise ValueError(f"workspace must be a Grid, got {type(workspace).__name__}")
    varying = [k for k, axis in enumerate(workspace.axes) if len(axis) > 1]
    if len(varying) not in (2, 3):
        raise ValueError(
            f"workspace must have 2 or 3 axes of several values to be mapped, got {len(varying)} "
            f"({', '.join(workspace.names)}); cut it with map_workspace()"
        )
    poses = np.asarray(evaluation.poses)
    if poses.shape != (workspace.size, len(workspace.shape)) or not np.allclose(
        poses, workspace.points(), rtol=1e-12, atol=1e-12
    ):
        raise ValueError(
            f"workspace {workspace!r} is not the grid the evaluation was made on "
            f"(its poses have shape {poses.shape})"
        )
    worst = evaluation.worst_poses
    if tuple(worst["sigma_min"]) != workspace.names:
        raise ValueError(
            f"workspace axes {list(workspace.names)} do not match the evaluation's pose "
            f"coordinates {list(worst['sigma_min'])}"
        )
    shape = tuple(workspace.shape[k] for k in varying)
    grid = np.asarray(evaluation.local_isotropy, dtype=np.float64).reshape(shape)
    if grid.ndim == 2:
        grid = grid[..., None]
    # (nx, ny, n_slices) -> (n_slices, ny, nx): image order.
    values = np.ascontiguousarray(np.transpose(grid, (2, 1, 0)))
    x_axis, y_axis = workspace.axes[varying[0]], workspace.axes[varying[1]]
    third = workspace.axes[varying[2]] if len(varying) == 3 else None

    def index_of(pose: Mapping[str, float], what: str) -> tuple[int, ...]:
        full = _grid_index(workspace, pose, what)
        return tuple(full[k] for k in varying)

    return IsotropySlices(
        x_name=x_axis.name,
        y_name=y_axis.name,
        x=np.array(x_axis.values),
        y=np.array(y_axis.values),
        values=values,
        slice_name=third.name if third is not None else None,
        slice_values=np.array(third.values) if third is not None else None,
        sigma_min_index=index_of(worst["sigma_min"], "sigma_min"),
        sigma_max_index=index_of(worst["sigma_max"], "sigma_max"),
        fixed={axis.name: float(axis.values[0]) for axis in workspace.axes if len(axis) == 1},
        sigma_min_pose=dict(worst["sigma_min"]),
        sigma_max_pose=dict(worst["sigma_max"]),
        gii=float(evaluation.gii),
        sigma_min=float(evaluation.sigma_min),
        sigma_max=float(evaluation.sigma_max),
    )


# -- percentage ellipses ----------------------------------------------------------------
def _relation(relation: Relation | str) -> Relation:
    try:
        return Relation(relation)
    except ValueError:
        choices = [r.value for r in Relation]
        raise ValueError(f"relation must be one of {choices}, got {relation!r}") from None


def _unit_circle(num: int) -> NDArray[np.float64]:
    if isinstance(num, bool) or not float(num).is_integer() or num < 3:
        raise ValueError(f"num must be an integer >= 3, got {num!r}")
    t = np.linspace(0.0, 2.0 * np.pi, int(num))
    return np.stack([np.cos(t), np.sin(t)])  # (2, num)


# Relations whose normalised matrix maps actuator percentages to task percentages (the ellipse
# is the image of the unit ball); the others map task percentages to actuator percentages.
_IMAGE_RELATIONS = (Relation.PARALLEL, Relation.VELOCITY)


def _task_size(matrix: NDArray[np.float64], relation: Relation) -> int:
    return matrix.shape[0] if relation in _IMAGE_RELATIONS else matrix.shape[1]


def force_ellipse(
    matrix: ArrayLike,
    num: int = 181,
    *,
    relation: Relation | str = Relation.PARALLEL,
    coordinates: tuple[int, int] = (0, 1),
) -> NDArray[np.float64]:
    """The percentage force ellipse of one normalised matrix (paper, Fig. 1d).

    The set of task percentages the actuators can deliver with unit-bounded
    actuator percentages ``|Δτ| <= 1`` (see the module notes), cut by the plane
    of two task coordinates through the origin (the other task percentages
    held at zero).

    Parameters
    ----------
    matrix : array_like, shape (n, m) or (m, n)
        One normalised matrix as :func:`isoscale.normalized_matrix` returns it:
        PARALLEL ``Jhat^T = S_T^-1 J^T S_J``, shape (n, m), actuator -> task
        percentages; SERIAL ``S_J^-1 J^T S_T``, shape (m, n), and MASS
        ``S_J^-1 D S_T``, shape (n, n), task -> actuator percentages.
    num : int
        Points on the ellipse, at least 3; the first is repeated last (closed).
    relation : Relation or str
        The relation of ``matrix`` (the model's :attr:`~isoscale.Model.relation`).
    coordinates : (int, int)
        The two task coordinates spanning the plane, default ``(0, 1)``:
        ``(f_i, f_j)`` of a planar task, i.e. the section at zero torque
        percentage ``Δtau_k = 0``.

    Returns
    -------
    ndarray, shape (num, 2)
        Boundary points ``(Δx_a, Δx_b)`` of the section. With ``n = 2``
        (no section), the semi-axes are the singular values ``sigma_i`` of the
        matrix (parallel) or ``1 / sigma_i`` (serial, mass).

    Raises
    ------
    ValueError
        For a matrix that is not a finite 2-D array, bad ``coordinates``, or, for
        the serial and mass relations, a matrix that is singular on the plane
        (the ellipse is unbounded there: the arm is at a singularity).

    Notes
    -----
    PARALLEL: the section is ``{A Δτ : |Δτ| <= 1, (A Δτ)_k = 0 for k not in
    coordinates}`` = the image of the unit ball of the null space ``N`` of the
    other rows of ``A`` under ``A[coordinates] N``; its semi-axes are the
    singular values of that 2 x r matrix. SERIAL and MASS: the section is
    ``{c : |M P c| <= 1}`` with ``P`` the two coordinate columns, semi-axes
    ``1 / sigma_i(M P)`` along the right singular vectors of ``M P``.
    """
    relation = _relation(relation)
    matrix = check_finite(matrix, "matrix")
    if matrix.ndim != 2 or matrix.size == 0:
        raise ValueError(f"matrix must be one 2-D matrix, got shape {matrix.shape}")
    n = _task_size(matrix, relation)
    try:
        a, b = (int(c) for c in coordinates)
    except (TypeError, ValueError):
        raise ValueError(f"coordinates must be two task-coordinate indices, got {coordinates!r}") from None
    if a == b or not (0 <= a < n and 0 <= b < n):
        raise ValueError(
            f"coordinates must be two distinct indices in [0, {n}) for a matrix of shape "
            f"{matrix.shape} ({relation.value}), got {coordinates!r}"
        )
    circle = _unit_circle(num)
    if relation in _IMAGE_RELATIONS:
        others = [k for k in range(n) if k not in (a, b)]
        if others:
            # Null space of the other task rows: actuator percentages that leave them at zero.
            _, s, vt = np.linalg.svd(matrix[others], full_matrices=True)
            rank = int(np.sum(s > 1e-12 * max(1.0, s.max(initial=0.0))))
            basis = vt[rank:].T  # (m, r)
        else:
            basis = np.eye(matrix.shape[1])
        section = matrix[[a, b]] @ basis  # (2, r)
        if section.shape[1] == 0:
            return np.zeros((circle.shape[1], 2))
        u, s, _ = np.linalg.svd(section, full_matrices=True)
        s = np.concatenate([s, np.zeros(2 - s.size)])[:2]
        return (u @ (s[:, None] * circle)).T
    plane = matrix[:, [a, b]]  # task plane -> actuator percentages, (m, 2)
    _, s, vt = np.linalg.svd(plane, full_matrices=False)
    if s.size < 2 or s[-1] <= 1e-12 * s[0]:
        raise ValueError(
            f"matrix is singular on the plane of task coordinates {(a, b)} (singular values "
            f"{s.tolist()}): the {relation.value} force ellipse is unbounded"
        )
    return (vt.T @ (circle / s[:, None])).T


@dataclass(frozen=True)
class IsotropyCircles:
    """The inner and outer circles of superimposed percentage ellipses (Fig. 2).

    Attributes
    ----------
    inner_radius, outer_radius : float
        PARALLEL: ``min sigma_min`` and ``max sigma_max``; SERIAL and MASS:
        ``1 / max sigma_max`` and ``1 / min sigma_min`` (see the module notes).
    inner, outer : ndarray, shape (num, 2)
        The circles as closed polylines about the origin.
    """

    inner_radius: float
    outer_radius: float
    inner: NDArray[np.float64] = field(repr=False)
    outer: NDArray[np.float64] = field(repr=False)

    @property
    def ratio(self) -> float:
        """``inner_radius / outer_radius``: the GII of the poses they were made from."""
        return self.inner_radius / self.outer_radius if self.outer_radius > 0 else 0.0


def isotropy_circles(
    sigma_min: ArrayLike,
    sigma_max: ArrayLike,
    num: int = 181,
    *,
    relation: Relation | str = Relation.PARALLEL,
) -> IsotropyCircles:
    """The circles bounding the superimposed percentage ellipses over a workspace.

    Parameters
    ----------
    sigma_min, sigma_max : array_like, shape (n_poses,) or scalars
        Smallest and largest singular values of the normalised matrix at each
        pose (or already the extremes over the workspace, e.g.
        ``evaluation.sigma_min``, ``evaluation.sigma_max``); positive.
    num : int
        Points per circle, at least 3.
    relation : Relation or str
        The relation of the normalised matrix: PARALLEL ellipses have
        semi-axes ``sigma``, SERIAL and MASS ``1 / sigma``.

    Returns
    -------
    IsotropyCircles
        ``ratio`` = inner / outer = ``min sigma_min / max sigma_max`` (eq. 4).
    """
    relation = _relation(relation)
    low = check_finite(sigma_min, "sigma_min").ravel()
    high = check_finite(sigma_max, "sigma_max").ravel()
    if low.size == 0 or high.size == 0:
        raise ValueError("sigma_min and sigma_max must hold at least one value")
    if np.any(low <= 0):
        raise ValueError(f"sigma_min must be positive, got minimum {low.min():g}")
    if np.any(high <= 0):
        raise ValueError(f"sigma_max must be positive, got minimum {high.min():g}")
    smallest, largest = float(low.min()), float(high.max())
    if smallest > largest:
        raise ValueError(f"sigma_min ({smallest:g}) exceeds sigma_max ({largest:g})")
    if relation in _IMAGE_RELATIONS:
        inner, outer = smallest, largest
    else:
        inner, outer = 1.0 / largest, 1.0 / smallest
    circle = _unit_circle(num).T
    return IsotropyCircles(inner, outer, inner * circle, outer * circle)


@dataclass(frozen=True)
class ForceEllipses:
    """Percentage force ellipses of one design at chosen poses.

    Attributes
    ----------
    poses : ndarray, shape (k, n_pose)
        In the model's pose order.
    ellipses : ndarray, shape (k, num, 2)
        :func:`force_ellipse` at each pose; NaN where the pose is unreachable.
    sigma_min, sigma_max : ndarray, shape (k,)
        Extreme singular values of the normalised matrix (NaN where unreachable).
    valid : ndarray of bool, shape (k,)
    circles : IsotropyCircles or None
        Over the valid poses; None when none is valid.
    coordinates : (str, str)
        Names of the task coordinates of the plane (e.g. ``("f_i", "f_j")``).
    relation : Relation
    """

    poses: NDArray[np.float64]
    ellipses: NDArray[np.float64] = field(repr=False)
    sigma_min: NDArray[np.float64]
    sigma_max: NDArray[np.float64]
    valid: NDArray[np.bool_]
    circles: IsotropyCircles | None
    coordinates: tuple[str, str]
    relation: Relation


def force_ellipses(
    model: Model,
    params: Mapping[str, float],
    poses,
    task_scaling: ArrayLike,
    joint_scaling: ArrayLike,
    num: int = 181,
    *,
    coordinates: tuple[str, str] | None = None,
) -> ForceEllipses:
    """Percentage force ellipses of a design at poses, with their inner and outer circles.

    Parameters
    ----------
    model : Model
    params : mapping of str to float
        The design by parameter name.
    poses : Grid, mapping, sequence of mappings or array_like, shape (k, n_pose)
        See :func:`pose_array`.
    task_scaling : array_like, shape (n, n)
        ``S_T`` (eq. 11).
    joint_scaling : array_like, shape (m, m)
        ``S_J``.
    num : int
        Points per ellipse.
    coordinates : (str, str), optional
        Task coordinates of the plane; default the model's first two (f_i, f_j).

    Returns
    -------
    ForceEllipses
    """
    design = model.single_design(params)
    points = pose_array(model, poses)
    names = [c.name for c in model.task_coordinates]
    chosen = tuple(coordinates) if coordinates is not None else tuple(names[:2])
    if len(chosen) != 2:
        raise ValueError(f"coordinates must name two task coordinates, got {chosen!r}")
    indices = []
    for name in chosen:
        if name not in names:
            raise ValueError(
                f"coordinates: unknown task coordinate {name!r} of model {model.name!r} "
                f"(known: {', '.join(names)})"
            )
        indices.append(names.index(name))
    normalized, valid = normalized_design_matrices(model, design, points, task_scaling, joint_scaling)
    low, high = extreme_singular_values(normalized)
    # singular poses (as the GII defines them) have no ellipse
    valid = np.asarray(valid, dtype=bool) & (low > SINGULAR_RTOL * high)
    ellipses = np.full((points.shape[0], _unit_circle(num).shape[1], 2), np.nan)
    for k in np.flatnonzero(valid):
        ellipses[k] = force_ellipse(
            normalized[k], num, relation=model.relation, coordinates=(indices[0], indices[1])
        )
    circles = (
        isotropy_circles(low[valid], high[valid], num, relation=model.relation) if np.any(valid) else None
    )
    return ForceEllipses(
        poses=points,
        ellipses=ellipses,
        sigma_min=np.where(valid, low, np.nan),
        sigma_max=np.where(valid, high, np.nan),
        valid=valid,
        circles=circles,
        coordinates=(str(chosen[0]), str(chosen[1])),
        relation=model.relation,
    )
