"""Study files: one TOML file describes one design problem.

See ``examples/`` and the README for the format. :func:`load_study` reads a
file with the standard library's :mod:`tomllib` and checks every key; any
mistake raises a :class:`StudyError` that names the file, the key and the
value. A study file runs no code of its own. Its ``mechanism.model`` names
a built-in model, a model an installed package registers under the
entry-point group ``isoscale.models`` (by the entry point's name,
``model = "fivebar"``, or its value, ``model = "fivebar:make"``), or
``"module:Name"`` for a module file (or package) in the study file's own
folder. Any other name is refused before anything is imported: the module is
found with :meth:`importlib.machinery.PathFinder.find_spec` on the folder
alone, and imported from that spec, never from elsewhere on ``sys.path``.
Then ``Name`` must be a :class:`~isoscale.Model` subclass or a function marked
with :func:`~isoscale.model_factory`, checked before anything is called.
"""

from __future__ import annotations

import contextlib
import copy
import dataclasses
import functools
import importlib
import importlib.machinery
import importlib.util
import inspect
import math
import re
import sys
import tomllib
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from importlib.abc import Loader
from importlib.machinery import ModuleSpec
from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING, Any, cast

from ..constraints import Constraint
from ..errors import InputError
from ..files import read_limited
from ..formatting import format_values, shown
from ..grids import Axis, Grid, PoseList
from ..models import ENTRY_POINT_GROUP, Model, installed_models, is_model_factory, model_class, model_names
from ..models.base import NO_LIMIT
from ..numerics.scaling import task_rotation
from ..numerics.validation import check_name, did_you_mean
from ..objectives import objective_for, requirement_for
from ..optimizers import check_method
from ..problem import DesignProblem
from .units import StudyUnits, save_answers

if TYPE_CHECKING:
    from importlib.metadata import EntryPoint

__all__ = ["ModelNotImported", "Study", "StudyError", "load_study", "parse_study"]

SECTIONS = (
    "title",
    "description",
    "units",
    "mechanism",
    "design",
    "workspace",
    "task",
    "actuators",
    "constraints",
    "optimizer",
    "requirements",
)


class StudyError(InputError):
    """A study file that cannot be used, with the file, the key and the value."""


@contextlib.contextmanager
def _at(key: str) -> Iterator[None]:
    """Re-raise a ValueError from parsing ``key`` as a StudyError naming it."""
    try:
        yield
    except StudyError:
        raise
    except ValueError as error:
        raise StudyError(f"{shown(key, quote=False)}: {error}") from None


