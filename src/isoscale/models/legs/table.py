"""Leg tables of the ``legs`` model: what a study's ``legs = [{...}, ...]`` says, checked.

Each leg is one actuated joint that moves a point ``E_i`` (a crank ``"R"``, a slider ``"P"``, or
nothing: a ``"rod"`` whose length is the actuator) and a rod from ``E_i`` to the platform point.
Every scalar of a leg is an :class:`Entry`: a number, or an affine function of one design
parameter (``"rod"``, ``"-rb"``, ``"spread / 2 - 60"``), parsed as constraints are (never run).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ...constraints import Expression
from ...formatting import shown
from ..base import NO_LIMIT
from ..ups_legs import _is_name

__all__ = ["ACTUATORS", "Entry", "LegTable", "Point", "read_legs"]

#: The actuator kinds: a crank turning about an axis, a slider along a direction, a rod whose
#: length is driven.
ACTUATORS = ("R", "P", "rod")
#: The keys each actuator kind reads, beyond base, platform, actuator.
KIND_KEYS: Mapping[str, tuple[str, ...]] = {
    "R": ("axis", "crank", "zero", "rod", "branch"),
    "P": ("direction", "rod", "stroke", "branch"),
    "rod": ("rod_min", "rod_max"),
}
#: The branches of each kind, the default first, and their codes in the kernel: a crank's elbow
#: farther out or nearer in (+-1), or the sign of ``s_i . dE_i/dq_i`` (+-2: a working mode, which
#: only a singularity changes); a slider's larger or smaller coordinate (+-1).
BRANCHES: Mapping[str, Mapping[str, int]] = {
    "R": {"out": 1, "in": -1, "+": 2, "-": -2},
    "P": {"+": 1, "-": -1},
    "rod": {},
}


@dataclass(frozen=True)
class Entry:
    """A scalar of a leg: ``offset + factor * design[column]`` (``column`` -1: the number ``offset``).

    ``name`` is the design parameter it reads (None for a number), ``text`` what the user wrote.
    """

    offset: float
    factor: float = 0.0
    name: str | None = None
    text: str = ""

    @property
    def is_number(self) -> bool:
        return self.name is None

    def value(self, design: NDArray[np.float64], names: Sequence[str]) -> NDArray[np.float64]:
        """The entry at each design, shape (...) of ``design`` (..., n_design)."""
        if self.name is None:
            return np.full(design.shape[:-1], self.offset)
        return self.offset + self.factor * design[..., names.index(self.name)]

    def encoded(self, names: Sequence[str]) -> tuple[float, float, float]:
        """(column, factor, offset) as the kernel reads it."""
        return (-1.0 if self.name is None else float(names.index(self.name)), self.factor, self.offset)


@dataclass(frozen=True)
class Point:
    """A leg's point: ``[x, y, z]`` or, if ``polar``, ``{radius, angle (deg), z}``."""

    entries: tuple[Entry, Entry, Entry]
    polar: bool = False

    def value(self, design: NDArray[np.float64], names: Sequence[str]) -> NDArray[np.float64]:
        """The point at each design, shape (..., 3)."""
        a, b, z = (e.value(design, names) for e in self.entries)
        if self.polar:
            angle = np.deg2rad(b)
            a, b = a * np.cos(angle), a * np.sin(angle)
        return np.stack([a, b, z], axis=-1)


@dataclass(frozen=True)
class LegTable:
    """One leg as given (before the copies of ``symmetry``).

    Attributes
    ----------
    actuator : {"R", "P", "rod"}
    base, platform : Point
        ``b_i`` in the base frame, ``p_i`` in the platform frame.
    vector : ndarray, shape (3,)
        The crank's unit axis or the slider's unit direction (zeros for a rod).
    zero : ndarray, shape (3,) or None
        A crank's direction of angle 0, unit and normal to the axis (None: radially outward).
    crank, rod, lower, upper : Entry
        The crank length (0 for other kinds), the rod length (for a rod actuator: unused), the
        limits of the actuator coordinate (the stroke, or rod_min and rod_max).
    branch : int
        The branch's code (:data:`BRANCHES`).
    """

    actuator: str
    base: Point
    platform: Point
    vector: NDArray[np.float64]
    zero: NDArray[np.float64] | None
    crank: Entry
    rod: Entry
    lower: Entry
    upper: Entry
    branch: int

    def entries(self) -> list[tuple[str, Entry]]:
        """Every entry with its key (``"base[0]"``, ``"crank"``), in the order of the table."""
        limits = ("stroke[0]", "stroke[1]") if self.actuator == "P" else ("rod_min", "rod_max")
        return [
            *((f"base[{j}]", e) for j, e in enumerate(self.base.entries)),
            *((f"platform[{j}]", e) for j, e in enumerate(self.platform.entries)),
            ("crank", self.crank),
            ("rod", self.rod),
            (limits[0], self.lower),
            (limits[1], self.upper),
        ]


