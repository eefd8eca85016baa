"""Study files and the command line, end to end."""

import json
import os
import subprocess
import sys
import types
from pathlib import Path

import pytest

from isoscale import files
from isoscale.cli.main import main
from isoscale.reproduction import paper_design, published_designs
from isoscale.studies import StudyError, load_study, parse_study, parse_variation

HERE = Path(__file__).parent
EXAMPLES = HERE.parent / "examples"
SMALL = HERE / "studies" / "small.toml"
BAD = sorted((HERE / "studies" / "bad").glob("*.toml"))


def test_the_catalogue_has_at_least_30_bad_studies():
    assert len(BAD) >= 30


@pytest.mark.parametrize("path", BAD, ids=[p.stem for p in BAD])
def test_bad_study_exits_2_naming_the_key(path, capsys):
    expected = path.read_text().splitlines()[0].removeprefix("# expect: ")
    # --import: some name a model module beside them whose errors are only found by importing it
    assert main(["validate", "--import", str(path)]) == 2
    err = capsys.readouterr().err
    assert str(path) in err and expected in err, err
    assert "Traceback" not in err and err.count("\n") == 1  # one paragraph


def test_bad_study_in_optimize_also_exits_2(capsys):
    assert main(["optimize", str(BAD[0]), "--quiet"]) == 2
    assert "Traceback" not in capsys.readouterr().err


def test_missing_file(capsys):
    assert main(["validate", "no/such/study.toml"]) == 2
    assert "no such study file" in capsys.readouterr().err


def run_example(name, tmp_path, capsys):
    out = tmp_path / f"{name}.json"
    assert main(["optimize", str(EXAMPLES / f"{name}.toml"), "--json", str(out), "--quiet"]) == 0
    printed = capsys.readouterr().out
    return json.loads(out.read_text()), printed


def check_contract(document):
    for key in ("params", "gii", "sigma_min", "sigma_max", "worst_poses"):
        assert key in document["best"]
    for key in ("designs", "poses", "evaluations", "brute_force_evaluations", "seconds"):
        assert key in document["stats"]
    assert document["study"]["mechanism"]["model"]


def test_fig5a_example_end_to_end(tmp_path, capsys):
    document, printed = run_example("fig5a", tmp_path, capsys)
    check_contract(document)
    published = published_designs()["fig5a"]
    assert document["best"]["gii"] == pytest.approx(published.gii, abs=0.002)
    assert document["best"]["params"] == {**published.params, "l4": 20.0}
    assert document["stats"]["designs"] == 11_520_000 and document["stats"]["poses"] == 847
    assert document["stats"]["evaluations"] < 0.0025 * document["stats"]["brute_force_evaluations"]
    assert "GII          0.1585" in printed
    # quantities were converted into the study's units: "50 N*cm" -> 50
    assert document["study"]["task"]["max"] == [5.0, 25.0, 50.0]


def test_rpr_example_end_to_end(tmp_path, capsys):
    document, _ = run_example("rpr", tmp_path, capsys)
    check_contract(document)
    best, published = document["best"], published_designs()["rpr"]
    assert best["gii"] == pytest.approx(published.gii, abs=0.002)
    assert best["params"]["l"] == published.params["l"]
    assert best["params"]["t1"] == pytest.approx(published.params["t1"], rel=0.10)
    assert best["params"]["f2"] == pytest.approx(published.params["f2"], rel=0.10)


def test_quantities_in_any_unit_give_the_same_entry():
    text = SMALL.read_text()
    a = parse_study_text(text.replace("max = [1, 5, 10]", 'max = ["1 N", "5 N", "0.1 N*m"]'))
    b = parse_study_text(text.replace("max = [1, 5, 10]", 'max = ["1 N", "5 N", "10 N*cm"]'))
    assert a.task_max == pytest.approx(b.task_max) and a.task_max[2] == pytest.approx(10.0)
    c = parse_study_text(text.replace("fixed = { l4 = 20 }", 'fixed = { l4 = "0.2 m" }'))
    assert c.fixed["l4"] == pytest.approx(20.0)


