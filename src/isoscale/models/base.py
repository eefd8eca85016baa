"""The model protocol: what every mechanism, built in or a user's own, provides.

A model is a mechanism family with named design parameters. Given designs and
poses it returns its design matrix (Jacobian, mass matrix, impedance) batch-first,
together with a mask of the poses where that matrix exists. It also declares its
task-space and actuator coordinates with their physical kinds, so that scaling
matrices can be checked for units, and the :class:`~isoscale.numerics.scaling.Relation`
that says how the matrix is normalised.

To add a mechanism, subclass :class:`Model`, set the class attributes and
implement :meth:`Model._design_matrix`.
"""

from __future__ import annotations

import abc
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..numerics.scaling import Relation
from ..numerics.validation import check_choice, check_finite, check_name

__all__ = [
    "KINDS",
    "NO_LIMIT",
    "ConfiguredModel",
    "Coordinate",
    "MechanismGeometry",
    "Model",
    "SpatialGeometry",
]

#: "No limit" for a length bound (a leg's ``leg_max``, a stroke, a rod): a finite number in any
#: length unit, so that bounds stay finite floats.
NO_LIMIT = 1e30

#: Physical kinds a coordinate may have, with the SI unit each is measured in.
#: Angles are in degrees at the user-facing surface.
KINDS = {
    "length": "m",
    "angle": "deg",
    "mass": "kg",
    "linear_density": "kg/m",
    "force": "N",
    "torque": "N*m",
    "acceleration": "m/s**2",
    "angular_acceleration": "rad/s**2",
    "velocity": "m/s",
    "angular_velocity": "rad/s",
    "dimensionless": "",
}


@dataclass(frozen=True)
class Coordinate:
    """A named coordinate: a design parameter, pose, task or actuator coordinate.

    Attributes
    ----------
    name : str
    kind : str
        A key of :data:`KINDS` (``"length"``, ``"angle"``, ``"force"``, ...).
    description : str
    default : float or None
        For design parameters with a sensible default (e.g. a link mass).
    default_unit : str or None
        The unit ``default`` is in (a Pint expression), so that a study in any
        units gets the same physical default; None: plain number in any units.
    minimum, maximum : float or None
        The values a design parameter may take (in the study's units, degrees
        for angles; only signs matter for other kinds): a study whose design
        space leaves them is refused, naming the parameter.
    """

    name: str
    kind: str
    description: str = ""
    default: float | None = None
    default_unit: str | None = None
    minimum: float | None = None
    maximum: float | None = None

    def __post_init__(self) -> None:
        check_name(self.kind, KINDS, "coordinate kind")

    def check_values(self, values: ArrayLike) -> None:
        """Raise ValueError if a value lies outside ``[minimum, maximum]``."""
        array = np.asarray(values, dtype=float)
        low = -math.inf if self.minimum is None else self.minimum
        high = math.inf if self.maximum is None else self.maximum
        outside = array[(array < low) | (array > high)]
        if outside.size:
            bounds = f"[{low:g}, {high:g}]"
            raise ValueError(f"{self.name} must lie in {bounds}, got {outside.flat[0]:g}")


def _points(value: ArrayLike, name: str, dimension: int, rows: int | None = None) -> NDArray[np.float64]:
    """``value`` as a float64 array of points, shape (k, dimension) (k = ``rows`` if given)."""
    array = check_finite(value, name)
    if array.size == 0 and rows is None:
        return np.zeros((0, dimension))
    if array.ndim != 2 or array.shape[-1] != dimension or (rows is not None and array.shape[0] != rows):
        want = f"({rows if rows is not None else 'k'}, {dimension})"
        raise ValueError(f"{name} must have shape {want}, got shape {array.shape}")
    return array


