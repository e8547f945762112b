"""What did not close the tail: the protocol's randomised training against four changes, on the design seeds only.

The held-out run of fpid 0.3 has single seeds far above the paper (1,000-50,000x) in cells where the median is
fine. On the design seeds the same happens, and this script measures whether a longer, heavier or repeated
training removes it. Each variant tunes the coupled fuzzy PID and Kanayama on the limited robot (the protocol's
stages, budget and cost unless named) on every design seed, and records every cell of both cases of both paths
per seed as a ratio to the paper. The variants:

- ``protocol``: the shipped protocol (4 conditions of 15 s at weight 0.05);
- ``whole path, w 0.05`` / ``whole path, w 0.1``: the conditions run on the whole path (100 s) instead of its
  first 15 s, at two weights (3x the rollout time);
- ``two fireflies``: the same budget as two independent firefly runs of 40 generations, then the PSO stage
  around the better;
- ``best of two by validation``: the protocol's tuning twice (seeds s and s + 1000), and per path and
  controller the one with the lower mean log cost on 8 fresh conditions over the whole path (a design-side
  validation set drawn with its own seed; a lost run costs 1000): twice the tuning time, Kanayama treated alike.

Run: ``python tools/holds_tail.py`` (about 12 minutes on 2 cores); writes ``docs/holds_tail.json``, rendered into
docs/holds.md by ``tools/render_readme.py``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

import fpid_core
from fpid_core import simulate
from fpid_core.paper import experiments, protocol
from fpid_core.tuning import records
from fpid_core.tuning.conditions import Conditions, draw_records

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))
import holds_design as H  # noqa: E402  (the design-seed runner of docs/holds.md)
from report import machine_info  # noqa: E402

_FIREFLY = {"optimizer": "firefly", "n": 20, "generations": 40, "alpha": 0.5, "beta_min": 0.2, "gamma": 1.0,
            "normalized_distance": True}
VARIANTS = [
    ("protocol", {}, None, False),
    ("whole path, w 0.05", {"duration": 100.0}, None, False),
    ("whole path, w 0.1", {"duration": 100.0, "weight": 0.1}, None, False),
    ("two fireflies", {}, [_FIREFLY, _FIREFLY, {"optimizer": "pso", "n": 20, "generations": 20, "shrink": 0.05}],
     False),
    ("best of two by validation", {}, None, True),
]
KEYS = (H.FUZZY, H.BASELINE)


def _tune(changes: dict, stages: list | None, seed: int) -> dict:
    proto = H._proto({"n": 4, "weight": 0.05, **changes}, 3.0)
    if stages is not None:
        proto["tuning"]["stages"] = stages
    return H._run(proto, seed, False)


def _reachable(key: str, lower: dict, paper: dict) -> bool:
    """Whether the cell ``"case/cell"`` has a certified lower end below the paper's value."""
    case, cell = key.split("/")
    return lower.get(case, {}).get(cell, 0.0) < paper[case][H.CELLS.index(cell)]


def _validation_cost(config: dict, robot, family: Conditions, path: str, rec: dict, seed: int) -> float:
    """Mean over the validation draws of the sum of log(cell / paper); a lost run costs 1000."""
    ctrl = records.build_controller(protocol.variant_spec(config, rec), rec["gains"])
    base, = records.scenario_records(experiments.path_reference(config, path), config["cases"][path]["initial_pose"],
                                     None)
    paper = config["paper_tables"][path]
    total = 0.0
    for r in draw_records(family, base, robot, seed):
        res = simulate(records.reference_array(r), ctrl, records.robot_from_record(r["robot"]),
                       initial_pose=r["initial_pose"], disturbance=r["disturbance"])
        total += 1000.0 if res.lost else sum(math.log(max(v, 1e-15) / p) for v, p in zip(res.mse(), paper))
    return total / family.n


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(Path(__file__).resolve().parents[1] / "docs" / "holds_tail.json"))
    args = ap.parse_args()
    machine = machine_info()
    t_start = time.perf_counter()
    proto = protocol.load_protocol()
    config = protocol.tuner_config(proto)
    robot = protocol.robot_of(proto["robot"][0], config["dt"])
    paper = config["paper_tables"]
    lower = protocol.shipped_bounds(proto, "lower").get("limited", {})
    seeds = proto["seeds"]["design"]
    family = Conditions.of({**proto["conditions"], "n": 8, "duration": 100.0})
    rows = []
    for label, changes, stages, validate in VARIANTS:
        t0 = time.perf_counter()
        runs = {s: _tune(changes, stages, s) for s in seeds}
        if validate:
            other = {s: _tune(changes, stages, s + 1000) for s in seeds}
            for s in seeds:
                for pi, path in enumerate(("infinity", "star")):
                    for key in KEYS:
                        cost = [_validation_cost(config, robot, family, path, r[s][path][key], 7919 * s + 17 + pi)
                                for r in (runs, other)]
                        if cost[1] < cost[0]:
                            runs[s][path][key] = other[s][path][key]
        ratios = {key: {} for key in KEYS}
        for path in ("infinity", "star"):
            for case in runs[seeds[0]][path][H.FUZZY]["cases"]:
                for ci, cell in enumerate(H.CELLS):
                    for key in KEYS:
                        ratios[key][f"{case}/{cell}"] = [runs[s][path][key]["cases"][case][H.WINDOW][cell]
                                                         / paper[case][ci] for s in seeds]
        reachable = [key for key in ratios[H.FUZZY] if _reachable(key, lower, paper)]
        fz, kn = ratios[H.FUZZY], ratios[H.BASELINE]
        row = {"variant": label, "ratios": ratios,
               "not_worse_than_kanayama": int(sum(np.median(fz[c]) <= np.median(kn[c]) for c in fz)),
               "worst_reachable": max(max(fz[c]) for c in reachable),
               "worst_reachable_kanayama": max(max(kn[c]) for c in reachable),
               "seeds_above_100x": int(sum(any(fz[c][i] > 100 for c in reachable) for i in range(len(seeds)))),
               "seconds": time.perf_counter() - t0}
        rows.append(row)
        print(f"{label:28s} not worse {row['not_worse_than_kanayama']:2d}/12  worst {row['worst_reachable']:9.3g}x "
              f"(Kanayama {row['worst_reachable_kanayama']:.3g}x)  seeds > 100x: {row['seeds_above_100x']}  "
              f"({row['seconds']:.0f} s)", flush=True)
    record = {"seeds": seeds, "rows": rows,
              "machine": {**machine, "fpid": fpid_core.__version__, "numpy": np.__version__,
                          "total_seconds": time.perf_counter() - t_start}}
    Path(args.out).write_text(json.dumps(record, indent=1) + "\n", encoding="utf-8")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
