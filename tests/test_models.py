"""The mechanism models: Jacobians against finite differences of their own kinematics."""

import numpy as np
import pytest

from isoscale import get_model, model_names
from isoscale.models import Planar3RPR, PlanarRPR, PlanarRRMass, PlanarRRR

STEP = 1e-6


def central_difference(function, point, step=STEP):
    """d function / d point by central differences; function maps (k,) -> (r,)."""
    columns = []
    for k in range(point.size):
        offset = np.zeros_like(point)
        offset[k] = step
        columns.append((function(point + offset) - function(point - offset)) / (2 * step))
    return np.stack(columns, axis=-1)


def test_registry_names_are_the_contract():
    assert set(model_names()) >= {"planar-3rpr", "planar-rrr", "planar-rpr", "planar-rr"}
    assert get_model("planar-3rpr").design_names == ("l1", "l2", "l3", "l4", "theta0")
    assert get_model("planar-rrr").pose_names == ("x", "y", "theta")
    assert [c.name for c in get_model("planar-rpr").actuator_coordinates] == ["tau1", "f2", "tau3"]
    assert [c.kind for c in get_model("planar-rpr").actuator_coordinates] == ["torque", "force", "torque"]
    rr = get_model("planar-rr")
    assert rr.design_names == ("l1", "l2", "link_mass", "actuator_mass")
    assert [c.name for c in rr.task_coordinates] == ["a_i", "a_j"]
    assert [c.kind for c in rr.task_coordinates] == ["acceleration"] * 2


def test_3rpr_jacobian_matches_inverse_kinematics(rng):
    model = Planar3RPR()
    for _ in range(20):
        design = np.concatenate([rng.uniform(0.5, 10, 3), [20.0], rng.uniform(-180, 180, 1)])
        pose = np.concatenate([rng.uniform(-5, 5, 2), rng.uniform(-30, 30, 1)])
        matrix, valid = model.design_matrix(design, pose)
        assert valid

        def legs(x, design=design):  # pose with theta in radians -> leg lengths
            return model.inverse_kinematics(design, np.array([x[0], x[1], np.rad2deg(x[2])]))

        expected = central_difference(legs, np.array([pose[0], pose[1], np.deg2rad(pose[2])]))
        np.testing.assert_allclose(matrix, expected, rtol=1e-7, atol=1e-8)


@pytest.mark.parametrize("branch", ["up", "down"])
@pytest.mark.parametrize("cls", [PlanarRRR, PlanarRPR])
def test_serial_jacobian_matches_forward_kinematics(cls, branch, rng):
    model = cls(branch=branch) if "branch" in cls.options else cls()
    checked = 0
    while checked < 20:
        design = rng.uniform(0.5, 10, len(model.design_parameters))
        pose = np.array([rng.uniform(-5, 5), rng.uniform(5, 15), rng.uniform(-180, 180)])
        joints, reachable = model.inverse_kinematics(design, pose)
        if not reachable:
            continue
        checked += 1
        # Inverse kinematics lands on the pose (theta modulo a turn).
        reached = model.forward_kinematics(design, joints)
        np.testing.assert_allclose(reached[:2], pose[:2], atol=1e-9)
        assert np.cos(np.deg2rad(reached[2] - pose[2])) == pytest.approx(1.0, abs=1e-12)

        def position(q, design=design):  # joints -> (x, y, theta in radians)
            x, y, theta = model.forward_kinematics(design, q)
            return np.array([x, y, np.deg2rad(theta)])

        matrix, valid = model.design_matrix(design, pose)
        assert valid
        np.testing.assert_allclose(matrix, central_difference(position, joints), rtol=1e-7, atol=1e-8)


def test_rrr_branches_are_mirror_images():
    design = np.array([9.6, 6.6, 0.0])
    up, _ = PlanarRRR(branch="up").inverse_kinematics(design, np.array([1.0, 10.0, 20.0]))
    down, _ = PlanarRRR(branch="down").inverse_kinematics(design, np.array([1.0, 10.0, 20.0]))
    assert up[1] < 0 < down[1]
    np.testing.assert_allclose(up[1], -down[1])


def test_unreachable_poses_are_flagged():
    matrix, valid = PlanarRRR().design_matrix(np.array([1.0, 1.0, 1.0]), np.array([[0, 10, 0], [0, 2, 90]]))
    np.testing.assert_array_equal(valid, [False, True])
    assert np.all(matrix[0] == 0) and np.all(np.isfinite(matrix))


