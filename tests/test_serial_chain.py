"""Serial chains from DH tables: Jacobians against the Robotics Toolbox and finite differences."""

import numpy as np
import pytest

from isoscale.models import SerialChain

rtb = pytest.importorskip("roboticstoolbox")

CONFIGURATIONS = 100


def _rtb_robot_table(robot):
    """Our joint table for a Robotics Toolbox DHRobot (angles in degrees, offsets into theta or d)."""
    joints = []
    for link in robot.links:
        revolute = link.isrevolute
        joint = {
            "type": "R" if revolute else "P",
            "a": link.a,
            "alpha": np.rad2deg(link.alpha),
            "d": link.d + (0.0 if revolute else link.offset),
            "theta": np.rad2deg(link.offset) if revolute else np.rad2deg(link.theta),
        }
        joints.append(joint)
    return joints


def _ours(chain, robot, q):
    """Our Jacobian (NumPy and compiled) at RTB joint values q (radians for R)."""
    revolute = np.array([link.isrevolute for link in robot.links])
    joints = np.where(revolute, np.rad2deg(q), q)
    design = np.zeros(len(chain.design_names))
    numpy_matrix, valid = chain.design_matrix(design, joints)
    kernel, options = chain.compiled()
    compiled = np.empty(chain.matrix_shape)
    assert kernel(design, joints, options, compiled) and valid
    return numpy_matrix, compiled


def _rprprp():
    """A chain with odd revolute and even prismatic joints (the paper's eq. 20-24 arm)."""
    return rtb.DHRobot(
        [
            rtb.RevoluteDH(d=0.4, alpha=np.pi / 2),
            rtb.PrismaticDH(theta=np.pi / 2, alpha=np.pi / 2, offset=0.2),
            rtb.RevoluteDH(a=0.3, alpha=-np.pi / 2, offset=0.3),
            rtb.PrismaticDH(theta=np.pi / 2, alpha=np.pi / 2, offset=0.1),
            rtb.RevoluteDH(d=0.15, alpha=np.pi / 2),
            rtb.PrismaticDH(a=0.02, alpha=-np.pi / 2, offset=0.05),
        ],
        name="RPRPRP",
    )


ROBOTS = {
    "puma560": (lambda: rtb.models.DH.Puma560(), "dh"),
    "panda": (lambda: rtb.models.DH.Panda(), "mdh"),
    "rprprp": (_rprprp, "dh"),
}


@pytest.mark.slow
@pytest.mark.parametrize("name", list(ROBOTS))
def test_jacobian_agrees_with_the_robotics_toolbox(name):
    make, convention = ROBOTS[name]
    robot = make()
    tool = robot.tool.t  # the tool frame's origin in the last link frame
    chain = SerialChain(_rtb_robot_table(robot), tool=tool, convention=convention)
    rng = np.random.default_rng(len(name))
    for _ in range(CONFIGURATIONS):
        q = rng.uniform(-np.pi, np.pi, robot.n)
        q[~np.array([link.isrevolute for link in robot.links])] = rng.uniform(-0.3, 0.5)
        expected = robot.jacob0(q)
        numpy_matrix, compiled = _ours(chain, robot, q)
        np.testing.assert_allclose(numpy_matrix, expected, atol=1e-10, rtol=0)
        np.testing.assert_allclose(compiled, expected, atol=1e-10, rtol=0)
        np.testing.assert_allclose(
            chain.forward_kinematics(np.zeros(0), _degrees(robot, q)), robot.fkine(q).t, atol=1e-12
        )


def _degrees(robot, q):
    revolute = np.array([link.isrevolute for link in robot.links])
    return np.where(revolute, np.rad2deg(q), q)


