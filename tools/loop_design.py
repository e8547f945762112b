"""Options of the six-loop controllers, chosen on seeds 0-24 (none of them held out), on three plants
(docs/holds.md).

A candidate set is a list of structure options added to the protocol's fuzzy PID on its Kanayama base: "observer"
(the wheel-speed disturbance observer's gain lambda, ``observer_gain``; "lead": the estimate extrapolated one
step; docs/observer_design.json) and "forgetting" (integrators that forget a transient: ``integral_leak``
[1/s] and ``integral_band`` [m]; docs/forgetting_design.json) and "structure" (the protocol's controller next to a
linear PID correction on the same base, a comparison; docs/structure_design.json). Each candidate runs on the protocol's primary
robot with both of its trainings (randomised, and nominal with its correction judged on the family), tuned as
``fpid reproduce`` tunes; "none" is the protocol's controller itself. Every candidate is judged

1. on the kinematic limited robot, as ``tools/holds_gate.py`` judges: the cells (of 12) where the fuzzy PID's
   median is at most the Kanayama baseline's (randomised-trained, as results.md compares them; strictly, and
   within a relative 1e-9, since an option that touches a run only by rounding changes its last bits), the
   worst ratio of a seed and cell to max(paper, the certified lower end of the open-loop bound), the cell-seeds
   above 100x, the lost runs and how many tunings kept their fuzzy correction;
2. on the MuJoCo robot standing for it (``MujocoRobot.matching``; a dynamic plant whose motors lag their set
   point), the first ``MUJOCO_SEEDS`` seeds of the randomised training: the runs lost where the Kanayama
   baseline holds;
3. with one sample of actuation delay the controller is not told of: the runs lost where Kanayama holds, every
   seed and training.

The rule, fixed before each set ran: a candidate qualifies when it loses no run on the kinematic robot, and
none that Kanayama holds on the MuJoCo robot or under the undeclared delay. Among those, the most cells within
the tolerance of Kanayama's median (randomised training), then the lower worst ratio; "none" is a candidate,
so an option is adopted only if it does better. For the forgetting set, fixed before it ran: when nothing
qualifies, a candidate is adopted only if it is Pareto-better than "none" (no more kinematic, MuJoCo or
undeclared-delay losses, no fewer cells; strictly better in one), the rule by which the observer set's
"holding 2" was adopted. Run it as ``python tools/loop_design.py observer|forgetting|structure`` (about 5 minutes a
candidate on 2 quiet cores, most of it the tunings; candidates already in the JSON are kept unless
``--redo``); ``tools/render_readme.py`` renders the JSON into docs/holds.md.
"""

from __future__ import annotations

import copy
import hashlib
import dataclasses
import json
import math
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

import fpid_core
from fpid_core.paper import experiments as ex
from fpid_core.paper import protocol
from fpid_core.plant import MujocoRobot
from fpid_core.tuning.records import build_controller

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))
from report import machine_info, write_design_record  # noqa: E402  (what every measurement records of the machine)

sys.path.insert(0, str(ROOT / "tools"))
from holds_gate import cell_verdicts  # noqa: E402  (the kinematic verdicts, as the gate's rows count them)

SEEDS = list(range(25))
MUJOCO_SEEDS = 8
# Per set: (label, structure options, conditions.holding); "none" is the protocol's fuzzy_pid_kanayama.
# observer: the first run stopped after 0.3, since the runs lost under the undeclared delay grew with the gain
# (9, 17, 52 from 0.1 to 0.3); "none, holding 2" was added then (nothing had qualified, "none" included): the
# holding gate of the default recipe (each kind of condition alone over the whole path, docs/holds.md), without an
# observer. 0.5 and 1 with the lead, the rest of the list fixed beforehand, ran afterwards; the protocol then
# adopted holding 2. forgetting: on today's protocol (holding 2), the list fixed before it ran. A leak of 0.1 /
# 0.5 1/s forgets in 10 s / 2 s; a band of 5 cm / 2 cm keeps the transient of the family's start offsets (up to
# 15 cm) out of the integrators.
CANDIDATE_SETS = {
    "observer": (("none", {}, 0), ("0.1", {"observer_gain": 0.1}, 0), ("0.2", {"observer_gain": 0.2}, 0),
                 ("0.3", {"observer_gain": 0.3}, 0), ("none, holding 2", {}, 2), ("0.5", {"observer_gain": 0.5}, 0),
                 ("1 lead", {"observer_gain": 1.0, "observer_lead": True}, 0)),
    "forgetting": (("none", {}, 2), ("leak 0.1", {"integral_leak": 0.1}, 2), ("leak 0.5", {"integral_leak": 0.5}, 2),
                   ("band 0.05", {"integral_band": 0.05}, 2), ("band 0.02", {"integral_band": 0.02}, 2)),
    # Whether the correction's structure is what does not generalise: the protocol's controller (its fuzzy PID
    # on Kanayama, with the 2 cm band) next to a linear PID correction on the same base, with everything else
    # the same (the band, clamping, the coupling, the gate). A comparison, not a choice: nothing is adopted.
    "structure": (("fuzzy PID on Kanayama", {}, 2), ("PID on Kanayama", {"kind": "pid"}, 2)),
}
TRAININGS = ("randomised", "nominal")
CELLS = ("mse_x", "mse_y", "mse_theta")
WINDOW = "after_first_update"
TOLERANCE = 1e-9  # relative: below it two medians differ by rounding only
# Where the tunings of a candidate are kept between runs of the script (FPID_DESIGN_CACHE; unset: not kept).
CACHE = Path(os.environ["FPID_DESIGN_CACHE"]) if os.environ.get("FPID_DESIGN_CACHE") else None


