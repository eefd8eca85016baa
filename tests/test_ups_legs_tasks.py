"""ups-legs with a task given as a list of rows: columns of the spatial rows, finite differences,
named sets, permutations, the compiled kernel and its enclosure, studies and bad lists."""

import json

import numpy as np
import pytest

from isoscale import evaluate_design
from isoscale.cli.main import main
from isoscale.models import UpsLegs
from isoscale.models.ups_legs import rotation_rpy
from isoscale.optimizers import optimize
from isoscale.studies import StudyError, load_study
from isoscale.testing import check_model

FOUR_ROWS = ["f_x", "f_y", "f_z", "tau_z"]
# Four legs of a pick-and-place platform (x, y, z and yaw; roll and pitch held), the platform
# points twisted by "tw" about the vertical so that yaw has a lever arm.
QUAD = {
    "base": [["rb", 0, 0], [0, "rb", 0], ["-rb", 0, 0], [0, "-rb", 0.05]],
    "platform": [[0.1, "tw", 0], ["-tw", 0.1, 0], [-0.1, "-tw", 0.02], ["tw", -0.1, 0]],
}
QUAD_DESIGN = np.array([0.4, 0.06])  # rb, tw
# (Twisted in turn one way and the other: four legs all twisted alike have proportional z and yaw
# columns at the centre pose.)
STUDY = """\
title = "Four legs, x y z yaw"
units = {{ length = "m" }}

[mechanism]
model = "ups-legs"
task = {task}
base = [["rb", 0, 0], [0, "rb", 0], ["-rb", 0, 0], [0, "-rb", 0]]
platform = [[0.1, "tw", 0], ["tw", 0.1, 0], [-0.1, "-tw", 0], ["-tw", -0.1, 0]]
leg_min = 0.2
leg_max = 0.8

[design]
rb = {{ min = 0.2, max = 0.6, step = 0.05 }}
tw = {{ min = 0.0, max = 0.1, step = 0.01 }}

[workspace]
x = {{ min = -0.1, max = 0.1, num = 3 }}
y = {{ min = -0.1, max = 0.1, num = 3 }}
z = {{ min = 0.4, max = 0.6, num = 3 }}
yaw = {{ min = -30, max = 30, num = 3 }}

[task]
max = {task_max}

[actuators]
max = ["200 N", "200 N", "200 N", "200 N"]
"""


def _study_text(task=FOUR_ROWS, task_max=("100 N", "100 N", "100 N", "10 N*m")):
    return STUDY.format(task=json.dumps(task), task_max=json.dumps(list(task_max)))


def _poses(rng, count):
    """Poses x y z yaw (deg)."""
    return np.column_stack(
        [rng.uniform(-0.1, 0.1, (count, 2)), rng.uniform(0.3, 0.6, count), rng.uniform(-40, 40, count)]
    )


def _spatial(poses):
    """x y z yaw as x y z roll pitch yaw with roll = pitch = 0."""
    return np.column_stack([poses[:, :3], np.zeros((len(poses), 2)), poses[:, 3]])


def test_four_rows_are_columns_of_the_spatial_rows_at_level_poses():
    legs, spatial = UpsLegs(**QUAD, task=FOUR_ROWS), UpsLegs(**QUAD)
    assert legs.matrix_shape == (4, 4) and legs.pose_names == ("x", "y", "z", "yaw")
    assert [c.name for c in legs.task_coordinates] == FOUR_ROWS
    assert [c.kind for c in legs.task_coordinates] == ["force"] * 3 + ["torque"]
    assert legs.option_values["task"] == FOUR_ROWS and "f_x" in repr(legs)
    poses = _poses(np.random.default_rng(1), 40)
    matrix, valid = legs.design_matrix(QUAD_DESIGN, poses)
    full, full_valid = spatial.design_matrix(QUAD_DESIGN, _spatial(poses))
    assert valid.all()
    np.testing.assert_array_equal(valid, full_valid)
    np.testing.assert_array_equal(matrix, full[..., [0, 1, 2, 5]])


def test_four_rows_against_finite_differences_of_the_leg_lengths():
    legs = UpsLegs(**QUAD, task=FOUR_ROWS)
    base, local, _, _ = legs.points(QUAD_DESIGN)

    def lengths(t, yaw):  # yaw in radians, roll = pitch = 0
        return np.linalg.norm(t + local @ rotation_rpy(0.0, 0.0, yaw).T - base, axis=-1)

    step = 1e-6
    for pose in _poses(np.random.default_rng(2), 15):
        matrix, valid = legs.design_matrix(QUAD_DESIGN, pose)
        assert valid
        t, yaw = pose[:3], np.deg2rad(pose[3])
        for j in range(3):  # d|L_i|/dx = u_i . e_x, ...
            e = np.eye(3)[j] * step
            numeric = (lengths(t + e, yaw) - lengths(t - e, yaw)) / (2 * step)
            np.testing.assert_allclose(matrix[:, j], numeric, atol=1e-8)
        # d|L_i|/d(yaw) per radian = ((R p_i) x u_i)_z
        numeric = (lengths(t, yaw + step) - lengths(t, yaw - step)) / (2 * step)
        np.testing.assert_allclose(matrix[:, 3], numeric, atol=1e-8)
        assert np.abs(matrix[:, 3]).max() > 1e-3  # the twist gives yaw a lever arm


