"""Input validators.

Every public function converts its array inputs with one of these ``check_*``
functions, so that bad input fails early with a :class:`ValueError` that names
the parameter and shows what was received, never deep inside a kernel.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..formatting import shown

__all__ = [
    "check_choice",
    "check_finite",
    "check_name",
    "check_positive",
    "check_square_matrix",
    "did_you_mean",
]


def _show(value: object, limit: int = 80) -> str:
    """A short repr of ``value`` for error messages."""
    text = np.array2string(value, threshold=8) if isinstance(value, np.ndarray) else repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def check_finite(value: ArrayLike, name: str, *, ndim: int | None = None) -> NDArray[np.float64]:
    """Convert ``value`` to a float64 array and check that every entry is finite.

    Parameters
    ----------
    value : array_like
        The input.
    name : str
        Parameter name used in the error message.
    ndim : int, optional
        Required minimum number of dimensions.

    Returns
    -------
    ndarray of float64
    """
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as error:
        raise ValueError(f"{name} must be numeric, got {_show(value)}") from error
    if ndim is not None and array.ndim < ndim:
        raise ValueError(f"{name} must have at least {ndim} dimension(s), got shape {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be finite, got {_show(array)}")
    return array


def check_positive(value: ArrayLike, name: str) -> NDArray[np.float64]:
    """Convert ``value`` to float64 and check that every entry is finite and > 0.

    Used for scale factors (maximum task-space values, actuator capabilities),
    which must be positive for the scaling matrices to be non-singular.
    """
    array = check_finite(value, name)
    if np.any(array <= 0):
        bad = float(array[array <= 0].ravel()[0])
        raise ValueError(f"{name} must be positive, got {bad:g} in {_show(array)}")
    return array


def check_square_matrix(value: ArrayLike, name: str, *, invertible: bool = False) -> NDArray[np.float64]:
    """Convert ``value`` to a float64 stack of square matrices, shape (..., k, k).

    Parameters
    ----------
    value : array_like, shape (..., k, k)
    name : str
        Parameter name used in error messages.
    invertible : bool
        Reject matrices whose condition number exceeds 1e12.
    """
    array = check_finite(value, name, ndim=2)
    if array.shape[-2] != array.shape[-1]:
        raise ValueError(f"{name} must have shape (..., k, k), got shape {array.shape}")
    if invertible:
        condition = np.linalg.cond(array) if array.size else np.empty(0)
        if np.any(~(condition < 1e12)):
            worst = float(np.max(condition))
            raise ValueError(f"{name} must be non-singular, got condition number {worst:.3g}: {_show(array)}")
    return array


def check_name(value: str, allowed: Iterable[str], name: str) -> str:
    """Check that ``value`` is one of ``allowed``; suggest the closest on failure."""
    allowed = list(allowed)
    if value in allowed:
        return value
    raise ValueError(
        f"unknown {name} {shown(value)}{did_you_mean(value, allowed)} (known: {', '.join(allowed)})"
    )


def did_you_mean(value: str, allowed: Iterable[str]) -> str:
    """``"; did you mean 'elbow'?"`` for the name of ``allowed`` closest to ``value``, or ``""``.

    A name that differs only in case comes first ("L2" for "l2", which difflib's ratio
    of 0.5 would miss in names this short); a name far longer than any allowed one has
    no close match, and is not worth difflib's time.
    """
    allowed = [str(a) for a in allowed]
    longest = max((len(a) for a in allowed), default=0)
    if len(str(value)) > 2 * longest:
        return ""
    same = [a for a in allowed if a.casefold() == str(value).casefold()]
    close = same or difflib.get_close_matches(str(value), allowed, n=1)
    return f"; did you mean {close[0]!r}?" if close else ""


def check_choice(value: str, choices: Iterable[str], name: str) -> str:
    """Check that option ``name`` has one of the values ``choices``."""
    choices = list(choices)
    if value not in choices:
        raise ValueError(f"{name} must be one of {choices}, got {shown(value)}")
    return value
