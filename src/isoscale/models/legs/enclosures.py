"""Compiled enclosure of the ``legs`` model's inverse Jacobian over design boxes at one pose (cell
culling); see :func:`legs_designs`.

This module imports Numba: the model imports it only when cell culling asks for it.
"""

import math

from numba import njit

from ...numerics import _interval_kernels as iv
from .._geometry import DEG, ROUNDING, base_angle_cosine_range, full_pose, lift, pick
from ..ups_legs.enclosures import _cross, _farthest, _kept_leg_bounds, _nearest, _rotated, leg_box
from .kernel import _point, _turned, radial_in_plane
from .layout import (
    BASE,
    BRANCH,
    CRANK,
    CRANK_LEG,
    HEADER,
    KIND,
    LOWER,
    PLATFORM,
    RECORD,
    ROD,
    ROD_LEG,
    SIDE,
    UPPER,
    VECTOR,
    ZERO,
)

# The least sine of the crank's triangle angle (and of the angle between the crank's centre
# direction and the base point's radius) a cell may reach and still be bounded: the kernel's
# acos and its branch choice are well conditioned there (its errors stay near 1e-16 of the
# lengths); cells closer to a singularity return 0.
_LEAST_SINE = 1e-6
# The least discriminant of a slider, relative to its squared lengths, a bounded cell may reach:
# the kernel's square root is then good to about 1e-12 despite the cancellation in it.
_LEAST_DISC = 1e-4


@njit(cache=True, inline="always")
def _sine_from_cosine(c0, c1):
    """The range of ``sin`` over the angles of ``[0, pi]`` whose cosine lies in ``[c0, c1]``."""
    s0, s1 = iv.sqr(c0, c1)
    s0, s1 = iv.sub(1.0, 1.0, s0, s1)
    s0, s1 = iv.sqrt(s0, s1)
    return s0, min(s1, 1.0)


@njit(cache=True, inline="always")
def _entry_range(lower, upper, options, k):
    """The range of the entry at ``options[k:k + 3]`` (``offset + factor * design[column]``)."""
    column = options[k]
    if column >= 0.0:
        j = int(column)
        a0, a1 = iv.scale(lower[j], upper[j], options[k + 1])
        return iv.add(a0, a1, options[k + 2], options[k + 2])
    return options[k + 2], options[k + 2]


@njit(cache=True, inline="always")
def _single(lower, upper, options, k):
    """Whether the entry at ``options[k:k + 3]`` has one value over the box."""
    column = options[k]
    return column < 0.0 or lower[int(column)] == upper[int(column)]


@njit(cache=True, inline="always")
def _widen(lo, hi):
    """``[lo, hi]`` widened by ``ROUNDING`` of its size (the float operations the kernel does
    differently: the turn, a polar point's products)."""
    size = ROUNDING * (abs(lo) + abs(hi)) + 1e-300
    return lo - size, hi + size


@njit(cache=True)
def _point_box(lower, upper, options, k, turn, c, s):
    """The box of the point at ``options[k:k + 10]`` over the design box, turned by ``turn``
    degrees about z (``c``, ``s`` its cosine and sine, as the kernel's): a polar point's angle
    range turned, then its radius range times the exact ranges of cos and sin; a cartesian one's
    box turned by interval arithmetic. ``(x0, x1, y0, y1, z0, z1)``."""
    a0, a1 = _entry_range(lower, upper, options, k + 1)
    b0, b1 = _entry_range(lower, upper, options, k + 4)
    z0, z1 = _entry_range(lower, upper, options, k + 7)
    if options[k] > 0.0:  # polar: radius, angle (deg), z
        g0, g1 = (b0 + turn) * DEG, (b1 + turn) * DEG
        slack = ROUNDING * (1.0 + abs(g0) + abs(g1))
        c0, c1 = iv.cos(g0 - slack, g1 + slack)
        s0, s1 = iv.sin(g0 - slack, g1 + slack)
        x0, x1 = iv.mul(a0, a1, c0, c1)
        y0, y1 = iv.mul(a0, a1, s0, s1)
        x0, x1 = _widen(x0, x1)
        y0, y1 = _widen(y0, y1)
        return x0, x1, y0, y1, z0, z1
    p0, p1 = iv.scale(a0, a1, c)
    q0, q1 = iv.scale(b0, b1, s)
    x0, x1 = iv.sub(p0, p1, q0, q1)
    p0, p1 = iv.scale(a0, a1, s)
    q0, q1 = iv.scale(b0, b1, c)
    y0, y1 = iv.add(p0, p1, q0, q1)
    return x0, x1, y0, y1, z0, z1


