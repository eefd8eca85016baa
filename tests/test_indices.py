"""The indices beyond the GII against direct computations and brute-force checks of their definitions."""

from __future__ import annotations

import numpy as np
import pytest

from isoscale.numerics.indices import (
    INDICES,
    _zonotope_inradius,
    box_capability,
    capability,
    global_index,
    local_index,
    manipulability,
)
from isoscale.numerics.scaling import Relation


def unit_vectors(n, count, rng):
    vectors = rng.normal(size=(count, n))
    return vectors / np.linalg.norm(vectors, axis=1, keepdims=True)


def directions(n, rng):
    """Dense unit directions: a fine circle in 2-D, many random ones beyond."""
    if n == 2:
        angle = np.linspace(0.0, 2 * np.pi, 200_001)
        return np.stack([np.cos(angle), np.sin(angle)], axis=1)
    return unit_vectors(n, 400_000, rng)


@pytest.mark.parametrize(("n", "m"), [(2, 2), (3, 3), (2, 4), (3, 5)])
@pytest.mark.parametrize("relation", [Relation.PARALLEL, Relation.VELOCITY])
def test_capability_actuators_to_task_by_brute_force(n, m, relation):
    # The matrix maps actuator percentages a to task percentages t = A a. A unit demand d is
    # delivered at scale s when the least-norm a with A a = s d has |a| <= 1: s = 1 / |A^+ d|.
    rng = np.random.default_rng(n * 10 + m)
    a = rng.normal(size=(n, m))
    d = directions(n, rng)
    deliverable = 1.0 / np.linalg.norm(d @ np.linalg.pinv(a).T, axis=1)
    c = float(capability(a, relation))
    assert c <= deliverable.min() * (1 + 1e-12)
    assert deliverable.min() == pytest.approx(c, rel=2e-3 if n > 2 else 1e-9)


@pytest.mark.parametrize(
    ("relation", "n", "m"),
    [(Relation.SERIAL, n, m) for n, m in [(2, 2), (3, 3), (3, 2), (2, 4)]]
    + [(Relation.MASS, n, n) for n in (2, 3)],  # (a mass matrix is square)
)
def test_capability_task_to_actuators_by_brute_force(relation, n, m):
    # The matrix (rows: actuators) maps a demand d to the actuator percentages A d.
    rng = np.random.default_rng(n * 10 + m)
    a = rng.normal(size=(m, n))
    d = directions(n, rng)
    needed = np.linalg.norm(d @ a.T, axis=1)  # the actuators' percentage norm per unit demand
    assert float(capability(a, relation)) == pytest.approx(1.0 / needed.max(), rel=2e-3 if n > 2 else 1e-9)
    box_needed = np.abs(d @ a.T).max(axis=1)  # the largest single actuator's percentage
    assert float(box_capability(a, relation)) == pytest.approx(
        1.0 / box_needed.max(), rel=2e-3 if n > 2 else 1e-9
    )


@pytest.mark.parametrize(("n", "m"), [(2, 2), (2, 5), (3, 3), (3, 4), (1, 3)])
def test_box_capability_is_the_zonotope_inradius(n, m):
    # The radius of the largest ball in A [-1, 1]^m is the least support h(u) = |A^T u|_1 over
    # unit u: an independent check of the facet enumeration, and never below the ball's capability.
    rng = np.random.default_rng(100 + n * 10 + m)
    a = rng.normal(size=(n, m))
    u = directions(n, rng) if n > 1 else np.array([[1.0], [-1.0]])
    support = np.abs(u @ a).sum(axis=1)
    c_box = float(box_capability(a, Relation.PARALLEL))
    assert c_box <= support.min() * (1 + 1e-12)
    # (sampled: a kink of h is missed by up to the sampling step, ~3e-5 rad on the circle)
    assert support.min() == pytest.approx(c_box, rel=5e-3 if n > 2 else 1e-4)
    assert c_box >= float(capability(a, Relation.PARALLEL)) * (1 - 1e-12)


def test_square_box_capability_is_the_parallelepiped_inradius():
    # For square A the zonotope is a parallelepiped: its facets are at 1 / |row_i(A^-1)|.
    rng = np.random.default_rng(7)
    a = rng.normal(size=(20, 4, 4))
    expected = 1.0 / np.linalg.norm(np.linalg.inv(a), axis=-1).max(axis=-1)
    np.testing.assert_allclose(box_capability(a, Relation.VELOCITY), expected, rtol=1e-12)


