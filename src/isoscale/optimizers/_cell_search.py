"""The compiled search of cell culling (see :mod:`.cells`): boxes of designs pruned by certified bounds.

A cell is a box of the design grid (per axis an inclusive range of value indices). At a pose p
the model's design enclosure bounds its matrix entrywise over every design of the cell; with
``A_c`` and ``A_r`` the centre and radius of the normalised matrix and ``v``, ``w`` the right
singular vectors of ``A_c`` for its least and greatest singular values, every design of the cell has

    sigma_min(A) <= ||A v|| <= || |A_c v| + A_r |v| ||,
    sigma_max(A) >= ||A w|| >= || max(|A_c w| - A_r |w|, 0) ||.

(:mod:`isoscale.numerics._cell_bounds`). With ``u_p`` and ``l_p`` those bounds at pose p, every
design of the cell has (the ``mode`` of the search):

- GII (0): at most ``min_p u_p / max_p l_p`` (eq. 6-8; the two extremes may come from
  different poses);
- worst_isotropy (1), the least local ``sigma_min / sigma_max``: at most ``u_p / l_p`` at every
  pose p (a per-pose ratio: u and l of different poses bound nothing);
- capability (2): at most ``u_p`` where the matrix maps actuators to task (PARALLEL, VELOCITY,
  at least as many actuators as task coordinates: ``sigma_n`` is the least, the min(r, c)-th,
  singular value), ``1 / l_p`` where it maps task to actuators (SERIAL, MASS: ``1 / sigma_1``),
  and 0 with fewer actuators than task coordinates (``capability_kind`` 0, 1, 2).

A cell is pruned when the objective's bound is below the incumbent's value, or when the bound of
an index with a ``>=`` requirement (GII, worst_isotropy, capability) is below its threshold.
One-design cells are evaluated at points, with the same tests on their exact extremes. A cell
where no design has a matrix at some pose (the enclosure's status -1: none reaches it) is pruned
as each of its designs would be culled, whenever the incumbent is positive.

The search is compiled for each model's pair of functions (its matrix and its design enclosure)
as a generated entry point (:func:`isoscale.codegen.entry_for`), so that it is cached on disk for
any model, built in or a user's. This module imports Numba; it is loaded only when cell culling
runs.
"""

import numpy as np
from numba import njit, prange

from ..codegen import EntryTemplate
from ..numerics._cell_bounds import normalized_enclosure, point_extremes, vector_bounds, vector_bounds_any


@njit(cache=True, inline="always")
def _ranges(lo, hi, values, offsets, source_axis, constant, out_lo, out_hi):
    """Each entry's range over the cell ``[lo, hi]`` (value indices): its axis's values there, or
    its constant where ``source_axis`` is -1 (see ``DesignProblem``)."""
    for k in range(out_lo.size):
        axis = source_axis[k]
        if axis >= 0:
            out_lo[k], out_hi[k] = values[offsets[axis] + lo[axis]], values[offsets[axis] + hi[axis]]
        else:
            out_lo[k] = out_hi[k] = constant[k]


@njit(cache=True, inline="always")
def _capability_below(kind, s_min, s_max, threshold):
    """Whether the capability bound from ``s_min`` (an upper bound of the least singular value)
    or ``s_max`` (a lower bound of the greatest) is below ``threshold``: ``s_min``, ``1 / s_max``
    or 0 for ``kind`` 0, 1, 2 (no division: ``s_max`` may be 0)."""
    if kind == 0:
        return s_min < threshold
    if kind == 1:
        return threshold * s_max > 1.0
    return threshold > 0.0


@njit(cache=True, inline="always")
def _capability_bound(kind, s_min, s_max):
    """The capability bound :func:`_capability_below` compares (inf for ``1 / 0``)."""
    if kind == 0:
        return s_min
    if kind == 1:
        return 1.0 / s_max if s_max > 0.0 else np.inf
    return 0.0


