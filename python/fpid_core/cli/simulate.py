"""`fpid simulate CONFIG.toml`: the nominal case and every [[scenario]] of a configuration."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from ._common import EXIT_OK, close_figures, print_metrics

SCHEMA = "fpid-simulation/1"  # simulation.json


def add_parser(sub: Any) -> None:
    p = sub.add_parser("simulate", help="simulate a configuration's controller on its path and every [[scenario]]")
    p.add_argument("config", help="TOML configuration with gains or gains_from (see `fpid config`)")
    p.add_argument("--out", default="fpid-simulate",
                   help="folder for simulation.json and the path figures (default: fpid-simulate)")
    p.add_argument("--no-plots", action="store_true", help="skip the figures")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Simulate the nominal case and every [[scenario]] of a configuration; write simulation.json and figures."""
    from . import config as cfgmod
    from .._io import atomic_write_text, dumps_envelope
    from ..rollout.simulate import simulate

    cfg = cfgmod.load(args.config)
    ref = cfg.reference()
    robot = cfg.robot(ref)
    controller = cfg.controller()
    runs = {}
    scenarios = cfg.scenarios(ref)
    for name, sc in scenarios:
        runs[name] = simulate(sc.reference, controller, robot, initial_pose=sc.initial_pose,
                              disturbance=sc.disturbance)
        print_metrics(f"{name}: {type(controller).__name__}", runs[name])
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    payload = {
        "config": str(args.config),
        "controller": cfg.controller_kind(),
        "gains": cfg.gains(),
        "runs": {name: {"initial_pose": sc.reference.initial_pose if sc.initial_pose is None else sc.initial_pose,
                        "disturbance": sc.disturbance or "none", "weight": sc.weight,
                        "diverged": runs[name].diverged, "diverged_at": runs[name].diverged_at,
                        "lost": runs[name].lost,
                        "metrics": runs[name].metrics}
                 for name, sc in scenarios},
    }
    atomic_write_text(out / "simulation.json", dumps_envelope(SCHEMA, payload, indent=2))
    if not args.no_plots:
        from .. import plotting

        for name, r in runs.items():
            plotting.plot_path(r, case=name, path=out / f"{name}_path.png")
        close_figures()
    print(f"wrote {out}")
    return EXIT_OK
