"""Compiled enclosures of the 3-RPR Jacobian: over design boxes at one pose (cell culling) and over
pose boxes for one design (certified GIIs); see :class:`~isoscale.models.Planar3RPR`."""

import math

import numpy as np
from numba import njit

from ...numerics import _interval_kernels as iv
from .._geometry import DEG, ROUNDING, cosine_range, direction_range, leg_turn_range, sine_range
from .triangle import _H

# The 3-RPR's base and platform points of leg i lie along the same directions: these angles,
# and these unit points (the base points for l4 = 1).
_LEG_DIRECTIONS = (-0.5 * math.pi, math.pi / 6.0, 5.0 * math.pi / 6.0)
_BASE_POINTS = ((0.0, -1.0), (_H, 0.5), (-_H, 0.5))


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
    phi0 = (lower[4] + pose[2]) * DEG
    phi1 = (upper[4] + pose[2]) * DEG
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
        turn = slack + ROUNDING * (1.0 + abs(beta))
        out_lo[leg, 0], out_hi[leg, 0] = cosine_range(
            cb * c0 - sb * s0, cb * c1 - sb * s1, beta + e0, beta + e1, turn
        )
        out_lo[leg, 1], out_hi[leg, 1] = sine_range(
            sb * c0 + cb * s0, sb * c1 + cb * s1, beta + e0, beta + e1, turn
        )
        lo, hi = sine_range(s0, s1, e0, e1, slack)
        out_lo[leg, 2], out_hi[leg, 2] = iv.mul(lo, hi, -rho * (1.0 + ROUNDING), -rho * (1.0 - ROUNDING))
    return True


@njit(cache=True)
def planar_3rpr(design, lower, upper, out_lo, out_hi):
    """Entrywise bounds of the 3-RPR Jacobian over the pose box ``[lower, upper]`` (x, y, theta deg).

    Writes ``out_lo``, ``out_hi`` (3 x 3); False where a leg may have zero length (no bound).
    Leg i is ``d_i = p - b_i + l_i u(psi_i)`` with ``psi_i = theta0 + theta + a_i``; with
    ``alpha_i`` its direction, its row is ``[cos alpha_i, sin alpha_i, l_i sin(alpha_i - psi_i)]``:
    the pose box enters through the exact range of ``alpha_i`` (:func:`direction_range`) and
    ``psi_i``.
    """
    l4, theta0 = design[3], design[4]
    for leg in range(3):
        ux, uy = _BASE_POINTS[leg]
        length = design[leg]
        # The platform point's angle psi = theta0 + theta + a_i at both ends of the box.
        psi0 = (theta0 + lower[2]) * DEG + _LEG_DIRECTIONS[leg]
        psi1 = (theta0 + upper[2]) * DEG + _LEG_DIRECTIONS[leg]
        psi_slack = ROUNDING * (1.0 + abs(psi0) + abs(psi1))
        cp0, sp0, cp1, sp1 = math.cos(psi0), math.sin(psi0), math.cos(psi1), math.sin(psi1)
        x0, x1 = iv.sub(lower[0], upper[0], l4 * ux, l4 * ux)
        y0, y1 = iv.sub(lower[1], upper[1], l4 * uy, l4 * uy)
        a0, a1, c0, s0, c1, s1, slack, ok = direction_range(
            x0, x1, y0, y1, length, psi0, psi1, cp0, sp0, cp1, sp1
        )
        if not ok:
            return False
        slack += psi_slack * (1.0 + abs(length))
        out_lo[leg, 0], out_hi[leg, 0] = cosine_range(c0, c1, a0, a1, slack)
        out_lo[leg, 1], out_hi[leg, 1] = sine_range(s0, s1, a0, a1, slack)
        # alpha - psi over the box, its sine at both ends by the sum formulas.
        d0, d1 = a0 - psi1, a1 - psi0
        lo, hi = sine_range(s0 * cp1 - c0 * sp1, s1 * cp0 - c1 * sp0, d0, d1, 2.0 * slack + psi_slack)
        out_lo[leg, 2], out_hi[leg, 2] = iv.scale(lo, hi, length)
        out_lo[leg, 2], out_hi[leg, 2] = (
            out_lo[leg, 2] - ROUNDING * abs(length),
            out_hi[leg, 2] + ROUNDING * abs(length),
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
