"""Writing result files atomically: never a half-written file, also on Ctrl-C."""

from __future__ import annotations

import functools
import json
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["json_text", "write_atomic", "write_json"]


def write_atomic(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` through a temporary file in the same folder.

    The temporary file replaces ``path`` only once complete and synced, so an
    interruption leaves the old file or none, never a partial one.
    """
    path = Path(path)
    if path.exists() and not path.is_file():  # os.replace would put a file in place of a device
        raise ValueError(f"cannot write {str(path)!r}: it exists and is not a regular file")
    directory = path.parent if str(path.parent) else Path(".")
    if not directory.is_dir():
        raise ValueError(f"cannot write {str(path)!r}: folder {str(directory)!r} does not exist")
    handle, temporary = tempfile.mkstemp(dir=directory, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(handle, "wb") as stream:
            stream.write(data)
            stream.flush()
            os.fsync(stream.fileno())
        os.chmod(temporary, 0o666 & ~_umask())  # mkstemp makes it private; give the usual mode
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise
    return path


@functools.cache
def _umask() -> int:
    # Read once, on first write (not at import): os.umask cannot be read without setting it.
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _plain(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"cannot write {type(value).__name__} to JSON")


def json_text(document: Any) -> str:
    """``document`` as indented JSON; NumPy values become plain numbers, NaN is refused."""
    return json.dumps(document, indent=2, default=_plain, allow_nan=False) + "\n"


def write_json(path: str | Path, document: Any) -> Path:
    """Write ``document`` as JSON to ``path`` atomically."""
    return write_atomic(path, json_text(document).encode("utf-8"))
