"""Checkpoints of long Culling runs: the finished blocks and the incumbent, written atomically.

A checkpoint is a JSON file::

    {"format": "isoscale-checkpoint", "version": 2, "method": "culling",
     "fingerprint": "<sha256 of the run>", "checksum": "<sha256 of the runs>",
     "runs": {"<run>": {"start": {...}, "blocks": {"<block>": {...}}}}}

``method`` names the optimiser whose blocks the file holds (``culling``: blocks of flat indices;
``cells``: blocks of root cells; a file without it is Culling's): a file of another method is
refused with a message naming both, before its fingerprint (which holds the method too) is compared.
``fingerprint`` identifies what was run (the problem, the options that shape the blocks, the
isoscale version): a file of another run is refused, never mixed in. ``checksum`` is the SHA-256
of ``runs`` as canonical JSON (:func:`canonical_runs`): a file corrupted or edited without fixing
it is refused. Every field's type and range is checked (:func:`check_run`); the designs the
records claim are re-evaluated when a run resumes (:class:`~isoscale.optimizers.blocks.BlockRun`).
One file holds one run (``optimize``) or one per step of a sweep. The file is rewritten whole
through a temporary file (:func:`~isoscale.files.write_atomic`), at most every ``interval``
seconds and at the end, so a run killed at any moment leaves the previous complete file; a file
that was refused is never rewritten.
"""

from __future__ import annotations

import hashlib
import json
import math
import pickle
import time
from pathlib import Path
from typing import Any

import numpy as np

from .._version import __version__
from ..errors import InputError
from ..files import write_atomic
from ..formatting import shown
from ..grids import Grid, PoseList
from ..problem import DesignProblem

__all__ = ["Checkpoint", "CheckpointError", "canonical_runs", "check_run", "problem_fingerprint"]

FORMAT = "isoscale-checkpoint"
#: The most characters of a checkpoint's value an error echoes (messages stay short).
_ECHOED = 60
#: 2: the checksum, and a block's ``best`` is its own best design (or null), not the incumbent's.
VERSION = 2


class CheckpointError(InputError):
    """A checkpoint file that cannot be used for this run."""


def problem_fingerprint(problem: DesignProblem, options: dict[str, Any]) -> str:
    """A SHA-256 of everything that decides a run's answer and its blocks.

    The model by its class, its coordinates and its compiled kernel's encoded options (or, for a
    model without a kernel, its pickled state), the design space, workspace, scalings, fixed
    values, constraints, the objective and requirements, the ``options`` given and the isoscale version.
    """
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
        _workspace_identity(problem.workspace),
        np.asarray(problem.task_scaling).tobytes(),
        problem.parameter_axis.tobytes(),
        problem.parameter_value.tobytes(),
        problem.actuator_axis.tobytes(),
        problem.actuator_value.tobytes(),
        sorted(problem.fixed.items()),
        [getattr(c, "text", repr(c)) for c in problem.constraints],
        sorted(options.items()),
        problem.objective.name,
        [r.text for r in problem.requirements],
    )
    return hashlib.sha256(pickle.dumps(parts, protocol=4)).hexdigest()


def _workspace_identity(workspace: Grid | PoseList) -> Any:
    """A grid by its axes; a pose list by its coordinates and the bytes of every pose (its content,
    whatever file it was read from)."""
    if isinstance(workspace, PoseList):
        return ("poses", workspace.names, workspace.content_bytes())
    return [(axis.name, np.asarray(axis.values).tobytes()) for axis in workspace.axes]


def canonical_runs(runs: dict[str, Any]) -> str:
    """``runs`` as canonical JSON (sorted keys, no spaces, no NaN): the text the checksum covers."""
    return json.dumps(runs, sort_keys=True, separators=(",", ":"), allow_nan=False)


def _refuse_constant(token: str) -> float:
    # json.loads takes NaN, Infinity and -Infinity by default; no checkpoint has them.
    raise ValueError(f"{token} is not a number a checkpoint may hold")


def _finite(token: str) -> float:
    value = float(token)
    if not math.isfinite(value):  # 1e400 reads as inf
        _refuse_constant(token)
    return value


