"""Constraints compare within a relative tolerance: the same designs in metres, centimetres, millimetres."""

import copy
import json
import tomllib

import numpy as np
import pytest

from isoscale import Constraint
from isoscale.cli.main import main
from isoscale.studies import optimize_study, parse_study


def test_the_sum_that_floating_point_gets_wrong_is_allowed():
    constraint = Constraint("l1 + l2 + l3 <= 0.30")
    assert 0.165 + 0.135 > 0.30  # 0.30000000000000004
    assert constraint({"l1": 0.165, "l2": 0.135, "l3": 0.0})
    assert not constraint({"l1": 0.165, "l2": 0.1351, "l3": 0.0})  # a real excess is still refused


@pytest.mark.parametrize(
    "text, values, expected",
    [
        ("l1 + l2 < 0.30", {"l1": 0.165, "l2": 0.135}, False),  # strict: equal is not less
        ("l1 + l2 >= 0.30", {"l1": 0.165, "l2": 0.135}, True),
        ("l1 + l2 > 0.30", {"l1": 0.165, "l2": 0.135}, False),
        ("l1 - l2 >= 0.2", {"l1": 0.3, "l2": 0.1}, True),  # 0.19999999999999998: the scale is 0.3
        ("abs(l2 - l1) >= 0.1", {"l1": 0.3, "l2": 0.2}, True),
        (
            "1 <= l1 / l2 <= 2",
            {"l1": np.array([0.99, 1.0, 2.0, 2.01]), "l2": 1.0},
            [False, True, True, False],
        ),
    ],
)
def test_comparisons_favour_equality_only_where_asked(text, values, expected):
    np.testing.assert_array_equal(Constraint(text)(values), expected)


STUDY = """
units = {{ length = "{unit}" }}
[mechanism]
model = "planar-rr"
fixed = {{ link_mass = "10 g/cm", actuator_mass = "50 g" }}
[design]
l1 = {{ min = {low}, max = {high}, step = {step} }}
l2 = {{ min = {low}, max = {high}, step = {step} }}
[workspace]
x = {{ min = {x0}, max = {x1}, num = 11 }}
y = {{ min = {y0}, max = {y1}, num = 11 }}
[task]
max = [1, 1]
[constraints]
where = ["l1 + l2 <= {limit}"]
"""


def _study(unit, scale):
    numbers = {
        "low": 0.05,
        "high": 0.2,
        "step": 0.005,
        "x0": -0.05,
        "x1": 0.05,
        "y0": 0.05,
        "y1": 0.13,
        "limit": 0.15,
    }
    # Written as a user would: the decimals of each unit, not products in floating point.
    text = STUDY.format(unit=unit, **{k: f"{round(v * scale, 6):g}" for k, v in numbers.items()})
    return parse_study(tomllib.loads(text), f"{unit} study")


def test_a_constrained_study_has_the_same_optimum_in_m_cm_and_mm():
    results = {
        unit: optimize_study(_study(unit, scale)) for unit, scale in (("m", 1), ("cm", 100), ("mm", 1000))
    }
    metres = results["m"]
    assert metres.success
    # the unconstrained optimum lies on the constraint: l1 + l2 = 15 cm
    # 0.07 + 0.08 = 0.15000000000000002 > 0.15 in floating point: lost without the tolerance
    assert (metres.x["l1"], metres.x["l2"]) == (0.07, 0.08)
    for unit, scale in (("cm", 100), ("mm", 1000)):
        assert results[unit].index == metres.index, unit
        assert results[unit].fun == pytest.approx(metres.fun, rel=1e-9)
        assert results[unit].x["l1"] == pytest.approx(metres.x["l1"] * scale, rel=1e-12)


@pytest.mark.parametrize(
    "text, values, expected",
    [
        # a side that is infinite or NaN fails, whatever the tolerance would say
        ("1 / (l2 - 2) <= 1000", {"l2": np.array([1.0, 2.0, 3.0])}, [True, False, True]),
        ("1 / (l1 - l1) <= 5", {"l1": np.array([1.0, 5.0])}, [False, False]),
        ("l1*1e200*1e200 <= 5", {"l1": np.array([1.0, 5.0])}, [False, False]),
        ("-l1*1e200*1e200 <= 5", {"l1": np.array([1.0, 5.0])}, [False, False]),
        ("sqrt(l1 - 3) <= 5", {"l1": np.array([1.0, 5.0])}, [False, True]),
        # an overflow that does not reach the compared value sets no (infinite) tolerance
        ("min(l1, 1e200*1e200) <= 5", {"l1": np.array([1.0, 5.0, 5.000001])}, [True, True, False]),
        ("l1 + 1e200*1e200 - 1e200*1e200 <= 5", {"l1": np.array([1.0])}, [False]),
    ],
)
def test_a_side_that_is_not_finite_breaks_the_constraint(text, values, expected):
    np.testing.assert_array_equal(Constraint(text)(values), expected)


def test_a_division_by_zero_excludes_just_that_design():
    base = _study("cm", 100)
    free = optimize_study(base)
    excluded = free.x["l2"]
    data = copy.deepcopy(base.data)
    data["constraints"] = {"where": [f"1 / (l2 - {excluded:g}) <= 1000"]}
    constrained = optimize_study(parse_study(data, "l2 != optimum"))
    # the reference: the same design space without that value of l2 on its axis
    reference = copy.deepcopy(base.data)
    del reference["constraints"]
    values = base.design["l2"].values
    reference["design"]["l2"] = [float(v) for v in values if v != excluded]
    expected = optimize_study(parse_study(reference, "l2 axis without the optimum"))
    assert constrained.success and constrained.x["l2"] != excluded
    assert constrained.x == expected.x
    assert constrained.fun == pytest.approx(expected.fun, rel=1e-12)
    assert constrained.fun < free.fun


@pytest.mark.parametrize("where", ["1 / (l1 - l1) <= 5", "l1*1e200*1e200 <= 5"])
def test_a_constraint_that_is_never_finite_leaves_no_feasible_design(tmp_path, capsys, where):
    data = copy.deepcopy(_study("cm", 100).data)
    data["constraints"] = {"where": [where]}
    path = tmp_path / "never.toml"
    path.write_text(_toml(data), encoding="utf-8")
    assert main(["optimize", str(path), "--quiet", "--json", str(tmp_path / "r.json")]) == 3
    out = capsys.readouterr().out
    assert "constraint" in out
    document = json.loads((tmp_path / "r.json").read_text())
    assert document["best"]["feasible"] is False
    assert sum(document["stats"]["infeasible"].values()) == document["stats"]["designs"]


def _toml(data: dict) -> str:
    from test_study_fuzz import toml_document

    return toml_document(data)