def _spec_name(options: dict) -> str:
    name = "fuzzy_pid_kanayama" if options.get("kind", "fuzzy_pid") == "fuzzy_pid" else f"{options['kind']}_kanayama"
    if options.get("observer_gain"):
        name += f"_observer_{options['observer_gain']:g}" + ("_lead" if options.get("observer_lead") else "")
    for key, word in (("integral_leak", "leak"), ("integral_band", "band")):
        if options.get(key):
            name += f"_{word}_{options[key]:g}"
    return name


def _undeclared(config: dict, spec: dict, gains, case: str, robot: fpid_core.Robot, delay: int) -> tuple[np.ndarray, bool]:
    """MSE (x, y, theta) over k = 1..N and lost, with ``delay`` samples of actuation delay the controller is not
    told of: the loop written out (a rollout tells the controller its robot's delay), the protocol's lost-path
    distance rule. With the delay told (checked against the core's rollout in ``main``) it is the core's loop."""
    c = config["cases"][case]
    ref = ex.path_reference(config, c["path"])
    dist = fpid_core.wheel_sine_disturbance(ref.t) if ex.case_disturbance(c["disturbance"]) is not None else None
    ctrl = build_controller(spec, gains)
    ctrl.reset(robot if delay < 0 else dataclasses.replace(robot, delay_steps=0))
    delay = abs(delay)
    step_max, vmax = robot.wheel_accel_limit * robot.dt, robot.wheel_speed_limit
    p = np.array(c["initial_pose"], dtype=float)
    motor = np.zeros(2)
    pending = [np.zeros(2)] * delay
    errors = []
    for k in range(len(ref.t)):
        errors.append((ref.x[k] - p[0], ref.y[k] - p[1], math.remainder(ref.theta[k] - p[2], 2 * math.pi)))
        cmd = np.array(ctrl.step(p, (ref.x[k], ref.y[k], ref.theta[k]), ref.v[k], ref.omega[k]))
        if delay:
            pending.append(cmd)
            cmd = pending.pop(0)
        # The core's motor model (fpid::motor_step): rate limit, then speed limit.
        dv = cmd - motor
        m = np.where(np.abs(dv) > step_max, motor + np.sign(dv) * step_max, cmd)
        motor = np.where(np.abs(m) > vmax, np.sign(m) * vmax, m)
        applied = motor + (dist[k] if dist is not None else 0.0)
        p = robot.step(p, applied[0], applied[1])
        if not np.all(np.isfinite(p)) or math.hypot(p[0] - ref.x[k], p[1] - ref.y[k]) > 1e3:
            return np.full(3, np.inf), True
    e = np.array(errors)[1:]
    lost = bool(np.max(np.hypot(e[:, 0], e[:, 1])) > math.hypot(*errors[0][:2]) + 0.5)
    return np.mean(e * e, axis=0), lost