class _Fields:
    """Checks of one checkpoint's fields, each error naming the file and the key."""

    def __init__(self, where: str) -> None:
        self.where = where

    def fail(self, key: str, wanted: str, value: Any) -> CheckpointError:
        return CheckpointError(f"{self.where}: {key} must be {wanted}, got {shown(value, limit=_ECHOED)}")

    def table(self, value: Any, key: str) -> dict[str, Any]:
        if not isinstance(value, dict):
            raise self.fail(key, "a table", value)
        return value

    def whole(self, value: Any, key: str, stop: int | None = None) -> int:
        """A whole number ``>= 0`` (and ``< stop``); booleans and floats are refused."""
        if (
            isinstance(value, bool)
            or not isinstance(value, int)
            or value < 0
            or (stop is not None and value >= stop)
        ):
            wanted = "a whole number >= 0" if stop is None else f"a whole number from 0 to {stop - 1:,}"
            raise self.fail(key, wanted, value)
        return value

    def best(self, value: Any, key: str, designs: int | None) -> None:
        """A ``[gii, index]`` pair: a GII from 0 to 1 and a design's flat index."""
        if not isinstance(value, list) or len(value) != 2:
            raise self.fail(key, "a pair [gii, design index]", value)
        gii = value[0]
        if isinstance(gii, bool) or not isinstance(gii, int | float) or not 0 <= gii <= 1:
            raise self.fail(f"{key}.0", "a GII from 0 to 1", gii)
        self.whole(value[1], f"{key}.1", designs)

    def keys(self, value: dict[str, Any], key: str, required: tuple[str, ...]) -> None:
        missing = [name for name in required if name not in value]
        if missing:
            raise CheckpointError(f"{self.where}: {key} has no {missing[0]!r}")


def check_run(
    record: Any,
    where: str,
    name: str,
    designs: int | None = None,
    poses: int | None = None,
    blocks: int | None = None,
) -> None:
    """Check the types (and, given the grid's sizes, the ranges) of run ``name``'s record.

    Parameters
    ----------
    record : object
        ``{"start": null or {...}, "blocks": {"<block>": {...}}}`` as read.
    where : str
        The file, as errors name it (``"checkpoint 'ck.json'"``).
    designs, poses, blocks : int, optional
        Designs, workspace poses and blocks of the run: indices must lie below them.

    Raises
    ------
    CheckpointError
        Naming the file and the key, e.g. ``runs.optimize.blocks.3.evaluations``.
    """
    fields = _Fields(where)
    key = f"runs.{name}"
    record = fields.table(record, key)
    fields.keys(record, key, ("start", "blocks"))
    start = record["start"]
    if start is not None:
        start = fields.table(start, f"{key}.start")
        fields.keys(start, f"{key}.start", ("best", "probes", "evaluations", "candidates"))
        fields.best(start["best"], f"{key}.start.best", designs)
        if not isinstance(start["probes"], list):
            raise fields.fail(f"{key}.start.probes", "a list of pose indices", start["probes"])
        for k, pose in enumerate(start["probes"]):
            fields.whole(pose, f"{key}.start.probes.{k}", poses)
        for count in ("evaluations", "candidates"):
            fields.whole(start[count], f"{key}.start.{count}")
    finished = fields.table(record["blocks"], f"{key}.blocks")
    if finished and start is None:
        raise CheckpointError(f"{where}: {key} has finished blocks but no start (the pre-pass)")
    for number, block in finished.items():
        entry = f"{key}.blocks.{number}"
        if not (number.isascii() and number.isdigit() and len(number) < 30 and str(int(number)) == number):
            raise fields.fail(f"{key}.blocks", "keyed by block numbers (0, 1, ...)", number)
        if blocks is not None and int(number) >= blocks:
            raise CheckpointError(
                f"{where}: {entry} is beyond the grid, whose blocks are 0 to {blocks - 1:,}"
            )
        block = fields.table(block, entry)
        fields.keys(block, entry, ("block", "best", "evaluations", "candidates", "iterations", "survivors"))
        if block["block"] != int(number) or isinstance(block["block"], bool):
            raise fields.fail(f"{entry}.block", f"its key, {number}", block["block"])
        if block["best"] is not None:
            fields.best(block["best"], f"{entry}.best", designs)
        for count in ("evaluations", "candidates", "iterations"):
            fields.whole(block[count], f"{entry}.{count}")
        # (The designs left after the first pass; the other counts may count a design twice.)
        fields.whole(block["survivors"], f"{entry}.survivors", None if designs is None else designs + 1)
        if "interval_evaluations" in block:  # cell culling's blocks
            fields.whole(block["interval_evaluations"], f"{entry}.interval_evaluations")


