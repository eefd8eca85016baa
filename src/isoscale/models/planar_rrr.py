"""The planar RRR serial arm (paper, Fig. 6 and Appendix B)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..numerics.scaling import Relation
from .base import Coordinate, MechanismGeometry, Model, columns
from .planar_serial import BRANCHES, elbow_sign, two_link_inverse

__all__ = ["PlanarRRR"]

_PLANAR_TASK = (
    Coordinate("f_i", "force", "force along the base i axis"),
    Coordinate("f_j", "force", "force along the base j axis"),
    Coordinate("tau_k", "torque", "torque about k"),
)
_PLANAR_POSE = (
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


def _serial_geometry(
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


class PlanarRRR(Model):
    """Planar serial arm with three revolute joints (RRR).

    Poses are reached by inverse kinematics: the wrist is
    ``(x - l3 cos theta, y - l3 sin theta)`` and the first two links reach it on
    the chosen elbow ``branch``. ``tau = J^T [f_i, f_j, tau_k]`` (eq. 40).
    """

    name = "planar-rrr"
    summary = "planar RRR serial arm (Appendix B)"
    relation = Relation.SERIAL
    design_parameters = (
        Coordinate("l1", "length", "link 1"),
        Coordinate("l2", "length", "link 2"),
        Coordinate("l3", "length", "link 3"),
    )
    pose_coordinates = _PLANAR_POSE
    task_coordinates = _PLANAR_TASK
    actuator_coordinates = (
        Coordinate("tau1", "torque", "joint 1 (revolute)"),
        Coordinate("tau2", "torque", "joint 2 (revolute)"),
        Coordinate("tau3", "torque", "joint 3 (revolute)"),
    )
    options = {"branch": BRANCHES}

    def inverse_kinematics(
        self, design: ArrayLike, poses: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
        """Joint angles (radians), shape (..., 3), and the reachable mask.

        Parameters
        ----------
        design : array_like, shape (..., n_design)
        poses : array_like, shape (..., 3)
            ``(x, y, theta [deg])``; batch shapes broadcast.
        """
        return self._inverse(*self.prepare(design, poses))

    def _inverse(
        self, design: NDArray[np.float64], poses: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
        l1, l2, l3 = columns(design)
        x, y, theta = columns(poses)
        phi = np.deg2rad(theta)
        q1, q2, reachable = two_link_inverse(
            x - l3 * np.cos(phi), y - l3 * np.sin(phi), l1, l2, self.option_values["branch"]
        )
        return np.stack([q1, q2, phi - q1 - q2], axis=-1), reachable

    def forward_kinematics(
        self, design: NDArray[np.float64], joints: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """End-point pose ``(x, y, theta [deg])``, shape (..., 3), of joint angles in radians."""
        lengths = np.asarray(design, float)
        absolute = np.cumsum(np.asarray(joints, float), axis=-1)
        x = np.sum(lengths * np.cos(absolute), axis=-1)
        y = np.sum(lengths * np.sin(absolute), axis=-1)
        return np.stack([x, y, np.rad2deg(absolute[..., -1])], axis=-1)

    def geometry(self, design: ArrayLike, pose: ArrayLike) -> MechanismGeometry:
        """The three links at one pose, from :meth:`inverse_kinematics` on the model's branch.

        Parameters
        ----------
        design : array_like, shape (3,)
            ``(l1, l2, l3)``.
        pose : array_like, shape (3,)
            ``(x, y, theta [deg])`` of the end point.

        Returns
        -------
        MechanismGeometry
            ``links``: three segments, base -> elbow -> wrist -> end point (shape
            (2, 2) each; a zero-length link is kept). ``joints``: base, elbow,
            wrist. ``actuators``: none (all joints revolute). For an unreachable
            pose (``reachable`` False) the arm is drawn in its closest
            configuration: the first two links stretched or folded toward the wrist.
        """
        design, pose = self._geometry_inputs(design, pose)
        joints, reachable = self._inverse(design, pose)
        return _serial_geometry(design, joints, bool(reachable), ["q1", "q2", "q3"])

    def compiled(self):
        from . import _kernels

        return _kernels.planar_rrr, np.array([elbow_sign(self.option_values["branch"])])

    def _design_matrix(
        self, design: NDArray[np.float64], poses: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
        joints, reachable = self._inverse(design, poses)
        matrix = planar_jacobian(tuple(columns(design)), tuple(columns(joints)))
        return np.where(reachable[..., None, None], matrix, 0.0), reachable
