"""Poses as designers get them: a list in the study, a CSV file or a NumPy ``.npy`` file.

``[workspace] poses = ...`` gives the workspace as a list of poses (a trajectory, a point cloud)
instead of axes. Every reader returns the poses as plain numbers in the study's units (degrees
for angles), one row per pose, in the model's pose order; bad input is refused naming the file,
the line and the column, never echoing the whole table.
"""

from __future__ import annotations

import io
import math
import re
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..files import read_limited
from ..formatting import shown
from ..models.base import Coordinate
from .units import StudyUnits, convert_quantity

__all__ = ["POSE_FILE_LIMIT", "read_poses"]

#: The largest pose file read: 512 MiB, room for 10^7 poses of six coordinates.
POSE_FILE_LIMIT = 512 * 2**20

# A CSV header cell: a coordinate's name, optionally its unit in brackets ("x [mm]").
_HEADER_CELL = re.compile(r"^\s*([^\[\]]*?)\s*(?:\[\s*([^\[\]]*?)\s*\])?\s*$")


def read_poses(
    value: Any,
    coordinates: Sequence[Coordinate],
    units: StudyUnits,
    folder: Path | None = None,
    key: str = "workspace.poses",
) -> NDArray[np.float64]:
    """The poses ``[workspace] poses`` gives.

    Parameters
    ----------
    value : list of list, or str
        Inline rows, one value per pose coordinate in the model's pose order (numbers in the
        study's units, or quantity strings such as ``"5 cm"``); or the name of a file,
        relative to ``folder``: ``.csv`` (a header naming the pose coordinates in any order,
        each optionally with its unit, ``x [mm]``; ``#`` starts a comment) or ``.npy`` (a 2-D
        array, columns in the model's pose order, in the study's units).
    coordinates : sequence of Coordinate
        The model's pose coordinates.
    units : StudyUnits
        The study's units, for quantities and header units.
    folder : Path or None
        Where a relative file name is found (the study file's folder).
    key : str
        Where ``value`` stands in the study, for messages.

    Returns
    -------
    ndarray, shape (k, n_pose)
        The poses, in the study's units (degrees for angles), in the given order.

    Raises
    ------
    ValueError
        Naming ``key`` or the file, and the row (a CSV's line) and column of the first bad
        value: a missing or unknown column, text where a number belongs, a NaN or an
        infinity, an empty table, a file that is not text.
    """
    if isinstance(value, str):
        path = Path(value) if folder is None else Path(folder) / value
        suffix = path.suffix.lower()
        if suffix == ".csv":
            return _read_csv(path, coordinates, units)
        if suffix == ".npy":
            return _read_npy(path, coordinates)
        raise ValueError(f"{key}: {shown(value)} must name a .csv or .npy file (or be a list of poses)")
    if isinstance(value, list):
        return _read_rows(value, coordinates, units, key)
    raise ValueError(f"{key} must be a list of poses or the name of a .csv or .npy file, got {shown(value)}")


def _read_rows(
    rows: list[Any], coordinates: Sequence[Coordinate], units: StudyUnits, key: str
) -> NDArray[np.float64]:
    names = [c.name for c in coordinates]
    if not rows:
        raise ValueError(f"{key} is empty: give at least one pose [{', '.join(names)}]")
    poses = np.empty((len(rows), len(coordinates)))
    for i, row in enumerate(rows):
        if not isinstance(row, list) or len(row) != len(coordinates):
            raise ValueError(f"{key}[{i}] must be a pose [{', '.join(names)}], got {shown(row)}")
        for j, (entry, coordinate) in enumerate(zip(row, coordinates, strict=True)):
            try:
                poses[i, j] = units.convert(entry, coordinate.kind)
            except ValueError as error:
                raise ValueError(f"{key}[{i}][{j}] ({coordinate.name}): {error}") from None
    return poses


