"""Rotations for the tests, written independently of the library's (Rodrigues' formula)."""

import numpy as np


def skew(axis):
    """The cross-product matrix ``[a]_x``."""
    x, y, z = axis
    return np.array([[0, -z, y], [z, 0, -x], [-y, x, 0]])


def rotation_about(axis, angle):
    """The rotation by ``angle`` (radians) about the unit ``axis``."""
    k = skew(axis)
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k
