"""Certified bounds on the extreme singular values of a normalised matrix over an interval matrix.

Used by cell culling (:mod:`isoscale.optimizers.cells`): with ``A_c`` and ``A_r`` the centre and
radius of an entrywise enclosure of the normalised matrix and ``v``, ``w`` the right singular
vectors of ``A_c`` for its least and greatest singular values, every matrix ``A`` of the
enclosure has

    sigma_min(A) <= ||A v|| <= || |A_c v| + A_r |v| ||,
    sigma_max(A) >= ||A w|| >= || max(|A_c w| - A_r |w|, 0) ||

(the bounds hold for any unit vectors; the singular vectors make them tight). Each computed
bound is widened for its own rounding. This module imports Numba.
"""

import math

import numpy as np
from numba import njit

from ._svd_kernels import extremes_2x2, extremes_3x3
from .scaling import RELATION_CODES

_EPS = np.finfo(np.float64).eps
# Relative widening of each computed bound for the rounding of the products and norms.
_ROUNDING = 1e-12
PARALLEL, SERIAL, MASS, VELOCITY = (RELATION_CODES[k] for k in ("parallel", "serial", "mass", "velocity"))


@njit(cache=True)
def normalized_enclosure(relation, j_lo, j_hi, task, task_inverse, f_lo, f_hi, a_c, a_r):
    """Centre ``a_c`` and radius ``a_r`` enclosing the normalised matrix (shape of ``a_c``).

    ``[j_lo, j_hi]`` encloses the model's matrix, ``[f_lo, f_hi]`` (positive) the actuator
    maxima (the diagonal of ``S_J``). PARALLEL ``S_T^-1 J^T S_J``, VELOCITY ``S_T^-1 J S_J``,
    SERIAL ``S_J^-1 J^T S_T``, MASS ``S_J^-1 D S_T`` (eq. 10, 29, 27).
    """
    n = task.shape[0]
    for a in range(a_c.shape[0]):
        for b in range(a_c.shape[1]):
            centre, radius, size = 0.0, 0.0, 0.0
            for c in range(n):
                if relation == PARALLEL:
                    factor, lo, hi = task_inverse[a, c], j_lo[b, c], j_hi[b, c]
                elif relation == VELOCITY:
                    factor, lo, hi = task_inverse[a, c], j_lo[c, b], j_hi[c, b]
                elif relation == SERIAL:
                    factor, lo, hi = task[c, b], j_lo[c, a], j_hi[c, a]
                else:
                    factor, lo, hi = task[c, b], j_lo[a, c], j_hi[a, c]
                mid = 0.5 * (lo + hi)
                centre += factor * mid
                radius += abs(factor) * max(hi - mid, mid - lo)
                size += abs(factor * mid)
            # The actuator side: column b scaled by f_b, or row a divided by f_a.
            if relation in (PARALLEL, VELOCITY):
                s0, s1 = f_lo[b], f_hi[b]
            else:
                s0, s1 = 1.0 / f_hi[a], 1.0 / f_lo[a]
            s_mid, s_rad = 0.5 * (s0 + s1), 0.5 * (s1 - s0)
            a_c[a, b] = centre * s_mid
            a_r[a, b] = (abs(centre) * s_rad + radius * s1 + 8 * n * _EPS * (size + abs(centre)) * s1) * (
                1.0 + _ROUNDING
            )


