"""Culling agrees with exhaustive search: same design, same GII, far fewer evaluations."""

import sys
from pathlib import Path
from unittest import mock

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from terminal import Terminal, screen

from isoscale import get_model
from isoscale.grids import Axis, Grid
from isoscale.optimizers import Culling, cull, engine, exhaustive_search
from isoscale.problem import DesignProblem
from isoscale.reproduction import published_designs

WORKSPACES = {
    "planar-3rpr": {"x": (-5, 5), "y": (-5, 5), "theta": (-30, 30)},
    "planar-rrr": {"x": (-5, 5), "y": (5, 15), "theta": (-180, 180)},
    "planar-rpr": {"x": (-5, 5), "y": (5, 15), "theta": (-180, 180)},
    "planar-rr": {"x": (-5, 5), "y": (5, 15)},
}
LENGTH_RANGES = {
    "l1": (0.0, 12.0),
    "l2": (0.0, 12.0),
    "l3": (0.0, 12.0),
    "l": (0.0, 10.0),
    "theta0": (-180.0, 180.0),
    "l4": (15.0, 25.0),
    "link_mass": (1.0, 30.0),
    "actuator_mass": (10.0, 100.0),
}


def axis_values(draw, low, high, most):
    values = draw(
        st.lists(
            st.floats(low, high, allow_nan=False).map(lambda v: round(v, 2)),
            min_size=1,
            max_size=most,
            unique=True,
        )
    )
    return sorted(values)


@st.composite
def problems(draw):
    name = draw(st.sampled_from(sorted(WORKSPACES)))
    options = {"branch": draw(st.sampled_from(["up", "down"]))} if name in ("planar-rrr", "planar-rr") else {}
    model = get_model(name, **options)
    axes, fixed = [], {}
    for parameter in model.design_names:
        low, high = LENGTH_RANGES[parameter]
        if parameter in ("l4", "link_mass", "actuator_mass") and draw(st.booleans()):
            fixed[parameter] = draw(st.floats(low, high))
        else:
            axes.append(Axis.from_values(parameter, axis_values(draw, low, high, 5)))
    actuator_max = []
    for k, _ in enumerate(model.actuator_coordinates):
        if draw(st.booleans()):
            free = f"s{k}"
            axes.append(Axis.from_values(free, axis_values(draw, 0.1, 5.0, 3)))
            actuator_max.append(free)
        else:
            actuator_max.append(draw(st.floats(0.1, 5.0)))
    workspace = {
        coordinate: Axis.from_num(coordinate, low, high, draw(st.integers(1, 3)))
        for coordinate, (low, high) in WORKSPACES[name].items()
    }
    n = len(model.task_coordinates)
    task_max = draw(st.lists(st.floats(0.1, 10.0), min_size=n, max_size=n))
    rotation = draw(st.one_of(st.none(), st.floats(-90, 90)))
    constraints = []
    names = [axis.name for axis in axes]
    if "l1" in names and "l2" in names and draw(st.booleans()):
        constraints.append(f"l1 + l2 <= {draw(st.floats(4, 20)):.1f}")
    return DesignProblem(model, Grid(axes), workspace, task_max, rotation, actuator_max, fixed, constraints)


