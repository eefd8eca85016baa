"""The ``isoscale`` console script: the command line imported inside a guard against Ctrl-C.

A module outside the ``isoscale`` package, so that nothing is imported before the guard is in
place (the command line's imports, NumPy's among them, take a good part of a second): Ctrl-C at
any moment of the start-up exits 130 with one line, never a traceback. ``python -m isoscale``
runs it too.
"""

import gc
import sys

INTERRUPTED = 130  # isoscale.cli.base.INTERRUPTED (not imported here: its import is what is guarded)


def main() -> int:
    """Run ``isoscale`` (:func:`isoscale.cli.main.main`); returns the exit code."""
    # A command's start creates millions of objects (the imports of NumPy, Numba and isoscale,
    # the loading of the cached kernels) and almost no garbage cycles: collecting less often
    # (Python's default is every 700 new objects; mypy's command does the same) cuts about 1 % of
    # a warm run's instructions (callgrind). Cycles are still collected, as in any long run.
    gc.set_threshold(100_000, 50, 50)
    try:
        from isoscale.cli.main import main as run

        return run()
    except KeyboardInterrupt:
        print("isoscale: interrupted", file=sys.stderr)
        return INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())
