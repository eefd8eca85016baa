"""A one-line progress display for long optimisations, written to stderr."""

from __future__ import annotations

import contextlib
import sys
import time
from collections.abc import Iterator
from typing import TextIO

__all__ = ["Progress"]


class Progress:
    """Rewrites one status line at most every ``interval`` seconds.

    Parameters
    ----------
    enabled : bool
        A disabled display does nothing (the library default).
    stream : text stream, optional
        Default ``sys.stderr``.
    """

    def __init__(self, enabled: bool, stream: TextIO | None = None, interval: float = 0.5) -> None:
        self.enabled = enabled
        self.stream = stream if stream is not None else sys.stderr
        self.interval = interval
        self._last = 0.0
        self._shown = False
        self._prefix = ""

    @contextlib.contextmanager
    def stage(self, name: str) -> Iterator[None]:
        """Lines shown inside start with ``name`` (e.g. the pre-pass of Culling)."""
        previous = self._prefix
        self._prefix = f"{previous}{name}: "
        try:
            yield
        finally:
            self._prefix = previous

    def note(self, text: str) -> None:
        """Show ``text`` as a whole line of its own (e.g. that kernels are compiling)."""
        if not self.enabled:
            return
        if self._shown:  # end the live line first
            self.stream.write("\n")
            self._shown = False
        self.stream.write(text + "\n")
        self.stream.flush()

    def update(self, text: str) -> None:
        """Show ``text`` unless the line was rewritten less than ``interval`` seconds ago."""
        if not self.enabled:
            return
        now = time.perf_counter()
        if now - self._last >= self.interval:
            self.stream.write("\r" + (self._prefix + text).ljust(79)[:200])
            self.stream.flush()
            self._last, self._shown = now, True

    def close(self) -> None:
        if self.enabled and self._shown:
            self.stream.write("\n")
            self.stream.flush()
