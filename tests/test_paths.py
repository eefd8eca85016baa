"""Paths and files: no output replaces an input, only regular files are read, messages stay short.

Each test runs the command a user would type (``isoscale.cli.main.main``); a study that
could hang (a FIFO) runs in a subprocess with a timeout.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

from isoscale import Constraint
from isoscale.cli.main import main
from isoscale.files import read_limited, temporary_prefix, write_atomic
from isoscale.formatting import shown
from isoscale.studies import StudyError, load_study

HERE = Path(__file__).resolve().parent
SMALL = HERE / "studies" / "small.toml"
EXAMPLES = HERE.parent / "examples"
SOURCE = str(HERE.parent / "src")


@pytest.fixture
def study(tmp_path: Path) -> Path:
    path = tmp_path / "s.toml"
    shutil.copy(SMALL, path)
    return path


_EVALUATE = ("evaluate",)
_DESIGN = ("--set", "l1=4", "--set", "l2=4", "--set", "l3=5", "--set", "theta0=30")


def _run(*argv: str | Path) -> int:
    return main([str(a) for a in argv])


def _isoscale(*argv: str | Path, timeout: float = 60) -> subprocess.CompletedProcess:
    """The command in its own process (a test of a FIFO must not hang the test run)."""
    env = os.environ | {"PYTHONPATH": SOURCE + os.pathsep + os.environ.get("PYTHONPATH", "")}
    return subprocess.run(
        [sys.executable, "-m", "isoscale", *map(str, argv)],
        capture_output=True,
        text=True,
        timeout=timeout,
        env=env,
    )


# -- outputs never replace inputs ----------------------------------------------------------


def test_json_naming_the_study_exits_2_and_leaves_it_intact(study, capsys):
    before = study.read_bytes()
    assert _run("optimize", study, "--json", study, "--quiet") == 2
    out, err = capsys.readouterr()
    assert study.read_bytes() == before
    assert f"--json {str(study)!r} is the study file {str(study)!r}" in err
    assert "search" not in out  # refused before any work


def test_json_and_checkpoint_naming_one_file_exit_2(study, capsys):
    checkpoint = study.parent / "ck.json"
    assert _run("optimize", study, "--json", checkpoint, "--checkpoint", checkpoint, "--quiet") == 2
    err = capsys.readouterr().err
    assert f"--json {str(checkpoint)!r} and --checkpoint {str(checkpoint)!r} are the same file" in err
    assert not checkpoint.exists()


def test_checkpoint_naming_the_study_exits_2(study, capsys):
    before = study.read_bytes()
    assert _run("optimize", study, "--checkpoint", study, "--quiet") == 2
    assert "--checkpoint" in capsys.readouterr().err and study.read_bytes() == before


@pytest.mark.parametrize("link", [os.symlink, os.link], ids=["symbolic", "hard"])
def test_a_link_to_the_study_as_json_exits_2(study, capsys, link):
    other = study.parent / "other" / "result.json"
    other.parent.mkdir()
    link(study, other)
    before = study.read_bytes()
    assert _run(*_EVALUATE, study, *_DESIGN, "--json", other) == 2
    assert f"is the study file {str(study)!r}" in capsys.readouterr().err
    assert study.read_bytes() == before


def test_plot_into_the_study_folder_is_refused_only_where_a_picture_is_an_input(tmp_path, capsys):
    # The study folder as --plot is fine; a study file named as a picture would be replaced.
    path = tmp_path / "isotropy.png"
    shutil.copy(SMALL, path)
    before = path.read_bytes()
    assert _run("optimize", path, "--plot", tmp_path, "--quiet") == 2
    err = capsys.readouterr().err
    assert f"the --plot picture isotropy.png {str(path)!r} is the study file" in err
    assert path.read_bytes() == before


def test_json_naming_a_picture_of_plot_exits_2(study, capsys):
    folder = study.parent / "pictures"
    assert _run("optimize", study, "--plot", folder, "--json", folder / "mechanism.png", "--quiet") == 2
    assert "and the --plot picture mechanism.png" in capsys.readouterr().err


def test_json_inside_the_plot_folder_it_makes_is_written(study, capsys):
    folder = study.parent / "new"
    argv = [*_EVALUATE, study, *_DESIGN]
    assert _run(*argv, "--json", folder / "r.json") == 2  # no folder, no --plot to make it
    assert _run(*argv, "--plot", folder, "--json", folder / "r.json") == 0
    assert (folder / "r.json").is_file() and (folder / "isotropy.png").is_file()


def test_json_naming_the_urdf_or_the_model_module_exits_2(tmp_path, capsys, monkeypatch):
    pytest.importorskip("yourdfpy")
    # (test_tutorial imports examples/fivebar.py by name: a study's same-named module is then refused)
    monkeypatch.delitem(sys.modules, "fivebar", raising=False)
    for name in ("urdf-arm.toml", "arm.urdf", "fivebar.toml", "fivebar.py"):
        shutil.copy(EXAMPLES / name, tmp_path / name)
    urdf, module = tmp_path / "arm.urdf", tmp_path / "fivebar.py"
    before = urdf.read_bytes(), module.read_bytes()
    assert _run("certify", tmp_path / "urdf-arm.toml", "--json", urdf) == 2
    assert f"is the URDF file (mechanism.file) {str(urdf)!r}" in capsys.readouterr().err
    assert _run("optimize", tmp_path / "fivebar.toml", "--json", module, "--quiet") == 2
    assert f"is the model module of 'fivebar:make_compiled' {str(module)!r}" in capsys.readouterr().err
    assert (urdf.read_bytes(), module.read_bytes()) == before


def test_an_output_naming_the_model_module_is_refused_before_the_module_runs(tmp_path, capsys, monkeypatch):
    # Exit 2 means nothing was run: the module beside the study is compared, not imported.
    monkeypatch.delitem(sys.modules, "fivebar", raising=False)
    shutil.copy(EXAMPLES / "fivebar.toml", tmp_path / "fivebar.toml")
    marker = tmp_path / "ran"
    module = tmp_path / "fivebar.py"
    module.write_text(
        (EXAMPLES / "fivebar.py").read_text() + f"\nopen({str(marker)!r}, 'w').close()\n", encoding="utf-8"
    )
    for command in (
        ["optimize", "--quiet"],
        ["sweep", "--vary", "l1=1,2", "--quiet"],
        ["pareto", "--cost", "l1"],
    ):
        assert _run(command[0], tmp_path / "fivebar.toml", "--json", module, *command[1:]) == 2
        assert f"is the model module of 'fivebar:make_compiled' {str(module)!r}" in capsys.readouterr().err
        assert not marker.exists() and "fivebar" not in sys.modules
    assert _run("optimize", tmp_path / "fivebar.toml", "--json", tmp_path / "fivebar.toml", "--quiet") == 2
    assert not marker.exists()


def test_study_lists_its_input_files(tmp_path):
    pytest.importorskip("yourdfpy")
    study = load_study(EXAMPLES / "urdf-arm.toml")
    assert study.input_files() == {
        "the study file": EXAMPLES / "urdf-arm.toml",
        "the URDF file (mechanism.file)": EXAMPLES / "arm.urdf",
    }


# -- names too long, and other path errors ---------------------------------------------------


def test_a_245_character_json_name_is_written_and_a_256_character_one_refused(study, capsys):
    long = study.parent / ("r" * 240 + ".json")
    assert _run("optimize", study, "--json", long, "--quiet") == 0
    assert long.is_file() and sorted(p.name for p in study.parent.iterdir()) == sorted([long.name, "s.toml"])
    capsys.readouterr()
    too_long = study.parent / ("r" * 251 + ".json")
    for option in ("--json", "--checkpoint"):
        assert _run("optimize", study, option, too_long, "--quiet") == 2
        out, err = capsys.readouterr()
        assert f"{option}: cannot use" in err and "File name too long" in err and "search" not in out


def test_a_path_too_long_exits_2(study, capsys):
    assert _run("optimize", study, "--plot", study.parent / ("d/" * 3000), "--quiet") == 2
    assert "--plot: cannot" in capsys.readouterr().err


def test_write_atomic_fits_a_long_name(tmp_path):
    path = tmp_path / ("x" * 250)
    assert len(temporary_prefix(path)) + len("XXXXXXXX.tmp") <= 255
    assert temporary_prefix(tmp_path / "r.json") == ".r.json."  # a short name keeps its own
    write_atomic(path, b"data")
    assert [p.name for p in tmp_path.iterdir()] == [path.name] and path.read_bytes() == b"data"


# -- only regular files, at most 10 MiB -----------------------------------------------------


@pytest.mark.parametrize("kind", ["FIFO", "/dev/zero"])
def test_a_fifo_or_a_device_as_the_study_exits_2_at_once(tmp_path, kind):
    path = Path("/dev/zero")
    if kind == "FIFO":
        path = tmp_path / "s.toml"
        os.mkfifo(path)
    start = time.perf_counter()
    with pytest.raises(StudyError, match=r"is a (FIFO|character device), not a regular file"):
        load_study(path)
    assert time.perf_counter() - start < 1
    done = _isoscale("validate", path, timeout=60)  # a hang would fail here, not block the tests
    assert done.returncode == 2, done.stderr
    assert f"{path}: the study file is a" in done.stderr and "Traceback" not in done.stderr


def test_an_11_mb_study_exits_2(tmp_path, capsys):
    path = tmp_path / "big.toml"
    path.write_bytes(SMALL.read_bytes() + b"#" * (11 * 2**20))
    assert _run("validate", path) == 2
    assert f"{path}: the study file is larger than 10 MiB (10,485,760 bytes)" in capsys.readouterr().err


def test_read_limited_reads_up_to_its_limit(tmp_path):
    path = tmp_path / "f"
    path.write_bytes(b"x" * 100)
    assert read_limited(path, "file", limit=100) == b"x" * 100
    with pytest.raises(ValueError, match="larger than"):
        read_limited(path, "file", limit=99)
    with pytest.raises(ValueError, match="the file is a folder, not a regular file"):
        read_limited(tmp_path, "file")


def test_a_fifo_as_the_urdf_exits_2(tmp_path):
    pytest.importorskip("yourdfpy")
    shutil.copy(EXAMPLES / "urdf-arm.toml", tmp_path / "urdf-arm.toml")
    os.mkfifo(tmp_path / "arm.urdf")
    done = _isoscale("validate", tmp_path / "urdf-arm.toml", timeout=60)
    assert done.returncode == 2, done.stderr
    assert "file: " in done.stderr and "the URDF file is a FIFO, not a regular file" in done.stderr


# -- messages ---------------------------------------------------------------------------


def test_a_5_mb_value_gives_a_short_message_naming_the_key(study, capsys):
    text = study.read_text().replace('title = "small 3-RPR"', 'title = ["' + "x" * 5_000_000 + '"]')
    study.write_text(text)
    assert _run("validate", study) == 2
    err = capsys.readouterr().err
    assert len(err.encode()) < 1024 and "title must be a string" in err and "(4,999,8" in err


def test_a_5_mb_key_gives_a_short_message(study, capsys):
    study.write_text(study.read_text().replace("[design]", "[design]\n" + "k" * 5_000_000 + " = 1"))
    assert _run("validate", study) == 2
    err = capsys.readouterr().err
    assert len(err.encode()) < 1024 and "unknown design parameter" in err


def test_shown_cuts_and_escapes():
    assert shown("abc") == "'abc'"
    assert shown("x" * 250) == repr("x" * 200) + "... (50 more)"
    assert shown("a\x1b[2J\n", quote=False) == "a\\x1b[2J\\n"
    assert shown(list(range(1000))).endswith(f"... ({len(repr(list(range(1000)))) - 200:,} more)")


def test_a_utf8_byte_order_mark_is_skipped(study, capsys):
    study.write_bytes(b"\xef\xbb\xbf" + SMALL.read_bytes())
    assert _run("validate", study) == 0
    assert f"{study}: valid" in capsys.readouterr().out


def test_reproduce_out_too_long_exits_2_before_running(tmp_path, capsys):
    assert _run("reproduce", "fig5a", "--quick", "--out", tmp_path / ("o" * 300)) == 2
    out, err = capsys.readouterr()
    assert "--out: cannot" in err and "File name too long" in err and "reproducing" not in out


def test_a_name_longer_than_the_file_systems_limit_is_refused(study, capsys, monkeypatch):
    # (Linux refuses such a name itself; another file system may allow fewer bytes than its paths.)
    monkeypatch.setattr("isoscale.cli.output.name_max", lambda folder: 20)
    assert _run("optimize", study, "--json", study.parent / ("r" * 16 + ".json"), "--quiet") == 2
    assert "has 21 bytes; this file system allows at most 20" in capsys.readouterr().err


@pytest.mark.parametrize(
    "argv",
    [
        ["sweep", "STUDY", "--vary", "x" * 5000 + "=1:2:3"],
        ["sweep", "STUDY", "--vary", "task.max[2]=" + "1," * 3000 + "x"],
        ["evaluate", "STUDY", "--set", "x" * 5000 + "=1"],
        ["evaluate", "STUDY", "--set", "l=" + "9" * 5000 + "x"],
    ],
)
def test_long_command_line_values_give_short_messages(argv, capsys):
    study = str(EXAMPLES / "rpr.toml")
    assert main([study if a == "STUDY" else a for a in argv]) == 2
    err = capsys.readouterr().err
    assert len(err) < 1000 and "more)" in err, err


def test_a_long_constraint_is_cut_in_its_message():
    with pytest.raises(ValueError, match=r"more\)") as raised:
        Constraint("l1 + " * 300 + "l1 ?? 2")
    assert len(str(raised.value)) < 500
