"""The tutorial's five-bar: NumPy model against its compiled kernel, and against a built-in 2 x 2 kernel.

Prints, in one run on this machine:

- Culling on the tutorial study refined to 0.25 cm steps (3,679,375 designs x 81 poses) with
  the NumPy five-bar and with the compiled one (same optimum, both timed after a warm-up);
- pairs per second of the fused compiled pass for the user's five-bar kernel and for the
  built-in 2 x 2 kernel (the RR arm's mass matrix) on the same number of pairs.

Usage::

    python benchmarks/bench_fivebar.py
"""

from __future__ import annotations

import sys
import time
import timeit
import tomllib
from pathlib import Path

import numpy as np

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
sys.path.insert(0, str(EXAMPLES))

from isoscale import DesignProblem, cull, get_model  # noqa: E402
from isoscale.optimizers.evaluator import PairEvaluator  # noqa: E402
from isoscale.studies import parse_study  # noqa: E402


def study(model: str):
    data = tomllib.loads((EXAMPLES / "fivebar.toml").read_text(encoding="utf-8"))
    data["mechanism"]["model"] = model
    for name in ("a1", "a2", "b1", "b2"):
        data["design"][name]["step"] = 0.25
    return parse_study(data, f"fivebar.toml ({model}, 0.25 cm steps)", EXAMPLES)


def timed_cull(problem: DesignProblem) -> tuple[float, object]:
    cull(problem)  # warm-up: compilation and caches
    start = time.perf_counter()
    result = cull(problem)
    return time.perf_counter() - start, result


def pairs_per_second(problem: DesignProblem, designs: int = 2000) -> float:
    evaluator = PairEvaluator(problem)
    indices = np.linspace(0, problem.size - 1, designs).astype(np.int64)
    poses = np.arange(problem.workspace.size)
    evaluator.at_poses(indices[:10], poses)
    best = min(timeit.repeat(lambda: evaluator.at_poses(indices, poses), number=1, repeat=5))
    return indices.size * poses.size / best


def main() -> None:
    numpy_problem, compiled_problem = (
        study("fivebar:make").problem(),
        study("fivebar:make_compiled").problem(),
    )
    print(f"## Five-bar: {numpy_problem.size:,} designs x {numpy_problem.workspace.size} poses\n")
    print("| model | Culling seconds | GII | optimum |")
    print("|---|---:|---:|---|")
    times = {}
    for label, problem in (("NumPy (design_matrix)", numpy_problem), ("compiled kernel", compiled_problem)):
        seconds, result = timed_cull(problem)
        times[label] = seconds
        design = " ".join(f"{k}={v:g}" for k, v in result.x.items())
        print(f"| {label} | {seconds:.2f} | {result.fun:.4f} | {design} |")
    print(
        f"\ncompiled against NumPy: {times['NumPy (design_matrix)'] / times['compiled kernel']:.1f} x faster\n"
    )

    rr = get_model("planar-rr")
    builtin = DesignProblem(
        rr,
        {"l1": np.linspace(2, 12, 60), "l2": np.linspace(2, 12, 60)},
        {"x": np.linspace(-2, 2, 9), "y": np.linspace(5, 9, 9)},
        [1, 1],
    )
    user, reference = pairs_per_second(compiled_problem), pairs_per_second(builtin)
    print("| fused pass (2 x 2 matrices, 162,000 pairs) | pairs/s |")
    print("|---|---:|")
    print(f"| built-in kernel (planar-rr mass matrix) | {reference / 1e6:.1f} M |")
    print(f"| user's kernel (five-bar, from examples/fivebar.py) | {user / 1e6:.1f} M |")
    print(f"\nuser's kernel takes {reference / user:.2f} x the time of the built-in one per pair")


if __name__ == "__main__":
    main()
