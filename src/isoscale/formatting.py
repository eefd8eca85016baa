"""Plain-text formatting of named values, shared by the command line and the reports."""

from __future__ import annotations

from collections.abc import Collection, Mapping

__all__ = ["SHOWN_LIMIT", "format_values", "shown"]

#: The most characters of a value that an error message echoes.
SHOWN_LIMIT = 200

# Control characters (C0, DEL and C1, such as the terminal's CSI), escaped: a message stays one
# line and cannot drive the terminal (repr escapes them too).
_CONTROL = {code: repr(chr(code))[1:-1] for code in (*range(32), *range(127, 160))}


def format_values(
    values: Mapping[str, float],
    spec: str = ".6g",
    skip: Collection[str] = (),
    *,
    units: Mapping[str, str] | None = None,
    no_limit: float | None = None,
) -> str:
    """Named values as text: the one formatter of the command line, the reports and the results.

    Without ``units``, compact (tables, reports): ``"l1=4.75 l2=1.75"``. With ``units``, as the
    command line prints a design: ``"l1 = 4.75 cm, theta0 = 77 deg"``.

    Parameters
    ----------
    values : mapping of str to float
    spec : str
        The format of each value (``".6g"``, ``".4g"``).
    skip : collection of str
        Names left out.
    units : mapping of str to str, optional
        Each name's unit (``""``: none, such as a ratio).
    no_limit : float, optional
        Values at or above it are written ``"no limit"`` (a default upper limit such as a
        hexapod's ``leg_max``).
    """
    shown_values = {name: value for name, value in values.items() if name not in skip}
    if units is None:
        return " ".join(f"{name}={value:{spec}}" for name, value in shown_values.items())
    parts = []
    for name, value in shown_values.items():
        if no_limit is not None and value >= no_limit:
            parts.append(f"{name} = no limit")
        else:
            unit = units.get(name, "")
            parts.append(f"{name} = {value:{spec}}" + (f" {unit}" if unit else ""))
    return ", ".join(parts)


def shown(value: object, *, quote: bool = True, limit: int = SHOWN_LIMIT) -> str:
    """``value`` as an error message echoes it: its repr, cut to ``limit`` characters.

    A longer one ends in ``"... (N more)"``, N counting the characters left out,
    so that a 5 MB string in a study file gives a short message.

    Parameters
    ----------
    value : object
        What to show; a string is cut before its repr, so that no escape is cut in two.
    quote : bool
        False: a string as it is, control characters escaped (for keys in a path
        such as ``design.l1``).
    limit : int
        The most characters shown.
    """
    if isinstance(value, str):
        text, rest = value[:limit], len(value) - limit
        text = repr(text) if quote else text.translate(_CONTROL)
    else:
        text = repr(value)
        text, rest = text[:limit], len(text) - limit
    return text if rest <= 0 else f"{text}... ({rest:,} more)"
