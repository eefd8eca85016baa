"""A 6R arm (the Puma 560's DH table with four lengths free): the fused pass and Culling.

Prints, in one run on this machine:

- pairs per second of the fused compiled pass (the chain's compiled Jacobian, normalisation,
  the 6 x 6 singular-value kernel) against the same chain in NumPy with ``numpy.linalg.svd``,
  on the same design-pose pairs, and their ratio;
- Culling on the whole design space (``--designs`` designs x 1,000 joint-space poses): its
  evaluations and seconds, against exhaustive search with the same kernels timed on a slice and
  extrapolated.

Usage::

    python benchmarks/bench_serial_chain.py            # 32^4 = 1,048,576 designs x 1,000 poses
    python benchmarks/bench_serial_chain.py --quick    # 10^4 designs, a smoke run
"""

from __future__ import annotations

import argparse
import os
import platform
import timeit

import numpy as np
from bench_culling import numpy_pass  # the same plain NumPy pass (this script's folder is on the path)

from isoscale.grids import Axis
from isoscale.models import SerialChain
from isoscale.optimizers import cull, exhaustive_search
from isoscale.optimizers.evaluator import PairEvaluator
from isoscale.problem import DesignProblem

JOINTS = [
    {"type": "R", "d": 0.6718, "alpha": 90},
    {"type": "R", "a": "a2"},
    {"type": "R", "a": "a3", "d": "d3", "alpha": -90},
    {"type": "R", "d": "d4", "alpha": 90},
    {"type": "R", "alpha": -90},
    {"type": "R"},
]


def problem(per_axis: int) -> DesignProblem:
    chain = SerialChain(JOINTS, tool=[0, 0, 0.1])
    space = {
        "a2": Axis.from_num("a2", 0.3, 0.7, per_axis),
        "a3": Axis.from_num("a3", 0.0, 0.1, per_axis),
        "d3": Axis.from_num("d3", 0.05, 0.25, per_axis),
        "d4": Axis.from_num("d4", 0.3, 0.7, per_axis),
    }
    workspace = {
        "q1": Axis.single("q1", 0.0),
        "q2": Axis.from_num("q2", 15, 60, 10),
        "q3": Axis.from_num("q3", -200, -140, 10),
        "q4": Axis.single("q4", 0.0),
        "q5": Axis.from_num("q5", 30, 90, 10),
        "q6": Axis.single("q6", 0.0),
    }
    return DesignProblem(
        chain,
        space,
        workspace,
        [50, 50, 50, 5, 5, 5],
        rotation=[[0.866025403784, -0.5, 0], [0.5, 0.866025403784, 0], [0, 0, 1]],
        actuator_max=[150, 150, 100, 20, 20, 20],
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    parser.add_argument("--quick", action="store_true", help="10 values per axis instead of 32")
    args = parser.parse_args()
    p = problem(10 if args.quick else 32)
    print(
        f"# Serial chain benchmark: 6R, {p.size:,} designs x {p.workspace.size} poses = {p.brute_force_evaluations:,} pairs\n"
    )

    rng = np.random.default_rng(0)
    designs = np.sort(rng.choice(p.size, size=200, replace=False))
    poses = np.arange(p.workspace.size)
    evaluator = PairEvaluator(p)
    evaluator.at_poses(designs[:2], poses)  # compile or load from the cache
    fused_min, fused_max, _ = evaluator.at_poses(designs, poses)
    numpy_min, numpy_max = numpy_pass(p, designs)
    agree = np.allclose(fused_max, numpy_max, rtol=1e-12) and np.allclose(
        fused_min, numpy_min, rtol=1e-9, atol=1e-12 * numpy_max.max()
    )
    pairs = designs.size * poses.size
    fused = min(timeit.repeat(lambda: evaluator.at_poses(designs, poses), number=1, repeat=3))
    plain = min(timeit.repeat(lambda: numpy_pass(p, designs), number=1, repeat=3))
    print("| pass | pairs/s | ratio |")
    print("|---|---:|---:|")
    print(f"| plain NumPy (NumPy Jacobians + numpy.linalg.svd) | {pairs / plain / 1e6:.2f} M | 1 |")
    print(
        f"| fused compiled (Jacobian + normalisation + singular values) | {pairs / fused / 1e6:.2f} M | {plain / fused:.0f} x |"
    )
    print(f"(same {pairs:,} pairs, best of 3 runs each; results agree: {agree})\n")

    result = cull(p)
    design = " ".join(f"{k}={v:.4g}" for k, v in result.x.items())
    print(f"Culling: GII {result.fun:.4f} at {design}")
    print(
        f"  {result.nfev:,} evaluations = {100 * result.evaluation_fraction:.3f} % of brute force, "
        f"{result.nit} iterations, {result.seconds:.2f} s"
    )
    slice_designs = 2_000
    sliced = exhaustive_search(p, stop_after=slice_designs)
    exhaustive_seconds = sliced.seconds / slice_designs * p.size
    print(
        f"Exhaustive search: {slice_designs:,} designs timed in {sliced.seconds:.2f} s, "
        f"extrapolated to {exhaustive_seconds:,.0f} s for all {p.size:,}"
    )
    print(f"Culling is {exhaustive_seconds / result.seconds:,.0f} x faster")
    print(f"\n- CPU: {platform.processor() or platform.machine()}; cores: {os.cpu_count()}")
    print(f"- Python {platform.python_version()}, numpy {np.__version__}")


if __name__ == "__main__":
    main()
