"""The command protocol shared by every ``isoscale`` subcommand."""

from __future__ import annotations

import argparse
from typing import ClassVar

__all__ = ["Command"]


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
