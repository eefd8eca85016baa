"""Entry point of the ``isoscale`` command."""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence

from .._version import __version__
from ..optimizers.blocks import SchedulerLost
from .base import BAD_INPUT, CLUSTER_LOST, ERROR, EXIT_CODES, INTERRUPTED, OK, Command, InputError
from .models_command import ModelsCommand
from .paper_design import PaperDesignCommand
from .pareto_command import ParetoCommand
from .reproduce_command import ReproduceCommand
from .study_commands import CertifyCommand, EvaluateCommand, OptimizeCommand, SweepCommand, ValidateCommand

__all__ = ["main"]

COMMANDS: tuple[type[Command], ...] = (
    ReproduceCommand,
    OptimizeCommand,
    EvaluateCommand,
    CertifyCommand,
    SweepCommand,
    ParetoCommand,
    ValidateCommand,
    ModelsCommand,
    PaperDesignCommand,
)


def build_parser(argv: Sequence[str] | None = None) -> argparse.ArgumentParser:
    """The command line's parser; given ``argv``, only its command's arguments are added (the
    others' may import their modules' tables: the run of one command need not pay for them)."""
    # The first word that is not an option is the command (the top level's options take no value).
    chosen = next((word for word in argv if not word.startswith("-")), None) if argv is not None else None
    epilog = "exit codes:\n" + "\n".join(f"  {code:<4} {meaning}" for code, meaning in EXIT_CODES.items())
    parser = argparse.ArgumentParser(
        prog="isoscale",
        description="Task-specific robot design with scaling matrices and the Global Isotropy Index.",
        epilog=epilog,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--debug", action="store_true", help="show tracebacks on errors")
    parser.add_argument("--version", action="version", version=f"isoscale {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for cls in COMMANDS:
        command = cls()
        sub = subparsers.add_parser(command.name, help=command.help, description=command.help)
        if chosen is None or chosen == command.name:
            command.add_arguments(sub)
        sub.set_defaults(handler=command)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code (:data:`~isoscale.cli.base.EXIT_CODES`).

    Bad input (exit 2) is an :class:`~isoscale.errors.InputError`: a study's or a checkpoint's
    error, or a ValueError of a command's checks before any work (:func:`~.base.input_checks`).
    Any other exception is a bug (exit 1), a ValueError raised during the run included.
    """
    try:
        argv = sys.argv[1:] if argv is None else argv
        args = build_parser(argv).parse_args(argv)
    except KeyboardInterrupt:
        print("isoscale: interrupted", file=sys.stderr)
        return INTERRUPTED
    try:
        return args.handler.run(args)
    except InputError as error:
        if args.debug:
            raise
        print(f"isoscale {args.command}: error: {error}", file=sys.stderr)
        return BAD_INPUT
    except SchedulerLost as error:
        print(f"isoscale {args.command}: error: {error}", file=sys.stderr)
        return CLUSTER_LOST
    except KeyboardInterrupt:
        print("isoscale: interrupted", file=sys.stderr)
        return INTERRUPTED
    except BrokenPipeError:  # the reader (e.g. `| head`) has gone: stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return OK
    except Exception as error:
        if args.debug:
            raise
        print(f"isoscale {args.command}: unexpected error: {error!r} (rerun with --debug)", file=sys.stderr)
        return ERROR


if __name__ == "__main__":
    sys.exit(main())
