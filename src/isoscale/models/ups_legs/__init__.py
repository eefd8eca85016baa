"""Any parallel mechanism of n prismatic UPS legs: tripods, hexapods of any geometry (eq. 9-12).

Leg i joins the base point ``b_i`` (base frame) to the platform point ``p_i`` (platform frame).
At the pose ``t = (x, y, z)``, ``R = Rz(yaw) Ry(pitch) Rx(roll)``, the leg is
``L_i = t + R p_i - b_i`` with direction ``u_i = L_i / |L_i|``, and row i of the inverse Jacobian
(leg rates from the platform twist ``[v; w]`` at its origin) is ``[u_i^T, ((R p_i) x u_i)^T]``,
the row of :mod:`.gough_stewart`. A pose where a leg length leaves ``[leg_min, leg_max]`` is
unreachable.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ...numerics.scaling import Relation
from ..base import NO_LIMIT, ConfiguredModel, Coordinate, Model, SpatialGeometry, columns
from ..task_rows import TaskRows, read_task

__all__ = ["NO_LIMIT", "LegPlatform", "UpsLegs", "leg_rows", "leg_vectors", "legs_geometry", "rotation_rpy"]

#: The named tasks of a set of legs (a task may also be a list of rows, :func:`~..task_rows.read_task`).
LEG_TASKS = ("spatial", "position")

STUDY_CONTRACT = """\
[mechanism]
model = "ups-legs"
task = "spatial"      # "spatial": poses x y z roll pitch yaw (deg, R = Rz(yaw) Ry(pitch) Rx(roll)),
                      #   task f_x f_y f_z tau_x tau_y tau_z (torques about the platform origin);
                      # "position": poses x y z with the platform kept level (its joints hold the
                      #   orientation, as in a 3-UPU translational tripod), task f_x f_y f_z;
                      # or a list of rows of f_x f_y f_z tau_x tau_y tau_z, each once, in the
                      #   order of S_T: ["f_x", "f_y", "f_z", "tau_z"] (x y z and yaw, as a
                      #   pick-and-place robot whose parallelograms hold roll and pitch)
