"""Any set of UPS legs and the Delta robot: finite differences, equivalence, symmetry, limits, units, input."""

import copy
import tomllib
from pathlib import Path

import numpy as np
import pytest
from rotations import rotation_about

from isoscale import evaluate_design
from isoscale.cli.main import main
from isoscale.models import Delta, GoughStewart, UpsLegs
from isoscale.models.ups_legs import rotation_rpy
from isoscale.optimizers import cull, exhaustive_search
from isoscale.studies import StudyError, parse_study
from isoscale.studies.runner import evaluate_study
from isoscale.testing import check_model

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
TRIPOD = {
    "base": [["front", 0, 0], ["-rear_x", "rear_y", 0], ["-rear_x", "-rear_y", 0.05]],
    "platform": [[0.1, 0, 0], [-0.05, 0.0866, 0.02], ["-p", "-p", 0]],
}
TRIPOD_DESIGN = np.array([0.5, 0.2, 0.4, 0.07])  # front, rear_x, rear_y, p
DELTA = np.array([0.2, 0.05, 0.3, 0.7])


def _data(name):
    with open(EXAMPLES / f"{name}.toml", "rb") as f:
        return tomllib.load(f)


def _spatial_poses(rng, count):
    return np.column_stack(
        [rng.uniform(-0.1, 0.1, (count, 2)), rng.uniform(0.3, 0.6, count), rng.uniform(-20, 20, (count, 3))]
    )


# -- ups-legs ----------------------------------------------------------------------------------
def test_names_and_mirror_names_become_design_parameters():
    legs = UpsLegs(**TRIPOD)
    assert legs.design_names == ("front", "rear_x", "rear_y", "p")
    assert legs.matrix_shape == (3, 6) and legs.pose_names == ("x", "y", "z", "roll", "pitch", "yaw")
    base, platform, leg_min, leg_max = legs.points(TRIPOD_DESIGN)
    np.testing.assert_array_equal(base, [[0.5, 0, 0], [-0.2, 0.4, 0], [-0.2, -0.4, 0.05]])
    np.testing.assert_array_equal(platform[2], [-0.07, -0.07, 0])
    assert (leg_min, leg_max) == (0.0, 1e30)
    position = UpsLegs(**TRIPOD, task="position")
    assert position.matrix_shape == (3, 3) and position.pose_names == ("x", "y", "z")
    assert [c.name for c in position.actuator_coordinates] == ["f1", "f2", "f3"]


def test_leg_rows_against_finite_differences_of_the_leg_lengths():
    legs = UpsLegs(**TRIPOD)
    rng = np.random.default_rng(5)
    base, local, _, _ = legs.points(TRIPOD_DESIGN)
    lengths = lambda t, r: np.linalg.norm(t + local @ r.T - base, axis=-1)  # noqa: E731
    step = 1e-6
    for pose in _spatial_poses(rng, 15):
        matrix, valid = legs.design_matrix(TRIPOD_DESIGN, pose)
        assert valid
        t, rotation = pose[:3], rotation_rpy(*np.deg2rad(pose[3:]))
        for j in range(3):
            e = np.eye(3)[j] * step
            numeric = (lengths(t + e, rotation) - lengths(t - e, rotation)) / (2 * step)
            np.testing.assert_allclose(matrix[:, j], numeric, atol=1e-8)
            turn = rotation_about(np.eye(3)[j], step)
            numeric = (lengths(t, turn @ rotation) - lengths(t, turn.T @ rotation)) / (2 * step)
            np.testing.assert_allclose(matrix[:, 3 + j], numeric, atol=1e-8)
    # "position": the platform level, the rows are the leg directions alone.
    position = UpsLegs(**TRIPOD, task="position")
    for pose in _spatial_poses(rng, 5)[:, :3]:
        matrix, _ = position.design_matrix(TRIPOD_DESIGN, pose)
        numeric = [
            (lengths(pose + e, np.eye(3)) - lengths(pose - e, np.eye(3))) / (2 * step)
            for e in np.eye(3) * step
        ]
        np.testing.assert_allclose(matrix, np.column_stack(numeric), atol=1e-8)


