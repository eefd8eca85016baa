"""URDF mimic joints: they follow their leader, their columns add to its own (issue 22, item 4).

The arm is the right arm of example-robot-data's PR2, trimmed (tests/data/pr2_right_arm.urdf):
``r_gripper_l_finger_tip_joint`` mimics ``r_gripper_l_finger_joint`` above it in the chain; on the
other finger both joints mimic it from outside their chain.
"""

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("yourdfpy")

from isoscale.cli.main import main
from isoscale.models import UrdfChain

HERE = Path(__file__).resolve().parent
PR2 = HERE / "data" / "pr2_right_arm.urdf"
BASE = "torso_lift_link"
LEFT_TIP, RIGHT_TIP = "r_gripper_l_finger_tip_link", "r_gripper_r_finger_tip_link"
ARM = (
    "r_shoulder_pan_joint",
    "r_shoulder_lift_joint",
    "r_upper_arm_roll_joint",
    "r_elbow_flex_joint",
    "r_forearm_roll_joint",
    "r_wrist_flex_joint",
    "r_wrist_roll_joint",
)
TIP_MIMIC = '<mimic joint="r_gripper_l_finger_joint" multiplier="1" offset="0" />'


def _rotation_vector(r):
    """The rotation vector of a rotation matrix near the identity (written for the tests)."""
    angle = np.arccos(np.clip(0.5 * (np.trace(r) - 1.0), -1.0, 1.0))
    skew = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])
    return skew * (0.5 if angle < 1e-12 else angle / (2.0 * np.sin(angle)))


def _differences(chain, design, q, h=1e-5):
    """Central differences of the tool point and the rotation vector of the end frame's turn with
    respect to each coordinate (per radian for R, per length unit for P): shape (6, n)."""
    revolute = np.array([j.type == "R" for j in chain.joints])
    rotation0 = chain.frames(design, q)["rotation"]
    columns = []
    for k in range(q.size):
        step = np.zeros(q.size)
        step[k] = np.rad2deg(h) if revolute[k] else h
        ends = []
        for sign in (1.0, -1.0):
            frames = chain.frames(design, q + sign * step)
            point = frames["position"] + frames["rotation"] @ chain.tool
            ends.append(np.concatenate([point, _rotation_vector(frames["rotation"] @ rotation0.T)]))
        columns.append((ends[0] - ends[1]) / (2.0 * h))
    return np.stack(columns, axis=-1)


def _poses(chain, rng, count):
    """Poses within every coordinate's limits (a continuous joint: +-180 deg)."""
    lower, upper = np.array(chain.joint_limits()).T
    lower, upper = np.maximum(lower, -180.0), np.minimum(upper, 180.0)
    return rng.uniform(lower + 0.05 * (upper - lower), upper - 0.05 * (upper - lower), (count, lower.size))


def _variant(tmp_path, old, new, name="variant.urdf"):
    text = PR2.read_text()
    assert old in text
    path = tmp_path / name
    path.write_text(text.replace(old, new, 1))  # (the first: the left finger tip's)
    return path


def test_pose_coordinates_and_actuators_exclude_the_mimic_joints():
    left = UrdfChain(PR2, BASE, LEFT_TIP)
    assert left.pose_names == (*ARM, "r_gripper_l_finger_joint")
    assert [c.name for c in left.actuator_coordinates][-1] == "tau_r_gripper_l_finger_joint"
    assert left.mimic_joints() == (("r_gripper_l_finger_tip_joint", "r_gripper_l_finger_joint", 1.0, 0.0),)
    assert left.matrix_shape == (6, 8) and left.frames(np.zeros(0), np.zeros(8))["axes"].shape == (9, 3)
    # The other finger: its two joints follow the leader outside the chain, whose axis it is.
    right = UrdfChain(PR2, BASE, RIGHT_TIP)
    assert right.pose_names == left.pose_names
    assert [m[0] for m in right.mimic_joints()] == [
        "r_gripper_r_finger_joint",
        "r_gripper_r_finger_tip_joint",
    ]
    assert right.joint_limits()[-1] == pytest.approx((0.0, np.degrees(0.548)))


