"""Compiled pass from flat design indices to normalised design matrices.

For each (design, pose) pair the design vector is decoded from its flat index
in the design grid (the grid is never materialised), the model's compiled
matrix function fills a small scratch matrix, and it is normalised with
``S_T`` and ``S_J`` (eq. 10, 29, 27) into a flat buffer, which the batch
singular-value kernels then read in one vectorised pass. The caller bounds
the buffer by evaluating designs in blocks.

This module imports Numba; it is loaded only when an optimiser runs.
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib
import importlib.util
import inspect
import os
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
from numba import njit, prange, types
from numba.extending import overload

from ..files import write_atomic
from ..numerics.scaling import RELATION_CODES

PARALLEL, SERIAL, MASS, VELOCITY = (RELATION_CODES[k] for k in ("parallel", "serial", "mass", "velocity"))


@njit(cache=True, inline="always")
def _decode(
    index,
    values,
    offsets,
    sizes,
    parameter_axis,
    parameter_value,
    actuator_axis,
    actuator_value,
    point,
    design,
    actuators,
):
    """Fill ``design`` and ``actuators`` for the design at flat ``index`` (C order)."""
    remainder = index
    for a in range(sizes.size - 1, -1, -1):
        position = remainder % sizes[a]
        remainder //= sizes[a]
        point[a] = values[offsets[a] + position]
    for k in range(design.size):
        axis = parameter_axis[k]
        design[k] = point[axis] if axis >= 0 else parameter_value[k]
    for k in range(actuators.size):
        axis = actuator_axis[k]
        actuators[k] = point[axis] if axis >= 0 else actuator_value[k]


@njit(cache=True, inline="always")
def _normalize(
    n, m, matrix_fn, options, design, pose, actuators, relation, task, task_inverse, raw, out, offset
):
    """Write the normalised matrix of one pair (n task and m joint coordinates) to ``out[offset:]``.

    PARALLEL and VELOCITY give n x m entries, SERIAL m x n, MASS n x n (m == n), row-major.
    ``n``, ``m`` and ``relation`` are constants in a generated entry (its ``layout``), so
    that, once inlined, every loop has a constant trip count and is unrolled, and the other
    relations' loop nests are dropped.
    Returns False (and writes zeros) where the model says the pair is invalid.
    """
    if not _call_matrix(matrix_fn, design, pose, options, raw):
        for e in range(n * m):
            out[offset + e] = 0.0
        return False
    # One loop nest per relation, so that no branch sits in the inner loops.
    if relation == PARALLEL:  # S_T^-1 J^T S_J
        for a in range(n):
            for b in range(m):
                total = 0.0
                for c in range(n):
                    total += task_inverse[a, c] * raw[b, c]
                out[offset + a * m + b] = total * actuators[b]
    elif relation == VELOCITY:  # S_T^-1 J S_J
        for a in range(n):
            for b in range(m):
                total = 0.0
                for c in range(n):
                    total += task_inverse[a, c] * raw[c, b]
                out[offset + a * m + b] = total * actuators[b]
    elif relation == SERIAL:  # S_J^-1 J^T S_T
        for a in range(m):
            for b in range(n):
                total = 0.0
                for c in range(n):
                    total += raw[c, a] * task[c, b]
                out[offset + a * n + b] = total / actuators[a]
    else:  # MASS: S_J^-1 D S_T
        for a in range(n):
            for b in range(n):
                total = 0.0
                for c in range(n):
                    total += raw[a, c] * task[c, b]
                out[offset + a * n + b] = total / actuators[a]
    return True


def _call_matrix(matrix_fn, design, pose, options, raw):
    """Compute a model's matrix with its compiled function (only inside compiled code)."""
    raise NotImplementedError  # compiled only, through the overload below


@overload(_call_matrix, inline="always")
def _call_matrix_overload(matrix_fn, design, pose, options, raw):
    # The kernel as a compile-time constant (a free variable), not a value passed along:
    # a direct call that LLVM inlines, as fast as naming the kernel in the source.
    kernel = matrix_fn.dispatcher if isinstance(matrix_fn, types.Dispatcher) else None

    def call(matrix_fn, design, pose, options, raw):
        return kernel(design, pose, options, raw)

    return call


