"""The command line, run in-process and as a subprocess."""

import subprocess
import sys

import pytest

from isoscale.cli.main import main


def test_paper_design_prints_the_fig5a_gii(capsys):
    assert main(["paper-design", "fig5a"]) == 0
    out = capsys.readouterr().out
    assert "GII        0.1585   (published 0.158)" in out
    assert "x[11] x y[11] x theta[7] = 847 poses" in out


def test_paper_design_with_a_finer_workspace(capsys):
    assert main(["paper-design", "rpr", "--num", "21"]) == 0
    assert "GII        0.2026" in capsys.readouterr().out


def test_bad_value_exits_2_without_traceback(capsys):
    assert main(["paper-design", "fig5a", "--num", "0"]) == 2
    err = capsys.readouterr().err
    assert "--num must be a positive integer, got 0" in err and "Traceback" not in err


def test_unknown_design_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["paper-design", "fig9z"])
    assert exit_info.value.code == 2


def test_module_entry_point_and_light_import():
    run = subprocess.run([sys.executable, "-m", "isoscale", "--help"], capture_output=True, text=True)
    assert run.returncode == 0 and "paper-design" in run.stdout
    # Importing the package must not import the compiled-kernel machinery.
    probe = "import sys, isoscale; print('numba' in sys.modules)"
    run = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    assert run.stdout.strip() == "False"
