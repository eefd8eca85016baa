"""Numba kernels for the extreme singular values of 2x2 and 3x3 matrices.

This module imports Numba and compiles on first use; it is loaded lazily by
:mod:`isoscale.numerics.singular_values`.  The scalar routines
:func:`extremes_2x2` and :func:`extremes_3x3` take the matrix entries as
scalars and return ``(sigma_min, sigma_max)``, so that other ``njit`` code
(e.g. a fused Jacobian kernel) can call them per matrix.

Method
------
Every matrix is first scaled by an exact power of two so that its largest
entry lies in [1, 2); this rules out overflow and underflow without adding
rounding error, and the results are scaled back exactly.

2x2:  ``sigma_max = (hypot(a + d, b - c) + hypot(a - d, b + c)) / 2`` and
``sigma_min = |det A| / sigma_max``.  The determinant is evaluated with
Kahan's FMA algorithm, which makes it accurate to a few ulps *relative*, so
both values are accurate to a few ulps at any condition number (up to
~1e290, where ``det`` of the scaled matrix becomes subnormal).

3x3:  ``sigma_max**2`` is the largest eigenvalue of ``B = A^T A``.  For the
smallest one we use ``sigma_1 * sigma_2 = ||C||_2`` where ``C`` is the
cofactor matrix of ``A`` (its singular values are ``s1 s2, s1 s3, s2 s3``),
so ``sigma_3 = |det A| / ||C||_2``.  The cofactors are 2x2 determinants
computed with Kahan's algorithm, i.e. each to a few ulps relative, so
``||C||_2 = sqrt(lambda_max(C^T C))`` is accurate to a few ulps.  ``det A``
is the cofactor expansion along the first row; with accurate cofactors its
error is ``O(eps * sigma_1 * ||C||_2)``, i.e. relative ``O(eps * cond)``,
the same as a backward-stable method (LAPACK included).  This avoids the
square-root-of-``eps`` loss of ``sqrt(lambda_min(A^T A))`` and is branch-free.
Kahan's algorithm needs a correctly rounded FMA: ``llvm.fma`` is one
instruction on x86-64 with FMA3 (and a slow but correct libm call without).

The largest eigenvalue of a symmetric positive semidefinite 3x3 matrix uses
the trigonometric closed form ``lambda = q + 2 p cos(acos(r) / 3)``, with
``cos(acos(r) / 3)`` obtained as the largest root of the Chebyshev cubic
``4 c^3 - 3 c = r`` (polynomial initial guess in ``s = sqrt((1 + r) / 2)``
and one Newton step; no libm calls, so loops over it vectorise).  When the
two largest eigenvalues nearly coincide (``r -> -1``) the rounding of ``r``
is amplified by ``1 / sqrt(1 + r)``; there the well separated smallest
eigenvalue's eigenvector is computed and the largest eigenvalue is taken
from the 2x2 projection onto its orthogonal complement (Rayleigh-Ritz),
which is accurate to a few ulps.

Accuracy (measured against 40-digit references): ``sigma_max`` to < 1e-14
relative; ``sigma_min`` of 3x3 to about ``0.2 * eps * cond`` relative (LAPACK:
about ``eps * cond``), i.e. ``eps * sigma_max`` absolute; ``sigma_min`` of 2x2
to a few ulps relative.

Batch kernels are multithreaded ``prange`` loops over a flat view of the
stack (flat indexing lets LLVM vectorise across matrices with gathers;
3D indexing does not).  The 3x3 batch runs the branch-free closed form on
every matrix, then recomputes the few flagged ones (about 1e-4 of random
matrices; all of them for exactly repeated singular values) in a second,
equally vectorised pass over their indices.  A loop that calls
:func:`extremes_3x3` directly is correct too but about half as fast when
vectorised, because the fallback is then evaluated for every matrix.
"""

import math

import numpy as np
from numba import njit, prange, types
from numba.extending import intrinsic

__all__ = [
    "batch_extremes_2x2",
    "batch_extremes_3x3",
    "extremes_2x2",
    "extremes_3x3",
]

