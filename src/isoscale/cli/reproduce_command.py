"""``isoscale reproduce``: run the paper's design examples and write a report."""

from __future__ import annotations

import argparse
from pathlib import Path

from .base import Command, input_checks

__all__ = ["ReproduceCommand"]


class ReproduceCommand(Command):
    name = "reproduce"
    help = "reproduce the paper's design examples and write a report with figures"

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        from ..reproduction import EXAMPLES

        parser.add_argument(
            "names",
            nargs="*",
            default=["all"],
            metavar="NAME",
            help=f"examples to run: {', '.join(EXAMPLES)} or all (default)",
        )
        parser.add_argument(
            "--out",
            type=Path,
            default=Path("isoscale-reproduction"),
            metavar="DIR",
            help="folder for results.json, REPORT.md, report.html and the figures "
            "(default: ./isoscale-reproduction)",
        )
        parser.add_argument("--quick", action="store_true", help="coarser grids: a check in about a minute")
        parser.add_argument("--no-figures", action="store_true", help="skip the figures (faster)")
        parser.add_argument("--progress", action="store_true", help="show each optimisation's progress")

    def run(self, args: argparse.Namespace) -> int:
        from ..numerics.validation import check_name
        from ..reproduction import EXAMPLES, reproduce
        from ..reproduction.reproduce import compile_seconds
        from .output import check_writable_folder

        with input_checks():
            names = (
                ["all"] if "all" in args.names else [check_name(n, EXAMPLES, "example") for n in args.names]
            )
            check_writable_folder(args.out, "--out")
        from ..reproduction.report import ReportWriter

        writer = ReportWriter(args.out, quick=args.quick, figures=not args.no_figures)

        def done(result):
            writer.add(result)
            counted = [c for c in result.checks if not c.informational]
            ok = sum(c.passed for c in counted)
            mark = "ok" if result.passed else "DIFFERS"
            print(
                f"  {result.name:<7} {ok:>2}/{len(counted):<2} checks within tolerance  "
                f"{result.seconds:6.1f} s  {mark}",
                flush=True,
            )

        print(
            f"reproducing {'all examples' if names == ['all'] else ', '.join(names)}"
            f"{' (quick grids)' if args.quick else ''} into {args.out}/",
            flush=True,
        )
        compiling = compile_seconds(names, quick=args.quick)
        if compiling > 0:
            print(
                f"compiling the kernels on first use, about {compiling:.0f} s; cached afterwards", flush=True
            )
        reproduce(names, quick=args.quick, progress=args.progress, on_result=done)
        counted = [c for r in writer.results for c in r.checks if not c.informational]
        passed, total = sum(c.passed for c in counted), len(counted)
        print(f"{passed} of {total} checks within tolerance in {writer.seconds:.0f} s")  # the report's time
        print(f"report: {args.out / 'REPORT.md'} and {args.out / 'report.html'} (results.json, figures)")
        return 0
