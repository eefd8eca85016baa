"""Throughput of extreme_singular_values vs numpy.linalg.svd on stacks of small matrices.

Usage::

    PYTHONPATH=src python benchmarks/bench_singular_values.py [--shapes 3x3 6x6 7x6]
        [--sizes 1e6 1e7] [--repeat 5] [--cold]

Prints a Markdown table of matrices per second (best of ``--repeat`` runs for
isoscale; one run of numpy, which is slow and steady) and the machine facts.
The first (JIT-compiling or cache-loading) call is timed separately and
excluded from the throughput; ``--cold`` compiles into an empty temporary
Numba cache so that it measures a full compile.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import tempfile
import time

import numpy as np


def _parse_args() -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    parser.add_argument(
        "--shapes",
        nargs="+",
        default=["3x3", "2x2", "4x4", "6x6", "7x6"],
        help="matrix shapes ROWSxCOLS, each at most 7x7 (default: 3x3 2x2 4x4 6x6 7x6)",
    )
    parser.add_argument("--sizes", nargs="+", type=float, default=[1e6], help="stack sizes (default: 1e6)")
    parser.add_argument(
        "--repeat", type=int, default=5, help="isoscale runs per size, best is reported (default: 5)"
    )
    parser.add_argument(
        "--cold", action="store_true", help="use an empty temporary Numba cache (time a full compile)"
    )
    parser.add_argument("--seed", type=int, default=0)
    return parser.parse_args()


def _best_time(func, arg, repeat: int) -> float:
    best = np.inf
    for _ in range(repeat):
        start = time.perf_counter()
        func(arg)
        best = min(best, time.perf_counter() - start)
    return best


def _cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def main() -> None:
    args = _parse_args()
    load_start = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
    if args.cold:
        # Must be set before Numba is imported.
        os.environ["NUMBA_CACHE_DIR"] = tempfile.mkdtemp(prefix="isoscale-numba-")

    import numba

    from isoscale.numerics import singular_values

    extreme_singular_values = singular_values.extreme_singular_values

    shapes = [tuple(int(k) for k in shape.split("x")) for shape in args.shapes]
    start = time.perf_counter()
    for shape in shapes:
        extreme_singular_values(np.ones((1, *shape)))
    first_call = time.perf_counter() - start
    kernels = singular_values._kernels()
    compiled = (
        kernels.batch_extremes_2x2,
        kernels.batch_extremes_3x3,
        singular_values._small_kernel().batch_extremes,
    )
    hits = sum(sum(k.stats.cache_hits.values()) for k in compiled)
    source = "loaded from cache" if hits else "compiled"

    rng = np.random.default_rng(args.seed)
    rows = []
    single_thread = {}
    for n, m in shapes:
        for size in (int(s) for s in args.sizes):
            a = rng.standard_normal((size, n, m))
            numpy_rate = size / _best_time(lambda x: np.linalg.svd(x, compute_uv=False), a, 1) / 1e6
            ours_rate = size / _best_time(extreme_singular_values, a, args.repeat) / 1e6
            # Sanity check on a sample against LAPACK.
            sample = a[: min(size, 100_000)]
            s = np.linalg.svd(sample, compute_uv=False)
            smin, smax = extreme_singular_values(sample)
            err = max(np.max(np.abs(smax - s[:, 0]) / s[:, 0]), np.max(np.abs(smin - s[:, -1]) / s[:, 0]))
            rows.append((f"{n}x{m}", size, numpy_rate, ours_rate, err))
        threads = numba.get_num_threads()
        numba.set_num_threads(1)
        single_thread[f"{n}x{m}"] = (size, size / _best_time(extreme_singular_values, a, args.repeat) / 1e6)
        numba.set_num_threads(threads)
        del a

    print("| shape | stack size | numpy svd [M matrices/s] | isoscale [M matrices/s] | ratio |")
    print("|---|---:|---:|---:|---:|")
    for shape, size, numpy_rate, ours_rate, _ in rows:
        print(
            f"| {shape} | {size:.0e} | {numpy_rate:.2f} | {ours_rate:.1f} | {ours_rate / numpy_rate:.0f}x |"
        )
    print()
    worst = max(r[4] for r in rows)
    print(f"- max deviation from numpy svd on samples (relative to sigma_max): {worst:.1e}")
    print(f"- first call (every kernel, {source}): {first_call:.2f} s, excluded above")
    print(f"- CPU: {_cpu_model()}; cores: {os.cpu_count()}")
    if load_start is not None:
        print(
            f"- load average (1 min) at start / end: {load_start:.2f} / "
            f"{os.getloadavg()[0]:.2f} (other busy processes slow the threaded kernels)"
        )
    print(f"- Python {platform.python_version()}, numpy {np.__version__}, numba {numba.__version__}")
    print(f"- numba threading layer: {numba.threading_layer()}, threads: {numba.get_num_threads()}")
    for shape, (size, rate) in single_thread.items():
        print(
            f"- isoscale {shape} on 1 thread (stack size {size:.0e}): {rate:.1f} M matrices/s"
            f" = {1e3 / rate:.1f} ns per matrix per core"
        )
    print(f"- isoscale: best of {args.repeat} runs; numpy svd: 1 run (LAPACK per matrix, one thread)")
    sys.stdout.flush()


if __name__ == "__main__":
    main()
