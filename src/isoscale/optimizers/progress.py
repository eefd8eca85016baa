"""The progress display of long optimisations, written to stderr.

On a terminal it is one live line, redrawn by `tqdm <https://tqdm.github.io>`_ (padded over
the previous text and cut to the terminal's width, so that nothing stale is left): what the
optimiser is doing, the incumbent's GII, the time elapsed and, where the work done can be
measured, an estimate of the time left. Elsewhere (a log file, a pipe) the same text is
written as a plain line every few seconds, and once more at the end of the run (none for a
run shorter than the first interval: its summary says it all). tqdm is
imported only when a display is shown.
"""

from __future__ import annotations

import contextlib
import functools
import math
import os
import sys
import threading
import time
from collections.abc import Callable, Iterator
from typing import Any, TextIO

__all__ = ["PLAIN_INTERVAL", "Progress", "percent"]

#: Seconds between the lines written to a stream that is not a terminal (a log file, a pipe).
PLAIN_INTERVAL = 5.0

# Before this many seconds of a phase, or without work done in it, no time left is estimated.
_ETA_AFTER = 1.0
# A terminal narrower than this is taken as one whose size is unknown: the line is not cut.
_MIN_COLUMNS = 20
# Seconds between polls at the least (a display redrawn at every update must not spin).
_MIN_POLL = 0.02
# Rows tqdm is told the terminal has (it hides lines beyond; this display has one).
_ROWS = 20


