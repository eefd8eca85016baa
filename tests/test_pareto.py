"""Exact Pareto fronts against the definition applied to every design's GII (exhaustive)."""

from __future__ import annotations

import numpy as np
import pytest

from isoscale import DesignProblem, Grid
from isoscale.grids import Axis
from isoscale.models import get_model
from isoscale.optimizers.evaluator import PairEvaluator
from isoscale.optimizers.pareto import design_costs, pareto


def front_by_definition(problem, cost):
    """Every design that no other beats on both (cost no greater, GII no smaller, one of them
    strictly or, equal in both, a lower index), among allowed designs of GII > 0: O(n^2)."""
    from isoscale.constraints import Expression

    indices = np.arange(problem.size)
    gii = PairEvaluator(problem).over_workspace(indices)[0].value  # (the problem's objective)
    costs = design_costs(problem, Expression(cost), indices)
    allowed = problem.satisfies_constraints(indices) & (gii > 0)
    front = []
    for d in np.flatnonzero(allowed):
        others = allowed & (costs <= costs[d]) & (gii >= gii[d])
        strictly = (costs < costs[d]) | (gii > gii[d]) | (indices < d)
        others[d] = False
        if not np.any(others & strictly):
            front.append(int(d))
    return sorted(front, key=lambda d: (costs[d], d)), gii, costs


def fig5a_like(rng, constraints=(), objective="gii"):
    def values(low, high, n):
        return np.sort(rng.choice(np.arange(low, high, 0.25), n, replace=False))

    return DesignProblem(
        get_model("planar-3rpr"),
        {
            "l1": values(1, 10, 4),
            "l2": values(1, 10, 4),
            "l3": values(1, 10, 3),
            "theta0": [30.0, 60.0, 90.0],
        },
        Grid(
            [Axis.from_num("x", -5, 5, 5), Axis.from_num("y", -5, 5, 5), Axis.from_num("theta", -30, 30, 3)]
        ),
        task_max=[5.0, 25.0, 50.0],
        rotation=30,
        fixed={"l4": 20.0},
        constraints=constraints,
        objective=objective,
    )


def rrr_problem(rng):
    return DesignProblem(
        get_model("planar-rrr"),
        {
            "l1": np.arange(6, 11, 1.0),
            "l2": np.arange(4, 9, 1.0),
            "l3": [0.0, 1.0, 2.0],
            "t3": [0.5, 1.0, 2.0],
        },
        Grid(
            [Axis.from_num("x", -4, 4, 3), Axis.from_num("y", 6, 10, 3), Axis.from_num("theta", -60, 60, 3)]
        ),
        task_max=[1.0, 3.0, 5.0],
        actuator_max=[4.0, 2.0, "t3"],
    )


@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("cost", ["l1 + l2 + l3", "max(l1, l2) * 2 - l3"])
def test_front_equals_the_definition_3rpr(seed, cost):
    problem = fig5a_like(np.random.default_rng(seed))
    result = pareto(problem, cost)
    expected, gii, costs = front_by_definition(problem, cost)
    assert [p.index for p in result.front] == expected
    for point in result.front:
        assert point.value == gii[point.index] and point.cost == costs[point.index]
        assert point.params == problem.params(point.index)
    assert np.all(np.diff([p.cost for p in result.front]) > 0)
    assert np.all(np.diff([p.value for p in result.front]) > 0)
    assert result.nfev < result.brute_force_evaluations


def test_front_with_constraints_ties_and_free_actuators():
    # Integer lengths: many designs share a cost; a free actuator size enters no cost.
    problem = rrr_problem(np.random.default_rng(0))
    result = pareto(problem, "l1 + l2 + l3")
    expected, _, _ = front_by_definition(problem, "l1 + l2 + l3")
    assert [p.index for p in result.front] == expected
    constrained = fig5a_like(np.random.default_rng(4), constraints=["l1 + l2 <= 12"])
    result = pareto(constrained, "l3 + theta0 / 30")
    expected, _, _ = front_by_definition(constrained, "l3 + theta0 / 30")
    assert [p.index for p in result.front] == expected
    assert result.excluded == int((~constrained.satisfies_constraints(np.arange(constrained.size))).sum())


def test_a_cost_of_fixed_parameters_only_is_one_level():
    # Every design costs the same: the front is the GII optimum alone (the lowest index of equals).
    problem = fig5a_like(np.random.default_rng(1))
    result = pareto(problem, "l4 * 2")
    gii = PairEvaluator(problem).global_isotropy(np.arange(problem.size)).gii
    assert [p.index for p in result.front] == [int(np.argmax(gii))]


def test_bad_costs_are_refused_with_the_parameter_named():
    problem = fig5a_like(np.random.default_rng(0))
    with pytest.raises(ValueError, match="unknown parameter in cost"):
        pareto(problem, "l1 + l9")
    with pytest.raises(ValueError, match="not a comparison"):
        pareto(problem, "l1 <= 3")
    with pytest.raises(ValueError, match="is not allowed"):
        pareto(problem, "__import__('os').getcwd()")


def test_designs_without_a_finite_cost_are_left_out():
    problem = fig5a_like(np.random.default_rng(2))
    result = pareto(problem, "1 / (l1 - l1)")
    assert result.front == [] and result.excluded == problem.size and not result.success


