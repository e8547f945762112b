"""Example 8: the tuned fuzzy PID next to its baselines, on the robustness test and on mismatched robots
=======================================================================================================

The fuzzy PID, a linear PID with the same six loops and Kanayama's law, each tuned by the default recipe on the
infinity path with the same budget, then judged where they were not trained: the paper's robustness test
(start off the path, a 0.1 sin(2t) disturbance on both wheels) and a batch of robots whose wheels and track
differ from the model the tuning used. ``fpid reproduce`` runs this comparison under the held-out protocol
(docs/protocol.md); this is its shape in a few seconds.

Run: ``python examples/08_robustness_baselines.py`` (``--generations`` to change the budget of every stage).
"""

import argparse

import numpy as np

import fpid_core
from fpid_core.trajectories import ROBUST_START, infinity

parser = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
parser.add_argument("--generations", type=int, default=None, help="per optimizer stage (default: the recipe's)")
parser.add_argument("--seed", type=int, default=0)
args = parser.parse_args()

ref = infinity()
robot = fpid_core.Robot(wheel_speed_limit=1.5, wheel_accel_limit=2.5)  # the protocol's limited robot
budget = {} if args.generations is None else {"generations": args.generations}

# %%
# Tune each controller: same path, robot, recipe and seed. ``compare_baseline=False`` skips the check each
# tuning makes against Kanayama's law, since the law is tuned here in its own right.
tuned = {}
for kind in ("fuzzy_pid", "pid", "kanayama"):
    result = fpid_core.tune(ref, kind, seed=args.seed, robot=robot, compare_baseline=False, progress=False, **budget)
    tuned[kind] = result.controller()
    print(f"{kind:10s} cost {result.fun:.4g} after {result.nfev} closed-loop runs, {result.elapsed:.1f} s")

# %%
# The robustness test: a start pose off the path and the paper's wheel disturbance, neither seen in training.
runs = {}
print(f"\n{'':10s} {'nominal MSE path':>17s} {'robust MSE path':>16s} {'robust max |e_theta|':>21s}")
for kind, controller in tuned.items():
    nominal = fpid_core.simulate(ref, controller, robot)
    robust = fpid_core.simulate(ref, controller, robot, initial_pose=ROBUST_START["infinity"],
                                disturbance="wheel_sine")
    runs[kind] = robust
    n, r = nominal.metrics["after_first_update"], robust.metrics["after_first_update"]
    print(f"{kind:10s} {n['mse_path']:17.3g} {r['mse_path']:16.3g} {r['max_abs_theta']:21.3f}")

from fpid_core import plotting

plotting.plot_path(runs, case="infinity_robust", path="robustness_paths.png")

# %%
# Mismatched robots: 40 robots whose wheel radii (per wheel) and half track are off by a few per cent, all
# rolled out in one call into the core. The table gives the spread of the path MSE over them.
rng = np.random.default_rng(7)
robots = [
    fpid_core.Robot(wheel_speed_limit=1.5, wheel_accel_limit=2.5, radius_scale=tuple(rng.normal(1.0, 0.03, 2)),
                    half_track_scale=float(rng.normal(1.0, 0.03)))
    for _ in range(40)
]
print(f"\n{'':10s} {'median MSE path':>16s} {'90th percentile':>16s} {'lost':>5s}")
for kind, controller in tuned.items():
    batch = fpid_core.simulate_batch(ref, controller, robots)
    mse = np.asarray(batch.metrics["after_first_update"]["mse_path"])
    print(f"{kind:10s} {np.median(mse):16.3g} {np.percentile(mse, 90):16.3g} {int(np.sum(batch.lost)):5d}")
