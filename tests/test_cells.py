"""Cell culling: design enclosures sampled, the same optimum as exhaustive search, pruned cells re-checked."""

import json
from collections import Counter

import numpy as np
import pytest
from test_chain_cells import _urdf_arm, puma_problem
from test_culling import assert_same_optimum

from isoscale import get_model
from isoscale.cli.main import main
from isoscale.grids import Axis
from isoscale.models._geometry import no_triangle
from isoscale.optimizers import CellCulling, auto_method, cell_culling, exhaustive_search, optimize
from isoscale.optimizers.cells import has_design_enclosure, required_thresholds
from isoscale.optimizers.engine import CullingEngine, Rounds, RunState
from isoscale.optimizers.evaluator import PairEvaluator
from isoscale.problem import DesignProblem

WORKSPACE = {
    "x": Axis.from_num("x", -5, 5, 3),
    "y": Axis.from_num("y", -5, 5, 3),
    "theta": Axis.from_num("theta", -30, 30, 3),
}


def random_3rpr_problem(rng, free_actuators=False, l4_axis=False, constraints=()):
    """A random 3-RPR problem: random ranges, steps, task, rotation (and free actuator sizes, l4)."""

    def lengths(name, most):
        low = rng.uniform(0.25, 8)
        return Axis.from_num(name, low, low + rng.uniform(0.5, 12), int(rng.integers(2, most)))

    space = {name: lengths(name, 12) for name in ("l1", "l2", "l3")}
    first = rng.uniform(0, 120)
    space["theta0"] = Axis.from_num("theta0", first, first + rng.uniform(10, 180), int(rng.integers(2, 16)))
    fixed = {}
    if l4_axis:
        space["l4"] = Axis.from_num("l4", 12, 24, 3)
    else:
        fixed["l4"] = float(rng.uniform(12, 25))
    actuators = [1.0, 1.0, 1.0]
    if free_actuators:
        space["f2"] = Axis.from_num("f2", 0.2, 1.5, 4)
        space["f3"] = Axis.from_num("f3", 0.2, 1.5, 3)
        actuators = [1.0, "f2", "f3"]
    return DesignProblem(
        get_model("planar-3rpr"),
        space,
        WORKSPACE,
        task_max=rng.uniform(0.5, 10, 3),
        rotation=float(rng.uniform(-90, 90)),
        fixed=fixed,
        actuator_max=actuators,
        constraints=constraints,
    )


def rpr_problem(rng):
    low = rng.uniform(0.5, 4)
    return DesignProblem(
        get_model("planar-rpr"),
        {"l": Axis.from_num("l", low, low + rng.uniform(2, 30), int(rng.integers(200, 3000)))},
        {
            "x": Axis.from_num("x", 5, 15, 4),
            "y": Axis.from_num("y", -5, 5, 3),
            "theta": Axis.from_num("theta", -60, 60, 5),
        },
        task_max=rng.uniform(0.5, 10, 3),
        rotation=float(rng.uniform(-90, 90)),
        actuator_max=[1.0, float(rng.uniform(0.5, 3)), 1.0],
    )


# -- enclosures ---------------------------------------------------------------------------
def _within(model, lower, upper, pose, samples, rng, statuses=None):
    """Every sampled design of the box (its corners, then random points) inside the enclosure.

    The enclosure holds for the exact function; the kernel's own rounding (1e-16 relative, far
    inside the cells' 1e-10 margin) is allowed for. Where the enclosure's status is -1 (no design
    of the box reaches the pose), the kernel fails at every sampled design. ``statuses``: a
    Counter of the statuses seen."""
    kernel, options = model.compiled()
    enclosure = model.design_enclosure()
    lo, hi = np.zeros(model.matrix_shape), np.zeros(model.matrix_shape)
    status = int(enclosure(lower, upper, pose, options, lo, hi))
    assert status in (-1, 0, 1)
    if statuses is not None:
        statuses[status] += 1
    if status == 0:
        return None
    n = len(lower)
    corners = [np.where([(k >> a) & 1 for a in range(n)], upper, lower) for k in range(2**n)]
    points = corners + [lower + rng.uniform(0, 1, n) * (upper - lower) for _ in range(samples)]
    matrix = np.zeros(model.matrix_shape)
    if status < 0:
        reached = [design for design in points if kernel(design, pose, options, matrix)]
        assert not reached, (lower, upper, pose, reached[:1])
        return None
    for design in points:
        if kernel(design, pose, options, matrix):
            rounding = 1e-13 * np.maximum(np.abs(matrix), 1.0)
            assert np.all(matrix >= lo - rounding) and np.all(matrix <= hi + rounding), (
                design, pose, matrix, lo, hi,
            )  # fmt: skip
    return hi - lo


def test_3rpr_design_enclosure_holds_at_sampled_designs_of_random_cells():
    rng = np.random.default_rng(3)
    model = get_model("planar-3rpr")
    bounded = 0
    for trial in range(400):
        lower = np.array([*rng.uniform(0.25, 10, 3), 20.0, rng.uniform(-180, 180)])
        if trial % 4 == 0:  # platforms larger than the base: legs that turn all the way round
            lower[:3] = rng.uniform(15, 30, 3)
        upper = lower + np.array([*rng.uniform(0, 3, 3), 0.0, rng.uniform(0, 60)]) * rng.uniform(0, 1)
        pose = np.array([rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-30, 30)])
        bounded += _within(model, lower, upper, pose, 60, rng) is not None
    assert bounded > 300


