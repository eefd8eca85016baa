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

from common import culling_against_exhaustive, machine, pass_table  # this script's folder is on the path

from isoscale.grids import Axis
from isoscale.models import SerialChain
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

    pass_table(p, 200, "Jacobians")

    culling_against_exhaustive(p, 2_000)
    print(f"\nmachine: {machine()}")


if __name__ == "__main__":
    main()
