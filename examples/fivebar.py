"""A planar five-bar linkage as a user's own isoscale model (docs/your-own-mechanism.md).

Two actuated revolute joints at B1 = (-d/2, 0) and B2 = (d/2, 0) drive proximal links of
lengths a1, a2 to the elbows E1, E2; distal links of lengths b1, b2 meet at the end point
P = (x, y). Working mode: the left elbow bends out to the left, the right one to the right.

Leg i closes |P - E_i| = b_i. Differentiating, with u_i = P - E_i and t_i the unit vector
normal to the proximal link, u_i . Pdot = a_i (u_i . t_i) qdot_i: the Jacobian of
qdot = J Pdot has rows u_i^T / (a_i u_i . t_i), the same convention as the 3-RPR (parallel
relation: the task forces are f = J^T tau).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from isoscale import Coordinate, MechanismGeometry, Model, Relation, model_factory

# |u . t| below this fraction of a b is a serial singularity: the Jacobian does not exist.
_SINGULAR = 1e-9


class FiveBar(Model):
    """The five-bar in NumPy: every design at every pose at once."""

    name = "fivebar"
    summary = "planar five-bar linkage, two actuated base joints (tutorial)"
    relation = Relation.PARALLEL
    design_parameters = (
        Coordinate("a1", "length", "proximal link 1"),
        Coordinate("a2", "length", "proximal link 2"),
        Coordinate("b1", "length", "distal link 1"),
        Coordinate("b2", "length", "distal link 2"),
        Coordinate("d", "length", "distance between the base joints"),
    )
    pose_coordinates = (Coordinate("x", "length", "end point"), Coordinate("y", "length", "end point"))
    task_coordinates = (
        Coordinate("f_i", "force", "force along i"),
        Coordinate("f_j", "force", "force along j"),
    )
    actuator_coordinates = (
        Coordinate("tau1", "torque", "base joint 1"),
        Coordinate("tau2", "torque", "base joint 2"),
    )

    def _legs(self, design, poses):
        """Per leg: base x, elbow (x, y), u = P - E, a, b, u . t and reachability, each of batch shape."""
        x, y = poses[..., 0], poses[..., 1]
        legs = []
        for k, side in ((0, -1.0), (1, 1.0)):
            a, b = design[..., k], design[..., k + 2]
            base_x = side * design[..., 4] / 2
            rx, ry = x - base_x, y + 0.0 * base_x
            rho = np.hypot(rx, ry)
            cosine = (a * a + rho * rho - b * b) / np.where(rho * a > 0, 2 * a * rho, 1.0)
            reachable = (rho > 0) & (a > 0) & (np.abs(cosine) <= 1.0)
            # the left elbow (side -1) turns counterclockwise from the base-to-P line, the right one clockwise
            q = np.arctan2(ry, rx) - side * np.arccos(np.clip(cosine, -1.0, 1.0))
            elbow_x, elbow_y = base_x + a * np.cos(q), a * np.sin(q)
            ux, uy = x - elbow_x, y - elbow_y
            along = -ux * np.sin(q) + uy * np.cos(q)
            legs.append((base_x, elbow_x, elbow_y, ux, uy, a, b, along, reachable, q))
        return legs

    def inverse_kinematics(self, design, poses):
        """The actuated joint angles (q1, q2) [rad] at each pose, shape (..., 2), and reachability."""
        design, poses = self.prepare(design, poses)
        legs = self._legs(design, poses)
        return np.stack([leg[9] for leg in legs], axis=-1), legs[0][8] & legs[1][8]

    def _design_matrix(self, design, poses):
        legs = self._legs(design, poses)
        valid = np.logical_and.reduce(
            [reach & (np.abs(along) > _SINGULAR * b) for *_, b, along, reach, _ in legs]
        )
        rows = []
        for _, _, _, ux, uy, a, _, along, _, _ in legs:
            scale = np.where(valid, a * along, 1.0)
            rows.append(
                np.stack([np.where(valid, ux / scale, 0.0), np.where(valid, uy / scale, 0.0)], axis=-1)
            )
        return np.stack(rows, axis=-2), valid

    def geometry(self, design, pose):
        design, pose = self._geometry_inputs(design, pose)
        legs = self._legs(design, pose)
        _, valid = self._design_matrix(design, pose)
        point = np.asarray(pose[:2], dtype=float)
        bases = np.array([[float(leg[0]), 0.0] for leg in legs])
        elbows = np.array([[float(leg[1]), float(leg[2])] for leg in legs])
        return MechanismGeometry(
            links=[np.stack([bases[0], elbows[0], point]), np.stack([bases[1], elbows[1], point]), bases],
            actuators=[],
            joints=np.concatenate([bases, elbows, point[None]]),
            end_point=point,
            reachable=bool(valid),
            ground=bases,
            labels={"links": ["leg 1", "leg 2", "base"], "joints": ["B1", "B2", "E1", "E2", "P"]},
        )


@njit(cache=True)
def fivebar_kernel(design, pose, options, out):
    """The five-bar's Jacobian at one design and one pose, into ``out`` (2, 2); False if it does not exist."""
    half = design[4] / 2
    for leg in range(2):
        bx = -half if leg == 0 else half
        a, b = design[leg], design[leg + 2]
        rx, ry = pose[0] - bx, pose[1]
        rho = math.hypot(rx, ry)
        if rho <= 0.0 or a <= 0.0:
            out[:, :] = 0.0
            return False
        cosine = (a * a + rho * rho - b * b) / (2 * a * rho)
        if abs(cosine) > 1.0:
            out[:, :] = 0.0
            return False
        q = math.atan2(ry, rx) + (1.0 if leg == 0 else -1.0) * math.acos(cosine)  # as in FiveBar._legs
        ux, uy = pose[0] - (bx + a * math.cos(q)), pose[1] - a * math.sin(q)
        along = -ux * math.sin(q) + uy * math.cos(q)
        if abs(along) <= _SINGULAR * b:
            out[:, :] = 0.0
            return False
        out[leg, 0], out[leg, 1] = ux / (a * along), uy / (a * along)
    return True


class CompiledFiveBar(FiveBar):
    """The same five-bar with its compiled kernel: the optimisers' fused, disk-cached pass."""

    name = "fivebar-compiled"

    def compiled(self):
        return fivebar_kernel, np.zeros(1)


@model_factory
def make():
    """The NumPy five-bar, for study files: ``model = "fivebar:make"``."""
    return FiveBar()


@model_factory
def make_compiled():
    """The compiled five-bar, for study files: ``model = "fivebar:make_compiled"``."""
    return CompiledFiveBar()
