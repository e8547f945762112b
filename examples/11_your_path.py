"""Example 11: a controller for your own path and robot, checked on conditions it was not tuned on
===================================================================================================

Four waypoints joined by a smooth path at 0.25 m/s, a robot with wheel speed and acceleration limits, the
``default`` recipe (Kanayama's law tuned first, the fuzzy PID as a correction on it, trained on the nominal start
and drawn conditions; docs/recipes.md). The tuned controller is then judged next to Kanayama's law tuned the same
way, on three things neither saw: a start 10 cm beside the path and turned 0.3 rad, one sample of actuation
delay, and a wheel disturbance. A run that loses the path is counted as lost (docs/protocol.md). The table is
what it is: nothing in this example was chosen on it, and the fuzzy PID is not better than the law everywhere.

Run: ``python examples/11_your_path.py`` (``--generations`` to change the budget of every stage).
"""

import argparse

import numpy as np

import fpid_core
from fpid_core import plotting
from fpid_core.trajectories import from_waypoints

parser = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
parser.add_argument("--generations", type=int, default=None, help="per optimizer stage (default: the recipe's)")
parser.add_argument("--seed", type=int, default=0)
args = parser.parse_args()
# The default recipe; an optimizer keyword of tune() changes every stage of it that takes the keyword.
budget = {} if args.generations is None else {"generations": args.generations}

ref = from_waypoints([(0, 0), (1.5, 0.8), (3, 0), (4.5, 0.8)], speed=0.25)  # your path, dt = 0.1 s
robot = fpid_core.Robot(wheel_speed_limit=1.0, wheel_accel_limit=2.0)      # your robot's limits

# %%
# Tune the fuzzy PID with the default recipe, and Kanayama's law with the same recipe, robot and seed.
fuzzy = fpid_core.tune(ref, robot=robot, seed=args.seed, progress=False, **budget)
law = fpid_core.tune(ref, "kanayama", robot=robot, seed=args.seed, progress=False, compare_baseline=False, **budget)
print(fuzzy)
# With the default recipe the fuzzy correction is kept only where it beats the law alone (docs/holds.md).
verdict = fuzzy.settings.get("kanayama_base_tuning", {}).get("correction", "no Kanayama base in this recipe")
print(f"recipe {fuzzy.recipe.name}; correction: {verdict}; warnings: {fuzzy.warnings or 'none'}")

# %%
# The conditions kept back from the tuning. The position error is judged after the first 5 s, so a start
# offset's transient does not hide how well each controller holds the path afterwards.
start = (ref.x[0], ref.y[0] + 0.10, ref.theta[0] + 0.3)
conditions = {
    "nominal": ({}, robot),
    "offset start": ({"initial_pose": start}, robot),
    "1-sample delay": ({}, fpid_core.Robot(wheel_speed_limit=1.0, wheel_accel_limit=2.0, delay_steps=1)),
    "wheel disturbance": ({"disturbance": 0.05 * np.sin(np.column_stack([ref.t, 1.7 * ref.t]))}, robot),
}
late = ref.t > 5.0
print(f"\n{'':18s} {'fuzzy PID [cm]':>15s} {'Kanayama [cm]':>14s}")
runs = {}
for name, (kw, plant) in conditions.items():
    row = []
    for label, result in (("fuzzy PID", fuzzy), ("Kanayama", law)):
        sim = fpid_core.simulate(ref, result.controller(), plant, **kw)
        rmse = 100 * np.sqrt(np.mean(np.sum(sim.error[late, :2] ** 2, axis=1)))
        row.append(f"{rmse:.2f}" + (" (lost)" if sim.lost else ""))
        if name == "offset start":
            runs[label] = sim
    print(f"{name:18s} {row[0]:>15s} {row[1]:>14s}")

plotting.plot_path(runs, path="your_path_offset_start.png", title="offset start: 10 cm beside the path, 0.3 rad")
print("saved your_path_offset_start.png")
