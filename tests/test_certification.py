"""Certified GIIs over the continuous workspace: intervals, enclosures, certificates, the command."""

import json
from pathlib import Path

import mpmath
import numpy as np
import pytest

import isoscale
from isoscale import Axis, Grid
from isoscale.certification import certify_gii
from isoscale.cli.main import main
from isoscale.numerics import _interval_kernels as ivk

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
MODEL = isoscale.get_model("planar-3rpr")
S_T = isoscale.task_scaling([1, 5, 10], rotation=30)
S_J = isoscale.joint_scaling([1, 1, 1])
OPTIMUM = {"l1": 4.75, "l2": 1.75, "l3": 7.75, "l4": 20, "theta0": 77}
SMALL_BOX = Grid(
    [Axis.from_num("x", -5, -3, 3), Axis.from_num("y", 3, 5, 3), Axis.from_num("theta", -30, -20, 3)]
)


def _random_intervals(rng, count, low, high):
    a, b = rng.uniform(low, high, (2, count))
    return np.minimum(a, b), np.maximum(a, b)


def _each(function, *intervals):
    """The scalar interval ``function`` applied to each of the arrays' intervals, as arrays."""
    count = len(intervals[0][0])
    results = [function(*(end[k] for pair in intervals for end in pair)) for k in range(count)]
    return tuple(np.array(column) for column in zip(*results, strict=True))


@pytest.mark.parametrize(
    "name, exact, domain",
    [
        ("cos", mpmath.cos, (-10, 10)),
        ("sin", mpmath.sin, (-10, 10)),
        ("sqrt", mpmath.sqrt, (0, 50)),
        ("sqr", lambda v: v * v, (-3, 3)),
    ],
)
def test_interval_functions_enclose_the_exact_values(name, exact, domain):
    mpmath.mp.dps = 40
    rng = np.random.default_rng(1)
    lo, hi = _random_intervals(rng, 300, *domain)
    result_lo, result_hi = _each(getattr(ivk, name), (lo, hi))
    for k in range(300):
        for t in (0.0, rng.uniform(), 1.0):
            value = exact(mpmath.mpf(lo[k]) + t * (mpmath.mpf(hi[k]) - mpmath.mpf(lo[k])))
            assert mpmath.mpf(result_lo[k]) <= value <= mpmath.mpf(result_hi[k]), (name, lo[k], hi[k], t)
    # Where an interval holds a peak of cos, the bound is exactly 1.
    assert ivk.cos(-0.1, 0.1)[1] == 1.0


def test_products_and_quotients_enclose_every_point():
    rng = np.random.default_rng(2)
    a, b = _random_intervals(rng, 500, -4, 4), _random_intervals(rng, 500, 0.5, 3)
    t = rng.uniform(size=(2, 500))
    x, y = a[0] + t[0] * (a[1] - a[0]), b[0] + t[1] * (b[1] - b[0])
    for op, values in ((ivk.mul, x * y), (ivk.add, x + y), (ivk.sub, x - y)):
        lo, hi = _each(op, a, b)
        assert np.all((lo <= values) & (values <= hi))
    lo, hi, bounded = _each(ivk.div, a, b)
    assert bounded.all() and np.all((lo <= x / y) & (x / y <= hi))
    assert not _each(ivk.div, a, (np.array([-1.0] * 500), np.ones(500)))[2].any()


def test_the_3rpr_enclosure_holds_at_sampled_poses_of_random_cells():
    rng = np.random.default_rng(3)
    for design in (OPTIMUM, {"l1": 2.0, "l2": 9.0, "l3": 0.5, "l4": 20, "theta0": 140}):
        vector = MODEL.single_design(design)
        lower = rng.uniform([-5, -5, -30], [4, 4, 25], (300, 3))
        upper = lower + rng.uniform(0, 1, (300, 3)) * [1.0, 1.0, 8.0]
        lo, hi, unbounded = MODEL.pose_enclosure(vector, lower, upper)
        poses = lower[:, None] + rng.uniform(size=(300, 40, 3)) * (upper - lower)[:, None]
        matrix, valid = MODEL.design_matrix(vector, poses)
        assert valid.all() and not unbounded.any()
        assert np.all((matrix >= lo[:, None]) & (matrix <= hi[:, None]))
        # and it is tight for small cells: width shrinks with the cell
        tiny_lo, tiny_hi, _ = MODEL.pose_enclosure(vector, lower, lower + 1e-6)
        assert np.max(tiny_hi - tiny_lo) < 1e-4


