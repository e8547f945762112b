"""The open-loop bound of every robot and case of the protocol, shipped as python/fpid_core/paper/bounds.json.

`fpid reproduce` reports each cell against these numbers: the best any wheel-command sequence reaches on
that robot (a local multi-start search, see fpid_core.rollout.bound; `converged` says whether the starts agreed).
Run after changing a robot of protocol.toml: python tools/protocol_bounds.py [--starts 4]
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
from fpid_core.rollout.bound import open_loop_bound


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--starts", type=int, default=4)
    args = ap.parse_args()
    proto = protocol.load_protocol()
    config = experiments.DEFAULT
    t0 = time.perf_counter()
    robots = []
    for spec in proto["robot"]:
        robot = protocol.robot_of(spec, config["dt"])
        cases = {}
        for name, case in config["cases"].items():
            ref = experiments.path_reference(config, case["path"])
            res = open_loop_bound(ref, initial_pose=case["initial_pose"], disturbance=case["disturbance"],
                                  robot=robot, window="after_first_update", starts=args.starts)
            cases[name] = {"cells": res.cells, "converged": res.converged, "time_s": res.time_s}
            print(spec["name"], name, {c: f"{v:.3g}" for c, v in res.cells.items()}, res.converged, flush=True)
        robots.append({"robot": protocol.robot_signature(spec), "cases": cases})
    out = {
        "schema": protocol.BOUNDS_SCHEMA,
        "robots": robots,
        "metadata": {"fpid": __version__, "starts": args.starts, "machine": platform.machine(),
                     "time_s": time.perf_counter() - t0, "command": "python tools/protocol_bounds.py"},
    }
    path = Path(protocol.__file__).with_name("bounds.json")
    atomic_write_text(path, json.dumps(jsonable(out), indent=1) + "\n")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
