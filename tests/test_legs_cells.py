"""Cell culling on the legs model: its design enclosure sampled (every leg kind and branch, polar and
cartesian points, symmetry, every task), the same optimum as exhaustive search, pruned cells re-checked."""

import copy
import tomllib
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
from test_cells import assert_pruned_cells_hold
from test_culling import assert_same_optimum

from isoscale import DesignProblem
from isoscale.models import Legs
from isoscale.optimizers import auto_method, cell_culling, exhaustive_search
from isoscale.studies import parse_study

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
NAMES = ("3rrr", "rotary-hexapod", "linear-delta", "hexaglide")


def _study(name, coarse=None):
    """An example study; ``coarse``: (values per design axis, values per pose axis)."""
    path = EXAMPLES / f"{name}.toml"
    data = tomllib.loads(path.read_text())
    if coarse is not None:
        data = copy.deepcopy(data)
        per_axis, per_pose = coarse
        for key, axis in data["design"].items():
            if isinstance(axis, dict):
                data["design"][key] = {"min": axis["min"], "max": axis["max"], "num": per_axis}
        for key, axis in data["workspace"].items():
            data["workspace"][key] = {"min": axis["min"], "max": axis["max"], "num": per_pose}
    return parse_study(data, str(path), folder=EXAMPLES)


# -- the enclosure sampled ----------------------------------------------------------------
def _check(model, lower, upper, pose, samples, rng, statuses):
    """Every sampled design of the box (its corners, then random points) inside the enclosure,
    and none with a matrix where it says -1 (no design of the box has one at the pose).

    The enclosure holds for the exact function; the kernel's rounding is allowed for (1e-9 of
    the entries: the cells' margin is 1e-10 of the GII, the kernel's errors near 1e-13 where a
    bounded cell keeps clear of singularities)."""
    kernel, options = model.compiled()
    enclosure = model.design_enclosure()
    lo, hi = np.zeros(model.matrix_shape), np.zeros(model.matrix_shape)
    status = int(enclosure(lower, upper, pose, options, lo, hi))
    assert status in (-1, 0, 1)
    statuses[status] += 1
    if status == 0:
        return
    assert status < 0 or (np.all(np.isfinite(lo)) and np.all(lo <= hi)), (lo, hi)
    n = len(lower)
    corners = [np.where([(k >> a) & 1 for a in range(n)], upper, lower) for k in range(2**n)]
    points = corners + [lower + rng.uniform(0, 1, n) * (upper - lower) for _ in range(samples)]
    matrix = np.zeros(model.matrix_shape)
    reached = 0
    for design in points:
        if not kernel(design, pose, options, matrix):
            continue
        assert status == 1, (
            "a design reaches the pose of a box said out of reach",
            lower,
            upper,
            pose,
            design,
        )
        reached += 1
        rounding = 1e-9 * np.maximum(np.abs(matrix), 1.0)
        outside = (matrix < lo - rounding) | (matrix > hi + rounding)
        assert not outside.any(), (design, pose, np.argwhere(outside), matrix, lo, hi)
    statuses["reached"] += reached > 0


def _sample(model, ranges, poses, count, rng, samples=20, widths=0.3):
    """Statuses of ``count`` random cells (up to ``widths`` of each range, some of one value) at
    random poses (uniform in the ``poses`` box), each :func:`_check`-ed."""
    lows, highs = np.array([r[0] for r in ranges]), np.array([r[1] for r in ranges])
    pose_lo, pose_hi = np.array([p[0] for p in poses]), np.array([p[1] for p in poses])
    statuses = Counter()
    for _ in range(count):
        lower = rng.uniform(lows, highs)
        upper = np.minimum(
            lower + rng.uniform(0, widths, len(lows)) * (highs - lows) * rng.choice([0, 0.1, 1]), highs
        )
        _check(model, lower, upper, rng.uniform(pose_lo, pose_hi), samples, rng, statuses)
    return statuses


@pytest.mark.parametrize("name", NAMES)
def test_the_enclosure_holds_on_the_examples(name):
    rng = np.random.default_rng(NAMES.index(name))
    study = _study(name)
    problem = study.problem()
    model = study.model
    axes = {axis.name: np.asarray(axis.values) for axis in problem.design_space.axes}
    ranges = [(axes[n].min(), axes[n].max()) for n in model.design_names]
    poses = [(axis.values[0], axis.values[-1]) for axis in problem.workspace.axes]
    statuses = _sample(model, ranges, poses, 600, rng)
    assert statuses[1] > 150 and statuses[-1] > 20 and statuses["reached"] > 100, statuses


