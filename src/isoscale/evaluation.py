"""Rate designs of a model over a workspace: normalised matrices and their GII.

One NumPy pipeline serves every caller that rates designs without the
compiled pass (evaluations, pictures, the optimisers' fallback): the model's
design matrix at each pose, its normalisation with ``S_T`` and ``S_J``
(eq. 9-12, 25-30) and the extreme singular values. Its results share one
record, :class:`RatedDesign`.

Vocabulary: ``designs`` are arrays of design parameters, shape
``(..., n_design)``; ``poses`` arrays of pose coordinates, shape
``(n_poses, n_pose)``; counts are ``n_designs`` and ``n_poses``, positions in
those arrays ``design_indices`` and ``pose_indices``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, cast, overload

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .grids import Grid, PoseList
from .models.base import Model
from .numerics.isotropy import (
    FEASIBLE,
    STATUS_MESSAGES,
    GlobalIsotropy,
    isotropy_from_extremes,
    local_isotropy,
)
from .numerics.scaling import joint_scaling as joint_scaling_matrix
from .numerics.scaling import normalized_matrix
from .numerics.singular_values import extreme_singular_values
from .numerics.validation import check_finite, check_name
from .problem import DesignProblem, _pick

__all__ = [
    "MATRICES_AT_ONCE",
    "DesignEvaluation",
    "RatedDesign",
    "design_isotropy",
    "evaluate_design",
    "normalized_design_matrices",
    "pose_array",
    "pose_singular_values",
    "problem_design",
]

#: The most normalised matrices the NumPy paths hold at once (a 6 x 6 model's: 19 MB): a
#: workspace of up to ``MAX_WORKSPACE_POSES`` poses is rated a piece at a time.
MATRICES_AT_ONCE = 65_536


def pose_array(
    model: Model, poses: Grid | PoseList | Mapping[str, ArrayLike] | Sequence[Any] | ArrayLike
) -> NDArray[np.float64]:
    """Poses of ``model`` as an array, shape (n_poses, n_pose).

    Parameters
    ----------
    model : Model
    poses : Grid, PoseList, mapping, sequence of mappings or array_like
        A workspace grid (all its points, axes in the model's pose order); one
        pose or broadcast columns by coordinate name (``{"x": 0, "y": [1, 2],
        "theta": 0}``); a sequence of such mappings; or an array of shape
        (n_pose,) or (n_poses, n_pose) in the model's pose order (angles in
        degrees).
    """
    if isinstance(poses, PoseList):
        if poses.names != model.pose_names:
            raise ValueError(
                f"workspace poses must have the coordinates {list(model.pose_names)} (in that order) for "
                f"model {model.name!r}, got {list(poses.names)}"
            )
        return poses.points()
    if isinstance(poses, Grid):
        if poses.names != model.pose_names:
            raise ValueError(
                f"workspace axes must be {list(model.pose_names)} for model {model.name!r}, "
                f"got {list(poses.names)}"
            )
        return poses.points()
    if isinstance(poses, Mapping):
        array = model.pose_vector(poses)
    elif isinstance(poses, Sequence) and len(poses) and all(isinstance(p, Mapping) for p in poses):
        array = np.stack([model.pose_vector(cast(Mapping[str, ArrayLike], p)) for p in poses])
    else:
        array = check_finite(poses, "poses")
    array = np.atleast_2d(array)
    if array.ndim != 2 or array.shape[-1] != len(model.pose_names) or array.shape[0] == 0:
        raise ValueError(
            f"poses must have shape (n_poses, {len(model.pose_names)}) ({', '.join(model.pose_names)}) "
            f"for model {model.name!r}, got shape {array.shape}"
        )
    return array


def _batched(scaling: ArrayLike) -> NDArray[np.float64]:
    """A scaling matrix, with a pose axis inserted into a batch of them."""
    scaling = np.asarray(scaling, dtype=np.float64)
    return scaling[..., None, :, :] if scaling.ndim > 2 else scaling


def normalized_design_matrices(
    model: Model,
    designs: ArrayLike,
    poses: NDArray[np.float64],
    task_scaling: ArrayLike,
    joint_scaling: ArrayLike,
) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """The normalised design matrix of each design at each pose.

    Parameters
    ----------
    model : Model
    designs : array_like, shape (..., n_design)
        Design parameters in the model's order.
    poses : ndarray, shape (n_poses, n_pose)
    task_scaling : array_like, shape (n, n) or (..., n, n)
        ``S_T = S'_R S'_T`` (eq. 11); a batch broadcasts against the designs.
    joint_scaling : array_like, shape (m, m) or (..., m, m)
        ``S_J``; a batch (free actuator sizes) broadcasts against the designs.

    Returns
    -------
    matrices : ndarray, shape (..., n_poses, r, c)
        :func:`~isoscale.normalized_matrix` of the model's relation.
    valid : ndarray of bool, shape (..., n_poses)
        False where a pose is unreachable.
    """
    designs = np.asarray(designs, dtype=np.float64)
    matrix, valid = model.design_matrix(designs[..., None, :], poses)
    normalized = normalized_matrix(matrix, _batched(task_scaling), _batched(joint_scaling), model.relation)
    return normalized, valid


def pose_singular_values(
    model: Model,
    designs: ArrayLike,
    poses: NDArray[np.float64],
    task_scaling: ArrayLike,
    joint_scaling: ArrayLike,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_]]:
    """Extreme singular values of the normalised matrix of each design at each pose.

    Parameters are those of :func:`normalized_design_matrices`; the poses are taken in pieces
    of at most ``MATRICES_AT_ONCE`` matrices.

    Returns
    -------
    sigma_min, sigma_max : ndarray, shape (..., n_poses)
    valid : ndarray of bool, shape (..., n_poses)
    """
    designs = np.asarray(designs, dtype=np.float64)
    # (Designs and batched scalings broadcast: so many matrices per pose.)
    batch = np.broadcast_shapes(designs.shape[:-1], np.shape(task_scaling)[:-2], np.shape(joint_scaling)[:-2])
    step = max(1, MATRICES_AT_ONCE // max(1, math.prod(batch)))
    pieces = []
    for start in range(0, max(len(poses), 1), step):
        normalized, valid = normalized_design_matrices(
            model, designs, poses[start : start + step], task_scaling, joint_scaling
        )
        pieces.append((*extreme_singular_values(normalized), valid))
    if len(pieces) == 1:
        return pieces[0]
    sigma_min, sigma_max, valid = (np.concatenate(arrays, axis=-1) for arrays in zip(*pieces, strict=True))
    return sigma_min, sigma_max, valid


def design_isotropy(
    model: Model,
    designs: ArrayLike,
    workspace: Grid | PoseList | ArrayLike,
    task_scaling: ArrayLike,
    joint_scaling: ArrayLike,
) -> GlobalIsotropy:
    """GII of a batch of designs over a workspace (the reference NumPy path).

    Parameters
    ----------
    model : Model
    designs : array_like, shape (..., n_design)
        Design parameters in the model's order.
    workspace : Grid, PoseList or array_like, shape (n_poses, n_pose)
    task_scaling : array_like, shape (n, n) or (..., n, n)
        ``S_T`` (eq. 11); a batch broadcasts against the designs.
    joint_scaling : array_like, shape (m, m) or (..., m, m)
        ``S_J``; a batch (free actuator sizes) broadcasts against the designs.

    Returns
    -------
    GlobalIsotropy
        Batch shape ``designs.shape[:-1]``.
    """
    poses = pose_array(model, workspace)
    return isotropy_from_extremes(*pose_singular_values(model, designs, poses, task_scaling, joint_scaling))


@dataclass(frozen=True)
class RatedDesign:
    """One design and its GII over a workspace: the record every result shares.

    Attributes
    ----------
    params : dict of str to float
        The design by parameter name (in a study: its [design] parameters,
        free actuator sizes included, then the fixed ones).
    gii : float
        ``sigma_min / sigma_max`` over the workspace (eq. 4); 0 when infeasible.
    sigma_min, sigma_max : float
        The smallest and largest singular values over the workspace.
    worst_poses : dict
        ``{"sigma_min": pose, "sigma_max": pose}``: where the extremes occur,
        each pose by coordinate name.
    status : str
        ``"feasible"`` or why the design is not.
    """

    params: dict[str, float]
    gii: float
    sigma_min: float
    sigma_max: float
    worst_poses: dict[str, dict[str, float]]
    status: str

    @property
    def feasible(self) -> bool:
        return self.status == STATUS_MESSAGES[FEASIBLE]

    def to_dict(self) -> dict[str, Any]:
        """The JSON record (the keys of ``best`` and ``design`` in result files)."""
        return {
            "params": dict(self.params),
            "gii": self.gii,
            "sigma_min": self.sigma_min,
            "sigma_max": self.sigma_max,
            "worst_poses": {key: dict(pose) for key, pose in self.worst_poses.items()},
            "feasible": self.feasible,
            "status": self.status,
        }

    @staticmethod
    def fields_from(
        isotropy: GlobalIsotropy, poses: NDArray[np.float64], pose_names: Sequence[str]
    ) -> dict[str, Any]:
        """The record's fields but ``params`` from a one-design :class:`GlobalIsotropy`.

        ``isotropy`` has batch shape (1,); ``poses`` (shape (n_poses, n_pose))
        are the workspace points its pose indices refer to.
        """

        def pose(index: NDArray[np.intp]) -> dict[str, float]:
            return dict(zip(pose_names, poses[int(index[0])].tolist(), strict=True))

        return {
            "gii": float(isotropy.gii[0]),
            "sigma_min": float(isotropy.sigma_min[0]),
            "sigma_max": float(isotropy.sigma_max[0]),
            "worst_poses": {
                "sigma_min": pose(isotropy.sigma_min_pose_index),
                "sigma_max": pose(isotropy.sigma_max_pose_index),
            },
            "status": STATUS_MESSAGES[int(isotropy.status[0])],
        }


@dataclass(frozen=True)
class DesignEvaluation(RatedDesign):
    """A :class:`RatedDesign` with the value at every pose, for maps.

    Attributes
    ----------
    poses : ndarray, shape (n_poses, n_pose)
        The workspace points.
    local_isotropy : ndarray, shape (n_poses,)
        ``sigma_min / sigma_max`` at each pose (0 where invalid).
    """

    poses: NDArray[np.float64] = field(default_factory=lambda: np.empty((0, 0)), repr=False)
    local_isotropy: NDArray[np.float64] = field(default_factory=lambda: np.empty(0), repr=False)


def problem_design(
    problem: DesignProblem, design: int | Mapping[str, float]
) -> tuple[dict[str, float], NDArray[np.float64], NDArray[np.float64], dict[str, float]]:
    """One design of ``problem`` as the model's parameters, its scalings and its named values.

    Parameters
    ----------
    problem : DesignProblem
    design : int or mapping of str to float
        A flat index into ``problem.design_space``, or the design by name: a value for every
        design-space axis (free actuator sizes included; on the grid or not), optionally with
        the problem's fixed parameters at their fixed values (as in ``OptimizeResult.x``).

    Returns
    -------
    params : dict of str to float
        The model's design parameters by name.
    task_scaling, joint_scaling : ndarray
        ``S_T`` and ``S_J`` of the design (its free actuator sizes applied).
    labels : dict of str to float
        The design as :meth:`DesignProblem.params` names it: design-space axes, then fixed values.
    """
    model = problem.model
    if isinstance(design, (int, np.integer)) and not isinstance(design, bool):
        index = int(design)
        if not 0 <= index < problem.size:
            raise ValueError(f"design index {index} is outside the design space (0 to {problem.size - 1})")
        vector, _ = problem.designs(np.array([index]))
        params = dict(zip(model.design_names, vector[0].tolist(), strict=True))
        return params, *problem.scalings(index), problem.params(index)
    if not isinstance(design, Mapping):
        raise ValueError(f"design must be a flat index or a mapping of names to values, got {design!r}")
    names = problem.design_space.names
    for name in design:
        check_name(name, [*names, *problem.fixed], "design parameter of the problem:")
        if name in problem.fixed and float(design[name]) != problem.fixed[name]:
            raise ValueError(
                f"{name!r} is fixed at {problem.fixed[name]:g} in the problem, got {design[name]!r}"
            )
    missing = [name for name in names if name not in design]
    if missing:
        raise ValueError(f"design needs a value for each design-space axis; missing {missing}")
    point = np.array([[float(check_finite(design[name], name)) for name in names]])
    # (the columns of a design, as problem.designs takes them from the grid's points)
    parameters = _pick(point, problem.parameter_axis, problem.parameter_value)[0]
    actuators = _pick(point, problem.actuator_axis, problem.actuator_value)[0]
    labels = {**dict(zip(names, point[0].tolist(), strict=True)), **problem.fixed}
    params = dict(zip(model.design_names, parameters.tolist(), strict=True))
    return params, problem.task_scaling, joint_scaling_matrix(actuators), labels


def design_arguments(
    function: str,
    model: Any,
    params: Any,
    workspace: Any,
    task_scaling: Any,
    joint_scaling: Any,
    labels: Mapping[str, float] | None = None,
) -> tuple[Any, Any, Any, Any, Any, Mapping[str, float] | None]:
    """The five-argument form of ``function``'s call, from either of its two forms.

    ``function(problem, design)`` (a :class:`DesignProblem` and a design as
    :func:`problem_design` reads it) becomes ``(model, params, workspace, task_scaling,
    joint_scaling, labels)``; the five-argument form is returned as given, once checked to be
    complete. A TypeError names ``function`` and the form it needs.
    """
    if isinstance(model, DesignProblem):
        if any(value is not None for value in (workspace, task_scaling, joint_scaling, labels)):
            raise TypeError(
                f"{function}(problem, design) takes no workspace or scalings (they are the problem's)"
            )
        problem = model
        params, task_scaling, joint_scaling, labels = problem_design(problem, params)
        model, workspace = problem.model, problem.workspace
    if isinstance(params, (int, np.integer)) or any(
        value is None for value in (workspace, task_scaling, joint_scaling)
    ):
        raise TypeError(f"{function}(model, params, workspace, task_scaling, joint_scaling) needs all five")
    return model, params, workspace, task_scaling, joint_scaling, labels


@overload
def evaluate_design(model: DesignProblem, params: int | Mapping[str, float], /) -> DesignEvaluation: ...


@overload
def evaluate_design(
    model: Model,
    params: Mapping[str, float],
    workspace: Grid | PoseList | ArrayLike,
    task_scaling: ArrayLike,
    joint_scaling: ArrayLike,
    *,
    labels: Mapping[str, float] | None = None,
) -> DesignEvaluation: ...


def evaluate_design(
    model: Model | DesignProblem,
    params: int | Mapping[str, float],
    workspace: Grid | PoseList | ArrayLike | None = None,
    task_scaling: ArrayLike | None = None,
    joint_scaling: ArrayLike | None = None,
    *,
    labels: Mapping[str, float] | None = None,
) -> DesignEvaluation:
    """GII of one named design over a workspace, with its extreme poses.

    Called as ``evaluate_design(problem, design)`` or
    ``evaluate_design(model, params, workspace, S_T, S_J)``.

    Parameters
    ----------
    model : Model or DesignProblem
        A problem gives the model, the workspace and the scalings; ``design`` is then one of
        its designs (see :func:`problem_design`: a flat index, or values by name such as
        ``OptimizeResult.x``) and the record's ``params`` name it as :meth:`DesignProblem.params`.
    params : mapping of str to float, or int
        Design parameters by name; parameters with defaults may be left out.
    workspace : Grid, PoseList or array_like, shape (n_poses, n_pose)
        Angles in degrees.
    task_scaling : array_like, shape (n, n)
        ``S_T = S'_R S'_T`` (eq. 11), e.g. from :func:`~isoscale.task_scaling`.
    joint_scaling : array_like, shape (m, m)
        ``S_J``, e.g. from :func:`~isoscale.joint_scaling`.
    labels : mapping of str to float, optional
        The ``params`` of the record (default: the model's parameters), for a
        caller whose design has more names than the model, such as free
        actuator sizes.

    Returns
    -------
    DesignEvaluation
    """
    model, params, workspace, task_scaling, joint_scaling, labels = design_arguments(
        "evaluate_design", model, params, workspace, task_scaling, joint_scaling, labels
    )
    design = model.single_design(params)
    poses = pose_array(model, workspace)
    sigma_min, sigma_max, valid = pose_singular_values(model, design, poses, task_scaling, joint_scaling)
    isotropy = isotropy_from_extremes(sigma_min[None], sigma_max[None], valid[None])
    return DesignEvaluation(
        params=dict(labels)
        if labels is not None
        else dict(zip(model.design_names, design.tolist(), strict=True)),
        **RatedDesign.fields_from(isotropy, poses, model.pose_names),
        poses=poses,
        local_isotropy=np.where(valid, local_isotropy(sigma_min, sigma_max), 0.0),
    )