@pytest.mark.parametrize("convention", ["dh", "mdh"])
def test_jacobian_agrees_with_central_finite_differences(convention):
    chain = SerialChain(
        [
            {"type": "R", "d": "d1", "alpha": 90},
            {"type": "P", "theta": 90, "alpha": -90, "a": 0.05},
            {"type": "R", "a": "a3", "alpha": 90, "theta": 10},
            {"type": "P", "a": 0.1, "alpha": 90},
            {"type": "R", "d": 0.15, "alpha": "twist"},
            {"type": "R", "a": 0.02},
            {"type": "R", "d": 0.1, "alpha": -90},
        ],
        tool=[0.01, -0.02, 0.12],
        convention=convention,
    )
    rng = np.random.default_rng(7)
    design = np.array([0.4, 0.3, 35.0])  # d1, a3, twist
    revolute = np.array([j.type == "R" for j in chain.joints])
    step = 1e-6
    for _ in range(20):
        q = np.where(revolute, rng.uniform(-180, 180, 7), rng.uniform(-0.2, 0.4, 7))
        jacobian = chain.jacobian(design, q)
        for k in range(7):
            # A step of 1e-6 rad (in degrees for R) or 1e-6 length (P).
            dq = np.zeros(7)
            dq[k] = np.rad2deg(step) if revolute[k] else step
            plus, minus = chain.frames(design, q + dq), chain.frames(design, q - dq)
            p_plus = plus["position"] + plus["rotation"] @ chain.tool
            p_minus = minus["position"] + minus["rotation"] @ chain.tool
            np.testing.assert_allclose(jacobian[:3, k], (p_plus - p_minus) / (2 * step), atol=1e-8)
            # Angular velocity: the skew part of dR/dq R^T.
            skew = (plus["rotation"] - minus["rotation"]) / (2 * step) @ chain.frames(design, q)["rotation"].T
            omega = np.array([skew[2, 1], skew[0, 2], skew[1, 0]])
            np.testing.assert_allclose(jacobian[3:, k], omega, atol=1e-8)


def test_task_rows_and_coordinates():
    joints = [{"type": "R", "a": 1.0}, {"type": "P", "alpha": -90, "theta": 90}, {"type": "R", "alpha": 90}]
    spatial = SerialChain(joints)
    q = np.array([30.0, 0.4, -20.0])
    full = spatial.jacobian(np.zeros(0), q)
    for task, rows in (("spatial", [0, 1, 2, 3, 4, 5]), ("position", [0, 1, 2])):
        chain = SerialChain(joints, task=task)
        matrix, _ = chain.design_matrix(np.zeros(0), q)
        np.testing.assert_array_equal(matrix, full[rows])
        assert chain.matrix_shape == (len(rows), 3)
    assert [c.name for c in spatial.actuator_coordinates] == ["tau1", "f2", "tau3"]
    assert [c.kind for c in spatial.pose_coordinates] == ["angle", "length", "angle"]
    assert [c.name for c in spatial.task_coordinates] == ["f_x", "f_y", "f_z", "tau_x", "tau_y", "tau_z"]


@pytest.mark.slow
def test_torque_point_gives_the_moments_about_it():
    # Joint torques for a wrench given as a force f and the torque tau_c about the point c:
    # directly, tau_p = tau_c + (c - p) x f at the tool point p, and J_p^T (f, tau_p).
    joints = [
        {"type": "R", "d": 0.3, "alpha": 90},
        {"type": "R", "a": 0.4},
        {"type": "R", "a": 0.3, "alpha": -90},
        {"type": "R", "alpha": 90},
    ]
    tool, torque_point = np.array([0.0, 0.0, 0.1]), np.array([0.05, 0.02, 0.3])
    at_tool = SerialChain(joints, tool=tool)
    at_point = SerialChain(joints, tool=tool, torque_point=torque_point)
    rng = np.random.default_rng(3)
    for _ in range(20):
        q = rng.uniform(-180, 180, 4)
        f, tau_c = rng.standard_normal(3), rng.standard_normal(3)
        frames = at_tool.frames(np.zeros(0), q)
        p = frames["position"] + frames["rotation"] @ tool
        c = frames["position"] + frames["rotation"] @ torque_point
        tau_p = tau_c + np.cross(c - p, f)
        direct = at_tool.jacobian(np.zeros(0), q).T @ np.concatenate([f, tau_p])
        np.testing.assert_allclose(
            at_point.jacobian(np.zeros(0), q).T @ np.concatenate([f, tau_c]), direct, atol=1e-12
        )
        # The same as the paper's S'_R with the off-diagonal block [c - p]_x R (eq. 20), R = I here.
        skew = np.array(
            [[0, -(c - p)[2], (c - p)[1]], [(c - p)[2], 0, -(c - p)[0]], [-(c - p)[1], (c - p)[0], 0]]
        )
        s_r = np.block([[np.eye(3), np.zeros((3, 3))], [skew, np.eye(3)]])
        np.testing.assert_allclose(
            at_point.jacobian(np.zeros(0), q).T, at_tool.jacobian(np.zeros(0), q).T @ s_r, atol=1e-12
        )
        kernel, options = at_point.compiled()
        out = np.empty((6, 4))
        kernel(np.zeros(0), q, options, out)
        np.testing.assert_allclose(out, at_point.jacobian(np.zeros(0), q), atol=1e-14)


