"""The compiled pass of :func:`isoscale.certify_gii` for 3 x 3 normalised matrices.

Compiled for each model's pair of functions (its matrix and its pose enclosure) as a generated
entry point (:func:`isoscale.codegen.entry_for`), cached on disk for any model.
"""

import numpy as np
from numba import prange

from .codegen import EntryTemplate
from .numerics._cell_bounds import normalized_enclosure, point_extremes


def _pose_cells(
    matrix_fn,
    enclosure_fn,
    options, design, relation, task, task_inverse, actuators, lower, upper, slack, out,
):  # fmt: skip
    """Per cell k: ``out[k] = (low, high, centre sigma_min, centre sigma_max)``.

    ``matrix_fn`` and ``enclosure_fn`` are the model's :meth:`~isoscale.Model.compiled` kernel and
    :meth:`~isoscale.Model.compiled_enclosure` (globals of the generated entry).

    ``low``/``high`` bound sigma_min/sigma_max over the cell (Weyl, ``-inf``/``inf`` where the
    enclosure is unbounded); the centre values are the matrix's at the cell's centre pose (0 where
    it does not exist). The matrix is normalised (``relation``, ``S_T`` and its inverse, the
    diagonal ``actuators`` of ``S_J``) as cell culling normalises its enclosures.
    """
    for k in prange(lower.shape[0]):
        j_lo = np.empty((3, 3))
        j_hi = np.empty((3, 3))
        a_c = np.empty((3, 3))
        a_r = np.empty((3, 3))
        work = np.empty((3, 3))
        basis = np.empty((3, 3))
        values = np.empty(3)
        bounded = enclosure_fn(design, lower[k], upper[k], j_lo, j_hi)
        normalized_enclosure(relation, j_lo, j_hi, task, task_inverse, actuators, actuators, a_c, a_r)
        c_min, c_max = point_extremes(a_c, work, basis, values)
        # ||E||_2 <= || |E| ||_2 <= ||a_r||_2 for |E| <= a_r entrywise (Perron-Frobenius).
        r_max = point_extremes(a_r, work, basis, values)[1]
        radius = r_max + slack * (c_max + r_max)
        if bounded:
            out[k, 0], out[k, 1] = c_min - radius, c_max + radius
        else:
            out[k, 0], out[k, 1] = -np.inf, np.inf
        pose = 0.5 * (lower[k] + upper[k])
        if matrix_fn(design, pose, options, j_lo):
            normalized_enclosure(relation, j_lo, j_lo, task, task_inverse, actuators, actuators, a_c, a_r)
            out[k, 2], out[k, 3] = point_extremes(a_c, work, basis, values)
        else:
            out[k, 2], out[k, 3] = 0.0, 0.0


POSE_CELLS = EntryTemplate(_pose_cells, functions=("matrix_fn", "enclosure_fn"), prefix="isoscale_certify")
