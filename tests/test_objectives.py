"""Every objective's optimum, with Culling, equals exhaustive search's and a NumPy reference's."""

from __future__ import annotations

import json

import numpy as np
import pytest

from isoscale import DesignProblem, Grid
from isoscale.evaluation import normalized_design_matrices
from isoscale.grids import Axis
from isoscale.models import get_model
from isoscale.numerics.indices import global_index
from isoscale.numerics.isotropy import SINGULAR_RTOL
from isoscale.objectives import OBJECTIVES
from isoscale.optimizers import cull, exhaustive_search, optimize


def planar_3rpr(objective="gii", requirements=(), seed=0, size=(5, 4, 4, 3)):
    rng = np.random.default_rng(seed)

    def values(low, high, n):
        return np.sort(rng.choice(np.arange(low, high, 0.25), n, replace=False))

    n1, n2, n3, n4 = size
    return DesignProblem(
        get_model("planar-3rpr"),
        {
            "l1": values(1, 10, n1),
            "l2": values(1, 10, n2),
            "l3": values(1, 10, n3),
            "theta0": values(30, 120, n4),
        },
        Grid(
            [Axis.from_num("x", -5, 5, 5), Axis.from_num("y", -5, 5, 5), Axis.from_num("theta", -30, 30, 3)]
        ),
        task_max=[5.0, 25.0, 50.0],
        rotation=30,
        actuator_max=[1.0, 2.0, 1.5],
        fixed={"l4": 20.0},
        objective=objective,
        requirements=requirements,
    )


def planar_rrr(objective="gii", requirements=()):
    return DesignProblem(
        get_model("planar-rrr"),
        {"l1": [7.0, 8.0, 9.0, 10.0], "l2": [5.0, 6.0, 7.0], "l3": [0.5, 1.5], "t3": [0.5, 1.0, 2.0]},
        Grid(
            [Axis.from_num("x", -4, 4, 3), Axis.from_num("y", 6, 10, 3), Axis.from_num("theta", -60, 60, 3)]
        ),
        task_max=[1.0, 3.0, 5.0],
        actuator_max=[4.0, 2.0, "t3"],
        objective=objective,
        requirements=requirements,
    )


def reference_values(problem, name):
    """Every design's index value, by NumPy from the normalised matrices (no optimiser code)."""
    return numpy_index(problem, name, np.arange(problem.size))


def best_of(values, allowed=None):
    values = np.where(allowed, values, -np.inf) if allowed is not None else values
    return int(np.argmax(values))  # the first of equal maxima: the lowest index


@pytest.mark.parametrize("name", OBJECTIVES)
@pytest.mark.parametrize("make", [planar_3rpr, planar_rrr], ids=["3rpr", "rrr-free-actuators"])
def test_each_objective_culling_equals_exhaustive_and_numpy(make, name):
    problem = make(name)
    culled, exhaustive = cull(problem), exhaustive_search(problem)
    assert (culled.index, culled.fun) == (exhaustive.index, exhaustive.fun)
    assert culled.objective == name
    if name != "gci":  # (a mean's bound prunes late: on small problems Culling is no cheaper)
        assert culled.nfev < exhaustive.nfev
    reference = reference_values(problem, name)
    assert exhaustive.fun == pytest.approx(reference.max(), rel=1e-9)
    assert reference[exhaustive.index] == pytest.approx(reference.max(), rel=1e-9)
    # The result still says the GII of the design it found.
    assert culled.best.gii == pytest.approx(reference_values(problem, "gii")[culled.index], rel=1e-9)


@pytest.mark.parametrize("name", ["gci", "worst_isotropy", "capability"])
def test_objectives_with_the_prepass(name):
    problem = planar_3rpr(name, seed=3, size=(12, 10, 10, 18))  # 21,600 designs: a coarse pre-pass first
    culled, exhaustive = cull(problem), exhaustive_search(problem)
    assert problem.size >= 20_000
    assert (culled.index, culled.fun) == (exhaustive.index, exhaustive.fun)


@pytest.mark.parametrize(
    ("objective", "requirements"),
    [
        ("gii", {"capability": ">= 0.042"}),
        ("gii", {"worst_isotropy": ">= 0.085", "box_capability": ">= 0.04"}),
        ("gci", {"capability": "<= 0.045", "gci": ">= 0.12"}),
        ("capability", {"gii": ">= 0.08"}),
    ],
)
def test_requirements_prune_exactly(objective, requirements):
    # (Thresholds about the median of each index over this design space: 1 actuator N for 5 to
    # 25 N of task, so capabilities near 0.04.)
    problem = planar_3rpr(objective, requirements)
    culled, exhaustive = cull(problem), exhaustive_search(problem)
    assert (culled.index, culled.fun) == (exhaustive.index, exhaustive.fun)
    values = reference_values(problem, objective)
    allowed = np.ones(problem.size, dtype=bool)
    for name, rule in requirements.items():
        operator, threshold = rule[:2], float(rule[2:])
        met = reference_values(problem, name)
        allowed &= met >= threshold if operator == ">=" else met <= threshold
    assert allowed.any() and not allowed.all()  # (the requirements decide something)
    assert exhaustive.index == best_of(values, allowed)


