"""File helpers shared by the package (private)."""

from __future__ import annotations

import contextlib
import hashlib
import json
import math
import os
import secrets
import socket
import stat
import sys
import time
from collections.abc import Iterator
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from . import _limits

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


def dumps_json(obj: Any, indent: int | None = None, where: str = "value") -> str:
    """The one way fpid writes a JSON file: strict JSON (no ``NaN`` / ``Infinity``, which most JSON readers
    refuse), non-finite floats as the strings of :data:`NONFINITE`, and a final newline."""
    return json.dumps(jsonable(obj, where), indent=indent, allow_nan=False) + "\n"


#: The keys of fpid's envelope, which every JSON file fpid writes carries at its top level: ``schema`` names
#: the kind of file and its version (``"fpid-results/2"``), ``fpid_version`` the writer, ``sha256`` the
#: checksum of everything else (its canonical JSON: sorted keys, no spaces), so an edit is found on reading.
ENVELOPE_KEYS = ("schema", "fpid_version", "sha256")


def _checksum(doc: Mapping[str, Any]) -> str:
    body = {k: v for k, v in doc.items() if k != "sha256"}
    return hashlib.sha256(json.dumps(body, sort_keys=True, separators=(",", ":"), allow_nan=False).encode()).hexdigest()


def dumps_envelope(schema: str, payload: Mapping[str, Any], indent: int | None = None, where: str = "value") -> str:
    """``payload`` as a JSON file of kind ``schema`` in fpid's envelope (:data:`ENVELOPE_KEYS`), written as
    :func:`dumps_json` writes; envelope keys already in ``payload`` (a file read back) are replaced."""
    from ._version import __version__

    doc = {"schema": schema, "fpid_version": __version__,
           **jsonable({k: v for k, v in payload.items() if k not in ENVELOPE_KEYS}, where)}
    doc["sha256"] = _checksum(doc)
    return json.dumps(doc, indent=indent, allow_nan=False) + "\n"


