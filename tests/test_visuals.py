"""The plotting-free picture data: geometry, workspace outlines, isotropy maps, force ellipses."""

import subprocess
import sys

import numpy as np
import pytest

import isoscale
from isoscale import Axis, Grid
from isoscale.models.base import MechanismGeometry, Model
from isoscale.numerics.scaling import Relation
from isoscale.reproduction import paper_design
from isoscale.visuals import (
    force_ellipse,
    force_ellipses,
    isotropy_circles,
    isotropy_slices,
    pose_array,
    workspace_bounds,
    workspace_outline,
)


def _setup(name, num=None):
    example = paper_design(name)
    model = example.model
    workspace = example.workspace(num)
    s_t, s_j = example.scalings()
    return example, model, workspace, s_t, s_j


def _semi_axes(points):
    radii = np.linalg.norm(points, axis=1)
    return radii.max(), radii.min()


def test_import_isoscale_does_not_import_matplotlib():
    code = "import sys, isoscale, isoscale.visuals; assert 'matplotlib' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True)


# -- workspace outline --------------------------------------------------------------------
def test_workspace_outline_corners_from_grid_and_bounds():
    grid = Grid(
        [Axis.from_num("x", -5, 5, 3), Axis.from_num("y", 5, 15, 4), Axis.from_num("theta", -30, 30, 3)]
    )
    expected = [[-5, 5], [5, 5], [5, 15], [-5, 15], [-5, 5]]
    np.testing.assert_array_equal(workspace_outline(grid), expected)
    np.testing.assert_array_equal(workspace_outline({"x": (-5, 5), "y": (5, 15)}), expected)
    np.testing.assert_array_equal(workspace_outline(paper_design("eq42").workspace_bounds), expected)
    assert workspace_outline(grid).shape == (5, 2)
    assert workspace_bounds(grid) == {"x": (-5.0, 5.0), "y": (5.0, 15.0), "theta": (-30.0, 30.0)}


def test_workspace_outline_rejects_bad_input():
    with pytest.raises(ValueError, match="no coordinate 'y'"):
        workspace_outline({"x": (0, 1)})
    with pytest.raises(ValueError, match="workspace"):
        workspace_outline([(0, 1), (0, 1)])
    with pytest.raises(ValueError, match=r"workspace\['x'\] is reversed"):
        workspace_outline({"x": (1, 0), "y": (0, 1)})


# -- geometry -------------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["fig5a", "fig5d"])
def test_3rpr_geometry_legs_match_inverse_kinematics(name):
    example, model, _, _, _ = _setup(name)
    design = model.design_vector(example.design)
    l1, l2, l3, l4, _ = design
    for pose in ([0, 0, 0], [3, -2, 20], [-5, 5, -30]):
        geometry = model.geometry(design, pose)
        assert isinstance(geometry, MechanismGeometry) and geometry.reachable
        legs = np.array([np.linalg.norm(a[1] - a[0]) for a in geometry.actuators])
        np.testing.assert_allclose(legs, model.inverse_kinematics(design, np.array(pose, float)))
        np.testing.assert_allclose(geometry.end_point, pose[:2])
        base, platform = geometry.links[0], geometry.links[1]
        assert base.shape == platform.shape == (4, 2)
        np.testing.assert_allclose(base[0], base[-1])
        np.testing.assert_allclose(np.linalg.norm(base[:3], axis=1), l4)
        np.testing.assert_allclose(np.linalg.norm(platform[:3] - pose[:2], axis=1), [l1, l2, l3])
        # Platform point 1 is r1 = (0, -l1) turned by theta0 + theta.
        phi = np.deg2rad(example.design["theta0"] + pose[2])
        np.testing.assert_allclose(platform[0] - pose[:2], [l1 * np.sin(phi), -l1 * np.cos(phi)], atol=1e-12)
        # Legs run from the base points to the platform points; joints at both ends.
        for k, leg in enumerate(geometry.actuators):
            np.testing.assert_allclose(leg, [base[k], platform[k]])
        np.testing.assert_allclose(geometry.joints, np.concatenate([base[:3], platform[:3]]))
        np.testing.assert_allclose(geometry.ground, base[:3])


