"""The exact Pareto front and the exact optimum against the peers' way: NSGA-II, a swarm, CMA-ES.

On Fig. 5a's task (``examples/fig5a.toml``, cost l1 + l2 + l3) and the Delta example
(``examples/delta.toml``, cost the total link length base_radius + platform_radius + upper_arm +
forearm), in one run on this machine:

- the exact front (:func:`isoscale.optimizers.pareto.pareto`): seconds, matrix evaluations
  (design-pose pairs), front size;
- pymoo's NSGA-II on the same grid (integer decision variables, the axis indices; objectives: the
  cost divided by the grid's greatest cost, and -GII), every design evaluated over the whole
  workspace through the same compiled pass, given the exact front's matrix evaluations and 10 times
  as many, over a few seeds (mean, min and max): the hypervolume of its non-dominated set (over
  every design it evaluated) against the exact front's, the share of the exact front's designs it
  found (by flat index, and by value: a design of equal cost and GII), the designs of its set that
  are not on the exact front (believed optimal, but dominated), its seconds;
- single objective, the GII alone: pymoo's particle swarm with structdimsynth's default (50
  particles x 10 iterations, 500 designs) and pymoo's CMA-ES (the ``cma`` package, pure Python,
  installed with pymoo) on the same 500 designs, 20 seeds each: how often each finds the grid
  optimum (the same design, or one of equal GII), the GII reached relative to the optimum, the
  matrix evaluations and seconds against ``isoscale.optimize``'s.

The hypervolume is computed exactly in 2-D (a sum of rectangles): minimise cost / max cost,
maximise GII, reference point (1, 0), so the greatest possible value is 1.

pymoo is a benchmark-only dependency: ``pip install -e ".[bench]"``.

Usage::

    python benchmarks/bench_pareto.py            # the examples' grids (6 minutes idle, 12 on a loaded machine)
    python benchmarks/bench_pareto.py --quick    # coarser grids, fewer seeds: a smoke run
    python benchmarks/bench_pareto.py --part single   # only the GII alone (about a minute)
"""

from __future__ import annotations

import argparse
import time
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from common import machine  # this script's folder is on the path
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.algorithms.soo.nonconvex.cmaes import CMAES
from pymoo.algorithms.soo.nonconvex.pso import PSO
from pymoo.core.problem import Problem
from pymoo.operators.crossover.sbx import SBX
from pymoo.operators.mutation.pm import PM
from pymoo.operators.repair.rounding import RoundingRepair
from pymoo.operators.sampling.rnd import IntegerRandomSampling
from pymoo.optimize import minimize

from isoscale import optimize
from isoscale.constraints import Expression
from isoscale.optimizers.evaluator import PairEvaluator
from isoscale.optimizers.pareto import design_costs, pareto
from isoscale.problem import DesignProblem
from isoscale.studies import parse_study

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"

# (study file, cost expression, design steps of the --quick grid)
PROBLEMS = {
    "Fig. 5a": ("fig5a.toml", "l1 + l2 + l3", {"l1": 1.0, "l2": 1.0, "l3": 1.0, "theta0": 4}),
    "Delta": (
        "delta.toml",
        "base_radius + platform_radius + upper_arm + forearm",
        {"base_radius": 0.04, "platform_radius": 0.03, "upper_arm": 0.05, "forearm": 0.1},
    ),
}
POPULATION = 100  # NSGA-II
PSO_PARTICLES, PSO_ITERATIONS = 50, 10  # structdimsynth's default
DIGITS = 9  # costs / max cost equal to this many digits are one cost
TIE = 1e-12  # GIIs within this relative difference of the optimum's are the optimum


def load(name: str, quick: bool) -> tuple[DesignProblem, str]:
    file, cost, quick_steps = PROBLEMS[name]
    path = EXAMPLES / file
    data = tomllib.loads(path.read_text(encoding="utf-8"))
    if quick:
        for axis, step in quick_steps.items():
            data["design"][axis]["step"] = step
    return parse_study(data, str(path), path.parent).problem(), cost


def hypervolume(cost: np.ndarray, gii: np.ndarray) -> float:
    """The area dominated by the points (minimise ``cost`` in [0, 1], maximise ``gii``) up to the
    reference point (1, 0): exact, a sum of rectangles along the staircase."""
    order = np.lexsort((-gii, cost))
    cost, gii = cost[order], gii[order]
    best = np.maximum.accumulate(gii)  # the staircase: the best GII at this cost or cheaper
    edges = np.append(cost, 1.0)
    return float(np.sum(np.diff(edges) * best))


def non_dominated(cost: np.ndarray, gii: np.ndarray) -> np.ndarray:
    """Positions of the points no other point beats on both (ties in both are all kept)."""
    key = np.round(cost, DIGITS)
    order = np.lexsort((-gii, key))
    keep = []
    best = 0.0  # a GII of 0 (infeasible) is on no front
    k = 0
    while k < order.size:
        level = key[order[k]]
        end = k
        while end < order.size and key[order[end]] == level:
            end += 1
        top = gii[order[k]]
        if top > best:
            keep.extend(int(i) for i in order[k:end] if gii[i] == top)
            best = top
        k = end
    return np.array(keep, dtype=np.int64)


