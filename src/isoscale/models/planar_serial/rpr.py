"""The planar RPR serial arm with a prismatic middle joint (paper, Fig. 9, Appendix D)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ...numerics.scaling import Relation
from ..base import Coordinate, MechanismGeometry, columns
from . import PLANAR_POSE, PLANAR_TASK, PlanarSerialArm

__all__ = ["PlanarRPR"]


class PlanarRPR(PlanarSerialArm):
    """Planar serial arm: revolute q1, prismatic q2 along link 1, revolute q3, link l.

    The end point is ``q2 (cos q1, sin q1) + l (cos(q1 + q3), sin(q1 + q3))``
    with orientation ``q1 + q3``. The Jacobian columns (eq. 72-76, garbled in
    print; read as below) are
    ``dp/dq1 = (-q2 sin q1 - l sin(q1+q3), q2 cos q1 + l cos(q1+q3), 1)``,
    ``dp/dq2 = (cos q1, sin q1, 0)`` and
    ``dp/dq3 = (-l sin(q1+q3), l cos(q1+q3), 1)``.
    Inverse kinematics takes the extension ``q2 = |w| >= 0`` toward the wrist
    ``w = (x - l cos theta, y - l sin theta)``. ``q2`` carries a force, the
    other joints torques: ``S_J = Diag[tau1, f2, tau3]`` removes the mixed
    units (eq. 46).
    """

    name = "planar-rpr"
    summary = "planar RPR serial arm, prismatic middle joint (Appendix D)"
    relation = Relation.SERIAL
    design_parameters = (Coordinate("l", "length", "last link (the text's l1)"),)
    pose_coordinates = PLANAR_POSE
    task_coordinates = PLANAR_TASK
    actuator_coordinates = (
        Coordinate("tau1", "torque", "joint 1 (revolute)"),
        Coordinate("f2", "force", "joint 2 (prismatic)"),
        Coordinate("tau3", "torque", "joint 3 (revolute)"),
    )

    def _inverse(
        self, design: NDArray[np.float64], poses: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
        """Joints ``(q1 [rad], q2 [length], q3 [rad])``, shape (..., 3), and the mask."""
        (l,) = columns(design)
        x, y, theta = columns(poses)
        phi = np.deg2rad(theta)
        wx, wy = x - l * np.cos(phi), y - l * np.sin(phi)
        q1 = np.arctan2(wy, wx)
        q2 = np.hypot(wx, wy)
        # With zero extension the direction of q1 is undefined.
        reachable = q2 > 0
        return np.stack([q1, q2, phi - q1], axis=-1), reachable

    def forward_kinematics(
        self, design: NDArray[np.float64], joints: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """End-point pose ``(x, y, theta [deg])``, shape (..., 3), of ``(q1, q2, q3)``."""
        l = np.asarray(design, float)[..., 0]
        q1, q2, q3 = columns(np.asarray(joints, float))
        x = q2 * np.cos(q1) + l * np.cos(q1 + q3)
        y = q2 * np.sin(q1) + l * np.sin(q1 + q3)
        return np.stack([x, y, np.rad2deg(q1 + q3)], axis=-1)

    def geometry(self, design: ArrayLike, pose: ArrayLike) -> MechanismGeometry:
        """The arm at one pose: the extension ``q2`` along ``q1``, then the link ``l``.

        Parameters
        ----------
        design : array_like, shape (1,)
            ``(l,)``.
        pose : array_like, shape (3,)
            ``(x, y, theta [deg])`` of the end point.

        Returns
        -------
        MechanismGeometry
            ``actuators``: the prismatic joint from the base joint to the wrist
            ``q2 (cos q1, sin q1)``; ``links``: the wrist -> end point segment of
            length ``l`` (zero length for ``l = 0``); ``joints``: the base joint
            ``q1`` and the wrist joint ``q3``. ``reachable`` is False where the
            extension ``q2`` is zero (``q1`` undefined).
        """
        design, pose = self._geometry_inputs(design, pose)
        joints, reachable = self._inverse(design, pose)
        q1, q2, q3 = joints
        base = np.zeros(2)
        wrist = q2 * np.array([np.cos(q1), np.sin(q1)])
        end = wrist + design[0] * np.array([np.cos(q1 + q3), np.sin(q1 + q3)])
        return MechanismGeometry(
            links=[np.stack([wrist, end])],
            actuators=[np.stack([base, wrist])],
            joints=np.stack([base, wrist]),
            end_point=end,
            reachable=bool(reachable),
            ground=base[None],
            labels={"links": ["link l"], "actuators": ["q2 (prismatic)"], "joints": ["q1", "q3"]},
        )

    prefers_cells = True  # benchmarks/bench_cells.py (README, "Cell culling")

    def compiled_enclosure(self):
        from .enclosures import planar_rpr_poses

        return planar_rpr_poses

    def design_enclosure(self):
        from .enclosures import planar_rpr_designs

        return planar_rpr_designs

    def compiled(self):
        from .kernel import planar_rpr

        return planar_rpr, np.zeros(1)

    def _design_matrix(
        self, design: NDArray[np.float64], poses: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
        joints, reachable = self._inverse(design, poses)
        (l,) = columns(design)
        q1, q2, q3 = columns(joints)
        c1, s1 = np.cos(q1), np.sin(q1)
        c13, s13 = np.cos(q1 + q3), np.sin(q1 + q3)
        ones, zeros = np.ones_like(q1), np.zeros_like(q1)
        matrix = np.stack(
            [
                np.stack([-q2 * s1 - l * s13, c1, -l * s13], -1),
                np.stack([q2 * c1 + l * c13, s1, l * c13], -1),
                np.stack([ones, zeros, ones], -1),
            ],
            axis=-2,
        )
        return np.where(reachable[..., None, None], matrix, 0.0), reachable
