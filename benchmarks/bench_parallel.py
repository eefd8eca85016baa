"""Spatial parallel robots: the Gough-Stewart platform and the Delta robot, fused pass and Culling.

Prints, in one run on this machine, for each robot:

- pairs per second of the fused compiled pass (the model's compiled inverse Jacobian,
  normalisation, singular values: 6 x 6 for the hexapod, 3 x 3 for the Delta) against the same
  model in NumPy with ``numpy.linalg.svd``, on the same pairs, and their ratio;
- Culling on the whole design space (4 free parameters, ``32^4 = 1,048,576`` designs; the hexapod
  over 729 poses, 3 values on each of its six pose axes; the Delta over 7 x 7 x 4 = 196): its
  evaluations and seconds, against exhaustive search with the same kernels timed on a slice and
  extrapolated.

Usage::

    python benchmarks/bench_parallel.py            # 1,048,576 designs per robot
    python benchmarks/bench_parallel.py --quick    # 10^4 designs, a smoke run
"""

from __future__ import annotations

import argparse

from common import culling_against_exhaustive, machine, pass_table  # this script's folder is on the path

from isoscale.grids import Axis
from isoscale.models import Delta, GoughStewart
from isoscale.problem import DesignProblem


def hexapod_workspace(num: int) -> dict[str, Axis]:
    """The motion simulator's workspace: 5 cm and 10 deg about its home pose, ``num`` values per axis."""
    return {
        name: Axis.from_num(name, low, high, num)
        for name, low, high in (
            ("x", -0.05, 0.05),
            ("y", -0.05, 0.05),
            ("z", 0.55, 0.65),
            ("roll", -10, 10),
            ("pitch", -10, 10),
            ("yaw", -10, 10),
        )
    }


def hexapod(per_axis: int) -> DesignProblem:
    """A motion-simulator hexapod: radii and spreads free, legs of 0.4 to 0.9 m, 729 poses."""
    space = {
        "base_radius": Axis.from_num("base_radius", 0.4, 0.8, per_axis),
        "platform_radius": Axis.from_num("platform_radius", 0.2, 0.6, per_axis),
        "base_spread": Axis.from_num("base_spread", 0.0, 90.0, per_axis),
        "platform_spread": Axis.from_num("platform_spread", 0.0, 90.0, per_axis),
    }
    return DesignProblem(
        GoughStewart(),
        space,
        hexapod_workspace(3),
        [2000, 2000, 2000, 500, 500, 500],
        actuator_max=[5000] * 6,
        fixed={"leg_min": 0.4, "leg_max": 0.9},
    )


def delta(per_axis: int) -> DesignProblem:
    """A pick-and-place Delta robot: all four lengths free, a cylinder of 196 poses."""
    space = {
        "base_radius": Axis.from_num("base_radius", 0.1, 0.4, per_axis),
        "platform_radius": Axis.from_num("platform_radius", 0.03, 0.09, per_axis),
        "upper_arm": Axis.from_num("upper_arm", 0.2, 0.45, per_axis),
        "forearm": Axis.from_num("forearm", 0.6, 1.0, per_axis),
    }
    workspace = {
        "x": Axis.from_num("x", -0.3, 0.3, 7),
        "y": Axis.from_num("y", -0.3, 0.3, 7),
        "z": Axis.from_num("z", -0.9, -0.6, 4),
    }
    return DesignProblem(Delta(), space, workspace, [50, 50, 50], actuator_max=[40, 40, 40])


def run(name: str, problem: DesignProblem, slice_designs: int) -> None:
    print(
        f"## {name}: {problem.size:,} designs x {problem.workspace.size} poses = "
        f"{problem.brute_force_evaluations:,} pairs\n"
    )
    pass_table(problem, 500, "inverse Jacobians")
    culling_against_exhaustive(problem, slice_designs)
    print()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    parser.add_argument("--quick", action="store_true", help="10 values per axis instead of 32")
    args = parser.parse_args()
    per_axis = 10 if args.quick else 32
    print(f"# Parallel robot benchmark\n\nmachine: {machine()}\n")
    run("Gough-Stewart platform (6 x 6)", hexapod(per_axis), 2_000)
    run("Delta robot (3 x 3)", delta(per_axis), 5_000)


if __name__ == "__main__":
    main()
