#!/usr/bin/env python3
"""Closed loop: does tuning the paper FLC's sets with the gains beat tuning the gains alone, at the same budget?

The case is the one `fpid reproduce` finds tightest: the infinity path's robustness case (start pose off the path,
the wheel-sine disturbance) on the protocol's primary, limited robot, whose heading cell sits near the paper's.
Both variants are the protocol's own: its fpid controller for the infinity path (fuzzy PID with feed-forward),
its nominal training (the cost sees the nominal case only, so the robustness case is out of sample), its cost
(cells in units of the paper, log scale, total-variation weight), its optimizer stages and budget, its derived
seeds. The only difference: "gains + mf" also searches the FLC's sets (the default space of
``tune=("gains", "mf")``: every variable's seven Gaussian sets symmetric about 0 with one sigma, 12 numbers, set
before any run), so each candidate costs the same one rollout per case.

Seeds 0-2 are the protocol's design seeds (the issue asks for them); 100-102 are held-out seeds, the ones
`fpid reproduce` reports from. Nothing here was chosen on either.

Writes ``docs/fis_tuning.json``; ``tools/render_readme.py`` renders its tables into docs/fis_tuning.md.

    python tools/fis_tuning_study.py            # about 10 minutes on 2 cores
    python tools/fis_tuning_study.py --quick    # a smoke run: tiny budget, nothing written
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

import fpid_core
from fpid_core.fuzzy import dumps_fis, paper_flc
from fpid_core.paper import experiments as exp
from fpid_core.paper import protocol
from fpid_core.paper.published import paper_mse
from fpid_core.tuning.fis_tuning import default_tunable
from fpid_core.tuning.records import fis_record
from fpid_core.tuning.staged import derived_seed

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))
from report import machine_info  # noqa: E402

SEEDS = {"design": [0, 1, 2], "held_out": [100, 101, 102]}
PATH = "infinity"
VARIANTS = {"gains": ("gains",), "gains + mf": ("gains", "mf")}


def main(argv: list[str]) -> int:
    quick = "--quick" in argv  # the protocol's quick stages, one seed each, nothing written: a smoke run
    machine = {**machine_info(), "numpy": np.__version__}
    proto = protocol.load_protocol()
    config = protocol.tuner_config(proto)
    setting = config["settings"][config["setting"]]
    stages = setting["quick_stages" if quick else "stages"]
    rspec = proto["robot"][0]
    robot = protocol.robot_of(rspec, config["dt"])
    cname = proto["controllers"][PATH]
    spec = config["controllers"][cname]
    roles = config["paths"][PATH]
    tv_ref = {roles[r]: protocol.reference_commands(config, roles[r], robot)["total_variation"] for r in roles}
    smooth = {case: float(proto["cost"]["smoothness"]) / tv for case, tv in tv_ref.items()}
    path_index = list(config["paths"]).index(PATH)
    runs = []
    for role, seeds in SEEDS.items():
        for seed in seeds[:1] if quick else seeds:
            stage_seeds = [derived_seed(seed, robot=0, path=path_index, run=0, stage=k) for k in range(len(stages))]
            for name, what in VARIANTS.items():
                tun = None if what == ("gains",) else default_tunable(what, paper_flc())
                tuned = exp.tuning_record(exp.tune_path(config, setting, PATH, spec, stages, stage_seeds, None,
                                                        robot=robot, cost={"scenarios": ["nominal"]}, smoothness=smooth,
                                                        tunable=tun))
                run_spec = dict(spec)
                if "fis" in tuned:
                    run_spec["fis"] = [fis_record(tuned["fis"])]
                cases = {}
                for r in ("nominal", "robust"):
                    res = exp.simulate_case(config, run_spec, tuned["gains"], roles[r], robot)
                    m = res.metrics["after_first_update"]
                    cases[roles[r]] = {"diverged": bool(res.diverged),
                                       **{k: float(m[k]) for k in ("mse_x", "mse_y", "mse_theta", "max_wheel_speed",
                                                                     "total_variation")}}
                runs.append({"seed": seed, "role": role, "variant": name, "cost": tuned["cost"],
                             "nfev": tuned["nfev"], "time_s": tuned["time_s"], "cases": cases,
                             "fis": dumps_fis(tuned["fis"]) if "fis" in tuned else None})
                print(f"seed {seed} ({role}) {name}: cost {tuned['cost']:.4g}, {tuned['nfev']} evaluations, "
                      f"{tuned['time_s']:.0f} s", flush=True)
    out = {
        "what": "infinity path, limited robot, nominal-trained fuzzy_pid_ff: gains alone vs gains + symmetric sets",
        "robot": rspec["label"], "controller": cname, "training": "nominal",
        "stages": stages, "seeds": SEEDS, "window": "after_first_update",
        "paper": {c: paper_mse(c) for c in roles.values()},
        "machine": machine, "fpid": fpid_core.__version__, "finished": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
        "runs": runs,
    }
    if quick:
        return 0
    target = ROOT / "docs" / "fis_tuning.json"
    tmp = target.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(out, indent=1) + "\n")
    tmp.replace(target)
    print(f"wrote {target}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