def test_a_requirement_no_design_meets_is_no_feasible_design():
    problem = planar_3rpr("gii", {"capability": ">= 1000"})
    result = optimize(problem, "culling")
    assert not result.success and result.fun == 0.0


def test_cells_and_auto_run_culling_for_other_objectives():
    problem = planar_3rpr("gci")
    result = optimize(problem, "cells")
    assert result.method == (
        "culling (cells bound minimum indices (gii, worst_isotropy, capability), not 'gci')"
    )
    assert result.index == exhaustive_search(problem).index
    assert optimize(problem).method.startswith("culling")


def test_results_say_the_objective_and_the_actuator_sizing():
    result = cull(planar_3rpr("worst_isotropy"))
    best = result.to_dict()["best"]
    assert best["objective"] == "worst_isotropy" and best["objective_value"] == result.fun
    assert best["gii"] == result.best.gii <= result.fun
    assert best["actuator_scale"] == pytest.approx(1 / best["box_capability"])
    assert set(best["needed"]) == {"f1", "f2", "f3"}


def test_bad_objectives_and_requirements():
    with pytest.raises(ValueError, match="objective must be one of"):
        planar_3rpr("gcj")
    with pytest.raises(ValueError, match="requirement on 'capability' must be a string '>= number'"):
        planar_3rpr("gii", {"capability": "> 1"})
    with pytest.raises(ValueError, match="requirement on 'capabilty'"):
        planar_3rpr("gii", {"capabilty": ">= 1"})


STUDY = """title = "small 3-RPR"
units = {{ length = "cm" }}
[mechanism]
model = "planar-3rpr"
fixed = {{ l4 = 20 }}
[design]
l1 = {{ min = 2, max = 5, step = 1 }}
l2 = {{ min = 1, max = 3, step = 1 }}
l3 = {{ min = 3, max = 8, step = 1 }}
theta0 = [60, 80]
[workspace]
x = {{ min = -5, max = 5, num = 3 }}
y = {{ min = -5, max = 5, num = 3 }}
theta = {{ min = -30, max = 30, num = 3 }}
[task]
max = ["5 N", "25 N", "50 N*cm"]
rotation = 30
[actuators]
max = ["1 N", "1 N", "1 N"]
{extra}
"""


def write_study(tmp_path, extra):
    path = tmp_path / "study.toml"
    path.write_text(STUDY.format(extra=extra))
    return path


def test_study_objective_and_requirements(tmp_path, capsys):

    from isoscale.cli.main import main
    from isoscale.studies import load_study

    path = write_study(tmp_path, '[optimizer]\nobjective = "gci"\n[requirements]\ncapability = ">= 0.04"')
    study = load_study(path)
    assert (study.objective, study.requirements) == ("gci", {"capability": ">= 0.04"})
    assert main(["optimize", str(path), "--quiet", "--json", str(tmp_path / "r.json")]) == 0
    out = capsys.readouterr().out
    document = json.loads((tmp_path / "r.json").read_text())
    assert document["best"]["objective"] == "gci"
    assert f"objective    gci = {document['best']['objective_value']:.4f}" in out
    assert "actuators    fall short: the task needs" in out
    assert document["study"]["requirements"] == {"capability": ">= 0.04"}
    reference = exhaustive_search(study.problem())
    assert document["best"]["index"] == reference.index and document["best"]["capability"] >= 0.04


def test_a_requirement_none_meets_exits_3_counting_it(tmp_path, capsys):

    from isoscale.cli.main import main

    path = write_study(tmp_path, '[requirements]\ncapability = ">= 1"')
    assert main(["optimize", str(path), "--quiet", "--json", str(tmp_path / "r.json")]) == 3
    infeasible = json.loads((tmp_path / "r.json").read_text())["stats"]["infeasible"]
    assert infeasible["requirement"] > 0 and infeasible["feasible"] == 0
    assert "break a requirement" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        ('[optimizer]\nobjective = "gcj"', "optimizer.objective"),
        (
            "[requirements]\ncapability = 1",
            "requirements.capability: requirement on 'capability' must be a string",
        ),
        ('[requirements]\ncapabilty = ">= 1"', "requirements.capabilty"),
    ],
)
def test_bad_objective_or_requirement_in_a_study_exits_2(tmp_path, capsys, extra, message):
    from isoscale.cli.main import main

    assert main(["validate", str(write_study(tmp_path, extra))]) == 2
    assert message in capsys.readouterr().err


