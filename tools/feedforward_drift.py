"""How far pure feed-forward of a reference's (v, omega) drifts from its samples, before and after consistency.

"Before" is the curve's own columns (``integration=None``: tangent or chord heading, analytic v and omega,
fpid 0.2's default for every path); "after" is the reference made for the robot's reading
(``integration=<reading>``). Each is fed forward on the ideal robot of each reading (no limits, no
disturbance) from its first sample. Also: Kanayama with its default gains on circle(0.8, 0.15), the position
error it settles at (last 10 s), and how far the exact reading's consistent headings stray from the tangent.
docs/conventions.md ("Consistent references") quotes the output.

    python tools/feedforward_drift.py
"""

from __future__ import annotations

import numpy as np

import fpid_core
from fpid_core import trajectories as tr
from fpid_core.plant.robot import INTEGRATIONS

PATHS = {
    "circle(0.8, 0.15)": lambda i: tr.circle(0.8, 0.15, integration=i),
    "star": lambda i: tr.star(integration=i),
    "infinity": lambda i: tr.infinity(integration=i),
}


def drift(ref: tr.Reference, integration: str, controller=None) -> np.ndarray:
    """Position error [m] per sample of ``controller`` (default: pure feed-forward) on the ideal robot."""
    ctl = fpid_core.PID(np.zeros(18), feedforward=True) if controller is None else controller
    run = fpid_core.simulate(ref, ctl, robot=fpid_core.Robot(integration=integration), initial_pose=ref.poses[0])
    gap = run.pose - ref.poses
    return np.hypot(gap[:, 0], gap[:, 1])


def main() -> None:
    print("largest position drift [m] of pure feed-forward; before = integration=None, after = the robot's reading")
    print(f"{'path':<20}" + "".join(f"{r + ' before':>22}{r + ' after':>20}" for r in INTEGRATIONS))
    for name, build in PATHS.items():
        cells = [(np.max(drift(build(None), r)), np.max(drift(build(r), r))) for r in INTEGRATIONS]
        print(f"{name:<20}" + "".join(f"{b:>22.3g}{a:>20.3g}" for b, a in cells))
    print()
    print("Kanayama (default gains), heading_first robot, circle(0.8, 0.15): largest position error over the last 10 s")
    for label, integration in (("before", None), ("after", "heading_first")):
        ref = tr.circle(0.8, 0.15, integration=integration)
        err = drift(ref, "heading_first", fpid_core.Kanayama())
        print(f"  {label}: {np.max(err[ref.t >= ref.t[-1] - 10.0]):.3g} m")
    print()
    print("exact reading: consistent heading and omega minus the tangent's (largest |difference|)")
    tangents = {"circle(0.8, 0.15)": tr.circle(0.8, 0.15, integration=None), "star": tr.star(heading="tangent"),
                "infinity": tr.infinity(heading="tangent")}
    for name, tangent in tangents.items():
        exact = PATHS[name]("exact")
        top = np.max(np.abs(tangent.omega))
        print(f"  {name:<20} heading {np.max(np.abs(exact.theta - tangent.theta)):.2g} rad, omega "
              f"{np.max(np.abs(exact.omega - tangent.omega)):.2g} rad/s (|omega| up to {top:.2g})")


if __name__ == "__main__":
    main()
