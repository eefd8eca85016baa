"""Any task rows (issue 22 item 1): a task as a list of row names for serial chains and URDF arms.

The SCARA (RRPR) keeps f_x f_y f_z tau_z: its rows against finite differences of its pose and
against the full spatial Jacobian with rows removed, in any order; the named "planar" is the list
["f_x", "f_y", "tau_z"]; task-space poses of a row subset are the coordinates its rows control.
"""

from pathlib import Path

import numpy as np
import pytest

from isoscale import evaluate_design, joint_scaling, task_scaling
from isoscale.grids import Axis, Grid
from isoscale.models import SerialChain, UrdfChain
from isoscale.models.task_rows import NAMED_TASKS, TaskRows, read_task
from isoscale.studies import StudyError, parse_study
from isoscale.testing import check_model

HERE = Path(__file__).resolve().parent
EXAMPLES = HERE.parent / "examples"
SCARA_TASK = ["f_x", "f_y", "f_z", "tau_z"]
# A SCARA in DH: two arms in the base x-y plane (the second flips z down), a vertical slide
# (down, with the flipped z) and a wrist roll about it.
SCARA = [
    {"type": "R", "a": "a1", "d": 0.4},
    {"type": "R", "a": "a2", "alpha": 180},
    {"type": "P"},
    {"type": "R", "d": 0.05},
]
SCARA_DESIGN = np.array([0.35, 0.25])
SCARA_SEED = [20.0, 70.0, 0.1, 0.0]


def _scara(**options):
    return SerialChain(SCARA, tool=[0.0, 0.02, 0.03], **options)


def _joints(rng, count):
    revolute = [rng.uniform(-150, 150, count), rng.uniform(-150, 150, count)]
    return np.column_stack([*revolute, rng.uniform(0, 0.2, count), rng.uniform(-180, 180, count)])


# -- reading a task -----------------------------------------------------------------------------
@pytest.mark.parametrize(
    "value, velocity, message",
    [
        ("cartesian", False, "option 'task' must be one of ['spatial', 'position', 'planar'] or a list"),
        ([], False, "option 'task' must be a task name or a non-empty list of task rows, got []"),
        (3, False, "option 'task' must be a task name or a non-empty list of task rows, got 3"),
        (
            ["f_x", "f_y", "tau_q"],
            False,
            "task[2] must be one of [f_x, f_y, f_z, tau_x, tau_y, tau_z], got 'tau_q'",
        ),
        (["f_x", "f_x"], False, "task[1]: row 'f_x' is listed twice"),
        (["f_x", "v_y"], False, "task[1]: 'v_y' is a row of a velocity task"),
        (["v_x", "tau_z"], True, "task[1]: 'tau_z' is a row of a force task"),
        (["v_x", 5], True, "task[1] must be one of [v_x, v_y, v_z, w_x, w_y, w_z], got 5"),
    ],
)
def test_read_task_names_the_key_and_the_value(value, velocity, message):
    with pytest.raises(ValueError) as error:
        read_task(value, velocity)
    assert message in str(error.value)


def test_named_tasks_are_their_rows():
    for name, rows in NAMED_TASKS.items():
        assert read_task(name).rows == rows
    scara = read_task(["tau_z", "f_x", "f_z", "f_y"])
    assert scara.rows == (5, 0, 2, 1) and scara.pose_rows == (0, 1, 2, 5)
    assert [c.name for c in scara.pose_coordinates()] == ["x", "y", "z", "yaw"]
    assert [c.name for c in read_task("planar").pose_coordinates()] == ["x", "y", "theta"]
    assert [c.name for c in read_task(["f_x", "f_y", "tau_z"]).pose_coordinates()] == ["x", "y", "yaw"]
    assert [TaskRows(r).task_space_rotation for r in [(0, 1), (0, 5), (3, 4, 5, 0), (3,), (0, 3, 4)]] == [
        "none",
        "yaw",
        "all",
        None,
        None,
    ]


def test_the_chain_reports_its_task_coordinates_and_refuses_bad_rows():
    chain = _scara(task=SCARA_TASK)
    assert [c.name for c in chain.task_coordinates] == SCARA_TASK
    assert [c.kind for c in chain.task_coordinates] == ["force", "force", "force", "torque"]
    assert chain.matrix_shape == (4, 4) and chain.option_values["task"] == SCARA_TASK
    assert "task='[f_x, f_y, f_z, tau_z]'" in repr(chain)
    with pytest.raises(ValueError, match=r"task\[3\] must be one of"):
        _scara(task=["f_x", "f_y", "f_z", "tau"])
    with pytest.raises(ValueError, match="torque_point needs a task with a torque row"):
        _scara(task=["f_x", "f_y", "f_z"], torque_point=[0, 0, 0.1])
    _scara(task=["f_x", "tau_y"], torque_point=[0, 0, 0.1])  # a torque row: accepted


