"""Compiled per-pair inverse Jacobians of the spatial parallel robots.

See :mod:`.gough_stewart`, :mod:`.ups_legs` and :mod:`.delta` for the formulas and the NumPy
versions the tests hold these to.
"""

import math

from numba import njit

from ._chain_kernel import _rotation_rpy


@njit(cache=True)
def _leg_row(out, i, b, p, r, t, leg_min, leg_max, spatial):
    """Row i of ``out``: ``[u_i, (R p_i) x u_i]`` (``u_i`` only unless ``spatial``); False if out of limits.

    ``b``: the base point; ``p``: the platform point in the platform frame; ``r``: R row-major;
    ``t``: the platform origin (all tuples of floats).
    """
    ax = r[0] * p[0] + r[1] * p[1] + r[2] * p[2]
    ay = r[3] * p[0] + r[4] * p[1] + r[5] * p[2]
    az = r[6] * p[0] + r[7] * p[1] + r[8] * p[2]
    lx, ly, lz = t[0] + ax - b[0], t[1] + ay - b[1], t[2] + az - b[2]
    length = math.sqrt(lx * lx + ly * ly + lz * lz)
    if not (leg_min <= length <= leg_max) or length == 0.0:
        return False
    ux, uy, uz = lx / length, ly / length, lz / length
    out[i, 0], out[i, 1], out[i, 2] = ux, uy, uz
    if spatial:
        out[i, 3], out[i, 4], out[i, 5] = ay * uz - az * uy, az * ux - ax * uz, ax * uy - ay * ux
    return True


@njit(cache=True)
def gough_stewart(design, pose, options, out):
    """The 6 x 6 inverse Jacobian of the hexapod; False where a leg leaves its limits.

    ``design``: base_radius, platform_radius, base_spread, platform_spread (deg), leg_min, leg_max;
    ``pose``: x, y, z, roll, pitch, yaw (deg).
    """
    rb, rp, sb, sp, leg_min, leg_max = design[0], design[1], design[2], design[3], design[4], design[5]
    r = _rotation_rpy(math.radians(pose[3]), math.radians(pose[4]), math.radians(pose[5]))
    t = (pose[0], pose[1], pose[2])
    for i in range(6):
        k = 120.0 * (i // 2)
        if i % 2 == 0:
            base_angle, platform_angle = k - 0.5 * sb, k - 60.0 + 0.5 * sp
        else:
            base_angle, platform_angle = k + 0.5 * sb, k + 60.0 - 0.5 * sp
        ba, pa = math.radians(base_angle), math.radians(platform_angle)
        b = (rb * math.cos(ba), rb * math.sin(ba), 0.0)
        p = (rp * math.cos(pa), rp * math.sin(pa), 0.0)
        if not _leg_row(out, i, b, p, r, t, leg_min, leg_max, True):
            return False
    return True


@njit(cache=True, inline="always")
def _entry(design, options, k):
    """Entry k of an encoded table: ``options[2k + 2]`` times the design column ``options[2k + 1]``,
    or ``options[2k + 2]`` itself where the column is -1."""
    source = options[2 * k + 1]
    return options[2 * k + 2] * design[int(source)] if source >= 0.0 else options[2 * k + 2]


@njit(cache=True)
def ups_legs(design, pose, options, out):
    """The n x 6 (spatial) or n x 3 (position) inverse Jacobian of n UPS legs.

    ``options``: ``[n, (source, value) of leg_min, of leg_max, then of the 6n coordinates of
    the base and platform points, leg by leg]``; position poses are x, y, z with R = I.
    """
    n = int(options[0])
    spatial = pose.shape[0] == 6
    if spatial:
        r = _rotation_rpy(math.radians(pose[3]), math.radians(pose[4]), math.radians(pose[5]))
    else:
        r = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)
    t = (pose[0], pose[1], pose[2])
    leg_min, leg_max = _entry(design, options, 0), _entry(design, options, 1)
    for i in range(n):
        k = 2 + 6 * i
        b = (_entry(design, options, k), _entry(design, options, k + 1), _entry(design, options, k + 2))
        p = (_entry(design, options, k + 3), _entry(design, options, k + 4), _entry(design, options, k + 5))
        if not _leg_row(out, i, b, p, r, t, leg_min, leg_max, spatial):
            return False
    return True


@njit(cache=True)
def delta(design, pose, options, out):
    """The 3 x 3 ``J = J_q^-1 J_x`` of the Delta robot; False where an arm cannot reach.

    ``design``: base_radius, platform_radius, upper_arm, forearm; ``pose``: x, y, z.
    """
    big_r, small_r, upper, forearm = design[0], design[1], design[2], design[3]
    for i in range(3):
        phi = math.radians(120.0 * i)
        c, s = math.cos(phi), math.sin(phi)
        # The platform joint in the arm's frame, relative to the motor axis.
        x = c * pose[0] + s * pose[1] + small_r - big_r
        y = -s * pose[0] + c * pose[1]
        z = pose[2]
        # |(x - L_a cos q, y, z + L_a sin q)| = L_b:  a cos q + b sin q = k
        a, b = -2.0 * upper * x, 2.0 * upper * z
        k = forearm * forearm - upper * upper - x * x - y * y - z * z
        norm = math.hypot(a, b)
        if norm == 0.0 or abs(k) > norm:
            return False
        # The two solutions are atan2(b, a) +- acos(k / norm); elbow out: the larger cos q.
        centre, half = math.atan2(b, a), math.acos(k / norm)
        q = centre + half if math.cos(centre + half) >= math.cos(centre - half) else centre - half
        cq, sq = math.cos(q), math.sin(q)
        # s_i = P_i - E_i and dE_i/dq in the arm frame; J_x rows are s_i turned back by Rz(phi).
        sx, sy, sz = x - upper * cq, y, z + upper * sq
        jq = sx * (-upper * sq) + sz * (-upper * cq)
        if jq == 0.0:
            return False
        out[i, 0] = (c * sx - s * sy) / jq
        out[i, 1] = (s * sx + c * sy) / jq
        out[i, 2] = sz / jq
    return True