class FusedProblem(NamedTuple):
    """What the fused pass reads of a design problem, as one typed record (see :func:`fused_problem`).

    Attributes
    ----------
    values, offsets, sizes : ndarray
        The design grid's axes, concatenated (see :func:`grid_arrays`).
    parameter_axis, parameter_value, actuator_axis, actuator_value : ndarray
        Where each model parameter and actuator size comes from: the axis, or
        the constant when the axis is -1 (see ``DesignProblem``).
    relation : int
        PARALLEL, SERIAL or MASS.
    task, task_inverse : ndarray, shape (k, k)
        ``S_T`` and its inverse.
    raw_shape : ndarray of int64, shape (2,)
        Shape of the model's own matrix.
    poses : ndarray, shape (n_workspace, n_pose)
        The workspace points.
    """

    values: np.ndarray
    offsets: np.ndarray
    sizes: np.ndarray
    parameter_axis: np.ndarray
    parameter_value: np.ndarray
    actuator_axis: np.ndarray
    actuator_value: np.ndarray
    relation: int
    task: np.ndarray
    task_inverse: np.ndarray
    raw_shape: np.ndarray
    poses: np.ndarray


def fused_problem(problem: Any) -> FusedProblem:
    """The :class:`FusedProblem` of a :class:`~isoscale.problem.DesignProblem`."""
    values, offsets, sizes = grid_arrays(problem.design_space)
    task = np.ascontiguousarray(problem.task_scaling)
    return FusedProblem(
        values,
        offsets,
        sizes,
        problem.parameter_axis,
        problem.parameter_value,
        problem.actuator_axis,
        problem.actuator_value,
        RELATION_CODES[problem.model.relation.value],
        task,
        np.ascontiguousarray(np.linalg.inv(task)),
        np.array(problem.model.matrix_shape, dtype=np.int64),
        np.ascontiguousarray(problem.poses),
    )


