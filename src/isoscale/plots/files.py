"""Pictures of study results written to PNG files (for the command line and reports)."""

from __future__ import annotations

import io
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only: no window, works without a display

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..evaluation import DesignEvaluation  # noqa: E402
from ..files import write_atomic  # noqa: E402
from ..optimizers import OptimizeResult  # noqa: E402
from ..studies import Study, SweepResult, evaluate_study  # noqa: E402
from ._ellipses import plot_force_ellipses  # noqa: E402
from ._isotropy import plot_isotropy_map  # noqa: E402
from ._mechanism import plot_mechanism  # noqa: E402
from ._sweep import plot_sweep  # noqa: E402

__all__ = ["evaluation_pictures", "optimum_pictures", "save_figure", "sweep_pictures"]


def save_figure(figure, path: str | Path, dpi: int = 120) -> Path:
    """Save ``figure`` as PNG atomically, then close it."""
    buffer = io.BytesIO()
    try:
        figure.savefig(buffer, format="png", dpi=dpi)
    finally:
        plt.close(figure)
    return write_atomic(path, buffer.getvalue())


def _figure_of(axes) -> plt.Figure:
    first = axes[0] if isinstance(axes, tuple) else np.ravel(axes)[0]
    return first.figure


def evaluation_pictures(study: Study, evaluation: DesignEvaluation, values: dict[str, float],
                        folder: Path, prefix: str = "") -> list[Path]:
    """Mechanism, local-isotropy map and force ellipses of one evaluated design.

    ``values`` are the design's [design] parameters (geometry and free actuator sizes).
    """
    model, workspace = study.model, study.workspace_grid()
    title = f"{study.title}: GII {evaluation.gii:.4f}"
    paths = [save_figure(_figure_of(plot_mechanism(model, evaluation.params, workspace=workspace, title=title)),
                         folder / f"{prefix}mechanism.png")]
    paths.append(save_figure(_figure_of(plot_isotropy_map(evaluation, workspace)), folder / f"{prefix}isotropy.png"))
    problem = study.problem(values)
    poses = [evaluation.pose_of_sigma_min, evaluation.pose_of_sigma_max]
    centre = {name: float(np.median(axis.values)) for name, axis in zip(workspace.names, workspace.axes)}
    poses.append(centre)
    ax = plot_force_ellipses(model, evaluation.params, poses, *problem.scalings(0))
    paths.append(save_figure(_figure_of(ax), folder / f"{prefix}ellipses.png"))
    return paths


def optimum_pictures(study: Study, result: OptimizeResult, folder: Path, prefix: str = "") -> list[Path]:
    """The pictures of :func:`evaluation_pictures` for an optimum."""
    values = {name: result.x[name] for name in study.design}
    return evaluation_pictures(study, evaluate_study(study, values), values, folder, prefix)


def sweep_pictures(study: Study, sweep: SweepResult, folder: Path, prefix: str = "",
                   params: Sequence[str] | None = None) -> list[Path]:
    """GII and optimal design parameters against the swept value."""
    variation = sweep.variations[0]
    axes = plot_sweep(variation.values, sweep.results, name=variation.path, log=variation.log,
                      params=list(params) if params is not None else list(study.design), model=study.model)
    return [save_figure(_figure_of(axes), folder / f"{prefix}sweep.png")]
