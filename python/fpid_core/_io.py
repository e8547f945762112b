"""File helpers shared by the package (private)."""

from __future__ import annotations

import math
import os
import secrets
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python < 3.11
    import tomli as tomllib

# Strict JSON has no NaN or Infinity, and a diverged run costs +inf: non-finite floats are stored as these
# strings and decoded where a number is expected. Finite floats are written as their shortest repr, which
# reads back to the same double.
NONFINITE = {"inf": math.inf, "-inf": -math.inf, "nan": math.nan}


def jsonable(obj: Any, where: str = "value") -> Any:
    """``obj`` as plain JSON types (numpy scalars and arrays included, non-finite floats as strings)."""
    if isinstance(obj, Mapping):
        return {str(k): jsonable(v, f"{where}[{k!r}]") for k, v in obj.items()}
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        v = float(obj)
        if math.isfinite(v):
            return v
        return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf")
    if obj is None or isinstance(obj, str):
        return obj
    if isinstance(obj, np.ndarray):
        return [jsonable(x, f"{where}[{i}]") for i, x in enumerate(obj.tolist())]
    if isinstance(obj, (list, tuple)):
        return [jsonable(x, f"{where}[{i}]") for i, x in enumerate(obj)]
    if isinstance(obj, os.PathLike):
        return os.fspath(obj)
    raise TypeError(f"{where} is not JSON-ready: {type(obj).__name__} {obj!r}")


def decode_nonfinite(obj: Any) -> Any:
    """Undo :func:`jsonable`'s strings for non-finite floats, everywhere in ``obj``."""
    if isinstance(obj, dict):
        return {k: decode_nonfinite(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [decode_nonfinite(v) for v in obj]
    if isinstance(obj, str) and obj in NONFINITE:
        return NONFINITE[obj]
    return obj


def atomic_write(path: str | os.PathLike, data: bytes) -> Path:
    """Write ``data`` to ``path`` so that a reader sees either the old file or the whole new one.

    The bytes go to a new temporary file in the destination folder (same file system, so the rename is
    atomic), are flushed and fsync'ed, and the file then replaces ``path`` with :func:`os.replace`. On any
    failure, including KeyboardInterrupt, the temporary file is removed and a previous ``path`` is left
    untouched; after the rename the folder is fsync'ed too. Missing folders are created. The new file gets the usual permissions of a new file (0o666 minus the umask).

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    target = Path(path)
    folder = target.resolve().parent
    folder.mkdir(parents=True, exist_ok=True)
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0)
    for _ in range(100):
        tmp = folder / f".{target.name}.{secrets.token_hex(6)}.tmp"
        try:
            fd = os.open(tmp, flags, 0o666)  # the umask applies, as for any new file
            break
        except FileExistsError:
            continue
    else:  # pragma: no cover - 100 collisions of 48 random bits
        raise FileExistsError(f"could not create a temporary file in {folder}")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, target)
    except BaseException as exc:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        if isinstance(exc, OSError) and exc.filename is None:
            # write() and fsync() errors (a full disk) name no file: say which one could not be written.
            raise OSError(exc.errno, f"cannot write {target}: {exc.strerror or exc}", str(target)) from exc
        raise
    _sync_folder(folder)
    return target


def atomic_write_text(path: str | os.PathLike, text: str, encoding: str = "utf-8") -> Path:
    """:func:`atomic_write` of ``text`` encoded with ``encoding``."""
    return atomic_write(path, text.encode(encoding))


def _sync_folder(folder: Path) -> None:
    """Make the rename itself durable (POSIX); a no-op where folders cannot be opened."""
    if not hasattr(os, "O_DIRECTORY"):
        return
    try:
        dfd = os.open(folder, os.O_RDONLY | os.O_DIRECTORY)
    except OSError:
        return
    try:
        os.fsync(dfd)
    except OSError:
        pass
    finally:
        os.close(dfd)


def parse_toml(text: str, source: str, error: type[Exception] = ValueError) -> dict[str, Any]:
    """TOML text as a dict; a syntax error becomes ``error("<source>: <what, at which line>")``."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise error(f"{source}: {e}") from None