# Only FMA contraction: the NaN/inf propagation of IEEE arithmetic is relied
# upon to detect non-finite input, so no 'nnan'/'ninf'/'reassoc'.
_FASTMATH = {"contract"}

# Exponent-field constants for exact power-of-two scaling.
_EXP_MASK = 0x7FF0000000000000
_EXP_LO = 1 << 52  # bits of 2**-1022
_EXP_HI = 2045 << 52  # bits of 2**1022
_EXP_SUM = 2046 << 52  # bits(2**k) + bits(2**-k)

# The closed form is used when s = sqrt((1 + r) / 2) >= _S_MIN.  The O(eps)
# rounding of r is amplified by 1 / sqrt(1 + r): its relative error is about
# eps / s (measured <= 9e-15 for s >= 0.01, 2e-14 for s in [0.003, 0.01)).
# One Newton step from the polynomial guess (error 3.3e-9) leaves ~1e-15 at
# s = 0.01 (the Newton constant grows like 1 / s).  Below, use the Ritz
# fallback (a fraction ~1e-4 of random Gaussian matrices).
_S_MIN = 0.01

# For p**2 <= 1e-30 (trace-normalised matrix, q = 1/3) all eigenvalues lie
# within 2 p <= 2e-15 of q, so r = 0 (lambda = q + sqrt(3) p) is accurate to
# 2.2e-15 relative.  This also keeps r from underflowing (p**3 in range) and
# keeps multiples of orthogonal matrices (p ~ eps) off the fallback path.
_P2_TINY = 1e-30

# Least-squares Chebyshev fit of cos(2/3 * acos(s)) on [0, 1], as monomials in s;
# max error 3.3e-9.  cos(acos(r) / 3) = cos(2/3 * acos(s)) for s = sqrt((1 + r) / 2).
_C0 = 0.5000000032577528
_C1 = 0.5773497198231768
_C2 = -0.11109568329631955
_C3 = 0.05328865600108018
_C4 = -0.03196129545500261
_C5 = 0.019675718195303612
_C6 = -0.010325493058474872
_C7 = 0.0037076864680678874
_C8 = -0.000639314365068798

_SQRT3 = math.sqrt(3.0)


@intrinsic
def _fma(typingctx, a, b, c):
    """Fused multiply-add ``a * b + c`` with a single rounding (llvm.fma)."""
    sig = types.float64(types.float64, types.float64, types.float64)

    def codegen(context, builder, signature, args):
        return builder.fma(*args)

    return sig, codegen


@intrinsic
def _float_bits(typingctx, x):
    """Reinterpret a float64 as int64."""
    sig = types.int64(types.float64)

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], context.get_value_type(types.int64))

    return sig, codegen


@intrinsic
def _bits_float(typingctx, i):
    """Reinterpret an int64 as float64."""
    sig = types.float64(types.int64)

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], context.get_value_type(types.float64))

    return sig, codegen


@njit(fastmath=_FASTMATH, inline="always", cache=True)
def _pow2_scale(m):
    """Powers of two ``(2**k, 2**-k)`` with ``m * 2**-k`` in [1, 2) for normal m.

    k is clamped to [-1022, 1022] so both factors stay normal numbers; for
    subnormal m the scaled maximum is < 1, for m >= 2**1023 it is in [2, 4).
    """
    e = _float_bits(m) & _EXP_MASK
    e = min(max(e, _EXP_LO), _EXP_HI)
    return _bits_float(e), _bits_float(_EXP_SUM - e)


@njit(fastmath=_FASTMATH, inline="always", cache=True)
def _det2(a, d, b, c):
    """``a * d - b * c`` to within 2 ulps relative (Kahan's algorithm with FMA)."""
    w = b * c
    err = _fma(-b, c, w)  # exact: w - b * c
    return _fma(a, d, -w) + err


@njit(fastmath=_FASTMATH, inline="always", cache=True)
def _chebyshev_guess(s):
    """Initial guess for cos(2/3 * acos(s)), s in [0, 1], error <= 3.3e-9."""
    return _C0 + s * (_C1 + s * (_C2 + s * (_C3 + s * (_C4 + s * (_C5 + s * (_C6 + s * (_C7 + s * _C8)))))))


