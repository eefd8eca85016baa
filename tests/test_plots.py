"""The matplotlib pictures: what is drawn, not only that something is."""

from types import SimpleNamespace

import numpy as np
import pytest

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import QuadMesh  # noqa: E402
from matplotlib.patches import Polygon  # noqa: E402

import isoscale  # noqa: E402
from isoscale.plots import (  # noqa: E402
    plot_force_ellipses,
    plot_isotropy_map,
    plot_mechanism,
    plot_sweep,
)
from isoscale.reproduction import paper_design  # noqa: E402
from isoscale.visuals import workspace_outline  # noqa: E402


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def _lines(ax, gid):
    return [line for line in ax.get_lines() if line.get_gid() == gid]


def _evaluated(name, num):
    example = paper_design(name)
    model = example.model
    workspace = example.workspace(num)
    s_t, s_j = example.scalings()
    return (
        example,
        model,
        workspace,
        s_t,
        s_j,
        isoscale.evaluate_design(model, example.design, workspace, s_t, s_j),
    )


# -- mechanism ------------------------------------------------------------------------------
def test_plot_mechanism_3rpr():
    example = paper_design("fig5a")
    model = example.model
    ax = plot_mechanism(model, example.design, workspace=example.workspace_bounds)
    assert ax.get_xlabel() == "x" and ax.get_ylabel() == "y"
    assert ax.get_aspect() == 1.0
    # Base and platform triangles as filled polygons.
    bodies = [p for p in ax.patches if isinstance(p, Polygon) and p.get_gid() == "body"]
    assert len(bodies) == 2
    # Three legs, each a sleeve and a rod, from b_i to the platform points.
    legs = _lines(ax, "actuator")
    assert len(legs) == 6
    geometry = model.geometry(model.design_vector(example.design), [0, 0, 0])
    for k, leg in enumerate(geometry.actuators):
        np.testing.assert_allclose(np.column_stack(legs[2 * k + 1].get_data()), leg)
    (joints,) = _lines(ax, "joints")
    np.testing.assert_allclose(np.column_stack(joints.get_data()), geometry.joints)
    assert joints.get_marker() == "o"
    (outline,) = _lines(ax, "workspace")
    assert outline.get_linestyle() == "--"
    np.testing.assert_allclose(
        np.column_stack(outline.get_data()), workspace_outline(example.workspace_bounds)
    )
    (end,) = _lines(ax, "end point")
    np.testing.assert_allclose(np.ravel(end.get_data()), [0, 0])  # the workspace centre
    assert "theta0=77" in ax.get_title()
    assert ax.get_legend() is not None


def test_plot_mechanism_serial_pose_and_given_axes():
    fig, given = plt.subplots()
    model = isoscale.get_model("planar-rrr")
    ax = plot_mechanism(
        model, {"l1": 9.6, "l2": 6.6, "l3": 2}, {"x": 2, "y": 12, "theta": 60}, ax=given, title="RRR"
    )
    assert ax is given and ax.get_title() == "RRR"
    links = _lines(ax, "link")
    assert len(links) == 3
    np.testing.assert_allclose(links[-1].get_xydata()[-1], [2, 12], atol=1e-12)
    (end,) = _lines(ax, "end point")
    np.testing.assert_allclose(np.ravel(end.get_data()), [2, 12], atol=1e-12)
    assert len(_lines(ax, "joints")[0].get_xdata()) == 3
    assert not _lines(ax, "workspace") and not _lines(ax, "target")


def test_plot_mechanism_default_pose_is_workspace_centre_and_unreachable_is_marked():
    model = isoscale.get_model("planar-rrr")
    workspace = paper_design("eq42").workspace_bounds
    ax = plot_mechanism("planar-rrr", {"l1": 9.6, "l2": 6.6, "l3": 0}, workspace=workspace)
    (end,) = _lines(ax, "end point")
    np.testing.assert_allclose(np.ravel(end.get_data()), [0, 10], atol=1e-12)
    ax = plot_mechanism(model, {"l1": 3, "l2": 3, "l3": 1}, {"x": 0, "y": 14, "theta": 90})
    (target,) = _lines(ax, "target")
    np.testing.assert_allclose(np.ravel(target.get_data()), [0, 14])
    assert any(text.get_text() == "pose unreachable" for text in ax.texts)