@njit(cache=True, inline="always")
def _ratio(a, b):
    """``a / b``, inf for ``b == 0`` (a bound that prunes nothing)."""
    return a / b if b > 0.0 else np.inf


@njit(cache=True, inline="always")
def _pruning_bound(mode, kind, threshold, required, upper, lower, u, l):
    """The bound that prunes a cell (or culls a design) at this pose, -1 if none does.

    ``upper``, ``lower``: the least upper bound of sigma_min and the greatest lower bound of
    sigma_max over the poses tried (the GII's); ``u``, ``l``: this pose's. The objective
    (``mode``) against ``threshold``, then each index's ``>=`` requirement
    (``required[0..2]``: GII, worst_isotropy, capability; -inf where there is none).
    """
    if mode == 0:
        if upper < threshold * lower:
            return _ratio(upper, lower)
    elif mode == 1:
        if u < threshold * l:
            return _ratio(u, l)
    elif _capability_below(kind, u, l, threshold):
        return _capability_bound(kind, u, l)
    if upper < required[0] * lower:
        return _ratio(upper, lower)
    if u < required[1] * l:
        return _ratio(u, l)
    if _capability_below(kind, u, l, required[2]):
        return _capability_bound(kind, u, l)
    return -1.0


@njit(cache=True, inline="always")
def _next_pose(j, parent_min, parent_max, order, tried, n_tried):
    """The next pose to try from position ``j`` (-2, -1: the parent's two extreme poses, then
    the pose list), skipping those in ``tried[:n_tried]``: ``(pose, next j)``, pose -1 at the end."""
    while j < order.size:
        pose = parent_min if j == -2 else (parent_max if j == -1 else order[j])
        j += 1
        if pose < 0:
            continue
        seen = False
        for t in range(n_tried):
            if tried[t] == pose:
                seen = True
        if not seen:
            return pose, j
    return -1, j


