"""Cell culling for the minimum indices (worst_isotropy, capability) and for ``>=`` requirements.

Every result is compared with exhaustive search's (the same design, ties to the lowest flat
index, and value) and must say it ran as cells; pruned cells are re-checked design by design.
"""

import copy

import numpy as np
import pytest
from test_cells import (
    PRUNED_CELL_PROBLEMS,
    _tripod,
    random_3rpr_problem,
    rr_mass_problem,
    rrr_problem,
)
from test_culling import assert_same_optimum

from isoscale import get_model
from isoscale.grids import Axis
from isoscale.objectives import objective_for, requirement_for
from isoscale.optimizers import CellCulling, cell_culling, exhaustive_search, optimize
from isoscale.optimizers.cells import CELL_MODES, capability_kind, required_thresholds
from isoscale.optimizers.engine import CullingEngine, Rounds, RunState
from isoscale.optimizers.evaluator import PairEvaluator
from isoscale.problem import DesignProblem


def _sizes(problem):
    """The relation and sizes an objective or requirement of ``problem`` is made with."""
    model = problem.model
    return model.relation, len(model.task_coordinates), len(model.actuator_coordinates)


def posed(problem, objective, requirements=None):
    """``problem`` with another objective and requirements (the rest shared)."""
    sizes = _sizes(problem)
    changed = copy.copy(problem)
    changed.objective = objective_for(objective, *sizes)
    changed.requirements = tuple(
        requirement_for(name, rule, *sizes) for name, rule in (requirements or {}).items()
    )
    return changed


def index_values(problem, name):
    """Every design's value of the index ``name`` over the workspace (no requirement), by the evaluator."""
    evaluator = PairEvaluator(posed(problem, name), compiled=True)
    return evaluator.over_workspace(np.arange(problem.size))[0].value


def small_delta():
    return DesignProblem(
        get_model("delta"),
        {
            "base_radius": Axis.from_step("base_radius", 0.1, 0.4, 0.06),
            "platform_radius": Axis.from_step("platform_radius", 0.03, 0.09, 0.03),
            "upper_arm": Axis.from_step("upper_arm", 0.2, 0.45, 0.05),
            "forearm": Axis.from_step("forearm", 0.6, 1.0, 0.08),
        },
        {
            "x": Axis.from_num("x", -0.3, 0.3, 3),
            "y": Axis.from_num("y", -0.3, 0.3, 3),
            "z": Axis.from_num("z", -0.9, -0.6, 2),
        },
        task_max=[50, 50, 50],
        actuator_max=[40, 40, 40],
    )


def small_tripod():
    """The tripod example (``ups-legs``) on a coarser grid."""
    study = _tripod()
    problem = study.problem()
    return DesignProblem(
        problem.model,
        {axis.name: axis.values[::3] for axis in problem.design_space.axes},
        problem.workspace,
        task_max=problem.task_max,
        rotation=problem.rotation,
        actuator_max=[float(v) for v in problem.actuator_value],
        fixed=problem.fixed,
    )


def _fig5a_like():
    """Fig. 5a's task on a 104,000-design grid (a coarse pre-pass first)."""
    return DesignProblem(
        get_model("planar-3rpr"),
        {
            **{name: Axis.from_step(name, 0.5, 10, 0.5) for name in ("l1", "l2")},
            "l3": Axis.from_step("l3", 4, 10, 0.5),
            "theta0": Axis.from_step("theta0", 0, 171, 9),
        },
        {
            "x": Axis.from_num("x", -5, 5, 5),
            "y": Axis.from_num("y", -5, 5, 5),
            "theta": Axis.from_num("theta", -30, 30, 3),
        },
        task_max=[1, 5, 10],
        rotation=30,
        fixed={"l4": 20},
    )


PROBLEMS = {
    "3-RPR": lambda: random_3rpr_problem(np.random.default_rng(3)),
    "3-RPR free actuators": lambda: random_3rpr_problem(np.random.default_rng(5), free_actuators=True),
    "RRR": lambda: rrr_problem(np.random.default_rng(1), "down"),
    "RR mass": lambda: rr_mass_problem(np.random.default_rng(0), "up"),
    "Delta": small_delta,
    "tripod": small_tripod,
}
SLOW = ("Delta", "tripod")
CASES = [pytest.param(name, marks=pytest.mark.slow) if name in SLOW else name for name in PROBLEMS]