def test_plot_mechanism_rpr_and_mass_models():
    ax = plot_mechanism("planar-rpr", {"l": 1.0}, {"x": 1, "y": 8, "theta": 30})
    assert len(_lines(ax, "actuator")) == 2 and len(_lines(ax, "link")) == 1
    ax = plot_mechanism("planar-rr", {"l1": 7.9, "l2": 8.7}, {"x": 3, "y": 14})
    assert len(_lines(ax, "link")) == 2 and not _lines(ax, "actuator")


def test_plot_mechanism_rejects_bad_input():
    with pytest.raises(ValueError, match="pose: unknown coordinate 'z'"):
        plot_mechanism("planar-rrr", {"l1": 1, "l2": 1, "l3": 1}, {"z": 1})
    with pytest.raises(ValueError, match="l3"):
        plot_mechanism("planar-rrr", {"l1": 1, "l2": 1})
    with pytest.raises(ValueError, match="ax"):
        plot_mechanism("planar-rrr", {"l1": 1, "l2": 1, "l3": 1}, ax="no axes")


# -- isotropy map ------------------------------------------------------------------------------
def _marker(axes_list, marker):
    found = [(ax, line) for ax in axes_list for line in ax.get_lines() if line.get_marker() == marker]
    assert len(found) == 1
    return found[0]


def test_plot_isotropy_map_slices_markers_and_colourbar():
    example, model, workspace, s_t, s_j, evaluation = _evaluated("fig5a", {"x": 5, "y": 5, "theta": 7})
    axes = plot_isotropy_map(evaluation, workspace)
    assert isinstance(axes, np.ndarray) and len(axes) == 5
    titles = [ax.get_title() for ax in axes]
    assert titles == ["θ = -30 deg", "θ = -10 deg", "θ = 0 deg", "θ = 10 deg", "θ = 30 deg"]
    top = evaluation.local_isotropy.max()
    for ax in axes:
        (mesh,) = [c for c in ax.collections if isinstance(c, QuadMesh)]
        assert mesh.get_clim() == (0.0, pytest.approx(top))
        assert ax.get_xlabel() == "x" and ax.get_aspect() == 1.0
    # sigma_min: a red "v" at its pose, on its theta slice; sigma_max a blue "^".
    for marker, pose, colour in (
        ("v", evaluation.worst_poses["sigma_min"], "#d62728"),
        ("^", evaluation.worst_poses["sigma_max"], "#1f77b4"),
    ):
        ax, line = _marker(axes, marker)
        np.testing.assert_allclose(np.ravel(line.get_data()), [pose["x"], pose["y"]])
        assert ax.get_title() == f"θ = {pose['theta']:g} deg"
        assert matplotlib.colors.to_hex(line.get_color()) == colour
    fig = axes[0].figure
    assert [a.get_ylabel() for a in fig.axes].count("local isotropy σmin/σmax") == 1
    assert len(fig.legends) == 1 and len(fig.legends[0].get_texts()) == 2
    assert "GII = 0.15" in fig.get_suptitle()
    # The mesh holds the values in image order.
    values = evaluation.local_isotropy.reshape(workspace.shape)[:, :, 0].T
    (mesh,) = [c for c in axes[0].collections if isinstance(c, QuadMesh)]
    np.testing.assert_allclose(np.asarray(mesh.get_array()).reshape(values.shape), values)


