"""The Gough-Stewart platform: inverse Jacobian against finite differences, symmetry, limits, units."""

import copy
import tomllib
from pathlib import Path

import numpy as np
import pytest
from rotations import rotation_about

from isoscale import evaluate_design
from isoscale.models import GoughStewart
from isoscale.models.ups_legs import rotation_rpy as _rotation
from isoscale.studies import StudyError, parse_study
from isoscale.studies.runner import evaluate_study
from isoscale.testing import check_model

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
DESIGN = np.array([0.6, 0.3, 20.0, 40.0, 0.0, 1e30])


def _poses(rng, count):
    return np.column_stack(
        [rng.uniform(-0.1, 0.1, (count, 2)), rng.uniform(0.4, 0.7, count), rng.uniform(-20, 20, (count, 3))]
    )


def test_inverse_jacobian_against_finite_differences_of_the_leg_lengths():
    model = GoughStewart()
    rng = np.random.default_rng(1)
    home = model.legs(DESIGN, np.zeros(6))
    base, local = home["base"], home["arm"]  # b_i, and p_i in the platform frame (R = I)
    step = 1e-6
    for pose in _poses(rng, 20):
        matrix, valid = model.design_matrix(DESIGN, pose)
        assert valid
        t = pose[:3]
        rotation = _rotation(*np.deg2rad(pose[3:]))
        lengths = lambda t, r: np.linalg.norm(t + local @ r.T - base, axis=-1)  # noqa: E731
        for j in range(3):  # translations along the base axes
            e = np.eye(3)[j] * step
            numeric = (lengths(t + e, rotation) - lengths(t - e, rotation)) / (2 * step)
            np.testing.assert_allclose(matrix[:, j], numeric, atol=1e-8)
        for j in range(3):  # small rotations about the base axes, at the platform origin
            plus, minus = (
                rotation_about(np.eye(3)[j], step) @ rotation,
                rotation_about(np.eye(3)[j], -step) @ rotation,
            )
            numeric = (lengths(t, plus) - lengths(t, minus)) / (2 * step)
            np.testing.assert_allclose(matrix[:, 3 + j], numeric, atol=1e-8)


@pytest.mark.slow
def test_the_compiled_kernel_and_the_numpy_model_agree():
    rng = np.random.default_rng(2)
    designs = np.array([DESIGN, [0.5, 0.4, 0.0, 0.0, 0.2, 1.2], [0.7, 0.2, 100.0, 10.0, 0.0, 1e30]])
    check_model(GoughStewart(), designs, _poses(rng, 30))


def test_the_octahedral_hexapod_by_hand():
    # Both spreads 0: joints collocated in pairs. At the home pose (0, 0, h) with equal radii r,
    # each leg joins a base point to a platform point 60 deg away: a chord of length r, so every
    # leg is sqrt(r^2 + h^2) long.
    r, h = 0.5, 0.4
    model = GoughStewart()
    design = np.array([r, r, 0.0, 0.0, 0.0, 1e30])
    legs = model.legs(design, np.array([0.0, 0.0, h, 0.0, 0.0, 0.0]))["legs"]
    np.testing.assert_allclose(np.linalg.norm(legs, axis=-1), np.hypot(r, h), rtol=1e-14)
    # Three-fold symmetry: turning the mechanism's state by 120 deg about the vertical (t -> Q t,
    # R -> Q R Q^T) permutes the legs and turns each row by Q, so the singular values of the
    # Jacobian (S_T = S_J = I) are the same.
    rng = np.random.default_rng(3)
    turn = rotation_about([0.0, 0.0, 1.0], np.deg2rad(120))
    for pose in _poses(rng, 10):
        rotation = _rotation(*np.deg2rad(pose[3:]))
        turned = turn @ rotation @ turn.T  # the platform frame turned with the whole mechanism
        rpy = np.rad2deg(
            [
                np.arctan2(turned[2, 1], turned[2, 2]),
                np.arcsin(-turned[2, 0]),
                np.arctan2(turned[1, 0], turned[0, 0]),
            ]
        )
        other = np.concatenate([turn @ pose[:3], rpy])
        a = np.linalg.svd(model.design_matrix(design, pose)[0], compute_uv=False)
        b = np.linalg.svd(model.design_matrix(design, other)[0], compute_uv=False)
        np.testing.assert_allclose(a, b, rtol=1e-12)


def test_legs_that_cannot_reach_make_the_design_infeasible():
    model = GoughStewart()
    workspace = _poses(np.random.default_rng(4), 20)
    short = {**dict(zip(model.design_names, DESIGN, strict=True)), "leg_max": 0.3}
    evaluation = evaluate_design(model, short, workspace, np.eye(6), np.eye(6))
    assert evaluation.gii == 0.0 and "unreachable" in evaluation.status and not evaluation.feasible


def _study():
    with open(EXAMPLES / "hexapod.toml", "rb") as f:
        return tomllib.load(f)


def test_millimetres_change_no_gii():
    values = {"base_radius": 0.6, "platform_radius": 0.3, "base_spread": 20.0, "platform_spread": 40.0}
    metres = evaluate_study(parse_study(_study()), values).gii
    mm = copy.deepcopy(_study())
    mm["units"] = {"length": "mm"}
    for name in ("x", "y", "z"):
        mm["workspace"][name] = {
            k: (1000 * v if k in ("min", "max") else v) for k, v in mm["workspace"][name].items()
        }
    for name in ("base_radius", "platform_radius"):
        mm["design"][name] = {k: 1000 * v for k, v in mm["design"][name].items()}
    scaled = {**values, "base_radius": 600.0, "platform_radius": 300.0}
    assert evaluate_study(parse_study(mm), scaled).gii == pytest.approx(metres, rel=1e-12)


@pytest.mark.parametrize(
    "edit, message",
    [
        (
            lambda d: d["design"].update(base_spread={"min": 0, "max": 130, "step": 10}),
            r"design\.base_spread: base_spread must lie in \[0, 120\], got 130",
        ),
        (
            lambda d: d["design"].update(platform_radius=-0.1),
            r"design\.platform_radius: .*must lie in \[0, inf\]",
        ),
        (
            lambda d: d["task"].update(max=["2 kN", "2 kN", "2 kN", "500 N", "500 N", "500 N"]),
            r"task\.max\[3\]",
        ),
        (lambda d: d["actuators"].update(max=["5 kN*m"] * 6), r"actuators\.max\[0\]"),
    ],
)
def test_bad_hexapod_studies_name_the_key(edit, message):
    data = _study()
    edit(data)
    with pytest.raises(StudyError, match=message):
        parse_study(data)


@pytest.mark.slow
def test_its_kernel_takes_the_cached_fused_pass():
    # The kernel names the math module, which has no Python source to hash: once this sent
    # every kernel using math directly to the uncached entry, compiled in each process.
    from isoscale.optimizers.evaluator import PairEvaluator

    evaluator = PairEvaluator(parse_study(_study()).problem())
    assert evaluator.compiled and evaluator.cached