def test_3rpr_design_enclosure_is_tight_on_small_cells():
    rng = np.random.default_rng(4)
    model = get_model("planar-3rpr")
    kernel, options = model.compiled()
    ratios = []
    for _ in range(50):
        lower = np.array([*rng.uniform(0.25, 10, 3), 20.0, rng.uniform(0, 179)])
        upper = lower + np.array([0.5, 0.5, 0.5, 0.0, 2.0])
        pose = np.array([rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-30, 30)])
        width = _within(model, lower, upper, pose, 0, rng)
        samples = []
        for _ in range(3000):
            matrix = np.zeros((3, 3))
            kernel(lower + rng.uniform(0, 1, 5) * (upper - lower), pose, options, matrix)
            samples.append(matrix)
        samples = np.array(samples)
        ratios.append(np.max(width / np.maximum(np.ptp(samples, axis=0), 1e-300)))
    # The exact range (to sampling): plain interval arithmetic on the formula is many times wider.
    assert np.median(ratios) < 1.1


def test_3rpr_design_enclosure_needs_one_base_radius():
    model = get_model("planar-3rpr")
    lo, hi = np.zeros((3, 3)), np.zeros((3, 3))
    lower, upper = np.array([1.0, 1, 1, 20, 0]), np.array([2.0, 2, 2, 21, 10])
    assert not model.design_enclosure()(lower, upper, np.zeros(3), np.zeros(1), lo, hi)


def test_rpr_design_enclosure_holds_at_sampled_designs():
    rng = np.random.default_rng(5)
    model = get_model("planar-rpr")
    bounded = 0
    for _ in range(300):
        low = rng.uniform(0, 20)
        lower, upper = np.array([low]), np.array([low + rng.uniform(0, 10)])
        pose = np.array([rng.uniform(-15, 15), rng.uniform(-15, 15), rng.uniform(-180, 180)])
        bounded += _within(model, lower, upper, pose, 40, rng) is not None
    assert bounded > 250


@pytest.mark.parametrize("branch", ["up", "down"])
def test_rrr_design_enclosure_holds_at_sampled_designs(branch):
    rng = np.random.default_rng(6)
    model = get_model("planar-rrr", branch=branch)
    bounded = 0
    for _ in range(400):
        lower = rng.uniform(0.5, 10, 3)
        upper = lower + rng.uniform(0, 3, 3) * rng.uniform(0, 1)
        pose = np.array([rng.uniform(-15, 15), rng.uniform(-15, 15), rng.uniform(-180, 180)])
        bounded += _within(model, lower, upper, pose, 60, rng) is not None
    assert bounded > 100


@pytest.mark.parametrize("branch", ["up", "down"])
def test_rr_mass_design_enclosure_holds_at_sampled_designs(branch):
    rng = np.random.default_rng(7)
    model = get_model("planar-rr", branch=branch)
    bounded = 0
    for _ in range(400):
        lower = np.array([*rng.uniform(0.2, 1.5, 2), rng.uniform(0.5, 20), rng.uniform(0.01, 1)])
        upper = lower + np.array([*rng.uniform(0, 0.3, 2), rng.uniform(0, 5), rng.uniform(0, 0.5)])
        upper = lower + (upper - lower) * rng.uniform(0, 1)
        pose = rng.uniform(-1.5, 1.5, 2)
        bounded += _within(model, lower, upper, pose, 60, rng) is not None
    assert bounded > 100


@pytest.mark.slow
def test_gough_stewart_design_enclosure_holds_at_sampled_designs():
    rng = np.random.default_rng(8)
    model = get_model("gough-stewart")
    bounded = 0
    for _ in range(200):
        lower = np.array([*rng.uniform(0.2, 0.8, 2), *rng.uniform(0, 100, 2), 0.0, 1e30])
        upper = lower + np.array([*rng.uniform(0, 0.1, 2), *rng.uniform(0, 20, 2), 0.0, 0.0]) * rng.uniform()
        pose = np.array([*rng.uniform(-0.1, 0.1, 2), rng.uniform(0.3, 0.8), *rng.uniform(-20, 20, 3)])
        bounded += _within(model, lower, upper, pose, 30, rng) is not None
    assert bounded > 150


def _tripod():
    from pathlib import Path

    from isoscale import load_study

    return load_study(Path(__file__).resolve().parents[1] / "examples" / "tripod.toml")


