"""`fpid convert IN OUT [--from F] [--to F] [--defuzz M]`: a fuzzy system from one file format to another (.fis,
.fll, .fcl).

MATLAB's bisector / mom / som / lom and fuzzylite's (fl_bisector, ...) compute different values, and no format
holds the other tool's: FLL and FCL cannot say MATLAB's, and a .fis for MATLAB cannot hold fuzzylite's. Such a
conversion is refused, naming the method, unless ``--defuzz`` names the method to write; the change is stated on
stderr. So is a setting the output format cannot hold (a .fis has no input clamp or no-fire value, FCL no input
clamp: ``formats.dropped_settings``).
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path
from typing import Any

from ._common import EXIT_OK, CommandError

_FORMATS = ("fis", "fll", "fcl")


def add_parser(sub: Any) -> None:
    p = sub.add_parser("convert", help="convert a fuzzy system between MATLAB .fis, fuzzylite .fll and IEC FCL")
    p.add_argument("input", help="the system to read")
    p.add_argument("output", help="the file to write")
    p.add_argument("--from", dest="from_format", choices=_FORMATS, help="the input's format (default: its extension)")
    p.add_argument("--to", dest="to_format", choices=_FORMATS, help="the output's format (default: its extension)")
    p.add_argument("--force", action="store_true", help="overwrite an existing output")
    p.add_argument("--block", help="an FCL input's FUNCTION_BLOCK to read (needed when the file has several)")
    p.add_argument("--dialect", choices=("fuzzylite", "jfuzzylogic"),
                   help="how an FCL input is read where fuzzylite and jFuzzyLogic read one text differently "
                        "(default: fuzzylite)")
    p.add_argument("--defuzz", metavar="METHOD",
                   help="write the system with this defuzzification method (e.g. mom for fuzzylite's fl_mom, whose "
                        "values differ; said on stderr); needed where the output format cannot hold the input's")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from .._io import output_target
    from ..fuzzy import FIS
    from ..fuzzy.formats import (defuzz_change, dropped_settings, format_of, matlab_refusal, read_system,
                                 with_defuzz, write_system)

    src, dst = Path(args.input), output_target(args.output, "the output")  # --force replaces regular files only
    to = format_of(dst, args.to_format)  # refuses an unknown format before anything is read
    fcl_options = {k: v for k, v in (("block", args.block), ("dialect", args.dialect)) if v is not None}
    if fcl_options and format_of(src, args.from_format) != "fcl":
        raise CommandError(f"--{' and --'.join(fcl_options)} read an FCL input; {src} is not one")
    fis = read_system(src, args.from_format, **fcl_options)
    if args.defuzz is not None:
        if not isinstance(fis, FIS):
            raise CommandError(f"{src}: --defuzz sets a type-1 system's defuzzification; '{fis.name}' is an "
                               f"interval type-2 system (type reduction {fis.type_reduction})")
        old = fis.output_defuzz
        fis = with_defuzz(fis, args.defuzz)
        for was in dict.fromkeys(m for m, now in zip(old, fis.output_defuzz) if m != now):
            print(f"fpid convert: {defuzz_change(was, args.defuzz)}", file=sys.stderr)
    if to == "fis" and (reason := matlab_refusal(fis)) is not None:
        raise CommandError(f"{src}: {reason}")
    if os.path.lexists(dst) and not args.force:
        raise CommandError(f"{dst} already exists; pass --force to overwrite")
    write_system(fis, dst, to)
    for lost in dropped_settings(fis, to):
        print(f"fpid convert: a .{to} file cannot hold {lost}; reading {dst.name} back evaluates without it",
              file=sys.stderr)
    print(f"wrote {dst} ({to}, {fis.type}, {fis.n_inputs} inputs, {fis.n_outputs} outputs, {len(fis.rules)} rules)")
    return EXIT_OK