def _cells_and_exhaustive(problem):
    result = cell_culling(problem)
    assert result.method == "cells"  # not the fall-back to Culling
    assert result.to_dict()["stats"]["method"] == "cells"
    reference = exhaustive_search(problem)
    assert_same_optimum(reference, result)
    return result, reference


@pytest.mark.parametrize("objective", ["worst_isotropy", "capability"])
@pytest.mark.parametrize("name", CASES)
def test_cells_for_a_minimum_index_match_exhaustive_search(name, objective):
    problem = posed(PROBLEMS[name](), objective)
    result, reference = _cells_and_exhaustive(problem)
    values = index_values(problem, objective)
    assert reference.index == int(np.argmax(values)) and reference.fun == values.max() > 0
    assert result.objective == objective
    assert result.interval_evaluations > 0


@pytest.mark.parametrize(
    ("objective", "required", "quantile"),
    [
        ("gii", "capability", 0.6),
        ("worst_isotropy", "capability", 0.8),
        ("capability", "worst_isotropy", 0.7),
        ("gii", "worst_isotropy", 0.9),
        ("capability", "gii", 0.5),
    ],
)
@pytest.mark.parametrize("name", CASES)
def test_cells_with_a_requirement_match_exhaustive_search(name, objective, required, quantile):
    base = PROBLEMS[name]()
    met = index_values(base, required)
    # A threshold between two designs' values: some designs are cut, some not.
    threshold = float(np.quantile(met[met > 0], quantile))
    problem = posed(base, objective, {required: f">= {threshold!r}"})
    result, reference = _cells_and_exhaustive(problem)
    allowed = met >= threshold * (1 - 1e-9)
    assert allowed.any() and not allowed.all()
    values = np.where(allowed, index_values(base, objective), -np.inf)
    assert reference.index == int(np.argmax(values)) and reference.fun == pytest.approx(
        values.max(), rel=1e-12
    )
    unconstrained = index_values(base, objective)
    if not allowed[int(np.argmax(unconstrained))]:  # the requirement moved the optimum
        assert result.index != int(np.argmax(unconstrained))


def test_two_requirements_on_one_index_take_the_higher_threshold():
    base = PROBLEMS["3-RPR"]()
    met = index_values(base, "capability")
    low, high = (float(q) for q in np.quantile(met[met > 0], [0.3, 0.7]))
    problem = posed(base, "gii", {"capability": f">= {high!r}"})
    problem.requirements = (
        *problem.requirements,
        requirement_for("capability", f">= {low!r}", *_sizes(base)),
    )
    assert required_thresholds(problem)[CELL_MODES["capability"]] == pytest.approx(high, rel=1e-8)
    _cells_and_exhaustive(problem)


def test_requirement_thresholds_allow_for_rounding():
    problem = posed(PROBLEMS["3-RPR"](), "gii", {"capability": ">= 0.5", "worst_isotropy": ">= -1"})
    required = required_thresholds(problem)
    assert required[CELL_MODES["gii"]] == -np.inf
    # (the tolerance of Requirement.broken_early, then the margin)
    assert required[CELL_MODES["capability"]] == pytest.approx(0.5 * (1 - 1e-9) * (1 - 1e-10), rel=1e-12)
    assert required[CELL_MODES["worst_isotropy"]] < -1


def test_capability_bound_kinds():
    assert capability_kind(PROBLEMS["3-RPR"]()) == 0  # parallel: sigma_n, the least
    assert capability_kind(PROBLEMS["RRR"]()) == 1  # serial: 1 / sigma_1
    assert capability_kind(PROBLEMS["RR mass"]()) == 1  # mass: 1 / sigma_1


@pytest.mark.parametrize("constrained", [False, True])
def test_a_requirement_none_meets_is_no_feasible_design_with_cells(constrained):
    # (The cells prune every design by the requirement; the answer is then the lowest allowed.)
    base = random_3rpr_problem(np.random.default_rng(3))
    if constrained:  # design 0 not allowed
        middle = float(base.design_space.axes[0].values[1])
        base = random_3rpr_problem(np.random.default_rng(3), constraints=[f"l1 >= {middle!r}"])
    problem = posed(base, "gii", {"capability": ">= 1000"})
    result = cell_culling(problem)
    assert result.method == "cells" and result.interval_evaluations > 0
    reference = exhaustive_search(problem)
    assert not result.success and reference.index == int(
        np.flatnonzero(problem.satisfies_constraints(np.arange(problem.size)))[0]
    )
    assert_same_optimum(reference, result)