@pytest.mark.slow
def test_the_compiled_kernel_and_the_numpy_model_agree():
    rng = np.random.default_rng(6)
    designs = np.array([TRIPOD_DESIGN, [0.3, 0.1, 0.25, 0.0]])
    check_model(UpsLegs(**TRIPOD), designs, _spatial_poses(rng, 20))
    check_model(UpsLegs(**TRIPOD, task="position"), designs, _spatial_poses(rng, 20)[:, :3])
    limited = UpsLegs(**TRIPOD, leg_min=0.3, leg_max="stroke")
    check_model(limited, np.array([[*TRIPOD_DESIGN, 0.55], [*TRIPOD_DESIGN, 0.8]]), _spatial_poses(rng, 20))


def _hexapod_as_legs(design):
    """The hexapod study with its legs written out as ups-legs points (numbers), leg_max free in both."""
    base, platform, _, _ = GoughStewart().points(np.asarray([*design, 0.0, 1e30]))
    values = dict(
        zip(("base_radius", "platform_radius", "base_spread", "platform_spread"), design, strict=True)
    )
    data = _data("hexapod")
    data["mechanism"]["fixed"] = values
    data["design"] = {"leg_max": {"min": 0.55, "max": 0.8, "step": 0.05}}
    legs = copy.deepcopy(data)
    legs["mechanism"] = {
        "model": "ups-legs",
        "base": base.tolist(),
        "platform": platform.tolist(),
        "leg_max": "leg_max",
    }
    return parse_study(data), parse_study(legs)


@pytest.mark.slow
@pytest.mark.parametrize("design", [[0.6, 0.25, 0.0, 0.0], [0.7, 0.35, 30.0, 50.0], [0.45, 0.4, 110.0, 5.0]])
def test_gough_stewart_written_as_ups_legs_gives_the_same_gii(design):
    gough, legs = _hexapod_as_legs(design)
    for leg_max in (0.6, 0.7, 0.8):  # some too short for the workspace: infeasible in both
        a = evaluate_study(gough, {"leg_max": leg_max}).gii
        b = evaluate_study(legs, {"leg_max": leg_max}).gii
        assert b == pytest.approx(a, rel=1e-12, abs=1e-15)
    # The compiled kernels: the same optimum over the leg_max axis.
    a, b = cull(gough.problem()), cull(legs.problem())
    assert a.index == b.index and b.fun == pytest.approx(a.fun, rel=1e-12, abs=1e-15)


def test_three_legs_in_space_rate_by_their_third_singular_value():
    legs = UpsLegs(**TRIPOD)
    rng = np.random.default_rng(7)
    poses = _spatial_poses(rng, 30)
    params = dict(zip(legs.design_names, TRIPOD_DESIGN, strict=True))
    evaluation = evaluate_design(legs, params, poses, np.eye(6), np.eye(3))
    values = np.linalg.svd(legs.design_matrix(TRIPOD_DESIGN, poses)[0], compute_uv=False)
    assert evaluation.gii == pytest.approx(values[:, 2].min() / values[:, 0].max(), rel=1e-12)


@pytest.mark.parametrize(
    "entries, message",
    [
        ({"base": [[0, 0, 0]] * 3, "platform": [[0, 0, 0]] * 2}, "3 base points and 2 platform points"),
        ({"base": [[0, 0]] * 3, "platform": [[0, 0, 0]] * 3}, r"base\[0\] must be a point \[x, y, z\]"),
        ({"base": [[0, 0, True]], "platform": [[0, 0, 0]]}, r"base\[0\]\[2\] must be a finite number"),
        ({"base": [[0, 0, "2 x"]], "platform": [[0, 0, 0]]}, r"base\[0\]\[2\]"),
        ({"base": [], "platform": []}, "base must be a non-empty list"),
        ({"base": [[0, 0, 0]], "platform": [[0, 0, 0]], "leg_min": -0.1}, "leg_min must be a length >= 0"),
        ({"base": [[0, 0, 0]], "platform": [[0, 0, 0]], "leg_max": "-stroke"}, "leg_max must be a length"),
    ],
)
def test_bad_legs_name_the_key(entries, message):
    data = _data("tripod")
    data["mechanism"] = {"model": "ups-legs", "task": "position", **entries}
    data["design"] = {"stroke": 1.0}
    with pytest.raises(StudyError, match=rf"mechanism: .*{message}"):
        parse_study(data)


