"""The compiled pass of :func:`isoscale.certify_gii` for 3 x 3 normalised matrices."""

import numpy as np
from numba import njit, prange

from .models import _enclosures, _kernels
from .numerics._svd_kernels import extremes_3x3

_EPS = np.finfo(np.float64).eps


@njit(cache=True, inline="always")
def _product(a, b, c):
    """``a @ b @ c`` of 3 x 3 arrays, by hand (Numba's ``@`` needs SciPy's BLAS)."""
    ab = np.zeros((3, 3))
    out = np.zeros((3, 3))
    for i in range(3):
        for j in range(3):
            for k in range(3):
                ab[i, j] += a[i, k] * b[k, j]
    for i in range(3):
        for j in range(3):
            for k in range(3):
                out[i, j] += ab[i, k] * c[k, j]
    return out


@njit(cache=True, parallel=True)
def planar_3rpr_cells(options, design, left, right, transpose, lower, upper, slack, out):
    """Per cell k of the 3-RPR: ``out[k] = (low, high, centre sigma_min, centre sigma_max)``.

    (Numba caches no function that takes another as an argument: each model with a compiled
    pass gets its own, naming its enclosure and kernel.)

    ``low``/``high`` bound sigma_min/sigma_max over the cell (Weyl, ``-inf``/``inf`` where the
    enclosure is unbounded); the centre values are the matrix's at the cell's centre pose (0 where
    it does not exist). The normalised matrix is ``left @ op(J) @ right`` (op: transpose or not).
    """
    abs_left, abs_right = np.abs(left), np.abs(right)
    for k in prange(lower.shape[0]):
        j_lo = np.empty((3, 3))
        j_hi = np.empty((3, 3))
        j_c = np.empty((3, 3))
        j_r = np.empty((3, 3))
        bounded = _enclosures.planar_3rpr(design, lower[k], upper[k], j_lo, j_hi)
        for i in range(3):
            for j in range(3):
                a, b = (j, i) if transpose else (i, j)
                centre = 0.5 * (j_lo[a, b] + j_hi[a, b])
                j_c[i, j] = centre
                j_r[i, j] = max(
                    np.nextafter(j_hi[a, b] - centre, np.inf), np.nextafter(centre - j_lo[a, b], np.inf)
                )
        a_c = _product(left, j_c, right)
        a_r = _product(abs_left, j_r, abs_right) + 10 * _EPS * _product(abs_left, np.abs(j_c), abs_right)
        c_min, c_max = extremes_3x3(
            a_c[0, 0], a_c[0, 1], a_c[0, 2], a_c[1, 0], a_c[1, 1], a_c[1, 2], a_c[2, 0], a_c[2, 1], a_c[2, 2]
        )
        _, r_max = extremes_3x3(
            a_r[0, 0], a_r[0, 1], a_r[0, 2], a_r[1, 0], a_r[1, 1], a_r[1, 2], a_r[2, 0], a_r[2, 1], a_r[2, 2]
        )
        radius = r_max + slack * (c_max + r_max)
        if bounded:
            out[k, 0], out[k, 1] = c_min - radius, c_max + radius
        else:
            out[k, 0], out[k, 1] = -np.inf, np.inf
        pose = 0.5 * (lower[k] + upper[k])
        matrix = np.zeros((3, 3))
        if _kernels.planar_3rpr(design, pose, options, matrix):
            op = matrix.T.copy() if transpose else matrix
            a = _product(left, op, right)
            p_min, p_max = extremes_3x3(
                a[0, 0], a[0, 1], a[0, 2], a[1, 0], a[1, 1], a[1, 2], a[2, 0], a[2, 1], a[2, 2]
            )
            out[k, 2], out[k, 3] = p_min, p_max
        else:
            out[k, 2], out[k, 3] = 0.0, 0.0


#: The compiled cell pass of each compiled enclosure.
CELL_PASSES: dict = {_enclosures.planar_3rpr: planar_3rpr_cells}
