"""The mass matrix of the planar RR arm (paper, Fig. 6 and Appendix C)."""

from __future__ import annotations

from typing import ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ...numerics.scaling import Relation
from ..base import Coordinate, MechanismGeometry, Model, columns
from . import BRANCHES, elbow_sign, planar_jacobian, serial_geometry, two_link_inverse

__all__ = ["PlanarRRMass"]


class PlanarRRMass(Model):
    """Task-space mass matrix ``D = J^-T D' J^-1`` of a planar RR arm (eq. 67-71).

    Point masses ``m1`` at the elbow and ``m2`` at the end point. Each link's
    mass ``link_mass * length`` is lumped half at each of its ends and the
    second actuator (``actuator_mass``) sits at the elbow:
    ``m1 = actuator_mass + link_mass (l1 + l2) / 2``, ``m2 = link_mass l2 / 2``
    (the reading that reproduces Table I). ``D'`` is eq. 68 and ``J`` eq. 71;
    ``f = D xddot`` (eq. 69) neglects the Jacobian's derivative, as the paper does.
    At a kinematic singularity ``D`` does not exist and the pose is marked invalid.
    """

    name = "planar-rr"
    summary = "planar RR arm, task-space mass matrix (Appendix C)"
    relation = Relation.MASS
    design_parameters = (
        Coordinate("l1", "length", "link 1"),
        Coordinate("l2", "length", "link 2"),
        Coordinate("link_mass", "linear_density", "mass per unit link length", 10.0, "g/cm"),
        Coordinate("actuator_mass", "mass", "mass of the elbow actuator", 50.0, "g"),
    )
    pose_coordinates = (
        Coordinate("x", "length", "end point, base frame"),
        Coordinate("y", "length", "end point, base frame"),
    )
    task_coordinates = (
        Coordinate("a_i", "acceleration", "acceleration along the base i axis"),
        Coordinate("a_j", "acceleration", "acceleration along the base j axis"),
    )
    actuator_coordinates = (
        Coordinate("f_i", "force", "force along the base i axis"),
        Coordinate("f_j", "force", "force along the base j axis"),
    )
    options: ClassVar[dict[str, tuple[str, ...]]] = {"branch": BRANCHES}

    def joint_mass_matrix(self, design: NDArray[np.float64], q2: NDArray[np.float64]) -> NDArray[np.float64]:
        """``D'`` of eq. 68, shape (..., 2, 2)."""
        l1, l2, link_mass, actuator_mass = columns(design)
        m1 = actuator_mass + link_mass * (l1 + l2) / 2
        m2 = link_mass * l2 / 2
        coupling = l1 * l2 * m2 * np.cos(q2)
        d11 = l2**2 * m2 + 2 * coupling + l1**2 * (m1 + m2)
        d12 = l2**2 * m2 + coupling
        d22 = np.broadcast_to(l2**2 * m2, d12.shape)
        return np.stack([np.stack([d11, d12], -1), np.stack([d12, d22], -1)], -2)

    def geometry(self, design: ArrayLike, pose: ArrayLike) -> MechanismGeometry:
        """The two links at one pose, by two-link inverse kinematics on the model's branch.

        Parameters
        ----------
        design : array_like, shape (4,)
            ``(l1, l2, link_mass, actuator_mass)``; the masses are not drawn.
        pose : array_like, shape (2,)
            ``(x, y)`` of the end point.

        Returns
        -------
        MechanismGeometry
            ``links``: base -> elbow -> end point (two segments, shape (2, 2));
            ``joints``: base and elbow (where ``m1`` sits; ``m2`` is at the end
            point). ``reachable`` is False outside the annulus
            ``|l1 - l2| <= r <= l1 + l2`` (the arm is then drawn stretched or
            folded toward the point) and at a kinematic singularity, where the
            mass matrix does not exist.
        """
        design, pose = self._geometry_inputs(design, pose)
        l1, l2 = design[:2]
        q1, q2, reachable = two_link_inverse(pose[0], pose[1], l1, l2, self.option_values["branch"])
        _, valid = self._design_matrix(design, pose)
        return serial_geometry(
            design[:2], np.array([q1, q2], dtype=float), bool(reachable and valid), ["q1", "q2"]
        )

    def design_enclosure(self):
        from .enclosures import planar_rr_mass_designs

        return planar_rr_mass_designs

    def compiled(self):
        from .kernel import planar_rr_mass

        return planar_rr_mass, np.array([elbow_sign(self.option_values["branch"])])

    def _design_matrix(
        self, design: NDArray[np.float64], poses: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
        l1, l2 = columns(design)[:2]
        x, y = columns(poses)
        q1, q2, reachable = two_link_inverse(x, y, l1, l2, self.option_values["branch"])
        jacobian = planar_jacobian((l1, l2), (q1, q2))[..., :2, :]
        # det J = l1 l2 sin q2: D exists only away from the stretched/folded arm.
        det = jacobian[..., 0, 0] * jacobian[..., 1, 1] - jacobian[..., 0, 1] * jacobian[..., 1, 0]
        scale = np.maximum(np.abs(l1 * l2), np.finfo(float).tiny)
        valid = reachable & (np.abs(det) > 1e-12 * scale)
        safe = np.where(valid[..., None, None], jacobian, np.eye(2))
        inverse = np.linalg.inv(safe)
        mass = np.swapaxes(inverse, -1, -2) @ self.joint_mass_matrix(design, q2) @ inverse
        return np.where(valid[..., None, None], mass, 0.0), valid
