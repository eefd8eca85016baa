"""Compiled pass from flat design indices to normalised design matrices.

For each (design, pose) pair the design vector is decoded from its flat index
in the design grid (the grid is never materialised), the model's compiled
matrix function fills a small scratch matrix, and it is normalised with
``S_T`` and ``S_J`` (eq. 10, 29, 27) into a flat buffer, which the batch
singular-value kernels then read in one vectorised pass. The caller bounds
the buffer by evaluating designs in blocks.

The pass is generated per model and layout as a cached entry module (:mod:`isoscale.codegen`).
This module imports Numba; it is loaded only when an optimiser runs.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np
from numba import njit, prange, types
from numba.extending import overload

# entry_for and is_compiled are also named as _fused's: the evaluator reaches them here.
from ..codegen import EntryTemplate, entry_for
from ..codegen import is_compiled as is_compiled
from ..numerics.scaling import RELATION_CODES

PARALLEL, SERIAL, MASS, VELOCITY = (RELATION_CODES[k] for k in ("parallel", "serial", "mass", "velocity"))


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
    n, m, matrix_fn, options, design, pose, actuators, relation, task, task_inverse, raw, out, offset
):
    """Write the normalised matrix of one pair (n task and m joint coordinates) to ``out[offset:]``.

    PARALLEL and VELOCITY give n x m entries, SERIAL m x n, MASS n x n (m == n), row-major.
    ``n``, ``m`` and ``relation`` are constants in a generated entry (its ``layout``), so
    that, once inlined, every loop has a constant trip count and is unrolled, and the other
    relations' loop nests are dropped.
    Returns False (and writes zeros) where the model says the pair is invalid.
    """
    if not _call_matrix(matrix_fn, design, pose, options, raw):
        for e in range(n * m):
            out[offset + e] = 0.0
        return False
    # One loop nest per relation, so that no branch sits in the inner loops.
    if relation == PARALLEL:  # S_T^-1 J^T S_J
        for a in range(n):
            for b in range(m):
                total = 0.0
                for c in range(n):
                    total += task_inverse[a, c] * raw[b, c]
                out[offset + a * m + b] = total * actuators[b]
    elif relation == VELOCITY:  # S_T^-1 J S_J
        for a in range(n):
            for b in range(m):
                total = 0.0
                for c in range(n):
                    total += task_inverse[a, c] * raw[c, b]
                out[offset + a * m + b] = total * actuators[b]
    elif relation == SERIAL:  # S_J^-1 J^T S_T
        for a in range(m):
            for b in range(n):
                total = 0.0
                for c in range(n):
                    total += raw[c, a] * task[c, b]
                out[offset + a * n + b] = total / actuators[a]
    else:  # MASS: S_J^-1 D S_T
        for a in range(n):
            for b in range(n):
                total = 0.0
                for c in range(n):
                    total += raw[a, c] * task[c, b]
                out[offset + a * n + b] = total / actuators[a]
    return True


def _call_matrix(matrix_fn, design, pose, options, raw):
    """Compute a model's matrix with its compiled function (only inside compiled code)."""
    raise NotImplementedError  # compiled only, through the overload below


@overload(_call_matrix, inline="always")
def _call_matrix_overload(matrix_fn, design, pose, options, raw):
    # The kernel as a compile-time constant (a free variable), not a value passed along:
    # a direct call that LLVM inlines, as fast as naming the kernel in the source.
    kernel = matrix_fn.dispatcher if isinstance(matrix_fn, types.Dispatcher) else None

    def call(matrix_fn, design, pose, options, raw):
        return kernel(design, pose, options, raw)

    return call


class FusedProblem(NamedTuple):
    """What the fused pass reads of a design problem, as one typed record (see :func:`fused_problem`).

    Attributes
    ----------
    values, offsets, sizes : ndarray
        The design grid's axes, concatenated (see :func:`grid_arrays`).
    parameter_axis, parameter_value, actuator_axis, actuator_value : ndarray
        Where each model parameter and actuator size comes from: the axis, or
        the constant when the axis is -1 (see ``DesignProblem``).
    relation : int
        PARALLEL, SERIAL or MASS.
    task, task_inverse : ndarray, shape (k, k)
        ``S_T`` and its inverse.
    raw_shape : ndarray of int64, shape (2,)
        Shape of the model's own matrix.
    poses : ndarray, shape (n_workspace, n_pose)
        The workspace points.
    """

    values: np.ndarray
    offsets: np.ndarray
    sizes: np.ndarray
    parameter_axis: np.ndarray
    parameter_value: np.ndarray
    actuator_axis: np.ndarray
    actuator_value: np.ndarray
    relation: int
    task: np.ndarray
    task_inverse: np.ndarray
    raw_shape: np.ndarray
    poses: np.ndarray