@dataclass(frozen=True)
class MechanismGeometry:
    """What a mechanism looks like at one pose: named polylines in the base plane.

    Returned by :meth:`Model.geometry`; computed without any plotting library
    (``isoscale.plots`` draws it). Coordinates are in the model's length unit,
    in the base frame of the design matrix (i to the right, j up).

    Attributes
    ----------
    links : list of ndarray, each shape (k, 2)
        Rigid bodies as polylines: the 3-RPR base and platform triangles (closed,
        first point repeated last) and its platform spokes; the links of a serial arm.
    actuators : list of ndarray, each shape (2, 2)
        Prismatic actuators as segments from their fixed to their moving end:
        the 3-RPR legs ``b_i -> p + C r_i``, the RPR's extension ``q2``.
    joints : ndarray, shape (j, 2)
        Revolute joints.
    end_point : ndarray, shape (2,)
        The point the pose places: the platform centre or the arm's end point.
        For an unreachable pose, the end point of the drawn (closest) configuration.
    reachable : bool
        False when the pose cannot be reached or the design matrix does not exist
        there; the polylines are then a partial or closest configuration.
    ground : ndarray, shape (g, 2)
        Points fixed to the ground (the 3-RPR base points, a serial arm's base joint).
    labels : dict of str to list of str
        Optional names of the entries of ``links``, ``actuators`` and ``joints``
        (keys ``"links"``, ``"actuators"``, ``"joints"``), e.g. ``"leg 1"``.
    """

    links: list[NDArray[np.float64]]
    actuators: list[NDArray[np.float64]]
    joints: NDArray[np.float64]
    end_point: NDArray[np.float64]
    reachable: bool
    ground: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 2)))
    labels: dict[str, list[str]] = field(default_factory=dict)
    #: The points' dimension: 2, in the base plane.
    dimension: ClassVar[int] = 2

    def __post_init__(self) -> None:
        n = self.dimension
        object.__setattr__(self, "links", [_points(p, f"links[{k}]", n) for k, p in enumerate(self.links)])
        object.__setattr__(
            self, "actuators", [_points(p, f"actuators[{k}]", n, 2) for k, p in enumerate(self.actuators)]
        )
        object.__setattr__(self, "joints", _points(self.joints, "joints", n))
        object.__setattr__(self, "ground", _points(self.ground, "ground", n))
        end = check_finite(self.end_point, "end_point")
        if end.shape != (n,):
            raise ValueError(f"end_point must have shape ({n},), got shape {end.shape}")
        object.__setattr__(self, "end_point", end)
        object.__setattr__(self, "reachable", bool(self.reachable))
        for key, names in self.labels.items():
            check_name(key, ("links", "actuators", "joints"), "geometry label group")
            count = len(getattr(self, key))
            if len(names) != count:
                raise ValueError(f"labels[{key!r}] must name {count} entries, got {len(names)}")

    def points(self) -> NDArray[np.float64]:
        """Every point of the geometry stacked, shape (k, dimension): for axis limits."""
        parts = [*self.links, *self.actuators, self.joints, self.ground, self.end_point[None]]
        return np.concatenate([p for p in parts if p.size], axis=0)


@dataclass(frozen=True)
class SpatialGeometry(MechanismGeometry):
    """What a spatial mechanism looks like at one pose: the fields of :class:`MechanismGeometry` in 3-D.

    Returned by :meth:`Model.spatial_geometry` (``isoscale.plots.plot_spatial_mechanism`` draws
    it): every point has shape (3,) in the base frame, z up; ``links`` are the base and
    platform polygons and passive links, ``actuators`` the actuated links as segments from their
    fixed end (prismatic legs from base to platform, a Delta's upper arms from motor to elbow).
    """

    dimension: ClassVar[int] = 3


