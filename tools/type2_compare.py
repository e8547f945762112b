#!/usr/bin/env python3
"""Type-1 against interval type-2 fuzzy PID on the paper's robustness cases (Table 3: the robust start pose and
the 0.1 sin(2t) wheel disturbance, on the infinity and star paths).

Protocol, the same for both controllers:

- the FLC is the paper's (Table 1) as type-1, or made type-2 with one footprint ``LowerMF(scale, lag)`` under
  every set (Karnik-Mendel reduction);
- gains are tuned by ``fpid_core.tune`` with PSO, the same budget (N particles x G generations) and the same
  seeds for both, on the path's nominal and robustness scenarios together (the cost tune sums over them);
- the footprint is chosen among CANDIDATES on the design seeds only (the lowest mean tuned cost over both paths),
  then both controllers are tuned afresh on the held-out seeds, and only those runs are reported: the tuned cost
  and the robustness case's RMS errors of the tuned gains.

Writes ``docs/type2_compare.json`` (with the machine and load it ran under: its times are not benchmarks);
``tools/render_readme.py`` renders its table into docs/type2.md. About 5-10 minutes on 2 cores.

    python tools/type2_compare.py
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

import fpid_core
from fpid_core import FuzzyPID, Scenario, Type2FIS, paper_flc, simulate
from fpid_core.trajectories import ROBUST_START, infinity, star

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))
from report import machine_info  # noqa: E402  (what every measurement records of the machine)

CANDIDATES = ((0.9, 0.1), (0.8, 0.2), (0.6, 0.3))  # (LowerScale, LowerLag) under every set
DESIGN_SEEDS = (0,)
HELD_OUT_SEEDS = (1, 2, 3)
PSO = {"n": 20, "generations": 40}
PATHS = {"infinity": infinity, "star": star}


def scenarios(path: str) -> list[Scenario]:
    ref = PATHS[path]()
    return [Scenario(ref), Scenario(ref, ROBUST_START[path], "wheel_sine")]


def flc(footprint: tuple[float, float] | None):
    return paper_flc() if footprint is None else Type2FIS.from_type1(paper_flc(), *footprint)


def tuned(path: str, footprint: tuple[float, float] | None, seed: int) -> dict:
    t0 = time.perf_counter()
    r = fpid_core.tune(scenarios(path), FuzzyPID(np.ones(24), fis=flc(footprint)), "pso", seed=seed, recipe="literal",
                       compare_baseline=False, threads=2, **PSO)
    seconds = time.perf_counter() - t0
    robust = simulate(PATHS[path](), FuzzyPID(r.x, fis=flc(footprint)), initial_pose=ROBUST_START[path],
                      disturbance="wheel_sine")
    m = robust.metrics["after_first_update"]
    return {"path": path, "seed": seed, "footprint": footprint, "cost": float(r.fun), "nfev": int(r.nfev),
            "seconds": seconds, "robust_rmse_x": m["rmse_x"], "robust_rmse_y": m["rmse_y"],
            "robust_rmse_theta": m["rmse_theta"], "robust_diverged": bool(robust.diverged)}


def main() -> int:
    machine = machine_info()  # before any work: the load it starts under
    t_start = time.perf_counter()
    design = [tuned(p, c, s) for c in CANDIDATES for p in PATHS for s in DESIGN_SEEDS]
    mean = {c: float(np.mean([d["cost"] for d in design if d["footprint"] == c])) for c in CANDIDATES}
    chosen = min(CANDIDATES, key=lambda c: mean[c])
    held = [tuned(p, fp, s) for p in PATHS for s in HELD_OUT_SEEDS for fp in (None, chosen)]
    record = {
        "protocol": __doc__.split("Writes")[0].strip(),
        "machine": {**machine, "fpid": fpid_core.__version__, "numpy": np.__version__,
                    "load_average_end": list(__import__("os").getloadavg()),
                    "total_seconds": time.perf_counter() - t_start},
        "pso": PSO,
        "candidates": [list(c) for c in CANDIDATES],
        "design_seeds": list(DESIGN_SEEDS),
        "held_out_seeds": list(HELD_OUT_SEEDS),
        "design": design,
        "design_mean_cost": {f"{c[0]} {c[1]}": mean[c] for c in CANDIDATES},
        "chosen": list(chosen),
        "held_out": held,
    }
    out = ROOT / "docs" / "type2_compare.json"
    out.write_text(json.dumps(record, indent=1) + "\n")
    print(f"wrote {out} ({record['machine']['total_seconds']:.0f} s); footprint {chosen}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