@pytest.mark.parametrize("prepass", [True, False])
def test_a_requirement_only_a_few_designs_meet_prunes_without_a_feasible_incumbent(prepass):
    # A threshold only the best 0.1 % of designs meet. Without the pre-pass the first candidate,
    # design 0, breaks it (an incumbent worth 0): the requirement alone prunes the cells.
    base = posed(_fig5a_like(), "gii")
    met = index_values(base, "capability")
    threshold = float(np.quantile(met, 0.999))
    assert prepass or met[0] < threshold
    problem = posed(base, "gii", {"capability": f">= {threshold!r}"})
    result = cell_culling(problem, prepass=prepass)
    assert result.method == "cells" and result.success and result.interval_evaluations > 0
    assert_same_optimum(exhaustive_search(problem), result)
    assert 4 * result.nfev < optimize(problem, "culling", prepass=prepass).nfev


# -- the fall-back -----------------------------------------------------------------------
@pytest.mark.parametrize(
    ("objective", "requirements", "reason"),
    [
        ("gci", {}, "cells bound minimum indices (gii, worst_isotropy, capability), not 'gci'"),
        (
            "manipulability",
            {},
            "cells bound minimum indices (gii, worst_isotropy, capability), not 'manipulability'",
        ),
        (
            "gii",
            {"gci": ">= 0.1"},
            "cells bound minimum indices (gii, worst_isotropy, capability), not the requirement 'gci >= 0.1'",
        ),
        (
            "gii",
            {"capability": "<= 0.05"},
            "cells bound indices from above, not the requirement 'capability <= 0.05'",
        ),
    ],
)
def test_other_objectives_and_requirements_fall_back_to_culling_and_say_why(objective, requirements, reason):
    problem = posed(PROBLEMS["3-RPR"](), objective, requirements)
    result = optimize(problem, "cells")
    assert result.method == f"culling ({reason})"
    assert result.to_dict()["stats"]["method"] == result.method
    assert_same_optimum(exhaustive_search(problem), result)


def test_auto_runs_cells_for_the_minimum_indices_where_the_model_prefers_them():
    problem = posed(PROBLEMS["3-RPR"](), "worst_isotropy", {"capability": ">= 0.01"})
    assert optimize(problem).method == "cells"


# -- pruned cells re-checked -------------------------------------------------------------
def _pruned(problem, threshold, required):
    solver = CellCulling(problem)
    evaluator = PairEvaluator(problem, compiled=True)
    probes = CullingEngine(problem, evaluator, Rounds()).start(RunState())
    solver._search(probes, threshold, required, trace=100_000)
    return solver.pruned_cells


def _inside(cell, shape):
    n = len(shape)
    lo, hi = cell[:n].astype(int), cell[n : 2 * n].astype(int)
    return tuple(slice(a, b + 1) for a, b in zip(lo, hi, strict=True))


@pytest.mark.parametrize("name", list(PRUNED_CELL_PROBLEMS))
@pytest.mark.parametrize("objective", ["worst_isotropy", "capability"])
@pytest.mark.parametrize("above", [1.0, 1.5])
def test_every_design_of_every_pruned_cell_is_below_its_bound(name, objective, above):
    # The incumbent at the optimum, then forced 50 % above it; no requirement.
    problem = posed(PRUNED_CELL_PROBLEMS[name](), objective)
    values = index_values(problem, objective).reshape(problem.design_space.shape)
    best = values.max()
    cells = _pruned(problem, above * best, required_thresholds(problem))
    assert len(cells) > 10
    for cell in cells:
        bound, inside = cell[-1], values[_inside(cell, values.shape)]
        assert bound < above * best and inside.max() <= bound, (cell, inside.max())


@pytest.mark.parametrize("name", list(PRUNED_CELL_PROBLEMS))
@pytest.mark.parametrize("required", ["gii", "worst_isotropy", "capability"])
def test_every_design_of_a_cell_pruned_by_a_requirement_breaks_it(name, required):
    # The objective prunes nothing (threshold 0): every pruned cell is the requirement's.
    base = PRUNED_CELL_PROBLEMS[name]()
    met = index_values(base, required)
    threshold = float(np.quantile(met[met > 0], 0.6))
    problem = posed(base, "gii", {required: f">= {threshold!r}"})
    cells = _pruned(problem, 0.0, required_thresholds(problem))
    assert len(cells) > 10
    met = met.reshape(base.design_space.shape)
    for cell in cells:
        bound, inside = cell[-1], met[_inside(cell, met.shape)]
        assert bound < threshold and inside.max() <= bound, (cell, inside.max())
