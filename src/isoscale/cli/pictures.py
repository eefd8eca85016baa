"""The pictures of the study commands: what to draw for a result, drawn offscreen into PNG files."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from ..evaluation import DesignEvaluation, evaluate_design
from ..formatting import shown
from ..grids import Grid, PoseList
from ..models import Model
from ..optimizers import OptimizeResult
from ..studies import Study, SweepResult, evaluate_study
from .base import InputError

__all__ = [
    "DESIGN_PICTURES",
    "SWEEP_PICTURES",
    "PictureOptions",
    "check_pictures",
    "evaluation_pictures",
    "optimum_pictures",
    "sweep_pictures",
]

#: The files ``--plot`` may write for one design (optimize, evaluate) and for a sweep.
DESIGN_PICTURES = ("mechanism.png", "isotropy.png", "ellipses.png")
SWEEP_PICTURES = ("sweep.png",)


class PictureOptions(NamedTuple):
    """What the pictures of one design show: ``--map`` and ``--plane``.

    Attributes
    ----------
    map_axes : (str, str) or None
        The workspace axes of the isotropy map; None: all of a 2- or 3-axis
        workspace, else the two with the most values.
    plane : (str, str) or None
        The task coordinates of the force ellipses' plane; None: the first two.
    isotropy_map, ellipses : bool
        Whether the isotropy map and the force ellipses can be drawn (a workspace with
        two axes of several values; a model with two task coordinates).
    """

    map_axes: tuple[str, str] | None = None
    plane: tuple[str, str] | None = None
    isotropy_map: bool = True
    ellipses: bool = True


def check_pictures(
    study: Study, map_axes: Sequence[str] | None = None, plane: Sequence[str] | None = None
) -> PictureOptions:
    """What the pictures of one design of ``study`` show, checked before any work.

    Raises
    ------
    InputError
        ``--map`` or ``--plane`` (``map_axes``, ``plane``) that cannot be drawn.
    """
    options = PictureOptions()
    tasks = [c.name for c in study.model.task_coordinates]
    if isinstance(study.workspace, PoseList):  # no axes to map: the isotropy along the list
        if map_axes is not None:
            raise InputError(
                "--map: the workspace is a list of poses, not a grid of axes: its isotropy picture "
                "is the local isotropy along the list (leave out --map)"
            )
        map_axes = None
        several = names = list(study.model.pose_names)
    else:
        names = list(study.workspace)
        several = [name for name, axis in study.workspace.items() if len(axis) > 1]
    if map_axes is not None:
        if len(set(map_axes)) != 2 or not set(map_axes) <= set(names):
            raise InputError(f"--map needs two distinct workspace axes of {names}, got {list(map_axes)}")
        single = [name for name in map_axes if name not in several]
        if single:
            raise InputError(
                f"--map: {single} have one value in [workspace]: map two of its axes of several values, {several}"
            )
        options = options._replace(map_axes=(map_axes[0], map_axes[1]))
    elif len(several) < 2:
        options = options._replace(isotropy_map=False)
    if plane is not None:
        if len(set(plane)) != 2 or not set(plane) <= set(tasks):
            raise InputError(f"--plane needs two distinct task coordinates of {tasks}, got {list(plane)}")
        options = options._replace(plane=(plane[0], plane[1]))
    elif len(tasks) < 2:
        options = options._replace(ellipses=False)
    return options


def _save(draw: Callable[[], Any], path: Path) -> Path:
    """Draw offscreen (no pyplot state) and save the figure atomically."""
    from .. import plots

    with plots.offscreen():
        axes = draw()
    return plots.save_figure(axes, path)


def _has_geometry(model: Model) -> bool:
    return model.draws_in_plane


def _has_spatial_geometry(model: Model) -> bool:
    return type(model).spatial_geometry is not Model.spatial_geometry


def evaluation_pictures(
    study: Study, evaluation: DesignEvaluation, folder: Path, options: PictureOptions | None = None
) -> list[Path]:
    """Mechanism, local-isotropy map and force ellipses of one evaluated design of ``study``.

    The force ellipses are drawn at the poses of sigma_min and sigma_max and at
    the workspace centre (for a list of poses: its middle pose; the isotropy picture is then
    the local isotropy along the list, the mechanism's dashed box the poses' bounds). A model without :meth:`~isoscale.Model.geometry`
    gets no mechanism picture (with a warning); the others are drawn all the same.
    """
    from .. import plots, visuals
    from ..models.serial_chain import SerialChain

    model, workspace, units = study.model, study.workspace_poses(), study.units_by_name()
    problem = study.problem({name: evaluation.params[name] for name in study.design})
    params = {name: evaluation.params[name] for name in model.design_names}
    if isinstance(workspace, PoseList):  # the middle pose of the list
        centre = workspace.point(workspace.size // 2)
        outline: Grid | dict[str, tuple[float, float]] = visuals.workspace_bounds(workspace)
    else:
        centre = {
            name: float(np.median(axis.values))
            for name, axis in zip(workspace.names, workspace.axes, strict=True)
        }
        outline = workspace
    poses = [evaluation.worst_poses["sigma_min"], evaluation.worst_poses["sigma_max"], centre]
    title = f"{shown(study.title, quote=False, limit=80)}: GII {evaluation.gii:.4f}"
    paths = []
    if _has_geometry(model):
        paths.append(
            _save(
                lambda: plots.plot_mechanism(model, params, workspace=outline, title=title, units=units),
                folder / DESIGN_PICTURES[0],
            )
        )
    elif isinstance(model, SerialChain) or _has_spatial_geometry(model):
        draw: Callable[..., Any] = (
            plots.plot_chain if isinstance(model, SerialChain) else plots.plot_spatial_mechanism
        )
        pose = evaluation.worst_poses["sigma_min"]
        paths.append(
            _save(
                lambda: draw(
                    model,
                    params,
                    pose,
                    title=f"{title}\nat the pose of sigma_min",
                    length_unit=study.units.unit_of("length"),
                ),
                folder / DESIGN_PICTURES[0],
            )
        )
    else:
        print(f"  warning      model {model.name!r} has no geometry(): no mechanism picture")
    options = options or PictureOptions()
    if isinstance(workspace, PoseList):
        # (no grid to map: the local isotropy against the pose number, and in x-y)
        paths.append(_save(lambda: _isotropy_along(evaluation, units), folder / DESIGN_PICTURES[1]))
    else:
        paths += _isotropy_map(study, evaluation, workspace, problem, options, folder)
    if options.ellipses:
        paths.append(
            _save(
                lambda: plots.plot_force_ellipses(
                    model, params, poses, *problem.scalings(0), coordinates=options.plane
                ),
                folder / DESIGN_PICTURES[2],
            )
        )
    else:
        print("  pictures     no force ellipses: the model has fewer than two task coordinates")
    return paths


def _isotropy_along(evaluation: DesignEvaluation, units: dict[str, str]) -> Any:
    """The local isotropy along a list of poses; beside it, where the poses have x and y, the
    poses in that plane coloured by it."""
    from .. import plots

    if not {"x", "y"} <= set(evaluation.worst_poses["sigma_min"]):
        return plots.plot_isotropy_along(evaluation)
    figure, (along, plane) = plots.subplots(1, 2, figsize=(12.0, 4.4), width_ratios=(3, 2))
    plots.plot_isotropy_along(evaluation, ax=along, title="")
    plots.plot_isotropy_points(evaluation, ax=plane, units=units, title="")
    status = "" if evaluation.feasible else f" ({evaluation.status})"
    figure.suptitle(
        f"local isotropy at {len(evaluation.local_isotropy):,} poses, GII = {evaluation.gii:.4f}{status}",
        fontsize="medium",
    )
    return along


def _isotropy_map(
    study: Study,
    evaluation: DesignEvaluation,
    workspace: Grid,
    problem: Any,
    options: PictureOptions,
    folder: Path,
) -> list[Path]:
    """The local-isotropy map of an evaluated design over a workspace grid (none with fewer than
    two axes of several values)."""
    from .. import plots, visuals

    model, units = study.model, study.units_by_name()
    params = {name: evaluation.params[name] for name in model.design_names}
    mapped, mapped_evaluation = workspace, evaluation
    if not options.isotropy_map:
        print("  pictures     no isotropy map: the workspace has fewer than two axes of several values")
        return []
    if options.map_axes is not None or sum(len(axis) > 1 for axis in workspace.axes) > 3:
        # Two axes mapped, the others held at the pose of sigma_min.
        mapped = visuals.map_workspace(workspace, evaluation.worst_poses["sigma_min"], options.map_axes)
        mapped_evaluation = evaluate_design(model, params, mapped, *problem.scalings(0))
        held = [axis.name for axis in mapped.axes if len(axis) == 1]
        print(f"  pictures     isotropy map with {', '.join(held)} held at the pose of sigma_min")
    return [
        _save(
            lambda: plots.plot_isotropy_map(mapped_evaluation, mapped, units=units),
            folder / DESIGN_PICTURES[1],
        )
    ]


def optimum_pictures(
    study: Study, result: OptimizeResult, folder: Path, options: PictureOptions | None = None
) -> list[Path]:
    """The pictures of :func:`evaluation_pictures` for an optimum.

    The optimum's value at every pose is the run's (``result.local_isotropy``); only a run that
    did not keep it has the design evaluated again."""
    if result.local_isotropy is None:
        evaluation = evaluate_study(study, {name: result.x[name] for name in study.design})
    else:
        best = result.best
        evaluation = DesignEvaluation(
            params=dict(best.params),
            gii=best.gii,
            sigma_min=best.sigma_min,
            sigma_max=best.sigma_max,
            worst_poses=best.worst_poses,
            status=best.status,
            poses=study.workspace_poses().points(),
            local_isotropy=result.local_isotropy,
        )
    return evaluation_pictures(study, evaluation, folder, options)


def sweep_pictures(study: Study, sweep: SweepResult, folder: Path) -> list[Path]:
    """GII and optimal design parameters against the swept value (steps with an optimum only)."""
    from .. import plots

    variation = sweep.variations[0]
    found = [k for k, result in enumerate(sweep.results) if result.success]
    if not found:
        print("  pictures     none: no step of the sweep has a feasible design")
        return []
    names = list(study.design)
    return [
        _save(
            lambda: plots.plot_sweep(
                variation.values[found],
                [sweep.results[k] for k in found],
                name=variation.label,
                log=variation.log,
                params=names,
                model=study.model,
                units=study.units_by_name(),
            ),
            folder / SWEEP_PICTURES[0],
        )
    ]
