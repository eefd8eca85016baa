"""Checkpoints that cannot lie: checksum, field checks, re-evaluated claims, never rewritten when refused."""

from __future__ import annotations

import copy
import hashlib
import json
import math
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from isoscale.cli.main import main
from isoscale.optimizers.checkpoint import Checkpoint, CheckpointError, canonical_runs, check_run

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
#: The RPR arm on 12,600 designs (no pre-pass below 20,000: the first candidate is design 0, so
#: the next blocks find better designs and claim them), in 126 blocks of 100.
STUDY = (
    (EXAMPLES / "rpr.toml")
    .read_text()
    .replace("t1 = { min = 0.2, max = 8, step = 0.2 }", "t1 = { min = 0.4, max = 8, step = 0.4 }")
    .replace("f2 = { min = 0.05, max = 3, step = 0.05 }", "f2 = { min = 0.1, max = 3, step = 0.1 }")
)
DESIGNS, BLOCK, BLOCKS, POSES = 21 * 20 * 30, 100, 126, 11 * 11 * 37


def _sealed(data: dict[str, Any]) -> str:
    """``data`` with the checksum a forger who read the source would compute."""
    data = dict(data, checksum=hashlib.sha256(canonical_runs(data["runs"]).encode()).hexdigest())
    return json.dumps(data)


