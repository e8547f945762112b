#!/usr/bin/env python3
"""A paper-scale tuning run: fpid measured, against the same closed loop built on fuzzylite C++ (extrapolated).

The paper tunes 24 gains with a firefly of 20 fireflies x 1000 generations = 20,000 rollouts of the infinity
path (dt = 0.1 s, 1001 samples, 6 FLC inferences per control step). This script

1. compiles ``fuzzylite_rollout.cpp`` (fpid's FuzzyPID loop with the six inferences per step done by
   fuzzylite 6 C++, Debian ``libfuzzylite-dev``), runs ``--rollouts`` rollouts of the infinity path with one
   fixed gain vector and checks its cost against fpid set up as fuzzylite samples the output (midpoint rule,
   resolution 100);
2. times fpid's rollout of the same gains in the same run (``PopulationCost`` of 20 rows at 1 and 2 threads);
3. extrapolates the fuzzylite rollout time to 20,000 rollouts (it is *not* a measured tuning run);
4. runs fpid's paper-scale tuning once and times it: ``firefly(PopulationCost(infinity()), bounds, n=20,
   generations=1000)`` with the default bounds Ke [0, 5], Kd [0, 1], alpha and beta [-5, 5].

Writes ``tuning.json`` into ``--out``. ``CXX``, ``FUZZYLITE_INCLUDE``, ``FUZZYLITE_LIB`` change compiler and
paths, as for ``compare_peers.py``.
"""

from __future__ import annotations

import argparse
import importlib.metadata as _md
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import compare_peers  # noqa: E402  (FLL writer shared with the engine comparison)

ROLLOUTS_PER_TUNING = 20 * 1000
BOUNDS = [(0.0, 5.0), (0.0, 1.0), (-5.0, 5.0), (-5.0, 5.0)] * 6


def tuned_gains() -> np.ndarray:
    """The fixed gain vector of the C++ benchmarks (``tuned_gains.inc``), so every number uses the same one."""
    vals = []
    for line in (HERE / "tuned_gains.inc").read_text().splitlines():
        line = line.split("//", 1)[0].strip()
        vals += [float(v) for v in line.split(",") if v.strip()]
    g = np.array(vals)
    if g.shape != (24,):
        raise ValueError(f"tuned_gains.inc must hold 24 gains, found {g.size}")
    return g


def build_rollout_peer(tmp: Path) -> Path:
    cxx = os.environ.get("CXX") or shutil.which("g++") or "c++"
    exe = tmp / "fuzzylite_rollout"
    cmd = [cxx, "-O2", "-std=c++17", str(HERE / "fuzzylite_rollout.cpp"), "-o", str(exe)]
    if os.environ.get("FUZZYLITE_INCLUDE"):
        cmd.insert(1, "-I" + os.environ["FUZZYLITE_INCLUDE"])
    if os.environ.get("FUZZYLITE_LIB"):
        cmd.append("-L" + os.environ["FUZZYLITE_LIB"])
    cmd += ["-lfuzzylite", "-lbenchmark", "-lpthread"]  # the timing loop is Google Benchmark (libbenchmark-dev)
    r = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if r.returncode != 0:
        raise RuntimeError(f"compiling fuzzylite_rollout.cpp failed: {r.stderr.strip()[:500]}")
    return exe


def run_fuzzylite(gains: np.ndarray, rollouts: int) -> dict[str, Any]:
    import fpid_core

    ref = fpid_core.trajectories.infinity()
    with tempfile.TemporaryDirectory(prefix="fpid-tuning-") as d:
        tmp = Path(d)
        exe = build_rollout_peer(tmp)
        (tmp / "flc.fll").write_text(compare_peers.to_fll(compare_peers.describe(fpid_core.paper_flc()), 100))
        np.savetxt(tmp / "ref.txt", ref.as_array(), fmt="%.17g")
        start = " ".join(repr(float(v)) for v in ref.initial_pose)
        (tmp / "gains.txt").write_text(start + "\n" + " ".join(repr(float(v)) for v in gains) + "\n")
        r = subprocess.run(
            [str(exe), str(tmp / "flc.fll"), str(tmp / "ref.txt"), str(tmp / "gains.txt"), str(rollouts)],
            capture_output=True,
            text=True,
            check=False,
        )
        if r.returncode != 0:
            raise RuntimeError(f"fuzzylite_rollout failed: {r.stderr.strip()[:500]}")
        return json.loads(r.stdout)


def time_fpid_rollouts(gains: np.ndarray, threads: int, runs: int, cpu: bool = False) -> list[float]:
    """Seconds per rollout (wall, or CPU time of the process with ``cpu``), one value per run of 20 rows."""
    import fpid_core

    cost = fpid_core.PopulationCost(fpid_core.trajectories.infinity(), threads=threads)
    G = np.tile(gains, (20, 1))
    cost(G)  # warm-up
    out = []
    clock = time.process_time if cpu else time.perf_counter
    for _ in range(runs):
        t0 = clock()
        cost(G)
        out.append((clock() - t0) / 20)
    return out


