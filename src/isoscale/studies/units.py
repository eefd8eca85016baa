"""Physical units of study files, with Pint.

A study says in which units its plain numbers are (``units = { length = "cm",
mass = "g" }``; SI where not given; angles are always degrees). A value may
also be a quantity string such as ``"50 N*cm"``: it is parsed with Pint,
checked against the physical kind the model declares for that entry, and
converted into the study's units. Pint is imported only when a study uses
units.
"""

from __future__ import annotations

import functools
import math
import re
from collections.abc import Mapping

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
    "linear_density": {"mass": 1, "length": -1},
    "dimensionless": {},
}


@functools.cache
def _registry():
    import pint

    return pint.UnitRegistry()


def parse_quantity(text: str) -> tuple[float, str]:
    """``"0.5 N*m"`` as ``(0.5, "N*m")``; a plain number has the unit ``""``.

    Raises
    ------
    ValueError
        ``text`` is neither a number nor a quantity.
    """
    try:
        return _finite(float(text)), ""
    except ValueError:
        pass
    try:
        quantity = _registry().Quantity(text)
    except Exception as error:  # Pint raises several kinds
        raise ValueError(f"cannot read {text!r} as a number or quantity ({error})") from None
    written = re.fullmatch(r"\s*[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?\s*(.+?)\s*", text)
    return _finite(float(quantity.magnitude)), written.group(1) if written else f"{quantity.units:~C}"


def convert_quantity(magnitude: float, unit: str, target: str) -> float:
    """``magnitude`` in ``unit`` expressed in ``target``; a ValueError if they do not convert."""
    try:
        return float(_registry().Quantity(magnitude, unit).to(target).magnitude)
    except Exception as error:  # Pint's DimensionalityError and others
        raise ValueError(f"{magnitude:g} {unit} cannot be converted to {target!r} ({error})") from None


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
                raise ValueError(f"{key}.{name} must be a unit name such as 'cm', got {unit!r}")
            self.units[name] = unit
        if units:
            registry = _registry()
            for name, unit in units.items():
                try:
                    parsed = registry.Quantity(1, unit)
                except Exception as error:  # Pint raises several kinds
                    raise ValueError(f"{key}.{name}: {unit!r} is not a unit ({error})") from None
                expected = registry.Quantity(1, BASE_UNITS[name]).dimensionality
                if parsed.dimensionality != expected:
                    raise ValueError(
                        f"{key}.{name}: {unit!r} is not a unit of {name} "
                        f"(it has dimension {parsed.dimensionality})"
                    )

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
            raise ValueError(f"must be a number or a quantity, got {value!r}")
        if isinstance(value, (int, float)):
            try:
                return _finite(float(value))
            except OverflowError:
                raise ValueError(f"is too large for a floating-point number: {str(value)[:20]}...") from None
        if not isinstance(value, str):
            raise ValueError(f"must be a number or a quantity string, got {value!r}")
        registry = _registry()
        try:
            quantity = registry.Quantity(value)
        except Exception as error:
            raise ValueError(f"cannot read {value!r} as a quantity ({error})") from None
        if kind == "angle" and quantity.unitless:
            return float(quantity.magnitude)  # a bare number in a string: degrees
        target = registry.Quantity(1, self.unit_of(kind))
        if not hasattr(quantity, "dimensionality") or quantity.dimensionality != target.dimensionality:
            dimension = getattr(quantity, "dimensionality", "none")
            raise ValueError(
                f"{value!r} is not a {kind.replace('_', ' ')} (expected units like "
                f"{self.unit_of(kind)!r}, got dimension {dimension})"
            )
        return float(quantity.to(self.unit_of(kind)).magnitude)
