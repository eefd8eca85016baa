"""The design problem: maximise the GII of a model over a gridded design space.

A :class:`DesignProblem` ties together what a design study needs (paper,
eq. 4-5): a model, the design space (a grid of geometric parameters and free
actuator sizes), the workspace, the task-space scaling ``S_T`` and the actuator
capabilities of ``S_J``, and constraints. Every optimiser takes one.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .constraints import Constraint
from .formatting import shown
from .grids import Axis, Grid, PoseList
from .models.base import Model
from .numerics.scaling import joint_scaling, task_scaling
from .numerics.validation import check_finite, check_name, check_positive
from .objectives import Requirement, objective_for, requirement_for

__all__ = ["MAX_DESIGNS", "MAX_WORKSPACE_POSES", "DesignProblem"]

#: The workspace is held in memory as an (n_poses, n_pose) array: at most this many poses.
MAX_WORKSPACE_POSES = 10_000_000
#: Designs are streamed, never held: only their 64-bit flat index bounds them.
MAX_DESIGNS = 2**62


def _check_size(grid: Grid | PoseList, what: str, limit: int, why: str) -> None:
    if isinstance(grid, PoseList):
        if grid.size > limit:
            raise ValueError(f"the {what} has {grid.size:,} poses; at most {limit:,} ({why})")
        return
    if grid.size > limit:
        axes = " x ".join(f"{axis.name}[{len(axis)}]" for axis in grid)
        raise ValueError(f"the {what} has {grid.size:,} points ({axes}); at most {limit:,} ({why})")


def _as_grid(axes: Grid | Mapping[str, Axis | ArrayLike], what: str) -> Grid:
    if isinstance(axes, Grid):
        return axes
    if not isinstance(axes, Mapping):
        raise ValueError(f"{what} must be a Grid or a mapping of names to axes, got {shown(axes)}")
    return Grid.from_mapping(axes)


def _as_workspace(workspace: Grid | PoseList | Mapping[str, Axis | ArrayLike] | ArrayLike, model: Model):
    """A workspace in the model's pose order: a Grid (from axes) or a PoseList (from an array)."""

    def check(names: tuple[str, ...], what: str) -> None:
        if set(names) != set(model.pose_names) or len(names) != len(model.pose_names):
            raise ValueError(f"{what} {list(model.pose_names)} for model {model.name!r}, got {list(names)}")

    if isinstance(workspace, PoseList):
        check(workspace.names, "workspace poses must have the coordinates")
        return workspace.reordered(model.pose_names) if workspace.names != model.pose_names else workspace
    if isinstance(workspace, (Grid, Mapping)):
        grid = _as_grid(workspace, "workspace")
        check(grid.names, "workspace axes must be")
        return Grid([grid[name] for name in model.pose_names])
    if isinstance(workspace, (str, bytes)) or not isinstance(workspace, (np.ndarray, Sequence)):
        raise ValueError(
            "workspace must be a Grid or a mapping of pose coordinates to axes, or an array of poses "
            f"of shape (k, {len(model.pose_names)}) ({', '.join(model.pose_names)}); got a "
            f"{type(workspace).__name__}"
        )
    return PoseList(model.pose_names, workspace)