def fused_problem(problem: Any) -> FusedProblem:
    """The :class:`FusedProblem` of a :class:`~isoscale.problem.DesignProblem`."""
    values, offsets, sizes = grid_arrays(problem.design_space)
    task = np.ascontiguousarray(problem.task_scaling)
    return FusedProblem(
        values,
        offsets,
        sizes,
        problem.parameter_axis,
        problem.parameter_value,
        problem.actuator_axis,
        problem.actuator_value,
        RELATION_CODES[problem.model.relation.value],
        task,
        np.ascontiguousarray(np.linalg.inv(task)),
        np.array(problem.model.matrix_shape, dtype=np.int64),
        np.ascontiguousarray(problem.poses),
    )


def _normalized_pairs(
    matrix_fn,
    layout,
    options,
    problem,
    design_indices,
    pose_indices,
    out,
    valid,
):
    """Normalised matrices (eq. 10, 29, 27) of every design of ``design_indices`` at every pose.

    Parameters
    ----------
    matrix_fn : compiled function
        The model's compiled matrix function (:meth:`isoscale.Model.compiled`).
    layout : tuple of int
        ``(n, m, relation)``: task and joint coordinates and the relation code (see
        :func:`fused_layout`). A generated entry binds it as a constant, so that the loops have
        constant trip counts (unrolled) and only the relation's own loop nest is compiled.
    options : ndarray, shape (n_options,)
        The model's encoded options.
    problem : FusedProblem
        The design grid, where parameters come from, the scalings and the poses.
    design_indices : ndarray of int64, shape (designs,)
        Flat indices into the design grid.
    pose_indices : ndarray of int64, shape (poses,)
        Rows of ``problem.poses``.
    out : ndarray, shape (designs * poses * n * m,)
        Row-major normalised matrices (n task, m joint coordinates), design-major
        then pose: the flat layout the batch singular-value kernels vectorise over.
    valid : ndarray of bool, shape (designs * poses,)
        False where the model says a pair is invalid (its matrix is zero).
    """
    values, offsets, sizes = problem.values, problem.offsets, problem.sizes
    parameter_axis, parameter_value = problem.parameter_axis, problem.parameter_value
    actuator_axis, actuator_value = problem.actuator_axis, problem.actuator_value
    task, task_inverse = problem.task, problem.task_inverse
    raw_shape, poses = problem.raw_shape, problem.poses
    n_designs, n_poses = design_indices.size, pose_indices.size
    n, m, relation = layout
    size = n * m
    n_chunks = min(n_designs, 256)
    for chunk in prange(n_chunks):
        point = np.empty(sizes.size)
        design = np.empty(parameter_axis.size)
        actuators = np.empty(m)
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
                valid[pair] = _normalize(
                    n,
                    m,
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
                    size * pair,
                )


def fused_layout(problem: FusedProblem) -> tuple[int, int, int]:
    """``(n, m, relation)`` of a :class:`FusedProblem`: task and joint coordinates, relation code."""
    return int(problem.task.shape[0]), int(problem.actuator_axis.size), int(problem.relation)


FUSED = EntryTemplate(
    _normalized_pairs, functions=("matrix_fn",), constants=("layout",), prefix="isoscale_fused"
)

# For a kernel that cannot be imported by name (defined in __main__ or inside a function):
# compiled in each process, since Numba cannot cache a function-typed argument.
normalized_pairs_uncached = FUSED.uncached


def kernel_for(
    matrix_fn: Callable[..., Any], layout: tuple[int, int, int], create: bool = True
) -> tuple[Callable[..., Any], bool]:
    """The fused pass for one model's compiled matrix function and ``layout`` (see
    :func:`fused_layout`), and whether it is cached on disk (:func:`~isoscale.codegen.entry_for`
    of :data:`FUSED`)."""
    return entry_for(FUSED, matrix_fn, constants=(layout,), create=create)


def grid_arrays(grid) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Concatenated axis values, their offsets and sizes, for :func:`_decode`."""
    sizes = np.array([len(axis) for axis in grid.axes], dtype=np.int64)
    offsets = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int64)
    values = np.concatenate([axis.values for axis in grid.axes]).astype(np.float64)
    return values, offsets, sizes
