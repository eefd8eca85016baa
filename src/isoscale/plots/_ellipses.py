"""Percentage force ellipses at poses with their inner and outer circles (Fig. 1d, 2)."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from matplotlib.axes import Axes
from numpy.typing import ArrayLike

from ..models import Model
from ..numerics.validation import check_finite
from ..visuals import force_ellipses
from ._common import as_model, display_name, format_pose, new_axes

__all__ = ["plot_force_ellipses"]


def plot_force_ellipses(
    model: Model | str,
    params: Mapping[str, float],
    poses,
    task_scaling: ArrayLike,
    joint_scaling: ArrayLike,
    *,
    ax: Axes | None = None,
    coordinates: tuple[str, str] | None = None,
    num: int = 181,
) -> Axes:
    """Draw percentage force ellipses at poses, superimposed, with the GII circles.

    As the paper's Fig. 2: each pose's ellipse of task percentages the
    actuators can deliver with unit-bounded actuator percentages
    (:func:`isoscale.visuals.force_ellipse`; for a 3-DOF planar task the section
    at zero torque percentage), all about the origin, and the inner and outer
    circles of the superimposed ellipsoids over these poses
    (:func:`isoscale.visuals.isotropy_circles`): radii ``sigma_min`` and
    ``sigma_max`` for a parallel matrix, ``1 / sigma_max`` and ``1 / sigma_min``
    for serial and mass ones. Their ratio, the GII of these poses, is written in
    the title; with the poses of the workspace's extremes among ``poses`` it is
    the design's GII.

    Parameters
    ----------
    model : Model or str
    params : mapping of str to float
        The design by parameter name.
    poses : mapping, sequence of mappings, Grid or array_like, shape (k, n_pose)
        See :func:`isoscale.evaluation.pose_array`; e.g.
        ``[evaluation.worst_poses["sigma_min"], evaluation.worst_poses["sigma_max"]]``.
    task_scaling : array_like, shape (n, n)
        ``S_T`` (e.g. :func:`isoscale.task_scaling`).
    joint_scaling : array_like, shape (m, m)
        ``S_J`` (e.g. :func:`isoscale.joint_scaling`).
    ax : Axes, optional
        A new figure when None.
    coordinates : (str, str), optional
        Task coordinates of the plane; default the model's first two.
    num : int
        Points per curve.

    Returns
    -------
    Axes
        Equal aspect; axes ``Δf_i``, ``Δf_j`` (primed when ``S_T`` rotates the
        task axes: percentages are along i', j') as fractions of the maxima.
        One line per reachable pose (gid ``"ellipse"``, labelled by the pose),
        the circles dashed (gids ``"inner circle"``, ``"outer circle"``).
    """
    model = as_model(model)
    data = force_ellipses(model, params, poses, task_scaling, joint_scaling, num, coordinates=coordinates)
    ax = new_axes(ax, figsize=(6.6, 5.2))
    names = model.pose_names
    kinds = {c.name: c.kind for c in model.task_coordinates}
    what = "force" if kinds[data.coordinates[0]] == "force" else kinds[data.coordinates[0]].replace("_", " ")
    for k in np.flatnonzero(data.valid):
        ellipse = data.ellipses[k]
        ax.plot(ellipse[:, 0], ellipse[:, 1], lw=1.6, label=format_pose(names, data.poses[k]), gid="ellipse")
    if data.circles is not None:
        circles = data.circles
        ax.plot(
            circles.inner[:, 0],
            circles.inner[:, 1],
            ls="--",
            color="black",
            lw=1.2,
            label=f"inner circle, r = {circles.inner_radius:.3g}",
            gid="inner circle",
        )
        ax.plot(
            circles.outer[:, 0],
            circles.outer[:, 1],
            ls="--",
            color="0.5",
            lw=1.2,
            label=f"outer circle, r = {circles.outer_radius:.3g}",
            gid="outer circle",
        )
        ax.set_title(
            f"percentage {what} ellipses, GII = inner / outer = {circles.ratio:.4f}", fontsize="medium"
        )
    else:
        ax.set_title(f"percentage {what} ellipses: no reachable pose", fontsize="medium")
    unreachable = int(np.sum(~data.valid))
    if unreachable:
        ax.text(
            0.02,
            0.02,
            f"{unreachable} pose(s) unreachable, not drawn",
            transform=ax.transAxes,
            color="#d62728",
            fontsize="small",
        )
    ax.axhline(0, color="0.8", lw=0.6, zorder=0)
    ax.axvline(0, color="0.8", lw=0.6, zorder=0)

    s_t = check_finite(task_scaling, "task_scaling")
    rotated = s_t.ndim == 2 and not np.allclose(s_t, np.diag(np.diag(s_t)))
    prime = "′" if rotated else ""
    ax.set_xlabel(f"Δ{display_name(data.coordinates[0])}{prime} (fraction of maximum)")
    ax.set_ylabel(f"Δ{display_name(data.coordinates[1])}{prime} (fraction of maximum)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(fontsize="x-small", loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0)
    return ax
