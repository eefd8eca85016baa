"""The Delta robot: three revolute motors with parallelogram forearms, the platform translating.

Arm i sits at ``phi_i = 0, 120, 240`` deg: its motor axis passes through ``Rz(phi_i) [R, 0, 0]``,
tangential to the base circle; the motor angle ``theta_i`` is measured downward from the base
plane, the elbow is ``E_i = Rz(phi_i) [R + L_a cos theta_i, 0, -L_a sin theta_i]`` and the
platform joint ``P_i = p + Rz(phi_i) [r, 0, 0]`` with ``|P_i - E_i| = L_b``. Of the two motor
angles the elbow-out one (larger ``R + L_a cos theta_i``); none: the pose is unreachable. With
``s_i = P_i - E_i``, differentiating ``|P_i - E_i|^2 = L_b^2`` gives ``J_x p' = J_q theta'`` with
rows ``s_i^T`` of ``J_x`` and ``J_q = diag(s_i . dE_i/dtheta_i)``: the design matrix is the
inverse Jacobian ``J = J_q^-1 J_x`` (motor rates per radian from the platform velocity), task
``f_x f_y f_z``, actuators ``tau1 tau2 tau3``, the parallel relation (eq. 9-12).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ...numerics.scaling import Relation
from ..base import Coordinate, Model, SpatialGeometry, columns
from ..serial_chain import TASK_POSES, TASKS

__all__ = ["ARM_ANGLES", "Delta"]

#: The angles phi_i of the three arms about the vertical axis (degrees).
ARM_ANGLES = (0.0, 120.0, 240.0)


class Delta(Model):
    """A Delta robot: base radius R, platform radius r, upper arm L_a, forearm L_b."""

    name = "delta"
    summary = "Delta robot: three revolute motors, parallelogram forearms, a translating platform"
    relation = Relation.PARALLEL
    design_parameters = (
        Coordinate("base_radius", "length", "R: centre of the base to a motor axis", minimum=0.0),
        Coordinate("platform_radius", "length", "r: centre of the platform to a forearm joint", minimum=0.0),
        Coordinate("upper_arm", "length", "L_a: motor axis to elbow", minimum=0.0),
        Coordinate(
            "forearm", "length", "L_b: elbow to platform joint (the parallelogram's length)", minimum=0.0
        ),
    )
    pose_coordinates = TASK_POSES["position"]
    task_coordinates = TASKS["position"][1]
    actuator_coordinates = tuple(Coordinate(f"tau{i + 1}", "torque", f"motor {i + 1}") for i in range(3))

    def arms(self, design: ArrayLike, poses: ArrayLike) -> dict[str, NDArray[np.float64]]:
        """The three arms at each pose.

        Parameters
        ----------
        design : array_like, shape (..., 4)
        poses : array_like, shape (..., 3)
            The platform centre ``x y z`` (z < 0 below the base).

        Returns
        -------
        dict of ndarray
            ``theta``: shape (..., 3), the elbow-out motor angles (radians; NaN where an arm
            cannot reach); ``motors``, ``elbows``, ``joints``: shape (..., 3, 3), the points
            ``Rz(phi_i) [R, 0, 0]``, ``E_i`` and ``P_i`` in the base frame; ``tangents``:
            shape (..., 3, 3), ``dE_i/dtheta_i``; ``reached``: shape (..., 3), bool.
        """
        design, poses = self.prepare(design, poses)
        big_r, small_r, upper, forearm = (c[..., None] for c in columns(design))
        phi = np.deg2rad(ARM_ANGLES)
        c, s = np.cos(phi), np.sin(phi)
        px, py, pz = (c[..., None] for c in columns(poses))
        # The platform joint in each arm's frame, relative to its motor axis.
        x = c * px + s * py + small_r - big_r
        y = -s * px + c * py
        z = np.broadcast_to(pz, x.shape)
        a, b = -2.0 * upper * x, 2.0 * upper * z  # a cos theta + b sin theta = k
        k = forearm**2 - upper**2 - x**2 - y**2 - z**2
        norm = np.hypot(a, b)
        reached = (norm > 0) & (np.abs(k) <= norm)
        with np.errstate(invalid="ignore", divide="ignore"):
            centre, half = np.arctan2(b, a), np.arccos(k / norm)
        theta = np.where(np.cos(centre + half) >= np.cos(centre - half), centre + half, centre - half)
        theta = np.where(reached, theta, np.nan)
        zero = np.zeros_like(x)

        def turned(local_x, local_y, local_z):  # Rz(phi_i) applied to arm-frame vectors
            return np.stack([c * local_x - s * local_y, s * local_x + c * local_y, local_z], axis=-1)

        return {
            "theta": theta,
            "motors": turned(big_r + zero, zero, zero),
            "elbows": turned(big_r + upper * np.cos(theta), zero, -upper * np.sin(theta)),
            "joints": turned(x + big_r, y, z),
            "tangents": turned(-upper * np.sin(theta), zero, -upper * np.cos(theta)),
            "reached": reached,
        }

    def inverse_kinematics(
        self, design: ArrayLike, poses: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
        """The elbow-out motor angles (degrees), shape (..., 3), and where all three arms reach, shape (...)."""
        arms = self.arms(design, poses)
        return np.rad2deg(arms["theta"]), np.all(arms["reached"], axis=-1)

    def _design_matrix(
        self, design: NDArray[np.float64], poses: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
        arms = self.arms(design, poses)
        arm = arms["joints"] - arms["elbows"]  # s_i
        drive = np.sum(arm * arms["tangents"], axis=-1)  # the diagonal of J_q
        valid = np.all(arms["reached"] & (drive != 0), axis=-1)
        with np.errstate(invalid="ignore", divide="ignore"):
            matrix = arm / drive[..., None]
        return np.where(valid[..., None, None], matrix, 0.0), valid

    def spatial_geometry(self, design: ArrayLike, pose: ArrayLike) -> SpatialGeometry:
        """Base, motors, upper arms (the actuated links), forearms and platform at one pose.

        An arm that cannot reach is drawn without its upper arm (the forearm from the motor
        to the platform joint) and ``reachable`` is False.
        """
        design, pose = self.prepare(design, pose)
        arms = self.arms(design, pose)
        motors, joints = arms["motors"], arms["joints"]
        elbows = np.where(arms["reached"][:, None], arms["elbows"], motors)
        closed = [0, 1, 2, 0]
        return SpatialGeometry(
            links=[motors[closed], joints[closed]]
            + [np.stack([e, j]) for e, j in zip(elbows, joints, strict=True)],
            actuators=[np.stack([m, e]) for m, e in zip(motors, elbows, strict=True)],
            joints=np.vstack([motors, elbows, joints]),
            end_point=pose,
            reachable=bool(np.all(arms["reached"])),
            ground=motors,
            labels={
                "links": ["base", "platform"] + [f"forearm {i + 1}" for i in range(3)],
                "actuators": [f"upper arm {i + 1}" for i in range(3)],
            },
        )

    # benchmarks/bench_cells.py (README, "Cell culling"): 1.8 to 2.1 x Culling's speed at 10^6
    # designs, 8 x at 10^7; slower below 10^6 (0.5 to 0.8 x at 10^3 to 10^5).
    prefers_cells = True
    cells_from_designs = 1_000_000

    def design_enclosure(self):
        from .enclosures import delta_designs

        return delta_designs

    def compiled(self):
        from .kernel import delta

        return delta, np.zeros(1)
