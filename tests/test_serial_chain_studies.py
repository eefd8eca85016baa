"""Serial chains in study files: the examples, units, and bad input named by its key."""

import copy
import tomllib
from pathlib import Path

import numpy as np
import pytest

from isoscale.cli.main import main
from isoscale.optimizers import cull, exhaustive_search
from isoscale.studies import StudyError, parse_study
from isoscale.studies.runner import evaluate_study

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
CHAIN_EXAMPLES = ["puma-6r", "rprprp", "redundant-7r", "scara"]


def _data(name):
    with open(EXAMPLES / f"{name}.toml", "rb") as f:
        return tomllib.load(f)


@pytest.mark.slow
@pytest.mark.parametrize("name", CHAIN_EXAMPLES)
def test_culling_finds_the_exhaustive_optimum_of_each_example(name):
    study = parse_study(_data(name))
    problem = study.problem()
    reference = exhaustive_search(problem)
    result = cull(problem)
    assert result.success and reference.success
    assert result.index == reference.index and result.fun == reference.fun
    # The NumPy path (NumPy Jacobians, LAPACK) at the optimum agrees to rounding.
    numpy_path = evaluate_study(study, {name: result.x[name] for name in study.design})
    assert numpy_path.gii == pytest.approx(reference.fun, rel=1e-10)


def _scaled(value, factor):
    """A study value in metres (a number, or a quantity string left as it is) in millimetres."""
    return value * factor if isinstance(value, (int, float)) and not isinstance(value, bool) else value


def test_millimetres_instead_of_metres_change_no_gii():
    data = _data("puma-6r")
    metres = evaluate_study(parse_study(data), {"a2": 0.5, "d4": 0.4})
    mm = copy.deepcopy(data)
    mm["units"] = {"length": "mm"}
    mechanism = mm["mechanism"]
    mechanism["tool"] = [1000 * v for v in mechanism["tool"]]
    for joint in mechanism["joints"]:
        for key in ("a", "d"):
            joint[key] = _scaled(joint.get(key, 0.0), 1000)
    for name in ("a2", "d4"):
        axis = mm["design"][name]
        mm["design"][name] = {k: v * 1000 for k, v in axis.items()}
    # Torques (task and actuators) are now in N*mm.
    mm["task"]["max"] = mm["task"]["max"][:3] + [1000 * v for v in mm["task"]["max"][3:]]
    mm["actuators"]["max"] = [1000 * v for v in mm["actuators"]["max"]]
    millimetres = evaluate_study(parse_study(mm), {"a2": 500.0, "d4": 400.0})
    assert millimetres.gii == pytest.approx(metres.gii, rel=1e-12)
    assert metres.gii > 0.05


def test_quantities_in_the_joint_table_are_converted():
    data = _data("puma-6r")
    quantities = copy.deepcopy(data)
    quantities["mechanism"]["joints"][0]["d"] = "671.8 mm"
    quantities["mechanism"]["joints"][0]["alpha"] = "0.25 turn"
    quantities["mechanism"]["tool"] = ["0 mm", "0 mm", "10 cm"]
    expected = evaluate_study(parse_study(data), {"a2": 0.5, "d4": 0.4}).gii
    assert evaluate_study(parse_study(quantities), {"a2": 0.5, "d4": 0.4}).gii == pytest.approx(
        expected, rel=1e-12
    )


def _bad(edit):
    data = _data("rprprp")
    edit(data)
    return data


def _joint(k, key, value):
    def edit(data):
        data["mechanism"]["joints"][k][key] = value

    return edit


BAD = [
    (_joint(1, "type", "X"), r"joints\[1\]\.type must be \"R\""),
    (_joint(2, "length", 0.3), r"joints\[2\]\.length: unknown entry"),
    (_joint(0, "d", "2 N"), r"joints\[0\]\.d:.*length"),
    (lambda d: d["design"].update(unused={"min": 1, "max": 2, "step": 1}), r"design\.unused"),
    (lambda d: d["design"].pop("a3"), r"a3"),
    (lambda d: d["mechanism"].update(task="planar"), r"x-y plane"),
    (lambda d: d["mechanism"].update(torque_point=[0, 0]), r"torque_point must be a point"),
    (lambda d: d["mechanism"].update(joint=[]), r"mechanism\.joint"),
    (lambda d: d["mechanism"].pop("joints"), r"joints must be a non-empty list"),
    # Mixed joints: a prismatic joint's actuator is a force, a revolute one's a torque.
    (lambda d: d["actuators"]["max"].__setitem__(5, "20 N*m"), r"actuators\.max\[5\].*force"),
    (lambda d: d["actuators"]["max"].__setitem__(0, "50 N"), r"actuators\.max\[0\].*torque"),
]


@pytest.mark.parametrize("edit, message", BAD)
def test_bad_chain_studies_name_the_key(edit, message):
    with pytest.raises(StudyError, match=message):
        parse_study(_bad(edit))