# -- the SCARA's rows -----------------------------------------------------------------------------
def test_the_scaras_rows_are_central_finite_differences_of_its_pose():
    chain = _scara(task=SCARA_TASK)
    rng = np.random.default_rng(1)
    revolute = np.array([True, True, False, True])
    h = 1e-6
    for q in _joints(rng, 10):
        matrix, valid = chain.design_matrix(SCARA_DESIGN, q)
        assert valid
        for k in range(4):
            step = np.zeros(4)
            step[k] = np.rad2deg(h) if revolute[k] else h  # the Jacobian is per radian
            plus, minus = chain.tool_pose(SCARA_DESIGN, q + step), chain.tool_pose(SCARA_DESIGN, q - step)
            difference = (plus - minus) / (2 * h)
            difference[3] = np.deg2rad(difference[3])  # yaw in degrees -> the rate about z
            np.testing.assert_allclose(matrix[:, k], difference, atol=1e-8)


def test_the_scaras_rows_are_the_spatial_jacobians_rows_in_the_tasks_order():
    rng = np.random.default_rng(2)
    q = _joints(rng, 30)
    full = _scara().jacobian(SCARA_DESIGN, q)
    spatial, _ = _scara().design_matrix(SCARA_DESIGN, q)
    np.testing.assert_array_equal(spatial, full)
    reversed_spatial = [
        "tau_z",
        "tau_y",
        "tau_x",
        "f_z",
        "f_y",
        "f_x",
    ]  # (six rows: the kernel's in-place path)
    for task in (
        SCARA_TASK,
        ["tau_z", "f_x", "f_z", "f_y"],
        ["f_z", "tau_x"],
        ["tau_y", "tau_x", "f_y"],
        reversed_spatial,
    ):
        chain = _scara(task=task)
        rows = list(chain.task_rows.rows)
        matrix, valid = chain.design_matrix(SCARA_DESIGN, q)
        assert valid.all()
        np.testing.assert_array_equal(matrix, full[:, rows])
        check_model(chain, SCARA_DESIGN[None], q[:8])  # the compiled kernel gives the same rows


def _gii(chain, design, workspace, task_max, actuators):
    params = dict(zip(chain.design_names, design, strict=True))
    return evaluate_design(chain, params, workspace, task_scaling(task_max), joint_scaling(actuators)).gii


def test_a_permuted_task_permutes_the_rows_and_keeps_the_gii():
    workspace = Grid(
        [
            Axis.from_num("q1", -60, 60, 3),
            Axis.from_num("q2", 30, 150, 4),
            Axis.single("q3", 0.1),
            Axis.from_num("q4", 0, 90, 2),
        ]
    )
    scara = _gii(_scara(task=SCARA_TASK), SCARA_DESIGN, workspace, [20, 20, 50, 2], [30, 20, 100, 3])
    permuted = _gii(
        _scara(task=["tau_z", "f_x", "f_z", "f_y"]),
        SCARA_DESIGN,
        workspace,
        [2, 20, 50, 20],
        [30, 20, 100, 3],
    )
    assert 0 < scara < 1 and permuted == pytest.approx(scara, rel=1e-12)


# -- the named planar task is the list ----------------------------------------------------------
PLANAR_RRR = [{"type": "R", "a": "l1"}, {"type": "R", "a": "l2"}, {"type": "R", "a": "l3"}]