def test_planar_task_needs_a_planar_chain():
    planar = SerialChain(
        [{"type": "R", "a": 1}, {"type": "R", "a": 1}, {"type": "R", "a": 0.5}], task="planar"
    )
    matrix, _ = planar.design_matrix(np.zeros(0), np.array([10.0, 20.0, 30.0]))
    assert matrix.shape == (3, 3) and np.allclose(matrix[2], 1.0)
    with pytest.raises(ValueError, match="x-y plane"):
        SerialChain([{"type": "R", "alpha": 90}, {"type": "R", "a": 1}], task="planar")


@pytest.mark.parametrize(
    "joints, message",
    [
        ([{"type": "X"}], r"joints\[0\].type must be \"R\""),
        ([{"type": "R"}, {"a": 1}], r"joints\[1\].type: missing"),
        ([{"type": "R", "length": 1}], r"joints\[0\].length: unknown entry"),
        ([{"type": "R", "a": float("nan")}], r"joints\[0\].a must be a finite number"),
        ([{"type": "R", "a": "x", "alpha": "x"}], r"'x' is used both as a length and an angle"),
        ([], "non-empty list"),
    ],
)
def test_bad_joint_tables(joints, message):
    with pytest.raises(ValueError, match=message):
        SerialChain(joints)


# -- task-space poses: inverse kinematics --------------------------------------------------------

PUMA_JOINTS = [
    {"type": "R", "d": 0.6718, "alpha": 90},
    {"type": "R", "a": 0.4318},
    {"type": "R", "a": 0.0203, "d": 0.15005, "alpha": -90},
    {"type": "R", "d": 0.4318, "alpha": 90},
    {"type": "R", "alpha": -90},
    {"type": "R"},
]
PUMA_SEED = [0.0, 45.0, -180.0, 0.0, 45.0, 0.0]


def _rotation(rpy):
    roll, pitch, yaw = np.deg2rad(rpy)
    rx = np.array([[1, 0, 0], [0, np.cos(roll), -np.sin(roll)], [0, np.sin(roll), np.cos(roll)]])
    ry = np.array([[np.cos(pitch), 0, np.sin(pitch)], [0, 1, 0], [-np.sin(pitch), 0, np.cos(pitch)]])
    rz = np.array([[np.cos(yaw), -np.sin(yaw), 0], [np.sin(yaw), np.cos(yaw), 0], [0, 0, 1]])
    return rz @ ry @ rx


@pytest.mark.slow
def test_inverse_kinematics_round_trip_of_a_spatial_arm():
    chain = SerialChain(PUMA_JOINTS, tool=[0, 0, 0.1], poses="task", seed=PUMA_SEED)
    joints = SerialChain(PUMA_JOINTS, tool=[0, 0, 0.1])
    rng = np.random.default_rng(11)
    # Targets: the tool poses of joint values around the seed (the seed's branch).
    q = np.array(PUMA_SEED) + rng.uniform(-25, 25, (200, 6))
    targets = chain.tool_pose(np.zeros(0), q)
    solved, reachable = chain.inverse_kinematics(np.zeros(0), targets)
    assert reachable.all()
    frames = joints.frames(np.zeros(0), solved)
    np.testing.assert_allclose(
        joints.forward_kinematics(np.zeros(0), solved), targets[:, :3], atol=1e-9, rtol=0
    )
    expected = np.array([_rotation(t[3:]) for t in targets])
    np.testing.assert_allclose(frames["rotation"], expected, atol=1e-9, rtol=0)
    # The compiled kernel, pose by pose, gives the Jacobian at that solution.
    kernel, options = chain.compiled()
    out = np.empty((6, 6))
    for k in range(0, 200, 20):
        assert kernel(np.zeros(0), targets[k], options, out)
        np.testing.assert_allclose(out, joints.jacobian(np.zeros(0), solved[k]), atol=1e-9)


