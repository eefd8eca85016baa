"""The command line, run in-process and as a subprocess."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

from isoscale.cli.main import main
from isoscale.reproduction import published_designs


def test_paper_design_prints_the_fig5a_gii(capsys):
    assert main(["paper-design", "fig5a"]) == 0
    out = capsys.readouterr().out
    assert f"GII        0.1585   (published {published_designs()['fig5a'].gii:g})" in out
    assert "x[11] x y[11] x theta[7] = 847 poses" in out
    assert "reproduction/studies/fig5a.toml" in out.replace("\\", "/")


def test_paper_design_with_free_actuator_sizes_names_them(capsys):
    assert main(["paper-design", "rpr"]) == 0
    out = capsys.readouterr().out
    assert f"GII        0.2026   (published {published_designs()['rpr'].gii:g})" in out
    assert "design     l = 0 cm, t1 = 3.6 N*cm, f2 = 0.9 N" in out
    assert "x[21] x y[21] x theta[37] = 16317 poses" in out


def test_unknown_design_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["paper-design", "fig9z"])
    assert exit_info.value.code == 2


def test_module_entry_point_and_light_import():
    run = subprocess.run([sys.executable, "-m", "isoscale", "--help"], capture_output=True, text=True)
    assert run.returncode == 0 and "paper-design" in run.stdout
    # Importing the package must not import the compiled kernels, units or plotting.
    probe = "import sys, isoscale; print([m for m in ('numba', 'pint', 'matplotlib') if m in sys.modules])"
    run = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    assert run.stdout.strip() == "[]"


def test_version_prints_the_package_version(capsys):
    import importlib.metadata

    import isoscale

    run = subprocess.run([sys.executable, "-m", "isoscale", "--version"], capture_output=True, text=True)
    assert (run.returncode, run.stdout) == (0, f"isoscale {isoscale.__version__}\n")
    with pytest.raises(SystemExit) as exit_info:  # argparse's --version ends the parse
        main(["--version"])
    assert exit_info.value.code == 0 and capsys.readouterr().out == f"isoscale {isoscale.__version__}\n"
    # one version, written once (src/isoscale/_version.py): the installed metadata reads the same
    assert isoscale.__version__.count(".") == 2 and isoscale.__version__.replace(".", "").isdigit()
    assert importlib.metadata.version("isoscale") == isoscale.__version__


def test_plots_leave_the_users_backend_alone(tmp_path):
    # A user's backend (here svg, as a notebook would have its own) survives importing the plots
    # and writing pictures from the command line, and no pyplot figure is left open.
    probe = (
        "import isoscale, isoscale.plots, matplotlib, matplotlib.pyplot as plt\n"
        "from isoscale.cli.main import main\n"
        "assert main(['evaluate', 'examples/fig5a.toml', '--set', 'l1=4', '--set', 'l2=2', '--set', 'l3=8',\n"
        f"             '--set', 'theta0=80', '--plot', {str(tmp_path)!r}]) == 0\n"
        "print(matplotlib.get_backend(), len(plt.get_fignums()))\n"
    )
    env = {**os.environ, "MPLBACKEND": "svg"}
    run = subprocess.run(
        [sys.executable, "-c", probe],
        capture_output=True,
        text=True,
        check=True,
        env=env,
        cwd=Path(__file__).parents[1],
    )
    assert run.stdout.strip().splitlines()[-1] == "svg 0"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ellipses.png", "isotropy.png", "mechanism.png"]