@pytest.mark.parametrize("poses", ["joint", "task"])
def test_the_named_planar_task_is_the_list_f_x_f_y_tau_z(poses):
    seed = {"seed": [60.0, -90.0, 0.0]} if poses == "task" else {}
    named = SerialChain(PLANAR_RRR, task="planar", poses=poses, **seed)
    listed = SerialChain(PLANAR_RRR, task=["f_x", "f_y", "tau_z"], poses=poses, **seed)
    assert [c.name for c in listed.task_coordinates] == [c.name for c in named.task_coordinates]
    if poses == "task":
        workspace = Grid(
            [
                Axis.from_num("x", -5, 5, 11),
                Axis.from_num("y", 5, 15, 11),
                Axis.from_step("theta", -180, 180, 20),
            ]
        )
        assert named.pose_names == ("x", "y", "theta") and listed.pose_names == ("x", "y", "yaw")
        listed_workspace = Grid([*workspace.axes[:2], Axis.from_step("yaw", -180, 180, 20)])
    else:
        workspace = listed_workspace = Grid(
            [
                Axis.from_num("q1", -90, 90, 7),
                Axis.from_num("q2", -150, -30, 7),
                Axis.from_num("q3", -90, 90, 5),
            ]
        )
    design = np.array([9.6, 6.6, 0.0])
    reference = _gii(named, design, workspace, [1, 3, 5], [4, 2, 1])
    assert 0.05 < reference < 1
    assert _gii(listed, design, listed_workspace, [1, 3, 5], [4, 2, 1]) == pytest.approx(
        reference, rel=1e-12, abs=1e-12
    )


def test_only_the_named_planar_task_checks_the_plane():
    spatial_arm = [{"type": "R", "alpha": 90}, {"type": "R", "a": 0.4}, {"type": "R", "a": 0.3}]
    with pytest.raises(ValueError, match="task 'planar' needs a chain that moves in the base x-y plane"):
        SerialChain(spatial_arm, task="planar")
    SerialChain(spatial_arm, task=["f_x", "f_y", "tau_z"])  # a list: the rows, no check


# -- velocities -------------------------------------------------------------------------------
def test_a_velocity_list_task_keeps_the_twist_rows():
    chain = _scara(task=["v_x", "v_y", "v_z", "w_z"], relation="velocity")
    assert [c.name for c in chain.task_coordinates] == ["v_x", "v_y", "v_z", "w_z"]
    assert [c.kind for c in chain.task_coordinates] == ["velocity"] * 3 + ["angular_velocity"]
    assert [c.name for c in chain.actuator_coordinates] == ["qd1", "qd2", "qd3", "qd4"]
    q = _joints(np.random.default_rng(3), 5)
    matrix, _ = chain.design_matrix(SCARA_DESIGN, q)
    force, _ = _scara(task=SCARA_TASK).design_matrix(SCARA_DESIGN, q)
    np.testing.assert_array_equal(matrix, force)
    with pytest.raises(ValueError, match=r"task\[0\]: 'f_x' is a row of a force task"):
        _scara(task=SCARA_TASK, relation="velocity")


# -- URDF arms ----------------------------------------------------------------------------------
def test_a_urdf_arm_with_a_list_task():
    arm = EXAMPLES / "arm.urdf"
    full = UrdfChain(arm, "base_link", "flange", tool=[0, 0, 0.1])
    chain = UrdfChain(arm, "base_link", "flange", tool=[0, 0, 0.1], task=["tau_x", "f_z", "f_x", "tau_z"])
    assert [c.name for c in chain.task_coordinates] == ["tau_x", "f_z", "f_x", "tau_z"]
    q = np.random.default_rng(4).uniform(-60, 60, (8, 6))
    matrix, valid = chain.design_matrix(np.zeros(0), q)
    spatial, _ = full.design_matrix(np.zeros(0), q)
    assert valid.all()
    np.testing.assert_array_equal(matrix, spatial[:, [3, 2, 0, 5]])
    check_model(chain, np.zeros((1, 0)), q)
    reversed_spatial = UrdfChain(
        arm, "base_link", "flange", task=["tau_z", "tau_y", "tau_x", "f_z", "f_y", "f_x"]
    )
    check_model(reversed_spatial, np.zeros((1, 0)), q)
    planar = UrdfChain(HERE / "data" / "planar_rrr.urdf", "base", "tip", task=["tau_z", "f_y"])
    check_model(planar, np.zeros((1, 0)), np.array([[30.0, -60.0, 20.0], [0.0, 45.0, 90.0]]))


# -- task-space poses of a row subset -----------------------------------------------------------
def test_task_space_poses_refuse_rotation_rows_no_pose_coordinates_control():
    for task in (["f_x", "f_y", "f_z", "tau_x"], ["f_x", "f_y", "tau_x", "tau_y"], ["tau_y", "tau_z", "f_x"]):
        with pytest.raises(ValueError) as error:
            _scara(task=task, poses="task", seed=SCARA_SEED)
        message = str(error.value)
        assert "task-space poses need the task's torque rows to be none, tau_z alone" in message
        assert "joint-space poses (poses = 'joint') take any rows" in message
        _scara(task=task)  # joint space: any rows
    with pytest.raises(
        ValueError, match=r"task \[v_x, w_x\]: .* rotation rows to be none, w_z alone .* got w_x;"
    ):
        _scara(task=["v_x", "w_x"], relation="velocity", poses="task", seed=SCARA_SEED)


