"""The design problem and its constraints: parsing, decoding designs, bad input."""

import numpy as np
import pytest

from isoscale import Axis, DesignProblem, get_model
from isoscale.constraints import Constraint

WORKSPACE = {"x": [-5.0, 5.0], "y": [-5.0, 5.0], "theta": [0.0]}


def fig5d_problem(**changes):
    arguments = {
        "model": get_model("planar-3rpr"),
        "design_space": {"l1": Axis.from_step("l1", 1, 3, 1), "theta0": [0.0, 90.0], "f3": [0.5, 1.0]},
        "workspace": WORKSPACE,
        "task_max": [1, 5, 10],
        "rotation": 30,
        "actuator_max": [1, 0.9, "f3"],
        "fixed": {"l2": 1.0, "l3": 14.5, "l4": 20},
    }
    arguments.update(changes)
    return DesignProblem(**arguments)


def test_designs_decode_flat_indices():
    problem = fig5d_problem()
    assert problem.size == 12 and problem.brute_force_evaluations == 48
    design, actuators = problem.designs(np.array([0, 11]))
    np.testing.assert_array_equal(design, [[1, 1, 14.5, 20, 0], [3, 1, 14.5, 20, 90]])
    np.testing.assert_array_equal(actuators, [[1, 0.9, 0.5], [1, 0.9, 1.0]])
    assert problem.params(11) == {"l1": 3.0, "theta0": 90.0, "f3": 1.0, "l2": 1.0, "l3": 14.5, "l4": 20.0}


def test_workspace_axes_are_put_in_model_order():
    problem = fig5d_problem(workspace={"theta": [0.0, 10.0], "x": [0.0], "y": [1.0, 2.0]})
    assert problem.workspace.names == ("x", "y", "theta")
    np.testing.assert_array_equal(problem.poses[-1], [0, 2, 10])


def test_default_parameters_need_not_be_given():
    problem = DesignProblem(
        get_model("planar-rr"), {"l1": [7.9], "l2": [8.7]}, {"x": [0.0], "y": [10.0]}, task_max=[1, 1]
    )
    assert problem.fixed == {"link_mass": 10.0, "actuator_mass": 50.0}


@pytest.mark.parametrize(
    "text, values, expected",
    [
        ("l1 + l2 <= 15", {"l1": [5, 10], "l2": [10, 10]}, [True, False]),
        ("1 <= l1 / l2 < 2", {"l1": [1, 2, 3], "l2": [1, 1, 2]}, [True, False, True]),
        ("max(l1, l2) - abs(-l3) > 0", {"l1": [1, 1], "l2": [3, 0], "l3": [2, 2]}, [True, False]),
        ("sqrt(l1 ** 2 + l2 ** 2) >= 5", {"l1": [3, 3], "l2": [4, 3.9]}, [True, False]),
    ],
)
def test_constraint_expressions(text, values, expected):
    np.testing.assert_array_equal(Constraint(text)(values), expected)


@pytest.mark.parametrize(
    "text, message",
    [
        ("__import__('os').system('true') <= 1", "not allowed"),
        ("l1.real <= 1", "not allowed"),
        ("l1 == 1", "comparison with <, <=, > or >="),
        ("l1 + l2", "comparison"),
        ("l1 + <= 2", "not a valid expression"),
        ("", "non-empty"),
        ("pow(l1, 2) <= 1", "not allowed"),
    ],
)
def test_constraints_are_parsed_never_evaluated(text, message):
    with pytest.raises(ValueError, match=message):
        Constraint(text)


@pytest.mark.parametrize(
    "changes, message",
    [
        ({"design_space": {"l5": [1.0]}}, "l5"),
        (
            {"design_space": {"l1": [1.0], "theta0": [0.0]}, "actuator_max": [1, 1, "f3"]},
            "'f3', which is not a design-space axis",
        ),
        ({"fixed": {"l2": 1.0, "l3": 14.5}}, "needs parameter 'l4'"),
        ({"fixed": {"l1": 1.0, "l2": 1.0, "l3": 14.5, "l4": 20}}, "both fixed and a design-space axis"),
        ({"fixed": {"l2": 1.0, "l3": 14.5, "l4": 20, "l7": 3}}, "l7"),
        ({"task_max": [1, 5]}, "task_max must have 3 entries"),
        ({"task_max": [1, 0, 5]}, "task_max must be positive"),
        ({"actuator_max": [1, 0.9]}, "actuator_max must have 3 entries"),
        ({"actuator_max": [1, -0.9, "f3"]}, "actuator_max must be positive"),
        ({"design_space": {"l1": [1.0], "theta0": [0.0], "f3": [0.0, 1.0]}}, "axis 'f3' must be positive"),
        ({"workspace": {"x": [0.0], "y": [0.0]}}, "workspace axes must be"),
        ({"constraints": ["l1 + l9 <= 3"]}, "l9"),
        ({"model": "planar-3rpr"}, "model must be a Model instance"),
    ],
)
def test_bad_problems_name_the_offending_value(changes, message):
    with pytest.raises(ValueError, match=message):
        fig5d_problem(**changes)


@pytest.mark.parametrize(
    "changes, message",
    [
        ({"fixed": {"l2": [1.0, 2.0], "l3": 14.5, "l4": 20}}, "l2 must be a single number"),
        ({"actuator_max": [1, [1, 2], "f3"]}, "actuator_max must be a single number"),
        ({"constraints": [5]}, "constraints must be strings or Constraint objects"),
    ],
)
def test_more_bad_problems(changes, message):
    with pytest.raises(ValueError, match=message):
        fig5d_problem(**changes)


def test_constraint_overflow_is_not_an_error():
    # 10 ** 400 overflows to inf: a side that is not finite breaks the constraint (issue 20)
    assert Constraint("l1 <= 10 ** 400")({"l1": [1.0]}).tolist() == [False]