def test_the_named_tasks_are_their_lists_to_the_last_digit():
    rng = np.random.default_rng(3)
    spatial_poses = np.column_stack([_poses(rng, 30)[:, :3], rng.uniform(-30, 30, (30, 3))])
    designs = np.array([QUAD_DESIGN, [0.3, 0.0], [0.55, 0.1]])
    cases = [
        ("position", ["f_x", "f_y", "f_z"], spatial_poses[:, :3]),
        ("spatial", ["f_x", "f_y", "f_z", "tau_x", "tau_y", "tau_z"], spatial_poses),
    ]
    for name, rows, poses in cases:
        named, listed = UpsLegs(**QUAD, task=name), UpsLegs(**QUAD, task=rows)
        assert named.pose_coordinates == listed.pose_coordinates
        assert named.task_coordinates == listed.task_coordinates
        a, b = named.design_matrix(designs[:, None], poses), listed.design_matrix(designs[:, None], poses)
        np.testing.assert_array_equal(a[1], b[1])
        np.testing.assert_array_equal(a[0], b[0])


@pytest.mark.slow
def test_the_compiled_named_tasks_are_their_lists_to_the_last_digit():
    rng = np.random.default_rng(3)
    spatial_poses = np.column_stack([_poses(rng, 30)[:, :3], rng.uniform(-30, 30, (30, 3))])
    designs = np.array([QUAD_DESIGN, [0.3, 0.0], [0.55, 0.1]])
    cases = [
        ("position", ["f_x", "f_y", "f_z"], spatial_poses[:, :3]),
        ("spatial", ["f_x", "f_y", "f_z", "tau_x", "tau_y", "tau_z"], spatial_poses),
    ]
    for name, rows, poses in cases:
        named, listed = UpsLegs(**QUAD, task=name), UpsLegs(**QUAD, task=rows)
        (kernel, named_options), (_, listed_options) = named.compiled(), listed.compiled()
        assert len(listed_options) == len(named_options) + 1 + len(rows)
        out_a, out_b = np.empty(named.matrix_shape), np.empty(listed.matrix_shape)
        for design in designs:
            for pose in poses:
                assert kernel(design, pose, named_options, out_a) == kernel(
                    design, pose, listed_options, out_b
                )
                np.testing.assert_array_equal(out_a, out_b)


def test_a_permuted_list_permutes_the_columns_and_keeps_the_gii():
    order = ["tau_z", "f_x", "f_z", "f_y"]
    legs, permuted = UpsLegs(**QUAD, task=FOUR_ROWS), UpsLegs(**QUAD, task=order)
    assert permuted.pose_names == ("x", "y", "z", "yaw")  # poses in x ... yaw order whatever the list's
    poses = _poses(np.random.default_rng(4), 30)
    a, b = legs.design_matrix(QUAD_DESIGN, poses)[0], permuted.design_matrix(QUAD_DESIGN, poses)[0]
    np.testing.assert_array_equal(b, a[..., [3, 0, 2, 1]])
    params = dict(zip(legs.design_names, QUAD_DESIGN, strict=True))
    task_max = np.diag([100.0, 100.0, 100.0, 10.0])
    gii = evaluate_design(legs, params, poses, task_max, 200 * np.eye(4)).gii
    again = evaluate_design(permuted, params, poses, task_max[[3, 0, 2, 1]][:, [3, 0, 2, 1]], 200 * np.eye(4))
    assert 0 < gii < 1 and again.gii == pytest.approx(gii, rel=1e-12)


@pytest.mark.slow
def test_the_compiled_kernel_of_list_tasks_and_the_numpy_model_agree():
    rng = np.random.default_rng(5)
    designs = np.array([QUAD_DESIGN, [0.3, 0.0], [0.5, 0.1]])
    check_model(UpsLegs(**QUAD, task=FOUR_ROWS), designs, _poses(rng, 20))
    check_model(UpsLegs(**QUAD, task=["tau_z", "f_y", "f_x"]), designs, _poses(rng, 20)[:, [0, 1, 3]])
    poses = np.column_stack([_poses(rng, 20)[:, :3], rng.uniform(-30, 30, 20)])  # x y z pitch
    limited = UpsLegs(**QUAD, task=["f_z", "tau_y", "f_x", "f_y"], leg_min=0.3, leg_max="stroke")
    check_model(limited, np.array([[*QUAD_DESIGN, 0.55], [*QUAD_DESIGN, 0.8]]), poses)