@pytest.mark.parametrize("tip", [LEFT_TIP, RIGHT_TIP])
def test_the_jacobian_is_the_derivative_of_the_kinematics_with_the_mimic_joints_following(tip, rng):
    chain = UrdfChain(PR2, BASE, tip)
    for q in _poses(chain, rng, 20):
        jacobian = chain.jacobian(np.zeros(0), q)
        np.testing.assert_allclose(jacobian, _differences(chain, np.zeros(0), q), atol=1e-7, rtol=0)
    # The fingertip's column: the finger's and the tip's turns together (they cancel: a parallel gripper).
    assert np.abs(jacobian[3:, -1]).max() < 1e-12 < np.abs(jacobian[:3, -1]).max()


@pytest.mark.parametrize("tip", [LEFT_TIP, RIGHT_TIP])
@pytest.mark.parametrize("task", ["spatial", "position"])
def test_the_compiled_kernel_equals_numpy(tip, task, rng):
    chain = UrdfChain(PR2, BASE, tip, task=task, tool=[0.01, 0.0, 0.0])
    kernel, options = chain.compiled()
    poses = _poses(chain, rng, 50)
    poses[::5, -1] = 40.0  # beyond the fingers' limits (31.4 deg): unreachable
    expected, valid = chain.design_matrix(np.zeros(0), poses)
    assert 0 < valid.sum() < valid.size
    out = np.empty(chain.matrix_shape)
    for pose, matrix, ok in zip(poses, expected, valid, strict=True):
        assert kernel(np.zeros(0), pose, options, out) == ok
        if ok:
            np.testing.assert_allclose(out, matrix, atol=1e-14, rtol=0)


def test_a_multiplier_of_0_is_the_mimic_joint_fixed_at_its_offset(tmp_path):
    mimic = _variant(tmp_path, TIP_MIMIC, TIP_MIMIC.replace('"1" offset="0"', '"0" offset="0.3"'))
    # The fixed tip: its origin turned by 0.3 rad about its axis, 0 0 -1.
    fixed_text = PR2.read_text().replace(
        '<joint name="r_gripper_l_finger_tip_joint" type="revolute">\n    <axis xyz="0 0 -1" />\n'
        '    <origin rpy="0 0 0"',
        '<joint name="r_gripper_l_finger_tip_joint" type="fixed">\n    <origin rpy="0 0 -0.3"',
    )
    fixed_path = tmp_path / "fixed.urdf"
    fixed_path.write_text(fixed_text.replace(f"    {TIP_MIMIC}\n", "", 1))
    follows, fixed = UrdfChain(mimic, BASE, LEFT_TIP), UrdfChain(fixed_path, BASE, LEFT_TIP)
    assert follows.pose_names == fixed.pose_names
    assert follows.mimic_joints() == (
        ("r_gripper_l_finger_tip_joint", "r_gripper_l_finger_joint", 0.0, pytest.approx(np.degrees(0.3))),
    )
    kernel, options = follows.compiled()
    out = np.empty(follows.matrix_shape)
    for q in _poses(follows, np.random.default_rng(5), 10):
        expected = fixed.jacobian(np.zeros(0), q)
        np.testing.assert_allclose(follows.jacobian(np.zeros(0), q), expected, atol=1e-14, rtol=0)
        assert kernel(np.zeros(0), q, options, out)
        np.testing.assert_allclose(out, expected, atol=1e-14, rtol=0)


def test_a_pose_putting_a_mimic_joint_beyond_its_limits_is_unreachable(tmp_path):
    double = _variant(tmp_path, TIP_MIMIC, TIP_MIMIC.replace('"1" offset="0"', '"2" offset="0"'))
    chain = UrdfChain(double, BASE, LEFT_TIP)
    poses = np.zeros((2, 8))
    poses[:, -1] = [10.0, 20.0]  # the tip at 20 and 40 deg: its upper limit is 31.4 deg
    _, valid = chain.design_matrix(np.zeros(0), poses)
    kernel, options = chain.compiled()
    out = np.empty(chain.matrix_shape)
    assert valid.tolist() == [True, False]
    assert [kernel(np.zeros(0), pose, options, out) for pose in poses] == [True, False]