class Model(abc.ABC):
    """Base class of mechanism models.

    Class attributes to set
    -----------------------
    name : str
        Registry name, e.g. ``"planar-3rpr"``.
    summary : str
        One line for listings.
    relation : Relation
        How the design matrix is normalised.
    design_parameters, pose_coordinates : tuple of Coordinate
        Named inputs, in the order of the last axis of ``design`` and ``poses``.
    task_coordinates, actuator_coordinates : tuple of Coordinate
        The order of ``S_T`` and ``S_J``.
    options : dict of str to tuple of str
        Option names with their allowed values; the first is the default.

    Notes
    -----
    Subclasses implement :meth:`_design_matrix`, which receives float64 arrays
    already validated and broadcast to one batch shape, and returns the matrix (see :class:`Relation` for its
    orientation) and a boolean mask, False where the pose is unreachable or the
    matrix is undefined (zeros may stand in the matrix there).
    """

    name: ClassVar[str]
    summary: ClassVar[str] = ""
    relation: ClassVar[Relation]
    design_parameters: ClassVar[tuple[Coordinate, ...]]
    pose_coordinates: ClassVar[tuple[Coordinate, ...]]
    task_coordinates: ClassVar[tuple[Coordinate, ...]]
    actuator_coordinates: ClassVar[tuple[Coordinate, ...]]
    options: ClassVar[dict[str, tuple[str, ...]]] = {}
    #: ``[mechanism]`` keys of a study file beyond the string options (e.g. a joint table),
    #: passed to :meth:`from_study`.
    study_entries: ClassVar[tuple[str, ...]] = ()
    #: For a model described by such entries: the text that explains them (``isoscale models NAME``).
    study_contract: ClassVar[str] = ""

    @classmethod
    def from_study(cls, entries: Mapping[str, Any], units: Any, folder: Any = None) -> Model:
        """The model a study's ``[mechanism]`` entries describe.

        Parameters
        ----------
        entries : mapping
            The ``[mechanism]`` keys other than ``model`` and ``fixed``, already
            checked against :attr:`options` and :attr:`study_entries`.
        units : StudyUnits
            The study's units, to read lengths and angles given in the entries.
        folder : Path or None
            The study file's folder, for files the entries name.
        """
        return cls(**entries)

    def input_files(self) -> dict[str, Path]:
        """The files this model was read from, by what each is (none by default).

        A command compares them with its output paths, so that a result never
        replaces a model's file; a model read from files (a URDF) overrides this.
        """
        return {}

    def study_entry(self, name: str) -> str | None:
        """The ``[mechanism]`` entry that names design parameter ``name``, e.g. ``"joints[1].a"``.

        For models whose entries name their design parameters (a joint table):
        a study reports a parameter it does not give at that entry, where a
        typo most likely is. None (the default): a parameter of the model itself.
        """
        return None

    def __init__(self, **options: str) -> None:
        for key in options:
            check_name(key, self.options, f"option of model {self.name!r}")
        self.option_values: dict[str, Any] = {  # (strings; a serial chain's task may be a list)
            key: check_choice(options.get(key, choices[0]), choices, f"option {key!r}")
            for key, choices in self.options.items()
        }

    def __repr__(self) -> str:
        inner = ", ".join(f"{k}={v!r}" for k, v in self.option_values.items())
        return f"{type(self).__name__}({inner})"

    # -- names -----------------------------------------------------------------
    @property
    def design_names(self) -> tuple[str, ...]:
        return tuple(c.name for c in self.design_parameters)

    @property
    def pose_names(self) -> tuple[str, ...]:
        return tuple(c.name for c in self.pose_coordinates)

    @property
    def matrix_shape(self) -> tuple[int, int]:
        """Shape of the design matrix this model returns."""
        n, m = len(self.task_coordinates), len(self.actuator_coordinates)
        return (m, n) if self.relation is Relation.PARALLEL else (n, m)

    def design_vector(self, params: Mapping[str, ArrayLike]) -> NDArray[np.float64]:
        """Stack named design parameters into an array, filling defaults.

        Parameters
        ----------
        params : mapping of str to array_like
            Values broadcast against each other.

        Returns
        -------
        ndarray, shape (..., n_design)
        """
        return self._stack(params, self.design_parameters, "design parameter")

    def single_design(self, params: Mapping[str, float]) -> NDArray[np.float64]:
        """:meth:`design_vector` of one design, shape (n_design,); several values raise."""
        design = self.design_vector(params)
        if design.ndim != 1:
            raise ValueError(f"params must hold one value per parameter, got shape {design.shape[:-1]}")
        return design

    def pose_vector(self, poses: Mapping[str, ArrayLike]) -> NDArray[np.float64]:
        """Stack named pose coordinates into an array, shape (..., n_pose)."""
        return self._stack(poses, self.pose_coordinates, "pose coordinate")

    def _stack(
        self, values: Mapping[str, ArrayLike], coordinates: tuple[Coordinate, ...], what: str
    ) -> NDArray[np.float64]:
        names = [c.name for c in coordinates]
        for key in values:
            check_name(key, names, f"{what} of model {self.name!r}")
        columns: list[NDArray[np.float64] | np.float64] = []
        for coordinate in coordinates:
            if coordinate.name in values:
                columns.append(check_finite(values[coordinate.name], coordinate.name))
            elif coordinate.default is not None:
                columns.append(np.float64(coordinate.default))
            else:
                raise ValueError(f"model {self.name!r} needs {what} {coordinate.name!r}")
        if not columns:  # a model without parameters: one empty design
            return np.zeros(0)
        return np.stack(np.broadcast_arrays(*columns), axis=-1)

    # -- the matrix --------------------------------------------------------------
    def design_matrix(
        self, design: ArrayLike, poses: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
        """The design matrix at every (design, pose) pair.

        Parameters
        ----------
        design : array_like, shape (..., n_design)
            Design parameters in the order of :attr:`design_parameters`.
        poses : array_like, shape (..., n_pose)
            Poses in the order of :attr:`pose_coordinates`. The batch shapes of
            ``design`` and ``poses`` broadcast against each other.

        Returns
        -------
        matrix : ndarray, shape (..., rows, cols)
            ``rows, cols`` is :attr:`matrix_shape`.
        valid : ndarray of bool, shape (...)
            False where the pose is unreachable or the matrix undefined.
        """
        return self._design_matrix(*self.prepare(design, poses))

    def prepare(self, design: ArrayLike, poses: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Validate ``design`` and ``poses`` and broadcast them to one batch shape.

        Returns
        -------
        design : ndarray, shape (..., n_design)
        poses : ndarray, shape (..., n_pose)
            Read-only broadcast views with the same batch shape ``...``.
        """
        design = check_finite(design, "design", ndim=1)
        poses = check_finite(poses, "poses", ndim=1)
        for array, coordinates, label in (
            (design, self.design_parameters, "design"),
            (poses, self.pose_coordinates, "poses"),
        ):
            if array.shape[-1] != len(coordinates):
                names = ", ".join(c.name for c in coordinates)
                raise ValueError(
                    f"{label} must have {len(coordinates)} columns ({names}) for model "
                    f"{self.name!r}, got shape {array.shape}"
                )
        try:
            batch = np.broadcast_shapes(design.shape[:-1], poses.shape[:-1])
        except ValueError:
            raise ValueError(
                f"design batch shape {design.shape[:-1]} does not broadcast with poses batch "
                f"shape {poses.shape[:-1]}"
            ) from None
        return (
            np.broadcast_to(design, batch + design.shape[-1:]),
            np.broadcast_to(poses, batch + poses.shape[-1:]),
        )

    def compiled(self) -> tuple[Callable, NDArray[np.float64]] | None:
        """A compiled per-pair matrix function and its encoded options, or None.

        Returns
        -------
        (function, options) or None
            ``function(design, pose, options, out) -> valid`` is a Numba
            ``@njit`` function computing the same matrix as
            :meth:`design_matrix` for one design and one pose, writing it into
            ``out`` of shape :attr:`matrix_shape`. Optimisers use it to fuse the
            matrix with its singular values; a model without one (None, the
            default) is evaluated through :meth:`design_matrix` in NumPy.

        Notes
        -----
        Built-in and user kernels take the same fused pass, for any normalised
        matrix up to 7 x 7 (larger ones are evaluated in NumPy). A kernel defined
        at the top level of an importable module (``@njit(cache=True)``) is
        cached on disk across processes: the optimisers generate a small entry
        module for it (in ``isoscale/fused`` under ``$NUMBA_CACHE_DIR``,
        ``$XDG_CACHE_HOME`` or ``~/.cache``, the first writable), named by a
        hash of its module's source and of the modules of the helpers and
        constants it uses, so an edit there compiles a new one. A kernel
        defined in ``__main__`` or inside a function is compiled in each process.
        """
        return None

    # -- the picture --------------------------------------------------------------
    def geometry(self, design: ArrayLike, pose: ArrayLike) -> MechanismGeometry:
        """The mechanism's geometry at one pose, for drawing.

        Parameters
        ----------
        design : array_like, shape (n_design,)
            One design, in the order of :attr:`design_parameters` (see
            :meth:`design_vector` to build it from names).
        pose : array_like, shape (n_pose,)
            One pose, in the order of :attr:`pose_coordinates` (angles in degrees).

        Returns
        -------
        MechanismGeometry

        Raises
        ------
        NotImplementedError
            The base class does not know what a mechanism looks like: a model
            that wants to be drawn (``isoscale.plots.plot_mechanism``) overrides
            this method. The built-in models do.
        """
        raise NotImplementedError(
            f"model {self.name!r} ({type(self).__name__}) does not describe its geometry: "
            f"override geometry(design, pose) -> MechanismGeometry to draw it"
        )

    @property
    def draws_in_plane(self) -> bool:
        """Whether :meth:`geometry` draws this model in the plane (its class overrides it; a model
        drawn in the plane in some configurations only, such as ``legs``, says so here)."""
        return type(self).geometry is not Model.geometry

    def pose_enclosure(
        self, design: ArrayLike, lower: ArrayLike, upper: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_]]:
        """Entrywise bounds of the design matrix over pose boxes, for one design.

        Parameters
        ----------
        design : array_like, shape (n_design,)
        lower, upper : array_like, shape (k, n_pose)
            The corners of k pose boxes.

        Returns
        -------
        lo, hi : ndarray, shape (k, rows, cols)
            Every entry of the matrix at every pose of box j lies in ``[lo[j], hi[j]]``
            (for the exact real function: rounded outward).
        unbounded : ndarray of bool, shape (k,)
            Boxes where the matrix may not exist (no bound there: ``[-inf, inf]``).

        Raises
        ------
        NotImplementedError
            The model has neither this nor :meth:`compiled_enclosure` (which this calls box by
            box when a model has only that): a model that has one can have its GII certified
            over the continuous workspace (:func:`isoscale.certify_gii`).
        """
        enclosure = self.compiled_enclosure()
        if enclosure is None:
            raise NotImplementedError(f"model {self.name!r} has no pose_enclosure()")
        design = np.ascontiguousarray(design, dtype=float)
        lower = np.ascontiguousarray(lower, dtype=float)
        upper = np.ascontiguousarray(upper, dtype=float)
        shape = (len(lower), *self.matrix_shape)
        lo, hi, unbounded = np.empty(shape), np.empty(shape), np.zeros(len(lower), dtype=bool)
        for k in range(len(lower)):
            unbounded[k] = not enclosure(design, lower[k], upper[k], lo[k], hi[k])
        lo[unbounded], hi[unbounded] = -np.inf, np.inf
        return lo, hi, unbounded

    def compiled_enclosure(self) -> Callable | None:
        """The compiled twin of :meth:`pose_enclosure` for one box, or None (the default).

        ``function(design, lower, upper, out_lo, out_hi) -> bounded``, a Numba ``@njit``
        function writing the bounds of the matrix (shape :attr:`matrix_shape`) over the box;
        with :meth:`compiled` it gives :func:`isoscale.certify_gii` its compiled pass.
        """
        return None

    def design_enclosure(self) -> Callable | None:
        """A compiled enclosure of the design matrix over boxes of designs at one pose, or None.

        ``function(lower, upper, pose, options, out_lo, out_hi) -> status``, a Numba ``@njit``
        function (``options`` those of :meth:`compiled`) writing entrywise bounds of the matrix
        (shape :attr:`matrix_shape`) over every design ``lower <= design <= upper`` at ``pose``
        where the matrix exists, valid for the exact real function (rounded outward). Its status:
        1 (or True) with bounds written; 0 (or False) where it cannot bound them; -1 where no
        design of the box has a matrix at ``pose`` (each one's :meth:`compiled` kernel would
        return False there: the pose is out of its reach), which prunes the box whenever the
        incumbent is positive, as those designs would be culled one by one (so -1 must be
        certain, with a margin for the kernel's rounding). With it,
        :class:`~isoscale.optimizers.CellCulling` prunes
        whole boxes of designs (a normalised matrix of at most 7 x 7); parameters named in
        :attr:`single_valued_in_cells` are always single-valued in a cell.
        """
        return None

    #: Design parameters :meth:`design_enclosure` needs at one value: cells are split along them first.
    single_valued_in_cells: tuple[str, ...] = ()
    #: Whether method "auto" runs cell culling for this model (set where the benchmarks show it
    #: faster than per-design Culling); "cells" runs it for any model with a design enclosure.
    prefers_cells: bool = False
    #: The fewest designs at which method "auto" runs cell culling for a model that prefers it
    #: (below, the benchmarks measure Culling as fast: a cell's bounds pay on large design spaces).
    cells_from_designs: int = 0

    def spatial_geometry(self, design: ArrayLike, pose: ArrayLike) -> SpatialGeometry:
        """A spatial mechanism's geometry at one pose, for drawing in 3-D.

        Parameters
        ----------
        design : array_like, shape (n_design,)
        pose : array_like, shape (n_pose,)

        Returns
        -------
        SpatialGeometry

        Raises
        ------
        NotImplementedError
            A model drawn in 3-D (``isoscale.plots.plot_spatial_mechanism``) overrides this
            method; the built-in parallel robots do.
        """
        raise NotImplementedError(
            f"model {self.name!r} ({type(self).__name__}) does not describe a spatial geometry: "
            f"override spatial_geometry(design, pose) -> SpatialGeometry to draw it in 3-D"
        )

    def _geometry_inputs(
        self, design: ArrayLike, pose: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Validate one design, shape (n_design,), and one pose, shape (n_pose,)."""
        out = []
        for value, coordinates, label in (
            (design, self.design_parameters, "design"),
            (pose, self.pose_coordinates, "pose"),
        ):
            array = check_finite(value, label)
            if array.shape != (len(coordinates),):
                names = ", ".join(c.name for c in coordinates)
                raise ValueError(
                    f"{label} must have shape ({len(coordinates)},) ({names}) for model "
                    f"{self.name!r}, got shape {array.shape}"
                )
            out.append(array)
        return out[0], out[1]

    @abc.abstractmethod
    def _design_matrix(
        self, design: NDArray[np.float64], poses: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
        """Compute the matrix from validated float64 arrays of one batch shape.

        Parameters
        ----------
        design : ndarray, shape (..., n_design)
        poses : ndarray, shape (..., n_pose)

        Returns
        -------
        matrix : ndarray, shape (..., rows, cols)
        valid : ndarray of bool, shape (...)
        """


class ConfiguredModel(Model):
    """A model whose coordinates depend on its arguments: a joint table, a list of legs.

    Its class holds empty coordinates (so that the class itself can be listed and inspected);
    ``__init__`` sets the instance's with :meth:`_set_coordinates`, once it has read its arguments.
    """

    design_parameters: ClassVar[tuple[Coordinate, ...]] = ()
    pose_coordinates: ClassVar[tuple[Coordinate, ...]] = ()
    task_coordinates: ClassVar[tuple[Coordinate, ...]] = ()
    actuator_coordinates: ClassVar[tuple[Coordinate, ...]] = ()

    def _set_coordinates(
        self,
        design: Sequence[Coordinate],
        poses: Sequence[Coordinate],
        task: Sequence[Coordinate],
        actuators: Sequence[Coordinate],
    ) -> None:
        """Set this instance's design parameters, pose, task and actuator coordinates."""
        # (setattr: on the instance, they shadow the class's empty ones; mypy sees them as ClassVar.)
        for key, value in (
            ("design_parameters", design),
            ("pose_coordinates", poses),
            ("task_coordinates", task),
            ("actuator_coordinates", actuators),
        ):
            setattr(self, key, tuple(value))


def columns(array: NDArray[np.float64]) -> list[NDArray[np.float64]]:
    """Split the last axis of ``array`` into a list of arrays, one per column."""
    return list(np.moveaxis(array, -1, 0))
