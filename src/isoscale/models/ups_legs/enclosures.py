"""Compiled enclosures of the legs' inverse Jacobians over design boxes at one pose (cell culling):
the Gough-Stewart hexapod and any set of n UPS legs (:func:`_leg_bounds` serves both)."""

import math

from numba import njit

from ...numerics import _interval_kernels as iv
from .._geometry import DEG, ROUNDING, pose_rotation
from .kernel import full_pose, kept_rows, legs_at, pick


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
    size = ROUNDING * (abs(a0) + abs(a1))
    return a0 - size, a1 + size


@njit(cache=True, inline="always")
def _farthest(lo, hi):
    """The greatest ``|v|`` over ``[lo, hi]``."""
    return max(abs(lo), abs(hi))


@njit(cache=True, inline="always")
def _widened(v):
    """``v`` widened outward by ``ROUNDING`` (relative) and clipped to ``[-1, 1]``: covers the few
    roundings of :func:`_direction_end`, each of relative error below one ulp."""
    size = ROUNDING * abs(v) + 1e-300
    return max(v - size, -1.0), min(v + size, 1.0)


@njit(cache=True, inline="always")
def _direction_end(v, near, far, greatest):
    """The greatest (``greatest``) or least value of ``v / sqrt(v^2 + s)`` at the end ``v`` of a
    coordinate's range, ``s`` the other two coordinates' squared length, which ranges over
    ``[near, far]``: the function decreases in ``s`` for ``v > 0`` and increases for ``v < 0``,
    so its greatest value is at ``near`` for ``v > 0`` and at ``far`` for ``v < 0``, and its least
    the other way round."""
    if v == 0.0:
        return 0.0
    return v / math.sqrt(v * v + (near if (v > 0.0) == greatest else far))


@njit(cache=True, inline="always")
def leg_box(ax0, ax1, ay0, ay1, az0, az1, bx0, bx1, by0, by1, bz0, bz1, t):
    """The box of the leg ``L = t + R p - b`` from the boxes of ``R p`` (``a``) and ``b``."""
    lx0, lx1 = iv.sub(ax0, ax1, bx0, bx1)
    lx0, lx1 = iv.add(lx0, lx1, t[0], t[0])
    ly0, ly1 = iv.sub(ay0, ay1, by0, by1)
    ly0, ly1 = iv.add(ly0, ly1, t[1], t[1])
    lz0, lz1 = iv.sub(az0, az1, bz0, bz1)
    lz0, lz1 = iv.add(lz0, lz1, t[2], t[2])
    return lx0, lx1, ly0, ly1, lz0, lz1


@njit(cache=True, inline="always")
def _direction_box(ax0, ax1, ay0, ay1, az0, az1, bx0, bx1, by0, by1, bz0, bz1, t):
    """The direction ``u = L / |L|`` of a UPS leg ``L = t + R p - b`` over boxes of ``R p``
    (``a``) and ``b``: the exact range of each coordinate over the leg's box (rounded outward).
    ``u_k = L_k / sqrt(L_k^2 + s_k)`` (``s_k`` the other two coordinates' squared length)
    increases in ``L_k`` (its derivative is ``s_k / |L|^3``), so its greatest value is at the
    box's upper ``L_k`` and its least at the lower; for that ``L_k`` it is monotone in ``s_k``
    (:func:`_direction_end`), and ``s_k`` ranges independently over the other two coordinates'
    squared ranges. ``(ok, ux0, ux1, uy0, uy1, uz0, uz1, least, greatest)``, ``least`` and
    ``greatest`` bounds of ``|L|``; ok False where the leg may have zero length."""
    lx0, lx1, ly0, ly1, lz0, lz1 = leg_box(ax0, ax1, ay0, ay1, az0, az1, bx0, bx1, by0, by1, bz0, bz1, t)
    nx, ny, nz = _nearest(lx0, lx1) ** 2, _nearest(ly0, ly1) ** 2, _nearest(lz0, lz1) ** 2
    fx, fy, fz = _farthest(lx0, lx1) ** 2, _farthest(ly0, ly1) ** 2, _farthest(lz0, lz1) ** 2
    least = math.sqrt(nx + ny + nz) * (1.0 - ROUNDING)
    if not least > 0.0:
        return False, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    greatest = math.sqrt(fx + fy + fz) * (1.0 + ROUNDING)
    ux0 = _widened(_direction_end(lx0, ny + nz, fy + fz, False))[0]
    ux1 = _widened(_direction_end(lx1, ny + nz, fy + fz, True))[1]
    uy0 = _widened(_direction_end(ly0, nx + nz, fx + fz, False))[0]
    uy1 = _widened(_direction_end(ly1, nx + nz, fx + fz, True))[1]
    uz0 = _widened(_direction_end(lz0, nx + ny, fx + fy, False))[0]
    uz1 = _widened(_direction_end(lz1, nx + ny, fx + fy, True))[1]
    return True, ux0, ux1, uy0, uy1, uz0, uz1, least, greatest


