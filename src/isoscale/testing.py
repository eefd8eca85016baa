"""Checks for a user's own mechanism, the way the test suite checks the built-in ones.

>>> from isoscale.testing import check_model
>>> check_model(my_model, designs, poses)  # doctest: +SKIP

raises an :class:`AssertionError` that says what differs, and where.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .evaluation import pose_array
from .models.base import MechanismGeometry, Model
from .numerics.validation import check_finite

__all__ = ["check_model"]

# Pairs checked one at a time against the batch (the batch itself covers every pair).
_MAX_SINGLE_PAIRS = 200


def _designs(model: Model, designs: Any) -> NDArray[np.float64]:
    if isinstance(designs, Sequence) and designs and all(isinstance(d, Mapping) for d in designs):
        return np.stack([model.single_design(d) for d in designs])
    array = np.atleast_2d(check_finite(designs, "designs"))
    if array.ndim != 2 or array.shape[1] != len(model.design_names):
        raise ValueError(
            f"designs must have shape (n_designs, {len(model.design_names)}) ({', '.join(model.design_names)}), "
            f"got {array.shape}"
        )
    return array


def _where(model: Model, design: NDArray[np.float64], pose: NDArray[np.float64], i: int, j: int) -> str:
    named = lambda names, values: ", ".join(f"{n}={v:g}" for n, v in zip(names, values, strict=True))  # noqa: E731
    return f"design {i} ({named(model.design_names, design)}), pose {j} ({named(model.pose_names, pose)})"


def _compare(
    what: str, got: NDArray[np.float64], expected: NDArray[np.float64], where: str, rtol: float, atol: float
) -> None:
    close = np.isclose(got, expected, rtol=rtol, atol=atol)
    if not close.all():
        entry = tuple(int(k) for k in np.argwhere(~close)[0])
        raise AssertionError(
            f"{what} at {where}: entry {list(entry)} is {float(got[entry])!r}, expected {float(expected[entry])!r} "
            f"(rtol {rtol:g}, atol {atol:g})"
        )


def check_model(
    model: Model,
    designs: ArrayLike | Sequence[Mapping[str, float]],
    poses: Any,
    *,
    rtol: float = 1e-9,
    atol: float = 1e-12,
) -> None:
    """Check a model's matrices, compiled kernel and geometry at the given designs and poses.

    Checked, every design at every pose:

    - :meth:`~isoscale.Model.design_matrix` returns matrices of shape
      ``(n_designs, n_poses, *matrix_shape)`` and a boolean validity mask of
      shape ``(n_designs, n_poses)``, finite wherever valid, and what its
      batch gives equals what each pair gives alone (up to 200 pairs);
    - the compiled kernel (:meth:`~isoscale.Model.compiled`), when the model
      has one, gives the same validity and, where valid, the same matrix,
      every entry of it written (``out`` is filled with NaN before each call);
    - :meth:`~isoscale.Model.geometry`, when the model draws itself, returns a
      :class:`~isoscale.MechanismGeometry` at the first valid pair;
    - for a model with kinematics, ``forward_kinematics(design, joints)`` (the
      tool point, shape (..., 3)) and ``jacobian(design, joints)`` (rows
      ``[v; w]``, per radian) on joint-space poses, as the serial chains have:
      the linear rows against central finite differences of the forward
      kinematics, at up to 20 valid pairs.

    Parameters
    ----------
    model : Model
    designs : array_like, shape (n_designs, n_design), or sequence of mappings
        Design parameters in the model's order, or by name.
    poses : array_like, shape (n_poses, n_pose), Grid, or mappings
        See :func:`isoscale.evaluation.pose_array`.
    rtol, atol : float
        Tolerances of the comparisons (:func:`numpy.isclose`).

    Raises
    ------
    AssertionError
        Saying which check failed, at which design and pose, and the first
        differing entry.
    """
    if not isinstance(model, Model):
        raise ValueError(f"model must be an isoscale Model, got {model!r}")
    designs = _designs(model, designs)
    points = pose_array(model, poses)
    shape = model.matrix_shape
    matrix, valid = model.design_matrix(designs[:, None, :], points[None, :, :])
    expected = (designs.shape[0], points.shape[0])
    if matrix.shape != (*expected, *shape) or np.shape(valid) != expected:
        raise AssertionError(
            f"design_matrix of a ({designs.shape[0]}, {points.shape[0]}) batch returned matrices of shape "
            f"{matrix.shape} and a mask of shape {np.shape(valid)}; expected {(*expected, *shape)} and {expected}"
        )
    if np.asarray(valid).dtype != bool:
        raise AssertionError(f"design_matrix's validity mask must be boolean, got {np.asarray(valid).dtype}")
    if not np.any(valid):
        raise AssertionError("no (design, pose) pair is valid: choose designs and poses within reach")
    pairs = [(i, j) for i in range(expected[0]) for j in range(expected[1])]
    bad = np.argwhere(valid & ~np.isfinite(matrix).all(axis=(-2, -1)))
    if bad.size:
        i, j = (int(k) for k in bad[0])
        raise AssertionError(
            f"design_matrix is not finite at a valid pair, {_where(model, designs[i], points[j], i, j)}"
        )
    for i, j in pairs[:: max(1, len(pairs) // _MAX_SINGLE_PAIRS)]:
        single, single_valid = model.design_matrix(designs[i], points[j])
        where = _where(model, designs[i], points[j], i, j)
        if bool(single_valid) != bool(valid[i, j]):
            raise AssertionError(
                f"design_matrix of one pair says valid={bool(single_valid)}, its batch {bool(valid[i, j])}, at {where}"
            )
        if valid[i, j]:
            _compare(
                "design_matrix of one pair differs from its batch", single, matrix[i, j], where, rtol, atol
            )

    kernel = model.compiled()
    if kernel is not None:
        function, options = kernel[0], np.asarray(kernel[1], dtype=np.float64)
        out = np.empty(shape)
        for i, j in pairs:
            where = _where(model, designs[i], points[j], i, j)
            out.fill(np.nan)  # an entry the kernel does not write shows as NaN, not as stale memory
            ok = bool(
                function(np.ascontiguousarray(designs[i]), np.ascontiguousarray(points[j]), options, out)
            )
            if ok != bool(valid[i, j]):
                raise AssertionError(
                    f"the compiled kernel says valid={ok}, design_matrix {bool(valid[i, j])}, at {where}"
                )
            if ok:
                _compare(
                    "the compiled kernel differs from design_matrix", out, matrix[i, j], where, rtol, atol
                )

    if model.draws_in_plane:
        first = np.argwhere(valid)
        if first.size:
            i, j = (int(k) for k in first[0])
            geometry = model.geometry(designs[i], points[j])
            if not isinstance(geometry, MechanismGeometry):
                raise AssertionError(f"geometry returned {type(geometry).__name__}, not a MechanismGeometry")

    if _has_kinematics(model):
        _check_finite_differences(model, designs, points, valid)


# Pairs and step of the finite-difference check: 1e-6 rad (or length) and a tolerance of 1e-7
# relative to the chain's size, far above the O(h^2) truncation and the O(eps / h) rounding.
_FD_PAIRS = 20
_FD_STEP = 1e-6
_FD_RTOL = 1e-7


def _has_kinematics(model: Model) -> bool:
    joint_space = not getattr(model, "task_space", False) and getattr(model, "torque_point", None) is None
    return (
        joint_space
        and callable(getattr(model, "forward_kinematics", None))
        and callable(getattr(model, "jacobian", None))
    )


def _check_finite_differences(
    model: Any, designs: NDArray[np.float64], points: NDArray[np.float64], valid: NDArray[np.bool_]
) -> None:
    angle = np.array([c.kind == "angle" for c in model.pose_coordinates])
    for i, j in np.argwhere(valid)[:_FD_PAIRS]:
        design, q = designs[i], points[j]
        jacobian = np.asarray(model.jacobian(design, q))[:3]
        size = max(1.0, float(np.abs(model.forward_kinematics(design, q)).max()))
        for k in range(q.size):
            step = np.zeros(q.size)
            step[k] = np.rad2deg(_FD_STEP) if angle[k] else _FD_STEP
            numeric = (
                model.forward_kinematics(design, q + step) - model.forward_kinematics(design, q - step)
            ) / (2 * _FD_STEP)
            _compare(
                f"the Jacobian's linear rows differ from finite differences of forward_kinematics (column {k})",
                jacobian[:, k],
                numeric,
                _where(model, design, q, int(i), int(j)),
                0.0,
                _FD_RTOL * size,
            )
