"""Mechanism models and their registry.

Built-in models are looked up by name with :func:`get_model`; a user's own
model class (a :class:`Model` subclass) can be registered with
:func:`register_model` or passed directly wherever a model is expected.
"""

from __future__ import annotations

from ..numerics.validation import check_name
from .base import KINDS, Coordinate, Model
from .planar_3rpr import Planar3RPR
from .planar_rpr import PlanarRPR
from .planar_rr_mass import PlanarRRMass
from .planar_rrr import PlanarRRR

__all__ = [
    "KINDS",
    "Coordinate",
    "Model",
    "Planar3RPR",
    "PlanarRPR",
    "PlanarRRMass",
    "PlanarRRR",
    "get_model",
    "model_names",
    "register_model",
]

_REGISTRY: dict[str, type[Model]] = {
    cls.name: cls for cls in (Planar3RPR, PlanarRRR, PlanarRPR, PlanarRRMass)
}


def register_model(cls: type[Model]) -> type[Model]:
    """Register a :class:`Model` subclass under its ``name`` (usable as a decorator)."""
    if not (isinstance(cls, type) and issubclass(cls, Model)):
        raise ValueError(f"register_model needs a Model subclass, got {cls!r}")
    _REGISTRY[cls.name] = cls
    return cls


def model_names() -> tuple[str, ...]:
    """Names of the registered models."""
    return tuple(_REGISTRY)


def get_model(name: str, **options: str) -> Model:
    """An instance of the registered model ``name`` with ``options``."""
    return _REGISTRY[check_name(name, _REGISTRY, "model")](**options)
