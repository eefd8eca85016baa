"""Compiled geometry that several mechanisms' kernels and enclosures share.

The rotation of a pose (``Rz(yaw) Ry(pitch) Rx(roll)``), and the interval geometry of the
enclosures (:meth:`isoscale.Model.design_enclosure`, :meth:`isoscale.Model.pose_enclosure`): exact
ranges of the angles and directions through which each model's matrix is written, rounded
outward. The interval arithmetic itself is :mod:`isoscale.numerics._interval_kernels`.

This module imports Numba: the mechanisms' kernels and enclosures import it, their models do not.
"""

import math

import numpy as np
from numba import njit

from ..numerics import _interval_kernels as iv

DEG = math.pi / 180.0
# Relative error allowed for each computed angle and length (a few hundred ulps).
ROUNDING = 1e-13

# -- rotations ---------------------------------------------------------------------------------


@njit(cache=True, inline="always")
def rotation_rpy(roll, pitch, yaw):
    """``Rz(yaw) Ry(pitch) Rx(roll)`` (radians), row-major."""
    cr, sr, cp, sp, cy, sy = (
        math.cos(roll),
        math.sin(roll),
        math.cos(pitch),
        math.sin(pitch),
        math.cos(yaw),
        math.sin(yaw),
    )
    return (
        cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,
        sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,
        -sp, cp * sr, cp * cr,
    )  # fmt: skip


@njit(cache=True, inline="always")
def pose_rotation(pose):
    """``R`` of a spatial pose ``x y z roll pitch yaw`` (degrees), row-major; the identity for a
    position pose ``x y z`` (the platform kept level)."""
    if pose.shape[0] == 6:
        return rotation_rpy(math.radians(pose[3]), math.radians(pose[4]), math.radians(pose[5]))
    return (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)


@njit(cache=True, inline="always")
def _held(pose, options, start, m, c):
    """Coordinate c of ``x y z roll pitch yaw`` at a pose of the task whose m rows are
    ``options[start:start + m]``: the pose's entry if a kept row controls it (the pose lists
    those coordinates in that order), else 0 (held by the mechanism)."""
    k, kept = 0, False
    for j in range(m):
        row = int(options[start + j])
        if row < c:
            k += 1
        elif row == c:
            kept = True
    return pose[k] if kept else 0.0


@njit(cache=True, inline="always")
def full_pose(pose, options, start, m):
    """The platform origin t and rotation R (row-major) of a pose of a task of rows (:func:`_held`)."""
    t = (
        _held(pose, options, start, m, 0),
        _held(pose, options, start, m, 1),
        _held(pose, options, start, m, 2),
    )
    r = rotation_rpy(
        math.radians(_held(pose, options, start, m, 3)),
        math.radians(_held(pose, options, start, m, 4)),
        math.radians(_held(pose, options, start, m, 5)),
    )
    return t, r


@njit(cache=True, inline="always")
def pick(c, v0, v1, v2, v3, v4, v5):
    """Entry c of ``(v0, ..., v5)``."""
    if c < 3:
        return v0 if c == 0 else (v1 if c == 1 else v2)
    return v3 if c == 3 else (v4 if c == 4 else v5)


# -- ranges of angles and directions over boxes ------------------------------------------------


@njit(cache=True, inline="always")
def lift(angle, reference):
    """``angle`` plus the multiple of 2 pi that brings it within pi of ``reference``."""
    return angle + 2.0 * math.pi * round((reference - angle) / (2.0 * math.pi))


@njit(cache=True, inline="always")
def sine_range(s0, s1, a0, a1, slack):
    """Bounds of ``sin`` on ``[a0 - slack, a1 + slack]`` from ``s0 = sin(a0)``, ``s1 = sin(a1)``."""
    lo, hi = iv.sin_from(s0, s1, a0 - slack, a1 + slack)
    return max(lo - slack, -1.0), min(hi + slack, 1.0)


@njit(cache=True, inline="always")
def cosine_range(c0, c1, a0, a1, slack):
    """Bounds of ``cos`` on ``[a0 - slack, a1 + slack]`` from ``c0 = cos(a0)``, ``c1 = cos(a1)``."""
    lo, hi = iv.cos_from(c0, c1, a0 - slack, a1 + slack)
    return max(lo - slack, -1.0), min(hi + slack, 1.0)


@njit(cache=True, inline="always")
def _end(x, y):
    """The cosine and sine of the direction of ``(x, y)``."""
    q = math.sqrt(x * x + y * y)
    return x / q, y / q