@njit(cache=True)
def _arm_box(lower, upper, options, k, turn, c, s, r):
    """The box of ``R p`` for the platform point at ``options[k:k + 10]``: ``R`` (row-major)
    times the point's box; for a polar point, also coordinate j as ``rho A_j cos(theta - phi_j)
    + R_j2 z`` (``(R_j0, R_j1) = A_j (cos phi_j, sin phi_j)``, theta the turned angle: a product
    of independent ranges, exact), intersected."""
    px0, px1, py0, py1, pz0, pz1 = _point_box(lower, upper, options, k, turn, c, s)
    out = [0.0] * 6
    for j in range(3):
        a0, a1 = _rotated(r[3 * j], r[3 * j + 1], r[3 * j + 2], px0, px1, py0, py1, pz0, pz1)
        out[2 * j], out[2 * j + 1] = a0, a1
    if options[k] > 0.0:
        rho0, rho1 = _entry_range(lower, upper, options, k + 1)
        t0, t1 = _entry_range(lower, upper, options, k + 4)
        t0, t1 = (t0 + turn) * DEG, (t1 + turn) * DEG
        for j in range(3):
            amplitude, phase = math.hypot(r[3 * j], r[3 * j + 1]), math.atan2(r[3 * j + 1], r[3 * j])
            slack = ROUNDING * (1.0 + abs(t0) + abs(t1) + abs(phase))
            c0, c1 = iv.cos(t0 - phase - slack, t1 - phase + slack)
            a0, a1 = iv.mul(rho0, rho1, c0, c1)
            a0, a1 = iv.scale(a0, a1, amplitude)
            a0, a1 = _widen(a0, a1)
            b0, b1 = iv.scale(pz0, pz1, r[3 * j + 2])
            a0, a1 = iv.add(a0, a1, b0, b1)
            out[2 * j], out[2 * j + 1] = max(out[2 * j], a0), min(out[2 * j + 1], a1)
    return out[0], out[1], out[2], out[3], out[4], out[5]


@njit(cache=True, inline="always")
def _along(x0, x1, y0, y1, z0, z1, v):
    """The range of ``(x, y, z) . v`` over the box, ``v`` a fixed vector."""
    return _rotated(v[0], v[1], v[2], x0, x1, y0, y1, z0, z1)


@njit(cache=True, inline="always")
def _combined(a0, a1, u, b0, b1, v, j):
    """Coordinate j of ``[a] u + [b] v`` (fixed vectors ``u``, ``v``)."""
    p0, p1 = iv.scale(a0, a1, u[j])
    q0, q1 = iv.scale(b0, b1, v[j])
    return iv.add(p0, p1, q0, q1)


@njit(cache=True, inline="always")
def _box_direction(x0, x1, y0, y1):
    """The range ``[a0, a1]`` of the direction ``atan2(y, x)`` over a 2-D box that misses the
    origin (its extremes are at corners, all within pi of each other), with a slack for rounding."""
    reference = math.atan2(y0, x0)
    low, high = math.inf, -math.inf
    for corner in range(4):
        x = x0 if corner < 2 else x1
        y = y0 if corner % 2 == 0 else y1
        angle = lift(math.atan2(y, x), reference)
        low, high = min(low, angle), max(high, angle)
    slack = 1e-15 * (1.0 + abs(low) + abs(high))
    return low - slack, high + slack


@njit(cache=True, inline="always")
def _write_row(out_lo, out_hi, i, options, m, v, moment):
    """Row i from the boxes of ``rod / drive`` (``v``) and the moment, the task's columns."""
    for j in range(m):
        c = int(options[HEADER + j])
        out_lo[i, j] = pick(c, v[0], v[2], v[4], moment[0], moment[2], moment[4])
        out_hi[i, j] = pick(c, v[1], v[3], v[5], moment[1], moment[3], moment[5])


