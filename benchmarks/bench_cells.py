"""Cell culling against per-design Culling and exhaustive search on the paper's Fig. 5a and 5d.

Prints, for each problem, in one run on this machine (both cores): point evaluations (matrix
evaluations of one design at one pose) and interval evaluations (enclosures of a cell of designs
at one pose), each as a fraction of |P| x |W|, the seconds (the best of ``--repeat`` runs) and
whether all three methods agree; exhaustive search is timed on a slice of the designs and
extrapolated. Then the certificate of the Fig. 5a optimum over the continuous workspace.

Then cells against Culling on the other models with a design enclosure (which decides their
``Model.prefers_cells``, what method "auto" runs), and on a Puma-like 6R arm with four free
lengths on 1,000 joint-space poses and on the Delta robot with its four lengths free (issue 25),
at growing design counts: the seconds of each
method, their ratio, cells' point and interval evaluations and Culling's point evaluations
(each as a fraction of |P| x |W|), and exhaustive search extrapolated from a timed slice.

Targets (issue 14): Fig. 5a with at most 0.005 % point evaluations, at least 5 times faster
than Culling in the same run; the certificate to width 1e-3 in at most 10 s.

Usage::

    python benchmarks/bench_cells.py            # Fig. 5a and 5d at the paper's resolution
    python benchmarks/bench_cells.py --quick    # coarser grids, a smoke run
    python benchmarks/bench_cells.py --hexapod  # the hexapod with six free parameters only:
                                                # 10^6 and 11.4 x 10^6 designs (--hexapod-sizes)
    python benchmarks/bench_cells.py --delta    # the Delta robot only: 32^4, 56^4, 100^4 designs
    python benchmarks/bench_cells.py --chain    # the 6R arm only: 32^4, 56^4, 100^4 designs
                                                # (Culling up to 2 x 10^7 designs; --chain-culling
                                                # 1e9 runs it at 10^8 too, about 15 minutes)
"""

from __future__ import annotations

import argparse
import time
from importlib.resources import files

from bench_culling import fig5a, fig5d  # this script's folder is on the path
from bench_parallel import delta, hexapod
from bench_serial_chain import problem as puma
from common import exhaustive_seconds, machine

from isoscale import certify_gii, get_model, load_study
from isoscale.grids import Axis
from isoscale.optimizers import cell_culling, cull, exhaustive_search
from isoscale.problem import DesignProblem


def _best(run, repeat: int):
    results = [run() for _ in range(repeat)]
    return min(results, key=lambda r: r.seconds)


def compare(name: str, problem, published: dict, slice_designs: int, repeat: int) -> None:
    print(f"\n## {name}: {problem.size:,} designs x {problem.workspace.size} poses\n")
    cells = _best(lambda: cell_culling(problem), repeat)
    culling = _best(lambda: cull(problem), repeat)
    exhaustive = exhaustive_seconds(problem, slice_designs)
    pairs = problem.brute_force_evaluations
    print("\n| method | point evaluations | interval evaluations | seconds | speed-up over exhaustive |")
    print("|---|---:|---:|---:|---:|")
    for label, result, intervals in (
        ("cells", cells, cells.interval_evaluations),
        ("Culling", culling, None),
    ):
        share = "-" if intervals is None else f"{intervals:,} ({100 * intervals / pairs:.4f} %)"
        print(
            f"| {label} | {result.nfev:,} ({100 * result.nfev / pairs:.4f} %) | {share} | "
            f"{result.seconds:.2f} | {exhaustive / result.seconds:,.0f} x |"
        )
    print(f"| exhaustive (extrapolated) | {pairs:,} (100 %) | - | {exhaustive:,.0f} | 1 |")
    print(f"\ncells {culling.seconds / cells.seconds:.1f} x faster than Culling in this run")
    same = cells.index == culling.index and cells.fun == culling.fun
    design = " ".join(f"{k}={v:g}" for k, v in cells.x.items() if k != "l4")
    target = " ".join(f"{k}={v:g}" for k, v in published.items() if k != "gii")
    print(f"\nThe same design and GII: {same}; GII {cells.fun:.8f} at {design} (published {target})")
    return cells


def certify(problem, result, tolerance: float) -> None:
    s_t, s_j = problem.scalings(result.index)
    start = time.perf_counter()
    certificate = certify_gii(problem.model, result.x, problem.workspace, s_t, s_j, tolerance=tolerance)
    seconds = time.perf_counter() - start
    print(
        f"| {tolerance:g} | [{certificate.lower:.7f}, {certificate.upper:.7f}] | {certificate.cells:,} | "
        f"{seconds:.2f} |"
    )