@pytest.mark.slow
def test_ups_legs_design_enclosure_holds_at_sampled_designs():
    rng = np.random.default_rng(9)
    study = _tripod()
    model = study.model
    spatial = get_model(
        "ups-legs",
        base=[["rb", 0, 0], [0, "rb", 0], ["-rb", 0, 0], [0, "-rb", 0]],
        platform=[["rp", 0, 0], [0, "rp", 0], ["-rp", 0, 0], [0, "-rp", 0]],
    )
    bounded = 0
    for _ in range(200):
        # (front, rear_x, rear_y) of the tripod; then (rb, rp) of a spatial four-legged platform
        lower = rng.uniform([0.1, 0.0, 0.1], [0.6, 0.5, 0.6])
        upper = lower + rng.uniform(0, 0.1, 3) * rng.uniform()
        pose = np.array([*rng.uniform(-0.1, 0.1, 2), rng.uniform(0.3, 0.5)])
        bounded += _within(model, lower, upper, pose, 30, rng) is not None
        lower = rng.uniform([0.3, 0.1], [0.8, 0.4])
        upper = lower + rng.uniform(0, 0.1, 2) * rng.uniform()
        pose = np.array([*rng.uniform(-0.1, 0.1, 2), rng.uniform(0.3, 0.8), *rng.uniform(-20, 20, 3)])
        bounded += _within(spatial, lower, upper, pose, 30, rng) is not None
    assert bounded > 300


def test_a_legs_direction_range_is_exact_over_a_box_of_the_leg():
    # Each coordinate of L / |L| takes its extremes over a box of L where every coordinate is an
    # end of its range or 0 (the nearest or farthest |L_j|): the bounds are those points' range.
    from isoscale.models.ups_legs.enclosures import _direction_box

    rng = np.random.default_rng(12)
    checked = 0
    for _ in range(2000):
        lo = rng.uniform(-1, 1, 3)
        hi = lo + rng.uniform(0, 1, 3) * rng.uniform(0, 1, 3)
        ok, *bounds, least, greatest = _direction_box(
            *np.column_stack([lo, hi]).ravel(), *[0.0] * 6, np.zeros(3)
        )
        if not ok:
            continue
        checked += 1
        bounds = np.reshape(bounds, (3, 2))
        ends = [sorted({a, b} | ({0.0} if a < 0 < b else set())) for a, b in zip(lo, hi, strict=True)]
        grid = np.array(np.meshgrid(*ends)).reshape(3, -1).T
        inner = lo + rng.uniform(0, 1, (50, 3)) * (hi - lo)
        for points, exact in ((grid, True), (inner, False)):
            norm = np.linalg.norm(points, axis=1)
            u = points / norm[:, None]
            assert np.all(u >= bounds[:, 0] - 1e-15) and np.all(u <= bounds[:, 1] + 1e-15)
            assert np.all(norm >= least) and np.all(norm <= greatest)
            if exact:
                np.testing.assert_allclose(u.min(axis=0), bounds[:, 0], rtol=0, atol=1e-12)
                np.testing.assert_allclose(u.max(axis=0), bounds[:, 1], rtol=0, atol=1e-12)
    assert checked > 300


def _legs_hexapod():
    """A UPS hexapod with six free parameters ``(rb1, rb2, zb, rp1, rp2, zp)``: its base joints
    at ``(rb1, rb2, zb)`` turned by quarter-turns, its platform joints likewise (ups-legs points
    are constants or signed design parameters)."""
    base = [["rb1", "rb2", "zb"], ["-rb2", "rb1", "zb"], ["-rb1", "-rb2", "zb"], ["rb2", "-rb1", "zb"]]
    platform = [["rp1", "rp2", "zp"], ["-rp2", "rp1", "zp"], ["-rp1", "-rp2", "zp"], ["rp2", "-rp1", "zp"]]
    legs = ((0, 0), (0, 1), (1, 2), (2, 1), (2, 3), (3, 2))  # (base joint, platform joint)
    return get_model("ups-legs", base=[base[i] for i, _ in legs], platform=[platform[j] for _, j in legs])


@pytest.mark.slow
def test_larger_leg_cells_and_a_six_parameter_legs_hexapod_hold_at_sampled_designs():
    rng = np.random.default_rng(13)
    hexapod, legs = get_model("gough-stewart"), _legs_hexapod()
    bounded = 0
    for _ in range(150):
        lower = np.array([*rng.uniform(0.2, 0.8, 2), *rng.uniform(0, 100, 2), 0.0, 1e30])
        upper = lower + np.array([*rng.uniform(0, 0.4, 2), *rng.uniform(0, 60, 2), 0.0, 0.0]) * rng.uniform()
        pose = np.array([*rng.uniform(-0.1, 0.1, 2), rng.uniform(0.3, 0.8), *rng.uniform(-20, 20, 3)])
        bounded += _within(hexapod, lower, upper, pose, 30, rng) is not None
        lower = rng.uniform([0.3, 0.0, -0.1, 0.2, 0.0, -0.1], [0.6, 0.2, 0.1, 0.4, 0.1, 0.1])
        upper = lower + rng.uniform(0, 0.2, 6) * rng.uniform()
        bounded += _within(legs, lower, upper, pose, 30, rng) is not None
    assert bounded > 200