def test_the_certificate_brackets_the_gii_on_a_finer_grid():
    tolerance = 2e-3
    certificate = certify_gii(MODEL, OPTIMUM, SMALL_BOX, S_T, S_J, tolerance=tolerance)
    assert certificate.success and 0 < certificate.upper - certificate.lower <= tolerance
    grid_gii = isoscale.evaluate_design(MODEL, OPTIMUM, SMALL_BOX, S_T, S_J).gii
    fine = Grid(
        [Axis.from_num("x", -5, -3, 41), Axis.from_num("y", 3, 5, 41), Axis.from_num("theta", -30, -20, 21)]
    )
    fine_gii = isoscale.evaluate_design(MODEL, OPTIMUM, fine, S_T, S_J).gii
    # The continuous GII is at most any grid's: the certificate's lower end is below them all.
    assert certificate.lower <= fine_gii <= grid_gii
    assert certificate.upper <= grid_gii  # cell centres can only lower the upper end
    assert set(certificate.worst_pose) == {"x", "y", "theta"}
    assert all(low <= certificate.worst_pose[n] <= high for n, (low, high) in certificate.box.items())


def test_a_singularity_between_grid_poses_is_certified_near_zero():
    # Equal platform and base triangles, concentric and unturned: the legs are radial, with no
    # moment arm, at (0, 0, 0) -- a pose between the grid's, where the GII looks healthy.
    design = {"l1": 2.0, "l2": 2.0, "l3": 2.0, "l4": 10.0, "theta0": 0.0}
    workspace = Grid(
        [Axis.from_num("x", -1, 1, 4), Axis.from_num("y", -1, 1, 4), Axis.from_num("theta", -20, 20, 4)]
    )
    grid_gii = isoscale.evaluate_design(MODEL, design, workspace, S_T, S_J).gii
    assert grid_gii > 0.03  # 30 times the tolerance
    certificate = certify_gii(MODEL, design, workspace, S_T, S_J, tolerance=1e-3)
    assert 0.0 <= certificate.lower <= certificate.upper <= 1e-3


#: A box around the base joint b1 = (0, -l4) of the optimum: a leg of length 0 inside, so some
#: cells' sigma_max is unbounded (the GII there may be 0).
BASE_JOINT_BOX = Grid(
    [Axis.from_num("x", -5, 5, 3), Axis.from_num("y", -25, -15, 3), Axis.from_num("theta", -30, 30, 3)]
)


@pytest.mark.parametrize(
    "box, tolerance, max_cells, success",
    [
        (BASE_JOINT_BOX, 1e-2, 3_000, True),  # was: 3,164 cells, "stopped ... before", success true
        (BASE_JOINT_BOX, 1e-6, 3_000, False),
        (SMALL_BOX, 1e-2, 20_000, True),
        (SMALL_BOX, 1e-4, 300, False),
    ],
)
def test_a_certificate_succeeds_only_when_its_tolerance_is_met(box, tolerance, max_cells, success):
    certificate = certify_gii(MODEL, OPTIMUM, box, S_T, S_J, tolerance=tolerance, max_cells=max_cells)
    assert certificate.success == success
    assert certificate.success == (certificate.upper - certificate.lower <= tolerance)
    assert certificate.success == (certificate.message == "tolerance reached"), certificate.message
    if not success:
        assert certificate.message.startswith("stopped after") and certificate.cells > max_cells
    if box is BASE_JOINT_BOX:
        # Unbounded cells give a lower end of 0: the tolerance is met once the upper end is below it.
        assert certificate.lower == 0.0
        assert certificate.upper <= isoscale.evaluate_design(MODEL, OPTIMUM, box, S_T, S_J).gii
    if box is BASE_JOINT_BOX and success:
        assert 0 < certificate.upper <= tolerance and certificate.cells < 100


def test_certify_over_a_box_holding_a_base_joint_on_the_command_line(tmp_path):
    study = (EXAMPLES / "fig5a.toml").read_text()
    old = "y = { min = -5, max = 5, num = 11 }"
    assert old in study
    path, out = tmp_path / "base.toml", tmp_path / "certificate.json"
    path.write_text(study.replace(old, "y = { min = -25, max = -15, num = 11 }"))
    values = ["--set", "l1=4.75", "--set", "l2=1.75", "--set", "l3=7.75", "--set", "theta0=77"]
    assert main(["certify", str(path), *values, "--tolerance", "1e-2", "--json", str(out)]) == 0
    certificate = json.loads(out.read_text())["certificate"]
    # Was: on to the cell limit (86 s, 1.3 GB), then success true beside "stopped ... before".
    assert certificate["success"] is True and certificate["message"] == "tolerance reached"
    assert certificate["lower"] == 0.0 < certificate["upper"] <= 1e-2 and certificate["cells"] < 10_000