def other_models(repeat: int) -> None:
    print("\n## The other models with a design enclosure\n")
    print("| model | problem | designs x poses | cells [s] | Culling [s] | ratio | auto |")
    print("|---|---|---:|---:|---:|---:|---|")
    studies = files("isoscale.reproduction") / "studies"
    cases = [
        (name, load_study(studies / f"{name}.toml").problem()) for name in ("fig7", "rpr", "table1-uniform")
    ]
    cases.append(("hexapod 32^4", hexapod(32)))
    cases.append(("Delta 32^4 (below)", delta(32)))
    cases.append(("UPS hexapod 10^6", ups_hexapod(10)))
    for name, problem in cases:
        cell_culling(problem)  # compile (or load) its search
        cells = _best(lambda problem=problem: cell_culling(problem), repeat)
        culling = _best(lambda problem=problem: cull(problem), repeat)
        assert cells.index == culling.index and cells.fun == culling.fun
        auto = "cells" if problem.model.prefers_cells else "culling"
        print(
            f"| {problem.model.name} | {name} | {problem.size:,} x {problem.workspace.size:,} | "
            f"{cells.seconds:.2f} | {culling.seconds:.2f} | {culling.seconds / cells.seconds:.2f} | {auto} |"
        )


def hexapod6(per_axis: int) -> DesignProblem:
    """The hexapod of ``bench_parallel.py`` with all six parameters free: its radii and spreads,
    and the leg limits (``leg_min`` 0.3 to 0.5 m, ``leg_max`` 0.8 to 1.0 m), ``per_axis^6``
    designs on its 729 poses."""
    problem = hexapod(per_axis)
    space = {axis.name: axis for axis in problem.design_space.axes}
    space["leg_min"] = Axis.from_num("leg_min", 0.3, 0.5, per_axis)
    space["leg_max"] = Axis.from_num("leg_max", 0.8, 1.0, per_axis)
    return DesignProblem(
        problem.model,
        space,
        problem.workspace,
        [2000, 2000, 2000, 500, 500, 500],
        actuator_max=[5000] * 6,
    )


def ups_hexapod(per_axis: int) -> DesignProblem:
    """A UPS hexapod (``ups-legs``) with six free joint coordinates on the 729 poses of
    ``bench_parallel.py``'s hexapod: base joints at ``(rb1, rb2, zb)`` and platform joints at
    ``(rp1, rp2, zp)``, each turned by quarter-turns, legs of 0.4 to 0.9 m; ``per_axis^6`` designs."""
    base = [["rb1", "rb2", "zb"], ["-rb2", "rb1", "zb"], ["-rb1", "-rb2", "zb"], ["rb2", "-rb1", "zb"]]
    platform = [["rp1", "rp2", "zp"], ["-rp2", "rp1", "zp"], ["-rp1", "-rp2", "zp"], ["rp2", "-rp1", "zp"]]
    legs = ((0, 0), (0, 1), (1, 2), (2, 1), (2, 3), (3, 2))  # (base joint, platform joint)
    model = get_model(
        "ups-legs",
        base=[base[i] for i, _ in legs],
        platform=[platform[j] for _, j in legs],
        leg_min=0.4,
        leg_max=0.9,
    )
    ranges = {"rb1": (0.4, 0.7), "rb2": (0.0, 0.3), "zb": (-0.1, 0.1), "rp1": (0.2, 0.4), "rp2": (0.0, 0.2),
              "zp": (-0.1, 0.1)}  # fmt: skip
    space = {name: Axis.from_num(name, low, high, per_axis) for name, (low, high) in ranges.items()}
    problem = hexapod(3)
    return DesignProblem(model, space, problem.workspace, problem.task_max, actuator_max=[5000] * 6)


def growing(name: str, make, sizes: list[int], culling_limit: float, slice_designs: int) -> None:
    """Cells against Culling on ``make(per_axis)`` for each of ``sizes`` (one run of each;
    Culling only up to ``culling_limit`` designs; exhaustive search extrapolated from a timed
    slice)."""
    print(f"\n## {name}\n")
    cell_culling(make(3)), cull(make(3)), exhaustive_search(make(3), stop_after=100)  # compile
    sliced = exhaustive_search(make(sizes[0]), stop_after=slice_designs)
    per_design = sliced.seconds / slice_designs
    print(
        f"Exhaustive search: {slice_designs:,} designs timed in {sliced.seconds:.2f} s, extrapolated below\n"
    )
    print(
        "| designs x poses | cells [s] | Culling [s] | exhaustive [s] | Culling / cells | "
        "cells: point evaluations | cells: interval evaluations | Culling: point evaluations | same |"
    )
    print("|---:|---:|---:|---:|---:|---:|---:|---:|---|")
    for per_axis in sizes:
        problem = make(per_axis)
        pairs = problem.brute_force_evaluations
        cells = cell_culling(problem)
        assert cells.method == "cells"
        culling = cull(problem) if problem.size <= culling_limit else None
        print(
            f"| {problem.size:,} x {problem.workspace.size:,} | {cells.seconds:.2f} | "
            + ("not run" if culling is None else f"{culling.seconds:.2f}")
            + f" | {per_design * problem.size:,.0f} | "
            + ("-" if culling is None else f"{culling.seconds / cells.seconds:.2f} x")
            + f" | {cells.nfev:,} ({100 * cells.nfev / pairs:.5f} %) | "
            f"{cells.interval_evaluations:,} ({100 * cells.interval_evaluations / pairs:.5f} %) | "
            + ("-" if culling is None else f"{culling.nfev:,} ({100 * culling.nfev / pairs:.4f} %)")
            + " | "
            + ("-" if culling is None else str(cells.index == culling.index and cells.fun == culling.fun))
            + " |"
        )
    design = " ".join(f"{k}={v:.4g}" for k, v in cells.x.items())
    print(f"\nGII {cells.fun:.8f} at {design} (the largest grid)")