def assert_same_optimum(reference, result):
    assert result.index == reference.index
    assert result.x == reference.x
    assert result.fun == pytest.approx(reference.fun, rel=1e-12, abs=0)
    assert result.success == reference.success


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(problems(), st.booleans())
def test_culling_matches_exhaustive_search(problem, paper):
    reference = exhaustive_search(problem)
    result = cull(problem, paper=paper)
    if reference.index < 0:  # every design violates the constraints: a result that says so
        for found in (reference, result):
            assert not found.success and found.nfev == 0 and found.infeasible.constraint == problem.size
            assert "no design satisfies the constraints" in found.message
        return
    assert_same_optimum(reference, result)
    assert result.nfev <= reference.nfev + result.candidates * problem.workspace.size


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(problems())
def test_culling_with_prepass_matches_exhaustive_search(problem):
    try:
        reference = exhaustive_search(problem)
    except ValueError:
        return
    # Make even these small problems take the coarse pre-pass.
    with mock.patch.object(engine, "_PREPASS_MIN_DESIGNS", 4):
        assert_same_optimum(reference, cull(problem))


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(problems())
def test_numpy_and_compiled_paths_agree(problem):
    try:
        compiled = exhaustive_search(problem, compiled=True)
    except ValueError:
        return
    numpy_path = exhaustive_search(problem, compiled=False)
    assert numpy_path.fun == pytest.approx(compiled.fun, rel=1e-9, abs=1e-12)
    assert_same_optimum(numpy_path, cull(problem, compiled=False))


def fig5a_problem(step=1.0, theta_step=5.0):
    return DesignProblem(
        get_model("planar-3rpr"),
        {
            "l1": Axis.from_step("l1", 1, 10, step),
            "l2": Axis.from_step("l2", 1, 10, step),
            "l3": Axis.from_step("l3", 1, 10, step),
            "theta0": Axis.from_step("theta0", 0, 179, theta_step),
        },
        {
            "x": Axis.from_num("x", -5, 5, 5),
            "y": Axis.from_num("y", -5, 5, 5),
            "theta": Axis.from_num("theta", -30, 30, 5),
        },
        task_max=[1, 5, 10],
        rotation=30,
        fixed={"l4": 20},
    )


def test_fig5a_on_a_coarse_grid_is_exact_and_cheap():
    problem = fig5a_problem()
    reference = exhaustive_search(problem)
    result = cull(problem)
    assert_same_optimum(reference, result)
    published = published_designs()["fig5a"]
    assert result.x["theta0"] == pytest.approx(published.params["theta0"], abs=5)
    assert result.fun == pytest.approx(published.gii, abs=0.005)
    assert result.nfev < 0.05 * result.brute_force_evaluations
    assert result.survivors[-1] == 0 and len(result.survivors) == result.nit + 1
    assert result.best.worst_poses["sigma_min"].keys() == {"x", "y", "theta"}


def test_constraints_are_never_evaluated():
    problem = fig5a_problem()
    constrained = DesignProblem(
        problem.model,
        problem.design_space,
        problem.workspace,
        [1, 5, 10],
        30,
        fixed={"l4": 20},
        constraints=["l1 + l2 + l3 <= 12"],
    )
    result = exhaustive_search(constrained)
    allowed = constrained.satisfies_constraints(np.arange(constrained.size)).sum()
    assert result.nfev == allowed * constrained.workspace.size
    assert result.x["l1"] + result.x["l2"] + result.x["l3"] <= 12
    assert_same_optimum(result, cull(constrained))


def test_infeasible_everywhere_reports_failure():
    # Links far too short for the workspace: every design is infeasible.
    problem = DesignProblem(
        get_model("planar-rrr"),
        {"l1": [1.0, 2.0], "l2": [1.0, 2.0], "l3": [0.5]},
        {"x": [-5.0, 5.0], "y": [5.0, 15.0], "theta": [0.0]},
        [1, 1, 1],
    )
    result = cull(problem)
    assert not result.success and result.fun == 0.0 and "no feasible design" in result.message
    assert result.index == exhaustive_search(problem).index == 0


def test_progress_display(capsys, monkeypatch):
    monkeypatch.setattr(sys, "stderr", Terminal())  # the live line is for a terminal
    result = cull(fig5a_problem(step=3), progress=True)
    last = screen(sys.stderr.getvalue())[-2]
    assert last.startswith(f"culling: 100.0 % of designs decided, 0 survivors | best GII {result.fun:.4f} | ")
    assert last.endswith(" elapsed")
    monkeypatch.setattr(sys, "stderr", Terminal())
    cull(fig5a_problem(step=3))
    assert sys.stderr.getvalue() == ""


