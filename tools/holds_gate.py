"""The validation gate of the fuzzy correction (docs/holds.md), chosen on seeds 0-24, none of them held out.

The protocol's primary robot and training, the fuzzy PID on its Kanayama base next to the Kanayama baseline,
with the correction gated on the training cost alone (``validation = 0``) and on the training cost and
``validation`` fresh scenarios of the family; then the same for the nominal training (the nominal case alone,
no drawn scenarios; Kanayama nominal-trained beside it), its correction judged on training alone and on the
family's fresh scenarios (``training.validated``); then both with the holding scenarios (``conditions.holding``:
each kind of condition alone over the whole path, judged after the transient). Per setting, over the seeds: the cells (of 12) where the fuzzy
PID's median is at most Kanayama's, the worst ratio of any seed and cell to the larger of the paper's value and
the certified lower end of the open-loop bound, the cell-seeds above 100x, the lost runs, and on how many seeds
the correction was kept per path. Run it as ``python tools/holds_gate.py`` (about 3-4 minutes a setting on 2
quiet cores; settings already in the JSON are kept unless ``--redo``); it writes ``docs/holds_gate.json``,
which ``tools/render_readme.py`` renders into docs/holds.md.
"""

from __future__ import annotations

import copy
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np

import fpid_core
from fpid_core.paper import protocol

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))
from report import machine_info  # noqa: E402  (what every measurement records of the machine)

SEEDS = list(range(25))
# (training, conditions.validation, training.validated, conditions.holding): the fuzzy PID's training and how its
# correction is judged.
SETTINGS = (("randomised", 0, [], 0), ("randomised", 8, [], 0), ("nominal", 8, [], 0), ("nominal", 8, ["nominal"], 0),
            ("randomised", 8, [], 2), ("nominal", 8, ["nominal"], 2))
CELLS = ("mse_x", "mse_y", "mse_theta")
WINDOW = "after_first_update"


def _name(training: str, validation: int, validated: list, hold: int = 0) -> str:
    return (f"{training}, validation {validation}" + (", validated" if validated else "")
            + (f", holding {hold}" if hold else ""))


def cell_verdicts(runs: list, fuzzy: dict, law: str, paper: dict, lower: dict, tolerance: float = 0.0) -> dict:
    """Over the seeds' ``runs`` (one ``run_seed(...)["limited"]`` each), the fuzzy PID (``fuzzy[path]``, its variant
    key per path) next to the baseline ``law``: the cells where its median is at most the law's (``not_worse``;
    ``within``: within a relative ``tolerance``), each cell's two medians, the worst ratio of a seed and cell to
    max(paper, the lower end), the cell-seeds above 100x it, the lost runs and the seeds that kept the correction
    per path. Shared with tools/loop_design.py."""
    out = {"not_worse": 0, "within": 0, "worst": 0.0, "over_100x": 0, "lost": 0, "kept": {}, "medians": {}}
    for path, key in fuzzy.items():
        out["kept"][path] = sum(any(r[path][key]["gains"]) for r in runs)
        for case in runs[0][path][key]["cases"]:
            for i, cell in enumerate(CELLS):
                fz = [r[path][key]["cases"][case][WINDOW][cell] for r in runs]
                mf = statistics.median(fz)
                mk = statistics.median(r[path][law]["cases"][case][WINDOW][cell] for r in runs)
                out["not_worse"] += mf <= mk
                out["within"] += mf <= mk * (1 + tolerance)
                out["medians"].setdefault(case, {})[cell] = [mf, mk]
                reach = max(paper[case][i], lower.get(case, {}).get(cell, 0.0))
                out["worst"] = max(out["worst"], max(fz) / reach)
                out["over_100x"] += sum(x / reach > 100 for x in fz)
            out["lost"] += sum(r[path][key]["cases"][case]["lost"] for r in runs)
    return out


def _row(setting: tuple, proto0: dict) -> dict:
    training, validation, validated, hold = setting
    proto = copy.deepcopy(proto0)
    proto["robot"] = proto["robot"][:1]
    proto["controllers"]["baselines"] = ["kanayama"]
    proto["training"] = {"primary": training, "variants": [training], "validated": validated}
    proto["conditions"] = {**proto["conditions"], "validation": validation, "holding": hold}
    baseline = f"kanayama/{training}"
    paper = protocol.tuner_config(proto)["paper_tables"]
    lower = protocol.shipped_bounds(proto, "lower").get("limited", {})
    t0 = time.perf_counter()
    runs = [protocol.run_seed(proto, s)["limited"] for s in SEEDS]
    v = cell_verdicts(runs, {path: protocol.variant_key(proto["controllers"][path], training)
                             for path in ("infinity", "star")}, baseline, paper, lower)
    return {"name": _name(*setting), "training": training, "validation": validation, "validated": validated,
            "holding": hold,
            "not_worse_than_kanayama": v["not_worse"], "worst_ratio": v["worst"],
            "cell_seeds_above_100x": v["over_100x"], "lost": v["lost"], "kept": v["kept"],
            "seconds": time.perf_counter() - t0}


def main() -> int:
    machine = machine_info()  # before any work: the load it starts under
    t0 = time.perf_counter()
    proto0 = protocol.load_protocol()
    out = Path(__file__).resolve().parents[1] / "docs" / "holds_gate.json"
    old = {} if "--redo" in sys.argv or not out.exists() else json.loads(out.read_text(encoding="utf-8"))
    # Rows of earlier runs keep the machine they ran on; rows written before names were stored are the
    # randomised training's, not validated.
    kept = {r.get("name", _name("randomised", r["validation"], [])): r for r in old.get("rows", [])}
    rows = []
    for setting in SETTINGS:
        if _name(*setting) in kept:
            rows.append({"name": _name(*setting), "training": setting[0], "validated": setting[2], "holding": setting[3],
                         **kept[_name(*setting)]})
            continue
        row = {**_row(setting, proto0), "machine": machine}
        rows.append(row)
        print(f"{row['name']}: not worse in {row['not_worse_than_kanayama']}/12, worst {row['worst_ratio']:.3g}x, "
              f"{row['cell_seeds_above_100x']} cell-seeds above 100x, {row['lost']} lost, kept {row['kept']} "
              f"({row['seconds']:.0f} s)", flush=True)
    record = {"seeds": SEEDS, "rows": rows,
              "machine": old.get("machine") or {**machine, "fpid": fpid_core.__version__, "numpy": np.__version__,
                                                "total_seconds": time.perf_counter() - t0}}
    out.write_text(json.dumps(record, indent=1) + "\n", encoding="utf-8")
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
