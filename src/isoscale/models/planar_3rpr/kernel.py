"""The compiled (Numba) 3-RPR Jacobian, one (design, pose) at a time (eq. 48, 57-59).

``planar_3rpr(design, pose, options, out) -> valid`` mirrors
:meth:`~isoscale.models.Planar3RPR._design_matrix` exactly (the tests compare the two).
This module imports Numba: the model imports it only when a compiled kernel is needed.
"""

import math

from numba import njit

from .triangle import _H

_DEG = math.pi / 180.0


@njit(cache=True, inline="always")
def _leg(x, y, bx, by, rx, ry, c, s, out, row, tolerance):
    cr_x = c * rx - s * ry
    cr_y = s * rx + c * ry
    dx = x - bx + cr_x
    dy = y - by + cr_y
    q = math.sqrt(dx * dx + dy * dy)
    if not q > tolerance:
        return False
    inverse = 1.0 / q
    out[row, 0] = dx * inverse
    out[row, 1] = dy * inverse
    out[row, 2] = (dy * cr_x - dx * cr_y) * inverse
    return True


@njit(cache=True)
def planar_3rpr(design, pose, options, out):
    """3-RPR Jacobian ``qdot = J xdot`` (eq. 48, 57-59), ``out`` shape (3, 3).

    See :class:`~isoscale.models.Planar3RPR`.
    """
    l1, l2, l3, l4, theta0 = design[0], design[1], design[2], design[3], design[4]
    x, y = pose[0], pose[1]
    phi = (theta0 + pose[2]) * _DEG
    c, s = math.cos(phi), math.sin(phi)
    tolerance = 1e-12 * max(abs(l4), 1.0)
    ok = _leg(x, y, 0.0, -l4, 0.0, -l1, c, s, out, 0, tolerance)
    ok &= _leg(x, y, _H * l4, 0.5 * l4, _H * l2, 0.5 * l2, c, s, out, 1, tolerance)
    ok &= _leg(x, y, -_H * l4, 0.5 * l4, -_H * l3, 0.5 * l3, c, s, out, 2, tolerance)
    return ok