@pytest.fixture(scope="module")
def study(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("study") / "rpr.toml"
    assert STUDY.count("step = 0.4") == 1 and STUDY.count("step = 0.1 }") == 1
    path.write_text(STUDY)
    return path


def _args(study: Path) -> list[str]:
    # Culling's blocks of flat indices (cells' blocks, of root cells: tests/test_cells_blocks.py).
    return ["optimize", str(study), "--quiet", "--method", "culling", "--block-size", str(BLOCK)]


@pytest.fixture(scope="module")
def genuine(study, tmp_path_factory) -> tuple[bytes, dict[str, Any]]:
    """A finished run's checkpoint, and the result of the run (the plain run's)."""
    folder = tmp_path_factory.mktemp("genuine")
    path, out, plain = folder / "run.json", folder / "result.json", folder / "plain.json"
    assert main([*_args(study), "--checkpoint", str(path), "--json", str(out)]) == 0
    assert main(["optimize", str(study), "--quiet", "--method", "culling", "--json", str(plain)]) == 0
    result = json.loads(out.read_text())
    assert result["best"] == json.loads(plain.read_text())["best"]
    return path.read_bytes(), result


@pytest.fixture
def resume(study, capsys):
    def run(path: Path) -> tuple[int, str]:
        capsys.readouterr()
        code = main([*_args(study), "--checkpoint", str(path)])
        return code, capsys.readouterr().err

    return run


def test_the_file_has_a_checksum_and_resumes_to_the_same_answer(study, genuine, tmp_path):
    text, result = genuine
    data = json.loads(text)
    assert data["version"] == 2
    assert data["checksum"] == hashlib.sha256(canonical_runs(data["runs"]).encode()).hexdigest()
    assert result["best"]["gii"] > 0.1 and result["stats"]["blocks"] == BLOCKS
    path, out = tmp_path / "run.json", tmp_path / "again.json"
    path.write_bytes(text)
    assert main([*_args(study), "--checkpoint", str(path), "--json", str(out)]) == 0
    again = json.loads(out.read_text())
    assert again["best"] == result["best"] and again["stats"]["resumed"] == BLOCKS
    assert again["stats"]["evaluations"] == result["stats"]["evaluations"]  # the checks not counted
    assert path.read_bytes() == text  # nothing new: not rewritten
    # Every block records its own best design, inside the block, or null; some blocks claim one.
    blocks = data["runs"]["optimize"]["blocks"]
    claimed = [(int(k), b["best"]) for k, b in blocks.items() if b["best"] is not None]
    assert 2 <= len(claimed) < BLOCKS
    assert all(BLOCK * k <= best[1] < BLOCK * (k + 1) for k, best in claimed)
    assert max(best[0] for _, best in claimed) == result["best"]["gii"]


def _first_block(runs: dict[str, Any], claimed: bool, run: str = "optimize") -> str:
    blocks = runs[run]["blocks"]
    return next(k for k in sorted(blocks, key=int) if (blocks[k]["best"] is not None) == claimed)


def _raise_a_claim(runs):  # the issue's: a block's best GII raised
    block = runs["optimize"]["blocks"][_first_block(runs, claimed=True)]
    block["best"][0] = 0.5
    return "claims GII 0.5"


def _claim_for_a_pruned_block(runs):  # a block that found nothing now claims its first design
    number = _first_block(runs, claimed=False)
    runs["optimize"]["blocks"][number]["best"] = [0.9, BLOCK * int(number)]
    return "claims GII 0.9"


def _claim_outside_the_block(runs):  # its claim moved to a design of the next block
    number = _first_block(runs, claimed=True)
    best = runs["optimize"]["blocks"][number]["best"]
    best[1] = (best[1] + BLOCK) % DESIGNS
    return f"claims design {best[1]:,}, which is not in block {number}"


def _block_beyond_the_grid(runs):  # the issue's: a block beyond the grid
    blocks = runs["optimize"]["blocks"]
    blocks["126"] = dict(blocks["0"], block=126, best=[0.99, DESIGNS])
    return "runs.optimize.blocks.126 is beyond the grid, whose blocks are 0 to 125"


def _forged_start(runs):  # the issue's: the pre-pass's incumbent forged
    runs["optimize"]["start"]["best"] = [0.99, 17]
    return "runs.optimize.start.best claims GII 0.99 for design 17"


def _index_out_of_range(runs):
    runs["optimize"]["start"]["best"] = [0.1, DESIGNS]
    return "runs.optimize.start.best.1 must be a whole number from 0 to 12,599, got 12600"


def _probe_out_of_range(runs):
    probes = runs["optimize"]["start"]["probes"]
    probes.append(POSES)
    return f"start.probes.{len(probes) - 1} must be a whole number from 0 to 4,476, got 4477"


@pytest.mark.parametrize(
    "forge",
    [
        _raise_a_claim,
        _claim_for_a_pruned_block,
        _claim_outside_the_block,
        _block_beyond_the_grid,
        _forged_start,
        _index_out_of_range,
        _probe_out_of_range,
    ],
)
def test_a_forged_checkpoint_with_its_checksum_fixed_is_refused_and_left_as_it_is(
    genuine, tmp_path, resume, forge
):
    data = json.loads(genuine[0])
    message = forge(data["runs"])
    path = tmp_path / "forged.json"
    path.write_text(_sealed(data))
    before = path.read_bytes()
    code, err = resume(path)
    assert code == 2, err
    assert f"checkpoint {str(path)!r}" in err and message in err, err
    assert "Traceback" not in err and path.read_bytes() == before


def test_an_edit_that_does_not_fix_the_checksum_is_refused(genuine, tmp_path, resume):
    data = json.loads(genuine[0])
    data["runs"]["optimize"]["start"]["evaluations"] += 1  # harmless, but not what was written
    path = tmp_path / "edited.json"
    path.write_text(json.dumps(data))
    code, err = resume(path)
    assert code == 2 and "was corrupted or edited: its checksum" in err, err
    flipped = bytearray(genuine[0])
    digit = flipped.index(b",", flipped.index(b'"evaluations":')) - 1
    flipped[digit] ^= 1  # one bit of the count's last digit (the first may become a leading 0)
    path.write_bytes(bytes(flipped))
    code, err = resume(path)
    assert code == 2 and "corrupted or edited" in err, err


@pytest.mark.parametrize("version", [1, 2.0, "2", True])
def test_a_checkpoint_of_another_version_is_refused_with_a_clear_message(genuine, tmp_path, resume, version):
    data = json.loads(genuine[0])
    data["version"] = version
    del data["checksum"]
    path = tmp_path / "old.json"
    path.write_text(json.dumps(data))
    code, err = resume(path)
    shown = repr(version)
    assert code == 2 and f"has version {shown}; this isoscale reads and writes version 2 only" in err, err
    assert "remove it to start afresh" in err


# -- malformed fields: refused naming the file and the key, at load (no problem needed) ----------
_RUN = {
    "start": {"best": [0.15, 123], "probes": [1, 2], "evaluations": 10, "candidates": 2},
    "blocks": {
        "3": {"block": 3, "best": None, "evaluations": 5, "candidates": 1, "iterations": 1, "survivors": 0}
    },
}


def _set(path: tuple, value: Any, delete: bool = False) -> dict[str, Any]:
    run = copy.deepcopy(_RUN)
    node = run
    for key in path[:-1]:
        node = node[key]
    if delete:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return run


MALFORMED = [
    (_set(("start",), "x"), "runs.optimize.start must be a table, got 'x'"),
    (_set(("blocks",), []), "runs.optimize.blocks must be a table, got []"),
    (_set(("blocks", "3", "evaluations"), None, delete=True), "runs.optimize.blocks.3 has no 'evaluations'"),
    (
        _set(("blocks", "3", "evaluations"), "x"),
        "runs.optimize.blocks.3.evaluations must be a whole number >= 0, got 'x'",
    ),
    (
        _set(("blocks", "3", "evaluations"), True),
        "blocks.3.evaluations must be a whole number >= 0, got True",
    ),
    (_set(("blocks", "3", "evaluations"), -1), "blocks.3.evaluations must be a whole number >= 0, got -1"),
    (_set(("blocks", "3", "iterations"), 2.0), "blocks.3.iterations must be a whole number >= 0, got 2.0"),
    (_set(("blocks", "3", "block"), 4), "runs.optimize.blocks.3.block must be its key, 3, got 4"),
    (_set(("blocks", "3", "best"), [0.5]), "blocks.3.best must be a pair [gii, design index], got [0.5]"),
    (_set(("blocks", "3", "best"), [True, 3]), "blocks.3.best.0 must be a GII from 0 to 1, got True"),
    (_set(("blocks", "3", "best"), [1.5, 3]), "blocks.3.best.0 must be a GII from 0 to 1, got 1.5"),
    (_set(("blocks", "3", "best"), [0.5, "3"]), "blocks.3.best.1 must be a whole number >= 0, got '3'"),
    (_set(("start", "probes"), {"0": 1}), "runs.optimize.start.probes must be a list of pose indices"),
    (_set(("start", "probes"), [1, False]), "runs.optimize.start.probes.1 must be a whole number >= 0"),
    (_set(("start", "candidates"), None, delete=True), "runs.optimize.start has no 'candidates'"),
    (_set(("start",), None), "runs.optimize has finished blocks but no start"),
    (
        _set(("blocks", "03"), _RUN["blocks"]["3"]),
        "blocks must be keyed by block numbers (0, 1, ...), got '03'",
    ),
    (_set(("blocks", "-1"), _RUN["blocks"]["3"]), "keyed by block numbers (0, 1, ...), got '-1'"),
    (_set(("blocks", "9" * 5000), _RUN["blocks"]["3"]), "keyed by block numbers (0, 1, ...), got '9999"),
    (_set(("blocks", "3"), 7), "runs.optimize.blocks.3 must be a table, got 7"),
    ("x", "runs.optimize must be a table, got 'x'"),
]


def _file(tmp_path: Path, run: Any, fingerprint: str = "f" * 64) -> Path:
    path = tmp_path / "ck.json"
    data = {
        "format": "isoscale-checkpoint",
        "version": 2,
        "fingerprint": fingerprint,
        "runs": {"optimize": run},
    }
    path.write_text(_sealed(data))
    return path


@pytest.mark.parametrize("run, message", MALFORMED)
def test_a_malformed_field_is_refused_naming_the_file_and_the_key(tmp_path, run, message):
    path = _file(tmp_path, run)
    before = path.read_bytes()
    with pytest.raises(CheckpointError) as error:
        Checkpoint(path, "f" * 64)
    assert str(error.value).startswith(f"checkpoint {str(path)!r}: ") and message in str(error.value)
    assert len(str(error.value)) < 300 and path.read_bytes() == before


@pytest.mark.parametrize("token", ["NaN", "Infinity", "-Infinity", "1e400"])
def test_nan_and_infinity_tokens_are_refused(tmp_path, token):
    path = _file(tmp_path, _RUN)
    path.write_text(path.read_text().replace("0.15", token))
    with pytest.raises(
        CheckpointError, match=f"cannot be read \\({token} is not a number a checkpoint may hold"
    ):
        Checkpoint(path, "f" * 64)


def test_a_genuine_record_passes_and_the_ranges_are_those_of_the_grid(tmp_path):
    Checkpoint(_file(tmp_path, _RUN), "f" * 64)  # types only: no error
    check_run(_RUN, "checkpoint 'x'", "optimize", designs=124, poses=3, blocks=4)
    for sizes, message in (
        ({"designs": 123, "poses": 3, "blocks": 4}, "start.best.1 must be a whole number from 0 to 122"),
        ({"designs": 124, "poses": 2, "blocks": 4}, "start.probes.1 must be a whole number from 0 to 1"),
        ({"designs": 124, "poses": 3, "blocks": 3}, "blocks.3 is beyond the grid, whose blocks are 0 to 2"),
    ):
        with pytest.raises(CheckpointError, match=message):
            check_run(_RUN, "checkpoint 'x'", "optimize", **sizes)
    # A block's survivors are at most the grid's designs.
    with pytest.raises(
        CheckpointError, match=r"blocks\.3\.survivors must be a whole number from 0 to 124, got 125"
    ):
        check_run(
            _set(("blocks", "3", "survivors"), 125),
            "checkpoint 'x'",
            "optimize",
            designs=124,
            poses=3,
            blocks=4,
        )
    check_run(
        _set(("blocks", "3", "survivors"), 124), "checkpoint 'x'", "optimize", designs=124, poses=3, blocks=4
    )


def test_nothing_that_is_not_finite_is_ever_written(tmp_path):
    path = tmp_path / "ck.json"
    checkpoint = Checkpoint(path, "f" * 64)
    checkpoint.run("optimize")["start"] = dict(_RUN["start"], best=[math.nan, 3])
    with pytest.raises(RuntimeError, match="not written"):
        checkpoint.save(force=True)
    assert not path.exists()
    checkpoint.run("optimize")["start"] = _RUN["start"]
    checkpoint.save(force=True)
    assert Checkpoint(path, "f" * 64).runs == {"optimize": {"start": _RUN["start"], "blocks": {}}}


def test_a_refused_checkpoint_is_never_written(tmp_path):
    path = _file(tmp_path, _RUN)
    before = path.read_bytes()
    checkpoint = Checkpoint(path, "f" * 64)
    checkpoint.runs["optimize"]["blocks"]["4"] = dict(_RUN["blocks"]["3"], block=4)
    checkpoint.refuse(CheckpointError("x"))
    checkpoint.save(force=True)
    assert path.read_bytes() == before


def test_a_fifo_is_refused_without_blocking(tmp_path):
    path = tmp_path / "fifo.json"
    os.mkfifo(path)
    with pytest.raises(CheckpointError, match="is not a regular file"):
        Checkpoint(path, "f" * 64)


_JSON = st.recursive(
    st.none() | st.booleans() | st.integers(-(10**20), 10**20) | st.floats() | st.text(max_size=5),
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=4), inner, max_size=3),
    max_leaves=8,
)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(where=st.sampled_from(["start", "blocks"]), value=_JSON, data=st.data())
def test_fuzzed_records_load_or_are_refused_with_a_checkpoint_error(tmp_path, where, value, data):
    run = copy.deepcopy(_RUN)
    node = run[where]
    keys = list(node) if isinstance(node, dict) else []
    key = data.draw(st.sampled_from([*keys, "new"]))
    if key in keys and isinstance(node[key], dict):  # one level deeper: a block's field
        node = node[key]
        key = data.draw(st.sampled_from([*node, "new"]))
    node[key] = value
    try:
        text = _sealed(
            {"format": "isoscale-checkpoint", "version": 2, "fingerprint": "f" * 64, "runs": {"o": run}}
        )
    except ValueError:  # NaN: a file with a NaN token (refused above)
        return
    path = tmp_path / "fuzz.json"
    path.write_text(text)
    try:
        loaded = Checkpoint(path, "f" * 64)
        check_run(loaded.runs["o"], "checkpoint", "o", designs=1000, poses=10, blocks=10)
    except CheckpointError as error:
        assert str(error).startswith("checkpoint") and len(str(error)) < 400


