"""Cell culling by blocks of root cells: with checkpoints (resumed, refused) and on a Dask cluster."""

import json
import re

import numpy as np
import pytest
from test_cells import STUDY, random_3rpr_problem
from test_cells_indices import posed
from test_culling import assert_same_optimum

from isoscale.cli.main import main
from isoscale.optimizers import cell_culling, cull, exhaustive_search, optimize
from isoscale.optimizers import cells as cells_module
from isoscale.optimizers.blocks import Blocks, by_blocks
from isoscale.optimizers.checkpoint import CheckpointError


def _problem(seed):
    rng = np.random.default_rng(seed)
    constraints = ["l1 + l2 + l3 <= 15"] if seed % 3 == 2 else ()
    return random_3rpr_problem(rng, free_actuators=seed % 2 == 1, constraints=constraints)


def _block_size(problem, blocks=12):
    return max(1, problem.size // blocks)


@pytest.fixture
def counted(monkeypatch):
    """The blocks run in this process (their numbers, in order)."""
    ran = []
    original = cells_module._cell_block

    def counting(culling, engine, fused, block, *rest):
        ran.append(int(block))
        return original(culling, engine, fused, block, *rest)

    monkeypatch.setattr(cells_module, "_cell_block", counting)
    return ran


# -- the same answer ---------------------------------------------------------------------------
@pytest.mark.parametrize("seed", range(6))
def test_cells_with_a_checkpoint_match_exhaustive_search(seed, tmp_path):
    problem = _problem(seed)
    result = cell_culling(problem, checkpoint=tmp_path / "ck.json", block_size=_block_size(problem))
    assert result.method == f"cells by {result.blocks:,} blocks" and result.blocks > 4
    assert by_blocks(1) == "by 1 block" and by_blocks(1234) == "by 1,234 blocks"
    assert_same_optimum(exhaustive_search(problem), result)
    data = json.loads((tmp_path / "ck.json").read_text())
    assert data["method"] == "cells" and len(data["runs"]["optimize"]["blocks"]) == result.blocks


def test_auto_picks_cells_with_a_checkpoint_where_it_picks_them_without(tmp_path):
    problem = _problem(0)
    assert optimize(problem).method == "cells"
    result = optimize(problem, checkpoint=tmp_path / "ck.json", block_size=_block_size(problem))
    assert result.method.startswith("cells by")
    assert optimize(problem, paper=True).method == "culling (paper)"  # Culling's own option


def test_a_requirement_none_meets_gives_the_lowest_allowed_design_by_blocks(tmp_path):
    base = random_3rpr_problem(np.random.default_rng(3))
    problem = posed(base, "gii", {"capability": ">= 1000"})
    result = cell_culling(problem, checkpoint=tmp_path / "ck.json", block_size=_block_size(problem))
    assert result.method.startswith("cells by")
    assert_same_optimum(exhaustive_search(problem), result)


# -- interrupted and resumed -------------------------------------------------------------------
def test_an_interrupted_run_resumes_to_the_same_answer_without_redoing_a_block(tmp_path, counted):
    problem = _problem(1)
    path, size = tmp_path / "ck.json", _block_size(problem)
    reference = exhaustive_search(problem)
    states = []

    def stop(state):  # after the first block
        states.append(state)
        raise StopIteration

    stopped = cell_culling(problem, checkpoint=path, block_size=size, callback=stop)
    assert not stopped.success and len(states) == 1 and len(counted) == 1
    first = counted[0]
    assert list(json.loads(path.read_text())["runs"]["optimize"]["blocks"]) == [str(first)]
    counted.clear()
    resumed = cell_culling(problem, checkpoint=path, block_size=size)
    assert_same_optimum(reference, resumed)
    assert resumed.resumed == 1 and first not in counted
    assert sorted(counted) == [k for k in range(resumed.blocks) if k != first]  # each once
    counted.clear()
    again = cell_culling(problem, checkpoint=path, block_size=size)  # all finished: nothing redone
    assert_same_optimum(reference, again)
    assert again.resumed == again.blocks and counted == []


def test_a_forged_claim_of_a_cells_block_is_refused(tmp_path):
    import hashlib

    from isoscale.optimizers.checkpoint import canonical_runs

    problem = _problem(0)
    path, size = tmp_path / "ck.json", _block_size(problem)
    cell_culling(problem, checkpoint=path, block_size=size)
    data = json.loads(path.read_text())
    blocks = data["runs"]["optimize"]["blocks"]
    number = next(k for k in sorted(blocks, key=int) if blocks[k]["best"] is not None)
    other = next(k for k in sorted(blocks, key=int) if k != number)
    lo = cells_module.root_cells(problem, cells_module.cell_weights(problem), -(-problem.size // size))[0]
    outside = int(np.ravel_multi_index(tuple(lo[int(other)]), problem.design_space.shape))
    for forged, message in (
        (0.99, "claims GII 0.99"),
        (None, f"which is not in block {number} (the cell of grid indices"),
    ):
        changed = json.loads(json.dumps(data))
        best = changed["runs"]["optimize"]["blocks"][number]["best"]
        if forged is None:
            best[1] = outside
        else:
            best[0] = forged
        changed["checksum"] = hashlib.sha256(canonical_runs(changed["runs"]).encode()).hexdigest()
        path.write_text(json.dumps(changed))
        with pytest.raises(CheckpointError, match=re.escape(message)):
            cell_culling(problem, checkpoint=path, block_size=size)


# -- one method's checkpoint is not another's --------------------------------------------------
def test_a_culling_checkpoint_is_refused_by_cells_and_a_cells_one_by_culling(tmp_path):
    problem = _problem(0)
    size = _block_size(problem)
    culled, celled = tmp_path / "culling.json", tmp_path / "cells.json"
    cull(problem, checkpoint=culled, block_size=size)
    cell_culling(problem, checkpoint=celled, block_size=size)
    before = culled.read_bytes(), celled.read_bytes()
    with pytest.raises(
        CheckpointError, match="holds the blocks of method 'culling', not of this run's method 'cells'"
    ):
        cell_culling(problem, checkpoint=culled, block_size=size)
    with pytest.raises(
        CheckpointError, match="holds the blocks of method 'cells', not of this run's method 'culling'"
    ):
        cull(problem, checkpoint=celled, block_size=size)
    assert (culled.read_bytes(), celled.read_bytes()) == before  # neither rewritten
    # A file without a method (written before it was named) is Culling's.
    data = json.loads(celled.read_text())
    del data["method"]
    celled.write_text(json.dumps(data))
    with pytest.raises(CheckpointError, match="holds the blocks of method 'culling'"):
        cell_culling(problem, checkpoint=celled, block_size=size)


@pytest.mark.slow
def test_the_command_line_runs_cells_with_a_checkpoint_and_refuses_cullings_with_exit_2(tmp_path, capsys):
    study, out = tmp_path / "study.toml", tmp_path / "out.json"
    study.write_text(STUDY.format(optimizer=""))
    plain = tmp_path / "plain.json"
    assert main(["optimize", str(study), "--quiet", "--method", "cells", "--json", str(plain)]) == 0
    ck = tmp_path / "ck.json"
    args = ["optimize", str(study), "--quiet", "--block-size", "200", "--checkpoint", str(ck)]
    assert main([*args, "--method", "cells", "--json", str(out)]) == 0
    result = json.loads(out.read_text())
    assert result["best"] == json.loads(plain.read_text())["best"]
    assert result["stats"]["method"].startswith("cells by") and result["stats"]["resumed"] == 0
    assert main([*args, "--json", str(out)]) == 0  # "auto": cells, resumed
    assert json.loads(out.read_text())["stats"]["resumed"] == result["stats"]["blocks"]
    capsys.readouterr()
    assert main([*args, "--method", "culling"]) == 2
    err = capsys.readouterr().err
    assert "holds the blocks of method 'cells', not of this run's method 'culling'" in err
    assert "Traceback" not in err


# -- on a Dask cluster -------------------------------------------------------------------------
@pytest.fixture(scope="module")
def client():
    distributed = pytest.importorskip("distributed")
    # Two workers of one thread each in this process (quick to start; the blocks run on one core each).
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        yield client


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(4))
def test_cells_on_a_cluster_give_the_single_process_answer(client, seed, tmp_path):
    problem = _problem(seed)
    single = cell_culling(problem)
    size = _block_size(problem)
    distributed = cell_culling(problem, client=client, block_size=size)
    assert distributed.method.startswith("cells by") and distributed.blocks > 4
    assert_same_optimum(single, distributed)
    assert_same_optimum(exhaustive_search(problem), distributed)
    # On the cluster with a checkpoint, then resumed in one process.
    path = tmp_path / "ck.json"
    first = cell_culling(problem, client=client, checkpoint=path, block_size=size)
    again = cell_culling(problem, checkpoint=path, block_size=size)
    assert_same_optimum(single, first)
    assert_same_optimum(single, again)
    assert again.resumed == again.blocks


@pytest.mark.slow
def test_workers_on_the_command_line_run_cells(tmp_path):
    pytest.importorskip("distributed")
    study, out, plain = tmp_path / "study.toml", tmp_path / "out.json", tmp_path / "plain.json"
    study.write_text(STUDY.format(optimizer=""))
    assert main(["optimize", str(study), "--quiet", "--method", "cells", "--json", str(plain)]) == 0
    argv = ["optimize", str(study), "--quiet", "--method", "cells", "--workers", "2", "--block-size", "300"]
    assert main([*argv, "--json", str(out)]) == 0
    result = json.loads(out.read_text())
    assert result["best"] == json.loads(plain.read_text())["best"]
    assert result["stats"]["method"].startswith("cells by")


def test_the_blocks_designs_add_up_to_the_grid_for_the_progress_line():
    # Root cells differ in size: the progress line counts the designs of the finished blocks.
    problem = _problem(1)
    size = _block_size(problem)
    cells = cells_module.CellBlocks(cells_module.CellCulling(problem), size, None)
    plain = Blocks(problem, size)
    sizes = [cells.designs(k) for k in range(cells.count)]
    assert sum(sizes) == problem.size and len(set(sizes)) > 1
    assert sum(plain.designs(k) for k in range(plain.count)) == problem.size
