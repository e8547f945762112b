"""``results.json`` and ``results.md`` on disk.

Strict JSON (no ``NaN``/``Infinity`` tokens): a non-finite float is written as the string ``"inf"``,
``"-inf"`` or ``"nan"``, and :func:`read_results` turns those strings back into floats. Files are written
atomically: a temporary file in the same folder, flushed and fsynced, then ``os.replace``.
"""

from __future__ import annotations

import os
from collections.abc import Mapping

from .. import _names
from .._io import atomic_write_text, decode_nonfinite, dumps_envelope, read_json
from .markdown import results_markdown
from .results import SCHEMA, normalised


def results_json(results: Mapping) -> str:
    """The text of ``results.json`` (strict JSON, sorted keys not imposed: the dict's order is kept)."""
    doc = normalised(results)
    return dumps_envelope(doc["schema"], doc, indent=2, where="results")


def write_results(results: Mapping, folder: str | os.PathLike, *, markdown: bool = True) -> dict[str, str]:
    """Write ``results.json`` (and ``results.md``) into ``folder``, each atomically.

    Both texts are built before anything is written, so a malformed results dict leaves the folder as it
    was.

    Returns
    -------
    dict
        ``{"json": path[, "markdown": path]}``.
    """
    folder = os.fspath(folder)
    text = results_json(results)
    md = results_markdown(results) if markdown else None
    out = {"json": os.path.join(folder, "results.json")}
    atomic_write_text(out["json"], text)
    if md is not None:
        out["markdown"] = os.path.join(folder, "results.md")
        atomic_write_text(out["markdown"], md)
    return out


def read_results(path: str | os.PathLike) -> dict:
    """Read a ``results.json`` written by :func:`write_results` (non-finite floats restored)."""
    from ..paper.protocol import SCHEMAS as PROTOCOL_SCHEMAS  # the protocol imports this module

    results = decode_nonfinite(read_json(path, "results file"))
    known = ("fpid-results/1", SCHEMA, *PROTOCOL_SCHEMAS)
    schema = results.get("schema") if isinstance(results, dict) else None
    if schema not in known:
        raise ValueError(f"results file {os.fspath(path)!r} has schema {schema!r}; this fpid reads "
                         f"{', '.join(map(repr, known))}")
    # fpid 0.1 (schema fpid-results/1) named the MSE windows "paper" and "strict".
    if schema == "fpid-results/1":
        results = {**_names.upgrade_windows(results), "schema": SCHEMA}
    return results


__all__ = ["atomic_write_text", "read_results", "results_json", "write_results"]
