"""``isoscale pareto``: the exact front of the GII against a cost."""

from __future__ import annotations

import argparse
from pathlib import Path

from .base import NO_FEASIBLE_DESIGN, Command, input_checks
from .study_commands import _header, _load_checked, _outputs, _study_argument, _write_outputs

__all__ = ["PICTURE", "ParetoCommand"]

#: The picture ``--plot`` writes.
PICTURE = "pareto-front.png"


def _sizes(study) -> tuple[int, int]:
    return len(study.model.task_coordinates), len(study.model.actuator_coordinates)


class ParetoCommand(Command):
    name = "pareto"
    help = "the exact Pareto front of the GII (or the objective) against a cost or a second index"

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        _study_argument(parser)
        against = parser.add_mutually_exclusive_group(required=True)
        against.add_argument(
            "--cost",
            metavar="EXPRESSION",
            help='the cost, e.g. "l1 + l2 + l3" (design and fixed parameters in the study\'s units; '
            "numbers, + - * / **, abs, min, max, sqrt)",
        )
        against.add_argument(
            "--versus",
            metavar="INDEX",
            help="instead of a cost, a second index maximised with the objective (capability, gci, ...): "
            "every design is rated for it first, one exhaustive pass",
        )
        parser.add_argument("--json", type=Path, metavar="OUT.json", help="write the front as JSON")
        parser.add_argument("--plot", type=Path, metavar="DIR", help=f"write {PICTURE} to DIR")

    def run(self, args: argparse.Namespace) -> int:
        from ..constraints import Expression
        from ..objectives import objective_for
        from ..optimizers.pareto import pareto

        with input_checks():
            study = _load_checked(args, (PICTURE,))
            problem = study.problem()
            cost = None
            if args.cost is not None:
                cost = Expression(args.cost, [*problem.design_space.names, *problem.fixed], what="--cost")
            else:
                objective_for(args.versus, study.model.relation, *_sizes(study))  # (checked before the run)
            json_path, folder = _outputs(args)  # (last: makes --plot)
        result = pareto(problem, cost, versus=args.versus)
        _header(study)
        if cost is not None:
            print(f"  cost         {cost.text}")
        else:
            print(f"  versus       {args.versus}, maximised with {result.objective}")
        print(f"  front        {result.message}")
        label = "GII" if result.objective == "gii" else result.objective
        for point in result.front:
            print(f"  {point.cost:>12.6g}  {label} {point.value:.4f}  {study.format_values(point.params)}")
        share = result.nfev / max(result.brute_force_evaluations, 1)
        print(
            f"  search       {result.nfev:,} matrix evaluations ({100 * share:.3g} % of exhaustive search), "
            f"{result.candidates:,} designs rated over the whole workspace, {result.seconds:.2f} s"
        )
        if result.excluded:
            print(f"  excluded     {result.excluded:,} designs break a constraint or have no finite cost")

        def document():
            return result.as_dict() | {"study": study.as_dict()}

        def draw(folder: Path) -> list[Path]:
            from .. import plots

            with plots.offscreen():
                ax = plots.plot_pareto_front(result)
            return [plots.save_figure(ax, folder / PICTURE)]

        _write_outputs(json_path, document, folder if result.front else None, draw)
        return 0 if result.front else NO_FEASIBLE_DESIGN