ROOT = __import__("pathlib").Path(__file__).resolve().parents[1]
#: A study of every built-in model (the mass matrix's from the paper's Table 1).
EVERY_MODEL = [
    "examples/fig5a.toml",
    "examples/rpr.toml",
    "src/isoscale/reproduction/studies/eq42.toml",
    "src/isoscale/reproduction/studies/table1-light-i.toml",
    "examples/puma-6r.toml",
    "examples/redundant-7r.toml",
    "examples/urdf-arm.toml",
    "examples/tripod.toml",
    "examples/hexapod.toml",
    "examples/delta.toml",
]


def numpy_index(problem, name, indices):
    """Each design's index value by NumPy's SVD of the normalised matrices (no optimiser code)."""
    designs, actuators = problem.designs(indices)
    s_j = actuators[:, :, None] * np.eye(actuators.shape[1])
    matrices, valid = normalized_design_matrices(
        problem.model, designs, problem.poses, problem.task_scaling, s_j
    )
    sigma = np.linalg.svd(matrices, compute_uv=False)
    singular = np.any(sigma[..., -1] <= SINGULAR_RTOL * sigma[..., 0], axis=-1)
    if name == "gii":
        with np.errstate(invalid="ignore", divide="ignore"):  # (an unreachable pose: zeros)
            values = np.where(valid.all(-1), sigma[..., -1].min(-1) / sigma[..., 0].max(-1), 0.0)
    else:
        values = global_index(name, matrices, problem.model.relation, valid)
    return np.where(singular, 0.0, values)


@pytest.mark.parametrize("path", EVERY_MODEL, ids=lambda p: p.rsplit("/", 1)[-1])
def test_every_index_of_every_model_against_numpy(path):
    import dataclasses

    from isoscale.optimizers.evaluator import PairEvaluator
    from isoscale.studies import load_study

    study = load_study(ROOT / path)
    rng = np.random.default_rng(0)
    size = study.problem().size
    indices = np.sort(rng.choice(size, size=min(size, 12), replace=False))
    for name in OBJECTIVES:
        problem = dataclasses.replace(study, objective=name).problem()
        values = PairEvaluator(problem).over_workspace(indices)[0].value
        reference = numpy_index(problem, name, indices)
        assert (values > 0).any(), f"{path}: no feasible design among the sample"
        # (Task-space poses go through the inverse kinematics: both paths agree to its tolerance.)
        np.testing.assert_allclose(values, reference, rtol=1e-7, atol=1e-12, err_msg=f"{path}: {name}")


@pytest.mark.parametrize("name", ["worst_isotropy", "gci"])
def test_other_objectives_by_blocks_and_a_resumed_checkpoint(tmp_path, name):

    problem = planar_3rpr(name, {"capability": ">= 0.035"})
    reference = exhaustive_search(problem)
    path = tmp_path / "run.json"
    first = cull(problem, checkpoint=path, block_size=50)
    resumed = cull(problem, checkpoint=path, block_size=50)
    assert (first.index, first.fun) == (resumed.index, resumed.fun) == (reference.index, reference.fun)
    assert resumed.resumed == resumed.blocks > 1
    # The checkpoint of another objective (or without the requirement) is refused, not reused.
    other = planar_3rpr("gii", {"capability": ">= 0.035"})
    with pytest.raises(ValueError, match="belongs to another run"):
        cull(other, checkpoint=path, block_size=50)
    assert json.loads(path.read_text())["format"] == "isoscale-checkpoint"


@pytest.fixture
def user_index():
    from isoscale.numerics.indices import INDICES

    yield "isotropy_squared"
    INDICES.pop("isotropy_squared", None)


def test_a_registered_index_is_an_objective_and_a_requirement(user_index):
    from isoscale.numerics.indices import register_index

    register_index(
        user_index, lambda sigma: (sigma[..., -1] / sigma[..., 0]) ** 2, "(sigma_min / sigma_max)^2"
    )
    squared, worst = cull(planar_3rpr(user_index)), cull(planar_3rpr("worst_isotropy"))
    # A monotone function of the local isotropy: the same design, its value squared.
    assert squared.index == worst.index and squared.fun == pytest.approx(worst.fun**2, rel=1e-12)
    assert squared.index == exhaustive_search(planar_3rpr(user_index)).index
    required = cull(planar_3rpr("gii", {user_index: f">= {worst.fun**2 * 0.99}"}))
    assert (
        required.index
        == exhaustive_search(planar_3rpr("gii", {user_index: f">= {worst.fun**2 * 0.99}"})).index
    )