class GridProblem(Problem):
    """The design grid as pymoo sees it: one variable per axis (its index, rounded), objectives
    (cost / max cost, -GII) or (-GII,); every design evaluated is kept, with its GII."""

    def __init__(
        self, problem: DesignProblem, costs: np.ndarray | None, evaluator: PairEvaluator, limit: int
    ):
        shape = problem.design_space.shape
        self.limit = limit  # designs: those asked for beyond it are not evaluated and rated worst
        self.shape = shape
        self.costs = costs
        self.evaluator = evaluator
        self.seen: list[np.ndarray] = []
        self.seen_gii: list[np.ndarray] = []
        super().__init__(
            n_var=len(shape),
            n_obj=1 if costs is None else 2,
            xl=np.full(len(shape), -0.5 if costs is None else 0),
            xu=np.array(shape, dtype=float) - (0.5 if costs is None else 1),
            elementwise=False,
        )

    def _evaluate(self, x, out, *args, **kwargs):
        axes = np.clip(np.rint(x).astype(np.int64), 0, np.array(self.shape) - 1)
        index = np.ravel_multi_index(axes.T, self.shape)
        room = max(0, self.limit - sum(seen.size for seen in self.seen))
        gii = np.zeros(index.size)
        gii[:room] = self.evaluator.global_isotropy(index[:room]).gii
        self.seen.append(index[:room])
        self.seen_gii.append(gii[:room])
        if self.costs is None:
            out["F"] = -gii[:, None]
        else:
            cost = self.costs[index]
            cost[room:] = 2.0  # beyond the budget: dominated by every design
            out["F"] = np.column_stack([cost, -gii])

    def archive(self) -> tuple[np.ndarray, np.ndarray]:
        index, gii = np.concatenate(self.seen), np.concatenate(self.seen_gii)
        index, first = np.unique(index, return_index=True)
        return index, gii[first]


@dataclass
class Run:
    seconds: float
    nfev: int
    hv: float
    found_index: float
    found_value: float
    wrong: int
    size: int


def nsga2_run(problem, costs, front, budget_designs, seed) -> Run:
    evaluator = PairEvaluator(problem)
    grid = GridProblem(problem, costs, evaluator, budget_designs)
    algorithm = NSGA2(
        pop_size=POPULATION,
        sampling=IntegerRandomSampling(),
        crossover=SBX(prob=1.0, eta=3.0, vtype=float, repair=RoundingRepair()),
        mutation=PM(prob=1.0, eta=3.0, vtype=float, repair=RoundingRepair()),
        eliminate_duplicates=True,
    )
    start = time.perf_counter()
    minimize(grid, algorithm, ("n_evals", budget_designs), seed=seed)
    seconds = time.perf_counter() - start
    index, gii = grid.archive()
    cost = costs[index]
    keep = non_dominated(cost, gii)
    index, cost, gii = index[keep], cost[keep], gii[keep]
    front_index = np.array([p.index for p in front])
    front_key = {(round(costs[p.index], DIGITS), p.value) for p in front}
    ours = {(round(c, DIGITS), g) for c, g in zip(cost, gii, strict=True)}
    return Run(
        seconds=seconds,
        nfev=evaluator.evaluations,
        hv=hypervolume(cost, gii),
        found_index=float(np.isin(front_index, index).mean()),
        found_value=len(front_key & ours) / len(front),
        wrong=len(ours - front_key),
        size=len(ours),
    )


def spread(values, spec: str) -> str:
    values = np.asarray(values, dtype=float)
    return f"{values.mean():{spec}} ({values.min():{spec}} to {values.max():{spec}})"