@njit(cache=True, inline="always")
def _moment(arm, v, rod, d0, d1):
    """``arm x rod / drive`` over the boxes two ways, intersected: ``[arm] x [v]`` with ``v`` the
    box of ``rod / drive``, and ``([arm] x [rod]) / [drive]``. ``(x0, x1, y0, y1, z0, z1, ok)``."""
    ax0, ax1, ay0, ay1, az0, az1 = arm
    vx0, vx1, vy0, vy1, vz0, vz1 = v
    rx0, rx1, ry0, ry1, rz0, rz1 = rod
    mx0, mx1 = _cross(ay0, ay1, vz0, vz1, az0, az1, vy0, vy1)
    my0, my1 = _cross(az0, az1, vx0, vx1, ax0, ax1, vz0, vz1)
    mz0, mz1 = _cross(ax0, ax1, vy0, vy1, ay0, ay1, vx0, vx1)
    nx0, nx1 = _cross(ay0, ay1, rz0, rz1, az0, az1, ry0, ry1)
    ny0, ny1 = _cross(az0, az1, rx0, rx1, ax0, ax1, rz0, rz1)
    nz0, nz1 = _cross(ax0, ax1, ry0, ry1, ay0, ay1, rx0, rx1)
    nx0, nx1, okx = iv.div_signed(nx0, nx1, d0, d1)
    ny0, ny1, oky = iv.div_signed(ny0, ny1, d0, d1)
    nz0, nz1, okz = iv.div_signed(nz0, nz1, d0, d1)
    return (
        max(mx0, nx0), min(mx1, nx1), max(my0, ny0), min(my1, ny1), max(mz0, nz0), min(mz1, nz1),
        okx and oky and okz,
    )  # fmt: skip


@njit(cache=True)
def _radial_angle(lower, upper, options, k, turn, c, s, zero, side, axis, b):
    """The range of the angle, in the crank's plane (from ``zero`` towards ``side``), of the
    kernel's radial direction of the base point (:func:`.kernel.radial_in_plane`):
    ``(a0, a1, ok)``. A base point of one value over the box: the kernel's own direction. One
    that moves: the direction of ``(b_x, b_y, 0)`` projected on the plane, over its box, where
    that box keeps well clear of the kernel's fallbacks (b on the z axis, or its radius along
    the axis); else not ok."""
    if (
        _single(lower, upper, options, k + BASE + 1)
        and _single(lower, upper, options, k + BASE + 4)
        and _single(lower, upper, options, k + BASE + 7)
    ):
        point = _point(lower, options, k + BASE, c, s)
        radial = radial_in_plane(point, axis, zero)
        x = radial[0] * zero[0] + radial[1] * zero[1] + radial[2] * zero[2]
        y = radial[0] * side[0] + radial[1] * side[1] + radial[2] * side[2]
        angle = math.atan2(y, x)
        slack = 1e-12 * (1.0 + abs(angle))
        return angle - slack, angle + slack, True
    bx0, bx1, by0, by1, bz0, bz1 = b
    x0, x1 = _along(bx0, bx1, by0, by1, 0.0, 0.0, zero)
    y0, y1 = _along(bx0, bx1, by0, by1, 0.0, 0.0, side)
    near = math.sqrt(_nearest(x0, x1) ** 2 + _nearest(y0, y1) ** 2)
    far_b = math.hypot(_farthest(bx0, bx1), _farthest(by0, by1))
    if not near > 1e-6 * (far_b + _farthest(bz0, bz1) + 1.0):
        return 0.0, 0.0, False
    a0, a1 = _box_direction(x0, x1, y0, y1)
    return a0, a1, True


@njit(cache=True, inline="always")
def _cosine_interval(k0, k1):
    """A triangle cosine's range widened for rounding (1e-12) and clipped to [-1, 1]."""
    tolerance = 1e-12 * (1.0 + abs(k0) + abs(k1))
    return max(k0 - tolerance, -1.0), min(k1 + tolerance, 1.0)