@pytest.mark.slow
def test_the_design_enclosure_of_a_list_task_holds_at_sampled_designs():
    from test_cells import _within

    rng = np.random.default_rng(6)
    models = [
        (UpsLegs(**QUAD, task=FOUR_ROWS), lambda: _poses(rng, 1)[0]),
        (
            UpsLegs(**QUAD, task=["tau_x", "f_z", "tau_y"]),
            lambda: rng.uniform([0.3, -20, -20], [0.6, 20, 20]),  # z, roll, pitch
        ),
    ]
    bounded = 0
    for _ in range(150):
        for model, pose in models:
            lower = rng.uniform([0.2, 0.0], [0.6, 0.1])
            upper = lower + rng.uniform(0, 0.1, 2) * rng.uniform()
            bounded += _within(model, lower, upper, pose(), 30, rng) is not None
    assert bounded > 250


def _write(tmp_path, text, name="legs.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


@pytest.mark.slow
def test_a_four_row_study_finds_the_exhaustive_optimum(tmp_path, capsys):
    path = _write(tmp_path, _study_text())
    study = load_study(path)
    assert study.model.pose_names == ("x", "y", "z", "yaw") and study.model.matrix_shape == (4, 4)
    problem = study.problem()
    reference = optimize(problem, "exhaustive")
    assert 0 < reference.fun < 1
    for method in ("auto", "culling", "cells"):
        result = optimize(problem, method)
        assert result.index == reference.index and result.fun == reference.fun, method
    # The command line: --method exhaustive and the default, the same optimum.
    found = {}
    for method in ("exhaustive", "auto"):
        out = tmp_path / f"{method}.json"
        assert main(["optimize", str(path), "--quiet", "--method", method, "--json", str(out)]) == 0
        found[method] = json.loads(out.read_text())["best"]
    assert found["auto"] == found["exhaustive"]
    assert found["auto"]["gii"] == pytest.approx(reference.fun, rel=1e-12)
    # The same study with its rows in another order (and task.max with them): the same optimum.
    order = ["f_z", "tau_z", "f_x", "f_y"]
    permuted = load_study(
        _write(tmp_path, _study_text(order, ["100 N", "10 N*m", "100 N", "100 N"]), "p.toml")
    )
    again = optimize(permuted.problem(), "exhaustive")
    assert again.index == reference.index and again.fun == pytest.approx(reference.fun, rel=1e-12)


@pytest.mark.parametrize(
    "task, message",
    [
        (["f_x", "f_y", "f_w"], r"task\[2\] must be one of \[f_x"),
        (["f_x", "v_y", "f_z"], r"task\[1\]: 'v_y' is a row of a velocity task"),
        (["f_x", "f_y", "f_x"], r"task\[2\]: row 'f_x' is listed twice"),
        ([], "option 'task' must be a task name or a non-empty list"),
        ("planar", r"option 'task' must be one of \['spatial', 'position'\]"),
        (3, "option 'task' must be a task name"),
    ],
)
def test_bad_task_lists_name_the_task(task, message):
    with pytest.raises(ValueError, match=message):
        UpsLegs(**QUAD, task=task)


def test_a_bad_task_list_in_a_study_exits_2_naming_it(tmp_path, capsys):
    path = _write(tmp_path, _study_text(["f_x", "f_y", "f_z", "f_z"]))
    with pytest.raises(StudyError, match=r"mechanism: task\[3\]: row 'f_z' is listed twice"):
        load_study(path)
    assert main(["optimize", str(path), "--quiet"]) == 2
    assert "task[3]: row 'f_z' is listed twice" in capsys.readouterr().err
    path = _write(tmp_path, _study_text(["f_x", "f_y", "f_z", "v_x"]), "velocity.toml")
    assert main(["optimize", str(path), "--quiet"]) == 2
    assert "task[3]: 'v_x' is a row of a velocity task" in capsys.readouterr().err


def test_the_models_command_shows_the_list_form(capsys):
    assert main(["models", "ups-legs"]) == 0
    printed = capsys.readouterr().out
    assert '["f_x", "f_y", "f_z", "tau_z"]' in printed and "held at 0" in printed


@pytest.mark.slow
@pytest.mark.parametrize("above", [1.0, 1.5])
def test_every_design_of_every_pruned_cell_of_a_four_row_study_is_below_its_bound(tmp_path, above):
    from test_cells import _pruned_cells

    text = _study_text()
    for old, new in (
        ("max = 0.6, step = 0.05", "max = 0.6, step = 0.01"),
        ("max = 0.1, step = 0.01", "max = 0.1, step = 0.0025"),
    ):
        assert text.count(old) == 1
        text = text.replace(old, new)
    problem = load_study(_write(tmp_path, text)).problem()
    assert problem.size == 41 * 41
    best = optimize(problem, "exhaustive").fun
    cells, gii = _pruned_cells(problem, above * best)
    assert len(cells) > 10
    n = gii.ndim
    for cell in cells:
        lo, hi, bound = cell[:n].astype(int), cell[n : 2 * n].astype(int), cell[-1]
        inside = gii[tuple(slice(a, b + 1) for a, b in zip(lo, hi, strict=True))]
        assert bound < above * best and inside.max() <= bound, (lo, hi, bound, inside.max())