RRR = {"actuator": "R", "crank": "c", "rod": "L"}
SPATIAL_WORKSPACE = [(-0.05, 0.05), (-0.05, 0.05), (0.5, 0.7), (-10, 10), (-10, 10), (-10, 10)]

#: Hand-made legs: (model, design ranges in the order of its design names, pose ranges).
TABLES = {
    # Planar 3-RRR on every branch, the base's angle a design parameter (its radius moves).
    **{
        f"3-RRR {branch}": (
            Legs(
                legs=[
                    dict(
                        RRR,
                        base={"radius": "rb", "angle": "ab"},
                        platform={"radius": "rp", "angle": "ab + 40"},
                        branch=branch,
                    )
                ],
                task="planar",
                symmetry=3,
            ),
            [(0.8, 1.3), (-100, -80), (0.2, 0.4), (0.3, 0.7), (0.4, 0.9)],
            [(-0.1, 0.1), (-0.1, 0.1), (-20, 20)],
        )
        for branch in ("out", "in", "+", "-")
    },
    # A 3-PRR: sliders along a tilted rail, the rail's start a design parameter.
    **{
        f"3-PRR {branch}": (
            Legs(
                legs=[
                    {
                        "base": ["rb", -0.3],
                        "platform": {"radius": "rp", "angle": 0},
                        "actuator": "P",
                        "direction": [0.2, 1],
                        "rod": "L",
                        "stroke": ["smin", 1.0],
                        "branch": branch,
                    }
                ],
                task="planar",
                symmetry=3,
            ),
            [(0.6, 1.0), (0.1, 0.3), (0.5, 1.2), (-1.5, -0.2)],
            [(-0.1, 0.1), (-0.1, 0.1), (-20, 20)],
        )
        for branch in ("+", "-")
    },
    # A 6-RUS: pairs of cranks (cartesian bases, polar platform points), out and in.
    "6-RUS out-in": (
        Legs(
            legs=[
                {
                    "base": ["rb", "-g", 0],
                    "platform": {"radius": "rp", "angle": "s / 2 - 60", "z": 0},
                    **RRR,
                    "axis": [0, 1, 0],
                    "branch": "out",
                },
                {
                    "base": ["rb", "g", 0],
                    "platform": {"radius": "rp", "angle": "60 - s / 2", "z": 0},
                    **RRR,
                    "axis": [0, 1, 0],
                    "branch": "in",
                },
            ],
            symmetry=3,
        ),
        [(0.4, 0.7), (0.05, 0.15), (0.2, 0.4), (0.0, 90.0), (0.15, 0.3), (0.5, 0.9)],
        SPATIAL_WORKSPACE,
    ),
    # Six copies of one crank leg about a tilted axis and a given zero, branches "+" and "-".
    **{
        f"6-RUS {branch} x 6": (
            Legs(
                legs=[
                    {
                        "base": {"radius": "rb", "angle": 0, "z": "zb"},
                        "platform": {"radius": "rp", "angle": 20, "z": 0},
                        **RRR,
                        "axis": [0.2, 1, 0.1],
                        "zero": [1, 0, 0],
                        "branch": branch,
                    }
                ],
                symmetry=6,
            ),
            [(0.4, 0.7), (-0.1, 0.1), (0.2, 0.4), (0.15, 0.3), (0.5, 0.9)],
            SPATIAL_WORKSPACE,
        )
        for branch in ("+", "-")
    },
    # A 6-PUS on a tilted rail, its stroke's end a design parameter; a 6-UPS with rod limits.
    "6-PUS": (
        Legs(
            legs=[
                {
                    "base": ["rb", -0.1, 0],
                    "platform": {"radius": "rp", "angle": -40, "z": 0},
                    "actuator": "P",
                    "direction": [0.3, 0, 1],
                    "rod": "L",
                    "stroke": [-0.5, "smax"],
                    "branch": "+",
                },
                {
                    "base": ["rb", 0.1, 0],
                    "platform": {"radius": "rp", "angle": 40, "z": 0},
                    "actuator": "P",
                    "direction": [0.3, 0, 1],
                    "rod": "L",
                    "stroke": [-0.5, "smax"],
                    "branch": "-",
                },
            ],
            symmetry=3,
        ),
        [(0.3, 0.6), (0.1, 0.3), (0.4, 0.9), (0.4, 1.4)],
        SPATIAL_WORKSPACE,
    ),
    "6-UPS": (
        Legs(
            legs=[
                {
                    "base": {"radius": "rb", "angle": "-a"},
                    "platform": {"radius": "rp", "angle": "a - 60"},
                    "actuator": "rod",
                    "rod_min": "lmin",
                    "rod_max": "lmax",
                },
                {
                    "base": {"radius": "rb", "angle": "a"},
                    "platform": {"radius": "rp", "angle": "60 - a"},
                    "actuator": "rod",
                    "rod_min": "lmin",
                    "rod_max": "lmax",
                },
            ],
            symmetry=3,
        ),
        [(0.3, 0.6), (0.0, 30.0), (0.1, 0.3), (0.3, 0.6), (0.6, 0.9)],
        SPATIAL_WORKSPACE,
    ),
    # A linear Delta with tilted rails (position task).
    "3-PUU": (
        Legs(
            legs=[
                {
                    "base": {"radius": "rb", "angle": -90, "z": 0},
                    "platform": {"radius": 0.04, "angle": -90, "z": 0},
                    "actuator": "P",
                    "direction": [0, -0.2, 1],
                    "rod": "L",
                    "stroke": [0, 0.8],
                }
            ],
            task="position",
            symmetry=3,
        ),
        [(0.12, 0.3), (0.1, 0.5)],
        [(-0.1, 0.1), (-0.1, 0.1), (0.0, 0.3)],
    ),
    # A list task of four rows: a crank, a slider, a rod and a crank.
    "list": (
        Legs(
            legs=[
                {"base": ["rb", 0, 0], "platform": ["rp", 0, 0], **RRR, "axis": [0, 1, 0], "branch": "out"},
                {
                    "base": [0, "rb", 0],
                    "platform": [0, "rp", 0],
                    "actuator": "P",
                    "direction": [0, 0, 1],
                    "rod": "L",
                    "branch": "-",
                },
                {"base": ["-rb", 0, 0], "platform": ["-rp", 0, 0], "actuator": "rod", "rod_max": "lmax"},
                {"base": [0, "-rb", 0], "platform": [0, "-rp", 0], **RRR, "axis": [1, 0, 0], "branch": "-"},
            ],
            task=["f_x", "f_y", "f_z", "tau_z"],
        ),
        [(0.4, 0.7), (0.1, 0.3), (0.15, 0.3), (0.5, 0.9), (0.5, 0.9)],
        [(-0.05, 0.05), (-0.05, 0.05), (0.5, 0.7), (-10, 10)],
    ),
}