@njit(fastmath=_FASTMATH, inline="always", cache=True)
def _sym3_max_eig_closed(m00, m01, m02, m11, m12, m22):
    """Largest eigenvalue of a symmetric PSD 3x3 matrix by the closed form.

    Returns ``(lam, s)``; ``lam`` is accurate to ~1e-14 relative when
    ``s >= _S_MIN``.  Smaller ``s`` flags nearly equal top eigenvalues
    (``lam`` may then be inaccurate or even NaN) for `_sym3_max_eig_ritz`.
    """
    # Normalising by the trace (>= lambda_max >= trace / 3) keeps every
    # intermediate, down to p**3, in range whatever the input scale.
    t = m00 + m11 + m22
    it = 0.0 if t == 0.0 else 1.0 / t
    n00 = m00 * it
    n01 = m01 * it
    n02 = m02 * it
    n11 = m11 * it
    n12 = m12 * it
    n22 = m22 * it
    q = (n00 + n11 + n22) * (1.0 / 3.0)
    d0 = n00 - q
    d1 = n11 - q
    d2 = n22 - q
    p2 = (d0 * d0 + d1 * d1 + d2 * d2 + 2.0 * (n01 * n01 + n02 * n02 + n12 * n12)) * (1.0 / 6.0)
    p = math.sqrt(p2)
    det_d = d0 * (d1 * d2 - n12 * n12) + n01 * (n12 * n02 - n01 * d2) + n02 * (n01 * n12 - d1 * n02)
    r = 0.5 * det_d / (p2 * p) if p2 > _P2_TINY else 0.0
    r = min(max(r, -1.0), 1.0)
    s = math.sqrt(0.5 + 0.5 * r)
    c = _chebyshev_guess(s)
    c = c - (c * (4.0 * c * c - 3.0) - r) / (12.0 * c * c - 3.0)
    return (q + 2.0 * p * c) * t, s


@njit(fastmath=_FASTMATH, inline="always", cache=True)
def _sym3_max_eig_ritz(m00, m01, m02, m11, m12, m22, s):
    """Largest eigenvalue when the two largest eigenvalues nearly coincide.

    The smallest eigenvalue is then well separated and insensitive to ``r``;
    its eigenvector ``v`` is the largest cross product of two rows of
    ``M - lambda_3 I``, and ``lambda_1`` is the larger eigenvalue of the 2x2
    projection of ``M`` onto the orthogonal complement of ``v``.
    """
    t = m00 + m11 + m22
    it = 0.0 if t == 0.0 else 1.0 / t
    n00 = m00 * it
    n01 = m01 * it
    n02 = m02 * it
    n11 = m11 * it
    n12 = m12 * it
    n22 = m22 * it
    q = (n00 + n11 + n22) * (1.0 / 3.0)
    d0 = n00 - q
    d1 = n11 - q
    d2 = n22 - q
    p = math.sqrt((d0 * d0 + d1 * d1 + d2 * d2 + 2.0 * (n01 * n01 + n02 * n02 + n12 * n12)) * (1.0 / 6.0))
    # lambda_3 = q + 2 p cos(acos(r)/3 + 2 pi/3) is stationary in c at c = 1/2,
    # so the polynomial guess suffices (a Newton step would divide by ~0).
    c = _chebyshev_guess(s)
    lam3 = q - p * (c + _SQRT3 * math.sqrt(max(1.0 - c * c, 0.0)))
    e00 = n00 - lam3
    e11 = n11 - lam3
    e22 = n22 - lam3
    # Cross products of the rows (e00, n01, n02), (n01, e11, n12), (n02, n12, e22).
    x0 = n01 * n12 - n02 * e11
    x1 = n02 * n01 - e00 * n12
    x2 = e00 * e11 - n01 * n01
    y0 = n01 * e22 - n02 * n12
    y1 = n02 * n02 - e00 * e22
    y2 = e00 * n12 - n01 * n02
    z0 = e11 * e22 - n12 * n12
    z1 = n12 * n02 - n01 * e22
    z2 = n01 * n12 - e11 * n02
    nx = x0 * x0 + x1 * x1 + x2 * x2
    ny = y0 * y0 + y1 * y1 + y2 * y2
    nz = z0 * z0 + z1 * z1 + z2 * z2
    # Branch-free selections (conditional expressions become selects), so
    # that a batch loop over flagged matrices still vectorises.
    take_y = ny > nx
    x0 = y0 if take_y else x0
    x1 = y1 if take_y else x1
    x2 = y2 if take_y else x2
    nx = ny if take_y else nx
    take_z = nz > nx
    x0 = z0 if take_z else x0
    x1 = z1 if take_z else x1
    x2 = z2 if take_z else x2
    nx = nz if take_z else nx
    inv = 1.0 / math.sqrt(nx)
    v0 = x0 * inv
    v1 = x1 * inv
    v2 = x2 * inv
    # Orthonormal basis (u, w) of the complement of the unit vector v
    # (Duff et al., JCGT 6(1), 2017); 1 <= |sign + v2| avoids cancellation.
    sign = math.copysign(1.0, v2)
    h = -1.0 / (sign + v2)
    k = v0 * v1 * h
    u0 = 1.0 + sign * v0 * v0 * h
    u1 = sign * k
    u2 = -sign * v0
    w0 = k
    w1 = sign + v1 * v1 * h
    w2 = -v1
    nu0 = n00 * u0 + n01 * u1 + n02 * u2
    nu1 = n01 * u0 + n11 * u1 + n12 * u2
    nu2 = n02 * u0 + n12 * u1 + n22 * u2
    nw0 = n00 * w0 + n01 * w1 + n02 * w2
    nw1 = n01 * w0 + n11 * w1 + n12 * w2
    nw2 = n02 * w0 + n12 * w1 + n22 * w2
    a = u0 * nu0 + u1 * nu1 + u2 * nu2
    b = w0 * nu0 + w1 * nu1 + w2 * nu2
    d = w0 * nw0 + w1 * nw1 + w2 * nw2
    half_diff = 0.5 * (a - d)
    lam = 0.5 * (a + d) + math.sqrt(half_diff * half_diff + b * b)
    # nx = 0: M - lambda_3 I has rank <= 1, all eigenvalues agree to rounding.
    lam = lam if nx > 0.0 else q + 2.0 * p * c
    return lam * t


