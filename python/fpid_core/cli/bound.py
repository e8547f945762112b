"""`fpid bound`: the open-loop bound of the paper's cases."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from .._version import __version__
from ._common import EXIT_OK, CommandError, current_option, output_file

SCHEMA = "fpid-bound/1"  # the --out file (the protocol's bounds.json is fpid-bounds/1, tools/protocol_bounds.py)


def add_parser(sub: Any) -> None:
    p = sub.add_parser("bound", help="open-loop bound of the paper's cases: lowest MSE any command sequence reaches")
    p.add_argument("--case", choices=("infinity", "star", "infinity_robust", "star_robust", "all"), default="all",
                   help="a case of fpid_core.experiments (start pose, disturbance), or all (default)")
    p.add_argument("--integration", choices=("heading_first", "euler", "paper"), default="heading_first",
                   help="'heading_first' (default): Eq. 19-21 as printed; 'euler': explicit Euler ('paper' is the "
                        "deprecated 0.1 name of heading_first)")
    p.add_argument("--wheel-speed-limit", type=float, default=None, metavar="V", help="wheel speed limit [m/s]")
    p.add_argument("--wheel-accel-limit", type=float, default=None, metavar="A",
                   help="wheel acceleration limit [m/s^2]")
    p.add_argument("--window", choices=("after_first_update", "all_samples"), default="after_first_update",
                   help="MSE over k = 1..N (after_first_update, default) or k = 0..N (all_samples)")
    p.add_argument("--starts", type=int, default=4, help="starts per cell (default 4)")
    p.add_argument("--seed", type=int, default=0, help="seed of the random starts (default 0)")
    p.add_argument("--max-nfev", type=int, default=None, metavar="N",
                   help="evaluations per start and cell (default: fpid_core.bound.DEFAULT_MAX_NFEV)")
    p.add_argument("--out", metavar="FILE.json", help="write the results as JSON")
    p.set_defaults(func=run)


def reach_verdict(lower: float, upper: float, paper: float) -> str:
    """Whether the paper's value is provably out of reach, provably reachable, or in the bracket."""
    if lower >= paper:
        return "out of reach (proved)"
    if upper < paper:
        return "reachable"
    return "undecided"


def run(args: argparse.Namespace) -> int:
    """The open-loop bound of the paper's cases: the lowest MSE per cell any wheel-command sequence reaches."""
    import math

    from ..paper import experiments
    from .._io import atomic_write_text, dumps_envelope
    from ..rollout.bound import open_loop_bound
    from ..plant.robot import Robot

    if args.out:
        output_file(args.out, "JSON file")  # refused before minutes of work, not after
    for option, value, lo in (("--starts", args.starts, 1), ("--seed", args.seed, 0), ("--max-nfev", args.max_nfev, 1)):
        if value is not None and value < lo:
            raise CommandError(f"{option} must be >= {lo}, got {value}")
    limits = (("--wheel-speed-limit", args.wheel_speed_limit), ("--wheel-accel-limit", args.wheel_accel_limit))
    for option, value in limits:
        if value is not None and not (math.isfinite(value) and value > 0):
            raise CommandError(f"{option} must be finite and > 0 (omit it for no limit), got {value}")
    config = experiments.DEFAULT
    names = list(config["cases"]) if args.case == "all" else [args.case]
    args.integration = current_option("bound", "--integration", "integration", args.integration)
    robot = Robot(dt=config["dt"], integration=args.integration, wheel_speed_limit=args.wheel_speed_limit,
                  wheel_accel_limit=args.wheel_accel_limit)
    described = f"vmax {args.wheel_speed_limit or 'none'} m/s, a {args.wheel_accel_limit or 'none'} m/s^2"
    print(f"fpid {__version__}: open-loop bound, integration '{args.integration}', {described}, window "
          f"'{args.window}', {args.starts} starts, seed {args.seed}", file=sys.stderr)
    results: dict[str, Any] = {}
    print(f"{'case':16s} {'cell':9s} {'lower':>11s} {'upper':>11s} {'paper':>11s} {'upper/paper':>11s}  converged  "
          "verdict")
    for name in names:
        case = config["cases"][name]
        res = open_loop_bound(
            experiments.path_reference(config, case["path"]), initial_pose=case["initial_pose"],
            disturbance=experiments.case_disturbance(case["disturbance"]), robot=robot, window=args.window,
            starts=args.starts, seed=args.seed, max_nfev=args.max_nfev,
        )
        paper = dict(zip(("mse_x", "mse_y", "mse_theta"), experiments.PAPER_TABLES[name]))
        ratio = {c: v / paper[c] for c, v in res.cells.items()}
        results[name] = {**res.to_dict(), "paper": paper, "ratio": ratio}
        for note in res.settings["notes"]:
            print(f"  note: {note}", file=sys.stderr)
        for c, v in res.cells.items():
            mark = "yes" if res.converged[c] else "NO"
            print(f"{name:16s} {c:9s} {res.lower[c]:11.4e} {v:11.4e} {paper[c]:11.4e} {ratio[c]:11.4g}  {mark:9s}  "
                  f"{reach_verdict(res.lower[c], v, paper[c])}")
        print(f"  {name}: {res.time_s:.1f} s, {sum(res.nfev.values())} evaluations", file=sys.stderr)
    if args.out:
        payload = {"command": "fpid bound", "options": {
            k: getattr(args, k) for k in ("case", "integration", "wheel_speed_limit", "wheel_accel_limit", "window",
                                          "starts", "seed", "max_nfev")}, "cases": results}
        atomic_write_text(args.out, dumps_envelope(SCHEMA, payload, indent=2))
        print(f"wrote {args.out}", file=sys.stderr)
    return EXIT_OK
