"""Serial arms from URDF files: Jacobians against the Robotics Toolbox's own URDF reader."""

import copy
import tomllib
import warnings
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("yourdfpy")
rtb = pytest.importorskip("roboticstoolbox")

from isoscale.cli.main import main  # noqa: E402
from isoscale.models import UrdfChain  # noqa: E402
from isoscale.optimizers import cull, exhaustive_search  # noqa: E402
from isoscale.studies import StudyError, load_study, parse_study  # noqa: E402
from isoscale.studies.runner import evaluate_study  # noqa: E402

HERE = Path(__file__).resolve().parent
MIXED = HERE / "data" / "mixed_joints.urdf"
EXAMPLES = HERE.parent / "examples"


def _rtb_robot(path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return rtb.Robot.URDF(str(path))


@pytest.mark.slow
@pytest.mark.parametrize("path, tip", [(MIXED, "flange"), (EXAMPLES / "arm.urdf", "flange")])
def test_jacobian_agrees_with_the_robotics_toolbox(path, tip):
    chain = UrdfChain(path, "base_link", tip)
    robot = _rtb_robot(path)
    kernel, options = chain.compiled()
    out = np.empty(chain.matrix_shape)
    revolute = np.array([j.type == "R" for j in chain.joints])
    rng = np.random.default_rng(2)
    for _ in range(100):
        q = np.where(revolute, rng.uniform(-1.5, 1.5, revolute.size), rng.uniform(0.0, 0.1, revolute.size))
        expected = robot.jacob0(q, end=tip)
        ours = np.where(revolute, np.rad2deg(q), q)
        matrix, valid = chain.design_matrix(np.zeros(0), ours)
        assert valid and kernel(np.zeros(0), ours, options, out)
        np.testing.assert_allclose(matrix, expected, atol=1e-10, rtol=0)
        np.testing.assert_allclose(out, expected, atol=1e-10, rtol=0)
        np.testing.assert_allclose(
            chain.forward_kinematics(np.zeros(0), ours), robot.fkine(q, end=tip).t, atol=1e-12
        )


def test_joint_types_names_and_limits():
    chain = UrdfChain(MIXED, "base_link", "flange")
    assert chain.pose_names == ("shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "tool_slide")
    assert "".join(j.type for j in chain.joints) == "RRRRRP"  # continuous is R, the fixed joint no column
    assert [c.name for c in chain.actuator_coordinates][-2:] == ["tau_wrist_2", "f_tool_slide"]
    inside = np.array([0.0, 10.0, 20.0, 400.0, 30.0, 0.05])  # wrist_1 is continuous: no limit
    outside = inside.copy()
    outside[5] = 0.2  # the slide's upper limit is 0.1 m
    matrix, valid = chain.design_matrix(np.zeros(0), np.stack([inside, outside]))
    assert valid.tolist() == [True, False] and (matrix[1] == 0).all()
    kernel, options = chain.compiled()
    assert not kernel(np.zeros(0), outside, options, np.empty((6, 6)))


def test_origins_name_design_parameters():
    fixed = UrdfChain(MIXED, "base_link", "flange")
    free = UrdfChain(MIXED, "base_link", "flange", origins={"elbow": [0.0, -0.05, "upper"]})
    assert free.design_names == ("upper",)
    q = np.array([10.0, 20.0, 30.0, 40.0, 50.0, 0.05])
    np.testing.assert_allclose(free.jacobian([0.45], q), fixed.jacobian(np.zeros(0), q), atol=1e-15)
    kernel, options = free.compiled()
    out = np.empty((6, 6))
    kernel(np.array([0.6]), q, options, out)
    np.testing.assert_allclose(out, free.jacobian([0.6], q), atol=1e-14)
    # The elbow moves up by the change of the upper arm.
    base = free.frames([0.45], np.zeros(6))["origins"][2]
    longer = free.frames([0.6], np.zeros(6))["origins"][2]
    np.testing.assert_allclose(longer - base, [0.0, 0.0, 0.15], atol=1e-14)


def _example():
    with open(EXAMPLES / "urdf-arm.toml", "rb") as f:
        return tomllib.load(f)


def _parse(data):
    return parse_study(data, source=str(EXAMPLES / "urdf-arm.toml"), folder=EXAMPLES)


@pytest.mark.slow
def test_culling_finds_the_exhaustive_optimum_of_the_example():
    problem = load_study(EXAMPLES / "urdf-arm.toml").problem()
    reference, result = exhaustive_search(problem), cull(problem)
    assert result.success and result.index == reference.index and result.fun == reference.fun


def test_millimetres_change_no_gii():
    data = _example()
    metres = evaluate_study(_parse(data), {"upper": 0.5, "forearm": 0.6}).gii
    mm = copy.deepcopy(data)
    mm["units"] = {"length": "mm"}
    mm["mechanism"]["tool"] = [1000 * v for v in mm["mechanism"]["tool"]]
    mm["mechanism"]["origins"] = {"elbow": [0, -50, "upper"], "wrist_roll": [0, 0, "forearm"]}
    for name in ("upper", "forearm"):
        mm["design"][name] = {k: 1000 * v for k, v in mm["design"][name].items()}
    mm["task"]["max"] = mm["task"]["max"][:3] + [1000 * v for v in mm["task"]["max"][3:]]
    mm["actuators"]["max"] = [1000 * v for v in mm["actuators"]["max"]]
    assert evaluate_study(_parse(mm), {"upper": 500.0, "forearm": 600.0}).gii == pytest.approx(
        metres, rel=1e-12
    )


CLOSED_LOOP = """<?xml version="1.0"?>
<robot name="loop">
  <link name="a"/><link name="b"/><link name="c"/>
  <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="b"/><child link="c"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="j3" type="revolute"><parent link="a"/><child link="c"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>
"""


@pytest.mark.parametrize(
    "edit, message",
    [
        (lambda d: d["mechanism"].update(tip="hand"), r"mechanism: tip: no link 'hand'"),
        (
            lambda d: d["mechanism"].update(tip="flang"),
            r"tip: no link 'flang' in 'arm.urdf'; did you mean 'flange'\? \(links: base_link, flange, ",
        ),
        (lambda d: d["mechanism"].update(base="Base_Link"), r"base: .*; did you mean 'base_link'\?"),
        (
            lambda d: d["mechanism"]["origins"].update(elbo=[0, 0, 1]),
            r"origins\.elbo: no joint 'elbo' between 'base_link' and 'flange'; did you mean 'elbow'\? "
            r"\(joints: shoulder_pan, shoulder_lift, elbow, wrist_roll, wrist_pitch, tool_roll, flange_fixed\)",
        ),
        (
            lambda d: d["mechanism"].update(tip="forearm_link", origins={"wrist_roll": [0, 0, 1]}),
            r"origins\.wrist_roll: joint 'wrist_roll' of 'arm.urdf' is not between 'base_link' and "
            r"'forearm_link' \(joints: shoulder_pan, shoulder_lift, elbow\)",
        ),
        (
            lambda d: d["mechanism"].update(base="forearm_link", tip="shoulder_link"),
            r"tip: link 'shoulder_link' is not below",
        ),
        (lambda d: d["mechanism"].update(file="missing.urdf"), r"file: .*missing.urdf: no such URDF file"),
        (lambda d: d["mechanism"]["origins"].update(knee=[0, 0, 1]), r"origins\.knee: no joint 'knee'"),
        (lambda d: d["mechanism"].update(origins={"elbow": [0, 0]}), r"origins\.elbow must be \[x, y, z\]"),
        (lambda d: d["mechanism"].pop("tip"), r"tip must be a string"),
        (lambda d: d["mechanism"].update(convention="dh"), r"mechanism\.convention"),
        (lambda d: d["design"].update(hand={"min": 0, "max": 1, "step": 1}), r"design\.hand"),
    ],
)
def test_bad_urdf_studies_name_the_key(edit, message):
    data = _example()
    edit(data)
    with pytest.raises(StudyError, match=message):
        _parse(data)


@pytest.mark.parametrize(
    "old, new, message",
    [
        (
            '<origin xyz="0 0.1 0"',
            '<origin xyz="0 nan 0"',
            "joint 'shoulder_lift' of 'bad.urdf': <origin> has a NaN",
        ),
        ('<origin xyz="0 0 0.4" rpy="0 0 0"', '<origin xyz="0 0 0.4" rpy="0 inf 0"', "joint 'wrist_roll' of"),
        (
            '<axis xyz="0 1 0"/>',
            '<axis xyz="0 -inf 0"/>',
            "joint 'shoulder_lift' of 'bad.urdf': <axis xyz> is not finite",
        ),
        ('lower="-2.6"', 'lower="NaN"', "joint 'elbow' of 'bad.urdf': <limit lower> is NaN"),
        ('<axis xyz="0 1 0"/>', '<axis xyz="0 0 0"/>', "joint 'shoulder_lift' of 'bad.urdf' has a zero axis"),
        ('type="continuous"', 'type="planar"', "joint 'wrist_roll' of 'bad.urdf' is 'planar': only revolute"),
        (
            '<child link="shoulder_link"/>',
            '<child link="upper_arm_link"/>',
            "link 'upper_arm_link' of 'bad.urdf' has two parent joints",
        ),
    ],
)
def test_bad_urdf_joints_name_the_file_and_joint(old, new, message, tmp_path, capsys):
    # They once reached the search as "matrices contains non-finite entries", naming neither.
    text = (EXAMPLES / "arm.urdf").read_text()
    assert old in text
    (tmp_path / "bad.urdf").write_text(text.replace(old, new, 1))
    study = tmp_path / "study.toml"
    study.write_text((EXAMPLES / "urdf-arm.toml").read_text().replace('"arm.urdf"', '"bad.urdf"'))
    for command in ("validate", "evaluate"):
        assert main([command, str(study)]) == 2
        err = capsys.readouterr().err
        assert f"{study}: mechanism: file: {message}" in err and err.count("\n") == 1, err
        assert "Warning" not in err


def test_a_chain_without_a_movable_joint_names_the_file():
    with pytest.raises(
        ValueError, match=r"from 'wrist_3_link' to 'flange' in 'arm.urdf' has no movable joint"
    ):
        UrdfChain(EXAMPLES / "arm.urdf", "wrist_3_link", "flange")


def test_a_closed_loop_is_refused(tmp_path):
    path = tmp_path / "loop.urdf"
    path.write_text(CLOSED_LOOP)
    with pytest.raises(ValueError, match=r"two parent joints.*a closed loop"):
        UrdfChain(path, "a", "c")


@pytest.mark.slow
def test_urdf_chains_pass_check_model():
    from isoscale.testing import check_model

    chain = UrdfChain(MIXED, "base_link", "flange", origins={"elbow": [0.0, -0.05, "upper"]})
    rng = np.random.default_rng(4)
    poses = np.column_stack([rng.uniform(-60, 60, (8, 5)), rng.uniform(0.0, 0.1, 8)])
    check_model(chain, np.array([[0.3], [0.5]]), poses)


def test_a_planar_urdf_arm_with_a_named_origin():
    # The planar check runs once the URDF's own coordinates are in place: a design parameter
    # named in `origins` once made it fail with a bare "tuple.index(x): x not in tuple".
    chain = UrdfChain(
        HERE / "data" / "planar_rrr.urdf", "base", "tip", task="planar", origins={"j2": ["l1", 0, 0]}
    )
    assert chain.design_names == ("l1",) and chain.pose_names == ("j1", "j2", "j3")
    assert [c.name for c in chain.actuator_coordinates] == ["tau_j1", "tau_j2", "tau_j3"]
    matrix, valid = chain.design_matrix([0.5], np.array([30.0, -60.0, 20.0]))
    fixed, _ = UrdfChain(HERE / "data" / "planar_rrr.urdf", "base", "tip", task="planar").design_matrix(
        np.zeros(0), np.array([30.0, -60.0, 20.0])
    )
    assert valid and np.allclose(matrix, fixed, atol=1e-15) and np.allclose(matrix[2], 1.0)