@dataclass(frozen=True)
class Study:
    """A parsed study.

    Attributes
    ----------
    source : str
        The file (or a label) it came from.
    title : str
    model : Model
    model_spec : str
        The ``mechanism.model`` entry.
    options : dict
        Model options from ``[mechanism]``.
    units : StudyUnits
    fixed : dict of str to float
        ``mechanism.fixed``, in the study's units.
    design : dict of str to Axis
        The free parameters, in file order; empty without a [design] section (a study of one
        design, the model as given).
    workspace : dict of str to Axis, or PoseList
        The workspace axes, in file order; or, from ``poses = ...`` in [workspace], the poses
        listed (a :class:`~isoscale.grids.PoseList` in the model's pose order, numbers in the
        study's units, its ``source`` the file named or None for poses written inline).
    task_max : tuple of float
    rotation : float, list or None
    actuator_max : list of float or str
    constraints : tuple of str
    method : str
        ``"auto"`` (the default: cell culling where the model has a design enclosure, else
        Culling), ``"cells"``, ``"culling"`` or ``"exhaustive"``.
    data : dict
        The file's contents as read (for sweeps, which edit and re-parse them).
    folder : Path or None
        The study file's folder, the only place a user's model module is imported from.
    file : Path or None
        The study file as :func:`load_study` was given it (None for a parsed dict).
    objective : str
        ``optimizer.objective``: what the optimisers maximise, ``"gii"`` (the default) or an index
        (:data:`isoscale.objectives.OBJECTIVES`).
    requirements : dict of str to str
        ``[requirements]``: a rule per index, such as ``{"capability": ">= 1"}``.
    """

    source: str
    title: str
    model: Model
    model_spec: str
    options: dict[str, Any]
    units: StudyUnits
    fixed: dict[str, float]
    design: dict[str, Axis]
    workspace: dict[str, Axis] | PoseList
    task_max: tuple[float, ...]
    rotation: Any
    actuator_max: list[float | str]
    constraints: tuple[str, ...]
    method: str
    data: dict[str, Any] = field(repr=False)
    folder: Path | None = None
    file: Path | None = None
    objective: str = "gii"
    requirements: dict[str, str] = field(default_factory=dict)

    def with_method(self, method: str) -> Study:
        """This study with ``optimizer.method`` set to ``method`` (a name of ``METHOD_NAMES``)."""
        try:
            check_method(method, "the method")
        except ValueError as error:
            raise StudyError(str(error)) from None
        data = copy.deepcopy(self.data)
        data.setdefault("optimizer", {})["method"] = method
        return dataclasses.replace(self, method=method, data=data)

    def input_files(self) -> dict[str, Path]:
        """The files this study reads, by what each is: the study file, a user's model module, a URDF.

        The commands compare them with every output path before any work, so
        that no result replaces an input. (A study parsed from a dict has no file.)
        """
        files: dict[str, Path] = {}
        if self.file is not None:
            files["the study file"] = self.file
        if ":" in self.model_spec:  # a user's module, imported by now
            module = sys.modules.get(self.model_spec.partition(":")[0])
            origin = getattr(module, "__file__", None)
            if origin is not None:
                files[f"the model module of {self.model_spec!r}"] = Path(origin)
        if (
            isinstance(self.workspace, PoseList)
            and self.workspace.source is not None
            and self.folder is not None
        ):
            files["the pose file"] = self.folder / self.workspace.source
        return files | self.model.input_files()

    def problem(self, values: Mapping[str, float] | None = None) -> DesignProblem:
        """The :class:`~isoscale.problem.DesignProblem` of this study.

        Parameters
        ----------
        values : mapping of str to float, optional
            Design parameters held at one value instead of their axis (for
            evaluating one design), in the study's units.
        """
        design = dict(self.design)
        for name, value in (values or {}).items():
            check_name(name, self.design, "design parameter (a [design] key)")
            design[name] = Axis.single(name, value)
        try:
            return DesignProblem(
                self.model,
                design,
                self.workspace,
                self.task_max,
                self.rotation,
                self.actuator_max,
                self.fixed,
                self.constraints,
                self.objective,
                self.requirements,
            )
        except ValueError as error:
            raise StudyError(f"{self.source}: {error}") from None

    def kind_of(self, name: str) -> str:
        """The physical kind of a named value: a design parameter, free actuator size or pose coordinate."""
        for coordinate in (*self.model.design_parameters, *self.model.pose_coordinates):
            if coordinate.name == name:
                return coordinate.kind
        for entry, coordinate in zip(self.actuator_max, self.model.actuator_coordinates, strict=True):
            if entry == name:
                return coordinate.kind
        raise ValueError(f"unknown value {name!r} of study {self.source}")

    def unit_of(self, name: str) -> str:
        """The unit of a named value in this study (``""`` for a dimensionless one)."""
        unit = self.units.unit_of(self.kind_of(name))
        return "" if unit == "dimensionless" else unit

    def units_by_name(self) -> dict[str, str]:
        """The unit of every design parameter (free actuator sizes included) and pose coordinate."""
        names = [*self.design, *self.model.design_names, *self.model.pose_names]
        return {name: self.unit_of(name) for name in names}

    def format_values(self, values: Mapping[str, float], spec: str = ".6g") -> str:
        """``"l1 = 4.75 cm, theta0 = 77 deg"``: named values with their units in this study."""
        units = {name: self.unit_of(name) for name in values}
        return format_values(values, spec, units=units, no_limit=NO_LIMIT)

    def units_read(self) -> str:
        """The units plain numbers of this study are read in, kind by kind: ``"length cm, torque N*cm, ..."``."""
        model = self.model
        coordinates = (
            *model.design_parameters,
            *model.pose_coordinates,
            *model.task_coordinates,
            *model.actuator_coordinates,
        )
        kinds = dict.fromkeys(c.kind for c in coordinates if c.kind != "dimensionless")
        return ", ".join(f"{kind.replace('_', ' ')} {self.units.unit_of(kind)}" for kind in kinds)

    def workspace_grid(self) -> Grid:
        """The workspace as a :class:`~isoscale.grids.Grid` in the model's pose order.

        A study whose workspace is a list of poses has none (a :class:`StudyError`): see
        :meth:`workspace_poses`.
        """
        axes = self.workspace_axes()
        return Grid([axes[name] for name in self.model.pose_names])

    def workspace_axes(self) -> dict[str, Axis]:
        """The workspace axes in file order (a :class:`StudyError` for a list of poses)."""
        if isinstance(self.workspace, PoseList):
            raise StudyError(f"{self.source}: the workspace is a list of poses, not a grid of axes")
        return self.workspace

    def workspace_poses(self) -> Grid | PoseList:
        """The workspace in the model's pose order: its grid of axes, or its list of poses."""
        if isinstance(self.workspace, PoseList):
            return self.workspace
        return self.workspace_grid()

    def workspace_summary(self) -> str:
        """``"1,681 poses from cycle.csv (3 duplicates)"`` or ``"121 poses (x[11], y[11])"``."""
        workspace = self.workspace_poses()
        if isinstance(workspace, PoseList):
            return pose_list_summary(workspace)
        axes = ", ".join(f"{axis.name}[{len(axis)}]" for axis in workspace.axes)
        return f"{workspace.size:,} poses ({axes})"

    def workspace_dict(self) -> dict[str, Any]:
        """[workspace] as parsed: axes as value lists, or a pose list as ``{"poses", "count",
        "duplicates"}`` (``poses`` the file named, or the rows written inline in the study's units)."""
        if isinstance(self.workspace, PoseList):
            poses = self.workspace
            return {
                "poses": poses.source if poses.source is not None else poses.points().tolist(),
                "count": poses.size,
                "duplicates": poses.duplicates,
            }
        return {name: axis.values.tolist() for name, axis in self.workspace.items()}

    def as_dict(self) -> dict[str, Any]:
        """The study as parsed: every number in the study's units, axes as value lists."""
        return {
            "source": self.source,
            "title": self.title,
            "units": {**self.units.units, "angle": "deg"},
            "mechanism": {"model": self.model_spec, **self.options, "fixed": self.fixed},
            "design": {name: axis.values.tolist() for name, axis in self.design.items()},
            "workspace": self.workspace_dict(),
            "task": {"max": list(self.task_max), "rotation": self.rotation},
            "actuators": {"max": list(self.actuator_max)},
            "constraints": {"where": list(self.constraints)},
            "optimizer": {"method": self.method, "objective": self.objective},
            "requirements": dict(self.requirements),
        }


