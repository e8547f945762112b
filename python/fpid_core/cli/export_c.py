"""`fpid export-c RESULT.json|FILE.fis --out DIR`: C code of a tuned controller or of a fuzzy system."""

from __future__ import annotations

import argparse
import re
from pathlib import Path
from typing import Any

from ._common import EXIT_OK, CommandError


def add_parser(sub: Any) -> None:
    p = sub.add_parser("export-c", help="write C code (NAME.h, NAME.c) of a tuned controller or a .fis system")
    p.add_argument("source", help="a result.json of `fpid tune` (the controller) or a MATLAB .fis file (the system)")
    p.add_argument("--out", required=True, help="folder for NAME.h and NAME.c (created if missing)")
    p.add_argument("--name", help="C prefix of every symbol (default: from the file name)")
    p.add_argument("--precision", choices=("double", "single"), default="double",
                   help="double: the core's numbers; single: float throughout")
    p.add_argument("--samples", type=int, default=101, help="output samples of a .fis system (MATLAB: 101)")
    p.add_argument("--sampling", choices=("linspace", "midpoint"), default="linspace",
                   help="output sample placement of a .fis system")
    p.add_argument("--force", action="store_true", help="overwrite existing files")
    p.set_defaults(func=run)


def _default_name(path: Path) -> str:
    stem = re.sub(r"\W", "_", path.stem)
    return stem if re.match(r"[A-Za-z_]", stem) else f"c_{stem}"


def run(args: argparse.Namespace) -> int:
    from .. import codegen
    from ..fuzzy import read_fis

    src_path = Path(args.source)
    if not src_path.is_file():
        raise CommandError(f"{args.source}: no such file")
    name = args.name if args.name is not None else _default_name(src_path)
    if src_path.suffix.lower() == ".fis":
        src = codegen.export_fis(read_fis(src_path), name, args.precision, args.samples, args.sampling)
    else:
        src = codegen.export_result(src_path, name, args.precision)
    try:
        written = src.write(args.out, force=args.force)
    except FileExistsError as e:
        raise CommandError(str(e).replace("force=True (--force)", "--force")) from None
    for p in written:
        print(f"wrote {p}")
    return EXIT_OK
