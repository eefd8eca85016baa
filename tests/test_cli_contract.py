"""The command line's contract: a design as given, exit codes, checks before the search, result JSON."""

import json
from pathlib import Path

import numpy as np
import pytest

from isoscale.cli.main import main

HERE = Path(__file__).parent
EXAMPLES = HERE.parent / "examples"

SCARA = """
title = "SCARA without its wrist row"
units = { length = "m" }

[mechanism]
model = "serial-chain"
task = "position"
poses = "task"
seed = [0, 90, 0.1, 0]
joints = [
  { type = "R", a = "l1", d = 0.4 },
  { type = "R", a = "l2", alpha = 180 },
  { type = "P" },
  { type = "R" },
]

[design]
l1 = { min = 0.3, max = 0.5, num = 3 }
l2 = { min = 0.3, max = 0.5, num = 3 }

[workspace]
x = { min = 0.2, max = 0.3, num = 3 }
y = { min = 0.3, max = 0.4, num = 3 }
z = { min = 0.2, max = 0.3, num = 2 }

[task]
max = [10, 10, 10]

[actuators]
max = [5, 5, 100, 1]
"""


def write_study(tmp_path, text, name="study.toml"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


@pytest.mark.slow
def test_a_task_space_scara_is_drawn_at_the_joints_reaching_the_pose(tmp_path, capsys):
    # (the bug: its task-space pose x, y, z was drawn as if it were the 4 joint values)
    study = write_study(tmp_path, SCARA)
    out, pictures = tmp_path / "r.json", tmp_path / "pictures"
    assert main(["optimize", str(study), "--quiet", "--json", str(out), "--plot", str(pictures)]) == 0
    assert sorted(p.name for p in pictures.iterdir()) == ["ellipses.png", "isotropy.png", "mechanism.png"]
    from isoscale import plots
    from isoscale.studies import load_study

    best = json.loads(out.read_text())["best"]
    chain = load_study(study).model
    pose = best["worst_poses"]["sigma_min"]
    with plots.offscreen():
        ax = plots.plot_chain(chain, best["params"], pose)
    tool = next(c for c in ax.collections if c.get_label() == "tool point")
    drawn = np.array(tool._offsets3d).ravel()  # the tool point's (x, y, z) as drawn
    np.testing.assert_allclose(drawn, [pose["x"], pose["y"], pose["z"]], atol=1e-9)


RRR = """
title = "planar RRR as given"
units = { length = "cm" }

[mechanism]
model = "planar-rrr"
fixed = { l1 = 6, l2 = 5, l3 = 2 }
{design}
[workspace]
x = { min = -2, max = 2, num = 3 }
y = { min = 5, max = 7, num = 3 }
theta = { min = -30, max = 30, num = 3 }

[task]
max = [1, 5, 10]
"""

URDF = """
title = "a URDF arm as shipped"
units = { length = "m" }

[mechanism]
model = "urdf"
file = "{urdf}"
base = "base"
tip = "tip"
task = "planar"
{origins}
{design}
[workspace]
j1 = { min = -30, max = 30, num = 3 }
j2 = { min = 40, max = 100, num = 4 }
j3 = { min = -20, max = 20, num = 3 }

[task]
max = [10, 10, 2]
"""


def _gii(path):
    return json.loads(path.read_text())["best"]["gii"]


def test_a_built_in_model_without_design_is_rated_as_given(tmp_path, capsys):
    study = write_study(tmp_path, RRR.replace("{design}", ""))
    out = tmp_path / "r.json"
    assert main(["optimize", str(study), "--quiet", "--json", str(out)]) == 0
    printed = capsys.readouterr().out
    assert (
        "  design       one design: the study has no free parameter (l1 = 6 cm, l2 = 5 cm, l3 = 2 cm)\n"
        in printed
    )
    assert "optimum" not in printed and "  rated        1 design x 27 poses" in printed
    document = json.loads(out.read_text())
    assert document["success"] is True and document["best"]["params"] == {"l1": 6.0, "l2": 5.0, "l3": 2.0}
    assert document["stats"]["method"] == "one design" and document["stats"]["evaluations"] == 27
    # The same design as one value of a [design] axis, evaluated the ordinary way: the same GII.
    axis = RRR.replace("l1 = 6, ", "").replace("{design}", "[design]\nl1 = [4, 6]\n")
    other, rated = write_study(tmp_path, axis, "axis.toml"), tmp_path / "e.json"
    assert main(["evaluate", str(other), "--set", "l1=6", "--json", str(rated)]) == 0
    gii = json.loads(rated.read_text())["design"]["gii"]
    assert 0 < gii < 1 and document["best"]["gii"] == pytest.approx(gii, rel=1e-12)
    # evaluate rates it too, without --set
    assert main(["evaluate", str(study)]) == 0
    assert "  design       one design: the study has no free parameter" in capsys.readouterr().out


def test_validate_says_a_study_of_one_design_is_rated_without_a_search(tmp_path, capsys):
    # (it once estimated the compile time of a search over no design axis and failed with exit 1)
    study = write_study(tmp_path, RRR.replace("{design}", ""))
    assert main(["validate", str(study)]) == 0
    printed = capsys.readouterr().out
    assert "  designs      1 (no free parameter)\n" in printed
    assert "  method       one design: rated over the workspace, no search\n" in printed
    assert "  run time     27 matrix evaluations, under a second here\n" in printed


@pytest.mark.slow
def test_a_study_whose_design_values_are_all_fixed_is_one_design(capsys):
    assert main(["optimize", str(EXAMPLES / "rrr-chain.toml"), "--quiet"]) == 0
    printed = capsys.readouterr().out
    assert "one design: every [design] value is fixed (l1 = 9.6 cm, l2 = 6.6 cm, l3 = 0 cm)\n" in printed
    assert "  GII          0.1045" in printed


@pytest.mark.slow
def test_a_urdf_is_rated_as_shipped(tmp_path, capsys):
    pytest.importorskip("yourdfpy")
    urdf = (HERE / "data" / "planar_rrr.urdf").as_posix()
    shipped = URDF.replace("{urdf}", urdf).replace("{origins}", "").replace("{design}", "")
    out = tmp_path / "r.json"
    assert main(["optimize", str(write_study(tmp_path, shipped)), "--quiet", "--json", str(out)]) == 0
    assert "one design: the study has no free parameter" in capsys.readouterr().out
    # The old workaround: a design axis over the file's own value (j2's origin, 0.5 m).
    axis = URDF.replace("{urdf}", urdf).replace("{origins}", 'origins = { j2 = ["l1", 0, 0] }')
    workaround = write_study(tmp_path, axis.replace("{design}", "[design]\nl1 = [0.4, 0.5]\n"), "w.toml")
    rated = tmp_path / "e.json"
    assert main(["evaluate", str(workaround), "--set", "l1=0.5", "--json", str(rated)]) == 0
    gii = json.loads(rated.read_text())["design"]["gii"]
    assert 0 < gii < 1 and _gii(out) == pytest.approx(gii, rel=1e-12)


def test_one_infeasible_design_exits_3_with_success_false(tmp_path, capsys):
    # links too short for the workspace: every pose unreachable
    text = RRR.replace("l1 = 6, l2 = 5, l3 = 2", "l1 = 1, l2 = 1, l3 = 1").replace("{design}", "")
    study = write_study(tmp_path, text)
    out = tmp_path / "r.json"
    assert main(["optimize", str(study), "--quiet", "--json", str(out)]) == 3
    assert "of 1 designs, 1 first fail at an unreachable pose" in capsys.readouterr().out
    document = json.loads(out.read_text())
    assert document["success"] is False and document["best"]["success"] is False
    assert document["stats"]["infeasible"] == {
        "constraint": 0,
        "unreachable": 1,
        "singular": 0,
        "feasible": 0,
        "requirement": 0,
    }


SMALL = HERE / "studies" / "small.toml"


def test_a_value_error_during_the_run_is_a_bug_exit_1(monkeypatch, capsys):
    import isoscale.studies

    def broken(*args, **kwargs):
        raise ValueError("matrices contains non-finite entries")

    monkeypatch.setattr(isoscale.studies, "optimize_study", broken)
    assert main(["optimize", str(SMALL), "--quiet"]) == 1
    err = capsys.readouterr().err
    assert "unexpected error: ValueError('matrices contains non-finite entries') (rerun with --debug)" in err
    assert "Traceback" not in err


@pytest.mark.parametrize(
    "options, message",
    [
        (["--tolerance", "-1", "--certify"], "--tolerance must be a positive finite number, got -1.0"),
        (["--tolerance", "inf", "--certify"], "--tolerance must be a positive finite number, got inf"),
        (["--tolerance", "1e309", "--certify"], "--tolerance must be a positive finite number, got inf"),
        (["--tolerance", "nan", "--certify"], "--tolerance must be a positive finite number, got nan"),
        (["--block-size", "0"], "--block-size must be at least 1 design, got 0"),
        (["--plot", "p", "--map", "x", "nope"], "--map needs two distinct workspace axes"),
        (["--plot", "p", "--plane", "f_x", "f_x"], "--plane needs two distinct task coordinates"),
        (["--plot", "p/q", "--json", "nodir/x.json"], "--json: folder 'nodir' does not exist"),
    ],
)
def test_option_checks_are_bad_input_before_the_search(options, message, monkeypatch, tmp_path, capsys):
    import isoscale.studies

    def searched(*args, **kwargs):
        raise AssertionError("the search ran")

    monkeypatch.setattr(isoscale.studies, "optimize_study", searched)
    monkeypatch.chdir(tmp_path)
    assert main(["optimize", str(SMALL), "--quiet", *options]) == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "p").exists()  # (a refused run makes no --plot folder)