@pytest.mark.slow
def test_delta_design_enclosure_holds_at_sampled_designs():
    rng = np.random.default_rng(10)
    model = get_model("delta")
    bounded = 0
    for _ in range(300):
        lower = rng.uniform([0.1, 0.03, 0.2, 0.6], [0.4, 0.09, 0.45, 1.0])
        upper = lower + rng.uniform(0, [0.05, 0.02, 0.05, 0.05]) * rng.uniform()
        # below the motors, and (the other branch of the elbow) above them
        pose = np.array([*rng.uniform(-0.3, 0.3, 2), rng.choice([-1, 1]) * rng.uniform(0.6, 0.9)])
        bounded += _within(model, lower, upper, pose, 40, rng) is not None
    assert bounded > 200


def _boxes_across_the_reach(rng, low, high, widths, count):
    """``count`` random boxes in ``[low, high]`` of up to ``widths`` (some of one design)."""
    for _ in range(count):
        lower = rng.uniform(low, high)
        yield lower, lower + rng.uniform(0, widths) * rng.choice([0.0, 0.1, 1.0])


def test_delta_enclosure_is_out_of_reach_only_where_no_design_reaches():
    # Forearms and upper arms from too short to long enough for poses down to 1.2 m: boxes
    # on both sides of the reach and across it.
    rng = np.random.default_rng(11)
    model = get_model("delta")
    statuses = Counter()
    for lower, upper in _boxes_across_the_reach(
        rng, [0.1, 0.03, 0.05, 0.1], [0.4, 0.09, 0.5, 1.0], [0.1, 0.03, 0.2, 0.4], 1500
    ):
        pose = np.array([*rng.uniform(-0.5, 0.5, 2), rng.uniform(-1.2, -0.2)])
        _within(model, lower, upper, pose, 30, rng, statuses)
    assert statuses[-1] > 300 and statuses[1] > 300, statuses


@pytest.mark.parametrize("branch", ["up", "down"])
def test_rrr_enclosure_is_out_of_reach_only_where_no_design_reaches(branch):
    rng = np.random.default_rng(12)
    model = get_model("planar-rrr", branch=branch)
    statuses = Counter()
    for lower, upper in _boxes_across_the_reach(rng, [0.0, 0.0, 0.0], [10, 10, 10], [4, 4, 4], 1500):
        lower[:2] = np.where(rng.uniform(size=2) < 0.1, 0.0, lower[:2])  # links of length 0 too
        upper = np.maximum(upper, lower)
        pose = np.array([rng.uniform(-15, 15), rng.uniform(-15, 15), rng.uniform(-180, 180)])
        _within(model, lower, upper, pose, 30, rng, statuses)
    assert statuses[-1] > 300 and statuses[1] > 300, statuses


def test_hexapod_enclosures_are_out_of_limits_only_where_every_design_breaks_them():
    # Leg limits as design parameters, from too short to too long for the poses.
    rng = np.random.default_rng(14)
    hexapod = get_model("gough-stewart")
    legs = get_model(
        "ups-legs",
        base=[["rb", 0, 0], [0, "rb", 0], ["-rb", 0, 0], [0, "-rb", 0]],
        platform=[["rp", 0, 0], [0, "rp", 0], ["-rp", 0, 0], [0, "-rp", 0]],
        leg_min="lmin",
        leg_max="lmax",
    )
    statuses = {"gough-stewart": Counter(), "ups-legs": Counter()}
    for _ in range(400):
        pose = np.array([*rng.uniform(-0.1, 0.1, 2), rng.uniform(0.3, 0.8), *rng.uniform(-20, 20, 3)])
        lower = np.array([*rng.uniform(0.2, 0.8, 2), *rng.uniform(0, 100, 2), *rng.uniform(0.2, 0.9, 2)])
        upper = lower + np.array([*rng.uniform(0, 0.1, 2), *rng.uniform(0, 20, 2), *rng.uniform(0, 0.3, 2)])
        lower[5] = max(lower[5], lower[4])
        upper[5] = max(upper[5], lower[5])
        _within(hexapod, lower, upper, pose, 20, rng, statuses["gough-stewart"])
        lower = np.array([*rng.uniform(0.3, 0.8, 2), *rng.uniform(0.2, 0.9, 2)])
        upper = lower + rng.uniform(0, [0.1, 0.1, 0.3, 0.3])
        _within(legs, lower, upper, pose, 20, rng, statuses["ups-legs"])
    for seen in statuses.values():
        assert seen[-1] > 40 and seen[1] > 40, statuses


def test_the_reach_test_keeps_its_gap_at_the_boundary():
    # Sides that close the triangle, or miss it by less than the gap (1e-5 of the lengths), are
    # never out of reach; beyond the gap they are.
    assert not no_triangle(1.0, 1.0, 1.0, 1.0, 2.0, 2.0)
    assert not no_triangle(1.0, 1.0, 1.0, 1.0, 2.0 + 1e-9, 2.0 + 1e-9)
    assert no_triangle(1.0, 1.0, 1.0, 1.0, 2.0 + 4e-4, 2.1)
    assert no_triangle(3.0, 3.5, 1.0, 1.0, 0.0, 2.0 - 4e-4)
    assert not no_triangle(3.0, 3.5, 1.0, 1.0, 0.0, 2.0)


