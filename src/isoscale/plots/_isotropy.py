"""Local isotropy over the workspace, with the poses of the extremes."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np
from matplotlib.axes import Axes

from ..evaluation import DesignEvaluation
from ..grids import Grid
from ..visuals import isotropy_along, isotropy_slices
from ._common import coordinate_label, display_name, is_angle_name, subplots

__all__ = ["plot_isotropy_along", "plot_isotropy_map", "plot_isotropy_points"]

COLORBAR_LABEL = "local isotropy σmin/σmax"
_MAX_COLUMNS = 5


def _choose_slices(data, slices) -> list[int]:
    if slices is None:
        return data.default_slices()
    if isinstance(slices, str) and slices == "all":
        return list(range(data.n_slices))
    array = np.atleast_1d(np.asarray(slices))
    if array.ndim != 1 or array.dtype.kind not in "iu":
        raise ValueError(f"slices must be integer indices into the third axis, 'all' or None, got {slices!r}")
    chosen = [int(k) for k in array]
    if not chosen:
        raise ValueError("slices must not be empty")
    bad = [k for k in chosen if not 0 <= k < data.n_slices]
    if bad:
        raise ValueError(
            f"slices must be indices in [0, {data.n_slices}) of the {data.slice_name!r} axis, got {bad}"
        )
    return chosen


def plot_isotropy_map(
    evaluation: DesignEvaluation,
    workspace: Grid,
    *,
    axes: Axes | Sequence[Axes] | None = None,
    slices: Sequence[int] | str | None = None,
    units: Mapping[str, str] | None = None,
) -> Axes | np.ndarray:
    """Draw the local isotropy of an evaluated design over the x-y workspace.

    Parameters
    ----------
    evaluation : DesignEvaluation
        From :func:`isoscale.evaluate_design` over ``workspace``.
    workspace : Grid
        The grid of the evaluation: x, y and optionally an orientation (theta).
    axes : Axes or sequence of Axes, optional
        One Axes per drawn map; a new figure (a row of up to 5 maps per row)
        when None.
    slices : sequence of int, "all" or None
        For a 3-coordinate workspace, the indices of the third axis to draw.
        Default: at most 5 evenly spread, always including the slices that hold
        the poses of sigma_min and sigma_max. Ignored for a 2-D workspace.
    units : mapping of str to str, optional
        The unit of each pose coordinate for the axis labels (``{"x": "cm"}``).

    Returns
    -------
    Axes or ndarray of Axes
        One Axes for a 2-D workspace; for 3 coordinates a 1-D array, one Axes
        per drawn slice (titled ``θ = value deg``).

    Notes
    -----
    Every map shares the colour scale [0, max local isotropy] (viridis), with one
    colourbar labelled "local isotropy σmin/σmax". A red "v" marks the pose of
    the workspace's smallest sigma_min, a blue "^" that of its largest sigma_max
    (GII = their ratio), each on its slice, with a legend. When the figure is
    created here, its title gives the GII.
    """
    data = isotropy_slices(evaluation, workspace)
    three = data.slice_name is not None
    chosen = _choose_slices(data, slices) if three else [0]

    created = axes is None
    if created:
        columns = min(len(chosen), _MAX_COLUMNS)
        rows = math.ceil(len(chosen) / columns)
        fig, grid = subplots(
            rows,
            columns,
            figsize=(2.8 * columns + 1.2, 2.9 * rows + 1.0),
            squeeze=False,
            sharex=True,
            sharey=True,
        )
        flat = list(grid.ravel())
        for extra in flat[len(chosen) :]:
            extra.remove()
        axes_list = flat[: len(chosen)]
    else:
        axes_list = [axes] if isinstance(axes, Axes) else list(np.ravel(np.asarray(axes, dtype=object)))
        if not all(isinstance(a, Axes) for a in axes_list):
            raise ValueError(f"axes must be matplotlib Axes, got {axes!r}")
        if len(axes_list) != len(chosen):
            raise ValueError(f"axes must hold {len(chosen)} Axes (one per slice), got {len(axes_list)}")
        fig = axes_list[0].figure

    vmax = data.maximum if data.maximum > 0 else 1.0
    extremes = [
        (data.sigma_min_index, data.sigma_min_slice, "v", "#d62728", f"smallest σmin = {data.sigma_min:.3g}"),
        (data.sigma_max_index, data.sigma_max_slice, "^", "#1f77b4", f"largest σmax = {data.sigma_max:.3g}"),
    ]
    mesh = None
    handles = {}
    for ax, k in zip(axes_list, chosen, strict=True):
        mesh = ax.pcolormesh(
            data.x, data.y, data.values[k], shading="nearest", vmin=0.0, vmax=vmax, cmap="viridis"
        )
        for index, where, marker, color, label in extremes:
            if where == k:
                (line,) = ax.plot(
                    data.x[index[0]],
                    data.y[index[1]],
                    linestyle="none",
                    marker=marker,
                    ms=11,
                    color=color,
                    mec="white",
                    mew=1.5,
                    label=label,
                    zorder=5,
                    clip_on=False,
                )
                handles[label] = line
        if {data.x_name, data.y_name} == {"x", "y"}:  # a plane: true proportions
            ax.set_aspect("equal")
        ax.set_xlabel(coordinate_label(data.x_name, units))
        ax.set_ylabel(coordinate_label(data.y_name, units))
        if three:
            assert data.slice_name is not None and data.slice_values is not None  # three coordinates
            unit = (units or {}).get(data.slice_name) or ("deg" if is_angle_name(data.slice_name) else "")
            unit = f" {unit}" if unit else ""
            ax.set_title(
                f"{display_name(data.slice_name)} = {data.slice_values[k]:g}{unit}", fontsize="medium"
            )
    if created:
        for ax in axes_list:
            if ax.get_subplotspec().colspan.start != 0:
                ax.set_ylabel("")
            if not ax.get_subplotspec().is_last_row() and len(axes_list) > _MAX_COLUMNS:
                ax.set_xlabel("")
    assert mesh is not None  # at least one map drawn
    fig.colorbar(mesh, ax=axes_list, label=COLORBAR_LABEL, shrink=0.9)
    handles = {label: handles[label] for _, _, _, _, label in extremes if label in handles}
    if handles:
        if created:
            fig.legend(
                handles=list(handles.values()),
                loc="outside lower center",
                ncols=2,
                fontsize="small",
                frameon=False,
            )
        else:
            axes_list[0].legend(handles=list(handles.values()), fontsize="x-small", loc="best")
    if created:
        status = "" if evaluation.feasible else f" ({evaluation.status})"
        shown = ""
        if three and len(chosen) < data.n_slices:
            assert data.slice_name is not None
            shown = (
                f"\n{len(chosen)} of {data.n_slices} {display_name(data.slice_name)} slices shown, "
                f"those of the extremes among them"
            )
        if data.fixed:
            held = ", ".join(
                f"{display_name(name)} = {value:g}{(' ' + (units or {}).get(name, '')).rstrip()}"
                for name, value in data.fixed.items()
            )
            shown += f"\nat {held}"
        fig.suptitle(f"local isotropy, GII = {data.gii:.4f}{status}{shown}", fontsize="medium")
    return axes_list[0] if not three else np.array(axes_list, dtype=object)


def plot_isotropy_along(
    evaluation: DesignEvaluation,
    *,
    ax: Axes | None = None,
    title: str | None = None,
) -> Axes:
    """Draw the local isotropy of an evaluated design along its list of poses.

    The picture of a workspace given as a list of poses (no grid to map): the local isotropy
    ``sigma_min / sigma_max`` against the pose number, in list order.

    Parameters
    ----------
    evaluation : DesignEvaluation
        From :func:`isoscale.evaluate_design` over the poses.
    ax : Axes, optional
        Where to draw; a new figure when None.
    title : str, optional
        Default (a new figure only): the GII.

    Returns
    -------
    Axes
        The line ``gid="isotropy"``; a red "v" (``gid="sigma_min"``) at the first pose of the
        smallest sigma_min, a blue "^" (``gid="sigma_max"``) at that of the largest sigma_max
        (GII = their ratio), the GII dashed (``gid="gii"``), with a legend.
    """
    data = isotropy_along(evaluation)
    created = ax is None
    if ax is None:
        _, ax = subplots(figsize=(7.0, 3.6))
    if not isinstance(ax, Axes):
        raise ValueError(f"ax must be a matplotlib Axes, got {ax!r}")
    many = data.index.size > 200
    ax.plot(
        data.index,
        data.values,
        color="#440154",
        lw=0.8 if many else 1.2,
        marker=None if many else "o",
        ms=3,
        gid="isotropy",
        label="local isotropy σmin/σmax",
    )
    for index, marker, color, gid, label in (
        (data.sigma_min_index, "v", "#d62728", "sigma_min", f"smallest σmin = {data.sigma_min:.3g}"),
        (data.sigma_max_index, "^", "#1f77b4", "sigma_max", f"largest σmax = {data.sigma_max:.3g}"),
    ):
        ax.plot(
            [index],
            [data.values[index]],
            linestyle="none",
            marker=marker,
            ms=10,
            color=color,
            mec="white",
            mew=1.2,
            label=f"{label} (pose {index})",
            gid=gid,
            zorder=5,
        )
    ax.axhline(data.gii, color="0.4", ls="--", lw=1.0, gid="gii", label=f"GII = {data.gii:.4f}")
    ax.set_xlabel("pose (in list order)")
    ax.set_ylabel(COLORBAR_LABEL)
    ax.set_xlim(-0.5, data.index.size - 0.5)
    ax.set_ylim(0.0, max(data.maximum, 1e-12) * 1.08)
    ax.legend(fontsize="x-small", loc="best")
    if title is None and created:
        status = "" if evaluation.feasible else f" ({evaluation.status})"
        title = f"local isotropy along {data.index.size:,} poses, GII = {data.gii:.4f}{status}"
    if title:
        ax.set_title(title, fontsize="medium")
    return ax


def plot_isotropy_points(
    evaluation: DesignEvaluation,
    *,
    ax: Axes | None = None,
    coordinates: Sequence[str] | None = None,
    units: Mapping[str, str] | None = None,
    title: str | None = None,
) -> Axes:
    """Draw a list of poses in the plane of two coordinates, coloured by local isotropy.

    Parameters
    ----------
    evaluation : DesignEvaluation
        From :func:`isoscale.evaluate_design` over the poses.
    ax : Axes, optional
        Where to draw; a new figure when None.
    coordinates : (str, str), optional
        The two pose coordinates of the plane; default ``("x", "y")`` where the poses have
        them, else their first two.
    units : mapping of str to str, optional
        The unit of each pose coordinate for the axis labels.
    title : str, optional
        Default (a new figure only): the GII.

    Returns
    -------
    Axes
        The poses as points (``gid="poses"``, viridis over [0, max local isotropy], with a
        colourbar), the list's path through them in order (``gid="path"``), the first poses of
        the smallest sigma_min (red "v", ``gid="sigma_min"``) and largest sigma_max (blue "^",
        ``gid="sigma_max"``). A pose listed twice is one point; the colour of the last drawn.
    """
    data = isotropy_along(evaluation)
    names = list(data.names)
    if coordinates is None:
        coordinates = ["x", "y"] if {"x", "y"} <= set(names) else names[:2]
    if len(coordinates) != 2 or len(set(coordinates)) != 2 or not set(coordinates) <= set(names):
        raise ValueError(f"coordinates must be two distinct pose coordinates of {names}, got {coordinates!r}")
    i, j = (names.index(name) for name in coordinates)
    created = ax is None
    if ax is None:
        _, ax = subplots(figsize=(5.6, 4.6))
    if not isinstance(ax, Axes):
        raise ValueError(f"ax must be a matplotlib Axes, got {ax!r}")
    x, y = data.poses[:, i], data.poses[:, j]
    ax.plot(x, y, color="0.7", lw=0.8, zorder=1, gid="path", label="the list, in order")
    vmax = data.maximum if data.maximum > 0 else 1.0
    points = ax.scatter(x, y, c=data.values, cmap="viridis", vmin=0.0, vmax=vmax, s=28, zorder=2)
    points.set_gid("poses")
    for index, marker, color, gid, label in (
        (data.sigma_min_index, "v", "#d62728", "sigma_min", f"smallest σmin = {data.sigma_min:.3g}"),
        (data.sigma_max_index, "^", "#1f77b4", "sigma_max", f"largest σmax = {data.sigma_max:.3g}"),
    ):
        ax.plot(
            [x[index]], [y[index]], linestyle="none", marker=marker, ms=11, color=color,
            mec="white", mew=1.2, label=label, gid=gid, zorder=5,
        )  # fmt: skip
    if set(coordinates) == {"x", "y"}:
        ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel(coordinate_label(coordinates[0], units))
    ax.set_ylabel(coordinate_label(coordinates[1], units))
    ax.figure.colorbar(points, ax=ax, label=COLORBAR_LABEL, shrink=0.9)
    ax.legend(fontsize="x-small", loc="best")
    if title is None and created:
        title = f"local isotropy at {data.index.size:,} poses, GII = {data.gii:.4f}"
    if title:
        ax.set_title(title, fontsize="medium")
    return ax