@pytest.mark.parametrize("branch", ["up", "down"])
def test_rrr_geometry_end_point_is_the_pose(branch):
    model = isoscale.get_model("planar-rrr", branch=branch)
    design = np.array([9.6, 6.6, 2.0])
    for pose in ([0, 10, 0], [4, 14, 90], [-5, 5, -150]):
        pose = np.array(pose, float)
        geometry = model.geometry(design, pose)
        assert geometry.reachable
        np.testing.assert_allclose(geometry.end_point, pose[:2], atol=1e-12)
        assert len(geometry.links) == 3 and geometry.joints.shape == (3, 2)
        np.testing.assert_allclose([np.linalg.norm(s[1] - s[0]) for s in geometry.links], design)
        joints, _ = model.inverse_kinematics(design, pose)
        np.testing.assert_allclose(
            model.forward_kinematics(design, joints)[:2], geometry.end_point, atol=1e-12
        )
        np.testing.assert_allclose(geometry.joints[0], [0, 0])
        # Elbow branch: "up" has q2 <= 0.
        assert (joints[1] <= 1e-12) if branch == "up" else (joints[1] >= -1e-12)


def test_rrr_geometry_unreachable_pose():
    model = isoscale.get_model("planar-rrr")
    geometry = model.geometry([3, 3, 1], [0, 14, 90])
    assert not geometry.reachable
    assert len(geometry.links) == 3  # the closest configuration is still drawn


def test_rr_mass_geometry():
    model = isoscale.get_model("planar-rr")
    design = model.design_vector({"l1": 7.9, "l2": 8.7})
    geometry = model.geometry(design, [3, 14])
    assert geometry.reachable and len(geometry.links) == 2 and geometry.joints.shape == (2, 2)
    np.testing.assert_allclose(geometry.end_point, [3, 14], atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(geometry.joints[1]), 7.9)
    assert not model.geometry(design, [0, 0.1]).reachable  # inside |l1 - l2|
    assert not model.geometry(design, [0, 17]).reachable  # beyond l1 + l2


def test_rpr_geometry():
    model = isoscale.get_model("planar-rpr")
    for l, pose in ((2.0, [3, 10, 45]), (0.0, [-4, 6, -120])):
        geometry = model.geometry([l], pose)
        assert geometry.reachable
        np.testing.assert_allclose(geometry.end_point, pose[:2], atol=1e-12)
        (q1, q2, q3), _ = model.inverse_kinematics([l], np.array(pose, float))
        (segment,) = geometry.actuators
        np.testing.assert_allclose(segment[0], [0, 0])
        np.testing.assert_allclose(segment[1], q2 * np.array([np.cos(q1), np.sin(q1)]), atol=1e-12)
        np.testing.assert_allclose(np.linalg.norm(np.diff(geometry.links[0], axis=0)), l, atol=1e-12)
    assert not model.geometry([0.0], [0, 0, 0]).reachable


def test_geometry_validates_its_input():
    model = isoscale.get_model("planar-3rpr")
    with pytest.raises(ValueError, match=r"design must have shape \(5,\)"):
        model.geometry([1, 2, 3], [0, 0, 0])
    with pytest.raises(ValueError, match=r"pose must have shape \(3,\)"):
        model.geometry([1, 2, 3, 20, 0], [[0, 0, 0]])
    with pytest.raises(ValueError, match="pose must be finite"):
        model.geometry([1, 2, 3, 20, 0], [0, np.nan, 0])


def test_geometry_default_raises_not_implemented():
    class Bare(Model):
        name = "bare"
        relation = Relation.SERIAL
        design_parameters = (isoscale.Coordinate("l", "length"),)
        pose_coordinates = (isoscale.Coordinate("x", "length"),)
        task_coordinates = (isoscale.Coordinate("f", "force"),)
        actuator_coordinates = (isoscale.Coordinate("tau", "torque"),)

        def _design_matrix(self, design, poses):
            return design[..., None], np.ones(design.shape[:-1], bool)

    with pytest.raises(NotImplementedError, match=r"'bare'.*geometry"):
        Bare().geometry([1.0], [0.0])


