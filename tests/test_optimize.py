"""The optimiser protocol: isoscale.optimize by method name, callbacks, stopping early."""

import ast
from pathlib import Path

import pytest
from test_culling import fig5a_problem

import isoscale
from isoscale import IntermediateResult, optimize
from isoscale.optimizers import METHOD_NAMES, METHODS

SRC = Path(isoscale.__file__).parent


@pytest.fixture(scope="module")
def problem():
    return fig5a_problem(step=1.0, theta_step=10.0)


def test_every_method_by_name_gives_the_same_optimum(problem):
    results = {name: optimize(problem, name) for name in METHOD_NAMES}
    assert set(results) == {"auto", "culling", "cells", "exhaustive"}
    assert results["auto"].method == "cells" and results["culling"].method == "culling"
    reference = isoscale.exhaustive_search(problem)
    for result in results.values():
        assert result.index == reference.index and result.fun == pytest.approx(reference.fun, rel=1e-12)
        assert result.success
    assert isoscale.cull(problem).index == reference.index


@pytest.mark.parametrize("method", list(METHODS))
def test_the_callback_sees_every_iteration(problem, method):
    seen = []
    result = optimize(problem, method, callback=seen.append)
    assert seen and all(isinstance(state, IntermediateResult) for state in seen)
    assert [s.nit for s in seen] == sorted(s.nit for s in seen) and seen[-1].nit == result.nit
    assert seen[-1].fun == pytest.approx(result.fun) and seen[-1].x == result.x
    assert all(0 < s.nfev <= result.nfev for s in seen)


@pytest.mark.parametrize("method", list(METHODS))
def test_a_callback_that_stops_after_the_first_iteration_returns_the_incumbent(problem, method):
    seen = []

    def stop(state):
        seen.append(state)
        raise StopIteration

    result = optimize(
        problem, method, callback=stop, **({"chunk_size": 64} if method == "exhaustive" else {})
    )
    (state,) = seen
    assert not result.success and "stopped by the callback" in result.message
    assert result.x == state.x and result.fun == pytest.approx(state.fun) and result.index == state.index
    if method == "exhaustive":  # only the first chunk was searched
        assert result.nfev == 64 * problem.workspace.size


def test_unknown_method_and_options_are_clear_errors(problem):
    with pytest.raises(ValueError, match="unknown optimisation method 'cullin'; did you mean 'culling'"):
        optimize(problem, "cullin")
    with pytest.raises(TypeError, match="max_candidates"):
        optimize(problem, "exhaustive", max_candidates=3)


def test_library_errors_name_no_command_line_flag():
    # messages of the library (everything but the command line) never tell the user of a flag
    for path in SRC.rglob("*.py"):
        if "cli" in path.parts:
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Raise) and node.exc is not None:
                source = ast.unparse(node.exc)
                assert "--" not in source.replace("'--'", ""), f"{path}: {source}"


def test_the_optimisers_name_no_model():
    names = set()
    for cls in map(isoscale.models.model_class, isoscale.models.model_names()):
        names |= {cls.name, cls.__name__}
        if cls.name == "urdf":
            model = cls(Path(__file__).resolve().parents[1] / "examples" / "arm.urdf", "base_link", "flange")
        elif cls.name == "ups-legs":
            model = cls(base=[[0.0, 0.0, 0.0]], platform=[[0.0, 0.0, 0.1]])
        elif cls.name == "legs":
            model = cls(legs=[{"base": [0, 0, 0], "platform": [0, 0, 0.1], "actuator": "rod"}], task=["f_z"])
        else:
            model = cls(joints=[{"type": "R", "a": 1.0}]) if cls.study_entries else cls()
        function = model.compiled()
        if function is not None:
            names.add(function[0].py_func.__name__)
    assert len(names) >= 12
    for path in (SRC / "optimizers").glob("*.py"):
        text = path.read_text(encoding="utf-8")
        found = sorted(name for name in names if name in text)
        assert not found and "_kernels" not in text, (path.name, found)


def test_culling_counts_its_evaluations_as_the_callback_last_saw_them(problem):
    seen = []
    result = optimize(problem, "culling", callback=seen.append)
    assert seen[-1].nfev == result.nfev  # the result's own record pass is not counted


def test_a_stop_at_an_infeasible_incumbent_does_not_analyse_the_whole_space(problem):
    def stop(state):
        raise StopIteration

    result = optimize(problem, "culling", prepass=False, callback=stop)
    assert not result.success and result.infeasible is None


@pytest.mark.parametrize("method", list(METHODS))
def test_a_run_builds_its_fused_problem_once_and_keeps_the_best_designs_record(problem, method, monkeypatch):
    import numpy as np

    from isoscale.optimizers import _fused

    built = []
    fused_problem = _fused.fused_problem
    monkeypatch.setattr(_fused, "fused_problem", lambda p: built.append(p) or fused_problem(p))
    result = optimize(problem, method)
    assert sum(p is problem for p in built) == 1  # (a pre-pass's sub-grid is a problem of its own)
    # The record at every pose is the run's: as the design evaluated again, to rounding.
    params = {name: result.x[name] for name in problem.model.design_names}
    again = isoscale.evaluate_design(
        problem.model, params, problem.workspace, *problem.scalings(result.index)
    )
    assert result.fun == pytest.approx(again.gii, rel=1e-9)
    np.testing.assert_allclose(result.local_isotropy, again.local_isotropy, rtol=1e-9, atol=1e-12)