def test_unequal_point_lists_exit_2_on_the_command_line(tmp_path, capsys):
    text = (EXAMPLES / "tripod.toml").read_text()
    old = '["-rear_x", "-rear_y", 0]]'
    assert old in text
    path = tmp_path / "bad.toml"
    path.write_text(text.replace(old, "]"))
    assert main(["optimize", str(path), "--quiet"]) == 2
    assert "2 base points and 3 platform points" in capsys.readouterr().err


def test_a_typo_in_a_leg_point_is_reported_at_that_entry(tmp_path, capsys):
    text = (EXAMPLES / "tripod.toml").read_text()
    old = '["-rear_x", "-rear_y", 0]]'
    assert old in text
    path = tmp_path / "typo.toml"
    path.write_text(text.replace(old, '["-rear_x", "-reary", 0]]'))
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err
    assert (
        "mechanism.base[2][1]: 'reary' is neither a [design] axis nor in mechanism.fixed; "
        "did you mean 'rear_y'? ([design]: front, rear_x, rear_y)"
    ) in err, err


def test_a_leg_limit_named_in_the_design_space_must_not_be_negative():
    data = _data("tripod")
    data["mechanism"]["leg_max"] = "stroke"
    data["design"]["stroke"] = {"min": -0.1, "max": 0.7, "step": 0.1}
    with pytest.raises(StudyError, match=r"design\.stroke: stroke must lie in \[0, inf\]"):
        parse_study(data)


# -- delta -------------------------------------------------------------------------------------
def _delta_poses(rng, count):
    return np.column_stack([rng.uniform(-0.25, 0.25, (count, 2)), rng.uniform(-0.8, -0.45, count)])


def test_delta_jacobian_against_finite_differences_of_the_motor_angles():
    delta = Delta()
    rng = np.random.default_rng(8)
    step = 1e-6
    for pose in _delta_poses(rng, 20):
        matrix, valid = delta.design_matrix(DELTA, pose)
        assert valid
        columns = []
        for e in np.eye(3) * step:
            plus, _ = delta.inverse_kinematics(DELTA, pose + e)
            minus, _ = delta.inverse_kinematics(DELTA, pose - e)
            columns.append(np.deg2rad(plus - minus) / (2 * step))  # motor rates per radian
        np.testing.assert_allclose(matrix, np.column_stack(columns), atol=1e-7)


def test_delta_motor_angles_close_the_forearms_on_the_elbow_out_branch():
    delta = Delta()
    rng = np.random.default_rng(9)
    poses = _delta_poses(rng, 50)
    arms = delta.arms(DELTA, poses)
    assert arms["reached"].all()
    forearms = np.linalg.norm(arms["joints"] - arms["elbows"], axis=-1)
    np.testing.assert_allclose(forearms, DELTA[3], rtol=1e-12)
    # The other solution of a cos q + b sin q = k mirrors q about atan2(b, a): its elbow is inside.
    phi = np.deg2rad([0.0, 120.0, 240.0])
    local = np.einsum("ij,...ij->...i", np.stack([np.cos(phi), np.sin(phi), 0 * phi], -1), arms["joints"])
    a, b = -2 * DELTA[2] * (local - DELTA[0]), 2 * DELTA[2] * poses[:, 2:3]
    other = 2 * np.arctan2(b, a) - arms["theta"]
    assert np.all(np.cos(arms["theta"]) >= np.cos(other) - 1e-12)


@pytest.mark.slow
def test_delta_compiled_kernel_and_numpy_agree():
    rng = np.random.default_rng(10)
    designs = np.array([DELTA, [0.15, 0.03, 0.25, 0.6], [0.3, 0.09, 0.2, 0.5]])
    check_model(Delta(), designs, _delta_poses(rng, 30))