def read_entry(value: Any, where: str) -> Entry:
    """An :class:`Entry` from a number or a text affine in one design parameter.

    Raises
    ------
    ValueError
        Naming ``where``: not a finite number, not affine in one parameter.
    """
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        if not math.isfinite(value):
            raise ValueError(f"{where} must be a finite number, got {value!r}")
        return Entry(float(value), text=repr(value))
    if not isinstance(value, str):
        raise ValueError(f"{where} must be a number or a design parameter name, got {shown(value)}")
    text = value.strip()
    if _is_name(text):
        negative = text.startswith("-")
        return Entry(0.0, -1.0 if negative else 1.0, text.removeprefix("-"), text)
    try:
        expression = Expression(text, what=where)
    except ValueError as error:
        raise ValueError(
            f"{where} must be a number, a quantity or an affine function of one design parameter "
            f"('rb', '-rb', 'spread / 2 - 60'); {error}"
        ) from None
    if len(expression.names) != 1:
        raise ValueError(
            f"{where}: {shown(text)} must name one design parameter, it names {sorted(expression.names)}"
        )
    (name,) = expression.names
    # Affine: its values at 0, 1 and at two more points agree with offset + factor x.
    at = np.array([0.0, 1.0, 2.0, -3.5])
    with np.errstate(all="ignore"):
        values = expression({name: at})
    offset, factor = float(values[0]), float(values[1] - values[0])
    expected = offset + factor * at
    if not np.all(np.isfinite(values)) or not np.allclose(values, expected, rtol=1e-12, atol=1e-12):
        raise ValueError(
            f"{where}: {shown(text)} must be affine in {name!r} (such as '2 * {name} - 60'); "
            "use another design parameter for anything else"
        )
    return Entry(offset, factor, name, text)


def _vector(value: Any, where: str, planar: bool) -> NDArray[np.float64]:
    size = 2 if planar else 3
    if (
        not isinstance(value, Sequence)
        or isinstance(value, str)
        or len(value) != size
        or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)
    ):
        raise ValueError(f"{where} must be {size} numbers, got {shown(value)}")
    vector = np.array([*value, 0.0][:3], dtype=float)
    norm = float(np.linalg.norm(vector))
    if not math.isfinite(norm) or norm == 0.0:
        raise ValueError(f"{where} must be a non-zero vector of finite numbers, got {shown(value)}")
    return vector / norm


def _point(value: Any, where: str, planar: bool) -> Point:
    size = 2 if planar else 3
    if isinstance(value, Mapping):
        keys = ("radius", "angle") if planar else ("radius", "angle", "z")
        for key in value:
            if key not in keys:
                raise ValueError(f"{where}: unknown key {shown(key)}; a polar point has {list(keys)}")
        for key in keys[:2]:
            if key not in value:
                raise ValueError(f"{where} needs {key!r} (a polar point has {list(keys)})")
        entries = [read_entry(value.get(key, 0.0), f"{where}.{key}") for key in ("radius", "angle", "z")]
        return Point((entries[0], entries[1], entries[2]), polar=True)
    if not isinstance(value, Sequence) or isinstance(value, str) or len(value) != size:
        shape = "[x, y]" if planar else "[x, y, z]"
        raise ValueError(f"{where} must be a point {shape} or a table {{radius, angle}}, got {shown(value)}")
    entries = [read_entry(v, f"{where}[{j}]") for j, v in enumerate(value)] + [Entry(0.0)] * (3 - size)
    return Point((entries[0], entries[1], entries[2]))


def _length(leg: Mapping[str, Any], key: str, where: str, default: float | None, positive: bool) -> Entry:
    if key not in leg:
        if default is None:
            raise ValueError(f"{where} needs {key!r}")
        return Entry(default)
    entry = read_entry(leg[key], f"{where}.{key}")
    if positive and entry.is_number and not entry.offset > 0:
        raise ValueError(f"{where}.{key} must be a length > 0, got {entry.offset:g}")
    return entry