@pytest.mark.parametrize("branch", ["up", "down"])
def test_mass_matrix_is_the_point_mass_definition(branch, rng):
    """D = J^-T D' J^-1 with D' = m1 Je^T Je + m2 J^T J (kinetic energy of two point masses)."""
    model = PlanarRRMass(branch=branch)
    for _ in range(20):
        l1, l2 = rng.uniform(6, 10, 2)
        density, actuator = rng.uniform(1, 20), rng.uniform(10, 100)
        design = np.array([l1, l2, density, actuator])
        pose = np.array([rng.uniform(-5, 5), rng.uniform(5, 15)])
        mass, valid = model.design_matrix(design, pose)
        assert valid
        r2 = pose @ pose
        q2 = (1 if branch == "down" else -1) * np.arccos((r2 - l1**2 - l2**2) / (2 * l1 * l2))
        q1 = np.arctan2(pose[1], pose[0]) - np.arctan2(l2 * np.sin(q2), l1 + l2 * np.cos(q2))

        def end(q, l1=l1, l2=l2):
            return np.array(
                [l1 * np.cos(q[0]) + l2 * np.cos(q[0] + q[1]), l1 * np.sin(q[0]) + l2 * np.sin(q[0] + q[1])]
            )

        def elbow(q, l1=l1):
            return np.array([l1 * np.cos(q[0]), l1 * np.sin(q[0])])

        q = np.array([q1, q2])
        np.testing.assert_allclose(end(q), pose, atol=1e-9)
        jac_end, jac_elbow = central_difference(end, q), central_difference(elbow, q)
        m1, m2 = actuator + density * (l1 + l2) / 2, density * l2 / 2
        joint_mass = m1 * jac_elbow.T @ jac_elbow + m2 * jac_end.T @ jac_end
        np.testing.assert_allclose(model.joint_mass_matrix(design, q2), joint_mass, rtol=1e-7)
        inverse = np.linalg.inv(jac_end)
        np.testing.assert_allclose(mass, inverse.T @ joint_mass @ inverse, rtol=1e-6)


def test_mass_matrix_undefined_at_singularity():
    # Fully stretched arm: det J = 0, the task-space mass matrix does not exist.
    mass, valid = PlanarRRMass().design_matrix(np.array([5.0, 5.0, 10.0, 50.0]), np.array([0.0, 10.0]))
    assert not valid and np.all(mass == 0)


def test_batch_shapes_broadcast():
    model = Planar3RPR()
    designs = np.zeros((4, 1, 5)) + np.array([5, 5, 5, 20, 90])
    poses = np.zeros((6, 3))
    matrix, valid = model.design_matrix(designs, poses)
    assert matrix.shape == (4, 6, 3, 3) and valid.shape == (4, 6)
    single, _ = model.design_matrix(designs[0, 0], poses[0])
    np.testing.assert_array_equal(matrix[2, 3], single)


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: get_model("planar-3prr"), "planar-3rpr"),
        (lambda: get_model("planar-rrr", branch="sideways"), "branch"),
        (lambda: get_model("planar-rrr", elbow="up"), "elbow"),
        (lambda: get_model("planar-rrr").design_vector({"l1": 1, "l2": 1, "l4": 1}), "l4"),
        (lambda: get_model("planar-rrr").design_vector({"l1": 1, "l2": 1}), "l3"),
        (lambda: get_model("planar-rrr").design_matrix(np.ones(2), np.ones(3)), "design"),
        (lambda: get_model("planar-rrr").design_matrix(np.ones(3), np.ones((2, 2))), "poses"),
        (lambda: get_model("planar-rrr").design_matrix(np.ones((2, 3)), np.ones((3, 3))), "broadcast"),
        (lambda: get_model("planar-rrr").design_matrix([1, np.nan, 1], np.ones(3)), "design"),
    ],
)
def test_bad_input_names_the_parameter(call, message):
    with pytest.raises(ValueError, match=message):
        call()


def test_defaults_fill_mass_parameters():
    vector = get_model("planar-rr").design_vector({"l1": 7.9, "l2": 8.7})
    np.testing.assert_array_equal(vector, [7.9, 8.7, 10.0, 50.0])