@njit(cache=True, inline="always")
def _moment_coordinate(a0, a1, b0, b1, c0, c1, d0, d1, e0, e1, f0, f1, inverse0, inverse1):
    """One coordinate of ``(R p) x u`` two ways, intersected: ``[a] [b] - [c] [d]`` from the
    boxes of ``R p`` and ``u``, and ``([a] [e] - [c] [f]) / |L|`` from ``(R p) x u = (R p) x
    (t - b) / |L|`` (``R p x R p = 0``; ``e``, ``f`` coordinates of ``t - b``, ``1 / |L|`` in
    ``[inverse0, inverse1]``)."""
    m0, m1 = _cross(a0, a1, b0, b1, c0, c1, d0, d1)
    w0, w1 = _cross(a0, a1, e0, e1, c0, c1, f0, f1)
    w0, w1 = iv.mul(w0, w1, inverse0, inverse1)
    return max(m0, w0), min(m1, w1)


@njit(cache=True, inline="always")
def _moment(ax0, ax1, ay0, ay1, az0, az1, bx0, bx1, by0, by1, bz0, bz1, t, u, least, greatest):
    """``(R p) x u`` over the boxes (:func:`_moment_coordinate`), ``u`` the direction's box."""
    ux0, ux1, uy0, uy1, uz0, uz1 = u
    ex0, ex1 = iv.sub(t[0], t[0], bx0, bx1)
    ey0, ey1 = iv.sub(t[1], t[1], by0, by1)
    ez0, ez1 = iv.sub(t[2], t[2], bz0, bz1)
    inverse0, inverse1 = iv.down(1.0 / greatest), iv.up(1.0 / least)
    cx0, cx1 = _moment_coordinate(
        ay0, ay1, uz0, uz1, az0, az1, uy0, uy1, ez0, ez1, ey0, ey1, inverse0, inverse1
    )
    cy0, cy1 = _moment_coordinate(
        az0, az1, ux0, ux1, ax0, ax1, uz0, uz1, ex0, ex1, ez0, ez1, inverse0, inverse1
    )
    cz0, cz1 = _moment_coordinate(
        ax0, ax1, uy0, uy1, ay0, ay1, ux0, ux1, ey0, ey1, ex0, ex1, inverse0, inverse1
    )
    return cx0, cx1, cy0, cy1, cz0, cz1


@njit(cache=True, inline="always")
def _out_of_limits(least, greatest, limits):
    """Whether a leg of length in ``[least, greatest]`` breaks its limits for every design:
    longer than the greatest ``leg_max`` or shorter than the least ``leg_min`` (``limits``),
    by 1e-9 of them (the kernel's length is exact to about 1e-16)."""
    return least > limits[1] * (1.0 + 1e-9) or greatest < limits[0] * (1.0 - 1e-9)


@njit(cache=True)
def _leg_bounds(
    out_lo, out_hi, i, ax0, ax1, ay0, ay1, az0, az1, bx0, bx1, by0, by1, bz0, bz1, t, spatial, limits
):  # fmt: skip
    """Row i, ``[u, (R p) x u]`` (``u`` only unless ``spatial``), of a UPS leg ``L = t + R p - b``
    over boxes of ``R p`` (``a``) and ``b``: the leg's box, the exact range of its direction
    (:func:`_direction_box`), then ``(R p) x u`` (:func:`_moment`). The status of
    :meth:`~isoscale.Model.design_enclosure`: 0 where the leg may have zero length, -1 where it
    breaks its ``limits`` (the least ``leg_min``, the greatest ``leg_max``) for every design."""
    ok, ux0, ux1, uy0, uy1, uz0, uz1, least, greatest = _direction_box(
        ax0, ax1, ay0, ay1, az0, az1, bx0, bx1, by0, by1, bz0, bz1, t
    )
    if not ok:
        return 0
    if _out_of_limits(least, greatest, limits):
        return -1
    out_lo[i, 0], out_hi[i, 0] = ux0, ux1
    out_lo[i, 1], out_hi[i, 1] = uy0, uy1
    out_lo[i, 2], out_hi[i, 2] = uz0, uz1
    if spatial:  # (R p) x u, coordinate by coordinate
        u = (ux0, ux1, uy0, uy1, uz0, uz1)
        cx0, cx1, cy0, cy1, cz0, cz1 = _moment(
            ax0, ax1, ay0, ay1, az0, az1, bx0, bx1, by0, by1, bz0, bz1, t, u, least, greatest
        )
        out_lo[i, 3], out_hi[i, 3] = cx0, cx1
        out_lo[i, 4], out_hi[i, 4] = cy0, cy1
        out_lo[i, 5], out_hi[i, 5] = cz0, cz1
    return 1


