"""The weight of the randomised conditions in the ``default`` recipe, and whether it tunes the fuzzy PID on a
Kanayama base, chosen on its design paths only.

The protocol's family and weight were chosen on the paper's paths (tools/holds_design.py); the ``default``
recipe tunes user paths, so its weight is chosen here, on the recipe's design paths (``recipes.DESIGN_PATHS``:
a circle of radius 2 m at 0.3 m/s and a spline through (0, 0), (2, 1), (4, 0) at 0.25 m/s), never on the
hidden paths of tests/test_recipe.py and tests/test_holds.py. For each weight the default recipe tunes the fuzzy
PID and Kanayama's law on each design path (seed 0, limited robot), and both are judged on four perturbations
unlike the tests' ones (the correction on the base judged without and with holding scenarios, docs/holds.md): a
start 10 cm left of the path turned -0.3 rad, two samples of delay, a wheel
disturbance of 0.08 m/s at 0.7 rad/s in opposite phase, and a half-track mismatch of 4 % with 3 % slip on one
wheel. A case counts when the fuzzy PID's position RMSE after 8 s is at most 1.1 x Kanayama's + 1 mm and it is
not lost. Writes ``docs/recipe_design.json``; ``python tools/recipe_design.py`` (about a minute on 2 cores).
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np

import fpid_core
from fpid_core import Robot, tune
from fpid_core.recipes import RECIPES
from fpid_core.trajectories import circle, from_waypoints

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))
from report import machine_info, write_design_record  # noqa: E402  (what every measurement records of the machine)

WEIGHTS = (0.05, 0.1, 0.25, 0.5)
ROBOT = Robot(wheel_speed_limit=1.0, wheel_accel_limit=2.0)
PATHS = {"circle": lambda: circle(2.0, 0.3, duration=30.0), "waypoints": lambda: from_waypoints([(0, 0), (2, 1), (4, 0)], 0.25)}


def perturbations(ref):
    x0, y0, th0 = ref.x[0], ref.y[0], ref.theta[0]
    t = ref.t
    limited = {"wheel_speed_limit": 1.0, "wheel_accel_limit": 2.0}
    return {
        "offset start": (ROBOT, (x0 - 0.1 * math.sin(th0), y0 + 0.1 * math.cos(th0), th0 - 0.3), None),
        "two samples of delay": (Robot(**limited, delay_steps=2), None, None),
        "wheel disturbance": (ROBOT, None, np.column_stack([0.08 * np.sin(0.7 * t), -0.08 * np.sin(0.7 * t)])),
        "track mismatch and slip": (Robot(**limited, half_track_scale=1.04, slip=(0.03, 0.0)), None, None),
    }


def late_rmse(ref, controller, robot, pose, dist):
    sim = fpid_core.simulate(ref, controller, robot, initial_pose=pose, disturbance=dist)
    keep = sim.t >= sim.t[0] + 8.0
    return float(np.sqrt(np.mean(sim.error[keep, 0] ** 2 + sim.error[keep, 1] ** 2))), bool(sim.lost)


def main() -> int:
    machine = machine_info()
    t0 = time.perf_counter()
    rows = []
    # Each weight with the coupled fuzzy PID, then the chosen weight with the fuzzy PID on a tuned Kanayama base,
    # its correction judged without and with holding scenarios (conditions.holding).
    for w, base, hold in [(w, None, 0) for w in WEIGHTS] + [(0.05, "tuned", 0), (0.05, "tuned", 2)]:
        rec = RECIPES["default"].replace(conditions=RECIPES["default"].conditions.to_record() | {"weight": w, "holding": hold},
                                         kanayama_base=base)
        held, cases, kept = 0, [], []
        for pname, make in PATHS.items():
            ref = make()
            fz = tune(ref, robot=ROBOT, recipe=rec, seed=0, threads=None, progress=False, compare_baseline=False)
            if base:
                kept += [pname] * (fz.settings["kanayama_base_tuning"]["correction"] == "kept")
            kn = tune(ref, "kanayama", robot=ROBOT, recipe=rec, seed=0, threads=None, progress=False,
                      compare_baseline=False)
            for name, (robot, pose, dist) in perturbations(ref).items():
                mine, lost = late_rmse(ref, fz.controller(), robot, pose, dist)
                theirs, _ = late_rmse(ref, kn.controller(), robot, pose, dist)
                ok = not lost and mine <= 1.1 * theirs + 1e-3
                held += ok
                cases.append({"path": pname, "case": name, "fuzzy_rmse": mine, "kanayama_rmse": theirs, "lost": lost})
        rows.append({"weight": w, "kanayama_base": base, "holding": hold, "held": held, "of": len(cases), "cases": cases,
                     **({"kept": kept} if base else {})})
        print(f"weight {w:g}{', Kanayama base' if base else ''}{f', holding {hold}' if hold else ''}: fuzzy PID at least "
              f"as good as Kanayama in {held} of {len(cases)} cases{f', correction kept on {kept}' if base else ''}",
              flush=True)
    write_design_record(ROOT / "docs" / "recipe_design.json", {"rows": rows}, machine, t0)
    return 0


if __name__ == "__main__":
    sys.exit(main())
