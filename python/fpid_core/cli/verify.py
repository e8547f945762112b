"""`fpid verify RESULTS.json`: re-simulate the stored gains of `fpid reproduce`, bit for bit."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from ._common import CommandError, EXIT_OK


def add_parser(sub: Any) -> None:
    p = sub.add_parser("verify", help="re-simulate the gains of an fpid reproduce results.json, bit for bit")
    p.add_argument("results", help="results.json written by fpid reproduce (the protocol or --setting literal)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Re-simulate the gains stored in an ``fpid reproduce`` results.json (the held-out protocol's or the literal
    setting's) and check every cell bit for bit."""
    from ..paper import protocol
    from .._io import decode_nonfinite, read_json

    path = Path(args.results)
    try:
        results = decode_nonfinite(read_json(path, "results file"))
    except ValueError as e:
        raise CommandError(str(e)) from None
    if not isinstance(results, dict):
        raise CommandError(f"{path}: not an fpid reproduce results file")
    if results.get("schema") in protocol.SCHEMAS:
        protocol.verify(results)
        n = sum(len(variants) for robots in results["runs"].values() for paths in robots.values()
                for variants in paths.values())
        print(f"{path}: every stored cell re-simulates bit for bit ({len(results['runs'])} seed(s), {n} tunings)")
        return EXIT_OK
    from ..paper import experiments
    from ..report import read_results

    try:
        literal = read_results(path)  # the literal setting's schema (a 0.1 file's windows renamed)
    except ValueError as e:
        raise CommandError(str(e)) from None
    experiments.verify(literal)
    n = sum(len(per) for per in literal["metadata"]["gains"].values())
    print(f"{path}: every stored cell re-simulates bit for bit (the literal setting, {n} tunings)")
    return EXIT_OK