def _candidate(label: str, options: dict, holding: int, proto0: dict, mujoco: MujocoRobot) -> dict:
    proto = copy.deepcopy(proto0)
    proto["robot"] = proto["robot"][:1]
    proto["conditions"] = {**proto["conditions"], "holding": holding}
    name = _spec_name(options)
    if options:
        ex.DEFAULT["controllers"][name] = {**ex.DEFAULT["controllers"]["fuzzy_pid_kanayama"], **options}
    proto["controllers"] = {"infinity": name, "star": name, "baselines": ["kanayama"]}
    proto["training"] = {**proto["training"], "primary": "randomised", "variants": list(TRAININGS)}
    config = protocol.tuner_config(proto)
    robot = protocol.robot_of(proto["robot"][0], config["dt"])
    paper = config["paper_tables"]
    lower = protocol.shipped_bounds(proto, "lower").get("limited", {})
    t0 = time.perf_counter()
    # Keyed by everything the tunings depend on here (the controller as run, the protocol), not by the name: the
    # protocol's own controller changes between runs of this script (it gained integral_band = 0.02).
    key = json.dumps({"controller": ex.DEFAULT["controllers"][name], "protocol": proto}, sort_keys=True, default=str)
    cache = CACHE / f"{name}_{hashlib.sha256(key.encode()).hexdigest()[:16]}.json" if CACHE else None
    if cache is not None and cache.exists():  # the tunings of an interrupted run of this script
        runs = json.loads(cache.read_text(encoding="utf-8"))
    else:
        runs = [protocol.run_seed(proto, s)["limited"] for s in SEEDS]
        if cache is not None:
            cache.parent.mkdir(parents=True, exist_ok=True)
            cache.write_text(json.dumps(runs), encoding="utf-8")
    tuned_s = time.perf_counter() - t0
    out: dict = {"label": label, "options": options, "holding": holding, "trainings": {}}
    law = protocol.variant_key("kanayama", "randomised")  # both trainings next to the protocol's baseline
    # Kanayama's runs under the undeclared delay (the same for both trainings): (path, case, seed) -> lost.
    law_lost = {(path, case, s): _undeclared(config, protocol.variant_spec(config, r[path][law]),
                                             r[path][law]["gains"], case, robot, 1)[1]
                for path in ("infinity", "star") for case in runs[0][path][law]["cases"]
                for s, r in enumerate(runs)}
    for training in TRAININGS:
        fuzzy = {path: protocol.variant_key(name, training) for path in ("infinity", "star")}
        v = cell_verdicts(runs, fuzzy, law, paper, lower, TOLERANCE)
        undeclared_lost = 0
        for (path, case, s), k_lost in law_lost.items():
            rec = runs[s][path][fuzzy[path]]
            undeclared_lost += _undeclared(config, protocol.variant_spec(config, rec), rec["gains"], case, robot,
                                           1)[1] and not k_lost
        out["trainings"][training] = {
            "not_worse_than_kanayama": v["not_worse"], "within_tolerance_of_kanayama": v["within"],
            "worst_ratio": v["worst"], "cell_seeds_above_100x": v["over_100x"], "lost": v["lost"],
            "kept": v["kept"], "medians": v["medians"],
            "undeclared_delay_lost_where_kanayama_holds": undeclared_lost,
            "undeclared_delay_kanayama_lost": sum(law_lost.values())}
    # The MuJoCo robot: the randomised training's controllers of the first seeds, and Kanayama's.
    dyn_lost, dyn_law_lost, dyn_ratio = 0, 0, []
    for r in runs[:MUJOCO_SEEDS]:
        for path in ("infinity", "star"):
            rec = r[path][protocol.variant_key(name, "randomised")]
            lrec = r[path][protocol.variant_key("kanayama", "randomised")]
            for case in rec["cases"]:
                a = ex.simulate_case(config, protocol.variant_spec(config, rec), rec["gains"], case, mujoco)
                b = ex.simulate_case(config, protocol.variant_spec(config, lrec), lrec["gains"], case, mujoco)
                dyn_lost += a.lost and not b.lost
                dyn_law_lost += b.lost
                if not (a.lost or b.lost):
                    dyn_ratio.append(a.metrics[WINDOW]["mse_path"] / b.metrics[WINDOW]["mse_path"])
    out["mujoco"] = {"seeds": MUJOCO_SEEDS, "lost_where_kanayama_holds": dyn_lost, "kanayama_lost": dyn_law_lost,
                     "median_mse_path_ratio_to_kanayama": statistics.median(dyn_ratio) if dyn_ratio else None}
    out["qualifies"] = bool(all(t["lost"] == 0 and t["undeclared_delay_lost_where_kanayama_holds"] == 0
                                for t in out["trainings"].values()) and dyn_lost == 0)
    out["seconds"] = {"tuning": tuned_s, "total": time.perf_counter() - t0}
    return out