@njit(cache=True)
def _crank_direction(c0, c1, l0, l1, r0, r1, near, far, h0, h1, beta0, beta1, sign, zero, side, axis):
    """``rod / drive`` of a crank from its triangle, tighter than ``(w - e) / drive``: in the
    plane the rod is ``r u(phi)``, ``phi = beta - sign gamma`` (gamma the triangle's angle at
    the platform point), off it ``h axis``, and the drive ``-sign r c sin(eps)`` (eps the angle at
    the crank's end), so ``rod / drive = -sign (u(phi) + (h / r) axis) / (c sin eps)``: each
    coordinate of ``u(phi)`` is ``a_j cos(phi - psi_j)`` (exact over phi's range), ``c sin eps
    = |w_p| sin gamma`` (the law of sines; the tighter product of ranges), ``h / r =
    h / sqrt(L^2 - h^2)`` has its exact range. ``(x0, x1, y0, y1, z0, z1, drive0, drive1, ok)``;
    not ok where the rod's reach may be 0 or eps may be 0 or pi."""
    if not r0 > 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, False
    g0, g1 = base_angle_cosine_range(near, far, c0, c1, r0, r1)  # cos gamma
    g0, g1 = _cosine_interval(g0, g1)
    e0, e1 = base_angle_cosine_range(c0, c1, near, far, r0, r1)  # cos eps
    e0, e1 = _cosine_interval(e0, e1)
    if g0 > g1 or e0 > e1:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, False
    gamma0, gamma1 = math.acos(g1) - 1e-15, math.acos(g0) + 1e-15
    se0, se1 = _sine_from_cosine(e0, e1)  # sin eps
    if not se0 > _LEAST_SINE:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, False
    if sign > 0.0:
        phi0, phi1 = beta0 - gamma1, beta1 - gamma0
    else:
        phi0, phi1 = beta0 + gamma0, beta1 + gamma1
    slack = 1e-15 * (1.0 + abs(phi0) + abs(phi1))
    k0, k1 = iv.mul(c0, c1, se0, se1)
    # c sin(eps) = |w_plane| sin(gamma) (the law of sines): the tighter of the two.
    sg0, sg1 = _sine_from_cosine(g0, g1)
    j0, j1 = iv.mul(near, far, sg0, sg1)
    k0, k1 = max(k0, j0), min(k1, j1)
    if not (k0 > 0.0 and k0 <= k1):
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, False
    inverse0, inverse1 = iv.down(1.0 / k1), iv.up(1.0 / k0)  # 1 / (c sin eps)
    ll0, ll1 = iv.sqr(l0, l1)
    t0, t1, ok = _slope(h0, h1, ll0, ll1, 0.0, 0.0)  # h / r
    if not ok:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, False
    out = [0.0] * 6
    for j in range(3):
        amplitude, phase = math.hypot(zero[j], side[j]), math.atan2(side[j], zero[j])
        a0, a1 = iv.cos(phi0 - phase - slack, phi1 - phase + slack)
        a0, a1 = iv.scale(a0, a1, amplitude)
        a0, a1 = _widen(a0, a1)
        b0, b1 = iv.scale(t0, t1, axis[j])
        a0, a1 = iv.add(a0, a1, b0, b1)
        a0, a1 = iv.mul(a0, a1, inverse0, inverse1)
        if sign > 0.0:
            a0, a1 = -a1, -a0
        out[2 * j], out[2 * j + 1] = a0, a1
    d0, d1 = iv.mul(r0, r1, k0, k1)
    if sign > 0.0:
        d0, d1 = -d1, -d0
    return out[0], out[1], out[2], out[3], out[4], out[5], d0, d1, True