def serial_chain(sizes: list[int], culling_limit: float) -> None:
    """Cells against Culling on the Puma-like 6R arm of ``bench_serial_chain.py`` (a2, a3, d3, d4
    free, 1,000 joint-space poses), ``per_axis^4`` designs for each of ``sizes``; Culling only up
    to ``culling_limit`` designs."""
    growing(
        "A Puma-like 6R arm: a2, a3, d3, d4 free, 1,000 joint-space poses", puma, sizes, culling_limit, 5_000
    )


def delta_robot(sizes: list[int]) -> None:
    """Cells against Culling on the Delta robot of ``bench_parallel.py`` (its four lengths free,
    196 poses), ``per_axis^4`` designs for each of ``sizes``."""
    growing("The Delta robot of bench_parallel.py: four lengths free, 196 poses", delta, sizes, 1e9, 20_000)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="coarse grids, for a smoke run")
    parser.add_argument("--repeat", type=int, default=3, help="runs of each method (the best is kept)")
    parser.add_argument("--chain", action="store_true", help="only the 6R arm")
    parser.add_argument("--hexapod", action="store_true", help="only the six-parameter hexapod")
    parser.add_argument("--delta", action="store_true", help="only the Delta robot")
    parser.add_argument(
        "--hexapod-sizes",
        default="10,15",
        help="the six-parameter hexapod: designs per axis, comma-separated",
    )
    parser.add_argument(
        "--hexapod-culling",
        type=float,
        default=2e7,
        help="the six-parameter hexapod: Culling up to this many designs",
    )
    parser.add_argument(
        "--chain-culling", type=float, default=2e7, help="the 6R arm: run Culling up to this many designs"
    )
    args = parser.parse_args()
    sizes = [16, 32] if args.quick else [32, 56, 100]
    if args.hexapod:
        print("# Cell culling benchmark: the six-parameter hexapod\n")
        print(f"machine: {machine()}")
        growing(
            "The hexapod of bench_parallel.py with all six parameters free, 729 poses",
            hexapod6,
            [int(k) for k in args.hexapod_sizes.split(",")],
            args.hexapod_culling,
            2_000,
        )
        return
    if args.delta:
        print(f"# Cell culling benchmark: the Delta robot ({'quick' if args.quick else 'full'})\n")
        print(f"machine: {machine()}")
        delta_robot(sizes)
        return
    if args.chain:
        print(f"# Cell culling benchmark: the 6R arm ({'quick' if args.quick else 'full'})\n")
        print(f"machine: {machine()}")
        serial_chain(sizes, args.chain_culling)
        return
    print(f"# Cell culling benchmark ({'quick' if args.quick else 'full'})\n")
    print(f"machine: {machine()}")
    warm, _ = fig5a(quick=True)
    cell_culling(warm), cull(warm)  # compile (or load) the kernels before timing
    problem, published = fig5a(args.quick)
    best = compare("Fig. 5a", problem, published, 2_000 if args.quick else 20_000, args.repeat)
    problem_d, published_d = fig5d(args.quick)
    compare("Fig. 5d (free f2/f1, f3/f1)", problem_d, published_d, 2_000 if args.quick else 20_000, 1)
    print("\n## The certificate of the Fig. 5a optimum over the continuous workspace box\n")
    print("| tolerance | certified GII | cells | seconds |")
    print("|---|---|---:|---:|")
    certify(problem, best, 1e-2)  # also compiles (or loads) the cell pass
    for tolerance in (1e-2, 1e-3):
        certify(problem, best, tolerance)
    other_models(args.repeat)
    delta_robot(sizes)
    serial_chain(sizes, args.chain_culling)


if __name__ == "__main__":
    main()
