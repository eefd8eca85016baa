"""Serial chains of any length from a Denavit-Hartenberg table (paper, section III, eq. 20-24).

A chain is a list of joints, base to tip, each revolute ("R": the joint variable
adds to ``theta``) or prismatic ("P": it adds to ``d``), with the entries ``a``,
``alpha``, ``d``, ``theta`` of the standard (``"dh"``) or modified (``"mdh"``,
Craig) convention, as in the Robotics Toolbox for Python. Any entry may name a
design parameter instead of giving a number. The design matrix is the geometric
Jacobian of the task point in the base frame, rows ``[v_x v_y v_z w_x w_y w_z]``
(those the task keeps), one column per joint; the relation is serial (eq. 28-30).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ...numerics.scaling import Relation
from ...numerics.validation import check_finite
from ..base import ConfiguredModel, Coordinate
from ..task_rows import FORCE_ROWS, NAMED_TASKS, VELOCITY_ROWS, TaskRows, read_task

__all__ = ["JOINT_ENTRIES", "LIMIT_TOLERANCE", "TASKS", "ChainJoint", "SerialChain", "widened"]

#: The entries of a joint, in the order of the encoded table: lengths a, d; angles alpha, theta (deg).
JOINT_ENTRIES = ("a", "alpha", "d", "theta")
_ENTRY_KINDS = {"a": "length", "alpha": "angle", "d": "length", "theta": "angle"}

#: The named tasks' rows and task coordinates, and their task-space pose coordinates (kept for the
#: parallel models that import them; :mod:`..task_rows` is the one definition).
TASKS: dict[str, tuple[tuple[int, ...], tuple[Coordinate, ...]]] = {
    name: (rows, TaskRows(rows, name).task_coordinates()) for name, rows in NAMED_TASKS.items()
}
TASK_POSES: dict[str, tuple[Coordinate, ...]] = {
    name: TaskRows(rows, name).pose_coordinates() for name, rows in NAMED_TASKS.items()
}
#: Joint limits hold within this fraction of the joint's range (as constraints do): a URDF limit
#: written as pi/2 to 11 decimals admits 90 deg.
LIMIT_TOLERANCE = 1e-9
CONVENTIONS = ("dh", "mdh")
RELATIONS = {"force": Relation.SERIAL, "velocity": Relation.VELOCITY}


#: What ``isoscale models serial-chain`` prints: the study-file contract.
STUDY_CONTRACT = """\
[mechanism]
model = "serial-chain"
convention = "dh"        # "dh": standard Denavit-Hartenberg, Rz(theta) Tz(d) Tx(a) Rx(alpha);
                         # "mdh": modified (Craig), Rx(alpha) Tx(a) Rz(theta) Tz(d)
task = "spatial"         # rows kept of [v_x v_y v_z w_x w_y w_z] and the task coordinates:
                         # "spatial": f_x f_y f_z tau_x tau_y tau_z; "position": f_x f_y f_z;
                         # "planar": f_x f_y tau_z (every R axis along base z, every P axis in x-y);
                         # or any rows in the order of S_T: task = ["f_x", "f_y", "f_z", "tau_z"]
                         # (a SCARA; v_x ... w_z with relation = "velocity"; no planarity check)
tool = [0, 0, 0.1]       # the task point in the last link frame (default: its origin)
torque_point = [0, 0, 0.3]   # optional: torques are about this point of the last link frame;
                             # S'_R gains the block [c - p]_x R (eq. 20), c - p at each pose
