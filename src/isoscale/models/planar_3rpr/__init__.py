"""The 3-RPR planar parallel manipulator (paper, Fig. 3 and Appendix A-A)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ...numerics.scaling import Relation
from ..base import Coordinate, MechanismGeometry, Model, columns
from ..planar_serial import PLANAR_TASK
from .triangle import _H

__all__ = ["Planar3RPR"]


class Planar3RPR(Model):
    """Planar parallel manipulator with three prismatic legs (3-RPR).

    Base attachment points ``b1 = (0, -l4)``, ``b2 = (h l4, l4/2)``,
    ``b3 = (-h l4, l4/2)`` and platform points ``r1 = (0, -l1)``,
    ``r2 = (h l2, l2/2)``, ``r3 = (-h l3, l3/2)`` with ``h = sqrt(3)/2``
    (eq. 50-56; eq. 56 misprints l2 for l3). The platform at pose
    ``(x, y, theta)`` is turned by ``theta0 + theta``. Leg ``i`` is
    ``d_i = p - b_i + C r_i`` with length ``q_i = |d_i|`` (eq. 57-59) and the
    Jacobian ``qdot = J [xdot, ydot, thetadot]`` has rows (eq. 48)
    ``[d_i^T / q_i, d_i^T E C r_i / q_i]``, ``E`` the 90 deg rotation; the
    paper writes the last entry as ``det[p - b_i, C r_i] / q_i``, the same
    up to sign, which leaves every singular value unchanged.

    The angular column is per radian, so with lengths in cm the torque
    tau_k is in force x cm.
    """

    name = "planar-3rpr"
    summary = "3-RPR planar parallel manipulator (Appendix A-A)"
    relation = Relation.PARALLEL
    design_parameters = (
        Coordinate("l1", "length", "radius of platform point 1"),
        Coordinate("l2", "length", "radius of platform point 2"),
        Coordinate("l3", "length", "radius of platform point 3"),
        Coordinate("l4", "length", "radius of the base attachment points"),
        Coordinate("theta0", "angle", "platform offset angle"),
    )
    pose_coordinates = (
        Coordinate("x", "length", "platform centre, base frame"),
        Coordinate("y", "length", "platform centre, base frame"),
        Coordinate("theta", "angle", "platform rotation from theta0"),
    )
    task_coordinates = PLANAR_TASK
    actuator_coordinates = (
        Coordinate("f1", "force", "leg 1 (prismatic)"),
        Coordinate("f2", "force", "leg 2 (prismatic)"),
        Coordinate("f3", "force", "leg 3 (prismatic)"),
    )

    def pose_enclosure(
        self, design: ArrayLike, lower: ArrayLike, upper: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_]]:
        """Entrywise bounds of the Jacobian over pose boxes, for one design.

        Parameters
        ----------
        design : array_like, shape (5,)
        lower, upper : array_like, shape (k, 3)
            The corners of k pose boxes ``[x] x [y] x [theta]`` (degrees).

        Returns
        -------
        lo, hi : ndarray, shape (k, 3, 3)
            Every entry of the Jacobian at every pose of box j lies in ``[lo[j], hi[j]]``.
            Leg i, ``d_i = p - b_i + C r_i``, has the row ``[cos alpha_i, sin alpha_i,
            l_i sin(alpha_i - psi_i)]`` with ``alpha_i`` its direction and ``psi_i`` that of
            ``C r_i``: the bounds come from the exact range of ``alpha_i`` over the box (that of
            the box's corners' arcs), rounded outward (:mod:`.enclosures`).
        unbounded : ndarray of bool, shape (k,)
            Boxes where a leg may have zero length: no bound there.
        """
        from .enclosures import planar_3rpr_poses

        design = np.ascontiguousarray(design, dtype=float)
        lower = np.ascontiguousarray(lower, dtype=float)
        upper = np.ascontiguousarray(upper, dtype=float)
        lo, hi = np.empty((len(lower), 3, 3)), np.empty((len(lower), 3, 3))
        bounded = np.empty(len(lower), dtype=bool)
        planar_3rpr_poses(design, lower, upper, lo, hi, bounded)
        return lo, hi, ~bounded

    def compiled_enclosure(self):
        from .enclosures import planar_3rpr

        return planar_3rpr

    single_valued_in_cells = ("l4",)
    prefers_cells = True  # benchmarks/bench_cells.py (README, "Cell culling")

    def design_enclosure(self):
        from .enclosures import planar_3rpr_designs

        return planar_3rpr_designs

    def compiled(self):
        from .kernel import planar_3rpr

        return planar_3rpr, np.zeros(1)

    def _legs(self, design: NDArray[np.float64], poses: NDArray[np.float64]):
        """Leg vectors ``d_i`` and rotated platform points ``C r_i``, each (3, 2, ...)."""
        l1, l2, l3, l4, theta0 = columns(design)
        x, y, theta = columns(poses)
        phi = np.deg2rad(theta0 + theta)
        c, s = np.cos(phi), np.sin(phi)
        zero = np.zeros_like(l4)
        base = np.array([[zero, -l4], [_H * l4, 0.5 * l4], [-_H * l4, 0.5 * l4]])
        platform = np.array([[zero, -l1], [_H * l2, 0.5 * l2], [-_H * l3, 0.5 * l3]])
        rotated = np.stack(
            [c * platform[:, 0] - s * platform[:, 1], s * platform[:, 0] + c * platform[:, 1]], axis=1
        )
        legs = np.stack([x, y])[None] - base + rotated
        return legs, rotated

    def inverse_kinematics(
        self, design: NDArray[np.float64], poses: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """Leg lengths ``q_i = |d_i|`` (eq. 57-59), shape (..., 3)."""
        legs, _ = self._legs(*self.prepare(design, poses))
        return np.moveaxis(np.hypot(legs[:, 0], legs[:, 1]), 0, -1)

    def geometry(self, design: ArrayLike, pose: ArrayLike) -> MechanismGeometry:
        """The base, the platform and the legs at one pose.

        Parameters
        ----------
        design : array_like, shape (5,)
            ``(l1, l2, l3, l4, theta0 [deg])``.
        pose : array_like, shape (3,)
            ``(x, y, theta [deg])``.

        Returns
        -------
        MechanismGeometry
            ``links``: the base triangle ``b1 b2 b3`` and the platform triangle
            ``p + C r_i`` (both closed, shape (4, 2)), then the platform spokes
            ``p + C r_1 -> p -> p + C r_2``, ``p -> p + C r_3`` (shape (5, 2));
            ``C`` turns by ``theta0 + theta``. ``actuators``: leg ``i`` from
            ``b_i`` to ``p + C r_i`` (its length is :meth:`inverse_kinematics`).
            ``joints``: the base joints ``b_i`` then the platform joints.
            ``end_point``: the platform centre ``p``. ``reachable`` is False
            when a leg has zero length (the Jacobian does not exist).
        """
        design, pose = self._geometry_inputs(design, pose)
        legs, rotated = self._legs(design, pose)
        centre = pose[:2]
        platform = centre + rotated
        base = platform - legs
        _, valid = self._design_matrix(design, pose)
        closed = [0, 1, 2, 0]
        spokes = np.stack([platform[0], centre, platform[1], centre, platform[2]])
        return MechanismGeometry(
            links=[base[closed], platform[closed], spokes],
            actuators=[np.stack([base[i], platform[i]]) for i in range(3)],
            joints=np.concatenate([base, platform]),
            end_point=centre.copy(),
            reachable=bool(valid),
            ground=base,
            labels={
                "links": ["base", "platform", "platform spokes"],
                "actuators": ["leg 1", "leg 2", "leg 3"],
                "joints": ["b1", "b2", "b3", "p1", "p2", "p3"],
            },
        )

    def _design_matrix(
        self, design: NDArray[np.float64], poses: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
        legs, rotated = self._legs(design, poses)
        lengths = np.hypot(legs[:, 0], legs[:, 1])
        # d_i^T E C r_i with E the 90 deg rotation: the leg's rate per radian.
        angular = legs[:, 1] * rotated[:, 0] - legs[:, 0] * rotated[:, 1]
        rows = np.stack([legs[:, 0], legs[:, 1], angular], axis=-1)
        # A leg of zero length has no direction: the Jacobian does not exist.
        scale = np.maximum(np.abs(design[..., 3]), 1.0)
        valid = np.all(lengths > 1e-12 * scale, axis=0)
        safe = np.where(lengths > 0, lengths, 1.0)
        matrix = np.moveaxis(rows / safe[..., None], 0, -2)
        return np.where(valid[..., None, None], matrix, 0.0), valid
