"""Any parallel robot described by its legs: cranks, sliders and rods (3-RRR, 3-PRR, 6-RUS, 6-PUS, linear Deltas).

Each leg is an actuated joint that moves a point ``E_i`` and a rod of fixed length ``L_i`` from
``E_i`` to the platform point ``P_i = t + R p_i`` (spherical or universal joints at both ends,
revolute in the plane):

- a crank (``"R"``) of length ``c`` turning about the unit axis ``a_i`` through the base point
  ``b_i``: ``E_i - b_i`` has length ``c`` and is normal to ``a_i``, ``dE_i/dq_i = a_i x (E_i - b_i)``
  per radian;
- a slider (``"P"``) along the unit direction ``d_i`` from ``b_i``: ``E_i = b_i + q_i d_i``,
  ``dE_i/dq_i = d_i``;
- a rod whose length is the actuator (``"rod"``: UPS, RPR legs): ``E_i = b_i``, ``q_i = |P_i - b_i|``.

Differentiating ``|P_i - E_i| = L_i`` with ``s_i = P_i - E_i`` gives
``s_i . (v + w x R p_i) = (s_i . dE_i/dq_i) qdot_i``: row i of the inverse Jacobian (actuator
rates from the platform twist ``[v; w]`` at its origin) is

    ``[s_i^T, ((R p_i) x s_i)^T] / (s_i . dE_i/dq_i)``

(for a rod, ``s_i . dE_i/dq_i`` is read as ``|s_i|``: the row ``[u_i^T, ((R p_i) x u_i)^T]`` of
:mod:`isoscale.models.ups_legs`). The task keeps its columns; the parallel relation (eq. 9-12).

Of the two closures of a crank, ``"out"`` is the one whose crank points farther along the base
point's radial direction (from the z axis, within the crank's plane): the Delta's elbow-out;
in the plane, the elbow farther from the base origin. Where the rod points along that radius
both are as far out, and "out" would flip between them as the platform crosses it (a 3-RRR
with its platform points on the base points' radii, at its centred pose): ``"+"`` and ``"-"``
choose by the sign of ``s_i . dE_i/dq_i`` instead, the working mode, which only a singularity
changes. Of a slider's two, ``"+"`` is the larger ``q_i``. A pose where a leg cannot close or leaves its stroke or rod limits is unreachable; a
pose with ``s_i . dE_i/dq_i = 0`` is singular (both: no matrix there).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ...constraints import Expression
from ...numerics.scaling import Relation
from ..base import ConfiguredModel, Coordinate, MechanismGeometry, SpatialGeometry
from ..task_rows import TaskRows, read_task
from ..ups_legs import _is_name, _polygon, rotation_rpy
from . import layout
from .table import LegTable, read_legs

__all__ = ["LEGS_TASKS", "Legs"]

#: The named tasks of the model (a task may also be a list of rows).
LEGS_TASKS = ("spatial", "position", "planar")
_KINDS = {"rod": layout.ROD_LEG, "R": layout.CRANK_LEG, "P": layout.SLIDER_LEG}
#: What a picture calls each kind's actuated link.
_ACTUATED = {"R": "crank", "P": "slider", "rod": "leg"}

STUDY_CONTRACT = """\
[mechanism]
model = "legs"
task = "spatial"      # "spatial": poses x y z roll pitch yaw (deg, R = Rz(yaw) Ry(pitch) Rx(roll)),
                      #   task f_x f_y f_z tau_x tau_y tau_z (six legs or more);
                      # "position": poses x y z, the platform kept level (parallelograms or an
                      #   equivalent constraint), task f_x f_y f_z;
                      # "planar": poses x y theta, points [x, y], cranks about z, task f_x f_y tau_z;
                      # or a list of task rows, as for ups-legs: ["f_x", "f_y", "f_z", "tau_z"]
