"""What the planar serial arms share: coordinates, two-link inverse kinematics, the Jacobian."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..base import Coordinate, MechanismGeometry, Model

__all__ = [
    "BRANCHES",
    "PLANAR_POSE",
    "PLANAR_TASK",
    "PlanarSerialArm",
    "elbow_sign",
    "planar_jacobian",
    "serial_geometry",
    "two_link_inverse",
]

#: Elbow branches. "up": q2 <= 0, the elbow on the counter-clockwise side of
#: the line from the base to the wrist (above it for a target along +x);
#: "down": q2 >= 0. For a workspace symmetric about the base's j axis and a
#: diagonal S_T the two give the same GII (mirror images).
BRANCHES = ("up", "down")


def elbow_sign(branch: str) -> float:
    """The sign of q2 on an elbow ``branch``: -1 for "up", +1 for "down"."""
    return -1.0 if branch == "up" else 1.0


# Reachability tolerance on cos(q2): points on the workspace boundary of a
# design (fully stretched arm) count as reachable despite rounding.
_REACH_TOL = 1e-12


def two_link_inverse(
    wx: NDArray[np.float64],
    wy: NDArray[np.float64],
    l1: NDArray[np.float64],
    l2: NDArray[np.float64],
    branch: str,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_]]:
    """Joint angles (radians) of a planar two-link arm reaching ``(wx, wy)``.

    Parameters
    ----------
    wx, wy : ndarray, shape (...)
        The point to reach (the wrist), in the base frame.
    l1, l2 : ndarray, shape (...)
        Link lengths, both positive for a reachable point.
    branch : {"up", "down"}
        Elbow branch, see :data:`BRANCHES`.

    Returns
    -------
    q1, q2 : ndarray, shape (...)
    reachable : ndarray of bool, shape (...)
        False where the point lies outside the annulus ``|l1 - l2| <= r <= l1 + l2``
        or a link has zero length.
    """
    product = 2.0 * l1 * l2
    safe = np.where(product > 0, product, 1.0)
    cos_q2 = (wx * wx + wy * wy - l1 * l1 - l2 * l2) / safe
    reachable = (product > 0) & (np.abs(cos_q2) <= 1.0 + _REACH_TOL)
    cos_q2 = np.clip(cos_q2, -1.0, 1.0)
    q2 = elbow_sign(branch) * np.arccos(cos_q2)
    q1 = np.arctan2(wy, wx) - np.arctan2(l2 * np.sin(q2), l1 + l2 * np.cos(q2))
    return q1, q2, reachable


PLANAR_TASK = (
    Coordinate("f_i", "force", "force along the base i axis"),
    Coordinate("f_j", "force", "force along the base j axis"),
    Coordinate("tau_k", "torque", "torque about k"),
)
PLANAR_POSE = (
    Coordinate("x", "length", "end point, base frame"),
    Coordinate("y", "length", "end point, base frame"),
    Coordinate("theta", "angle", "orientation of the last link"),
)


def planar_jacobian(
    lengths: tuple[NDArray[np.float64], ...], angles: tuple[NDArray[np.float64], ...]
) -> NDArray[np.float64]:
    """Jacobian of a planar chain of revolute joints (eq. 60-66).

    Parameters
    ----------
    lengths : tuple of ndarray, each shape (...)
        Link lengths l1, ..., lk.
    angles : tuple of ndarray, each shape (...)
        Joint angles q1, ..., qk in radians.

    Returns
    -------
    ndarray, shape (..., 3, k)
        Rows: x, y, theta rates of the end point; columns: joint rates.
    """
    arrays = np.broadcast_arrays(*lengths, *angles)
    links = np.stack(arrays[: len(lengths)])
    absolute = np.cumsum(np.stack(arrays[len(lengths) :]), axis=0)
    link_x, link_y = links * np.cos(absolute), links * np.sin(absolute)
    # Column j moves everything distal to joint j: sum over links j..k.
    tail_x = np.cumsum(link_x[::-1], axis=0)[::-1]
    tail_y = np.cumsum(link_y[::-1], axis=0)[::-1]
    ones = np.ones_like(tail_x)
    return np.moveaxis(np.stack([-tail_y, tail_x, ones]), (0, 1), (-2, -1))


def serial_geometry(
    lengths: NDArray[np.float64], angles: NDArray[np.float64], reachable: bool, names: list[str]
) -> MechanismGeometry:
    """Geometry of a planar chain of revolute joints: links of ``lengths`` at relative ``angles`` [rad]."""
    absolute = np.cumsum(angles)
    steps = lengths[:, None] * np.stack([np.cos(absolute), np.sin(absolute)], axis=-1)
    points = np.concatenate([np.zeros((1, 2)), np.cumsum(steps, axis=0)])
    return MechanismGeometry(
        links=[points[k : k + 2] for k in range(len(lengths))],
        actuators=[],
        joints=points[:-1],
        end_point=points[-1],
        reachable=reachable,
        ground=points[:1],
        labels={"links": [f"link {k + 1}" for k in range(len(lengths))], "joints": names},
    )


class PlanarSerialArm(Model):
    """A planar serial arm whose poses ``(x, y, theta [deg])`` are reached by inverse kinematics.

    Subclasses implement ``_inverse(design, poses) -> (joints, reachable)`` on
    validated arrays of one batch shape.
    """

    def inverse_kinematics(
        self, design: ArrayLike, poses: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
        """Joint coordinates, shape (..., 3), and the reachable mask, shape (...).

        Parameters
        ----------
        design : array_like, shape (..., n_design)
        poses : array_like, shape (..., 3)
            ``(x, y, theta [deg])``; batch shapes broadcast.
        """
        return self._inverse(*self.prepare(design, poses))

    def _inverse(self, design: NDArray[np.float64], poses: NDArray[np.float64]):
        raise NotImplementedError
