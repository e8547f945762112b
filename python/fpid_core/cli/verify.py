"""`fpid verify FILE.json`: check a JSON file fpid wrote, and re-simulate the gains it stores, bit for bit."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from ._common import CommandError, EXIT_OK


def add_parser(sub: Any) -> None:
    p = sub.add_parser("verify", help="check a JSON file fpid wrote; re-simulate the gains of results and tune "
                                      "results, bit for bit")
    p.add_argument("results", help="a JSON file fpid wrote: results.json of fpid reproduce (the protocol or "
                                   "--setting literal), a saved tune result, or any other (its checksum)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Check a JSON file fpid wrote (its envelope's checksum, on reading) and re-simulate what it stores: every
    cell of an ``fpid reproduce`` results.json (the held-out protocol's or the literal setting's), the cost of
    a saved tune result's gains; other kinds are checked by their checksum alone."""
    from ..paper import experiments, protocol
    from ..tuning import container
    from .._io import decode_nonfinite, read_json

    path = Path(args.results)
    try:
        doc = decode_nonfinite(read_json(path, "results file"))
    except ValueError as e:
        raise CommandError(str(e)) from None
    kind = (doc.get("schema") or doc.get("format")) if isinstance(doc, dict) else None
    if not isinstance(kind, str):
        raise CommandError(f"{path}: not a file fpid writes (it names no schema)")
    if kind in protocol.SCHEMAS:
        protocol.verify(doc)
        n = sum(len(variants) for robots in doc["runs"].values() for paths in robots.values()
                for variants in paths.values())
        print(f"{path}: every stored cell re-simulates bit for bit ({len(doc['runs'])} seed(s), {n} tunings)")
    elif kind.startswith("fpid-results/") and "gains" in (doc.get("metadata") or {}):
        from ..report import read_results

        try:
            literal = read_results(path)  # the literal setting's schema (a 0.1 file's windows renamed)
        except ValueError as e:
            raise CommandError(str(e)) from None
        experiments.verify(literal)
        n = sum(len(per) for per in literal["metadata"]["gains"].values())
        print(f"{path}: every stored cell re-simulates bit for bit (the literal setting, {n} tunings)")
    elif kind in (container.RESULT_FORMAT, "fpid.tune_result"):
        _verify_tune_result(path)
    else:
        print(f"{path}: a {kind} file, intact (its checksum); fpid verify re-simulates the results of fpid "
              "reproduce and saved tune results")
    return EXIT_OK


def _verify_tune_result(path: Path) -> None:
    """The cost of the saved gains, evaluated again, is the saved cost, bit for bit."""
    import numpy as np

    from ..tuning.result import load_result

    try:
        res = load_result(path)
    except ValueError as e:
        raise CommandError(str(e)) from None
    got = float(res.cost()(np.asarray(res.x, dtype=float)[None, :])[0])
    if got != res.fun and not (np.isnan(got) and np.isnan(res.fun)):
        raise ValueError(f"{path}: the saved gains do not re-evaluate: stored cost {res.fun!r}, the gains give "
                         f"{got!r}")
    print(f"{path}: the saved gains re-evaluate to the saved cost bit for bit ({res.fun!r})")
