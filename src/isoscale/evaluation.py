"""Rate designs of a model over a workspace: normalised matrices and their GII."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .grids import Grid
from .models.base import Model
from .numerics.isotropy import (
    STATUS_MESSAGES,
    GlobalIsotropy,
    global_isotropy_index,
    isotropy_from_extremes,
    local_isotropy,
)
from .numerics.scaling import normalized_matrix
from .numerics.singular_values import extreme_singular_values

__all__ = ["DesignEvaluation", "design_isotropy", "evaluate_design"]


def _workspace_points(model: Model, workspace: Grid | ArrayLike) -> NDArray[np.float64]:
    if isinstance(workspace, Grid):
        if workspace.names != model.pose_names:
            raise ValueError(
                f"workspace axes must be {list(model.pose_names)} for model {model.name!r}, "
                f"got {list(workspace.names)}"
            )
        return workspace.points()
    return np.asarray(workspace, dtype=np.float64)


def design_isotropy(
    model: Model,
    designs: ArrayLike,
    workspace: Grid | ArrayLike,
    task_scaling: ArrayLike,
    joint_scaling: ArrayLike,
) -> GlobalIsotropy:
    """GII of a batch of designs over a workspace (the reference NumPy path).

    Parameters
    ----------
    model : Model
    designs : array_like, shape (..., n_design)
        Design parameters in the model's order.
    workspace : Grid or array_like, shape (n_poses, n_pose)
    task_scaling : array_like, shape (n, n) or (..., n, n)
        ``S_T`` (eq. 11); a batch broadcasts against the designs.
    joint_scaling : array_like, shape (m, m) or (..., m, m)
        ``S_J``; a batch (free actuator sizes) broadcasts against the designs.

    Returns
    -------
    GlobalIsotropy
        Batch shape ``designs.shape[:-1]``.
    """
    designs = np.asarray(designs, dtype=np.float64)
    poses = _workspace_points(model, workspace)
    matrix, valid = model.design_matrix(designs[..., None, :], poses)
    s_t = np.asarray(task_scaling, dtype=np.float64)
    s_j = np.asarray(joint_scaling, dtype=np.float64)
    # Batched scalings get a pose axis to broadcast over.
    s_t = s_t[..., None, :, :] if s_t.ndim > 2 else s_t
    s_j = s_j[..., None, :, :] if s_j.ndim > 2 else s_j
    return global_isotropy_index(normalized_matrix(matrix, s_t, s_j, model.relation), valid)


@dataclass(frozen=True)
class DesignEvaluation:
    """The GII of one design and the poses behind it.

    Attributes
    ----------
    params : dict
        The design, by parameter name.
    gii, sigma_min, sigma_max : float
    pose_of_sigma_min, pose_of_sigma_max : dict
        The workspace poses where the extremes occur, by coordinate name.
    feasible : bool
    status : str
    poses : ndarray, shape (n_poses, n_pose)
    local_isotropy : ndarray, shape (n_poses,)
        ``sigma_min / sigma_max`` at each pose (0 where invalid), for maps.
    """

    params: dict[str, float]
    gii: float
    sigma_min: float
    sigma_max: float
    pose_of_sigma_min: dict[str, float]
    pose_of_sigma_max: dict[str, float]
    feasible: bool
    status: str
    poses: NDArray[np.float64] = field(repr=False)
    local_isotropy: NDArray[np.float64] = field(repr=False)


def evaluate_design(
    model: Model,
    params: Mapping[str, float],
    workspace: Grid | ArrayLike,
    task_scaling: ArrayLike,
    joint_scaling: ArrayLike,
) -> DesignEvaluation:
    """GII of one named design over a workspace, with its extreme poses.

    Parameters
    ----------
    model : Model
    params : mapping of str to float
        Design parameters by name; parameters with defaults may be left out.
    workspace : Grid or array_like, shape (n_poses, n_pose)
        Angles in degrees.
    task_scaling : array_like, shape (n, n)
        ``S_T = S'_R S'_T`` (eq. 11), e.g. from :func:`~isoscale.task_scaling`.
    joint_scaling : array_like, shape (m, m)
        ``S_J``, e.g. from :func:`~isoscale.joint_scaling`.

    Returns
    -------
    DesignEvaluation
    """
    design = model.single_design(params)
    poses = _workspace_points(model, workspace)
    matrix, valid = model.design_matrix(design, poses)
    normalized = normalized_matrix(matrix, task_scaling, joint_scaling, model.relation)
    sigma_min, sigma_max = extreme_singular_values(normalized)
    result = isotropy_from_extremes(sigma_min[None], sigma_max[None], valid[None])
    names = model.pose_names
    return DesignEvaluation(
        params=dict(zip(model.design_names, design.tolist(), strict=True)),
        gii=float(result.gii[0]),
        sigma_min=float(result.sigma_min[0]),
        sigma_max=float(result.sigma_max[0]),
        pose_of_sigma_min=dict(zip(names, poses[result.pose_of_sigma_min[0]].tolist(), strict=True)),
        pose_of_sigma_max=dict(zip(names, poses[result.pose_of_sigma_max[0]].tolist(), strict=True)),
        feasible=bool(result.feasible[0]),
        status=STATUS_MESSAGES[int(result.status[0])],
        poses=poses,
        local_isotropy=np.where(valid, local_isotropy(sigma_min, sigma_max), 0.0),
    )