def test_a_mimic_of_a_mimic_follows_the_first_leader(tmp_path):
    through = _variant(
        tmp_path,
        TIP_MIMIC,
        '<mimic joint="r_gripper_r_finger_joint" multiplier="2" offset="0.1" />',
        "a.urdf",
    )
    direct = _variant(tmp_path, TIP_MIMIC, TIP_MIMIC.replace('"1" offset="0"', '"2" offset="0.1"'), "b.urdf")
    a, b = UrdfChain(through, BASE, LEFT_TIP), UrdfChain(direct, BASE, LEFT_TIP)
    assert a.mimic_joints() == b.mimic_joints()
    q = np.array([10.0, 20.0, -30.0, -40.0, 50.0, -60.0, 70.0, 5.0])
    np.testing.assert_allclose(a.jacobian(np.zeros(0), q), b.jacobian(np.zeros(0), q), atol=1e-15)


PRISMATIC = """\
<robot name="slides">
  <link name="base"/><link name="a"/><link name="b"/><link name="c"/><link name="tip"/>
  <joint name="slide" type="prismatic">
    <parent link="base"/><child link="a"/><axis xyz="1 0 0"/><limit lower="-0.2" upper="0.2"/>
  </joint>
  <joint name="follower" type="prismatic">
    <parent link="a"/><child link="b"/><origin xyz="0 0.1 0"/><axis xyz="0 1 0"/>
    <mimic joint="slide" multiplier="-0.5" offset="0.01"/>
  </joint>
  <joint name="turn" type="revolute">
    <parent link="b"/><child link="c"/><origin xyz="0.2 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1"/><mimic joint="slide" multiplier="3"/>
  </joint>
  <joint name="wrist" type="continuous">
    <parent link="c"/><child link="tip"/><origin xyz="0.3 0 0" rpy="0.3 0 0"/><axis xyz="0 1 0"/>
  </joint>
</robot>
"""


def test_offsets_and_multipliers_are_converted_to_the_chains_units(tmp_path):
    path = tmp_path / "slides.urdf"
    path.write_text(PRISMATIC)
    chain = UrdfChain(path, "base", "tip", length_scale=1000.0, tool=[50.0, 0.0, 0.0])  # millimetres
    assert chain.pose_names == ("slide", "wrist")
    (follower, _, m1, c1), (turn, _, m2, c2) = chain.mimic_joints()
    assert (follower, m1, c1) == ("follower", -0.5, pytest.approx(10.0))  # mm per mm, mm
    assert (turn, c2) == ("turn", 0.0) and m2 == pytest.approx(np.degrees(3.0) / 1000.0)  # deg per mm
    kernel, options = chain.compiled()
    out = np.empty(chain.matrix_shape)
    for q in ([50.0, 30.0], [-120.0, -100.0]):
        q = np.array(q)
        jacobian = chain.jacobian(np.zeros(0), q)
        np.testing.assert_allclose(jacobian, _differences(chain, np.zeros(0), q, h=1e-4), atol=1e-7, rtol=0)
        assert kernel(np.zeros(0), q, options, out)
        np.testing.assert_allclose(out, jacobian, atol=1e-13, rtol=0)
    # The turn's limit, 1 rad, is 333 mm of the slide: beyond it (the slide's own limit is 200 mm) ...
    _, valid = chain.design_matrix(np.zeros(0), np.array([[190.0, 0.0], [210.0, 0.0]]))
    assert valid.tolist() == [True, False]


STUDY = """\
title = "PR2 right arm, a finger tip"
units = {{ length = "m" }}

[mechanism]
model = "urdf"
file = "{file}"
base = "torso_lift_link"
tip = "{tip}"
task = "position"
origins = {{ r_elbow_flex_joint = ["upper", 0, 0] }}

[design]
upper = {{ min = 0.3, max = 0.5, num = 3 }}

[workspace]
r_shoulder_pan_joint = 0
r_shoulder_lift_joint = 20
r_upper_arm_roll_joint = -30
r_elbow_flex_joint = {{ min = -90, max = -30, num = 3 }}
r_forearm_roll_joint = 0
r_wrist_flex_joint = -40
r_wrist_roll_joint = 0
r_gripper_l_finger_joint = 10

[task]
max = [10, 10, 10]

[actuators]
max = [30, 30, 30, 30, 30, 30, 30, 5]
"""


