"""A workspace given as a list of poses (a file or inline): the grid's answer, to the last digit."""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import numpy as np
import pytest

from isoscale import DesignProblem, PoseList, certify_gii, evaluate_design, get_model
from isoscale.cli.main import main
from isoscale.grids import Axis
from isoscale.optimizers import optimize
from isoscale.optimizers.checkpoint import problem_fingerprint
from isoscale.studies import StudyError, evaluate_study, load_study, optimize_study
from isoscale.studies.runner import parse_variation, sweep_study

# A small 3-RPR problem (800 designs x 27 poses): the model has a design enclosure (cells).
AXES = {"x": (-5.0, 5.0), "y": (-5.0, 5.0), "theta": (-30.0, 30.0)}
WORKSPACE = {name: Axis.from_num(name, low, high, 3) for name, (low, high) in AXES.items()}
DESIGN = {
    "l1": Axis.from_num("l1", 2, 8, 5),
    "l2": Axis.from_num("l2", 2, 8, 5),
    "l3": Axis.from_num("l3", 2, 8, 4),
    "theta0": Axis.from_num("theta0", 20, 160, 8),
}

STUDY = """
title = "small 3-RPR"
units = {{ length = "{length}" }}

[mechanism]
model = "planar-3rpr"
fixed = {{ l4 = {l4} }}

[design]
l1 = {{ min = {low}, max = {high}, num = 5 }}
l2 = {{ min = {low}, max = {high}, num = 5 }}
l3 = {{ min = {low}, max = {high}, num = 4 }}
theta0 = {{ min = 20, max = 160, num = 8 }}

[workspace]
{workspace}

[task]
max = ["1 N", "5 N", "10 N*cm"]
rotation = 30
"""


def study_text(workspace: str, length: str = "cm") -> str:
    scale = {"cm": 1.0, "m": 0.01}[length]
    return STUDY.format(length=length, l4=20 * scale, low=2 * scale, high=8 * scale, workspace=workspace)


def grid_workspace(length: str = "cm") -> str:
    scale = {"cm": 1.0, "m": 0.01}[length]
    return "\n".join(
        f"{name} = {{ min = {low * (1 if name == 'theta' else scale):g}, "
        f"max = {high * (1 if name == 'theta' else scale):g}, num = 3 }}"
        for name, (low, high) in AXES.items()
    )


def grid_poses() -> np.ndarray:
    """The grid's 27 poses (cm, deg) in grid order."""
    return np.array(list(itertools.product([-5.0, 0.0, 5.0], [-5.0, 0.0, 5.0], [-30.0, 0.0, 30.0])))


def shuffled(poses: np.ndarray, seed: int = 7) -> np.ndarray:
    return poses[np.random.default_rng(seed).permutation(len(poses))]


def write_csv(path: Path, poses: np.ndarray, *, mm: bool = False) -> Path:
    """The poses in a CSV, columns in another order than the model's (theta, y, x)."""
    unit = " [mm]" if mm else ""
    scale = 10.0 if mm else 1.0
    lines = [f"theta,y{unit},x{unit}"]
    lines += [f"{t:g},{y * scale:g},{x * scale:g}" for x, y, t in poses]
    path.write_text("\n".join(lines) + "\n")
    return path


def problem(workspace) -> DesignProblem:
    return DesignProblem(get_model("planar-3rpr"), DESIGN, workspace, [1, 5, 10], 30, fixed={"l4": 20})


def same_best(first, second) -> None:
    assert first.success and second.success
    assert first.fun == second.fun  # to the last digit
    assert first.x == second.x
    assert first.best.sigma_min == second.best.sigma_min
    assert first.best.sigma_max == second.best.sigma_max


@pytest.fixture(scope="module")
def grid_problem() -> DesignProblem:
    return problem(WORKSPACE)


@pytest.fixture(scope="module")
def list_problem() -> DesignProblem:
    return problem(shuffled(grid_poses()))


@pytest.fixture
def studies(tmp_path) -> tuple[Path, Path]:
    """The same study twice: with the grid's axes, and with the grid's poses shuffled in a CSV."""
    grid = tmp_path / "grid.toml"
    grid.write_text(study_text(grid_workspace()))
    write_csv(tmp_path / "cycle.csv", shuffled(grid_poses()))
    listed = tmp_path / "list.toml"
    listed.write_text(study_text('poses = "cycle.csv"'))
    return grid, listed


