#!/usr/bin/env python3
"""Combine the raw benchmark outputs of one session into ``results.md``, ``results.json`` and ``results.png``.

Reads from ``--raw`` (default ``bench/raw``), each file written by one tool (see ``bench/README.md``):

* ``cpp_start.json``, ``cpp_end.json``: ``fpid_bench --benchmark_format=json`` at the start and the end;
* ``peers/results.json``, ``peers/results.md``: ``compare_peers.py --out bench/raw/peers``;
* ``optimizers.json``: ``compare_optimizers.py``;  ``tuning.json``: ``compare_tuning.py``;
* ``peers_end/results.json``, ``optimizers_end.json`` (optional): the end-of-session re-runs;
* ``machine.json``: written by ``run_all.sh`` at the start (CPU, load average, versions);
* ``analysis.md`` (optional, hand-written): profiles of the missed targets, appended verbatim.

Nothing is measured here.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
SCALE = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}

CPP_WHAT = {
    "BM_paper_flc_single/samples:101/midpoint:0": "one inference, paper FLC, 101 linspace samples",
    "BM_paper_flc_single/samples:100/midpoint:1": "one inference, midpoint 100 (fuzzylite's sampling)",
    "BM_paper_flc_batch/threads:1/real_time": "evaluate_batch, 100,000 points, 1 thread (per call)",
    "BM_paper_flc_batch/threads:2/real_time": "evaluate_batch, 100,000 points, 2 threads (per call)",
    "BM_rollout/star:0/fuzzy:1": "rollout, infinity, 1001 steps, 6-block fuzzy PID",
    "BM_rollout/star:1/fuzzy:1": "rollout, star, 601 steps, 6-block fuzzy PID",
    "BM_rollout/star:0/fuzzy:0": "rollout, infinity, 1001 steps, Kanayama",
    "BM_rollout/star:1/fuzzy:0": "rollout, star, 601 steps, Kanayama",
    "BM_population/threads:1/real_time": "evaluate_population, 20 gain vectors, infinity, 1 thread",
    "BM_population/threads:2/real_time": "evaluate_population, 20 gain vectors, infinity, 2 threads",
    "BM_firefly_generation/threads:1/real_time": "one firefly generation (n = 20) on the infinity cost, 1 thread",
    "BM_firefly_generation/threads:2/real_time": "one firefly generation (n = 20) on the infinity cost, 2 threads",
    "BM_set_parameters/what:0": "set_parameters, paper FLC: the input sets (E, CE)",
    "BM_set_parameters/what:1": "set_parameters, paper FLC: every set (7 output terms tabulated anew)",
    "BM_set_parameters/what:2": "set_parameters, paper FLC: every set and the 49 consequents",
    "BM_population_flc/threads:1/real_time": "evaluate_population, 20 rows each with its own FLC sets, 1 thread",
    "BM_population_flc/threads:2/real_time": "evaluate_population, 20 rows each with its own FLC sets, 2 threads",
}
FIREFLY_GENERATIONS = 5  # BM_firefly_generation times 5 generations per iteration


def fmt_t(s: float | None) -> str:
    if s is None:
        return "-"
    if s >= 120:
        return f"{s / 60:.3g} min"
    for unit, f in (("s", 1.0), ("ms", 1e-3), ("us", 1e-6), ("ns", 1e-9)):
        if s >= f:
            return f"{s / f:.3g} {unit}"
    return f"{s * 1e9:.3g} ns"


def machine_info() -> dict[str, Any]:
    """The machine a benchmark ran on: date, CPU model, cores, OS, Python and the load average at the start."""
    cpu = platform.processor() or "?"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {
        "date_utc": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
        "cpu": cpu,
        "cores": os.cpu_count(),
        "os": f"{platform.system()} {platform.release()}",
        "python": platform.python_version(),
        "load_average_start": os.getloadavg() if hasattr(os, "getloadavg") else None,
    }


def write_design_record(out: Path, record: dict[str, Any], machine: dict[str, Any], t0: float,
                        **extra: Any) -> None:
    """Writes a design or measurement script's ``record`` to ``out`` (JSON) with ``machine`` (its
    :func:`machine_info` at the start), the versions it ran under and its wall time since ``t0``
    (``time.perf_counter``)."""
    import numpy as np

    import fpid_core

    record = {**record, "machine": {**machine, "fpid": fpid_core.__version__, "numpy": np.__version__, **extra,
                                    "total_seconds": time.perf_counter() - t0}}
    out.write_text(json.dumps(record, indent=1) + "\n", encoding="utf-8")
    print(f"wrote {out} ({record['machine']['total_seconds']:.0f} s)")


def fmt_load(la: Any) -> str:
    return "-" if la is None else "(" + ", ".join(f"{v:.2f}" for v in la) + ")"


def load_json(p: Path) -> Any:
    return json.loads(p.read_text()) if p.is_file() else None


def cpp_table(data: dict[str, Any] | None) -> dict[str, dict[str, Any]]:
    """Per benchmark: seconds per iteration of every repetition (per generation for the firefly)."""
    out: dict[str, dict[str, Any]] = {}
    if not data:
        return out
    for b in data["benchmarks"]:
        if b.get("run_type", "iteration") != "iteration":
            continue
        name = b.get("run_name", b["name"])
        # Single-threaded benchmarks: CPU time of the thread, which a shared machine inflates far less than
        # wall time; multi-threaded ones (registered with UseRealTime) can only be judged by wall time.
        key = "real_time" if name.endswith("/real_time") else "cpu_time"
        t = float(b[key]) * SCALE[b.get("time_unit", "ns")]
        if name.startswith("BM_firefly_generation"):
            t /= FIREFLY_GENERATIONS
        entry = out.setdefault(name, {"runs_s": [], "iterations": int(b.get("iterations", 0)), "counters": {}})
        entry["runs_s"].append(t)
        # A benchmark's own numbers (ratios measured inside one iteration, ns per inference, its kernel's name).
        for k, v in b.items():
            if k in _COUNTERS:
                entry["counters"].setdefault(k, []).append(v)
    for e in out.values():
        r = e["runs_s"]
        e["median_s"], e["min_s"], e["max_s"] = statistics.median(r), min(r), max(r)
        e["spread"] = (e["max_s"] - e["min_s"]) / e["median_s"]
        e["counters"] = {k: statistics.median(v) if k != "label" else v[0] for k, v in e["counters"].items()}
    return out


# The counters of the lockstep benchmark that the report reads.
_COUNTERS = ("label", "speedup", "lockstep_ns_per_inference", "one_ns_per_inference")


def med(cpp: dict[str, Any], name: str) -> float | None:
    return cpp[name]["median_s"] if name in cpp else None


def demote(md: str, skip_title: bool = True) -> str:
    """Peers' results.md as a subsection: drop its title and Machine section, push headings down two levels."""
    lines, out, skipping = md.splitlines(), [], False
    for ln in lines:
        if ln.startswith("# ") and skip_title:
            continue
        if ln.startswith("## "):
            skipping = ln.strip() == "## Machine"
            if skipping:
                continue
            ln = "###" + ln[2:]
        if not skipping:
            out.append(ln)
    return "\n".join(out).strip()


