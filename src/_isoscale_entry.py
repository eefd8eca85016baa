"""The ``isoscale`` console script: the command line imported inside a guard against Ctrl-C.

A module outside the ``isoscale`` package, so that nothing is imported before the guard is in
place (``import isoscale`` loads NumPy and the models, most of a second): Ctrl-C at any moment
of the start-up exits 130 with one line, never a traceback.
"""

import sys

INTERRUPTED = 130  # isoscale.cli.base.INTERRUPTED (not imported here: its import is what is guarded)


def main() -> int:
    """Run ``isoscale`` (:func:`isoscale.cli.main.main`); returns the exit code."""
    try:
        from isoscale.cli.main import main as run

        return run()
    except KeyboardInterrupt:
        print("isoscale: interrupted", file=sys.stderr)
        return INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())
