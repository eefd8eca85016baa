"""The optimum's GII and parameters against a swept value (the paper's Fig. 4, 7, 8)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from matplotlib.axes import Axes

from ..models import Model
from ..numerics.validation import check_finite
from ._common import as_model, display_name, is_angle_name, subplots

__all__ = ["plot_sweep"]

_STYLES = ("-", "--", ":", "-.")
_GII_GID = "sweep-gii"
_PARAM_GID = "sweep-param:"
_TWIN = "_isoscale_angle_axis"
_SIZES = "_isoscale_size_axis"


def _group(name: str, model: Model | None) -> str:
    """``"angle"``, ``"size"`` (a free actuator size: not a model parameter) or ``"geometry"``."""
    if model is not None:
        for coordinate in model.design_parameters:
            if coordinate.name == name:
                return "angle" if coordinate.kind == "angle" else "geometry"
        return "size"
    return "angle" if is_angle_name(name) else "geometry"


def _twin(par_ax: Axes, attribute: str, offset: bool) -> Axes:
    """The twin y axis of ``par_ax`` stored under ``attribute``, made on first use."""
    twin = getattr(par_ax, attribute, None)
    if twin is None:
        twin = par_ax.twinx()
        if offset:  # a second right-hand axis, moved out beside the first
            twin.spines["right"].set_position(("axes", 1.14))
        setattr(par_ax, attribute, twin)
    return twin


def _param_lines(ax: Axes):
    axes = [ax] + [getattr(ax, a) for a in (_TWIN, _SIZES) if hasattr(ax, a)]
    return [line for a in axes for line in a.get_lines() if (line.get_gid() or "").startswith(_PARAM_GID)]


def _axis_label(names: Sequence[str], units: Mapping[str, str], default_unit: str = "") -> str:
    found = {units.get(n, default_unit) for n in names}
    unit = found.pop() if len(found) == 1 else ""
    return "optimal " + ", ".join(display_name(n) for n in names) + (f" [{unit}]" if unit else "")


def _colour_of(ax: Axes, name: str) -> str:
    """The colour already used for parameter ``name`` on ``ax``, else the next free one."""
    used: dict[str, str] = {}
    for line in _param_lines(ax):
        used.setdefault(line.get_gid()[len(_PARAM_GID) :], line.get_color())
    if name in used:
        return used[name]
    return f"C{len(used) % 10}"


def plot_sweep(
    values,
    results: Sequence,
    *,
    name: str,
    log: bool = False,
    params: Sequence[str] | None = None,
    ax: Axes | Sequence[Axes] | None = None,
    label: str | None = None,
    model: Model | str | None = None,
    units: Mapping[str, str] | None = None,
) -> Axes | tuple[Axes, Axes]:
    """Draw the optimum's GII and design parameters against a swept value.

    Two panels sharing the x axis (the layout of the paper's Fig. 4): the GII
    of the optimum on top, the optimal design parameters below. Lengths use
    the lower panel's own y axis; angle parameters (e.g. theta0, in degrees)
    and free actuator sizes (parameters that are not the model's, on a log
    axis when they span more than a factor of 100) each get a y axis of their
    own on the right when drawn with others.

    Parameters
    ----------
    values : array_like, shape (k,)
        The swept value (e.g. ``r = tau_k / f``), one per result.
    results : sequence of OptimizeResult-like, length k
        Each with ``.fun`` (the GII) and ``.x`` (dict of parameter name to value).
    name : str
        Label of the swept value (the x axis).
    log : bool
        Logarithmic x axis.
    params : sequence of str, optional
        Parameters to draw below. Default: all of ``results[0].x`` (fixed ones
        such as the 3-RPR's ``l4`` included: pass ``params`` to choose).
        ``()`` draws the GII only.
    ax : Axes or (Axes, Axes), optional
        A pair ``(gii_axes, params_axes)`` (e.g. the tuple a previous call
        returned, to overlay curves), or one Axes for the GII only (then
        ``params`` must be None or empty). A new figure when None.
    label : str, optional
        Name of this curve set in the legends (e.g. "homogeneous actuators",
        "free actuators"); successive calls on the same axes get solid, dashed,
        dotted and dash-dot lines (the GII always black), a parameter keeps its colour.
    model : Model or str, optional
        To tell angle parameters (kind "angle") and free actuator sizes (not
        the model's parameters) from lengths; without it, names starting with
        "theta", "alpha" or "phi" are angles and the rest lengths.
    units : mapping of str to str, optional
        The unit of each parameter and of the swept value, for the axis labels
        (e.g. ``{"l1": "cm", "t1": "N*cm"}``, from :meth:`isoscale.Study.unit_of`).

    Returns
    -------
    Axes or (Axes, Axes)
        The GII Axes alone when no parameters are drawn, else both. The twin
        Axes, when made, are ``params_axes._isoscale_angle_axis`` (angles) and
        ``params_axes._isoscale_size_axis`` (actuator sizes).
    """
    units = dict(units or {})
    x = check_finite(values, "values")
    if x.ndim != 1 or x.size == 0:
        raise ValueError(f"values must be a non-empty 1-D array, got shape {x.shape}")
    results = list(results)
    if len(results) != x.size:
        raise ValueError(f"results must hold one result per value ({x.size}), got {len(results)}")
    if log and np.any(x <= 0):
        raise ValueError(f"values must be positive for log=True, got minimum {x.min():g}")
    for k, result in enumerate(results):
        if not hasattr(result, "fun") or not hasattr(result, "x"):
            raise ValueError(f"results[{k}] must have .fun and .x, got {type(result).__name__}")
    model = as_model(model) if model is not None else None
    gii = np.array([float(r.fun) for r in results])

    pair = ax is not None and not isinstance(ax, Axes)
    if params is None:
        if ax is not None and not pair:
            params = []
        else:
            params = list(results[0].x)
    params = list(params)
    for p in params:
        missing = [k for k, r in enumerate(results) if p not in r.x]
        if missing:
            raise ValueError(f"params: {p!r} is missing from results {missing[:5]}")

    if ax is None:
        if params:
            _, (gii_ax, par_ax) = subplots(2, 1, sharex=True, figsize=(6.4, 6.4), height_ratios=(1, 1.2))
        else:
            _, gii_ax = subplots(figsize=(6.4, 4))
            par_ax = None
    elif pair:
        assert not isinstance(ax, Axes)  # pair: not one Axes
        pieces = list(ax)
        if len(pieces) != 2 or not all(isinstance(a, Axes) for a in pieces):
            raise ValueError(f"ax must be one Axes or a pair (gii_axes, params_axes), got {ax!r}")
        gii_ax, par_ax = pieces
    else:
        if params:
            raise ValueError("ax must be a pair (gii_axes, params_axes) to draw params; got one Axes")
        gii_ax, par_ax = ax, None

    count = sum(1 for line in gii_ax.get_lines() if line.get_gid() == _GII_GID)
    style = _STYLES[count % len(_STYLES)]
    gii_ax.plot(x, gii, linestyle=style, marker="o", ms=4, color="black", label=label or "GII", gid=_GII_GID)
    gii_ax.set_ylabel("GII of the optimum")
    gii_ax.autoscale(enable=True, axis="y")
    gii_ax.relim()
    gii_ax.autoscale_view()
    gii_ax.set_ylim(bottom=0)
    gii_ax.grid(True, which="both", lw=0.4, alpha=0.4)
    if label is not None or count:
        gii_ax.legend(fontsize="small")
    bottom = gii_ax

    if par_ax is not None and params:
        groups = {
            group: [p for p in params if _group(p, model) == group] for group in ("geometry", "angle", "size")
        }
        axis_of: dict[str, Axes] = {}
        main = "geometry" if groups["geometry"] else ("angle" if groups["angle"] else "size")
        right = 0
        for group in ("geometry", "angle", "size"):
            if not groups[group]:
                continue
            if group == main:
                axis_of[group] = par_ax
            else:
                axis_of[group] = _twin(par_ax, _TWIN if group == "angle" else _SIZES, offset=right > 0)
                right += 1
        for p in params:
            group = _group(p, model)
            y = np.array([float(r.x[p]) for r in results])
            text = display_name(p)
            axis_of[group].plot(
                x,
                y,
                linestyle=style,
                marker=".",
                color=_colour_of(par_ax, p),
                label=f"{text}, {label}" if label else text,
                gid=_PARAM_GID + p,
            )
        for group, target in axis_of.items():
            target.set_ylabel(_axis_label(groups[group], units, "deg" if group == "angle" else ""))
        sizes = [float(r.x[p]) for r in results for p in groups["size"]]
        if sizes and min(sizes) > 0 and max(sizes) > 100 * min(sizes):
            axis_of["size"].set_yscale("log")
        par_ax.grid(True, which="both", lw=0.4, alpha=0.4)
        lines = _param_lines(par_ax)
        legend_ax = list(axis_of.values())[-1]  # the top one: "best" cannot see a twin's lines
        legend_ax.legend(
            handles=lines,
            fontsize="x-small",
            loc="upper center",
            bbox_to_anchor=(0.5, -0.16),
            ncols=min(3, len(lines)),
            frameon=False,
        )
        bottom = par_ax
        if log:
            par_ax.set_xscale("log")

    if log:
        gii_ax.set_xscale("log")
    bottom.set_xlabel(name)
    if bottom is not gii_ax and gii_ax.get_xlabel() == "":
        gii_ax.tick_params(labelbottom=False)
    return (gii_ax, par_ax) if par_ax is not None else gii_ax