class DesignProblem:
    """Find the design of greatest GII in a gridded design space (eq. 5).

    Parameters
    ----------
    model : Model
    design_space : Grid or mapping of str to Axis or values
        One axis per free parameter: a design parameter of the model, or a free
        actuator size named in ``actuator_max``.
    workspace : Grid, mapping of str to Axis or values, array_like or PoseList
        One axis per pose coordinate of the model (angles in degrees); or the
        poses one by one, an array of shape (k, n_pose) in the model's pose
        order (a :class:`~isoscale.grids.PoseList`): any order, repeats allowed
        (neither changes the GII, a min/max over the poses), 1 to
        ``MAX_WORKSPACE_POSES`` rows.
    task_max : array_like, shape (n,)
        Maximum required task-space values, the diagonal of ``S'_T``, in the
        model's task order.
    rotation : float or array_like, optional
        ``S'_R`` (see :func:`~isoscale.task_rotation`).
    actuator_max : sequence of float or str, optional
        Maximum actuator capabilities in the model's actuator order, the diagonal
        of ``S_J``; a string names a design-space axis (a free actuator size,
        section V). Default: all ones (homogeneous actuators).
    fixed : mapping of str to float, optional
        Model design parameters held fixed; parameters with defaults may be left out.
    constraints : sequence of str or Constraint, optional
        Inequalities on the named parameters, e.g. ``"l1 + l2 <= 15"``. Designs
        that violate one are never evaluated.
    objective : str
        What the optimisers maximise: ``"gii"`` (eq. 4, the default) or an index of
        :data:`isoscale.numerics.indices.INDICES` (``"gci"``, ``"worst_isotropy"``,
        ``"capability"``, ...), see :mod:`isoscale.objectives`.
    requirements : mapping of str to str, or sequence of Requirement, optional
        Inequalities on indices, e.g. ``{"capability": ">= 1"}``: a design that breaks one
        is infeasible.

    Notes
    -----
    Designs are numbered by flat index into :attr:`design_space` (C order).
    :attr:`workspace` is a :class:`~isoscale.grids.Grid` or a
    :class:`~isoscale.grids.PoseList`; :attr:`poses` is its points, shape
    (n_poses, n_pose), in the model's pose order.
    """

    def __init__(
        self,
        model: Model,
        design_space: Grid | Mapping[str, Axis | ArrayLike],
        workspace: Grid | PoseList | Mapping[str, Axis | ArrayLike] | ArrayLike,
        task_max: ArrayLike,
        rotation: float | ArrayLike | None = None,
        actuator_max: Sequence[float | str] | None = None,
        fixed: Mapping[str, float] | None = None,
        constraints: Sequence[str | Constraint] = (),
        objective: str = "gii",
        requirements: Mapping[str, str] | Sequence[Requirement] = (),
    ) -> None:
        if not isinstance(model, Model):
            raise ValueError(f"model must be a Model instance, got {model!r}")
        self.model = model
        self.design_space = _as_grid(design_space, "design_space")
        self.workspace: Grid | PoseList = _as_workspace(workspace, model)
        fixed = dict(fixed or {})
        m = len(model.actuator_coordinates)
        actuator_max = list(actuator_max) if actuator_max is not None else [1.0] * m
        if len(actuator_max) != m:
            names = [c.name for c in model.actuator_coordinates]
            raise ValueError(
                f"actuator_max must have {m} entries ({', '.join(names)}), got {len(actuator_max)}"
            )
        free_actuators = [a for a in actuator_max if isinstance(a, str)]
        allowed = list(model.design_names) + free_actuators
        for name in self.design_space.names:
            check_name(name, allowed, f"design-space parameter of model {model.name!r}")
        for name in fixed:
            check_name(name, model.design_names, f"fixed parameter of model {model.name!r}")
            if name in self.design_space.names:
                raise ValueError(f"parameter {name!r} is both fixed and a design-space axis")
        for name in free_actuators:
            if name not in self.design_space.names:
                raise ValueError(f"actuator_max names {name!r}, which is not a design-space axis")
            check_positive(self.design_space[name].values, f"design-space axis {name!r}")

        # Where each model parameter and actuator size comes from: an axis or a constant.
        axis_of = {name: k for k, name in enumerate(self.design_space.names)}
        self.parameter_axis = np.full(len(model.design_names), -1, dtype=np.int64)
        self.parameter_value = np.zeros(len(model.design_names))
        for k, coordinate in enumerate(model.design_parameters):
            if coordinate.name in axis_of:
                self.parameter_axis[k] = axis_of[coordinate.name]
            elif coordinate.name in fixed:
                self.parameter_value[k] = _scalar(
                    check_finite(fixed[coordinate.name], coordinate.name), coordinate.name
                )
            elif coordinate.default is not None:
                self.parameter_value[k] = coordinate.default
            else:
                raise ValueError(
                    f"model {model.name!r} needs parameter {coordinate.name!r}: give it a "
                    f"design-space axis or a fixed value"
                )
        self.actuator_axis = np.array(
            [axis_of[a] if isinstance(a, str) else -1 for a in actuator_max], dtype=np.int64
        )
        self.actuator_value = np.array(
            [
                1.0 if isinstance(a, str) else _scalar(check_positive(a, "actuator_max"), "actuator_max")
                for a in actuator_max
            ]
        )
        self.fixed = {
            name: float(value)
            for name, value in zip(model.design_names, self.parameter_value, strict=True)
            if name not in axis_of
        }

        _check_size(self.workspace, "workspace", MAX_WORKSPACE_POSES, "poses are held in memory")
        _check_size(self.design_space, "design space", MAX_DESIGNS, "designs are numbered by 64-bit index")
        self.poses = self.workspace.points()

        task_max = check_positive(task_max, "task_max")
        n = len(model.task_coordinates)
        if task_max.shape != (n,):
            names = [c.name for c in model.task_coordinates]
            raise ValueError(f"task_max must have {n} entries ({', '.join(names)}), got {task_max.tolist()}")
        self.task_max = task_max
        self.rotation = rotation
        self.task_scaling = task_scaling(task_max, rotation)

        names = list(self.design_space.names) + list(self.fixed)
        self.constraints = tuple(Constraint(c, names) if isinstance(c, str) else c for c in constraints)
        for constraint in self.constraints:
            if not isinstance(constraint, Constraint):
                raise ValueError(f"constraints must be strings or Constraint objects, got {constraint!r}")
            for name in constraint.names:  # a Constraint built without the names to check against
                check_name(name, names, f"parameter in constraint {constraint.text!r}:")

        sizes = (model.relation, len(model.task_coordinates), len(model.actuator_coordinates))
        self.objective = objective_for(objective, *sizes)
        if isinstance(requirements, Mapping):
            requirements = [requirement_for(name, rule, *sizes) for name, rule in requirements.items()]
        self.requirements = tuple(requirements)
        for requirement in self.requirements:
            if not isinstance(requirement, Requirement):
                raise ValueError(
                    f"requirements must be a mapping such as {{'capability': '>= 1'}}, got {requirement!r}"
                )

    def __repr__(self) -> str:
        return (
            f"DesignProblem({self.model.name}, {self.design_space.size} designs, {self.workspace.size} poses)"
        )

    @property
    def size(self) -> int:
        """Number of designs |P|."""
        return self.design_space.size

    @property
    def brute_force_evaluations(self) -> int:
        """|P| x |W|: matrix evaluations of exhaustive search without constraints."""
        return self.design_space.size * self.workspace.size

    def designs(self, indices: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Model design vectors and actuator maxima of the designs at flat ``indices``.

        Returns
        -------
        design : ndarray, shape (..., n_design)
            In the model's parameter order.
        actuator_max : ndarray, shape (..., m)
            The diagonal of ``S_J``.
        """
        points = self.design_space.points(indices)
        return (
            _pick(points, self.parameter_axis, self.parameter_value),
            _pick(points, self.actuator_axis, self.actuator_value),
        )

    def params(self, index: int) -> dict[str, float]:
        """The design at flat ``index`` by name: design-space axes, then fixed values."""
        return {**self.design_space.point(index), **self.fixed}

    def named_values(self, indices: ArrayLike) -> dict[str, ArrayLike]:
        """The designs at flat ``indices`` by parameter name (design-space axes, arrays of their
        shape, then fixed values): what constraints and cost expressions are evaluated on."""
        points = self.design_space.points(np.asarray(indices))
        values: dict[str, ArrayLike] = {
            name: points[..., k] for k, name in enumerate(self.design_space.names)
        }
        values.update(self.fixed)
        return values

    def satisfies_constraints(self, indices: ArrayLike) -> NDArray[np.bool_]:
        """True for the designs at flat ``indices`` that meet every constraint."""
        indices = np.asarray(indices)
        if not self.constraints:
            return np.ones(indices.shape, dtype=bool)
        values = self.named_values(indices)
        result = np.ones(indices.shape, dtype=bool)
        for constraint in self.constraints:
            result &= constraint(values)
        return result

    def scalings(self, index: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(S_T, S_J)`` of the design at flat ``index``, each a square matrix."""
        _, actuators = self.designs(np.array([index]))
        return self.task_scaling, joint_scaling(actuators[0])


def _pick(points: NDArray[np.float64], axis: NDArray[np.int64], value: NDArray[np.float64]):
    """Columns from ``points`` where ``axis >= 0``, else the constant ``value``."""
    if points.shape[-1] == 0:  # no design axis (a study of one design): every column is constant
        return np.broadcast_to(np.asarray(value, dtype=np.float64), (*points.shape[:-1], len(value))).copy()
    columns = np.where(axis >= 0, points[..., np.maximum(axis, 0)], value)
    return np.asarray(columns, dtype=np.float64)


def _scalar(value: NDArray[np.float64], name: str) -> float:
    if value.ndim != 0:
        raise ValueError(f"{name} must be a single number, got {value.tolist()!r}")
    return float(value)
