"""Serial arms from URDF files: the chain from a base link to a tip link (parsed with yourdfpy).

Each joint of the chain is a fixed transform (its ``<origin>``) followed by the motion about or
along its ``<axis>``: revolute and continuous joints turn, prismatic ones slide, fixed ones only
carry their transform. ``origins = { joint = [x, y, z] }`` replaces the translation of a joint's
origin, and any of its entries may name a design parameter (the link lengths a designer varies).
URDF lengths are metres and angles radians; here poses are in degrees and the study's length unit.
Joint limits make the poses outside them unreachable (within 1e-9 of the range: see
:func:`~isoscale.models.serial_chain.widened`). A mimic joint (``<mimic joint="leader" multiplier="m"
offset="c"/>``) follows its leader, ``m * q + c``: it is neither a pose coordinate nor an actuator,
and the leader's Jacobian column gains ``m`` times the mimic joint's own (the chain rule); a leader
outside the chain (the other finger of a gripper) is the chain's coordinate all the same. The
design matrix, its task rows and ``tool``/``torque_point`` are those of
:class:`~isoscale.models.serial_chain.SerialChain`.
"""

from __future__ import annotations

import io
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ...files import read_limited
from ...numerics.validation import did_you_mean
from ..base import Coordinate
from . import RELATIONS, TASKS, SerialChain, read_points, stack_frames, widened

__all__ = ["UrdfChain"]

#: What ``isoscale models urdf`` prints: the study-file contract.
STUDY_CONTRACT = """\
[mechanism]
model = "urdf"
file = "arm.urdf"            # relative to the study file; parsed with yourdfpy (pip install "isoscale[urdf]")
base = "base_link"           # the chain runs from this link ...
tip = "flange"               # ... to this one (every joint between them, in order)
origins = { elbow = [0, -0.05, "upper"] }   # replace joint origins' translations; a string names a [design] axis
task = "spatial"             # as serial-chain: "spatial", "position", "planar" or a list of rows
                             # in the order of S_T, e.g. ["f_x", "f_y", "f_z", "tau_z"]
tool = [0, 0, 0.1]           # the task point in the tip link frame (default: its origin)
torque_point = [0, 0, 0.2]   # optional, as serial-chain
relation = "force"           # or "velocity", as serial-chain
Joints: revolute and continuous (R), prismatic (P), fixed (no column); other types are refused.
URDF lengths are metres and angles radians: they are converted to the study's length unit and to
degrees. Workspace: joint space, one axis per movable joint but mimic joints, named as in the URDF
(degrees for R, the length unit for P); poses outside a joint's <limit> (by more than 1e-9 of its
range) are unreachable.
Mimic joints (<mimic joint="leader" multiplier="m" offset="c"/>) follow their leader, m * q + c: not
workspace axes nor actuators; the leader's column gains m times theirs, their own <limit> holds too.
A leader outside the chain (a gripper's other finger) is a workspace axis all the same; a mimic of a
mimic follows the first leader that is none.
Actuators (S_J order): tau_<joint> (torque) for R, f_<joint> (force) for P.
"""

_KINDS = {"revolute": "R", "continuous": "R", "prismatic": "P", "fixed": "F"}


def _load(path: Path) -> Any:
    try:
        import yourdfpy
    except ImportError:  # an optional extra
        raise ValueError('a URDF model needs yourdfpy: pip install "isoscale[urdf]"') from None
    try:  # (read here, with a bound: yourdfpy would open a FIFO or read a device without end)
        content = read_limited(path, "URDF file")
    except ValueError as error:
        raise ValueError(f"file: {error}") from None
    try:
        return yourdfpy.URDF.load(
            io.BytesIO(content),
            build_scene_graph=False,
            build_collision_scene_graph=False,
            load_meshes=False,
            mesh_dir=str(path.parent),
        )
    except Exception as error:  # yourdfpy raises several kinds for malformed files
        raise ValueError(
            f"file: {path.name!r} is not a readable URDF ({type(error).__name__}: {error})"
        ) from None


