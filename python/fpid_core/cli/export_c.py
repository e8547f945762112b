"""`fpid export-c RESULT.json|FILE.fis|FILE.fistree --out DIR`: C code of a tuned controller, of a fuzzy system or of
a FIS tree."""

from __future__ import annotations

import argparse
import re
from pathlib import Path
from typing import Any

from ._common import EXIT_OK, CommandError


def add_parser(sub: Any) -> None:
    p = sub.add_parser("export-c", help="write C code (NAME.h, NAME.c) of a tuned controller, a .fis system or a "
                       ".fistree tree")
    p.add_argument("source", help="a result.json of `fpid tune` (the controller), a MATLAB .fis file (the system) or "
                   "a .fistree file (a FIS tree, docs/fis_trees.md)")
    p.add_argument("--out", required=True, help="folder for NAME.h and NAME.c (created if missing)")
    p.add_argument("--name", help="C prefix of every symbol (default: from the file name)")
    p.add_argument("--precision", choices=("double", "single"), default="double",
                   help="double: the core's numbers; single: float throughout")
    p.add_argument("--samples", type=int, default=101,
                   help="output samples of a .fis system or of a tree's members (MATLAB: 101)")
    p.add_argument("--sampling", choices=("linspace", "midpoint"), default="linspace",
                   help="output sample placement of a .fis system or of a tree's members")
    p.add_argument("--form", choices=("exact", "table"), default="exact",
                   help="exact: the inference as the core runs it; table: each FLC as a bilinear lookup table")
    p.add_argument("--grid", type=int, default=None, help="table nodes per input (form table; default 65)")
    p.add_argument("--force", action="store_true", help="overwrite existing files")
    p.set_defaults(func=run)


def _default_name(path: Path) -> str:
    stem = re.sub(r"\W", "_", path.stem)
    return stem if re.match(r"[A-Za-z_]", stem) else f"c_{stem}"


def run(args: argparse.Namespace) -> int:
    from .. import codegen
    from ..fuzzy import FIS, read_fis, read_fistree
    from ..fuzzy.type2 import refuse_type2

    src_path = Path(args.source)
    if not src_path.is_file():
        raise CommandError(f"{args.source}: no such file")
    name = args.name if args.name is not None else _default_name(src_path)
    is_fis = src_path.suffix.lower() in (".fis", ".fistree")
    if src_path.suffix.lower() == ".fistree":
        src = codegen.export_fis(read_fistree(src_path), name, args.precision, args.samples, args.sampling, args.form,
                                 args.grid)
    elif is_fis:
        fis = read_fis(src_path)
        refuse_type2(fis, "C code generation")  # a TypeError, which main() reports
        assert isinstance(fis, FIS)
        src = codegen.export_fis(fis, name, args.precision, args.samples, args.sampling, args.form, args.grid)
    else:
        src = codegen.export_result(src_path, name, args.precision, args.form, args.grid)
    try:
        written = src.write(args.out, force=args.force)
    except FileExistsError as e:
        raise CommandError(str(e).replace("force=True (--force)", "--force")) from None
    for p in written:
        print(f"wrote {p}")
    if src.deviation is not None:
        print(f"lookup table: max deviation from the exact FLC over a dense grid of its input ranges: {src.deviation:.3g}")
    if not is_fis and (args.form == "table" or args.precision == "single"):
        _report_closed_loop(src_path, src)
    return EXIT_OK


def _report_closed_loop(result: Path, src: Any) -> None:
    """The approximate forms change the controller: how much, on the result's own scenarios."""
    from .. import codegen

    if codegen.find_compiler() is None:
        print("closed loop: not checked (no C compiler found)")
        return
    for k, row in enumerate(codegen.closed_loop_check(result, src)):
        cells = ", ".join(f"{c} {row[c]:.4g} -> {row['generated_' + c]:.4g}" for c in ("mse_x", "mse_y", "mse_theta"))
        print(f"closed loop, scenario {k}: {cells}; max pose difference {row['max_pose_difference']:.3g}")
