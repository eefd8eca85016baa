"""Extreme singular values of stacks of small matrices.

Every shape up to 7 x 7 goes through compiled Numba kernels, imported on
first use so that importing this module does not import Numba: closed forms
for 2 x 2 and 3 x 3 (:mod:`isoscale.numerics._svd_kernels`), bidiagonalisation
and bisection for the others (:mod:`isoscale.numerics._svd_small`). Longer
vectors go through scaled norms, larger matrices through LAPACK
(:func:`numpy.linalg.svd`).
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from types import ModuleType
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["extreme_singular_values"]


# The largest matrix dimension of the compiled kernels (_svd_small.MAX_SIZE).
COMPILED_MAX_SIZE = 7


@functools.cache
def _kernels() -> ModuleType:
    """The closed-form 2 x 2 and 3 x 3 kernels, imported (and JIT-loaded) on first use."""
    from isoscale.numerics import _svd_kernels

    return _svd_kernels


@functools.cache
def _small_kernel() -> ModuleType:
    """The kernel for every other shape up to 7 x 7, imported on first use."""
    from isoscale.numerics import _svd_small

    return _svd_small


# Seconds to compile each batch kernel on an idle 2-core machine: 2 x 2 and 3 x 3 from
# benchmarks/bench_first_run.py; the general kernel from issue 20's first runs of the SCARA and
# the hexapod (55 and 67 s of wall time in all), not measured separately yet.
_COMPILE_SECONDS = {2: 3.0, 3: 25.0, 0: 40.0}


def compiled_kernel(n: int, m: int) -> tuple[Callable[..., Any], float]:
    """The compiled batch kernel for ``n x m`` matrices (at most 7 x 7) and about how many
    seconds it takes to compile (imports Numba)."""
    if (n, m) in ((2, 2), (3, 3)):
        kernels = _kernels()
        return (kernels.batch_extremes_2x2 if n == 2 else kernels.batch_extremes_3x3), _COMPILE_SECONDS[n]
    return _small_kernel().batch_extremes, _COMPILE_SECONDS[0]


def extreme_singular_values(matrices: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Smallest and largest singular values of a stack of matrices.

    Parameters
    ----------
    matrices : array_like, shape (..., n, m)
        Real matrices.  Any ``n, m >= 1`` works; stacks with ``n, m <= 7``
        use compiled kernels (multithreaded), longer vectors their Euclidean
        norm, larger matrices LAPACK.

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
    For every shape up to 7 x 7 ``sigma_max`` is accurate to better than
    1e-13 relative.  ``sigma_min`` is accurate to a small multiple of
    ``eps * sigma_max`` absolute, as with LAPACK (relative error about
    ``eps * cond``, below 2e-8 at condition number 1e8; about ``0.2 * eps *
    cond`` for 3x3), and to a few ulps relative for 2x2.  Singular matrices
    give ``sigma_min`` 0 or a tiny non-negative number.  Each matrix is
    scaled by a power of two first, so intermediate results neither overflow
    nor underflow; only a ``sigma_max`` beyond the float64 range (above
    1.8e308) comes out as inf.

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

    if max(n, m) <= COMPILED_MAX_SIZE:
        count = a.size // (n * m)
        smin = np.empty(count)
        smax = np.empty(count)
        flat = np.ascontiguousarray(a).reshape(-1)
        if (n, m) in ((2, 2), (3, 3)):
            kernels = _kernels()
            (kernels.batch_extremes_2x2 if n == 2 else kernels.batch_extremes_3x3)(flat, smin, smax)
        else:
            _small_kernel().batch_extremes(flat, n, m, smin, smax)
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
