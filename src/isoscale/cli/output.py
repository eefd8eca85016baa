"""What the commands write: JSON documents (written atomically) and where they may go."""

from __future__ import annotations

import tempfile
from pathlib import Path
from typing import Any

from ..evaluation import DesignEvaluation
from ..files import write_json
from ..optimizers import OptimizeResult
from ..studies import Study

__all__ = [
    "check_writable_file",
    "check_writable_folder",
    "evaluation_json",
    "result_json",
    "write_json",
]


def result_json(result: OptimizeResult, study: Study) -> dict[str, Any]:
    """The JSON document of an optimisation (the keys are a contract)."""
    return result.to_dict() | {"study": study.as_dict()}


def evaluation_json(evaluation: DesignEvaluation, study: Study) -> dict[str, Any]:
    """The JSON document of one design's evaluation."""
    return {"design": evaluation.to_dict(), "study": study.as_dict()}


def _probe(folder: Path, option: str, shown: Path) -> None:
    """Create and remove a file in ``folder``: the one test of writability that also holds for root."""
    try:
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as error:
        raise ValueError(f"{option}: cannot write into {str(shown)!r} ({error.strerror or error})") from None


def check_writable_file(path: Path, option: str) -> Path:
    """Check, before any work, that a result file can be written at ``path``."""
    if path.is_dir():
        raise ValueError(f"{option}: {str(path)!r} is a folder; give a file name such as result.json")
    if path.exists() and not path.is_file():
        raise ValueError(
            f"{option}: {str(path)!r} is not a regular file (a result replaces the file it names)"
        )
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise ValueError(f"{option}: folder {str(parent)!r} does not exist")
    _probe(parent, option, parent)
    return path


def check_writable_folder(folder: Path, option: str) -> Path:
    """Check, before any work, that files can be written into ``folder`` (made if missing)."""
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
