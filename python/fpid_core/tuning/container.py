"""Tuning files: JSON with exact floats inside a container that names its format and carries a checksum.

Python writes floats as their shortest repr, which reads back to the same double; non-finite values (a
diverged candidate costs +inf) are not JSON, so they are written as the strings of
:data:`fpid_core._io.NONFINITE` and decoded where a number is expected (:func:`real_of`, :func:`reals_of`).
A container is ``{"format", "format_version", "sha256", "content"}``; the checksum is of the content's
canonical JSON, so any edit of a saved result or checkpoint is detected when it is read.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from .._io import NONFINITE, atomic_write, jsonable, read_json

RESULT_FORMAT = "fpid.tune_result"
CHECKPOINT_FORMAT = "fpid.tune_checkpoint"
FORMAT_VERSION = 1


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
    """Write ``content`` as a container of format ``fmt``, atomically."""
    body = jsonable(content)
    text = json.dumps(
        {
            "format": fmt,
            "format_version": FORMAT_VERSION,
            "sha256": hashlib.sha256(canonical(body).encode()).hexdigest(),
            "content": body,
        },
        allow_nan=False,
    )
    return atomic_write(path, text.encode("utf-8"))


def read_container(path: Any, fmt: str, what: str) -> dict:
    """The content of a container of format ``fmt``; ValueError naming ``what`` if it is anything else."""
    doc = read_json(path, what)
    if not isinstance(doc, dict) or doc.get("format") not in (RESULT_FORMAT, CHECKPOINT_FORMAT):
        raise ValueError(f"{what} {os.fspath(path)!r} is not an fpid tuning file")
    # A key fpid does not write (a "schema" naming another format, say) means another writer: not ours to trust.
    extra = sorted(set(doc) - set(_CONTAINER_KEYS))
    if extra:
        raise ValueError(f"{what} {os.fspath(path)!r} is not an fpid tuning file: it has the key(s) "
                         f"{', '.join(map(repr, extra))}, which fpid does not write")
    if doc["format"] != fmt:
        kind = "a saved result" if doc["format"] == RESULT_FORMAT else "a checkpoint"
        raise ValueError(f"{what} {os.fspath(path)!r} is {kind}, not a {fmt.split('_')[-1]}")
    if doc.get("format_version") != FORMAT_VERSION:
        raise ValueError(
            f"{what} {os.fspath(path)!r} has format version {doc.get('format_version')!r}; "
            f"this fpid reads {FORMAT_VERSION}"
        )
    content = doc.get("content")
    if not isinstance(content, dict) or hashlib.sha256(canonical(content).encode()).hexdigest() != doc.get("sha256"):
        raise ValueError(f"{what} {os.fspath(path)!r} is corrupt: its content does not match its checksum")
    return content
