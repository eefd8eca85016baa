"""Numba kernel for the extreme singular values of any small matrix (up to 7 x 7).

Loaded lazily by :mod:`isoscale.numerics.singular_values`, like
:mod:`._svd_kernels` (whose closed forms serve 2 x 2 and 3 x 3).

Method
------
Each matrix is scaled by an exact power of two (largest entry in [1, 2)) and,
if it is wide, transposed, so that it is ``p x q`` with ``p >= q``.

1. Householder bidiagonalisation ``A = U B V^T``: ``B`` is upper bidiagonal
   with diagonal ``alpha`` and superdiagonal ``beta`` and has the singular
   values of ``A``. This is the one backward-stable step (as in LAPACK): the
   computed ``B`` is exact for ``A + E`` with ``||E|| = O(eps ||A||)``, so
   ``sigma_min`` carries the error ``O(eps * sigma_max)`` that every
   backward-stable method has, relative ``O(eps * cond)``.
2. ``sigma_max**2`` is the largest eigenvalue of the tridiagonal ``B^T B``
   (diagonal ``alpha_k**2 + beta_(k-1)**2``, off-diagonal ``alpha_k beta_k``),
   bracketed by the largest diagonal entry and the Gershgorin bound (a ratio of
   at most 3) and found by bisection: ``x >= lambda_max`` exactly when
   ``x I - B^T B`` is positive definite, i.e. when all its leading minors
   (a three-term recurrence, no division) are positive.
3. ``sigma_min`` is bracketed by ``1 / ||B^-1||_F`` and ``sqrt(q)`` times it
   (``B^-1`` is a product of ratios, accurate entry by entry), and also by
   ``min |alpha_k|``; it is found by bisection on the Golub-Kahan form of ``B``
   (the ``2q x 2q`` tridiagonal with zero diagonal and off-diagonal
   ``alpha_0, beta_0, alpha_1, ...``, eigenvalues ``+-sigma_k``): its Sturm
   count at ``x`` (negative pivots of ``GK - x I``) exceeds ``q`` exactly when
   ``sigma_min < x``. This count is accurate to a few ulps *relative* to
   ``sigma_min`` (Demmel and Kahan), so step 3 adds no error to that of step 1.

Only the two extremes are computed, each by a fixed number of branch-free
bisection steps, which leaves a relative bracket of about ``3 * 2**-46`` (4e-14).
The batch kernel works on blocks of ``LANES`` matrices stored entry-major
(``a[i, j, lane]``), so that every inner loop runs across the lanes of a
block and vectorises, and the long dependent chains of the bisections
of different matrices overlap.
"""

import math

import numpy as np
from numba import njit, prange

from ._svd_kernels import _FASTMATH, _pow2_scale

__all__ = ["LANES", "MAX_SIZE", "batch_extremes"]

# Matrices per block: enough independent chains to keep the vector units busy through the
# bisections' long dependent recurrences (10^6 6 x 6 here: 16 lanes 0.23 s, 32 0.18 s,
# 64 0.15 s, 128 no faster).
LANES = 64
# The largest matrix dimension. Every bidiagonal is padded to this size, so that
# the bisection loops have a constant trip count and unroll into straight-line
# code that vectorises across the lanes.
MAX_SIZE = 7
# Bisection steps: the brackets are within a factor 3 (sigma_max**2) and
# sqrt(7) (sigma_min), so 46 halvings leave less than 3 * 2**-46 = 4.3e-14.
_STEPS = 46
# The squared diagonal of the padding for sigma_min: far above any squared singular value of
# a scaled matrix (at most (2 * 7)**2 = 196), so it never counts; its share of ||B^-1||_F^2
# (1e-30 each) is far below rounding; and the leading minors of the padded 7 x 7 stay in
# range (at most 1e30**5 for five padded rows).
_PAD_LARGE = 1e30
# The smallest v^T v of a Householder reflector: 2 * (1e-140)**2.
_REFLECT_MIN = 2e-280
# Relative widening of the brackets against the rounding of their ends.
_WIDEN = 64 * 2.0**-52