# -- exactness ------------------------------------------------------------------------------
@pytest.mark.parametrize("seed", range(6))
def test_cells_match_exhaustive_search_on_random_3rpr_problems(seed):
    rng = np.random.default_rng(seed)
    problem = random_3rpr_problem(rng, free_actuators=seed % 2 == 1, l4_axis=seed == 4)
    result = cell_culling(problem)
    assert result.method == "cells"
    assert_same_optimum(exhaustive_search(problem), result)


@pytest.mark.parametrize("seed", range(3))
def test_cells_match_exhaustive_search_on_random_rpr_problems(seed):
    problem = rpr_problem(np.random.default_rng(seed))
    assert_same_optimum(exhaustive_search(problem), cell_culling(problem))


def rrr_problem(rng, branch):
    return DesignProblem(
        get_model("planar-rrr", branch=branch),
        {
            name: Axis.from_num(name, *sorted(rng.uniform(2, 12, 2)), int(rng.integers(8, 30)))
            for name in ("l1", "l2", "l3")
        },
        {
            "x": Axis.from_num("x", -5, 5, 3),
            "y": Axis.from_num("y", 5, 15, 3),
            "theta": Axis.from_num("theta", 0, 90, 3),
        },
        task_max=rng.uniform(0.5, 10, 3),
        rotation=float(rng.uniform(-90, 90)),
        actuator_max=list(rng.uniform(0.5, 3, 3)),
    )


@pytest.mark.parametrize("seed, branch", [(0, "up"), (1, "down"), (2, "up")])
def test_cells_match_exhaustive_search_on_random_rrr_problems(seed, branch):
    problem = rrr_problem(np.random.default_rng(seed), branch)
    assert_same_optimum(exhaustive_search(problem), cell_culling(problem))


def rr_mass_problem(rng, branch):
    return DesignProblem(
        get_model("planar-rr", branch=branch),
        {
            "l1": Axis.from_num("l1", *sorted(rng.uniform(0.3, 1.2, 2)), int(rng.integers(10, 40))),
            "l2": Axis.from_num("l2", *sorted(rng.uniform(0.3, 1.2, 2)), int(rng.integers(10, 40))),
            "link_mass": Axis.from_num("link_mass", 1.0, 20.0, int(rng.integers(2, 8))),
        },
        {"x": Axis.from_num("x", 0.2, 0.6, 4), "y": Axis.from_num("y", 0.3, 0.7, 4)},
        task_max=rng.uniform(0.5, 10, 2),
        rotation=float(rng.uniform(-90, 90)),
        actuator_max=list(rng.uniform(0.5, 3, 2)),
        fixed={"actuator_mass": float(rng.uniform(0.05, 1))},
    )


@pytest.mark.parametrize("seed, branch", [(0, "up"), (1, "down")])
def test_cells_match_exhaustive_search_on_random_rr_mass_problems(seed, branch):
    problem = rr_mass_problem(np.random.default_rng(seed), branch)
    assert_same_optimum(exhaustive_search(problem), cell_culling(problem))


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(2))
def test_cells_match_exhaustive_search_on_random_gough_stewart_problems(seed):
    rng = np.random.default_rng(seed)
    low = rng.uniform(0.3, 0.6, 2)
    problem = DesignProblem(
        get_model("gough-stewart"),
        {
            "base_radius": Axis.from_num("base_radius", low[0], low[0] + 0.3, 7),
            "platform_radius": Axis.from_num("platform_radius", low[1], low[1] + 0.3, 7),
            "base_spread": Axis.from_num("base_spread", 0, 60, 7),
            "platform_spread": Axis.from_num("platform_spread", 0, 60, 5),
        },
        {
            "x": [-0.05, 0.05], "y": [0.0], "z": [0.5, 0.6],
            "roll": [-10.0, 10.0], "pitch": [0.0], "yaw": [-10.0, 10.0],
        },
        task_max=rng.uniform(1, 3, 6),
        actuator_max=list(rng.uniform(3, 6, 6)),
        fixed={"leg_max": float(rng.uniform(0.7, 1.0))},
    )  # fmt: skip
    assert_same_optimum(exhaustive_search(problem), cell_culling(problem))
    # Measured faster than Culling for the hexapod from 10^6 designs (benchmarks/bench_cells.py):
    # "auto" is Culling on this small grid, cells on a large one.
    assert optimize(problem).method == "culling" and cell_culling(problem).method == "cells"
    large = DesignProblem(
        get_model("gough-stewart"),
        {n: np.linspace(0.3, 0.6, 32) for n in ("base_radius", "platform_radius")}
        | {n: np.linspace(0, 60, 32) for n in ("base_spread", "platform_spread")},
        {"x": [0.0], "y": [0.0], "z": [0.5], "roll": [0.0], "pitch": [0.0], "yaw": [0.0]},
        task_max=np.ones(6),
    )
    assert large.size == 1_048_576
    assert auto_method(large)[0] == "cells"