# -- isotropy slices --------------------------------------------------------------------------
def test_isotropy_slices_reshape_in_grid_order():
    example, model, workspace, s_t, s_j = _setup("fig5a")
    evaluation = isoscale.evaluate_design(model, example.design, workspace, s_t, s_j)
    data = isotropy_slices(evaluation, workspace)
    nx, ny, nt = workspace.shape
    assert data.values.shape == (nt, ny, nx)
    assert (data.x_name, data.y_name, data.slice_name) == ("x", "y", "theta")
    np.testing.assert_array_equal(data.slice_values, workspace["theta"].values)
    rng = np.random.default_rng(0)
    for flat in rng.integers(0, workspace.size, 20):
        i, j, k = workspace.unravel(flat)
        assert data.values[k, j, i] == evaluation.local_isotropy[flat]
        np.testing.assert_array_equal([data.x[i], data.y[j], data.slice_values[k]], evaluation.poses[flat])
    for index, pose in (
        (data.sigma_min_index, evaluation.worst_poses["sigma_min"]),
        (data.sigma_max_index, evaluation.worst_poses["sigma_max"]),
    ):
        assert [axis.values[n] for axis, n in zip(workspace, index, strict=True)] == list(pose.values())
    assert data.sigma_min_slice == data.sigma_min_index[2]
    assert data.maximum == pytest.approx(evaluation.local_isotropy.max())
    assert data.gii == pytest.approx(evaluation.gii)


def test_default_slices_spread_and_keep_the_extremes():
    example, model, workspace, s_t, s_j = _setup("eq42", {"x": 3, "y": 3, "theta": 37})
    evaluation = isoscale.evaluate_design(model, example.design, workspace, s_t, s_j)
    data = isotropy_slices(evaluation, workspace)
    chosen = data.default_slices()
    assert len(chosen) == 5 and chosen == sorted(set(chosen))
    assert {data.sigma_min_slice, data.sigma_max_slice} <= set(chosen)
    assert data.default_slices(limit=40) == list(range(37))


def test_isotropy_slices_two_coordinates_and_mismatch():
    example, model, workspace, s_t, s_j = _setup("table1-uniform")
    evaluation = isoscale.evaluate_design(model, example.design, workspace, s_t, s_j)
    data = isotropy_slices(evaluation, workspace)
    assert data.slice_name is None and data.slice_values is None
    assert data.values.shape == (1, 21, 21) and data.sigma_min_slice == 0
    other = example.workspace({"x": 5, "y": 5})
    with pytest.raises(ValueError, match="workspace"):
        isotropy_slices(evaluation, other)
    with pytest.raises(ValueError, match="evaluation"):
        isotropy_slices("not an evaluation", workspace)


# -- force ellipses --------------------------------------------------------------------------
def test_force_ellipse_semi_axes_are_the_singular_values(rng):
    for _ in range(5):
        matrix = rng.normal(size=(2, 2))
        u, s, _ = np.linalg.svd(matrix)
        points = force_ellipse(matrix, 721)
        assert points.shape == (721, 2)
        np.testing.assert_allclose(points[0], points[-1], atol=1e-12)
        major, minor = _semi_axes(points)
        np.testing.assert_allclose([major, minor], s, rtol=1e-4)
        # The major axis points along the first left singular vector.
        far = points[np.argmax(np.linalg.norm(points, axis=1))]
        assert abs(abs(far @ u[:, 0]) / np.linalg.norm(far) - 1) < 1e-4
        serial = force_ellipse(matrix, 721, relation="serial")
        np.testing.assert_allclose(_semi_axes(serial), 1 / s[::-1], rtol=1e-4)