def load_study(path: str | Path, *, import_modules: bool = True) -> Study:
    """Read and check a study file.

    Only a regular file of at most 10 MiB is read (:func:`~isoscale.files.read_limited`).
    A UTF-8 byte-order mark at its start, which some editors write, is skipped.

    Parameters
    ----------
    path : str or Path
    import_modules : bool, optional
        Whether a model module in the study's folder may be imported (its code
        runs). If False, such a study raises :class:`ModelNotImported`, naming
        the file, before anything is imported.

    Raises
    ------
    StudyError
        A message naming the file, the key and the offending value.
    ModelNotImported
        With ``import_modules=False``, where the model is a module in the folder.
    """
    path = Path(path)
    try:
        content = read_limited(path, "study file")
    except ValueError as error:
        raise StudyError(str(error)) from None
    # (TOML has no byte-order mark; tomllib would report "Invalid statement" at line 1.)
    content = content.removeprefix(_UTF8_MARK)
    try:
        data = tomllib.loads(content.decode("utf-8"))
    except tomllib.TOMLDecodeError as error:
        raise StudyError(f"{path}: not valid TOML: {error}") from None
    except UnicodeDecodeError as error:
        raise StudyError(
            f"{path}: not UTF-8 text ({_encoding_hint(content)}); TOML files are UTF-8: {error}"
        ) from None
    except (RecursionError, MemoryError):
        raise StudyError(f"{path}: arrays or tables nested too deeply to read") from None
    study = parse_study(data, str(path), path.parent, import_modules=import_modules)
    return dataclasses.replace(study, file=path)


_UTF8_MARK = b"\xef\xbb\xbf"

# Control characters from a file's keys or values, escaped: a message stays one line.
_CONTROL = {code: repr(chr(code))[1:-1] for code in range(32)}


def _encoding_hint(start: bytes) -> str:
    """What a file's first bytes say about its encoding."""
    for mark, name in ((b"\xff\xfe\x00\x00", "UTF-32"), (b"\xfe\xff", "UTF-16"), (b"\xff\xfe", "UTF-16")):
        if start.startswith(mark):
            return f"it starts with a {name} byte-order mark: save it as UTF-8"
    return "save it as UTF-8"


