"""The GII (eq. 4): published values at the published designs, invariances, flags.

Each published design is evaluated on the workspace of its shipped study:
11 x 11 x 7 poses for the 3-RPR, 21 x 21 poses (0.5 cm steps) for the serial
arms with theta in 10 deg steps (37 values) and for the mass example.
"""

import math

import numpy as np
import pytest

from isoscale import design_isotropy, evaluate_design, get_model, global_isotropy_index
from isoscale.grids import Axis, Grid
from isoscale.reproduction import paper_design, published_designs

PAPER_DESIGNS = {name: paper_design(name) for name in published_designs()}


def evaluate(example, **changes):
    task_scaling, joint_scaling = example.scalings()
    task_scaling = changes.get("task_scaling", task_scaling)
    joint_scaling = changes.get("joint_scaling", joint_scaling)
    model = changes.get("model", example.model)
    return evaluate_design(model, example.design, example.workspace(), task_scaling, joint_scaling)


@pytest.mark.parametrize("name", list(PAPER_DESIGNS))
def test_published_gii_at_published_design(name):
    example = PAPER_DESIGNS[name]
    result = evaluate(example)
    assert result.feasible
    assert result.gii == pytest.approx(example.published.gii, abs=0.002)
    # the study path (`isoscale paper-design`) gives the same number
    assert example.evaluate().gii == pytest.approx(result.gii, rel=1e-14)


def test_mirror_symmetry_fig5b_equals_fig5a():
    a, b = evaluate(PAPER_DESIGNS["fig5a"]), evaluate(PAPER_DESIGNS["fig5b"])
    assert b.gii == pytest.approx(a.gii, rel=1e-12)
    # the extreme poses are mirror images: x and theta change sign
    assert b.worst_poses["sigma_min"]["x"] == -a.worst_poses["sigma_min"]["x"]
    assert b.worst_poses["sigma_min"]["theta"] == -a.worst_poses["sigma_min"]["theta"]


@pytest.mark.parametrize("name", ["fig5a", "fig5d", "eq42", "rpr", "table1-light-i"])
@pytest.mark.parametrize("factor", [1e-3, 7.5, 1e4])
def test_gii_invariant_to_scalar_multiples(name, factor):
    example = PAPER_DESIGNS[name]
    task_scaling, joint_scaling = example.scalings()
    base = evaluate(example).gii
    assert evaluate(example, task_scaling=factor * task_scaling).gii == pytest.approx(base, rel=1e-12)
    assert evaluate(example, joint_scaling=factor * joint_scaling).gii == pytest.approx(base, rel=1e-12)


def test_gii_invariant_to_inverting_the_matrix():
    example = PAPER_DESIGNS["table1-light-j"]
    model = example.model
    poses = example.workspace().points()
    mass, valid = model.design_matrix(model.design_vector(example.design), poses)
    task_scaling, joint_scaling = example.scalings()
    normalized = np.linalg.inv(joint_scaling) @ mass @ task_scaling
    direct = global_isotropy_index(normalized[None], valid[None]).gii
    inverted = global_isotropy_index(np.linalg.inv(normalized)[None], valid[None]).gii
    assert direct[0] == pytest.approx(inverted[0], rel=1e-12)
    assert direct[0] == pytest.approx(example.published.gii, abs=0.002)


@pytest.mark.parametrize("name", ["eq42", "table1-light-i"])
def test_elbow_branches_give_the_same_gii_on_a_mirror_symmetric_task(name):
    example = PAPER_DESIGNS[name]
    up = evaluate(example, model=get_model(example.model.name, branch="up")).gii
    down = evaluate(example, model=get_model(example.model.name, branch="down")).gii
    assert up == pytest.approx(down, rel=1e-12)


def test_gii_of_known_matrices():
    matrices = np.array([[np.diag([1.0, 2.0]), np.diag([3.0, 0.5])]])
    result = global_isotropy_index(matrices)
    assert result.gii[0] == pytest.approx(0.5 / 3.0, rel=1e-15)
    assert result.sigma_min_pose_index[0] == 1 and result.sigma_max_pose_index[0] == 1


def test_unreachable_design_is_infeasible_with_gii_zero():
    example = PAPER_DESIGNS["eq42"]
    model = example.model
    short = {"l1": 2.0, "l2": 2.0, "l3": 2.0}  # cannot reach y = 15
    result = evaluate_design(model, short, example.workspace(), *example.scalings())
    assert result.gii == 0.0 and not result.feasible and "unreachable" in result.status
    assert np.isfinite(result.local_isotropy).all()


def test_singular_design_is_infeasible_with_gii_zero():
    # All platform points at the centre: the legs cannot exert a torque.
    example = PAPER_DESIGNS["fig5a"]
    model = example.model
    design = {"l1": 0.0, "l2": 0.0, "l3": 0.0, "l4": 20.0, "theta0": 0.0}
    result = evaluate_design(model, design, example.workspace(), *example.scalings())
    assert result.gii == 0.0 and not result.feasible and "singular" in result.status