joints = [               # base to tip
  { type = "R", d = 0.6718, alpha = 90 },            # R: the joint variable adds to theta
  { type = "R", a = "a2" },                          # a string names a [design] axis
  { type = "P", theta = 90, a = 0.05, alpha = -90 }, # P: the joint variable adds to d
]
Joint entries: type ("R" or "P"), a and d (lengths), alpha and theta (degrees); missing ones are 0;
numbers are in the study's units, quantities ("0.2 m", "90 deg") are converted.
qlim = [min, max] (optional): the joint's range (degrees for R, the length unit for P); a pose that
needs the joint beyond it (by more than 1e-9 of the range) is unreachable.
Design parameters: the names the joint entries use (a [design] axis that no entry uses is an error).
Workspace: joint space, axes q1 ... qn (degrees for R, the length unit for P).
Actuators (S_J order): tau_i (torque) for a revolute joint i, f_i (force) for a prismatic one.
The design matrix is the geometric Jacobian of the task point (per radian), task rows x joints;
the relation is serial (eq. 28-30): Jhat^T = S_J^-1 J^T S_T. For a redundant (more joints than task
rows) or deficient chain Jhat is not square: the GII uses its min(n, m)-th singular value.
[task] max: one entry per task row; rotation: a 3 x 3 rotation (both blocks, eq. 20) or a full matrix.
relation = "velocity" (default "force") rates velocities instead (eq. 1): Jhat = S_T^-1 J S_J with
task coordinates v_x v_y v_z w_x w_y w_z (m/s, rad/s: quantities such as "90 deg/s" convert) and
actuators qd_i, the maximum joint rates.
Poses in task space: poses = "task" and seed = [q1, ..., qn]; see the README for the branch rule.
The pose coordinates are those the task's rows control, in the order x y z roll pitch yaw (f_x or
v_x controls x, ..., tau_z or w_z yaw; theta for "planar"): ["f_x", "f_y", "f_z", "tau_z"] has
poses x, y, z, yaw. The others are free: the inverse kinematics leaves them to its minimum-norm
steps. Rotation rows with task-space poses: none, tau_z alone (yaw = atan2(R10, R00), the turn
about the base z) or all three; joint-space poses take any rows.
"""


@dataclass(frozen=True)
class ChainJoint:
    """One joint of a chain: its type and its four entries (a number, or a design parameter's name)."""

    type: str
    a: float | str = 0.0
    alpha: float | str = 0.0
    d: float | str = 0.0
    theta: float | str = 0.0
    qlim: tuple[float, float] | None = None


def widened(lower: float, upper: float) -> tuple[float, float]:
    """A joint's limits widened by :data:`LIMIT_TOLERANCE` of its range (infinite ones unchanged)."""
    slack = LIMIT_TOLERANCE * (upper - lower) if math.isfinite(upper - lower) else 0.0
    return lower - slack, upper + slack


def _limits(value: Any, where: str) -> tuple[float, float]:
    """A joint's ``qlim``: two finite numbers, min <= max."""
    if (
        not isinstance(value, (list, tuple))
        or len(value) != 2
        or any(isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) for v in value)
    ):
        raise ValueError(f"{where}.qlim must be [min, max], two finite numbers, got {value!r}")
    lower, upper = float(value[0]), float(value[1])
    if lower > upper:
        raise ValueError(f"{where}.qlim: min {lower:g} is greater than max {upper:g}, got {value!r}")
    return lower, upper


def _joint(entry: Any, index: int) -> ChainJoint:
    where = f"joints[{index}]"
    if isinstance(entry, ChainJoint):
        return entry
    if not isinstance(entry, Mapping):
        raise ValueError(f'{where} must be a table like {{ type = "R", a = 0.4 }}, got {entry!r}')
    unknown = [key for key in entry if key not in ("type", *JOINT_ENTRIES, "qlim")]
    if unknown:
        raise ValueError(
            f"{where}.{unknown[0]}: unknown entry (a joint has type, {', '.join(JOINT_ENTRIES)}, qlim)"
        )
    if "type" not in entry:
        raise ValueError(f'{where}.type: missing ("R" for revolute or "P" for prismatic)')
    kind = entry["type"]
    if kind not in ("R", "P"):
        raise ValueError(f'{where}.type must be "R" (revolute) or "P" (prismatic), got {kind!r}')
    values: dict[str, float | str] = {}
    for key in JOINT_ENTRIES:
        value = entry.get(key, 0.0)
        if isinstance(value, str):
            if not value.isidentifier():
                raise ValueError(f"{where}.{key}: {value!r} is not a design parameter name")
        elif isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise ValueError(
                f"{where}.{key} must be a finite number or a design parameter name, got {value!r}"
            )
        values[key] = value if isinstance(value, str) else float(value)
    qlim = None if entry.get("qlim") is None else _limits(entry["qlim"], where)
    return ChainJoint(kind, **values, qlim=qlim)


def _point(value: Any, name: str) -> NDArray[np.float64]:
    array = np.asarray(value, dtype=float) if value is not None else np.zeros(3)
    if array.shape != (3,) or not np.isfinite(array).all():
        raise ValueError(f"{name} must be a point [x, y, z] in the last link frame, got {value!r}")
    return array


def read_points(entries: dict[str, Any], units: Any, frame: str) -> None:
    """Read a study's ``tool`` and ``torque_point`` (in ``frame``) in its length unit, in place."""
    for key in ("tool", "torque_point"):
        if key in entries:
            value = entries[key]
            if not isinstance(value, list) or len(value) != 3:
                raise ValueError(f"{key} must be a point [x, y, z] in {frame}, got {value!r}")
            try:
                entries[key] = [units.convert(v, "length") for v in value]
            except ValueError as error:
                raise ValueError(f"{key}: {error}") from None


