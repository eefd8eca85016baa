"""The public surface: lazy names of the package, what a command imports, problem-form calls."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import isoscale
from isoscale import optimizers
from isoscale.certification import certify_gii
from isoscale.evaluation import evaluate_design, problem_design
from isoscale.studies import units

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
HEAVY = ("numba", "pint", "matplotlib", "dask")

# Runs in a fresh interpreter: the command line (or nothing), then which of the modules named
# in its first argument it imported.
_PROBE = """
import json, sys
modules = json.loads(sys.argv[1])
if sys.argv[2:]:
    from isoscale.cli.main import main
    try:
        code = main(sys.argv[2:])
    except SystemExit as done:  # argparse's --help
        code = done.code
else:
    import isoscale
    code = 0
print(json.dumps({"code": code, "imported": [m for m in modules if m in sys.modules]}))
"""


def _imported(
    *arguments: str, env: dict[str, str] | None = None, modules: tuple[str, ...] = HEAVY
) -> list[str]:
    """The ``modules`` (and NumPy, without ``arguments``) that the command ``arguments`` imports."""
    probed = (*modules, "numpy") if not arguments else modules
    run = subprocess.run(
        [sys.executable, "-c", _PROBE, json.dumps(probed), *arguments],
        capture_output=True,
        text=True,
        env=os.environ | (env or {}),
        check=False,
    )
    assert run.returncode == 0, run.stderr
    report = json.loads(run.stdout.splitlines()[-1])
    assert report["code"] == 0, run.stdout
    return report["imported"]


def test_import_isoscale_imports_no_heavy_dependency():
    assert _imported() == []  # not even NumPy: the public names load on first use


def test_help_imports_no_heavy_dependency():
    assert _imported("--help") == []


def test_validate_imports_no_pint_once_the_units_are_known(tmp_path):
    # The first validate asks Pint and keeps its answers in the cache folder; the second reads
    # them. (validate imports Numba: its run-time estimate asks Numba's cache what would compile.)
    env = {"XDG_CACHE_HOME": str(tmp_path)}
    first = _imported("validate", str(EXAMPLES / "fig5a.toml"), env=env)
    assert "pint" in first and "matplotlib" not in first
    second = _imported("validate", str(EXAMPLES / "fig5a.toml"), env=env)
    assert [m for m in second if m != "numba"] == []


def test_a_run_imports_its_own_model_only():
    # The built-in models load on first use, the pictures' data only for --plot and the paper's
    # tables only for the commands that show them: a 3-RPR study's run imports none of those.
    others = tuple(
        f"isoscale.models.{name}"
        for name in ("delta", "legs", "planar_serial.rrr", "serial_chain", "ups_legs")
    )
    imported = _imported(
        "validate",
        str(EXAMPLES / "fig5a.toml"),
        modules=(*others, "isoscale.models.planar_3rpr", "isoscale.visuals", "isoscale.reproduction"),
    )
    assert imported == ["isoscale.models.planar_3rpr"]


def test_built_in_models_are_registered_under_their_names():
    for name in isoscale.models.model_names():
        cls = isoscale.models.model_class(name)
        assert cls.name == name and getattr(isoscale.models, cls.__name__) is cls
    with pytest.raises(AttributeError, match="no attribute 'Tripod'"):
        isoscale.models.Tripod


def test_public_names_load_on_first_use_and_are_the_modules_objects():
    assert sorted(isoscale.__all__) == sorted(isoscale._MODULES)
    for name in isoscale.__all__:
        module = sys.modules.get(f"isoscale{isoscale._MODULES[name]}") or __import__(
            f"isoscale{isoscale._MODULES[name]}", fromlist=[name]
        )
        assert getattr(isoscale, name) is getattr(module, name), name
    assert set(isoscale.__all__) <= set(dir(isoscale))
    assert isoscale.CellCulling is optimizers.CellCulling and isoscale.cell_culling is optimizers.cell_culling
    with pytest.raises(AttributeError, match="no attribute 'nonexistent'"):
        isoscale.nonexistent
    namespace: dict[str, object] = {}
    exec("from isoscale import *", namespace)
    assert {"CellCulling", "cell_culling", "evaluate_design"} <= set(namespace)


def _rpr_problem():
    """A small RPR problem with free actuator sizes (S_J depends on the design)."""
    return isoscale.DesignProblem(
        isoscale.get_model("planar-rpr"),
        {"l": np.linspace(1, 4, 4), "t1": [0.5, 1.0, 2.0], "f2": [0.5, 1.5]},
        {"x": np.linspace(5, 10, 4), "y": np.linspace(-3, 3, 4), "theta": np.linspace(-40, 40, 3)},
        task_max=[1, 3, 5],
        rotation=20,
        actuator_max=["t1", "f2", 1],
    )


def test_evaluate_design_takes_a_problem_and_a_design():
    problem = _rpr_problem()
    index = 17
    params, *_ = problem_design(problem, index)
    old = evaluate_design(
        problem.model, params, problem.workspace, *problem.scalings(index), labels=problem.params(index)
    )
    by_index = evaluate_design(problem, index)
    by_name = isoscale.evaluate_design(problem, problem.params(index))
    for new in (by_index, by_name):
        assert new.to_dict() == old.to_dict()
        assert np.array_equal(new.local_isotropy, old.local_isotropy) and np.array_equal(new.poses, old.poses)
    # a design off the grid, by name: the same as the five-argument form with its own S_J
    off = {"l": 2.5, "t1": 0.7, "f2": 1.1}
    new = evaluate_design(problem, off)
    old = evaluate_design(
        problem.model, {"l": 2.5}, problem.workspace, problem.task_scaling,
        isoscale.joint_scaling([0.7, 1.1, 1]), labels=off,
    )  # fmt: skip
    assert new.to_dict() == old.to_dict()


def test_the_problem_form_matches_an_optimum():
    problem = _rpr_problem()
    result = isoscale.optimize(problem, method="exhaustive")
    by_name, by_index = evaluate_design(problem, result.x), evaluate_design(problem, result.index)
    assert by_name.to_dict() == by_index.to_dict()
    # (the search's record comes from the compiled pass: the same design, rounded otherwise)
    assert by_name.params == result.x and by_name.worst_poses == result.best.worst_poses
    assert by_name.gii == pytest.approx(result.fun, rel=1e-12)


def test_problem_designs_are_checked():
    problem = _rpr_problem()
    with pytest.raises(ValueError, match="outside the design space"):
        problem_design(problem, problem.size)
    with pytest.raises(ValueError, match="missing \\['f2'\\]"):
        problem_design(problem, {"l": 1, "t1": 1})
    with pytest.raises(ValueError, match="'ll'"):
        problem_design(problem, {"ll": 1, "t1": 1, "f2": 1})
    with pytest.raises(TypeError, match="takes no workspace"):
        evaluate_design(problem, 0, problem.workspace)  # type: ignore[call-overload]
    with pytest.raises(TypeError, match="needs all five"):
        evaluate_design(problem.model, {"l": 1.0})  # type: ignore[call-overload]


def test_certify_gii_takes_a_problem_and_a_design():
    from isoscale.models import Planar3RPR

    class NumPyOnly(Planar3RPR):  # the NumPy cell pass: nothing to compile for this test
        def compiled_enclosure(self):
            return None

    # test_certification's small box around the Fig. 5a optimum
    problem = isoscale.DesignProblem(
        NumPyOnly(),
        {"l1": [4.75], "l2": [1.75], "l3": [7.75], "theta0": [77]},
        {"x": np.linspace(-5, -3, 3), "y": np.linspace(3, 5, 3), "theta": np.linspace(-30, -20, 3)},
        task_max=[1, 5, 10],
        rotation=30,
        fixed={"l4": 20},
    )
    params = {"l1": 4.75, "l2": 1.75, "l3": 7.75, "theta0": 77, "l4": 20}
    old = certify_gii(problem.model, params, problem.workspace, *problem.scalings(0), tolerance=1e-2)
    assert old.success
    assert certify_gii(problem, 0, tolerance=1e-2).to_dict() == old.to_dict()
    assert isoscale.certify_gii(problem, params, tolerance=1e-2).to_dict() == old.to_dict()


def test_pint_answers_are_kept_and_read_back(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.setattr(units, "_ANSWERS", units._Answers())
    study_units = units.StudyUnits({"length": "cm"})
    assert study_units.convert("50 N*cm", "torque") == 50.0
    assert units.convert_quantity(2.0, "m", "cm") == 200.0
    units.save_answers()  # (as parse_study does once it has read a study)
    (path,) = (tmp_path / "isoscale" / "units").glob("pint-*.json")
    kept = json.loads(path.read_text())
    assert kept == {
        "base\nlength\ncm": True,
        "convert\n50 N*cm\nN*cm": 50.0,
        "unit\nN*cm": True,
        "to\n2.0\nm\ncm": 200.0,
    }
    # a new process's view: the same answers without asking Pint
    monkeypatch.setattr(units, "_ANSWERS", units._Answers())
    monkeypatch.setattr(units, "_registry", lambda: pytest.fail("Pint was asked"))
    assert units.StudyUnits({"length": "cm"}).convert("50 N*cm", "torque") == 50.0
    assert units.convert_quantity(2.0, "m", "cm") == 200.0
    # errors are never kept: Pint says what is wrong each time
    monkeypatch.undo()
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.setattr(units, "_ANSWERS", units._Answers())
    with pytest.raises(ValueError, match="is not a torque"):
        units.StudyUnits({"length": "cm"}).convert("50 N", "torque")
    units.save_answers()
    assert "convert\n50 N\nN*cm" not in json.loads(path.read_text())


def test_a_malformed_answers_file_is_ignored(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.setattr(units, "_ANSWERS", units._Answers())
    metres = units.StudyUnits().convert("5 cm", "length")
    units.save_answers()
    (path,) = (tmp_path / "isoscale" / "units").glob("pint-*.json")
    path.write_text("[not json")
    monkeypatch.setattr(units, "_ANSWERS", units._Answers())
    assert units.StudyUnits().convert("5 cm", "length") == metres == pytest.approx(0.05)
    units.save_answers()
    assert json.loads(path.read_text()) == {"convert\n5 cm\nm": metres, "unit\ncm": True}


def test_the_answers_file_is_bounded_and_a_forged_value_is_not_used(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.setattr(units, "_MAX_ANSWERS", 3)
    monkeypatch.setattr(units, "_ANSWERS", units._Answers())
    for magnitude in (1.0, 2.0, 3.0, 4.0):
        assert units.convert_quantity(magnitude, "m", "cm") == 100 * magnitude
    units.save_answers()
    (path,) = (tmp_path / "isoscale" / "units").glob("pint-*.json")
    assert json.loads(path.read_text()) == {"to\n4.0\nm\ncm": 400.0}  # started over at the bound
    path.write_text('{"to\\n4.0\\nm\\ncm": NaN}')
    monkeypatch.setattr(units, "_ANSWERS", units._Answers())
    assert units.convert_quantity(4.0, "m", "cm") == 400.0  # Pint asked again, not NaN


def test_one_formatter_of_named_values():
    from isoscale.formatting import format_values

    values = {"l1": 4.75, "theta0": 77.0, "ratio": 0.5, "leg_max": 1e30}
    assert format_values(values, ".4g", skip=("leg_max",)) == "l1=4.75 theta0=77 ratio=0.5"
    units = {"l1": "cm", "theta0": "deg", "ratio": "", "leg_max": "cm"}
    assert format_values(values, units=units, no_limit=1e30) == (
        "l1 = 4.75 cm, theta0 = 77 deg, ratio = 0.5, leg_max = no limit"
    )
    study = isoscale.load_study(EXAMPLES / "fig5a.toml")
    assert study.format_values({"l1": 4.75, "theta0": 77}) == "l1 = 4.75 cm, theta0 = 77 deg"
