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


# -- matrices of other shapes, for the general fused pass ------------------------------------------


def _toy_entries(a, b, x, y, i, j):
    """The entries of the toy matrices, in NumPy: smooth in the design (a, b) and the pose (x, y)."""
    return np.cos(a * (i + 1) + x * (j + 1)) + np.sin(b * (j + 1) - y * (i + 2)) + (i == j) * (1.0 + a)


@njit(cache=True)
def _toy_entry(a, b, x, y, i, j):
    """One entry of the toy matrices, written again for the compiled kernels."""
    diagonal = 1.0 + a if i == j else 0.0
    return np.cos(a * (i + 1) + x * (j + 1)) + np.sin(b * (j + 1) - y * (i + 2)) + diagonal


class ToyRedundantArm(Model):
    """A serial toy: 6 task coordinates, 7 joints (the normalised ``S_J^-1 J^T S_T`` is 7 x 6).

    Not a mechanism: a smooth 6 x 7 matrix function that is invalid where ``x + y > 1.5``,
    to check the fused pass on a non-square, larger matrix against the NumPy one.
    """

    name = "toy-redundant-arm"
    relation = Relation.SERIAL
    design_parameters = (Coordinate("a", "dimensionless"), Coordinate("b", "dimensionless"))
    pose_coordinates = (Coordinate("x", "dimensionless"), Coordinate("y", "dimensionless"))
    task_coordinates = tuple(Coordinate(f"t{i}", "dimensionless") for i in range(6))
    actuator_coordinates = tuple(Coordinate(f"q{j}", "dimensionless") for j in range(7))

    def _design_matrix(self, design, poses):
        a, b = design[..., 0, None, None], design[..., 1, None, None]
        x, y = poses[..., 0, None, None], poses[..., 1, None, None]
        i, j = np.arange(6)[:, None], np.arange(7)[None, :]
        valid = poses[..., 0] + poses[..., 1] <= 1.5
        return _toy_entries(a, b, x, y, i, j) * valid[..., None, None], valid

    def compiled(self):
        return toy_arm_kernel, np.zeros(1)


@njit(cache=True)
def toy_arm_kernel(design, pose, options, out):
    """The compiled matrix of ToyRedundantArm."""
    if pose[0] + pose[1] > 1.5:
        return False
    for i in range(6):
        for j in range(7):
            out[i, j] = _toy_entry(design[0], design[1], pose[0], pose[1], i, j)
    return True


class ToyRedundantDrive(Model):
    """A parallel toy: 2 task coordinates, 3 actuators (the normalised ``S_T^-1 J^T S_J`` is 2 x 3)."""

    name = "toy-redundant-drive"
    relation = Relation.PARALLEL
    design_parameters = ToyRedundantArm.design_parameters
    pose_coordinates = ToyRedundantArm.pose_coordinates
    task_coordinates = tuple(Coordinate(f"t{i}", "dimensionless") for i in range(2))
    actuator_coordinates = tuple(Coordinate(f"q{j}", "dimensionless") for j in range(3))

    def _design_matrix(self, design, poses):
        a, b = design[..., 0, None, None], design[..., 1, None, None]
        x, y = poses[..., 0, None, None], poses[..., 1, None, None]
        i, j = np.arange(3)[:, None], np.arange(2)[None, :]
        return _toy_entries(a, b, x, y, i, j), np.ones(poses.shape[:-1], dtype=bool)

    def compiled(self):
        return toy_drive_kernel, np.zeros(1)


@njit(cache=True)
def toy_drive_kernel(design, pose, options, out):
    """The compiled matrix of ToyRedundantDrive (3 x 2: J of a parallel model is m x n)."""
    for i in range(3):
        for j in range(2):
            out[i, j] = _toy_entry(design[0], design[1], pose[0], pose[1], i, j)
    return True