def test_plot_isotropy_map_chosen_slices_and_given_axes():
    example, model, workspace, s_t, s_j, evaluation = _evaluated("fig5a", {"x": 3, "y": 3, "theta": 3})
    fig, given = plt.subplots(1, 2)
    axes = plot_isotropy_map(evaluation, workspace, axes=given, slices=[0, 2])
    assert list(axes) == list(given)
    with pytest.raises(ValueError, match="slices"):
        plot_isotropy_map(evaluation, workspace, slices=[3])
    with pytest.raises(ValueError, match="axes must hold 2"):
        plot_isotropy_map(evaluation, workspace, axes=given[:1], slices=[0, 1])
    assert len(plot_isotropy_map(evaluation, workspace, slices="all")) == 3


def test_plot_isotropy_map_two_coordinates():
    example, model, workspace, s_t, s_j, evaluation = _evaluated("table1-uniform", {"x": 5, "y": 5})
    ax = plot_isotropy_map(evaluation, workspace)
    assert isinstance(ax, matplotlib.axes.Axes)
    assert ax.get_xlabel() == "x" and ax.get_ylabel() == "y"
    _, line = _marker([ax], "v")
    pose = evaluation.worst_poses["sigma_min"]
    np.testing.assert_allclose(np.ravel(line.get_data()), [pose["x"], pose["y"]])


# -- sweep -------------------------------------------------------------------------------------
def _results(r, shift=0.0):
    return [
        SimpleNamespace(
            fun=0.1 + 0.01 * k + shift, x={"l1": 1.0 + k, "l2": 2.0, "theta0": 90.0 - k, "l4": 20.0}
        )
        for k in range(len(r))
    ]


def test_plot_sweep_two_panels_log_and_overlay():
    r = np.geomspace(0.1, 10, 5)
    gii_ax, par_ax = plot_sweep(
        r,
        _results(r),
        name="r",
        log=True,
        label="homogeneous",
        params=["l1", "l2", "theta0"],
        model="planar-3rpr",
    )
    assert gii_ax.get_xscale() == "log" and par_ax.get_xscale() == "log"
    assert gii_ax.get_ylabel() == "GII of the optimum" and par_ax.get_xlabel() == "r"
    (curve,) = _lines(gii_ax, "sweep-gii")
    np.testing.assert_allclose(curve.get_xdata(), r)
    np.testing.assert_allclose(curve.get_ydata(), [0.1, 0.11, 0.12, 0.13, 0.14])
    # Angles on a twin axis in degrees; lengths on the panel itself.
    twin = par_ax._isoscale_angle_axis
    assert twin.get_ylabel() == "optimal θ0 [deg]" and par_ax.get_ylabel() == "optimal l1, l2"
    assert [line.get_gid() for line in par_ax.get_lines()] == ["sweep-param:l1", "sweep-param:l2"]
    np.testing.assert_allclose(twin.get_lines()[0].get_ydata(), [90, 89, 88, 87, 86])
    # A second curve set on the same axes: dashed, same parameter colours.
    plot_sweep(
        r,
        _results(r, 0.05),
        name="r",
        log=True,
        label="free",
        params=["l1", "l2", "theta0"],
        ax=(gii_ax, par_ax),
        model="planar-3rpr",
    )
    curves = _lines(gii_ax, "sweep-gii")
    assert [c.get_linestyle() for c in curves] == ["-", "--"]
    assert [t.get_text() for t in gii_ax.get_legend().get_texts()] == ["homogeneous", "free"]
    l1_lines = [line for line in par_ax.get_lines() if line.get_gid() == "sweep-param:l1"]
    assert len(l1_lines) == 2 and l1_lines[0].get_color() == l1_lines[1].get_color()
    assert gii_ax.get_ylim()[1] >= 0.19  # rescaled for the second set


def test_plot_sweep_defaults_and_errors():
    r = np.linspace(1, 5, 5)
    gii_ax, par_ax = plot_sweep(r, _results(r), name="r")
    assert gii_ax.get_xscale() == "linear"
    assert {line.get_gid() for line in par_ax.get_lines()} == {
        "sweep-param:l1",
        "sweep-param:l2",
        "sweep-param:l4",
    }
    ax = plot_sweep(r, _results(r), name="r", params=())
    assert isinstance(ax, matplotlib.axes.Axes) and ax.get_xlabel() == "r"
    fig, single = plt.subplots()
    assert plot_sweep(r, _results(r), name="r", ax=single) is single
    with pytest.raises(ValueError, match="pair"):
        plot_sweep(r, _results(r), name="r", ax=single, params=["l1"])
    with pytest.raises(ValueError, match="results must hold one result per value"):
        plot_sweep(r, _results(r)[:2], name="r")
    with pytest.raises(ValueError, match="log"):
        plot_sweep(r - 3, _results(r), name="r", log=True)
    with pytest.raises(ValueError, match="'l9'"):
        plot_sweep(r, _results(r), name="r", params=["l9"])


