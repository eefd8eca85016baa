"""Plain-text formatting of named values, shared by the command line and the reports."""

from __future__ import annotations

from collections.abc import Collection, Mapping

__all__ = ["format_values"]


def format_values(values: Mapping[str, float], spec: str = ".6g", skip: Collection[str] = ()) -> str:
    """``"l1=4.75 l2=1.75"``: each value with the format ``spec``, leaving out ``skip``."""
    return " ".join(f"{name}={value:{spec}}" for name, value in values.items() if name not in skip)
