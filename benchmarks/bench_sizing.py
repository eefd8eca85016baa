"""What sizing the actuators of one design costs over a large workspace (``actuator_sizing``).

Prints, in one run on this machine:

1. the box capability of ``--matrices`` random 6 x 6 matrices (a hexapod's) by the square
   path (one inverse each) against the general enumeration of the zonotope's facets, and the
   ball capability from the compiled extreme singular values against LAPACK's full SVD: the
   seconds of each, the ratio, and the largest relative difference;
2. ``actuator_sizing`` of the hexapod example's home design over a workspace of ``--num`` values
   per axis (``--num`` ** 6 poses) with the whole workspace at once (the baseline) and in pieces
   of ``MATRICES_AT_ONCE`` poses: the seconds, the peak of NumPy's allocations (tracemalloc) and
   whether both give the same sizing.

Usage::

    python benchmarks/bench_sizing.py               # 10^6 matrices, 10^6 poses
    python benchmarks/bench_sizing.py --quick       # 10^5 matrices, 6^6 = 46,656 poses
"""

from __future__ import annotations

import argparse
import time
import tracemalloc

import numpy as np
from bench_parallel import hexapod_workspace  # this script's folder is on the path
from common import machine

from isoscale.evaluation import MATRICES_AT_ONCE
from isoscale.models import GoughStewart
from isoscale.numerics.indices import _zonotope_inradius, box_capability, capability, singular_values
from isoscale.problem import DesignProblem
from isoscale.sizing import actuator_sizing


def _timed(function, *args):
    start = time.perf_counter()
    value = function(*args)
    return value, time.perf_counter() - start


def indices(count: int) -> None:
    matrices = np.random.default_rng(1).normal(size=(count, 6, 6))
    box_capability(matrices[:8], "parallel")  # (loads the compiled kernels)
    square, square_seconds = _timed(box_capability, matrices, "parallel")
    facets, facets_seconds = _timed(_zonotope_inradius, matrices)
    ball, ball_seconds = _timed(capability, matrices, "parallel")
    lapack, lapack_seconds = _timed(lambda m: singular_values(m)[..., -1], matrices)
    print(f"\n## {count:,} random 6 x 6 matrices\n")
    print("| quantity | isoscale (s) | baseline (s) | speed-up | largest relative difference |")
    print("|---|---:|---:|---:|---:|")
    for name, new, old, seconds, baseline in (
        ("box capability: inverse vs facets", square, facets, square_seconds, facets_seconds),
        ("capability: compiled vs LAPACK SVD", ball, lapack, ball_seconds, lapack_seconds),
    ):
        difference = float(np.max(np.abs(new - old) / old))
        print(f"| {name} | {seconds:.2f} | {baseline:.2f} | {baseline / seconds:.1f} | {difference:.1e} |")


def sizing(num: int) -> None:
    # The hexapod example's home design (as examples/hexapod.toml, legs unlimited).
    design = {
        "base_radius": [0.6],
        "platform_radius": [0.4],
        "base_spread": [20.0],
        "platform_spread": [30.0],
    }
    large = DesignProblem(
        GoughStewart(), design, hexapod_workspace(num), [2000] * 3 + [500] * 3, actuator_max=[5000] * 6
    )
    print(f"\n## actuator_sizing of the hexapod over {large.workspace.size:,} poses\n")
    print("| workspace held | seconds | peak of NumPy's allocations (MB) |")
    print("|---|---:|---:|")
    results = []
    for name, chunk in (("all at once (baseline)", large.workspace.size), ("in pieces", MATRICES_AT_ONCE)):
        tracemalloc.start()
        result, seconds = _timed(lambda c=chunk: actuator_sizing(large, 0, chunk_poses=c))
        peak = tracemalloc.get_traced_memory()[1] / 1e6
        tracemalloc.stop()
        results.append(result)
        print(f"| {name} | {seconds:.2f} | {peak:,.0f} |")
    print(f"\nthe same sizing: {results[0] == results[1]} (box capability {results[1].box_capability:.4f})")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--matrices", type=int)
    parser.add_argument("--num", type=int)
    args = parser.parse_args()
    print(f"# actuator sizing on {machine()}")
    indices(args.matrices or (100_000 if args.quick else 1_000_000))
    sizing(args.num or (6 if args.quick else 10))


if __name__ == "__main__":
    main()