@njit(cache=True, inline="always")
def _eigenvector(s, value, out):
    """A unit eigenvector of the symmetric 3 x 3 ``s`` for its eigenvalue ``value``, into ``out``.

    The largest cross product of two rows of ``s - value I``; any unit vector where that
    vanishes (a repeated eigenvalue): the bounds hold for every unit vector.
    """
    best = -1.0
    for i, j in ((0, 1), (0, 2), (1, 2)):
        # Rows i and j of s - value I.
        m_i0, m_i1, m_i2 = s[i, 0], s[i, 1], s[i, 2]
        m_j0, m_j1, m_j2 = s[j, 0], s[j, 1], s[j, 2]
        if i == 0:
            m_i0 -= value
        else:
            m_i1 -= value
        if j == 1:
            m_j1 -= value
        else:
            m_j2 -= value
        x = m_i1 * m_j2 - m_i2 * m_j1
        y = m_i2 * m_j0 - m_i0 * m_j2
        z = m_i0 * m_j1 - m_i1 * m_j0
        norm = x * x + y * y + z * z
        if norm > best:
            best = norm
            out[0], out[1], out[2] = x, y, z
    # A tiny (subnormal) or overflowing norm would not make a unit vector: take e_1.
    if not (1e-290 < best < np.inf):
        out[0], out[1], out[2] = 1.0, 0.0, 0.0
        return
    scale = 1.0 / math.sqrt(best)
    for i in range(3):
        out[i] *= scale


@njit(cache=True)
def vector_bounds(a_c, a_r, gram, v, w):
    """``(upper bound of sigma_min, lower bound of sigma_max)`` over ``[a_c - a_r, a_c + a_r]``.

    ``gram`` (3 x 3), ``v``, ``w`` (length 3) are scratch: ``a_c^T a_c`` and the singular
    vectors of ``a_c``.
    """
    c_min, c_max = extremes_3x3(
        a_c[0, 0], a_c[0, 1], a_c[0, 2], a_c[1, 0], a_c[1, 1], a_c[1, 2], a_c[2, 0], a_c[2, 1], a_c[2, 2]
    )
    if not (c_max > 0.0 and math.isfinite(c_max)):
        return np.inf, 0.0
    for i in range(3):
        for j in range(3):
            total = 0.0
            for k in range(3):
                total += a_c[k, i] * a_c[k, j]
            gram[i, j] = total
    _eigenvector(gram, c_min * c_min, v)
    _eigenvector(gram, c_max * c_max, w)
    upper, lower = 0.0, 0.0
    for i in range(3):
        av, rv, sv, aw, rw, sw = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
        for j in range(3):
            av += a_c[i, j] * v[j]
            rv += a_r[i, j] * abs(v[j])
            sv += abs(a_c[i, j] * v[j])
            aw += a_c[i, j] * w[j]
            rw += a_r[i, j] * abs(w[j])
            sw += abs(a_c[i, j] * w[j])
        high = abs(av) + rv + 4 * _EPS * sv
        low = max(abs(aw) - rw - 4 * _EPS * sw, 0.0)
        upper += high * high
        lower += low * low
    return math.sqrt(upper) * (1.0 + _ROUNDING), math.sqrt(lower) * (1.0 - _ROUNDING)


@njit(cache=True)
def _orthogonalize(work, basis, values, sweeps):
    """One-sided Jacobi (Hestenes) on the tall ``work`` (p x q, p >= q), in place.

    Rotates its columns until they are orthogonal (at most ``sweeps`` sweeps); ``basis`` (q x q)
    receives the rotations (the right singular vectors), ``values`` the column norms (the
    singular values, once converged).
    """
    p, q = work.shape
    for i in range(q):
        for j in range(q):
            basis[i, j] = 1.0 if i == j else 0.0
    for _ in range(sweeps):
        rotated = False
        for i in range(q - 1):
            for j in range(i + 1, q):
                alpha, beta, gamma = 0.0, 0.0, 0.0
                for k in range(p):
                    alpha += work[k, i] * work[k, i]
                    beta += work[k, j] * work[k, j]
                    gamma += work[k, i] * work[k, j]
                if abs(gamma) <= 1e-15 * math.sqrt(alpha * beta) or gamma == 0.0:
                    continue
                rotated = True
                zeta = (beta - alpha) / (2.0 * gamma)
                t = math.copysign(1.0, zeta) / (abs(zeta) + math.sqrt(1.0 + zeta * zeta))
                c = 1.0 / math.sqrt(1.0 + t * t)
                s = c * t
                for k in range(p):
                    x, y = work[k, i], work[k, j]
                    work[k, i], work[k, j] = c * x - s * y, s * x + c * y
                for k in range(q):
                    x, y = basis[k, i], basis[k, j]
                    basis[k, i], basis[k, j] = c * x - s * y, s * x + c * y
        if not rotated:
            break
    for j in range(q):
        total = 0.0
        for k in range(p):
            total += work[k, j] * work[k, j]
        values[j] = math.sqrt(total)


