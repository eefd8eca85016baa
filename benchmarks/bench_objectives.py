"""What each objective costs against the GII: Culling on Fig. 5a's design space for every index.

Prints, in one run on this machine, for the GII and each index of ``isoscale.objectives``:
Culling's matrix evaluations (as a fraction of exhaustive search's |P| x |W|), its seconds, the
ratio of both to the GII's in the same run, and the optimum. With ``--quick`` each optimum is
also checked against exhaustive search (every design evaluated).

Culling stays exact for every index (``isoscale.objectives``); what changes is how early its
bound prunes: a least value (worst isotropy, capability) prunes as the GII does, a mean (GCI)
only once most poses are seen.

Usage::

    python benchmarks/bench_objectives.py           # Fig. 5a at steps of 0.5 cm and 2 deg
    python benchmarks/bench_objectives.py --quick   # steps of 1 cm and 4 deg, checked exhaustively
"""

from __future__ import annotations

import argparse

from bench_culling import WORKSPACE  # this script's folder is on the path
from common import exhaustive_seconds, machine

from isoscale import DesignProblem
from isoscale.grids import Axis
from isoscale.models import get_model
from isoscale.objectives import OBJECTIVES
from isoscale.optimizers import cull, exhaustive_search


def problem(objective: str, quick: bool) -> DesignProblem:
    step, theta_step = (1.0, 4.0) if quick else (0.5, 2.0)
    space = {name: Axis.from_step(name, step, 10, step) for name in ("l1", "l2", "l3")}
    space["theta0"] = Axis.from_step("theta0", 0, 179, theta_step)
    return DesignProblem(
        get_model("planar-3rpr"),
        space,
        WORKSPACE,
        [1, 5, 10],
        rotation=30,
        fixed={"l4": 20},
        objective=objective,
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a coarser grid, checked by exhaustive search")
    args = parser.parse_args()
    first = problem("gii", args.quick)
    print(f"Fig. 5a's task: {first.size:,} designs x {first.workspace.size} poses; {machine()}\n")
    cull(first)  # load (or compile) the kernels before timing
    rows, baseline = [], None
    for name in OBJECTIVES:
        current = problem(name, args.quick)
        result = cull(current)
        if baseline is None:
            baseline = result
        agrees = ""
        if args.quick:
            reference = exhaustive_search(current)
            agrees = "yes" if (reference.index, reference.fun) == (result.index, result.fun) else "NO"
        design = ", ".join(f"{k}={v:g}" for k, v in result.x.items() if k != "l4")
        rows.append(
            f"| {name} | {result.fun:.4f} | {design} | {100 * result.evaluation_fraction:.3f} % | "
            f"{result.nfev / baseline.nfev:.1f} x | {result.search_seconds:.2f} | "
            f"{result.search_seconds / baseline.search_seconds:.1f} x |"
            + (f" {agrees} |" if args.quick else "")
        )
    header = "| objective | value | optimum | evaluations | vs GII | seconds | vs GII |"
    rule = "|---|---:|---|---:|---:|---:|---:|"
    if args.quick:
        header += " = exhaustive |"
        rule += "---|"
    print(header)
    print(rule)
    print("\n".join(rows))
    print()
    exhaustive_seconds(problem("gci", args.quick), 20_000)  # what Culling of the GCI compares with


if __name__ == "__main__":
    main()
