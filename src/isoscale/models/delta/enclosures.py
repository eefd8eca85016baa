"""Compiled enclosure of the Delta robot's ``J = J_q^-1 J_x`` over design boxes at one pose (cell
culling); see :func:`delta_designs`."""

import math

from numba import njit

from ...numerics import _interval_kernels as iv
from .._geometry import ROUNDING, base_angle_cosine_range, lift, no_triangle


@njit(cache=True)
def delta_designs(lower, upper, pose, options, out_lo, out_hi):
    """Entrywise bounds of the Delta robot's ``J = J_q^-1 J_x`` over a design box at one pose.

    ``(base_radius, platform_radius, upper_arm, forearm)``. In arm i's frame the platform joint
    is ``P = (x, y, z)`` with ``x = x_0 + r - R`` (the design moves it along x) and the elbow
    ``E = L_a (cos t, 0, sin t)`` (``t = -q``) lies where the circle ``|E| = L_a`` of the xz-plane
    meets the circle of radius ``sqrt(L_b^2 - y^2)`` about ``P' = (x, z)``: a planar two-link
    problem, ``t = beta - sign(sin beta) delta`` on the elbow-out branch (the larger ``cos q``),
    with ``beta`` the direction of ``P'`` (monotone along its segment) and ``delta`` the
    triangle's angle at the motor axis (exact range, :func:`base_angle_cosine_range`). Row i
    is ``Rz(120 i) (P - E) / j_q`` with ``j_q = L_a (x sin t - z cos t)``. Bounds hold for the
    designs that reach the pose. Returns 1 with bounds, 0 where the branch or ``j_q`` may change
    sign, -1 where an arm of no design reaches the pose (:func:`~.._geometry.no_triangle`).
    """
    px, py, pz = pose[0], pose[1], pose[2]
    d0, d1 = iv.sub(lower[1], upper[1], lower[0], upper[0])  # r - R
    la0, la1, lb0, lb1 = lower[2], upper[2], lower[3], upper[3]
    if not la0 > 0.0:
        return 0
    bounded = 1
    for i in range(3):
        phi = math.radians(120.0 * i)
        c, s = math.cos(phi), math.sin(phi)
        x0, x1 = iv.add(c * px + s * py, c * px + s * py, d0, d1)
        widen = ROUNDING * (abs(px) + abs(py))
        x0, x1 = x0 - widen, x1 + widen
        y = -s * px + c * py
        z = pz
        # P' = (x, z) along a segment: its distance range.
        if x0 <= 0.0 <= x1:
            near = abs(z)
        else:
            near = math.hypot(min(abs(x0), abs(x1)), z)
        far = max(math.hypot(x0, z), math.hypot(x1, z))
        # The forearm's reach in the xz-plane, sqrt(L_b^2 - y^2).
        reach0, reach1 = lb0 * lb0 - y * y, lb1 * lb1 - y * y
        r1 = math.sqrt(max(reach1, 0.0)) * (1.0 + ROUNDING)
        r0 = math.sqrt(max(reach0, 0.0)) * (1.0 - ROUNDING)
        # The elbow closes the triangle of the upper arm, the forearm's reach and |P'|; a
        # forearm shorter than |y| (by the same gap) reaches no point of the arm's plane.
        if no_triangle(la0, la1, r0, r1, near, far) or lb1 < abs(y) - 1e-5 * (la1 + lb1 + far + abs(y)):
            return -1
        if bounded == 0:
            continue  # only whether a later arm is out of reach matters now
        if not (near > 1e-12 * (1.0 + far) and reach0 > 0.0):
            bounded = 0
            continue
        b0 = math.atan2(z, x0)
        b1 = lift(math.atan2(z, x1), b0)
        slack = ROUNDING * (1.0 + (far + abs(y)) / near)
        b0, b1 = min(b0, b1) - slack, max(b0, b1) + slack
        k0, k1 = base_angle_cosine_range(la0, la1, r0, r1, near * (1.0 - ROUNDING), far * (1.0 + ROUNDING))
        tolerance = 1e-12 * (1.0 + abs(k0) + abs(k1))
        k0, k1 = max(k0 - tolerance, -1.0), min(k1 + tolerance, 1.0)
        if k0 > k1:
            bounded = 0
            continue
        e0, e1 = math.acos(k1) - 1e-15, math.acos(k0) + 1e-15
        s_lo, s_hi = iv.sin(b0, b1)
        if s_lo > 0.0:
            t0, t1 = b0 - e1, b1 - e0
        elif s_hi < 0.0:
            t0, t1 = b0 + e0, b1 + e1
        else:
            bounded = 0
            continue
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
            bounded = 0
            continue
        # Row i: Rz(phi) s / j_q.
        u0, u1 = iv.scale(sx0, sx1, c)
        u0, u1 = iv.sub(u0, u1, s * y, s * y)
        w0, w1 = iv.scale(sx0, sx1, s)
        w0, w1 = iv.add(w0, w1, c * y, c * y)
        rotation = ROUNDING * (abs(y) + max(abs(sx0), abs(sx1)))
        u0, u1, w0, w1 = u0 - rotation, u1 + rotation, w0 - rotation, w1 + rotation
        out_lo[i, 0], out_hi[i, 0], ok0 = iv.div_signed(u0, u1, j0, j1)
        out_lo[i, 1], out_hi[i, 1], ok1 = iv.div_signed(w0, w1, j0, j1)
        out_lo[i, 2], out_hi[i, 2], ok2 = iv.div_signed(sz0, sz1, j0, j1)
        if not (ok0 and ok1 and ok2):
            bounded = 0
    return bounded