def paper_tuning(seed: int) -> dict[str, Any]:
    import fpid_core

    cost = fpid_core.PopulationCost(fpid_core.trajectories.infinity())
    load = os.getloadavg()
    c0, t0 = time.process_time(), time.perf_counter()
    r = fpid_core.optimize.firefly(cost, BOUNDS, n=20, generations=1000, seed=seed)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    # CPU time of all threads of the process: on a loaded machine wall time says how much CPU was left to the
    # run, CPU time / threads what the run takes on idle cores.
    return {
        "wall_s": wall,
        "cpu_s": cpu,
        "fun": float(r.fun),
        "nfev": int(r.nfev),
        "x": [float(v) for v in r.x],
        "seed": seed,
        "threads": os.cpu_count(),
        "load_average_before": load,
        "load_average_after": os.getloadavg(),
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rollouts", type=int, default=20, help="measured fuzzylite rollouts (default 20)")
    ap.add_argument("--fpid-runs", type=int, default=15, help="runs of 20 fpid rollouts per thread count")
    ap.add_argument("--seed", type=int, default=0, help="seed of the paper-scale firefly run")
    ap.add_argument("--skip-tuning", action="store_true", help="leave out the paper-scale fpid run")
    ap.add_argument("--out", default=str(HERE / "raw"))
    a = ap.parse_args(argv)
    import fpid_core

    gains = tuned_gains()
    ref = fpid_core.trajectories.infinity()
    out: dict[str, Any] = {"load_average_start": os.getloadavg(), "gains": gains.tolist(), "notes": []}
    cost_lin = float(fpid_core.PopulationCost(ref)(gains[None, :])[0])
    mid = fpid_core.FuzzyPID(gains, samples=100, sampling="midpoint")
    cost_mid = float(fpid_core.PopulationCost(ref, controller=mid)(gains[None, :])[0])
    out["fpid_cost"] = {"linspace101": cost_lin, "midpoint100": cost_mid}
    # How sensitive the closed loop is: fpid's own cost after relative gain perturbations of 1e-6, the size of
    # fuzzylite's per-inference differences (compare_peers.py). The answer check below is judged against it.
    rng = np.random.default_rng(0)
    G = gains * (1.0 + 1e-6 * rng.standard_normal((16, 24)))
    pert = fpid_core.PopulationCost(ref, controller=mid)(G)
    out["fpid_cost"]["midpoint100_gains_perturbed_1e-6_max_rel_change"] = float(
        np.max(np.abs(pert - cost_mid)) / cost_mid
    )

    fpid_t = {t: time_fpid_rollouts(gains, t, a.fpid_runs) for t in (1, 2)}
    try:
        fl = run_fuzzylite(gains, a.rollouts)
    except (RuntimeError, OSError) as e:
        fl = None
        out["notes"].append(f"fuzzylite C++: skipped ({e})")
        print(out["notes"][-1], file=sys.stderr)
    fpid_t[1] += time_fpid_rollouts(gains, 1, a.fpid_runs)  # again after fuzzylite: both see the same load
    out["fpid_rollout_s"] = {str(t): v for t, v in fpid_t.items()}
    out["fpid_rollout_cpu_s_1thread"] = time_fpid_rollouts(gains, 1, a.fpid_runs, cpu=True)
    med1 = statistics.median(fpid_t[1])
    print(
        f"fpid rollout: {med1 * 1e3:.3g} ms (1 thread), {statistics.median(fpid_t[2]) * 1e3:.3g} ms/rollout "
        f"(2 threads, 20-row population)"
    )
    if fl is not None:
        fl_med = statistics.median(fl["rollout_s"])
        fl["median_s"] = fl_med
        fl["cost_rel_diff_vs_fpid_midpoint100"] = abs(fl["cost"] - cost_mid) / cost_mid
        fl["per_inference_s"] = fl_med / fl["inferences"]
        fl["extrapolated_tuning_s_1thread"] = fl_med * ROLLOUTS_PER_TUNING
        fl["extrapolated_tuning_s_2threads_ideal"] = fl_med * ROLLOUTS_PER_TUNING / 2
        fl["cpu_median_s"] = statistics.median(fl["rollout_cpu_s"])
        fl["extrapolated_tuning_cpu_s"] = fl["cpu_median_s"] * ROLLOUTS_PER_TUNING
        fl["measured_rollouts"] = len(fl["rollout_s"])
        out["fuzzylite"] = fl
        print(
            f"fuzzylite rollout: {fl_med * 1e3:.3g} ms ({fl['inferences']} inferences, "
            f"{fl['per_inference_s'] * 1e6:.3g} us each); cost {fl['cost']:.6g} vs fpid midpoint100 "
            f"{cost_mid:.6g}; 20,000 rollouts extrapolated: {fl_med * ROLLOUTS_PER_TUNING / 60:.3g} min "
            f"on 1 thread"
        )
    if not a.skip_tuning:
        out["fpid_tuning"] = paper_tuning(a.seed)
        print(
            f"fpid paper-scale tuning: {out['fpid_tuning']['wall_s']:.3g} s wall, "
            f"{out['fpid_tuning']['cpu_s']:.3g} s CPU, best cost "
            f"{out['fpid_tuning']['fun']:.4g}, nfev {out['fpid_tuning']['nfev']}"
        )
    out["load_average_end"] = os.getloadavg()
    out["versions"] = {"fpid": _md.version("fpid"), "fuzzylite": fl["version"] if fl else None}
    Path(a.out).mkdir(parents=True, exist_ok=True)
    (Path(a.out) / "tuning.json").write_text(json.dumps(out, indent=1))
    print(f"wrote {Path(a.out) / 'tuning.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