@pytest.mark.parametrize("command", [["optimize"], ["sweep", "--vary", "l1=1,4"]])
def test_a_cluster_that_cannot_be_reached_leaves_no_plot_folder(command, monkeypatch, tmp_path, capsys):
    import contextlib

    from isoscale.cli import study_commands
    from isoscale.errors import InputError

    @contextlib.contextmanager
    def unreachable(args):
        raise InputError("--scheduler tcp://nowhere:1: cannot connect")
        yield

    monkeypatch.setattr(study_commands, "dask_client", unreachable)
    folder = tmp_path / "p" / "q"
    assert main([command[0], str(SMALL), *command[1:], "--quiet", "--plot", str(folder)]) == 2
    assert "cannot connect" in capsys.readouterr().err and not (tmp_path / "p").exists()


def test_a_checkpoint_error_is_bad_input(tmp_path, capsys):
    checkpoint = tmp_path / "ck.json"
    checkpoint.write_text('{"format": "something else"}', encoding="utf-8")
    assert main(["optimize", str(SMALL), "--quiet", "--checkpoint", str(checkpoint)]) == 2
    assert "Traceback" not in capsys.readouterr().err


def test_certify_without_a_pose_enclosure_is_refused_before_the_search(monkeypatch, tmp_path, capsys):
    import isoscale.studies

    def searched(*args, **kwargs):
        raise AssertionError("the search ran")

    monkeypatch.setattr(isoscale.studies, "optimize_study", searched)
    study = write_study(tmp_path, RRR.replace("{design}", ""))  # planar-rrr: no pose_enclosure()
    assert main(["optimize", str(study), "--quiet", "--certify"]) == 2
    err = capsys.readouterr().err
    assert "--certify: model 'planar-rrr' has no pose_enclosure()" in err
    assert main(["certify", str(study)]) == 2
    assert "isoscale certify: error: model 'planar-rrr' has no pose_enclosure()" in capsys.readouterr().err


