"""Local isotropy and the Global Isotropy Index (paper, eq. 4)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .singular_values import extreme_singular_values
from .validation import check_finite

__all__ = [
    "FEASIBLE",
    "SINGULAR",
    "SINGULAR_RTOL",
    "UNREACHABLE",
    "GlobalIsotropy",
    "global_isotropy_index",
    "isotropy_from_extremes",
    "local_isotropy",
]

#: Status codes of a design.
FEASIBLE, UNREACHABLE, SINGULAR = 0, 1, 2
STATUS_MESSAGES = {
    FEASIBLE: "feasible",
    UNREACHABLE: "infeasible: a workspace pose is unreachable or the matrix is undefined there",
    SINGULAR: "infeasible: the design matrix is singular at a workspace pose",
}

#: A pose is singular when sigma_min <= SINGULAR_RTOL * sigma_max there: below
#: this the extreme singular values are rounding noise of an exactly singular matrix.
SINGULAR_RTOL = 1e-12


def local_isotropy(sigma_min: ArrayLike, sigma_max: ArrayLike) -> NDArray[np.float64]:
    """Local isotropy ``sigma_min / sigma_max`` (the inverse condition number).

    Parameters
    ----------
    sigma_min, sigma_max : array_like, shape (...)

    Returns
    -------
    ndarray, shape (...)
        In [0, 1]; 0 where ``sigma_max`` is 0.
    """
    sigma_min, sigma_max = np.broadcast_arrays(
        np.asarray(sigma_min, dtype=np.float64), np.asarray(sigma_max, dtype=np.float64)
    )
    safe = np.where(sigma_max > 0, sigma_max, 1.0)
    return np.where(sigma_max > 0, sigma_min / safe, 0.0)


@dataclass(frozen=True)
class GlobalIsotropy:
    """The GII of a batch of designs and where its extremes occur.

    Attributes
    ----------
    gii : ndarray, shape (...)
        ``min_x sigma_min / max_y sigma_max`` over the workspace (eq. 4); 0 for
        an infeasible design.
    sigma_min, sigma_max : ndarray, shape (...)
        Smallest sigma_min and largest sigma_max over the workspace.
    sigma_min_pose_index, sigma_max_pose_index : ndarray of int, shape (...)
        Index of the first pose where each extreme occurs.
    status : ndarray of int8, shape (...)
        FEASIBLE, UNREACHABLE or SINGULAR.
    """

    gii: NDArray[np.float64]
    sigma_min: NDArray[np.float64]
    sigma_max: NDArray[np.float64]
    sigma_min_pose_index: NDArray[np.intp]
    sigma_max_pose_index: NDArray[np.intp]
    status: NDArray[np.int8]

    @property
    def feasible(self) -> NDArray[np.bool_]:
        return self.status == FEASIBLE


def global_isotropy_index(matrices: ArrayLike, valid: ArrayLike | None = None) -> GlobalIsotropy:
    """The Global Isotropy Index of normalised design matrices over a workspace.

    Parameters
    ----------
    matrices : array_like, shape (..., n_poses, n, m)
        The normalised matrix of each design (leading axes) at each workspace pose.
    valid : array_like of bool, shape (..., n_poses), optional
        False where a pose is unreachable or the matrix undefined; such a
        design is infeasible.

    Returns
    -------
    GlobalIsotropy
        With batch shape ``matrices.shape[:-3]``. A design that cannot reach
        every pose, or whose matrix is singular at a pose, has GII 0 and a
        status saying why; the GII is never NaN.

    Notes
    -----
    The GII is invariant to scalar multiples of the scaling matrices and to
    inverting the matrix, since it is a ratio of singular values taken over
    the same workspace.
    """
    matrices = check_finite(matrices, "matrices", ndim=3)
    if matrices.shape[-3] == 0:
        raise ValueError(f"matrices must hold at least one pose, got shape {matrices.shape}")
    sigma_min, sigma_max = extreme_singular_values(matrices)
    if valid is None:
        valid = np.ones(sigma_min.shape, dtype=bool)
    else:
        valid = np.asarray(valid, dtype=bool)
        if valid.shape != sigma_min.shape:
            raise ValueError(f"valid must have shape {sigma_min.shape}, got {valid.shape}")
    return isotropy_from_extremes(sigma_min, sigma_max, valid)


def isotropy_from_extremes(
    sigma_min: NDArray[np.float64], sigma_max: NDArray[np.float64], valid: NDArray[np.bool_]
) -> GlobalIsotropy:
    """The GII (eq. 4) from per-pose extreme singular values.

    Parameters
    ----------
    sigma_min, sigma_max : ndarray, shape (..., n_poses)
    valid : ndarray of bool, shape (..., n_poses)
        False at unreachable poses.

    Returns
    -------
    GlobalIsotropy
        Batch shape ``(...)``; see :func:`global_isotropy_index` for the rules.
    """
    where_min = np.argmin(sigma_min, axis=-1)
    where_max = np.argmax(sigma_max, axis=-1)
    low = np.take_along_axis(sigma_min, where_min[..., None], -1)[..., 0]
    high = np.take_along_axis(sigma_max, where_max[..., None], -1)[..., 0]
    singular = np.any(sigma_min <= SINGULAR_RTOL * sigma_max, axis=-1)
    status = np.where(~np.all(valid, axis=-1), UNREACHABLE, np.where(singular, SINGULAR, FEASIBLE)).astype(
        np.int8
    )
    gii = np.where(status == FEASIBLE, local_isotropy(low, high), 0.0)
    return GlobalIsotropy(gii, low, high, where_min, where_max, status)
