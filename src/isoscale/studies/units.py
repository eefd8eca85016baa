"""Physical units of study files, with Pint.

A study says in which units its plain numbers are (``units = { length = "cm",
mass = "g" }``; SI where not given; angles are always degrees). A value may
also be a quantity string such as ``"50 N*cm"``: it is parsed with Pint,
checked against the physical kind the model declares for that entry, and
converted into the study's units. Pint is imported only when a study uses
units that no earlier run has read: its answers (a unit is one of length, a
quantity's value in a unit) are kept in the user's cache folder, keyed by the
Pint installation, so that a warm run reads them back instead of importing
Pint (about 1 s here, with the Dask it imports).
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import importlib.util
import json
import math
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ..formatting import shown
from ..numerics.validation import check_name

__all__ = ["BASE_UNITS", "StudyUnits", "convert_quantity", "parse_quantity"]

#: The quantities a study may set the unit of, with their SI defaults.
BASE_UNITS = {"length": "m", "mass": "kg", "time": "s", "force": "N"}

#: Each coordinate kind as a product of base units (exponents).
_KIND_UNITS = {
    "length": {"length": 1},
    "mass": {"mass": 1},
    "force": {"force": 1},
    "torque": {"force": 1, "length": 1},
    "acceleration": {"length": 1, "time": -2},
    "angular_acceleration": {"time": -2},
    "velocity": {"length": 1, "time": -1},
    "angular_velocity": {"time": -1},
    "linear_density": {"mass": 1, "length": -1},
    "dimensionless": {},
}


@functools.cache
def _registry():
    import pint

    # Pint parses its definitions file anew in every process (about 1 s here) unless it keeps
    # the parsed result in its cache folder (the user's cache: 0.2 s); without one, parse.
    try:
        return pint.UnitRegistry(cache_folder=":auto:")
    except OSError:
        return pint.UnitRegistry()


# Each quantity a study writes is one answer: bound the file, whatever the studies read.
_MAX_ANSWERS = 4096
_ANSWERS_BYTES = 2_000_000


class _Answers:
    """Pint's answers of earlier processes on this machine, read back without importing Pint.

    Only successful answers are kept (a unit of the right kind, a converted value); every error
    and suggestion comes from Pint itself. The file is named by a hash of the Pint installation
    (its files' paths, sizes and times), so another Pint version answers anew.
    """

    def __init__(self) -> None:
        self._answers: dict[str, Any] | None = None
        self._path: Path | None = None
        self._changed = False

    def _load(self) -> dict[str, Any]:
        if self._answers is None:
            self._path = _answers_path()
            self._answers = {}
            if self._path is not None:
                # (a missing, unreadable or malformed file: Pint answers again and rewrites it)
                from ..files import read_limited

                with contextlib.suppress(OSError, ValueError):
                    answers = json.loads(read_limited(self._path, "Pint answers file", _ANSWERS_BYTES))
                    if isinstance(answers, dict):
                        self._answers = answers
        return self._answers

    def get(self, *key: str) -> Any:
        answer = self._load().get("\n".join(key))
        # A float read back must be a value Pint could have given (JSON also reads NaN and Infinity).
        if isinstance(answer, float) and not math.isfinite(answer):
            return None
        return answer

    def put(self, value: Any, *key: str) -> None:
        answers = self._load()
        if len(answers) >= _MAX_ANSWERS:  # a cache, not a log: it starts over rather than grow
            answers.clear()
        answers["\n".join(key)] = value
        self._changed = True

    def save(self) -> None:
        """Write the answers if this process added any: once per study read, not once per answer."""
        if not self._changed or self._path is None or self._answers is None:
            return
        from ..files import write_atomic

        # A cache: a folder that cannot be written only means that Pint answers next time too.
        with contextlib.suppress(OSError, ValueError):
            write_atomic(self._path, json.dumps(self._answers, indent=0, sort_keys=True).encode("utf-8"))
        self._changed = False


def save_answers() -> None:
    """Keep Pint's new answers for later processes (:func:`~isoscale.studies.parse_study` calls it)."""
    _ANSWERS.save()


def _answers_path() -> Path | None:
    """``<cache>/isoscale/units/pint-<hash>.json``, or None without Pint or a cache folder."""
    spec = importlib.util.find_spec("pint")
    if spec is None or spec.origin is None:
        return None
    package = Path(spec.origin).parent
    identity = []
    for name in ("__init__.py", "default_en.txt", "constants_en.txt"):
        with contextlib.suppress(OSError):
            info = (package / name).stat()
            identity.append(f"{package / name}:{info.st_size}:{info.st_mtime_ns}")
    from ..files import cache_folder

    folder = cache_folder("units")
    if folder is None:
        return None
    digest = hashlib.sha256("\n".join(identity).encode()).hexdigest()[:16]
    return folder / f"pint-{digest}.json"


_ANSWERS = _Answers()


# A quantity as a study may write it: a number, then a unit made of names, `*`, `/` and
# exponents of at most two digits. Pint would evaluate any arithmetic in the text ("10**10**8 cm"
# takes forever), so only this form reaches it.
_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_UNIT_NAME = r"[A-Za-z_°µΩ][A-Za-z0-9_°µΩ]*(?:\s*(?:\*\*|\^)\s*-?\d{1,2})?"
_UNIT = rf"{_UNIT_NAME}(?:\s*[*/·]\s*{_UNIT_NAME})*"
_QUANTITY = re.compile(rf"\s*({_NUMBER})\s*({_UNIT})?\s*")
_MAX_TEXT = 80


def _read(text: str) -> tuple[float, str]:
    """``"0.5 N*m"`` as ``(0.5, "N*m")`` without evaluating anything; ValueError if not of that form."""
    match = _QUANTITY.fullmatch(text) if len(text) <= _MAX_TEXT else None
    if match is None:
        raise ValueError(
            f"cannot read {shown(text, limit=_MAX_TEXT)} as a number or quantity (write a number and a unit, "
            f"e.g. '50 N*cm' or '9.81 m/s**2')"
        )
    try:
        return _finite(float(match.group(1))), match.group(2) or ""
    except OverflowError:
        raise ValueError(f"{shown(text)} is too large for a floating-point number") from None


def _check_unit(unit: str) -> str:
    """A unit expression of the safe form (names, `*`, `/`, small exponents)."""
    if len(unit) > _MAX_TEXT or not re.fullmatch(rf"\s*{_UNIT}\s*", unit):
        raise ValueError(f"{shown(unit, limit=_MAX_TEXT)} is not a unit expression such as 'cm' or 'N*cm'")
    return unit


def parse_quantity(text: str) -> tuple[float, str]:
    """``"0.5 N*m"`` as ``(0.5, "N*m")``; a plain number has the unit ``""``.

    Raises
    ------
    ValueError
        ``text`` is neither a number nor a quantity, or names an unknown unit.
    """
    magnitude, unit = _read(text)
    if unit and _ANSWERS.get("unit", unit) is not True:
        try:
            _registry().parse_units(unit)
        except Exception as error:  # Pint raises several kinds
            raise ValueError(f"cannot read {text!r}: {unit!r} is not a unit ({error})") from None
        _ANSWERS.put(True, "unit", unit)
    return magnitude, unit


def convert_quantity(magnitude: float, unit: str, target: str) -> float:
    """``magnitude`` in ``unit`` expressed in ``target``; a ValueError if they do not convert."""
    known = _ANSWERS.get("to", repr(magnitude), unit, target)
    if isinstance(known, float):
        return known
    try:
        value = _finite(
            float(_registry().Quantity(magnitude, _check_unit(unit)).to(_check_unit(target)).magnitude)
        )
    except Exception as error:  # Pint's DimensionalityError and others
        raise ValueError(f"{magnitude:g} {unit} cannot be converted to {target!r} ({error})") from None
    _ANSWERS.put(value, "to", repr(magnitude), unit, target)
    return value


#: Common spellings of units that Pint reads as another unit or not at all, with the unit
#: meant and its name. They are only suggested, never substituted: "Nm" is Pint's
#: number_meter (km/kg), and a study that silently meant something else would be wrong.
_SPELLINGS = {
    "Nm": ("N*m", "newton metres"),
    "NM": ("N*m", "newton metres"),
    "nm": ("N*m", "newton metres"),  # a nanometre, where a torque is meant
    "kNm": ("kN*m", "kilonewton metres"),
    "mNm": ("mN*m", "millinewton metres"),
    "Ncm": ("N*cm", "newton centimetres"),
    "Nmm": ("N*mm", "newton millimetres"),
    "kgcm": ("kgf*cm", "kilogram-force centimetres"),
    "kgfcm": ("kgf*cm", "kilogram-force centimetres"),
    "kgm": ("kgf*m", "kilogram-force metres"),
    "kgfm": ("kgf*m", "kilogram-force metres"),
    "lbin": ("lbf*in", "pound-force inches"),
    "lbfin": ("lbf*in", "pound-force inches"),
    "inlb": ("in*lbf", "inch pounds-force"),
    "lbft": ("lbf*ft", "pound-force feet"),
    "ftlb": ("ft*lbf", "foot pounds-force"),
    "ozin": ("ozf*in", "ounce-force inches"),
    "Kg": ("kg", "kilograms"),
    "KG": ("kg", "kilograms"),
    "kp": ("kgf", "kiloponds (kilograms-force)"),
    # masses where a force is meant (a load "of 5 kg"): their weights
    "kg": ("kgf", "kilograms-force"),
    "g": ("gf", "grams-force"),
    "lb": ("lbf", "pounds-force"),
    "lbs": ("lbf", "pounds-force"),
    "oz": ("ozf", "ounces-force"),
}
# A force where a torque is meant needs a length: the one its data sheets use.
_LEVER = {"kgf": "cm", "gf": "cm", "lbf": "in", "ozf": "in"}
_NAME = re.compile(r"[A-Za-z_°µΩ][A-Za-z0-9_°µΩ]*")
# Products written with a hyphen, a dot or a space ("N-m", "N.m", "N m"), which Pint does not read.
_PRODUCT = re.compile(r"(?<=[A-Za-z])\s*[-.]\s*(?=[A-Za-z])|(?<=[A-Za-z])\s+(?=[A-Za-z])")


def _dimension(quantity: Any) -> str:
    """``"a length"`` for a quantity of a coordinate kind, else Pint's dimensionality."""
    registry = _registry()
    for kind in _KIND_UNITS:
        if quantity.dimensionality == registry.Quantity(1, _SI.unit_of(kind)).dimensionality:
            return "dimensionless" if kind == "dimensionless" else f"a {kind.replace('_', ' ')}"
    return f"dimension {quantity.dimensionality}"


def _suggest(text: str, kind: str, units: StudyUnits) -> str | None:
    """Why ``text`` is not of ``kind`` and what to write instead, for a common misspelling.

    ``"30 Nm"`` for a torque: ``"'Nm' is read as number_meter (...); for newton metres write
    '30 N*m'"``. None when no rewrite gives a quantity of ``kind``.
    """
    match = re.fullmatch(rf"\s*({_NUMBER})\s*(.*?)\s*", text) if len(text) <= _MAX_TEXT else None
    if match is None or not match.group(2) or kind in ("angle", "dimensionless"):
        return None
    number, written = match.groups()
    unit = _PRODUCT.sub("*", written)
    reasons = ["products of units are written with '*'"] if unit != written else []
    advice = "write"
    for name in dict.fromkeys(_NAME.findall(unit)):
        if name in _SPELLINGS and not _has_kind(unit, kind):
            replacement, meaning = _SPELLINGS[name]
            unit = re.sub(rf"(?<![\w°µΩ]){re.escape(name)}(?![\w°µΩ])", replacement, unit)
            reasons.append(_reading(name))
            advice = f"for {meaning} write"
    if kind == "torque" and _has_kind(unit, "force"):
        if not reasons:
            reasons.append(f"{written!r} is a force")
        reasons.append("a torque is a force times a length")
        advice, unit = "for example", f"{unit}*{_LEVER.get(unit, units.units['length'])}"
    if not reasons or not _has_kind(unit, kind):
        return None
    return f"{'; '.join(reasons)}; {advice} '{number} {unit}'"


def _reading(name: str) -> str:
    """How Pint reads a unit name: ``"'Nm' is read as number_meter (a ...)"``."""
    try:
        unit = _registry().parse_units(name)
    except Exception:  # Pint raises several kinds
        return f"{name!r} is not a unit"
    return f"{name!r} is read as {unit} ({_dimension(_registry().Quantity(1, name))})"


def _has_kind(unit: str, kind: str) -> bool:
    """Whether the unit expression parses (in the safe form) and is of ``kind``."""
    try:
        registry = _registry()
        quantity = registry.Quantity(1, _check_unit(unit))
        return quantity.dimensionality == registry.Quantity(1, _SI.unit_of(kind)).dimensionality
    except Exception:  # Pint raises several kinds
        return False


def _finite(value: float) -> float:
    if not math.isfinite(value):
        raise ValueError(f"must be a finite number, got {value!r}")
    return value


class StudyUnits:
    """The units of one study's plain numbers.

    Parameters
    ----------
    units : mapping of str to str
        Units for any of ``length``, ``mass``, ``time``, ``force`` (Pint unit
        expressions such as ``"cm"`` or ``"g"``). Others stay SI.
    key : str
        Where the units were given, for error messages.
    """

    def __init__(self, units: Mapping[str, str] | None = None, key: str = "units") -> None:
        self.units = dict(BASE_UNITS)
        for name, unit in (units or {}).items():
            check_name(name, BASE_UNITS, f"key in {key}:")
            if not isinstance(unit, str):
                raise ValueError(f"{key}.{name} must be a unit name such as 'cm', got {shown(unit)}")
            self.units[name] = unit
        for name, unit in (units or {}).items():
            if _ANSWERS.get("base", name, unit) is True:  # an earlier run found it a unit of its kind
                continue
            registry = _registry()
            try:
                parsed = registry.Quantity(1, _check_unit(unit))
            except Exception as error:  # Pint raises several kinds
                raise ValueError(f"{key}.{name}: {shown(unit)} is not a unit ({error})") from None
            expected = registry.Quantity(1, BASE_UNITS[name]).dimensionality
            if parsed.dimensionality != expected:
                raise ValueError(
                    f"{key}.{name}: {shown(unit)} is not a unit of {name} "
                    f"(it has dimension {parsed.dimensionality})"
                )
            _ANSWERS.put(True, "base", name, unit)

    def unit_of(self, kind: str) -> str:
        """The unit plain numbers of ``kind`` are taken in, as a Pint expression."""
        if kind == "angle":
            return "deg"

        def part(base: str, power: int) -> str:
            unit = self.units[base]
            unit = unit if unit.isidentifier() else f"({unit})"
            return unit if abs(power) == 1 else f"{unit}**{abs(power)}"

        powers = _KIND_UNITS[kind]
        above = "*".join(part(b, p) for b, p in powers.items() if p > 0) or ("1" if powers else "")
        below = "".join("/" + part(b, p) for b, p in powers.items() if p < 0)
        return above + below if powers else "dimensionless"

    def convert(self, value: object, kind: str) -> float:
        """A study value as a plain number in this study's unit for ``kind``.

        Parameters
        ----------
        value : number or str
            A plain number (already in the study's units) or a quantity string.
        kind : str
            The physical kind of the entry (a key of :data:`isoscale.models.KINDS`).

        Raises
        ------
        ValueError
            The value is not a number or quantity, or not of ``kind``; the
            caller adds where in the study it stands.
        """
        if isinstance(value, bool):
            raise ValueError(f"must be a number or a quantity, got {shown(value)}")
        if isinstance(value, (int, float)):
            try:
                return _finite(float(value))
            except OverflowError:
                raise ValueError(f"is too large for a floating-point number: {str(value)[:20]}...") from None
        if not isinstance(value, str):
            raise ValueError(f"must be a number or a quantity string, got {shown(value)}")
        known = _ANSWERS.get("convert", value, self.unit_of(kind))
        if isinstance(known, float):  # what Pint answered an earlier run
            return known
        try:
            magnitude, unit = parse_quantity(value)
        except ValueError:
            hint = _suggest(value, kind, self)
            if hint is None:
                raise
            raise ValueError(f"cannot read {shown(value)}: {hint}") from None
        if kind == "angle" and not unit:
            return magnitude  # a bare number in a string: degrees
        registry = _registry()
        quantity = registry.Quantity(magnitude, unit or "dimensionless")
        target = registry.Quantity(1, self.unit_of(kind))
        if not hasattr(quantity, "dimensionality") or quantity.dimensionality != target.dimensionality:
            hint = _suggest(value, kind, self)
            if hint is not None:
                raise ValueError(f"{value!r} is not a {kind.replace('_', ' ')}: {hint}")
            dimension = getattr(quantity, "dimensionality", "none")
            raise ValueError(
                f"{value!r} is not a {kind.replace('_', ' ')} (expected units like "
                f"{self.unit_of(kind)!r}, got dimension {dimension})"
            )
        try:
            converted = _finite(float(quantity.to(self.unit_of(kind)).magnitude))
        except OverflowError:
            raise ValueError(f"{value!r} is too large in {self.unit_of(kind)!r}") from None
        _ANSWERS.put(converted, "convert", value, self.unit_of(kind))
        return converted


_SI = StudyUnits()  # the SI units of each kind, for comparing dimensions