def read_leg(leg: Any, where: str, planar: bool) -> LegTable:
    """One leg table, checked (see the model's contract)."""
    if not isinstance(leg, Mapping):
        raise ValueError(f"{where} must be a table {{base, platform, actuator, ...}}, got {shown(leg)}")
    actuator = leg.get("actuator")
    if actuator not in ACTUATORS:
        raise ValueError(f"{where}.actuator must be one of {list(ACTUATORS)}, got {shown(actuator)}")
    allowed = ("base", "platform", "actuator", *KIND_KEYS[actuator])
    for key in leg:
        if key not in allowed:
            raise ValueError(
                f"{where}: key {shown(key)} is not one of a {actuator!r} leg's keys {list(allowed)}"
            )
    if planar and "axis" in leg:
        raise ValueError(f"{where}.axis: a planar task's cranks turn about z; leave 'axis' out")
    for key in ("base", "platform"):
        if key not in leg:
            raise ValueError(f"{where} needs {key!r}")
    base = _point(leg["base"], f"{where}.base", planar)
    platform = _point(leg["platform"], f"{where}.platform", planar)
    vector, zero = np.zeros(3), None
    crank = Entry(0.0)
    lower, upper = Entry(0.0), Entry(NO_LIMIT)
    if actuator == "R":
        vector = np.array([0.0, 0.0, 1.0]) if planar else _vector(leg.get("axis"), f"{where}.axis", False)
        crank = _length(leg, "crank", where, None, positive=True)
        if "zero" in leg:
            zero = _vector(leg["zero"], f"{where}.zero", planar)
            zero = zero - (zero @ vector) * vector
            if np.linalg.norm(zero) < 1e-9:
                raise ValueError(f"{where}.zero must not be parallel to the axis, got {shown(leg['zero'])}")
            zero /= np.linalg.norm(zero)
    elif actuator == "P":
        vector = _vector(leg.get("direction"), f"{where}.direction", planar)
        lower, upper = Entry(-NO_LIMIT), Entry(NO_LIMIT)
        if "stroke" in leg:
            stroke = leg["stroke"]
            if not isinstance(stroke, Sequence) or isinstance(stroke, str) or len(stroke) != 2:
                raise ValueError(f"{where}.stroke must be [min, max], got {shown(stroke)}")
            lower, upper = (read_entry(v, f"{where}.stroke[{j}]") for j, v in enumerate(stroke))
            if lower.is_number and upper.is_number and lower.offset > upper.offset:
                raise ValueError(f"{where}.stroke must be [min, max] with min <= max, got {shown(stroke)}")
    else:
        lower = _length(leg, "rod_min", where, 0.0, positive=False)
        upper = _length(leg, "rod_max", where, NO_LIMIT, positive=False)
        for key, entry in (("rod_min", lower), ("rod_max", upper)):
            if entry.is_number and entry.offset < 0:
                raise ValueError(f"{where}.{key} must be a length >= 0, got {entry.offset:g}")
    rod = _length(leg, "rod", where, None, positive=True) if actuator != "rod" else Entry(0.0)
    branches = BRANCHES[actuator]
    branch = leg.get("branch", next(iter(branches), None))
    if branches and branch not in branches:
        raise ValueError(
            f"{where}.branch of a {actuator!r} leg must be one of {list(branches)}, got {shown(branch)}"
        )
    return LegTable(actuator, base, platform, vector, zero, crank, rod, lower, upper, branches.get(branch, 0))


def read_legs(legs: Any, symmetry: Any, planar: bool, key: str = "legs") -> tuple[list[LegTable], int]:
    """The given legs and the symmetry, checked: ``(tables, N)``.

    Raises
    ------
    ValueError
        Naming the leg (``legs[1].crank``) and the key.
    """
    if not isinstance(legs, Sequence) or isinstance(legs, (str, Mapping)) or not legs:
        raise ValueError(f"{key} must be a non-empty list of leg tables, got {shown(legs)}")
    if isinstance(symmetry, bool) or not isinstance(symmetry, int) or symmetry < 1:
        raise ValueError(
            f"symmetry must be a whole number N >= 1 (the legs copied N - 1 times, turned by 360/N deg "
            f"about z), got {shown(symmetry)}"
        )
    return [read_leg(leg, f"{key}[{i}]", planar) for i, leg in enumerate(legs)], symmetry
