"""A serial chain drawn in 3-D at one pose."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from matplotlib.axes import Axes

from ..models.serial_chain import SerialChain
from ._common import axes_3d, equal_scales_3d

__all__ = ["plot_chain"]


def plot_chain(
    chain: SerialChain,
    params: Mapping[str, float],
    pose: Mapping[str, float],
    *,
    ax: Axes | None = None,
    title: str | None = None,
    length_unit: str | None = None,
) -> Axes:
    """Draw a serial chain in 3-D: its links, joint axes and tool point.

    Parameters
    ----------
    chain : SerialChain
    params : mapping of str to float
        The design by parameter name (every name of ``chain.design_names``).
    pose : mapping of str to float
        A pose of the chain's workspace: the joint values ``q1 ... qn`` (degrees for R, lengths
        for P), or the tool's pose for a chain with task-space poses (``poses = "task"``), drawn
        at the joint values its inverse kinematics reaches.
    ax : Axes, optional
        A 3-D Axes (``projection="3d"``); a new figure when None.
    title : str, optional
    length_unit : str, optional
        The unit of the axes (the study's length unit).

    Returns
    -------
    Axes
        The 3-D Axes: the links as one grey polyline from the base to the tool
        point (a black star), revolute joints as blue circles with their axes as
        short segments, prismatic ones as orange squares, the base as a triangle.
    """
    design = chain.single_design(params)
    joints = _joint_values(chain, design, pose)
    points = chain.chain_points(design, joints)
    view = axes_3d(ax)
    links = points["links"]
    view.plot(*links.T, color="0.35", lw=3, solid_capstyle="round", label="links")
    reach = float(np.ptp(links, axis=0).max()) or 1.0
    for kind, marker, color, label in (
        (True, "o", "#1f77b4", "revolute joint"),
        (False, "s", "#ff7f0e", "prismatic joint"),
    ):
        chosen = points["revolute"] == kind
        if chosen.any():
            view.scatter(
                *points["joints"][chosen].T, marker=marker, s=45, color=color, depthshade=False, label=label
            )
            for origin, direction in zip(points["joints"][chosen], points["axes"][chosen], strict=True):
                ends = np.stack([origin - 0.08 * reach * direction, origin + 0.08 * reach * direction])
                view.plot(*ends.T, color=color, lw=1.5)
    view.scatter(*links[-1:].T, marker="*", s=140, color="black", depthshade=False, label="tool point")
    view.scatter(*links[:1].T, marker="^", s=80, color="0.2", depthshade=False, label="base")
    equal_scales_3d(view, links, length_unit)
    view.legend(fontsize="x-small", loc="upper left")
    held = ", ".join(f"{k} = {v:g}" for k, v in pose.items())
    view.set_title(title or f"{chain.name} at {held}", fontsize="small")
    return view


def _joint_values(chain: SerialChain, design: np.ndarray, pose: Mapping[str, float]) -> np.ndarray:
    """The joint values of a workspace pose: the pose itself, or for task-space poses the solution
    of the chain's inverse kinematics (the branch of its seed)."""
    vector = chain.pose_vector(pose)
    if not chain.task_space:
        return vector
    joints, reachable = chain.inverse_kinematics(design, vector)
    if not reachable:
        raise ValueError(f"the chain cannot reach the pose {dict(pose)} from its seed: nothing to draw")
    return joints