# -- memory before work ------------------------------------------------------------------------
_HUGE_RUN = """
import resource, sys, tracemalloc
from isoscale import DesignProblem, get_model
from isoscale.grids import Axis
from isoscale.optimizers import cull

per_axis, block_size, path = int(sys.argv[1]), int(sys.argv[2]) or None, sys.argv[3]
space = {n: Axis.from_num(n, 1, 10, per_axis) for n in ("l1", "l2", "l3")}
space["theta0"] = Axis.from_num("theta0", 0, 179, per_axis)
workspace = {n: Axis.from_num(n, -5, 5, 3) for n in ("x", "y")} | {"theta": Axis.from_num("theta", -30, 30, 3)}
problem = DesignProblem(get_model("planar-3rpr"), space, workspace, [1, 5, 10], rotation=30, fixed={"l4": 20})
states = []

def stop(state):  # after the first block
    states.append(state)
    raise StopIteration

# Compiled first, on a small problem of the same kinds: a cold compile alone takes over a GB.
small = {n: Axis.from_num(n, 1, 10, 3) for n in ("l1", "l2", "l3")} | {"theta0": Axis.from_num("theta0", 0, 179, 3)}
warm = DesignProblem(get_model("planar-3rpr"), small, workspace, [1, 5, 10], rotation=30, fixed={"l4": 20})
cull(warm, checkpoint=path + ".warm", block_size=10, prepass=False, callback=stop)
states.clear()
tracemalloc.start()  # NumPy's allocations are traced too
result = cull(problem, checkpoint=path, block_size=block_size, prepass=False, callback=stop)
traced = tracemalloc.get_traced_memory()[1] // 2**20
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss // 1024
print(problem.size, result.blocks, len(states), result.success, traced, peak)
"""