@pytest.mark.parametrize(
    "options, message",
    [
        ({"max_candidates": 0}, "max_candidates"),
        ({"chunk_size": 0}, "chunk_size"),
    ],
)
def test_bad_options(options, message):
    with pytest.raises(ValueError, match=message):
        Culling(fig5a_problem(step=3), **options)


def test_a_compiled_kernel_defined_inside_a_function_takes_the_uncached_entry():
    from numba import njit

    from isoscale.models import PlanarRRR
    from isoscale.models.planar_serial import kernel as _kernels
    from isoscale.optimizers import _fused
    from isoscale.optimizers.evaluator import PairEvaluator

    @njit
    def mirrored_rrr(design, pose, options, out):  # a user's own compiled matrix function
        return _kernels.planar_rrr(design, pose, options, out)

    class MyArm(PlanarRRR):
        name = "my-arm"

        def compiled(self):
            return mirrored_rrr, np.array([-1.0])

    problem = DesignProblem(
        MyArm(),
        {"l1": [6.0, 8.0, 10.0], "l2": [6.0, 8.0], "l3": [0.0, 1.0]},
        {"x": [-5.0, 5.0], "y": [5.0, 15.0], "theta": [0.0, 90.0]},
        [1, 3, 5],
        actuator_max=[4, 2, 1],
    )
    evaluator = PairEvaluator(problem)
    # not importable by name: compiled in each process, with the same results
    assert (
        evaluator.compiled and not evaluator.cached and evaluator._kernel is _fused.normalized_pairs_uncached
    )
    assert_same_optimum(exhaustive_search(problem, compiled=False), cull(problem))


def test_prepass_whose_sub_grid_misses_every_allowed_design():
    # 20,000 designs take the pre-pass; its sub-grid (every other l) lacks the one allowed design.
    problem = DesignProblem(
        get_model("planar-rpr"),
        {"l": Axis.from_step("l", 0, 19999, 1)},
        {"x": [0.0], "y": [10.0], "theta": [0.0, 90.0]},
        [1, 3, 5],
        constraints=["l >= 19999"],
    )
    assert cull(problem).index == exhaustive_search(problem).index == 19999


@pytest.mark.parametrize(
    "requirements",
    [{}, {"worst_isotropy": ">= 0.115"}, {"gii": "<= 0.06"}, {"gci": ">= 0.22"}],
)
def test_candidates_rated_on_a_sample_of_a_large_workspace_keep_the_optimum(requirements):
    # 3,087 poses (more than 1,024): a candidate is rated on 512 of them first, unless a
    # requirement could hold over the workspace and not on the sample ("<=", a mean).
    problem = DesignProblem(
        get_model("planar-rrr"),
        {name: Axis.from_num(name, 2, 10, 7) for name in ("l1", "l2", "l3")},
        {"x": Axis.from_num("x", -5, 5, 21), "y": Axis.from_num("y", 5, 15, 21), "theta": [-60.0, 0.0, 60.0, 120.0, 180.0, 240.0, 300.0]},
        [1, 1, 3],
        requirements=requirements,
    )  # fmt: skip
    assert problem.workspace.size == 3087
    result, reference = cull(problem), exhaustive_search(problem)
    assert_same_optimum(reference, result)
    sampled = not requirements or "worst_isotropy" in requirements
    rated_whole = result.stats()["candidates"] * problem.workspace.size
    assert (result.nfev < rated_whole) == sampled, (result.nfev, rated_whole)


CACHED_KERNEL_PROBE = """
import numpy as np
from isoscale import DesignProblem
from isoscale.optimizers import cull, exhaustive_search
from isoscale.optimizers.evaluator import PairEvaluator
from user_models import CompiledPointMass

problem = DesignProblem(CompiledPointMass(), {"k1": np.linspace(0.5, 2, 16), "k2": [1.0, 1.5]},
                        {"x": [0.0, 1.0], "y": [0.0, 1.0]}, [1, 1])
evaluator = PairEvaluator(problem)
result, reference = cull(problem), exhaustive_search(problem, compiled=False)
assert result.index == reference.index and abs(result.fun - reference.fun) < 1e-12, (result, reference)
print(evaluator.cached, sum(evaluator._kernel.stats.cache_hits.values()))
"""