def target_rows(cpp: dict, peers: dict | None, opt: dict | None, tun: dict | None) -> list[list[str]]:
    rows = []

    def add(target: str, measured: str, goal: float, value: float | None, higher_better: bool) -> None:
        if value is None:
            rows.append([target, measured, "not measured"])
            return
        met = value >= goal if higher_better else value <= goal
        if met:
            verdict = "met"
        elif higher_better:
            verdict = f"missed: {value / goal:.2g} of the target ({goal / value:.2g}x short)"
        else:
            verdict = f"missed: {value / goal:.2g}x the limit"
        rows.append([target, measured, verdict])

    ratios = {r["peer"]: r for r in (peers or {}).get("ratios_fpid_over_peer", [])}
    fl = ratios.get("fuzzylite C++")
    sp = 1 / fl["single"] if fl and fl.get("single") else None
    add(
        "single inference >= 100x faster than fuzzylite C++ (same run)",
        f"x{sp:.3g} ({fmt_t(fl['single_fpid_s'])} vs {fmt_t(fl['single_peer_s'])})" if sp else "-",
        100,
        sp,
        True,
    )
    pf = ratios.get("pyfuzzylite")
    bp = 1 / pf["batch_1_thread"] if pf and pf.get("batch_1_thread") else None
    bp2 = 1 / pf["batch_2_threads"] if pf and pf.get("batch_2_threads") else None
    add(
        "batch from Python >= 40x faster than pyfuzzylite's batch",
        f"x{bp:.3g} at 1 thread, x{bp2:.3g} at 2 ({fmt_t(pf['batch_fpid_1_thread_s'])} vs "
        f"{fmt_t(pf['batch_peer_s'])} per point)"
        if bp
        else "-",
        40,
        max(bp or 0, bp2 or 0) or None,
        True,
    )
    r = med(cpp, "BM_rollout/star:0/fuzzy:1")
    add("rollout (infinity, 1001 steps, fuzzy PID) <= 1.5 ms", fmt_t(r), 1.5e-3, r, False)
    p1, p2 = med(cpp, "BM_population/threads:1/real_time"), med(cpp, "BM_population/threads:2/real_time")
    sc = p1 / p2 if p1 and p2 else None
    add(
        "population (20 rollouts) 2-thread scaling >= 1.8x",
        f"x{sc:.3g} ({fmt_t(p1)} -> {fmt_t(p2)})" if sc else "-",
        1.8,
        sc,
        True,
    )
    for what, label in ((0, "input sets"), (1, "every set")):
        sp_ = med(cpp, f"BM_set_parameters/what:{what}")
        add(f"applying a parameter vector to the paper FLC ({label}) <= 1 us", fmt_t(sp_), 1e-6, sp_, False)
    # Lockstep against one rollout at a time, in the same iteration, with the widest kernel set this CPU ran.
    lock = [e["counters"] for n, e in cpp.items()
            if n.startswith("BM_population_lockstep/") and "/threads:1/" in n and "speedup" in e["counters"]]
    order = ("avx512", "avx2", "sse2", "plain")
    lock.sort(key=lambda c: order.index(c["label"]) if c.get("label") in order else len(order))
    if lock:
        c = lock[0]
        add(f"FLC inference inside a population rollout <= 50 ns (lockstep, 1 thread, {c.get('label', '?')} kernels)",
            f"{c['lockstep_ns_per_inference']:.3g} ns; one rollout at a time in the same iteration "
            f"{c['one_ns_per_inference']:.3g} ns (lockstep x{c['speedup']:.3g})",
            50e-9, c["lockstep_ns_per_inference"] * 1e-9, False)
    else:
        add("FLC inference inside a population rollout <= 50 ns (lockstep, 1 thread)", "-", 50e-9, None, False)
    pf1 = med(cpp, "BM_population_flc/threads:1/real_time")
    rel = pf1 / p1 if pf1 and p1 else None
    add("population of 20 with per-candidate FLC sets within 1.3x of a fixed FLC (1 thread)",
        f"x{rel:.3g} ({fmt_t(pf1)} vs {fmt_t(p1)})" if rel else "-", 1.3, rel, False)
    tt = (tun or {}).get("fpid_tuning", {})
    tw = tt.get("wall_s")
    cpu = f"; CPU time {fmt_t(tt['cpu_s'])} = {fmt_t(tt['cpu_s'] / 2)} per core" if tt.get("cpu_s") else ""
    add("paper-scale tuning (20,000 rollouts) <= 15 s", f"{fmt_t(tw)} wall on 2 threads{cpu}", 15.0, tw, False)
    ov = None
    for row in (opt or {}).get("overhead", []):
        if row["optimizer"].startswith("fpid firefly (C++"):
            ov = row["median_s"]
    add("optimizer overhead < 1 us/eval (fpid firefly, C++ objective)", fmt_t(ov), 1e-6, ov, False)
    return rows