def decode_nonfinite(obj: Any) -> Any:
    """Undo :func:`jsonable`'s strings for non-finite floats, everywhere in ``obj``."""
    if isinstance(obj, dict):
        return {k: decode_nonfinite(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [decode_nonfinite(v) for v in obj]
    if isinstance(obj, str) and obj in NONFINITE:
        return NONFINITE[obj]
    return obj


def _kind(mode: int) -> str:
    return ("folder" if stat.S_ISDIR(mode) else "FIFO" if stat.S_ISFIFO(mode) else "socket" if stat.S_ISSOCK(mode)
            else "character device" if stat.S_ISCHR(mode) else "block device" if stat.S_ISBLK(mode)
            else "symbolic link" if stat.S_ISLNK(mode) else "special file")


def output_target(path: str | os.PathLike, what: str = "output file") -> Path:
    """``path`` as a file fpid may write: missing, or an existing regular file (``what`` names it in messages).

    An output is written whole beside its target and renamed over it, which would put a regular file in place
    of a device (``/dev/null`` included), a FIFO or a socket, and in place of a symbolic link rather than
    through it. None of these is what the user asked for, so each is refused before anything is written.

    Raises
    ------
    ValueError
        Naming the path and what it is.
    """
    p = Path(path)
    try:
        mode = os.lstat(p).st_mode
    except (FileNotFoundError, NotADirectoryError):
        return p  # a missing parent is created, or reported by the write itself
    if stat.S_ISREG(mode):
        return p
    if stat.S_ISLNK(mode):
        raise ValueError(
            f"{what} {os.fspath(p)!r} is a symbolic link (to {os.readlink(p)!r}); fpid writes a new file and "
            "renames it into place, which would replace the link, not its target: give the target's path"
        )
    raise ValueError(
        f"{what} {os.fspath(p)!r} is a {_kind(mode)}, not a regular file; fpid writes its outputs only to "
        "regular files (written whole, then renamed into place)"
    )


def atomic_write(path: str | os.PathLike, data: bytes) -> Path:
    """Write ``data`` to ``path`` so that a reader sees either the old file or the whole new one.

    The bytes go to a new temporary file in the destination folder (same file system, so the rename is
    atomic), are flushed and fsync'ed, and the file then replaces ``path`` with :func:`os.replace`. On any
    failure, including KeyboardInterrupt, the temporary file is removed and a previous ``path`` is left
    untouched; after the rename the folder is fsync'ed too. Missing folders are created. The new file gets the usual permissions of a new file (0o666 minus the umask).
    Only a regular file is ever replaced: anything else at ``path`` is refused by :func:`output_target`.

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    target = output_target(path)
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


def read_regular(path: str | os.PathLike, what: str, size_limit: str | None = None) -> bytes:
    """The bytes of ``path``, which must be a regular file (``what`` names it in messages).

    A FIFO, a device or a folder is refused before anything is read: reading a FIFO blocks until some
    writer appears, a device may never end. The file is opened non-blocking for the same reason (opening a
    FIFO for reading waits for a writer). With ``size_limit`` (a name of :class:`fpid_core._limits.Limits`)
    a larger file is refused from its size, and at most that many bytes are ever read.

    Raises
    ------
    FileNotFoundError
        If there is no such file.
    ValueError
        If it is not a regular file, or larger than the limit.
    """
    p = os.fspath(path)
    try:
        fd = os.open(p, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_BINARY", 0))
    except FileNotFoundError:
        raise FileNotFoundError(f"{what} {p!r} does not exist") from None
    mode = os.fstat(fd).st_mode
    if not stat.S_ISREG(mode):
        os.close(fd)
        raise ValueError(f"{what} {p!r} is a {_kind(mode)}, not a regular file")
    with os.fdopen(fd, "rb") as f:
        if size_limit is None:
            return f.read()
        limit = getattr(_limits.current_limits(), size_limit)
        _limits.check(size_limit, os.fstat(fd).st_size, f"the size of {what} {p!r} in bytes")
        data = f.read(limit + 1)  # a file that grows after the check
        _limits.check(size_limit, len(data), f"the size of {what} {p!r} in bytes")
        return data


def read_number_rows(path: str | os.PathLike, what: str, size_limit: str) -> np.ndarray:
    """The rows of numbers of a text file (``what`` names it): an ``(n, width)`` array.

    Commas or semicolons separate the numbers, ``#`` starts a comment, and the first line that is not a comment
    may be a header (one line: a second would more likely be data fpid cannot read than a header). The file is read as :func:`read_regular` does (``size_limit`` a name of the limits), and its
    line count is checked against the ``samples`` limit before anything is parsed.

    Raises
    ------
    ValueError
        Naming the file (and the line) when it cannot be read, holds no rows, or a row is not numbers, or not
        as many as the first row.
    """
    p = os.fspath(path)
    try:
        text = read_regular(path, what, size_limit).decode("utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ValueError(f"cannot read {p}: {exc}") from None
    # Counted before parsing: a row of floats takes ~25x its text in Python objects.
    _limits.check("samples", text.count("\n"), f"the number of lines of {what} {p!r}")
    rows: list[list[float]] = []
    header = None  # the line number of the header, once one was skipped
    for lineno, line in enumerate(text.splitlines(), 1):
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        try:
            row = [float(v) for v in line.replace(";", ",").split(",")]
        except ValueError:
            if not rows and header is None:
                header = lineno
                continue
            after = f" (line {header} was taken for the header)" if not rows else ""
            raise ValueError(f"{p}, line {lineno}: not a row of numbers{after}: {json.dumps(line)}") from None
        if rows and len(row) != len(rows[0]):
            raise ValueError(f"{p}, line {lineno}: {len(row)} numbers, where the first row has {len(rows[0])}")
        rows.append(row)
    if not rows:
        raise ValueError(f"{p}: no rows of numbers")
    return np.asarray(rows, dtype=float)


def read_json(path: str | os.PathLike, what: str, require_checksum: tuple[str, ...] = ()) -> Any:
    """The JSON document in the regular file ``path`` (see :func:`read_regular`), non-finite strings kept: the one
    reader of every JSON file fpid reads. A document in fpid's envelope (:data:`ENVELOPE_KEYS`) has its checksum
    checked and removed; ``require_checksum`` names the schemas whose files must carry one (those that always
    have), and such a file without one is refused.

    Raises
    ------
    ValueError
        If it is not a regular file or larger than the ``json_bytes`` limit (a 3 GiB file was a MemoryError);
        ``"<what> '<path>' is corrupt: ..."`` if it is not UTF-8 JSON, nests deeper than the ``json_depth``
        limit (the readers that walk it recurse: a deep document was a RecursionError traceback) or does not
        match its checksum.
    """
    p = os.fspath(path)
    raw = read_regular(p, what, "json_bytes")
    try:
        doc = json.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as e:
        raise ValueError(f"{what} {p!r} is corrupt: not valid JSON ({e})") from None
    except RecursionError:
        doc = None
        depth = math.inf
    else:
        depth = _depth(doc)
    limit = _limits.current_limits().json_depth
    if depth > limit:
        raise ValueError(f"{what} {p!r} is corrupt: nested deeper than {limit} levels (json_depth)")
    if isinstance(doc, dict) and "schema" in doc:
        # fpid's envelope: the checksum is checked here, once for every reader, and not passed on.
        if "sha256" in doc:
            try:
                sealed = doc["sha256"] == _checksum(doc)
            except ValueError:  # NaN or Infinity, which fpid never writes
                sealed = False
            if not sealed:
                raise ValueError(f"{what} {p!r} is corrupt: its content does not match its checksum (sha256)")
            del doc["sha256"]
        elif doc["schema"] in require_checksum:
            raise ValueError(f"{what} {p!r} is corrupt: it has no checksum (sha256)")
    return doc


def _depth(doc: Any) -> int:
    """Nesting depth of a parsed JSON document, without recursion."""
    deepest, stack = 0, [(doc, 1)]
    while stack:
        obj, d = stack.pop()
        deepest = max(deepest, d)
        items = obj.values() if isinstance(obj, dict) else obj if isinstance(obj, list) else ()
        stack.extend((v, d + 1) for v in items if isinstance(v, (dict, list)))
    return deepest


def clean_temporaries(folder: str | os.PathLike, name: str) -> list[Path]:
    """Remove the temporary files :func:`atomic_write` leaves for ``folder / name`` when its writer is killed
    (``name`` may be a glob pattern: ``"*"`` for every file of the folder).

    Only safe while no other writer of that file runs: call it holding the folder's :func:`folder_lock`.
    """
    removed = []
    for tmp in Path(folder).glob(f".{name}.*.tmp"):
        try:
            tmp.unlink()
            removed.append(tmp)
        except FileNotFoundError:
            pass
    return removed


class FolderInUse(OSError):
    """Another live process holds the output folder's lock."""


@contextlib.contextmanager
def folder_lock(folder: str | os.PathLike, command: str) -> Iterator[Path]:
    """Hold an exclusive lock on an output folder for the ``with`` block; FolderInUse names the holder.

    The lock is ``flock`` on ``<folder>/.fpid.lock``, which records who holds it. The kernel releases it
    when its holder exits, however it exits, so the lock of a killed process is simply taken over; the file
    itself stays. Where ``fcntl`` does not exist (Windows) the folder is not locked.
    """
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX
        yield Path(folder)
        return
    lock = Path(folder) / ".fpid.lock"
    fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o666)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 4096, 0).decode("utf-8", "replace").strip() or "another process"
            raise FolderInUse(
                f"{os.fspath(folder)} is in use by {holder} (lock file {os.fspath(lock)}); wait for it to finish "
                "or write to another folder"
            ) from None
        stamp = time.strftime("%Y-%m-%d %H:%M:%S", time.localtime())
        text = f"{command} (pid {os.getpid()} on {socket.gethostname()}, since {stamp})\n".encode()
        os.ftruncate(fd, 0)
        os.pwrite(fd, text, 0)
        yield lock
    finally:
        os.close(fd)  # releases the lock


def parse_toml(text: str, source: str, error: type[Exception] = ValueError) -> dict[str, Any]:
    """TOML text as a dict; a syntax error becomes ``error("<source>: <what, at which line>")``."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise error(f"{source}: {e}") from None
    except RecursionError:  # tomllib parses nested arrays and inline tables recursively
        raise error(f"{source}: arrays or tables nested too deeply to be a configuration") from None


def read_toml(path: str | os.PathLike, what: str, error: type[Exception] = ValueError) -> dict[str, Any]:
    """A TOML file (``what`` names it) as a dict: a regular file within the ``config_bytes`` limit, decoded as UTF-8;
    every failure is ``error(message)`` naming the file."""
    try:
        data = read_regular(path, what, "config_bytes")
        text = data.decode("utf-8")
    except (OSError, UnicodeDecodeError, ValueError) as e:
        raise error(f"{os.fspath(path)}: cannot read: {e}") from None
    return parse_toml(text, os.fspath(path), error)