@pytest.mark.parametrize(
    ("name", "parameters", "poses", "threshold"),
    [
        ("delta", ("base_radius", "platform_radius", "upper_arm", "forearm"), {"x": [0.0], "y": [0.0], "z": [-0.8]}, 10**6),
        ("planar-rrr", ("l1", "l2", "l3"), {"x": [0.0], "y": [10.0], "theta": [0.0]}, 10**5),
    ],
)  # fmt: skip
def test_auto_runs_cells_from_the_design_count_measured_faster(name, parameters, poses, threshold):
    # benchmarks/bench_cells.py: cells are faster than Culling from about this many designs.
    def problem(per_axis):
        space = {p: np.linspace(0.2, 0.4, per_axis) for p in parameters}
        return DesignProblem(get_model(name), space, poses, task_max=np.ones(3))

    per_axis = int(np.ceil(threshold ** (1 / len(parameters))))
    small, large = problem(per_axis - 1), problem(per_axis)
    assert small.size < threshold <= large.size
    assert auto_method(small) == ("culling", f"Culling is as fast for this model below {threshold:,} designs")
    assert auto_method(large)[0] == "cells"


def gough_stewart_6_problem(rng, per_axis=(4, 4, 4, 3, 3, 3)):
    """A random hexapod with all six parameters free (the leg limits too)."""
    low = rng.uniform(0.3, 0.6, 2)
    names = ("base_radius", "platform_radius", "base_spread", "platform_spread", "leg_min", "leg_max")
    ranges = ((low[0], low[0] + 0.3), (low[1], low[1] + 0.3), (0, 60), (0, 60), (0.3, 0.5), (0.7, 1.0))
    return DesignProblem(
        get_model("gough-stewart"),
        {n: Axis.from_num(n, a, b, k) for n, (a, b), k in zip(names, ranges, per_axis, strict=True)},
        {
            "x": [-0.05, 0.05], "y": [0.0], "z": [0.5, 0.6],
            "roll": [-10.0, 10.0], "pitch": [0.0], "yaw": [-10.0, 10.0],
        },
        task_max=rng.uniform(1, 3, 6),
        actuator_max=list(rng.uniform(3, 6, 6)),
    )  # fmt: skip


def legs_hexapod_problem(rng, per_axis=3):
    space = {
        n: Axis.from_num(n, a, a + 0.3, per_axis)
        for n, a in zip(("rb1", "rb2"), rng.uniform(0.4, 0.6, 2), strict=True)
    }
    space |= {
        n: Axis.from_num(n, a, a + 0.2, per_axis)
        for n, a in zip(("rp1", "rp2"), rng.uniform(0.2, 0.4, 2), strict=True)
    }
    space |= {
        "zb": Axis.from_num("zb", -0.05, 0.05, per_axis),
        "zp": Axis.from_num("zp", -0.05, 0.05, per_axis),
    }
    return DesignProblem(
        _legs_hexapod(),
        space,
        {
            "x": [-0.05, 0.05], "y": [0.0], "z": [0.5, 0.6],
            "roll": [-10.0, 10.0], "pitch": [0.0], "yaw": [-10.0, 10.0],
        },
        task_max=rng.uniform(1, 3, 6),
        actuator_max=list(rng.uniform(3, 6, 6)),
    )  # fmt: skip


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(2))
def test_cells_match_exhaustive_search_on_six_parameter_hexapods(seed):
    rng = np.random.default_rng(seed + 20)
    for problem in (gough_stewart_6_problem(rng), legs_hexapod_problem(rng)):
        result = cell_culling(problem)
        assert result.method == "cells"
        assert_same_optimum(exhaustive_search(problem), result)


@pytest.mark.slow
def test_cells_match_exhaustive_search_on_a_delta_robot():
    problem = DesignProblem(
        get_model("delta"),
        {
            "base_radius": Axis.from_step("base_radius", 0.1, 0.4, 0.03),
            "platform_radius": Axis.from_step("platform_radius", 0.03, 0.09, 0.03),
            "upper_arm": Axis.from_step("upper_arm", 0.2, 0.45, 0.025),
            "forearm": Axis.from_step("forearm", 0.6, 1.0, 0.04),
        },
        {
            "x": Axis.from_num("x", -0.3, 0.3, 4),
            "y": Axis.from_num("y", -0.3, 0.3, 3),
            "z": Axis.from_num("z", -0.9, -0.6, 3),
        },
        task_max=[50, 50, 50],
        actuator_max=[40, 40, 40],
    )
    assert_same_optimum(exhaustive_search(problem), cell_culling(problem))


@pytest.mark.slow
def test_cells_match_exhaustive_search_on_the_tripod():
    problem = _tripod().problem()
    assert_same_optimum(exhaustive_search(problem), cell_culling(problem))


def test_cells_with_constraints_never_pick_a_disallowed_design():
    problem = random_3rpr_problem(np.random.default_rng(11), constraints=["l1 + l2 + l3 <= 15"])
    reference = exhaustive_search(problem)
    result = cell_culling(problem)
    assert_same_optimum(reference, result)
    assert result.x["l1"] + result.x["l2"] + result.x["l3"] <= 15


