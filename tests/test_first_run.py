"""The first run and the warm run: what compiles, the line before compiling, loading apart from searching."""

import importlib
import io
import json
import sys
from pathlib import Path

import pytest

from isoscale.cli.main import main
from isoscale.optimizers.progress import Progress

HERE = Path(__file__).parent
SMALL = HERE / "studies" / "small.toml"


def test_is_compiled_tells_a_cold_cache_from_a_warm_one(tmp_path, monkeypatch):
    from isoscale.optimizers._fused import is_compiled

    (tmp_path / "first_run_kernel.py").write_text(
        "from numba import njit\n\n@njit(cache=True)\ndef twice(x):\n    return 2 * x\n"
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    module = importlib.import_module("first_run_kernel")
    assert not is_compiled(module.twice)  # a new file: nothing on disk
    assert module.twice(3) == 6
    assert is_compiled(module.twice)
    sys.modules.pop("first_run_kernel")
    again = importlib.import_module("first_run_kernel")
    assert again.twice is not module.twice and not again.twice.overloads
    assert is_compiled(again.twice)  # a new process would load it from the disk cache


def test_the_announcement_counts_only_what_is_not_compiled(monkeypatch):
    from isoscale.optimizers import _fused
    from isoscale.optimizers.evaluator import announce_compiling

    cold, warm = object(), object()
    monkeypatch.setattr(_fused, "is_compiled", lambda function: function is warm)
    stream = io.StringIO()
    display = Progress(True, stream)
    announce_compiling(display, "toy", [(cold, 12.0), (warm, 5.0), (cold, 3.4)])
    assert stream.getvalue() == "compiling the toy kernels on first use, about 15 s; cached afterwards\n"
    stream.truncate(0)
    stream.seek(0)
    announce_compiling(display, "toy", [(warm, 5.0)])
    assert stream.getvalue() == ""


def _optimize(tmp_path, capsys, *options):
    out = tmp_path / "result.json"
    assert main(["optimize", str(SMALL), "--json", str(out), *options]) == 0
    return json.loads(out.read_text())["stats"], capsys.readouterr()


@pytest.mark.parametrize("method", ["cells", "culling", "exhaustive"])
def test_seconds_split_into_loading_and_searching(method, tmp_path, capsys):
    stats, output = _optimize(tmp_path, capsys, "--method", method, "--quiet")
    assert stats["method"] == method
    assert stats["load_seconds"] > 0 and stats["search_seconds"] >= 0
    assert stats["seconds"] == pytest.approx(stats["load_seconds"] + stats["search_seconds"], abs=1e-9)
    (line,) = [line for line in output.out.splitlines() if line.startswith("  search ")]
    assert line.endswith(
        f"; {stats['search_seconds']:.2f} s (+ {stats['load_seconds']:.2f} s loading the compiled kernels)"
    )


def test_the_same_optimum_and_counts_whatever_loads_first(tmp_path, capsys):
    # Loading evaluates one pair that is not counted: the counts are those of the search alone.
    cells, _ = _optimize(tmp_path, capsys, "--method", "cells", "--quiet")
    culling, _ = _optimize(tmp_path, capsys, "--method", "culling", "--quiet")
    exhaustive, _ = _optimize(tmp_path, capsys, "--method", "exhaustive", "--quiet")
    assert exhaustive["evaluations"] == exhaustive["brute_force_evaluations"] == 288 * 27
    assert cells["candidates"] >= 1 and culling["evaluations"] < exhaustive["evaluations"]


@pytest.mark.parametrize(("cold", "lines"), [(True, 1), (False, 0)])
def test_a_cold_cache_is_announced_before_compiling(cold, lines, tmp_path, capsys, monkeypatch):
    from isoscale.optimizers import _fused

    monkeypatch.setattr(_fused, "is_compiled", lambda function: not cold)
    _, output = _optimize(tmp_path, capsys, "--method", "cells")
    notes = [line for line in output.err.splitlines() if "on first use" in line]
    assert len(notes) == lines
    if cold:  # the pass (8 s), the 3 x 3 singular values (25 s) and the cell search (25 s)
        assert notes[0] == "compiling the planar-3rpr kernels on first use, about 58 s; cached afterwards"
    _, quiet = _optimize(tmp_path, capsys, "--method", "cells", "--quiet")
    assert "on first use" not in quiet.err


@pytest.mark.parametrize(
    ("method", "cold", "said"),
    [
        ("cells", True, "about 58 s"),
        ("culling", True, "about 33 s"),
        ("cells", False, None),
    ],
)
def test_validate_adds_compiling_when_the_cache_is_cold(method, cold, said, tmp_path, capsys, monkeypatch):
    from isoscale.optimizers import _fused

    study = tmp_path / "study.toml"
    study.write_text(SMALL.read_text() + f'\n[optimizer]\nmethod = "{method}"\n')
    monkeypatch.setattr(_fused, "is_compiled", lambda function: not cold)
    assert main(["validate", str(study)]) == 0
    (line,) = [line for line in capsys.readouterr().out.splitlines() if line.startswith("  run time")]
    if said is None:
        assert "compiling" not in line
    else:
        assert line.endswith(
            f"; first compiling the planar-3rpr kernels, {said} (not in the cache yet; cached afterwards)"
        )


def test_validate_writes_nothing_to_the_cache(tmp_path, capsys, monkeypatch):
    from isoscale import codegen

    folder = tmp_path / "cache"
    monkeypatch.setattr(codegen, "_generated_folder", lambda: folder.mkdir(exist_ok=True) or folder)
    monkeypatch.setattr(codegen, "_ENTRIES", {})
    assert main(["validate", str(SMALL)]) == 0
    assert "first compiling the planar-3rpr kernels" in capsys.readouterr().out
    assert list(folder.iterdir()) == []


def test_the_fused_entry_is_generated_for_its_layout(tmp_path, monkeypatch):
    from isoscale import codegen, get_model
    from isoscale.optimizers import _fused

    monkeypatch.setattr(codegen, "_generated_folder", lambda: tmp_path)
    monkeypatch.setattr(codegen, "_ENTRIES", {})
    kernel = get_model("planar-3rpr").compiled()[0]
    entry, cached = _fused.kernel_for(kernel, (3, 3, 0))
    assert cached
    (path,) = tmp_path.glob("isoscale_fused_*.py")
    assert "_planar_3rpr_3_3_0_" in path.name
    assert "\nlayout = (3, 3, 0)\n" in path.read_text()
    other, _ = _fused.kernel_for(kernel, (3, 3, 2))
    assert other is not entry and len(list(tmp_path.glob("isoscale_fused_*.py"))) == 2


@pytest.mark.slow
@pytest.mark.parametrize("cold", [True, False])
def test_reproduce_says_it_compiles_first(cold, tmp_path, capsys, monkeypatch):
    from isoscale.optimizers import _fused

    monkeypatch.setattr(_fused, "is_compiled", lambda function: not cold)
    out = tmp_path / "out"
    assert main(["reproduce", "fig5a", "--quick", "--no-figures", "--out", str(out)]) == 0
    lines = capsys.readouterr().out.splitlines()
    # (the 3-RPR's pass, 8 s, and the 3 x 3 singular values, 25 s: reproduce runs Culling)
    said = "compiling the kernels on first use, about 33 s; cached afterwards"
    assert (said in lines[1:2]) is cold and (said in lines) is cold
