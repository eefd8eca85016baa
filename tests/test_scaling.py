"""Scaling matrices and the normalised design matrix (paper, section III)."""

import numpy as np
import pytest

from isoscale import joint_scaling, normalized_matrix, planar_rotation, task_rotation, task_scaling


def test_eq37():
    # S'_R (eq. 34) times S'_T = Diag[1 5 10] (eq. 36) is eq. 37.
    expected = [[0.866, 2.5, 0], [-0.5, 4.33, 0], [0, 0, 10]]
    np.testing.assert_allclose(task_scaling([1, 5, 10], rotation=30), expected, atol=6e-4)
    np.testing.assert_allclose(task_rotation(3, 30)[:2, :2], [[0.866, 0.5], [-0.5, 0.866]], atol=3e-4)


def test_planar_rotation_is_orthogonal():
    rotation = planar_rotation(17.0)
    np.testing.assert_allclose(rotation @ rotation.T, np.eye(2), atol=1e-15)


def test_spatial_rotation_is_block_diagonal(rng):
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    q *= np.sign(np.linalg.det(q))
    s_t = task_scaling([1, 2, 3, 4, 5, 6], rotation=q)
    np.testing.assert_allclose(s_t[:3, :3], q * [1, 2, 3])
    np.testing.assert_allclose(s_t[3:, 3:], q * [4, 5, 6])
    assert np.all(s_t[:3, 3:] == 0) and np.all(s_t[3:, :3] == 0)


def test_full_matrix_rotation_is_used_as_given():
    full = np.eye(6)
    full[0, 5] = 0.3  # torque about a point not collocated with the end point
    np.testing.assert_allclose(task_scaling(np.ones(6), rotation=full), full)


def test_batched_maxima():
    maxima = np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]])
    np.testing.assert_allclose(joint_scaling(maxima)[1], np.diag([4, 5, 6]))
    np.testing.assert_allclose(task_scaling(maxima, 30)[0], task_scaling([1, 2, 3], 30))


def test_relations(rng):
    jacobian = rng.normal(size=(4, 3, 3))
    s_t, s_j = task_scaling([1, 5, 10], 30), joint_scaling([1, 0.9, 0.5])
    inv = np.linalg.inv
    np.testing.assert_allclose(
        normalized_matrix(jacobian, s_t, s_j, "parallel"), inv(s_t) @ jacobian.transpose(0, 2, 1) @ s_j
    )
    np.testing.assert_allclose(
        normalized_matrix(jacobian, s_t, s_j, "serial"), inv(s_j) @ jacobian.transpose(0, 2, 1) @ s_t
    )
    np.testing.assert_allclose(normalized_matrix(jacobian, s_t, s_j, "mass"), inv(s_j) @ jacobian @ s_t)


def test_non_square_parallel_shapes(rng):
    # A redundantly actuated planar device: 4 actuators, 3 task coordinates.
    jacobian = rng.normal(size=(4, 3))
    out = normalized_matrix(jacobian, np.eye(3), np.eye(4), "parallel")
    assert out.shape == (3, 4)


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: task_scaling([1, 0, 10]), "maxima must be positive, got 0"),
        (lambda: task_scaling([1, -5, 10]), "maxima must be positive, got -5"),
        (lambda: task_scaling([1, np.inf, 10]), "maxima must be finite"),
        (lambda: joint_scaling([1, np.nan]), "maxima must be finite"),
        (lambda: joint_scaling(["a", 1]), "maxima must be numeric"),
        (lambda: task_scaling([1, 2, 3, 4], rotation=30), "planar angle"),
        (lambda: task_scaling(np.ones(6), rotation=np.diag([1, 1, -1])), "proper rotation"),
        (lambda: task_scaling(np.ones(3), rotation=np.eye(2)), "3 x 3"),
        (
            lambda: normalized_matrix(np.eye(3), np.zeros((3, 3)), np.eye(3), "serial"),
            "task_scaling must be non-singular",
        ),
        (
            lambda: normalized_matrix(np.eye(3), np.eye(3), [[1, 2, 3], [2, 4, 6], [0, 0, 1]], "serial"),
            "joint_scaling must be non-singular",
        ),
        (lambda: normalized_matrix(np.eye(3), np.eye(2), np.eye(3), "serial"), "shape"),
        (lambda: normalized_matrix(np.eye(3), np.eye(3), np.eye(3), "sideways"), "sideways"),
        (
            lambda: normalized_matrix(np.eye(3), np.eye(3, 2), np.eye(3), "serial"),
            "task_scaling must have shape",
        ),
    ],
)
def test_bad_input_names_the_parameter(call, message):
    with pytest.raises(ValueError, match=message):
        call()
