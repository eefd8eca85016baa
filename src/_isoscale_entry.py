"""The ``isoscale`` console script: the command line imported inside a guard against Ctrl-C.

A module outside the ``isoscale`` package, so that nothing is imported before the guard is in
place (the command line's imports, NumPy's among them, take a good part of a second): Ctrl-C at
any moment of the start-up exits 130 with one line, never a traceback. The command then leaves
without the interpreter's teardown (:func:`exit_promptly`). ``python -m isoscale`` runs it too.
"""

from __future__ import annotations

import atexit
import gc
import os
import sys
from typing import NoReturn

INTERRUPTED = 130  # isoscale.cli.base.INTERRUPTED (not imported here: its import is what is guarded)


def main() -> int:
    """Run ``isoscale`` (:func:`isoscale.cli.main.main`); returns the exit code."""
    # A command's start creates millions of objects (the imports of NumPy, Numba and isoscale,
    # the loading of the cached kernels) and almost no garbage cycles: collecting less often
    # (Python's default is every 700 new objects; mypy's command does the same) cuts about 1 % of
    # a warm run's instructions (callgrind). Cycles are still collected, as in any long run.
    gc.set_threshold(100_000, 50, 50)
    try:
        from isoscale.cli.main import main as run_command

        return run_command()
    except KeyboardInterrupt:
        print("isoscale: interrupted", file=sys.stderr)
        return INTERRUPTED


def run() -> NoReturn:
    """The console script (and ``python -m isoscale``): :func:`main`, then :func:`exit_promptly`."""
    exit_promptly(main())


def exit_promptly(code: int) -> NoReturn:
    """Exit with ``code`` without the interpreter's teardown, once nothing is left to finish.

    Freeing the millions of objects of NumPy, Numba and the loaded kernels one by one takes a
    quarter of a second at the end of every command (a third of a warm run's fixed cost), for
    memory the system takes back anyway; mypy's command exits the same way. What a normal exit
    does that matters is still done: the ``atexit`` handlers run (logging's, Dask's) and the
    standard streams are flushed. Every file isoscale writes is closed (and, for results,
    renamed into place) before its command returns. Where a thread other than a daemon is still
    running, or a stream cannot be flushed (a closed pipe), the exit is the normal one, which
    joins the thread and reports the stream as Python always does.
    """
    import threading  # (imported by then by every command; cheap)

    others = [t for t in threading.enumerate() if t is not threading.main_thread() and not t.daemon]
    if others:
        sys.exit(code)
    atexit._run_exitfuncs()
    try:
        sys.stdout.flush()
        sys.stderr.flush()
    except (OSError, ValueError):
        sys.exit(code)
    os._exit(code)


if __name__ == "__main__":
    run()