@njit(fastmath=_FASTMATH, error_model="numpy", cache=True)
def _load(flat, first, last, rows, cols, a, scale, inverse, poison):
    """Copy matrices ``first .. first + LANES`` (indices clamped to ``last``) into ``a``
    (p x q x LANES, wide matrices transposed), scaled by exact powers of two."""
    size = rows * cols
    p, q = max(rows, cols), min(rows, cols)
    row_step, col_step = (1, cols) if rows < cols else (cols, 1)
    for i in range(p):
        for j in range(q):
            offset = i * row_step + j * col_step
            for lane in range(LANES):
                a[i, j, lane] = flat[min(first + lane, last) * size + offset]
    for lane in range(LANES):
        scale[lane] = 0.0
        poison[lane] = 0.0
    for i in range(p):
        for j in range(q):
            for lane in range(LANES):
                value = a[i, j, lane]
                scale[lane] = max(scale[lane], abs(value))
                poison[lane] += value - value  # NaN for a NaN or infinite entry, else 0
    for lane in range(LANES):
        scale[lane], inverse[lane] = _pow2_scale(scale[lane])
    for i in range(p):
        for j in range(q):
            for lane in range(LANES):
                a[i, j, lane] *= inverse[lane]


@njit(fastmath=_FASTMATH, error_model="numpy", inline="always", cache=True)
def _reflect(x0, total):
    """A Householder reflector for a vector with first entry ``x0`` and squared norm ``total``:
    the new first entry, the reflector's first entry, and ``2 / (v^T v)`` (0: no reflection)."""
    norm = math.sqrt(total)
    vtv = 2.0 * norm * (norm + abs(x0))
    if not vtv > _REFLECT_MIN:
        # A vector of norm below 1e-140 (the matrix's largest entry is at least 1): left as it
        # is, its entries below the first dropped (a backward error far below eps); reflecting
        # it would divide by a subnormal v^T v and overflow.
        return x0, 0.0, 0.0
    new = -math.copysign(norm, x0)
    return new, x0 - new, 2.0 / vtv


@njit(fastmath=_FASTMATH, error_model="numpy", cache=True)
def _bidiagonalize(a, p, q, alpha, beta, v0, factor, t):
    """Householder bidiagonalisation of the p x q (p >= q) matrices of ``a``, in place:
    the diagonals into ``alpha[:q]``, the superdiagonals into ``beta[:q - 1]`` (shape (., LANES))."""
    for k in range(q):
        # Left reflector: zero a[k + 1:, k].
        for lane in range(LANES):
            t[lane] = 0.0
        for i in range(k, p):
            for lane in range(LANES):
                t[lane] += a[i, k, lane] * a[i, k, lane]
        for lane in range(LANES):
            alpha[k, lane], v0[lane], factor[lane] = _reflect(a[k, k, lane], t[lane])
        for j in range(k + 1, q):
            for lane in range(LANES):
                t[lane] = v0[lane] * a[k, j, lane]
            for i in range(k + 1, p):
                for lane in range(LANES):
                    t[lane] += a[i, k, lane] * a[i, j, lane]
            for lane in range(LANES):
                t[lane] *= factor[lane]
                a[k, j, lane] -= t[lane] * v0[lane]
            for i in range(k + 1, p):
                for lane in range(LANES):
                    a[i, j, lane] -= t[lane] * a[i, k, lane]
        if k == q - 2:
            for lane in range(LANES):
                beta[k, lane] = a[k, k + 1, lane]
        if k >= q - 2:
            continue
        # Right reflector: zero a[k, k + 2:].
        for lane in range(LANES):
            t[lane] = 0.0
        for j in range(k + 1, q):
            for lane in range(LANES):
                t[lane] += a[k, j, lane] * a[k, j, lane]
        for lane in range(LANES):
            beta[k, lane], v0[lane], factor[lane] = _reflect(a[k, k + 1, lane], t[lane])
        for i in range(k + 1, p):
            for lane in range(LANES):
                t[lane] = v0[lane] * a[i, k + 1, lane]
            for j in range(k + 2, q):
                for lane in range(LANES):
                    t[lane] += a[k, j, lane] * a[i, j, lane]
            for lane in range(LANES):
                t[lane] *= factor[lane]
                a[i, k + 1, lane] -= t[lane] * v0[lane]
            for j in range(k + 2, q):
                for lane in range(LANES):
                    a[i, j, lane] -= t[lane] * a[k, j, lane]


