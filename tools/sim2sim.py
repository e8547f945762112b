"""The held-out protocol on a held-out plant (issue 29): the controllers tuned on the kinematic limited robot,
judged on a MuJoCo robot that stands for it, next to their kinematic numbers ("sim-to-sim" gap).

It reads the tuned controllers of the committed held-out run (``docs/results.json``, seeds 100-119, robot
``limited``), rebuilds each from its record as ``fpid_core.paper.protocol.verify`` does
(:func:`~fpid_core.paper.protocol.variant_spec`, :func:`~fpid_core.paper.experiments.simulate_case`) and runs every
case (infinity, star, and their robustness tests) on both plants, for the primary controller and the Kanayama
baseline. The kinematic runs must give the stored cells bit for bit (else the record is not the one this fpid
tuned, and the script stops). The dynamic plant is ``MujocoRobot.matching(limited robot)``: the same time step,
geometry and wheel-speed limit (as the limit of the motors' set point), and the 2.5 m/s^2 acceleration limit as
the torque limit that accelerates the whole robot in a straight line that fast; the rest is MuJoCo's default robot
(docs/physics.md).

Run it as ``python tools/sim2sim.py`` (one process; 160 dynamic rollouts, minutes). It writes
``docs/sim2sim.json`` and the figures ``docs/figures/sim2sim_<case>_path.png`` and ``..._wheels.png``;
``tools/render_readme.py`` renders the table into docs/physics.md.
"""

from __future__ import annotations

import argparse
import importlib.metadata
import json
import os
import statistics
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

import fpid_core
from fpid_core._io import decode_nonfinite, dumps_json
from fpid_core.paper import experiments, protocol
from fpid_core.plant import MujocoRobot

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))
from report import machine_info  # noqa: E402  (what every measurement records of the machine)

ROBOT = "limited"
CONTROLLERS = {"primary": "fuzzy_pid_kanayama/randomised", "baseline": "kanayama/randomised"}
CELLS = ("mse_x", "mse_y", "mse_theta")
WINDOW = "after_first_update"
#: The case of the figure, fixed before any run: the one with a start error, a disturbance and the star's corners.
FIGURE_CASE = "star_robust"


def _cells(res: Any) -> dict[str, Any]:
    m = res.metrics[WINDOW]
    return {**{c: float(m[c]) for c in (*CELLS, "mse_path", "saturated_fraction", "max_wheel_speed")},
            "lost": bool(res.lost), "diverged": bool(res.diverged)}


def _median(values: list[float]) -> float:
    return float(statistics.median(values))


def summarize(runs: list[dict[str, Any]], cases: list[str]) -> list[dict[str, Any]]:
    """Per case and cell, per controller: the kinematic and dynamic medians over the seeds (lost runs
    included, as the protocol's tables), their ratio, and the lost runs on each plant."""
    out = []
    for case in cases:
        for cell in CELLS:
            row: dict[str, Any] = {"case": case, "cell": cell}
            for role, key in CONTROLLERS.items():
                mine = [r for r in runs if r["case"] == case and r["controller"] == key]
                kin = _median([r["kinematic"][cell] for r in mine])
                dyn = _median([r["dynamic"][cell] for r in mine])
                row[role] = {"kinematic": kin, "dynamic": dyn, "ratio": dyn / kin if kin > 0 else None,
                             "lost_kinematic": sum(r["kinematic"]["lost"] for r in mine),
                             "lost_dynamic": sum(r["dynamic"]["lost"] for r in mine),
                             "saturated_dynamic": _median([r["dynamic"]["saturated_fraction"] for r in mine]),
                             "seeds": len(mine)}
            out.append(row)
    return out