@pytest.mark.parametrize(
    "per_axis, block_size, blocks",
    [(5623, 0, 953_394_014), (1000, 1000, 10**9)],  # 10^15 designs by 2^20; 10^12 by 1,000
)
def test_a_huge_checkpointed_run_starts_its_first_block_in_bounded_memory(
    tmp_path, per_axis, block_size, blocks
):
    path = tmp_path / "huge.json"
    done = subprocess.run(
        [sys.executable, "-c", _HUGE_RUN, str(per_axis), str(block_size), str(path)],
        capture_output=True,
        text=True,
        timeout=600,
        env=os.environ | {"PYTHONPATH": str(Path(__file__).resolve().parents[1] / "src")},
    )
    assert done.returncode == 0, done.stderr
    size, counted, states, success, traced, peak = done.stdout.split()
    assert int(size) == per_axis**4 >= 10**12 and int(counted) == blocks
    assert int(states) == 1 and success == "False"  # stopped after its first block
    # The list of pending blocks took > 4 GB; the run's own allocations are those of one block (the
    # resident set's peak is the compiler's with a cold cache, or about 350 MB warm).
    assert int(traced) < 400, f"the run allocated {traced} MB"  # measured 133 MB (a block of 2^20)
    assert int(peak) < 2500, f"peak resident set {peak} MB"
    assert len(json.loads(path.read_text())["runs"]["optimize"]["blocks"]) == 1


