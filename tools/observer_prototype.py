"""A wheel-speed disturbance observer on Kanayama's law, prototyped in Python on the design seeds (docs/holds.md).

Not part of fpid's controllers: a measurement of what such an observer would buy and where it breaks, for the
next step of the controller-holds work. Each step, the observer turns the change of the measured pose over the
last period into wheel speeds (projecting the displacement on the mid-step heading, which is exact for Eq. 19-21
read heading-first and for explicit Euler), subtracts the motor speeds its own copy of the motor model says were
sent, low-passes the difference with gain ``lam`` (1: none), optionally extrapolates it one step (``order`` 1),
and subtracts the estimate from the next command. The copy of the motor model knows the wheel limits; in the
first rows it does not know the actuation delay, as fpid's anti-windup does not; in the last ones it applies the
plant's delay ("delay known") or one sample whatever the plant's.

The Kanayama gains are the protocol's own Kanayama tunings (randomised training, limited robot) of design seeds
0-2, none held out. Every case is run as the protocol runs it, plus one and two samples of actuation delay the
controller does not know. The loop without observer is checked against the core's ``simulate`` (relative 1e-9).
Writes ``docs/observer_prototype.json``; ``python tools/observer_prototype.py`` (a few minutes on 2 cores, most
of it the three tunings); ``tools/render_readme.py`` renders the ``observer-prototype`` region of docs/holds.md.
"""

from __future__ import annotations

import copy
import math
import statistics
import sys
import time
from pathlib import Path

import numpy as np

import fpid_core
from fpid_core.paper import experiments as ex
from fpid_core.paper import protocol

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))
from report import machine_info, write_design_record  # noqa: E402  (what every measurement records of the machine)

SEEDS = (0, 1, 2)
DELAYS = (0, 1, 2)
# (label, lam, order, assumed delay): no observer, then the observer raw and extrapolated, raw, and low-passed,
# all with a motor model that assumes no delay; then with the plant's delay known, and assuming one sample.
OBSERVERS = (("law alone", 0.0, 0, 0), ("observer, extrapolated", 1.0, 1, 0), ("observer", 1.0, 0, 0),
             ("observer, low-pass 0.3", 0.3, 0, 0), ("observer, low-pass 0.1", 0.1, 0, 0),
             ("observer, extrapolated, delay known", 1.0, 1, "true"),
             ("observer, low-pass 0.3, delay known", 0.3, 0, "true"),
             ("observer, low-pass 0.3, 1 sample assumed", 0.3, 0, 1))
CELLS = ("mse_x", "mse_y", "mse_theta")


def _wrap(a: float) -> float:
    return math.atan2(math.sin(a), math.cos(a))


def rollout(robot, ref: np.ndarray, pose0, gains, dist: np.ndarray | None, *, delay: int = 0, lam: float = 0.0,
            order: int = 0, assumed: int | str = 0) -> tuple[np.ndarray, bool]:
    """MSE of (x, y, theta) over k = 1..N of Kanayama's law with the observer (lam = 0: none), and lost.
    ``assumed``: the delay [samples] the observer's motor model applies to its commands ("true": the plant's)."""
    assumed = delay if assumed == "true" else int(assumed)
    kx, ky, kt = gains
    dt, step_max, vmax = robot.dt, robot.wheel_accel_limit * robot.dt, robot.wheel_speed_limit
    p = np.array(pose0, dtype=float)
    motor, model = np.zeros(2), np.zeros(2)  # the plant's motors; the controller's copy (no delay)
    pending = [np.zeros(2)] * delay
    modelled = [np.zeros(2)] * assumed  # the commands the model has not applied yet
    last, est, est_prev = None, np.zeros(2), np.zeros(2)
    errors = []
    for k in range(len(ref)):
        _, xr, yr, thr, vr, wr = ref[k]
        if lam and last is not None:
            q, sent = last
            dth = _wrap(p[2] - q[2])
            mid = q[2] + 0.5 * dth
            v = ((p[0] - q[0]) * math.cos(mid) + (p[1] - q[1]) * math.sin(mid)) / (dt * math.cos(0.5 * dth))
            wheels = np.array([float(s) for s in robot.body_to_wheels(v, dth / dt)])
            est_prev, est = est, est + lam * ((wheels - sent) - est)
        dx, dy = xr - p[0], yr - p[1]
        c, s = math.cos(p[2]), math.sin(p[2])
        e1, e2, e3 = c * dx + s * dy, -s * dx + c * dy, _wrap(thr - p[2])
        errors.append((dx, dy, e3))
        cmd = np.array([float(w) for w in robot.body_to_wheels(vr * math.cos(e3) + kx * e1,
                                                              wr + vr * (ky * e2 + kt * math.sin(e3)))])
        if lam and last is not None:
            cmd = cmd - (est + order * (est - est_prev))
        sent = cmd
        if assumed:
            modelled.append(cmd)
            sent = modelled.pop(0)
        model = np.clip(np.clip(sent, model - step_max, model + step_max), -vmax, vmax)
        last = (p.copy(), model.copy())
        if delay:
            pending.append(cmd)
            cmd = pending.pop(0)
        motor = np.clip(np.clip(cmd, motor - step_max, motor + step_max), -vmax, vmax)
        applied = motor + (dist[k] if dist is not None else 0.0)
        p = robot.step(p, applied[0], applied[1])
        if not np.all(np.isfinite(p)) or np.hypot(p[0] - xr, p[1] - yr) > 1e3:
            return np.full(3, np.inf), True
    e = np.array(errors)[1:]
    mse = np.mean(e * e, axis=0)
    lost = bool(np.max(np.hypot(e[:, 0], e[:, 1])) > np.hypot(*e[0, :2]) + 0.5)  # the protocol's distance rule
    return mse, lost


