"""Compiled enclosures of the planar serial arms' matrices (RRR, RPR, the RR arm's mass matrix):
over design boxes at one pose (cell culling), and for the RPR over pose boxes (certified GIIs).

Each arm's matrix is written through the direction of its wrist or elbow, whose exact range
over a box the shared interval geometry gives (:mod:`isoscale.models._geometry`).
"""

import math

from numba import njit

from ...numerics import _interval_kernels as iv
from .._geometry import (
    DEG,
    ROUNDING,
    base_angle_cosine_range,
    cosine_range,
    direction_range,
    lift,
    no_triangle,
    sine_range,
)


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
    slack = ROUNDING * (1.0 + scale / near)
    x0, y0 = x - l0 * c, y - l0 * s
    x1, y1 = x - l1 * c, y - l1 * s
    a0 = math.atan2(y0, x0)
    a1 = lift(math.atan2(y1, x1), a0)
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
    phi = pose[2] * DEG
    c, s = math.cos(phi), math.sin(phi)
    l0, l1 = lower[0], upper[0]
    # The closest point of the segment to the base joint.
    _, _, a0, a1, c0, s0, c1, s1, slack, ok = _wrist_segment(x, y, c, s, l0, l1)
    if not ok:
        return False
    out_lo[0, 0] = out_hi[0, 0] = -y
    out_lo[1, 0] = out_hi[1, 0] = x
    out_lo[0, 1], out_hi[0, 1] = cosine_range(c0, c1, a0, a1, slack)
    out_lo[1, 1], out_hi[1, 1] = sine_range(s0, s1, a0, a1, slack)
    sine, cosine = (s - ROUNDING, s + ROUNDING), (c - ROUNDING, c + ROUNDING)
    out_lo[0, 2], out_hi[0, 2] = iv.mul(l0, l1, -sine[1], -sine[0])
    out_lo[1, 2], out_hi[1, 2] = iv.mul(l0, l1, cosine[0], cosine[1])
    out_lo[2, 0] = out_hi[2, 0] = 1.0
    out_lo[2, 1] = out_hi[2, 1] = 0.0
    out_lo[2, 2] = out_hi[2, 2] = 1.0
    return True


@njit(cache=True)
def planar_rpr_poses(design, lower, upper, out_lo, out_hi):
    """Entrywise bounds of the RPR Jacobian over the pose box ``[lower, upper]`` (x, y, theta deg).

    The Jacobian ``[[-y, cos q1, -l sin theta], [x, sin q1, l cos theta], [1, 0, 1]]`` (see
    :func:`planar_rpr_designs`) takes the pose box through ``x``, ``y``, ``theta`` and the
    direction ``q1`` of the wrist ``w = p + l u(theta + pi)``, whose exact range is that of the
    box's corners' arcs (:func:`direction_range`). False where the wrist may reach the base joint.
    """
    l = design[0]
    t0, t1 = lower[2] * DEG, upper[2] * DEG
    widen = ROUNDING * (1.0 + abs(t0) + abs(t1))
    t0, t1 = t0 - widen, t1 + widen
    w0, w1 = t0 + math.pi, t1 + math.pi
    a0, a1, c0, s0, c1, s1, slack, ok = direction_range(
        lower[0], upper[0], lower[1], upper[1], abs(l), w0 if l >= 0 else t0, w1 if l >= 0 else t1,
        math.cos(w0 if l >= 0 else t0), math.sin(w0 if l >= 0 else t0),
        math.cos(w1 if l >= 0 else t1), math.sin(w1 if l >= 0 else t1),
    )  # fmt: skip
    if not ok:
        return False
    out_lo[0, 0], out_hi[0, 0] = -upper[1], -lower[1]
    out_lo[1, 0], out_hi[1, 0] = lower[0], upper[0]
    out_lo[0, 1], out_hi[0, 1] = cosine_range(c0, c1, a0, a1, slack)
    out_lo[1, 1], out_hi[1, 1] = sine_range(s0, s1, a0, a1, slack)
    cos_lo, cos_hi = iv.cos(t0, t1)
    sin_lo, sin_hi = iv.sin(t0, t1)
    out_lo[0, 2], out_hi[0, 2] = iv.scale(sin_lo, sin_hi, -l)
    out_lo[1, 2], out_hi[1, 2] = iv.scale(cos_lo, cos_hi, l)
    out_lo[2, 0] = out_hi[2, 0] = 1.0
    out_lo[2, 1] = out_hi[2, 1] = 0.0
    out_lo[2, 2] = out_hi[2, 2] = 1.0
    return True