@njit(fastmath=_FASTMATH, error_model="numpy", cache=True)
def _largest(alpha2, beta2, diagonal, off2, low, high, out):
    """sigma_max of the bidiagonals with squared entries ``alpha2``, ``beta2`` (zero-padded)."""
    for lane in range(LANES):
        low[lane] = 0.0
        high[lane] = 0.0
    for k in range(MAX_SIZE):
        for lane in range(LANES):
            d = alpha2[k, lane] + (beta2[k - 1, lane] if k > 0 else 0.0)
            diagonal[k, lane] = d
            off2[k, lane] = alpha2[k, lane] * beta2[k, lane]
            low[lane] = max(low[lane], d)  # a diagonal entry of B^T B <= lambda_max
    for k in range(MAX_SIZE):
        for lane in range(LANES):
            radius = math.sqrt(off2[k, lane]) + (math.sqrt(off2[k - 1, lane]) if k > 0 else 0.0)
            high[lane] = max(high[lane], diagonal[k, lane] + radius)  # Gershgorin
    # Bisect on B^T B / high, whose largest eigenvalue lies in [low / high, 1].
    for lane in range(LANES):
        out[lane] = high[lane]
        inverse = 1.0 / high[lane] if high[lane] > 0.0 else 0.0
        for k in range(MAX_SIZE):
            diagonal[k, lane] *= inverse
            off2[k, lane] *= inverse * inverse
        low[lane] = low[lane] * inverse * (1.0 - _WIDEN)
        high[lane] = 1.0 + _WIDEN
    for _ in range(_STEPS):
        for lane in range(LANES):
            x = 0.5 * (low[lane] + high[lane])
            # x >= lambda_max iff x I - B^T B is positive definite: all leading minors > 0.
            previous = 1.0
            current = x - diagonal[0, lane]
            worst = current
            for k in range(1, MAX_SIZE):
                following = (x - diagonal[k, lane]) * current - off2[k - 1, lane] * previous
                previous = current
                current = following
                worst = min(worst, following)
            above = worst > 0.0
            high[lane] = x if above else high[lane]
            low[lane] = low[lane] if above else x
    for lane in range(LANES):
        out[lane] = math.sqrt(0.5 * (low[lane] + high[lane]) * out[lane])


@njit(fastmath=_FASTMATH, error_model="numpy", cache=True)
def _smallest(alpha, alpha2, beta2, q, low, high, t, out):
    """sigma_min of the bidiagonals with diagonal ``alpha[:q]`` and squared entries ``alpha2``,
    ``beta2`` (``alpha2`` padded with _PAD_LARGE, ``beta2`` with zeros)."""
    for lane in range(LANES):
        low[lane] = 0.0  # ||B^-1||_F^2, first
        high[lane] = abs(alpha[0, lane])  # min |alpha_k| >= sigma_min (B is triangular)
    for k in range(1, q):
        for lane in range(LANES):
            high[lane] = min(high[lane], abs(alpha[k, lane]))
    # Row i of B^-1: 1 / alpha_i, then each entry times -beta_(j-1) / alpha_j.
    for i in range(MAX_SIZE):
        for lane in range(LANES):
            t[lane] = 1.0 / alpha2[i, lane] if high[lane] > 0.0 else 0.0
            low[lane] += t[lane]
        for j in range(i + 1, MAX_SIZE):
            for lane in range(LANES):
                t[lane] *= beta2[j - 1, lane] / alpha2[j, lane]
                low[lane] += t[lane]
    root_q = math.sqrt(q)
    for lane in range(LANES):
        # 1 / ||B^-1||_F <= sigma_min <= sqrt(q) / ||B^-1||_F; 0 if ||B^-1||_F overflows.
        bound = 1.0 / math.sqrt(low[lane]) if low[lane] > 0.0 else 0.0
        if bound > 0.0:
            high[lane] = min(high[lane], root_q * bound) * (1.0 + _WIDEN)
        low[lane] = bound * (1.0 - _WIDEN)
    for _ in range(_STEPS):
        for lane in range(LANES):
            x = 0.5 * (low[lane] + high[lane])
            # sigma_min < x iff B^T B - x^2 I has a negative pivot: the stationary qd
            # transform of B's factorisation L D L^T (d = alpha^2, d l^2 = beta^2), which
            # is accurate relative to the small eigenvalues (Dhillon and Parlett):
            # D_k = alpha_k^2 + s_k, s_(k+1) = beta_k^2 s_k / D_k - x^2. Without its
            # divisions (the bottleneck): s_k = N_k / M_k with M_(k+1) = D_k M_k, the
            # leading minors, so the pivots are all positive iff every M_k is.
            shift = x * x
            minor, numerator = 1.0, -shift
            worst = 1.0
            for k in range(MAX_SIZE - 1):
                minor = alpha2[k, lane] * minor + numerator
                numerator = beta2[k, lane] * numerator - shift * minor
                worst = min(worst, minor)
            minor = alpha2[MAX_SIZE - 1, lane] * minor + numerator
            worst = min(worst, minor)
            below = not worst > 0.0
            high[lane] = x if below else high[lane]
            low[lane] = low[lane] if below else x
    for lane in range(LANES):
        out[lane] = 0.5 * (low[lane] + high[lane]) if high[lane] > 0.0 else 0.0