# -- the library ---------------------------------------------------------------------------------
def test_a_shuffled_pose_array_is_a_pose_list_in_the_models_order(list_problem):
    assert isinstance(list_problem.workspace, PoseList)
    assert list_problem.workspace.names == ("x", "y", "theta")
    assert list_problem.poses.shape == (27, 3) and list_problem.workspace.duplicates == 0
    assert sorted(map(tuple, list_problem.poses)) == sorted(map(tuple, grid_poses()))


@pytest.mark.parametrize("method", ["culling", "cells", "exhaustive"])
def test_every_method_gives_the_grids_optimum_to_the_last_digit(grid_problem, list_problem, method):
    grid, listed = optimize(grid_problem, method), optimize(list_problem, method)
    same_best(grid, listed)
    assert grid.index == listed.index
    # The local isotropy at each pose: the same values, in the list's order.
    assert sorted(grid.local_isotropy) == sorted(listed.local_isotropy)


def test_evaluate_design_over_a_pose_list(grid_problem, list_problem):
    params = {"l1": 5.0, "l2": 2.0, "l3": 8.0, "theta0": 80.0, "l4": 20.0}
    grid = evaluate_design(
        get_model("planar-3rpr"), params, grid_problem.workspace, *grid_problem.scalings(0)
    )
    listed = evaluate_design(
        get_model("planar-3rpr"), params, list_problem.workspace, *list_problem.scalings(0)
    )
    assert (grid.gii, grid.sigma_min, grid.sigma_max) == (listed.gii, listed.sigma_min, listed.sigma_max)


def test_duplicated_poses_are_counted_and_change_no_gii(grid_problem):
    poses = grid_poses()
    repeated = np.concatenate([poses, poses[[3, 3, 11]]])
    doubled = problem(shuffled(repeated, seed=2))
    assert doubled.workspace.duplicates == 3 and doubled.workspace.size == 30
    same_best(optimize(grid_problem, "exhaustive"), optimize(doubled, "exhaustive"))


def test_a_pose_list_with_named_columns_in_another_order_is_reordered():
    poses = shuffled(grid_poses())
    theirs = PoseList(["theta", "y", "x"], poses[:, ::-1], "cycle.csv")
    assert np.array_equal(problem(theirs).poses, poses)
    assert repr(theirs) == "PoseList(theta, y, x; 27 poses from cycle.csv)"


def test_the_fingerprint_holds_the_poses_content(list_problem):
    options = {"method": "culling", "block_size": 100}
    poses = list_problem.poses.copy()
    same = problem(poses.copy())
    poses[13, 1] += 1e-9  # one coordinate of one pose
    moved = problem(poses)
    assert problem_fingerprint(same, options) == problem_fingerprint(list_problem, options)
    assert problem_fingerprint(moved, options) != problem_fingerprint(list_problem, options)
    grid = problem(WORKSPACE)
    assert problem_fingerprint(grid, options) != problem_fingerprint(list_problem, options)


def test_a_bad_pose_array_is_refused_by_row_and_column_without_printing_it():
    poses = np.zeros((5000, 3))
    poses[4321, 2] = np.nan
    with pytest.raises(ValueError) as caught:
        problem(poses)
    message = str(caught.value)
    assert "row 4321" in message and "'theta'" in message and len(message) < 200
    for bad, expected in (
        (np.zeros((5000, 2)), "shape (k, 3)"),
        ([[1.0, 2.0, 3.0], [1.0, 2.0]], "not a numeric table"),
        (np.zeros((0, 3)), "no pose"),
        ("cycle.csv", "an array of poses"),
    ):
        with pytest.raises(ValueError, match="workspace") as caught:
            problem(bad)
        assert expected in str(caught.value) and len(str(caught.value)) < 250


def test_certify_gii_refuses_a_pose_list(list_problem):
    with pytest.raises(ValueError, match="nothing lies between its poses"):
        certify_gii(list_problem, 0)


# -- studies and the command line ----------------------------------------------------------------
def _best(path: Path) -> dict:
    return json.loads(path.read_text())["best"]


def _same_json_best(first: dict, second: dict) -> None:
    for key in ("gii", "sigma_min", "sigma_max", "params", "index"):
        assert first[key] == second[key], key


def test_a_study_of_a_shuffled_csv_gives_the_grids_optimum(studies, tmp_path, capsys):
    grid, listed = studies
    assert main(["optimize", str(grid), "--quiet", "--json", str(tmp_path / "grid.json")]) == 0
    assert main(["optimize", str(listed), "--quiet", "--json", str(tmp_path / "list.json")]) == 0
    printed = capsys.readouterr().out
    assert "  workspace    27 poses from cycle.csv (no duplicate)\n" in printed
    _same_json_best(_best(tmp_path / "grid.json"), _best(tmp_path / "list.json"))
    echo = json.loads((tmp_path / "list.json").read_text())["study"]["workspace"]
    assert echo == {"poses": "cycle.csv", "count": 27, "duplicates": 0}
    assert json.loads((tmp_path / "grid.json").read_text())["study"]["workspace"]["x"] == [-5, 0, 5]


