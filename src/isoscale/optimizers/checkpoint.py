"""Checkpoints of long Culling runs: the finished blocks and the incumbent, written atomically.

A checkpoint is a JSON file::

    {"format": "isoscale-checkpoint", "version": 1, "fingerprint": "<sha256 of the run>",
     "runs": {"<run>": {"start": {...}, "blocks": {"<block>": {...}}}}}

``fingerprint`` identifies what was run (the problem, the options that shape the blocks, the
isoscale version): a file of another run is refused, never mixed in. One file holds one run
(``optimize``) or one per step of a sweep. The file is rewritten whole through a temporary file
(:func:`~isoscale.files.write_atomic`), at most every ``interval`` seconds and at the end, so a
run killed at any moment leaves the previous complete file.
"""

from __future__ import annotations

import hashlib
import json
import pickle
import time
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from ..files import write_atomic
from ..problem import DesignProblem

__all__ = ["Checkpoint", "CheckpointError", "problem_fingerprint"]

FORMAT = "isoscale-checkpoint"
VERSION = 1


class CheckpointError(InputError):
    """A checkpoint file that cannot be used for this run."""


def problem_fingerprint(problem: DesignProblem, options: dict[str, Any]) -> str:
    """A SHA-256 of everything that decides a run's answer and its blocks.

    The model by its class, its coordinates and its compiled kernel's encoded options (or, for a
    model without a kernel, its pickled state), the design space, workspace, scalings, fixed
    values, constraints, the ``options`` given and the isoscale version.
    """
    from .. import __version__

    model = problem.model
    compiled = model.compiled()
    if compiled is not None:
        function, encoded = compiled
        identity: Any = (
            getattr(function, "__module__", ""),
            getattr(function, "__qualname__", repr(function)),
            np.asarray(encoded).tobytes(),
            model.design_names,
            model.pose_names,
            repr(model),
        )
    else:
        identity = pickle.dumps(model, protocol=4)
    parts = (
        __version__,
        f"{type(model).__module__}.{type(model).__qualname__}",
        identity,
        [(axis.name, np.asarray(axis.values).tobytes()) for axis in problem.design_space.axes],
        [(axis.name, np.asarray(axis.values).tobytes()) for axis in problem.workspace.axes],
        np.asarray(problem.task_scaling).tobytes(),
        problem.parameter_axis.tobytes(),
        problem.parameter_value.tobytes(),
        problem.actuator_axis.tobytes(),
        problem.actuator_value.tobytes(),
        sorted(problem.fixed.items()),
        [getattr(c, "text", repr(c)) for c in problem.constraints],
        sorted(options.items()),
    )
    return hashlib.sha256(pickle.dumps(parts, protocol=4)).hexdigest()


class Checkpoint:
    """The checkpoint file of one run (or sweep).

    Parameters
    ----------
    path : str or Path
    fingerprint : str
        What the run is (:func:`problem_fingerprint`, or one of a sweep's steps combined).
    interval : float
        Seconds between writes while blocks finish (each write replaces the whole file).
    """

    def __init__(self, path: str | Path, fingerprint: str, interval: float = 2.0) -> None:
        self.path = Path(path)
        self.fingerprint = fingerprint
        self.interval = float(interval)
        self._last = 0.0
        self.runs: dict[str, dict[str, Any]] = {}
        if self.path.exists():
            self.runs = self._read()

    def _read(self) -> dict[str, dict[str, Any]]:
        where = f"checkpoint {str(self.path)!r}"
        try:
            data = json.loads(self.path.read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
            raise CheckpointError(f"{where} cannot be read ({error}); remove it to start afresh") from None
        if not isinstance(data, dict) or data.get("format") != FORMAT:
            raise CheckpointError(f'{where} is not an isoscale checkpoint (no "format": {FORMAT!r})')
        if data.get("version") != VERSION:
            raise CheckpointError(
                f"{where} has version {data.get('version')!r}; this isoscale writes {VERSION}"
            )
        if data.get("fingerprint") != self.fingerprint:
            raise CheckpointError(
                f"{where} belongs to another run (its fingerprint {str(data.get('fingerprint'))[:12]}... is not "
                f"this run's {self.fingerprint[:12]}...: a different study, design space, workspace, option or "
                f"isoscale version); nothing was mixed in. Use another checkpoint file, or remove this one"
            )
        runs = data.get("runs")
        if not isinstance(runs, dict):
            raise CheckpointError(f'{where}: "runs" must be a table, got {runs!r}')
        return runs

    def run(self, name: str) -> dict[str, Any]:
        """The record of run ``name`` (``"start"``: the pre-pass; ``"blocks"``: finished blocks)."""
        return self.runs.setdefault(name, {"start": None, "blocks": {}})

    def save(self, force: bool = False) -> None:
        """Write the file now (``force``) or if ``interval`` seconds passed since the last write."""
        now = time.monotonic()
        if not force and now - self._last < self.interval:
            return
        data = {"format": FORMAT, "version": VERSION, "fingerprint": self.fingerprint, "runs": self.runs}
        write_atomic(self.path, json.dumps(data, separators=(",", ":")).encode("utf-8"))
        self._last = now
