"""Shared helpers of the plotting functions."""

from __future__ import annotations

import contextlib
import contextvars
import io
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from ..files import write_atomic
from ..models import Model, get_model
from ..models.base import Coordinate

if TYPE_CHECKING:
    from mpl_toolkits.mplot3d import Axes3D

#: Display names of coordinates: Greek letters for the paper's angle names.
_GREEK = {"theta": "θ", "theta0": "θ0", "alpha": "α", "phi": "φ"}


def as_model(model: Model | str) -> Model:
    """``model`` itself, or the registered model of that name."""
    if isinstance(model, Model):
        return model
    if isinstance(model, str):
        return get_model(model)
    raise ValueError(f"model must be a Model or a registered model name, got {model!r}")


_OFFSCREEN = contextvars.ContextVar("isoscale_offscreen", default=False)


@contextlib.contextmanager
def offscreen() -> Iterator[None]:
    """Figures made inside are plain :class:`~matplotlib.figure.Figure` objects.

    They are not registered with pyplot, so no window opens, the backend of a
    notebook or application is left alone and nothing needs closing: for
    writing files (:func:`save_figure`) from scripts, servers and threads.
    """
    token = _OFFSCREEN.set(True)
    try:
        yield
    finally:
        _OFFSCREEN.reset(token)


def subplots(
    nrows: int = 1, ncols: int = 1, *, figsize: tuple[float, float] = (6.4, 4.8), **kwargs: Any
) -> tuple[Figure, Any]:
    """A new constrained-layout figure and its Axes, as :func:`matplotlib.pyplot.subplots`.

    Inside :func:`offscreen` the figure is not registered with pyplot.
    """
    if _OFFSCREEN.get():
        figure = Figure(figsize=figsize, layout="constrained")
        return figure, figure.subplots(nrows, ncols, **kwargs)
    import matplotlib.pyplot as plt  # only for figures a user shows: pyplot picks a backend

    return plt.subplots(nrows, ncols, figsize=figsize, layout="constrained", **kwargs)


def figure_of(drawn: Figure | Axes | Any) -> Figure:
    """The figure of what a plotting function returned: an Axes, a tuple or array of them."""
    if isinstance(drawn, Figure):
        return drawn
    first = drawn if isinstance(drawn, Axes) else np.ravel(np.asarray(drawn, dtype=object))[0]
    figure = first.figure
    return figure.figure if not isinstance(figure, Figure) else figure  # a subfigure's parent


def save_figure(figure: Figure | Axes | Any, path: str | Path, dpi: int = 120) -> Path:
    """Save a figure (or the figure of returned Axes) as PNG atomically, then close it in pyplot."""
    figure = figure_of(figure)
    buffer = io.BytesIO()
    try:
        figure.savefig(buffer, format="png", dpi=dpi)
    finally:
        if getattr(figure.canvas, "manager", None) is not None:  # a pyplot figure: release it
            import matplotlib.pyplot as plt

            plt.close(figure)
    return write_atomic(path, buffer.getvalue())


def new_axes(ax: Axes | None, figsize: tuple[float, float] = (6.4, 4.8)) -> Axes:
    """``ax``, or the Axes of a new figure."""
    if ax is None:
        _, ax = subplots(figsize=figsize)
        return ax
    if not isinstance(ax, Axes):
        raise ValueError(f"ax must be a matplotlib Axes or None, got {ax!r}")
    return ax


def display_name(name: str) -> str:
    return _GREEK.get(name, name)


def is_angle_name(name: str) -> bool:
    """Heuristic for names without a model: the library's angles are theta*, alpha, phi."""
    return name.startswith(("theta", "alpha", "phi"))


def coordinate_label(coordinate: Coordinate | str, units: Mapping[str, str] | None = None) -> str:
    """An axis label: the coordinate's name with its unit, ``"x [cm]"``.

    The unit comes from ``units`` (by name, e.g. a study's units); without
    one an angle is labelled "[deg]" and a length by its name alone, since
    the models work in any length unit.
    """
    if isinstance(coordinate, Coordinate):
        name, angle = coordinate.name, coordinate.kind == "angle"
    else:
        name, angle = coordinate, is_angle_name(coordinate)
    unit = (units or {}).get(name) or ("deg" if angle else "")
    return f"{display_name(name)} [{unit}]" if unit else display_name(name)


def format_pose(names, values) -> str:
    """``"x=0, y=10, θ=-30°"``."""
    parts = []
    for name, value in zip(names, values, strict=True):
        suffix = "°" if is_angle_name(name) else ""
        parts.append(f"{display_name(name)}={value:g}{suffix}")
    return ", ".join(parts)


def axes_3d(ax: Axes | None) -> Axes3D:
    """``ax`` checked to be a 3-D Axes, or a new figure's when None."""
    from mpl_toolkits.mplot3d import Axes3D

    if ax is None:
        _, ax = subplots(figsize=(6.0, 5.5), subplot_kw={"projection": "3d"})
    if not isinstance(ax, Axes3D):
        raise ValueError(f"ax must be a 3-D Axes (projection='3d'), got {type(ax).__name__}")
    return ax


def equal_scales_3d(ax: Any, points: np.ndarray, length_unit: str | None) -> None:
    """Limits with equal scales on the three axes around ``points`` (k, 3), so shapes keep their
    proportions, and the axes labelled x, y, z in ``length_unit``."""
    centre = (points.max(axis=0) + points.min(axis=0)) / 2
    half = 0.6 * (float(np.ptp(points, axis=0).max()) or 1.0)
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    for setter, name in ((ax.set_xlabel, "x"), (ax.set_ylabel, "y"), (ax.set_zlabel, "z")):
        setter(coordinate_label(name, {name: length_unit} if length_unit else None))
