"""The planar RRR serial arm (paper, Fig. 6 and Appendix B)."""

from __future__ import annotations

from typing import ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ...numerics.scaling import Relation
from ..base import Coordinate, MechanismGeometry, columns
from . import (
    BRANCHES,
    PLANAR_POSE,
    PLANAR_TASK,
    PlanarSerialArm,
    elbow_sign,
    planar_jacobian,
    serial_geometry,
    two_link_inverse,
)

__all__ = ["PlanarRRR"]


class PlanarRRR(PlanarSerialArm):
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
    pose_coordinates = PLANAR_POSE
    task_coordinates = PLANAR_TASK
    actuator_coordinates = (
        Coordinate("tau1", "torque", "joint 1 (revolute)"),
        Coordinate("tau2", "torque", "joint 2 (revolute)"),
        Coordinate("tau3", "torque", "joint 3 (revolute)"),
    )
    options: ClassVar[dict[str, tuple[str, ...]]] = {"branch": BRANCHES}

    def _inverse(
        self, design: NDArray[np.float64], poses: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
        """Joint angles (radians), shape (..., 3), and the reachable mask."""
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
        return serial_geometry(design, joints, bool(reachable), ["q1", "q2", "q3"])

    # benchmarks/bench_cells.py (README, "Cell culling"): 2.2 to 3 x Culling's speed on the
    # Fig. 7 study (10^6 designs), 1.2 x at 10^5; slower below (0.7 x at 10^3 and 10^4).
    prefers_cells = True
    cells_from_designs = 100_000

    def design_enclosure(self):
        from .enclosures import planar_rrr_designs

        return planar_rrr_designs

    def compiled(self):
        from .kernel import planar_rrr

        return planar_rrr, np.array([elbow_sign(self.option_values["branch"])])

    def _design_matrix(
        self, design: NDArray[np.float64], poses: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
        joints, reachable = self._inverse(design, poses)
        matrix = planar_jacobian(tuple(columns(design)), tuple(columns(joints)))
        return np.where(reachable[..., None, None], matrix, 0.0), reachable