def _figure(config: dict[str, Any], rec: dict[str, Any], kinematic: Any, dynamic: Any, seed: str,
            figures: Path) -> list[str]:
    from fpid_core.plotting.trajectories import plot_path, plot_wheels
    from fpid_core.report.labels import case_name

    spec = protocol.variant_spec(config, rec)
    runs = {"kinematic limited robot": experiments.simulate_case(config, spec, rec["gains"], FIGURE_CASE, kinematic),
            "MuJoCo robot standing for it": experiments.simulate_case(config, spec, rec["gains"], FIGURE_CASE,
                                                                       dynamic)}
    title = f"{case_name(FIGURE_CASE)}, seed {seed}"
    names = []
    for kind, draw in (("path", lambda p: plot_path(runs, case=FIGURE_CASE, sampling=None, path=p, title=title)),
                       ("wheels", lambda p: plot_wheels(runs, which="applied", case=FIGURE_CASE, sampling=None,
                                                        limits=(kinematic.wheel_speed_limit, kinematic.wheel_accel_limit),
                                                        path=p, title=f"{title}: wheel speeds driven"))):
        name = f"sim2sim_{FIGURE_CASE}_{kind}.png"
        fig = draw(figures / name)
        fig.clf()
        names.append(f"docs/figures/{name}")
    return names


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, default=None, help="only the first N seeds of the run (a smoke run)")
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "sim2sim.json")
    ap.add_argument("--figures", type=Path, default=ROOT / "docs" / "figures")
    ap.add_argument("--no-figures", action="store_true")
    args = ap.parse_args(argv)

    machine = machine_info()  # before any work: the load it starts under
    t0 = time.perf_counter()
    results = protocol.upgrade(decode_nonfinite(json.loads((ROOT / "docs" / "results.json").read_text())))
    proto = results["protocol"]
    config = protocol.tuner_config(proto)
    rspec = next(r for r in proto["robot"] if r["name"] == ROBOT)
    kinematic = protocol.robot_of(rspec, config["dt"])
    dynamic = MujocoRobot.matching(kinematic)
    seeds = sorted(results["runs"], key=int)[: args.seeds]
    cases = list(config["cases"])

    runs, dynamic_s = [], []
    for seed in seeds:
        for path, per_variant in results["runs"][seed][ROBOT].items():
            for key in CONTROLLERS.values():
                rec = per_variant[key]
                spec = protocol.variant_spec(config, rec)
                for case in rec["cases"]:
                    kin = _cells(experiments.simulate_case(config, spec, rec["gains"], case, kinematic))
                    stored = rec["cases"][case][WINDOW]
                    if any(kin[c] != stored[c] for c in CELLS) or kin["lost"] != rec["cases"][case]["lost"]:
                        raise SystemExit(f"seed {seed} {path} {key} {case}: the stored gains do not re-simulate "
                                         "(protocol.verify names the cell); this fpid did not write docs/results.json")
                    t = time.perf_counter()
                    dyn = _cells(experiments.simulate_case(config, spec, rec["gains"], case, dynamic))
                    dynamic_s.append(time.perf_counter() - t)
                    runs.append({"seed": int(seed), "path": path, "controller": key, "case": case,
                                 "correction": rec.get("tuning", {}).get("correction", {}).get("correction"),
                                 "kinematic": kin, "dynamic": dyn})
                    print(f"seed {seed} {case:14s} {key:30s} mse_path kinematic {kin['mse_path']:.3g}, dynamic "
                          f"{dyn['mse_path']:.3g}{' LOST' if dyn['lost'] else ''} ({dynamic_s[-1]:.2f} s)", flush=True)

    figures: list[str] = []
    if not args.no_figures:
        # The primary controller of the first seed whose fuzzy correction was kept on the figure's path (the fuzzy
        # controller itself, not Kanayama's law alone), else of the first seed.
        path = config["cases"][FIGURE_CASE]["path"]
        kept = [s for s in seeds if results["runs"][s][ROBOT][path][CONTROLLERS["primary"]].get("tuning", {})
                .get("correction", {}).get("correction") == "kept"]
        seed = (kept or seeds)[0]
        args.figures.mkdir(parents=True, exist_ok=True)
        figures = _figure(config, results["runs"][seed][ROBOT][path][CONTROLLERS["primary"]], kinematic, dynamic,
                          seed, args.figures)
        figure_seed = int(seed)

    record = {
        "what": "the held-out run's controllers tuned on the kinematic limited robot, re-simulated on it and on a "
                "MuJoCo robot standing for it (MujocoRobot.matching)",
        "source": "docs/results.json",
        "robot": rspec,
        "plant": {k: getattr(dynamic, k) for k in dynamic.__dataclass_fields__ if not k.startswith("_")},
        "mapping": "dt, half_track, wheel_radius, wheel_sign and wheel_speed_limit copied; motor_torque = "
                   "wheel_accel_limit (M R / 2 + I_w / R), the torque that accelerates the whole robot (M = chassis + "
                   "wheels) in a straight line at the limit; integration not used (the physics integrates)",
        "controllers": CONTROLLERS,
        "seeds": [int(s) for s in seeds],
        "window": WINDOW,
        "cells": summarize(runs, cases),
        "runs": runs,
        "figures": figures,
        "figure_case": FIGURE_CASE,
        "figure_seed": figure_seed if figures else None,
        "machine": {**machine, "load_average_end": os.getloadavg(),
                    "fpid": fpid_core.__version__, "numpy": np.__version__,
                    "mujoco": importlib.metadata.version("mujoco"),
                    "wall_s": time.perf_counter() - t0, "dynamic_rollouts": len(dynamic_s),
                    "dynamic_rollout_median_s": _median(dynamic_s), "dynamic_rollout_max_s": max(dynamic_s),
                    "processes": 1},
    }
    args.out.write_text(dumps_json(record, indent=1), encoding="utf-8")
    print(f"wrote {args.out} ({record['machine']['wall_s']:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