def parse_study(
    data: Mapping[str, Any],
    source: str = "<study>",
    folder: str | Path | None = None,
    *,
    import_modules: bool = True,
) -> Study:
    """Check the contents of a study file (a TOML document as a dict).

    ``folder`` is where the study file is: the only place a user's model
    module is imported from (without a folder, a study may name built-in and
    installed models only). ``import_modules`` is as for :func:`load_study`.
    """
    folder = Path(folder) if folder is not None else None
    try:
        return _parse(dict(data), source, folder, import_modules)
    except StudyError as error:
        raise StudyError(f"{source}: {str(error).translate(_CONTROL)}") from None
    finally:
        save_answers()  # the units Pint read, for the next process (once, whatever happened)


def _table(data: Mapping[str, Any], key: str, *, required: bool = True) -> dict[str, Any]:
    if key not in data:
        if required:
            raise StudyError(f"[{key}]: the section is missing")
        return {}
    value = data[key]
    if not isinstance(value, dict):
        raise StudyError(f"{key} must be a table, got {shown(value)}")
    return value


def _check_keys(table: Mapping[str, Any], allowed, where: str) -> None:
    for key in table:
        with _at(f"{where}.{key}" if where else key):
            check_name(key, list(allowed), f"key in {where or 'the study'}:")


def _parse(data: dict[str, Any], source: str, folder: Path | None, import_modules: bool = True) -> Study:
    _check_keys(data, SECTIONS, "")
    title = data.get("title", Path(source).stem)
    if not isinstance(title, str):
        raise StudyError(f"title must be a string, got {shown(title)}")
    units_table = _table(data, "units", required=False)
    with _at("units"):
        units = StudyUnits(units_table)

    mechanism = _table(data, "mechanism")
    if "model" not in mechanism:
        raise StudyError(
            "mechanism.model: missing (a built-in or installed model's name, or 'module:factory' "
            "for a module beside the study)"
        )
    spec = mechanism["model"]
    if not isinstance(spec, str):
        raise StudyError(f"mechanism.model must be a string, got {shown(spec)}")
    options = {k: v for k, v in mechanism.items() if k not in ("model", "fixed")}
    model = _resolve_model(spec, options, folder, units, import_modules)
    fixed_table = mechanism.get("fixed", {})
    if not isinstance(fixed_table, dict):
        raise StudyError(f"mechanism.fixed must be a table, got {shown(fixed_table)}")
    kinds = {c.name: c.kind for c in model.design_parameters}
    coordinates = {c.name: c for c in model.design_parameters}
    fixed = {}
    for name, value in fixed_table.items():
        with _at(f"mechanism.fixed.{name}"):
            check_name(name, kinds, f"parameter of model {model.name!r}:")
            fixed[name] = units.convert(value, kinds[name])
            coordinates[name].check_values(fixed[name])

    # No [design] (or every value fixed): a study of one design, the model as given.
    design_table = _table(data, "design", required=False)
    # Defaults with a unit (the paper's 10 g/cm links) keep their physical value.
    for coordinate in model.design_parameters:
        if coordinate.default_unit and coordinate.name not in fixed and coordinate.name not in design_table:
            fixed[coordinate.name] = units.convert(
                f"{coordinate.default} {coordinate.default_unit}", coordinate.kind
            )
    actuators = _table(data, "actuators", required=False)
    _check_keys(actuators, ("max",), "actuators")
    actuator_max = _actuator_max(actuators, model, units, design_table)
    free_kinds = {
        entry: model.actuator_coordinates[k].kind
        for k, entry in enumerate(actuator_max)
        if isinstance(entry, str)
    }
    _check_named_parameters(model, design_table, fixed, free_kinds)
    design = {}
    for name, spec_value in design_table.items():
        with _at(f"design.{name}"):
            check_name(name, list(kinds) + list(free_kinds), f"design parameter of model {model.name!r}:")
            if name in fixed:
                raise ValueError(f"{name!r} is also in mechanism.fixed")
            design[name] = _axis(
                name, spec_value, kinds.get(name) or free_kinds[name], units, f"design.{name}"
            )
            if name in coordinates:
                coordinates[name].check_values(design[name].values)

    workspace_table = _table(data, "workspace")
    pose_kinds = {c.name: c.kind for c in model.pose_coordinates}
    workspace: dict[str, Axis] | PoseList
    if "poses" in workspace_table and "poses" not in pose_kinds:
        workspace = _pose_list(workspace_table, model, units, folder)
    else:
        workspace = _workspace_axes(workspace_table, model, units)

    task = _table(data, "task")
    _check_keys(task, ("max", "rotation"), "task")
    task_max = _vector(task, "max", model.task_coordinates, units, "task")
    rotation = task.get("rotation")
    if rotation is not None and (isinstance(rotation, bool) or not isinstance(rotation, (int, float, list))):
        raise StudyError(f"task.rotation must be an angle in degrees or a matrix, got {shown(rotation)}")

    constraints_table = _table(data, "constraints", required=False)
    _check_keys(constraints_table, ("where",), "constraints")
    where = constraints_table.get("where", [])
    if isinstance(where, str):
        where = [where]
    if not isinstance(where, list) or not all(isinstance(w, str) for w in where):
        raise StudyError(f"constraints.where must be a list of strings, got {shown(where)}")
    for k, text in enumerate(where):
        with _at(f"constraints.where[{k}]"):
            Constraint(text, list(design) + list(fixed))

    optimizer = _table(data, "optimizer", required=False)
    _check_keys(optimizer, ("method", "objective"), "optimizer")
    method = optimizer.get("method", "auto")
    try:
        check_method(method, "optimizer.method")
    except ValueError as error:
        raise StudyError(str(error)) from None
    objective = optimizer.get("objective", "gii")
    with _at("optimizer.objective"):
        objective_for(objective, model.relation, len(model.task_coordinates), len(model.actuator_coordinates))
    requirements = _table(data, "requirements", required=False)
    sizes = (model.relation, len(model.task_coordinates), len(model.actuator_coordinates))
    for name, rule in requirements.items():
        with _at(f"requirements.{name}"):
            requirement_for(name, rule, *sizes)

    study = Study(
        source=source,
        title=title,
        model=model,
        model_spec=spec,
        options=options,
        units=units,
        fixed=fixed,
        design=design,
        workspace=workspace,
        task_max=tuple(task_max),
        rotation=rotation,
        actuator_max=actuator_max,
        constraints=tuple(where),
        method=method,
        data=copy.deepcopy(data),
        folder=folder,
        objective=objective,
        requirements=dict(requirements),
    )
    with _at("task.rotation"):
        task_rotation(len(task_max), rotation)
    try:  # every other cross-check of the problem (free actuator sizes) runs now
        DesignProblem(model, design, workspace, task_max, rotation, actuator_max, fixed)
    except ValueError as error:
        raise StudyError(str(error)) from None
    return study


