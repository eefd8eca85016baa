"""The compiled (Numba) ``J = J_q^-1 J_x`` of the Delta robot, one (design, pose) at a time.

See :class:`~isoscale.models.Delta` for the formulas and the NumPy version the tests hold this
to. This module imports Numba: the model imports it only when a compiled kernel is needed.
"""

import math

from numba import njit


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