def test_the_scara_reaches_task_space_targets():
    chain = _scara(task=SCARA_TASK, poses="task", seed=SCARA_SEED)
    assert chain.pose_names == ("x", "y", "z", "yaw")
    assert [c.kind for c in chain.pose_coordinates] == ["length"] * 3 + ["angle"]
    rng = np.random.default_rng(6)
    q = np.array(SCARA_SEED) + np.column_stack(
        [
            rng.uniform(-40, 40, 60),
            rng.uniform(-40, 40, 60),
            rng.uniform(-0.08, 0.08, 60),
            rng.uniform(-90, 90, 60),
        ]
    )
    targets = chain.tool_pose(SCARA_DESIGN, q)
    assert targets.shape == (60, 4)
    solved, reachable = chain.inverse_kinematics(SCARA_DESIGN, targets)
    assert reachable.all()
    reached = chain.tool_pose(SCARA_DESIGN, solved)
    np.testing.assert_allclose(reached[:, :3], targets[:, :3], atol=1e-9)
    yaw_error = np.deg2rad(reached[:, 3] - targets[:, 3])
    np.testing.assert_allclose(np.arctan2(np.sin(yaw_error), np.cos(yaw_error)), 0.0, atol=1e-9)
    np.testing.assert_allclose(solved, q, atol=1e-7)  # the seed's branch: the same elbow
    # The design matrix at the targets is the joint-space one at the solutions, compiled too.
    matrix, valid = chain.design_matrix(SCARA_DESIGN, targets)
    joint, _ = _scara(task=SCARA_TASK).design_matrix(SCARA_DESIGN, solved)
    assert valid.all()
    np.testing.assert_allclose(matrix, joint, atol=1e-12)
    check_model(chain, SCARA_DESIGN[None], targets[:10])


def test_free_coordinates_are_left_to_the_minimum_norm_steps():
    # x, y and yaw of the SCARA (z free, three rows for four joints: redundant)
    chain = _scara(task=["f_x", "f_y", "tau_z"], poses="task", seed=SCARA_SEED)
    assert chain.pose_names == ("x", "y", "yaw")
    targets = np.array([[0.3, 0.3, 40.0], [0.1, 0.45, -120.0], [0.5, 0.05, 175.0]])
    solved, reachable = chain.inverse_kinematics(SCARA_DESIGN, targets)
    assert reachable.all()
    np.testing.assert_allclose(chain.tool_pose(SCARA_DESIGN, solved), targets, atol=1e-9)
    np.testing.assert_allclose(solved[:, 2], SCARA_SEED[2], atol=1e-12)  # the slide does not move x, y, yaw


# -- studies ------------------------------------------------------------------------------------
def _study(task):
    return {
        "mechanism": {
            "model": "serial-chain",
            "task": task,
            "joints": [
                {"type": "R", "a": 0.4},
                {"type": "R", "a": 0.3, "alpha": 180},
                {"type": "P"},
                {"type": "R"},
            ],
        },
        "workspace": {"q1": 0, "q2": {"min": 30, "max": 90, "num": 3}, "q3": 0.1, "q4": 0},
        "task": {"max": [10, 10, 10, 1][: len(task) if isinstance(task, list) else 4]},
        "actuators": {"max": [5, 5, 50, 1]},
    }


def test_a_study_takes_a_list_task_and_names_a_bad_row():
    study = parse_study(_study(SCARA_TASK))
    assert [c.name for c in study.model.task_coordinates] == SCARA_TASK
    assert study.options["task"] == SCARA_TASK
    with pytest.raises(StudyError, match=r"mechanism: task\[1\] must be one of .*got 'f_q'"):
        parse_study(_study(["f_x", "f_q", "f_z", "tau_z"]))
    with pytest.raises(StudyError, match=r"mechanism: option 'task' must be one of .* got 'scara'"):
        parse_study(_study("scara"))


def test_the_scara_example_study():
    from isoscale.studies import load_study

    study = load_study(EXAMPLES / "scara.toml")
    assert study.options["task"] == SCARA_TASK
    assert study.model.pose_names == ("x", "y", "z", "yaw")
