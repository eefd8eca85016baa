"""Compiled per-pair inverse Jacobians of the spatial parallel robots (see :mod:`.gough_stewart`)."""

import math

from numba import njit

from ._chain_kernel import _rotation_rpy


@njit(cache=True)
def gough_stewart(design, pose, options, out):
    """Row i of ``out`` (6 x 6): ``[u_i, (R p_i) x u_i]`` of leg i; False where a leg leaves its limits.

    ``design``: base_radius, platform_radius, base_spread, platform_spread (deg), leg_min, leg_max;
    ``pose``: x, y, z, roll, pitch, yaw (deg).
    """
    rb, rp, sb, sp, leg_min, leg_max = design[0], design[1], design[2], design[3], design[4], design[5]
    x, y, z = pose[0], pose[1], pose[2]
    r = _rotation_rpy(math.radians(pose[3]), math.radians(pose[4]), math.radians(pose[5]))
    r00, r01, r10, r11, r20, r21 = r[0], r[1], r[3], r[4], r[6], r[7]  # (p_i lies in z = 0)
    for i in range(6):
        k = 120.0 * (i // 2)
        if i % 2 == 0:
            base_angle, platform_angle = k - 0.5 * sb, k - 60.0 + 0.5 * sp
        else:
            base_angle, platform_angle = k + 0.5 * sb, k + 60.0 - 0.5 * sp
        ba, pa = math.radians(base_angle), math.radians(platform_angle)
        bx, by = rb * math.cos(ba), rb * math.sin(ba)
        px, py = rp * math.cos(pa), rp * math.sin(pa)
        ax, ay, az = r00 * px + r01 * py, r10 * px + r11 * py, r20 * px + r21 * py  # R p_i (p_i in z = 0)
        lx, ly, lz = x + ax - bx, y + ay - by, z + az
        length = math.sqrt(lx * lx + ly * ly + lz * lz)
        if not (leg_min <= length <= leg_max) or length == 0.0:
            return False
        ux, uy, uz = lx / length, ly / length, lz / length
        out[i, 0], out[i, 1], out[i, 2] = ux, uy, uz
        out[i, 3], out[i, 4], out[i, 5] = ay * uz - az * uy, az * ux - ax * uz, ax * uy - ay * ux
    return True