def _workspace_axes(table: Mapping[str, Any], model: Model, units: StudyUnits) -> dict[str, Axis]:
    """[workspace] as one axis per pose coordinate."""
    pose_kinds = {c.name: c.kind for c in model.pose_coordinates}
    axes = {}
    for name, spec_value in table.items():
        with _at(f"workspace.{name}"):
            check_name(name, pose_kinds, f"pose coordinate of model {model.name!r}:")
            axes[name] = _axis(name, spec_value, pose_kinds[name], units, f"workspace.{name}")
    missing = [name for name in pose_kinds if name not in axes]
    if missing:
        raise StudyError(
            f"[workspace]: missing axes {missing} (model {model.name!r} has poses {list(pose_kinds)}; "
            f'or list the poses: poses = "file.csv")'
        )
    return axes


def pose_list_summary(poses: PoseList) -> str:
    """``"1,681 poses from cycle.csv (3 duplicates)"``: how many, from where, how many repeated."""
    where = f" from {poses.source}" if poses.source is not None else " listed in [workspace]"
    repeats = {0: "no duplicate", 1: "1 duplicate"}.get(poses.duplicates, f"{poses.duplicates:,} duplicates")
    return f"{poses.size:,} poses{where} ({repeats})"


def _pose_list(table: Mapping[str, Any], model: Model, units: StudyUnits, folder: Path | None) -> PoseList:
    """[workspace] ``poses = "file.csv" | "file.npy" | [[...], ...]``: the poses, in the model's pose order."""
    from .pose_files import read_poses

    axes = [key for key in table if key != "poses"]
    if axes:
        raise StudyError(
            f"[workspace]: poses and the axes {axes} are both given: a workspace is a list of poses "
            f"or a grid of axes, not both"
        )
    value = table["poses"]
    if not (isinstance(value, list) or (isinstance(value, str) and value)):
        raise StudyError(
            "workspace.poses must be a file name (.csv or .npy, beside the study) or a list of poses "
            f"(rows of {', '.join(model.pose_names)}), got {shown(value)}"
        )
    with _at("workspace.poses"):
        array = read_poses(value, model.pose_coordinates, units, folder, key="workspace.poses")
        return PoseList(model.pose_names, array, value if isinstance(value, str) else None)