@njit(cache=True)
def leg_turn_range(l0, l1, g0, g1, cos0, sin0, cos1, sin1, rho):
    """The range of ``eps(l, gamma) = atan2(l sin gamma, rho + l cos gamma)`` over a box.

    Over ``[l0, l1] x [g0, g1]`` (the platform point's radius and its angle from ``p - b``,
    ``rho = |p - b| > 0``; ``cos0, sin0, cos1, sin1`` the cosines and sines of ``g0`` and ``g1``).
    Returns ``(e0, e1, c0, s0, c1, s1, slack, bounded)``: the range ``[e0, e1]``, the cosines
    and sines of its ends, and the error ``slack`` of each of these (rounding); not bounded where
    the leg may have zero length or the box may turn it by about a radian or more.

    ``d eps / d l = rho sin(gamma) / q^2`` keeps its sign along ``l``, so the extremes lie on the
    edges ``l = l0`` and ``l = l1``; along those, ``d eps / d gamma = l (l + rho cos gamma) / q^2``
    vanishes where ``cos gamma = -l / rho``. The range is that of the corners and those points.
    Lifting them next to one corner's value is right when the angle cannot change by pi over
    the box, which the derivatives' bounds (with ``q^2`` bounded below) guarantee.
    """
    c_lo, c_hi = iv.cos_from(cos0, cos1, g0, g1)
    s_lo, s_hi = iv.sin_from(sin0, sin1, g0, g1)
    a0, a1 = iv.mul(l0, l1, c_lo, c_hi)
    a0, a1 = iv.add(a0, a1, rho, rho)
    x0, _ = iv.sqr(a0, a1)
    b0, b1 = iv.mul(l0, l1, s_lo, s_hi)
    y0, _ = iv.sqr(b0, b1)
    q2 = iv.down(x0 + y0) * (1.0 - ROUNDING)
    if not q2 > 1e-12 * rho * rho:
        return 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, False
    reach = max(abs(l0), abs(l1))
    along_gamma = reach * (reach + rho) / q2
    along_l = rho / q2
    if not along_gamma * (g1 - g0) + along_l * (l1 - l0) < 2.0:
        return 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, False
    # The angles' own rounding (gamma, rho and the functions), through the derivatives' bounds.
    slack = ROUNDING * (
        1.0 + along_gamma * (1.0 + max(abs(g0), abs(g1))) + (along_l + reach / q2) * (reach + rho)
    )
    t0, t1 = iv.scale(c_lo, c_hi, rho)
    t0, t1 = iv.add(l0, l1, t0, t1)  # l + rho cos gamma
    if l0 > 0.0 and (s_lo > 0.0 or s_hi < 0.0) and (t0 > 0.0 or t1 < 0.0):
        # The usual cell: eps is monotone along both axes (the signs of sin gamma and of
        # l + rho cos gamma hold) and stays in one open half-plane (no wrap): two corners.
        up_l = s_lo > 0.0
        up_gamma = t0 > 0.0
        first_l, last_l = (l0, l1) if up_l else (l1, l0)
        first_c, first_s, last_c, last_s = (cos0, sin0, cos1, sin1) if up_gamma else (cos1, sin1, cos0, sin0)
        x0, y0 = rho + first_l * first_c, first_l * first_s
        x1, y1 = rho + last_l * last_c, last_l * last_s
        c0, s0 = _end(x0, y0)
        c1, s1 = _end(x1, y1)
        return math.atan2(y0, x0), math.atan2(y1, x1), c0, s0, c1, s1, slack, True
    reference = math.atan2(l0 * sin0, rho + l0 * cos0)
    low, high = np.inf, -np.inf
    low_x, low_y, high_x, high_y = 1.0, 0.0, 1.0, 0.0
    for corner in range(4):
        length = l0 if corner < 2 else l1
        c, s = (cos0, sin0) if corner % 2 == 0 else (cos1, sin1)
        x, y = rho + length * c, length * s
        value = lift(math.atan2(y, x), reference)
        if value < low:
            low, low_x, low_y = value, x, y
        if value > high:
            high, high_x, high_y = value, x, y
    for length in (l0, l1):
        if abs(length) <= rho:
            c = -length / rho
            root = math.acos(c)
            for sign in (1.0, -1.0):
                critical = sign * root
                x, y = rho + length * c, sign * length * math.sqrt(max(1.0 - c * c, 0.0))
                k = math.ceil((g0 - critical) / (2.0 * math.pi))
                if critical + 2.0 * math.pi * k <= g1:
                    value = lift(math.atan2(y, x), reference)
                    if value < low:
                        low, low_x, low_y = value, x, y
                    if value > high:
                        high, high_x, high_y = value, x, y
    c0, s0 = _end(low_x, low_y)
    c1, s1 = _end(high_x, high_y)
    return low, high, c0, s0, c1, s1, slack, True