@njit(fastmath=_FASTMATH, inline="always", cache=True)
def _sym3_max_eig(m00, m01, m02, m11, m12, m22):
    """Largest eigenvalue of a symmetric PSD 3x3 matrix, < 1e-14 relative."""
    lam, s = _sym3_max_eig_closed(m00, m01, m02, m11, m12, m22)
    if s < _S_MIN:
        lam = _sym3_max_eig_ritz(m00, m01, m02, m11, m12, m22, s)
    return lam


@njit(fastmath=_FASTMATH, inline="always", cache=True)
def _prepare_3x3(a00, a01, a02, a10, a11, a12, a20, a21, a22):
    """Scale A; form B = A^T A, det A and G = C^T C (C = cofactors of A).

    Returns ``(scale, poison, det, b00, b01, b02, b11, b12, b22, g00, g01,
    g02, g11, g12, g22)`` for the scaled matrix; ``poison`` is 0.0, or NaN
    if any entry is NaN or infinite.
    """
    m = max(abs(a00), abs(a01), abs(a02), abs(a10), abs(a11), abs(a12), abs(a20), abs(a21), abs(a22))
    scale, inv = _pow2_scale(m)
    a00 *= inv
    a01 *= inv
    a02 *= inv
    a10 *= inv
    a11 *= inv
    a12 *= inv
    a20 *= inv
    a21 *= inv
    a22 *= inv
    # x - x is 0 for finite x and NaN for NaN/inf; the max/min/compare
    # selects below could otherwise drop a NaN.
    poison = (
        (a00 - a00)
        + (a01 - a01)
        + (a02 - a02)
        + (a10 - a10)
        + (a11 - a11)
        + (a12 - a12)
        + (a20 - a20)
        + (a21 - a21)
        + (a22 - a22)
    )
    b00 = a00 * a00 + a10 * a10 + a20 * a20
    b11 = a01 * a01 + a11 * a11 + a21 * a21
    b22 = a02 * a02 + a12 * a12 + a22 * a22
    b01 = a00 * a01 + a10 * a11 + a20 * a21
    b02 = a00 * a02 + a10 * a12 + a20 * a22
    b12 = a01 * a02 + a11 * a12 + a21 * a22
    c00 = _det2(a11, a22, a12, a21)
    c01 = _det2(a12, a20, a10, a22)
    c02 = _det2(a10, a21, a11, a20)
    c10 = _det2(a02, a21, a01, a22)
    c11 = _det2(a00, a22, a02, a20)
    c12 = _det2(a01, a20, a00, a21)
    c20 = _det2(a01, a12, a02, a11)
    c21 = _det2(a02, a10, a00, a12)
    c22 = _det2(a00, a11, a01, a10)
    det = a00 * c00 + a01 * c01 + a02 * c02
    g00 = c00 * c00 + c10 * c10 + c20 * c20
    g11 = c01 * c01 + c11 * c11 + c21 * c21
    g22 = c02 * c02 + c12 * c12 + c22 * c22
    g01 = c00 * c01 + c10 * c11 + c20 * c21
    g02 = c00 * c02 + c10 * c12 + c20 * c22
    g12 = c01 * c02 + c11 * c12 + c21 * c22
    return (scale, poison, det, b00, b01, b02, b11, b12, b22, g00, g01, g02, g11, g12, g22)


