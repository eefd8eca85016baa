"""Cell culling for serial chains and URDF arms in joint space (issue 25, item 1): the exact
design enclosures sampled, the same optimum as exhaustive search, and the refusals."""

from pathlib import Path

import numpy as np
import pytest
from test_culling import assert_same_optimum

from isoscale.grids import Axis
from isoscale.models import SerialChain
from isoscale.optimizers import auto_method, cell_culling, exhaustive_search
from isoscale.optimizers.cells import cells_refusal, has_design_enclosure
from isoscale.problem import DesignProblem

# Every test compiles the serial chain's or the URDF arm's kernels and cell search: a kernel
# family of their own.
pytestmark = pytest.mark.slow

HERE = Path(__file__).resolve().parent
EXAMPLES = HERE.parent / "examples"

PUMA = [
    {"type": "R", "d": 0.6718, "alpha": 90},
    {"type": "R", "a": "a2"},
    {"type": "R", "a": "a3", "d": "d3", "alpha": -90},
    {"type": "R", "d": "d4", "alpha": 90},
    {"type": "R", "alpha": -90},
    {"type": "R"},
]

#: Craig's modified DH table of the Puma 560, the same four lengths free.
PUMA_MDH = [
    {"type": "R"},
    {"type": "R", "alpha": -90},
    {"type": "R", "a": "a2", "d": "d3"},
    {"type": "R", "a": "a3", "d": "d4", "alpha": -90},
    {"type": "R", "alpha": 90},
    {"type": "R", "alpha": -90},
]


def _corners(lower, upper):
    n = len(lower)
    return [np.where([(k >> a) & 1 for a in range(n)], upper, lower) for k in range(2**n)]


def _check_enclosure(model, lower, upper, pose, rng, samples=40):
    """The kernel's matrix at the box's corners and random designs lies in the enclosure, and the
    enclosure is attained (to rounding) entrywise at the corners: the range is exact. Returns
    whether the enclosure bounded the box (False: no bound)."""
    kernel, options = model.compiled()
    enclosure = model.design_enclosure()
    lo, hi = np.zeros(model.matrix_shape), np.zeros(model.matrix_shape)
    if not enclosure(lower, upper, pose, options, lo, hi):
        return False
    corners = _corners(lower, upper)
    matrix = np.zeros(model.matrix_shape)
    seen = []
    for design in corners + [lower + rng.uniform(0, 1, len(lower)) * (upper - lower) for _ in range(samples)]:
        assert kernel(design, pose, options, matrix)
        # No rounding allowance: the enclosure is widened for the kernel's own.
        assert np.all(lo <= matrix) and np.all(matrix <= hi), (design, pose, matrix, lo, hi)
        seen.append(matrix.copy())
    corner_values = np.array(seen[: len(corners)])
    scale = 1e-10 * (1.0 + np.abs(corner_values).max())
    assert np.all(corner_values.min(axis=0) <= lo + scale) and np.all(corner_values.max(axis=0) >= hi - scale)
    return True


def _random_dh(rng, joints, lengths, modified):
    """A random DH table of ``joints`` R and P joints, ``lengths`` of its a and d entries free
    (one used twice when there are enough), constant random twists and offsets."""
    table = []
    for _ in range(joints):
        table.append(
            {
                "type": "P" if rng.uniform() < 0.25 else "R",
                "a": float(rng.uniform(-0.5, 0.5)),
                "d": float(rng.uniform(-0.5, 0.5)),
                "alpha": float(rng.choice([0.0, 90.0, -90.0, rng.uniform(-180, 180)])),
                "theta": float(rng.uniform(-30, 30)),
            }
        )
    slots = [(k, e) for k in range(joints) for e in ("a", "d")]
    picked = rng.choice(len(slots), size=min(lengths + 1, len(slots)), replace=False)
    names = [f"l{i}" for i in range(lengths)]
    for i, slot in enumerate(picked):
        k, e = slots[slot]
        table[k][e] = names[min(i, lengths - 1)]  # the last name twice
    return SerialChain(
        table,
        convention="mdh" if modified else "dh",
        tool=list(rng.uniform(-0.2, 0.2, 3)),
        task=list(rng.permutation(["f_x", "f_y", "f_z", "tau_x", "tau_y", "tau_z"])[: rng.integers(2, 7)]),
    )


