"""Tuning files: JSON with exact floats in fpid's envelope, which names the format and carries a checksum.

Python writes floats as their shortest repr, which reads back to the same double; non-finite values (a
diverged candidate costs +inf) are not JSON, so they are written as the strings of
:data:`fpid_core._io.NONFINITE` and decoded where a number is expected (:func:`real_of`, :func:`reals_of`).
A file is ``{"schema", "fpid_version", "content", "sha256"}`` (:func:`fpid_core._io.dumps_envelope`); the
checksum covers the rest, so any edit of a saved result or checkpoint is detected when it is read. fpid 0.2
wrote ``{"format", "format_version", "sha256", "content"}`` (the checksum of the content alone), which is
still read.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from .._io import NONFINITE, atomic_write, dumps_envelope, jsonable, read_json

RESULT_FORMAT = "fpid-tune-result/2"
CHECKPOINT_FORMAT = "fpid-tune-checkpoint/2"
# What fpid 0.2 wrote: {"format": one of these, "format_version": 1, "sha256", "content"}.
_LEGACY = {"fpid.tune_result": RESULT_FORMAT, "fpid.tune_checkpoint": CHECKPOINT_FORMAT}
_LEGACY_VERSION = 1


def canonical(obj: Any) -> str:
    """``obj`` as canonical JSON (sorted keys, no spaces): what the checksum is taken of."""
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=False)


def normalized(settings: dict) -> dict:
    """The settings as they read back from JSON (what a checkpoint compares against)."""
    return json.loads(canonical(jsonable(settings)))


def real_of(v: Any, what: str) -> float:
    """A number read from a tuning file (a non-finite one stored as a string)."""
    if isinstance(v, str) and v in NONFINITE:
        return NONFINITE[v]
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ValueError(f"{what} must be a number, got {v!r}")
    return float(v)


def reals_of(v: Any, what: str) -> np.ndarray:
    """A (nested) list of numbers read from a tuning file, as an array."""
    if not isinstance(v, list):
        raise ValueError(f"{what} must be a list of numbers")

    def conv(item: Any) -> Any:
        return [conv(i) for i in item] if isinstance(item, list) else real_of(item, what)

    return np.array(conv(v), dtype=float)


_CONTAINER_KEYS = ("format", "format_version", "sha256", "content")


def write_container(path: Any, fmt: str, content: dict) -> Path:
    """Write ``content`` as a file of schema ``fmt``, atomically."""
    return atomic_write(path, dumps_envelope(fmt, {"content": content}, where="content").encode("utf-8"))


def _legacy_content(doc: dict, path: Any, what: str) -> tuple[str, Any]:
    """The schema and content of an fpid 0.2 container (its checksum is of the content alone)."""
    extra = sorted(set(doc) - set(_CONTAINER_KEYS))
    if extra:
        raise ValueError(f"{what} {os.fspath(path)!r} is not an fpid tuning file: it has the key(s) "
                         f"{', '.join(map(repr, extra))}, which fpid does not write")
    if doc.get("format_version") != _LEGACY_VERSION:
        raise ValueError(
            f"{what} {os.fspath(path)!r} has format version {doc.get('format_version')!r}; "
            f"this fpid reads {_LEGACY_VERSION}"
        )
    content = doc.get("content")
    if not isinstance(content, dict) or hashlib.sha256(canonical(content).encode()).hexdigest() != doc.get("sha256"):
        raise ValueError(f"{what} {os.fspath(path)!r} is corrupt: its content does not match its checksum")
    return _LEGACY[doc["format"]], content


def read_container(path: Any, fmt: str, what: str) -> dict:
    """The content of a file of schema ``fmt`` (or fpid 0.2's container of it); ValueError naming ``what`` if
    it is anything else."""
    doc = read_json(path, what, require_checksum=(RESULT_FORMAT, CHECKPOINT_FORMAT))
    if not isinstance(doc, dict) or (doc.get("format") not in _LEGACY
                                     and doc.get("schema") not in (RESULT_FORMAT, CHECKPOINT_FORMAT)):
        raise ValueError(f"{what} {os.fspath(path)!r} is not an fpid tuning file")
    if "format" in doc:
        schema, content = _legacy_content(doc, path, what)
    else:
        # A key fpid does not write (a "format" beside the schema, say) means another writer: not ours to trust.
        extra = sorted(set(doc) - {"schema", "fpid_version", "content"})
        if extra:
            raise ValueError(f"{what} {os.fspath(path)!r} is not an fpid tuning file: it has the key(s) "
                             f"{', '.join(map(repr, extra))}, which fpid does not write")
        schema, content = doc["schema"], doc.get("content")
        if not isinstance(content, dict):
            raise ValueError(f"{what} {os.fspath(path)!r} is corrupt: its content is not a table")
    if schema != fmt:
        kind = "a saved result" if schema == RESULT_FORMAT else "a checkpoint"
        raise ValueError(f"{what} {os.fspath(path)!r} is {kind}, not a {fmt.split('-')[-1].split('/')[0]}")
    return content
