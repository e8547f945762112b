"""Example 2: one closed-loop rollout on the paper's infinity path, and what the result holds
==========================================================================================

The robot is the paper's (half track 0.1 m, Eq. 19-21, dt = 0.1 s), the controller the Kanayama baseline with
feed-forward; swap in ``fpid_core.FuzzyPID(gains)`` for the paper's controller (24 gains, see example 3).
Then the robustness test of the paper: another start pose and the 0.1 sin(2t) wheel disturbance.

Run: ``python examples/02_simulate.py``
"""

import fpid_core
from fpid_core.trajectories import ROBUST_START, infinity

ref = infinity()  # 1001 samples at dt = 0.1 s, chord headings (Eq. 36), start pose (0.75, 0, 0)
robot = fpid_core.Robot()  # dt = 0.1 s, half_track = 0.1 m, Eq. 19-21 as printed
controller = fpid_core.Kanayama(kx=1.0, ky=16.0, ktheta=4.0)

nominal = fpid_core.simulate(ref, controller, robot)
robust = fpid_core.simulate(ref, controller, robot, initial_pose=ROBUST_START["infinity"], disturbance="wheel_sine")

for name, res in (("nominal", nominal), ("robust", robust)):
    m = res.metrics["after_first_update"]  # k = 1..N; res.metrics["all_samples"] includes the start sample
    print(f"{name:8s} MSE x {m['mse_x']:.3e}  y {m['mse_y']:.3e}  theta {m['mse_theta']:.3e}  "
          f"max |e_theta| {m['max_abs_theta']:.3f} rad  effort {m['effort']:.3f}")

# Every record is a numpy array over k = 0..N: t, pose (x, y, theta), reference, errors, wheel commands.
print("arrays:", nominal.t.shape, nominal.pose.shape, nominal.commanded.shape, "diverged:", nominal.diverged)

try:
    from fpid_core import plotting

    plotting.plot_path({"Kanayama": nominal, "Kanayama, robust": robust}, path="infinity_path.png")
    print("saved infinity_path.png")
except ImportError as exc:  # matplotlib comes with fpid; a stripped environment may lack it
    print(exc)
