"""Constraints compare within a relative tolerance: the same designs in metres, centimetres, millimetres."""

import tomllib

import numpy as np
import pytest

from isoscale import Constraint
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
