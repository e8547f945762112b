#!/usr/bin/env python3
"""fpid's firefly and PSO against NiaPy's FireflyAlgorithm and pyswarms' GlobalBestPSO, same budget, same run.

Two measurements:

* quality and wall time: sphere, Rosenbrock, Rastrigin, Ackley in 24-D (bounds [-5, 5], Ackley [-32, 32]),
  20,000 evaluations, 10 seeds; final best cost (median, IQR) and wall time per run (median). Firefly settings
  as docs/conventions.md, firefly: n = 20, alpha0 = 0.25, betamin = 0.2, gamma = 1. fpid is run twice: on its builtin
  C++ test function (``fun="sphere"``, no Python in the loop) and on the same vectorised numpy function the
  peers get, so the wall-time columns compare like with like.
* optimizer overhead per evaluation: wall time of a whole run on a trivial objective divided by the number of
  evaluations, on the sphere (numpy ``einsum`` on the batch where the optimizer takes a batch, one row at a
  time for NiaPy, which calls its objective once per point; fpid's builtin C++ sphere as well).

Peers are optional; a missing one is skipped with a note. Writes ``optimizers.json`` into ``--out``.
"""

from __future__ import annotations

import argparse
import importlib.metadata as _md
import json
import logging
import os
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

HERE = Path(__file__).resolve().parent
D = 24
BUDGET = 20_000
N = 20
FA = {"alpha": 0.25, "beta_min": 0.2, "gamma": 1.0}
FUNCTIONS = ("sphere", "rosenbrock", "rastrigin", "ackley")
BOUND = {"sphere": 5.0, "rosenbrock": 5.0, "rastrigin": 5.0, "ackley": 32.0}


# The same definitions as cpp/include/fpid/testfunctions.hpp, on a batch X of shape (m, d).
def sphere(X: np.ndarray) -> np.ndarray:
    return np.sum(X * X, axis=1)


def rosenbrock(X: np.ndarray) -> np.ndarray:
    return np.sum(100.0 * (X[:, 1:] - X[:, :-1] ** 2) ** 2 + (1.0 - X[:, :-1]) ** 2, axis=1)


def rastrigin(X: np.ndarray) -> np.ndarray:
    return 10.0 * X.shape[1] + np.sum(X * X - 10.0 * np.cos(2 * np.pi * X), axis=1)


def ackley(X: np.ndarray) -> np.ndarray:
    return (
        -20.0 * np.exp(-0.2 * np.sqrt(np.mean(X * X, axis=1)))
        - np.exp(np.mean(np.cos(2 * np.pi * X), axis=1))
        + 20.0
        + np.e
    )


NUMPY = {"sphere": sphere, "rosenbrock": rosenbrock, "rastrigin": rastrigin, "ackley": ackley}


def _version(dist: str) -> str | None:
    try:
        return _md.version(dist)
    except _md.PackageNotFoundError:
        return None