@njit(cache=True)
def _kept_leg_bounds(
    out_lo, out_hi, i, ax0, ax1, ay0, ay1, az0, az1, bx0, bx1, by0, by1, bz0, bz1, t, options, start, m, limits
):  # fmt: skip
    """Row i of a list task: the bounds of :func:`_leg_bounds`'s six entries, the kept ones
    written in task order (the rows ``options[start:start + m]``); its status."""
    ok, ux0, ux1, uy0, uy1, uz0, uz1, least, greatest = _direction_box(
        ax0, ax1, ay0, ay1, az0, az1, bx0, bx1, by0, by1, bz0, bz1, t
    )
    if not ok:
        return 0
    if _out_of_limits(least, greatest, limits):
        return -1
    u = (ux0, ux1, uy0, uy1, uz0, uz1)
    cx0, cx1, cy0, cy1, cz0, cz1 = _moment(
        ax0, ax1, ay0, ay1, az0, az1, bx0, bx1, by0, by1, bz0, bz1, t, u, least, greatest
    )
    for j in range(m):
        c = int(options[start + j])
        out_lo[i, j] = pick(c, ux0, uy0, uz0, cx0, cy0, cz0)
        out_hi[i, j] = pick(c, ux1, uy1, uz1, cx1, cy1, cz1)
    return 1