def _study(tmp_path, urdf=PR2, tip=LEFT_TIP):
    path = tmp_path / "study.toml"
    path.write_text(STUDY.format(file=urdf.as_posix(), tip=tip))
    return path


@pytest.mark.parametrize("tip", [LEFT_TIP, RIGHT_TIP])
def test_evaluate_and_validate_say_which_joints_mimic_which(tip, tmp_path, capsys):
    study = _study(tmp_path, tip=tip)
    assert main(["evaluate", str(study), "--set", "upper=0.4"]) == 0
    out = capsys.readouterr().out
    if tip == LEFT_TIP:
        line = "  mimic        r_gripper_l_finger_tip_joint = 1 * r_gripper_l_finger_joint + 0 deg\n"
    else:
        line = (
            "  mimic        r_gripper_r_finger_joint = 1 * r_gripper_l_finger_joint + 0 deg "
            "(r_gripper_l_finger_joint: outside the chain, a workspace axis all the same)\n"
        )
    assert line in out and "GII          0." in out
    assert main(["validate", str(study)]) == 0
    assert line in capsys.readouterr().out


@pytest.mark.parametrize(
    "mimic, message",
    [
        (
            '<mimic joint="r_gripper_l_finger" />',
            "joint 'r_gripper_l_finger_tip_joint' of 'bad.urdf' mimics 'r_gripper_l_finger', which is no "
            "joint of the file; did you mean 'r_gripper_l_finger_joint'?",
        ),
        (
            '<mimic joint="r_gripper_palm_joint" />',
            "mimics 'r_gripper_palm_joint', a fixed joint: a leader turns or slides",
        ),
        (
            '<mimic joint="r_gripper_l_finger_tip_joint" />',
            "the mimic joints r_gripper_l_finger_tip_joint -> r_gripper_l_finger_tip_joint form a loop",
        ),
    ],
)
def test_a_bad_mimic_exits_2_naming_the_joints(mimic, message, tmp_path, capsys):
    bad = _variant(tmp_path, TIP_MIMIC, mimic, "bad.urdf")
    assert main(["evaluate", str(_study(tmp_path, urdf=bad)), "--set", "upper=0.4"]) == 2
    err = capsys.readouterr().err
    assert message in err, err


def test_a_workspace_putting_a_mimic_beyond_its_limit_is_named(tmp_path, capsys):
    double = _variant(tmp_path, TIP_MIMIC, TIP_MIMIC.replace('"1" offset="0"', '"2" offset="0"'))
    study = _study(tmp_path, urdf=double)
    study.write_text(
        study.read_text().replace("r_gripper_l_finger_joint = 10", "r_gripper_l_finger_joint = [5, 10, 20]")
    )
    note = (
        "workspace r_gripper_l_finger_joint = 20 deg puts mimic joint r_gripper_l_finger_tip_joint beyond "
        "its limits, 0 to 31.3981 deg (its <limit> in variant.urdf): 3 of 9 poses unreachable"
    )
    assert main(["validate", str(study)]) == 0
    assert f"  warning      {note}\n" in capsys.readouterr().out
    assert main(["evaluate", str(study), "--set", "upper=0.4"]) == 0
    assert f"  limits       {note}\n" in capsys.readouterr().out


@pytest.mark.parametrize("tip", [LEFT_TIP, RIGHT_TIP])
def test_chains_with_mimic_joints_pass_check_model(tip):
    from isoscale.testing import check_model

    chain = UrdfChain(PR2, BASE, tip, origins={"r_elbow_flex_joint": ["upper", 0.0, 0.0]})
    check_model(chain, np.array([[0.3], [0.5]]), _poses(chain, np.random.default_rng(6), 8))
