"""Can the actuators do the task? The capability of a design and the actuators it needs.

The normalised matrix maps percentages of the actuators' maxima to percentages of the task's
demanded maxima (or back, see :mod:`isoscale.numerics.indices`), so its singular values also
say whether the actuators deliver every demand of the ``S_T`` ellipsoid at every pose, and by
what factor every actuator must be scaled to just do it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .evaluation import MATRICES_AT_ONCE, normalized_design_matrices
from .numerics.indices import box_capability, capability
from .problem import DesignProblem

__all__ = ["ActuatorSizing", "actuator_sizing"]


@dataclass(frozen=True)
class ActuatorSizing:
    """What one design's actuators deliver of its task over the workspace.

    Attributes
    ----------
    capability : float
        The least demand scale the actuators' ellipsoid delivers in every direction at every
        pose: ``>= 1`` means the task is done everywhere (0 if a pose is unreachable).
    box_capability : float
        The same with independent actuator limits (each actuator at most its maximum: the
        actuator box, an exact polytope test); never below :attr:`capability`.
    actuator_scale : float
        ``1 / box_capability``: the factor by which every actuator's maximum must be scaled to
        just do the task everywhere (below 1: the actuators have that much to spare);
        infinite where no scale does (a pose unreachable or singular).
    needed : dict of str to float
        Each actuator's maximum times :attr:`actuator_scale`, by actuator name, in the units
        its maximum was given in (``[actuators] max``, or the design's free actuator size).
    worst_pose : int
        The index of the pose where the box capability is least (the pose that sizes the
        actuators); -1 if a pose is unreachable.
    """

    capability: float
    box_capability: float
    actuator_scale: float
    needed: dict[str, float]
    worst_pose: int

    def as_dict(self) -> dict[str, object]:
        """The plain values a JSON result holds (no infinity: ``None`` where no scale does)."""
        finite = np.isfinite(self.actuator_scale)
        return {
            "capability": self.capability,
            "box_capability": self.box_capability,
            "actuator_scale": self.actuator_scale if finite else None,
            "needed": dict(self.needed) if finite else None,
        }


def actuator_sizing(
    problem: DesignProblem, index: int, *, chunk_poses: int = MATRICES_AT_ONCE
) -> ActuatorSizing:
    """The capability of design ``index`` of ``problem`` and the actuator maxima it needs.

    Parameters
    ----------
    problem : DesignProblem
    index : int
        A flat index into the problem's design space.
    chunk_poses : int
        The workspace is rated ``chunk_poses`` poses at a time, so that its memory is bounded
        whatever its size (up to ``MAX_WORKSPACE_POSES``); the answer does not depend on it.

    Returns
    -------
    ActuatorSizing
    """
    if isinstance(chunk_poses, bool) or not isinstance(chunk_poses, int) or chunk_poses < 1:
        raise ValueError(f"chunk_poses must be a positive integer, got {chunk_poses!r}")
    design, actuator_max = problem.designs(np.array([index]))
    task_scaling, joint_scaling = problem.scalings(index)
    relation = problem.model.relation
    ball = box = np.inf
    worst = -1
    for start in range(0, len(problem.poses), chunk_poses):
        poses = problem.poses[start : start + chunk_poses]
        matrices, valid = normalized_design_matrices(
            problem.model, design[0], poses, task_scaling, joint_scaling
        )
        if not valid.all():
            return ActuatorSizing(0.0, 0.0, np.inf, {}, -1)
        ball = min(ball, float(capability(matrices, relation).min()))
        local = box_capability(matrices, relation)
        least = int(np.argmin(local))
        if worst < 0 or local[least] < box:  # (the first pose of the least, as one argmin says)
            box, worst = float(local[least]), start + least
    scale = 1.0 / box if box > 0 else np.inf
    names = [c.name for c in problem.model.actuator_coordinates]
    needed = {name: float(value * scale) for name, value in zip(names, actuator_max[0], strict=True)}
    return ActuatorSizing(ball, box, float(scale), needed, worst)