@njit(cache=True)
def _crank_row(out_lo, out_hi, i, lower, upper, options, k, m, turn, c, s, arm, b, w):
    """Row i of a crank leg over the box; its status (see :func:`legs_designs`)."""
    axis = _turned(options, k + VECTOR, c, s)
    zero, side = _turned(options, k + ZERO, c, s), _turned(options, k + SIDE, c, s)
    wx0, wx1, wy0, wy1, wz0, wz1 = w
    u0, u1 = _along(wx0, wx1, wy0, wy1, wz0, wz1, zero)
    v0, v1 = _along(wx0, wx1, wy0, wy1, wz0, wz1, side)
    h0, h1 = _along(wx0, wx1, wy0, wy1, wz0, wz1, axis)
    c0, c1 = _entry_range(lower, upper, options, k + CRANK)
    l0, l1 = _entry_range(lower, upper, options, k + ROD)
    if not (c0 > 0.0 and l0 >= 0.0):
        return 0
    # |w_plane| in [near, far], |h| in [h_near, h_far]; the rod's reach in the plane r = sqrt(L^2 - h^2).
    near = math.sqrt(_nearest(u0, u1) ** 2 + _nearest(v0, v1) ** 2) * (1.0 - ROUNDING)
    far = math.sqrt(_farthest(u0, u1) ** 2 + _farthest(v0, v1) ** 2) * (1.0 + ROUNDING)
    h_near, h_far = _nearest(h0, h1) * (1.0 - ROUNDING), _farthest(h0, h1) * (1.0 + ROUNDING)
    gap = 1e-5 * (c1 + l1 + far + h_far)
    if h_near - l1 > gap:  # the rod shorter than the point's distance from the crank's plane
        return -1
    reach1 = iv.up(l1 * l1 - h_near * h_near)
    r1 = math.sqrt(max(reach1, 0.0)) * (1.0 + ROUNDING)
    reach0 = iv.down(l0 * l0 - h_far * h_far)
    r0 = math.sqrt(reach0) * (1.0 - ROUNDING) if reach0 > 0.0 else 0.0
    # The crank closes the triangle of c, r and |w_plane| (r taken from 0 where L may be below
    # |h|: those designs fail too, with |k| - norm >= (|w_plane| - c)^2, beyond gap^2 here).
    if near > c1 + r1 + gap or c0 > far + r1 + gap or r0 > far + c1 + gap:
        return -1
    if not (near > 1e-6 * (far + h_far + c1) and r1 > 0.0):
        return 0
    if r0 > 0.0:
        k0, k1 = base_angle_cosine_range(c0, c1, r0, r1, near, far)
    else:  # it falls with r: its greatest, at r -> 0, is at least 1
        k0, _ = base_angle_cosine_range(c0, c1, r1, r1, near, far)
        k1 = 1.0
    tolerance = 1e-12 * (1.0 + abs(k0) + abs(k1))
    k0, k1 = max(k0 - tolerance, -1.0), min(k1 + tolerance, 1.0)
    if k0 > k1:
        return 0
    delta0, delta1 = math.acos(k1) - 1e-15, math.acos(k0) + 1e-15
    sd0, sd1 = _sine_from_cosine(k0, k1)  # sin delta
    if not sd0 > _LEAST_SINE:
        return 0
    beta0, beta1 = _box_direction(u0, u1, v0, v1)
    branch = options[k + BRANCH]
    if abs(branch) == 2.0:
        sign = -0.5 * branch  # +2: q = beta - delta (the drive c |w_plane| sin(beta - q) > 0)
    else:
        rho0, rho1, ok = _radial_angle(lower, upper, options, k, turn, c, s, zero, side, axis, b)
        if not ok:
            return 0
        t0, t1 = iv.sin(rho0 - beta1, rho1 - beta0)
        # The kernel's "+" (q = beta + delta) scores higher on branch +1 where sin(rho - beta) > 0.
        if t0 > _LEAST_SINE:
            sign = branch
        elif t1 < -_LEAST_SINE:
            sign = -branch
        else:
            return 0
    if sign > 0.0:
        q0, q1 = beta0 + delta0, beta1 + delta1
    else:
        q0, q1 = beta0 - delta1, beta1 - delta0
    slack = 1e-15 * (1.0 + abs(q0) + abs(q1))
    cq0, cq1 = iv.cos(q0 - slack, q1 + slack)
    sq0, sq1 = iv.sin(q0 - slack, q1 + slack)
    # e = c (cos q zero + sin q side), rod = w - e.
    ex0, ex1 = _combined(cq0, cq1, zero, sq0, sq1, side, 0)
    ey0, ey1 = _combined(cq0, cq1, zero, sq0, sq1, side, 1)
    ez0, ez1 = _combined(cq0, cq1, zero, sq0, sq1, side, 2)
    ex0, ex1 = iv.mul(c0, c1, ex0, ex1)
    ey0, ey1 = iv.mul(c0, c1, ey0, ey1)
    ez0, ez1 = iv.mul(c0, c1, ez0, ez1)
    rx0, rx1 = iv.sub(wx0, wx1, ex0, ex1)
    ry0, ry1 = iv.sub(wy0, wy1, ey0, ey1)
    rz0, rz1 = iv.sub(wz0, wz1, ez0, ez1)
    # The drive s . (axis x e) = c |w_plane| sin(beta - q) = -sign c |w_plane| sin(delta).
    d0, d1 = iv.mul(c0, c1, near, far)
    d0, d1 = iv.mul(d0, d1, sd0, sd1)
    if sign > 0.0:
        d0, d1 = -d1, -d0
    tight = _crank_direction(c0, c1, l0, l1, r0, r1, near, far, h0, h1, beta0, beta1, sign, zero, side, axis)
    if tight[-1]:
        # The drive is also -sign r c sin(eps), eps the triangle's angle at the crank's end.
        d0, d1 = max(d0, tight[6]), min(d1, tight[7])
    vx0, vx1, okx = iv.div_signed(rx0, rx1, d0, d1)
    vy0, vy1, oky = iv.div_signed(ry0, ry1, d0, d1)
    vz0, vz1, okz = iv.div_signed(rz0, rz1, d0, d1)
    if not (okx and oky and okz):
        return 0
    if tight[-1]:
        vx0, vx1 = max(vx0, tight[0]), min(vx1, tight[1])
        vy0, vy1 = max(vy0, tight[2]), min(vy1, tight[3])
        vz0, vz1 = max(vz0, tight[4]), min(vz1, tight[5])
    v = (vx0, vx1, vy0, vy1, vz0, vz1)
    mx0, mx1, my0, my1, mz0, mz1, ok = _moment(arm, v, (rx0, rx1, ry0, ry1, rz0, rz1), d0, d1)
    if not ok:
        return 0
    _write_row(out_lo, out_hi, i, options, m, v, (mx0, mx1, my0, my1, mz0, mz1))
    return 1