@pytest.mark.parametrize("modified", [False, True])
def test_the_enclosure_contains_and_attains_the_jacobian_over_random_cells(modified):
    rng = np.random.default_rng(40 + modified)
    for _ in range(60):
        lengths = int(rng.integers(1, 5))
        chain = _random_dh(rng, int(rng.integers(2, 8)), lengths, modified)
        for _ in range(5):
            lower = rng.uniform(-1, 1, lengths)
            upper = lower + rng.uniform(0, 0.5, lengths) * (rng.uniform(size=lengths) < 0.8)
            revolute = np.array([j.type == "R" for j in chain.joints])
            pose = np.where(
                revolute, rng.uniform(-180, 180, revolute.size), rng.uniform(-1, 1, revolute.size)
            )
            assert _check_enclosure(chain, lower, upper, pose, rng)


def test_the_enclosure_of_the_puma_with_a_torque_point_and_velocities():
    rng = np.random.default_rng(42)
    for options in (
        {"torque_point": [0.0, 0.05, 0.2]},
        {"relation": "velocity", "task": ["v_z", "w_x", "v_x"]},
        {"task": "position"},
    ):
        chain = SerialChain(PUMA, tool=[0, 0, 0.1], **options)
        for _ in range(50):
            lower = rng.uniform([0.3, 0.0, 0.05, 0.3], [0.7, 0.1, 0.25, 0.7])
            upper = lower + rng.uniform(0, 0.2, 4)
            assert _check_enclosure(chain, lower, upper, rng.uniform(-180, 180, 6), rng)


def test_angle_parameters_are_single_valued_in_cells():
    rng = np.random.default_rng(43)
    joints = [dict(j) for j in PUMA]
    joints[1]["theta"], joints[3]["alpha"] = "offset", "twist"
    chain = SerialChain(joints, tool=[0, 0, 0.1])
    assert chain.single_valued_in_cells == ("offset", "twist")
    names = chain.design_names
    for _ in range(40):
        lower = rng.uniform(0.1, 0.6, len(names))
        lower[names.index("offset")], lower[names.index("twist")] = rng.uniform(-180, 180, 2)
        upper = lower + rng.uniform(0, 0.2, len(names))
        for name in ("offset", "twist"):
            upper[names.index(name)] = lower[names.index(name)]
        assert _check_enclosure(chain, lower, upper, rng.uniform(-180, 180, 6), rng)
        upper[names.index("twist")] += 1.0  # two twists in one box: no bound
        lo, hi = np.zeros(chain.matrix_shape), np.zeros(chain.matrix_shape)
        kernel, options = chain.compiled()
        assert not chain.design_enclosure()(lower, upper, rng.uniform(-180, 180, 6), options, lo, hi)


def test_a_pose_beyond_the_joint_limits_has_no_bound():
    joints = [dict(j) for j in PUMA]
    joints[1]["qlim"] = [0, 90]
    chain = SerialChain(joints)
    kernel, options = chain.compiled()
    lo, hi = np.zeros((6, 6)), np.zeros((6, 6))
    lower, upper = np.array([0.3, 0.0, 0.1, 0.3]), np.array([0.4, 0.1, 0.2, 0.4])
    enclosure = chain.design_enclosure()
    assert enclosure(lower, upper, np.array([0, 45.0, 0, 0, 0, 0]), options, lo, hi)
    assert not enclosure(lower, upper, np.array([0, 120.0, 0, 0, 0, 0]), options, lo, hi)


def test_task_space_chains_have_no_design_enclosure_and_run_as_culling():
    chain = SerialChain(PUMA, tool=[0, 0, 0.1], poses="task", task="position", seed=[0, 45, -180, 0, 45, 0])
    assert chain.design_enclosure() is None
    problem = DesignProblem(
        chain,
        {"a2": [0.4, 0.45], "a3": [0.02], "d3": [0.15], "d4": [0.4, 0.45]},
        {"x": [0.5, 0.55], "y": [0.1], "z": [0.6]},
        [50, 50, 50],
    )
    assert not has_design_enclosure(problem)
    result = cell_culling(problem)
    assert result.method.startswith("culling")
    assert (
        cells_refusal(problem) == "model 'serial-chain' has no design enclosure for cells at task-space poses"
    )
    assert_same_optimum(exhaustive_search(problem), result)