@pytest.mark.parametrize("name", list(TABLES))
def test_the_enclosure_holds_on_hand_made_legs(name):
    rng = np.random.default_rng(len(name))
    model, ranges, poses = TABLES[name]
    assert len(ranges) == len(model.design_names)
    statuses = _sample(model, ranges, poses, 400, rng)
    assert statuses[1] > 80 and statuses["reached"] > 80, statuses
    assert statuses[-1] > 10, statuses


@pytest.mark.parametrize("name, most", [("3rrr", 4.0), ("hexaglide", 2.5)])
def test_the_enclosure_is_near_the_sampled_range_on_small_cells(name, most):
    # Cells two grid steps wide: the bounds' width over the sampled range of each entry (a
    # crank's row about 3 times it, a slider's about 1.5 times; plain interval arithmetic on the
    # kernel's formulas is far wider).
    rng = np.random.default_rng(5)
    study = _study(name)
    problem, model = study.problem(), study.model
    kernel, options = model.compiled()
    enclosure = model.design_enclosure()
    axes = {axis.name: np.asarray(axis.values) for axis in problem.design_space.axes}
    ratios = []
    while len(ratios) < 40:
        start = {n: int(rng.integers(0, max(len(v) - 2, 1))) for n, v in axes.items()}
        lower = np.array([axes[n][start[n]] for n in model.design_names])
        upper = np.array([axes[n][min(start[n] + 2, len(axes[n]) - 1)] for n in model.design_names])
        pose = problem.poses[rng.integers(0, len(problem.poses))]
        lo, hi = np.zeros(model.matrix_shape), np.zeros(model.matrix_shape)
        if enclosure(lower, upper, pose, options, lo, hi) != 1:
            continue
        matrix, samples = np.zeros(model.matrix_shape), []
        for _ in range(200):
            if kernel(lower + rng.uniform(0, 1, len(lower)) * (upper - lower), pose, options, matrix):
                samples.append(matrix.copy())
        if len(samples) == 200:
            spread = np.ptp(np.array(samples), axis=0)
            ratios.append(np.median((hi - lo)[spread > 0] / spread[spread > 0]))
    assert np.median(ratios) < most, np.median(ratios)