@njit(cache=True, inline="always")
def _normal(d):
    """Two unit vectors normal to the unit ``d`` and to each other (a coordinate axis made
    normal to ``d``, then ``d`` x it)."""
    a0, a1, a2 = abs(d[0]), abs(d[1]), abs(d[2])
    if a0 <= a1 and a0 <= a2:
        h = (1.0, 0.0, 0.0)
    elif a1 <= a2:
        h = (0.0, 1.0, 0.0)
    else:
        h = (0.0, 0.0, 1.0)
    along = h[0] * d[0] + h[1] * d[1] + h[2] * d[2]
    x, y, z = h[0] - along * d[0], h[1] - along * d[1], h[2] - along * d[2]
    norm = math.sqrt(x * x + y * y + z * z)
    n1 = (x / norm, y / norm, z / norm)
    n2 = (d[1] * n1[2] - d[2] * n1[1], d[2] * n1[0] - d[0] * n1[2], d[0] * n1[1] - d[1] * n1[0])
    return n1, n2


@njit(cache=True, inline="always")
def _slope(lo, hi, l0, l1, o0, o1):
    """The range of ``x / sqrt(L^2 - x^2 - o)`` over ``x`` in ``[lo, hi]``, ``L^2`` in ``[l0, l1]``
    and ``o`` in ``[o0, o1]`` (the radicand positive over the box): it increases in ``x`` and,
    for a given ``x``, is monotone in the radicand, so its least is at ``lo`` and its greatest at
    ``hi``, each over the radicand's range there."""
    x0, x1 = iv.sqr(lo, lo)
    r0, r1 = iv.add(x0, x1, o0, o1)
    r0, r1 = iv.sub(l0, l1, r0, r1)
    r0, r1 = iv.sqrt(r0, r1)
    least, _, ok0 = iv.div(lo, lo, r0, r1)
    x0, x1 = iv.sqr(hi, hi)
    r0, r1 = iv.add(x0, x1, o0, o1)
    r0, r1 = iv.sub(l0, l1, r0, r1)
    r0, r1 = iv.sqrt(r0, r1)
    _, greatest, ok1 = iv.div(hi, hi, r0, r1)
    return least, greatest, ok0 and ok1