def test_a_map_axis_of_one_value_is_refused_before_the_search(monkeypatch, tmp_path, capsys):
    import isoscale.studies

    monkeypatch.setattr(isoscale.studies, "optimize_study", lambda *a, **k: pytest.fail("the search ran"))
    text = SMALL.read_text().replace("theta = { min = -30, max = 30, num = 3 }", "theta = 0")
    study = write_study(tmp_path, text)
    options = ["--plot", str(tmp_path / "p"), "--map", "x", "theta"]
    assert main(["optimize", str(study), "--quiet", *options]) == 2
    assert "--map: ['theta'] have one value in [workspace]" in capsys.readouterr().err


def test_a_workspace_of_one_varying_axis_gets_pictures_without_the_map(tmp_path, capsys):
    text = RRR.replace("{design}", "").replace("x = { min = -2, max = 2, num = 3 }", "x = 0")
    text = text.replace("theta = { min = -30, max = 30, num = 3 }", "theta = 0")
    pictures = tmp_path / "p"
    assert main(["evaluate", str(write_study(tmp_path, text)), "--plot", str(pictures)]) == 0
    assert (
        "no isotropy map: the workspace has fewer than two axes of several values" in capsys.readouterr().out
    )
    assert sorted(p.name for p in pictures.iterdir()) == ["ellipses.png", "mechanism.png"]