def md_table(header: list[str], rows: list[list[str]]) -> str:
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(out)


def record_load(path: Path, key: str) -> None:
    import importlib.metadata as md
    import os

    sys.path.insert(0, str(HERE))
    import compare_peers

    m = load_json(path)
    if m is None:
        m = compare_peers.machine_info()
        versions = {}
        for dist in ("fpid", "numpy", "scikit-fuzzy", "simpful", "pyfuzzylite", "niapy", "pyswarms", "matplotlib"):
            try:
                versions[dist] = md.version(dist)
            except md.PackageNotFoundError:
                versions[dist] = None
        m["versions"] = versions
    m[key] = os.getloadavg()
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(m, indent=1))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--raw", default=str(HERE / "raw"))
    ap.add_argument("--out", default=str(HERE))
    ap.add_argument("--no-plot", action="store_true")
    ap.add_argument(
        "--record-load",
        metavar="KEY",
        help="only store the load average now as KEY in machine.json "
        "(created with CPU, Python and library versions if missing) and exit",
    )
    a = ap.parse_args(argv)
    raw, out = Path(a.raw), Path(a.out)
    if a.record_load:
        record_load(raw / "machine.json", a.record_load)
        return 0
    machine = load_json(raw / "machine.json") or {}
    cpp0 = load_json(raw / "cpp_start.json")
    # fpid_bench names its compiler in the JSON context (bench_main.cpp); kept with the machine so that
    # results.json says what built the measured code.
    machine.setdefault("compiler", (cpp0 or {}).get("context", {}).get("compiler"))
    cpp1 = load_json(raw / "cpp_end.json")
    cpp, cpp_end = cpp_table(cpp0), cpp_table(cpp1)
    peers = load_json(raw / "peers" / "results.json")
    peers_end = load_json(raw / "peers_end" / "results.json")
    opt = load_json(raw / "optimizers.json")
    opt_end = load_json(raw / "optimizers_end.json")
    tun = load_json(raw / "tuning.json")

    md = ["# fpid benchmarks", ""]
    md.append(
        f"One session on one machine ({machine.get('date_utc', '?')}); every number below comes from it. "
        "Re-run `bench/run_all.sh` to refresh (see `bench/README.md`). The machine is shared with other "
        "jobs: the load average is given next to every table, and the key numbers were measured again at "
        "the end of the session."
    )
    md += ["", "## Targets (reported, not asserted)", ""]
    md.append(md_table(["target", "measured", "verdict"], target_rows(cpp, peers, opt, tun)))
    md += ["", "## Machine", ""]
    md.append(f"- CPU: {machine.get('cpu', '?')}, {machine.get('cores', '?')} logical cores; {machine.get('os', '')}")
    md.append(
        f"- Load average (1, 5, 15 min) at the start of the session: {fmt_load(machine.get('load_average_start'))}"
    )
    versions = dict(machine.get("versions", {}))
    for k, v in (peers or {}).get("versions", {}).items():  # fuzzylite C++ and the fpid_bench backend
        versions.setdefault(k, v)
    if tun and tun.get("versions", {}).get("fuzzylite"):
        versions.setdefault("fuzzylite C++", tun["versions"]["fuzzylite"])
    md.append(f"- Python {machine.get('python', '?')}; " + ", ".join(f"{k} {v}" for k, v in versions.items() if v))
    md.append(f"- Compiler of fpid_bench: {machine.get('compiler') or 'not recorded'}")
    if cpp0:
        ctx = cpp0.get("context", {})
        md.append(
            f"- fpid_bench: {ctx.get('fpid_bench_backend', 'Google Benchmark')}, library build type "
            f"{ctx.get('library_build_type', '?')} (the timing library's, not fpid's: fpid is built Release)"
        )

    # 1. engine vs peers
    md += ["", "## 1. Fuzzy engine vs peer libraries (`compare_peers.py`)", ""]
    if peers:
        m = peers["machine"]
        md.append(
            f"Load average at start {fmt_load(m.get('load_average_start'))}, "
            f"at end {fmt_load(m.get('load_average_end'))}."
        )
        pmd = raw / "peers" / "results.md"
        if pmd.is_file():
            md += ["", demote(pmd.read_text())]
    else:
        md.append("Not run.")

    # 2. C++ microbenchmarks
    md += ["", "## 2. C++ microbenchmarks (`fpid_bench`)", ""]
    if cpp:
        la = machine.get("load_average_cpp_start")
        md.append(
            f"Load average before the run {fmt_load(la)}. Time per iteration: CPU time of the thread for the "
            "single-threaded rows, wall time "
            "for the `real_time` rows (threads); median, min and max over the "
            "repetitions, spread = (max - min) / median. Fixed gains: `bench/tuned_gains.inc`. The firefly "
            f"row is the time of {FIREFLY_GENERATIONS} generations / {FIREFLY_GENERATIONS}."
        )
        md.append("")
        rows = []
        for name, e in cpp.items():
            rows.append(
                [
                    f"`{name}`",
                    CPP_WHAT.get(name, ""),
                    fmt_t(e["median_s"]),
                    fmt_t(e["min_s"]),
                    fmt_t(e["max_s"]),
                    f"{100 * e['spread']:.0f}%",
                    str(len(e["runs_s"])),
                ]
            )
        md.append(md_table(["benchmark", "what", "median", "min", "max", "spread", "runs"], rows))
        p1, p2 = med(cpp, "BM_population/threads:1/real_time"), med(cpp, "BM_population/threads:2/real_time")
        f1, f2 = (
            med(cpp, "BM_firefly_generation/threads:1/real_time"),
            med(cpp, "BM_firefly_generation/threads:2/real_time"),
        )
        r = med(cpp, "BM_rollout/star:0/fuzzy:1")
        md.append("")
        if p1 and p2:
            md.append(
                f"- Population scaling 1 -> 2 threads: x{p1 / p2:.3g} (medians; the min-based ratio is "
                f"x{cpp['BM_population/threads:1/real_time']['min_s'] / cpp['BM_population/threads:2/real_time']['min_s']:.3g})."  # noqa: E501
            )
        if f1 and f2:
            md.append(f"- Firefly generation scaling 1 -> 2 threads: x{f1 / f2:.3g}.")
        if r:
            md.append(
                f"- Per control step (infinity): {fmt_t(r / 1001)} = 6 inferences + errors + kinematics; "
                f"per inference if everything else were free: {fmt_t(r / 6006)}."
            )
    else:
        md.append("Not run (build `fpid_bench`, see README).")

    # 3. optimizers
    md += ["", "## 3. Optimizers vs NiaPy and pyswarms (`compare_optimizers.py`)", ""]
    if opt:
        s = opt["settings"]
        la = opt["load_average"]
        md.append(
            f"Load average at start {fmt_load(la['start'])}, after the quality runs {fmt_load(la['after_quality'])}, "
            f"at end {fmt_load(la['end'])}. {s['d']}-D, {s['budget']:,} evaluations, {s['seeds']} seeds, "
            f"n = {s['n']}; firefly alpha0 = {s['firefly']['alpha']}, betamin = {s['firefly']['beta_min']}, "
            f"gamma = {s['firefly']['gamma']}; bounds [-5, 5], Ackley [-32, 32]. NiaPy: "
            f"`{s['niapy_mapping']}` (NiaPy has no betamin; its attraction is beta0 exp(-gamma r^2) and it "
            "evaluates after every move). pyswarms: "
            f"{s['pyswarms_options']} (the constriction PSO of fpid's `pso` written as inertia weights), "
            "seeded through `numpy.random.seed`."
        )
        md += ["", "Final best cost, median [IQR] over the seeds:", ""]
        funcs = ["sphere", "rosenbrock", "rastrigin", "ackley"]
        by = {}
        for row in opt["quality"]:
            by.setdefault(row["optimizer"], {})[row["function"]] = row
        rows = []
        for name, fs in by.items():
            rows.append(
                [name]
                + [f"{fs[f]['median']:.3g} [{fs[f]['q1']:.3g}, {fs[f]['q3']:.3g}]" if f in fs else "-" for f in funcs]
                + [str(next(iter(fs.values()))["nfev"][0])]
            )
        md.append(md_table(["optimizer"] + funcs + ["evaluations"], rows))
        md += ["", "Wall time per run (median over the seeds):", ""]
        rows = [[name] + [fmt_t(fs[f]["wall_median_s"]) if f in fs else "-" for f in funcs] for name, fs in by.items()]
        md.append(md_table(["optimizer"] + funcs, rows))
        md += [
            "",
            f"Optimizer overhead: wall time of a whole {s['budget']:,}-evaluation run on a trivial objective / "
            "evaluations (docs/conventions.md, peers).",
            "",
        ]
        rows = [[r["optimizer"], fmt_t(r["median_s"]), fmt_t(r["min_s"]), str(r["runs"])] for r in opt["overhead"]]
        md.append(md_table(["optimizer (objective)", "per evaluation (median)", "min", "runs"], rows))
        for n in opt.get("notes", []):
            md.append(f"\n- {n}")
    else:
        md.append("Not run.")

    # 4. tuning
    md += ["", "## 4. Paper-scale tuning: fpid measured, fuzzylite C++ extrapolated (`compare_tuning.py`)", ""]
    if tun:
        md.append(
            f"Load average at start {fmt_load(tun['load_average_start'])}, at end {fmt_load(tun['load_average_end'])}."
        )
        fl = tun.get("fuzzylite")
        f1 = statistics.median(tun["fpid_rollout_s"]["1"])
        f2 = statistics.median(tun["fpid_rollout_s"]["2"])
        rows = [
            [
                "fpid rollout, 1 thread (`PopulationCost` of 20 rows / 20)",
                fmt_t(f1),
                f"{len(tun['fpid_rollout_s']['1']) * 20} rollouts",
                "measured",
            ],
            [
                "fpid rollout, 2 threads (20 rows / 20)",
                fmt_t(f2),
                f"{len(tun['fpid_rollout_s']['2']) * 20} rollouts",
                "measured",
            ],
        ]
        fc = tun.get("fpid_rollout_cpu_s_1thread")
        if fc:
            rows.append(
                [
                    "fpid rollout, 1 thread, CPU time",
                    fmt_t(statistics.median(fc)),
                    f"{len(fc) * 20} rollouts",
                    "measured (process CPU time)",
                ]
            )
        if fl:
            rows.append(
                [
                    "fuzzylite C++ rollout, 1 thread",
                    fmt_t(fl["median_s"]),
                    f"{fl['measured_rollouts']} rollouts",
                    f"measured ({fl['inferences']} inferences, {fmt_t(fl['per_inference_s'])} per step-inference)",
                ]
            )
            if "cpu_median_s" in fl:
                rows.append(
                    [
                        "fuzzylite C++ rollout, 1 thread, CPU time",
                        fmt_t(fl["cpu_median_s"]),
                        f"{fl['measured_rollouts']} rollouts",
                        "measured (process CPU time)",
                    ]
                )
        tw = tun.get("fpid_tuning")
        if tw:
            rows.append(
                [
                    "fpid paper-scale tuning, 20 x 1000 firefly, 2 threads",
                    fmt_t(tw["wall_s"]),
                    f"{tw['nfev']:,} rollouts",
                    f"measured once (best cost {tw['fun']:.3g}, seed {tw['seed']}; "
                    f"load average before {fmt_load(tw.get('load_average_before'))})",
                ]
            )
            if tw.get("cpu_s"):
                rows.append(
                    [
                        "fpid paper-scale tuning, CPU time of the process / 2 threads",
                        fmt_t(tw["cpu_s"] / 2),
                        "",
                        f"measured in the same run (CPU time {fmt_t(tw['cpu_s'])}): the wall time on 2 idle cores, "
                        "if the two threads split the work evenly",
                    ]
                )
        if fl:
            rows.append(
                [
                    "fuzzylite C++ paper-scale tuning, 1 thread",
                    fmt_t(fl["extrapolated_tuning_s_1thread"]),
                    "20,000 rollouts",
                    f"**extrapolated** from {fl['measured_rollouts']} measured rollouts (median x 20,000)",
                ]
            )
            rows.append(
                [
                    "fuzzylite C++ paper-scale tuning, 2 threads",
                    fmt_t(fl["extrapolated_tuning_s_2threads_ideal"]),
                    "20,000 rollouts",
                    "**extrapolated**, and assuming perfect 2-thread scaling",
                ]
            )
            if "extrapolated_tuning_cpu_s" in fl:
                rows.append(
                    [
                        "fuzzylite C++ paper-scale tuning, CPU time / 2 threads",
                        fmt_t(fl["extrapolated_tuning_cpu_s"] / 2),
                        "20,000 rollouts",
                        "**extrapolated** from the CPU time of the measured rollouts, perfect 2-thread scaling "
                        "(compare with fpid's CPU time / 2 above)",
                    ]
                )
        md.append("")
        md.append(md_table(["what", "time", "work", "how"], rows))
        md.append("")
        if fl:
            md.append(
                f"- Same closed loop, same gains: fuzzylite's cost {fl['cost']:.6g} "
                f"vs fpid's {tun['fpid_cost']['midpoint100']:.6g} "
                f"with fuzzylite's sampling (relative difference {fl['cost_rel_diff_vs_fpid_midpoint100']:.1e}); "
                f"fpid's default (101 linspace samples) gives {tun['fpid_cost']['linspace101']:.6g}. The loop "
                "is sensitive: relative gain perturbations of 1e-6 move fpid's own cost by up to "
                f"{tun['fpid_cost'].get('midpoint100_gains_perturbed_1e-6_max_rel_change', float('nan')):.1e} "
                "(relative), so fuzzylite's per-inference differences of a few 1e-6 explain the gap."
            )
            md.append(
                f"- Rollout, fuzzylite / fpid (1 thread, same run): x{fl['median_s'] / f1:.3g} in wall time"
                + (
                    f", x{fl['cpu_median_s'] / statistics.median(fc):.3g} in CPU time."
                    if fc and "cpu_median_s" in fl
                    else "."
                )
            )
            if tw and tw.get("cpu_s") and "extrapolated_tuning_cpu_s" in fl:
                md.append(
                    f"- Paper-scale tuning in CPU time, fuzzylite extrapolated / fpid measured: "
                    f"x{fl['extrapolated_tuning_cpu_s'] / tw['cpu_s']:.3g}."
                )
            if tw:
                md.append(
                    f"- Paper-scale tuning, fuzzylite extrapolated (2 ideal threads) / fpid measured: "
                    f"x{fl['extrapolated_tuning_s_2threads_ideal'] / tw['wall_s']:.3g}."
                )
        for n in tun.get("notes", []):
            md.append(f"- {n}")
    else:
        md.append("Not run.")

    # 5. end-of-session re-run
    md += ["", "## 5. Key numbers re-measured at the end of the session", ""]
    if cpp_end or peers_end:
        md.append(f"Load average before the re-run {fmt_load(machine.get('load_average_cpp_end'))}.")
        md.append("")
        rows = []
        for name in cpp_end:
            s0 = cpp.get(name, {}).get("median_s")
            rows.append(
                [
                    f"`{name}`",
                    fmt_t(s0),
                    fmt_t(cpp_end[name]["median_s"]),
                    f"{cpp_end[name]['median_s'] / s0:.2f}" if s0 else "-",
                ]
            )
        if peers and peers_end:
            r0 = {r["peer"]: r for r in peers["ratios_fpid_over_peer"]}
            for r in peers_end["ratios_fpid_over_peer"]:
                if r["peer"] in r0 and r.get("single"):
                    rows.append(
                        [
                            f"speed-up vs {r['peer']}, one call",
                            f"x{1 / r0[r['peer']]['single']:.3g}",
                            f"x{1 / r['single']:.3g}",
                            "",
                        ]
                    )
                if r["peer"] in r0 and r.get("batch_1_thread") and r0[r["peer"]].get("batch_1_thread"):
                    rows.append(
                        [
                            f"speed-up vs {r['peer']}, batch, 1 thread",
                            f"x{1 / r0[r['peer']]['batch_1_thread']:.3g}",
                            f"x{1 / r['batch_1_thread']:.3g}",
                            "",
                        ]
                    )
        if opt and opt_end:
            r0 = {r["optimizer"]: r for r in opt["overhead"]}
            for r in opt_end["overhead"]:
                if r["optimizer"] in r0:
                    s0 = r0[r["optimizer"]]["median_s"]
                    rows.append(
                        [
                            f"overhead per evaluation, {r['optimizer']}",
                            fmt_t(s0),
                            fmt_t(r["median_s"]),
                            f"{r['median_s'] / s0:.2f}",
                        ]
                    )
            md.append(f"Optimizer overhead re-run: load average at start {fmt_load(opt_end['load_average']['start'])}.")
            md.append("")
        md.append(md_table(["number", "start", "end", "end / start"], rows))
    else:
        md.append("Not run.")

    analysis = raw.parent / "analysis.md"
    if analysis.is_file():
        md += ["", analysis.read_text().strip()]
    (out / "results.md").write_text("\n".join(md) + "\n")

    combined = {
        "machine": machine,
        "cpp_start": cpp,
        "cpp_end": cpp_end,
        "peers": peers,
        "peers_end": peers_end,
        "optimizers": opt,
        "tuning": tun,
        "targets": target_rows(cpp, peers, opt, tun),
    }
    (out / "results.json").write_text(json.dumps(combined, indent=1))
    if not a.no_plot:
        plot(out / "results.png", cpp, peers, opt, tun)
    print(f"wrote {out / 'results.md'}, results.json" + ("" if a.no_plot else ", results.png"))
    return 0