def _cell_search(
    matrix_fn,
    enclosure_fn,
    options, values, offsets, sizes, parameter_axis, parameter_value, actuator_axis, actuator_value,
    relation, task, task_inverse, raw_shape, shape, poses, pose_order, weights, mode, capability_kind,
    threshold, required, cell_poses, leaf_poses,
    evaluate_leaves, roots_lo, roots_hi, survivors, counts, tallies, trace,
):  # fmt: skip
    """Depth-first cell culling of each root cell (run with a parallel chunk size of 1, so
    that the threads take the roots one by one).

    Parameters
    ----------
    matrix_fn, enclosure_fn : compiled functions
        The model's matrix (:meth:`~isoscale.Model.compiled`) and design enclosure
        (:meth:`~isoscale.Model.design_enclosure`); bound as globals in the generated entry.
    mode : int
        The objective bounded: 0 the GII, 1 worst_isotropy, 2 capability (see the module).
    capability_kind : int
        The capability's bound: 0 ``u`` (actuators to task), 1 ``1 / l`` (task to actuators),
        2 zero (fewer actuators than task coordinates).
    threshold : float
        A cell or design is pruned when its bound of the objective is below it (the
        incumbent's value, lowered by a margin for the evaluators' rounding).
    required : ndarray, shape (3,)
        The thresholds of ``>=`` requirements on the GII, worst_isotropy and capability
        (lowered by their tolerance and the margin; -inf: none): a cell or design whose bound of
        one is below it is pruned too.
    pose_order : ndarray of int64, shape (n_poses,)
        The first poses to try (each task keeps its own copy, moving a pose that prunes a
        cell to the front).
    weights : ndarray, shape (n_axes,)
        A cell is halved along the axis of greatest ``weight x value extent``.
    cell_poses, leaf_poses : int
        Poses tried per cell beyond its parent's two extreme poses (a root has none: it tries
        ``cell_poses + 2`` of the list) and per one-design cell (point evaluations, the parent's
        extreme poses first, stopping at the first that culls it); a design none of them culls
        is a survivor.
    raw_shape, shape : ndarray of int64, shape (2,)
        The model's matrix and the normalised matrix.
    evaluate_leaves : bool
        Evaluate one-design cells at points (False when constraints must be checked first:
        every leaf is a survivor).
    roots_lo, roots_hi : ndarray of int64, shape (k, n_axes)
    survivors : ndarray of int64, shape (k, capacity)
        Flat indices of the survivors of each root; ``counts[r]`` of them, -1 if they overflowed.
    tallies : ndarray of int64, shape (k, 4)
        Per root: interval evaluations (cell x pose), point evaluations, cells visited, cells
        pruned.
    trace : ndarray, shape (k, capacity, 2 n_axes + 1)
        The first pruned cells of each root, ``(lo..., hi..., bound)``, for tests (capacity 0:
        none); the bound is the one that pruned the cell (the objective's, else a requirement's).
    """
    n_axes = sizes.size
    capacity = survivors.shape[1]
    depth = 4 * 64
    for root in prange(roots_lo.shape[0]):
        order = pose_order.copy()
        st_lo = np.empty((depth, n_axes), dtype=np.int64)
        st_hi = np.empty((depth, n_axes), dtype=np.int64)
        st_min = np.empty(depth, dtype=np.int64)
        st_max = np.empty(depth, dtype=np.int64)
        d_lo = np.empty(parameter_axis.size)
        d_hi = np.empty(parameter_axis.size)
        f_lo = np.empty(actuator_axis.size)
        f_hi = np.empty(actuator_axis.size)
        j_lo = np.empty((raw_shape[0], raw_shape[1]))
        j_hi = np.empty((raw_shape[0], raw_shape[1]))
        a_c = np.empty((shape[0], shape[1]))
        a_r = np.empty((shape[0], shape[1]))
        square3 = shape[0] == 3 and shape[1] == 3
        gram = np.empty((3, 3))
        v = np.empty(3)
        w = np.empty(3)
        work = np.empty((max(shape[0], shape[1]), min(shape[0], shape[1])))
        basis = np.empty((work.shape[1], work.shape[1]))
        values_scratch = np.empty(work.shape[1])
        lo = np.empty(n_axes, dtype=np.int64)
        hi = np.empty(n_axes, dtype=np.int64)
        tried = np.empty(max(cell_poses + 2, leaf_poses), dtype=np.int64)
        # The pose is copied, not sliced: a view of the shared array would count references
        # atomically, which the threads contend for.
        point = np.empty(poses.shape[1])
        top = 0
        for a in range(n_axes):
            st_lo[0, a], st_hi[0, a] = roots_lo[root, a], roots_hi[root, a]
        st_min[0] = -1
        st_max[0] = -1
        count, intervals, points, cells, pruned_cells = 0, 0, 0, 0, 0
        while top >= 0:
            for a in range(n_axes):
                lo[a], hi[a] = st_lo[top, a], st_hi[top, a]
            parent_min, parent_max = st_min[top], st_max[top]
            top -= 1
            cells += 1
            _ranges(lo, hi, values, offsets, parameter_axis, parameter_value, d_lo, d_hi)
            _ranges(lo, hi, values, offsets, actuator_axis, actuator_value, f_lo, f_hi)
            leaf = True
            for a in range(n_axes):
                if hi[a] > lo[a]:
                    leaf = False
            if leaf:
                culled = False
                if evaluate_leaves:
                    # The parent's extreme poses first (likeliest to cull), then the list.
                    s_min, s_max = np.inf, 0.0
                    n_tried, j = 0, -2
                    while n_tried < leaf_poses:
                        pose, j = _next_pose(j, parent_min, parent_max, order, tried, n_tried)
                        if pose < 0:
                            break
                        tried[n_tried] = pose
                        n_tried += 1
                        points += 1
                        for k in range(point.size):
                            point[k] = poses[pose, k]
                        if not matrix_fn(d_lo, point, options, j_lo):
                            culled = threshold > 0.0
                            break
                        normalized_enclosure(relation, j_lo, j_lo, task, task_inverse, f_lo, f_lo, a_c, a_r)
                        p_min, p_max = point_extremes(a_c, work, basis, values_scratch)
                        s_min, s_max = min(s_min, p_min), max(s_max, p_max)
                        if (
                            _pruning_bound(
                                mode, capability_kind, threshold, required, s_min, s_max, p_min, p_max
                            )
                            >= 0.0
                        ):
                            culled = True
                            break
                if not culled:
                    if count < capacity:
                        flat = 0
                        for a in range(n_axes):
                            flat = flat * sizes[a] + lo[a]
                        survivors[root, count] = flat
                    count += 1
                continue
            # The parent's extreme poses first, then the task's pose list.
            upper, lower, bound = np.inf, 0.0, -1.0
            best_min, best_max = parent_min, parent_max
            n_tried, j, pruned = 0, -2, False
            while n_tried < cell_poses + 2:
                pose, j = _next_pose(j, parent_min, parent_max, order, tried, n_tried)
                if pose < 0:
                    break
                tried[n_tried] = pose
                n_tried += 1
                intervals += 1
                for k in range(point.size):
                    point[k] = poses[pose, k]
                status = enclosure_fn(d_lo, d_hi, point, options, j_lo, j_hi)
                if status < 0:
                    # No design of the cell has a matrix at this pose: each is culled as a leaf is.
                    bound = 0.0 if threshold > 0.0 else -1.0
                elif not status:
                    continue
                else:
                    normalized_enclosure(relation, j_lo, j_hi, task, task_inverse, f_lo, f_hi, a_c, a_r)
                    if square3:
                        u, l = vector_bounds(a_c, a_r, gram, v, w)
                    else:
                        u, l = vector_bounds_any(a_c, a_r, work, basis, values_scratch)
                    if u < upper:
                        upper, best_min = u, pose
                    if l > lower:
                        lower, best_max = l, pose
                    bound = _pruning_bound(mode, capability_kind, threshold, required, upper, lower, u, l)
                if bound >= 0.0:
                    pruned = True
                    if j > 0:  # a pose of the list: to its front
                        position = j - 1
                        for t in range(position, 0, -1):
                            order[t] = order[t - 1]
                        order[0] = pose
                    break
            if pruned:
                if pruned_cells < trace.shape[1]:
                    for a in range(n_axes):
                        trace[root, pruned_cells, a] = lo[a]
                        trace[root, pruned_cells, n_axes + a] = hi[a]
                    trace[root, pruned_cells, 2 * n_axes] = bound
                pruned_cells += 1
                continue
            # Halve the axis of greatest weighted extent; the lower half is searched first.
            axis, extent = -1, -1.0
            for a in range(n_axes):
                if hi[a] > lo[a]:
                    size = weights[a] * (values[offsets[a] + hi[a]] - values[offsets[a] + lo[a]])
                    if size > extent:
                        axis, extent = a, size
            middle = (lo[axis] + hi[axis]) // 2
            top += 1
            for a in range(n_axes):
                st_lo[top, a], st_hi[top, a] = lo[a], hi[a]
            st_lo[top, axis] = middle + 1
            st_min[top], st_max[top] = best_min, best_max
            top += 1
            for a in range(n_axes):
                st_lo[top, a], st_hi[top, a] = lo[a], hi[a]
            st_hi[top, axis] = middle
            st_min[top], st_max[top] = best_min, best_max
        counts[root] = count if count <= capacity else -1
        tallies[root, 0], tallies[root, 1] = intervals, points
        tallies[root, 2], tallies[root, 3] = cells, pruned_cells


CELL_SEARCH = EntryTemplate(_cell_search, functions=("matrix_fn", "enclosure_fn"), prefix="isoscale_cells")
