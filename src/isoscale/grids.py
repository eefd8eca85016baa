"""Named grid axes and their Cartesian products.

Design spaces and workspaces are both grids: a product of named axes. A design
space can hold 10^7 to 10^9 points, so a :class:`Grid` is never materialised
unless asked: any point is addressed by its flat index (C order, the last axis
varying fastest) and converted to coordinates on demand.

A workspace may instead be a :class:`PoseList`: poses given one by one (a
task's cycle read from a file), in any order, duplicates allowed.

Angles are given in degrees, as everywhere at the user-facing surface.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .formatting import shown
from .numerics.validation import check_finite

__all__ = ["Axis", "Grid", "PoseList"]

# A min/max/step axis includes max when max lies within this fraction of a step
# of the last grid point, so that 0.25-cm steps up to 10 cm give 40 points.
_ON_GRID = 1e-9


@dataclass(frozen=True)
class Axis:
    """One named grid axis with strictly increasing values.

    Build axes with :meth:`from_step`, :meth:`from_num` or :meth:`from_values`.

    Attributes
    ----------
    name : str
    values : ndarray, shape (k,)
    spacing : {"linear", "log", "explicit"}
    """

    name: str
    values: NDArray[np.float64] = field(repr=False)
    spacing: str = "explicit"

    @classmethod
    def from_step(cls, name: str, min: float, max: float, step: float) -> Axis:
        """Values ``min, min + step, ...`` up to ``max``, inclusive when on the grid.

        ``max`` is included when it lies within 1e-9 of a step of a grid point;
        values are computed as ``min + i * step``, not by accumulation.
        """
        low, high = _bounds(name, min, max)
        try:
            step = float(step)
        except (TypeError, ValueError):
            raise ValueError(f"axis {name!r}: step must be a number, got {step!r}") from None
        if not math.isfinite(step) or step <= 0:
            raise ValueError(f"axis {name!r}: step must be positive and finite, got {step!r}")
        _check_order(name, low, high)
        count = math.floor((high - low) / step + _ON_GRID) + 1
        _check_count(name, count, f"from {low:g} to {high:g} in steps of {step:g}")
        _check_resolution(name, step, low, high)
        values = low + step * np.arange(count, dtype=np.float64)
        if abs(values[-1] - high) <= _ON_GRID * step:
            values[-1] = high
        return cls(name, _as_written(values, _scale(low, high, step)), "linear")

    @classmethod
    def from_num(cls, name: str, min: float, max: float, num: int, spacing: str = "linear") -> Axis:
        """``num`` values from ``min`` to ``max`` inclusive.

        ``spacing="linear"`` is :func:`numpy.linspace`, ``"log"`` is
        :func:`numpy.geomspace` (``min`` must then be positive).
        """
        low, high = _bounds(name, min, max)
        whole = isinstance(num, (int, np.integer)) or (
            isinstance(num, (float, np.floating)) and float(num).is_integer()  # no float(): ints may be huge
        )
        if isinstance(num, bool) or not whole or num < 1:
            raise ValueError(f"axis {name!r}: num must be a positive integer, got {num!r}")
        num = int(num)
        _check_count(name, num, "(num)")
        _check_order(name, low, high)
        if num > 1 and low == high:
            raise ValueError(f"axis {name!r}: num = {num} points need min < max, got min = max = {low!r}")
        if spacing == "linear":
            if num > 1:
                _check_resolution(name, (high - low) / (num - 1), low, high)
            values = _as_written(np.linspace(low, high, num), _scale(low, high))
        elif spacing == "log":
            if low <= 0:
                raise ValueError(f"axis {name!r}: log spacing needs min > 0, got min = {low!r}")
            values = np.geomspace(low, high, num)
        else:
            raise ValueError(f"axis {name!r}: spacing must be 'linear' or 'log', got {spacing!r}")
        return cls(name, values, spacing)

    @classmethod
    def from_values(cls, name: str, values: ArrayLike) -> Axis:
        """An axis with explicit values, which must be strictly increasing."""
        array = check_finite(values, f"axis {name!r} values").ravel()
        if array.size == 0:
            raise ValueError(f"axis {name!r}: values must not be empty")
        if np.any(np.diff(array) <= 0):
            raise ValueError(f"axis {name!r}: values must be strictly increasing, got {array.tolist()}")
        return cls(name, array, "explicit")

    @classmethod
    def single(cls, name: str, value: float) -> Axis:
        """A one-point axis: a parameter held at ``value``."""
        return cls.from_values(name, [value])

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"axis name must be a non-empty string, got {self.name!r}")
        self.values.setflags(write=False)

    def __len__(self) -> int:
        return self.values.size

    @property
    def step(self) -> float | None:
        """The spacing of a linear axis with more than one point, else None."""
        if self.spacing != "linear" or len(self) < 2:
            return None
        return float(self.values[1] - self.values[0])


_MIN_RELATIVE_STEP = 1e-9
#: The most values one axis may have: its values are held in memory (8 MB at this size), and
#: a study's axes are all built before their product is checked.
MAX_AXIS_VALUES = 1_000_000


def _check_count(name: str, count: int, how: str) -> None:
    if count > MAX_AXIS_VALUES:
        raise ValueError(f"axis {name!r}: {count:,} values {how}; an axis has at most {MAX_AXIS_VALUES:,}")


def _scale(*numbers: float) -> float:
    # (not max(): Axis's constructors name their arguments min and max)
    return float(np.max(np.abs(numbers)))


def _check_resolution(name: str, step: float, low: float, high: float) -> None:
    # Steps this fine are lost in rounding: the grid values would not be distinct.
    if step < _MIN_RELATIVE_STEP * _scale(low, high):
        raise ValueError(
            f"axis {name!r}: a step of {step:g} between {low:g} and {high:g} is below "
            f"{_MIN_RELATIVE_STEP:g} of the values: the grid points would not be distinct numbers"
        )


def _as_written(values: NDArray[np.float64], scale: float) -> NDArray[np.float64]:
    """Grid values rounded to 12 significant digits of the axis's scale.

    ``0.1 + 2 * 0.1`` is 0.30000000000000004: rounded, it is the 0.3 a user
    writes, so that values print, compare and serialise as the decimals of
    the study file. The change is below 1e-12 of the scale.
    """
    if not scale > 0:
        return values
    decimals = 12 - math.floor(math.log10(scale))
    if not -290 <= decimals <= 290:  # np.round scales by 10**decimals
        return values
    return np.round(values, decimals)


def _bounds(name: str, low: float, high: float) -> tuple[float, float]:
    try:
        low, high = float(low), float(high)
    except (TypeError, ValueError):
        raise ValueError(f"axis {name!r}: min and max must be numbers, got {low!r}, {high!r}") from None
    if not (math.isfinite(low) and math.isfinite(high)):
        raise ValueError(f"axis {name!r}: min and max must be finite, got {low!r}, {high!r}")
    return low, high


def _check_order(name: str, low: float, high: float) -> None:
    if high < low:
        raise ValueError(f"axis {name!r}: reversed, min = {low!r} > max = {high!r}")
    if not math.isfinite(high - low):
        raise ValueError(f"axis {name!r}: the range {low:g} to {high:g} is too wide for floating point")


class Grid:
    """The Cartesian product of named axes, addressed by flat index.

    Parameters
    ----------
    axes : sequence of Axis
        Distinct names. Flat indices run in C order: the last axis fastest.

    Examples
    --------
    >>> grid = Grid([Axis.from_step("l1", 1, 3, 1), Axis.from_values("l2", [5, 7])])
    >>> grid.shape, grid.size
    ((3, 2), 6)
    >>> grid.points([0, 5])
    array([[1., 5.],
           [3., 7.]])
    """

    def __init__(self, axes: Iterable[Axis]) -> None:
        axes = tuple(axes)
        for axis in axes:
            if not isinstance(axis, Axis):
                raise ValueError(f"axes must be Axis objects, got {axis!r}")
        names = [axis.name for axis in axes]
        duplicates = sorted({name for name in names if names.count(name) > 1})
        if duplicates:
            raise ValueError(f"axes must have distinct names, got {duplicates} more than once")
        self.axes = axes

    @classmethod
    def from_mapping(cls, axes: Mapping[str, ArrayLike | Axis]) -> Grid:
        """A grid from ``{name: Axis or values}``; a scalar is a one-point axis."""
        return cls(
            value if isinstance(value, Axis) else Axis.from_values(name, np.atleast_1d(value))
            for name, value in axes.items()
        )

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(axis.name for axis in self.axes)

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(axis) for axis in self.axes)

    @property
    def size(self) -> int:
        """Number of points (a Python int: may exceed 2**31)."""
        return math.prod(self.shape)

    def __len__(self) -> int:
        return self.size

    def __iter__(self) -> Iterator[Axis]:
        return iter(self.axes)

    def __getitem__(self, name: str) -> Axis:
        for axis in self.axes:
            if axis.name == name:
                return axis
        raise KeyError(name)

    def __repr__(self) -> str:
        inner = ", ".join(f"{axis.name}[{len(axis)}]" for axis in self.axes)
        return f"Grid({inner}; {self.size} points)"

    def unravel(self, indices: ArrayLike) -> NDArray[np.intp]:
        """Per-axis indices of flat ``indices``, shape (..., n_axes)."""
        flat = np.asarray(indices)
        if not np.issubdtype(flat.dtype, np.integer):
            raise ValueError(f"indices must be integers, got dtype {flat.dtype}")
        if flat.size and (flat.min() < 0 or flat.max() >= self.size):
            raise ValueError(f"indices must lie in [0, {self.size}), got {flat.min()}..{flat.max()}")
        if not self.axes:  # a grid of no axis has one point (a design with no free parameter)
            return np.zeros((*flat.shape, 0), dtype=np.intp)
        return np.stack(np.unravel_index(flat, self.shape), axis=-1)

    def points(self, indices: ArrayLike | None = None) -> NDArray[np.float64]:
        """Coordinates of the points at flat ``indices`` (all points if None).

        Returns
        -------
        ndarray, shape (..., n_axes)
            Columns in the order of :attr:`names`.
        """
        if not self.axes:
            shape = (1,) if indices is None else self.unravel(indices).shape[:-1]
            return np.zeros((*shape, 0))
        if indices is None:
            mesh = np.meshgrid(*(axis.values for axis in self.axes), indexing="ij")
            return np.stack([m.ravel() for m in mesh], axis=-1)
        per_axis = self.unravel(indices)
        return np.stack([axis.values[per_axis[..., k]] for k, axis in enumerate(self.axes)], axis=-1)

    def point(self, index: int) -> dict[str, float]:
        """The point at flat ``index`` as ``{name: value}``."""
        return dict(zip(self.names, self.points(np.asarray(index)).tolist(), strict=True))


class PoseList:
    """A workspace of poses listed one by one, not a product of axes.

    Parameters
    ----------
    names : sequence of str
        The pose coordinates, the columns of ``poses`` (a model's pose order).
    poses : array_like, shape (k, n_pose)
        One row per pose (angles in degrees), in any order; a pose may appear
        more than once (:attr:`duplicates` counts the repeats).
    source : str, optional
        Where the poses came from (a file name), for messages and results.

    Notes
    -----
    The GII (eq. 4) is the least sigma_min over the largest sigma_max of the
    poses: a repeated pose changes neither, nor does the order. An index that
    averages over the poses (the mean local isotropy, ``gci`` in
    :mod:`isoscale.numerics.indices`) counts a pose once per listing: a pose
    a cycle visits twice weighs twice. A bad entry is
    reported by row and column (both from 0), never by printing the array.

    Examples
    --------
    >>> poses = PoseList(["x", "y"], [[0.0, 1.0], [2.0, 3.0], [0.0, 1.0]])
    >>> poses.size, poses.duplicates
    (3, 1)
    """

    def __init__(self, names: Iterable[str], poses: ArrayLike, source: str | None = None) -> None:
        names = tuple(names)
        if (
            not names
            or not all(isinstance(name, str) and name for name in names)
            or len(set(names)) != len(names)
        ):
            raise ValueError(f"pose names must be distinct non-empty strings, got {shown(names)}")
        what = "workspace" if source is None else f"workspace ({source})"
        try:
            array = np.array(poses, dtype=np.float64)
        except (TypeError, ValueError):
            raise ValueError(
                f"{what}: poses must be numbers, one row of {len(names)} ({', '.join(names)}) per pose; "
                f"got {type(poses).__name__} that is not a numeric table"
            ) from None
        if array.ndim != 2 or array.shape[1] != len(names):
            raise ValueError(
                f"{what}: poses must have shape (k, {len(names)}), one column per coordinate "
                f"({', '.join(names)}), got shape {array.shape}"
            )
        if array.shape[0] == 0:
            raise ValueError(f"{what}: no pose (at least one row is needed)")
        bad = np.argwhere(~np.isfinite(array))
        if bad.size:
            row, column = (int(k) for k in bad[0])
            raise ValueError(
                f"{what}: pose row {row} (from 0), column {names[column]!r} is {float(array[row, column])!r}: "
                f"every coordinate must be a finite number ({len(bad):,} such entries in all)"
            )
        array.setflags(write=False)
        self._names = names
        self._poses = array
        self.source = source
        self.duplicates = _repeats(array)

    @property
    def names(self) -> tuple[str, ...]:
        return self._names

    @property
    def size(self) -> int:
        """Number of poses (repeats counted)."""
        return int(self._poses.shape[0])

    def __len__(self) -> int:
        return self.size

    def __repr__(self) -> str:
        where = f" from {self.source}" if self.source else ""
        return f"PoseList({', '.join(self._names)}; {self.size} poses{where})"

    def points(self, indices: ArrayLike | None = None) -> NDArray[np.float64]:
        """The poses at ``indices`` (all, in list order, if None), shape (..., n_pose)."""
        if indices is None:
            return self._poses.copy()
        flat = np.asarray(indices)
        if not np.issubdtype(flat.dtype, np.integer):
            raise ValueError(f"indices must be integers, got dtype {flat.dtype}")
        if flat.size and (flat.min() < 0 or flat.max() >= self.size):
            raise ValueError(f"indices must lie in [0, {self.size}), got {flat.min()}..{flat.max()}")
        return self._poses[flat]

    def point(self, index: int) -> dict[str, float]:
        """The pose at ``index`` as ``{name: value}``."""
        return dict(zip(self._names, self.points(np.asarray(index)).tolist(), strict=True))

    def bounds(self) -> dict[str, tuple[float, float]]:
        """The least and greatest value of each coordinate over the poses."""
        return {
            name: (float(self._poses[:, k].min()), float(self._poses[:, k].max()))
            for k, name in enumerate(self._names)
        }

    def reordered(self, names: Sequence[str]) -> PoseList:
        """The same poses with their columns in the order of ``names`` (the same set of names)."""
        if sorted(names) != sorted(self._names):
            raise ValueError(f"pose coordinates must be {list(names)}, got {list(self._names)}")
        order = [self._names.index(name) for name in names]
        return PoseList(names, self._poses[:, order], self.source)

    def content_bytes(self) -> bytes:
        """The poses' bytes (float64, C order): what a checkpoint's fingerprint hashes."""
        return np.ascontiguousarray(self._poses).tobytes()


def _repeats(poses: NDArray[np.float64]) -> int:
    """How many rows of ``poses`` repeat an earlier one (-0.0 equal to 0.0).

    Rows are hashed to one 64-bit number each and sorted (a second for 10^7 rows, where
    ``np.unique(axis=0)`` takes half a minute); rows of equal hash are then compared exactly.
    """
    rows = np.ascontiguousarray(poses + 0.0)  # (+ 0.0 turns -0.0 into 0.0)
    bits = rows.view(np.uint64)
    hashed = np.full(len(rows), 0xCBF29CE484222325, dtype=np.uint64)
    for column in bits.T:  # FNV-1a over 64-bit words (unsigned arithmetic wraps)
        hashed = (hashed ^ column) * np.uint64(0x100000001B3)
    order = np.argsort(hashed, kind="stable")
    ordered = hashed[order]
    first = np.ones(len(rows), dtype=bool)
    first[1:] = ordered[1:] != ordered[:-1]
    if first.all():
        return 0
    # Every row against the first row of its hash group: equal throughout unless two poses collide.
    leaders = order[np.maximum.accumulate(np.where(first, np.arange(len(rows)), 0))]
    if np.array_equal(rows[order], rows[leaders]):
        return int(len(rows) - np.count_nonzero(first))
    return int(len(rows) - np.unique(rows, axis=0).shape[0])  # (a collision of the hash: exact count)