@njit(cache=True)
def direction_range(x0, x1, y0, y1, length, psi0, psi1, cp0, sp0, cp1, sp1):
    """The range of the direction ``alpha`` of ``(x, y) + length (cos psi, sin psi)`` over the box
    ``[x0, x1] x [y0, y1] x [psi0, psi1]`` (``cp0, sp0, cp1, sp1`` the cosines and sines of the
    ``psi`` ends): ``(a0, a1, c0, s0, c1, s1, slack, bounded)`` as :func:`leg_turn_range`.

    For each ``psi`` the points form a rectangle; a convex set away from the origin sees its
    extreme directions at its corners, so the range is that of the four corners' arcs
    ``c_k + length u(psi)``, each :func:`leg_turn_range` about ``c_k``. Not bounded where the
    origin may lie in the set (its box of ``x + length cos psi``, ``y + ...`` holds it).
    """
    c_lo, c_hi = iv.cos_from(cp0, cp1, psi0, psi1)
    s_lo, s_hi = iv.sin_from(sp0, sp1, psi0, psi1)
    a0, a1 = iv.scale(c_lo, c_hi, length)
    dx0, dx1 = iv.add(x0, x1, a0, a1)
    b0, b1 = iv.scale(s_lo, s_hi, length)
    dy0, dy1 = iv.add(y0, y1, b0, b1)
    if (dx0 <= 0.0 <= dx1) and (dy0 <= 0.0 <= dy1):
        return 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, False
    low, high, slack = np.inf, -np.inf, 0.0
    low_c, low_s, high_c, high_s = 1.0, 0.0, 1.0, 0.0
    reference = 0.0
    for corner in range(4):
        cx = x0 if corner < 2 else x1
        cy = y0 if corner % 2 == 0 else y1
        rho = math.sqrt(cx * cx + cy * cy)
        if not rho > 0.0:
            return 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, False
        beta = math.atan2(cy, cx)
        cb, sb = cx / rho, cy / rho
        # gamma = psi - beta at both ends, by the sum formulas.
        e0, e1, c0, s0, c1, s1, turn, ok = leg_turn_range(
            length, length, psi0 - beta, psi1 - beta,
            cp0 * cb + sp0 * sb, sp0 * cb - cp0 * sb, cp1 * cb + sp1 * sb, sp1 * cb - cp1 * sb, rho,
        )  # fmt: skip
        if not ok:
            return 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, False
        if corner == 0:
            reference = beta + e0
        lo = lift(beta + e0, reference)
        hi = lo + (e1 - e0)
        if lo < low:
            low, low_c, low_s = lo, cb * c0 - sb * s0, sb * c0 + cb * s0
        if hi > high:
            high, high_c, high_s = hi, cb * c1 - sb * s1, sb * c1 + cb * s1
        slack = max(slack, turn + ROUNDING * (1.0 + abs(beta)))
    return low, high, low_c, low_s, high_c, high_s, slack, True


@njit(cache=True, inline="always")
def _base_angle_cosine(l1, l2, r):
    """``cos`` of the angle at the base of the triangle with sides ``l1``, ``r`` and ``l2`` opposite."""
    return (l1 * l1 + r * r - l2 * l2) / (2.0 * l1 * r)


@njit(cache=True)
def base_angle_cosine_range(l1a, l1b, l2a, l2b, r0, r1):
    """The range of :func:`_base_angle_cosine` over the box (every side positive).

    It falls with ``l2``; over ``(l1, r)`` it has no interior extremum (that needs ``l2 = 0``), and
    along an edge its extremum is at ``r = sqrt(l1^2 - l2^2)`` or ``l1 = sqrt(r^2 - l2^2)``.
    """
    low, high = np.inf, -np.inf
    for l2 in (l2a, l2b):
        for l1 in (l1a, l1b):
            for r in (r0, r1):
                value = _base_angle_cosine(l1, l2, r)
                low, high = min(low, value), max(high, value)
            k = l1 * l1 - l2 * l2
            if k > 0.0 and r0 < math.sqrt(k) < r1:
                value = _base_angle_cosine(l1, l2, math.sqrt(k))
                low, high = min(low, value), max(high, value)
        for r in (r0, r1):
            k = r * r - l2 * l2
            if k > 0.0 and l1a < math.sqrt(k) < l1b:
                value = _base_angle_cosine(math.sqrt(k), l2, r)
                low, high = min(low, value), max(high, value)
    return low, high


@njit(cache=True, inline="always")
def no_triangle(l1a, l1b, l2a, l2b, r0, r1):
    """Whether no sides ``l1`` in ``[l1a, l1b]``, ``l2`` in ``[l2a, l2b]`` and ``r`` in ``[r0, r1]``
    close a triangle (``|l1 - l2| <= r <= l1 + l2`` fails for each), by a gap ``g`` of 1e-5 of
    the lengths.

    A kernel reaches a point with two links only if the triangle closes, up to its own
    tolerance (``|cos| <= 1 + 1e-12``): across the gap its cosine's numerator, a product of two
    differences each beyond ``g``, misses by at least ``g^2`` (1e-10 of the squared lengths), so
    the kernel fails for every design of the box despite its rounding. A design enclosure
    returns -1 (no design has a matrix) on it.
    """
    gap = 1e-5 * (l1b + l2b + r1)
    return r0 > l1b + l2b + gap or l1a > r1 + l2b + gap or l2a > r1 + l1b + gap