def test_out_of_reach_poses_are_unreachable():
    chain = SerialChain(PUMA_JOINTS, poses="task", seed=PUMA_SEED)
    far = np.array([[3.0, 0.0, 0.5, 0, 0, 0], [0.0, 0.0, -2.0, 0, 90, 0]])
    joints, reachable = chain.inverse_kinematics(np.zeros(0), far)
    assert not reachable.any() and (joints == 0).all()
    matrix, valid = chain.design_matrix(np.zeros(0), far)
    assert not valid.any() and (matrix == 0).all()


@pytest.mark.parametrize("seed, sign", [([60.0, -90.0, 0.0], -1), ([0.0, 90.0, 0.0], 1)])
def test_the_branch_is_the_seeds(seed, sign):
    chain = SerialChain(
        [{"type": "R", "a": 9.6}, {"type": "R", "a": 6.6}, {"type": "R", "a": 1.0}],
        task="planar",
        poses="task",
        seed=seed,
    )
    # Wrists within 4 to 15.9 of the base: inside the reach annulus [3, 16.2] of the arm.
    xs, ys, thetas = np.meshgrid(np.linspace(-5, 5, 11), np.linspace(5, 14, 10), np.arange(-180, 180, 30))
    targets = np.stack([xs.ravel(), ys.ravel(), thetas.ravel()], axis=-1)
    joints, reachable = chain.inverse_kinematics(np.zeros(0), targets)
    assert reachable.all()
    assert (np.sign(joints[:, 1]) == sign).all()  # the elbow stays on the seed's side
    np.testing.assert_allclose(chain.tool_pose(np.zeros(0), joints)[:, :2], targets[:, :2], atol=1e-9)


def test_a_path_through_a_singularity_is_not_followed_to_the_other_branch():
    # Two equal links: the straight path from the seed's wrist to the opposite side passes near
    # the base, where the folded arm (q2 = 180 deg, det J = 0) separates the branches. Following
    # it would end on the other elbow branch: the pose is reported unreachable instead.
    chain = SerialChain(
        [{"type": "R", "a": 1.0}, {"type": "R", "a": 1.0}, {"type": "R", "a": 0.0}],
        task="planar",
        poses="task",
        seed=[10.0, -100.0, 0.0],
    )
    x, y, theta = chain.tool_pose(np.zeros(0), np.array([10.0, -100.0, 0.0]))
    across = np.array([[-0.9 * x + 0.01, -0.9 * y, theta], [0.5 * x, 0.5 * y, theta]])
    joints, reachable = chain.inverse_kinematics(np.zeros(0), across)
    assert reachable.tolist() == [False, True]
    assert joints[1, 1] < 0  # the reachable one stays elbow up, as the seed


def test_task_space_needs_a_seed_and_enough_joints():
    with pytest.raises(ValueError, match="seed"):
        SerialChain(PUMA_JOINTS, poses="task")
    with pytest.raises(ValueError, match="at least as many joints"):
        SerialChain(PUMA_JOINTS[:4], poses="task", seed=[0, 0, 0, 0])
    with pytest.raises(ValueError, match="one finite joint value per joint"):
        SerialChain(PUMA_JOINTS, poses="task", seed=[0, 0])