symmetry = 3          # optional: the legs given, copied N - 1 times turned by 360/N deg about z
legs = [
  { base = ["rb", 0, 0], platform = { radius = "rp", angle = "-spread / 2" },
    actuator = "R", axis = [0, 1, 0], crank = "crank", rod = "rod", branch = "out" },
  { base = [0.3, 0, 0], platform = [0.1, 0, 0], actuator = "P", direction = [0, 0, 1],
    rod = 0.4, stroke = [0, 0.5], branch = "+" },
  { base = [...], platform = [...], actuator = "rod", rod_min = 0.3, rod_max = "stroke" },
]
Each leg: base = b_i (base frame), platform = p_i (platform frame), as [x, y, z] ([x, y] in the
plane) or { radius, angle (deg), z }. actuator "R": a crank about the unit axis (normalised for
you) through b_i; crank = its length, rod = the rod's, zero = the direction of angle 0 (default:
radially outward), branch = "out" (the elbow farther out, default), "in", or "+" / "-" (the
sign of s_i . dE_i/dq_i: a working mode, for rods along the base radius). actuator "P": a
slider from b_i along direction, rod, optional stroke = [min, max] of its coordinate, branch =
"+" (the larger coordinate, default) or "-". actuator "rod": the rod's length is the actuator,
optional rod_min, rod_max. Every scalar is a number in the study's units, a quantity ("0.2 m",
"30 deg"), a [design] axis name ("-name": its negative) or an affine function of one
("spread / 2 - 60"). Row i of the inverse Jacobian: [s_i, (R p_i) x s_i] / (s_i . dE_i/dq_i),
s_i = P_i - E_i; a pose where a leg cannot close or leaves a limit is unreachable, one with
s_i . dE_i/dq_i = 0 singular. Actuators tau_i (cranks) or f_i (sliders, rods), in leg order
(with symmetry: the given legs, then their copies); the parallel relation (eq. 9-12).
"""


def _perpendicular(axis: NDArray[np.float64]) -> NDArray[np.float64]:
    """A unit vector normal to the unit ``axis`` (the kernel's basis of a crank's plane)."""
    helper = np.eye(3)[int(np.argmin(np.abs(axis)))]
    zero = helper - (helper @ axis) * axis
    return zero / np.linalg.norm(zero)


def _turn(vectors: NDArray[np.float64], angle: float) -> NDArray[np.float64]:
    """``vectors`` (..., 3) turned by ``angle`` (radians) about z."""
    c, s = math.cos(angle), math.sin(angle)
    x, y, z = vectors[..., 0], vectors[..., 1], vectors[..., 2]
    return np.stack([c * x - s * y, s * x + c * y, z], axis=-1)


def _dot(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.sum(a * b, axis=-1)


class Legs(ConfiguredModel):
    """A parallel robot from its legs: each a crank, a slider or a driven rod, then a rod to the platform.

    Parameters
    ----------
    legs : sequence of mapping
        One table per leg (see the module and :data:`STUDY_CONTRACT`): ``base``, ``platform``,
        ``actuator`` (``"R"``, ``"P"`` or ``"rod"``) and the actuator's keys.
    task : {"spatial", "position", "planar"} or list of str
        The task (its rows and poses, as for :class:`~isoscale.models.UpsLegs`); ``"planar"``:
        points ``[x, y]``, poses ``x y theta``, cranks about z.
    symmetry : int
        N: the given legs, then N - 1 copies turned by 360/N deg about z.

    Notes
    -----
    The design parameters are the names the entries use, in order of appearance: lengths, or
    angles for the angles of polar points.
    """

    name = "legs"
    summary = "any parallel robot from its legs: cranks, sliders, rods (3-RRR, 6-RUS, linear Deltas)"
    relation = Relation.PARALLEL
    options: ClassVar[dict[str, tuple[str, ...]]] = {"task": LEGS_TASKS}
    study_entries: ClassVar[tuple[str, ...]] = ("legs", "symmetry")
    study_contract = STUDY_CONTRACT

    def __init__(
        self,
        legs: Sequence[Mapping[str, Any]] = (),
        task: str | Sequence[str] = LEGS_TASKS[0],
        symmetry: int = 1,
        **options: str,
    ) -> None:
        self.task: TaskRows = read_task(task, names=LEGS_TASKS)
        super().__init__(**options)
        self.option_values: dict[str, Any] = {
            **self.option_values,
            "task": task if self.task.name is not None else list(task),
        }
        self.planar = self.task.name == "planar"
        self.tables, self.symmetry = read_legs(legs, symmetry, self.planar)
        self.count = len(self.tables) * self.symmetry
        rows = len(self.task.rows)
        if self.count < rows:
            copies = f" ({len(self.tables)} given x symmetry {self.symmetry})" if self.symmetry > 1 else ""
            raise ValueError(
                f"legs: {self.count} legs{copies} for a task of {rows} rows ({self.task.label}); "
                "each leg gives one row, so a task needs as many legs as rows at least"
            )
        names = self._read_names()
        self.kinds = [t.actuator for _ in range(self.symmetry) for t in self.tables]
        self._set_coordinates(
            design=[Coordinate(n, kind, minimum=low) for n, (kind, low) in names.items()],
            poses=self.task.pose_coordinates(),
            task=self.task.task_coordinates(),
            actuators=[
                Coordinate(f"tau{i + 1}", "torque", f"crank of leg {i + 1}")
                if kind == "R"
                else Coordinate(f"f{i + 1}", "force", f"{'slider' if kind == 'P' else 'rod'} of leg {i + 1}")
                for i, kind in enumerate(self.kinds)
            ],
        )
        self._bases = [(t.zero if t.zero is not None else _perpendicular(t.vector)) for t in self.tables]
        self._options = self._encode()

    def _read_names(self) -> dict[str, tuple[str, float | None]]:
        """Each design parameter's kind and least value, in order of appearance.

        A parameter is an angle where it is a polar point's angle, else a length; one that is
        only ever a crank or a rod itself (not a function of it) is a length of at least 0.
        """
        kinds: dict[str, str] = {}
        plain: dict[str, bool] = {}
        self._where: dict[str, str] = {}
        for i, table in enumerate(self.tables):
            for key, entry in table.entries():
                if entry.name is None:
                    continue
                polar = {"base[1]": table.base.polar, "platform[1]": table.platform.polar}
                kind = "angle" if polar.get(key, False) else "length"
                place = f"legs[{i}].{key}"
                if kinds.setdefault(entry.name, kind) != kind:
                    raise ValueError(
                        f"{place}: design parameter {entry.name!r} is an {kind} here and a "
                        f"{kinds[entry.name]} at {self._where[entry.name]}"
                    )
                self._where.setdefault(entry.name, place)
                itself = entry.factor == 1.0 and entry.offset == 0.0 and key in ("crank", "rod")
                plain[entry.name] = plain.get(entry.name, True) and itself
        return {name: (kind, 0.0 if plain[name] else None) for name, kind in kinds.items()}

    def _encode(self) -> NDArray[np.float64]:
        names = self.design_names
        header = [len(self.tables), self.symmetry, len(self.task.rows), *self.task.rows]
        records = []
        for table, zero in zip(self.tables, self._bases, strict=True):
            record = np.zeros(layout.RECORD)
            record[layout.KIND], record[layout.BRANCH] = _KINDS[table.actuator], table.branch
            for start, point in ((layout.BASE, table.base), (layout.PLATFORM, table.platform)):
                record[start] = 1.0 if point.polar else 0.0
                for j, entry in enumerate(point.entries):
                    record[start + 1 + 3 * j : start + 4 + 3 * j] = entry.encoded(names)
            record[layout.VECTOR : layout.VECTOR + 3] = table.vector
            record[layout.ZERO : layout.ZERO + 3] = zero
            record[layout.SIDE : layout.SIDE + 3] = np.cross(table.vector, zero)
            for start, entry in (
                (layout.CRANK, table.crank),
                (layout.ROD, table.rod),
                (layout.LOWER, table.lower),
                (layout.UPPER, table.upper),
            ):
                record[start : start + 3] = entry.encoded(names)
            records.append(record)
        return np.concatenate([np.array(header, dtype=float), *records])

    @classmethod
    def from_study(cls, entries: Mapping[str, Any], units: Any, folder: Any = None) -> Legs:
        """The legs of a study's ``[mechanism]``: quantities read in the study's units."""
        entries = dict(entries)
        legs = entries.get("legs")
        if isinstance(legs, list):
            entries["legs"] = [
                _converted(leg, f"legs[{i}]", units) if isinstance(leg, Mapping) else leg
                for i, leg in enumerate(legs)
            ]
        return cls(**entries)

    def study_entry(self, name: str) -> str | None:
        """The first leg entry naming design parameter ``name``: ``"legs[0].crank"``."""
        return self._where.get(name)

    def __repr__(self) -> str:
        copies = f" x {self.symmetry}" if self.symmetry > 1 else ""
        return f"Legs({len(self.tables)} legs{copies}, task={self.option_values['task']!r})"

    # -- the legs ----------------------------------------------------------------------------
    def full_poses(self, poses: NDArray[np.float64]) -> NDArray[np.float64]:
        """The poses as ``x y z roll pitch yaw``, the coordinates the task does not control 0."""
        return self.task.full_poses(poses)

    def closures(self, design: ArrayLike, poses: ArrayLike) -> dict[str, NDArray[np.float64]]:
        """Every leg closed at each pose.

        Parameters
        ----------
        design : array_like, shape (..., n_design)
        poses : array_like, shape (..., n_pose)

        Returns
        -------
        dict of ndarray
            Each shape (..., n, 3) in the base frame: ``base`` (b_i), ``platform`` (P_i),
            ``arm`` (R p_i), ``ends`` (E_i; b_i where a leg cannot close), ``rods``
            (s_i = P_i - E_i); each shape (..., n): ``drive`` (``s_i . dE_i/dq_i``, ``|s_i|`` for
            a rod), ``coordinate`` (the crank angle from its zero direction in degrees, the slider
            coordinate, the rod length; NaN where not closed), ``closed`` (bool: the leg closes
            within its limits).
        """
        design, poses = self.prepare(design, poses)
        names = self.design_names
        full = self.full_poses(poses)
        rotation = rotation_rpy(*np.deg2rad(np.moveaxis(full[..., 3:], -1, 0)))
        t = full[..., :3]
        parts: dict[str, list[NDArray[np.float64]]] = {
            k: [] for k in ("base", "platform", "arm", "ends", "rods", "drive", "coordinate", "closed")
        }
        for copy in range(self.symmetry):
            turn = 2.0 * math.pi * copy / self.symmetry
            for table, zero in zip(self.tables, self._bases, strict=True):
                leg = self._close(table, zero, turn, design, names, rotation, t)
                for key, value in leg.items():
                    parts[key].append(value)
        return {
            key: np.stack(values, axis=-1 if values[0].ndim == design.ndim - 1 else -2)
            for key, values in parts.items()
        }

    @staticmethod
    def _close(
        table: LegTable,
        zero: NDArray[np.float64],
        turn: float,
        design: NDArray[np.float64],
        names: Sequence[str],
        rotation: NDArray[np.float64],
        t: NDArray[np.float64],
    ) -> dict[str, NDArray[np.float64]]:
        """One leg closed at each (design, pose): the entries of :meth:`closures`."""
        b = _turn(table.base.value(design, names), turn)
        arm = np.einsum("...ij,...j->...i", rotation, _turn(table.platform.value(design, names), turn))
        w = t + arm - b
        lower, upper = table.lower.value(design, names), table.upper.value(design, names)
        with np.errstate(invalid="ignore", divide="ignore"):
            if table.actuator == "rod":
                length = np.linalg.norm(w, axis=-1)
                closed = (lower <= length) & (length <= upper) & (length > 0)
                end, drive, coordinate = b, length, length
            else:
                vector = _turn(table.vector, turn)
                rod = table.rod.value(design, names)
                if table.actuator == "R":
                    basis_zero = _turn(zero, turn)
                    side = np.cross(vector, basis_zero)
                    crank = table.crank.value(design, names)
                    radial = _radial_in_plane(b, vector, basis_zero)
                    offset, closed = _crank_elbow(
                        w, basis_zero, side, crank, rod, radial, vector, table.branch
                    )
                    drive = _dot(w - offset, np.cross(vector, offset))
                    # The angle from the zero direction: given (the kernel's basis), or radially outward.
                    reference = basis_zero if table.zero is not None else radial
                    coordinate = np.rad2deg(
                        np.arctan2(_dot(offset, np.cross(vector, reference)), _dot(offset, reference))
                    )
                else:
                    along = _dot(w, vector)
                    disc = along**2 - _dot(w, w) + rod**2
                    coordinate = along + table.branch * np.sqrt(disc)
                    closed = (disc >= 0) & (lower <= coordinate) & (coordinate <= upper)
                    offset = coordinate[..., None] * vector
                    drive = _dot(w - offset, vector)
                end = b + np.where(closed[..., None], offset, 0.0)
        closed = closed & (drive != 0)
        return {
            "base": b,
            "platform": t + arm,
            "arm": arm,
            "ends": end,
            "rods": t + arm - end,
            "drive": np.where(closed, drive, np.nan),
            "coordinate": np.where(closed, coordinate, np.nan),
            "closed": closed,
        }

    def inverse_kinematics(
        self, design: ArrayLike, poses: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
        """The actuator coordinates (crank angles in degrees, slider coordinates, rod lengths),
        shape (..., n), and where every leg closes, shape (...)."""
        legs = self.closures(design, poses)
        return legs["coordinate"], np.all(legs["closed"], axis=-1)

    def _design_matrix(
        self, design: NDArray[np.float64], poses: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
        legs = self.closures(design, poses)
        rods = legs["rods"]
        wrench = np.concatenate([rods, np.cross(legs["arm"], rods)], axis=-1)[..., list(self.task.rows)]
        valid = np.all(legs["closed"], axis=-1)
        with np.errstate(invalid="ignore", divide="ignore"):
            matrix = wrench / legs["drive"][..., None]
        return np.where(valid[..., None, None], matrix, 0.0), valid

    # -- pictures ----------------------------------------------------------------------------
    @property
    def draws_in_plane(self) -> bool:
        """A planar task is drawn in the plane (:meth:`geometry`), the others in 3-D."""
        return self.planar

    def _drawing(self, design: ArrayLike, pose: ArrayLike, dimension: int) -> dict[str, Any]:
        design, pose = self._geometry_inputs(design, pose)
        legs = self.closures(design, pose)
        base, platform, ends = legs["base"], legs["platform"], legs["ends"]
        full = self.full_poses(pose)
        rotation = rotation_rpy(*np.deg2rad(full[3:]))
        moved = [i for i, kind in enumerate(self.kinds) if kind != "rod"]
        # A picture in the plane draws its actuators as prismatic: a crank is a link there.
        cranks = [i for i, kind in enumerate(self.kinds) if kind == "R" and dimension == 2]
        actuated = [i for i in range(self.count) if i not in cranks]
        cut = slice(0, dimension)

        def segment(start: NDArray[np.float64], end: NDArray[np.float64]) -> NDArray[np.float64]:
            return np.stack([start, end])[:, cut]

        return {
            "links": [_polygon(base)[:, cut], _polygon(platform, rotation)[:, cut]]
            + [segment(ends[i], platform[i]) for i in moved]
            + [segment(base[i], ends[i]) for i in cranks],
            "actuators": [
                segment(base[i], platform[i] if self.kinds[i] == "rod" else ends[i]) for i in actuated
            ],
            "joints": np.vstack([base, ends[moved], platform])[:, cut],
            "end_point": full[:3][cut],
            "reachable": bool(np.all(legs["closed"])),
            "ground": base[:, cut],
            "labels": {
                "links": ["base", "platform"]
                + [f"rod {i + 1}" for i in moved]
                + [f"crank {i + 1}" for i in cranks],
                "actuators": [f"{_ACTUATED[self.kinds[i]]} {i + 1}" for i in actuated],
            },
        }

    def geometry(self, design: ArrayLike, pose: ArrayLike) -> MechanismGeometry:
        """A planar task's legs in the plane at one pose: base, platform, cranks or sliders, rods.

        A leg that cannot close is drawn from its base point; ``reachable`` is then False.
        """
        if not self.planar:
            raise NotImplementedError(
                f"task {self.task.label} is spatial: draw it with spatial_geometry (plot_spatial_mechanism)"
            )
        return MechanismGeometry(**self._drawing(design, pose, 2))

    def spatial_geometry(self, design: ArrayLike, pose: ArrayLike) -> SpatialGeometry:
        """The legs in 3-D at one pose (see :class:`~isoscale.models.base.SpatialGeometry`)."""
        return SpatialGeometry(**self._drawing(design, pose, 3))

    # Method "auto" keeps Culling (prefers_cells False): benchmarks/bench_legs_cells.py measures
    # cells slower on three of the four examples, shipped and at 10^6 designs (the linear Delta's
    # two parameters at 10^6 the exception); "cells" runs them on request.
    def design_enclosure(self):
        """The compiled enclosure of the rows over boxes of designs (:func:`.enclosures.legs_designs`)."""
        from .enclosures import legs_designs

        return legs_designs

    def compiled(self):
        from .kernel import legs

        return legs, self._options


def _crank_elbow(
    w: NDArray[np.float64],
    zero: NDArray[np.float64],
    side: NDArray[np.float64],
    crank: NDArray[np.float64],
    rod: NDArray[np.float64],
    radial: NDArray[np.float64],
    axis: NDArray[np.float64],
    branch: int,
) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """``E - b`` of a crank on its branch (as :func:`.kernel.crank_elbow`; ``radial`` from
    :func:`_radial_in_plane`), and where it closes."""
    a = 2.0 * crank * _dot(w, zero)
    bb = 2.0 * crank * _dot(w, side)
    k = _dot(w, w) + crank**2 - rod**2
    norm = np.hypot(a, bb)
    closed = (norm > 0) & (np.abs(k) <= norm)
    centre, half = np.arctan2(bb, a), np.arccos(np.clip(k / np.where(closed, norm, 1.0), -1.0, 1.0))

    def elbow(q: NDArray[np.float64]) -> NDArray[np.float64]:
        return (crank * np.cos(q))[..., None] * zero + (crank * np.sin(q))[..., None] * side

    plus, minus = elbow(centre + half), elbow(centre - half)

    def score(e: NDArray[np.float64]) -> NDArray[np.float64]:
        if abs(branch) == 2:
            return branch * _dot(w - e, np.cross(axis, e))
        return branch * _dot(e, radial)

    pick_minus = score(minus) > score(plus)
    return np.where(pick_minus[..., None], minus, plus), closed


def _radial_in_plane(
    b: NDArray[np.float64], axis: NDArray[np.float64], zero: NDArray[np.float64]
) -> NDArray[np.float64]:
    """The base point's radial direction within the crank's plane, or ``zero`` (as the kernel's)."""
    r = np.hypot(b[..., 0], b[..., 1])
    on_axis = r <= 1e-12 * (np.abs(b[..., 2]) + 1.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        rho = np.stack([b[..., 0] / r, b[..., 1] / r, np.zeros_like(r)], axis=-1)
    rho = rho - _dot(rho, axis)[..., None] * axis
    norm = np.linalg.norm(rho, axis=-1)
    flat = on_axis | ~(norm >= 1e-9)
    with np.errstate(invalid="ignore", divide="ignore"):
        rho = rho / norm[..., None]
    return np.where(flat[..., None], np.broadcast_to(zero, rho.shape), rho)


def _converted(leg: Mapping[str, Any], where: str, units: Any) -> dict[str, Any]:
    """A leg table with its quantities as numbers in the study's units (names and texts kept)."""

    def read(value: Any, place: str, kind: str) -> Any:
        if not isinstance(value, str) or _is_name(value.strip()):
            return value
        try:
            return units.convert(value, kind)
        except ValueError as error:
            try:  # an affine text of a design parameter, read by the leg table
                Expression(value, what=place)
            except ValueError:
                raise ValueError(f"{place}: {error}") from None
            return value

    out = dict(leg)
    for key in ("base", "platform"):
        point = leg.get(key)
        if isinstance(point, list):
            out[key] = [read(v, f"{where}.{key}[{j}]", "length") for j, v in enumerate(point)]
        elif isinstance(point, Mapping):
            out[key] = {
                k: read(v, f"{where}.{key}.{k}", "angle" if k == "angle" else "length")
                for k, v in point.items()
            }
    for key in ("crank", "rod", "rod_min", "rod_max"):
        if key in leg:
            out[key] = read(leg[key], f"{where}.{key}", "length")
    if isinstance(leg.get("stroke"), list):
        out["stroke"] = [read(v, f"{where}.stroke[{j}]", "length") for j, v in enumerate(leg["stroke"])]
    return out