# -- exactness ------------------------------------------------------------------------------
def planar_rrr_problem(rng, free_actuators=False, constraints=()):
    """A planar RRR chain (DH, task 'planar') with its three link lengths free."""
    chain = SerialChain([{"type": "R", "a": f"l{k}"} for k in (1, 2, 3)], task="planar")
    space = {
        f"l{k}": Axis.from_num(f"l{k}", low, low + rng.uniform(0.5, 2), int(rng.integers(6, 14)))
        for k, low in zip((1, 2, 3), rng.uniform(0.3, 1.5, 3), strict=True)
    }
    actuators = list(rng.uniform(0.5, 3, 3))
    if free_actuators:
        space["tau2"] = Axis.from_num("tau2", 0.5, 2.0, 3)
        actuators[1] = "tau2"
    workspace = {
        "q1": [0.0],
        "q2": Axis.from_num("q2", 20, 140, int(rng.integers(2, 5))),
        "q3": Axis.from_num("q3", -120, 120, int(rng.integers(2, 5))),
    }
    return DesignProblem(
        chain,
        space,
        workspace,
        task_max=list(rng.uniform(0.5, 5, 3)),
        rotation=float(rng.uniform(-90, 90)),
        actuator_max=actuators,
        constraints=constraints,
    )


def puma_problem(rng, per_axis=(5, 4, 4, 5), free_actuators=False, constraints=(), modified=False, **options):
    """The Puma 560's DH table with a2, a3, d3, d4 free on a small grid, joint-space poses."""
    chain = SerialChain(
        PUMA_MDH if modified else PUMA, tool=[0, 0, 0.1], convention="mdh" if modified else "dh", **options
    )
    ranges = {"a2": (0.3, 0.7), "a3": (0.0, 0.1), "d3": (0.05, 0.25), "d4": (0.3, 0.7)}
    space = {
        name: Axis.from_num(name, low, high, count)
        for (name, (low, high)), count in zip(ranges.items(), per_axis, strict=True)
    }
    actuators = [150, 150, 100, 20, 20, 20]
    if free_actuators:
        space["tau3"] = Axis.from_num("tau3", 60, 140, 3)
        actuators[2] = "tau3"
    seed = rng.uniform(-20, 20, 6) + np.array([0, 45, 0 if modified else -180, 0, 60, 0])
    workspace = {f"q{k + 1}": sorted({float(v) for v in seed[k] + rng.uniform(-25, 25, 2)}) for k in range(6)}
    workspace["q1"], workspace["q6"] = [0.0], [0.0]
    rows = len(chain.task_rows.rows)
    return DesignProblem(
        chain,
        space,
        workspace,
        task_max=list(rng.uniform(20, 60, 3)) + list(rng.uniform(2, 8, rows - 3)),
        rotation=np.eye(3) if rows in (3, 6) else None,
        actuator_max=actuators,
        constraints=constraints,
    )


def _same_as_exhaustive(problem):
    result = cell_culling(problem)
    assert result.method == "cells" and result.to_dict()["stats"]["method"] == "cells"
    assert result.interval_evaluations > 0
    assert_same_optimum(exhaustive_search(problem), result)
    return result


@pytest.mark.parametrize("seed", range(4))
def test_cells_match_exhaustive_search_on_random_planar_chains(seed):
    rng = np.random.default_rng(seed)
    constraints = ["l1 + l2 + l3 <= 3.5"] if seed == 3 else ()
    result = _same_as_exhaustive(
        planar_rrr_problem(rng, free_actuators=seed % 2 == 1, constraints=constraints)
    )
    if constraints:
        assert result.x["l1"] + result.x["l2"] + result.x["l3"] <= 3.5


@pytest.mark.parametrize(
    "seed, options",
    [
        (0, {}),
        (1, {"free_actuators": True}),
        (2, {"constraints": ["a2 + d4 <= 1.0"]}),
        (3, {"modified": True, "task": "position"}),
        (4, {"relation": "velocity", "task": ["v_x", "v_z", "w_y", "v_y"]}),
    ],
)
def test_cells_match_exhaustive_search_on_a_puma_like_arm(seed, options):
    _same_as_exhaustive(puma_problem(np.random.default_rng(seed), **options))


