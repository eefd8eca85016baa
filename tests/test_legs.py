"""The legs model: rows against finite differences of the closures, the other parallel models as
special cases, closed forms by hand, exactness of Culling, and bad legs."""

import copy
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest
from rotations import rotation_about

from isoscale import DesignProblem, local_isotropy
from isoscale.cli.main import main
from isoscale.models import Delta, GoughStewart, Legs, Planar3RPR, UpsLegs
from isoscale.optimizers import cell_culling, cull, exhaustive_search
from isoscale.studies import StudyError, parse_study
from isoscale.testing import check_model

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

# A planar 3-RRR, 3-PRR and 3-RPR, a 6-RUS and a 6-PUS, all numbers (the finite-difference cases).
RRR = {"base": {"radius": 1.0, "angle": -90}, "platform": {"radius": 0.3, "angle": -50}, "actuator": "R"}
PLANAR = {
    "3-RRR": [dict(RRR, crank=0.5, rod=0.6, branch=b) for b in ("out", "in", "+")],
    "3-RRR-": [dict(RRR, crank=0.5, rod=0.6, branch="-")],
    "3-PRR": [
        {
            "base": {"radius": 1.0, "angle": -90},
            "platform": {"radius": 0.3, "angle": -50},
            "actuator": "P",
            "direction": [1, 0.3],
            "rod": 0.9,
            "branch": b,
        }
        for b in ("+", "-", "+")
    ],
    "3-RPR": [dict(RRR, actuator="rod")],
}
PAIR = [
    {"base": [1.0, -0.2, 0], "platform": {"radius": 0.5, "angle": -45}},
    {"base": [1.0, 0.2, 0], "platform": {"radius": 0.5, "angle": 45}},
]
SPATIAL = {
    "6-RUS": [
        dict(p, actuator="R", axis=[0, 2, 0], crank=0.3, rod=0.8, branch=b)
        for p, b in zip(PAIR, ("out", "in"), strict=True)
    ],
    "6-RUS+-": [
        dict(p, actuator="R", axis=[0, 1, 0], crank=0.3, rod=0.8, branch=b)
        for p, b in zip(PAIR, ("+", "-"), strict=True)
    ],
    "6-PUS": [
        dict(p, actuator="P", direction=[0, 0, 1], rod=0.9, branch=b)
        for p, b in zip(PAIR, ("+", "-"), strict=True)
    ],
    "6-UPS": [dict(p, actuator="rod") for p in PAIR],
}