@njit(cache=True)
def _slider_row(out_lo, out_hi, i, lower, upper, options, k, m, c, s, arm, w):
    """Row i of a slider leg over the box; its status (see :func:`legs_designs`)."""
    d = _turned(options, k + VECTOR, c, s)
    n1, n2 = _normal(d)
    wx0, wx1, wy0, wy1, wz0, wz1 = w
    a0, a1 = _along(wx0, wx1, wy0, wy1, wz0, wz1, n1)
    b0, b1 = _along(wx0, wx1, wy0, wy1, wz0, wz1, n2)
    t0, t1 = _along(wx0, wx1, wy0, wy1, wz0, wz1, d)
    l0, l1 = _entry_range(lower, upper, options, k + ROD)
    least, most = _nearest(l0, l1), _farthest(l0, l1)
    a_near, a_far = _nearest(a0, a1), _farthest(a0, a1)
    b_near, b_far = _nearest(b0, b1), _farthest(b0, b1)
    perp_near = math.sqrt(a_near**2 + b_near**2) * (1.0 - ROUNDING)
    perp_far = math.sqrt(a_far**2 + b_far**2) * (1.0 + ROUNDING)
    t_far = _farthest(t0, t1)
    if perp_near - most > 1e-5 * (most + perp_far + t_far):  # the rod cannot reach the rail
        return -1
    # disc = L^2 - |w_perp|^2; q = w . d + branch sqrt(disc) (for the designs with disc >= 0).
    ll0, ll1 = iv.sqr(least, most)
    pp0, pp1 = iv.sqr(perp_near, perp_far)
    disc0, disc1 = iv.sub(ll0, ll1, pp0, pp1)
    root0, root1 = iv.sqrt(disc0, disc1)
    branch = options[k + BRANCH]
    if branch > 0.0:
        q0, q1 = iv.add(t0, t1, root0, root1)
    else:
        q0, q1 = iv.sub(t0, t1, root0, root1)
    low = _entry_range(lower, upper, options, k + LOWER)[0]
    high = _entry_range(lower, upper, options, k + UPPER)[1]
    # The kernel's q is good to about sqrt(1e-16) of the lengths where disc is near 0.
    margin = 1e-6 * (most + perp_far + t_far) + 1e-9 * (abs(low) + abs(high))
    if q0 > high + margin or q1 < low - margin:  # beyond the stroke for every design
        return -1
    scale = most * most + perp_far * perp_far + t_far * t_far
    if not disc0 > _LEAST_DISC * scale:
        return 0
    # rod / drive = -branch (w.n1 n1 + w.n2 n2) / sqrt(disc) + d, drive = -branch sqrt(disc).
    an0, an1 = iv.sqr(a0, a1)
    bn0, bn1 = iv.sqr(b0, b1)
    f0, f1, ok1 = _slope(a0, a1, ll0, ll1, bn0, bn1)
    g0, g1, ok2 = _slope(b0, b1, ll0, ll1, an0, an1)
    if not (ok1 and ok2):
        return 0
    if branch > 0.0:
        f0, f1, g0, g1 = -f1, -f0, -g1, -g0
    vx0, vx1 = _combined(f0, f1, n1, g0, g1, n2, 0)
    vy0, vy1 = _combined(f0, f1, n1, g0, g1, n2, 1)
    vz0, vz1 = _combined(f0, f1, n1, g0, g1, n2, 2)
    vx0, vx1 = iv.add(vx0, vx1, d[0], d[0])
    vy0, vy1 = iv.add(vy0, vy1, d[1], d[1])
    vz0, vz1 = iv.add(vz0, vz1, d[2], d[2])
    v = (vx0, vx1, vy0, vy1, vz0, vz1)
    # rod = w - q d, drive = -branch sqrt(disc): the moment's second form.
    e0, e1 = iv.scale(q0, q1, d[0])
    rx0, rx1 = iv.sub(wx0, wx1, e0, e1)
    e0, e1 = iv.scale(q0, q1, d[1])
    ry0, ry1 = iv.sub(wy0, wy1, e0, e1)
    e0, e1 = iv.scale(q0, q1, d[2])
    rz0, rz1 = iv.sub(wz0, wz1, e0, e1)
    dr0, dr1 = (-root1, -root0) if branch > 0.0 else (root0, root1)
    mx0, mx1, my0, my1, mz0, mz1, ok = _moment(arm, v, (rx0, rx1, ry0, ry1, rz0, rz1), dr0, dr1)
    if not ok:
        return 0
    _write_row(out_lo, out_hi, i, options, m, v, (mx0, mx1, my0, my1, mz0, mz1))
    return 1


