"""The compiled pass of :func:`isoscale.certify_gii` for 3 x 3 normalised matrices.

Compiled for each model's pair of functions (its matrix and its pose enclosure) as a generated
entry point (:func:`isoscale.optimizers._fused.entry_for`), cached on disk for any model.
"""

import numpy as np
from numba import njit, prange

from .numerics._svd_kernels import extremes_3x3
from .optimizers._fused import EntryTemplate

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


def _pose_cells(
    matrix_fn,
    enclosure_fn,
    options, design, left, right, transpose, lower, upper, slack, out,
):  # fmt: skip
    """Per cell k: ``out[k] = (low, high, centre sigma_min, centre sigma_max)``.

    ``matrix_fn`` and ``enclosure_fn`` are the model's :meth:`~isoscale.Model.compiled` kernel and
    :meth:`~isoscale.Model.compiled_enclosure` (globals of the generated entry).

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
        bounded = enclosure_fn(design, lower[k], upper[k], j_lo, j_hi)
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
        if matrix_fn(design, pose, options, matrix):
            op = matrix.T.copy() if transpose else matrix
            a = _product(left, op, right)
            p_min, p_max = extremes_3x3(
                a[0, 0], a[0, 1], a[0, 2], a[1, 0], a[1, 1], a[1, 2], a[2, 0], a[2, 1], a[2, 2]
            )
            out[k, 2], out[k, 3] = p_min, p_max
        else:
            out[k, 2], out[k, 3] = 0.0, 0.0


POSE_CELLS = EntryTemplate(
    _pose_cells,
    ("matrix_fn", "enclosure_fn"),
    "from isoscale._certification_kernels import _EPS, _product\n"
    "from isoscale.numerics._svd_kernels import extremes_3x3",
    "isoscale_certify",
    njit(parallel=True)(_pose_cells),
)
