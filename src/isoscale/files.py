"""Files: results written atomically (never a half-written file, also on Ctrl-C), inputs read with a bound."""

from __future__ import annotations

import contextlib
import functools
import hashlib
import json
import os
import stat
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "READ_LIMIT",
    "json_text",
    "name_max",
    "read_limited",
    "temporary_prefix",
    "write_atomic",
    "write_json",
]

#: The largest input file read (a study, a URDF): 10 MiB, far above any real one.
READ_LIMIT = 10 * 2**20

# What mkstemp adds to the prefix: 8 random characters and the suffix.
_TEMPORARY_TAIL = len("XXXXXXXX.tmp")

_FILE_TYPES = (
    (stat.S_ISDIR, "a folder"),
    (stat.S_ISFIFO, "a FIFO"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISSOCK, "a socket"),
)


def read_limited(path: str | Path, what: str, limit: int = READ_LIMIT) -> bytes:
    """The bytes of the regular file ``path``, at most ``limit`` of them.

    The file is opened without blocking (a FIFO would otherwise wait for a
    writer forever) and read only if it is a regular file, so that neither a
    FIFO nor a device such as ``/dev/zero`` is read without end.

    Parameters
    ----------
    path : str or Path
        The file.
    what : str
        What the file is, for messages: ``"study file"``, ``"URDF file"``.
    limit : int
        The largest size accepted, in bytes.

    Raises
    ------
    ValueError
        Naming the file and ``what``: missing, not a regular file, larger
        than ``limit`` or unreadable.
    """
    name = str(path)
    try:
        handle = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError:
        raise ValueError(f"{name}: no such {what}") from None
    except OSError as error:
        raise ValueError(f"{name}: cannot read the {what} ({error.strerror or error})") from None
    try:
        mode = os.fstat(handle).st_mode
        if not stat.S_ISREG(mode):
            kind = next((name for test, name in _FILE_TYPES if test(mode)), "not a file")
            raise ValueError(f"{name}: the {what} is {kind}, not a regular file")
        os.set_blocking(handle, True)
        chunks, size = [], 0
        while size <= limit:  # read() may return less than asked: loop until the end or past the limit
            chunk = os.read(handle, limit + 1 - size)
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
    except OSError as error:
        raise ValueError(f"{name}: cannot read the {what} ({error.strerror or error})") from None
    finally:
        os.close(handle)
    if size > limit:
        raise ValueError(
            f"{name}: the {what} is larger than {limit / 2**20:g} MiB ({limit:,} bytes); is it the right file?"
        )
    return b"".join(chunks)


def name_max(folder: str | Path) -> int:
    """The longest file name (in bytes) that ``folder``'s file system accepts (255 if unknown)."""
    try:
        return int(os.pathconf(folder, "PC_NAME_MAX"))
    except (OSError, ValueError, AttributeError):  # no pathconf (Windows) or no such folder yet
        return 255


def temporary_prefix(path: Path) -> str:
    """The prefix of :func:`write_atomic`'s temporary file for ``path``, always short enough.

    ``.{name}.`` while the temporary name fits the file system; else a hash of
    the name, so that a long but valid name is written all the same.
    """
    prefix = f".{path.name}."
    folder = path.parent if str(path.parent) else Path(".")
    if len(os.fsencode(prefix)) + _TEMPORARY_TAIL <= name_max(folder):
        return prefix
    return f".{hashlib.sha256(os.fsencode(path.name)).hexdigest()[:16]}."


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
    handle, temporary = tempfile.mkstemp(dir=directory, prefix=temporary_prefix(path), suffix=".tmp")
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


def cache_folder(name: str, *first: str | None) -> Path | None:
    """The first writable ``<base>/isoscale/<name>`` folder, created if need be, or None.

    The bases, in order: ``first`` (such as ``$NUMBA_CACHE_DIR``), ``$XDG_CACHE_HOME``, then
    ``~/.cache``; a base that is unset or not an absolute path is passed over.
    """
    candidates = [*first, os.environ.get("XDG_CACHE_HOME")]
    with contextlib.suppress(RuntimeError):  # no home folder
        candidates.append(str(Path.home() / ".cache"))
    for base in candidates:
        if not base or not os.path.isabs(base):
            continue
        folder = Path(base) / "isoscale" / name
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError:
            continue
        if os.access(folder, os.W_OK):
            return folder
    return None
