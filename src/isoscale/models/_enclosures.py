"""Compiled enclosures of design matrices over pose boxes (see :meth:`isoscale.Model.pose_enclosure`)."""

import math

from numba import njit

from ..numerics import _interval_kernels as iv

_H = math.sqrt(3.0) / 2.0
_DEG = math.pi / 180.0


@njit(cache=True)
def planar_3rpr(design, lower, upper, out_lo, out_hi):
    """Entrywise bounds of the 3-RPR Jacobian over the pose box ``[lower, upper]`` (x, y, theta deg).

    Writes ``out_lo``, ``out_hi`` (3 x 3); False where a leg may have zero length (no bound).
    The same operations as :meth:`~isoscale.models.Planar3RPR.pose_enclosure`.
    """
    l1, l2, l3, l4, theta0 = design[0], design[1], design[2], design[3], design[4]
    x0, x1, y0, y1 = lower[0], upper[0], lower[1], upper[1]
    p0, p1 = iv.scale(theta0 + lower[2], theta0 + upper[2], _DEG)
    p0, p1 = iv.down(p0), iv.up(p1)  # theta0 + theta rounded
    c0, c1 = iv.cos(p0, p1)
    s0, s1 = iv.sin(p0, p1)
    bounded = True
    for leg in range(3):
        if leg == 0:
            bx, by, px, py = 0.0, -l4, 0.0, -l1
        elif leg == 1:
            bx, by, px, py = _H * l4, 0.5 * l4, _H * l2, 0.5 * l2
        else:
            bx, by, px, py = -_H * l4, 0.5 * l4, -_H * l3, 0.5 * l3
        a0, a1 = iv.scale(c0, c1, px)
        b0, b1 = iv.scale(s0, s1, py)
        rx0, rx1 = iv.sub(a0, a1, b0, b1)
        a0, a1 = iv.scale(s0, s1, px)
        b0, b1 = iv.scale(c0, c1, py)
        ry0, ry1 = iv.add(a0, a1, b0, b1)
        ex0, ex1 = iv.sub(x0, x1, bx, bx)  # x - b_x
        ey0, ey1 = iv.sub(y0, y1, by, by)
        dx0, dx1 = iv.add(ex0, ex1, rx0, rx1)
        dy0, dy1 = iv.add(ey0, ey1, ry0, ry1)
        q0, q1 = iv.sqr(dx0, dx1)
        r0, r1 = iv.sqr(dy0, dy1)
        n0, n1 = iv.add(q0, q1, r0, r1)
        len0, len1 = iv.sqrt(n0, n1)
        a0, a1 = iv.mul(ey0, ey1, rx0, rx1)
        b0, b1 = iv.mul(ex0, ex1, ry0, ry1)
        m0, m1 = iv.sub(a0, a1, b0, b1)  # (y - b_y) r_x - (x - b_x) r_y
        lo, hi, ok = iv.div(dx0, dx1, len0, len1)
        out_lo[leg, 0], out_hi[leg, 0] = lo, hi
        lo, hi, ok = iv.div(dy0, dy1, len0, len1)
        out_lo[leg, 1], out_hi[leg, 1] = lo, hi
        lo, hi, ok = iv.div(m0, m1, len0, len1)
        out_lo[leg, 2], out_hi[leg, 2] = lo, hi
        bounded = bounded and ok
    return bounded
