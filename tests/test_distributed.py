"""Culling by blocks: on a Dask LocalCluster of 2 worker processes, with checkpoints, with faults."""

import dataclasses
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from isoscale import DesignProblem, get_model
from isoscale.cli.main import main
from isoscale.grids import Axis
from isoscale.optimizers import cull, exhaustive_search
from isoscale.optimizers.checkpoint import CheckpointError
from isoscale.studies import load_study, optimize_study

# Slow: a Dask cluster of 2 worker processes, runs killed and resumed, Culling by blocks of fig5a and fig5d.
pytestmark = pytest.mark.slow

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
WORKSPACE = {
    "x": Axis.from_num("x", -5, 5, 11),
    "y": Axis.from_num("y", -5, 5, 11),
    "theta": Axis.from_num("theta", -30, 30, 7),
}


def fig5a() -> DesignProblem:
    """The paper's Fig. 5a problem on a coarse grid (45,000 designs)."""
    space = {name: Axis.from_step(name, 1.0, 10, 1.0) for name in ("l1", "l2", "l3")}
    space["theta0"] = Axis.from_step("theta0", 0, 179, 4.0)
    return DesignProblem(
        get_model("planar-3rpr"), space, WORKSPACE, [1, 5, 10], rotation=30, fixed={"l4": 20}
    )


def fig5d() -> DesignProblem:
    """Fig. 5d, with free actuator ratios, on a coarse grid (1,920,000 designs)."""
    space = {name: Axis.from_step(name, 1.0, 15, 1.5) for name in ("l1", "l2", "l3")}
    space["theta0"] = Axis.from_step("theta0", 0, 179, 6.0)
    space["f2"] = Axis.from_step("f2", 0.1, 1.5, 0.2)
    space["f3"] = Axis.from_step("f3", 0.1, 1.5, 0.2)
    return DesignProblem(
        get_model("planar-3rpr"),
        space,
        WORKSPACE,
        [1, 5, 10],
        rotation=30,
        actuator_max=[1, "f2", "f3"],
        fixed={"l4": 20},
    )


def random_problem(seed: int) -> DesignProblem:
    rng = np.random.default_rng(seed)
    space = {
        name: Axis.from_values(
            name, np.sort(rng.choice(np.arange(1.0, 12.0, 0.5), rng.integers(4, 9), replace=False))
        )
        for name in ("l1", "l2", "l3")
    }
    space["theta0"] = Axis.from_values(
        "theta0", np.sort(rng.choice(np.arange(0.0, 180.0, 3.0), 12, replace=False))
    )
    task = rng.uniform(0.5, 10.0, 3)
    return DesignProblem(
        get_model("planar-3rpr"), space, WORKSPACE, task, rotation=float(rng.uniform(0, 90)), fixed={"l4": 20}
    )


def hexapod_with_ties() -> DesignProblem:
    """leg_min below every leg: its three values rate the same, so the optimum is a tie."""
    space = {
        "base_radius": Axis.from_num("base_radius", 0.4, 0.8, 5),
        "platform_radius": Axis.from_num("platform_radius", 0.2, 0.5, 4),
        "base_spread": Axis.from_num("base_spread", 0, 40, 3),
        "leg_min": Axis.from_values("leg_min", [0.0, 0.01, 0.02]),
    }
    workspace = {name: Axis.from_num(name, -0.05, 0.05, 2) for name in ("x", "y")}
    workspace |= {"z": Axis.from_num("z", 0.5, 0.6, 2)}
    workspace |= {name: Axis.from_num(name, -10, 10, 2) for name in ("roll", "pitch", "yaw")}
    return DesignProblem(
        get_model("gough-stewart"), space, workspace, [2, 2, 2, 0.5, 0.5, 0.5], fixed={"platform_spread": 20}
    )


@pytest.fixture(scope="module")
def client():
    distributed = pytest.importorskip("distributed")
    from isoscale.optimizers.blocks import local_cluster

    with local_cluster(2) as cluster, distributed.Client(cluster) as client:
        yield client


def _same(a, b):
    assert a.success and b.success
    assert a.index == b.index and a.fun == b.fun, (a.index, a.fun, b.index, b.fun)


