"""The mechanism at a pose (the paper's Fig. 3, 5, 6 and 9)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import cast

import numpy as np
from matplotlib.axes import Axes
from matplotlib.lines import Line2D
from matplotlib.patches import Polygon

from ..grids import Grid
from ..models import Model
from ..numerics.scaling import Relation
from ..visuals import workspace_bounds, workspace_outline
from ._common import as_model, coordinate_label, format_pose, new_axes

__all__ = ["plot_mechanism"]

_LINK = "#1f3b73"
_BASE = "#7f7f7f"
_ACTUATOR = "#d95f02"
_WORKSPACE = "#2ca02c"


def _default_pose(model: Model, workspace) -> dict[str, float]:
    pose = dict.fromkeys(model.pose_names, 0.0)
    if workspace is not None:
        for name, (low, high) in workspace_bounds(workspace).items():
            if name in pose:
                pose[name] = 0.5 * (low + high)
    return pose


def _format_params(model: Model, design: np.ndarray) -> str:
    parts = []
    for coordinate, value in zip(model.design_parameters, design, strict=True):
        unit = "°" if coordinate.kind == "angle" else ""
        parts.append(f"{coordinate.name}={value:g}{unit}")
    return ", ".join(parts)


def plot_mechanism(
    model: Model | str,
    params: Mapping[str, float],
    pose: Mapping[str, float] | None = None,
    *,
    workspace: Grid | Mapping[str, tuple[float, float]] | None = None,
    ax: Axes | None = None,
    title: str | None = None,
    units: Mapping[str, str] | None = None,
) -> Axes:
    """Draw a mechanism at one pose, as the paper's Fig. 5 and 6 show it.

    Parameters
    ----------
    model : Model or str
        A model with a :meth:`~isoscale.Model.geometry` (all built-in ones), or
        a registered model name.
    params : mapping of str to float
        The design by parameter name (parameters with defaults may be left out).
    pose : mapping of str to float, optional
        The pose by coordinate name (angles in degrees); coordinates left out
        take their default: the centre of ``workspace`` if given, else 0. For
        the 3-RPR the default is the reference pose (x = y = theta = 0 for the
        paper's workspace): the platform turned by theta0.
    workspace : Grid or mapping of str to (min, max), optional
        Drawn as a dashed rectangle in the x-y plane.
    ax : Axes, optional
        Where to draw; a new figure when None.
    title : str, optional
        Default: the model name and the design.
    units : mapping of str to str, optional
        The unit of each pose coordinate for the axis labels (``{"x": "cm"}``).

    Returns
    -------
    Axes
        With equal aspect. Drawn: closed rigid bodies (the 3-RPR base and
        platform) as filled polygons, links as thick lines, prismatic
        actuators as a sleeve and a rod (the 3-RPR legs, the RPR's ``q2``),
        revolute joints as white circles, ground points as grey triangles, the
        end point (platform centre) as a red dot, the workspace dashed. An
        unreachable pose is said so in red, with the closest configuration
        drawn and the target marked by a red cross. Artists carry ``gid``
        ``"link"``, ``"body"``, ``"actuator"``, ``"joints"``, ``"ground"``,
        ``"end point"``, ``"target"`` and ``"workspace"``.
    """
    model = as_model(model)
    if not isinstance(params, Mapping):
        raise ValueError(f"params must be a mapping of parameter names to values, got {params!r}")
    if pose is not None and not isinstance(pose, Mapping):
        raise ValueError(f"pose must be a mapping of coordinate names to values, got {pose!r}")
    full_pose = _default_pose(model, workspace)
    for name, value in (pose or {}).items():
        if name not in full_pose:
            raise ValueError(
                f"pose: unknown coordinate {name!r} of model {model.name!r} "
                f"(known: {', '.join(model.pose_names)})"
            )
        full_pose[name] = value
    design = model.single_design(params)
    pose_vector = model.pose_vector(full_pose)
    geometry = model.geometry(design, pose_vector)
    ax = new_axes(ax)

    if workspace is not None:
        outline = workspace_outline(workspace, cast(tuple[str, str], model.pose_names[:2]))
        ax.plot(
            outline[:, 0],
            outline[:, 1],
            linestyle="--",
            color=_WORKSPACE,
            lw=1.4,
            label="workspace",
            gid="workspace",
            zorder=2.5,
        )

    for points in geometry.links:
        closed = len(points) >= 4 and np.allclose(points[0], points[-1])
        if closed:
            is_ground = geometry.ground.size and all(
                np.any(np.all(np.isclose(p, geometry.ground), axis=1)) for p in points
            )
            face, edge = ("#d9d9d9", _BASE) if is_ground else ("#c6dbef", _LINK)
            ax.add_patch(
                Polygon(
                    points[:-1],
                    closed=True,
                    facecolor=face,
                    edgecolor=edge,
                    lw=1.5,
                    alpha=0.9,
                    zorder=2,
                    gid="body",
                )
            )
        elif len(points) > 2:  # spokes of a body: thin
            ax.plot(points[:, 0], points[:, 1], color=_LINK, lw=1.0, zorder=3, gid="link")
        else:
            ax.plot(
                points[:, 0], points[:, 1], color=_LINK, lw=5, solid_capstyle="round", zorder=3, gid="link"
            )

    names = geometry.labels.get("actuators", [None] * len(geometry.actuators))
    for segment, label in zip(geometry.actuators, names, strict=True):
        start, end = segment
        sleeve = np.stack([start, start + 0.45 * (end - start)])
        ax.plot(
            sleeve[:, 0],
            sleeve[:, 1],
            color=_ACTUATOR,
            lw=6,
            alpha=0.55,
            solid_capstyle="butt",
            zorder=3,
            gid="actuator",
        )
        ax.plot(segment[:, 0], segment[:, 1], color=_ACTUATOR, lw=2.2, zorder=4, gid="actuator")
        if label and np.linalg.norm(end - start) > 0:
            ax.annotate(
                label,
                start + 0.72 * (end - start),
                xytext=(6, 4),
                textcoords="offset points",
                fontsize="x-small",
                color=_ACTUATOR,
                zorder=7,
                gid="actuator label",
            )

    if geometry.ground.size:
        ax.plot(
            geometry.ground[:, 0],
            geometry.ground[:, 1],
            linestyle="none",
            marker="^",
            ms=15,
            color=_BASE,
            alpha=0.6,
            zorder=4,
            gid="ground",
        )
    if geometry.joints.size:
        ax.plot(
            geometry.joints[:, 0],
            geometry.joints[:, 1],
            linestyle="none",
            marker="o",
            ms=7,
            mfc="white",
            mec="black",
            mew=1.3,
            zorder=5,
            gid="joints",
        )
    ax.plot(
        *geometry.end_point, linestyle="none", marker="o", ms=5, color="#d62728", zorder=6, gid="end point"
    )

    target = pose_vector[:2]
    if not geometry.reachable:
        ax.plot(*target, linestyle="none", marker="x", ms=10, mew=2, color="#d62728", zorder=6, gid="target")
        ax.text(
            0.02,
            0.98,
            "pose unreachable",
            transform=ax.transAxes,
            color="#d62728",
            va="top",
            ha="left",
            fontsize="small",
        )

    # Legend: one entry per kind of artist drawn.
    handles = []
    if any(np.ptp(points, axis=0).max() > 0 for points in geometry.links):
        text = "platform / base" if model.relation is Relation.PARALLEL else "link"
        handles.append(Line2D([], [], color=_LINK, lw=4, label=text))
    if geometry.actuators:
        handles.append(Line2D([], [], color=_ACTUATOR, lw=3, label="prismatic actuator"))
    if geometry.joints.size:
        handles.append(
            Line2D([], [], ls="none", marker="o", mfc="white", mec="black", label="revolute joint")
        )
    end_label = "platform centre" if model.relation is Relation.PARALLEL else "end point"
    handles.append(Line2D([], [], ls="none", marker="o", ms=5, color="#d62728", label=end_label))
    if workspace is not None:
        handles.append(Line2D([], [], ls="--", color=_WORKSPACE, label="workspace"))
    ax.legend(handles=handles, fontsize="x-small", loc="best", framealpha=0.85)

    x_coordinate, y_coordinate = model.pose_coordinates[:2]
    ax.set_xlabel(coordinate_label(x_coordinate, units))
    ax.set_ylabel(coordinate_label(y_coordinate, units))
    ax.set_aspect("equal", adjustable="datalim")
    ax.margins(0.08)
    ax.grid(True, lw=0.4, alpha=0.4)
    if title is None:
        title = (
            f"{model.name}: {_format_params(model, design)}\n"
            f"pose {format_pose(model.pose_names, pose_vector)}"
        )
    ax.set_title(title, fontsize="medium")
    return ax