@pytest.mark.parametrize(
    "entry, value, message",
    [
        # Pint reads "Nm" as number_meter (km/kg): never taken as newton metres, but named and fixed.
        (2, "30 Nm", "task.max[2] (tau_k): '30 Nm' is not a torque: 'Nm' is read as number_meter"),
        (2, "30 Nm", "for newton metres write '30 N*m'"),
        (2, "30 nm", "'nm' is read as nanometer (a length); for newton metres write '30 N*m'"),
        (2, "2 kNm", "for kilonewton metres write '2 kN*m'"),
        (2, "5 mNm", "for millinewton metres write '5 mN*m'"),
        (2, "5 Ncm", "cannot read '5 Ncm': 'Ncm' is not a unit; for newton centimetres write '5 N*cm'"),
        (2, "5 kg*cm", "'kg' is read as kilogram (a mass); for kilograms-force write '5 kgf*cm'"),
        (2, "5 kgcm", "for kilogram-force centimetres write '5 kgf*cm'"),
        (2, "5 kgf-cm", "products of units are written with '*'; write '5 kgf*cm'"),
        (2, "5 N m", "products of units are written with '*'; write '5 N*m'"),
        (2, "5 kgf", "'kgf' is a force; a torque is a force times a length; for example '5 kgf*cm'"),
        (2, "5 lbf", "for example '5 lbf*in'"),
        (2, "5 oz*in", "for ounces-force write '5 ozf*in'"),
        (2, "10 N", "for example '10 N*cm'"),  # the study's length unit
        (
            0,
            "5 lb",
            "task.max[0] (f_i): '5 lb' is not a force: 'lb' is read as pound (a mass); for pounds-force write '5 lbf'",
        ),
        (0, "5 kg", "for kilograms-force write '5 kgf'"),
        (0, "5 " + "x" * 300, "cannot read '5 " + "x" * 78 + "'... (222 more) as a number or quantity"),
    ],
)
def test_common_unit_spellings_get_a_suggestion(entry, value, message, tmp_path, capsys):
    values = ["1", "5", "10"]
    values[entry] = f'"{value}"'
    study = tmp_path / "units.toml"
    study.write_text(SMALL.read_text().replace("max = [1, 5, 10]", f"max = [{', '.join(values)}]"))
    assert main(["validate", str(study)]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1, err


def test_unit_suggestions_are_never_taken_silently():
    # What converts is what was written: "kgf" is a force, "N*m" a torque, "nm" a length.
    text = SMALL.read_text()
    study = parse_study_text(text.replace("max = [1, 5, 10]", 'max = ["1 kgf", "5 N", "0.1 N*m"]'))
    assert study.task_max == pytest.approx((9.80665, 5.0, 10.0))
    study = parse_study_text(text.replace("fixed = { l4 = 20 }", 'fixed = { l4 = "2e8 nm" }'))
    assert study.fixed["l4"] == pytest.approx(20.0)


def test_mass_defaults_keep_their_physical_value():
    text = """
[mechanism]
model = "planar-rr"
[design]
l1 = 0.079
l2 = 0.087
[workspace]
x = [-0.05, 0.05]
y = [0.05, 0.15]
[task]
max = [1, 1]
"""
    study = parse_study_text(text)  # SI: 10 g/cm = 1 kg/m, 50 g = 0.05 kg
    assert study.fixed["link_mass"] == pytest.approx(1.0) and study.fixed["actuator_mass"] == pytest.approx(
        0.05
    )


def parse_study_text(text):
    import tomllib

    return parse_study(tomllib.loads(text), "inline")


def test_evaluate_one_design(tmp_path, capsys):
    out = tmp_path / "one.json"
    args = ["evaluate", str(EXAMPLES / "fig5a.toml"), "--json", str(out)]
    published = published_designs()["fig5a"]
    for name, value in published.params.items():
        args += ["--set", f"{name}={value:g}"]
    assert main(args) == 0
    document = json.loads(out.read_text())
    assert document["design"]["gii"] == pytest.approx(0.1585, abs=5e-5)
    # the example is the shipped study's settings: the same number as `isoscale paper-design`
    assert document["design"]["gii"] == pytest.approx(paper_design("fig5a").evaluate().gii, rel=1e-12)
    assert document["design"]["params"] == {**published.params, "l4": 20.0}
    assert document["design"]["worst_poses"]["sigma_min"].keys() == {"x", "y", "theta"}
    assert document["design"]["feasible"] is True and document["design"]["status"] == "feasible"


@pytest.mark.parametrize(
    "sets, message",
    [
        (["l1=4.75"], "have several values in [design]; give each with --set NAME=VALUE"),
        (["l9=1"], "l9"),
        (["l1"], "expected NAME=VALUE"),
        (["l1=4.75 N"], "'4.75 N' is not a length"),
        (["l1=lots"], "cannot read 'lots'"),
    ],
)
def test_evaluate_errors(sets, message, capsys):
    args = ["evaluate", str(EXAMPLES / "fig5a.toml")]
    for item in sets:
        args += ["--set", item]
    assert main(args) == 2
    assert message in capsys.readouterr().err


@pytest.mark.parametrize(
    "value, message",
    [
        (
            "t1=5 Ncm",
            "design value 't1=5 Ncm': cannot read '5 Ncm': 'Ncm' is not a unit; for newton centimetres write '5 N*cm'",
        ),
        ("t1=5 Nm", "design value 't1=5 Nm': '5 Nm' is not a torque: 'Nm' is read as number_meter"),
    ],
)
def test_evaluate_suggests_units_too(value, message, capsys):
    assert main(["evaluate", str(EXAMPLES / "rpr.toml"), "--set", value]) == 2
    assert message in capsys.readouterr().err


def test_sweep_along_a_task_value(tmp_path, capsys):
    out = tmp_path / "sweep.json"
    assert main(["sweep", str(SMALL), "--vary", "task.max[2]=1:10:3:log", "--json", str(out), "--quiet"]) == 0
    document = json.loads(out.read_text())
    assert [round(v, 6) for v in document["variations"][0]["values"]] == [1.0, 3.162278, 10.0]
    assert len(document["results"]) == 3 and all(0 < r["gii"] <= 1 for r in document["results"])


@pytest.mark.parametrize(
    "text, message",
    [
        ("task.max[2]", "expected PATH=START"),
        ("task.max[9]=1:2:3", "not in the study file"),
        ("task.mux=1,2", "not in the study file"),
        ("task.max[2]=1:2", "START:STOP:NUM"),
        ("task.max[2]=0:2:3:log", "log spacing"),
        ("task..max=1,2", "cannot read"),
    ],
)
def test_sweep_errors(text, message, capsys):
    assert main(["sweep", str(SMALL), "--vary", text, "--quiet"]) == 2
    assert message in capsys.readouterr().err


def test_validate_and_models(capsys):
    assert main(["validate", str(SMALL)]) == 0
    assert "valid" in capsys.readouterr().out
    assert main(["models"]) == 0
    out = capsys.readouterr().out
    for name in ("planar-3rpr", "planar-rrr", "planar-rpr", "planar-rr"):
        assert name in out
    assert "tau_k (torque, N*m)" in out


def test_json_is_written_atomically(tmp_path, monkeypatch):
    target = tmp_path / "result.json"
    target.write_text('{"old": true}')

    def interrupted(source, destination):
        raise KeyboardInterrupt

    monkeypatch.setattr(files.os, "replace", interrupted)
    with pytest.raises(KeyboardInterrupt):
        files.write_json(target, {"new": 1})
    assert json.loads(target.read_text()) == {"old": True}
    assert list(tmp_path.iterdir()) == [target]  # no temporary file left


def test_study_error_is_a_value_error():
    with pytest.raises(StudyError, match="no such study file"):
        load_study("missing.toml")
    assert issubclass(StudyError, ValueError)
    assert parse_variation("design.l1.max=5,6").values.tolist() == [5.0, 6.0]


def test_optimize_and_evaluate_write_pictures(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    folder = tmp_path / "pictures"
    assert main(["optimize", str(EXAMPLES / "rpr.toml"), "--quiet", "--plot", str(folder)]) == 0
    names = sorted(p.name for p in folder.iterdir())
    assert names == ["ellipses.png", "isotropy.png", "mechanism.png"]
    assert all((folder / n).stat().st_size > 10_000 for n in names)
    assert oct((folder / names[0]).stat().st_mode & 0o644) == oct(0o644)
    sweep = tmp_path / "sweep"
    assert main(["sweep", str(SMALL), "--vary", "task.max[2]=1,10", "--quiet", "--plot", str(sweep)]) == 0
    assert (sweep / "sweep.png").exists()


def test_plot_folder_that_is_a_file(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    target = tmp_path / "file"
    target.write_text("")
    assert main(["optimize", str(SMALL), "--quiet", "--plot", str(target)]) == 2
    assert "is not a folder" in capsys.readouterr().err


def test_json_target_is_checked_before_the_work(tmp_path, capsys):
    assert main(["optimize", str(SMALL), "--quiet", "--json", str(tmp_path / "missing" / "r.json")]) == 2
    assert "does not exist" in capsys.readouterr().err
    assert main(["optimize", str(SMALL), "--quiet", "--json", str(tmp_path)]) == 2
    assert "is a folder" in capsys.readouterr().err


def test_a_users_model_by_import_path(tmp_path, capsys):
    study = user_study(tmp_path, SMALL_USER_STUDY + '[constraints]\nwhere = ["k1 <= k2"]\n')
    out = tmp_path / "mine.json"
    assert main(["optimize", str(study), "--quiet", "--json", str(out)]) == 0
    best = json.loads(out.read_text())["best"]
    assert best["params"] == {"k1": 2.0, "k2": 2.0} and best["gii"] == pytest.approx(1.0)
    assert "model        point-mass" in capsys.readouterr().out


@pytest.mark.parametrize("name", ["53-os-system", "54-builtins-exec", "55-os-makedirs"])
@pytest.mark.parametrize("command", ["validate", "optimize"])
def test_a_study_naming_a_dangerous_callable_runs_nothing(name, command, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)  # where the named callables would write
    assert main([command, str(HERE / "studies" / "bad" / f"{name}.toml")]) == 2
    assert "nothing was imported" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_validate_names_the_module_a_user_model_imports(tmp_path, capsys):
    folder = tmp_path / "shared"
    folder.mkdir()
    (folder / "colleague_models.py").write_text(
        (HERE / "user_models.py").read_text(encoding="utf-8"), encoding="utf-8"
    )
    study = folder / "study.toml"
    study.write_text(
        SMALL_USER_STUDY.replace("user_models:make", "colleague_models:PlanarPointMass"), encoding="utf-8"
    )
    # found beside the study file, without PYTHONPATH; a Model subclass is named directly
    assert main(["validate", "--import", str(study)]) == 0
    out = capsys.readouterr().out
    assert "module colleague_models" in out and str(folder / "colleague_models.py") in out


SMALL_USER_STUDY = """
[mechanism]
model = "user_models:make"
[design]
k1 = [1, 2, 3]
k2 = [2, 4]
[workspace]
x = [0, 1]
y = [0, 1]
[task]
max = [1, 1]
"""
USER_MODELS = (HERE / "user_models.py").read_text(encoding="utf-8")


def forget_module(monkeypatch, name):
    """Let a test import module ``name`` afresh; whatever ``sys.modules`` held comes back after it."""
    monkeypatch.setitem(sys.modules, name, None)
    del sys.modules[name]


def marker_code(marker):
    """Module code that leaves ``marker`` behind when it runs."""
    return f"import pathlib\npathlib.Path({str(marker)!r}).write_text('ran')\n"


def user_study(folder, text, module="point_mass_models", prefix=""):
    """The study ``text`` in ``folder``, its model tests/user_models.py beside it as ``module``."""
    (folder / f"{module}.py").write_text(prefix + USER_MODELS, encoding="utf-8")
    study = folder / "study.toml"
    study.write_text(text.replace("user_models:make", f"{module}:make"), encoding="utf-8")
    return study


@pytest.mark.parametrize("command", ["validate", "optimize"])
def test_a_module_elsewhere_on_sys_path_is_refused_before_it_is_imported(
    command, tmp_path, monkeypatch, capsys
):
    elsewhere, marker, folder = tmp_path / "elsewhere", tmp_path / "ran.txt", tmp_path / "study"
    elsewhere.mkdir()
    folder.mkdir()
    (elsewhere / "marker_models.py").write_text(marker_code(marker) + USER_MODELS)
    monkeypatch.syspath_prepend(str(elsewhere))  # importable by name, but not beside the study
    forget_module(monkeypatch, "marker_models")
    study = folder / "study.toml"
    study.write_text(SMALL_USER_STUDY.replace("user_models:make", "marker_models:make"))
    assert main([command, str(study)]) == 2
    err = capsys.readouterr().err
    assert "'marker_models:make' is refused: no module 'marker_models' in the study's folder" in err
    assert "nothing was imported" in err and "entry-point group 'isoscale.models'" in err
    assert not marker.exists() and "marker_models" not in sys.modules


@pytest.mark.parametrize("spec", ["antigravity:x", "this:s"])
def test_standard_library_modules_are_refused_and_never_imported(spec, tmp_path):
    study = tmp_path / "study.toml"
    study.write_text(SMALL_USER_STUDY.replace("user_models:make", spec))
    probe = (
        "import sys\nfrom isoscale.cli.main import main\n"
        f"code = main(['optimize', {str(study)!r}, '--quiet'])\n"
        "print(code, [name for name in ('antigravity', 'this') if name in sys.modules])\n"
    )
    env = {**os.environ, "BROWSER": "true"}  # were antigravity imported, it would open no browser
    run = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, env=env, timeout=300)
    assert run.stdout.splitlines()[-1] == "2 []", run.stdout + run.stderr
    assert f"{spec!r} is refused" in run.stderr and "nothing was imported" in run.stderr


def test_the_module_beside_the_study_is_imported_not_a_same_named_one(tmp_path, monkeypatch):
    elsewhere, marker, folder = tmp_path / "elsewhere", tmp_path / "ran.txt", tmp_path / "study"
    elsewhere.mkdir()
    folder.mkdir()
    (elsewhere / "twin_models.py").write_text(marker_code(marker) + USER_MODELS)
    monkeypatch.syspath_prepend(str(elsewhere))  # first on sys.path, so a plain import would take it
    forget_module(monkeypatch, "twin_models")
    study = user_study(folder, SMALL_USER_STUDY, "twin_models")
    out = tmp_path / "r.json"
    assert main(["optimize", str(study), "--quiet", "--json", str(out)]) == 0
    best = json.loads(out.read_text())["best"]
    assert best["params"] == {"k1": 2.0, "k2": 2.0} and best["gii"] == pytest.approx(1.0)
    assert not marker.exists() and sys.modules["twin_models"].__file__ == str(folder / "twin_models.py")


def test_a_module_imported_under_that_name_is_never_replaced(tmp_path, monkeypatch, capsys):
    held = types.ModuleType("held_models")
    held.__file__ = str(tmp_path / "elsewhere" / "held_models.py")
    monkeypatch.setitem(sys.modules, "held_models", held)  # as if the user had imported another one
    marker = tmp_path / "ran.txt"
    study = user_study(tmp_path, SMALL_USER_STUDY, "held_models", marker_code(marker))
    assert main(["optimize", str(study), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert f"has the name of the module 'held_models' already imported from {held.__file__}" in err
    assert not marker.exists() and sys.modules["held_models"] is held


def test_same_named_modules_of_two_study_folders_are_each_imported(tmp_path, monkeypatch, capsys):
    forget_module(monkeypatch, "shared_models")
    studies, markers = [], []
    for name in ("alice", "bob"):
        (tmp_path / name).mkdir()
        markers.append(tmp_path / f"{name}.txt")
        studies.append(
            user_study(tmp_path / name, SMALL_USER_STUDY, "shared_models", marker_code(markers[-1]))
        )
    for study, marker in [*zip(studies, markers, strict=True), (studies[0], markers[0])]:
        marker.unlink(missing_ok=True)
        assert main(["optimize", str(study), "--quiet"]) == 0
        assert marker.exists() and sys.modules["shared_models"].__file__ == str(
            study.parent / "shared_models.py"
        )


def test_validate_says_which_file_would_run_and_runs_nothing(tmp_path, monkeypatch, capsys):
    forget_module(monkeypatch, "sent_models")
    marker = tmp_path / "ran.txt"
    study = user_study(tmp_path, SMALL_USER_STUDY, "sent_models", marker_code(marker))
    assert main(["validate", str(study)]) == 0
    out = capsys.readouterr().out
    assert f"would run    {tmp_path / 'sent_models.py'}" in out
    assert f"'isoscale validate --import {study}'" in out
    assert not marker.exists() and "sent_models" not in sys.modules
    # what it can check without the model, it does
    study.write_text(study.read_text().replace("[mechanism]", '[units]\nlength = "N"\n[mechanism]'))
    assert main(["validate", str(study)]) == 2
    assert "units.length" in capsys.readouterr().err and not marker.exists()
    study.write_text(study.read_text().replace('[units]\nlength = "N"\n', ""))
    assert main(["validate", "--import", str(study)]) == 0
    assert marker.exists() and f"{study}: valid" in capsys.readouterr().out


def install_plugin(site, name, entry_points, modules):
    """An installed distribution as pip leaves it: ``<name>-0.1.dist-info`` and its modules."""
    info = site / f"{name}-0.1.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text(entry_points)
    for module, text in modules.items():
        (site / f"{module}.py").write_text(text, encoding="utf-8")


@pytest.mark.parametrize("spec", ["point-mass-plugin", "plugin_models:make"])
def test_an_installed_plugin_by_its_entry_points_name_or_value(spec, tmp_path, monkeypatch, capsys):
    site, folder = tmp_path / "site-packages", tmp_path / "study"
    install_plugin(
        site,
        "isoscale_point_mass",
        "[isoscale.models]\npoint-mass-plugin = plugin_models:make\n",
        {"plugin_models": USER_MODELS},
    )
    monkeypatch.syspath_prepend(str(site))
    forget_module(monkeypatch, "plugin_models")
    folder.mkdir()  # nothing beside the study
    study = folder / "study.toml"
    study.write_text(SMALL_USER_STUDY.replace("user_models:make", spec))
    # installed code is imported as isoscale's own models are, by validate too
    assert main(["validate", str(study)]) == 0
    assert (
        f"imports      module plugin_models ({site / 'plugin_models.py'}) for {spec}"
        in capsys.readouterr().out
    )
    out = tmp_path / "r.json"
    assert main(["optimize", str(study), "--quiet", "--json", str(out)]) == 0
    best = json.loads(out.read_text())["best"]
    assert best["params"] == {"k1": 2.0, "k2": 2.0} and best["gii"] == pytest.approx(1.0)
    # a misspelt name is offered the plugin; another module is refused, listing the plugins
    study.write_text(SMALL_USER_STUDY.replace("user_models:make", "point-mass-plugn"))
    assert main(["validate", str(study)]) == 2
    assert "did you mean 'point-mass-plugin'?" in capsys.readouterr().err
    study.write_text(SMALL_USER_STUDY.replace("user_models:make", "plugin_models:other"))
    assert main(["validate", str(study)]) == 2
    assert "'isoscale.models': point-mass-plugin = plugin_models:make)" in capsys.readouterr().err


def test_a_package_beside_the_study_by_a_relative_path(tmp_path, monkeypatch, capsys):
    forget_module(monkeypatch, "kit_models")
    forget_module(monkeypatch, "kit_models.arm")
    (tmp_path / "kit_models").mkdir()
    (tmp_path / "kit_models" / "__init__.py").write_text("")
    study = user_study(tmp_path / "kit_models", SMALL_USER_STUDY, "arm")
    study = study.rename(tmp_path / "study.toml")
    study.write_text(study.read_text().replace("arm:make", "kit_models.arm:make"))
    monkeypatch.chdir(tmp_path)  # the study as `isoscale optimize study.toml`
    assert main(["validate", "study.toml"]) == 0
    assert f"would run    {tmp_path / 'kit_models' / '__init__.py'} (package kit_models" in (
        capsys.readouterr().out
    )
    assert main(["optimize", "study.toml", "--quiet", "--json", "r.json"]) == 0
    assert json.loads((tmp_path / "r.json").read_text())["best"]["gii"] == pytest.approx(1.0)
    assert sys.modules["kit_models.arm"].__file__ == str(tmp_path / "kit_models" / "arm.py")
    # a folder without __init__.py is no package: refused, naming it
    (tmp_path / "kit_models" / "__init__.py").unlink()
    forget_module(monkeypatch, "kit_models")
    assert main(["validate", "study.toml"]) == 2
    assert f"is the folder '{tmp_path / 'kit_models'}', which has no __init__.py" in capsys.readouterr().err
