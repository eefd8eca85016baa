"""Mechanism models and their registry.

Built-in models are looked up by name with :func:`get_model`; a user's own
model class (a :class:`Model` subclass) can be registered with
:func:`register_model` or passed directly wherever a model is expected.
Installed packages offer models to study files under the entry-point group
``isoscale.models`` (:func:`installed_models`).

Each built-in mechanism lives in one package (or one per family that shares code:
``planar_serial``, ``serial_chain``, ``ups_legs``): its ``__init__.py`` or model modules
are the NumPy models; ``kernel.py`` (the compiled matrices) and ``enclosures.py`` (their
compiled enclosures) import Numba, and the models import them only inside their methods,
so that importing a model does not. ``_geometry.py`` holds the compiled geometry several
packages share. Adding a mechanism adds its package and its entry below.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, TypeVar

from ..numerics.validation import check_name
from .base import KINDS, Coordinate, Model

if TYPE_CHECKING:  # what mypy and IDEs see; at run time __getattr__ imports each on first use
    from importlib.metadata import EntryPoint

    from .delta import Delta
    from .legs import Legs
    from .planar_3rpr import Planar3RPR
    from .planar_serial.rpr import PlanarRPR
    from .planar_serial.rr_mass import PlanarRRMass
    from .planar_serial.rrr import PlanarRRR
    from .serial_chain import SerialChain
    from .serial_chain.urdf import UrdfChain
    from .ups_legs import UpsLegs
    from .ups_legs.gough_stewart import GoughStewart

# The built-in models: the name a study file gives, the module and the class. Each is imported
# when first asked for, so that a run pays for its own model's imports only.
_BUILT_IN = {
    "planar-3rpr": (".planar_3rpr", "Planar3RPR"),
    "planar-rrr": (".planar_serial.rrr", "PlanarRRR"),
    "planar-rpr": (".planar_serial.rpr", "PlanarRPR"),
    "planar-rr": (".planar_serial.rr_mass", "PlanarRRMass"),
    "serial-chain": (".serial_chain", "SerialChain"),
    "urdf": (".serial_chain.urdf", "UrdfChain"),
    "gough-stewart": (".ups_legs.gough_stewart", "GoughStewart"),
    "ups-legs": (".ups_legs", "UpsLegs"),
    "delta": (".delta", "Delta"),
    "legs": (".legs", "Legs"),
}
_CLASS_MODULES = {cls: module for module, cls in _BUILT_IN.values()}


def __getattr__(name: str) -> Any:
    """A built-in model class, imported on first use (PEP 562)."""
    if name not in _CLASS_MODULES:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(_CLASS_MODULES[name], __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_CLASS_MODULES))


__all__ = [
    "ENTRY_POINT_GROUP",
    "KINDS",
    "Coordinate",
    "Delta",
    "GoughStewart",
    "Legs",
    "Model",
    "Planar3RPR",
    "PlanarRPR",
    "PlanarRRMass",
    "PlanarRRR",
    "SerialChain",
    "UpsLegs",
    "UrdfChain",
    "get_model",
    "installed_models",
    "is_model_factory",
    "model_class",
    "model_factory",
    "model_names",
    "register_model",
]

_Factory = TypeVar("_Factory", bound=Callable[..., Any])
# The functions marked with @model_factory, by id: a study file may name only these or Model
# subclasses. Compared by identity, so no object can pass for one through __eq__ or __hash__.
_FACTORIES: dict[int, Callable[..., Any]] = {}


def model_factory(function: _Factory) -> _Factory:
    """Mark a function that returns a :class:`Model` as one a study file may name.

    A study file's ``mechanism.model = "module:name"`` (a module in the study's
    folder, or an installed package's entry point) must name a :class:`Model`
    subclass or a function marked with this decorator; anything else is refused
    before it is called, so that opening a study file cannot call an arbitrary
    function. The study's other ``[mechanism]`` keys are
    passed as keyword arguments, and only those the function names as
    parameters.
    """
    if not callable(function):
        raise ValueError(f"model_factory needs a function, got {function!r}")
    _FACTORIES[id(function)] = function
    return function


def is_model_factory(obj: object) -> bool:
    """Whether ``obj`` was marked with :func:`model_factory`."""
    return callable(obj) and _FACTORIES.get(id(obj)) is obj


# The registered models by name: a built-in one is its class's name until first asked for.
_REGISTRY: dict[str, type[Model] | str] = {name: cls for name, (_, cls) in _BUILT_IN.items()}


def register_model(cls: type[Model]) -> type[Model]:
    """Register a :class:`Model` subclass under its ``name`` (usable as a decorator)."""
    if not (isinstance(cls, type) and issubclass(cls, Model)):
        raise ValueError(f"register_model needs a Model subclass, got {cls!r}")
    _REGISTRY[cls.name] = cls
    return cls


def model_names() -> tuple[str, ...]:
    """Names of the registered models."""
    return tuple(_REGISTRY)


def model_class(name: str) -> type[Model]:
    """The registered model class ``name``."""
    entry = _REGISTRY[check_name(name, _REGISTRY, "model")]
    if isinstance(entry, str):
        entry = _REGISTRY[name] = __getattr__(entry)
    return entry


# The entry-point group under which installed packages register models for study files
# (pyproject.toml: [project.entry-points."isoscale.models"] fivebar = "fivebar:make").
ENTRY_POINT_GROUP = "isoscale.models"


def installed_models() -> dict[str, EntryPoint]:
    """The models that installed packages register under :data:`ENTRY_POINT_GROUP`, by name.

    Read from the distributions' metadata (``entry_points.txt``) on ``sys.path``:
    nothing is imported. A study file names one by its name (``model =
    "fivebar"``) or by its value (``model = "fivebar:make"``); a name that is
    also a built-in model's is the built-in model, and of two packages that
    register the same name, the first on ``sys.path`` wins (as for imports).
    """
    from importlib.metadata import entry_points  # only where a study names no built-in model

    found: dict[str, EntryPoint] = {}
    for point in entry_points(group=ENTRY_POINT_GROUP):
        found.setdefault(point.name, point)
    return found


def get_model(name: str, **options: Any) -> Model:
    """An instance of the registered model ``name`` with ``options``."""
    return model_class(name)(**options)