def test_the_exit_codes_of_the_readme_are_those_of_help(capsys):
    import re

    from isoscale.cli.base import EXIT_CODES

    readme = (HERE.parent / "README.md").read_text(encoding="utf-8")
    rows = re.findall(r"^\| (\d+) \| (.*) \|$", readme, flags=re.MULTILINE)
    assert {int(code): text.replace("`", "") for code, text in rows} == EXIT_CODES
    assert sorted(EXIT_CODES) == [0, 1, 2, 3, 4, 130]
    with pytest.raises(SystemExit):
        main(["--help"])
    printed = capsys.readouterr().out
    for code, meaning in EXIT_CODES.items():
        assert f"  {code:<4} {meaning}" in printed


def test_ctrl_c_during_the_start_up_imports_is_not_a_traceback(monkeypatch, capsys):
    import builtins
    import sys

    import _isoscale_entry

    real_import = builtins.__import__

    def interrupted(name, *args, **kwargs):
        if name == "isoscale.cli.main":
            raise KeyboardInterrupt
        return real_import(name, *args, **kwargs)

    monkeypatch.delitem(sys.modules, "isoscale.cli.main", raising=False)
    monkeypatch.setattr(builtins, "__import__", interrupted)
    assert _isoscale_entry.main() == 130
    assert capsys.readouterr().err == "isoscale: interrupted\n"
    # and it is the console script that pip installs
    import tomllib

    project = tomllib.loads((HERE.parent / "pyproject.toml").read_text(encoding="utf-8"))
    assert project["project"]["scripts"]["isoscale"] == "_isoscale_entry:run"
    assert "_isoscale_entry" in project["tool"]["setuptools"]["py-modules"]