def test_cells_match_exhaustive_search_with_an_angle_parameter():
    rng = np.random.default_rng(7)
    joints = [dict(j) for j in PUMA]
    joints[3]["alpha"] = "twist"
    chain = SerialChain(joints, tool=[0, 0, 0.1])
    problem = DesignProblem(
        chain,
        {
            "a2": Axis.from_num("a2", 0.3, 0.7, 16),
            "d4": Axis.from_num("d4", 0.3, 0.7, 16),
            "twist": Axis.from_num("twist", 60, 120, 3),
        },
        {
            "q1": [0.0],
            "q2": [30.0, 60.0],
            "q3": [-190.0, -150.0],
            "q4": [0.0],
            "q5": [40.0, 80.0],
            "q6": [0.0],
        },
        task_max=list(rng.uniform(20, 60, 3)) + list(rng.uniform(2, 8, 3)),
        actuator_max=[150, 150, 100, 20, 20, 20],
        fixed={"a3": 0.02, "d3": 0.15},
    )
    _same_as_exhaustive(problem)


# -- URDF arms ------------------------------------------------------------------------------
def _urdf_arm():
    pytest.importorskip("yourdfpy")
    from isoscale import load_study

    return load_study(EXAMPLES / "urdf-arm.toml")


def test_the_urdf_enclosure_contains_and_attains_the_jacobian_over_random_cells():
    pytest.importorskip("yourdfpy")
    from isoscale.models import UrdfChain

    rng = np.random.default_rng(44)
    arm = UrdfChain(
        EXAMPLES / "arm.urdf", "base_link", "flange",
        origins={"elbow": ["side", -0.05, "upper"], "wrist_roll": [0, "side", "forearm"]}, tool=[0, 0, 0.1],
    )  # fmt: skip
    pr2 = UrdfChain(
        HERE / "data" / "pr2_right_arm.urdf", "torso_lift_link", "r_gripper_l_finger_tip_link",
        origins={"r_elbow_flex_joint": ["upper", 0.0, 0.0], "r_gripper_l_finger_tip_joint": ["tip", 0.0, 0.0]},
    )  # fmt: skip
    for chain in (arm, pr2):
        lower_q, upper_q = np.array(chain.joint_limits()).T
        lower_q, upper_q = np.maximum(lower_q, -180.0), np.minimum(upper_q, 180.0)
        bounded = 0
        for _ in range(80):
            lower = rng.uniform(0.05, 0.6, len(chain.design_names))
            upper = lower + rng.uniform(0, 0.3, len(lower)) * (rng.uniform(size=len(lower)) < 0.8)
            pose = rng.uniform(lower_q + 0.05 * (upper_q - lower_q), upper_q - 0.05 * (upper_q - lower_q))
            bounded += _check_enclosure(chain, lower, upper, pose, rng)
        assert bounded == 80


@pytest.mark.parametrize("free_actuators", [False, True])
def test_cells_match_exhaustive_search_on_the_urdf_arm(free_actuators):
    problem = _urdf_arm().problem()
    space = {
        "upper": Axis.from_num("upper", 0.2, 0.8, 31),
        "forearm": Axis.from_num("forearm", 0.2, 1.2, 26),
    }
    actuators = [150, 150, 100, 20, 20, 20]
    if free_actuators:
        space["tau_elbow"] = Axis.from_num("tau_elbow", 60, 140, 3)
        actuators[2] = "tau_elbow"
    problem = DesignProblem(
        problem.model, space, problem.workspace, [50, 50, 50, 5, 5, 5], actuator_max=actuators,
        constraints=["upper + forearm <= 1.5"] if free_actuators else (),
    )  # fmt: skip
    _same_as_exhaustive(problem)


def test_auto_runs_cells_for_joint_space_chains_from_a_million_designs():
    rng = np.random.default_rng(0)
    small, large = puma_problem(rng), puma_problem(rng, per_axis=(32, 32, 32, 32))
    assert (small.size, large.size) == (400, 1_048_576)
    assert auto_method(small) == ("culling", "Culling is as fast for this model below 1,000,000 designs")
    assert auto_method(large)[0] == "cells"
    chain = SerialChain(PUMA, tool=[0, 0, 0.1], poses="task", task="position", seed=[0, 45, -180, 0, 45, 0])
    task_space = DesignProblem(
        chain,
        {"a2": np.linspace(0.3, 0.7, 1001), "a3": [0.02], "d3": [0.15], "d4": np.linspace(0.3, 0.7, 1001)},
        {"x": [0.5], "y": [0.1], "z": [0.6]},
        [1, 1, 1],
    )
    assert auto_method(task_space) == ("culling", "the model has no design enclosure")