class SerialChain(ConfiguredModel):
    """A serial arm from its Denavit-Hartenberg table, any number of R and P joints.

    Parameters
    ----------
    joints : sequence of mapping or ChainJoint
        Base to tip: ``{"type": "R" | "P", "a": ..., "alpha": ..., "d": ..., "theta": ...}``
        (lengths in the study's unit, angles in degrees, missing entries 0; a
        string names a design parameter).
    convention : {"dh", "mdh"}
        Standard DH, each joint ``Rz(theta) Tz(d) Tx(a) Rx(alpha)`` about the
        previous frame's z; or modified DH (Craig), ``Rx(alpha) Tx(a) Rz(theta) Tz(d)``.
    task : {"spatial", "position", "planar"} or sequence of str
        The task rows: ``f_x f_y f_z tau_x tau_y tau_z``; ``f_x f_y f_z``; ``f_x f_y tau_z``
        (for a chain that moves in the base x-y plane: checked); or a list of rows in the order
        of ``S_T``, such as ``["f_x", "f_y", "f_z", "tau_z"]`` (``v_x ... w_z`` for velocities),
        read by :func:`~isoscale.models.task_rows.read_task`.
    tool : array_like, shape (3,), optional
        The task point in the last link frame (default: its origin).
    torque_point : array_like, shape (3,), optional
        A point in the last link frame about which the task's torques are
        specified (default: the tool point). The task wrench ``(f, tau_c)`` at
        ``c`` is ``(f, tau_c + (c - p) x f)`` at the tool point ``p``: the
        off-diagonal block ``[c - p]_x R`` of ``S'_R`` (eq. 20), evaluated at
        each pose. The design matrix is then the Jacobian of ``c``.

    Notes
    -----
    Poses are joint values ``q1 ... qn`` (degrees for R, lengths for P). For a
    revolute joint, a column is ``(z x (p - o), z)``, for a prismatic one
    ``(z, 0)``, with ``z`` the joint axis and ``o`` a point on it in the base
    frame and ``p`` the task point; velocities are per radian, so a torque
    column carries force x length.
    """

    name = "serial-chain"
    summary = "serial arm from a Denavit-Hartenberg table: any number of R and P joints"
    relation = Relation.SERIAL
    options: ClassVar[dict[str, tuple[str, ...]]] = {
        "convention": CONVENTIONS,
        "task": tuple(TASKS),
        "poses": ("joint", "task"),
        "relation": tuple(RELATIONS),
    }
    study_entries: ClassVar[tuple[str, ...]] = ("joints", "tool", "torque_point", "seed")
    study_contract = STUDY_CONTRACT

    def __init__(
        self,
        joints: Sequence[Mapping[str, Any] | ChainJoint] = (),
        tool: ArrayLike | None = None,
        torque_point: ArrayLike | None = None,
        seed: ArrayLike | None = None,
        **options: Any,
    ) -> None:
        # The task is a name or a list of rows: read by read_task, not checked as a string choice.
        task_value = options.pop("task", "spatial")
        super().__init__(**options)
        velocity = self.option_values.get("relation", "force") == "velocity"
        self.task_rows = read_task(task_value, velocity, key="task")
        self.option_values["task"] = (
            task_value if isinstance(task_value, str) else [str(row) for row in task_value]
        )
        if isinstance(joints, (str, Mapping)) or not isinstance(joints, Sequence) or not joints:
            raise ValueError(f"joints must be a non-empty list of joint tables, got {joints!r}")
        self.joints = tuple(_joint(entry, k) for k, entry in enumerate(joints))
        self.tool = _point(tool, "tool")
        task = self.task_rows
        family = VELOCITY_ROWS if velocity else FORCE_ROWS
        label = task.name or "[" + ", ".join(family[r] for r in task.rows) + "]"
        self._task_label = label
        if torque_point is not None and not task.has_torques:
            raise ValueError(
                f"torque_point needs a task with a torque row (tau_x, tau_y or tau_z; 'spatial' or "
                f"'planar'), got task {label}"
            )
        self.torque_point = None if torque_point is None else _point(torque_point, "torque_point")
        design = self._design_coordinates()
        labels = self._joint_labels()
        joint_coordinates = tuple(
            Coordinate(pose, "angle" if j.type == "R" else "length")
            for (pose, _), j in zip(labels, self.joints, strict=True)
        )
        self.task_space = self.option_values.get("poses") == "task"
        if self.task_space:
            if len(self.joints) < len(task.rows):
                raise ValueError(
                    f"task-space poses need at least as many joints as task coordinates: {len(self.joints)} "
                    f"joints for the {len(task.rows)} of task {label}"
                )
            if task.task_space_rotation is None:
                kept = ", ".join(family[r] for r in task.pose_rows if r >= 3)
                raise ValueError(
                    f"task {label}: task-space poses need the task's {'rotation' if velocity else 'torque'} "
                    f"rows to be none, {family[5]} alone (the pose's yaw) or all three "
                    f"{' '.join(family[3:])} (roll pitch yaw), got {kept}; joint-space poses "
                    f"(poses = 'joint') take any rows"
                )
            if seed is None:
                raise ValueError(
                    "task-space poses need seed = [q1, ..., qn]: the joint values (degrees for R) whose "
                    "branch the inverse kinematics follows"
                )
        if seed is not None:
            seed = np.asarray(seed, dtype=float)
            if seed.shape != (len(self.joints),) or not np.isfinite(seed).all():
                raise ValueError(
                    f"seed must hold one finite joint value per joint ({len(self.joints)}), got {seed!r}"
                )
        self.seed = np.zeros(len(self.joints)) if seed is None else seed
        self.relation = RELATIONS[self.option_values.get("relation", "force")]  # type: ignore[misc]
        self._set_coordinates(
            design=design,
            poses=task.pose_coordinates() if self.task_space else joint_coordinates,
            task=task.task_coordinates(velocity),
            actuators=tuple(
                self._actuator(suffix, j.type, velocity)
                for (_, suffix), j in zip(labels, self.joints, strict=True)
            ),
        )
        self._table, self._sources = self._encode()
        #: Cell culling's enclosure is exact in the lengths at one value of every angle parameter.
        self.single_valued_in_cells = tuple(c.name for c in design if c.kind == "angle")
        if task.name == "planar":
            self._check_planar()

    def _design_coordinates(self) -> tuple[Coordinate, ...]:
        """The design parameters: the names the joint table uses, lengths or angles."""
        names: dict[str, str] = {}
        for k, joint in enumerate(self.joints):
            for key in JOINT_ENTRIES:
                value = getattr(joint, key)
                if isinstance(value, str):
                    kind = _ENTRY_KINDS[key]
                    if names.setdefault(value, kind) != kind:
                        raise ValueError(
                            f"joints[{k}].{key}: design parameter {value!r} is used both as a length and an angle"
                        )
        return tuple(Coordinate(n, kind) for n, kind in names.items())

    def study_entry(self, name: str) -> str | None:
        """The first joint entry naming design parameter ``name``: ``"joints[1].a"``."""
        for k, joint in enumerate(self.joints):
            for key in JOINT_ENTRIES:
                if getattr(joint, key) == name:
                    return f"joints[{k}].{key}"
        return None

    def _joint_labels(self) -> tuple[tuple[str, str], ...]:
        """Per joint, its pose coordinate's name and its actuator's suffix: ``q1`` and ``1``, ..."""
        return tuple((f"q{k + 1}", f"{k + 1}") for k in range(len(self.joints)))

    @property
    def _reference_point(self) -> NDArray[np.float64]:
        """The point of the last link frame whose Jacobian is the design matrix."""
        return self.tool if self.torque_point is None else self.torque_point

    @classmethod
    def from_study(cls, entries: Mapping[str, Any], units: Any, folder: Any = None) -> SerialChain:
        """The chain of a study's ``[mechanism]``: quantities ("0.4 m", "90 deg") read in the study's units."""
        entries = dict(entries)
        joints = entries.pop("joints", None)
        if not isinstance(joints, list) or not joints:
            raise ValueError(f"joints must be a non-empty list of joint tables, got {joints!r}")
        read = []
        for k, joint in enumerate(joints):
            if not isinstance(joint, Mapping):
                raise ValueError(f'joints[{k}] must be a table like {{ type = "R", a = 0.4 }}, got {joint!r}')
            converted = dict(joint)
            for key in JOINT_ENTRIES:
                value = joint.get(key)
                if value is None or (isinstance(value, str) and value.isidentifier()):
                    continue
                try:
                    converted[key] = units.convert(value, _ENTRY_KINDS[key])
                except ValueError as error:
                    raise ValueError(f"joints[{k}].{key}: {error}") from None
            qlim = joint.get("qlim")
            if isinstance(qlim, list) and len(qlim) == 2:  # (other shapes: refused by _limits)
                kind = "angle" if joint.get("type") == "R" else "length"
                try:
                    converted["qlim"] = [units.convert(v, kind) if isinstance(v, str) else v for v in qlim]
                except ValueError as error:
                    raise ValueError(f"joints[{k}].qlim: {error}") from None
            read.append(converted)
        if "seed" in entries:
            value = entries["seed"]
            if not isinstance(value, list) or len(value) != len(read):
                raise ValueError(f"seed must hold one joint value per joint ({len(read)}), got {value!r}")
            try:
                entries["seed"] = [
                    units.convert(v, "angle" if joint.get("type") == "R" else "length")
                    for v, joint in zip(value, read, strict=True)
                ]
            except ValueError as error:
                raise ValueError(f"seed: {error}") from None
        read_points(entries, units, "the last link frame")
        return cls(joints=read, **entries)

    @staticmethod
    def _actuator(suffix: str, kind: str, velocity: bool) -> Coordinate:
        """The S_J coordinate of a joint: its torque or force, or its rate (``qd``) for velocities."""
        if velocity:
            return Coordinate(f"qd{suffix}", "angular_velocity" if kind == "R" else "velocity")
        return Coordinate(f"tau{suffix}", "torque") if kind == "R" else Coordinate(f"f{suffix}", "force")

    def __repr__(self) -> str:
        kinds = "".join(j.type for j in self.joints)
        return f"{type(self).__name__}({kinds}, task={self._task_label!r})"

    # -- the table -----------------------------------------------------------------
    def _encode(self) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
        """Constant entries (n, 4) (angles in radians) and the design column of each (-1: constant)."""
        names = self.design_names
        table = np.zeros((len(self.joints), 4))
        sources = np.full((len(self.joints), 4), -1, dtype=np.int64)
        for k, joint in enumerate(self.joints):
            for e, key in enumerate(JOINT_ENTRIES):
                value = getattr(joint, key)
                if isinstance(value, str):
                    sources[k, e] = names.index(value)
                else:
                    table[k, e] = math.radians(value) if _ENTRY_KINDS[key] == "angle" else value
        return table, sources

    def _entries(self, design: NDArray[np.float64]) -> NDArray[np.float64]:
        """The table at each design, shape (..., n, 4), angles in radians."""
        table = np.broadcast_to(self._table, (*design.shape[:-1], *self._table.shape)).copy()
        for k, e in zip(*np.nonzero(self._sources >= 0), strict=True):
            value = design[..., self._sources[k, e]]
            table[..., k, e] = np.deg2rad(value) if e in (1, 3) else value
        return table

    def _check_planar(self) -> None:
        rng = np.random.default_rng(0)
        design = rng.uniform(0.5, 2.0, (16, len(self.design_names)))
        for k, coordinate in enumerate(self.design_parameters):
            if coordinate.kind == "angle":
                design[:, k] = rng.uniform(-180.0, 180.0, 16)
        joints = rng.uniform(-180.0, 180.0, (16, len(self.joints)))
        frames = self.frames(design, joints)
        axes = frames["axes"]
        kinds = self._axis_types()
        revolute_ok = np.allclose(np.abs(axes[..., kinds == "R", 2]), 1.0, atol=1e-9)
        prismatic_ok = np.allclose(axes[..., kinds == "P", 2], 0.0, atol=1e-9)
        if not (revolute_ok and prismatic_ok):
            raise ValueError(
                "task 'planar' needs a chain that moves in the base x-y plane: every revolute axis "
                "along the base z and every prismatic axis in the x-y plane (check the alpha entries)"
            )

    # -- kinematics ----------------------------------------------------------------
    def frames(self, design: ArrayLike, joints: ArrayLike) -> dict[str, NDArray[np.float64]]:
        """Joint axes, points on them and the end frame, for designs and joint values.

        Parameters
        ----------
        design : array_like, shape (..., n_design)
        joints : array_like, shape (..., n_joints)
            Joint values: degrees for R, lengths for P.

        Returns
        -------
        dict
            ``axes`` and ``origins``: shape (..., n_joints, 3), each joint's axis
            and a point on it; ``rotation``: shape (..., 3, 3) and ``position``:
            shape (..., 3), the last link frame; ``links``: shape (..., n_joints + 1, 3),
            the frame origins from the base to the tip (for drawing). All in the base frame.
        """
        design, joints = self._joint_values(design, joints)
        entries = self._entries(design)
        batch = joints.shape[:-1]
        rotation = np.broadcast_to(np.eye(3), (*batch, 3, 3)).copy()
        position = np.zeros((*batch, 3))
        axes, origins, links = [], [], [position.copy()]
        modified = self.option_values["convention"] == "mdh"
        for k, joint in enumerate(self.joints):
            a, alpha, d, theta = np.moveaxis(entries[..., k, :], -1, 0)
            q = joints[..., k]
            if joint.type == "R":
                theta = theta + np.deg2rad(q)
            else:
                d = d + q
            if modified:  # Rx(alpha) Tx(a), then the joint acts along the new z
                position = position + a[..., None] * rotation[..., :, 0]
                rotation = rotation @ _rot_x(alpha)
                axes.append(rotation[..., :, 2])
                origins.append(position)
                rotation = rotation @ _rot_z(theta)
                position = position + d[..., None] * rotation[..., :, 2]
            else:  # the joint acts along the previous z, then Rz(theta) Tz(d) Tx(a) Rx(alpha)
                axes.append(rotation[..., :, 2])
                origins.append(position)
                position = position + d[..., None] * rotation[..., :, 2]
                rotation = rotation @ _rot_z(theta)
                position = position + a[..., None] * rotation[..., :, 0]
                rotation = rotation @ _rot_x(alpha)
            links.append(position)
        return stack_frames(axes, origins, rotation, position, links)

    def chain_points(self, design: ArrayLike, joints: ArrayLike) -> dict[str, NDArray[np.float64]]:
        """The chain at one pose, for drawing in 3-D (see :func:`isoscale.plots.plot_chain`).

        Parameters
        ----------
        design : array_like, shape (n_design,)
        joints : array_like, shape (n_joints,)

        Returns
        -------
        dict
            ``links``: shape (n_joints + 2, 3), the frame origins from the base to
            the last link, then the tool point; ``joints``: shape (n_joints, 3),
            points on the joint axes; ``axes``: shape (n_joints, 3), their
            directions; ``revolute``: shape (n_joints,), bool.
        """
        frames = self.frames(np.asarray(design, float)[None], np.asarray(joints, float)[None])
        tool = frames["position"][0] + frames["rotation"][0] @ self.tool
        return {
            "links": np.vstack([frames["links"][0], tool[None]]),
            "joints": frames["origins"][0],
            "axes": frames["axes"][0],
            "revolute": self._axis_types() == "R",
        }

    def _axis_types(self) -> NDArray[np.str_]:
        """The type ("R" or "P") of each joint whose axis :meth:`frames` gives: every joint here
        (a URDF chain adds its mimic joints)."""
        return np.array([j.type for j in self.joints])

    def _joint_values(
        self, design: ArrayLike, joints: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``design`` and joint values (not poses: the two differ for task-space poses), broadcast."""
        design = check_finite(design, "design", ndim=1)
        joints = check_finite(joints, "joints", ndim=1)
        if design.shape[-1] != len(self.design_names) or joints.shape[-1] != len(self.joints):
            raise ValueError(
                f"design must have {len(self.design_names)} columns and joints {len(self.joints)}, "
                f"got shapes {design.shape} and {joints.shape}"
            )
        batch = np.broadcast_shapes(design.shape[:-1], joints.shape[:-1])
        return np.broadcast_to(design, batch + design.shape[-1:]), np.broadcast_to(
            joints, batch + joints.shape[-1:]
        )

    def forward_kinematics(self, design: ArrayLike, joints: ArrayLike) -> NDArray[np.float64]:
        """The tool point in the base frame, shape (..., 3), for joint values shape (..., n_joints)."""
        frames = self.frames(design, joints)
        return frames["position"] + frames["rotation"] @ self.tool

    def jacobian(self, design: ArrayLike, joints: ArrayLike) -> NDArray[np.float64]:
        """The geometric Jacobian ``[v; w]`` of the task point, shape (..., 6, n_joints), per radian."""
        frames = self.frames(design, joints)
        reference = frames["position"] + frames["rotation"] @ self._reference_point
        axes, origins = frames["axes"], frames["origins"]
        revolute = self._axis_types() == "R"
        linear = np.where(revolute[:, None], np.cross(axes, reference[..., None, :] - origins), axes)
        angular = np.where(revolute[:, None], axes, 0.0)
        return np.swapaxes(np.concatenate([linear, angular], axis=-1), -1, -2)

    def inverse_kinematics(
        self, design: ArrayLike, poses: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
        """Joint values reaching task-space poses, by continuation from :attr:`seed`.

        Parameters
        ----------
        design : array_like, shape (..., n_design)
        poses : array_like, shape (..., n_task)
            The pose coordinates the task's rows control, in the order ``x y z roll pitch yaw``:
            ``x y z roll pitch yaw`` (spatial), ``x y z`` (position), ``x y theta`` (planar),
            ``x y z yaw`` (``["f_x", "f_y", "f_z", "tau_z"]``); angles in degrees.

        Returns
        -------
        joints : ndarray, shape (..., n_joints)
            Degrees for R, lengths for P; zeros where unreachable.
        reachable : ndarray of bool, shape (...)

        Notes
        -----
        The branch rule: from the seed's tool pose the straight path to the target
        (positions linearly, orientations along the geodesic; a free coordinate keeps the
        seed's value, and the yaw of a task whose only rotation row is ``tau_z`` turns about
        the base z) is followed in
        ``IK_STEPS`` (10) steps, each corrected by Newton's method (the minimum-norm
        step for a redundant chain). A pose is unreachable if a step does not
        converge (to 1e-12 of the chain's size, 1e-12 rad at the last step), or, for
        a square chain, if det J changes sign on the way: the path crossed a
        singularity, and the solution would be on another branch than the seed's.
        """
        from .kernel import batch_inverse_kinematics

        design, poses = self._task_poses(design, poses)
        batch = poses.shape[:-1]
        count = int(np.prod(batch))  # (the design may have no columns: reshape(-1, 0) is ambiguous)
        flat_design = np.ascontiguousarray(design).reshape(count, design.shape[-1])
        flat_poses = np.ascontiguousarray(poses).reshape(count, poses.shape[-1])
        joints = np.zeros((flat_poses.shape[0], len(self.joints)))
        reachable = np.zeros(flat_poses.shape[0], dtype=bool)
        batch_inverse_kinematics(self.encoded_options(), flat_design, flat_poses, joints, reachable)
        joints[~reachable] = 0.0
        return joints.reshape(*batch, len(self.joints)), reachable.reshape(batch)

    def _task_poses(
        self, design: ArrayLike, poses: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        if not self.task_space:
            raise ValueError("inverse kinematics needs a chain with task-space poses (poses = 'task')")
        return self.prepare(design, poses)

    def tool_pose(self, design: ArrayLike, joints: ArrayLike) -> NDArray[np.float64]:
        """The task-space pose of the tool at joint values, as :meth:`inverse_kinematics` takes it.

        Returns
        -------
        ndarray, shape (..., n_task)
            The coordinates the task's rows control, in the order ``x y z roll pitch yaw``
            (degrees; ``R = Rz(yaw) Ry(pitch) Rx(roll)``, ``yaw = atan2(R10, R00)``): ``x y z
            roll pitch yaw``, ``x y z``, ``x y theta`` or, for ``["f_x", "f_y", "f_z", "tau_z"]``,
            ``x y z yaw``.
        """
        frames = self.frames(design, joints)
        r = frames["rotation"]
        point = frames["position"] + r @ self.tool
        yaw = np.rad2deg(np.arctan2(r[..., 1, 0], r[..., 0, 0]))
        pitch = np.rad2deg(np.arcsin(np.clip(-r[..., 2, 0], -1.0, 1.0)))
        roll = np.rad2deg(np.arctan2(r[..., 2, 1], r[..., 2, 2]))
        pose = np.concatenate([point, np.stack([roll, pitch, yaw], axis=-1)], axis=-1)
        return pose[..., list(self.task_rows.pose_rows)]

    def _design_matrix(
        self, design: NDArray[np.float64], poses: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
        rows = list(self.task_rows.rows)
        joints, valid = self._joints_at(design, poses)
        matrix = self.jacobian(design, joints)[..., rows, :]
        return matrix * valid[..., None, None], valid

    def _joints_at(
        self, design: NDArray[np.float64], poses: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
        """The joint values of the poses and where they are valid: the poses themselves in joint
        space, the inverse kinematics' solutions in task space."""
        if self.task_space:
            joints, reachable = self.inverse_kinematics(design, poses)
        else:
            joints, reachable = poses, np.ones(poses.shape[:-1], dtype=bool)
        if self.has_limits:
            reachable = reachable & self._within_limits(joints)
        return joints, reachable

    def joint_limits(self) -> tuple[tuple[float, float], ...]:
        """Each joint's limits as written (degrees for R, the length unit for P; infinite: none)."""
        return tuple((-math.inf, math.inf) if j.qlim is None else j.qlim for j in self.joints)

    def joint_label(self, k: int) -> str:
        """The name of joint ``k`` in messages: ``q2``, or its URDF name."""
        return self._joint_labels()[k][0]

    def limit_entry(self, k: int) -> str:
        """Where joint ``k``'s limits are written, for messages: ``mechanism.joints[1].qlim``."""
        return f"mechanism.joints[{k}].qlim"

    @property
    def has_limits(self) -> bool:
        """Whether a joint has a finite limit (a chain without any keeps its old encoding)."""
        return any(math.isfinite(v) for limits in self.joint_limits() for v in limits)

    def _within_limits(self, joints: NDArray[np.float64]) -> NDArray[np.bool_]:
        """Where every joint value lies within its limits, widened by :data:`LIMIT_TOLERANCE`."""
        lower, upper = np.array([widened(*limits) for limits in self.joint_limits()]).T
        return np.all((joints >= lower) & (joints <= upper), axis=-1)

    def compiled(self):
        from .kernel import serial_chain

        return serial_chain, self.encoded_options()

    # benchmarks/bench_cells.py --chain (README, "Cell culling"): the 6R arm with four free lengths
    # on 1,000 poses, cells 8.5 x Culling's speed at 10^6 designs, 82 x at 10^8, even at 6.5 x 10^4.
    prefers_cells = True
    cells_from_designs = 1_000_000

    def design_enclosure(self):
        """The Jacobian's exact bounds over boxes of lengths at one joint-space pose
        (:func:`.enclosures.serial_chain_designs`; angle parameters single-valued in a cell), or
        None for task-space poses: they go through the inverse kinematics, which has no enclosure
        (cell culling runs as Culling)."""
        if self.task_space:
            return None
        from .enclosures import serial_chain_designs

        return serial_chain_designs

    def encoded_rows(self) -> list[float]:
        """The task's rows in the order of ``S_T`` (-1 in the unused of six slots), then each
        pose coordinate's index in a task-space pose (``x y z roll pitch yaw``, -1: free)."""
        rows = self.task_rows.rows
        slots = [-1.0] * 6
        for k, row in enumerate(self.task_rows.pose_rows):
            slots[row] = float(k)
        return [*map(float, rows), *[-1.0] * (6 - len(rows)), *slots]

    def encoded_options(self) -> NDArray[np.float64]:
        """The chain as the flat array the compiled kernel reads (see :mod:`.kernel`)."""
        head = [
            len(self.joints),
            CONVENTIONS.index(self.option_values["convention"]),
            len(self.task_rows.rows),
            *self._reference_point,
            *self.tool,
            1.0 if self.task_space else 0.0,
            *self.encoded_rows(),
        ]
        body = []
        for k, joint in enumerate(self.joints):
            alpha = self._table[k, 1]  # (its cosine and sine, used when alpha is a constant)
            body += [
                0.0 if joint.type == "R" else 1.0,
                *self._table[k],
                *self._sources[k],
                np.cos(alpha),
                np.sin(alpha),
            ]
        # Limits only where a joint has one: the kernel checks them if the array holds them.
        limits = [v for limits in self.joint_limits() for v in widened(*limits)] if self.has_limits else []
        return np.array(head + body + list(self.seed) + limits, dtype=np.float64)


def stack_frames(
    axes: list[NDArray[np.float64]],
    origins: list[NDArray[np.float64]],
    rotation: NDArray[np.float64],
    position: NDArray[np.float64],
    links: list[NDArray[np.float64]],
) -> dict[str, NDArray[np.float64]]:
    """The chain geometry :meth:`SerialChain.frames` returns, from a walk from base to tip.

    Parameters
    ----------
    axes, origins : list of ndarray, each shape (..., 3)
        Each movable joint's axis and a point on it, in the base frame.
    rotation : ndarray, shape (..., 3, 3)
    position : ndarray, shape (..., 3)
        The last link frame.
    links : list of ndarray, each shape (..., 3)
        The frame origins from the base to the tip.
    """
    return {
        "axes": np.stack(axes, axis=-2),
        "origins": np.stack(origins, axis=-2),
        "rotation": rotation,
        "position": position,
        "links": np.stack(links, axis=-2),
    }


def _rot_x(angle: NDArray[np.float64]) -> NDArray[np.float64]:
    c, s = np.cos(angle), np.sin(angle)
    one, zero = np.ones_like(c), np.zeros_like(c)
    return np.stack(
        [np.stack([one, zero, zero], -1), np.stack([zero, c, -s], -1), np.stack([zero, s, c], -1)], -2
    )


def _rot_z(angle: NDArray[np.float64]) -> NDArray[np.float64]:
    c, s = np.cos(angle), np.sin(angle)
    one, zero = np.ones_like(c), np.zeros_like(c)
    return np.stack(
        [np.stack([c, -s, zero], -1), np.stack([s, c, zero], -1), np.stack([zero, zero, one], -1)], -2
    )
