"""Scalar interval arithmetic for compiled kernels, rounded outward, for enclosures of design matrices.

Each function takes and returns interval ends as floats. Every operation rounds its result
outward by at least one ulp (``x -/+ |x| eps -/+ the least subnormal``, see :func:`down`), which
covers the half-ulp error of IEEE round-to-nearest, so each result encloses the exact real result
for every point of its arguments. ``cos`` and ``sin``
are widened by a few ulps more: the C library's are accurate to about one ulp, not correctly
rounded.
"""

import math

import numpy as np
from numba import njit

_EPS = np.finfo(np.float64).eps
_TRIG_SLACK = 8 * _EPS
_TWO_PI = 2 * math.pi
# The least subnormal: the step below or above 0 and the subnormals.
_TINY = 5e-324


@njit(cache=True, inline="always")
def down(x):
    """A float at least one ulp below ``x`` (``x - |x| eps`` is: ``|x| eps`` is exact and at
    least one ulp of ``x``; ``_TINY`` covers 0 and the subnormals). Cheaper than ``nextafter``."""
    return x - abs(x) * _EPS - _TINY


@njit(cache=True, inline="always")
def up(x):
    """A float at least one ulp above ``x`` (see :func:`down`)."""
    return x + abs(x) * _EPS + _TINY


@njit(cache=True, inline="always")
def add(a0, a1, b0, b1):
    return down(a0 + b0), up(a1 + b1)


@njit(cache=True, inline="always")
def sub(a0, a1, b0, b1):
    return down(a0 - b1), up(a1 - b0)


@njit(cache=True, inline="always")
def scale(a0, a1, factor):
    p, q = factor * a0, factor * a1
    return down(min(p, q)), up(max(p, q))


@njit(cache=True, inline="always")
def mul(a0, a1, b0, b1):
    p, q, r, s = a0 * b0, a0 * b1, a1 * b0, a1 * b1
    return down(min(min(p, q), min(r, s))), up(max(max(p, q), max(r, s)))


@njit(cache=True, inline="always")
def sqr(a0, a1):
    p, q = a0 * a0, a1 * a1
    if a0 <= 0.0 <= a1:
        return 0.0, up(max(p, q))
    return down(min(p, q)), up(max(p, q))


@njit(cache=True, inline="always")
def sqrt(a0, a1):
    return max(down(math.sqrt(max(a0, 0.0))), 0.0), up(math.sqrt(max(a1, 0.0)))


@njit(cache=True, inline="always")
def div(a0, a1, b0, b1):
    """``a / b`` for ``b > 0``: (lo, hi, bounded)."""
    if not b0 > 0.0:
        return -np.inf, np.inf, False
    lo, hi = mul(a0, a1, down(1.0 / b1), up(1.0 / b0))
    return lo, hi, True


@njit(cache=True, inline="always")
def div_signed(a0, a1, b0, b1):
    """``a / b`` for ``b`` of one strict sign (either): (lo, hi, bounded)."""
    if b1 < 0.0:
        return div(-a1, -a0, -b1, -b0)
    return div(a0, a1, b0, b1)


@njit(cache=True, inline="always")
def _extremes(v0, v1, lo, hi):
    """Bounds of ``cos(t)`` on ``[lo, hi]`` given its endpoint values (peaks at 2 k pi)."""
    low, high = min(v0, v1), max(v0, v1)
    tolerance = 1e-12 * abs(lo)
    peak = math.floor(hi / _TWO_PI) * _TWO_PI >= lo - tolerance
    dip = math.floor((hi - math.pi) / _TWO_PI) * _TWO_PI + math.pi >= lo - tolerance
    return (-1.0 if dip else max(low - _TRIG_SLACK, -1.0)), (1.0 if peak else min(high + _TRIG_SLACK, 1.0))


@njit(cache=True, inline="always")
def cos_from(c0, c1, a0, a1):
    """Bounds of ``cos`` on ``[a0, a1]`` given ``c0 = cos(a0)``, ``c1 = cos(a1)`` (computed once)."""
    return _extremes(c0, c1, a0, a1)


@njit(cache=True, inline="always")
def sin_from(s0, s1, a0, a1):
    """Bounds of ``sin`` on ``[a0, a1]`` given ``s0 = sin(a0)``, ``s1 = sin(a1)``."""
    return _extremes(s0, s1, a0 - 0.5 * math.pi, a1 - 0.5 * math.pi)


@njit(cache=True, inline="always")
def cos(a0, a1):
    return _extremes(math.cos(a0), math.cos(a1), a0, a1)


@njit(cache=True, inline="always")
def sin(a0, a1):
    return _extremes(math.sin(a0), math.sin(a1), a0 - 0.5 * math.pi, a1 - 0.5 * math.pi)
