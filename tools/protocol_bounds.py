"""The open-loop bound of every robot and case of the protocol, shipped as python/fpid_core/paper/bounds.json.

`fpid reproduce` reports each cell against these numbers, a bracket of the lowest MSE any wheel-command
sequence reaches on that robot: `cells`, the best sequence a local multi-start search found (achieved; see
fpid_core.rollout.bound, `converged` says whether the starts agreed), and `lower`, the certified lower end
(fpid_core.rollout.lower_bound). A cell is out of reach when `lower` is above the paper's value.
Run after changing a robot of protocol.toml: python tools/protocol_bounds.py [--starts 4]
`--lower-only` recomputes the lower ends (a second) and keeps the file's search results (minutes).
"""

from __future__ import annotations

import argparse
import json
import platform
import time
from pathlib import Path

from fpid_core import __version__
from fpid_core.paper import experiments, protocol
from fpid_core._io import atomic_write_text, jsonable
from fpid_core.rollout.bound import certified_lower_ends, open_loop_bound


def lower_only(ref, case, robot) -> dict:
    """The certified lower ends of one case, without the search."""
    ends = certified_lower_ends(ref, initial_pose=case["initial_pose"], disturbance=case["disturbance"], robot=robot)
    return {"lower": {c: e.value for c, e in ends.items()}, "lower_method": {c: e.method for c, e in ends.items()}}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--starts", type=int, default=4)
    ap.add_argument("--lower-only", action="store_true", help="keep the search's upper ends, recompute the lower")
    args = ap.parse_args()
    path = Path(protocol.__file__).with_name("bounds.json")
    kept = json.loads(path.read_text(encoding="utf-8")) if args.lower_only else None
    proto = protocol.load_protocol()
    config = experiments.DEFAULT
    t0 = time.perf_counter()
    robots = []
    for spec in proto["robot"]:
        robot = protocol.robot_of(spec, config["dt"])
        cases = {}
        old = None
        if kept is not None:
            old = next(e["cases"] for e in kept["robots"] if e["robot"] == protocol.robot_signature(spec))
        for name, case in config["cases"].items():
            ref = experiments.path_reference(config, case["path"])
            if old is not None:
                cases[name] = dict(old[name])
                cases[name].update(lower_only(ref, case, robot))
            else:
                res = open_loop_bound(ref, initial_pose=case["initial_pose"], disturbance=case["disturbance"],
                                      robot=robot, window="after_first_update", starts=args.starts)
                cases[name] = {"cells": res.cells, "converged": res.converged, "time_s": res.time_s,
                               "lower": res.lower, "lower_method": res.lower_method}
            print(spec["name"], name, {c: f"{cases[name]['lower'][c]:.3g}-{v:.3g}" for c, v in cases[name]["cells"].items()},
                  cases[name]["converged"], flush=True)
        robots.append({"robot": protocol.robot_signature(spec), "cases": cases})
    out = {
        "schema": protocol.BOUNDS_SCHEMA,
        "robots": robots,
        "metadata": {"fpid": __version__, "starts": args.starts, "machine": platform.machine(),
                     "time_s": time.perf_counter() - t0, "command": "python tools/protocol_bounds.py"},
    }
    if kept is not None:
        out["metadata"] = {**kept["metadata"], "lower": {"fpid": __version__, "time_s": time.perf_counter() - t0,
                                                          "command": "python tools/protocol_bounds.py --lower-only"}}
    atomic_write_text(path, json.dumps(jsonable(out), indent=1) + "\n")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
