"""What the study commands tell a designer: units, the edge of the range, no feasible design, exit codes."""

import json
import sys
from pathlib import Path

import pytest
from terminal import Terminal, screen

from isoscale.cli.main import main
from isoscale.optimizers import progress
from isoscale.reproduction import study_path

HERE = Path(__file__).parent
SMALL = HERE / "studies" / "small.toml"
SMALL_TEXT = SMALL.read_text(encoding="utf-8")


def write_study(tmp_path, text, name="study.toml"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_optimize_prints_units_and_flags_the_edge_of_the_range(tmp_path, capsys):
    out = tmp_path / "r.json"
    assert main(["optimize", str(SMALL), "--quiet", "--json", str(out)]) == 0
    printed = capsys.readouterr().out
    best = json.loads(out.read_text())["best"]
    assert "units        length cm, angle deg, force N, torque N*cm" in printed
    assert "optimum      l1 = " in printed and " cm, theta0 = " in printed and " deg" in printed
    # the small grid puts the optimum on its edges; each is named in the JSON and the warning
    axes = {"l1": [1, 10], "l2": [1, 10], "l3": [2, 8], "theta0": [0, 150]}
    edges = sorted(name for name, ends in axes.items() if best["params"][name] in ends)
    assert edges and sorted(best["on_boundary"]) == edges
    assert f"warning      {', '.join(best['on_boundary'])} at the end of the [design] range" in printed


def test_an_optimum_inside_the_range_has_no_boundary_warning(tmp_path, capsys):
    out = tmp_path / "r.json"
    assert main(["optimize", "examples/fig5a.toml", "--quiet", "--json", str(out)]) == 0
    assert json.loads(out.read_text())["best"]["on_boundary"] == []
    assert "warning" not in capsys.readouterr().out


def test_no_feasible_design_exits_3_with_counts_and_no_optimum(tmp_path, capsys):
    # links too short to reach the workspace's far corner
    study = write_study(
        tmp_path,
        SMALL_TEXT.replace("l1 = { min = 1, max = 10, step = 3 }", "l1 = 0")
        .replace("l2 = { min = 1, max = 10, step = 3 }", "l2 = 0")
        .replace("l3 = [2, 5, 8]", "l3 = [0]"),
    )
    out = tmp_path / "r.json"
    assert main(["optimize", str(study), "--quiet", "--json", str(out)]) == 3
    printed = capsys.readouterr().out
    assert "optimum" not in printed
    assert (
        "no feasible design: of 6 designs, 0 first fail at an unreachable pose, 6 at a singular one"
        in printed
    )
    document = json.loads(out.read_text())
    assert document["best"]["success"] is False and document["best"]["gii"] == 0.0
    assert document["stats"]["infeasible"] == {
        "constraint": 0,
        "unreachable": 0,
        "singular": 6,
        "feasible": 0,
        "requirement": 0,
    }


def test_unreachable_designs_are_counted(tmp_path, capsys):
    text = SMALL_TEXT.replace(
        '[mechanism]\nmodel = "planar-3rpr"\nfixed = { l4 = 20 }', '[mechanism]\nmodel = "planar-rrr"'
    )
    text = (
        text.replace("l1 = { min = 1, max = 10, step = 3 }", "l1 = [1, 2]")
        .replace("l2 = { min = 1, max = 10, step = 3 }", "l2 = 1")
        .replace("l3 = [2, 5, 8]", "l3 = 1")
    )
    text = text.replace("theta0 = { min = 0, max = 150, step = 30 }\n", "").replace("rotation = 30\n", "")
    study = write_study(tmp_path, text)
    assert main(["optimize", str(study), "--quiet"]) == 3
    assert "of 2 designs, 2 first fail at an unreachable pose, 0 at a singular one" in capsys.readouterr().out


def test_every_design_breaking_a_constraint_exits_3(tmp_path, capsys):
    study = write_study(tmp_path, SMALL_TEXT + '\n[constraints]\nwhere = ["l1 + l2 <= 1"]\n')
    out = tmp_path / "r.json"
    assert main(["optimize", str(study), "--quiet", "--json", str(out)]) == 3
    assert "no design satisfies the constraints (of 288 designs" in capsys.readouterr().out
    document = json.loads(out.read_text())
    assert document["best"]["success"] is False and document["best"]["params"] == {}
    assert document["stats"]["infeasible"] == {
        "constraint": 288,
        "unreachable": 0,
        "singular": 0,
        "feasible": 0,
        "requirement": 0,
    }
    assert document["stats"]["evaluations"] == 0


def test_evaluate_reports_free_actuator_sizes_with_units_and_warns(tmp_path, capsys):
    out = tmp_path / "e.json"
    args = ["evaluate", study_path("fig5d"), "--json", str(out)]
    for item in ("l1=4.5", "l2=10 mm", "l3=14.5", "theta0=64", "f2=0.9", "f3=3"):
        args += ["--set", item]
    assert main(args) == 0
    printed = capsys.readouterr().out
    params = json.loads(out.read_text())["design"]["params"]
    assert params == {"l1": 4.5, "l2": 1.0, "l3": 14.5, "theta0": 64.0, "f2": 0.9, "f3": 3.0, "l4": 20.0}
    assert (
        "design       l1 = 4.5 cm, l2 = 1 cm, l3 = 14.5 cm, theta0 = 64 deg, f2 = 0.9 N, f3 = 3 N" in printed
    )
    assert "warning      f3 = 3 N is outside its [design] axis, 0.1 to 1.5 N" in printed


def test_evaluate_warns_about_a_broken_constraint(tmp_path, capsys):
    study = write_study(tmp_path, SMALL_TEXT + '\n[constraints]\nwhere = ["l1 + l2 <= 5"]\n')
    args = ["evaluate", str(study)]
    for item in ("l1=4", "l2=4", "l3=5", "theta0=30"):
        args += ["--set", item]
    assert main(args) == 0
    assert "warning      the design breaks the constraint 'l1 + l2 <= 5'" in capsys.readouterr().out


def test_sweep_takes_quantities(tmp_path, capsys):
    out = tmp_path / "s.json"
    plain = ["sweep", str(SMALL), "--vary", "task.max[2]=10:20:2", "--quiet", "--json", str(out)]
    assert main(plain) == 0
    expected = [r["gii"] for r in json.loads(out.read_text())["results"]]
    # 0.1 N*m and 0.2 N*m are 10 and 20 N*cm in this cm study
    assert main([*plain[:3], "task.max[2]=0.1 N*m:20 N*cm:2", *plain[4:]]) == 0
    document = json.loads(out.read_text())
    assert [r["gii"] for r in document["results"]] == pytest.approx(expected, rel=1e-12)
    assert document["variations"][0]["unit"] == "N*m"
    assert "sweep of task.max[2] [N*m]" in capsys.readouterr().out


@pytest.mark.parametrize(
    "vary, message",
    [
        ("task.max[2]=0.1 N*m:20:2", "give every value with a unit, or none"),
        ("task.max[2]=0.1 N*m:2 kg:2", "cannot be converted to 'N*m'"),
        ("task.max[2]=1:2:1000000000", "NUM must be from 1 to 10,000"),
        ("task.max[2]=1 m:2 m:2", "is not a torque"),
    ],
)
def test_sweep_quantity_errors_exit_2(vary, message, capsys):
    assert main(["sweep", str(SMALL), "--vary", vary, "--quiet"]) == 2
    assert message in capsys.readouterr().err


@pytest.mark.parametrize("option", ["--json", "--plot"])
def test_an_output_that_cannot_be_written_is_refused_before_the_work(option, capsys):
    # /proc refuses new files even to root, for whom permission bits do not count
    target = "/proc/isoscale-result.json" if option == "--json" else "/proc/isoscale-pictures"
    assert main(["optimize", str(SMALL), "--quiet", option, target]) == 2
    err = capsys.readouterr().err
    assert option in err and "/proc" in err


def test_reproduce_output_folder_is_checked_first(capsys):
    assert main(["reproduce", "fig5a", "--out", "/proc/isoscale-reproduction"]) == 2
    assert "--out" in capsys.readouterr().err


def test_help_documents_the_exit_codes(capsys):
    with pytest.raises(SystemExit):
        main(["--help"])
    out = capsys.readouterr().out
    for code in ("0 ", "1 ", "2 ", "3 ", "130"):
        assert f"\n  {code}" in out


@pytest.mark.parametrize(
    "where, message",
    [
        ("l1 <= 1" + " + l1" * 200_000, "has 1,000,007 characters; at most 2,000"),
        ("l1 <= " + "-" * 100_000 + "1", "has 100,007 characters; at most 2,000"),
        ("l1 <= " + "(" * 900 + "1" + ")" * 900, "is not a valid expression"),  # the parser's own limit
    ],
)
def test_monstrous_constraints_are_refused_cleanly(where, message, tmp_path, capsys):
    study = write_study(tmp_path, SMALL_TEXT + f'\n[constraints]\nwhere = ["{where}"]\n')
    assert main(["validate", str(study)]) == 2
    err = capsys.readouterr().err
    assert "constraints.where[0]" in err and message in err and "Traceback" not in err


def test_a_utf16_study_file_is_named_with_its_encoding(tmp_path, capsys):
    study = tmp_path / "utf16.toml"
    study.write_text(SMALL_TEXT, encoding="utf-16")
    assert main(["validate", str(study)]) == 2
    err = capsys.readouterr().err
    assert str(study) in err and "UTF-16 byte-order mark: save it as UTF-8" in err


def test_a_model_module_that_exits_on_import_is_an_error_not_success(capsys):
    study = HERE / "studies" / "bad" / "56-module-exits-on-import.toml"
    assert main(["optimize", str(study), "--quiet"]) == 2
    assert "SystemExit" in capsys.readouterr().err


def test_a_model_without_geometry_skips_only_the_mechanism_picture(tmp_path, capsys):
    # tests/user_models.py, a point mass without geometry(), beside the study under a name of its own
    # (a study imports its model from its own folder only)
    (tmp_path / "no_geometry_models.py").write_text((HERE / "user_models.py").read_text(encoding="utf-8"))
    study = write_study(
        tmp_path,
        """
[mechanism]
model = "no_geometry_models:make"
[design]
k1 = [1, 2]
k2 = 2
[workspace]
x = [0, 1]
y = [0, 1]
[task]
max = [1, 1]
""",
    )
    folder = tmp_path / "pictures"
    assert main(["optimize", str(study), "--quiet", "--plot", str(folder)]) == 0
    assert "has no geometry(): no mechanism picture" in capsys.readouterr().out
    assert sorted(p.name for p in folder.iterdir()) == ["ellipses.png", "isotropy.png"]


def test_models_of_a_study_are_listed_in_its_units(capsys):
    assert main(["models", "examples/fig5a.toml"]) == 0
    out = capsys.readouterr().out
    assert "l1 (length, cm)" in out and "tau_k (torque, N*cm)" in out and "theta0 (angle, deg)" in out
    assert main(["models", "planar-3rpr"]) == 0
    assert "tau_k (torque, N*m)" in capsys.readouterr().out  # SI without a study


def test_models_of_a_study_with_its_own_module_names_it_and_imports_it_only_if_asked(
    tmp_path, capsys, monkeypatch
):
    import shutil

    examples = Path(__file__).parent.parent / "examples"
    monkeypatch.delitem(sys.modules, "fivebar", raising=False)
    shutil.copy(examples / "fivebar.toml", tmp_path / "fivebar.toml")
    marker, module = tmp_path / "ran", tmp_path / "fivebar.py"
    module.write_text((examples / "fivebar.py").read_text() + f"\nopen({str(marker)!r}, 'w').close()\n")
    assert main(["models", str(tmp_path / "fivebar.toml")]) == 0
    out = capsys.readouterr().out
    assert f"would run    {module}" in out and "models --import" in out and not marker.exists()
    assert main(["models", str(tmp_path / "fivebar.toml"), "--import"]) == 0
    assert "design parameters" in capsys.readouterr().out and marker.exists()


def test_progress_shows_during_the_coarse_pre_pass(capsys, monkeypatch):
    monkeypatch.setattr(sys, "stderr", Terminal())
    assert main(["optimize", study_path("fig5a")]) == 0
    assert "pre-pass on " in sys.stderr.getvalue()


def test_progress_on_a_log_is_plain_lines(capsys, monkeypatch):
    monkeypatch.setattr(progress, "PLAIN_INTERVAL", 0.0)  # a line at each update, as a long run has
    assert main(["optimize", str(SMALL)]) == 0
    lines = capsys.readouterr().err.splitlines()
    assert lines and not any("\r" in line for line in lines)
    assert all(" elapsed" in line for line in lines)
    assert lines[-1].startswith("culling: 100.0 % of designs decided, 0 survivors | best GII ")


def test_a_sweep_shows_step_k_of_n(capsys, monkeypatch):
    monkeypatch.setattr(sys, "stderr", Terminal())
    assert main(["sweep", str(SMALL), "--vary", "task.max[2]=10:20:2"]) == 0
    # each step's last line stays; the time elapsed is the sweep's
    lines = [line for line in screen(sys.stderr.getvalue()) if line]
    assert [line.split(": ")[0] for line in lines] == ["step 1 of 2", "step 2 of 2"]
    assert all("100.0 % of designs decided, 0 survivors | best GII " in line for line in lines)
    gii = [line.split("best GII ")[1].split(" ")[0] for line in lines]
    assert gii == [row.split()[2] for row in capsys.readouterr().out.splitlines() if " GII " in row]


def test_a_result_never_replaces_a_device_or_other_special_file(capsys):
    # write_atomic replaces the target with a new file: never a device such as /dev/null
    assert main(["optimize", str(SMALL), "--quiet", "--json", "/dev/null"]) == 2
    assert "is not a regular file" in capsys.readouterr().err
    assert Path("/dev/null").is_char_device()


def test_a_sweep_with_a_step_without_allowed_designs_goes_on(tmp_path, capsys):
    study = write_study(tmp_path, SMALL_TEXT + '\n[constraints]\nwhere = ["l1 <= 4"]\n')
    out = tmp_path / "s.json"
    # at l1.min = 7 no design satisfies l1 <= 4; the other steps are still optimised
    folder = tmp_path / "pictures"
    args = [
        "sweep",
        str(study),
        "--vary",
        "design.l1.min=1,7",
        "--quiet",
        "--json",
        str(out),
        "--plot",
        str(folder),
    ]
    assert main(args) == 0
    assert [p.name for p in folder.iterdir()] == ["sweep.png"]  # drawn from the steps with an optimum
    document = json.loads(out.read_text())
    first, second = document["results"]
    assert first["success"] is True and second["success"] is False and document["success"] is True
    assert "no design satisfies the constraints" in capsys.readouterr().out
    # No step with a feasible design: exit 3, as optimize's, the JSON written all the same.
    args[3] = "design.l1.min=7,10"
    assert main(args) == 3
    document = json.loads(out.read_text())
    assert document["success"] is False and [r["success"] for r in document["results"]] == [False, False]
    assert capsys.readouterr().out.count("no design satisfies the constraints") == 2


def test_a_sweep_checks_every_step_before_the_first_optimisation(capsys, monkeypatch):
    import isoscale.studies.runner as runner

    calls = []
    monkeypatch.setattr(runner, "optimize_study", lambda *a, **k: calls.append(a))
    # the third value makes the l1 axis reversed (min 1 > max -2)
    assert main(["sweep", str(SMALL), "--vary", "design.l1.max=10,5,-2", "--quiet"]) == 2
    assert "design.l1.max = -2" in capsys.readouterr().err and calls == []