def test_square_box_capability_is_the_facet_enumerations_singular_matrices_too():
    # The square case's inverse against the general enumeration of the zonotope's facets, over
    # a batch of rank 2 holding singular, rank-deficient, zero and nearly singular matrices.
    rng = np.random.default_rng(11)
    a = rng.normal(size=(4, 5, 6, 6))
    a[0, 0, :, 5] = a[0, 0, :, 0] + a[0, 0, :, 1]  # a column the sum of two others
    a[1, 2] = 0.0
    a[2, 3, :, 2:] = 0.0  # rank 2
    a[3, 4, :, 1] = a[3, 4, :, 0] + 1e-9 * rng.normal(size=6)  # nearly singular: sigma_6 about 1e-9
    square = box_capability(a, Relation.PARALLEL)
    np.testing.assert_allclose(square, _zonotope_inradius(a), rtol=1e-9, atol=1e-13)
    assert square[0, 0] == square[1, 2] == square[2, 3] == 0.0
    assert 0 < square[3, 4] < 1e-8
    assert box_capability(a[1, 1], Relation.PARALLEL) == square[1, 1]  # (one matrix, no batch)
    assert box_capability(np.zeros((2, 0, 6, 6)), Relation.PARALLEL).shape == (2, 0)  # (no matrices)
    # Any scale: the inverse of each matrix scaled to unit entries neither overflows nor underflows.
    for scale in (1e-300, 1e-160, 1e160, 1e300):
        np.testing.assert_allclose(
            box_capability(scale * a[3, 3], Relation.PARALLEL), scale * square[3, 3], rtol=1e-12
        )


def test_too_few_actuators_deliver_nothing():
    a = np.ones((3, 2))
    assert capability(a, Relation.PARALLEL) == 0.0
    assert box_capability(a, Relation.PARALLEL) == 0.0
    flat = np.array([[1.0, 2.0, 3.0], [2.0, 4.0, 6.0]])  # rank 1 in a 2-D task
    assert box_capability(flat, Relation.PARALLEL) == pytest.approx(0.0, abs=1e-14)
    assert capability(flat, Relation.PARALLEL) == pytest.approx(0.0, abs=1e-14)


def test_scaling_the_actuators_scales_the_capability():
    # 1 / capability is the factor every actuator must be scaled by to just do the task.
    rng = np.random.default_rng(3)
    j = rng.normal(size=(3, 3))
    for relation in Relation:
        c = float(capability(j, relation))
        # Doubling S_J doubles actuators-to-task matrices and halves task-to-actuator ones.
        scaled = j * 2 if relation in (Relation.PARALLEL, Relation.VELOCITY) else j / 2
        assert float(capability(scaled, relation)) == pytest.approx(2 * c, rel=1e-12)


def test_manipulability_against_the_determinant_and_the_svd():
    rng = np.random.default_rng(5)
    square = rng.normal(size=(10, 3, 3))
    np.testing.assert_allclose(manipulability(square), np.abs(np.linalg.det(square)), rtol=1e-12)
    wide = rng.normal(size=(10, 3, 5))
    np.testing.assert_allclose(
        manipulability(wide), np.sqrt(np.linalg.det(wide @ np.swapaxes(wide, 1, 2))), rtol=1e-12
    )
    sigma = np.linalg.svd(wide, compute_uv=False)
    np.testing.assert_allclose(manipulability(wide, root=True), np.prod(sigma, axis=1) ** (1 / 3), rtol=1e-12)


def test_global_indices_reduce_the_local_values():
    rng = np.random.default_rng(11)
    matrices = rng.normal(size=(4, 6, 3, 3))  # 4 designs, 6 poses
    sigma = np.linalg.svd(matrices, compute_uv=False)
    isotropy = sigma[..., -1] / sigma[..., 0]
    np.testing.assert_allclose(global_index("gci", matrices, "serial"), isotropy.mean(axis=1), rtol=1e-12)
    np.testing.assert_allclose(
        global_index("worst_isotropy", matrices, "serial"), isotropy.min(axis=1), rtol=1e-12
    )
    np.testing.assert_allclose(
        global_index("capability", matrices, "serial"), (1 / sigma[..., 0]).min(axis=1), rtol=1e-12
    )
    np.testing.assert_allclose(
        global_index("capability", matrices, "parallel"), sigma[..., -1].min(axis=1), rtol=1e-12
    )
    valid = np.ones((4, 6), dtype=bool)
    valid[2, 3] = False  # design 2 misses a pose: every index 0
    for name in INDICES:
        values = global_index(name, matrices, "parallel", valid)
        assert values[2] == 0.0 and np.all(values[[0, 1, 3]] > 0)


def test_unknown_index_and_bad_valid():
    with pytest.raises(ValueError, match=r"index must be one of .* got 'gcj'"):
        local_index("gcj", np.eye(2), "serial")
    with pytest.raises(ValueError, match=r"valid must have shape \(1,\)"):
        global_index("gci", np.eye(2)[None], "serial", valid=np.ones(2, dtype=bool))