@njit(fastmath=_FASTMATH, inline="always", cache=True)
def _finish_3x3(lam_b, lam_g, det, scale, poison):
    """sigma_min = |det| / ||C||_2, sigma_max = sqrt(lambda_max(B)), scaled back."""
    smax = math.sqrt(lam_b)
    norm_c = math.sqrt(lam_g)
    # ||C||_2 = 0 means rank <= 1.
    smin = abs(det) / norm_c if norm_c > 0.0 else 0.0
    smin = min(smin, smax)
    return (smin + poison) * scale, (smax + poison) * scale


@njit(fastmath=_FASTMATH, inline="always", cache=True)
def _extremes_3x3_closed(a00, a01, a02, a10, a11, a12, a20, a21, a22):
    """Branch-free :func:`extremes_3x3`; returns ``(smin, smax, s)``.

    When ``s < _S_MIN`` the result may be inaccurate and must be recomputed
    with :func:`extremes_3x3`.
    """
    (scale, poison, det, b00, b01, b02, b11, b12, b22, g00, g01, g02, g11, g12, g22) = _prepare_3x3(
        a00, a01, a02, a10, a11, a12, a20, a21, a22
    )
    lam_b, s_b = _sym3_max_eig_closed(b00, b01, b02, b11, b12, b22)
    lam_g, s_g = _sym3_max_eig_closed(g00, g01, g02, g11, g12, g22)
    smin, smax = _finish_3x3(lam_b, lam_g, det, scale, poison)
    # A float, not a bool: a bool in the returned tuple stops the loop
    # vectoriser.
    return smin, smax, min(s_b, s_g)


@njit(fastmath=_FASTMATH, inline="always", cache=True)
def extremes_3x3(a00, a01, a02, a10, a11, a12, a20, a21, a22):
    """Smallest and largest singular value of a 3x3 matrix given by its entries.

    Parameters
    ----------
    a00, a01, a02, a10, a11, a12, a20, a21, a22 : float
        Entries ``a[i, j]`` in row-major order.

    Returns
    -------
    sigma_min, sigma_max : float
        ``sigma_max`` to < 1e-14 relative; ``sigma_min`` to about
        ``eps * sigma_max`` absolute (relative ``~0.2 * eps * cond``); 0 or
        tiny for singular matrices, ``(0, 0)`` for the zero matrix; NaN if an
        entry is NaN or infinite.

    Notes
    -----
    Inlined into the caller.  For batch loops prefer the two-pass pattern of
    :func:`batch_extremes_3x3` (``_extremes_3x3_closed``, then this routine
    for the flagged matrices), which is about twice as fast.
    """
    (scale, poison, det, b00, b01, b02, b11, b12, b22, g00, g01, g02, g11, g12, g22) = _prepare_3x3(
        a00, a01, a02, a10, a11, a12, a20, a21, a22
    )
    lam_b = _sym3_max_eig(b00, b01, b02, b11, b12, b22)
    lam_g = _sym3_max_eig(g00, g01, g02, g11, g12, g22)
    return _finish_3x3(lam_b, lam_g, det, scale, poison)


