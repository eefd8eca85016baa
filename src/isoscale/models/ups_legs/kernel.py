"""Compiled inverse Jacobians of platforms on UPS legs: the Gough-Stewart hexapod and any set of
n legs, one (design, pose) at a time.

See :mod:`isoscale.models.ups_legs` and :mod:`.gough_stewart` for the formulas and the NumPy
versions the tests hold these to. This module imports Numba: the models import it only when a
compiled kernel is needed.
"""

import math

from numba import njit

from .._geometry import full_pose, pick, pose_rotation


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
    r = pose_rotation(pose)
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


@njit(cache=True, inline="always")
def legs_at(pose, options):
    """What :func:`ups_legs` and its enclosure read first: the number of legs n, whether the pose is
    spatial (rows ``[u_i, (R p_i) x u_i]``) or a position (rows ``u_i``, the platform level), and
    the platform's rotation R (row-major)."""
    return int(options[0]), pose.shape[0] == 6, pose_rotation(pose)


@njit(cache=True, inline="always")
def kept_rows(options):
    """Where a list task's rows start in ``options`` and how many there are, m (0: a named task,
    whose options end after the points' table)."""
    end = 5 + 12 * int(options[0])
    if options.shape[0] > end:
        return end + 1, int(options[end])
    return end, 0


@njit(cache=True)
def _kept_leg_row(out, i, b, p, r, t, leg_min, leg_max, options, start, m):
    """Row i of ``out``: the kept entries of ``[u_i, (R p_i) x u_i]``, in task order (as
    :func:`_leg_row`, the same arithmetic); False if out of limits."""
    ax = r[0] * p[0] + r[1] * p[1] + r[2] * p[2]
    ay = r[3] * p[0] + r[4] * p[1] + r[5] * p[2]
    az = r[6] * p[0] + r[7] * p[1] + r[8] * p[2]
    lx, ly, lz = t[0] + ax - b[0], t[1] + ay - b[1], t[2] + az - b[2]
    length = math.sqrt(lx * lx + ly * ly + lz * lz)
    if not (leg_min <= length <= leg_max) or length == 0.0:
        return False
    ux, uy, uz = lx / length, ly / length, lz / length
    cx, cy, cz = ay * uz - az * uy, az * ux - ax * uz, ax * uy - ay * ux
    for j in range(m):
        out[i, j] = pick(int(options[start + j]), ux, uy, uz, cx, cy, cz)
    return True


@njit(cache=True)
def _kept_legs(design, pose, options, out, start, m):
    """:func:`ups_legs` of a list task: n x m, the full pose from the given coordinates."""
    n = int(options[0])
    t, r = full_pose(pose, options, start, m)
    leg_min, leg_max = _entry(design, options, 0), _entry(design, options, 1)
    for i in range(n):
        k = 2 + 6 * i
        b = (_entry(design, options, k), _entry(design, options, k + 1), _entry(design, options, k + 2))
        p = (_entry(design, options, k + 3), _entry(design, options, k + 4), _entry(design, options, k + 5))
        if not _kept_leg_row(out, i, b, p, r, t, leg_min, leg_max, options, start, m):
            return False
    return True


@njit(cache=True)
def ups_legs(design, pose, options, out):
    """The n x 6 (spatial), n x 3 (position) or n x m (a list of m task rows) inverse Jacobian of
    n UPS legs.

    ``options``: ``[n, (source, value) of leg_min, of leg_max, then of the 6n coordinates of
    the base and platform points, leg by leg]``; position poses are x, y, z with R = I. A list
    task adds ``m`` and its m rows (indices into ``[u, (R p) x u]``, task order): its pose gives
    the coordinates those rows control, in the order x y z roll pitch yaw, the others are 0.
    """
    start, m = kept_rows(options)
    if m > 0:
        return _kept_legs(design, pose, options, out, start, m)
    n, spatial, r = legs_at(pose, options)
    t = (pose[0], pose[1], pose[2])
    leg_min, leg_max = _entry(design, options, 0), _entry(design, options, 1)
    for i in range(n):
        k = 2 + 6 * i
        b = (_entry(design, options, k), _entry(design, options, k + 1), _entry(design, options, k + 2))
        p = (_entry(design, options, k + 3), _entry(design, options, k + 4), _entry(design, options, k + 5))
        if not _leg_row(out, i, b, p, r, t, leg_min, leg_max, spatial):
            return False
    return True
