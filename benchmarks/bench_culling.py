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
import os
import platform
import timeit

import numpy as np

from isoscale import get_model
from isoscale.evaluation import normalized_design_matrices
from isoscale.grids import Axis
from isoscale.numerics.scaling import joint_scaling
from isoscale.optimizers import cull, exhaustive_search
from isoscale.optimizers.evaluator import PairEvaluator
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


def numpy_pass(problem: DesignProblem, designs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The plain NumPy pass: NumPy Jacobians, normalisation, numpy.linalg.svd."""
    design, actuators = problem.designs(designs)
    normalized, _ = normalized_design_matrices(
        problem.model, design, problem.poses, problem.task_scaling, joint_scaling(actuators)
    )
    values = np.linalg.svd(normalized, compute_uv=False)
    return values[..., -1], values[..., 0]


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

    sliced = exhaustive_search(problem, stop_after=slice_designs)
    per_design = sliced.seconds / slice_designs
    exhaustive_seconds = per_design * problem.size
    print(
        f"\nExhaustive search: {slice_designs:,} designs timed in {sliced.seconds:.2f} s, "
        f"extrapolated to {exhaustive_seconds:,.0f} s for all {problem.size:,}"
    )
    print(f"Culling: {best.seconds:.2f} s  ->  {exhaustive_seconds / best.seconds:,.0f} x faster")

    rng = np.random.default_rng(0)
    designs = np.sort(rng.choice(problem.size, size=1000, replace=False))
    evaluator = PairEvaluator(problem)
    poses = np.arange(problem.workspace.size)
    fused_min, fused_max, _ = evaluator.at_poses(designs, poses)
    numpy_min, numpy_max = numpy_pass(problem, designs)
    # best of three runs each, on the same pairs
    fused = min(timeit.repeat(lambda: evaluator.at_poses(designs, poses), number=1, repeat=3))
    plain = min(timeit.repeat(lambda: numpy_pass(problem, designs), number=1, repeat=3))
    pairs = designs.size * poses.size
    agree = np.allclose(fused_max, numpy_max, rtol=1e-10) and np.allclose(
        fused_min, numpy_min, rtol=1e-6, atol=1e-9 * numpy_max.max()
    )
    print("\n| pass | pairs/s | ratio |\n|---|---:|---:|")
    print(f"| plain NumPy (Jacobians + numpy.linalg.svd) | {pairs / plain / 1e6:.2f} M | 1 |")
    print(
        f"| fused compiled (matrix + singular values) | {pairs / fused / 1e6:.1f} M | {plain / fused:.0f} x |"
    )
    print(f"(same {pairs:,} pairs, best of 3 runs each; results agree: {agree})")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="coarse grids, for a smoke run")
    parser.add_argument("--problem", choices=["fig5a", "fig5d", "all"], default="all")
    args = parser.parse_args()
    import numba

    print(f"# Culling benchmark ({'quick' if args.quick else 'full'})\n")
    print(
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores; "
        f"numpy {np.__version__}, numba {numba.__version__} "
        f"({numba.config.NUMBA_NUM_THREADS} threads)"
    )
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