def test_cells_prune_almost_everything_on_a_fig5a_grid():
    problem = DesignProblem(
        get_model("planar-3rpr"),
        {
            **{name: Axis.from_step(name, 0.5, 10, 0.5) for name in ("l1", "l2", "l3")},
            "theta0": Axis.from_step("theta0", 0, 178, 2),
        },
        {
            "x": Axis.from_num("x", -5, 5, 11),
            "y": Axis.from_num("y", -5, 5, 11),
            "theta": Axis.from_num("theta", -30, 30, 7),
        },
        task_max=[1, 5, 10],
        rotation=30,
        fixed={"l4": 20},
    )
    reference = optimize(problem, "culling")
    result = cell_culling(problem)
    assert_same_optimum(reference, result)
    # Fewer point evaluations than designs: whole cells pruned without one.
    assert result.nfev < problem.size / 4 < reference.nfev
    assert 0 < result.interval_evaluations < problem.size
    assert result.to_dict()["stats"]["interval_evaluations"] == result.interval_evaluations


def _pruned_cells(problem, threshold):
    """The cells a search against ``threshold`` prunes, with their bounds, and the GII of every design."""
    solver = CellCulling(problem)
    evaluator = PairEvaluator(problem, compiled=True)
    probes = CullingEngine(problem, evaluator, Rounds()).start(RunState())
    solver._search(probes, threshold, required_thresholds(problem), trace=100_000)
    gii = evaluator.global_isotropy(np.arange(problem.size)).gii.reshape(problem.design_space.shape)
    return solver.pruned_cells, gii


def _fig5a_subproblem():
    """A 36,000-design 3-RPR problem."""
    return DesignProblem(
        get_model("planar-3rpr"),
        {
            **{name: Axis.from_step(name, 1, 10, 0.5) for name in ("l1", "l2")},
            "l3": Axis.from_step("l3", 4, 8.5, 0.5),
            "theta0": Axis.from_step("theta0", 0, 171, 9),
        },
        WORKSPACE,
        task_max=[1, 5, 10],
        rotation=30,
        fixed={"l4": 20},
    )


PRUNED_CELL_PROBLEMS = {
    "3-RPR": _fig5a_subproblem,
    "RRR": lambda: DesignProblem(
        get_model("planar-rrr"),
        {
            "l1": Axis.from_num("l1", 6, 10, 30),
            "l2": Axis.from_num("l2", 6, 10, 30),
            "l3": Axis.from_num("l3", 1, 3, 20),
        },
        {"x": [-3.0, 0.0, 3.0], "y": [8.0, 12.0], "theta": [0.0, 45.0, 90.0]},
        task_max=[1, 3, 5],
        actuator_max=[4, 2, 1],
    ),
    "RRR, out of reach": lambda: DesignProblem(
        get_model("planar-rrr"),
        {name: Axis.from_num(name, 0, 10, 16) for name in ("l1", "l2", "l3")},
        {"x": [-5.0, 0.0, 5.0], "y": [5.0, 15.0], "theta": [-90.0, 0.0, 90.0]},
        task_max=[1, 1, 1],
        actuator_max=[1, 1, 1],
    ),
    "Delta, out of reach": lambda: DesignProblem(
        get_model("delta"),
        {
            "base_radius": Axis.from_num("base_radius", 0.1, 0.4, 6),
            "platform_radius": Axis.from_num("platform_radius", 0.03, 0.09, 3),
            "upper_arm": Axis.from_num("upper_arm", 0.1, 0.45, 12),
            "forearm": Axis.from_num("forearm", 0.3, 1.0, 15),
        },
        {"x": [-0.3, 0.0, 0.3], "y": [-0.3, 0.3], "z": [-0.9, -0.6]},
        task_max=[50, 50, 50],
        actuator_max=[40, 40, 40],
    ),
    "RR mass": lambda: rr_mass_problem(np.random.default_rng(0), "down"),
    "tripod": lambda: _tripod().problem(),
    "Puma 6R": lambda: puma_problem(np.random.default_rng(5), per_axis=(10, 6, 6, 10)),
    "Puma 6R, modified DH, torque point": lambda: puma_problem(
        np.random.default_rng(6), per_axis=(8, 5, 5, 8), modified=True, torque_point=[0.0, 0.02, 0.1]
    ),
    "URDF arm": lambda: _urdf_arm().problem(),
    "Gough-Stewart, six parameters": lambda: gough_stewart_6_problem(
        np.random.default_rng(1), per_axis=(6, 6, 5, 5, 3, 3)
    ),
    "UPS hexapod, six parameters": lambda: legs_hexapod_problem(np.random.default_rng(2), per_axis=4),
}


#: The chains compile a kernel family of their own (the serial chain's and the URDF arm's).
SLOW_PRUNED_CELL_PROBLEMS = (
    "Puma 6R",
    "Puma 6R, modified DH, torque point",
    "URDF arm",
    "Gough-Stewart, six parameters",
    "UPS hexapod, six parameters",
)


@pytest.mark.parametrize(
    "name",
    [
        pytest.param(name, marks=pytest.mark.slow) if name in SLOW_PRUNED_CELL_PROBLEMS else name
        for name in PRUNED_CELL_PROBLEMS
    ],
)
@pytest.mark.parametrize("above", [1.0, 1.5])
def test_every_design_of_every_pruned_cell_is_below_its_bound(name, above):
    cells = assert_pruned_cells_hold(PRUNED_CELL_PROBLEMS[name](), above)
    if "out of reach" in name:  # whole cells of designs that miss a pose, each of GII 0
        assert sum(cell[-1] == 0.0 for cell in cells) > 10