def test_force_ellipse_section_of_a_planar_wrench(rng):
    matrix = rng.normal(size=(3, 3))
    # Parallel: the section at zero torque of {A u : |u| <= 1} = {y : y^T (A A^T)^-1 y <= 1}.
    points = force_ellipse(matrix, 361)
    y = np.column_stack([points, np.zeros(len(points))])
    quadratic = np.einsum("ki,ij,kj->k", y, np.linalg.inv(matrix @ matrix.T), y)
    np.testing.assert_allclose(quadratic, 1, rtol=1e-10)
    s = np.linalg.svd(matrix, compute_uv=False)
    radii = np.linalg.norm(points, axis=1)
    assert s[-1] - 1e-12 <= radii.min() and radii.max() <= s[0] + 1e-12
    # Serial: task percentages (f_i, f_j, 0) whose actuator percentages have norm 1.
    points = force_ellipse(matrix, 361, relation=Relation.SERIAL)
    y = np.column_stack([points, np.zeros(len(points))])
    np.testing.assert_allclose(np.linalg.norm(y @ matrix.T, axis=1), 1, rtol=1e-10)
    # Another plane: (f_i, tau_k).
    points = force_ellipse(matrix, 361, coordinates=(0, 2))
    y = np.column_stack([points[:, 0], np.zeros(len(points)), points[:, 1]])
    quadratic = np.einsum("ki,ij,kj->k", y, np.linalg.inv(matrix @ matrix.T), y)
    np.testing.assert_allclose(quadratic, 1, rtol=1e-10)


def test_force_ellipse_rejects_bad_input():
    with pytest.raises(ValueError, match="matrix"):
        force_ellipse([1.0, 2.0])
    with pytest.raises(ValueError, match="coordinates"):
        force_ellipse(np.eye(3), coordinates=(0, 0))
    with pytest.raises(ValueError, match="coordinates"):
        force_ellipse(np.eye(2), coordinates=(0, 2))
    with pytest.raises(ValueError, match="num"):
        force_ellipse(np.eye(2), num=2)
    with pytest.raises(ValueError, match="relation"):
        force_ellipse(np.eye(2), relation="sideways")
    with pytest.raises(ValueError, match="matrix is singular"):
        force_ellipse([[1.0, 0.0], [0.0, 0.0]], relation="serial")


@pytest.mark.parametrize("name", ["fig5a", "eq42", "table1-uniform"])
def test_circles_over_the_workspace_give_the_gii(name):
    num = {"x": 5, "y": 5, "theta": 5} if name != "table1-uniform" else {"x": 5, "y": 5}
    example, model, workspace, s_t, s_j = _setup(name, num)
    evaluation = isoscale.evaluate_design(model, example.design, workspace, s_t, s_j)
    data = force_ellipses(model, example.design, workspace, s_t, s_j, num=91)
    assert data.valid.all() and data.ellipses.shape == (workspace.size, 91, 2)
    assert data.circles.ratio == pytest.approx(evaluation.gii, rel=1e-9)
    if model.relation is Relation.PARALLEL:
        expected = (evaluation.sigma_min, evaluation.sigma_max)
    else:
        expected = (1 / evaluation.sigma_max, 1 / evaluation.sigma_min)
    np.testing.assert_allclose([data.circles.inner_radius, data.circles.outer_radius], expected)
    np.testing.assert_allclose(np.linalg.norm(data.circles.inner, axis=1), expected[0])
    radii = np.linalg.norm(data.ellipses, axis=-1)
    assert radii.min() >= expected[0] * (1 - 1e-9) and radii.max() <= expected[1] * (1 + 1e-9)
    assert data.coordinates == tuple(c.name for c in model.task_coordinates[:2])


def test_isotropy_circles_and_pose_arrays():
    circles = isotropy_circles([0.5, 0.2, 0.7], [1.0, 2.0, 1.5], 19)
    assert (circles.inner_radius, circles.outer_radius) == (0.2, 2.0)
    assert circles.inner.shape == (19, 2) and circles.ratio == pytest.approx(0.1)
    serial = isotropy_circles(0.2, 2.0, relation="serial")
    assert (serial.inner_radius, serial.outer_radius) == (0.5, 5.0)
    with pytest.raises(ValueError, match="sigma_min"):
        isotropy_circles([0.0], [1.0])
    model = isoscale.get_model("planar-3rpr")
    poses = pose_array(model, [{"x": 1, "y": 2, "theta": 3}, {"x": 0, "y": 0, "theta": 0}])
    np.testing.assert_array_equal(poses, [[1, 2, 3], [0, 0, 0]])
    assert pose_array(model, {"x": [0, 1], "y": 0, "theta": 0}).shape == (2, 3)
    with pytest.raises(ValueError, match="poses"):
        pose_array(model, [[1, 2]])