def test_a_sweep_with_one_forged_step_is_refused_and_left_as_it_is(study, tmp_path):
    from isoscale.studies import load_study, parse_variation, sweep_study

    # ("auto": cells by blocks of root cells, their claims checked as Culling's)
    loaded, variation = load_study(study), [parse_variation("task.max[2]=2:5:2")]
    path = tmp_path / "sweep.json"
    first = sweep_study(loaded, variation, checkpoint=path, block_size=10 * BLOCK)
    genuine = path.read_bytes()
    data = json.loads(genuine)
    claimed = _first_block(data["runs"], claimed=True, run="step-1")
    data["runs"]["step-1"]["blocks"][claimed]["best"][0] = 0.9
    path.write_text(_sealed(data))
    before = path.read_bytes()
    with pytest.raises(CheckpointError, match=f"runs.step-1.blocks.{claimed}.best claims GII 0.9"):
        sweep_study(loaded, variation, checkpoint=path, block_size=10 * BLOCK)
    assert path.read_bytes() == before
    path.write_bytes(genuine)
    again = sweep_study(loaded, variation, checkpoint=path, block_size=10 * BLOCK)
    assert [(r.index, r.fun, r.resumed) for r in again.results] == [
        (r.index, r.fun, r.blocks) for r in first.results
    ]
    assert all(r.method.startswith("cells by") for r in first.results)
