"""A spatial mechanism (hexapod, tripod, Delta robot) drawn in 3-D at one pose."""

from __future__ import annotations

from collections.abc import Mapping

from matplotlib.axes import Axes

from ..models import Model
from ._common import as_model, axes_3d, equal_scales_3d

__all__ = ["plot_spatial_mechanism"]


def plot_spatial_mechanism(
    model: Model | str,
    params: Mapping[str, float],
    pose: Mapping[str, float],
    *,
    ax: Axes | None = None,
    title: str | None = None,
    length_unit: str | None = None,
) -> Axes:
    """Draw a spatial mechanism in 3-D at one pose, from :meth:`~isoscale.Model.spatial_geometry`.

    Parameters
    ----------
    model : Model or str
        A model with a spatial geometry (``gough-stewart``, ``ups-legs``, ``delta``).
    params : mapping of str to float
        The design by parameter name (defaults filled in).
    pose : mapping of str to float
        The pose by coordinate name (degrees for angles).
    ax : Axes, optional
        A 3-D Axes (``projection="3d"``); a new figure when None.
    title : str, optional
    length_unit : str, optional
        The unit of the axes (the study's length unit).

    Returns
    -------
    Axes
        The 3-D Axes: the base and platform polygons and passive links as grey lines, the
        actuated links (prismatic legs, a Delta's upper arms) as thick orange segments, joints as blue dots, ground points as
        triangles and the platform's reference point as a black star; "(unreachable)" in the
        title when the pose cannot be reached.
    """
    model = as_model(model)
    geometry = model.spatial_geometry(model.single_design(params), model.pose_vector(pose))
    view = axes_3d(ax)
    names = geometry.labels.get("links", [])
    for k, link in enumerate(geometry.links):
        name = names[k] if k < len(names) else ""
        view.plot(*link.T, color="0.2" if name == "base" else "0.45", lw=2.5, solid_capstyle="round")
    for k, leg in enumerate(geometry.actuators):
        view.plot(
            *leg.T, color="#ff7f0e", lw=4, solid_capstyle="round", label="actuated links" if k == 0 else None
        )
    view.scatter(*geometry.joints.T, s=18, color="#1f77b4", depthshade=False, label="joints")
    if geometry.ground.size:
        view.scatter(*geometry.ground.T, marker="^", s=60, color="0.2", depthshade=False, label="ground")
    view.scatter(
        *geometry.end_point[:, None],
        marker="*",
        s=140,
        color="black",
        depthshade=False,
        label="platform point",
    )
    equal_scales_3d(view, geometry.points(), length_unit)
    view.view_init(elev=22, azim=-35)  # the default view lines up legs of symmetric layouts
    view.legend(fontsize="x-small", loc="upper left")
    held = ", ".join(f"{k} = {v:g}" for k, v in pose.items())
    reach = "" if geometry.reachable else " (unreachable)"
    view.set_title((title or f"{model.name} at {held}") + reach, fontsize="small")
    return view