# -- force ellipses ---------------------------------------------------------------------------
def test_plot_force_ellipses():
    example, model, workspace, s_t, s_j, evaluation = _evaluated("fig5a", {"x": 5, "y": 5, "theta": 7})
    poses = [
        evaluation.worst_poses["sigma_min"],
        evaluation.worst_poses["sigma_max"],
        {"x": 0, "y": 0, "theta": 0},
    ]
    ax = plot_force_ellipses(model, example.design, poses, s_t, s_j)
    assert len(_lines(ax, "ellipse")) == 3
    (inner,) = _lines(ax, "inner circle")
    (outer,) = _lines(ax, "outer circle")
    np.testing.assert_allclose(np.hypot(*inner.get_data()), evaluation.sigma_min)
    np.testing.assert_allclose(np.hypot(*outer.get_data()), evaluation.sigma_max)
    assert f"GII = inner / outer = {evaluation.gii:.4f}" in ax.get_title()
    assert ax.get_xlabel().startswith("Δf_i′") and ax.get_ylabel().startswith("Δf_j′")
    assert ax.get_aspect() == 1.0
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels[2] == "x=0, y=0, θ=0°"


def test_plot_force_ellipses_serial_and_unreachable():
    example = paper_design("eq42")
    model = example.model
    s_t, s_j = example.scalings()
    ax = plot_force_ellipses(model, example.design, [[0, 10, 0], [0, 30, 0]], s_t, s_j)
    assert len(_lines(ax, "ellipse")) == 1
    assert ax.get_xlabel().startswith("Δf_i ")  # no rotation: unprimed
    assert any("1 pose(s) unreachable" in t.get_text() for t in ax.texts)


# -- units and what a designer reads -----------------------------------------------------------
def test_axis_labels_carry_the_units_given():
    model = isoscale.get_model("planar-rrr")
    ax = plot_mechanism(model, {"l1": 9.6, "l2": 6.6, "l3": 0}, units={"x": "cm", "y": "cm"})
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("x [cm]", "y [cm]")


def test_isotropy_map_says_which_slices_it_shows():
    _, _, workspace, _, _, evaluation = _evaluated("fig5a", {"x": 3, "y": 3, "theta": 7})
    axes = plot_isotropy_map(evaluation, workspace, units={"x": "cm", "y": "cm", "theta": "deg"})
    title = axes[0].figure.get_suptitle()
    assert f"{len(axes)} of 7 θ slices shown" in title and len(axes) == 5
    assert axes[0].get_xlabel() == "x [cm]" and axes[0].get_title() == "θ = -30 deg"
    all_slices = plot_isotropy_map(evaluation, workspace, slices="all")
    assert "shown" not in all_slices[0].figure.get_suptitle()


def test_sweep_puts_actuator_sizes_on_their_own_axis():
    r = np.geomspace(0.1, 10, 4)
    results = [
        SimpleNamespace(fun=0.2, x={"l1": 1.0 + k, "l2": 2.0, "l3": 0.5, "t1": 10.0**k, "t2": 0.01 * (k + 1)})
        for k in range(4)
    ]
    units = {"l1": "cm", "l2": "cm", "l3": "cm", "t1": "N*cm", "t2": "N*cm"}
    _, par_ax = plot_sweep(r, results, name="tau_k/f [cm]", log=True, model="planar-rrr", units=units)
    sizes = par_ax._isoscale_size_axis
    assert {line.get_gid() for line in par_ax.get_lines()} == {f"sweep-param:{p}" for p in ("l1", "l2", "l3")}
    assert {line.get_gid() for line in sizes.get_lines()} == {"sweep-param:t1", "sweep-param:t2"}
    assert par_ax.get_ylabel() == "optimal l1, l2, l3 [cm]"
    assert sizes.get_ylabel() == "optimal t1, t2 [N*cm]" and sizes.get_yscale() == "log"  # spans 1e5
    assert not hasattr(par_ax, "_isoscale_angle_axis")