def main() -> int:
    machine = machine_info()
    t0 = time.perf_counter()
    proto = copy.deepcopy(protocol.load_protocol())
    proto["robot"] = proto["robot"][:1]
    proto["controllers"] = {"infinity": "kanayama", "star": "kanayama", "baselines": []}
    proto["training"] = {"primary": "randomised", "variants": ["randomised"]}
    config = protocol.tuner_config(proto)
    rspec = proto["robot"][0]
    robot = protocol.robot_of(rspec, config["dt"])
    tuned = {s: protocol.run_seed(proto, s)["limited"] for s in SEEDS}
    t_tuned = time.perf_counter() - t0
    paper = config["paper_tables"]
    rows = []
    for path in ("infinity", "star"):
        ref_obj = ex.path_reference(config, path)
        ref = np.column_stack([ref_obj.t, ref_obj.x, ref_obj.y, ref_obj.theta, ref_obj.v, ref_obj.omega])
        for role in ("nominal", "robust"):
            case = config["paths"][path][role]
            spec = config["cases"][case]
            wheel_sine = ex.case_disturbance(spec["disturbance"]) is not None  # the protocol's one disturbance
            dist = fpid_core.wheel_sine_disturbance(ref_obj.t) if wheel_sine else None
            for label, lam, order, assumed in OBSERVERS:
                for delay in DELAYS:
                    per_seed = []
                    for s in SEEDS:
                        gains = tuned[s][path]["kanayama/randomised"]["gains"]
                        mse, lost = rollout(robot, ref, spec["initial_pose"], gains, dist, delay=delay, lam=lam,
                                            order=order, assumed=assumed)
                        if lam == 0 and delay == 0:  # the loop is the core's rollout
                            core = tuned[s][path]["kanayama/randomised"]["cases"][case]["after_first_update"]
                            want = np.array([core[c] for c in CELLS])
                            assert np.allclose(mse, want, rtol=1e-9, atol=0), (path, case, s, mse, want)
                        per_seed.append({"ratios": (mse / np.array(paper[case])).tolist(), "lost": lost})
                    rows.append({"case": case, "observer": label, "lam": lam, "order": order,
                                 "assumed_delay": assumed, "delay": delay,
                                 "median_ratios": [statistics.median(r["ratios"][i] for r in per_seed) for i in range(3)],
                                 "lost": sum(r["lost"] for r in per_seed), "seeds": per_seed})
    write_design_record(ROOT / "docs" / "observer_prototype.json",
                        {"seeds": list(SEEDS), "delays": list(DELAYS), "rows": rows}, machine, t0,
                        tuning_seconds=t_tuned)
    return 0


if __name__ == "__main__":
    sys.exit(main())
