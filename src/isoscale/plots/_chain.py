"""A serial chain drawn in 3-D at one pose."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from matplotlib.axes import Axes
from mpl_toolkits.mplot3d import Axes3D

from ..models.serial_chain import SerialChain
from ._common import coordinate_label, subplots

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
        The joint values ``q1 ... qn`` (degrees for R, lengths for P).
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
    joints = chain.pose_vector(pose)
    points = chain.chain_points(design, joints)
    if ax is None:
        _, ax = subplots(figsize=(6.0, 5.5), subplot_kw={"projection": "3d"})
    if not isinstance(ax, Axes3D):
        raise ValueError(f"ax must be a 3-D Axes (projection='3d'), got {type(ax).__name__}")
    links = points["links"]
    ax.plot(*links.T, color="0.35", lw=3, solid_capstyle="round", label="links")
    reach = float(np.ptp(links, axis=0).max()) or 1.0
    for kind, marker, color, label in (
        (True, "o", "#1f77b4", "revolute joint"),
        (False, "s", "#ff7f0e", "prismatic joint"),
    ):
        chosen = points["revolute"] == kind
        if chosen.any():
            ax.scatter(
                *points["joints"][chosen].T, marker=marker, s=45, color=color, depthshade=False, label=label
            )
            for origin, direction in zip(points["joints"][chosen], points["axes"][chosen], strict=True):
                ends = np.stack([origin - 0.08 * reach * direction, origin + 0.08 * reach * direction])
                ax.plot(*ends.T, color=color, lw=1.5)
    ax.scatter(*links[-1:].T, marker="*", s=140, color="black", depthshade=False, label="tool point")
    ax.scatter(*links[:1].T, marker="^", s=80, color="0.2", depthshade=False, label="base")
    # Equal scales on the three axes, so the arm keeps its proportions.
    centre, half = links.mean(axis=0), 0.6 * reach
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    for setter, name in ((ax.set_xlabel, "x"), (ax.set_ylabel, "y"), (ax.set_zlabel, "z")):
        setter(coordinate_label(name, {name: length_unit} if length_unit else None))
    ax.legend(fontsize="x-small", loc="upper left")
    held = ", ".join(f"{k} = {v:g}" for k, v in pose.items())
    ax.set_title(title or f"{chain.name} at {held}", fontsize="small")
    return ax