def test_a_csv_in_mm_in_a_metres_study_gives_the_same_answer(tmp_path):
    grid = tmp_path / "grid.toml"
    grid.write_text(study_text(grid_workspace("m"), "m"))
    write_csv(tmp_path / "cycle-mm.csv", shuffled(grid_poses()), mm=True)
    listed = tmp_path / "list.toml"
    listed.write_text(study_text('poses = "cycle-mm.csv"', "m"))
    assert np.array_equal(
        np.sort(load_study(listed).workspace.points(), axis=0),  # type: ignore[union-attr]
        np.sort(load_study(grid).workspace_grid().points(), axis=0),
    )
    same_best(optimize_study(load_study(grid)), optimize_study(load_study(listed)))


def test_inline_poses_and_their_duplicates(tmp_path, capsys):
    rows = [list(p) for p in shuffled(grid_poses())] + [[0.0, 0.0, 0.0], [5.0, -5.0, 30.0]]
    inline = ", ".join("[" + ", ".join(f"{v:g}" for v in row) + "]" for row in rows)
    path = tmp_path / "inline.toml"
    path.write_text(study_text(f"poses = [{inline}]"))
    study = load_study(path)
    assert study.workspace_summary() == "29 poses listed in [workspace] (2 duplicates)"
    out = tmp_path / "out.json"
    assert main(["optimize", str(path), "--quiet", "--json", str(out)]) == 0
    assert "  workspace    29 poses listed in [workspace] (2 duplicates)\n" in capsys.readouterr().out
    echo = json.loads(out.read_text())["study"]["workspace"]
    assert echo["count"] == 29 and echo["duplicates"] == 2 and echo["poses"][-1] == [5, -5, 30]
    assert main(["validate", str(path)]) == 0
    assert "  workspace    29 poses listed in [workspace] (2 duplicates)\n" in capsys.readouterr().out


def test_a_npy_file_of_the_poses(studies, tmp_path):
    grid, _ = studies
    np.save(tmp_path / "cycle.npy", shuffled(grid_poses(), seed=11))
    listed = tmp_path / "npy.toml"
    listed.write_text(study_text('poses = "cycle.npy"'))
    study = load_study(listed)
    assert study.workspace_summary() == "27 poses from cycle.npy (no duplicate)"
    assert "the pose file" in study.input_files()
    same_best(optimize_study(load_study(grid)), optimize_study(study))


def test_more_poses_than_the_limit_are_refused(monkeypatch):
    import isoscale.problem

    monkeypatch.setattr(isoscale.problem, "MAX_WORKSPACE_POSES", 26)
    with pytest.raises(ValueError, match="the workspace has 27 poses; at most 26"):
        problem(grid_poses())


def test_poses_and_axes_together_are_refused(tmp_path):
    path = tmp_path / "both.toml"
    path.write_text(study_text('poses = "cycle.csv"\nx = { min = -5, max = 5, num = 3 }'))
    with pytest.raises(StudyError, match="poses and the axes \\['x'\\] are both given"):
        load_study(path)


def test_evaluate_over_the_csv(studies, tmp_path, capsys):
    grid, listed = studies
    values = ["--set", "l1=5", "--set", "l2=2", "--set", "l3=8", "--set", "theta0=80"]
    assert main(["evaluate", str(grid), *values, "--json", str(tmp_path / "grid.json")]) == 0
    assert main(["evaluate", str(listed), *values, "--json", str(tmp_path / "list.json")]) == 0
    first, second = (json.loads((tmp_path / f"{n}.json").read_text())["design"] for n in ("grid", "list"))
    assert (first["gii"], first["sigma_min"], first["sigma_max"]) == (
        second["gii"],
        second["sigma_min"],
        second["sigma_max"],
    )
    values_dict = {"l1": 5.0, "l2": 2.0, "l3": 8.0, "theta0": 80.0}
    assert evaluate_study(load_study(listed), values_dict).gii == first["gii"]


def test_a_sweep_over_the_csv(studies):
    grid, listed = studies
    variation = [parse_variation("task.max[2]=5 N*cm,20 N*cm")]
    on_grid, on_list = (sweep_study(load_study(path), variation) for path in (grid, listed))
    for first, second in zip(on_grid.results, on_list.results, strict=True):
        same_best(first, second)


