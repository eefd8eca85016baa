"""A user's own model, defined outside isoscale, for the study-file import path."""

import numpy as np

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
