"""`fpid study-report DIR`: the markdown summary (and a figure) of a study's results folder."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from ._common import EXIT_OK, CommandError


def add_parser(sub: Any) -> None:
    p = sub.add_parser("study-report", help="summarise a study's results folder: DIR/report.md (and report.png)")
    p.add_argument("folder", help="the results folder of fpid study")
    p.add_argument("--no-plot", action="store_true", help="skip the figure (no matplotlib needed)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Write ``report.md`` (and ``report.png``) into the folder and print the table."""
    from .._io import atomic_write_text
    from ..study import report

    folder = Path(args.folder)
    try:
        name = json.loads((folder / "manifest.json").read_text(encoding="utf-8"))["name"]
    except (OSError, ValueError, KeyError, TypeError) as e:
        raise CommandError(f"{folder}: not a study results folder ({e})") from None
    rows = report.read_rows(folder)
    text = report.markdown(report.summarize(rows), name)
    atomic_write_text(folder / "report.md", text)
    if not args.no_plot:
        from ..plotting.study import study_figure

        study_figure(rows, title=name, path=folder / "report.png")
    print(text, end="")
    return EXIT_OK
