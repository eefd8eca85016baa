"""What the benchmark scripts share: the plain NumPy pass, the fused pass against it, and
exhaustive search timed on a slice and extrapolated (all measured in the calling run)."""

from __future__ import annotations

import os
import platform
import timeit

import numpy as np

from isoscale.evaluation import normalized_design_matrices
from isoscale.numerics.scaling import joint_scaling
from isoscale.optimizers import cull, exhaustive_search
from isoscale.optimizers.evaluator import PairEvaluator
from isoscale.problem import DesignProblem


def numpy_pass(problem: DesignProblem, designs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The plain NumPy pass: NumPy design matrices, normalisation, numpy.linalg.svd."""
    design, actuators = problem.designs(designs)
    normalized, _ = normalized_design_matrices(
        problem.model, design, problem.poses, problem.task_scaling, joint_scaling(actuators)
    )
    values = np.linalg.svd(normalized, compute_uv=False)
    k = min(normalized.shape[-2:]) - 1  # the min(n, m)-th singular value
    return values[..., k], values[..., 0]


def pass_table(problem: DesignProblem, count: int, label: str = "matrix") -> None:
    """Print pairs per second of the fused compiled pass against :func:`numpy_pass` on ``count``
    random designs x every pose (best of 3 runs each), their ratio, and whether they agree."""
    rng = np.random.default_rng(0)
    designs = np.sort(rng.choice(problem.size, size=min(count, problem.size), replace=False))
    poses = np.arange(problem.workspace.size)
    evaluator = PairEvaluator(problem)
    evaluator.at_poses(designs[:2], poses)  # compile or load from the cache
    fused_min, fused_max, _ = evaluator.at_poses(designs, poses)
    numpy_min, numpy_max = numpy_pass(problem, designs)
    valid = numpy_max > 0  # unreachable pairs: both passes give 0
    agree = np.allclose(fused_max[valid], numpy_max[valid], rtol=1e-10) and np.allclose(
        fused_min[valid], numpy_min[valid], rtol=1e-6, atol=1e-9 * numpy_max.max()
    )
    fused = min(timeit.repeat(lambda: evaluator.at_poses(designs, poses), number=1, repeat=3))
    plain = min(timeit.repeat(lambda: numpy_pass(problem, designs), number=1, repeat=3))
    pairs = designs.size * poses.size
    print("| pass | pairs/s | ratio |\n|---|---:|---:|")
    print(f"| plain NumPy ({label} + numpy.linalg.svd) | {pairs / plain / 1e6:.2f} M | 1 |")
    print(
        f"| fused compiled ({label} + normalisation + singular values) | {pairs / fused / 1e6:.2f} M | {plain / fused:.0f} x |"
    )
    print(f"(same {pairs:,} pairs, best of 3 runs each; results agree: {agree})\n")


def exhaustive_seconds(problem: DesignProblem, slice_designs: int) -> float:
    """Exhaustive search with the same kernels timed on the first ``slice_designs`` designs and
    extrapolated to all of them (printed)."""
    sliced = exhaustive_search(problem, stop_after=slice_designs)
    seconds = sliced.seconds / slice_designs * problem.size
    print(
        f"Exhaustive search: {slice_designs:,} designs timed in {sliced.seconds:.2f} s, "
        f"extrapolated to {seconds:,.0f} s for all {problem.size:,}"
    )
    return seconds


def culling_against_exhaustive(problem: DesignProblem, slice_designs: int) -> None:
    """Print Culling's answer, evaluations and seconds, and its speed-up over exhaustive search."""
    result = cull(problem)
    design = " ".join(f"{k}={v:.4g}" for k, v in result.x.items())
    print(f"Culling: GII {result.fun:.4f} at {design}")
    print(
        f"  {result.nfev:,} evaluations = {100 * result.evaluation_fraction:.3f} % of brute force, "
        f"{result.nit} iterations, {result.seconds:.2f} s"
    )
    seconds = exhaustive_seconds(problem, slice_designs)
    print(f"Culling is {seconds / result.seconds:,.0f} x faster")


def machine() -> str:
    """The machine the figures were measured on."""
    import numba

    return (
        f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores; Python "
        f"{platform.python_version()}, numpy {np.__version__}, numba {numba.__version__} "
        f"({numba.config.NUMBA_NUM_THREADS} threads)"
    )