def plot(path: Path, cpp: dict, peers: dict | None, opt: dict | None, tun: dict | None) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(2, 2, figsize=(13, 9))

    def bars(a: Any, labels: list[str], vals: list[float], title: str, hatch: list[bool] | None = None) -> None:
        y = range(len(vals))
        b = a.barh(list(y), vals, color="tab:blue")
        for i, h in enumerate(hatch or []):
            if h:
                b[i].set_hatch("//")
                b[i].set_color("tab:orange")
        a.set_yticks(list(y), labels, fontsize=8)
        a.set_xscale("log")
        a.invert_yaxis()
        a.set_title(title, fontsize=10)
        for i, v in enumerate(vals):
            a.text(v, i, " " + fmt_t(v), va="center", fontsize=7)

    if peers:
        labels, vals, peer = [], [], []
        for p in peers["peers"]:
            if p.get("single"):
                labels.append(f"{p['name']} ({p['language']})")
                vals.append(p["single"]["median_s"])
                peer.append(True)
        c = peers.get("fpid_cpp", {}).get("BM_paper_flc_single/samples:101/midpoint:0")
        if c:
            labels.append("fpid C++ Engine::evaluate")
            vals.append(c["median_s"])
            peer.append(False)
        bars(ax[0, 0], labels, vals, "one inference of the paper FLC (median)", peer)
    if cpp:
        names = [n for n in CPP_WHAT if n in cpp and not n.startswith("BM_paper_flc")]
        bars(
            ax[0, 1],
            [n.replace("/real_time", "") for n in names],
            [cpp[n]["median_s"] for n in names],
            "C++ microbenchmarks (median; CPU time, wall time for threads:N)",
        )
    if opt:
        rows = opt["overhead"]
        bars(
            ax[1, 0],
            [r["optimizer"] for r in rows],
            [r["median_s"] for r in rows],
            "optimizer overhead per evaluation (trivial objective)",
            [not r["optimizer"].startswith("fpid") for r in rows],
        )
    if tun:
        labels, vals, h = [], [], []
        if tun.get("fpid_tuning"):
            labels.append("fpid, measured (2 threads)")
            vals.append(tun["fpid_tuning"]["wall_s"])
            h.append(False)
        if tun.get("fuzzylite"):
            labels += ["fuzzylite C++, extrapolated (1 thread)", "fuzzylite C++, extrapolated (2 ideal threads)"]
            vals += [
                tun["fuzzylite"]["extrapolated_tuning_s_1thread"],
                tun["fuzzylite"]["extrapolated_tuning_s_2threads_ideal"],
            ]
            h += [True, True]
        bars(ax[1, 1], labels, vals, "paper-scale tuning: 20,000 rollouts of the infinity path", h)
    fig.suptitle("fpid benchmarks (orange = peer library; fuzzylite tuning extrapolated)", fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


if __name__ == "__main__":
    sys.exit(main())
