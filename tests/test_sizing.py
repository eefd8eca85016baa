"""Actuator sizing against a brute-force check in physical units: can the actuators do the task?"""

from __future__ import annotations

import numpy as np
import pytest

from isoscale import DesignProblem, Grid
from isoscale.grids import Axis
from isoscale.models import get_model
from isoscale.numerics.scaling import Relation
from isoscale.sizing import actuator_sizing


def demand_directions(n, count=200_000, seed=0):
    rng = np.random.default_rng(seed)
    d = rng.normal(size=(count, n))
    return d / np.linalg.norm(d, axis=1, keepdims=True)


def worst_effort(problem, index, needed):
    """The largest actuator effort over its needed maximum, over sampled unit demands at every pose.

    Demands are the S_T ellipsoid's surface in physical units, t = S_T d; the efforts are those
    the mechanism's statics ask for (parallel: f = J^T tau; serial: tau = J^T f), no normalisation.
    """
    model = problem.model
    design, _ = problem.designs(np.array([index]))
    raw, valid = model.design_matrix(design[0], problem.poses)
    assert valid.all()
    s_t, _ = problem.scalings(index)
    demands = demand_directions(s_t.shape[0]) @ s_t.T  # (k, n): physical task wrenches
    limits = np.array([needed[c.name] for c in model.actuator_coordinates])
    worst = 0.0
    for j in raw:
        if model.relation is Relation.PARALLEL:  # f = J^T tau, J square here: tau = J^-T f
            efforts = np.linalg.solve(j.T, demands.T).T
        else:  # tau = J^T f
            efforts = demands @ j
        worst = max(worst, float(np.abs(efforts / limits).max()))
    return worst


def fig5a_problem(actuators=(1.0, 1.0, 1.0)):
    return DesignProblem(
        get_model("planar-3rpr"),
        {"l1": [4.0, 6.0], "l2": [2.0, 5.0], "l3": [3.0], "theta0": [40.0, 77.0]},
        Grid(
            [Axis.from_num("x", -5, 5, 5), Axis.from_num("y", -5, 5, 5), Axis.from_num("theta", -30, 30, 3)]
        ),
        task_max=[5.0, 25.0, 50.0],
        rotation=30,
        actuator_max=list(actuators),
        fixed={"l4": 20.0},
    )


@pytest.mark.parametrize("index", [0, 5])
def test_parallel_needed_maxima_just_do_the_task(index):
    problem = fig5a_problem((1.0, 2.0, 0.5))
    sizing = actuator_sizing(problem, index)
    assert 0 < sizing.capability <= sizing.box_capability
    assert sizing.actuator_scale == pytest.approx(1 / sizing.box_capability, rel=1e-15)
    # Sized so, the hardest sampled demand needs (just under) one actuator at its maximum.
    assert worst_effort(problem, index, sizing.needed) == pytest.approx(1.0, rel=2e-3)
    assert worst_effort(problem, index, sizing.needed) <= 1 + 1e-12
    np.testing.assert_allclose(
        [sizing.needed[name] for name in ("f1", "f2", "f3")],
        np.array([1.0, 2.0, 0.5]) * sizing.actuator_scale,
    )


def test_serial_arm_with_free_actuator_sizes():
    # The paper's RRR arm with a free actuator size: needed maxima scale that design's S_J.
    model = get_model("planar-rrr")
    problem = DesignProblem(
        model,
        {"l1": [9.6], "l2": [6.6], "l3": [2.0], "t3": [0.5, 2.0]},
        Grid(
            [Axis.from_num("x", -5, 5, 5), Axis.from_num("y", 5, 12, 5), Axis.from_num("theta", -90, 90, 3)]
        ),
        task_max=[1.0, 3.0, 5.0],
        actuator_max=[4.0, 2.0, "t3"],
    )
    for index in range(problem.size):
        sizing = actuator_sizing(problem, index)
        assert worst_effort(problem, index, sizing.needed) == pytest.approx(1.0, rel=2e-3)
        t3 = problem.params(index)["t3"]
        assert sizing.needed["tau3"] == pytest.approx(t3 * sizing.actuator_scale, rel=1e-15)