base = [[0.5, 0, 0], ["bx", "by", 0], ...]   # b_i in the base frame, one point per leg
platform = [[0.2, 0, 0], [...], ...]         # p_i in the platform frame, as many as base
leg_min = 0.3         # optional: the shortest leg (default 0)
leg_max = "stroke"    # optional: the longest leg (default: no limit)
Every coordinate and leg limit is a number in the study's length unit, a quantity ("0.2 m") or
the name of a [design] axis (a length); "-name" is its negative, for mirror-symmetric points.
Leg i: L_i = t + R p_i - b_i, u_i = L_i / |L_i|; row i of the inverse Jacobian is
[u_i^T, ((R p_i) x u_i)^T] ("position": u_i^T); a pose where a leg length leaves
[leg_min, leg_max] is unreachable. Actuators f1 ... fn (forces); the parallel relation (eq. 9-12).
A list task: the poses are the coordinates its rows control, in the order x y z roll pitch yaw
(f_x: x, ..., tau_z: yaw), the others held at 0 by the mechanism's joints (as "position" holds
roll = pitch = yaw = 0); the matrix is the columns of the listed rows of [u_i^T, ((R p_i) x u_i)^T]
at that pose, in the list's order ("position" is ["f_x", "f_y", "f_z"], "spatial" all six).
n legs other than m, the task's rows, give a non-square matrix: the GII uses its min(n, m)-th
singular value.
"""


def rotation_rpy(roll: ArrayLike, pitch: ArrayLike, yaw: ArrayLike) -> NDArray[np.float64]:
    """``Rz(yaw) Ry(pitch) Rx(roll)`` of angles in radians, shape (..., 3, 3)."""
    roll, pitch, yaw = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (roll, pitch, yaw)))
    cr, sr, cp, sp, cy, sy = (
        np.cos(roll),
        np.sin(roll),
        np.cos(pitch),
        np.sin(pitch),
        np.cos(yaw),
        np.sin(yaw),
    )
    return np.stack(
        [
            np.stack([cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr], -1),
            np.stack([sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr], -1),
            np.stack([-sp, cp * sr, cp * cr], -1),
        ],
        -2,
    )


def leg_vectors(
    base: NDArray[np.float64], local: NDArray[np.float64], poses: NDArray[np.float64]
) -> dict[str, NDArray[np.float64]]:
    """The legs of a platform at poses.

    Parameters
    ----------
    base, local : ndarray, shape (..., n, 3)
        Base points in the base frame and platform points in the platform frame.
    poses : ndarray, shape (..., 6) or (..., 3)
        ``x y z roll pitch yaw`` (deg) or ``x y z`` (the platform level).

    Returns
    -------
    dict of ndarray, each shape (..., n, 3)
        ``base``; ``platform``: the platform points in the base frame; ``arm``: ``R p_i``;
        ``legs``: ``L_i``.
    """
    origin = poses[..., None, :3]
    if poses.shape[-1] == 6:
        rotation = rotation_rpy(*np.deg2rad(columns(poses[..., 3:])))
        arm = np.einsum("...ij,...kj->...ki", rotation, local)
    else:
        arm = np.broadcast_to(local, np.broadcast_shapes(local.shape, origin.shape))
    platform = origin + arm
    return {
        "base": np.broadcast_to(base, platform.shape),
        "platform": platform,
        "arm": arm,
        "legs": platform - base,
    }


def leg_rows(
    parts: Mapping[str, NDArray[np.float64]],
    leg_min: NDArray[np.float64],
    leg_max: NDArray[np.float64],
    spatial: bool,
) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """The inverse Jacobian of legs (:func:`leg_vectors`) and where every leg is within its limits.

    Returns
    -------
    matrix : ndarray, shape (..., n, 6) or (..., n, 3)
        Rows ``[u_i, (R p_i) x u_i]`` (``spatial``) or ``u_i``; zeros where not valid.
    valid : ndarray of bool, shape (...)
    """
    legs, arm = parts["legs"], parts["arm"]
    length = np.linalg.norm(legs, axis=-1)
    valid = np.all((length >= leg_min[..., None]) & (length <= leg_max[..., None]) & (length > 0), axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        u = legs / length[..., None]
    matrix = np.concatenate([u, np.cross(arm, u)], axis=-1) if spatial else u
    return np.where(valid[..., None, None], matrix, 0.0), valid


def _polygon(points: NDArray[np.float64], frame: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
    """``points`` (k, 3) in order of their angle about their centroid (in ``frame``'s x-y plane), closed."""
    local = points if frame is None else points @ frame
    offset = local - local.mean(axis=0)
    order = np.argsort(np.arctan2(offset[:, 1], offset[:, 0]), kind="stable")
    return points[np.append(order, order[0])]


def legs_geometry(
    parts: Mapping[str, NDArray[np.float64]], pose: NDArray[np.float64], reachable: bool
) -> SpatialGeometry:
    """The spatial geometry of legs at one pose (:func:`leg_vectors` of one design and pose)."""
    base, platform = parts["base"], parts["platform"]
    rotation = rotation_rpy(*np.deg2rad(pose[3:])) if pose.shape[-1] == 6 else None
    return SpatialGeometry(
        links=[_polygon(base), _polygon(platform, rotation)],
        actuators=[np.stack([b, p]) for b, p in zip(base, platform, strict=True)],
        joints=np.vstack([base, platform]),
        end_point=pose[:3],
        reachable=reachable,
        ground=base,
        labels={
            "links": ["base", "platform"],
            "actuators": [f"leg {i + 1}" for i in range(len(base))],
        },
    )


def _is_name(value: Any) -> bool:
    """A design parameter's name, or ``-name`` for its negative (mirror-symmetric points)."""
    return isinstance(value, str) and value.removeprefix("-").isidentifier()


def _encoded(value: float | str, names: list[str]) -> tuple[float, float]:
    """An entry as the kernel reads it: (design column, sign) of a name, (-1, value) of a number."""
    if isinstance(value, str):
        return float(names.index(value.removeprefix("-"))), -1.0 if value.startswith("-") else 1.0
    return -1.0, value


def _number(value: Any, where: str) -> float | str:
    if _is_name(value):
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"{where} must be a finite number or a design parameter name, got {value!r}")
    return float(value)


def _point_list(value: Any, key: str) -> list[list[float | str]]:
    if not isinstance(value, Sequence) or isinstance(value, str) or not value:
        raise ValueError(f"{key} must be a non-empty list of points [x, y, z], got {value!r}")
    points = []
    for i, point in enumerate(value):
        if not isinstance(point, Sequence) or isinstance(point, str) or len(point) != 3:
            raise ValueError(f"{key}[{i}] must be a point [x, y, z], got {point!r}")
        points.append([_number(v, f"{key}[{i}][{j}]") for j, v in enumerate(point)])
    return points