def test_a_bad_chain_study_exits_2_on_the_command_line(tmp_path, capsys):
    path = tmp_path / "bad.toml"
    text = (
        (EXAMPLES / "rprprp.toml")
        .read_text()
        .replace('{ type = "P", theta = 90, alpha = 90, d = 0.2 }', '{ type = "X" }')
    )
    path.write_text(text)
    assert main(["optimize", str(path), "--quiet"]) == 2
    assert "joints[1].type" in capsys.readouterr().err


@pytest.mark.parametrize(
    "old, new, message",
    [
        # The design axis is l2: the typo is in the joint entry, reported there, not at design.l2.
        (
            'a = "l2"',
            'a = "L2"',
            "mechanism.joints[1].a: 'L2' is neither a [design] axis nor in "
            "mechanism.fixed; did you mean 'l2'? ([design]: l1, l2, l3)",
        ),
        (
            'a = "l3"',
            'a = "l3x"',
            "mechanism.joints[2].a: 'l3x' is neither a [design] axis nor in "
            "mechanism.fixed; did you mean 'l3'?",
        ),
        (
            "l3 = 0\n",
            "",
            "mechanism.joints[2].a: 'l3' is neither a [design] axis nor in mechanism.fixed "
            "([design]: l1, l2)",
        ),
    ],
)
def test_a_typo_in_a_joint_entry_is_reported_at_that_entry(old, new, message, tmp_path, capsys):
    text = (EXAMPLES / "rrr-chain.toml").read_text()
    assert old in text
    path = tmp_path / "typo.toml"
    path.write_text(text.replace(old, new, 1))
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err
    assert f"{path}: {message}" in err and "design.l" not in err and err.count("\n") == 1, err


def test_a_typo_in_a_urdf_origin_is_reported_at_that_entry(capsys, tmp_path):
    pytest.importorskip("yourdfpy")
    text = (EXAMPLES / "urdf-arm.toml").read_text()
    path = tmp_path / "typo.toml"
    (tmp_path / "arm.urdf").write_bytes((EXAMPLES / "arm.urdf").read_bytes())
    path.write_text(text.replace('"forearm"]', '"fore_arm"]', 1))
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err
    assert "mechanism.origins.wrist_roll[2]: 'fore_arm' is neither a [design] axis" in err
    assert "did you mean 'forearm'? ([design]: upper, forearm)" in err


def test_the_models_command_explains_the_contract(capsys):
    assert main(["models", "serial-chain"]) == 0
    out = capsys.readouterr().out
    for word in ("convention", "task", "tool", "torque_point", "joints", "q1 ... qn", "tau_i", "f_i"):
        assert word in out


@pytest.mark.slow
def test_the_redundant_arm_uses_its_sixth_singular_value():
    study = parse_study(_data("redundant-7r"))
    evaluation = evaluate_study(study, {"upper": 0.3, "forearm": 0.4})
    problem = study.problem({"upper": 0.3, "forearm": 0.4})
    from isoscale.evaluation import normalized_design_matrices

    design, _ = problem.designs(np.array([0]))
    matrices, _ = normalized_design_matrices(study.model, design, problem.poses, *problem.scalings(0))
    assert matrices.shape[-2:] == (7, 6)
    s = np.linalg.svd(matrices, compute_uv=False)
    assert evaluation.gii == pytest.approx(s[..., 5].min() / s[..., 0].max(), rel=1e-10)


@pytest.mark.slow
def test_the_rrr_chain_study_gives_the_planar_rrr_gii_of_eq42():
    from isoscale.studies import load_study

    chain = evaluate_study(load_study(EXAMPLES / "rrr-chain.toml"))
    planar = copy.deepcopy(_data("rrr-chain"))
    planar["mechanism"] = {"model": "planar-rrr", "branch": "up"}
    assert chain.gii == pytest.approx(evaluate_study(parse_study(planar)).gii, rel=1e-10)
    assert chain.feasible


def test_task_space_studies_need_a_seed_in_joint_units():
    data = _data("rrr-chain")
    data["mechanism"].pop("seed")
    with pytest.raises(StudyError, match="seed"):
        parse_study(data)
    data["mechanism"]["seed"] = ["60 deg", "-1.5708 rad", 0]
    assert parse_study(data).model.seed[1] == pytest.approx(-90.0, abs=1e-3)
    data["mechanism"]["seed"] = ["60 deg", "2 cm", 0]
    with pytest.raises(StudyError, match=r"seed:.*angle"):
        parse_study(data)


# -- the velocity relation (eq. 1): maximum task velocities and joint rates ----------------------


def _velocity_study():
    data = _data("puma-6r")
    data["mechanism"]["relation"] = "velocity"
    data["task"] = {"max": ["0.5 m/s", "0.5 m/s", "0.5 m/s", "90 deg/s", "90 deg/s", "90 deg/s"]}
    data["actuators"] = {
        "max": ["120 deg/s", "120 deg/s", "150 deg/s", "300 deg/s", "300 deg/s", "300 deg/s"]
    }
    return data