def test_an_installed_index_is_loaded_by_its_entry_point(user_index, monkeypatch):
    import importlib.metadata

    loaded = []

    class Point:
        name, value = user_index, "someone_else.indices:squared"

        def load(self):
            loaded.append(self.name)
            return lambda sigma: (sigma[..., -1] / sigma[..., 0]) ** 2

    def entry_points(group):
        return [Point()] if group == "isoscale.indices" else []

    monkeypatch.setattr(importlib.metadata, "entry_points", entry_points)
    result = cull(planar_3rpr(user_index))
    assert loaded == [user_index] and result.objective == user_index
    with pytest.raises(ValueError, match="objective must be one of"):
        planar_3rpr("not_installed_anywhere")


def test_register_index_refuses_built_in_and_bad_names():
    from isoscale.numerics.indices import register_index

    with pytest.raises(ValueError, match="built in"):
        register_index("gci", lambda sigma: sigma[..., 0])
    with pytest.raises(ValueError, match="identifier other than 'gii'"):
        register_index("gii", lambda sigma: sigma[..., 0])
    with pytest.raises(ValueError, match="identifier"):
        register_index("my index", lambda sigma: sigma[..., 0])


def test_a_study_of_one_design_reports_its_objective_and_sizing(tmp_path, capsys):

    from isoscale import load_study
    from isoscale.cli.main import main

    one = (
        STUDY.replace("l1 = {{ min = 2, max = 5, step = 1 }}", "l1 = 4")
        .replace("l2 = {{ min = 1, max = 3, step = 1 }}", "l2 = 2")
        .replace("l3 = {{ min = 3, max = 8, step = 1 }}", "l3 = 6")
        .replace("theta0 = [60, 80]", "theta0 = 80")
    )
    path = tmp_path / "one.toml"
    path.write_text(one.format(extra='[optimizer]\nobjective = "gci"'))
    assert main(["optimize", str(path), "--quiet", "--json", str(tmp_path / "r.json")]) == 0
    best = json.loads((tmp_path / "r.json").read_text())["best"]
    problem = load_study(path).problem()
    assert problem.size == 1
    assert best["objective_value"] == pytest.approx(numpy_index(problem, "gci", np.array([0]))[0], rel=1e-12)
    assert best["objective_value"] > best["gii"]  # (a mean of local isotropies, the GII a ratio of extremes)
    assert best["actuator_scale"] > 0 and "actuators    fall short" in capsys.readouterr().out
    # A requirement the one design breaks: no feasible design, counted as such (exit 3).
    path.write_text(one.format(extra='[requirements]\ncapability = ">= 1"'))
    assert main(["optimize", str(path), "--quiet", "--json", str(tmp_path / "r.json")]) == 3
    infeasible = json.loads((tmp_path / "r.json").read_text())["stats"]["infeasible"]
    assert (infeasible["requirement"], infeasible["singular"], infeasible["unreachable"]) == (1, 0, 0)


@pytest.mark.parametrize("name", ["gci", "worst_isotropy", "manipulability"])
def test_evaluate_prints_the_study_objective(tmp_path, capsys, name):
    from isoscale import load_study
    from isoscale.cli.main import main

    path = write_study(tmp_path, f'[optimizer]\nobjective = "{name}"')
    argv = ["evaluate", str(path), "--set", "l1=4", "--set", "l2=2", "--set", "l3=6", "--set", "theta0=80"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    problem = load_study(path).problem({"l1": 4, "l2": 2, "l3": 6, "theta0": 80})
    value = numpy_index(problem, name, np.array([0]))[0]
    assert value > 0
    assert f"  objective    {name} = {value:.4f}\n" in out
    assert main([*argv, "--json", str(tmp_path / "e.json")]) == 0
    design = json.loads((tmp_path / "e.json").read_text())["design"]
    assert design["objective"] == name and design["objective_value"] == pytest.approx(value, rel=1e-12)
    capsys.readouterr()
    # A requirement the design breaks: the value still, and a warning.
    path.write_text(
        STUDY.format(extra=f'[optimizer]\nobjective = "{name}"\n[requirements]\ncapability = ">= 1"')
    )
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert f"  objective    {name} = {value:.4f}\n" in out
    assert "  warning      the design breaks a requirement of the study (capability >= 1)" in out


def test_evaluate_of_a_gii_study_prints_no_objective_line(tmp_path, capsys):
    from isoscale.cli.main import main

    path = write_study(tmp_path, "")
    assert (
        main(["evaluate", str(path), "--set", "l1=4", "--set", "l2=2", "--set", "l3=6", "--set", "theta0=80"])
        == 0
    )
    out = capsys.readouterr().out
    assert "objective" not in out and "  GII          " in out
    argv = ["evaluate", str(path), "--set", "l1=4", "--set", "l2=2", "--set", "l3=6", "--set", "theta0=80"]
    assert main([*argv, "--json", str(tmp_path / "e.json")]) == 0
    design = json.loads((tmp_path / "e.json").read_text())["design"]
    assert design["objective"] == "gii" and design["objective_value"] == design["gii"]
