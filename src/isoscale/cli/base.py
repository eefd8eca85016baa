"""The command protocol shared by every ``isoscale`` subcommand."""

from __future__ import annotations

import argparse
from typing import ClassVar

__all__ = [
    "BAD_INPUT",
    "CLUSTER_LOST",
    "ERROR",
    "EXIT_CODES",
    "INTERRUPTED",
    "NO_FEASIBLE_DESIGN",
    "OK",
    "Command",
]

#: Exit codes of the ``isoscale`` command.
OK, ERROR, BAD_INPUT, NO_FEASIBLE_DESIGN, CLUSTER_LOST, INTERRUPTED = 0, 1, 2, 3, 4, 130
EXIT_CODES = {
    OK: "success",
    ERROR: "an unexpected error (a bug: rerun with --debug and report it)",
    BAD_INPUT: "bad input: a study file, option or output path that cannot be used; nothing was run",
    NO_FEASIBLE_DESIGN: "the study is valid but no design is feasible (the designs are counted by reason)",
    CLUSTER_LOST: "the Dask scheduler went away mid-run; a --checkpoint file keeps the finished blocks",
    INTERRUPTED: "interrupted (Ctrl-C); files already written are complete",
}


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
