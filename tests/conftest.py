"""Shared test settings."""

import contextlib
import hashlib
import os
import tempfile
import threading
from pathlib import Path

import numpy as np
import pytest


@pytest.fixture
def rng():
    return np.random.default_rng(20261212)


def _one_worker_compiles_each_kernel() -> None:
    """Under pytest-xdist, let one worker at a time compile a given cached Numba function.

    The workers share Numba's disk cache, but two workers that need the same kernel at the same
    moment (the 3-RPR's fused pass and the 3 x 3 singular values, wanted by nearly every file)
    would both compile it: measured on a cold cache, both workers compiled both. Here a worker
    takes a lock file named after the function before compiling it; the other waits, then finds
    it in the disk cache (``Dispatcher.compile`` looks there first). Only the outermost compile
    of a process takes a lock (the functions it calls compile inside it), so no two workers can
    wait on each other; functions without a disk cache are left alone.
    """
    run = os.environ.get("PYTEST_XDIST_TESTRUNUID")
    if run is None:
        return
    try:
        import fcntl

        from numba.core.dispatcher import Dispatcher
    except ImportError:  # (no fcntl on Windows: the workers compile as they would anyway)
        return
    folder = Path(tempfile.gettempdir()) / f"isoscale-test-compile-locks-{run}"
    folder.mkdir(exist_ok=True)
    compile_, depth = Dispatcher.compile, threading.local()

    def compile(self, sig):
        cached = type(getattr(self, "_cache", None)).__name__ not in ("NullCache", "NoneType")
        if getattr(depth, "value", 0) or not cached:
            return compile_(self, sig)
        name = f"{self.py_func.__module__}.{self.py_func.__qualname__}"
        path = folder / hashlib.sha256(name.encode()).hexdigest()[:20]
        depth.value = 1
        try:
            with open(path, "a") as lock:
                fcntl.flock(lock, fcntl.LOCK_EX)
                try:
                    return compile_(self, sig)
                finally:
                    with contextlib.suppress(OSError):
                        fcntl.flock(lock, fcntl.LOCK_UN)
        finally:
            depth.value = 0

    Dispatcher.compile = compile


_one_worker_compiles_each_kernel()
