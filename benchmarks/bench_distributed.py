"""Culling on a Dask cluster: the paper's Fig. 5d at its resolution, and Dask's overhead.

Prints, in one run on this machine:

- Fig. 5d (493,877,250 designs x 847 poses) culled in one process (both cores as Numba threads,
  then one), and by blocks on a Dask LocalCluster of 1 and of 2 worker processes (one thread
  each): seconds, matrix evaluations, blocks, and whether every run gives the same design;
- the overhead of Dask on a small problem (Fig. 5a on a coarse grid, 45,000 designs): one process
  against 2 workers, and the time to start the local cluster;
- the extrapolation to N machines, with its assumptions.

Usage::

    python benchmarks/bench_distributed.py            # Fig. 5d at the paper's resolution
    python benchmarks/bench_distributed.py --quick    # Fig. 5d on a coarse grid, a smoke run
"""

from __future__ import annotations

import argparse
import logging
import time

import numba
from bench_culling import fig5a, fig5d  # this script's folder is on the path
from common import machine
from distributed import Client, LocalCluster

from isoscale.optimizers import cull
from isoscale.optimizers.blocks import local_cluster


def started_cluster(workers: int) -> tuple[LocalCluster, Client, float]:
    start = time.perf_counter()
    cluster = local_cluster(workers, silence_logs=logging.ERROR)
    return cluster, Client(cluster), time.perf_counter() - start


def row(label: str, result, reference) -> str:
    same = (result.index, result.fun) == (reference.index, reference.fun)
    return (
        f"| {label} | {result.seconds:.1f} | {result.nfev:,} | {result.nfev / reference.nfev:.3f} | "
        f"{result.blocks or '-'} | {same} |"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    parser.add_argument("--quick", action="store_true", help="Fig. 5d on a coarse grid")
    args = parser.parse_args()
    print(f"# Distributed Culling benchmark\n\nmachine: {machine()}\n")
    problem, _ = fig5d(args.quick)
    small, _ = fig5a(quick=True)
    cull(small)  # compile (or load) the kernels before timing

    print(f"## Fig. 5d: {problem.size:,} designs x {problem.workspace.size} poses\n")
    print("| run | seconds | evaluations | against one process | blocks | same design and GII |")
    print("|---|---:|---:|---:|---:|---|")
    single = cull(problem)
    print(row(f"one process, {numba.get_num_threads()} Numba threads", single, single), flush=True)
    threads = numba.get_num_threads()
    numba.set_num_threads(1)
    one_thread = cull(problem)
    numba.set_num_threads(threads)
    print(row("one process, 1 thread", one_thread, single), flush=True)
    startup = {}
    for workers in (2, 1):  # (the larger first: a second cluster in the same process ran slower)
        cluster, client, startup[workers] = started_cluster(workers)
        with cluster, client:
            cull(small, client=client, block_size=5_000)  # load the kernels in the workers
            result = cull(problem, client=client)
        print(
            row(f"LocalCluster, {workers} worker process{'es' if workers > 1 else ''}", result, single),
            flush=True,
        )
        if workers == 1:
            one_worker = result
        else:
            two_workers = result
    speedup = one_worker.seconds / two_workers.seconds
    print(f"\n2 workers against 1: {speedup:.2f} x (parallel efficiency {100 * speedup / 2:.0f} %)\n")

    print(f"## Dask's overhead: Fig. 5a on a coarse grid, {small.size:,} designs\n")
    cluster, client, started = started_cluster(2)
    with cluster, client:
        cull(small, client=client, block_size=5_000)
        distributed = min(
            (cull(small, client=client, block_size=5_000) for _ in range(3)), key=lambda r: r.seconds
        )
    plain = min((cull(small) for _ in range(3)), key=lambda r: r.seconds)
    print(
        f"one process {plain.seconds:.3f} s; 2 workers, {distributed.blocks} blocks: {distributed.seconds:.3f} s "
        f"(best of 3 each); starting the local cluster: {started:.1f} s\n"
    )

    blocks = two_workers.blocks
    per_block = (two_workers.seconds * 2) / blocks
    print("## Extrapolation to N machines of c cores\n")
    print(
        f"With {blocks} blocks of about {per_block:.2f} core-seconds each (measured above), N machines of c cores "
        f"take about (pre-pass) + {blocks} x {per_block:.2f} s / (N c), as long as N c is well below {blocks} "
        "(every core has blocks to run) and the scheduler keeps up (a few ms per block). Assumed: the same "
        "cores, blocks of equal cost, and the incumbent shared as here (the evaluations stay within a few per "
        "cent of one process)."
    )


if __name__ == "__main__":
    main()
