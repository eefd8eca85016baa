"""Compiled (Numba) matrices of the planar serial arms, one (design, pose) at a time.

Each function has the signature ``matrix(design, pose, options, out) -> valid``:
``design`` and ``pose`` are 1-D float64 arrays in the model's order (angles in
degrees), ``options[0]`` the elbow sign where the arm has a branch, ``out`` the
(rows, cols) array the matrix is written to. They mirror the NumPy
``_design_matrix`` of each model exactly (tests compare the two).

This module imports Numba: the models import it only when a compiled kernel is needed.
"""

import math

from numba import njit

from . import _REACH_TOL

_DEG = math.pi / 180.0


@njit(cache=True, inline="always")
def _two_link(wx, wy, l1, l2, sign):
    """Planar two-link inverse kinematics: (q1, q2, reachable); see planar_serial."""
    product = 2.0 * l1 * l2
    if not product > 0.0:
        return 0.0, 0.0, False
    cos_q2 = (wx * wx + wy * wy - l1 * l1 - l2 * l2) / product
    if not abs(cos_q2) <= 1.0 + _REACH_TOL:
        return 0.0, 0.0, False
    cos_q2 = min(1.0, max(-1.0, cos_q2))
    q2 = sign * math.acos(cos_q2)
    q1 = math.atan2(wy, wx) - math.atan2(l2 * math.sin(q2), l1 + l2 * math.cos(q2))
    return q1, q2, True


@njit(cache=True)
def planar_rrr(design, pose, options, out):
    """RRR Jacobian ``xdot = J qdot`` (eq. 60-66), ``out`` shape (3, 3).

    Poses by inverse kinematics; ``options[0]`` is the elbow sign (-1 up, +1 down).
    """
    l1, l2, l3 = design[0], design[1], design[2]
    phi = pose[2] * _DEG
    q1, q2, ok = _two_link(pose[0] - l3 * math.cos(phi), pose[1] - l3 * math.sin(phi), l1, l2, options[0])
    if not ok:
        return False
    a1, a2 = q1, q1 + q2
    x3, y3 = l3 * math.cos(phi), l3 * math.sin(phi)
    x2, y2 = l2 * math.cos(a2) + x3, l2 * math.sin(a2) + y3
    x1, y1 = l1 * math.cos(a1) + x2, l1 * math.sin(a1) + y2
    out[0, 0], out[0, 1], out[0, 2] = -y1, -y2, -y3
    out[1, 0], out[1, 1], out[1, 2] = x1, x2, x3
    out[2, 0], out[2, 1], out[2, 2] = 1.0, 1.0, 1.0
    return True


@njit(cache=True)
def planar_rpr(design, pose, options, out):
    """RPR Jacobian ``xdot = J qdot`` (eq. 72-76 as read in the model), ``out`` shape (3, 3).

    See :class:`~isoscale.models.PlanarRPR`.
    """
    l = design[0]
    phi = pose[2] * _DEG
    wx, wy = pose[0] - l * math.cos(phi), pose[1] - l * math.sin(phi)
    q2 = math.hypot(wx, wy)
    if not q2 > 0.0:
        return False
    q1 = math.atan2(wy, wx)
    c1, s1 = math.cos(q1), math.sin(q1)
    # q1 + q3 is the orientation phi itself
    c13, s13 = math.cos(phi), math.sin(phi)
    out[0, 0], out[0, 1], out[0, 2] = -q2 * s1 - l * s13, c1, -l * s13
    out[1, 0], out[1, 1], out[1, 2] = q2 * c1 + l * c13, s1, l * c13
    out[2, 0], out[2, 1], out[2, 2] = 1.0, 0.0, 1.0
    return True


@njit(cache=True)
def planar_rr_mass(design, pose, options, out):
    """RR task-space mass matrix ``D = J^-T D' J^-1`` (eq. 67-71), ``out`` shape (2, 2).

    ``options[0]`` is the elbow sign (-1 up, +1 down).
    """
    l1, l2, link_mass, actuator_mass = design[0], design[1], design[2], design[3]
    q1, q2, ok = _two_link(pose[0], pose[1], l1, l2, options[0])
    if not ok:
        return False
    s1, c1 = math.sin(q1), math.cos(q1)
    s12, c12 = math.sin(q1 + q2), math.cos(q1 + q2)
    j00, j01 = -l1 * s1 - l2 * s12, -l2 * s12
    j10, j11 = l1 * c1 + l2 * c12, l2 * c12
    det = j00 * j11 - j01 * j10
    if not abs(det) > 1e-12 * max(abs(l1 * l2), 2.2250738585072014e-308):
        return False
    m1 = actuator_mass + link_mass * (l1 + l2) / 2.0
    m2 = link_mass * l2 / 2.0
    coupling = l1 * l2 * m2 * math.cos(q2)
    d11 = l2 * l2 * m2 + 2.0 * coupling + l1 * l1 * (m1 + m2)
    d12 = l2 * l2 * m2 + coupling
    d22 = l2 * l2 * m2
    # J^-1 = [[j11, -j01], [-j10, j00]] / det; D = J^-T D' J^-1
    i00, i01, i10, i11 = j11 / det, -j01 / det, -j10 / det, j00 / det
    a00, a01 = d11 * i00 + d12 * i10, d11 * i01 + d12 * i11
    a10, a11 = d12 * i00 + d22 * i10, d12 * i01 + d22 * i11
    out[0, 0] = i00 * a00 + i10 * a10
    out[0, 1] = i00 * a01 + i10 * a11
    out[1, 0] = i01 * a00 + i11 * a10
    out[1, 1] = i01 * a01 + i11 * a11
    return True