def assert_pruned_cells_hold(problem, above):
    """Search ``problem`` against its optimum's GII times ``above`` (the incumbent at the optimum,
    or forced above it); every design of every pruned cell is at most the cell's bound. Returns
    the pruned cells."""
    best = exhaustive_search(problem).fun
    assert best > 0
    cells, gii = _pruned_cells(problem, above * best)
    assert len(cells) > 10
    n = gii.ndim
    for cell in cells:
        lo, hi, bound = cell[:n].astype(int), cell[n : 2 * n].astype(int), cell[-1]
        inside = gii[tuple(slice(a, b + 1) for a, b in zip(lo, hi, strict=True))]
        assert bound < above * best and inside.max() <= bound, (lo, hi, bound, inside.max())
    return cells


# -- method selection ---------------------------------------------------------------------
def test_a_model_without_design_enclosure_falls_back_to_culling_and_says_so():
    from user_models import CompiledPointMass

    problem = DesignProblem(
        CompiledPointMass(), {"k1": np.linspace(0.5, 2, 16), "k2": [1.0, 1.5]},
        {"x": [0.0, 1.0], "y": [0.0, 1.0]}, [1, 1],
    )  # fmt: skip
    assert not has_design_enclosure(problem)
    result = optimize(problem, "cells")
    assert "culling" in result.method and "no design enclosure" in result.method
    assert_same_optimum(exhaustive_search(problem), result)
    assert optimize(problem).method == "culling"  # "auto"


def test_cells_take_the_block_options_but_not_cullings_own():
    problem = random_3rpr_problem(np.random.default_rng(0))
    with pytest.raises(ValueError, match="method 'exhaustive' runs in one process and takes no checkpoint"):
        optimize(problem, "exhaustive", checkpoint="run.json")
    with pytest.raises(ValueError, match="method 'cells' takes no paper"):
        optimize(problem, "cells", paper=True)
    # Blocks (a cluster, a checkpoint, a block size) run cells too (tests/test_cells_blocks.py).
    assert optimize(problem, "auto", block_size=100).method == "cells"  # (no cluster, no checkpoint)
    assert optimize(problem, "auto", block_size=100, checkpoint=None).method == "cells"
    # Culling's options at their defaults ask for nothing: "auto" stays cells, "cells" runs.
    assert optimize(problem, paper=False, checkpoint_interval=2.0).method == "cells"
    assert optimize(problem, "cells", paper=False, compiled=True).method == "cells"
    assert optimize(problem, paper=True).method == "culling (paper)"


STUDY = """
[mechanism]
model = "planar-3rpr"
fixed = {{ l4 = 20 }}
[design]
l1 = {{ min = 1, max = 10, step = 1 }}
l2 = {{ min = 1, max = 10, step = 1 }}
l3 = {{ min = 1, max = 10, step = 1 }}
theta0 = {{ min = 0, max = 170, step = 10 }}
[workspace]
x = {{ min = -5, max = 5, num = 3 }}
y = {{ min = -5, max = 5, num = 3 }}
theta = {{ min = -30, max = 30, num = 3 }}
[task]
max = [1, 5, 10]
rotation = 30
{optimizer}
"""


@pytest.mark.parametrize("written", [None, "cells", "culling"])
def test_the_method_option_overrides_the_study(tmp_path, written, capsys):
    optimizer = f'[optimizer]\nmethod = "{written}"' if written else ""
    path = tmp_path / "study.toml"
    path.write_text(STUDY.format(optimizer=optimizer))
    stats = {}
    for method in (None, "cells", "culling"):
        out = tmp_path / f"{method}.json"
        argv = ["optimize", str(path), "--quiet", "--json", str(out)]
        assert main(argv + (["--method", method] if method else [])) == 0
        stats[method] = json.loads(out.read_text())
    expected = written or "cells"  # "auto" for the 3-RPR
    assert stats[None]["stats"]["method"] == expected
    assert (
        stats["cells"]["stats"]["method"] == "cells" and stats["cells"]["stats"]["interval_evaluations"] > 0
    )
    assert stats["culling"]["stats"]["method"] == "culling"
    assert stats["culling"]["stats"]["interval_evaluations"] == 0
    assert stats["cells"]["best"] == stats["culling"]["best"]
    assert "cell bounds" in capsys.readouterr().out


def test_sweep_takes_the_method_option(tmp_path):
    path, out = tmp_path / "study.toml", tmp_path / "sweep.json"
    path.write_text(STUDY.format(optimizer='[optimizer]\nmethod = "culling"'))
    argv = ["sweep", str(path), "--vary", "task.max[2]=5:10:2", "--quiet", "--json", str(out)]
    assert main([*argv, "--method", "cells"]) == 0
    cells = json.loads(out.read_text())["results"]
    assert main(argv) == 0
    culling = json.loads(out.read_text())["results"]
    assert [r["stats"]["method"] for r in cells] == ["cells", "cells"]
    assert [r["stats"]["method"] for r in culling] == ["culling", "culling"]
    assert [r["params"] for r in cells] == [r["params"] for r in culling]