@pytest.mark.slow
def test_certify_on_the_command_line(tmp_path, capsys):
    study = (EXAMPLES / "fig5a.toml").read_text()
    for old, new in (
        ("x = { min = -5, max = 5, num = 11 }", "x = { min = -5, max = -3, num = 3 }"),
        ("y = { min = -5, max = 5, num = 11 }", "y = { min = 3, max = 5, num = 3 }"),
        ("theta = { min = -30, max = 30, num = 7 }", "theta = { min = -30, max = -20, num = 3 }"),
    ):
        assert old in study, old
        study = study.replace(old, new)
    path, out = tmp_path / "small.toml", tmp_path / "certificate.json"
    path.write_text(study)
    values = ["--set", "l1=4.75", "--set", "l2=1.75", "--set", "l3=7.75", "--set", "theta0=77"]
    assert main(["certify", str(path), *values, "--tolerance", "1e-2", "--json", str(out)]) == 0
    document = json.loads(out.read_text())
    certificate = document["certificate"]
    assert (
        certificate["lower"] <= document["design"]["gii"]
        and certificate["upper"] - certificate["lower"] <= 1e-2
    )
    assert certificate["cells"] > 0 and set(certificate["worst_pose"]) == {"x", "y", "theta"}
    assert "certified    GII in [" in capsys.readouterr().out
    for tolerance in ("0", "inf", "nan"):
        assert main(["certify", str(path), *values, "--tolerance", tolerance]) == 2
        assert (
            f"--tolerance must be a positive finite number, got {float(tolerance)}" in capsys.readouterr().err
        )
    hexapod = ["--set", "base_radius=0.6", "--set", "platform_radius=0.4", "--set", "base_spread=20"]
    assert main(["certify", str(EXAMPLES / "hexapod.toml"), *hexapod, "--set", "platform_spread=20"]) == 2
    assert "has no pose_enclosure()" in capsys.readouterr().err


def test_optimize_certifies_its_optimum(tmp_path):
    study = (EXAMPLES / "fig5a.toml").read_text()
    path, out = tmp_path / "small.toml", tmp_path / "result.json"
    for old, new in (
        ("x = { min = -5, max = 5, num = 11 }", "x = { min = -5, max = -3, num = 3 }"),
        ("y = { min = -5, max = 5, num = 11 }", "y = { min = 3, max = 5, num = 3 }"),
        ("theta = { min = -30, max = 30, num = 7 }", "theta = { min = -30, max = -20, num = 3 }"),
    ):
        study = study.replace(old, new)
    path.write_text(study)
    assert (
        main(["optimize", str(path), "--quiet", "--certify", "--tolerance", "1e-2", "--json", str(out)]) == 0
    )
    document = json.loads(out.read_text())
    assert document["certificate"]["lower"] <= document["best"]["gii"] + 1e-12
    assert document["certificate"]["upper"] - document["certificate"]["lower"] <= 1e-2


def test_the_compiled_pass_gives_the_numpy_passs_certificate():
    from isoscale.models import Planar3RPR

    class NumPyOnly(Planar3RPR):
        def compiled_enclosure(self):
            return None

    compiled = certify_gii(MODEL, OPTIMUM, SMALL_BOX, S_T, S_J, tolerance=1e-2)
    plain = certify_gii(NumPyOnly(), OPTIMUM, SMALL_BOX, S_T, S_J, tolerance=1e-2)
    assert compiled.lower == pytest.approx(plain.lower, rel=1e-9)
    assert compiled.upper == pytest.approx(plain.upper, rel=1e-9)
    assert abs(compiled.cells - plain.cells) <= 0.01 * plain.cells


RPR = isoscale.get_model("planar-rpr")
RPR_BOX = Grid(
    [Axis.from_num("x", 5, 15, 3), Axis.from_num("y", -5, 5, 3), Axis.from_num("theta", -60, 60, 3)]
)


def test_the_rpr_enclosure_holds_at_sampled_poses_of_random_cells():
    rng = np.random.default_rng(4)
    for length in (0.5, 4.0, 12.0):
        vector = RPR.single_design({"l": length})
        lower = rng.uniform([-15, -15, -180], [14, 14, 170], (300, 3))
        upper = lower + rng.uniform(0, 1, (300, 3)) * [1.0, 1.0, 10.0]
        lo, hi, unbounded = RPR.pose_enclosure(vector, lower, upper)
        poses = lower[:, None] + rng.uniform(size=(300, 40, 3)) * (upper - lower)[:, None]
        matrix, valid = RPR.design_matrix(vector, poses)
        rounding = 1e-13 * np.maximum(np.abs(matrix), 1.0)
        inside = (matrix >= lo[:, None] - rounding) & (matrix <= hi[:, None] + rounding)
        assert np.all(inside | unbounded[:, None, None, None] | ~valid[..., None, None])
        assert (~unbounded).sum() > 250


def test_the_rpr_certificate_brackets_the_gii_on_a_finer_grid():
    s_t, s_j = isoscale.task_scaling([1, 3, 5], rotation=20), isoscale.joint_scaling([1, 2, 1])
    certificate = certify_gii(RPR, {"l": 3.0}, RPR_BOX, s_t, s_j, tolerance=2e-3)
    assert certificate.success and 0 < certificate.upper - certificate.lower <= 2e-3
    fine = Grid(
        [Axis.from_num("x", 5, 15, 41), Axis.from_num("y", -5, 5, 41), Axis.from_num("theta", -60, 60, 41)]
    )
    fine_gii = isoscale.evaluate_design(RPR, {"l": 3.0}, fine, s_t, s_j).gii
    grid_gii = isoscale.evaluate_design(RPR, {"l": 3.0}, RPR_BOX, s_t, s_j).gii
    assert certificate.lower <= fine_gii <= grid_gii
    assert certificate.upper <= grid_gii + 1e-15