def test_an_unreachable_pose_needs_no_finite_scale():
    problem = DesignProblem(
        get_model("planar-rrr"),
        {"l1": [1.0], "l2": [1.0], "l3": [0.0]},
        Grid([Axis.from_num("x", 5, 6, 2), Axis.from_num("y", 5, 6, 2), Axis.from_num("theta", 0, 0, 1)]),
        task_max=[1.0, 1.0, 1.0],
    )
    sizing = actuator_sizing(problem, 0)
    assert (sizing.capability, sizing.box_capability, sizing.worst_pose) == (0.0, 0.0, -1)
    assert sizing.as_dict()["actuator_scale"] is None


def test_a_hexapod_sized_by_sampling_its_six_dimensional_demands():
    # Spatial: the hexapod's legs must hold every wrench of the S_T ellipsoid at every pose.
    # Sampled demands never need more than the sized maxima, and the hardest demand at the
    # worst pose (constructed: along the row of the leg it loads most) needs exactly them.
    from pathlib import Path

    from isoscale.studies import load_study

    study = load_study(Path(__file__).resolve().parents[1] / "examples" / "hexapod.toml")
    problem = study.problem()
    index = problem.size // 2
    sizing = actuator_sizing(problem, index)
    assert 0 < sizing.capability <= sizing.box_capability
    sampled = worst_effort(problem, index, sizing.needed)
    assert 0.9 < sampled <= 1 + 1e-12  # (100,000s of samples on a 5-sphere come near, not onto, the worst)
    design, _ = problem.designs(np.array([index]))
    raw, _ = problem.model.design_matrix(design[0], problem.poses[sizing.worst_pose])
    s_t, _ = problem.scalings(index)
    limits = np.array([sizing.needed[c.name] for c in problem.model.actuator_coordinates])
    efforts = np.linalg.solve(raw.T, s_t) / limits[:, None]  # tau = J^-T f, f = S_T d, per maximum
    leg = int(np.argmax(np.linalg.norm(efforts, axis=1)))
    hardest = efforts[leg] / np.linalg.norm(efforts[leg])
    assert np.abs(efforts @ hardest).max() == pytest.approx(1.0, rel=1e-9)


@pytest.mark.parametrize("chunk_poses", [1, 7, 100, 10_000])
def test_the_sizing_in_pieces_of_the_workspace_is_the_sizing_at_once(chunk_poses):
    # Held a piece at a time (bounded memory), the workspace gives the same values and the same
    # worst pose (the first of the least box capability), pieces that do not divide it included.
    problem = fig5a_problem((1.0, 2.0, 0.5))
    for index in (0, 5):
        whole = actuator_sizing(problem, index, chunk_poses=len(problem.poses))
        assert actuator_sizing(problem, index, chunk_poses=chunk_poses) == whole
    unreachable = DesignProblem(
        get_model("planar-rrr"),
        {"l1": [2.0], "l2": [2.0], "l3": [0.0]},
        Grid([Axis.from_num("x", 0, 5, 6), Axis.from_num("y", 1, 1, 1), Axis.from_num("theta", 0, 0, 1)]),
        task_max=[1.0, 1.0, 1.0],
    )  # (x = 4 and 5 are beyond its reach of 4: the workspace's last poses)
    sizing = actuator_sizing(unreachable, 0, chunk_poses=chunk_poses)
    assert (sizing.capability, sizing.box_capability, sizing.worst_pose) == (0.0, 0.0, -1)


@pytest.mark.parametrize("chunk_poses", [0, -3, 2.5, True])
def test_a_piece_of_no_poses_is_refused(chunk_poses):
    with pytest.raises(ValueError, match=rf"chunk_poses must be a positive integer, got {chunk_poses!r}"):
        actuator_sizing(fig5a_problem(), 0, chunk_poses=chunk_poses)