def _planar(name):
    legs = PLANAR[name]
    return Legs(legs=legs * (3 // len(legs)), task="planar", symmetry=3 if len(legs) == 1 else 1)


def _spatial(name):
    return Legs(legs=SPATIAL[name], task="spatial", symmetry=3)


def _rpy(matrix):
    """roll, pitch, yaw (deg) of ``Rz(yaw) Ry(pitch) Rx(roll)``."""
    return np.rad2deg(
        [
            math.atan2(matrix[2, 1], matrix[2, 2]),
            -math.asin(matrix[2, 0]),
            math.atan2(matrix[1, 0], matrix[0, 0]),
        ]
    )


def _rpy_matrix(roll, pitch, yaw):
    r, p, y = np.deg2rad([roll, pitch, yaw])
    return rotation_about([0, 0, 1], y) @ rotation_about([0, 1, 0], p) @ rotation_about([1, 0, 0], r)


def _coordinates(model, pose6, start):
    """Each leg's actuator coordinate (crank angle in radians, slider coordinate, rod length) at a
    full pose, by Newton's method on the closure from ``start`` (independent of the model's)."""
    t, rotation = np.asarray(pose6[:3]), _rpy_matrix(*pose6[3:])
    values = []
    i = 0
    for copy_ in range(model.symmetry):
        turn = rotation_about([0, 0, 1], 2 * math.pi * copy_ / model.symmetry)
        for table, zero in zip(model.tables, model._bases, strict=True):
            b = turn @ table.base.value(np.zeros(0), ())
            p = t + rotation @ (turn @ table.platform.value(np.zeros(0), ()))
            q = start[i]
            if table.actuator == "rod":
                q = np.linalg.norm(p - b)
            else:
                vector, rod = turn @ table.vector, table.rod.offset
                if table.actuator == "R":
                    zero_, side = turn @ zero, np.cross(turn @ table.vector, turn @ zero)
                    crank = table.crank.offset
                    for _ in range(60):
                        e = crank * (math.cos(q) * zero_ + math.sin(q) * side)
                        de = crank * (-math.sin(q) * zero_ + math.cos(q) * side)
                        d = p - b - e
                        q -= (d @ d - rod**2) / (-2 * d @ de)
                else:
                    for _ in range(60):
                        d = p - b - q * vector
                        q -= (d @ d - rod**2) / (-2 * d @ vector)
            values.append(q)
            i += 1
    return np.array(values)


def _starts(model, pose):
    """The model's actuator coordinates at ``pose``, cranks in radians about the kernel's basis."""
    legs = model.closures(np.zeros(0), pose)
    starts = []
    i = 0
    for copy_ in range(model.symmetry):
        turn = rotation_about([0, 0, 1], 2 * math.pi * copy_ / model.symmetry)
        for table, zero in zip(model.tables, model._bases, strict=True):
            offset = legs["ends"][i] - legs["base"][i]
            if table.actuator == "R":
                zero_, side = turn @ zero, np.cross(turn @ table.vector, turn @ zero)
                starts.append(math.atan2(offset @ side, offset @ zero_))
            else:
                starts.append(legs["coordinate"][i])
            i += 1
    return np.array(starts)


def _finite_difference_rows(model, pose, step=1e-6):
    """d q_i / d twist_k, the twist ``[v; w]`` at the platform origin (w in the base frame)."""
    full = model.full_poses(np.asarray(pose, dtype=float))
    start = _starts(model, pose)
    rotation = _rpy_matrix(*full[3:])
    columns = []
    for k in range(6):
        moved = []
        for sign in (1.0, -1.0):
            shifted = full.copy()
            if k < 3:
                shifted[k] += sign * step
            else:
                axis = np.eye(3)[k - 3]
                shifted[3:] = _rpy(rotation_about(axis, sign * step) @ rotation)
            moved.append(_coordinates(model, shifted, start))
        columns.append((moved[0] - moved[1]) / (2 * step))
    return np.stack(columns, axis=-1)[:, list(model.task.rows)]


def _poses(rng, count, planar):
    if planar:
        return np.column_stack([rng.uniform(-0.08, 0.08, (count, 2)), rng.uniform(-10, 10, count)])
    return np.column_stack(
        [rng.uniform(-0.05, 0.05, (count, 2)), rng.uniform(0.55, 0.65, count), rng.uniform(-6, 6, (count, 3))]
    )


@pytest.mark.parametrize(
    "model", [*(_planar(n) for n in PLANAR), *(_spatial(n) for n in SPATIAL)], ids=[*PLANAR, *SPATIAL]
)
def test_rows_equal_finite_differences_of_the_closures(model):
    rng = np.random.default_rng(3)
    poses = _poses(rng, 6, model.planar)
    matrix, valid = model.design_matrix(np.zeros(0), poses)
    assert valid.all()
    for pose, rows in zip(poses, matrix, strict=True):
        numeric = _finite_difference_rows(model, pose)
        np.testing.assert_allclose(rows, numeric, rtol=1e-6, atol=1e-6 * np.abs(rows).max())


def test_the_branches_are_the_closures_they_name():
    pose = np.array([0.02, -0.01, 5.0])
    out, inward, plus, minus = (
        Legs(legs=[dict(RRR, crank=0.5, rod=0.6, branch=b)], task="planar", symmetry=3)
        for b in ("out", "in", "+", "-")
    )
    far = [np.linalg.norm(m.closures(np.zeros(0), pose)["ends"][:, :2], axis=-1) for m in (out, inward)]
    assert np.all(far[0] > far[1])
    drives = [m.closures(np.zeros(0), pose)["drive"] for m in (plus, minus)]
    assert np.all(drives[0] > 0) and np.all(drives[1] < 0)
    plus_slider, minus_slider = (
        Legs(legs=[dict(PLANAR["3-PRR"][0], branch=b)], task="planar", symmetry=3) for b in ("+", "-")
    )
    q = [m.inverse_kinematics(np.zeros(0), pose)[0] for m in (plus_slider, minus_slider)]
    assert np.all(q[0] > q[1])
    # Every closure has its rod's length.
    for model in (out, inward, plus, minus, plus_slider, minus_slider):
        legs = model.closures(np.zeros(0), pose)
        np.testing.assert_allclose(
            np.linalg.norm(legs["rods"], axis=-1), model.tables[0].rod.offset, rtol=1e-12
        )


@pytest.mark.parametrize("name", ["3-RRR", "3-PRR", "3-RPR", "6-RUS", "6-PUS", "6-UPS"])
def test_the_compiled_kernel_and_the_numpy_model_agree(name):
    model = _planar(name) if name in PLANAR else _spatial(name)
    poses = _poses(np.random.default_rng(4), 40, model.planar)
    # Beyond the workspace too, where some legs cannot close.
    check_model(model, np.zeros((1, 0)), np.vstack([poses, 4 * poses]))


# -- the other parallel models as special cases ---------------------------------------------------
def _same_matrices(reference, reference_design, legs, legs_design, poses):
    """Assert that ``legs`` gives ``reference``'s matrices (to 1e-12) and validity; return the validity."""
    expected, expected_valid = reference.design_matrix(reference_design, poses)
    got, valid = legs.design_matrix(legs_design, poses)
    np.testing.assert_array_equal(valid, expected_valid)
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-12)
    return valid


def test_rods_equal_gough_stewart_on_random_designs_and_poses():
    pair = [
        {"base": {"radius": "rb", "angle": "-sb / 2"}, "platform": {"radius": "rp", "angle": "sp / 2 - 60"}},
        {"base": {"radius": "rb", "angle": "sb / 2"}, "platform": {"radius": "rp", "angle": "60 - sp / 2"}},
    ]
    legs = Legs(
        legs=[dict(p, actuator="rod", rod_min="leg_min", rod_max="leg_max") for p in pair], symmetry=3
    )
    assert legs.design_names == ("rb", "sb", "rp", "sp", "leg_min", "leg_max")
    assert [c.kind for c in legs.design_parameters] == [
        "length",
        "angle",
        "length",
        "angle",
        "length",
        "length",
    ]
    rng = np.random.default_rng(7)
    n = 200
    gs_design = np.column_stack(
        [
            rng.uniform(0.4, 0.8, n),
            rng.uniform(0.2, 0.6, n),
            rng.uniform(0, 60, n),
            rng.uniform(0, 60, n),
            rng.uniform(0.4, 0.6, n),
            rng.uniform(0.7, 1.0, n),
        ]
    )
    poses = _poses(rng, n, planar=False)
    valid = _same_matrices(GoughStewart(), gs_design, legs, gs_design[:, [0, 2, 1, 3, 4, 5]], poses)
    assert 0 < valid.sum() < n  # the leg limits cut some


@pytest.mark.parametrize("task", ["spatial", "position", ["f_x", "f_y", "f_z", "tau_z"]])
def test_rods_equal_ups_legs(task):
    rng = np.random.default_rng(8)
    base, platform = rng.uniform(-0.6, 0.6, (6, 3)), rng.uniform(-0.3, 0.3, (6, 3))
    ups = UpsLegs(base=base.tolist(), platform=platform.tolist(), task=task)
    legs = Legs(
        legs=[
            {"base": b, "platform": p, "actuator": "rod"}
            for b, p in zip(base.tolist(), platform.tolist(), strict=True)
        ],
        task=task,
    )
    poses = _poses(rng, 100, planar=False)[:, list(legs.task.pose_rows)]
    assert _same_matrices(ups, np.zeros(0), legs, np.zeros(0), poses).all()


PLANAR_3RPR = [
    {
        "base": {"radius": "l4", "angle": a},
        "platform": {"radius": l, "angle": f"theta0 + {a}"},
        "actuator": "rod",
    }
    for l, a in (("l1", -90), ("l2", 30), ("l3", 150))
]


def test_planar_rods_equal_planar_3rpr():
    legs = Legs(legs=PLANAR_3RPR, task="planar")
    assert legs.design_names == ("l4", "l1", "theta0", "l2", "l3")
    rng = np.random.default_rng(9)
    n = 300
    design = np.column_stack(
        [rng.uniform(0.25, 10, (n, 3)), rng.uniform(15, 25, n), rng.uniform(0, 179, n)]
    )  # l1 l2 l3 l4 theta0
    poses = np.column_stack([rng.uniform(-5, 5, (n, 2)), rng.uniform(-30, 30, n)])
    assert _same_matrices(Planar3RPR(), design, legs, design[:, [3, 0, 4, 1, 2]], poses).all()


DELTA_LEGS = [
    {
        "base": ["base_radius", 0, 0],
        "platform": ["platform_radius", 0, 0],
        "actuator": "R",
        "axis": [0, 1, 0],
        "crank": "upper_arm",
        "rod": "forearm",
    }
]


def test_three_cranks_equal_the_delta():
    legs = Legs(legs=DELTA_LEGS, task="position", symmetry=3)
    assert legs.design_names == Delta().design_names
    assert [c.name for c in legs.actuator_coordinates] == ["tau1", "tau2", "tau3"]
    rng = np.random.default_rng(10)
    n = 400
    design = np.column_stack(
        [
            rng.uniform(0.3, 0.4, n),
            rng.uniform(0.03, 0.09, n),
            rng.uniform(0.2, 0.3, n),
            rng.uniform(0.6, 1.0, n),
        ]
    )
    poses = np.column_stack([rng.uniform(-0.3, 0.3, (n, 2)), rng.uniform(-0.9, -0.5, n)])
    valid = _same_matrices(Delta(), design, legs, design, poses)
    assert 0 < valid.sum() < n
    angles, _ = legs.inverse_kinematics(design, poses)
    delta_angles, _ = Delta().inverse_kinematics(design, poses)
    # The crank angle from radially outward about the tangent y: the Delta's downward angle.
    np.testing.assert_allclose(angles[valid], delta_angles[valid], atol=1e-9)


def _data(name):
    with open(EXAMPLES / f"{name}.toml", "rb") as f:
        return tomllib.load(f)


def _as_legs(data, legs, task, symmetry=1):
    data = copy.deepcopy(data)
    data["mechanism"] = {"model": "legs", "task": task, "symmetry": symmetry, "legs": legs}
    return data


@pytest.mark.slow
def test_the_delta_and_hexapod_examples_have_the_same_optimum_as_legs():
    pair = [
        {
            "base": {"radius": "base_radius", "angle": f"{s}base_spread / 2"},
            "platform": {"radius": "platform_radius", "angle": f"{s}(60 - platform_spread / 2)"},
            "actuator": "rod",
        }
        for s in ("-", "")
    ]
    for name, legs, task, symmetry in (
        ("delta", DELTA_LEGS, "position", 3),
        ("hexapod", pair, "spatial", 3),
    ):
        data = _data(name)
        expected = cull(parse_study(data).problem())
        got = cull(parse_study(_as_legs(data, legs, task, symmetry)).problem())
        assert got.success and got.fun == pytest.approx(expected.fun, rel=1e-12), name
        if name == "delta":  # only R - r enters: the designs of one difference tie to rounding
            assert got.x["base_radius"] - got.x["platform_radius"] == pytest.approx(
                expected.x["base_radius"] - expected.x["platform_radius"], abs=1e-12
            )
            assert {k: got.x[k] for k in ("upper_arm", "forearm")} == {
                k: expected.x[k] for k in ("upper_arm", "forearm")
            }
        else:
            assert got.index == expected.index


# -- closed forms by hand -------------------------------------------------------------------------
def test_a_symmetric_3rrr_at_its_centred_pose_by_hand():
    # Leg 1: base point (0, -1) (radius 1 at -90 deg), crank 0.6 at 30 deg from radially outward,
    # platform point 0.4 at -50 deg; the rod is the distance, the two other legs turned by 120 deg.
    b = np.array([0.0, -1.0])
    out = b / np.linalg.norm(b)
    tangent = np.array([-out[1], out[0]])
    e = b + 0.6 * (math.cos(math.radians(30)) * out + math.sin(math.radians(30)) * tangent)
    p = 0.4 * np.array([math.cos(math.radians(-50)), math.sin(math.radians(-50))])
    s = p - e
    rod = math.hypot(*s)
    # The other closure is e's mirror image in the line from b to p: e is the one farther out.
    line = (p - b) / np.linalg.norm(p - b)
    mirror = 2 * ((e - b) @ line) * line - (e - b)
    assert (e - b) @ out > mirror @ out
    moment = p[0] * s[1] - p[1] * s[0]
    crank = e - b
    drive = s @ np.array([-crank[1], crank[0]])  # s . (z x (E - b))
    # By the threefold symmetry J^T J = diag(3/2 |s|^2, 3/2 |s|^2, 3 m^2) / d^2.
    singular = sorted([math.sqrt(1.5) * rod / abs(drive)] * 2 + [math.sqrt(3) * abs(moment) / abs(drive)])
    leg = {
        "base": {"radius": 1, "angle": -90},
        "platform": {"radius": 0.4, "angle": -50},
        "actuator": "R",
        "crank": 0.6,
        "rod": rod,
    }
    for branch in ("out", "+" if drive > 0 else "-"):
        model = Legs(legs=[dict(leg, branch=branch)], task="planar", symmetry=3)
        matrix, valid = model.design_matrix(np.zeros(0), [0.0, 0.0, 0.0])
        assert valid
        np.testing.assert_allclose(model.closures(np.zeros(0), [0.0, 0.0, 0.0])["ends"][0, :2], e, atol=1e-12)
        np.testing.assert_allclose(np.sort(np.linalg.svd(matrix, compute_uv=False)), singular, rtol=1e-12)


def test_a_delta_with_forearms_at_the_magic_angle_is_isotropic_at_its_centre():
    # Upper arm 30 deg below the base plane; forearm leaning arctan(sqrt 2) = 54.7356 deg from the
    # vertical: J^T J = diag(3/2 s_r^2, 3/2 s_r^2, 3 s_z^2) / d^2 is a multiple of I.
    big_r, small_r, upper, theta = 0.2, 0.05, 0.3, math.radians(30)
    elbow = np.array([big_r + upper * math.cos(theta), 0.0, -upper * math.sin(theta)])
    radial = small_r - elbow[0]
    vertical = -abs(radial) / math.sqrt(2)
    z = elbow[2] + vertical
    forearm = math.hypot(radial, vertical)
    assert math.degrees(math.atan2(abs(radial), abs(vertical))) == pytest.approx(54.7356, abs=1e-4)
    design = [big_r, small_r, upper, forearm]
    for model in (Delta(), Legs(legs=DELTA_LEGS, task="position", symmetry=3)):
        matrix, valid = model.design_matrix(design, [0.0, 0.0, z])
        assert valid
        sigma = np.linalg.svd(matrix, compute_uv=False)
        assert local_isotropy(sigma[-1], sigma[0]) == pytest.approx(1.0, abs=1e-12)
        np.testing.assert_allclose(model.inverse_kinematics(design, [0.0, 0.0, z])[0], 30.0, atol=1e-9)


# -- exactness of the optimisers ------------------------------------------------------------------
def _problem(model, design, workspace, seed):
    """A problem with random task and actuator maxima and a random task rotation."""
    rng = np.random.default_rng(seed)
    return DesignProblem(
        model,
        design,
        workspace,
        task_max=rng.uniform(0.5, 2.0, len(model.task_coordinates)),
        rotation=float(rng.uniform(0, 90)) if len(model.task_coordinates) <= 3 else None,
        actuator_max=rng.uniform(0.5, 2.0, len(model.actuator_coordinates)).tolist(),
    )


CASES = {
    "3-RRR": (
        Legs(
            legs=[dict(RRR, base={"radius": "rb", "angle": -90}, crank="crank", rod="rod", branch="+")],
            task="planar",
            symmetry=3,
        ),
        {"rb": np.linspace(0.9, 1.2, 4), "crank": np.linspace(0.3, 0.6, 5), "rod": np.linspace(0.5, 0.9, 5)},
        {
            "x": np.linspace(-0.05, 0.05, 3),
            "y": np.linspace(-0.05, 0.05, 3),
            "theta": np.linspace(-10, 10, 3),
        },
    ),
    "6-RUS": (
        Legs(
            legs=[dict(p, actuator="R", axis=[0, 1, 0], crank="crank", rod="rod") for p in PAIR], symmetry=3
        ),
        {"crank": np.linspace(0.2, 0.4, 5), "rod": np.linspace(0.6, 0.9, 4)},
        {
            "x": [-0.03, 0.03],
            "y": [-0.03, 0.03],
            "z": [0.55, 0.65],
            "roll": [-5, 5],
            "pitch": [-5, 5],
            "yaw": [-5, 5],
        },
    ),
    "3-PUU": (
        Legs(
            legs=[
                {
                    "base": ["R", 0, 0],
                    "platform": [0.05, 0, 0],
                    "actuator": "P",
                    "direction": [0, 0, 1],
                    "rod": "L",
                }
            ],
            task="position",
            symmetry=3,
        ),
        {"R": np.linspace(0.15, 0.3, 6), "L": np.linspace(0.2, 0.4, 6)},
        {"x": np.linspace(-0.08, 0.08, 3), "y": np.linspace(-0.08, 0.08, 3), "z": [-0.2, -0.1]},
    ),
    "6-PUS": (
        Legs(
            legs=[
                dict(p, actuator="P", direction=[0, 0, 1], rod="rod", stroke=[-0.5, "stroke"], branch=b)
                for p, b in zip(PAIR, ("+", "-"), strict=True)
            ],
            symmetry=3,
        ),
        {"rod": np.linspace(0.75, 0.95, 5), "stroke": np.linspace(0.9, 1.5, 4)},
        {
            "x": [-0.03, 0.03],
            "y": [-0.03, 0.03],
            "z": [0.55, 0.65],
            "roll": [-5, 5],
            "pitch": [-5, 5],
            "yaw": [-5, 5],
        },
    ),
}


@pytest.mark.parametrize("name", list(CASES))
@pytest.mark.parametrize("seed", [0, 1])
def test_culling_finds_the_exhaustive_optimum(name, seed):
    model, design, workspace = CASES[name]
    problem = _problem(model, design, workspace, seed)
    reference, result = exhaustive_search(problem), cull(problem)
    assert reference.fun > 0
    assert result.success and result.index == reference.index and result.fun == reference.fun


def test_cells_run_on_the_legs_design_enclosure():
    # tests/test_legs_cells.py checks the enclosure itself and cells' exactness at length.
    model, design, workspace = CASES["3-RRR"]
    problem = _problem(model, design, workspace, 0)
    result = cell_culling(problem)
    assert result.method == "cells"
    assert result.index == exhaustive_search(problem).index


# -- bad legs -------------------------------------------------------------------------------------
LEG = {
    "base": [0.3, 0, 0],
    "platform": [0.1, 0, 0],
    "actuator": "R",
    "axis": [0, 1, 0],
    "crank": 0.2,
    "rod": 0.5,
}


@pytest.mark.parametrize(
    "edit, task, symmetry, message",
    [
        ({"axis": [0, 0, 0]}, "position", 3, r"legs\[0\]\.axis must be a non-zero vector"),
        ({"crank": 0}, "position", 3, r"legs\[0\]\.crank must be a length > 0"),
        ({"rod": "-0.5 m"}, "position", 3, r"legs\[0\]\.rod"),
        ({"crank": "20 deg"}, "position", 3, r"legs\[0\]\.crank: .*"),
        ({"base": [0.3, 0]}, "position", 3, r"legs\[0\]\.base must be a point \[x, y, z\]"),
        ({"base": [0.3, True, 0]}, "position", 3, r"legs\[0\]\.base\[1\] must be a number"),
        ({"actuator": "S"}, "position", 3, r"legs\[0\]\.actuator must be one of"),
        (
            {"direction": [0, 0, 1]},
            "position",
            3,
            r"legs\[0\]: key 'direction' is not one of a 'R' leg's keys",
        ),
        ({"branch": "+up"}, "position", 3, r"legs\[0\]\.branch of a 'R' leg must be one of"),
        ({}, "position", 2.5, r"symmetry must be a whole number"),
        ({}, "position", 0, r"symmetry must be a whole number"),
        ({}, "spatial", 3, r"legs: 3 legs \(1 given x symmetry 3\) for a task of 6 rows"),
        ({"crank": "a * a"}, "position", 3, r"legs\[0\]\.crank: 'a \* a' must be affine in"),
        ({"crank": "a + b"}, "position", 3, r"legs\[0\]\.crank: 'a \+ b' must name one design parameter"),
    ],
)
def test_bad_legs_name_the_leg_and_the_key(edit, task, symmetry, message):
    data = _data("delta")
    leg = {**LEG, **edit}
    data = _as_legs(data, [leg], task, symmetry)
    data["design"] = {"a": [0.1, 0.2], "b": [0.1, 0.2]} if "a" in str(edit) else {"s": [1, 2]}
    if "a" not in str(edit):
        leg["platform"] = [0.1, 0, "s"]
    with pytest.raises(StudyError, match=rf"mechanism: .*{message}"):
        parse_study(data)


def test_a_stroke_beside_a_polar_platform_point_is_a_length():
    leg = {
        "base": [1, 0, 0],
        "platform": {"radius": "rp", "angle": "spread"},
        "actuator": "P",
        "direction": [0, 0, 1],
        "rod": 0.9,
        "stroke": ["low", "high"],
    }
    model = Legs(legs=[leg], task="position", symmetry=3)
    kinds = {c.name: c.kind for c in model.design_parameters}
    assert kinds == {"rp": "length", "spread": "angle", "low": "length", "high": "length"}
    assert model.study_entry("high") == "legs[0].stroke[1]"


def test_a_parameter_both_length_and_angle_is_refused():
    legs = [dict(LEG, base={"radius": "r", "angle": "r"})]
    with pytest.raises(
        ValueError, match=r"legs\[0\]\.base\[1\]: design parameter 'r' is an angle here and a length"
    ):
        Legs(legs=legs, task="position", symmetry=3)


def test_bad_legs_exit_2_on_the_command_line(tmp_path, capsys):
    text = (EXAMPLES / "delta.toml").read_text().replace('model = "delta"', "")
    text = text.replace(
        "[mechanism]\n",
        '[mechanism]\nmodel = "legs"\ntask = "position"\nsymmetry = 3\n'
        '[[mechanism.legs]]\nbase = ["base_radius", 0, 0]\nplatform = ["platform_radius", 0, 0]\n'
        'actuator = "R"\naxis = [0, 0, 0]\ncrank = "upper_arm"\nrod = "forearm"\n',
    )
    path = tmp_path / "bad.toml"
    path.write_text(text)
    assert main(["validate", str(path)]) == 2
    assert "legs[0].axis must be a non-zero vector" in capsys.readouterr().err


def test_the_models_command_prints_the_contract(capsys):
    assert main(["models", "legs"]) == 0
    out = capsys.readouterr().out
    assert 'model = "legs"' in out and "[s_i, (R p_i) x s_i] / (s_i . dE_i/dq_i)" in out


# -- pictures -------------------------------------------------------------------------------------
def test_pictures_in_the_plane_and_in_space():
    planar = CASES["3-RRR"][0]
    geometry = planar.geometry([1.0, 0.4, 0.7], [0.0, 0.0, 0.0])
    # In the plane the cranks are links (its actuators are drawn as prismatic), in space actuators.
    assert geometry.reachable and geometry.actuators == []
    assert geometry.labels["links"][-3:] == ["crank 1", "crank 2", "crank 3"]
    assert len(geometry.links) == 2 + 3 + 3 and geometry.links[0].shape == (4, 2)
    np.testing.assert_allclose(np.linalg.norm(np.diff(geometry.links[-1], axis=0)), 0.4, rtol=1e-12)
    spatial = CASES["6-RUS"][0]
    drawn = spatial.spatial_geometry([0.3, 0.8], [0, 0, 0.6, 0, 0, 0])
    assert drawn.reachable and len(drawn.actuators) == 6 and drawn.joints.shape == (18, 3)
    assert drawn.labels["actuators"][0] == "crank 1" and len(drawn.links) == 2 + 6
    assert not spatial.draws_in_plane and planar.draws_in_plane
    with pytest.raises(NotImplementedError, match="spatial_geometry"):
        spatial.geometry([0.3, 0.8], [0, 0, 0.6, 0, 0, 0])
    far = spatial.spatial_geometry([0.3, 0.8], [0, 0, 3.0, 0, 0, 0])
    assert not far.reachable


@pytest.mark.parametrize("name", ["3rrr", "rotary-hexapod", "linear-delta", "hexaglide"])
def test_culling_finds_the_exhaustive_optimum_of_each_example_on_a_coarser_grid(name):
    data = _data(name)
    for axis in data["design"].values():
        if isinstance(axis, dict) and "step" in axis:
            del axis["step"]
            axis["num"] = 4
    for axis in data["workspace"].values():
        axis["num"] = 2
    problem = parse_study(data).problem()
    reference, result = exhaustive_search(problem), cull(problem)
    assert reference.fun > 0
    assert result.success and result.index == reference.index and result.fun == reference.fun