def _read_npy(path: Path, coordinates: Sequence[Coordinate]) -> NDArray[np.float64]:
    data = read_limited(path, "pose file", POSE_FILE_LIMIT)
    try:
        array = np.load(io.BytesIO(data), allow_pickle=False)
    except (ValueError, OSError, EOFError) as error:
        raise ValueError(f"pose file {path}: not a NumPy .npy array ({error})") from None
    n = len(coordinates)
    names = ", ".join(c.name for c in coordinates)
    if array.ndim != 2 or array.shape[1] != n or array.shape[0] == 0:
        raise ValueError(
            f"pose file {path}: must hold an array of shape (k, {n}) with k >= 1, columns {names}; "
            f"got shape {array.shape}"
        )
    if not (np.issubdtype(array.dtype, np.floating) or np.issubdtype(array.dtype, np.integer)):
        raise ValueError(f"pose file {path}: must hold numbers, got dtype {array.dtype}")
    poses = array.astype(np.float64)
    bad = np.argwhere(~np.isfinite(poses))
    if len(bad):
        i, j = bad[0]
        raise ValueError(
            f"pose file {path}: row {i} column {j} ({coordinates[j].name}) is {poses[i, j]}, not a finite number"
        )
    return poses


def _read_csv(path: Path, coordinates: Sequence[Coordinate], units: StudyUnits) -> NDArray[np.float64]:
    data = read_limited(path, "pose file", POSE_FILE_LIMIT)
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        raise ValueError(f"pose file {path}: not UTF-8 text (byte {error.start} cannot be read)") from None
    lines = text.splitlines()
    header_line = next((k for k, line in enumerate(lines) if _content(line)), None)
    if header_line is None:
        raise ValueError(
            f"pose file {path} is empty: it needs a header naming {', '.join(c.name for c in coordinates)}"
        )
    columns, scales = _header(lines[header_line], header_line + 1, path, coordinates, units)
    first = header_line + 1
    body = "\n".join(lines[first:])
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # (an empty table: said below)
            values = np.loadtxt(io.StringIO(body), delimiter=",", comments="#", ndmin=2, dtype=np.float64)
    except ValueError as error:
        # NumPy's fast reader does not say which line of the file; the slow reading does.
        _first_problem(lines, first, path, columns)
        raise ValueError(f"pose file {path}: {error}") from None
    if len(values) == 0:
        raise ValueError(f"pose file {path}: no poses after the header (line {header_line + 1})")
    if values.shape[1] != len(columns) or not np.isfinite(values).all():
        _first_problem(lines, first, path, columns)
    order = [columns.index(c.name) for c in coordinates]
    return values[:, order] * np.array([scales[k] for k in order])


def _content(line: str) -> str:
    """A line without its comment and blanks."""
    return line.split("#", 1)[0].strip()


def _header(
    line: str, number: int, path: Path, coordinates: Sequence[Coordinate], units: StudyUnits
) -> tuple[list[str], list[float]]:
    """The header's column names, and the factor that takes each column to the study's units."""
    kinds = {c.name: c.kind for c in coordinates}
    columns, scales = [], []
    for position, cell in enumerate(_content(line).split(","), start=1):
        match = _HEADER_CELL.match(cell)
        name, unit = (match.group(1), match.group(2)) if match else (cell.strip(), None)
        where = f"pose file {path}, line {number}, column {position}"
        if name not in kinds:
            raise ValueError(
                f"{where}: {shown(name)} is not a pose coordinate (the header names the poses' "
                f"coordinates: {', '.join(kinds)}, each optionally with its unit, as 'x [mm]')"
            )
        if name in columns:
            raise ValueError(f"{where}: {name!r} is named twice")
        columns.append(name)
        target = units.unit_of(kinds[name])
        if unit:
            try:
                scales.append(convert_quantity(1.0, unit, target))
            except ValueError as error:
                raise ValueError(f"{where}: unit {shown(unit)} of {name!r}: {error}") from None
        else:
            scales.append(1.0)
    missing = [c.name for c in coordinates if c.name not in columns]
    if missing:
        raise ValueError(f"pose file {path}, line {number}: the header has no column {', '.join(missing)}")
    return columns, scales


def _first_problem(lines: list[str], first: int, path: Path, columns: list[str]) -> None:
    """Raise the error of the first bad line from ``first`` on (1-based lines in messages)."""
    for k in range(first, len(lines)):
        content = _content(lines[k])
        if not content:
            continue
        cells = content.split(",")
        where = f"pose file {path}, line {k + 1}"
        if len(cells) != len(columns):
            raise ValueError(f"{where}: {len(cells)} values, but the header names {len(columns)} columns")
        for cell, name in zip(cells, columns, strict=True):
            try:
                number = float(cell)
            except ValueError:
                raise ValueError(f"{where}, column {name!r}: {shown(cell.strip())} is not a number") from None
            if not math.isfinite(number):
                raise ValueError(f"{where}, column {name!r}: {cell.strip()} is not a finite number")
