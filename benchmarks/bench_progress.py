"""What the progress display costs: cell culling on the paper's Fig. 5a with and without it.

The cell search is one parallel compiled call; with a display, a thread reads the roots it has
finished every half second (the loop releases the GIL) and shows the fraction of the design
space decided. Runs alternate with and without the display (each first every other time) (on a fake terminal, so that the
live line is drawn) and print the best and median seconds of each, for the search alone and
for the whole run, and check that both make the same evaluations.

Usage::

    python benchmarks/bench_progress.py [--repeat 9]
"""

from __future__ import annotations

import argparse
import io
import statistics
import time

from bench_culling import fig5a  # this script's folder is on the path
from common import machine

from isoscale.optimizers import CellCulling, cell_culling
from isoscale.optimizers.engine import CullingEngine, Rounds, RunState
from isoscale.optimizers.evaluator import PairEvaluator
from isoscale.optimizers.progress import Progress


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def _row(label: str, seconds: list[float]) -> str:
    return f"| {label} | {min(seconds):.3f} | {statistics.median(seconds):.3f} |"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=9)
    args = parser.parse_args()
    print(machine())
    problem, _ = fig5a(False)
    solver = CellCulling(problem)
    evaluator = PairEvaluator(problem, compiled=True)
    state = RunState()
    probes = CullingEngine(problem, evaluator, Rounds()).start(state)
    gii = state.incumbent[0]
    solver._search(probes, gii)  # compiled and warm
    search: dict[bool, list[float]] = {False: [], True: []}
    whole: dict[bool, list[float]] = {False: [], True: []}
    counts = set()
    for k in range(args.repeat):
        for shown in (False, True) if k % 2 == 0 else (True, False):  # neither always first
            start = time.perf_counter()
            _, evaluations = solver._search(probes, gii, display=Progress(shown, _Terminal()))
            search[shown].append(time.perf_counter() - start)
            result = cell_culling(problem, progress=Progress(shown, _Terminal()))
            whole[shown].append(result.seconds)
            counts.add((shown, evaluations, result.nfev, result.interval_evaluations, result.index))
    print("\n| Fig. 5a cells | best [s] | median [s] |\n|---|---:|---:|")
    for shown in (False, True):
        label = "with the display" if shown else "without"
        print(_row(f"search, {label}", search[shown]))
        print(_row(f"whole run, {label}", whole[shown]))
    same = len({c[1:] for c in counts}) == 1
    _, (intervals, points), nfev, interval_evaluations, _ = min(counts)
    print(
        f"\nThe same evaluations with and without: {same} (search: {intervals:,} interval and "
        f"{points:,} point; run: {nfev:,} point and {interval_evaluations:,} interval)"
    )


if __name__ == "__main__":
    main()