def test_batch_of_designs_matches_one_at_a_time():
    example = PAPER_DESIGNS["fig5c"]
    model = example.model
    workspace = example.workspace()
    grid = Grid(
        [
            Axis.from_values("l1", [3.25, 5]),
            Axis.single("l2", 8.5),
            Axis.from_values("l3", [1, 7.75]),
            Axis.single("l4", 20),
            Axis.from_values("theta0", [0, 97]),
        ]
    )
    designs = grid.points().reshape(2, 4, 5)
    batch = design_isotropy(model, designs, workspace, *example.scalings())
    assert batch.gii.shape == (2, 4)
    for index in np.ndindex(2, 4):
        single = evaluate_design(
            model, dict(zip(model.design_names, designs[index], strict=True)), workspace, *example.scalings()
        )
        assert batch.gii[index] == pytest.approx(single.gii, rel=1e-14)
    assert batch.gii.max() == pytest.approx(evaluate(example).gii, rel=1e-14)


@pytest.mark.parametrize("at_once", [1, 7, 64])
def test_poses_in_pieces_give_the_values_of_all_poses_at_once(at_once, monkeypatch):
    # A workspace is rated a piece at a time (bounded memory): the same per-pose values, for a
    # batch of designs of rank 2 (a piece of at_once // 8 poses) and for one design.
    from isoscale import evaluation

    example = PAPER_DESIGNS["fig5c"]
    model = example.model
    poses = evaluation.pose_array(model, example.workspace())
    designs = np.tile(model.design_vector(example.design), (2, 4, 1))
    designs[1, :, 0] += np.linspace(-1, 1, 4)
    whole = [
        evaluation.pose_singular_values(model, d, poses, *example.scalings())
        for d in (designs, designs[0, 0])
    ]
    # One design with a batch of 8 actuator scalings broadcasts to as many matrices as 8 designs.
    task_scaling, joint_scaling = example.scalings()
    joints = joint_scaling * np.linspace(0.5, 1.5, 8)[:, None, None]
    sized = evaluation.pose_singular_values(model, designs[0, 0], poses, task_scaling, joints)
    monkeypatch.setattr(evaluation, "MATRICES_AT_ONCE", at_once)
    held = []
    normalized = evaluation.normalized_design_matrices
    monkeypatch.setattr(
        evaluation,
        "normalized_design_matrices",
        lambda *args: held.append(math.prod(normalized(*args)[0].shape[:-2])) or normalized(*args),
    )
    for d, expected in zip((designs, designs[0, 0]), whole, strict=True):
        pieces = evaluation.pose_singular_values(model, d, poses, task_scaling, joint_scaling)
        for got, want in zip(pieces, expected, strict=True):
            np.testing.assert_array_equal(got, want)
    pieces = evaluation.pose_singular_values(model, designs[0, 0], poses, task_scaling, joints)
    for got, want in zip(pieces, sized, strict=True):
        np.testing.assert_array_equal(got, want)
    assert max(held) <= max(at_once, 8)  # (matrices at once: a piece of at least one pose)


def test_free_actuator_scalings_broadcast_per_design():
    example = PAPER_DESIGNS["fig5d"]
    model = example.model
    workspace = example.workspace()
    task_scaling, _ = example.scalings()
    ratios = np.array([[1.0, 1.0, 1.0], [1.0, 0.9, 0.5]])
    joint = ratios[:, :, None] * np.eye(3)
    designs = np.tile(model.design_vector(example.design), (2, 1))
    gii = design_isotropy(model, designs, workspace, task_scaling, joint).gii
    assert gii[1] == pytest.approx(evaluate(example).gii, rel=1e-14)
    assert gii[0] < gii[1]


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: global_isotropy_index(np.ones((3, 3))), "matrices"),
        (lambda: global_isotropy_index(np.zeros((1, 0, 3, 3))), "at least one pose"),
        (lambda: global_isotropy_index(np.full((1, 2, 3, 3), np.nan)), "matrices must be finite"),
        (lambda: global_isotropy_index(np.ones((1, 2, 3, 3)), np.ones((1, 3), bool)), "valid"),
        (
            lambda: evaluate_design(
                get_model("planar-rrr"),
                {"l1": 1, "l2": 1, "l3": 1},
                Grid.from_mapping({"x": [0], "y": [1]}),
                np.eye(3),
                np.eye(3),
            ),
            "workspace axes",
        ),
        (
            lambda: evaluate_design(
                get_model("planar-rrr"), {"l1": 1, "l2": 1, "l5": 1}, np.zeros((1, 3)), np.eye(3), np.eye(3)
            ),
            "l5",
        ),
    ],
)
def test_bad_input(call, message):
    with pytest.raises(ValueError, match=message):
        call()