@njit(parallel=True, fastmath=_FASTMATH, error_model="numpy", cache=True)
def batch_extremes(flat, rows, cols, smin, smax):
    """Fill ``smin[k], smax[k]`` for the rows x cols matrices ``flat[k * rows * cols:]``.

    Parameters
    ----------
    flat : ndarray of float64, shape (k * rows * cols,)
        Row-major entries of ``k`` stacked matrices.
    rows, cols : int
        The matrix shape, each from 1 to :data:`MAX_SIZE`.
    smin, smax : ndarray of float64, shape (k,)
        Output arrays: ``sigma_min`` and ``sigma_max`` (see the module notes for
        their accuracy); NaN for a matrix with a NaN or infinite entry.
    """
    n = smin.shape[0]
    n_blocks = (n + LANES - 1) // LANES
    n_chunks = min(n_blocks, 64)
    p, q = max(rows, cols), min(rows, cols)
    for chunk in prange(n_chunks):
        a = np.empty((p, q, LANES))
        alpha, beta = np.zeros((MAX_SIZE, LANES)), np.zeros((MAX_SIZE, LANES))
        alpha2, beta2 = np.empty((MAX_SIZE, LANES)), np.empty((MAX_SIZE, LANES))
        diagonal, off2 = np.empty((MAX_SIZE, LANES)), np.empty((MAX_SIZE, LANES))
        scale, inverse, poison = np.empty(LANES), np.empty(LANES), np.empty(LANES)
        v0, factor, t = np.empty(LANES), np.empty(LANES), np.empty(LANES)
        low, high = np.empty(LANES), np.empty(LANES)
        large, small = np.empty(LANES), np.empty(LANES)
        for block in range(chunk * n_blocks // n_chunks, (chunk + 1) * n_blocks // n_chunks):
            first = block * LANES
            _load(flat, first, n - 1, rows, cols, a, scale, inverse, poison)
            _bidiagonalize(a, p, q, alpha, beta, v0, factor, t)
            for k in range(MAX_SIZE):
                for lane in range(LANES):
                    alpha2[k, lane] = alpha[k, lane] * alpha[k, lane]
                    beta2[k, lane] = beta[k, lane] * beta[k, lane]
            if q == 1:  # a vector: its norm, exactly as computed
                for lane in range(LANES):
                    large[lane] = small[lane] = abs(alpha[0, lane])
            else:
                _largest(alpha2, beta2, diagonal, off2, low, high, large)
                for k in range(q, MAX_SIZE):
                    for lane in range(LANES):
                        alpha2[k, lane] = _PAD_LARGE
                _smallest(alpha, alpha2, beta2, q, low, high, t, small)
            for lane in range(min(LANES, n - first)):
                smax[first + lane] = (large[lane] + poison[lane]) * scale[lane]
                smin[first + lane] = (min(small[lane], large[lane]) + poison[lane]) * scale[lane]