# -- the same answer ---------------------------------------------------------------------------
@pytest.mark.parametrize("make, block_size", [(fig5a, 4_000), (fig5d, 150_000)])
def test_the_cluster_gives_the_single_process_answer_on_the_paper_problems(client, make, block_size):
    problem = make()
    single = cull(problem)
    distributed = cull(problem, client=client, block_size=block_size)
    _same(single, distributed)
    assert distributed.blocks == -(-problem.size // block_size) and distributed.resumed == 0
    # The shared incumbent keeps the evaluations near the single run's.
    assert distributed.nfev < 1.25 * single.nfev


@pytest.mark.parametrize("seed", range(4))
def test_the_cluster_gives_exhaustive_searchs_answer_on_random_problems(client, seed):
    problem = random_problem(seed)
    _same(exhaustive_search(problem), cull(problem, client=client, block_size=int(problem.size // 7) + 1))


def test_ties_go_to_the_lowest_flat_index_across_blocks(client):
    problem = hexapod_with_ties()
    reference = exhaustive_search(problem)
    assert reference.x["leg_min"] == 0.0  # the tie's lowest index
    # Blocks of 7 designs: the three tied designs fall in different blocks.
    _same(reference, cull(problem, client=client, block_size=7))
    _same(reference, cull(problem, block_size=7, checkpoint=None, client=None))


def test_a_worker_killed_mid_run_costs_only_its_block(client):
    problem = fig5d()
    single = cull(problem)
    pids = list(client.run(os.getpid).values())
    killed = []

    def kill_one(state):
        if not killed:  # after the first block: one worker dies while others run
            os.kill(pids[0], signal.SIGKILL)
            killed.append(state.nit)

    distributed = cull(problem, client=client, block_size=60_000, callback=kill_one)
    assert killed
    _same(single, distributed)
    client.wait_for_workers(2, timeout=60)  # the nanny restarts it, for the other tests


# -- checkpoints -------------------------------------------------------------------------------
def test_a_checkpoint_resumes_a_finished_run_without_evaluating_a_block(tmp_path):
    problem = fig5a()
    path = tmp_path / "run.json"
    first = cull(problem, checkpoint=path, block_size=5_000)
    again = cull(problem, checkpoint=path, block_size=5_000)
    _same(cull(problem), first)
    _same(first, again)
    assert first.resumed == 0 and again.resumed == again.blocks == 9 and again.nfev == first.nfev
    data = json.loads(path.read_text())
    assert data["format"] == "isoscale-checkpoint" and len(data["runs"]["optimize"]["blocks"]) == 9


def test_a_checkpoint_of_another_run_is_refused(tmp_path):
    path = tmp_path / "run.json"
    cull(fig5a(), checkpoint=path, block_size=5_000)
    before = path.read_bytes()
    for problem, block_size in ((random_problem(0), 5_000), (fig5a(), 6_000)):
        with pytest.raises(CheckpointError, match="belongs to another run"):
            cull(problem, checkpoint=path, block_size=block_size)
    assert path.read_bytes() == before  # never mixed in, never overwritten
    path.write_text("{not json")
    with pytest.raises(CheckpointError, match="cannot be read"):
        cull(fig5a(), checkpoint=path)


_KILLED_RUN = """
import sys
sys.path.insert(0, {tests!r})
from test_distributed import fig5d
from isoscale.optimizers import cull
cull(fig5d(), checkpoint={path!r}, block_size=20_000, checkpoint_interval=0.05)
"""


def test_a_run_killed_with_sigkill_resumes_to_the_same_answer(tmp_path):
    path = tmp_path / "killed.json"
    script = _KILLED_RUN.format(tests=str(Path(__file__).parent), path=str(path))
    process = subprocess.Popen([sys.executable, "-c", script])
    blocks = 0
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and process.poll() is None:
            if path.exists():
                blocks = len(json.loads(path.read_text())["runs"]["optimize"]["blocks"])  # always whole
                if blocks >= 5:
                    break
            time.sleep(0.02)
    finally:
        process.send_signal(signal.SIGKILL)
        process.wait()
    assert 5 <= blocks < 96, f"the run was not caught mid-way ({blocks} blocks)"
    resumed = cull(fig5d(), checkpoint=path, block_size=20_000, checkpoint_interval=0.05)
    _same(cull(fig5d()), resumed)
    assert resumed.resumed >= blocks and resumed.blocks == 96


def test_the_command_line_resumes_and_reports_it(tmp_path, capsys):
    out, path = tmp_path / "result.json", tmp_path / "run.json"
    args = [
        "optimize",
        str(EXAMPLES / "rpr.toml"),
        "--quiet",
        "--block-size",
        "50",
        "--checkpoint",
        str(path),
    ]
    assert main([*args, "--json", str(out)]) == 0
    assert json.loads(out.read_text())["stats"]["resumed"] == 0
    assert main([*args, "--json", str(out)]) == 0
    stats = json.loads(out.read_text())["stats"]
    assert stats["resumed"] == stats["blocks"] > 1
    assert f"{stats['blocks']:,} blocks from the checkpoint" in capsys.readouterr().out
    assert main(["optimize", str(EXAMPLES / "fig5a.toml"), "--quiet", "--checkpoint", str(path)]) == 2
    assert "belongs to another run" in capsys.readouterr().err


def test_a_sweep_keeps_every_step_in_one_checkpoint(tmp_path, client):
    from isoscale.studies import parse_variation, sweep_study

    study = load_study(EXAMPLES / "rpr.toml")
    variation = [parse_variation("task.max[2]=0.5:2:3")]
    plain = sweep_study(study, variation)
    path = tmp_path / "sweep.json"
    first = sweep_study(study, variation, client=client, checkpoint=path, block_size=40)
    again = sweep_study(study, variation, checkpoint=path, block_size=40)
    for a, b, c in zip(plain.results, first.results, again.results, strict=True):
        _same(a, b)
        _same(b, c)
        assert c.resumed == c.blocks
    assert set(json.loads(path.read_text())["runs"]) == {"step-0", "step-1", "step-2"}


# -- the command line and Dask -----------------------------------------------------------------
def test_workers_on_the_command_line(tmp_path, capsys):
    pytest.importorskip("distributed")
    out = tmp_path / "result.json"
    args = ["optimize", str(EXAMPLES / "rpr.toml"), "--quiet", "--json", str(out)]
    assert main(args) == 0
    single = json.loads(out.read_text())["best"]
    assert main([*args, "--workers", "2", "--block-size", "50"]) == 0
    result = json.loads(out.read_text())
    assert result["best"]["index"] == single["index"] and result["best"]["gii"] == single["gii"]
    assert "cells by" in result["stats"]["method"]  # "auto": cells by blocks too
    assert main([*args, "--workers", "2", "--block-size", "50", "--method", "culling"]) == 0
    result = json.loads(out.read_text())
    assert result["best"]["index"] == single["index"] and result["best"]["gii"] == single["gii"]
    assert "culling by" in result["stats"]["method"]
    assert main([*args, "--workers", "0"]) == 2
    assert "--workers must be at least 1" in capsys.readouterr().err


def test_without_dask_the_workers_option_says_how_to_install_it(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed -> ImportError
    assert main(["optimize", str(EXAMPLES / "rpr.toml"), "--quiet", "--workers", "2"]) == 2
    assert 'pip install "isoscale[distributed]"' in capsys.readouterr().err
    assert main(["optimize", str(EXAMPLES / "rpr.toml"), "--quiet"]) == 0  # as today


def test_dask_is_imported_only_when_used(tmp_path):
    code = (
        "import sys\n"
        "from isoscale.studies import load_study, optimize_study\n"
        f"study = load_study({str(EXAMPLES / 'rpr.toml')!r})\n"
        "optimize_study(study)\n"
        f"optimize_study(study, checkpoint={str(tmp_path / 'run.json')!r}, block_size=50)\n"
        # (Pint imports dask's core when it is installed; the cluster library is only ours to import.)
        "assert 'distributed' not in sys.modules, 'distributed imported'\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def test_exhaustive_search_takes_no_cluster(tmp_path):
    study = dataclasses.replace(load_study(EXAMPLES / "rpr.toml"), method="exhaustive")
    with pytest.raises(ValueError, match="run Culling by blocks"):
        optimize_study(study, checkpoint=tmp_path / "x.json")


def _free_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_a_lost_scheduler_ends_the_run_with_a_clear_error_and_the_checkpoint_intact(tmp_path):
    pytest.importorskip("distributed")
    address = f"tcp://127.0.0.1:{_free_port()}"
    scheduler = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "distributed.cli.dask_scheduler",
            "--host",
            "127.0.0.1",
            "--port",
            address.rsplit(":", 1)[1],
            "--no-dashboard",
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    worker = subprocess.Popen(
        [sys.executable, "-m", "distributed.cli.dask_worker", address, "--nthreads", "1", "--no-dashboard"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env={**os.environ, "NUMBA_NUM_THREADS": "1"},
    )
    path = tmp_path / "lost.json"
    env = {**os.environ, "DASK_DISTRIBUTED__COMM__TIMEOUTS__CONNECT": "3s"}
    run = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "isoscale",
            "optimize",
            str(EXAMPLES / "fig5a.toml"),
            "--quiet",
            "--scheduler",
            address,
            "--checkpoint",
            str(path),
            "--block-size",
            "20000",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )
    try:
        deadline, blocks = time.monotonic() + 120, 0
        while time.monotonic() < deadline and run.poll() is None:
            if path.exists():
                blocks = len(json.loads(path.read_text())["runs"]["optimize"]["blocks"])
                if blocks >= 2:
                    break
            time.sleep(0.05)
        scheduler.send_signal(signal.SIGKILL)
        _, err = run.communicate(timeout=90)
    finally:
        for process in (scheduler, worker, run):
            process.kill()
            process.wait()
    assert blocks >= 2 and run.returncode == 4, (blocks, run.returncode, err[-2000:])
    assert "lost the Dask scheduler" in err and "run again with it to resume" in err
    assert "Traceback" not in err
    kept = json.loads(path.read_text())["runs"]["optimize"]["blocks"]
    assert len(kept) >= blocks
    resumed = optimize_study(load_study(EXAMPLES / "fig5a.toml"), checkpoint=path, block_size=20_000)
    assert resumed.resumed == len(kept)
    single = optimize_study(load_study(EXAMPLES / "fig5a.toml"))
    assert (resumed.index, resumed.fun) == (single.index, single.fun)
