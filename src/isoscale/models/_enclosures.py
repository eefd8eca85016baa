"""Compiled enclosures of design matrices: over boxes of designs at one pose
(:meth:`isoscale.Model.design_enclosure`, for cell culling) and over boxes of poses for one design
(:meth:`isoscale.Model.pose_enclosure`, for certified GIIs), on exact reformulations of each
model's matrix, rounded outward."""

import math

import numpy as np
from numba import njit

from ..numerics import _interval_kernels as iv
from ._chain_kernel import _rotation_rpy

_H = math.sqrt(3.0) / 2.0
_DEG = math.pi / 180.0


# -- over boxes of designs, at one pose ---------------------------------------------------------
# The 3-RPR's base and platform points of leg i lie along the same directions.
_LEG_DIRECTIONS = (-0.5 * math.pi, math.pi / 6.0, 5.0 * math.pi / 6.0)
_BASE_POINTS = ((0.0, -1.0), (_H, 0.5), (-_H, 0.5))
# Relative error allowed for each computed angle and length (a few hundred ulps).
_ROUNDING = 1e-13


@njit(cache=True, inline="always")
def _lift(angle, reference):
    """``angle`` plus the multiple of 2 pi that brings it within pi of ``reference``."""
    return angle + 2.0 * math.pi * round((reference - angle) / (2.0 * math.pi))


@njit(cache=True, inline="always")
def _sine_range(s0, s1, a0, a1, slack):
    """Bounds of ``sin`` on ``[a0 - slack, a1 + slack]`` from ``s0 = sin(a0)``, ``s1 = sin(a1)``."""
    lo, hi = iv.sin_from(s0, s1, a0 - slack, a1 + slack)
    return max(lo - slack, -1.0), min(hi + slack, 1.0)