def test_the_sweep_command_over_the_csv(studies, tmp_path, capsys):
    _, listed = studies
    out = tmp_path / "sweep.json"
    assert main(["sweep", str(listed), "--vary", "task.max[2]=5:20:2", "--quiet", "--json", str(out)]) == 0
    assert "  workspace    27 poses from cycle.csv (no duplicate)\n" in capsys.readouterr().out
    document = json.loads(out.read_text())
    assert document["study"]["workspace"] == {"poses": "cycle.csv", "count": 27, "duplicates": 0}
    assert all(step["success"] for step in document["results"])


def test_a_resumed_checkpoint_over_the_csv_gives_the_grids_optimum(studies, tmp_path):
    grid, listed = studies
    out, again, checkpoint = tmp_path / "first.json", tmp_path / "again.json", tmp_path / "run.json"
    args = ["optimize", str(listed), "--quiet", "--block-size", "100", "--checkpoint", str(checkpoint)]
    assert main([*args, "--json", str(out)]) == 0
    written = checkpoint.read_bytes()
    assert main([*args, "--json", str(again)]) == 0
    resumed = json.loads(again.read_text())
    assert resumed["stats"]["resumed"] == resumed["stats"]["blocks"] == 8
    assert checkpoint.read_bytes() == written
    assert main(["optimize", str(grid), "--quiet", "--json", str(tmp_path / "grid.json")]) == 0
    _same_json_best(_best(tmp_path / "grid.json"), resumed["best"])
    _same_json_best(_best(out), resumed["best"])
    # One pose moved in the file: the checkpoint is another run's, refused.
    csv = tmp_path / "cycle.csv"
    csv.write_text(csv.read_text().replace(",5,5\n", ",5,4.5\n", 1))
    assert main([*args]) == 2


@pytest.mark.slow
def test_two_dask_workers_over_the_csv(studies, tmp_path):
    pytest.importorskip("distributed")
    grid, listed = studies
    assert main(["optimize", str(grid), "--quiet", "--json", str(tmp_path / "grid.json")]) == 0
    # "auto" runs the 3-RPR's cells by blocks on the workers; Culling by blocks as asked.
    for method, runs in (("auto", "cells by"), ("culling", "culling by")):
        out = tmp_path / f"list-{method}.json"
        argv = ["optimize", str(listed), "--quiet", "--workers", "2", "--block-size", "100"]
        assert main([*argv, "--method", method, "--json", str(out)]) == 0
        result = json.loads(out.read_text())
        assert runs in result["stats"]["method"]
        _same_json_best(_best(tmp_path / "grid.json"), result["best"])


def test_certify_on_a_pose_list_is_refused_with_exit_2(studies, capsys):
    _, listed = studies
    values = ["--set", "l1=5", "--set", "l2=2", "--set", "l3=8", "--set", "theta0=80"]
    assert main(["certify", str(listed), *values]) == 2
    err = capsys.readouterr().err
    assert "a list of 27 poses from cycle.csv" in err and "nothing to certify" in err
    assert main(["optimize", str(listed), "--quiet", "--certify"]) == 2
    assert "--certify: the workspace is a list of 27 poses" in capsys.readouterr().err


def test_no_output_may_replace_the_pose_file(studies, capsys):
    _, listed = studies
    assert main(["optimize", str(listed), "--quiet", "--json", str(listed.parent / "cycle.csv")]) == 2
    assert "is the pose file" in capsys.readouterr().err


def test_a_bad_csv_row_is_refused_by_file_row_and_column(tmp_path, capsys):
    write_csv(tmp_path / "cycle.csv", grid_poses())
    csv = tmp_path / "cycle.csv"
    lines = csv.read_text().splitlines()
    lines[5] = "0,nope,5"
    csv.write_text("\n".join(lines) + "\n")
    path = tmp_path / "list.toml"
    path.write_text(study_text('poses = "cycle.csv"'))
    with pytest.raises(StudyError) as caught:
        load_study(path)
    message = str(caught.value)
    assert "cycle.csv, line 6, column 'y': 'nope' is not a number" in message, message
    assert "workspace.poses" in message and len(message) < 400