@njit(cache=True)
def legs_designs(lower, upper, pose, options, out_lo, out_hi):
    """Entrywise bounds of the legs' inverse Jacobian (:func:`.kernel.legs`) over a design box at one pose.

    Row i depends on leg i only. Its base point b and platform point p lie in boxes (entries
    are affine in one design parameter each; a polar point's radius range times the exact
    ranges of cos and sin over its angle range, turned by the symmetry copy's angle; a cartesian
    one's box turned), ``R p`` and ``w = t + R p - b`` in boxes. A rod leg's row is a UPS leg's
    (:func:`~isoscale.models.ups_legs.enclosures._kept_leg_bounds`: the exact direction range,
    -1 beyond its length limits). A crank's: in its plane ``w`` is ``|w_p| (cos beta, sin beta)``,
    ``h = w . axis`` off it; the kernel's solutions are ``q = beta +- delta`` with ``cos delta``
    the triangle cosine of the crank c, the rod's reach ``r = sqrt(L^2 - h^2)`` and ``|w_p|``
    (exact range, :func:`~.._geometry.base_angle_cosine_range`), ``beta`` from the corners of
    the box of ``w_p``; the branch fixes the sign (``+2``: ``beta - delta``, ``-2``: ``beta +
    delta``; ``+1``: ``+`` where ``sin(rho - beta) > 0``, rho the radial direction's angle);
    then ``e``, ``rod = w - e`` and the drive ``-sign c |w_p| sin delta``. A slider's: ``rod /
    drive = -branch (w . n1 n1 + w . n2 n2) / sqrt(disc) + d`` with ``disc = L^2 - |w_perp|^2``,
    each coordinate's exact range over the boxes. Moments ``(R p) x rod / drive`` two ways
    (intersected). Returns 1 with bounds; 0 where a leg's branch, drive or closure may change
    over the box (or come near a singularity); -1 where a leg of no design closes at the pose:
    a crank's triangle or a slider's rod missing by a gap of 1e-5 of the lengths, a rod rod
    beyond its limits, a slider beyond its stroke for every design.
    """
    given, symmetry, m = int(options[0]), int(options[1]), int(options[2])
    t, r = full_pose(pose, options, HEADER, m)
    bounded = 1
    for copy in range(symmetry):
        turn = 360.0 * copy / symmetry
        angle = 2.0 * math.pi * copy / symmetry
        c, s = math.cos(angle), math.sin(angle)
        for g in range(given):
            k = HEADER + m + RECORD * g
            kind = int(options[k + KIND])
            i = copy * given + g
            b = _point_box(lower, upper, options, k + BASE, turn, c, s)
            ax0, ax1, ay0, ay1, az0, az1 = _arm_box(lower, upper, options, k + PLATFORM, turn, c, s, r)
            bx0, bx1, by0, by1, bz0, bz1 = b
            if kind == ROD_LEG:
                limits = (
                    _entry_range(lower, upper, options, k + LOWER)[0],
                    _entry_range(lower, upper, options, k + UPPER)[1],
                )
                leg = _kept_leg_bounds(
                    out_lo, out_hi, i, ax0, ax1, ay0, ay1, az0, az1,
                    bx0, bx1, by0, by1, bz0, bz1, t, options, HEADER, m, limits,
                )  # fmt: skip
            else:
                w = leg_box(ax0, ax1, ay0, ay1, az0, az1, bx0, bx1, by0, by1, bz0, bz1, t)
                arm = (ax0, ax1, ay0, ay1, az0, az1)
                if kind == CRANK_LEG:
                    leg = _crank_row(out_lo, out_hi, i, lower, upper, options, k, m, turn, c, s, arm, b, w)
                else:
                    leg = _slider_row(out_lo, out_hi, i, lower, upper, options, k, m, c, s, arm, w)
            if leg < 0:
                return -1
            bounded = min(bounded, leg)  # a later leg may still fail for every design
    return bounded