def _check_named_parameters(
    model: Model, design_table: Mapping[str, Any], fixed: Mapping[str, float], free: Mapping[str, str]
) -> None:
    """Report a design parameter that a ``[mechanism]`` entry names (a joint's ``a = "L2"``) and
    that neither [design] nor mechanism.fixed gives at that entry, where the typo most likely is,
    with the closest [design] name (one that no entry uses first)."""
    unused = [n for n in design_table if n not in model.design_names and n not in free]
    for coordinate in model.design_parameters:
        name = coordinate.name
        entry = model.study_entry(name)
        if entry is None or name in design_table or name in fixed or coordinate.default is not None:
            continue
        raise StudyError(
            f"mechanism.{entry}: {name!r} is neither a [design] axis nor in mechanism.fixed"
            f"{did_you_mean(name, unused) or did_you_mean(name, design_table)} "
            f"([design]: {', '.join(design_table) or 'none'})"
        )


def _resolve_model(
    spec: str, options: dict[str, Any], folder: Path | None, units: StudyUnits, import_modules: bool
) -> Model:
    if spec in model_names():
        cls = model_class(spec)
        allowed = [*cls.options, *cls.study_entries, "model", "fixed"]
        for key in options:
            with _at(f"mechanism.{key}"):
                check_name(key, allowed, f"key in [mechanism] for model {shown(spec)}:")
        with _at("mechanism"):
            return cls.from_study(options, units, folder)
    if ":" not in spec:
        plugins = installed_models()
        if spec not in plugins:
            with _at("mechanism.model"):
                check_name(spec, [*model_names(), *plugins], "model")
        return _make_model(spec, _load_plugin(plugins[spec]), options)
    module_name, _, attribute = spec.partition(":")
    if not _MODULE.fullmatch(module_name) or not attribute.isidentifier():
        raise StudyError(f"mechanism.model: {shown(spec)} is not a model name or 'package.module:name'")
    # Where the module is, found without importing anything: only then is its code run.
    found = _folder_spec(module_name, folder)
    if found is None:
        plugin = next((p for p in installed_models().values() if f"{p.module}:{p.attr}" == spec), None)
        if plugin is None:
            raise StudyError(_refusal(spec, folder))
        return _make_model(spec, _load_plugin(plugin), options)
    path = _spec_file(found, module_name)
    if not import_modules:
        raise ModelNotImported(spec, path)
    _check_not_shadowed(found, path)
    with _searched_first(folder):  # also while the model is made: it may import lazily from there
        module = _import_model_module(module_name, lambda: _import_from_folder(module_name, found))
        return _make_model(spec, _attribute(module, module_name, attribute), options)


def installed_model(name: str) -> Model:
    """The model an installed package registers as ``name`` (entry-point group ``isoscale.models``).

    Imports that package (code the user installed) and makes the model with its default options,
    checked as a study's ``model = "name"`` is. A StudyError names a model that no package
    registers, or a package whose entry point is not a model.
    """
    plugins = installed_models()
    if name not in plugins:
        with _at("model"):
            check_name(name, [*model_names(), *plugins], "model")
    return _make_model(name, _load_plugin(plugins[name]), {})


def _make_model(spec: str, target: Any, options: dict[str, Any]) -> Model:
    """Call ``target`` with the study's options, once it is known to be a model class or factory."""
    # Checked before anything is called: only a Model subclass or a marked factory may be named.
    # (Model in __mro__, not issubclass: an abstract base class accepts registered look-alikes.)
    if isinstance(target, type) and Model in target.__mro__:
        allowed = list(cast(type[Model], target).options)
    elif is_model_factory(target):
        allowed = [
            name
            for name, parameter in inspect.signature(target).parameters.items()
            if parameter.kind in (parameter.POSITIONAL_OR_KEYWORD, parameter.KEYWORD_ONLY)
        ]
    else:
        raise StudyError(
            f"mechanism.model: {shown(spec)} is neither an isoscale Model subclass nor a function marked "
            f"with @isoscale.model_factory (it is a {type(target).__name__}); nothing was called"
        )
    for key in options:
        with _at(f"mechanism.{key}"):
            check_name(key, [*allowed, "model", "fixed"], f"key in [mechanism] for model {shown(spec)}:")
    try:
        model = target(**options)
    except (Exception, SystemExit) as error:
        raise StudyError(f"mechanism.model: {shown(spec)} raised {type(error).__name__}: {error}") from None
    if not isinstance(model, Model):
        raise StudyError(
            f"mechanism.model: the factory {shown(spec)} returned {model!r}, not an isoscale Model"
        )
    return model