# -- serial chains: the 3-D picture and maps of two of many workspace axes -----------------------


def _chain():
    from isoscale.models import SerialChain

    return SerialChain(
        [
            {"type": "R", "d": 0.4, "alpha": 90},
            {"type": "P", "theta": 90, "alpha": 90},
            {"type": "R", "a": "a3"},
        ],
        tool=[0.0, 0.0, 0.1],
    )


def test_plot_chain_draws_the_links_through_the_frames_to_the_tool():
    chain = _chain()
    pose = {"q1": 30.0, "q2": 0.2, "q3": -45.0}
    ax = isoscale.plots.plot_chain(chain, {"a3": 0.3}, pose, length_unit="m")
    links = ax.get_lines()[0]
    x, y, z = (np.asarray(v) for v in links.get_data_3d())
    expected = chain.chain_points(np.array([0.3]), np.array([30.0, 0.2, -45.0]))["links"]
    np.testing.assert_allclose(np.column_stack([x, y, z]), expected)
    np.testing.assert_allclose(
        expected[-1], chain.forward_kinematics(np.array([0.3]), np.array([30.0, 0.2, -45.0]))
    )
    labels = {t.get_text() for t in ax.get_legend().get_texts()}
    assert {"revolute joint", "prismatic joint", "tool point", "base"} <= labels
    assert ax.get_xlabel() == "x [m]"
    plt.close(ax.figure)
    with pytest.raises(ValueError, match="3-D Axes"):
        isoscale.plots.plot_chain(chain, {"a3": 0.3}, pose, ax=plt.figure().add_subplot())


def test_an_isotropy_map_of_two_of_four_workspace_axes():
    from isoscale.grids import Axis, Grid
    from isoscale.models import SerialChain
    from isoscale.visuals import map_workspace

    workspace = Grid(
        [Axis.from_num("q1", -30, 30, 3), Axis.from_num("q2", 0.1, 0.3, 4), Axis.from_num("q3", -60, -30, 5)]
    )
    position = SerialChain(_chain().joints, task="position")
    s_t, s_j = isoscale.task_scaling([1, 1, 1]), isoscale.joint_scaling([1, 1, 1])
    full = isoscale.evaluate_design(position, {"a3": 0.3}, workspace, s_t, s_j)
    cut = map_workspace(workspace, full.worst_poses["sigma_min"], axes=("q2", "q3"))
    assert cut.shape == (1, 4, 5)
    assert cut.axes[0].values[0] == full.worst_poses["sigma_min"]["q1"]
    evaluation = isoscale.evaluate_design(position, {"a3": 0.3}, cut, s_t, s_j)
    ax = isoscale.plots.plot_isotropy_map(evaluation, cut)
    mesh = next(c for c in ax.collections if isinstance(c, QuadMesh))
    np.testing.assert_allclose(
        np.asarray(mesh.get_array()).reshape(5, 4), np.reshape(evaluation.local_isotropy, (4, 5)).T
    )
    assert "at q1 = " in ax.figure.get_suptitle()
    assert ax.get_xlabel().startswith("q2") and ax.get_ylabel().startswith("q3")
    plt.close(ax.figure)
    # By default the two axes with the most values.
    assert [len(a) for a in map_workspace(workspace, full.worst_poses["sigma_min"]).axes] == [1, 4, 5]
    with pytest.raises(ValueError, match="two distinct workspace axes"):
        map_workspace(workspace, full.worst_poses["sigma_min"], axes=("q2", "q2"))