# -- pictures ------------------------------------------------------------------------------------
def test_the_isotropy_picture_of_a_pose_list_is_along_the_list(list_problem):
    matplotlib = pytest.importorskip("matplotlib")
    matplotlib.use("Agg")
    from isoscale import plots

    params = {"l1": 5.0, "l2": 2.0, "l3": 8.0, "theta0": 80.0, "l4": 20.0}
    evaluation = evaluate_design(
        get_model("planar-3rpr"), params, list_problem.workspace, *list_problem.scalings(0)
    )
    with plots.offscreen():
        ax = plots.plot_isotropy_along(evaluation)
    lines = {line.get_gid(): line for line in ax.get_lines()}
    assert set(lines) == {"isotropy", "sigma_min", "sigma_max", "gii"}
    assert np.array_equal(lines["isotropy"].get_xdata(), np.arange(27))
    assert np.array_equal(lines["isotropy"].get_ydata(), evaluation.local_isotropy)
    at_min = int(lines["sigma_min"].get_xdata()[0])
    assert (
        dict(zip(("x", "y", "theta"), list_problem.poses[at_min], strict=True))
        == evaluation.worst_poses["sigma_min"]
    )
    assert lines["gii"].get_ydata()[0] == evaluation.gii
    assert "27 poses" in ax.get_title() and f"{evaluation.gii:.4f}" in ax.get_title()


def test_optimize_and_evaluate_draw_their_pictures_of_a_pose_list(studies, tmp_path, capsys):
    pytest.importorskip("matplotlib")
    _, listed = studies
    folder = tmp_path / "pictures"
    assert main(["optimize", str(listed), "--quiet", "--plot", str(folder)]) == 0
    assert sorted(p.name for p in folder.iterdir()) == ["ellipses.png", "isotropy.png", "mechanism.png"]
    values = ["--set", "l1=5", "--set", "l2=2", "--set", "l3=8", "--set", "theta0=80"]
    assert main(["evaluate", str(listed), *values, "--plot", str(tmp_path / "again")]) == 0
    assert (tmp_path / "again" / "isotropy.png").stat().st_size > 1000
    capsys.readouterr()
    assert main(["evaluate", str(listed), *values, "--plot", str(folder), "--map", "x", "y"]) == 2
    assert "--map: the workspace is a list of poses" in capsys.readouterr().err


def test_the_poses_in_their_plane_coloured_by_local_isotropy(list_problem):
    matplotlib = pytest.importorskip("matplotlib")
    matplotlib.use("Agg")
    from isoscale import plots

    params = {"l1": 5.0, "l2": 2.0, "l3": 8.0, "theta0": 80.0, "l4": 20.0}
    evaluation = evaluate_design(
        get_model("planar-3rpr"), params, list_problem.workspace, *list_problem.scalings(0)
    )
    with plots.offscreen():
        ax = plots.plot_isotropy_points(evaluation, units={"x": "cm", "y": "cm"})
    (points,) = [c for c in ax.collections if c.get_gid() == "poses"]
    assert np.array_equal(points.get_offsets(), list_problem.poses[:, :2])
    assert np.array_equal(points.get_array(), evaluation.local_isotropy)
    lines = {line.get_gid(): line for line in ax.get_lines()}
    assert np.array_equal(lines["path"].get_xdata(), list_problem.poses[:, 0])
    low = (lines["sigma_min"].get_xdata()[0], lines["sigma_min"].get_ydata()[0])
    assert low == (evaluation.worst_poses["sigma_min"]["x"], evaluation.worst_poses["sigma_min"]["y"])
    assert ax.get_xlabel() == "x [cm]" and "27 poses" in ax.get_title()
    with pytest.raises(ValueError, match="two distinct pose coordinates"):
        plots.plot_isotropy_points(evaluation, coordinates=("x", "z"))


def test_repeats_are_counted_exactly_as_numpy_unique_counts_them(rng):
    from isoscale.grids import _repeats

    for _ in range(100):
        count = int(rng.integers(1, 40))
        poses = rng.integers(-2, 3, (count, 3)).astype(float)
        poses[rng.random(poses.shape) < 0.2] *= -1.0  # -0.0 is the pose 0.0
        assert _repeats(poses) == count - np.unique(poses + 0.0, axis=0).shape[0]
    assert PoseList(["x"], [[0.0], [-0.0]]).duplicates == 1


def test_the_scara_cycle_example_is_the_exhaustive_optimum():
    from isoscale import load_study
    from isoscale.optimizers import cull, exhaustive_search

    study = load_study(Path(__file__).resolve().parents[1] / "examples" / "scara-pick-and-place.toml")
    problem = study.problem()
    assert problem.workspace.size == 33 and problem.workspace.duplicates == 9
    culled, exhaustive = cull(problem), exhaustive_search(problem)
    assert (culled.index, culled.fun) == (exhaustive.index, exhaustive.fun)
    assert culled.x == {"a1": 1.2, "a2": 1.15, "t2": 130.0}