@njit(cache=True, inline="always")
def _cosine_range(c0, c1, a0, a1, slack):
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
    q2 = iv.down(x0 + y0) * (1.0 - _ROUNDING)
    if not q2 > 1e-12 * rho * rho:
        return 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, False
    reach = max(abs(l0), abs(l1))
    along_gamma = reach * (reach + rho) / q2
    along_l = rho / q2
    if not along_gamma * (g1 - g0) + along_l * (l1 - l0) < 2.0:
        return 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, False
    # The angles' own rounding (gamma, rho and the functions), through the derivatives' bounds.
    slack = _ROUNDING * (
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
        value = _lift(math.atan2(y, x), reference)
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
                    value = _lift(math.atan2(y, x), reference)
                    if value < low:
                        low, low_x, low_y = value, x, y
                    if value > high:
                        high, high_x, high_y = value, x, y
    c0, s0 = _end(low_x, low_y)
    c1, s1 = _end(high_x, high_y)
    return low, high, c0, s0, c1, s1, slack, True


@njit(cache=True)
def planar_3rpr_designs(lower, upper, pose, options, out_lo, out_hi):
    """Entrywise bounds of the 3-RPR Jacobian over the design box ``[lower, upper]`` at one pose.

    ``lower``, ``upper``: (l1, l2, l3, l4, theta0 [deg]) with ``l4`` single-valued; ``pose``:
    (x, y, theta [deg]); ``options`` unused. Writes ``out_lo``, ``out_hi`` (3 x 3); False where no
    bound holds.

    With ``p - b_i = rho_i (cos beta_i, sin beta_i)`` (it depends on ``l4`` only) and
    ``gamma_i = theta0 + theta + a_i - beta_i`` (``a_i`` the direction of the points of leg i),
    the leg turns from ``p - b_i`` by ``eps_i = atan2(l_i sin gamma_i, rho_i + l_i cos gamma_i)``
    and its row is ``[cos(beta_i + eps_i), sin(beta_i + eps_i), -rho_i sin(eps_i)]``: it depends
    on the design box through the one angle, whose exact range :func:`leg_turn_range` gives.
    """
    if lower[3] != upper[3]:
        return False
    l4 = lower[3]
    phi0 = (lower[4] + pose[2]) * _DEG
    phi1 = (upper[4] + pose[2]) * _DEG
    cp0, sp0, cp1, sp1 = math.cos(phi0), math.sin(phi0), math.cos(phi1), math.sin(phi1)
    for leg in range(3):
        ux, uy = _BASE_POINTS[leg]  # the direction a_i of the leg's points
        wx, wy = pose[0] - l4 * ux, pose[1] - l4 * uy
        rho = math.sqrt(wx * wx + wy * wy)
        if not rho > 0.0:
            return False
        beta = math.atan2(wy, wx)
        cb, sb = wx / rho, wy / rho
        # gamma = phi + a_i - beta at both ends, its cosines and sines by the sum formulas.
        co, so = ux * cb + uy * sb, uy * cb - ux * sb
        offset = _LEG_DIRECTIONS[leg] - beta
        e0, e1, c0, s0, c1, s1, slack, ok = leg_turn_range(
            lower[leg], upper[leg], phi0 + offset, phi1 + offset,
            cp0 * co - sp0 * so, sp0 * co + cp0 * so, cp1 * co - sp1 * so, sp1 * co + cp1 * so, rho,
        )  # fmt: skip
        if not ok:
            return False
        # The leg's direction beta + eps: its cosine and sine at both ends by the sum formulas.
        turn = slack + _ROUNDING * (1.0 + abs(beta))
        out_lo[leg, 0], out_hi[leg, 0] = _cosine_range(
            cb * c0 - sb * s0, cb * c1 - sb * s1, beta + e0, beta + e1, turn
        )
        out_lo[leg, 1], out_hi[leg, 1] = _sine_range(
            sb * c0 + cb * s0, sb * c1 + cb * s1, beta + e0, beta + e1, turn
        )
        lo, hi = _sine_range(s0, s1, e0, e1, slack)
        out_lo[leg, 2], out_hi[leg, 2] = iv.mul(lo, hi, -rho * (1.0 + _ROUNDING), -rho * (1.0 - _ROUNDING))
    return True


@njit(cache=True)
def _wrist_segment(x, y, c, s, l0, l1):
    """The wrist ``w = p - l (c, s)`` for ``l`` in ``[l0, l1]`` (a segment), seen from the base.

    Returns ``(near, far, a0, a1, c0, s0, c1, s1, slack, bounded)``: its least and greatest
    distance, the range ``[a0, a1]`` of its direction (monotone along a segment that misses the
    base) with the cosines and sines of the ends, and their rounding ``slack``; not bounded where
    it passes within rounding of the base.
    """
    nearest = min(max(x * c + y * s, l0), l1)
    near = math.hypot(x - nearest * c, y - nearest * s)
    scale = abs(x) + abs(y) + max(abs(l0), abs(l1))
    if not near > 1e-9 * scale:
        return near, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, False
    slack = _ROUNDING * (1.0 + scale / near)
    x0, y0 = x - l0 * c, y - l0 * s
    x1, y1 = x - l1 * c, y - l1 * s
    a0 = math.atan2(y0, x0)
    a1 = _lift(math.atan2(y1, x1), a0)
    q0, q1 = math.sqrt(x0 * x0 + y0 * y0), math.sqrt(x1 * x1 + y1 * y1)
    c0, s0, c1, s1 = x0 / q0, y0 / q0, x1 / q1, y1 / q1
    if a1 < a0:
        a0, a1, c0, s0, c1, s1 = a1, a0, c1, s1, c0, s0
    return near, max(q0, q1), a0, a1, c0, s0, c1, s1, slack, True


@njit(cache=True)
def planar_rpr_designs(lower, upper, pose, options, out_lo, out_hi):
    """Entrywise bounds of the RPR Jacobian over the design box ``[l0, l1]`` at one pose.

    With ``w = p - l (cos theta, sin theta)`` the wrist and ``p`` the end point, the Jacobian is
    ``[[-y, cos q1, -l sin theta], [x, sin q1, l cos theta], [1, 0, 1]]`` (``q2 (cos q1, sin q1)
    = w``): the design enters linearly and through the direction ``q1`` of ``w``, which turns
    monotonically along the segment ``w([l0, l1])``: its range is that of the segment's ends.
    False where the segment passes within rounding of the base joint (``q2 = 0``).
    """
    x, y = pose[0], pose[1]
    phi = pose[2] * _DEG
    c, s = math.cos(phi), math.sin(phi)
    l0, l1 = lower[0], upper[0]
    # The closest point of the segment to the base joint.
    _, _, a0, a1, c0, s0, c1, s1, slack, ok = _wrist_segment(x, y, c, s, l0, l1)
    if not ok:
        return False
    out_lo[0, 0] = out_hi[0, 0] = -y
    out_lo[1, 0] = out_hi[1, 0] = x
    out_lo[0, 1], out_hi[0, 1] = _cosine_range(c0, c1, a0, a1, slack)
    out_lo[1, 1], out_hi[1, 1] = _sine_range(s0, s1, a0, a1, slack)
    sine, cosine = (s - _ROUNDING, s + _ROUNDING), (c - _ROUNDING, c + _ROUNDING)
    out_lo[0, 2], out_hi[0, 2] = iv.mul(l0, l1, -sine[1], -sine[0])
    out_lo[1, 2], out_hi[1, 2] = iv.mul(l0, l1, cosine[0], cosine[1])
    out_lo[2, 0] = out_hi[2, 0] = 1.0
    out_lo[2, 1] = out_hi[2, 1] = 0.0
    out_lo[2, 2] = out_hi[2, 2] = 1.0
    return True


# -- over boxes of poses, for one design --------------------------------------------------------
@njit(cache=True)
def _direction_range(x0, x1, y0, y1, length, psi0, psi1, cp0, sp0, cp1, sp1):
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
        lo = _lift(beta + e0, reference)
        hi = lo + (e1 - e0)
        if lo < low:
            low, low_c, low_s = lo, cb * c0 - sb * s0, sb * c0 + cb * s0
        if hi > high:
            high, high_c, high_s = hi, cb * c1 - sb * s1, sb * c1 + cb * s1
        slack = max(slack, turn + _ROUNDING * (1.0 + abs(beta)))
    return low, high, low_c, low_s, high_c, high_s, slack, True


@njit(cache=True)
def planar_3rpr(design, lower, upper, out_lo, out_hi):
    """Entrywise bounds of the 3-RPR Jacobian over the pose box ``[lower, upper]`` (x, y, theta deg).

    Writes ``out_lo``, ``out_hi`` (3 x 3); False where a leg may have zero length (no bound).
    Leg i is ``d_i = p - b_i + l_i u(psi_i)`` with ``psi_i = theta0 + theta + a_i``; with
    ``alpha_i`` its direction, its row is ``[cos alpha_i, sin alpha_i, l_i sin(alpha_i - psi_i)]``:
    the pose box enters through the exact range of ``alpha_i`` (:func:`_direction_range`) and
    ``psi_i``.
    """
    l4, theta0 = design[3], design[4]
    for leg in range(3):
        ux, uy = _BASE_POINTS[leg]
        length = design[leg]
        # The platform point's angle psi = theta0 + theta + a_i at both ends of the box.
        psi0 = (theta0 + lower[2]) * _DEG + _LEG_DIRECTIONS[leg]
        psi1 = (theta0 + upper[2]) * _DEG + _LEG_DIRECTIONS[leg]
        psi_slack = _ROUNDING * (1.0 + abs(psi0) + abs(psi1))
        cp0, sp0, cp1, sp1 = math.cos(psi0), math.sin(psi0), math.cos(psi1), math.sin(psi1)
        x0, x1 = iv.sub(lower[0], upper[0], l4 * ux, l4 * ux)
        y0, y1 = iv.sub(lower[1], upper[1], l4 * uy, l4 * uy)
        a0, a1, c0, s0, c1, s1, slack, ok = _direction_range(
            x0, x1, y0, y1, length, psi0, psi1, cp0, sp0, cp1, sp1
        )
        if not ok:
            return False
        slack += psi_slack * (1.0 + abs(length))
        out_lo[leg, 0], out_hi[leg, 0] = _cosine_range(c0, c1, a0, a1, slack)
        out_lo[leg, 1], out_hi[leg, 1] = _sine_range(s0, s1, a0, a1, slack)
        # alpha - psi over the box, its sine at both ends by the sum formulas.
        d0, d1 = a0 - psi1, a1 - psi0
        lo, hi = _sine_range(s0 * cp1 - c0 * sp1, s1 * cp0 - c1 * sp0, d0, d1, 2.0 * slack + psi_slack)
        out_lo[leg, 2], out_hi[leg, 2] = iv.scale(lo, hi, length)
        out_lo[leg, 2], out_hi[leg, 2] = (
            out_lo[leg, 2] - _ROUNDING * abs(length),
            out_hi[leg, 2] + _ROUNDING * abs(length),
        )
    return True


@njit(cache=True)
def planar_3rpr_poses(design, lower, upper, out_lo, out_hi, bounded):
    """:func:`planar_3rpr` for k boxes (``lower``, ``upper`` shape (k, 3); out shape (k, 3, 3));
    an unbounded box gets ``[-inf, inf]``."""
    for k in range(lower.shape[0]):
        bounded[k] = planar_3rpr(design, lower[k], upper[k], out_lo[k], out_hi[k])
        if not bounded[k]:
            out_lo[k], out_hi[k] = -np.inf, np.inf


@njit(cache=True, inline="always")
def _base_angle_cosine(l1, l2, r):
    """``cos`` of the angle at the base of the triangle with sides ``l1``, ``r`` and ``l2`` opposite."""
    return (l1 * l1 + r * r - l2 * l2) / (2.0 * l1 * r)


@njit(cache=True)
def _base_angle_cosine_range(l1a, l1b, l2a, l2b, r0, r1):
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


@njit(cache=True)
def planar_rrr_designs(lower, upper, pose, options, out_lo, out_hi):
    """Entrywise bounds of the RRR Jacobian over the design box ``[lower, upper]`` at one pose.

    ``(l1, l2, l3)``; ``options[0]`` the elbow sign. Column k of the Jacobian is ``[-(y - y_k),
    x - x_k, 1]`` with ``(x_k, y_k)`` joint k: the base (a constant column), the wrist
    ``w = p - l3 u(theta)`` (the last column, ``l3 [-sin theta, cos theta, 1]``) and the elbow
    ``e = l1 u(q1)``, ``q1 = beta_w - sign delta`` with ``beta_w`` the direction of ``w`` (monotone
    along the segment ``w([l3])``) and ``delta`` the triangle's angle at the base,
    ``cos delta = (l1^2 + |w|^2 - l2^2) / (2 l1 |w|)`` (its exact range by
    :func:`_base_angle_cosine_range`). Bounds hold for the designs that reach the pose; False
    where none can be bounded (a side may vanish).
    """
    sign = options[0]
    x, y = pose[0], pose[1]
    phi = pose[2] * _DEG
    c, s = math.cos(phi), math.sin(phi)
    l1a, l1b, l2a, l2b, l3a, l3b = lower[0], upper[0], lower[1], upper[1], lower[2], upper[2]
    if not (l1a > 0.0 and l2a > 0.0):
        return False
    # The wrist segment: its distance range from the base and its directions.
    r0, r1, b0, b1, _, _, _, _, slack, ok = _wrist_segment(x, y, c, s, l3a, l3b)
    if not ok:
        return False
    b0, b1 = b0 - slack, b1 + slack
    r0, r1 = r0 * (1.0 - _ROUNDING), r1 * (1.0 + _ROUNDING)
    k0, k1 = _base_angle_cosine_range(l1a, l1b, l2a, l2b, r0, r1)
    # Only designs that reach the pose count: their cosine lies in [-1, 1]; rounding widens it.
    tolerance = 1e-12 * (1.0 + abs(k0) + abs(k1))
    k0, k1 = max(k0 - tolerance, -1.0), min(k1 + tolerance, 1.0)
    if k0 > k1:
        return False  # no design of the box reaches the pose
    d0, d1 = math.acos(k1) - 1e-15, math.acos(k0) + 1e-15
    q0, q1 = (b0 - d1, b1 - d0) if sign > 0 else (b0 + d0, b1 + d1)
    cos_lo, cos_hi = _cosine_range(math.cos(q0), math.cos(q1), q0, q1, 1e-15)
    sin_lo, sin_hi = _sine_range(math.sin(q0), math.sin(q1), q0, q1, 1e-15)
    ex0, ex1 = iv.mul(l1a, l1b, cos_lo, cos_hi)
    ey0, ey1 = iv.mul(l1a, l1b, sin_lo, sin_hi)
    out_lo[0, 0] = out_hi[0, 0] = -y
    out_lo[1, 0] = out_hi[1, 0] = x
    out_lo[0, 1], out_hi[0, 1] = iv.sub(ey0, ey1, y, y)
    out_lo[1, 1], out_hi[1, 1] = iv.sub(x, x, ex0, ex1)
    sine, cosine = (s - _ROUNDING, s + _ROUNDING), (c - _ROUNDING, c + _ROUNDING)
    out_lo[0, 2], out_hi[0, 2] = iv.mul(l3a, l3b, -sine[1], -sine[0])
    out_lo[1, 2], out_hi[1, 2] = iv.mul(l3a, l3b, cosine[0], cosine[1])
    for k in range(3):
        out_lo[2, k] = out_hi[2, k] = 1.0
    return True


@njit(cache=True)
def planar_rr_mass_designs(lower, upper, pose, options, out_lo, out_hi):
    """Entrywise bounds of the RR arm's task-space mass matrix over a design box at one pose.

    ``(l1, l2, link_mass, actuator_mass)``; ``options[0]`` the elbow sign. The joint-space mass
    matrix is that of a point mass ``m1 = actuator_mass + link_mass (l1 + l2) / 2`` at the elbow
    and ``m2 = link_mass l2 / 2`` at the end point, so ``D = J^-T D' J^-1 = m2 I + k f f^T`` with
    ``f = u(a2)`` the forearm's direction and ``k = m1 / sin^2 q2``:
    ``D = (m2 + k/2) I + (k/2) [[cos 2 a2, sin 2 a2], [sin 2 a2, -cos 2 a2]]``. At a pose
    ``r = |p|`` is fixed; ``cos q2 = -(l1^2 + l2^2 - r^2) / (2 l1 l2)`` and ``a2 = beta_p + sign
    delta`` (``delta`` the triangle's angle at the end point) have exact ranges
    (:func:`_base_angle_cosine_range`). Bounds hold for the designs that reach the pose; False
    where the elbow may be straight (``sin q2 = 0``: no mass matrix).
    """
    sign = options[0]
    x, y = pose[0], pose[1]
    r = math.hypot(x, y)
    l1a, l1b, l2a, l2b = lower[0], upper[0], lower[1], upper[1]
    if not (l1a > 0.0 and l2a > 0.0 and r > 0.0):
        return False
    tolerance = 1e-12
    # cos q2 over the box, for the designs that reach the pose.
    k0, k1 = _base_angle_cosine_range(l1a, l1b, r, r, l2a, l2b)
    c0, c1 = max(-k1 - tolerance * (1.0 + abs(k1)), -1.0), min(-k0 + tolerance * (1.0 + abs(k0)), 1.0)
    if c0 > c1:
        return False
    square_hi = iv.up(max(c0 * c0, c1 * c1))
    square_lo = 0.0 if c0 <= 0.0 <= c1 else iv.down(min(c0 * c0, c1 * c1))
    sin2_lo, sin2_hi = iv.down(1.0 - square_hi), iv.up(1.0 - square_lo)
    if not sin2_lo > 1e-12:
        return False
    # The forearm's direction a2 = beta + sign delta, and 2 a2.
    k0, k1 = _base_angle_cosine_range(l2a, l2b, l1a, l1b, r, r)
    k0, k1 = max(k0 - tolerance * (1.0 + abs(k0)), -1.0), min(k1 + tolerance * (1.0 + abs(k1)), 1.0)
    if k0 > k1:
        return False
    d0, d1 = math.acos(k1) - 1e-15, math.acos(k0) + 1e-15
    beta = math.atan2(y, x)
    t0, t1 = (2.0 * (beta + d0), 2.0 * (beta + d1)) if sign > 0 else (2.0 * (beta - d1), 2.0 * (beta - d0))
    slack = _ROUNDING * (1.0 + abs(t0) + abs(t1))
    cos_lo, cos_hi = _cosine_range(math.cos(t0), math.cos(t1), t0, t1, slack)
    sin_lo, sin_hi = _sine_range(math.sin(t0), math.sin(t1), t0, t1, slack)
    # The masses.
    m2_lo, m2_hi = iv.mul(lower[2], upper[2], l2a, l2b)
    m2_lo, m2_hi = iv.scale(m2_lo, m2_hi, 0.5)
    s0, s1 = iv.add(l1a, l1b, l2a, l2b)
    m1_lo, m1_hi = iv.mul(lower[2], upper[2], s0, s1)
    m1_lo, m1_hi = iv.scale(m1_lo, m1_hi, 0.5)
    m1_lo, m1_hi = iv.add(m1_lo, m1_hi, lower[3], upper[3])
    h0, h1, ok = iv.div(m1_lo, m1_hi, sin2_lo, sin2_hi)
    h0, h1 = iv.scale(h0, h1, 0.5)  # k / 2
    a0, a1 = iv.add(1.0, 1.0, cos_lo, cos_hi)
    a0, a1 = iv.mul(h0, h1, a0, a1)
    out_lo[0, 0], out_hi[0, 0] = iv.add(m2_lo, m2_hi, a0, a1)
    a0, a1 = iv.sub(1.0, 1.0, cos_lo, cos_hi)
    a0, a1 = iv.mul(h0, h1, a0, a1)
    out_lo[1, 1], out_hi[1, 1] = iv.add(m2_lo, m2_hi, a0, a1)
    out_lo[0, 1], out_hi[0, 1] = iv.mul(h0, h1, sin_lo, sin_hi)
    out_lo[1, 0], out_hi[1, 0] = out_lo[0, 1], out_hi[0, 1]
    return ok


@njit(cache=True, inline="always")
def _scaled_cosine(r0, r1, a0, a1):
    """``[r0, r1] x cos([a0, a1])`` for radii ``r0 >= 0``."""
    c0, c1 = iv.cos(a0, a1)
    return iv.mul(r0, r1, c0, c1)


@njit(cache=True, inline="always")
def _nearest(lo, hi):
    """The least ``|v|`` over ``[lo, hi]``."""
    return 0.0 if lo <= 0.0 <= hi else min(abs(lo), abs(hi))


@njit(cache=True, inline="always")
def _cross(a0, a1, b0, b1, c0, c1, d0, d1):
    """``[a] [b] - [c] [d]``."""
    p0, p1 = iv.mul(a0, a1, b0, b1)
    q0, q1 = iv.mul(c0, c1, d0, d1)
    return iv.sub(p0, p1, q0, q1)


@njit(cache=True, inline="always")
def _arm_coordinate(amplitude, phase, rp0, rp1, tp0, tp1):
    """Coordinate j of ``R p`` for ``p = r_p u(theta_p)``: ``r_p A_j cos(theta_p - phi_j)`` with
    ``(R_j0, R_j1) = A_j (cos phi_j, sin phi_j)``, a product of two independent ranges."""
    a0, a1 = _scaled_cosine(rp0, rp1, tp0 - phase, tp1 - phase)
    a0, a1 = iv.scale(a0, a1, amplitude)
    size = _ROUNDING * (abs(a0) + abs(a1))
    return a0 - size, a1 + size


@njit(cache=True)
def _leg_bounds(out_lo, out_hi, i, ax0, ax1, ay0, ay1, az0, az1, bx0, bx1, by0, by1, bz0, bz1, t, spatial):
    """Row i, ``[u, (R p) x u]`` (``u`` only unless ``spatial``), of a UPS leg ``L = t + R p - b``
    over boxes of ``R p`` (``a``) and ``b``: the leg's box, its direction ``u = L / |L|`` within
    ``|L - L_c| / min |L|`` of the centre's (the normalisation's Lipschitz bound on the convex
    box). False where the leg may have zero length."""
    lx0, lx1 = iv.sub(ax0, ax1, bx0, bx1)
    lx0, lx1 = iv.add(lx0, lx1, t[0], t[0])
    ly0, ly1 = iv.sub(ay0, ay1, by0, by1)
    ly0, ly1 = iv.add(ly0, ly1, t[1], t[1])
    lz0, lz1 = iv.sub(az0, az1, bz0, bz1)
    lz0, lz1 = iv.add(lz0, lz1, t[2], t[2])
    shortest = _nearest(lx0, lx1) ** 2 + _nearest(ly0, ly1) ** 2 + _nearest(lz0, lz1) ** 2
    spread = 0.25 * ((lx1 - lx0) ** 2 + (ly1 - ly0) ** 2 + (lz1 - lz0) ** 2)
    cx, cy, cz = 0.5 * (lx0 + lx1), 0.5 * (ly0 + ly1), 0.5 * (lz0 + lz1)
    shortest, centre_norm = math.sqrt(shortest) * (1.0 - _ROUNDING), math.sqrt(cx * cx + cy * cy + cz * cz)
    if not (shortest > 0.0 and centre_norm > 0.0):
        return False
    radius = math.sqrt(spread) / shortest * (1.0 + _ROUNDING) + _ROUNDING
    ux0, ux1 = max(cx / centre_norm - radius, -1.0), min(cx / centre_norm + radius, 1.0)
    uy0, uy1 = max(cy / centre_norm - radius, -1.0), min(cy / centre_norm + radius, 1.0)
    uz0, uz1 = max(cz / centre_norm - radius, -1.0), min(cz / centre_norm + radius, 1.0)
    out_lo[i, 0], out_hi[i, 0] = ux0, ux1
    out_lo[i, 1], out_hi[i, 1] = uy0, uy1
    out_lo[i, 2], out_hi[i, 2] = uz0, uz1
    if spatial:  # (R p) x u, coordinate by coordinate
        out_lo[i, 3], out_hi[i, 3] = _cross(ay0, ay1, uz0, uz1, az0, az1, uy0, uy1)
        out_lo[i, 4], out_hi[i, 4] = _cross(az0, az1, ux0, ux1, ax0, ax1, uz0, uz1)
        out_lo[i, 5], out_hi[i, 5] = _cross(ax0, ax1, uy0, uy1, ay0, ay1, ux0, ux1)
    return True


@njit(cache=True)
def gough_stewart_designs(lower, upper, pose, options, out_lo, out_hi):
    """Entrywise bounds of the hexapod's 6 x 6 inverse Jacobian over a design box at one pose.

    ``(base_radius, platform_radius, base_spread, platform_spread [deg], leg_min, leg_max)``.
    Row i, ``[u_i, (R p_i) x u_i]``, depends on the design only through leg i's two joints: each
    coordinate of ``b_i = r_b u(theta_b)`` and of ``R p_i = r_p (R_j0 cos theta_p + R_j1 sin
    theta_p)_j = r_p A_j cos(theta_p - phi_j)`` is a product of two independent ranges (exact),
    so the leg ``L_i = t + R p_i - b_i`` lies in a box; its direction ``u_i = L_i / |L_i|`` is
    within ``|L - L_c| / min |L|`` of the centre's (the normalisation's Lipschitz bound on the
    box, which is convex). The leg limits only decide which designs are feasible: the bounds hold
    for all. False where a leg may have zero length.
    """
    r = _rotation_rpy(math.radians(pose[3]), math.radians(pose[4]), math.radians(pose[5]))
    amplitude = (math.hypot(r[0], r[1]), math.hypot(r[3], r[4]), math.hypot(r[6], r[7]))
    phase = (math.atan2(r[1], r[0]), math.atan2(r[4], r[3]), math.atan2(r[7], r[6]))
    rb0, rb1, rp0, rp1 = lower[0], upper[0], lower[1], upper[1]
    for i in range(6):
        k = 120.0 * (i // 2)
        if i % 2 == 0:
            tb0, tb1 = k - 0.5 * upper[2], k - 0.5 * lower[2]
            tp0, tp1 = k - 60.0 + 0.5 * lower[3], k - 60.0 + 0.5 * upper[3]
        else:
            tb0, tb1 = k + 0.5 * lower[2], k + 0.5 * upper[2]
            tp0, tp1 = k + 60.0 - 0.5 * upper[3], k + 60.0 - 0.5 * lower[3]
        widen = _ROUNDING * (1.0 + abs(k))
        tb0, tb1 = tb0 * _DEG - widen, tb1 * _DEG + widen
        tp0, tp1 = tp0 * _DEG - widen, tp1 * _DEG + widen
        ax0, ax1 = _arm_coordinate(amplitude[0], phase[0], rp0, rp1, tp0, tp1)
        ay0, ay1 = _arm_coordinate(amplitude[1], phase[1], rp0, rp1, tp0, tp1)
        az0, az1 = _arm_coordinate(amplitude[2], phase[2], rp0, rp1, tp0, tp1)
        bx0, bx1 = _scaled_cosine(rb0, rb1, tb0, tb1)
        by0, by1 = _scaled_cosine(rb0, rb1, tb0 - 0.5 * math.pi, tb1 - 0.5 * math.pi)
        if not _leg_bounds(
            out_lo, out_hi, i, ax0, ax1, ay0, ay1, az0, az1, bx0, bx1, by0, by1, 0.0, 0.0, pose, True
        ):
            return False
    return True


@njit(cache=True, inline="always")
def _point_coordinate(lower, upper, options, k):
    """The range of entry k of the ups-legs table (a constant, or a factor times a design
    parameter; see :func:`~isoscale.models._parallel_kernels.ups_legs`)."""
    source, factor = options[2 * k + 1], options[2 * k + 2]
    if source < 0.0:
        return factor, factor
    return iv.scale(lower[int(source)], upper[int(source)], factor)


@njit(cache=True)
def ups_legs_designs(lower, upper, pose, options, out_lo, out_hi):
    """Entrywise bounds of the n UPS legs' inverse Jacobian over a design box at one pose.

    Row i depends on the design only through leg i's base and platform points, whose coordinates
    are constants or (signed) design parameters: ``R p`` by interval products, then the leg's box
    and direction as for the Gough-Stewart platform (:func:`_leg_bounds`). Position tasks keep
    the platform level (``R = I``, rows ``u_i``).
    """
    n = int(options[0])
    spatial = pose.shape[0] == 6
    if spatial:
        r = _rotation_rpy(math.radians(pose[3]), math.radians(pose[4]), math.radians(pose[5]))
    else:
        r = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)
    for i in range(n):
        k = 2 + 6 * i
        bx0, bx1 = _point_coordinate(lower, upper, options, k)
        by0, by1 = _point_coordinate(lower, upper, options, k + 1)
        bz0, bz1 = _point_coordinate(lower, upper, options, k + 2)
        px0, px1 = _point_coordinate(lower, upper, options, k + 3)
        py0, py1 = _point_coordinate(lower, upper, options, k + 4)
        pz0, pz1 = _point_coordinate(lower, upper, options, k + 5)
        ax0, ax1 = _rotated(r[0], r[1], r[2], px0, px1, py0, py1, pz0, pz1)
        ay0, ay1 = _rotated(r[3], r[4], r[5], px0, px1, py0, py1, pz0, pz1)
        az0, az1 = _rotated(r[6], r[7], r[8], px0, px1, py0, py1, pz0, pz1)
        if not _leg_bounds(
            out_lo, out_hi, i, ax0, ax1, ay0, ay1, az0, az1, bx0, bx1, by0, by1, bz0, bz1, pose, spatial
        ):
            return False
    return True


@njit(cache=True, inline="always")
def _rotated(r0, r1, r2, px0, px1, py0, py1, pz0, pz1):
    """``r0 [p_x] + r1 [p_y] + r2 [p_z]`` (a row of R times the point's box)."""
    a0, a1 = iv.scale(px0, px1, r0)
    b0, b1 = iv.scale(py0, py1, r1)
    a0, a1 = iv.add(a0, a1, b0, b1)
    b0, b1 = iv.scale(pz0, pz1, r2)
    return iv.add(a0, a1, b0, b1)


@njit(cache=True, inline="always")
def _quotient(a0, a1, b0, b1):
    """``[a] / [b]`` for ``[b]`` of one strict sign: (lo, hi, bounded)."""
    if b1 < 0.0:
        lo, hi, ok = iv.div(-a1, -a0, -b1, -b0)
        return lo, hi, ok
    return iv.div(a0, a1, b0, b1)


@njit(cache=True)
def delta_designs(lower, upper, pose, options, out_lo, out_hi):
    """Entrywise bounds of the Delta robot's ``J = J_q^-1 J_x`` over a design box at one pose.

    ``(base_radius, platform_radius, upper_arm, forearm)``. In arm i's frame the platform joint
    is ``P = (x, y, z)`` with ``x = x_0 + r - R`` (the design moves it along x) and the elbow
    ``E = L_a (cos t, 0, sin t)`` (``t = -q``) lies where the circle ``|E| = L_a`` of the xz-plane
    meets the circle of radius ``sqrt(L_b^2 - y^2)`` about ``P' = (x, z)``: a planar two-link
    problem, ``t = beta - sign(sin beta) delta`` on the elbow-out branch (the larger ``cos q``),
    with ``beta`` the direction of ``P'`` (monotone along its segment) and ``delta`` the
    triangle's angle at the motor axis (exact range, :func:`_base_angle_cosine_range`). Row i
    is ``Rz(120 i) (P - E) / j_q`` with ``j_q = L_a (x sin t - z cos t)``. Bounds hold for the
    designs that reach the pose; False where the branch or ``j_q`` may change sign.
    """
    px, py, pz = pose[0], pose[1], pose[2]
    d0, d1 = iv.sub(lower[1], upper[1], lower[0], upper[0])  # r - R
    la0, la1, lb0, lb1 = lower[2], upper[2], lower[3], upper[3]
    if not la0 > 0.0:
        return False
    for i in range(3):
        phi = math.radians(120.0 * i)
        c, s = math.cos(phi), math.sin(phi)
        x0, x1 = iv.add(c * px + s * py, c * px + s * py, d0, d1)
        widen = _ROUNDING * (abs(px) + abs(py))
        x0, x1 = x0 - widen, x1 + widen
        y = -s * px + c * py
        z = pz
        # P' = (x, z) along a segment: its distance range and directions.
        if x0 <= 0.0 <= x1:
            near = abs(z)
        else:
            near = math.hypot(min(abs(x0), abs(x1)), z)
        far = max(math.hypot(x0, z), math.hypot(x1, z))
        if not near > 1e-12 * (1.0 + far):
            return False
        b0 = math.atan2(z, x0)
        b1 = _lift(math.atan2(z, x1), b0)
        slack = _ROUNDING * (1.0 + (far + abs(y)) / near)
        b0, b1 = min(b0, b1) - slack, max(b0, b1) + slack
        # The forearm's reach in the xz-plane.
        reach0, reach1 = lb0 * lb0 - y * y, lb1 * lb1 - y * y
        if not reach0 > 0.0:
            return False
        r0, r1 = math.sqrt(reach0) * (1.0 - _ROUNDING), math.sqrt(reach1) * (1.0 + _ROUNDING)
        k0, k1 = _base_angle_cosine_range(la0, la1, r0, r1, near * (1.0 - _ROUNDING), far * (1.0 + _ROUNDING))
        tolerance = 1e-12 * (1.0 + abs(k0) + abs(k1))
        k0, k1 = max(k0 - tolerance, -1.0), min(k1 + tolerance, 1.0)
        if k0 > k1:
            return False
        e0, e1 = math.acos(k1) - 1e-15, math.acos(k0) + 1e-15
        s_lo, s_hi = iv.sin(b0, b1)
        if s_lo > 0.0:
            t0, t1 = b0 - e1, b1 - e0
        elif s_hi < 0.0:
            t0, t1 = b0 + e0, b1 + e1
        else:
            return False
        ct0, ct1 = iv.cos(t0, t1)
        st0, st1 = iv.sin(t0, t1)
        # s = P - E in the arm frame, j_q = L_a (x sin t - z cos t).
        ex0, ex1 = iv.mul(la0, la1, ct0, ct1)
        ez0, ez1 = iv.mul(la0, la1, st0, st1)
        sx0, sx1 = iv.sub(x0, x1, ex0, ex1)
        sz0, sz1 = iv.sub(z, z, ez0, ez1)
        a0, a1 = iv.mul(x0, x1, st0, st1)
        g0, g1 = iv.scale(ct0, ct1, z)
        a0, a1 = iv.sub(a0, a1, g0, g1)
        j0, j1 = iv.mul(la0, la1, a0, a1)
        if j0 <= 0.0 <= j1:
            return False
        # Row i: Rz(phi) s / j_q.
        u0, u1 = iv.scale(sx0, sx1, c)
        u0, u1 = iv.sub(u0, u1, s * y, s * y)
        w0, w1 = iv.scale(sx0, sx1, s)
        w0, w1 = iv.add(w0, w1, c * y, c * y)
        rotation = _ROUNDING * (abs(y) + max(abs(sx0), abs(sx1)))
        u0, u1, w0, w1 = u0 - rotation, u1 + rotation, w0 - rotation, w1 + rotation
        out_lo[i, 0], out_hi[i, 0], ok0 = _quotient(u0, u1, j0, j1)
        out_lo[i, 1], out_hi[i, 1], ok1 = _quotient(w0, w1, j0, j1)
        out_lo[i, 2], out_hi[i, 2], ok2 = _quotient(sz0, sz1, j0, j1)
        if not (ok0 and ok1 and ok2):
            return False
    return True


@njit(cache=True)
def planar_rpr_poses(design, lower, upper, out_lo, out_hi):
    """Entrywise bounds of the RPR Jacobian over the pose box ``[lower, upper]`` (x, y, theta deg).

    The Jacobian ``[[-y, cos q1, -l sin theta], [x, sin q1, l cos theta], [1, 0, 1]]`` (see
    :func:`planar_rpr_designs`) takes the pose box through ``x``, ``y``, ``theta`` and the
    direction ``q1`` of the wrist ``w = p + l u(theta + pi)``, whose exact range is that of the
    box's corners' arcs (:func:`_direction_range`). False where the wrist may reach the base joint.
    """
    l = design[0]
    t0, t1 = lower[2] * _DEG, upper[2] * _DEG
    widen = _ROUNDING * (1.0 + abs(t0) + abs(t1))
    t0, t1 = t0 - widen, t1 + widen
    w0, w1 = t0 + math.pi, t1 + math.pi
    a0, a1, c0, s0, c1, s1, slack, ok = _direction_range(
        lower[0], upper[0], lower[1], upper[1], abs(l), w0 if l >= 0 else t0, w1 if l >= 0 else t1,
        math.cos(w0 if l >= 0 else t0), math.sin(w0 if l >= 0 else t0),
        math.cos(w1 if l >= 0 else t1), math.sin(w1 if l >= 0 else t1),
    )  # fmt: skip
    if not ok:
        return False
    out_lo[0, 0], out_hi[0, 0] = -upper[1], -lower[1]
    out_lo[1, 0], out_hi[1, 0] = lower[0], upper[0]
    out_lo[0, 1], out_hi[0, 1] = _cosine_range(c0, c1, a0, a1, slack)
    out_lo[1, 1], out_hi[1, 1] = _sine_range(s0, s1, a0, a1, slack)
    cos_lo, cos_hi = iv.cos(t0, t1)
    sin_lo, sin_hi = iv.sin(t0, t1)
    out_lo[0, 2], out_hi[0, 2] = iv.scale(sin_lo, sin_hi, -l)
    out_lo[1, 2], out_hi[1, 2] = iv.scale(cos_lo, cos_hi, l)
    out_lo[2, 0] = out_hi[2, 0] = 1.0
    out_lo[2, 1] = out_hi[2, 1] = 0.0
    out_lo[2, 2] = out_hi[2, 2] = 1.0
    return True
