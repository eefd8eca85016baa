"""Entry point of the ``isoscale`` command."""

from __future__ import annotations

import argparse
import contextlib
import os
import signal
import sys
from collections.abc import Sequence
from typing import Any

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
            # (also after the command, where the error's hint is read: `isoscale optimize s.toml --debug`)
            sub.add_argument(
                "--debug", action="store_true", default=argparse.SUPPRESS, help="show tracebacks on errors"
            )
        sub.set_defaults(handler=command)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code (:data:`~isoscale.cli.base.EXIT_CODES`).

    Bad input (exit 2) is an :class:`~isoscale.errors.InputError`: a study's or a checkpoint's
    error, or a ValueError of a command's checks before any work (:func:`~.base.input_checks`).
    Any other exception is a bug (exit 1), a ValueError raised during the run included. Ctrl-C
    is exit 130 at any moment (:class:`_Interrupts`).
    """
    with _Interrupts() as interrupts:
        try:
            argv = sys.argv[1:] if argv is None else argv
            args = build_parser(argv).parse_args(argv)
        except KeyboardInterrupt:
            return interrupts.report()
        try:
            code = args.handler.run(args)
        except KeyboardInterrupt:
            return interrupts.report()
        except InputError as error:
            if interrupts.seen:  # (a Ctrl-C while a study's module was imported: not its error)
                return interrupts.report()
            if args.debug:
                raise
            print(f"isoscale {args.command}: error: {error}", file=sys.stderr)
            return BAD_INPUT
        except SchedulerLost as error:
            print(f"isoscale {args.command}: error: {error}", file=sys.stderr)
            return CLUSTER_LOST
        except BrokenPipeError:  # the reader (e.g. `| head`) has gone: stop quietly
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
            return OK
        except Exception as error:
            if interrupts.seen:  # (an import the Ctrl-C broke, say)
                return interrupts.report()
            if args.debug:
                raise
            print(
                f"isoscale {args.command}: unexpected error: {error!r} (rerun with --debug)", file=sys.stderr
            )
            return ERROR
        # A Ctrl-C that a callback swallowed (Numba's kernels load through llvmlite's ctypes
        # callbacks, which print and drop any exception) still ends the command as interrupted.
        return interrupts.report() if interrupts.seen else code


class _Interrupts:
    """Ctrl-C seen by the command: SIGINT raises KeyboardInterrupt as Python's own handler does,
    and is remembered; one raised inside a C callback, which Python can only report as
    unraisable, is not printed. Both are restored on exit."""

    def __init__(self) -> None:
        self.seen = False

    def __enter__(self) -> _Interrupts:
        self._unraisable = sys.unraisablehook
        sys.unraisablehook = self._unraisablehook
        self._handler = None
        # (Only over Python's own handler: an ignored SIGINT, as of a job started with nohup,
        # stays ignored; outside the main thread no handler can be set.)
        if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
            with contextlib.suppress(ValueError):
                self._handler = signal.signal(signal.SIGINT, self._on_interrupt)
        return self

    def __exit__(self, *exc_info: object) -> None:
        sys.unraisablehook = self._unraisable
        if self._handler is not None:
            signal.signal(signal.SIGINT, self._handler)

    def _on_interrupt(self, signum: int, frame: object) -> None:
        self.seen = True
        raise KeyboardInterrupt

    def _unraisablehook(self, unraisable: Any) -> None:
        if isinstance(unraisable.exc_value, KeyboardInterrupt):
            self.seen = True  # (whichever handler raised it)
        else:
            self._unraisable(unraisable)

    def report(self) -> int:
        print("isoscale: interrupted", file=sys.stderr)
        return INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())