class LegPlatform(Model):
    """A platform on prismatic UPS legs: what :class:`UpsLegs` and the Gough-Stewart platform share.

    Subclasses implement :meth:`points`; the rows are spatial when the poses have an orientation.
    A subclass whose task keeps some of the six rows sets :attr:`kept_rows` and
    :meth:`full_poses`.
    """

    #: The columns of ``[u_i, (R p_i) x u_i]`` the matrix keeps, in task order; None: all of them
    #: for spatial poses, ``u_i`` for positions.
    kept_rows: tuple[int, ...] | None = None

    def full_poses(self, poses: NDArray[np.float64]) -> NDArray[np.float64]:
        """The poses as :func:`leg_vectors` reads them (the task's own by default)."""
        return poses

    def points(self, design: NDArray[np.float64]) -> tuple[NDArray[np.float64], ...]:
        """Base points, platform points (each (..., n, 3)), leg_min and leg_max (...) at each design."""
        raise NotImplementedError

    def legs(self, design: ArrayLike, poses: ArrayLike) -> dict[str, NDArray[np.float64]]:
        """Base points, platform points (base frame) and leg vectors at each pose, see :func:`leg_vectors`."""
        design, poses = self.prepare(design, poses)
        base, local, _, _ = self.points(design)
        return leg_vectors(base, local, self.full_poses(poses))

    def _design_matrix(
        self, design: NDArray[np.float64], poses: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
        base, local, leg_min, leg_max = self.points(design)
        poses = self.full_poses(poses)
        matrix, valid = leg_rows(leg_vectors(base, local, poses), leg_min, leg_max, poses.shape[-1] == 6)
        return (matrix if self.kept_rows is None else matrix[..., list(self.kept_rows)]), valid

    def spatial_geometry(self, design: ArrayLike, pose: ArrayLike) -> SpatialGeometry:
        """Base, platform and legs at one pose (see :class:`~isoscale.models.base.SpatialGeometry`)."""
        design, pose = self.prepare(design, pose)
        base, local, leg_min, leg_max = self.points(design)
        pose = self.full_poses(pose)
        parts = leg_vectors(base, local, pose)
        _, valid = leg_rows(parts, leg_min, leg_max, spatial=False)
        return legs_geometry(parts, pose, bool(valid))


class UpsLegs(LegPlatform, ConfiguredModel):
    """n prismatic UPS legs between base points and platform points, any of them design parameters.

    Parameters
    ----------
    base, platform : sequence of [x, y, z]
        One point per leg: ``b_i`` in the base frame, ``p_i`` in the platform frame (the
        study's length unit); an entry may be a design parameter's name, or ``"-name"`` for
        its negative.
    leg_min, leg_max : float or str, optional
        The leg length limits (default 0 and no limit), numbers or design parameter names.
    task : {"spatial", "position"} or list of str
        ``"spatial"``: poses ``x y z roll pitch yaw``, rows ``[u_i, (R p_i) x u_i]``, task
        ``f_x f_y f_z tau_x tau_y tau_z``; ``"position"``: poses ``x y z`` with the platform
        level (its joints hold the orientation), rows ``u_i``, task ``f_x f_y f_z``. A list of
        the rows ``f_x ... tau_z``, each once, in the order of ``S_T``: the poses are the
        coordinates they control (``x y z roll pitch yaw`` in that order, ``tau_z`` controls
        ``yaw``), the others held at 0 by the mechanism's joints; the matrix is those columns
        of ``[u_i, (R p_i) x u_i]`` at the pose, in the list's order.

    Notes
    -----
    The design parameters are the names the points use in order of appearance, then the leg limits' (all lengths).
    """

    name = "ups-legs"
    summary = "any set of n prismatic UPS legs: tripods, hexapods of any geometry"
    relation = Relation.PARALLEL
    options: ClassVar[dict[str, tuple[str, ...]]] = {"task": LEG_TASKS}
    study_entries: ClassVar[tuple[str, ...]] = ("base", "platform", "leg_min", "leg_max")
    study_contract = STUDY_CONTRACT

    def __init__(
        self,
        base: Sequence[Sequence[float | str]] = (),
        platform: Sequence[Sequence[float | str]] = (),
        leg_min: float | str = 0.0,
        leg_max: float | str = NO_LIMIT,
        task: str | Sequence[str] = LEG_TASKS[0],
        **options: str,
    ) -> None:
        # The task is read here (a name or a list of rows), not by Model's check of string options.
        self.task: TaskRows = read_task(task, names=LEG_TASKS)
        super().__init__(**options)
        # (The name, or the list as given: option_values, typed for string options, holds either.)
        self.option_values: dict[str, Any] = {
            **self.option_values,
            "task": task if self.task.name is not None else list(task),
        }
        self.kept_rows = None if self.task.name is not None else self.task.rows
        self.base, self.platform = _point_list(base, "base"), _point_list(platform, "platform")
        if len(self.base) != len(self.platform):
            raise ValueError(
                f"base and platform must list one point per leg each, got {len(self.base)} base points "
                f"and {len(self.platform)} platform points"
            )
        self.leg_limits = (_number(leg_min, "leg_min"), _number(leg_max, "leg_max"))
        for key, value in zip(("leg_min", "leg_max"), self.leg_limits, strict=True):
            if isinstance(value, float) and value < 0:
                raise ValueError(f"{key} must be a length >= 0, got {value:g}")
        # Entries in the order of the kernel's table: leg_min, leg_max, then b_i and p_i leg by leg.
        entries = [*self.leg_limits] + [
            v for b, p in zip(self.base, self.platform, strict=True) for v in b + p
        ]
        for key, value in zip(("leg_min", "leg_max"), self.leg_limits, strict=True):
            if isinstance(value, str) and value.startswith("-"):
                raise ValueError(f"{key} must be a length >= 0 or a design parameter name, got {value!r}")
        # Named in order of appearance: the points' names, then the limits'.
        names = list(
            dict.fromkeys(v.removeprefix("-") for v in entries[2:] + entries[:2] if isinstance(v, str))
        )
        self._set_coordinates(
            design=[Coordinate(n, "length", minimum=0.0 if n in self.leg_limits else None) for n in names],
            poses=self.task.pose_coordinates(),
            task=self.task.task_coordinates(),
            actuators=[Coordinate(f"f{i + 1}", "force", f"leg {i + 1}") for i in range(len(self.base))],
        )
        # A list task's rows follow the table: m, then the m rows (absent for a named task).
        tail = [] if self.kept_rows is None else [len(self.kept_rows), *self.kept_rows]
        self._options = np.array(
            [len(self.base)] + [x for value in entries for x in _encoded(value, names)] + tail, dtype=float
        )

    def full_poses(self, poses: NDArray[np.float64]) -> NDArray[np.float64]:
        """A list task's poses as ``x y z roll pitch yaw``, the coordinates it does not control 0."""
        return poses if self.kept_rows is None else self.task.full_poses(poses)

    def study_entry(self, name: str) -> str | None:
        """The first point entry or leg limit naming design parameter ``name``: ``"base[1][0]"``."""
        for key, points in (("base", self.base), ("platform", self.platform)):
            for i, point in enumerate(points):
                for j, value in enumerate(point):
                    if isinstance(value, str) and value.removeprefix("-") == name:
                        return f"{key}[{i}][{j}]"
        for key, value in zip(("leg_min", "leg_max"), self.leg_limits, strict=True):
            if value == name:
                return key
        return None

    @classmethod
    def from_study(cls, entries: Mapping[str, Any], units: Any, folder: Any = None) -> UpsLegs:
        """The legs of a study's ``[mechanism]``: quantities ("0.2 m") read in the study's length unit."""
        entries = dict(entries)

        def read(value: Any, where: str) -> Any:
            if _is_name(value) or not isinstance(value, (str, int, float)) or isinstance(value, bool):
                return value
            try:
                return units.convert(value, "length")
            except ValueError as error:
                raise ValueError(f"{where}: {error}") from None

        for key in ("base", "platform"):
            points = entries.get(key)
            if isinstance(points, list):
                entries[key] = [
                    [read(v, f"{key}[{i}][{j}]") for j, v in enumerate(p)] if isinstance(p, list) else p
                    for i, p in enumerate(points)
                ]
        for key in ("leg_min", "leg_max"):
            if key in entries:
                entries[key] = read(entries[key], key)
        return cls(**entries)

    def __repr__(self) -> str:
        return f"{type(self).__name__}({len(self.base)} legs, task={self.option_values['task']!r})"

    def points(self, design: NDArray[np.float64]) -> tuple[NDArray[np.float64], ...]:
        """Base points, platform points (each (..., n, 3)), leg_min and leg_max (...) at each design."""
        values = self._options[1 : 5 + 12 * len(self.base)].reshape(-1, 2)
        table = np.broadcast_to(values[:, 1], (*design.shape[:-1], len(values))).copy()
        for k, (source, sign) in enumerate(values):
            if source >= 0:
                table[..., k] = sign * design[..., int(source)]
        legs = table[..., 2:].reshape(*design.shape[:-1], len(self.base), 2, 3)
        return legs[..., 0, :], legs[..., 1, :], table[..., 0], table[..., 1]

    # benchmarks/bench_cells.py (README, "Cell culling"): on a six-parameter UPS hexapod 0.9 x
    # Culling's speed at 10^6 designs, 2.2 x at 1.1 x 10^7.
    prefers_cells = True
    cells_from_designs = 10_000_000

    def design_enclosure(self):
        from .enclosures import ups_legs_designs

        return ups_legs_designs

    def compiled(self):
        from .kernel import ups_legs

        return ups_legs, self._options
