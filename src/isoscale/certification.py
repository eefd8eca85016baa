"""Certified GIIs: bounds on a design's GII over the continuous workspace box, not only its grid.

The grid GII (eq. 4) rates a design at grid poses; between them sigma_min may dip lower (or reach
0 at a singularity) and sigma_max may peak higher. :func:`certify_gii` bounds the GII over the whole
box spanned by the workspace axes: the box is cut into cells; for each cell the model encloses its
design matrix entrywise (:meth:`~isoscale.Model.pose_enclosure`, interval arithmetic rounded
outward); with ``A_c`` the normalised centre matrix and ``R`` the entrywise radius, Weyl's inequality
gives ``|sigma_i(A) - sigma_i(A_c)| <= ||R||_2`` for every matrix in the cell (the singular
values computed by the compiled kernels, with a margin of 1e-11 of sigma_max for their error). So

- ``lower = min_cells (sigma_min(A_c) - r) / max_cells (sigma_max(A_c) + r)`` bounds the GII from
  below (0 where a cell's bound is negative);
- ``upper = min_points sigma_min / max_points sigma_max`` over every pose evaluated (the grid and
  the cells' centres) bounds it from above.

Cells whose bounds could still move either end by more than 0.45 of the tolerance (times the
largest sigma_max) are halved along their widest axis (relative to the box) until
``upper - lower <= tolerance``.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, overload

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .evaluation import design_arguments
from .grids import Grid, PoseList
from .models.base import Model
from .numerics.scaling import normalization_factors, normalized_matrix
from .numerics.singular_values import extreme_singular_values
from .numerics.validation import check_positive
from .problem import DesignProblem

__all__ = ["POSE_LIST_EXACT", "Certificate", "certify_gii", "has_pose_enclosure", "pose_list_refusal"]

_EPS = np.finfo(float).eps
# Relative margin for the singular-value kernels' errors (measured below 1e-13 of sigma_max).
_SV_SLACK = 1e-11
# Cells narrower than this fraction of the box on every axis are not split further.
_MIN_RELATIVE_WIDTH = 1e-9


@dataclass
class Certificate:
    """Certified bounds on a design's GII over the continuous workspace box.

    Attributes
    ----------
    lower, upper : float
        The GII over every pose of the box lies in ``[lower, upper]``.
    cells : int
        Pose cells bounded.
    worst_pose : dict of str to float
        The centre of the cell the lower bound's sigma_min comes from.
    tolerance : float
    success : bool
        ``upper - lower <= tolerance`` was reached within ``max_cells`` (never when the message
        says the search stopped before).
    message : str
    box : dict of str to (float, float)
        The workspace box certified.
    """

    lower: float
    upper: float
    cells: int
    worst_pose: dict[str, float]
    tolerance: float
    success: bool
    message: str
    box: dict[str, tuple[float, float]] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """The ``certificate`` of result files: ``lower``, ``upper``, ``cells``, ``worst_pose``, ..."""
        return {
            "lower": self.lower,
            "upper": self.upper,
            "cells": self.cells,
            "worst_pose": dict(self.worst_pose),
            "tolerance": self.tolerance,
            "success": self.success,
            "message": self.message,
            "box": {name: list(bounds) for name, bounds in self.box.items()},
        }


def _lower_end(low: float, high: float) -> float:
    """The certificate's lower end from the least bound on sigma_min and the greatest on sigma_max.

    0 where a cell's sigma_min bound is not positive or a cell's sigma_max is unbounded (its GII
    may be 0 there); otherwise their ratio, rounded down.
    """
    if not (np.isfinite(high) and high > 0 and low > 0):
        return 0.0
    return float(np.nextafter(low / high, -np.inf))


def has_pose_enclosure(model: Model) -> bool:
    """Whether ``model`` encloses its design matrix over pose boxes (what :func:`certify_gii` needs)."""
    cls = type(model)
    return (
        cls.pose_enclosure is not Model.pose_enclosure
        or cls.compiled_enclosure is not Model.compiled_enclosure
    )


def _compiled_pass(model: Model, design, task_scaling, joint_scaling):
    """The compiled cell pass of 3 x 3 normalised matrices: ``(lower, upper) -> (low, high,
    centre sigma_min, centre sigma_max)``, or None (the NumPy pass is used)."""
    enclosure, kernel = model.compiled_enclosure(), model.compiled()
    actuators = np.diag(joint_scaling).copy()
    if (
        enclosure is None
        or kernel is None
        or task_scaling.shape != (3, 3)
        or not np.array_equal(joint_scaling, np.diag(actuators))  # S_J diagonal, as it is built
    ):
        return None
    from ._certification_kernels import POSE_CELLS
    from .codegen import entry_for
    from .numerics.scaling import RELATION_CODES

    cells, cached = entry_for(POSE_CELLS, kernel[0], enclosure)
    functions = () if cached else (kernel[0], enclosure)
    options = np.asarray(kernel[1], dtype=np.float64)
    relation = RELATION_CODES[model.relation.value]
    task, task_inverse = np.ascontiguousarray(task_scaling), np.ascontiguousarray(np.linalg.inv(task_scaling))

    def run(lower: NDArray[np.float64], upper: NDArray[np.float64]):
        out = np.empty((len(lower), 4))
        cells(
            *functions, options, design, relation, task, task_inverse, actuators,
            np.ascontiguousarray(lower), np.ascontiguousarray(upper), _SV_SLACK, out,
        )  # fmt: skip
        return out[:, 0], out[:, 1], out[:, 2], out[:, 3]

    return run


#: Why a pose list has no certificate: nothing lies between its poses.
POSE_LIST_EXACT = (
    "nothing lies between its poses (they are points, not the corners of a box), so the GII over "
    "them is exact as evaluated (isoscale evaluate, or optimize's GII); there is nothing to certify"
)


def pose_list_refusal(workspace: PoseList) -> str:
    """The message refusing to certify a GII over ``workspace``, a pose list."""
    source = f" from {workspace.source}" if workspace.source else ""
    return f"the workspace is a list of {workspace.size:,} poses{source}: {POSE_LIST_EXACT}"


@overload
def certify_gii(
    model: DesignProblem,
    params: int | Mapping[str, float],
    /,
    *,
    tolerance: float = 1e-3,
    max_cells: int = 20_000_000,
) -> Certificate: ...


@overload
def certify_gii(
    model: Model,
    params: Mapping[str, float],
    workspace: Grid | PoseList,
    task_scaling: ArrayLike,
    joint_scaling: ArrayLike,
    *,
    tolerance: float = 1e-3,
    max_cells: int = 20_000_000,
) -> Certificate: ...


def certify_gii(
    model: Model | DesignProblem,
    params: int | Mapping[str, float],
    workspace: Grid | PoseList | None = None,
    task_scaling: ArrayLike | None = None,
    joint_scaling: ArrayLike | None = None,
    *,
    tolerance: float = 1e-3,
    max_cells: int = 20_000_000,
) -> Certificate:
    """Certified bounds on the GII of one design over the continuous workspace box.

    Called as ``certify_gii(problem, design)`` or ``certify_gii(model, params, workspace, S_T, S_J)``.

    Parameters
    ----------
    model : Model or DesignProblem
        A model with :meth:`~isoscale.Model.pose_enclosure` (:func:`has_pose_enclosure`). A
        problem gives the model, the workspace and the scalings; ``params`` is then one of its
        designs (:func:`~isoscale.evaluation.problem_design`: a flat index, or values by name
        such as ``OptimizeResult.x``).
    params : mapping of str to float, or int
        The design by parameter name.
    workspace : Grid
        Its axes' minima and maxima span the box; its points are the first poses evaluated. A
        :class:`~isoscale.grids.PoseList` is refused (a ValueError, :data:`POSE_LIST_EXACT`): its
        poses are points with nothing between them, so the GII over them is already exact.
    task_scaling, joint_scaling : array_like
        ``S_T`` and ``S_J`` of the design (free actuator sizes already applied).
    tolerance : float
        The width ``upper - lower`` to reach.
    max_cells : int
        The most cells bounded; past it the certificate is returned with ``success=False``.

    Returns
    -------
    Certificate
    """
    model, params, workspace, task_scaling, joint_scaling, _ = design_arguments(
        "certify_gii", model, params, workspace, task_scaling, joint_scaling
    )
    if isinstance(workspace, PoseList):
        raise ValueError(pose_list_refusal(workspace))
    if not has_pose_enclosure(model):
        raise ValueError(
            f"model {model.name!r} has no pose_enclosure(): its GII can be certified only on grid poses"
        )
    tolerance = float(check_positive(tolerance, "tolerance"))
    design = model.single_design(params)
    s_t = np.asarray(task_scaling, dtype=float)
    s_j = np.asarray(joint_scaling, dtype=float)
    inverted, transpose, right = normalization_factors(s_t, s_j, model.relation)
    left = np.linalg.inv(inverted)
    abs_left, abs_right = np.abs(left), np.abs(right)
    names = workspace.names

    def normalized(matrix: NDArray[np.float64]) -> NDArray[np.float64]:
        return normalized_matrix(matrix, s_t, s_j, model.relation)

    def point_values(poses: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        matrix, valid = model.design_matrix(design, poses)
        low, high = extreme_singular_values(normalized(matrix))
        return np.where(valid, low, 0.0), np.where(valid, high, 0.0)

    def cell_bounds(lower: NDArray[np.float64], upper: NDArray[np.float64]):
        """Bounds of sigma_min (below) and sigma_max (above) over each cell."""
        j_lo, j_hi, unbounded = model.pose_enclosure(design, lower, upper)
        j_c = 0.5 * (j_lo + j_hi)
        j_r = np.maximum(np.nextafter(j_hi - j_c, np.inf), np.nextafter(j_c - j_lo, np.inf))
        op = (lambda m: np.swapaxes(m, -1, -2)) if transpose else (lambda m: m)
        a_c = left @ op(j_c) @ right
        # The radius of the normalised matrix, with the rounding of the products on top.
        size = left.shape[0] + right.shape[0] + 4
        a_r = abs_left @ op(j_r) @ abs_right + size * _EPS * (abs_left @ np.abs(op(j_c)) @ abs_right)
        centre_low, centre_high = extreme_singular_values(a_c)
        # ||E||_2 <= || |E| ||_2 <= ||R||_2 for |E| <= R entrywise (R >= 0: Perron-Frobenius).
        radius = extreme_singular_values(a_r)[1]
        # The kernels' own errors: below 1e-13 sigma_max (tests/test_singular_values.py against
        # mpmath); 1e-11 of the largest, centre's and radius's, is a wide margin.
        radius = radius + _SV_SLACK * (centre_high + radius)
        return np.where(unbounded, -np.inf, centre_low - radius), np.where(
            unbounded, np.inf, centre_high + radius
        )

    compiled = _compiled_pass(model, design, s_t, s_j)

    # The grid: the first upper bound, and the first cells (between neighbouring grid values).
    grid_min, grid_max = point_values(workspace.points())
    s_min, s_max = float(grid_min.min()), float(grid_max.max())
    box = {axis.name: (float(np.min(axis.values)), float(np.max(axis.values))) for axis in workspace.axes}
    widths = np.array([high - low for low, high in box.values()])
    if s_min <= 0.0:
        return Certificate(0.0, 0.0, 0, {}, tolerance, True, "singular or unreachable at a grid pose", box)
    edges = [np.unique(axis.values) for axis in workspace.axes]
    pieces = [np.column_stack([e[:-1], e[1:]]) if len(e) > 1 else np.array([[e[0], e[0]]]) for e in edges]
    cells = (
        np.array([[p[0] for p in combo] for combo in itertools.product(*pieces)]),
        np.array([[p[1] for p in combo] for combo in itertools.product(*pieces)]),
    )
    lower_box, upper_box = cells
    settled_low, settled_high, worst = np.inf, 0.0, None
    count = 0
    message, out_of_budget = "tolerance reached", False
    while lower_box.size:
        count += len(lower_box)
        centre = 0.5 * (lower_box + upper_box)
        if compiled is not None:
            low, high, centre_min, centre_max = compiled(lower_box, upper_box)
        else:
            low, high = cell_bounds(lower_box, upper_box)
            # The cells' centres are poses too: they can only tighten the upper bound.
            centre_min, centre_max = point_values(centre)
        s_min, s_max = min(s_min, float(centre_min.min())), max(s_max, float(centre_max.max()))
        # (s_min - a) / (s_max + a) >= s_min / s_max - (1 + GII) a / s_max: a = 0.45 tol s_max keeps
        # the width below 0.9 tol.
        # Done when the bounds of every cell, as they stand, already meet the tolerance.
        # The same ends as the certificate's: an unbounded sigma_max gives a lower end of 0, which
        # meets the tolerance when the upper end does (near a singularity).
        low_all, high_all = min(settled_low, float(low.min())), max(settled_high, float(high.max()))
        if s_min / s_max - _lower_end(low_all, high_all) <= tolerance:
            k_low = int(np.argmin(low))
            if low[k_low] < settled_low:
                settled_low, worst = float(low[k_low]), centre[k_low]
            settled_high = high_all
            break
        margin = 0.45 * tolerance * s_max
        relative = (upper_box - lower_box) / np.where(widths > 0, widths, 1.0)
        splittable = relative.max(axis=1) > _MIN_RELATIVE_WIDTH
        unsettled = ((low < s_min - margin) | (high > s_max + margin)) & splittable
        done = ~unsettled
        if done.any():
            k_low = int(np.argmin(np.where(done, low, np.inf)))
            if low[k_low] < settled_low:
                settled_low, worst = float(low[k_low]), centre[k_low]
            settled_high = max(settled_high, float(np.max(np.where(done, high, 0.0))))
        if count > max_cells and unsettled.any():
            # Out of budget: the unsettled cells' bounds stand as they are.
            k_low = int(np.argmin(low))
            if low[k_low] < settled_low:
                settled_low, worst = float(low[k_low]), centre[k_low]
            settled_high = max(settled_high, float(np.max(high)))
            message = f"stopped after {count:,} cells (max_cells) before reaching the tolerance"
            out_of_budget = True
            break
        lower_box, upper_box = lower_box[unsettled], upper_box[unsettled]
        if lower_box.size:
            axis = np.argmax(relative[unsettled], axis=1)
            middle = 0.5 * (lower_box[np.arange(len(axis)), axis] + upper_box[np.arange(len(axis)), axis])
            left_upper, right_lower = upper_box.copy(), lower_box.copy()
            left_upper[np.arange(len(axis)), axis] = middle
            right_lower[np.arange(len(axis)), axis] = middle
            lower_box = np.concatenate([lower_box, right_lower])
            upper_box = np.concatenate([left_upper, upper_box])
    lower = _lower_end(settled_low, settled_high)
    upper = s_min / s_max
    worst_pose = {} if worst is None else dict(zip(names, (float(v) for v in worst), strict=True))
    success = upper - lower <= tolerance and not out_of_budget
    if not success and message == "tolerance reached":
        message = "cells too narrow to split before reaching the tolerance"
    return Certificate(lower, upper, count, worst_pose, tolerance, success, message, box)