class UrdfChain(SerialChain):
    """A serial arm read from a URDF file, from ``base`` to ``tip``.

    Parameters
    ----------
    file : str or Path
        The URDF file.
    base, tip : str
        Link names: the chain is every joint from ``base`` down to ``tip``.
    origins : mapping of str to sequence of 3, optional
        New translations of joint origins (the study's length unit); a string
        entry names a design parameter.
    length_scale : float
        The study's length units per metre (URDF lengths are metres).
    tool, torque_point : array_like, shape (3,), optional
        In the tip link frame, the study's length unit; see :class:`SerialChain`.
    task : {"spatial", "position", "planar"} or sequence of str
        As :class:`SerialChain`'s: a named set or the rows, in the order of ``S_T``.
    """

    name = "urdf"
    summary = "serial arm from a URDF file: the joints from a base link to a tip link"
    options: ClassVar[dict[str, tuple[str, ...]]] = {"task": tuple(TASKS), "relation": tuple(RELATIONS)}
    study_entries = ("file", "base", "tip", "origins", "tool", "torque_point")
    study_contract = STUDY_CONTRACT

    def __init__(
        self,
        file: str | Path,
        base: str,
        tip: str,
        origins: Mapping[str, Any] | None = None,
        length_scale: float = 1.0,
        tool: ArrayLike | None = None,
        torque_point: ArrayLike | None = None,
        **options: Any,
    ) -> None:
        with np.errstate(all="ignore"):  # NaN or infinite angles warn in the parsing: refused below
            urdf = _load(Path(file))
        self.file = Path(file)
        self.records = self._chain(urdf, base, tip, dict(origins or {}), float(length_scale))
        movable = [r for r in self.records if r["type"] != "F"]
        if not movable:
            raise ValueError(f"the chain from {base!r} to {tip!r} in {self.file.name!r} has no movable joint")
        self.coordinates = self._couple(urdf, movable, float(length_scale))
        joints = [{"type": c["type"]} for c in self.coordinates]
        self.joint_names = tuple(c["name"] for c in self.coordinates)
        #: Each movable joint's column of the chain's Jacobian, as columns of the coordinates.
        self._coupling = np.zeros((len(movable), len(self.coordinates)))
        for j, record in enumerate(movable):
            self._coupling[j, record["leader"]] = record["factor"]
        # (The base class builds the coordinates from the hooks below, then checks a planar task.)
        super().__init__(joints, tool=tool, torque_point=torque_point, **options)

    def input_files(self) -> dict[str, Path]:
        """The URDF file, by its study key."""
        return {"the URDF file (mechanism.file)": self.file}

    def _design_coordinates(self) -> tuple[Coordinate, ...]:
        """The design parameters: the names ``origins`` uses, all lengths."""
        names = dict.fromkeys(v for r in self.records for v in r["xyz"] if isinstance(v, str))
        return tuple(Coordinate(n, "length") for n in names)

    def study_entry(self, name: str) -> str | None:
        """The first ``origins`` entry naming design parameter ``name``: ``"origins.elbow[2]"``."""
        for record in self.records:
            if name in record["xyz"]:
                return f"origins.{record['name']}[{record['xyz'].index(name)}]"
        return None

    def _joint_labels(self) -> tuple[tuple[str, str], ...]:
        """Per movable joint, its URDF name as the pose coordinate and ``_name`` as the actuator suffix."""
        return tuple((name, f"_{name}") for name in self.joint_names)

    @classmethod
    def from_study(cls, entries: Mapping[str, Any], units: Any, folder: Path | None = None) -> UrdfChain:
        """The arm of a study's ``[mechanism]``: the file relative to the study, lengths in its units."""
        entries = dict(entries)
        for key in ("file", "base", "tip"):
            if not isinstance(entries.get(key), str):
                raise ValueError(
                    f"{key} must be a string (a {'file name' if key == 'file' else 'link name'}), got {entries.get(key)!r}"
                )
        path = Path(entries.pop("file"))
        if not path.is_absolute() and folder is not None:
            path = Path(folder) / path
        origins = entries.pop("origins", {})
        if not isinstance(origins, Mapping):
            raise ValueError(f"origins must be a table of joint = [x, y, z], got {origins!r}")
        read = {}
        for joint, xyz in origins.items():
            if not isinstance(xyz, list) or len(xyz) != 3:
                raise ValueError(f"origins.{joint} must be [x, y, z], got {xyz!r}")
            try:
                read[joint] = [
                    v if isinstance(v, str) and v.isidentifier() else units.convert(v, "length") for v in xyz
                ]
            except ValueError as error:
                raise ValueError(f"origins.{joint}: {error}") from None
        read_points(entries, units, "the tip link frame")
        scale = units.convert("1 m", "length")
        return cls(file=path, origins=read, length_scale=scale, **entries)

    def _chain(
        self, urdf: Any, base: str, tip: str, origins: dict[str, Any], scale: float
    ) -> list[dict[str, Any]]:
        """The joint records from ``base`` to ``tip``: type, origin translation (numbers or names),
        origin rotation, axis and limits (degrees for R, the length unit for P)."""
        links = sorted(link.name for link in urdf.robot.links)
        for key, link in (("base", base), ("tip", tip)):
            if link not in links:
                raise ValueError(
                    f"{key}: no link {link!r} in {self.file.name!r}{did_you_mean(link, links)} "
                    f"(links: {', '.join(links)})"
                )
        parent_joint: dict[str, Any] = {}
        for joint in urdf.robot.joints:
            if joint.child in parent_joint:
                raise ValueError(
                    f"file: link {joint.child!r} of {self.file.name!r} has two parent joints, "
                    f"{parent_joint[joint.child].name!r} and "
                    f"{joint.name!r}: a closed loop, not a serial chain"
                )
            parent_joint[joint.child] = joint
        chain, link = [], tip
        while link != base:
            if link not in parent_joint:
                raise ValueError(f"tip: link {tip!r} is not below base link {base!r} in {self.file.name!r}")
            joint = parent_joint[link]
            chain.append(joint)
            link = joint.parent
            if len(chain) > len(urdf.robot.joints):
                raise ValueError(f"file: the joints above {tip!r} in {self.file.name!r} form a loop")
        chain.reverse()
        names = [j.name for j in chain]
        for joint in origins:
            if joint not in names:
                elsewhere = any(j.name == joint for j in urdf.robot.joints)
                raise ValueError(
                    f"origins.{joint}: "
                    + (
                        f"joint {joint!r} of {self.file.name!r} is not"
                        if elsewhere
                        else f"no joint {joint!r}"
                    )
                    + f" between {base!r} and {tip!r}{did_you_mean(joint, names)} (joints: {', '.join(names)})"
                )
        records = []
        for joint in chain:
            if joint.type not in _KINDS:
                raise ValueError(
                    f"file: joint {joint.name!r} of {self.file.name!r} is {joint.type!r}: only revolute, "
                    f"continuous, prismatic and fixed joints"
                )
            kind = _KINDS[joint.type]
            origin = np.eye(4) if joint.origin is None else np.asarray(joint.origin, dtype=float)
            self._check_finite(joint, origin)
            xyz: list[float | str] = [float(v) * scale for v in origin[:3, 3]]
            if joint.name in origins:
                xyz = list(origins[joint.name])
            axis = np.asarray(joint.axis if joint.axis is not None else [1.0, 0.0, 0.0], dtype=float)
            if kind != "F" and not np.linalg.norm(axis) > 0:
                raise ValueError(f"file: joint {joint.name!r} of {self.file.name!r} has a zero axis")
            records.append(
                {
                    "name": joint.name,
                    "type": kind,
                    "xyz": xyz,
                    "rotation": origin[:3, :3],
                    "axis": axis / (np.linalg.norm(axis) or 1.0),
                    "limits": _limits(joint, kind, scale),
                }
            )
        return records

    def _couple(self, urdf: Any, movable: list[dict[str, Any]], scale: float) -> list[dict[str, Any]]:
        """The chain's coordinates (its independent joints, and the leaders outside the chain of its
        mimic joints), with each movable record's ``leader`` (its coordinate), ``multiplier`` and
        ``offset`` (its value ``multiplier * q + offset`` in the chain's units: degrees for R, the
        length unit for P), ``factor`` (its column's share of its leader's, per radian for R and
        per length unit for P) and ``mimic`` (the leader's name and the URDF's multiplier and offset,
        or None)."""
        joints = {j.name: j for j in urdf.robot.joints}
        in_chain = {r["name"]: r for r in movable}
        unit = {"R": (180.0 / math.pi, 1.0), "P": (scale, scale)}  # (values, columns) per SI unit
        keys = []
        for record in movable:
            leader, m, c = self._leader(joints, record["name"])
            record["mimic"] = None if leader == record["name"] else (leader, m, c)
            kind = _KINDS[joints[leader].type]
            values, columns = unit[record["type"]][0] / unit[kind][0], unit[record["type"]][1] / unit[kind][1]
            record["multiplier"], record["offset"] = m * values, c * unit[record["type"]][0]
            record["factor"] = m * columns
            record["leader_name"] = leader
            keys.append(leader)
        # A coordinate's place: its joint's in the chain, or (a leader outside it) its first follower's.
        place: dict[str, int] = {}
        for k, (record, leader) in enumerate(zip(movable, keys, strict=True)):
            place.setdefault(leader, k)
            if leader == record["name"]:
                place[leader] = k
        coordinates = []
        for leader in sorted(place, key=place.__getitem__):
            if leader in in_chain:  # (a leader of the chain is independent: the last of its mimics)
                record = in_chain[leader]
                coordinates.append({"name": leader, "type": record["type"], "limits": record["limits"]})
            else:
                joint = joints[leader]
                kind = _KINDS[joint.type]
                self._check_finite(joint, np.eye(4))
                coordinates.append({"name": leader, "type": kind, "limits": _limits(joint, kind, scale)})
        index = {c["name"]: k for k, c in enumerate(coordinates)}
        for record in movable:
            record["leader"] = index[record.pop("leader_name")]
        return coordinates

    def _leader(self, joints: dict[str, Any], name: str) -> tuple[str, float, float]:
        """The joint that ``name`` follows, through mimics of mimics, and the multiplier and offset
        of ``name``'s value (URDF units): ``(name, 1, 0)`` for an independent joint."""
        multiplier, offset, seen = 1.0, 0.0, [name]
        joint = joints[name]
        while joint.mimic is not None:
            where = f"file: joint {joint.name!r} of {self.file.name!r} mimics"
            leader, m, c = joint.mimic.joint, joint.mimic.multiplier, joint.mimic.offset
            m, c = 1.0 if m is None else float(m), 0.0 if c is None else float(c)
            if not (math.isfinite(m) and math.isfinite(c)):
                raise ValueError(f"{where} {leader!r} with a NaN or infinite multiplier or offset")
            if leader not in joints:
                raise ValueError(
                    f"{where} {leader!r}, which is no joint of the file{did_you_mean(leader, list(joints))}"
                )
            if joints[leader].type not in ("revolute", "continuous", "prismatic"):
                raise ValueError(
                    f"{where} {leader!r}, a {joints[leader].type} joint: a leader turns or slides"
                )
            if leader in seen:
                raise ValueError(
                    f"{where} {leader!r}: the mimic joints {' -> '.join([*seen, leader])} form a loop"
                )
            multiplier, offset = multiplier * m, multiplier * c + offset
            seen.append(leader)
            joint = joints[leader]
        return joint.name, multiplier, offset

    def _check_finite(self, joint: Any, origin: NDArray[np.float64]) -> None:
        """Refuse a NaN or infinity in a joint's origin, axis or limits, naming the file and joint
        (it would otherwise surface in the search as non-finite matrices, naming neither)."""
        where = f"file: joint {joint.name!r} of {self.file.name!r}"
        if not np.isfinite(origin).all():  # (yourdfpy composes xyz and rpy: one NaN spoils all)
            raise ValueError(f"{where}: <origin> has a NaN or infinite xyz or rpy entry")
        if joint.axis is not None and not np.isfinite(np.asarray(joint.axis, dtype=float)).all():
            raise ValueError(f"{where}: <axis xyz> is not finite, got {np.asarray(joint.axis).tolist()}")
        limit = joint.limit
        for bound in ("lower", "upper"):
            value = None if limit is None else getattr(limit, bound)
            if value is not None and math.isnan(value):
                raise ValueError(f"{where}: <limit {bound}> is NaN")

    # -- kinematics ----------------------------------------------------------------
    def _encode(self) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
        # (the DH table of the base class is unused: the records are the chain)
        return np.zeros((0, 4)), np.zeros((0, 4), dtype=np.int64)

    def _translation(self, record: dict[str, Any], design: NDArray[np.float64]) -> NDArray[np.float64]:
        names = self.design_names
        parts = [
            design[..., names.index(v)] if isinstance(v, str) else np.full(design.shape[:-1], v)
            for v in record["xyz"]
        ]
        return np.stack(parts, axis=-1)

    def frames(self, design: ArrayLike, joints: ArrayLike) -> dict[str, NDArray[np.float64]]:
        """As :meth:`SerialChain.frames`, through the URDF transforms (``links``: the origin of
        every joint's child link, fixed joints included)."""
        design, joints = self._joint_values(design, joints)
        batch = joints.shape[:-1]
        rotation = np.broadcast_to(np.eye(3), (*batch, 3, 3)).copy()
        position = np.zeros((*batch, 3))
        axes, origins, links = [], [], [position.copy()]
        for record in self.records:
            position = position + np.einsum("...ij,...j->...i", rotation, self._translation(record, design))
            rotation = rotation @ record["rotation"]
            if record["type"] != "F":
                axis = rotation @ record["axis"]
                axes.append(axis)
                origins.append(position)
                q = record["multiplier"] * joints[..., record["leader"]] + record["offset"]
                if record["type"] == "R":
                    rotation = rotation @ _axis_rotation(record["axis"], np.deg2rad(q))
                else:
                    position = position + q[..., None] * axis
            links.append(position)
        return stack_frames(axes, origins, rotation, position, links)

    def _axis_types(self) -> NDArray[np.str_]:
        """The type of each movable joint of the chain, mimic joints included."""
        return np.array([r["type"] for r in self.records if r["type"] != "F"])

    def jacobian(self, design: ArrayLike, joints: ArrayLike) -> NDArray[np.float64]:
        """As :meth:`SerialChain.jacobian`: one column per coordinate, a leader's holding its mimic
        joints' columns times their multipliers (``frames``' axes: every movable joint)."""
        return super().jacobian(design, joints) @ self._coupling

    def mimic_joints(self) -> tuple[tuple[str, str, float, float], ...]:
        """Each mimic joint of the chain: its name, its leader's and its value's ``multiplier`` and
        ``offset`` (value = multiplier * leader + offset, degrees for R and the length unit for P)."""
        return tuple(
            (r["name"], self.joint_names[r["leader"]], r["multiplier"], r["offset"])
            for r in self.records
            if r["type"] != "F" and r["mimic"] is not None
        )

    def mimic_values(self, joints: ArrayLike) -> NDArray[np.float64]:
        """The values of the mimic joints (in :meth:`mimic_joints`' order) at ``joints``."""
        joints = np.asarray(joints, dtype=float)
        mimics = [r for r in self.records if r["type"] != "F" and r["mimic"] is not None]
        return (
            np.stack([r["multiplier"] * joints[..., r["leader"]] + r["offset"] for r in mimics], axis=-1)
            if mimics
            else np.zeros((*joints.shape[:-1], 0))
        )

    def limit_entry(self, k: int) -> str:
        """Where joint ``k``'s limits are written, for messages: its ``<limit>`` in the file."""
        return f"its <limit> in {self.file.name}"

    def joint_limits(self) -> tuple[tuple[float, float], ...]:
        """Each coordinate's ``<limit>`` (degrees for R, the length unit for P; infinite: none)."""
        return tuple(c["limits"] for c in self.coordinates)

    def _joints_at(
        self, design: NDArray[np.float64], poses: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
        """Joint-space poses, valid within every joint's limits (a mimic joint's too)."""
        valid = self._within_limits(poses)
        limits = [r["limits"] for r in self.records if r["type"] != "F" and r["mimic"] is not None]
        if limits:
            lower, upper = np.array([widened(*pair) for pair in limits]).T
            values = self.mimic_values(poses)
            valid = valid & np.all((values >= lower) & (values <= upper), axis=-1)
        return poses, valid

    def compiled(self):
        from .kernel import urdf_chain

        return urdf_chain, self.encoded_options()

    def design_enclosure(self):
        """The Jacobian's exact bounds over boxes of origin coordinates at one joint-space pose
        (:func:`.enclosures.urdf_chain_designs`)."""
        from .enclosures import urdf_chain_designs

        return urdf_chain_designs

    def encoded_options(self) -> NDArray[np.float64]:
        """The chain as the flat array :func:`.kernel.urdf_chain` reads."""
        # A leader outside the chain: a record of type 3 after the chain's, for its limits only.
        outside = [c for c in self.coordinates if c["name"] not in {r["name"] for r in self.records}]
        head = [len(self.records), len(self.task_rows.rows), *self._reference_point, *self.encoded_rows()[:6]]
        head[0] += len(outside)
        body: list[float] = []
        names = self.design_names
        for record in self.records:
            xyz = [0.0 if isinstance(v, str) else v for v in record["xyz"]]
            sources = [names.index(v) if isinstance(v, str) else -1 for v in record["xyz"]]
            body += [{"R": 0.0, "P": 1.0, "F": 2.0}[record["type"]], *xyz, *sources]
            body += [*np.ravel(record["rotation"]), *record["axis"], *widened(*record["limits"])]
            if record["type"] == "F":
                body += [-1.0, 0.0, 0.0, 0.0]
            else:
                body += [record["leader"], record["multiplier"], record["offset"], record["factor"]]
        for coordinate in outside:
            body += [3.0, 0.0, 0.0, 0.0, -1.0, -1.0, -1.0, *np.ravel(np.eye(3)), 0.0, 0.0, 0.0]
            body += [
                *widened(*coordinate["limits"]),
                self.joint_names.index(coordinate["name"]),
                1.0,
                0.0,
                0.0,
            ]
        return np.array(head + body, dtype=np.float64)


def _limits(joint: Any, kind: str, scale: float) -> tuple[float, float]:
    """A joint's ``<limit>`` in degrees (R) or the length unit (P); infinite: none."""
    if joint.type in ("revolute", "prismatic") and joint.limit is not None:
        to = math.degrees if kind == "R" else (lambda v: v * scale)
        lower, upper = joint.limit.lower, joint.limit.upper
        if lower is not None and upper is not None and lower < upper:
            return to(lower), to(upper)
    return -math.inf, math.inf


def _axis_rotation(axis: NDArray[np.float64], angle: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rotations by ``angle`` (radians, shape (...)) about the unit ``axis``: shape (..., 3, 3)."""
    kx, ky, kz = axis
    c, s = np.cos(angle)[..., None, None], np.sin(angle)[..., None, None]
    k = np.array([[0.0, -kz, ky], [kz, 0.0, -kx], [-ky, kx, 0.0]])
    return np.eye(3) + s * k + (1.0 - c) * (k @ k)
