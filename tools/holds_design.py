"""The choices of docs/holds.md, made on the design seeds only: the randomised family's weight and size and the
lateral gain of the coupled controllers, each compared on the limited robot of the protocol.

For each candidate setting the protocol (``fpid_core.paper.protocol``) is run on the design seeds with the
primary robot only on every design seed, the fuzzy PID and the Kanayama baseline both in the randomised
training, and the table
gives, over the seeds: the cells (of 12) where the fuzzy PID's median is at most Kanayama's, the worst ratio
of any cell and seed to the larger of the paper's value and the open-loop bound (the bound is above the
paper's value in the cells no controller can reach on this robot), and the runs whose position MSE passes
0.01 m^2 (a 10 cm RMS error: the path is lost). Run it as ``python tools/holds_design.py`` (about 15 s per setting and seed on 2 cores), or
``--quick`` for a smoke run (about 3 minutes in all on 2 quiet cores); it writes ``docs/holds_design.json`` (``--out`` elsewhere), which
``tools/render_readme.py`` renders into docs/holds.md.
"""

from __future__ import annotations

import argparse
import copy
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np

import fpid_core
from fpid_core.paper import protocol

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))
from report import machine_info  # noqa: E402  (what every measurement records of the machine)

CELLS = ("mse_x", "mse_y", "mse_theta")
WINDOW = "after_first_update"
BASELINE = "kanayama/randomised"
# (label, changes to the protocol's [conditions], lateral gain of the coupled controllers[, budget factor[,
# controller]])
CANDIDATES = [
    ("nominal only", {"n": 0}, 3.0),
    ("n=4 w=0.05", {"n": 4, "weight": 0.05}, 3.0),
    ("n=4 w=0.1", {"n": 4, "weight": 0.1}, 3.0),
    ("n=4 w=0.25", {"n": 4, "weight": 0.25}, 3.0),
    ("n=8 w=0.05", {"n": 8, "weight": 0.05}, 3.0),
    ("n=4 w=0.1 k=1.5", {"n": 4, "weight": 0.1}, 1.5),
    ("n=4 w=0.1 k=6", {"n": 4, "weight": 0.1}, 6.0),
    ("n=4 w=0.1, 2x budget", {"n": 4, "weight": 0.1}, 3.0, 2),
    # The fuzzy PID as a correction on the Kanayama law the same training tunes (experiments.toml's
    # fuzzy_pid_kanayama), the correction dropped when the law alone costs less.
    ("Kanayama base, n=4 w=0.05", {"n": 4, "weight": 0.05}, 3.0, 1, "fuzzy_pid_kanayama"),
    ("Kanayama base, n=4 w=0.05 k=0", {"n": 4, "weight": 0.05}, 0.0, 1, "fuzzy_pid_kanayama"),
]


def _proto(changes: dict, lateral_gain: float, budget: int = 1, controller: str = "fuzzy_pid_coupled") -> dict:
    proto = copy.deepcopy(protocol.load_protocol())
    proto["controllers"].update({"infinity": controller, "star": controller})
    for st in proto["tuning"]["stages"]:  # more generations, the same population
        st["generations"] *= budget
    proto["robot"] = proto["robot"][:1]
    proto["controllers"]["baselines"] = ["kanayama"]
    proto["training"]["variants"] = ["randomised"]
    proto["conditions"] = {**proto["conditions"], **changes}
    proto["_lateral_gain"] = lateral_gain
    return proto


def _run(proto: dict, seed: int, quick: bool) -> dict:
    # The coupled controllers' lateral gain lives in experiments.toml; the candidate replaces it in the
    # configuration tuner_config builds, for this run only.
    k = proto.pop("_lateral_gain")
    original = protocol.tuner_config

    def config(p):
        cfg = original(p)
        for name in ("fuzzy_pid_coupled", "fuzzy_pid_kanayama", "pid_coupled"):
            cfg["controllers"][name] = {**cfg["controllers"][name], "lateral_gain": k}
        return cfg

    protocol.tuner_config = config
    try:
        return protocol.run_seed(proto, seed, quick=quick, threads=None)["limited"]
    finally:
        protocol.tuner_config = original


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--only", action="append", help="run this candidate only (repeatable); its row replaces the "
                    "one of the same label in the existing output")
    ap.add_argument("--out", default=str(Path(__file__).resolve().parents[1] / "docs" / "holds_design.json"))
    args = ap.parse_args()
    machine = machine_info()  # before any work: the load it starts under
    t_start = time.perf_counter()
    proto0 = protocol.load_protocol()
    seeds = proto0["seeds"]["design"]
    paper = protocol.tuner_config(proto0)["paper_tables"]
    bounds = protocol.shipped_bounds(proto0).get("limited", {})
    rows = []
    print(f"design seeds {seeds}, limited robot; cells where fuzzy <= Kanayama (median), worst ratio, lost runs")
    for label, changes, k, *rest in CANDIDATES:
        if args.only and label not in args.only:
            continue
        t0 = time.perf_counter()
        runs = [_run(_proto(changes, k, *rest), s, args.quick) for s in seeds]
        budget = rest[:1]
        fuzzy = f"{rest[1] if len(rest) > 1 else 'fuzzy_pid_coupled'}/randomised"
        not_worse, worst, lost, cells = 0, 0.0, 0, {}
        for path in ("infinity", "star"):
            for case in runs[0][path][fuzzy]["cases"]:
                for ci, c in enumerate(CELLS):
                    fz = [r[path][fuzzy]["cases"][case][WINDOW][c] for r in runs]
                    kn = [r[path][BASELINE]["cases"][case][WINDOW][c] for r in runs]
                    not_worse += statistics.median(fz) <= statistics.median(kn)
                    reach = max(paper[case][ci], bounds.get(case, {}).get(c, 0.0))
                    worst = max(worst, max(fz) / reach)
                    cells[f"{case}/{c}"] = {"fuzzy_median": statistics.median(fz),
                                            "kanayama_median": statistics.median(kn), "reach": reach}
                for r in runs:
                    m = r[path][fuzzy]["cases"][case][WINDOW]
                    lost += (m["mse_x"] + m["mse_y"]) > 0.01
        row = {"setting": label, "conditions": changes, "lateral_gain": k, "budget": (budget or [1])[0],
               "not_worse_than_kanayama": not_worse,
               "worst_ratio": worst, "lost": lost, "cells": cells, "seconds": time.perf_counter() - t0}
        rows.append(row)
        print(f"{label:20s} not worse in {not_worse:2d}/12  worst {worst:10.3g}x  lost {lost}  "
              f"({row['seconds']:.0f} s)", flush=True)
    if args.quick:
        return 0
    if args.only and Path(args.out).is_file():  # the other candidates' rows stay as they were measured
        kept = json.loads(Path(args.out).read_text(encoding="utf-8"))
        rows = [r for r in kept["rows"] if r["setting"] not in args.only] + rows
        order = [c[0] for c in CANDIDATES]
        rows.sort(key=lambda r: order.index(r["setting"]) if r["setting"] in order else len(order))
        added = {"setting": args.only, **machine, "total_seconds": time.perf_counter() - t_start}
        machine = {**kept["machine"], "added": kept["machine"].get("added", []) + [added]}
    else:
        machine = {**machine, "fpid": fpid_core.__version__, "numpy": np.__version__,
                   "total_seconds": time.perf_counter() - t_start}
    record = {"seeds": seeds, "rows": rows, "machine": machine}
    Path(args.out).write_text(json.dumps(record, indent=1) + "\n", encoding="utf-8")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
