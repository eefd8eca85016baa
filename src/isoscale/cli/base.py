"""The command protocol shared by every ``isoscale`` subcommand."""

from __future__ import annotations

import argparse
import contextlib
from collections.abc import Iterator
from typing import ClassVar

from ..errors import InputError

__all__ = [
    "BAD_INPUT",
    "CLUSTER_LOST",
    "ERROR",
    "EXIT_CODES",
    "INTERRUPTED",
    "NO_FEASIBLE_DESIGN",
    "OK",
    "Command",
    "InputError",
    "input_checks",
]

#: Exit codes of the ``isoscale`` command.
OK, ERROR, BAD_INPUT, NO_FEASIBLE_DESIGN, CLUSTER_LOST, INTERRUPTED = 0, 1, 2, 3, 4, 130
EXIT_CODES = {
    OK: "success",
    ERROR: "an unexpected error, whatever its type (a bug: rerun with --debug and report it)",
    BAD_INPUT: "bad input: a study file, checkpoint, option or output path that cannot be used, found "
    "while checking them before any work; nothing was run",
    NO_FEASIBLE_DESIGN: "the study is valid but no design is feasible: the designs are counted by reason "
    '(unreachable, singular, breaking a constraint), no optimum is printed, the JSON says "success": false '
    "(a sweep: no step has a feasible design)",
    CLUSTER_LOST: "the Dask scheduler went away mid-run; a --checkpoint file keeps the finished blocks",
    INTERRUPTED: "interrupted (Ctrl-C, at any moment); files already written are complete",
}


@contextlib.contextmanager
def input_checks() -> Iterator[None]:
    """The checks of a command's input before any work: a ValueError raised in them is bad input.

    (Outside them only an :class:`InputError`, such as a study's or a checkpoint's, is bad input;
    any other exception is a bug, exit 1.)
    """
    try:
        yield
    except InputError:
        raise
    except ValueError as error:
        raise InputError(str(error)) from error


class Command:
    """One subcommand: declares its arguments and runs on the parsed namespace.

    Subclasses set ``name`` and ``help`` and implement :meth:`add_arguments`
    and :meth:`run`, which returns the process exit code.
    """

    name: ClassVar[str]
    help: ClassVar[str]

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        """Add this command's arguments to its subparser."""

    def run(self, args: argparse.Namespace) -> int:
        raise NotImplementedError