@njit(cache=True)
def planar_rrr_designs(lower, upper, pose, options, out_lo, out_hi):
    """Entrywise bounds of the RRR Jacobian over the design box ``[lower, upper]`` at one pose.

    ``(l1, l2, l3)``; ``options[0]`` the elbow sign. Column k of the Jacobian is ``[-(y - y_k),
    x - x_k, 1]`` with ``(x_k, y_k)`` joint k: the base (a constant column), the wrist
    ``w = p - l3 u(theta)`` (the last column, ``l3 [-sin theta, cos theta, 1]``) and the elbow
    ``e = l1 u(q1)``, ``q1 = beta_w - sign delta`` with ``beta_w`` the direction of ``w`` (monotone
    along the segment ``w([l3])``) and ``delta`` the triangle's angle at the base,
    ``cos delta = (l1^2 + |w|^2 - l2^2) / (2 l1 |w|)`` (its exact range by
    :func:`base_angle_cosine_range`). Bounds hold for the designs that reach the pose. Returns
    1 with bounds, 0 where none can be bounded (a side may vanish), -1 where no design of the
    box reaches the pose (:func:`~.._geometry.no_triangle`) or a link has length 0.
    """
    sign = options[0]
    x, y = pose[0], pose[1]
    phi = pose[2] * DEG
    c, s = math.cos(phi), math.sin(phi)
    l1a, l1b, l2a, l2b, l3a, l3b = lower[0], upper[0], lower[1], upper[1], lower[2], upper[2]
    if (l1a == 0.0 and l1b == 0.0) or (l2a == 0.0 and l2b == 0.0):
        return -1  # a link of length 0: no design has a Jacobian
    if not (l1a > 0.0 and l2a > 0.0):
        return 0
    # The wrist segment: its distance range from the base and its directions.
    r0, r1, b0, b1, _, _, _, _, slack, ok = _wrist_segment(x, y, c, s, l3a, l3b)
    if not ok:
        return 0
    b0, b1 = b0 - slack, b1 + slack
    r0, r1 = r0 * (1.0 - ROUNDING), r1 * (1.0 + ROUNDING)
    if no_triangle(l1a, l1b, l2a, l2b, r0, r1):
        return -1  # no design of the box reaches the pose
    k0, k1 = base_angle_cosine_range(l1a, l1b, l2a, l2b, r0, r1)
    # Only designs that reach the pose count: their cosine lies in [-1, 1]; rounding widens it.
    tolerance = 1e-12 * (1.0 + abs(k0) + abs(k1))
    k0, k1 = max(k0 - tolerance, -1.0), min(k1 + tolerance, 1.0)
    if k0 > k1:
        return 0  # no design reaches the pose, but too close to the boundary to be certain
    d0, d1 = math.acos(k1) - 1e-15, math.acos(k0) + 1e-15
    q0, q1 = (b0 - d1, b1 - d0) if sign > 0 else (b0 + d0, b1 + d1)
    cos_lo, cos_hi = cosine_range(math.cos(q0), math.cos(q1), q0, q1, 1e-15)
    sin_lo, sin_hi = sine_range(math.sin(q0), math.sin(q1), q0, q1, 1e-15)
    ex0, ex1 = iv.mul(l1a, l1b, cos_lo, cos_hi)
    ey0, ey1 = iv.mul(l1a, l1b, sin_lo, sin_hi)
    out_lo[0, 0] = out_hi[0, 0] = -y
    out_lo[1, 0] = out_hi[1, 0] = x
    out_lo[0, 1], out_hi[0, 1] = iv.sub(ey0, ey1, y, y)
    out_lo[1, 1], out_hi[1, 1] = iv.sub(x, x, ex0, ex1)
    sine, cosine = (s - ROUNDING, s + ROUNDING), (c - ROUNDING, c + ROUNDING)
    out_lo[0, 2], out_hi[0, 2] = iv.mul(l3a, l3b, -sine[1], -sine[0])
    out_lo[1, 2], out_hi[1, 2] = iv.mul(l3a, l3b, cosine[0], cosine[1])
    for k in range(3):
        out_lo[2, k] = out_hi[2, k] = 1.0
    return 1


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
    (:func:`base_angle_cosine_range`). Bounds hold for the designs that reach the pose; False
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
    k0, k1 = base_angle_cosine_range(l1a, l1b, r, r, l2a, l2b)
    c0, c1 = max(-k1 - tolerance * (1.0 + abs(k1)), -1.0), min(-k0 + tolerance * (1.0 + abs(k0)), 1.0)
    if c0 > c1:
        return False
    square_hi = iv.up(max(c0 * c0, c1 * c1))
    square_lo = 0.0 if c0 <= 0.0 <= c1 else iv.down(min(c0 * c0, c1 * c1))
    sin2_lo, sin2_hi = iv.down(1.0 - square_hi), iv.up(1.0 - square_lo)
    if not sin2_lo > 1e-12:
        return False
    # The forearm's direction a2 = beta + sign delta, and 2 a2.
    k0, k1 = base_angle_cosine_range(l2a, l2b, l1a, l1b, r, r)
    k0, k1 = max(k0 - tolerance * (1.0 + abs(k0)), -1.0), min(k1 + tolerance * (1.0 + abs(k1)), 1.0)
    if k0 > k1:
        return False
    d0, d1 = math.acos(k1) - 1e-15, math.acos(k0) + 1e-15
    beta = math.atan2(y, x)
    t0, t1 = (2.0 * (beta + d0), 2.0 * (beta + d1)) if sign > 0 else (2.0 * (beta - d1), 2.0 * (beta - d0))
    slack = ROUNDING * (1.0 + abs(t0) + abs(t1))
    cos_lo, cos_hi = cosine_range(math.cos(t0), math.cos(t1), t0, t1, slack)
    sin_lo, sin_hi = sine_range(math.sin(t0), math.sin(t1), t0, t1, slack)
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