def test_the_front_picture_shows_the_front_and_the_optimum():
    from isoscale import plots

    problem = fig5a_like(np.random.default_rng(0))
    result = pareto(problem, "l1 + l2 + l3")
    with plots.offscreen():
        ax = plots.plot_pareto_front(result, labels=3)
    (front,) = [line for line in ax.get_lines() if line.get_gid() == "pareto-front"]
    np.testing.assert_array_equal(front.get_xdata(), [p.cost for p in result.front])
    np.testing.assert_array_equal(front.get_ydata(), [p.value for p in result.front])
    (optimum,) = [line for line in ax.get_lines() if line.get_gid() == "pareto-optimum"]
    assert (optimum.get_xdata()[0], optimum.get_ydata()[0]) == (result.front[-1].cost, result.front[-1].value)
    assert len(ax.texts) == min(3, len(result.front))
    assert ax.get_xlabel() == "cost: l1 + l2 + l3"


def test_pareto_command(tmp_path, capsys):
    import json

    from isoscale.cli.main import main

    study = tmp_path / "study.toml"
    study.write_text(
        """title = "small 3-RPR"
units = { length = "cm" }
[mechanism]
model = "planar-3rpr"
fixed = { l4 = 20 }
[design]
l1 = { min = 2, max = 5, step = 1 }
l2 = { min = 1, max = 3, step = 1 }
l3 = { min = 3, max = 8, step = 1 }
theta0 = [60, 80]
[workspace]
x = { min = -5, max = 5, num = 3 }
y = { min = -5, max = 5, num = 3 }
theta = { min = -30, max = 30, num = 3 }
[task]
max = ["5 N", "25 N", "50 N*cm"]
rotation = 30
"""
    )
    code = main(
        [
            "pareto",
            str(study),
            "--cost",
            "l1 + l2 + l3",
            "--json",
            str(tmp_path / "f.json"),
            "--plot",
            str(tmp_path),
        ]
    )
    out = capsys.readouterr().out
    assert code == 0
    document = json.loads((tmp_path / "f.json").read_text())
    assert {"cost", "front", "nfev", "success", "study"} <= set(document)
    assert {"index", "params", "cost", "value"} == set(document["front"][0])
    assert document["objective"] == "gii"
    assert (tmp_path / "pareto-front.png").stat().st_size > 0
    assert f"{len(document['front'])} designs on the front" in out
    # A cost naming an unknown parameter, or a comparison: bad input, exit 2, nothing written.
    assert main(["pareto", str(study), "--cost", "l1 + l7"]) == 2
    assert "unknown parameter in --cost" in capsys.readouterr().err
    assert main(["pareto", str(study), "--cost", "l1 < 2"]) == 2
    assert main(["pareto", str(study), "--cost", "l1", "--json", str(study)]) == 2
    # A second index instead of a cost; a misspelt one is bad input.
    assert main(["pareto", str(study), "--versus", "capability", "--json", str(tmp_path / "v.json")]) == 0
    versus = json.loads((tmp_path / "v.json").read_text())
    assert versus["versus"] == "capability" and versus["front"]
    assert "versus       capability, maximised with gii" in capsys.readouterr().out
    assert main(["pareto", str(study), "--versus", "capabilty"]) == 2
    with pytest.raises(SystemExit) as exited:  # (argparse: not both)
        main(["pareto", str(study), "--versus", "gci", "--cost", "l1"])
    assert exited.value.code == 2
    assert study.read_text().startswith('title = "small 3-RPR"')


@pytest.mark.parametrize("objective", ["worst_isotropy", "gci", "capability"])
def test_the_front_of_another_objective(objective):
    problem = fig5a_like(np.random.default_rng(5), objective=objective)
    result = pareto(problem, "l1 + l2 + l3")
    expected, values, _ = front_by_definition(problem, "l1 + l2 + l3")
    assert [p.index for p in result.front] == expected and result.objective == objective
    assert [p.value for p in result.front] == [values[d] for d in expected]


def front_of_two(problem, versus):
    """Designs no other beats on both indices (both maximised; equal on both: the lower index wins)."""
    import copy

    from isoscale.objectives import objective_for

    indices = np.arange(problem.size)
    value = PairEvaluator(problem).over_workspace(indices)[0].value
    other = copy.copy(problem)
    other.objective = objective_for(versus, problem.model.relation, 3, 3)
    second = PairEvaluator(other).over_workspace(indices)[0].value
    allowed = problem.satisfies_constraints(indices) & (value > 0) & (second > 0)
    front = []
    for d in np.flatnonzero(allowed):
        others = allowed & (second >= second[d]) & (value >= value[d])
        strictly = (second > second[d]) | (value > value[d]) | (indices < d)
        others[d] = False
        if not np.any(others & strictly):
            front.append(int(d))
    return sorted(front, key=lambda d: (second[d], d)), second


@pytest.mark.parametrize(("objective", "versus"), [("gii", "capability"), ("gci", "box_capability")])
def test_the_front_of_two_indices_equals_the_definition(objective, versus):
    problem = fig5a_like(np.random.default_rng(6), objective=objective)
    result = pareto(problem, versus=versus)
    expected, second = front_of_two(problem, versus)
    assert [p.index for p in result.front] == expected
    assert [p.cost for p in result.front] == [second[d] for d in expected]
    assert result.versus == versus and result.as_dict()["versus"] == versus
    assert result.nfev >= problem.brute_force_evaluations  # (the second index: one exhaustive pass)


def test_a_front_needs_a_cost_or_a_second_index_not_both():
    problem = fig5a_like(np.random.default_rng(0))
    with pytest.raises(ValueError, match="one of them"):
        pareto(problem)
    with pytest.raises(ValueError, match="one of them"):
        pareto(problem, "l1", versus="gci")
    with pytest.raises(ValueError, match="objective must be one of"):
        pareto(problem, versus="capabilty")