def _check_loop(proto0: dict) -> None:
    # The written-out loop with the delay told is the core's rollout (relative 1e-9), on an observed controller.
    config = protocol.tuner_config(proto0)
    robot = dataclasses.replace(protocol.robot_of(proto0["robot"][0], config["dt"]), delay_steps=1)
    spec = {**ex.DEFAULT["controllers"]["fuzzy_pid_kanayama"], "kanayama_base": [2.0, 30.0, 6.0],
            "observer_gain": 0.3}
    gains = np.full(24, 0.05)
    for case in ("infinity_robust", "star"):
        mine, _ = _undeclared(config, spec, gains, case, robot, -1)
        core = ex.simulate_case(config, spec, gains, case, robot).metrics[WINDOW]
        assert np.allclose(mine, [core[c] for c in CELLS], rtol=1e-9, atol=0), (case, mine, core)


def main() -> int:
    machine = machine_info()  # before any work: the load it starts under
    t0 = time.perf_counter()
    proto0 = protocol.load_protocol()
    _check_loop(proto0)
    which = next((a for a in sys.argv[1:] if not a.startswith("--")), "")
    if which not in CANDIDATE_SETS:
        print(f"usage: python tools/loop_design.py {'|'.join(CANDIDATE_SETS)} [--redo]", file=sys.stderr)
        return 2
    out = ROOT / "docs" / f"{which}_design.json"
    old = {} if "--redo" in sys.argv or not out.exists() else json.loads(out.read_text(encoding="utf-8"))
    done = {r["label"]: r for r in old.get("candidates", [])}
    mujoco = MujocoRobot.matching(protocol.robot_of(proto0["robot"][0], 0.1))
    rows = []
    for label, options, holding in CANDIDATE_SETS[which]:
        row = done.get(label) or {**_candidate(label, options, holding, proto0, mujoco), "machine": machine}
        rows.append(row)
        t = row["trainings"]
        print(f"{label}: randomised {t['randomised']['within_tolerance_of_kanayama']}/12 "
              f"(strict {t['randomised']['not_worse_than_kanayama']}), worst {t['randomised']['worst_ratio']:.3g}x, "
              f"lost {t['randomised']['lost']}; nominal {t['nominal']['within_tolerance_of_kanayama']}/12, worst "
              f"{t['nominal']['worst_ratio']:.3g}x, lost {t['nominal']['lost']}; undeclared delay lost "
              f"{t['randomised']['undeclared_delay_lost_where_kanayama_holds']}+"
              f"{t['nominal']['undeclared_delay_lost_where_kanayama_holds']}; MuJoCo lost "
              f"{row['mujoco']['lost_where_kanayama_holds']}; qualifies {row['qualifies']}", flush=True)
        write_design_record(out, {"seeds": SEEDS, "mujoco_seeds": MUJOCO_SEEDS, "tolerance": TOLERANCE,
                                  "candidates": rows, "chosen": _chosen(rows, which)}, machine, t0)
    if which == "forgetting" and not any(r["qualifies"] for r in rows):
        print("nothing qualifies; Pareto-better than none:", [r["label"] for r in rows if _pareto_better(r, rows[0])])
    print("chosen:", _chosen(rows, which))
    return 0


def _chosen(rows: list[dict], which: str) -> str:
    """The candidate the set's rule adopts ("none" is rows[0]): the best that qualifies; for the forgetting set,
    when none does, the best that is Pareto-better than "none". Best: the most cells within the tolerance of
    Kanayama's median (randomised training), then the lower worst ratio. (The first version of this function
    adopted a Pareto-better candidate only when it was the only one; two were, leak 0.5 and band 0.02, and the
    docstring's rule does not say how to choose between them, so the order of the first rule was used.)"""
    def best(rs: list[dict]) -> dict:
        return max(rs, key=lambda r: (r["trainings"]["randomised"]["within_tolerance_of_kanayama"],
                                      -r["trainings"]["randomised"]["worst_ratio"]))
    qualified = [r for r in rows if r["qualifies"]]
    if qualified:
        return best(qualified)["label"]
    better = [r for r in rows if which == "forgetting" and _pareto_better(r, rows[0])]
    return best(better)["label"] if better else rows[0]["label"]


def _pareto_better(row: dict, none: dict) -> bool:
    """No more losses (kinematic, MuJoCo, undeclared delay: both trainings) and no fewer cells than "none",
    and strictly better in one."""
    def score(r: dict) -> tuple:
        t = r["trainings"]
        return (-sum(x["lost"] for x in t.values()), -r["mujoco"]["lost_where_kanayama_holds"],
                -sum(x["undeclared_delay_lost_where_kanayama_holds"] for x in t.values()),
                t["randomised"]["within_tolerance_of_kanayama"])
    a, b = score(row), score(none)
    return all(x >= y for x, y in zip(a, b)) and a != b


if __name__ == "__main__":
    sys.exit(main())
