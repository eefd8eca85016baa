"""Culling against exhaustive search on the paper's Fig. 5a and Fig. 5d problems.

Prints, for each problem, in one run on this machine:

- the answer (design and GII) against the published one;
- Culling's matrix evaluations as a fraction of |P| x |W|, for the algorithm
  as the paper writes it and for each improvement switched on in turn;
- Culling's wall time against exhaustive search with the same kernels
  (exhaustive search is timed on a slice of P and extrapolated);
- evaluations per second of the fused compiled pass against a plain NumPy
  pass (NumPy-built Jacobians, ``numpy.linalg.svd``) on the same pairs.

Usage::

    python benchmarks/bench_culling.py            # Fig. 5a and Fig. 5d
    python benchmarks/bench_culling.py --quick    # coarser grids, a smoke run
"""

from __future__ import annotations

import argparse

from common import exhaustive_seconds, machine, pass_table  # this script's folder is on the path

from isoscale import get_model
from isoscale.grids import Axis
from isoscale.optimizers import cull, exhaustive_search
from isoscale.problem import DesignProblem
from isoscale.reproduction import published_designs

WORKSPACE = {
    "x": Axis.from_num("x", -5, 5, 11),
    "y": Axis.from_num("y", -5, 5, 11),
    "theta": Axis.from_num("theta", -30, 30, 7),
}


def _published(name: str) -> dict:
    """The published design and GII (from the package's one table of published values)."""
    design = published_designs()[name]
    return {**design.params, "gii": design.gii}


def fig5a(quick: bool) -> tuple[DesignProblem, dict]:
    step, theta_step = (1.0, 4.0) if quick else (0.25, 1.0)
    space = {name: Axis.from_step(name, step, 10, step) for name in ("l1", "l2", "l3")}
    space["theta0"] = Axis.from_step("theta0", 0, 179, theta_step)
    problem = DesignProblem(
        get_model("planar-3rpr"), space, WORKSPACE, [1, 5, 10], rotation=30, fixed={"l4": 20}
    )
    return problem, _published("fig5a")


def fig5d(quick: bool) -> tuple[DesignProblem, dict]:
    step, theta_step, ratio_step = (1.5, 6.0, 0.2) if quick else (0.5, 2.0, 0.1)
    space = {name: Axis.from_step(name, 1.0, 15, step) for name in ("l1", "l2", "l3")}
    space["theta0"] = Axis.from_step("theta0", 0, 179, theta_step)
    space["f2"] = Axis.from_step("f2", 0.1, 1.5, ratio_step)
    space["f3"] = Axis.from_step("f3", 0.1, 1.5, ratio_step)
    problem = DesignProblem(
        get_model("planar-3rpr"),
        space,
        WORKSPACE,
        [1, 5, 10],
        rotation=30,
        actuator_max=[1, "f2", "f3"],
        fixed={"l4": 20},
    )
    return problem, _published("fig5d")


_MAX_ABLATION_DESIGNS = 50_000_000

VARIANTS = [
    ("as in the paper: first design first, 1 candidate and 2 poses per round", {"paper": True}),
    ("improved, without the coarse pre-pass", {"prepass": False}),
    ("improved, with 1 candidate per round", {"max_candidates": 1}),
    ("improved (default): pre-pass, pose by pose, up to 16 candidates", {}),
]


def run(name: str, problem: DesignProblem, published: dict, slice_designs: int) -> None:
    print(
        f"\n## {name}: {problem.size:,} designs x {problem.workspace.size} poses "
        f"= {problem.brute_force_evaluations:,} pairs\n"
    )
    rows, best = [], None
    # The variants without a good first candidate keep most designs after the
    # first pass: on the largest problems they would need tens of GB.
    variants = VARIANTS if problem.size <= _MAX_ABLATION_DESIGNS else VARIANTS[-1:]
    for label, options in variants:
        result = cull(problem, **options)
        rows.append((label, result))
        best = result if not options else best
    print("| Culling variant | evaluations | fraction of brute force | candidates | iterations | seconds |")
    print("|---|---:|---:|---:|---:|---:|")
    for label, result in rows:
        print(
            f"| {label} | {result.nfev:,} | {100 * result.evaluation_fraction:.3f} % | "
            f"{result.candidates:,} | {result.nit} | {result.seconds:.2f} |"
        )
    answers = {(r.index, r.fun) for _, r in rows}
    if len(rows) > 1:
        print(f"\nAll variants agree: {len(answers) == 1}")

    design = " ".join(f"{k}={v:g}" for k, v in best.x.items() if k != "l4")
    target = " ".join(f"{k}={v:g}" for k, v in published.items() if k != "gii")
    print(f"Answer: GII {best.fun:.4f} at {design}  (published {published['gii']} at {target})")

    seconds = exhaustive_seconds(problem, slice_designs)
    print(f"Culling: {best.seconds:.2f} s  ->  {seconds / best.seconds:,.0f} x faster\n")
    pass_table(problem, 1000, "Jacobians")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="coarse grids, for a smoke run")
    parser.add_argument("--problem", choices=["fig5a", "fig5d", "all"], default="all")
    args = parser.parse_args()
    print(f"# Culling benchmark ({'quick' if args.quick else 'full'})\n")
    print(f"machine: {machine()}")
    warm, _ = fig5a(quick=True)
    cull(warm)  # compile the kernels before timing
    exhaustive_search(warm, stop_after=100)
    if args.problem in ("fig5a", "all"):
        problem, published = fig5a(args.quick)
        run("Fig. 5a", problem, published, 2_000 if args.quick else 20_000)
    if args.problem in ("fig5d", "all"):
        problem, published = fig5d(args.quick)
        run("Fig. 5d (free f2/f1, f3/f1)", problem, published, 2_000 if args.quick else 20_000)


if __name__ == "__main__":
    main()
