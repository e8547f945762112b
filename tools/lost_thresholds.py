"""The measurements behind the lost-path thresholds (docs/protocol.md, "Lost runs").

Re-simulates every stored gain vector of a protocol results file (default docs/results.json) and prints, per
case, how far the position error of the runs that track and of the runs that lose the path grows above the
start's, and on robots with a speed limit how many samples command more than 5x it.

    python tools/lost_thresholds.py [docs/results.json]
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np

from fpid_core._io import decode_nonfinite
from fpid_core.paper import experiments, protocol
from fpid_core.rollout import LOST_COMMAND_FACTOR


def runs(results: dict) -> list[dict]:
    proto = results["protocol"]
    config = protocol.tuner_config(proto)
    robots = {r["name"]: protocol.robot_of(r, config["dt"]) for r in proto["robot"]}
    out = []
    for seed, per_robot in results["runs"].items():
        for rname, per_path in per_robot.items():
            for per_variant in per_path.values():
                for key, rec in per_variant.items():
                    for case in rec["cases"]:
                        sim = experiments.simulate_case(config, protocol.variant_spec(config, rec), rec["gains"],
                                                        case, robots[rname])
                        m = sim.metrics["all_samples"]
                        start = math.hypot(sim.error[0, 0], sim.error[0, 1]) if len(sim.t) else 0.0
                        limit = robots[rname].wheel_speed_limit
                        out.append({"seed": seed, "robot": rname, "variant": key, "case": case, "lost": sim.lost,
                                    "diverged": sim.diverged, "start": start,
                                    "growth": m["max_position_error"] - start,
                                    "command_share": None if limit is None else m["over_limit_commands"] / m["samples"],
                                    "peak_command": m["max_wheel_speed"] / limit if limit else None})
    return out


def main(path: str = "docs/results.json") -> None:
    results = protocol.upgrade(decode_nonfinite(json.loads(Path(path).read_text())))
    rows = runs(results)
    print(f"{len(rows)} rollouts, {sum(r['lost'] for r in rows)} lost ({sum(r['diverged'] for r in rows)} diverged)")
    print("| case | start error | tracking: largest growth (two largest) | lost: smallest growth | lost |")
    for case in dict.fromkeys(r["case"] for r in rows):
        mine = [r for r in rows if r["case"] == case]
        ok = sorted(r["growth"] for r in mine if not r["lost"])
        gone = [r["growth"] for r in mine if r["lost"] and not r["diverged"]]
        smallest = f"{min(gone):.2f} m" if gone else "-"
        print(f"| {case} | {mine[0]['start']:.3f} m | {', '.join(f'{g:.3f}' for g in ok[-2:])} m | {smallest} | "
              f"{len(mine) - len(ok)}/{len(mine)} |")
    limited = [r for r in rows if r["command_share"] is not None]
    share = np.array([r["command_share"] for r in limited])
    lost = np.array([r["lost"] for r in limited])
    print(f"robots with a speed limit: samples above {LOST_COMMAND_FACTOR:g}x it, tracking runs at most "
          f"{share[~lost].max():.1%}; lost runs at least {share[lost].min():.1%}, {np.sum(share[lost] > 0.05)} of "
          f"{lost.sum()} above 5 %")
    primary = results["protocol"]["robot"][0]["name"]
    print("lost on the primary robot:", sorted((r["case"], r["variant"], r["seed"]) for r in rows
                                               if r["lost"] and r["robot"] == primary))


if __name__ == "__main__":
    main(*sys.argv[1:])
