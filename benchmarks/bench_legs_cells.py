"""Cell culling against per-design Culling on the legs model (issue 25): the four legs examples.

Prints, for each of ``examples/3rrr.toml``, ``rotary-hexapod.toml``, ``linear-delta.toml`` and
``hexaglide.toml``, as shipped and on a larger grid of about 10^6 designs (each design axis on
``n`` even values over its range, the workspace as shipped), in one run on this machine: the
seconds of cells and of Culling (each warmed up once so that compiling is not timed, then the
best of ``--repeat`` runs), their ratio, cells' point and interval evaluations, and whether both
found the same design and GII. Decides ``Legs.prefers_cells`` (what method "auto" runs).

Usage::

    python benchmarks/bench_legs_cells.py             # shipped and larger grids, best of 3
    python benchmarks/bench_legs_cells.py --quick     # the shipped grids only, one run each
    python benchmarks/bench_legs_cells.py --repeat 5
"""

from __future__ import annotations

import argparse
import tomllib
from pathlib import Path

from common import machine  # this script's folder is on the path

from isoscale.optimizers import cell_culling, cull
from isoscale.studies import parse_study

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
#: Values per design axis of the larger grids (about 10^6 designs each).
LARGER = {"3rrr": 32, "rotary-hexapod": 16, "linear-delta": 1000, "hexaglide": 32}


def problem(name: str, per_axis: int | None = None):
    """The example's problem, or with each design axis on ``per_axis`` values over its range."""
    path = EXAMPLES / f"{name}.toml"
    data = tomllib.loads(path.read_text())
    if per_axis is not None:
        for key, axis in data["design"].items():
            if isinstance(axis, dict):
                data["design"][key] = {"min": axis["min"], "max": axis["max"], "num": per_axis}
    return parse_study(data, str(path), folder=EXAMPLES).problem()


def _best(run, repeat: int):
    return min((run() for _ in range(repeat)), key=lambda r: r.seconds)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="the shipped grids only, one run each")
    parser.add_argument("--repeat", type=int, default=3, help="runs of each method (the best is shown)")
    args = parser.parse_args()
    repeat = 1 if args.quick else args.repeat
    print(f"# Cells against Culling on the legs examples\n\n{machine()}\n")
    print(
        "| example | grid | designs x poses | cells [s] | Culling [s] | Culling / cells | "
        "cells: point evaluations | cells: interval evaluations | same design and GII |"
    )
    print("|---|---|---:|---:|---:|---:|---:|---:|---|")
    for name in LARGER:
        grids = [("shipped", None)] + ([] if args.quick else [(f"{LARGER[name]} per axis", LARGER[name])])
        for label, per_axis in grids:
            case = problem(name, per_axis)
            cell_culling(case), cull(case)  # compile (or load) both searches
            cells = _best(lambda case=case: cell_culling(case), repeat)
            culling = _best(lambda case=case: cull(case), repeat)
            assert cells.method == "cells"
            same = cells.index == culling.index and cells.fun == culling.fun
            print(
                f"| {name} | {label} | {case.size:,} x {case.workspace.size:,} | {cells.seconds:.2f} | "
                f"{culling.seconds:.2f} | {culling.seconds / cells.seconds:.2f} | {cells.nfev:,} | "
                f"{cells.interval_evaluations:,} | {same} |",
                flush=True,
            )


if __name__ == "__main__":
    main()
