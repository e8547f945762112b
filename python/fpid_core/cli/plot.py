"""`fpid plot RESULT.json`: the figure set of a saved tuning result."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from ._common import EXIT_OK, close_figures


def add_parser(sub: Any) -> None:
    p = sub.add_parser("plot", help="figures of a saved tuning result (fpid tune's result.json)")
    p.add_argument("result", help="result.json written by `fpid tune` or TuneResult.save")
    p.add_argument("--out", help="folder (default: next to the result, named after it)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """The figure set of a saved tuning result, re-simulated on its scenarios."""
    from .. import plotting
    from ..rollout.simulate import simulate
    from ..tuning import load_result

    result = load_result(args.result)
    robot = result.robot()
    out = Path(args.out) if args.out else Path(args.result).with_suffix("")
    for k, sc in enumerate(result.scenarios()):
        run = simulate(sc.reference, result.controller(), robot, initial_pose=sc.initial_pose,
                       disturbance=sc.disturbance)
        case = getattr(sc.reference, "name", None) or f"scenario{k}"
        plotting.figure_set({"tuned": run}, out, case=f"{case}_{k}" if k else case,
                            histories={"tuned": result.history} if k == 0 else None)
    close_figures()
    print(f"wrote {out}")
    return EXIT_OK