@njit(cache=True)
def gough_stewart_designs(lower, upper, pose, options, out_lo, out_hi):
    """Entrywise bounds of the hexapod's 6 x 6 inverse Jacobian over a design box at one pose.

    ``(base_radius, platform_radius, base_spread, platform_spread [deg], leg_min, leg_max)``.
    Row i, ``[u_i, (R p_i) x u_i]``, depends on the design only through leg i's two joints: each
    coordinate of ``b_i = r_b u(theta_b)`` and of ``R p_i = r_p (R_j0 cos theta_p + R_j1 sin
    theta_p)_j = r_p A_j cos(theta_p - phi_j)`` is a product of two independent ranges (exact),
    so the leg ``L_i = t + R p_i - b_i`` lies in a box; its direction ``u_i = L_i / |L_i|``
    has an exact range per coordinate over that box (:func:`_direction_box`) and the moment
    ``(R p_i) x u_i`` is bounded two ways (:func:`_moment`). The leg limits only decide which
    designs are feasible: the bounds hold for all. Status 0 where a leg may have zero length, -1
    where a leg breaks its limits for every design of the box.
    """
    r = pose_rotation(pose)
    amplitude = (math.hypot(r[0], r[1]), math.hypot(r[3], r[4]), math.hypot(r[6], r[7]))
    phase = (math.atan2(r[1], r[0]), math.atan2(r[4], r[3]), math.atan2(r[7], r[6]))
    rb0, rb1, rp0, rp1 = lower[0], upper[0], lower[1], upper[1]
    limits = (lower[4], upper[5])
    bounded = 1
    for i in range(6):
        k = 120.0 * (i // 2)
        if i % 2 == 0:
            tb0, tb1 = k - 0.5 * upper[2], k - 0.5 * lower[2]
            tp0, tp1 = k - 60.0 + 0.5 * lower[3], k - 60.0 + 0.5 * upper[3]
        else:
            tb0, tb1 = k + 0.5 * lower[2], k + 0.5 * upper[2]
            tp0, tp1 = k + 60.0 - 0.5 * upper[3], k + 60.0 - 0.5 * lower[3]
        widen = ROUNDING * (1.0 + abs(k))
        tb0, tb1 = tb0 * DEG - widen, tb1 * DEG + widen
        tp0, tp1 = tp0 * DEG - widen, tp1 * DEG + widen
        ax0, ax1 = _arm_coordinate(amplitude[0], phase[0], rp0, rp1, tp0, tp1)
        ay0, ay1 = _arm_coordinate(amplitude[1], phase[1], rp0, rp1, tp0, tp1)
        az0, az1 = _arm_coordinate(amplitude[2], phase[2], rp0, rp1, tp0, tp1)
        bx0, bx1 = _scaled_cosine(rb0, rb1, tb0, tb1)
        by0, by1 = _scaled_cosine(rb0, rb1, tb0 - 0.5 * math.pi, tb1 - 0.5 * math.pi)
        leg = _leg_bounds(
            out_lo, out_hi, i, ax0, ax1, ay0, ay1, az0, az1, bx0, bx1, by0, by1, 0.0, 0.0, pose, True, limits
        )
        if leg < 0:
            return -1
        bounded = min(bounded, leg)  # a later leg may still be out of its limits
    return bounded


@njit(cache=True, inline="always")
def _point_coordinate(lower, upper, options, k):
    """The range of entry k of the ups-legs table (a constant, or a factor times a design
    parameter; see :func:`.kernel.ups_legs`)."""
    source, factor = options[2 * k + 1], options[2 * k + 2]
    if source < 0.0:
        return factor, factor
    return iv.scale(lower[int(source)], upper[int(source)], factor)


@njit(cache=True, inline="always")
def _limits(lower, upper, options):
    """The least ``leg_min`` and the greatest ``leg_max`` over the box (entries 0 and 1 of the
    ups-legs table)."""
    return _point_coordinate(lower, upper, options, 0)[0], _point_coordinate(lower, upper, options, 1)[1]


@njit(cache=True)
def ups_legs_designs(lower, upper, pose, options, out_lo, out_hi):
    """Entrywise bounds of the n UPS legs' inverse Jacobian over a design box at one pose.

    Row i depends on the design only through leg i's base and platform points, whose coordinates
    are constants or (signed) design parameters: ``R p`` by interval products, then the leg's box
    and direction as for the Gough-Stewart platform (:func:`_leg_bounds`). Position tasks keep
    the platform level (``R = I``, rows ``u_i``). A list task: the kept columns of the spatial
    rows' bounds at its full pose (:func:`.kernel.full_pose`), in task order.
    """
    start, m = kept_rows(options)
    if m > 0:
        return _kept_legs_designs(lower, upper, pose, options, out_lo, out_hi, start, m)
    n, spatial, r = legs_at(pose, options)
    limits = _limits(lower, upper, options)
    bounded = 1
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
        leg = _leg_bounds(
            out_lo, out_hi, i, ax0, ax1, ay0, ay1, az0, az1, bx0, bx1, by0, by1, bz0, bz1, pose, spatial, limits
        )  # fmt: skip
        if leg < 0:
            return -1
        bounded = min(bounded, leg)
    return bounded


@njit(cache=True)
def _kept_legs_designs(lower, upper, pose, options, out_lo, out_hi, start, m):
    """:func:`ups_legs_designs` of a list task (n x m)."""
    n = int(options[0])
    t, r = full_pose(pose, options, start, m)
    limits = _limits(lower, upper, options)
    bounded = 1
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
        leg = _kept_leg_bounds(
            out_lo,
            out_hi,
            i,
            ax0,
            ax1,
            ay0,
            ay1,
            az0,
            az1,
            bx0,
            bx1,
            by0,
            by1,
            bz0,
            bz1,
            t,
            options,
            start,
            m,
            limits,
        )
        if leg < 0:
            return -1
        bounded = min(bounded, leg)
    return bounded


@njit(cache=True, inline="always")
def _rotated(r0, r1, r2, px0, px1, py0, py1, pz0, pz1):
    """``r0 [p_x] + r1 [p_y] + r2 [p_z]`` (a row of R times the point's box)."""
    a0, a1 = iv.scale(px0, px1, r0)
    b0, b1 = iv.scale(py0, py1, r1)
    a0, a1 = iv.add(a0, a1, b0, b1)
    b0, b1 = iv.scale(pz0, pz1, r2)
    return iv.add(a0, a1, b0, b1)