class Checkpoint:
    """The checkpoint file of one run (or sweep).

    Parameters
    ----------
    path : str or Path
    fingerprint : str
        What the run is (:func:`problem_fingerprint`, or one of a sweep's steps combined).
    interval : float
        Seconds between writes while blocks finish (each write replaces the whole file).
    method : str
        The optimiser whose blocks the file holds (``"culling"``, ``"cells"``; a sweep's steps'
        joined by commas), written in the file and checked when it is read.

    Attributes
    ----------
    refused : bool
        Set when the file was found wrong (:meth:`refuse`): it is then never written.
    """

    def __init__(
        self, path: str | Path, fingerprint: str, interval: float = 2.0, method: str = "culling"
    ) -> None:
        self.path = Path(path)
        self.fingerprint = fingerprint
        self.method = method
        self.interval = float(interval)
        self._last = 0.0
        self._written: str | None = None  # the runs as last read or written: unchanged, not rewritten
        self.refused = False
        self.runs: dict[str, dict[str, Any]] = {}
        if self.path.exists():
            self.runs = self._read()
            self._written = canonical_runs(self.runs)

    @property
    def where(self) -> str:
        """The file as errors name it."""
        return f"checkpoint {str(self.path)!r}"

    def _read(self) -> dict[str, dict[str, Any]]:
        where = self.where
        if not self.path.is_file():  # a FIFO would block the read, a device never end
            raise CheckpointError(f"{where} is not a regular file")
        try:
            data = json.loads(
                self.path.read_text(encoding="utf-8"), parse_constant=_refuse_constant, parse_float=_finite
            )
        except (OSError, UnicodeDecodeError, ValueError, RecursionError) as error:
            raise CheckpointError(f"{where} cannot be read ({error}); remove it to start afresh") from None
        if not isinstance(data, dict) or data.get("format") != FORMAT:
            raise CheckpointError(f'{where} is not an isoscale checkpoint (no "format": {FORMAT!r})')
        if type(data.get("version")) is not int or data["version"] != VERSION:  # (2.0 is not 2)
            raise CheckpointError(
                f"{where} has version {shown(data.get('version'), limit=_ECHOED)}; this isoscale reads and writes "
                f"version {VERSION} only (version 2 added the checksum and the blocks' own designs, "
                f"which an older file cannot be checked against): remove it to start afresh"
            )
        method = data.get("method", "culling")
        if method != self.method:
            raise CheckpointError(
                f"{where} holds the blocks of method {shown(method, limit=_ECHOED)}, not of this run's method "
                f"{self.method!r} (their blocks differ); nothing was used. Run with method {shown(method, limit=_ECHOED)} "
                f"to resume it, or use another checkpoint file"
            )
        if data.get("fingerprint") != self.fingerprint:
            raise CheckpointError(
                f"{where} belongs to another run (its fingerprint {str(data.get('fingerprint'))[:12]}... is not "
                f"this run's {self.fingerprint[:12]}...: a different study, design space, workspace, option or "
                f"isoscale version); nothing was mixed in. Use another checkpoint file, or remove this one"
            )
        runs = _Fields(where).table(data.get("runs"), "runs")
        checksum = hashlib.sha256(canonical_runs(runs).encode("utf-8")).hexdigest()
        if data.get("checksum") != checksum:
            raise CheckpointError(
                f"{where} was corrupted or edited: its checksum {str(data.get('checksum'))[:12]!r}... is not "
                f"that of its runs ({checksum[:12]}...); nothing was used. Remove it to start afresh"
            )
        for name, record in runs.items():
            check_run(record, where, name)
        return runs

    def run(self, name: str) -> dict[str, Any]:
        """The record of run ``name`` (``"start"``: the pre-pass; ``"blocks"``: finished blocks)."""
        return self.runs.setdefault(name, {"start": None, "blocks": {}})

    def refuse(self, error: CheckpointError) -> CheckpointError:
        """Mark the file refused (never written again) and return ``error`` to raise."""
        self.refused = True
        return error

    def save(self, force: bool = False) -> None:
        """Write the file now (``force``) or if ``interval`` seconds passed since the last write.

        Nothing is written if the file was refused or its runs are as last read or written.
        """
        now = time.monotonic()
        if self.refused or (not force and now - self._last < self.interval):
            return
        try:
            runs = canonical_runs(self.runs)
        except ValueError as error:  # NaN or Infinity: a bug, never written
            raise RuntimeError(f"{self.where} not written: {error}") from None
        if runs == self._written:
            return
        checksum = hashlib.sha256(runs.encode("utf-8")).hexdigest()
        head = json.dumps(
            {
                "format": FORMAT,
                "version": VERSION,
                "method": self.method,
                "fingerprint": self.fingerprint,
                "checksum": checksum,
            }
        )
        write_atomic(self.path, f'{head[:-1]}, "runs": {runs}}}'.encode())
        self._written, self._last = runs, now
