"""Task rows: which rows of a twist ``[v; w]`` or a wrench ``[f; tau]`` a task keeps.

The paper's ``S'_T`` has one entry per task coordinate the application cares about (eq. 13-20),
whatever they are: a SCARA's task is ``f_x f_y f_z tau_z``, a 5-axis machine's five of the six.
A task is a list of row names in the order the user wants ``S_T`` in; the names ``"spatial"``,
``"position"`` and ``"planar"`` stand for the common sets.

Task-space poses of such a task are the pose coordinates the kept rows control, in the order
``x y z roll pitch yaw`` (``f_x``/``v_x`` controls ``x``, ..., ``tau_z``/``w_z`` controls ``yaw``;
``theta`` for the named ``"planar"``); the other coordinates are free (a serial chain's inverse
kinematics leaves them to the minimum-norm step) or held by the mechanism (a platform's joints).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..formatting import shown
from .base import Coordinate

__all__ = [
    "FORCE_ROWS",
    "NAMED_TASKS",
    "POSE_ROWS",
    "TASK_SPACE_ROTATIONS",
    "VELOCITY_ROWS",
    "TaskRows",
    "read_task",
]

#: The rows of a wrench at the task point, and their kinds.
FORCE_ROWS = ("f_x", "f_y", "f_z", "tau_x", "tau_y", "tau_z")
#: The rows of a twist (``relation = "velocity"``, eq. 1).
VELOCITY_ROWS = ("v_x", "v_y", "v_z", "w_x", "w_y", "w_z")
#: The pose coordinate each row controls (angles in degrees; R = Rz(yaw) Ry(pitch) Rx(roll)).
POSE_ROWS = ("x", "y", "z", "roll", "pitch", "yaw")
#: The named tasks and their rows.
NAMED_TASKS: Mapping[str, tuple[int, ...]] = {
    "spatial": (0, 1, 2, 3, 4, 5),
    "position": (0, 1, 2),
    "planar": (0, 1, 5),
}
#: The rotation rows a task with task-space poses may keep, and how its inverse kinematics reads
#: them: none (the orientation is free), the turn about the base z (``yaw = atan2(R10, R00)``),
#: or all three (``roll pitch yaw``).
TASK_SPACE_ROTATIONS: Mapping[tuple[int, ...], str] = {(): "none", (5,): "yaw", (3, 4, 5): "all"}
_FORCE_KINDS = ("force",) * 3 + ("torque",) * 3
_VELOCITY_KINDS = ("velocity",) * 3 + ("angular_velocity",) * 3


@dataclass(frozen=True)
class TaskRows:
    """The rows a task keeps, in the order of ``S_T``.

    Attributes
    ----------
    rows : tuple of int
        Indices into ``[v_x v_y v_z w_x w_y w_z]`` (or ``[f_x ... tau_z]``), unique, in task order.
    name : str or None
        The named task the rows were given as (``"spatial"``, ...), None for a list.
    """

    rows: tuple[int, ...]
    name: str | None = None

    @property
    def has_torques(self) -> bool:
        """Whether a rotational row is kept (a ``torque_point`` then means something)."""
        return any(r >= 3 for r in self.rows)

    @property
    def pose_rows(self) -> tuple[int, ...]:
        """The rows whose pose coordinates a task-space pose gives, in the order ``x ... yaw``."""
        return tuple(sorted(self.rows))

    @property
    def task_space_rotation(self) -> str | None:
        """How task-space poses give the orientation: ``"none"``, ``"yaw"`` or ``"all"``
        (:data:`TASK_SPACE_ROTATIONS`); None for another subset of the rotation rows
        (``tau_x`` alone, ``tau_x tau_y``): no pose coordinates control it."""
        return TASK_SPACE_ROTATIONS.get(tuple(r for r in self.pose_rows if r >= 3))

    def task_coordinates(self, velocity: bool = False) -> tuple[Coordinate, ...]:
        """The task coordinates (``S_T``'s order): forces and torques, or velocities."""
        names, kinds = (VELOCITY_ROWS, _VELOCITY_KINDS) if velocity else (FORCE_ROWS, _FORCE_KINDS)
        return tuple(Coordinate(names[r], kinds[r]) for r in self.rows)

    def pose_coordinates(self) -> tuple[Coordinate, ...]:
        """The task-space pose coordinates: those the kept rows control (``theta`` for ``"planar"``)."""
        return tuple(
            Coordinate(
                "theta" if (self.name == "planar" and r == 5) else POSE_ROWS[r],
                "length" if r < 3 else "angle",
            )
            for r in self.pose_rows
        )

    def full_poses(self, poses: NDArray[np.float64]) -> NDArray[np.float64]:
        """Task-space poses (..., n_pose) as ``x y z roll pitch yaw`` (..., 6): the coordinates the
        rows do not control 0 (held by a platform's joints)."""
        full = np.zeros((*poses.shape[:-1], 6))
        full[..., list(self.pose_rows)] = poses
        return full

    @property
    def label(self) -> str:
        """The task as a user wrote it: its name, or its rows ``[f_x, f_y, f_z, tau_z]``."""
        return self.name if self.name is not None else "[" + ", ".join(FORCE_ROWS[r] for r in self.rows) + "]"


def read_task(
    value: Any,
    velocity: bool = False,
    names: tuple[str, ...] = tuple(NAMED_TASKS),
    key: str = "task",
) -> TaskRows:
    """The rows of a task given by name or as a list of row names.

    Parameters
    ----------
    value : str or sequence of str
        A name of ``names`` or a list such as ``["f_x", "f_y", "f_z", "tau_z"]`` (``v_x ... w_z``
        when ``velocity``), each row once, in the order of ``S_T``.
    velocity : bool
        Whether the task is rated by velocities (``relation = "velocity"``).
    names : tuple of str
        The named tasks the model offers.
    key : str
        The option's name, for messages.

    Returns
    -------
    TaskRows

    Raises
    ------
    ValueError
        Naming ``key`` and the offending value: an unknown name, a row of the other family
        (``tau_z`` for a velocity task), a repeated row, an empty list.
    """
    family, other = (VELOCITY_ROWS, FORCE_ROWS) if velocity else (FORCE_ROWS, VELOCITY_ROWS)
    if isinstance(value, str):
        if value in names:
            return TaskRows(NAMED_TASKS[value], value)
        raise ValueError(
            f"option {key!r} must be one of {list(names)} or a list of task rows from "
            f"[{', '.join(family)}], got {shown(value)}"
        )
    if not isinstance(value, (list, tuple)) or not value:
        raise ValueError(
            f"option {key!r} must be a task name or a non-empty list of task rows, got {shown(value)}"
        )
    rows = []
    for k, row in enumerate(value):
        if isinstance(row, str) and row in family:
            index = family.index(row)
            if index in rows:
                raise ValueError(f"{key}[{k}]: row {row!r} is listed twice")
            rows.append(index)
        elif isinstance(row, str) and row in other:
            relation = "velocity" if not velocity else "force"
            raise ValueError(
                f"{key}[{k}]: {row!r} is a row of a {relation} task; this task's rows are [{', '.join(family)}]"
            )
        else:
            raise ValueError(f"{key}[{k}] must be one of [{', '.join(family)}], got {shown(row)}")
    return TaskRows(tuple(rows))