def test_delta_symmetry_by_hand():
    # On the vertical axis the three arms are the same arm turned by 120 deg: the rows of J are
    # turned copies, so J^T J is invariant under that turn and its two horizontal singular values
    # are equal. Off the axis, turning the pose by 120 deg permutes the arms: the same values.
    delta = Delta()
    for z in (-0.5, -0.65, -0.8):
        values = np.linalg.svd(delta.design_matrix(DELTA, [0.0, 0.0, z])[0], compute_uv=False)
        assert np.isclose(values[0], values[1], rtol=1e-12) or np.isclose(values[1], values[2], rtol=1e-12)
    rng = np.random.default_rng(11)
    turn = rotation_about([0.0, 0.0, 1.0], np.deg2rad(120.0))
    for pose in _delta_poses(rng, 10):
        a = np.linalg.svd(delta.design_matrix(DELTA, pose)[0], compute_uv=False)
        b = np.linalg.svd(delta.design_matrix(DELTA, turn @ pose)[0], compute_uv=False)
        np.testing.assert_allclose(a, b, rtol=1e-12)


@pytest.mark.slow
def test_a_delta_whose_forearm_cannot_reach_is_infeasible():
    study = parse_study(_data("delta"))
    values = {"base_radius": 0.2, "platform_radius": 0.05, "upper_arm": 0.3, "forearm": 0.6}
    evaluation = evaluate_study(study, values)
    assert not evaluation.feasible and evaluation.gii == 0.0 and "unreachable" in evaluation.status
    data = _data("delta")
    data["design"]["forearm"] = {"min": 0.3, "max": 0.5, "step": 0.1}  # no forearm reaches z = -0.9
    result = cull(parse_study(data).problem())
    assert not result.success and "unreachable" in result.message


@pytest.mark.parametrize(
    "edit, message",
    [
        (lambda d: d["design"].update(forearm=-0.5), r"design\.forearm: forearm must lie in \[0, inf\]"),
        (lambda d: d["task"].update(max=["50 N*m", "50 N", "50 N"]), r"task\.max\[0\]"),
        (lambda d: d["actuators"].update(max=["40 N", "40 N*m", "40 N*m"]), r"actuators\.max\[0\]"),
        (lambda d: d["workspace"].update(roll=0), r"workspace\.roll"),
    ],
)
def test_bad_delta_studies_name_the_key(edit, message):
    data = _data("delta")
    edit(data)
    with pytest.raises(StudyError, match=message):
        parse_study(data)


def test_delta_in_millimetres_gives_the_same_gii():
    values = {"base_radius": 0.2, "platform_radius": 0.05, "upper_arm": 0.35, "forearm": 0.9}
    metres = evaluate_study(parse_study(_data("delta")), values).gii
    data = _data("delta")
    data["units"] = {"length": "mm"}
    for table in ("workspace", "design"):
        for name, axis in data[table].items():
            data[table][name] = {k: (1000 * v if k in ("min", "max", "step") else v) for k, v in axis.items()}
    data["actuators"]["max"] = ["40000 N*mm"] * 3
    scaled = {k: 1000 * v for k, v in values.items()}
    assert evaluate_study(parse_study(data), scaled).gii == pytest.approx(metres, rel=1e-12)


# -- the examples, pictures and the command line -----------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize("name", ["hexapod", "delta", "tripod"])
def test_culling_finds_the_exhaustive_optimum_of_each_example(name):
    study = parse_study(_data(name))
    problem = study.problem()
    reference, result = exhaustive_search(problem), cull(problem)
    assert result.success and result.index == reference.index and result.fun == reference.fun
    numpy_path = evaluate_study(study, {n: result.x[n] for n in study.design})
    assert numpy_path.gii == pytest.approx(reference.fun, rel=1e-10)


@pytest.mark.slow
def test_an_end_a_parameter_cannot_pass_is_no_boundary_warning():
    result = cull(parse_study(_data("hexapod")).problem())
    assert result.x["base_spread"] == 0.0 and "base_spread" not in result.on_boundary
    data = _data("hexapod")
    data["design"]["platform_radius"] = {"min": 0.1, "max": 0.25, "step": 0.05}
    assert "platform_radius" in cull(parse_study(data).problem()).on_boundary


