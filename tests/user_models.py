"""A user's own model, defined outside isoscale, for the study-file import path."""

import numpy as np
from numba import njit

from isoscale import Coordinate, Model, Relation, model_factory


class PlanarPointMass(Model):
    """A point mass moved by two orthogonal prismatic actuators with gains k1 and k2.

    Its Jacobian is ``diag(k1, k2)`` everywhere: the GII is ``min(k) / max(k)``
    with homogeneous actuators. No compiled kernel: the NumPy path is used.
    """

    name = "point-mass"
    relation = Relation.SERIAL
    design_parameters = (Coordinate("k1", "dimensionless"), Coordinate("k2", "dimensionless"))
    pose_coordinates = (Coordinate("x", "length"), Coordinate("y", "length"))
    task_coordinates = (Coordinate("f_i", "force"), Coordinate("f_j", "force"))
    actuator_coordinates = (Coordinate("f1", "force"), Coordinate("f2", "force"))

    def _design_matrix(self, design, poses):
        k1, k2 = design[..., 0], design[..., 1]
        matrix = np.zeros((*design.shape[:-1], 2, 2))
        matrix[..., 0, 0], matrix[..., 1, 1] = k1, k2
        return matrix, np.ones(design.shape[:-1], dtype=bool)


@model_factory
def make():
    return PlanarPointMass()


@njit(cache=True)
def point_mass_kernel(design, pose, options, out):
    """The compiled per-pair matrix of PlanarPointMass: ``diag(k1, k2)``, valid everywhere."""
    out[0, 0], out[0, 1], out[1, 0], out[1, 1] = design[0], 0.0, 0.0, design[1]
    return True


class CompiledPointMass(PlanarPointMass):
    """The point mass with its own compiled kernel, importable by name: the cached fused path."""

    name = "compiled-point-mass"

    def compiled(self):
        return point_mass_kernel, np.zeros(1)