class ModelNotImported(Exception):
    """The study's model is a module in its folder, and importing it was not asked for.

    Raised by :func:`load_study` and :func:`parse_study` with
    ``import_modules=False`` before anything is imported.

    Attributes
    ----------
    spec : str
        The ``mechanism.model`` entry.
    path : Path
        The file that importing the model would run.
    """

    def __init__(self, spec: str, path: Path) -> None:
        super().__init__(f"mechanism.model {shown(spec)} would import {path}")
        self.spec, self.path = spec, path


def _refusal(spec: str, folder: Path | None) -> str:
    """Why ``spec`` names no model a study may use, and what it may name."""
    top = spec.partition(":")[0].partition(".")[0]
    where = (
        f"in the study's folder {str(folder)!r}" if folder is not None else "in a study folder (none given)"
    )
    plugins = installed_models()
    listed = ", ".join(f"{p.name} = {p.module}:{p.attr}" for p in plugins.values()) or "none installed"
    return (
        f"mechanism.model: {shown(spec)} is refused: no module {shown(top)} {where}, and no installed plugin is "
        f"{shown(spec)}; nothing was imported. A study names a built-in model ('isoscale models'), an "
        f"installed plugin (entry-point group {ENTRY_POINT_GROUP!r}: {listed}), or 'module:Name' for a "
        "module beside the study file"
    )


def _folder_spec(name: str, folder: Path | None) -> ModuleSpec | None:
    """The spec of the top-level package of ``name`` in ``folder``, found without importing anything."""
    if folder is None:
        return None
    # Absolute: the finder of a relative entry is cached by its text and would outlive a chdir.
    return importlib.machinery.PathFinder.find_spec(name.partition(".")[0], [str(folder.absolute())])


def _spec_file(found: ModuleSpec, name: str) -> Path:
    """The file a module spec found in a study's folder would run."""
    if found.loader is None or found.origin is None:  # a namespace package: a folder, no code
        locations = list(found.submodule_search_locations or [])
        raise StudyError(
            f"mechanism.model: module {shown(name)} is the folder {locations[0] if locations else found.name!r}, "
            "which has no __init__.py: add one to import it as a package"
        )
    return Path(found.origin)


# Top-level modules imported from study folders, with their files: such a module may give way to
# a same-named one of another study's folder, but a module imported otherwise (the standard
# library, an installed package, the user's own) is never replaced.
_FROM_FOLDERS: dict[str, str] = {}


def _check_not_shadowed(found: ModuleSpec, path: Path) -> None:
    """Refuse a folder module whose name an imported module of another file already has."""
    loaded = sys.modules.get(found.name)
    file = getattr(loaded, "__file__", None)
    if loaded is None or (file is not None and Path(file).resolve() == path.resolve()):
        return
    if file is None or _FROM_FOLDERS.get(found.name) != file:
        raise StudyError(
            f"mechanism.model: the study's module {str(path)!r} has the name of the module {found.name!r} "
            f"already imported from {file or 'inside Python'}; nothing was imported. Rename the file "
            "(and the study's model entry), or load the study in a new process"
        )
    for key in [key for key in sys.modules if key == found.name or key.startswith(f"{found.name}.")]:
        del sys.modules[key]


def _import_from_folder(name: str, found: ModuleSpec) -> ModuleType:
    """Import ``name`` from the spec found in the study's folder, never from elsewhere on ``sys.path``."""
    top = found.name
    if top not in sys.modules:
        module = importlib.util.module_from_spec(found)
        sys.modules[top] = module  # before its code runs, as an import does (dataclasses look it up)
        try:
            cast(Loader, found.loader).exec_module(module)
        except BaseException:
            del sys.modules[top]
            raise
        _FROM_FOLDERS[top] = cast(str, found.origin)
    # A submodule is found on the package's own __path__, which is in the folder.
    return importlib.import_module(name)


def _load_plugin(point: EntryPoint) -> Any:
    """What an installed package's entry point names, imported as the package is installed."""
    module = _import_model_module(point.module, lambda: importlib.import_module(point.module))
    return _attribute(module, point.module, point.attr) if point.attr else module


def _attribute(module: ModuleType, module_name: str, attribute: str) -> Any:
    try:
        return functools.reduce(getattr, attribute.split("."), module)
    except AttributeError:
        raise StudyError(f"mechanism.model: module {module_name!r} has no {attribute!r}") from None


@contextlib.contextmanager
def _searched_first(folder: Path | None) -> Iterator[None]:
    """``folder`` at the front of the module search path, for the duration."""
    entries = [str(folder)] if folder is not None else []
    sys.path[:0] = entries
    try:
        yield
    finally:
        for entry in entries:
            sys.path.remove(entry)


