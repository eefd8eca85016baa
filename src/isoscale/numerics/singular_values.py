"""Extreme singular values of stacks of small matrices.

2x2 and 3x3 stacks go through compiled Numba kernels (see
:mod:`isoscale.numerics._svd_kernels`, imported on first use so that
importing this module does not import Numba), vectors through scaled norms
and all other shapes through LAPACK (:func:`numpy.linalg.svd`).
"""

from __future__ import annotations

import functools
from types import ModuleType

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["extreme_singular_values"]


@functools.cache
def _kernels() -> ModuleType:
    """The Numba kernel module, imported (and JIT-loaded) on first use."""
    from isoscale.numerics import _svd_kernels

    return _svd_kernels


def extreme_singular_values(matrices: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Smallest and largest singular values of a stack of matrices.

    Parameters
    ----------
    matrices : array_like, shape (..., n, m)
        Real matrices.  Any ``n, m >= 1`` works; 2x2 and 3x3 stacks use
        compiled kernels (multithreaded), vectors (``n == 1`` or ``m == 1``)
        their Euclidean norm, other shapes LAPACK.

    Returns
    -------
    sigma_min : ndarray, shape (...,)
        The ``min(n, m)``-th (smallest) singular value of each matrix.
    sigma_max : ndarray, shape (...,)
        The largest singular value of each matrix.

    Raises
    ------
    ValueError
        If ``matrices`` has fewer than 2 dimensions, a zero-sized matrix
        dimension, or NaN/infinite entries.
    TypeError
        If ``matrices`` is complex.

    Notes
    -----
    For 2x2 and 3x3 matrices ``sigma_max`` is accurate to better than 1e-14
    relative.  ``sigma_min`` is accurate to about ``eps * sigma_max``
    absolute for 3x3 (relative error about ``0.2 * eps * cond``, below 1e-8
    at condition number 1e8; LAPACK's is about ``eps * cond``), and to a few
    ulps relative for 2x2.  Singular matrices give ``sigma_min`` 0 or a tiny
    non-negative number.  Each matrix is scaled by a power of two first, so
    intermediate results neither overflow nor underflow; only a
    ``sigma_max`` beyond the float64 range (above 1.8e308) comes out as inf.

    Examples
    --------
    >>> smin, smax = extreme_singular_values(np.diag([3.0, 2.0, 0.5]))
    >>> float(smin), float(smax)
    (0.5, 3.0)
    """
    if np.iscomplexobj(matrices):
        raise TypeError("matrices must be real, got a complex array")
    a = np.asarray(matrices, dtype=np.float64)
    if a.ndim < 2:
        raise ValueError(f"matrices must have shape (..., n, m) with ndim >= 2, got shape {a.shape}")
    n, m = a.shape[-2:]
    if n == 0 or m == 0:
        raise ValueError(f"matrices must have non-zero matrix dimensions n, m, got shape {a.shape}")
    batch_shape = a.shape[:-2]
    if a.size == 0:
        return np.empty(batch_shape), np.empty(batch_shape)

    if (n, m) in ((2, 2), (3, 3)):
        kernels = _kernels()
        kernel = kernels.batch_extremes_2x2 if n == 2 else kernels.batch_extremes_3x3
        count = a.size // (n * m)
        smin = np.empty(count)
        smax = np.empty(count)
        kernel(np.ascontiguousarray(a).reshape(-1), smin, smax)
        smin = smin.reshape(batch_shape)
        smax = smax.reshape(batch_shape)
    elif n == 1 or m == 1:
        smax = _vector_norms(a.reshape(*batch_shape, n * m))
        smin = smax.copy()
    else:
        _check_finite(a)
        s = np.linalg.svd(a, compute_uv=False)
        smin = s[..., -1]
        smax = s[..., 0]

    # NaN/inf entries propagate to the (much smaller) outputs; only then is
    # the input itself checked (a sigma_max above 1.8e308 is inf, legitimately).
    if not np.isfinite(smax).all():
        _check_finite(a)
    return smin, smax


def _vector_norms(v: np.ndarray) -> np.ndarray:
    """Euclidean norms along the last axis, scaled against over/underflow."""
    top = np.max(np.abs(v), axis=-1, keepdims=True)
    # top = 0: the norm is 0; top = inf or NaN: the norm is non-finite (and
    # checked by the caller); a norm above 1.8e308 is inf.
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        scaled = np.where(top == 0.0, 0.0, v / top)
        norms = top[..., 0] * np.sqrt(np.einsum("...i,...i->...", scaled, scaled))
    return np.asarray(norms)


def _check_finite(a: np.ndarray) -> None:
    """Raise ValueError if a stack of matrices has non-finite entries."""
    finite = np.isfinite(a).all(axis=(-2, -1))
    if not finite.all():
        first = np.unravel_index(np.flatnonzero(~finite)[0], a.shape[:-2])
        index = tuple(int(i) for i in first)
        raise ValueError(f"matrices contains non-finite entries (first at stack index {index})")
