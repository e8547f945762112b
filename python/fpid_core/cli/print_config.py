"""`fpid config`: the embedded configuration to start from, or every section's keys."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from ._common import EXIT_OK, default_config_text


def add_parser(sub: Any) -> None:
    p = sub.add_parser(
        "config", help="print the default configuration, a starting point to edit",
        description="Print the default configuration (TOML) to edit: `fpid config > my.toml`. With --keys, list "
        "every key each section takes and the API function it reaches.",
    )
    p.add_argument("--keys", action="store_true", help="list every section's keys instead")
    p.add_argument("--default", action="store_true",
                   help="deprecated: the same as no option (`fpid config` prints the default)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Print the embedded configuration, or (``--keys``) every key each section takes."""
    from . import config as cfgmod

    if args.default:
        print("fpid config: --default is deprecated: `fpid config` prints the default configuration",
              file=sys.stderr)
    print(cfgmod.keys_text() if args.keys else default_config_text(), end="")
    return EXIT_OK