@pytest.mark.slow
def test_a_users_kernel_importable_by_name_is_cached_on_disk_across_processes(tmp_path):
    import os
    import subprocess
    import sys

    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path), "PYTHONPATH": str(Path(__file__).parent)}
    runs = [
        subprocess.run([sys.executable, "-c", CACHED_KERNEL_PROBE], capture_output=True, text=True, env=env)
        for _ in range(2)
    ]
    assert all(run.returncode == 0 for run in runs), [run.stderr[-2000:] for run in runs]
    first, second = (run.stdout.split() for run in runs)
    assert first[0] == second[0] == "True"  # the same fused path as the built-in models
    assert int(first[1]) == 0 and int(second[1]) >= 1  # compiled once, then loaded from the cache
    assert list((tmp_path / "isoscale" / "fused").glob("isoscale_fused_user_models_point_mass_kernel_*.py"))


def test_the_cached_entry_is_renamed_when_a_helper_of_the_kernel_changes(tmp_path, monkeypatch):
    import importlib
    import sys

    from isoscale import codegen
    from isoscale.optimizers import _fused

    (tmp_path / "entry_helpers.py").write_text(
        "from numba import njit\n\n@njit\ndef helper(x):\n    return x\n"
    )
    (tmp_path / "entry_kernel.py").write_text(
        "from numba import njit\nfrom entry_helpers import helper\n\n"
        "@njit\ndef kernel(design, pose, options, out):\n    out[0, 0] = helper(design[0])\n    return True\n"
    )
    monkeypatch.syspath_prepend(str(tmp_path))

    def digest():
        for name in ("entry_kernel", "entry_helpers"):
            sys.modules.pop(name, None)
        return codegen._sources(_fused.FUSED, importlib.import_module("entry_kernel").kernel.py_func)

    before = digest()
    (tmp_path / "entry_helpers.py").write_text(
        "from numba import njit\n\n@njit\ndef helper(x):\n    return 2 * x\n"
    )
    assert digest() != before  # an edited helper names a new entry: no stale cached code


@pytest.mark.slow
@pytest.mark.parametrize("name", ["ToyRedundantArm", "ToyRedundantDrive"])
def test_the_fused_pass_serves_non_square_and_larger_matrices(name):
    import user_models

    from isoscale.optimizers.evaluator import PairEvaluator

    model = getattr(user_models, name)()
    problem = DesignProblem(
        model,
        {"a": Axis.from_num("a", 0.1, 2.0, 6), "b": Axis.from_num("b", -1.0, 1.0, 5)},
        {"x": Axis.from_num("x", -1.0, 1.0, 4), "y": Axis.from_num("y", 0.0, 1.0, 3)},
        [1.0] * len(model.task_coordinates),
        actuator_max=[2.0] * len(model.actuator_coordinates),
    )
    compiled, numpy_path = PairEvaluator(problem, compiled=True), PairEvaluator(problem, compiled=False)
    assert compiled.compiled and compiled.cached and not numpy_path.compiled
    designs, poses = np.arange(problem.size), np.arange(problem.workspace.size)
    got, expected = compiled.at_poses(designs, poses), numpy_path.at_poses(designs, poses)
    np.testing.assert_array_equal(got[2], expected[2])
    if name == "ToyRedundantArm":
        assert 0 < expected[2].sum() < expected[2].size  # some pairs invalid
    np.testing.assert_allclose(got[0], expected[0], rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(got[1], expected[1], rtol=1e-12)
    assert_same_optimum(exhaustive_search(problem, compiled=False), cull(problem))
