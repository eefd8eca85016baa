"""What the commands write: JSON documents (written atomically) and where they may go."""

from __future__ import annotations

import contextlib
import itertools
import os
import tempfile
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

from ..evaluation import DesignEvaluation
from ..files import name_max, write_json
from ..formatting import shown
from ..optimizers import OptimizeResult
from ..studies import Study

__all__ = [
    "check_distinct",
    "check_writable_file",
    "check_writable_folder",
    "evaluation_json",
    "result_json",
    "write_json",
]


def result_json(result: OptimizeResult, study: Study) -> dict[str, Any]:
    """The JSON document of an optimisation (the keys are a contract)."""
    return result.to_dict() | {"study": study.as_dict()}


def evaluation_json(
    evaluation: DesignEvaluation, study: Study, objective_value: float | None = None
) -> dict[str, Any]:
    """The JSON document of one design's evaluation.

    ``design`` gains ``objective`` and ``objective_value`` (as a result's ``best``): the study's
    objective and its value at the design (``objective_value`` default: the GII).
    """
    value = evaluation.gii if objective_value is None else objective_value
    design = evaluation.to_dict() | {"objective": study.objective, "objective_value": float(value)}
    return {"design": design, "study": study.as_dict()}


def _probe(folder: Path, option: str, named: Path) -> None:
    """Create and remove a file in ``folder``: the one test of writability that also holds for root."""
    try:
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as error:
        raise ValueError(f"{option}: cannot write into {str(named)!r} ({error.strerror or error})") from None


@contextlib.contextmanager
def _checked(option: str, path: Path) -> Iterator[None]:
    """An OSError while looking at ``path`` (a name too long, a loop of links) is bad input."""
    try:
        yield
    except (OSError, RuntimeError) as error:  # (Python < 3.13 raises RuntimeError for a loop of links)
        reason = getattr(error, "strerror", None) or error
        raise ValueError(f"{option}: cannot use {shown(str(path))} ({reason})") from None


def _check_name_length(path: Path, option: str) -> None:
    """A file name longer than the file system's limit fails now, not after the run."""
    parent = path.parent if str(path.parent) else Path(".")
    limit = name_max(parent)
    if len(os.fsencode(path.name)) > limit:
        raise ValueError(
            f"{option}: the file name {path.name[:40]!r}... has {len(os.fsencode(path.name))} bytes; "
            f"this file system allows at most {limit}"
        )


def check_writable_file(path: Path, option: str) -> Path:
    """Check, before any work, that a result file can be written at ``path``."""
    with _checked(option, path):
        if path.is_dir():
            raise ValueError(f"{option}: {str(path)!r} is a folder; give a file name such as result.json")
        if path.exists() and not path.is_file():
            raise ValueError(
                f"{option}: {str(path)!r} is not a regular file (a result replaces the file it names)"
            )
        parent = path.parent if str(path.parent) else Path(".")
        if not parent.is_dir():
            raise ValueError(f"{option}: folder {str(parent)!r} does not exist")
        _check_name_length(path, option)
        _probe(parent, option, parent)
    return path


def check_writable_folder(folder: Path, option: str) -> Path:
    """Check, before any work, that files can be written into ``folder`` (made if missing)."""
    with _checked(option, folder):
        if folder.exists() and not folder.is_dir():
            raise ValueError(f"{option}: {str(folder)!r} exists and is not a folder")
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as error:
            raise ValueError(
                f"{option}: cannot make the folder {str(folder)!r} ({error.strerror or error})"
            ) from None
        _probe(folder, option, folder)
    return folder


def _same_file(first: Path, second: Path) -> bool:
    """Whether two paths name one file: the same once resolved (links followed), or hard links."""
    if first.resolve() == second.resolve():
        return True
    try:  # both exist: the same inode (a hard link, or a case-insensitive file system)
        return os.path.samefile(first, second)
    except OSError:
        return False


def check_distinct(outputs: Mapping[str, Path], inputs: Mapping[str, Path]) -> None:
    """Check, before any work, that no output path is an input or another output.

    Parameters
    ----------
    outputs : mapping of str to Path
        What each output is (``"--json"``, ``"--checkpoint"``, a picture) and its path.
        A checkpoint is read as well as written: it may be no other path either.
    inputs : mapping of str to Path
        What each input is (``"the study file"``) and its path.

    Raises
    ------
    ValueError
        Naming both paths and what each is.
    """
    for (label, path), (other, other_path) in itertools.combinations(outputs.items(), 2):
        with _checked(label, path):
            if _same_file(path, other_path):
                raise ValueError(
                    f"{label} {str(path)!r} and {other} {str(other_path)!r} are the same file: "
                    "one would replace the other; give each its own name"
                )
    for (label, path), (other, other_path) in itertools.product(outputs.items(), inputs.items()):
        with _checked(label, path):
            if _same_file(path, other_path):
                raise ValueError(
                    f"{label} {str(path)!r} is {other} {str(other_path)!r}: writing there would replace "
                    "it; give another name"
                )