def test_velocity_studies_read_rates_and_normalise_with_s_t_inverse_j_s_j():
    from isoscale.evaluation import normalized_design_matrices

    study = parse_study(_velocity_study())
    assert [c.name for c in study.model.actuator_coordinates][:2] == ["qd1", "qd2"]
    assert study.task_max[3] == pytest.approx(np.pi / 2)  # rad/s, the Jacobian's own unit
    values = {"a2": 0.5, "d4": 0.4}
    problem = study.problem(values)
    design, _ = problem.designs(np.array([0]))
    s_t, s_j = problem.scalings(0)
    matrices, _ = normalized_design_matrices(study.model, design, problem.poses, s_t, s_j)
    jacobian = study.model.jacobian(design, problem.poses)
    expected = np.linalg.solve(s_t, jacobian) @ s_j  # eq. 1: Jhat = S_T^-1 J S_J
    np.testing.assert_allclose(matrices[0], expected, atol=1e-12)
    # The same rates as plain numbers (rad/s) give the same GII.
    plain = _velocity_study()
    plain["task"]["max"] = [0.5, 0.5, 0.5, np.pi / 2, np.pi / 2, np.pi / 2]
    plain["actuators"]["max"] = [np.deg2rad(v) for v in (120, 120, 150, 300, 300, 300)]
    gii = evaluate_study(study, values).gii
    assert evaluate_study(parse_study(plain), values).gii == pytest.approx(gii, rel=1e-12)
    # Culling on the compiled velocity pass finds the exhaustive optimum; NumPy agrees there.
    result, reference = cull(study.problem()), exhaustive_search(study.problem())
    assert result.index == reference.index and result.fun == reference.fun
    numpy_gii = evaluate_study(study, {name: result.x[name] for name in study.design}).gii
    assert numpy_gii == pytest.approx(result.fun, rel=1e-10)


def test_velocity_and_force_are_dual_with_unit_scalings():
    # With S_T = S_J = I the velocity matrix is J and the force one J^T: the same singular values.
    data = _data("puma-6r")
    data["task"] = {"max": [1, 1, 1, 1, 1, 1]}
    data["actuators"] = {"max": [1, 1, 1, 1, 1, 1]}
    force = evaluate_study(parse_study(data), {"a2": 0.5, "d4": 0.4}).gii
    data["mechanism"]["relation"] = "velocity"
    assert evaluate_study(parse_study(data), {"a2": 0.5, "d4": 0.4}).gii == pytest.approx(force, rel=1e-12)


def test_velocity_units_are_checked():
    data = _velocity_study()
    data["actuators"]["max"][0] = "10 N*m"
    with pytest.raises(StudyError, match=r"actuators\.max\[0\].*angular velocity"):
        parse_study(data)
    data = _velocity_study()
    data["task"]["max"][0] = "90 deg/s"
    with pytest.raises(StudyError, match=r"task\.max\[0\].*velocity"):
        parse_study(data)


@pytest.mark.slow
def test_pictures_of_chosen_map_axes_and_ellipse_plane(tmp_path, capsys, monkeypatch):
    from isoscale import visuals  # (the pictures import it when they draw)

    seen = {}
    real_map = visuals.map_workspace

    def spy_map(workspace, pose, axes=None):
        seen["axes"] = axes
        return real_map(workspace, pose, axes)

    monkeypatch.setattr(visuals, "map_workspace", spy_map)
    args = ["evaluate", str(EXAMPLES / "puma-6r.toml"), "--set", "a2=0.5", "--set", "d4=0.4"]
    out = tmp_path / "pictures"
    assert main([*args, "--plot", str(out), "--map", "q3", "q5", "--plane", "f_x", "tau_z"]) == 0
    assert seen["axes"] == ("q3", "q5")
    assert sorted(p.name for p in out.iterdir()) == ["ellipses.png", "isotropy.png", "mechanism.png"]
    assert "q1, q2, q4, q6 held at the pose of sigma_min" in capsys.readouterr().out
    for bad, message in (
        (["--map", "q3", "x"], "--map needs two distinct workspace axes"),
        (["--plane", "f_x", "f_x"], "--plane needs two distinct task coordinates"),
    ):
        assert main([*args, *bad]) == 2
        assert message in capsys.readouterr().err


@pytest.mark.slow
def test_the_readme_tables_of_chain_and_parallel_examples_are_what_they_give():
    import re

    from isoscale.studies import load_study, optimize_study

    readme = (EXAMPLES.parent / "README.md").read_text(encoding="utf-8")
    for name in ("puma-6r", "rprprp", "redundant-7r", "scara", "hexapod", "delta", "tripod"):
        row = next(line for line in readme.splitlines() if f"(examples/{name}.toml)" in line)
        published = float(re.split(r"\s*\|\s*", row)[4])  # | example | space | optimum | GII | ...
        result = optimize_study(load_study(EXAMPLES / f"{name}.toml"))
        assert round(result.fun, 4) == published, name
    urdf = re.search(r"finds GII (\d\.\d+) at upper = ([\d.]+) m, forearm = ([\d.]+) m", readme)
    assert urdf is not None
    result = optimize_study(load_study(EXAMPLES / "urdf-arm.toml"))
    assert (round(result.fun, 4), result.x["upper"], result.x["forearm"]) == tuple(
        float(g) for g in urdf.groups()
    )