# -- exactness ------------------------------------------------------------------------------
#: (values per design axis, per pose axis) of coarse versions of the examples.
COARSE = {"3rrr": (7, 3), "rotary-hexapod": (4, 2), "linear-delta": (12, 3), "hexaglide": (5, 2)}


@pytest.mark.parametrize("name", NAMES)
def test_cells_match_exhaustive_search_on_coarse_examples(name):
    problem = _study(name, COARSE[name]).problem()
    result = cell_culling(problem)
    assert result.method == "cells"
    reference = exhaustive_search(problem)
    assert reference.fun > 0
    assert_same_optimum(reference, result)


def test_auto_runs_culling_on_the_legs_model():
    # benchmarks/bench_legs_cells.py: cells are slower than Culling on three of the four
    # examples, shipped and at 10^6 designs, so the model does not prefer them.
    problem = _study("hexaglide").problem()
    assert not problem.model.prefers_cells
    assert auto_method(problem)[0] == "culling"


def random_legs_problem(name, rng, free_actuators=False):
    """A hand-made legs model (:data:`TABLES`) on random sub-ranges of its design ranges and a
    random workspace in its pose ranges, random task and actuator maxima (and free actuator
    sizes: the second and last actuators' maxima design parameters)."""
    model, ranges, poses = TABLES[name]
    per_axis = (2, 6) if len(ranges) > 2 else (6, 20)
    space = {}
    for parameter, (low, high) in zip(model.design_names, ranges, strict=True):
        a, b = np.sort(rng.uniform(low, high, 2))
        space[parameter] = np.linspace(a, b, int(rng.integers(*per_axis)))
    workspace = {  # the middle half of the pose ranges, 1 or 2 values each
        coordinate.name: np.linspace(
            0.75 * low + 0.25 * high, 0.25 * low + 0.75 * high, int(rng.integers(1, 3))
        )
        for coordinate, (low, high) in zip(model.pose_coordinates, poses, strict=True)
    }
    actuators = list(rng.uniform(0.5, 2.0, len(model.actuator_coordinates)))
    if free_actuators:
        space["f_a"] = np.linspace(0.5, 1.5, 3)
        space["f_b"] = np.linspace(0.3, 1.2, 2)
        actuators[1], actuators[-1] = "f_a", "f_b"
    return DesignProblem(
        model,
        space,
        workspace,
        task_max=rng.uniform(0.5, 2.0, len(model.task_coordinates)),
        rotation=float(rng.uniform(0, 90)) if len(model.task_coordinates) <= 3 else None,
        actuator_max=actuators,
    )


@pytest.mark.parametrize("name", list(TABLES))
@pytest.mark.parametrize("free_actuators", [False, True])
def test_cells_match_exhaustive_search_on_random_legs_problems(name, free_actuators):
    rng = np.random.default_rng([len(name), free_actuators])
    found = 0
    for _ in range(3):
        problem = random_legs_problem(name, rng, free_actuators)
        result = cell_culling(problem)
        assert result.method == "cells"
        reference = exhaustive_search(problem)
        assert_same_optimum(reference, result)
        found += reference.fun > 0
    assert found > 0


# -- pruned cells re-checked ------------------------------------------------------------------
PRUNED_CELL_PROBLEMS = {
    "3-RRR (cranks)": lambda: _study("3rrr", (9, 3)).problem(),
    "Hexaglide (sliders)": lambda: _study("hexaglide", (6, 2)).problem(),
}


@pytest.mark.parametrize("name", list(PRUNED_CELL_PROBLEMS))
@pytest.mark.parametrize("above", [1.0, 1.5])
def test_every_design_of_every_pruned_cell_is_below_its_bound(name, above):
    cells = assert_pruned_cells_hold(PRUNED_CELL_PROBLEMS[name](), above)
    # Whole cells of designs that miss a pose (status -1), each of GII 0.
    assert sum(cell[-1] == 0.0 for cell in cells) > 10