@njit(fastmath=_FASTMATH, inline="always", cache=True)
def extremes_2x2(a00, a01, a10, a11):
    """Smallest and largest singular value of a 2x2 matrix given by its entries.

    Parameters
    ----------
    a00, a01, a10, a11 : float
        Entries ``a[i, j]`` in row-major order.

    Returns
    -------
    sigma_min, sigma_max : float
        Both to a few ulps relative at any condition number; ``(0, 0)`` for
        the zero matrix; NaN if an entry is NaN or infinite.
    """
    m = max(abs(a00), abs(a01), abs(a10), abs(a11))
    scale, inv = _pow2_scale(m)
    a00 *= inv
    a01 *= inv
    a10 *= inv
    a11 *= inv
    poison = (a00 - a00) + (a01 - a01) + (a10 - a10) + (a11 - a11)
    e = a00 + a11
    f = a01 - a10
    g = a00 - a11
    h = a01 + a10
    smax = 0.5 * (math.sqrt(e * e + f * f) + math.sqrt(g * g + h * h))
    det = _det2(a00, a11, a01, a10)
    smin = abs(det) / smax if smax > 0.0 else 0.0
    smin = min(smin, smax)
    return (smin + poison) * scale, (smax + poison) * scale


@njit(parallel=True, fastmath=_FASTMATH, cache=True)
def batch_extremes_2x2(flat, smin, smax):
    """Fill ``smin[k], smax[k]`` for the 2x2 matrices ``flat[4k:4k+4]``.

    Parameters
    ----------
    flat : ndarray of float64, shape (4 * k,)
        Row-major entries of ``k`` stacked matrices (a flat, contiguous view,
        so that the loop vectorises across matrices).
    smin, smax : ndarray of float64, shape (k,)
        Output arrays.
    """
    for i in prange(smin.shape[0]):
        j = 4 * i
        smin[i], smax[i] = extremes_2x2(flat[j], flat[j + 1], flat[j + 2], flat[j + 3])


@njit(parallel=True, fastmath=_FASTMATH, cache=True)
def batch_extremes_3x3(flat, smin, smax):
    """Fill ``smin[k], smax[k]`` for the 3x3 matrices ``flat[9k:9k+9]``.

    Parameters
    ----------
    flat : ndarray of float64, shape (9 * k,)
        Row-major entries of ``k`` stacked matrices (a flat, contiguous view,
        so that the loop vectorises across matrices).
    smin, smax : ndarray of float64, shape (k,)
        Output arrays.
    """
    n = smin.shape[0]
    redo = np.empty(n, dtype=np.bool_)
    # Vectorised branch-free pass, then the rare flagged matrices again.
    for i in prange(n):
        j = 9 * i
        smin[i], smax[i], s = _extremes_3x3_closed(
            flat[j],
            flat[j + 1],
            flat[j + 2],
            flat[j + 3],
            flat[j + 4],
            flat[j + 5],
            flat[j + 6],
            flat[j + 7],
            flat[j + 8],
        )
        redo[i] = s < _S_MIN
    _redo_3x3(flat, np.flatnonzero(redo), smin, smax)


# Serial: the flagged matrices are few, and a parallel loop around the long robust path
# doubled the kernel's compile time on first use (benchmarks/bench_first_run.py).
@njit(fastmath=_FASTMATH, cache=True)
def _redo_3x3(flat, index, smin, smax):
    """Recompute the matrices ``index`` with :func:`extremes_3x3`."""
    for k in range(index.shape[0]):
        i = index[k]
        j = 9 * i
        smin[i], smax[i] = extremes_3x3(
            flat[j],
            flat[j + 1],
            flat[j + 2],
            flat[j + 3],
            flat[j + 4],
            flat[j + 5],
            flat[j + 6],
            flat[j + 7],
            flat[j + 8],
        )