def test_spatial_geometry_of_legs_and_arms():
    legs = GoughStewart()
    design, pose = np.array([0.6, 0.3, 20.0, 40.0, 0.0, 1e30]), np.array([0.02, -0.03, 0.5, 5.0, -8.0, 12.0])
    geometry = legs.spatial_geometry(design, pose)
    parts = legs.legs(design, pose)
    assert geometry.reachable and len(geometry.actuators) == 6
    for leg, b, p in zip(geometry.actuators, parts["base"], parts["platform"], strict=True):
        np.testing.assert_allclose(leg, [b, p])
    np.testing.assert_array_equal(geometry.end_point, pose[:3])
    short = legs.spatial_geometry([*design[:5], 0.3], pose)
    assert not short.reachable
    arms = Delta().spatial_geometry(DELTA, [0.1, 0.0, -0.6])
    forearms = [
        link for link, name in zip(arms.links, arms.labels["links"], strict=True) if "forearm" in name
    ]
    np.testing.assert_allclose([np.linalg.norm(f[1] - f[0]) for f in forearms], DELTA[3], rtol=1e-12)
    np.testing.assert_allclose([np.linalg.norm(u[1] - u[0]) for u in arms.actuators], DELTA[2], rtol=1e-12)
    assert arms.labels["actuators"] == ["upper arm 1", "upper arm 2", "upper arm 3"]
    assert not Delta().spatial_geometry(DELTA, [0.0, 0.0, -2.0]).reachable


@pytest.mark.slow
def test_plot_spatial_mechanism_draws_the_legs():
    matplotlib = pytest.importorskip("matplotlib")
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from isoscale.plots import plot_spatial_mechanism

    params = {"base_radius": 0.6, "platform_radius": 0.3, "base_spread": 20.0, "platform_spread": 40.0}
    pose = {"x": 0.0, "y": 0.0, "z": 0.5, "roll": 0.0, "pitch": 10.0, "yaw": 0.0}
    ax = plot_spatial_mechanism("gough-stewart", params, pose, length_unit="m")
    geometry = GoughStewart().spatial_geometry(
        GoughStewart().single_design(params), GoughStewart().pose_vector(pose)
    )
    drawn = [np.column_stack(line.get_data_3d()) for line in ax.get_lines()]
    for leg in geometry.actuators:
        assert any(d.shape == leg.shape and np.allclose(d, leg) for d in drawn)
    assert {"actuated links", "joints", "ground", "platform point"} <= {
        t.get_text() for t in ax.get_legend().get_texts()
    }
    assert ax.get_zlabel() == "z [m]" and "unreachable" not in ax.get_title()
    plt.close(ax.figure)
    far_params = dict(zip(Delta().design_names, DELTA, strict=True))
    far = plot_spatial_mechanism("delta", far_params, {"x": 0, "y": 0, "z": -3})
    assert "(unreachable)" in far.get_title()
    plt.close(far.figure)
    with pytest.raises(ValueError, match="3-D Axes"):
        plot_spatial_mechanism(
            "delta", far_params, {"x": 0, "y": 0, "z": -0.6}, ax=plt.figure().add_subplot()
        )


@pytest.mark.slow
def test_the_delta_example_on_the_command_line_draws_it(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    assert main(["optimize", str(EXAMPLES / "delta.toml"), "--quiet", "--plot", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "GII" in out and "tau" not in out.split("optimum")[1].split("\n")[0]
    assert {p.name for p in tmp_path.iterdir()} == {"mechanism.png", "isotropy.png", "ellipses.png"}


def test_the_models_command_explains_ups_legs(capsys):
    assert main(["models", "ups-legs"]) == 0
    out = capsys.readouterr().out
    for word in ("base", "platform", "leg_min", "leg_max", '"-name"', "position", "min(n, m)"):
        assert word in out


@pytest.mark.slow
def test_the_hexapod_isotropy_map_on_two_chosen_axes(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    args = ["optimize", str(EXAMPLES / "hexapod.toml"), "--quiet", "--plot", str(tmp_path)]
    assert main([*args, "--map", "roll", "pitch", "--plane", "f_x", "tau_y"]) == 0
    out = capsys.readouterr().out
    assert "isotropy map with x, y, z, yaw held at the pose of sigma_min" in out
    assert (tmp_path / "isotropy.png").stat().st_size > 0 and (tmp_path / "mechanism.png").exists()
    assert main([*args, "--map", "roll", "tau_x"]) == 2