def multi_objective(name: str, problem: DesignProblem, cost_text: str, seeds: int) -> list[str]:
    names = [*problem.design_space.names, *problem.fixed]
    all_index = np.arange(problem.size, dtype=np.int64)
    raw = design_costs(problem, Expression(cost_text, names, what="cost"), all_index)
    costs = raw / raw.max()
    PairEvaluator(problem).load()  # compile or load from the cache before timing
    exact = pareto(problem, cost_text)
    front_cost = np.array([costs[p.index] for p in exact.front])
    front_gii = np.array([p.value for p in exact.front])
    exact_hv = hypervolume(front_cost, front_gii)
    n_poses = problem.workspace.size
    print(
        f"{name}: {problem.size:,} designs x {n_poses} poses, cost {cost_text} "
        f"(max {raw.max():.4g}); exact front: {len(exact.front)} designs, {exact.nfev:,} matrix "
        f"evaluations ({100 * exact.nfev / exact.brute_force_evaluations:.2f} % of brute force), "
        f"{exact.seconds:.2f} s, hypervolume {exact_hv:.5f}",
        flush=True,
    )
    rows = [
        f"| {name} | exact front (`isoscale pareto`) | {exact.nfev:,} | {exact.seconds:.2f} | "
        f"{exact_hv:.5f} (1) | 100 % | 100 % | 0 | {len(exact.front)} |"
    ]
    for factor in (1, 10):
        budget = max(POPULATION, exact.nfev * factor // n_poses)
        runs = [nsga2_run(problem, costs, exact.front, budget, seed) for seed in range(seeds)]
        rows.append(
            f"| {name} | NSGA-II, {factor} x the evaluations ({budget:,} designs) | "
            f"{np.mean([r.nfev for r in runs]):,.0f} | {spread([r.seconds for r in runs], '.2f')} | "
            f"{spread([r.hv for r in runs], '.5f')}; {np.mean([r.hv for r in runs]) / exact_hv:.4f} | "
            f"{spread([100 * r.found_index for r in runs], '.0f')} % | "
            f"{spread([100 * r.found_value for r in runs], '.0f')} % | "
            f"{spread([r.wrong for r in runs], '.1f')} | {spread([r.size for r in runs], '.1f')} |"
        )
        print(rows[-1], flush=True)
    return rows


def single_run(problem, algorithm, termination, seed, budget) -> tuple[int, float, int, float]:
    evaluator = PairEvaluator(problem)
    grid = GridProblem(problem, None, evaluator, budget)
    start = time.perf_counter()
    minimize(grid, algorithm, termination, seed=seed)
    seconds = time.perf_counter() - start
    index, gii = grid.archive()
    best = int(np.argmax(gii))
    return int(index[best]), float(gii[best]), evaluator.evaluations, seconds


def single_objective(name: str, problem: DesignProblem, seeds: int) -> list[str]:
    PairEvaluator(problem).load()
    result = optimize(problem)
    intervals = getattr(result, "interval_evaluations", 0)
    extra = f" (+ {intervals:,} interval)" if intervals else ""
    rows = [
        f"| {name} | `isoscale.optimize` ({result.method}) | {seeds} of {seeds} | 1 | "
        f"{result.nfev:,}{extra} | {result.seconds:.2f} |"
    ]
    print(f"{name}: optimum GII {result.fun:.4f} at index {result.index}", flush=True)
    budget = PSO_PARTICLES * PSO_ITERATIONS
    peers = {
        f"PSO, {PSO_PARTICLES} particles x {PSO_ITERATIONS} iterations": lambda: (
            PSO(pop_size=PSO_PARTICLES),
            ("n_gen", PSO_ITERATIONS),
        ),
        f"CMA-ES with restarts, {budget} designs": lambda: (
            CMAES(restarts=20, incpopsize=1),
            ("n_evals", budget),
        ),
    }
    for label, make in peers.items():
        runs = []
        for seed in range(seeds):
            algorithm, termination = make()
            runs.append(single_run(problem, algorithm, termination, seed, budget))
        # the optimum, or a design of equal GII (the Delta's designs of equal base_radius -
        # platform_radius rate the same to rounding)
        hits = sum(index == result.index or gii >= result.fun * (1 - TIE) for index, gii, _, _ in runs)
        rows.append(
            f"| {name} | {label} | {hits} of {seeds} | "
            f"{spread([gii / result.fun for _, gii, _, _ in runs], '.3f')} | "
            f"{np.mean([n for _, _, n, _ in runs]):,.0f} | {spread([s for *_, s in runs], '.2f')} |"
        )
        print(rows[-1], flush=True)
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="coarser grids, 2 seeds: a smoke run")
    parser.add_argument("--seeds", type=int, default=None, help="NSGA-II seeds per budget (default 3)")
    parser.add_argument(
        "--part",
        choices=["all", "front", "single"],
        default="all",
        help="the fronts against NSGA-II, the GII alone against the swarm and CMA-ES, or both",
    )
    args = parser.parse_args()
    seeds = args.seeds or (2 if args.quick else 3)
    single_seeds = 3 if args.quick else 20
    print(f"Machine: {machine()}\n", flush=True)
    multi, single = [], []
    for name in PROBLEMS:
        problem, cost = load(name, args.quick)
        if args.part in ("all", "front"):
            multi += multi_objective(name, problem, cost, seeds)
        if args.part in ("all", "single"):
            single += single_objective(name, problem, single_seeds)
    if multi:
        print_front_table(multi, seeds)
    if single:
        print_single_table(single, single_seeds)


def print_front_table(multi: list[str], seeds: int) -> None:
    print(
        f"\nGII against cost: NSGA-II (population {POPULATION}), {seeds} seeds per budget, "
        "mean (min to max); hypervolume of (cost / max cost, GII) to (1, 0), then as a fraction "
        "of the exact front's\n"
    )
    print(
        "| problem | method | matrix evaluations | seconds | hypervolume; of exact | front designs "
        "found (index) | front designs found (value) | dominated designs believed optimal | "
        "non-dominated set |\n|---|---|---:|---:|---:|---:|---:|---:|---:|"
    )
    print("\n".join(multi))


def print_single_table(single: list[str], single_seeds: int) -> None:
    print(f"\nThe GII alone: {single_seeds} seeds; GII reached / optimum's, mean (min to max)\n")
    print(
        "| problem | method | grid optimum found | GII / optimum | matrix evaluations | seconds |\n"
        "|---|---|---:|---:|---:|---:|"
    )
    print("\n".join(single))


if __name__ == "__main__":
    main()