class Progress:
    """One status line of an optimisation, redrawn at most every ``interval`` seconds.

    Parameters
    ----------
    enabled : bool
        A disabled display does nothing (the library default).
    stream : text stream, optional
        Default ``sys.stderr``. A terminal (``isatty()``) gets a live line; any other stream a
        plain line (no carriage return) every ``plain_interval`` seconds.
    interval : float
        Seconds between redraws of the live line.
    plain_interval : float, optional
        Seconds between plain lines, the first after as long (default :data:`PLAIN_INTERVAL`).
    clock : callable, optional
        Monotonic seconds (default :func:`time.monotonic`; tests give their own).
    """

    def __init__(
        self,
        enabled: bool,
        stream: TextIO | None = None,
        interval: float = 0.5,
        plain_interval: float | None = None,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = bool(enabled) and self.stream is not None  # no stderr (pythonw): nothing
        self.interval = float(interval)
        self.plain_interval = float(PLAIN_INTERVAL if plain_interval is None else plain_interval)
        self._clock = clock
        self._started = clock()
        self.terminal = self.enabled and _is_terminal(self.stream)
        # A plain line waits plain_interval from the start; a live line is drawn at once.
        self._written = -math.inf if self.terminal else self._started
        self._prefix = ""
        self._state: tuple[str, float | None, float | None] | None = None
        self._pending = False  # the state has changed since it was last written
        self._any_written = False
        self._phase: tuple[str, float, float] | None = None  # (prefix, time, fraction) at its start
        self._line: Any = None  # the tqdm live line, while one is shown

    @classmethod
    def of(cls, progress: bool | Progress) -> Progress:
        """``progress`` itself if it is a display (e.g. a sweep's, shared by its steps), else a
        new one enabled when ``progress`` is true."""
        return progress if isinstance(progress, Progress) else cls(bool(progress))

    @contextlib.contextmanager
    def stage(self, name: str) -> Iterator[None]:
        """Lines shown inside start with ``name`` (e.g. the pre-pass of Culling, a sweep's step)."""
        previous = self._prefix
        self._prefix = f"{previous}{name}: "
        try:
            yield
        finally:
            self._prefix = previous

    def update(self, text: str, *, fraction: float | None = None, best: float | None = None) -> None:
        """The state is ``text``; shown now unless a line was written less than an interval ago.

        Parameters
        ----------
        text : str
            What is being done (after the stage names).
        fraction : float, optional
            The fraction of the current phase's work done, in [0, 1], from which its time left
            is estimated at its rate so far (a phase starts again when the stage changes, the
            fraction goes down or is not given: then no time left is shown).
        best : float, optional
            The incumbent's GII.
        """
        if not self.enabled:
            return
        now = self._clock()
        self._state = (self._prefix + text, fraction, best)
        self._pending = True
        self._track_phase(now, fraction)
        if now - self._written >= (self.interval if self.terminal else self.plain_interval):
            self._write(now)

    @contextlib.contextmanager
    def polling(self, poll: Callable[[], None]) -> Iterator[None]:
        """Call ``poll()`` every ``interval`` seconds (at least 0.02 s) from a thread while the
        block runs, and once after it: for a compiled call that releases the GIL (a parallel
        Numba loop), whose progress ``poll`` reads from its output arrays and shows with
        :meth:`update`. Nothing else may use the display meanwhile."""
        if not self.enabled:
            yield
            return
        stop = threading.Event()

        def run() -> None:
            while not stop.wait(max(self.interval, _MIN_POLL)):
                poll()

        thread = threading.Thread(target=run, name="isoscale-progress", daemon=True)
        thread.start()
        try:
            yield
        finally:
            stop.set()
            thread.join()
        poll()

    def note(self, text: str) -> None:
        """Write ``text`` as one whole line, above the live line on a terminal (e.g. that the
        kernels are compiling)."""
        if not self.enabled:
            return
        if self._line is not None:
            self._line.write(text, file=self.stream)  # clears the live line, then redraws it
        else:
            self.stream.write(text + "\n")
        self.stream.flush()

    def close(self) -> None:
        """End the line with the last state (nothing is left stale); the display can go on
        with a new line (a sweep's next step)."""
        if not self.enabled:
            return
        if self._pending and (self.terminal or self._any_written):
            self._write(self._clock())
        if self._line is not None:
            self._line.close()  # leaves the last line drawn, then a new line
            self._line = None
        self._state, self._phase, self._pending = None, None, False

    # -- pieces ------------------------------------------------------------------------
    def _track_phase(self, now: float, fraction: float | None) -> None:
        phase = self._phase
        if fraction is None:
            self._phase = None
        elif phase is None or phase[0] != self._prefix or fraction < phase[2]:
            self._phase = (self._prefix, now, fraction)

    def _eta(self, now: float, fraction: float | None) -> float | None:
        """Seconds left in the phase at its rate so far, or None where that cannot be told."""
        if fraction is None or self._phase is None or fraction >= 1:
            return None
        _, since, start = self._phase
        if now - since < _ETA_AFTER or fraction <= start:
            return None
        return (now - since) * (1 - fraction) / (fraction - start)

    def _compose(self, now: float) -> str:
        assert self._state is not None
        text, fraction, best = self._state
        interval = _tqdm().format_interval
        times = f"{interval(now - self._started)} elapsed"
        eta = self._eta(now, fraction)
        if eta is not None:
            times += f", ETA {interval(round(eta))}"
        parts = [text] if best is None else [text, f"best GII {best:.4f}"]
        return " | ".join([*parts, times])

    def _write(self, now: float) -> None:
        line = self._compose(now)
        if self.terminal:
            # Cut to the terminal's width: the carriage return of a wrapped line would leave
            # its first rows behind.
            width = _width(self.stream)
            if self._line is None:
                # The size given: tqdm would take a pseudo-terminal's 0 x 0 and show nothing.
                self._line = _tqdm()(
                    file=self.stream,
                    bar_format="{desc}",
                    desc=line,
                    ncols=width or 0,
                    nrows=_ROWS,
                    position=0,  # the one line: never below another display's (tqdm's nesting)
                    leave=True,
                    mininterval=0,
                )
            else:
                self._line.ncols = width or 0  # as dynamic_ncols would, but 0 (no cut) when unknown
                self._line.set_description_str(line, refresh=True)
        else:
            self.stream.write(line + "\n")
        self.stream.flush()
        self._written, self._pending, self._any_written = now, False, True


def percent(fraction: float) -> str:
    """``fraction`` in per cent to 0.1, rounded down: 100 % only when all is done."""
    return f"{math.floor(1000 * min(max(fraction, 0.0), 1.0)) / 10:.1f} %"


def _is_terminal(stream: TextIO) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):  # no isatty, or a closed stream
        return False


def _width(stream: TextIO) -> int | None:
    """Columns the live line may fill (one less than the terminal's, which would wrap), or
    None when the size is unknown or too small to be true (a pseudo-terminal of 0 x 0)."""
    try:
        columns = os.get_terminal_size(stream.fileno()).columns
    except (AttributeError, ValueError, OSError):  # no file descriptor (a test's StringIO)
        return None
    return columns - 1 if columns >= _MIN_COLUMNS else None


@functools.cache
def _tqdm() -> Any:
    """tqdm's class without its monitor thread (it only tunes how often tqdm's own counters
    redraw, which this display does not use) and with a thread lock, not tqdm's default
    multiprocessing lock (a semaphore, and a resource tracker where processes are spawned)."""
    from tqdm import tqdm

    class LiveLine(tqdm):
        monitor_interval = 0

    LiveLine.set_lock(threading.RLock())
    return LiveLine