# -- runners: each returns (best cost, evaluations, wall seconds) -------------------------------------------
def run_fpid(method: str, fun: Any, lo: float, hi: float, seed: int, vectorized: bool) -> tuple[float, int, float]:
    from fpid_core import optimize

    bounds = [(lo, hi)] * D
    t0 = time.perf_counter()
    if method == "firefly":
        r = optimize.firefly(fun, bounds, n=N, generations=BUDGET // N, seed=seed, vectorized=vectorized, **FA)
    else:
        r = optimize.pso(fun, bounds, n=N, generations=BUDGET // N, seed=seed, vectorized=vectorized)
    return float(r.fun), int(r.nfev), time.perf_counter() - t0


def run_niapy(
    fun: Callable[[np.ndarray], np.ndarray], lo: float, hi: float, seed: int, beta0: float = 0.2
) -> tuple[float, int, float]:
    from niapy.algorithms.basic import FireflyAlgorithm
    from niapy.problems import Problem
    from niapy.task import Task

    class Wrapped(Problem):
        def __init__(self) -> None:
            super().__init__(dimension=D, lower=lo, upper=hi)
            self.calls = 0

        def _evaluate(self, x: np.ndarray) -> float:
            self.calls += 1
            return float(fun(x[None, :])[0])

    problem = Wrapped()
    task = Task(problem=problem, max_evals=BUDGET)
    # NiaPy has no betamin: its attraction is beta0 exp(-gamma r^2). Its own example maps the classic
    # betamin = 0.2 to beta0 = 0.2. (beta0 = 1 gave bit-identical results in a trial: with gamma = 1 on raw
    # distances exp(-r^2) underflows to 0 once r > 27, so no firefly is attracted and only the random walk acts.)
    algo = FireflyAlgorithm(population_size=N, alpha=FA["alpha"], beta0=beta0, gamma=FA["gamma"], seed=seed)
    t0 = time.perf_counter()
    _, best = algo.run(task)
    return float(best), problem.calls, time.perf_counter() - t0


PYSWARMS_OPTIONS = {"c1": 1.49618, "c2": 1.49618, "w": 0.7298}  # Clerc-Kennedy constriction, as fpid's pso


def run_pyswarms(fun: Callable[[np.ndarray], np.ndarray], lo: float, hi: float, seed: int) -> tuple[float, int, float]:
    import pyswarms as ps

    calls = [0]

    def counted(X: np.ndarray) -> np.ndarray:
        calls[0] += X.shape[0]
        return fun(X)

    np.random.seed(seed)  # pyswarms has no seed argument: it draws from numpy's global state
    opt = ps.single.GlobalBestPSO(
        n_particles=N, dimensions=D, options=PYSWARMS_OPTIONS, bounds=(np.full(D, lo), np.full(D, hi))
    )
    t0 = time.perf_counter()
    best, _ = opt.optimize(counted, iters=BUDGET // N, verbose=False)
    return float(best), calls[0], time.perf_counter() - t0


def optimizers(available: dict[str, bool]) -> list[tuple[str, Callable[[str, int], tuple[float, int, float]]]]:
    out: list[tuple[str, Callable[[str, int], tuple[float, int, float]]]] = [
        ("fpid firefly (C++ objective)", lambda f, s: run_fpid("firefly", f, -BOUND[f], BOUND[f], s, False)),
        ("fpid firefly (numpy objective)", lambda f, s: run_fpid("firefly", NUMPY[f], -BOUND[f], BOUND[f], s, True)),
        ("fpid pso (C++ objective)", lambda f, s: run_fpid("pso", f, -BOUND[f], BOUND[f], s, False)),
        ("fpid pso (numpy objective)", lambda f, s: run_fpid("pso", NUMPY[f], -BOUND[f], BOUND[f], s, True)),
    ]
    if available["niapy"]:
        out.append(("NiaPy FireflyAlgorithm (beta0 0.2)", lambda f, s: run_niapy(NUMPY[f], -BOUND[f], BOUND[f], s)))
    if available["pyswarms"]:
        out.append(("pyswarms GlobalBestPSO", lambda f, s: run_pyswarms(NUMPY[f], -BOUND[f], BOUND[f], s)))
    return out


def quality(available: dict[str, bool], seeds: int) -> list[dict[str, Any]]:
    rows = []
    for name, run in optimizers(available):
        for f in FUNCTIONS:
            best, nfev, wall = [], [], []
            for s in range(seeds):
                b, n, w = run(f, s)
                best.append(b)
                nfev.append(n)
                wall.append(w)
            q1, med, q3 = (float(v) for v in np.percentile(best, [25, 50, 75]))
            rows.append(
                {
                    "optimizer": name,
                    "function": f,
                    "best": best,
                    "nfev": nfev,
                    "wall_s": wall,
                    "median": med,
                    "q1": q1,
                    "q3": q3,
                    "wall_median_s": statistics.median(wall),
                }
            )
            print(
                f"{name:32s} {f:10s} median {med:.3g}  IQR [{q1:.3g}, {q3:.3g}]  "
                f"nfev {nfev[0]}  wall {statistics.median(wall):.3g} s",
                flush=True,
            )
    return rows


def trivial_batch(X: np.ndarray) -> np.ndarray:
    # The sphere: as cheap as a numpy call gets, yet it keeps the costs distinct. A constant or X[:, 0] would
    # let the firefly collapse onto ties (which do not attract) and skip its moves, understating its overhead.
    return np.einsum("ij,ij->i", X, X)


def overhead(available: dict[str, bool], runs: int) -> list[dict[str, Any]]:
    """Seconds per evaluation of whole runs on a trivial objective (the optimizer's own cost)."""
    cases: list[tuple[str, Callable[[int], tuple[float, int, float]]]] = [
        ("fpid firefly (C++ sphere)", lambda s: run_fpid("firefly", "sphere", -5, 5, s, False)),
        ("fpid firefly (numpy sphere)", lambda s: run_fpid("firefly", trivial_batch, -5, 5, s, True)),
        ("fpid pso (C++ sphere)", lambda s: run_fpid("pso", "sphere", -5, 5, s, False)),
        ("fpid pso (numpy sphere)", lambda s: run_fpid("pso", trivial_batch, -5, 5, s, True)),
    ]
    if available["niapy"]:
        cases.append(("NiaPy FireflyAlgorithm (numpy sphere, per point)", lambda s: run_niapy(trivial_batch, -5, 5, s)))
    if available["pyswarms"]:
        cases.append(("pyswarms GlobalBestPSO (numpy sphere)", lambda s: run_pyswarms(trivial_batch, -5, 5, s)))
    rows = []
    for name, run in cases:
        per_eval = []
        for s in range(runs):
            _, n, w = run(s)
            per_eval.append(w / n)
        rows.append(
            {
                "optimizer": name,
                "per_eval_s": per_eval,
                "median_s": statistics.median(per_eval),
                "min_s": min(per_eval),
                "runs": runs,
                "evals_per_run": BUDGET,
            }
        )
        print(f"overhead {name:44s} {statistics.median(per_eval) * 1e6:.3g} us/eval", flush=True)
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--overhead-runs", type=int, default=5)
    ap.add_argument("--skip", default="", help="comma list of peers to leave out: niapy,pyswarms")
    ap.add_argument("--out", default=str(HERE / "raw"), help="folder for optimizers.json")
    ap.add_argument(
        "--overhead-only",
        action="store_true",
        help="only the overhead runs, written to optimizers_end.json (the end-of-session re-run)",
    )
    a = ap.parse_args(argv)
    logging.getLogger("pyswarms").setLevel(logging.WARNING)
    skip = {s.strip() for s in a.skip.split(",") if s.strip()}
    notes = []
    available = {}
    for peer, dist in (("niapy", "niapy"), ("pyswarms", "pyswarms")):
        ok = peer not in skip and _version(dist) is not None
        available[peer] = ok
        if not ok:
            notes.append(f"{peer}: skipped ({'--skip' if peer in skip else 'not installed'})")
            print(notes[-1], file=sys.stderr)
    load_start = os.getloadavg()
    t0 = time.perf_counter()
    rows = [] if a.overhead_only else quality(available, a.seeds)
    load_mid = os.getloadavg()
    ovh = overhead(available, a.overhead_runs)
    out = {
        "settings": {
            "d": D,
            "budget": BUDGET,
            "n": N,
            "firefly": FA,
            "bounds": BOUND,
            "seeds": a.seeds,
            "pyswarms_options": PYSWARMS_OPTIONS,
            "niapy_mapping": "FireflyAlgorithm(population_size=20, alpha=0.25, beta0=0.2, gamma=1)",
        },
        "versions": {k: _version(k) for k in ("fpid", "niapy", "pyswarms", "numpy")},
        "load_average": {"start": load_start, "after_quality": load_mid, "end": os.getloadavg()},
        "elapsed_s": time.perf_counter() - t0,
        "quality": rows,
        "overhead": ovh,
        "notes": notes,
    }
    Path(a.out).mkdir(parents=True, exist_ok=True)
    name = "optimizers_end.json" if a.overhead_only else "optimizers.json"
    (Path(a.out) / name).write_text(json.dumps(out, indent=1))
    print(f"wrote {Path(a.out) / name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
