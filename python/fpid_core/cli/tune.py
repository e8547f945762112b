"""`fpid tune CONFIG.toml`: tune the controller a configuration describes."""

from __future__ import annotations

import argparse
import os
import sys
import warnings
from pathlib import Path
from typing import Any

from ._common import CommandError, EXIT_INTERRUPTED, EXIT_OK


def add_parser(sub: Any) -> None:
    p = sub.add_parser("tune", help="tune a controller from a configuration file")
    p.add_argument("config", help="TOML configuration (see `fpid config`)")
    p.add_argument("--out", default="fpid-tune", help="folder for result.json and the checkpoint (default: fpid-tune)")
    p.add_argument("--resume", action="store_true", help="continue from the folder's checkpoint")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Tune the controller of a configuration file; Ctrl-C keeps the best so far."""
    from . import config as cfgmod
    from .._io import FolderInUse, clean_temporaries, folder_lock

    cfg = cfgmod.load(args.config)
    given = [k for k in cfgmod._GAIN_KEYS if k in cfg.section("controller")]
    if given:
        # One configuration serves `fpid tune` and then `fpid simulate`: say so rather than ignore the keys.
        print(f"note: [controller] {', '.join(given)} not used: fpid tune searches the gains", file=sys.stderr)
    ref = cfg.reference()
    robot = cfg.robot(ref)
    if cfg.section("robot").get("plant", "kinematic") != "kinematic":
        raise cfg.error("robot", "plant", "fpid tune tunes on the kinematic robot (plant = \"kinematic\"); a MuJoCo "
                        "robot judges a tuned controller in fpid simulate")
    scenarios = [sc for _, sc in cfg.scenarios(ref)]
    name, options = cfg.tune_options()
    kwargs = {**options, **cfg.controller_options(), **cfg.fis_tuning(), "robot": robot, "seed": cfg.seed,
              "threads": cfg.threads}
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    # One writer per folder: a second `fpid tune` into it replaced result.json and checkpoint.json silently.
    try:
        with folder_lock(out, "fpid tune"):
            # Holding the lock, no writer of ours is alive: what a killed one left behind can go.
            for written in ("checkpoint.json", "result.json"):
                clean_temporaries(out, written)
            return _tune(args, cfg, scenarios, name, kwargs, out)
    except FolderInUse as exc:
        raise CommandError(str(exc)) from None


def _relative(path: Path, base: Path) -> str:
    """``path`` as seen from the folder ``base`` (absolute where no relative path leads there, e.g. another drive)."""
    try:
        return Path(os.path.relpath(path.resolve(), base)).as_posix()
    except ValueError:
        return path.resolve().as_posix()


def _tune(args: argparse.Namespace, cfg: Any, scenarios: list, name: Any, kwargs: dict, out: Path) -> int:
    """The run itself, holding the folder's lock."""
    from ..tuning import tune

    # Every run checkpoints, a staged recipe's too: --resume continues wherever it stopped.
    kwargs["checkpoint"] = out / "checkpoint.json"
    if args.resume:
        kwargs["resume"] = out / "checkpoint.json"
    try:
        # The quality check's warnings (worse than Kanayama, saturating, chattering) are the user's to read,
        # in the result file and here, not an exception.
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", UserWarning)
            result = tune(scenarios, cfg.controller_kind(), name, **kwargs)
    except (TypeError, ValueError) as exc:
        raise cfg.api_error(exc, ("optimizer", "cost", "controller")) from None
    for w in caught:
        print(f"warning: {w.message}", file=sys.stderr)
    result.save(out / "result.json")
    print(f"{result.message}: cost {result.fun:.6g} after {result.nfev} evaluations; wrote {out / 'result.json'}")
    # gains_from and fis are read relative to the configuration's folder, so the hint is too.
    here = Path(args.config).resolve().parent
    hint = f"gains_from = \"{_relative(out / 'result.json', here)}\""
    if "fis_tuning" in result.settings:  # the tuned FLC, for other tools and for `fpid simulate`
        from ..fuzzy import FIS, write_fis

        tuned = result.fis
        assert isinstance(tuned, FIS)  # a fuzzy-system search tunes one type-1 system, shared by the blocks
        write_fis(tuned, out / "tuned.fis")
        print(f"wrote the tuned fuzzy system to {out / 'tuned.fis'}")
        hint += f" and fis = \"{_relative(out / 'tuned.fis', here)}\""
    print(f"next: set [controller] {hint} and run `fpid simulate`")
    return EXIT_INTERRUPTED if result.message == "interrupted" else EXIT_OK