def _normalized_pairs(
    matrix_fn,
    layout,
    options,
    problem,
    design_indices,
    pose_indices,
    out,
    valid,
):
    """Normalised matrices (eq. 10, 29, 27) of every design of ``design_indices`` at every pose.

    Parameters
    ----------
    matrix_fn : compiled function
        The model's compiled matrix function (:meth:`isoscale.Model.compiled`).
    layout : tuple of int
        ``(n, m, relation)``: task and joint coordinates and the relation code (see
        :func:`fused_layout`). A generated entry binds it as a constant, so that the loops have
        constant trip counts (unrolled) and only the relation's own loop nest is compiled.
    options : ndarray, shape (n_options,)
        The model's encoded options.
    problem : FusedProblem
        The design grid, where parameters come from, the scalings and the poses.
    design_indices : ndarray of int64, shape (designs,)
        Flat indices into the design grid.
    pose_indices : ndarray of int64, shape (poses,)
        Rows of ``problem.poses``.
    out : ndarray, shape (designs * poses * n * m,)
        Row-major normalised matrices (n task, m joint coordinates), design-major
        then pose: the flat layout the batch singular-value kernels vectorise over.
    valid : ndarray of bool, shape (designs * poses,)
        False where the model says a pair is invalid (its matrix is zero).
    """
    values, offsets, sizes = problem.values, problem.offsets, problem.sizes
    parameter_axis, parameter_value = problem.parameter_axis, problem.parameter_value
    actuator_axis, actuator_value = problem.actuator_axis, problem.actuator_value
    task, task_inverse = problem.task, problem.task_inverse
    raw_shape, poses = problem.raw_shape, problem.poses
    n_designs, n_poses = design_indices.size, pose_indices.size
    n, m, relation = layout
    size = n * m
    n_chunks = min(n_designs, 256)
    for chunk in prange(n_chunks):
        point = np.empty(sizes.size)
        design = np.empty(parameter_axis.size)
        actuators = np.empty(m)
        raw = np.empty((raw_shape[0], raw_shape[1]))
        for i in range(chunk * n_designs // n_chunks, (chunk + 1) * n_designs // n_chunks):
            _decode(
                design_indices[i],
                values,
                offsets,
                sizes,
                parameter_axis,
                parameter_value,
                actuator_axis,
                actuator_value,
                point,
                design,
                actuators,
            )
            for j in range(n_poses):
                pair = i * n_poses + j
                pose = poses[pose_indices[j]]
                valid[pair] = _normalize(
                    n,
                    m,
                    matrix_fn,
                    options,
                    design,
                    pose,
                    actuators,
                    relation,
                    task,
                    task_inverse,
                    raw,
                    out,
                    size * pair,
                )


def fused_layout(problem: FusedProblem) -> tuple[int, int, int]:
    """``(n, m, relation)`` of a :class:`FusedProblem`: task and joint coordinates, relation code."""
    return int(problem.task.shape[0]), int(problem.actuator_axis.size), int(problem.relation)


# For a kernel that cannot be imported by name (defined in __main__ or inside a function):
# compiled in each process, since Numba cannot cache a function-typed argument.
normalized_pairs_uncached = njit(parallel=True)(_normalized_pairs)


class EntryTemplate(NamedTuple):
    """A compiled entry point generated for given model functions (see :func:`entry_for`).

    Attributes
    ----------
    function : callable
        The Python source of the entry: its first parameters are the model functions.
    bound : tuple of str
        Those parameters' names, which the generated module binds as globals instead: first
        the functions, then any constants (see :func:`entry_for`).
    imports : str
        The import lines its body needs (the helpers it calls).
    prefix : str
        The generated modules' names begin with it.
    uncached : callable
        The entry compiled with the functions (and constants) as arguments: used where a
        function cannot be imported by name.
    """

    function: Callable[..., Any]
    bound: tuple[str, ...]
    imports: str
    prefix: str
    uncached: Callable[..., Any]


# The entry point of a generated module: the source of the template itself, with the model's
# functions module globals instead of its first arguments (so the prange loop, the literal
# matrix sizes and the direct kernel calls compile exactly as in a hand-written entry point).
_ENTRY = """\
# Generated by isoscale: {prefix} for {functions}.
# Numba caches it on disk beside this file; delete the folder to rebuild. Source hash {digest}.
import math

import numpy as np
from numba import njit, prange

{imports}
{bindings}

{body}
entry = njit(cache=True, parallel=True)({name})
"""

FUSED = EntryTemplate(
    _normalized_pairs,
    ("matrix_fn", "layout"),
    "from isoscale.optimizers._fused import _decode, _normalize",
    "isoscale_fused",
    normalized_pairs_uncached,
)


def _entry_body(template: EntryTemplate) -> str:
    source = inspect.getsource(template.function)
    head = f"def {template.function.__name__}(\n" + "".join(f"    {name},\n" for name in template.bound)
    if not source.startswith(head):
        raise RuntimeError(f"the entry template expects {template.bound} as its first parameters")
    return f"def {template.function.__name__}(\n" + source[len(head) :]


_ENTRIES: dict[str, Callable[..., Any]] = {}


def _sources(*py_funcs: Callable[..., Any], template: EntryTemplate = FUSED) -> str:
    """The source of everything a generated entry compiles in, for its name's hash.

    Numba keys a cached entry on its own file only, so the hash must change whenever any of it
    does: this module, the template's and the functions' modules, and the modules of the
    globals they name (the helpers they inline, constants), following compiled helpers three
    calls deep.
    """
    modules: set[Any] = {sys.modules[__name__]}
    # The functions, and the compiled functions they call, three calls deep.
    queue, seen = [(f, 0) for f in (template.function, *py_funcs)], set()
    while queue:
        py_func, depth = queue.pop()
        if py_func in seen:
            continue
        seen.add(py_func)
        modules.add(inspect.getmodule(py_func))
        for name in py_func.__code__.co_names:
            value = py_func.__globals__.get(name)
            inner = getattr(value, "py_func", None)
            owner = value if inspect.ismodule(value) else inspect.getmodule(inner or value)
            # Only modules with Python source (an extension module such as math has none to hash).
            if owner is not None and str(getattr(owner, "__file__", None)).endswith(".py"):
                modules.add(owner)
            if inner is not None and depth < 3:
                queue.append((inner, depth + 1))
    texts = sorted(inspect.getsource(m) for m in modules if m is not None)
    return "\n".join(texts) + _ENTRY


def entry_for(
    template: EntryTemplate,
    *functions: Callable[..., Any],
    constants: tuple[Any, ...] = (),
    create: bool = True,
) -> tuple[Callable[..., Any], bool]:
    """The template's compiled entry for these model functions, and whether it is cached on disk.

    ``constants`` (tuples of int, the template's bound parameters after the functions) are
    bound as module constants of the generated entry and named in its module's name: each
    value compiles its own entry, with only the code that value needs.

    Every function, built in or a user's, takes the same route: a small module is generated
    (once, in the cache folder) that imports the functions by name and binds them as globals,
    so its entry point has no function-typed argument and Numba caches it across processes.
    The module's name carries the first function's module and name and a hash of every source
    compiled into it (see :func:`_sources`), so an edit anywhere there compiles a new entry. A
    function that cannot be imported by name, or any failure to generate or load the entry,
    falls back to ``template.uncached`` (which takes the functions as its first arguments), as
    does an entry not generated yet when not ``create`` (to ask whether a run would compile).
    """
    names, py_funcs = [], []
    for function in functions:
        py_func = getattr(function, "py_func", None)
        if py_func is None:
            raise ValueError(
                f"a model's compiled function must be a Numba @njit function, got {type(function).__name__}"
            )
        module, name = getattr(py_func, "__module__", None), getattr(py_func, "__qualname__", "")
        if module in (None, "__main__") or not name.isidentifier():
            return template.uncached, False
        names.append((module, name))
        py_funcs.append(py_func)
    key = ""
    try:
        for function, (module, name) in zip(functions, names, strict=True):
            if getattr(importlib.import_module(module), name, None) is not function:
                return template.uncached, False
        digest = hashlib.sha256(_sources(*py_funcs, template=template).encode()).hexdigest()[:16]
        module, name = names[0]
        values = "".join(f"_{'_'.join(str(int(v)) for v in c)}" for c in constants)
        key = f"{template.prefix}_{module.replace('.', '_')}_{name}{values}_{digest}"
        if key not in _ENTRIES:
            folder = _generated_folder()
            if folder is None:
                return template.uncached, False
            path = folder / f"{key}.py"
            if not path.exists() and not create:
                return template.uncached, False
            if not path.exists():  # (two processes may both write it: the same text, atomically)
                text = _ENTRY.format(
                    prefix=template.prefix,
                    functions=", ".join(f"{m}:{n}" for m, n in names),
                    digest=digest,
                    imports=template.imports,
                    bindings="\n".join(
                        [
                            f"from {m} import {n} as {bound}"
                            for (m, n), bound in zip(names, template.bound, strict=False)
                        ]
                        + [
                            f"{bound} = {tuple(int(v) for v in c)!r}"
                            for c, bound in zip(constants, template.bound[len(names) :], strict=True)
                        ]
                    ),
                    body=_entry_body(template),
                    name=template.function.__name__,
                )
                write_atomic(path, text.encode())
            spec = importlib.util.spec_from_file_location(key, path)
            if spec is None or spec.loader is None:
                return template.uncached, False
            entry = importlib.util.module_from_spec(spec)
            sys.modules[key] = entry
            spec.loader.exec_module(entry)
            _ENTRIES[key] = entry.entry
    except Exception:
        sys.modules.pop(key, None)
        return template.uncached, False
    return _ENTRIES[key], True


def kernel_for(
    matrix_fn: Callable[..., Any], layout: tuple[int, int, int], create: bool = True
) -> tuple[Callable[..., Any], bool]:
    """The fused pass for one model's compiled matrix function and ``layout`` (see
    :func:`fused_layout`), and whether it is cached on disk (:func:`entry_for` of :data:`FUSED`)."""
    return entry_for(FUSED, matrix_fn, constants=(layout,), create=create)


def is_compiled(function: Callable[..., Any]) -> bool:
    """Whether calling the Numba ``function`` compiles nothing: it is compiled in this process,
    or Numba's disk cache holds it for its current source (its index is not empty)."""
    if getattr(function, "overloads", None):
        return True
    try:
        return bool(function._cache._cache_file._load_index())  # type: ignore[attr-defined]
    except AttributeError:  # not cached on disk (no cache=True): compiled in every process
        return False
    except Exception:  # an unreadable index: Numba compiles anew
        return False


def _generated_folder() -> Path | None:
    """The first writable folder for generated entry modules: in NUMBA_CACHE_DIR, the user's cache folder."""
    candidates = [os.environ.get("NUMBA_CACHE_DIR"), os.environ.get("XDG_CACHE_HOME")]
    with contextlib.suppress(RuntimeError):  # no home folder
        candidates.append(str(Path.home() / ".cache"))
    for base in candidates:
        if not base or not os.path.isabs(base):
            continue
        folder = Path(base) / "isoscale" / "fused"
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError:
            continue
        if os.access(folder, os.W_OK):
            return folder
    return None


def grid_arrays(grid) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Concatenated axis values, their offsets and sizes, for :func:`_decode`."""
    sizes = np.array([len(axis) for axis in grid.axes], dtype=np.int64)
    offsets = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int64)
    values = np.concatenate([axis.values for axis in grid.axes]).astype(np.float64)
    return values, offsets, sizes
