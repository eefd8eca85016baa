"""The paper's published values and the shipped study files they were found with.

``published.toml`` beside this module is the one table of published values;
``studies/NAME.toml`` the settings of each example. :class:`PaperDesign` ties
the two together: a published design at its published settings, ready to be
evaluated (``isoscale paper-design``) or drawn.
"""

from __future__ import annotations

import functools
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from importlib import resources
from importlib.resources.abc import Traversable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..evaluation import DesignEvaluation
from ..grids import Axis, Grid
from ..models.base import Model
from ..numerics.validation import check_name
from ..studies.runner import evaluate_study
from ..studies.study import Study, parse_study

__all__ = [
    "PaperDesign",
    "PublishedCurve",
    "PublishedDesign",
    "paper_design",
    "published_curves",
    "published_designs",
    "study_data",
    "study_path",
]


def _resource(*parts: str) -> Traversable:
    return resources.files(__package__).joinpath(*parts)


def study_path(name: str) -> str:
    """Where the shipped study file ``name`` (without ``.toml``) is, to copy or name in messages."""
    return str(_resource("studies", f"{name}.toml"))


def study_data(name: str) -> dict[str, Any]:
    """The contents of the shipped study file ``name``."""
    return tomllib.loads(_resource("studies", f"{name}.toml").read_text(encoding="utf-8"))


@dataclass(frozen=True)
class PublishedDesign:
    """A published optimum (a ``[designs.NAME]`` entry of ``published.toml``).

    Attributes
    ----------
    name : str
        Also the name of the shipped study it was found with.
    label, source : str
        How the report names it, and where in the paper it is.
    params : dict of str to float
        The design: the study's [design] parameters.
    gii : float
    """

    name: str
    label: str
    source: str
    params: Mapping[str, float]
    gii: float

    def summary(self) -> str:
        """``"4.5, 1, 64; GII 0.2"``: the design's values, then its GII."""
        return ", ".join(f"{value:g}" for value in self.params.values()) + f"; GII {self.gii:g}"


@dataclass(frozen=True)
class PublishedCurve:
    """What the paper says of a curve (a ``[curves.NAME]`` entry): named values."""

    name: str
    label: str
    source: str
    values: Mapping[str, float]
    template: str

    def summary(self) -> str:
        """What the paper says, in words, with the values filled in."""
        return self.template.format_map(self.values)

    def __getitem__(self, key: str) -> float:
        return self.values[key]


@functools.cache
def _table() -> dict[str, Any]:
    return tomllib.loads(_resource("published.toml").read_text(encoding="utf-8"))


def published_designs() -> dict[str, PublishedDesign]:
    """The published designs by name, in the paper's order."""
    return {
        name: PublishedDesign(
            name,
            entry["label"],
            entry["source"],
            {k: float(v) for k, v in entry["params"].items()},
            float(entry["gii"]),
        )
        for name, entry in _table()["designs"].items()
    }


def published_curves() -> dict[str, PublishedCurve]:
    """What the paper says of its curves (Fig. 4, 7 and 8), by name."""
    curves = {}
    for name, entry in _table()["curves"].items():
        values = {k: float(v) for k, v in entry.items() if k not in ("label", "source", "summary")}
        curves[name] = PublishedCurve(name, entry["label"], entry["source"], values, entry["summary"])
    return curves


@dataclass(frozen=True)
class PaperDesign:
    """A published design at the settings of its shipped study.

    Attributes
    ----------
    published : PublishedDesign
    study : Study
        The shipped study of the same name (its grids are not used but for the
        workspace).
    """

    published: PublishedDesign
    study: Study

    @property
    def name(self) -> str:
        return self.published.name

    @property
    def model(self) -> Model:
        return self.study.model

    @property
    def design(self) -> dict[str, float]:
        """The published design as the model's parameters (fixed ones included)."""
        designs, _ = self.study.problem(self.published.params).designs(np.array([0]))
        return dict(zip(self.model.design_names, designs[0].tolist(), strict=True))

    def scalings(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(S_T, S_J)`` of the published design (free actuator sizes at their published values)."""
        return self.study.problem(self.published.params).scalings(0)

    def workspace(self, num: Mapping[str, int] | None = None) -> Grid:
        """The study's workspace grid, or ``num[name]`` evenly spaced points over each of its axes."""
        grid = self.study.workspace_grid()
        if num is None:
            return grid
        return Grid(
            Axis.from_num(axis.name, float(axis.values[0]), float(axis.values[-1]), num[axis.name])
            for axis in grid
        )

    @property
    def workspace_bounds(self) -> dict[str, tuple[float, float]]:
        return {axis.name: (float(axis.values[0]), float(axis.values[-1])) for axis in self.workspace()}

    def evaluate(self) -> DesignEvaluation:
        """The published design's GII over the study's workspace."""
        return evaluate_study(self.study, self.published.params)


def paper_design(name: str) -> PaperDesign:
    """The published design ``name`` (a key of :func:`published_designs`) at its settings."""
    published = published_designs()
    check_name(name, published, "published design")
    return PaperDesign(published[name], parse_study(study_data(name), study_path(name)))
