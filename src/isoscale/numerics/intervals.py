"""Interval arithmetic on arrays, rounded outward, for enclosures of design matrices over boxes.

An interval is a pair ``(lo, hi)`` of float64 arrays of one shape. Every operation rounds its
result outward by one ulp (:func:`numpy.nextafter`), which covers the half-ulp error of IEEE
round-to-nearest, so each result encloses the exact real result for every point of its
arguments. ``cos`` and ``sin`` are widened by a few ulps more: the C library's are accurate to
about one ulp, not correctly rounded.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["Interval", "add", "cos", "div", "hull", "mul", "scale", "sin", "sqr", "sqrt", "sub"]

Interval = tuple[NDArray[np.float64], NDArray[np.float64]]

# cos and sin: |error| <= a few ulps of 1 (glibc: below 1 ulp).
_TRIG_SLACK = 8 * np.finfo(float).eps


def _down(x: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.nextafter(x, -np.inf)


def _up(x: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.nextafter(x, np.inf)


def hull(lo: ArrayLike, hi: ArrayLike) -> Interval:
    """The interval ``[lo, hi]`` as float64 arrays."""
    return np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)


def add(a: Interval, b: Interval) -> Interval:
    return _down(a[0] + b[0]), _up(a[1] + b[1])


def sub(a: Interval, b: Interval) -> Interval:
    return _down(a[0] - b[1]), _up(a[1] - b[0])


def scale(a: Interval, factor: ArrayLike) -> Interval:
    """``factor * a`` for an exact (point) factor."""
    factor = np.asarray(factor, dtype=float)
    low, high = factor * a[0], factor * a[1]
    return _down(np.minimum(low, high)), _up(np.maximum(low, high))


def mul(a: Interval, b: Interval) -> Interval:
    products = np.stack([a[0] * b[0], a[0] * b[1], a[1] * b[0], a[1] * b[1]])
    return _down(products.min(axis=0)), _up(products.max(axis=0))


def sqr(a: Interval) -> Interval:
    """``a**2``, tighter than ``mul(a, a)`` (the two factors are the same number)."""
    low, high = a[0] * a[0], a[1] * a[1]
    inside = (a[0] <= 0) & (a[1] >= 0)
    return (
        np.where(inside, 0.0, _down(np.minimum(low, high))),
        _up(np.maximum(low, high)),
    )


def sqrt(a: Interval) -> Interval:
    """``sqrt(a)`` of a non-negative interval (negative parts are clipped to 0)."""
    return _down(np.sqrt(np.maximum(a[0], 0.0))).clip(min=0.0), _up(np.sqrt(np.maximum(a[1], 0.0)))


def div(a: Interval, b: Interval) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_]]:
    """``a / b`` where ``b > 0``; also the mask of where ``b`` does not exclude 0 (result unbounded)."""
    bounded = b[0] > 0
    safe_lo = np.where(bounded, b[0], 1.0)
    inverse = (_down(1.0 / b[1]), _up(1.0 / safe_lo))
    lo, hi = mul(a, inverse)
    return np.where(bounded, lo, -np.inf), np.where(bounded, hi, np.inf), ~bounded


def _trig(angle: Interval, function, phase: float) -> Interval:
    """``function(angle) = cos(angle - phase)``: extremes at the endpoints or at the peaks inside."""
    values = np.stack([function(angle[0]), function(angle[1])])
    lo, hi = angle[0] - phase, angle[1] - phase
    low, high = values.min(axis=0), values.max(axis=0)
    # cos peaks at 2 k pi and dips at (2 k + 1) pi; an interval containing one takes that extreme.
    peak = np.floor(hi / (2 * np.pi)) * 2 * np.pi >= lo - 1e-12 * np.abs(lo)
    dip = np.floor((hi - np.pi) / (2 * np.pi)) * 2 * np.pi + np.pi >= lo - 1e-12 * np.abs(lo)
    return (
        np.where(dip, -1.0, np.maximum(low - _TRIG_SLACK, -1.0)),
        np.where(peak, 1.0, np.minimum(high + _TRIG_SLACK, 1.0)),
    )


def cos(angle: Interval) -> Interval:
    """``cos`` of an interval of radians."""
    return _trig(angle, np.cos, 0.0)


def sin(angle: Interval) -> Interval:
    """``sin`` of an interval of radians (``cos(angle - pi/2)``)."""
    return _trig(angle, np.sin, np.pi / 2)