_MODULE = re.compile(r"[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*")


def _import_model_module(name: str, load: Callable[[], ModuleType]) -> ModuleType:
    """Import the module of a user's model; whatever its code raises is the study's error."""
    try:
        return load()
    # The module's own code runs here: even SystemExit and KeyboardInterrupt are the study's error.
    except (Exception, SystemExit, KeyboardInterrupt) as error:
        what = "cannot be found" if isinstance(error, ModuleNotFoundError) else "failed to import"
        raise StudyError(
            f"mechanism.model: module {shown(name)} {what}: {type(error).__name__}: {error}"
        ) from None


def _convert(units: StudyUnits, value: Any, kind: str, key: str) -> float:
    with _at(key):
        return units.convert(value, kind)


def _axis(name: str, spec: Any, kind: str, units: StudyUnits, key: str) -> Axis:
    """An axis from a number, quantity, list, or {min, max, step | num [, spacing]} table."""
    if isinstance(spec, (int, float, str)) and not isinstance(spec, bool):
        return Axis.single(name, _convert(units, spec, kind, key))
    if isinstance(spec, list):
        return Axis.from_values(name, [_convert(units, v, kind, f"{key}[{k}]") for k, v in enumerate(spec)])
    if not isinstance(spec, dict):
        raise ValueError(f"must be a number, a list or a table with min and max, got {shown(spec)}")
    _check_keys(spec, ("min", "max", "step", "num", "spacing"), key)
    for bound in ("min", "max"):
        if bound not in spec:
            raise StudyError(f"{key}.{bound}: missing")
    low = _convert(units, spec["min"], kind, f"{key}.min")
    high = _convert(units, spec["max"], kind, f"{key}.max")
    if "step" in spec and "num" in spec:
        raise StudyError(f"{key}: give step or num, not both")
    if "step" in spec:
        if "spacing" in spec:
            raise StudyError(f"{key}.spacing: only with num (a step axis is linear)")
        return Axis.from_step(name, low, high, _convert(units, spec["step"], kind, f"{key}.step"))
    if "num" in spec:
        num = spec["num"]
        if isinstance(num, bool) or not isinstance(num, int):
            raise StudyError(f"{key}.num must be a whole number, got {shown(num)}")
        return Axis.from_num(name, low, high, num, spec.get("spacing", "linear"))
    if low == high:
        return Axis.single(name, low)
    raise StudyError(
        f"{key}: needs step or num between min = {shown(spec['min'])} and max = {shown(spec['max'])}"
    )


def _vector(table: Mapping[str, Any], key: str, coordinates, units: StudyUnits, where: str) -> list[float]:
    if key not in table:
        raise StudyError(f"{where}.{key}: missing")
    values = table[key]
    names = [c.name for c in coordinates]
    if not isinstance(values, list) or len(values) != len(coordinates):
        raise StudyError(
            f"{where}.{key} must be a list of {len(coordinates)} values ({', '.join(names)}), got {shown(values)}"
        )
    result = []
    for k, (value, coordinate) in enumerate(zip(values, coordinates, strict=True)):
        entry = f"{where}.{key}[{k}] ({coordinate.name})"
        with _at(entry):
            number = units.convert(value, coordinate.kind)
            if not (math.isfinite(number) and number > 0):
                raise ValueError(f"must be positive and finite, got {shown(value)}")
        result.append(number)
    return result


def _actuator_max(actuators, model: Model, units: StudyUnits, design_table) -> list[float | str]:
    coordinates = model.actuator_coordinates
    if "max" not in actuators:
        return [1.0] * len(coordinates)
    values = actuators["max"]
    names = [c.name for c in coordinates]
    if not isinstance(values, list) or len(values) != len(coordinates):
        raise StudyError(
            f"actuators.max must be a list of {len(coordinates)} values ({', '.join(names)}), got {shown(values)}"
        )
    result: list[float | str] = []
    for k, (value, coordinate) in enumerate(zip(values, coordinates, strict=True)):
        entry = f"actuators.max[{k}] ({coordinate.name})"
        if isinstance(value, str) and value in design_table:
            result.append(value)
            continue
        with _at(entry):
            if isinstance(value, str) and value.isidentifier():
                raise ValueError(f"{shown(value)} is neither a [design] parameter nor a quantity")
            number = units.convert(value, coordinate.kind)
            if not (math.isfinite(number) and number > 0):
                raise ValueError(f"must be positive and finite, got {shown(value)}")
        result.append(number)
    return result