@njit(cache=True, inline="always")
def _entry(a, i, j, tall):
    """``a[i, j]``, or ``a[j, i]`` when ``a`` is wide (the tall transpose is worked on)."""
    return a[i, j] if tall else a[j, i]


@njit(cache=True, inline="always")
def _singular_basis(a, work, basis, values, sweeps):
    """:func:`_orthogonalize` a copy of ``a`` (its tall transpose if it is wide) in ``work``."""
    tall = a.shape[0] >= a.shape[1]
    for i in range(work.shape[0]):
        for j in range(work.shape[1]):
            work[i, j] = _entry(a, i, j, tall)
    # An int64, not the callers' literal 2 or 40: one compiled _orthogonalize, not one per literal.
    _orthogonalize(work, basis, values, np.int64(sweeps))


@njit(cache=True)
def vector_bounds_any(a_c, a_r, work, basis, values):
    """:func:`vector_bounds` for any small shape: the ``min(rows, cols)``-th singular value.

    A wide matrix is bounded through its (tall) transpose, which has the same singular values.
    ``work`` (p x q, ``p = max(rows, cols)``), ``basis`` (q x q), ``values`` (q) are scratch.
    """
    rows, cols = a_c.shape
    tall = rows >= cols
    p, q = work.shape
    # Any orthonormal basis gives valid bounds: a few sweeps make them tight enough.
    _singular_basis(a_c, work, basis, values, 2)
    k_min, k_max = 0, 0
    for k in range(q):
        if values[k] < values[k_min]:
            k_min = k
        if values[k] > values[k_max]:
            k_max = k
    if not (values[k_max] > 0.0 and math.isfinite(values[k_max])):
        return np.inf, 0.0
    upper, lower = 0.0, 0.0
    for i in range(p):
        av, rv, sv, aw, rw, sw = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
        for j in range(q):
            centre, radius = _entry(a_c, i, j, tall), _entry(a_r, i, j, tall)
            v, w = basis[j, k_min], basis[j, k_max]
            av += centre * v
            rv += radius * abs(v)
            sv += abs(centre * v)
            aw += centre * w
            rw += radius * abs(w)
            sw += abs(centre * w)
        # (the basis is orthonormal to rounding: q eps covers its norm)
        high = abs(av) + rv + 4 * q * _EPS * sv
        low = max(abs(aw) - rw - 4 * q * _EPS * sw, 0.0)
        upper += high * high
        lower += low * low
    return math.sqrt(upper) * (1.0 + _ROUNDING), math.sqrt(lower) * (1.0 - _ROUNDING)


@njit(cache=True)
def point_extremes(a, work, basis, values):
    """``(sigma_min, sigma_max)`` of the small matrix ``a`` (sigma_min the ``min(rows, cols)``-th);
    ``work``, ``basis``, ``values`` as for :func:`vector_bounds_any`."""
    rows, cols = a.shape
    if rows == 3 and cols == 3:
        return extremes_3x3(a[0, 0], a[0, 1], a[0, 2], a[1, 0], a[1, 1], a[1, 2], a[2, 0], a[2, 1], a[2, 2])
    if rows == 2 and cols == 2:
        return extremes_2x2(a[0, 0], a[0, 1], a[1, 0], a[1, 1])
    _singular_basis(a, work, basis, values, 40)
    return values.min(), values.max()