def test_a_redundant_arm_reaches_task_poses_with_the_minimum_norm_steps():
    joints7 = [
        {"type": "R", "d": 0.333},
        {"type": "R", "alpha": -90},
        {"type": "R", "d": 0.316, "alpha": 90},
        {"type": "R", "a": 0.0825, "alpha": 90},
        {"type": "R", "d": 0.384, "a": -0.0825, "alpha": -90},
        {"type": "R", "alpha": 90},
        {"type": "R", "d": 0.107, "a": 0.088, "alpha": 90},
    ]
    seed = [0.0, -20.0, 0.0, -120.0, 0.0, 100.0, 45.0]
    chain = SerialChain(joints7, convention="mdh", poses="task", seed=seed)
    rng = np.random.default_rng(5)
    targets = chain.tool_pose(np.zeros(0), np.array(seed) + rng.uniform(-15, 15, (50, 7)))
    solved, reachable = chain.inverse_kinematics(np.zeros(0), targets)
    assert reachable.all()
    np.testing.assert_allclose(chain.tool_pose(np.zeros(0), solved)[:, :3], targets[:, :3], atol=1e-9)
    matrix, _ = chain.design_matrix(np.zeros(0), targets[:3])
    assert matrix.shape == (3, 6, 7)


def _planar_problem_gii(model, params, actuators):
    from isoscale import evaluate_design, joint_scaling, task_scaling
    from isoscale.grids import Axis, Grid

    workspace = Grid(
        [Axis.from_num("x", -5, 5, 21), Axis.from_num("y", 5, 15, 21), Axis.from_step("theta", -180, 180, 10)]
    )
    return evaluate_design(model, params, workspace, task_scaling([1, 3, 5]), joint_scaling(actuators)).gii


def test_the_papers_rrr_as_a_serial_chain_gives_the_planar_rrr_gii():
    from isoscale import get_model
    from isoscale.reproduction import published_designs

    params = published_designs()["eq42"].params
    reference = _planar_problem_gii(get_model("planar-rrr", branch="up"), params, [4, 2, 1])
    chain = SerialChain(
        [{"type": "R", "a": "l1"}, {"type": "R", "a": "l2"}, {"type": "R", "a": "l3"}],
        task="planar",
        poses="task",
        seed=[60.0, -90.0, 0.0],  # elbow up, as branch = "up"
    )
    assert _planar_problem_gii(chain, params, [4, 2, 1]) == pytest.approx(reference, rel=1e-10)
    assert reference == pytest.approx(published_designs()["eq42"].gii, abs=1e-3)  # published to 3 digits


def test_the_papers_rpr_as_a_serial_chain_gives_the_planar_rpr_gii():
    from isoscale import get_model
    from isoscale.reproduction import published_designs

    design = published_designs()["rpr"].params  # l, t1 = tau1/tau3, f2 = f2/tau3
    actuators = [design["t1"], design["f2"], 1.0]
    reference = _planar_problem_gii(get_model("planar-rpr"), {"l": design["l"]}, actuators)
    # Planar RPR in DH: the prismatic axis along link 1 needs alpha = 90 before and -90 after it.
    chain = SerialChain(
        [
            {"type": "R", "theta": 90, "alpha": 90},
            {"type": "P", "alpha": -90},
            {"type": "R", "theta": -90, "a": "l"},
        ],
        task="planar",
        poses="task",
        seed=[60.0, 10.0, 0.0],  # a positive extension q2, as planar-rpr's q2 = |w|
    )
    assert _planar_problem_gii(chain, {"l": design["l"]}, actuators) == pytest.approx(reference, rel=1e-10)
    assert reference == pytest.approx(published_designs()["rpr"].gii, abs=1e-3)


@pytest.mark.slow
def test_check_model_checks_the_kinematics_by_finite_differences(monkeypatch):
    from isoscale.testing import check_model

    chain = SerialChain(PUMA_JOINTS, tool=[0.0, 0.0, 0.1])
    rng = np.random.default_rng(9)
    poses = rng.uniform(-170, 170, (6, 6))
    check_model(chain, np.zeros((1, 0)), poses)
    # A forward kinematics that disagrees with the Jacobian (a tool point 1 cm off along x).
    right = chain.forward_kinematics
    monkeypatch.setattr(chain, "forward_kinematics", lambda d, q: right(d, q) + 0.01 * np.asarray(q)[..., :1])
    with pytest.raises(AssertionError, match="finite differences of forward_kinematics"):
        check_model(chain, np.zeros((1, 0)), poses)
