"""Compiled pass from flat design indices to normalised design matrices.

For each (design, pose) pair the design vector is decoded from its flat index
in the design grid (the grid is never materialised), the model's compiled
matrix function fills a small scratch matrix, and it is normalised with
``S_T`` and ``S_J`` (eq. 10, 29, 27) into a flat buffer, which the batch
singular-value kernels then read in one vectorised pass. The caller bounds
the buffer by evaluating designs in blocks.

This module imports Numba; it is loaded only when an optimiser runs.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numba import njit, prange, types
from numba.extending import overload

from ..models import _kernels

PARALLEL, SERIAL, MASS = 0, 1, 2
RELATION_CODES = {"parallel": PARALLEL, "serial": SERIAL, "mass": MASS}


@njit(cache=True, inline="always")
def _decode(
    index,
    values,
    offsets,
    sizes,
    parameter_axis,
    parameter_value,
    actuator_axis,
    actuator_value,
    point,
    design,
    actuators,
):
    """Fill ``design`` and ``actuators`` for the design at flat ``index`` (C order)."""
    remainder = index
    for a in range(sizes.size - 1, -1, -1):
        position = remainder % sizes[a]
        remainder //= sizes[a]
        point[a] = values[offsets[a] + position]
    for k in range(design.size):
        axis = parameter_axis[k]
        design[k] = point[axis] if axis >= 0 else parameter_value[k]
    for k in range(actuators.size):
        axis = actuator_axis[k]
        actuators[k] = point[axis] if axis >= 0 else actuator_value[k]


@njit(cache=True, inline="always")
def _normalize(
    k, matrix_fn, options, design, pose, actuators, relation, task, task_inverse, raw, out, offset
):
    """Write the normalised k x k matrix of one pair to ``out[offset:offset + k * k]``.

    ``k`` is passed as a literal 2 or 3 so that, once inlined, every loop has a
    constant trip count and is unrolled. Returns False (and writes zeros) where
    the model says the pair is invalid.
    """
    if not _call_matrix(matrix_fn, design, pose, options, raw):
        for e in range(k * k):
            out[offset + e] = 0.0
        return False
    # One loop nest per relation, so that no branch sits in the inner loops.
    if relation == PARALLEL:  # S_T^-1 J^T S_J
        for a in range(k):
            for b in range(k):
                total = 0.0
                for c in range(k):
                    total += task_inverse[a, c] * raw[b, c]
                out[offset + a * k + b] = total * actuators[b]
    elif relation == SERIAL:  # S_J^-1 J^T S_T
        for a in range(k):
            for b in range(k):
                total = 0.0
                for c in range(k):
                    total += raw[c, a] * task[c, b]
                out[offset + a * k + b] = total / actuators[a]
    else:  # MASS: S_J^-1 D S_T
        for a in range(k):
            for b in range(k):
                total = 0.0
                for c in range(k):
                    total += raw[a, c] * task[c, b]
                out[offset + a * k + b] = total / actuators[a]
    return True


def _call_matrix(matrix_fn, design, pose, options, raw):
    """Compute a model's matrix: ``matrix_fn`` is a built-in model's code or a compiled function."""
    raise NotImplementedError  # compiled only, through the overload below


@overload(_call_matrix, inline="always")
def _call_matrix_overload(matrix_fn, design, pose, options, raw):
    if isinstance(matrix_fn, types.Integer):
        # Built-in models by code: no function-typed argument, so the kernel caches
        # to disk safely (Numba cannot re-save cache entries keyed by a function type).
        def builtin(matrix_fn, design, pose, options, raw):
            if matrix_fn == 0:
                return _kernels.planar_3rpr(design, pose, options, raw)
            if matrix_fn == 1:
                return _kernels.planar_rrr(design, pose, options, raw)
            if matrix_fn == 2:
                return _kernels.planar_rpr(design, pose, options, raw)
            return _kernels.planar_rr_mass(design, pose, options, raw)

        return builtin

    def call(matrix_fn, design, pose, options, raw):
        return matrix_fn(design, pose, options, raw)

    return call


#: Built-in compiled model functions by code (see _call_matrix).
BUILTIN_CODES: dict[Callable[..., Any], int] = {
    _kernels.planar_3rpr: 0,
    _kernels.planar_rrr: 1,
    _kernels.planar_rpr: 2,
    _kernels.planar_rr_mass: 3,
}


def _normalized_pairs(
    matrix_fn,
    options,
    design_indices,
    pose_indices,
    poses,
    values,
    offsets,
    sizes,
    parameter_axis,
    parameter_value,
    actuator_axis,
    actuator_value,
    relation,
    task,
    task_inverse,
    raw_shape,
    out,
    valid,
):
    """Normalised matrices (eq. 10, 29, 27) of every design of ``design_indices`` at every pose.

    Parameters
    ----------
    matrix_fn : int or compiled function
        A built-in model's code (see ``BUILTIN_CODES``) or a model's compiled matrix function.
    options : ndarray, shape (n_options,)
        The model's encoded options.
    design_indices : ndarray of int64, shape (designs,)
        Flat indices into the design grid.
    pose_indices : ndarray of int64, shape (poses,)
        Rows of ``poses``.
    poses : ndarray, shape (n_workspace, n_pose)
    values, offsets, sizes : ndarray
        The design grid's axes (see :func:`grid_arrays`).
    parameter_axis, parameter_value, actuator_axis, actuator_value : ndarray
        Where each model parameter and actuator size comes from: the axis, or
        the constant when the axis is -1 (see ``DesignProblem``).
    relation : int
        PARALLEL, SERIAL or MASS.
    task, task_inverse : ndarray, shape (k, k)
        ``S_T`` and its inverse.
    raw_shape : ndarray of int64, shape (2,)
        Shape of the model's own matrix.
    out : ndarray, shape (designs * poses * k * k,)
        Row-major k x k matrices (k = 2 or 3: square problems only), design-major
        then pose: the flat layout the batch singular-value kernels vectorise over.
    valid : ndarray of bool, shape (designs * poses,)
        False where the model says a pair is invalid (its matrix is zero).
    """
    n_designs, n_poses = design_indices.size, pose_indices.size
    k = task.shape[0]  # the caller ensures k x k with k = 2 or 3
    n_chunks = min(n_designs, 256)
    for chunk in prange(n_chunks):
        point = np.empty(sizes.size)
        design = np.empty(parameter_axis.size)
        actuators = np.empty(k)
        raw = np.empty((raw_shape[0], raw_shape[1]))
        for i in range(chunk * n_designs // n_chunks, (chunk + 1) * n_designs // n_chunks):
            _decode(
                design_indices[i],
                values,
                offsets,
                sizes,
                parameter_axis,
                parameter_value,
                actuator_axis,
                actuator_value,
                point,
                design,
                actuators,
            )
            for j in range(n_poses):
                pair = i * n_poses + j
                pose = poses[pose_indices[j]]
                if k == 3:
                    valid[pair] = _normalize(
                        3,
                        matrix_fn,
                        options,
                        design,
                        pose,
                        actuators,
                        relation,
                        task,
                        task_inverse,
                        raw,
                        out,
                        9 * pair,
                    )
                else:
                    valid[pair] = _normalize(
                        2,
                        matrix_fn,
                        options,
                        design,
                        pose,
                        actuators,
                        relation,
                        task,
                        task_inverse,
                        raw,
                        out,
                        4 * pair,
                    )


# One body, two dispatchers: built-in models (an integer code) from the disk cache, a
# user's own compiled function (a function-typed argument) compiled in each process.
normalized_pairs = njit(cache=True, parallel=True)(_normalized_pairs)
normalized_pairs_uncached = njit(parallel=True)(_normalized_pairs)


def grid_arrays(grid) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Concatenated axis values, their offsets and sizes, for :func:`_decode`."""
    sizes = np.array([len(axis) for axis in grid.axes], dtype=np.int64)
    offsets = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int64)
    values = np.concatenate([axis.values for axis in grid.axes]).astype(np.float64)
    return values, offsets, sizes