def test_python_m_isoscale_is_the_console_scripts_main():
    import subprocess
    import sys

    # (the same guard and the same collector thresholds; --version exits inside argparse)
    code = (
        "import gc, runpy, sys\n"
        "sys.argv = ['isoscale', '--version']\n"
        "try:\n"
        "    runpy.run_module('isoscale', run_name='__main__')\n"
        "except SystemExit as done:\n"
        "    print(done.code, gc.get_threshold())\n"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert run.stdout.splitlines()[-1] == "0 (100000, 50, 50)"
    # and a command that returns its code leaves by exit_promptly
    code = (
        "import runpy, _isoscale_entry\n"
        "_isoscale_entry.main = lambda: 4\n"
        "_isoscale_entry.exit_promptly = lambda code: print('exit_promptly', code)\n"
        "runpy.run_module('isoscale', run_name='__main__')\n"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert run.stdout.splitlines() == ["exit_promptly 4"]


_PROMPT_EXIT = """
import atexit, sys, threading, time
import _isoscale_entry
class TornDown:
    def __del__(self):
        print(" and torn down", flush=True)
kept = TornDown()  # freed only by the interpreter's teardown
atexit.register(lambda: print("atexit handler ran", flush=True))
sys.stdout.write("buffered output, ")
sys.stderr.write("buffered error")
if "thread" in sys.argv:
    threading.Thread(target=lambda: (time.sleep(0.3), print("the thread finished"))).start()
_isoscale_entry.exit_promptly(3)
"""


@pytest.mark.parametrize("thread", [False, True])
def test_the_prompt_exit_skips_the_teardown_but_runs_atexit_flushes_and_waits_for_threads(thread):
    import subprocess
    import sys

    arguments = ["thread"] if thread else []
    run = subprocess.run([sys.executable, "-c", _PROMPT_EXIT, *arguments], capture_output=True, text=True)
    assert run.returncode == 3
    assert run.stderr == "buffered error"
    if thread:  # (a normal exit: the thread is joined first, the objects are freed last)
        assert run.stdout == "buffered output, the thread finished\natexit handler ran\n and torn down\n"
    else:
        assert run.stdout == "buffered output, atexit handler ran\n"


@pytest.mark.parametrize("delay", [0.3, 1.5])
def test_sigint_at_any_moment_of_a_real_start_exits_130(delay, tmp_path):
    import os
    import signal
    import subprocess
    import sys
    import time

    env = os.environ | {
        "PYTHONPATH": os.pathsep.join([str(HERE.parent / "src"), os.environ.get("PYTHONPATH", "")])
    }
    # (SIGINT as on a terminal: a test run in the background may have inherited it ignored)
    code = (
        "import signal, sys; signal.signal(signal.SIGINT, signal.default_int_handler); "
        "import _isoscale_entry; sys.exit(_isoscale_entry.main())"
    )
    command = [sys.executable, "-c", code]
    process = subprocess.Popen(
        [*command, "optimize", str(EXAMPLES / "fig5a.toml"), "--quiet", "--method", "exhaustive"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        env=env,
        cwd=tmp_path,
        text=True,
    )
    try:
        time.sleep(delay)  # (during the imports, or the search: both must end the same way)
        process.send_signal(signal.SIGINT)
        _, err = process.communicate(timeout=120)
    finally:
        process.kill()
    assert process.returncode == 130, err
    assert "Traceback" not in err and "interrupted" in err


def test_a_sweep_names_its_unit_keeps_the_best_record_and_warns_of_the_edge(tmp_path, capsys):
    out = tmp_path / "s.json"
    assert main(["sweep", str(SMALL), "--vary", "task.max[2]=1:10:2", "--quiet", "--json", str(out)]) == 0
    printed = capsys.readouterr().out
    document = json.loads(out.read_text())
    assert document["variations"][0]["unit"] == "N*cm"  # the torque unit of a length = "cm" study
    for entry in document["results"]:
        assert entry["best"]["gii"] == entry["gii"] > 0 and entry["best"]["params"] == entry["params"]
        assert entry["success"] is True and entry["best"]["on_boundary"] == entry["on_boundary"]
    rows = [line for line in printed.splitlines() if " GII " in line]
    assert len(rows) == 2
    for row, entry in zip(rows, document["results"], strict=True):
        assert row.endswith(f"(warning: {', '.join(entry['on_boundary'])} at the end of the [design] range)")
    assert "  warning      2 of 2 optima at the end of the [design] range" in printed


@pytest.mark.parametrize(
    "path, unit",
    [
        ("task.max[0]", "N"),
        ("task.max[2]", "N*cm"),
        ("design.l1.max", "cm"),
        ("design.theta0.min", "deg"),
        ("workspace.x.min", "cm"),
        ("mechanism.fixed.l4", "cm"),
        ("actuators.max[1]", "N"),
        ("task.rotation", "deg"),
        ("design.l1.num", ""),
    ],
)
def test_the_unit_of_a_study_entry(path, unit):
    from isoscale.studies import load_study
    from isoscale.studies.runner import entry_unit

    assert entry_unit(load_study(SMALL), path) == unit


@pytest.mark.parametrize(
    "command",
    [["optimize", "--quiet"], ["evaluate", *(f"--set={n}=4" for n in ("l1", "l2", "l3", "theta0"))]],
)
def test_a_huge_title_with_control_characters_is_shown_cut_and_escaped(command, tmp_path, capsys):
    # A study someone sent cannot flood the terminal or drive it (clear it, set its title).
    title = "\x1b[2J\x1b]0;pwn\x07\r\nfake line\x9b" + "x" * 5_000_000
    text = SMALL.read_text(encoding="utf-8")
    study = tmp_path / "s.toml"
    study.write_text(
        f"title = {json.dumps(title)}\n" + text.replace("title =", "# title ="), encoding="utf-8"
    )
    assert main([command[0], str(study), *command[1:]]) == 0
    header = capsys.readouterr().out.splitlines()[0]
    assert header.startswith(r"\x1b[2J\x1b]0;pwn\x07\r\nfake line\x9b" + "x")
    assert f"... ({len(title) - 200:,} more)  ({study})" in header and len(header) < 300 + len(str(study))
    assert not any(ord(c) < 32 or 127 <= ord(c) < 160 for c in header)


def _run_with(monkeypatch, work):
    """``main`` of a small optimize whose search is ``work`` (SIGINT at Python's own handler)."""
    import signal

    import isoscale.studies

    def search(*args, **kwargs):
        return work()

    monkeypatch.setattr(isoscale.studies, "optimize_study", search)
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        return main(["optimize", str(SMALL), "--quiet"])
    finally:
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # (restored)
        signal.signal(signal.SIGINT, previous)


def test_a_ctrl_c_a_c_callback_swallows_is_still_an_interrupt(monkeypatch, capsys):
    # As when Numba's kernels load through llvmlite's ctypes callbacks: the KeyboardInterrupt
    # raised inside the callback is dropped; the command still ends as interrupted, silently.
    import ctypes
    import signal
    import sys

    callback = ctypes.CFUNCTYPE(None)(lambda: signal.raise_signal(signal.SIGINT))
    printed = []  # what Python's hook would print ("Exception ignored on calling ctypes callback")
    monkeypatch.setattr(sys, "unraisablehook", printed.append)

    def work():
        callback()  # returns: the exception is unraisable
        raise AssertionError("the run goes on, then its result is not reported")

    assert _run_with(monkeypatch, work) == 130
    assert capsys.readouterr().err == "isoscale: interrupted\n" and printed == []
    assert sys.unraisablehook == printed.append  # (restored)


def test_a_swallowed_ctrl_c_under_another_handler_is_still_an_interrupt(monkeypatch, capsys):
    # (Embedded, or under a harness with its own SIGINT handler: isoscale's is not installed.)
    import ctypes
    import signal

    import isoscale.studies

    def harness(signum, frame):
        raise KeyboardInterrupt

    callback = ctypes.CFUNCTYPE(None)(lambda: signal.raise_signal(signal.SIGINT))
    monkeypatch.setattr(isoscale.studies, "optimize_study", lambda *args, **kwargs: callback())
    previous = signal.signal(signal.SIGINT, harness)
    try:
        assert main(["optimize", str(SMALL), "--quiet"]) == 130
        assert signal.getsignal(signal.SIGINT) is harness
    finally:
        signal.signal(signal.SIGINT, previous)
    assert capsys.readouterr().err == "isoscale: interrupted\n"


def test_a_ctrl_c_that_breaks_an_import_is_an_interrupt_not_a_bug(monkeypatch, capsys):
    import signal

    def work():
        try:
            signal.raise_signal(signal.SIGINT)
        except KeyboardInterrupt:  # as an extension module's import turns it into its own error
            raise ImportError("numba._devicearray failed to import") from None

    assert _run_with(monkeypatch, work) == 130
    assert capsys.readouterr().err == "isoscale: interrupted\n"


def test_debug_after_the_command_shows_the_traceback(monkeypatch, capsys):
    import isoscale.studies

    def broken(*args, **kwargs):
        raise RuntimeError("boom inside a model")

    monkeypatch.setattr(isoscale.studies, "optimize_study", broken)
    assert main(["optimize", str(SMALL), "--quiet"]) == 1
    assert "(rerun with --debug)" in capsys.readouterr().err
    for argv in (["--debug", "optimize", str(SMALL)], ["optimize", str(SMALL), "--debug"]):
        with pytest.raises(RuntimeError, match="boom inside a model"):
            main([*argv, "--quiet"])
