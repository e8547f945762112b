"""Same inputs and seed -> bit-identical results, for any thread count, on repeated runs and in a fresh interpreter.

Covered: FIS batch evaluation, evaluate_population (a PopulationCost), and firefly / pso driven by the builtin
PopulationCost (the native C++ objective). Results are compared as raw bytes (``tobytes``), so even a -0.0 vs 0.0
or a last-ulp difference fails.
"""

from __future__ import annotations

import hashlib
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import fpid_core
from fpid_core.optimize import firefly, pso
from fpid_core.trajectories import ROBUST_START, infinity

THREADS = (1, 2, 4)


def digest(*arrays: np.ndarray) -> str:
    h = hashlib.sha256()
    for a in arrays:
        a = np.ascontiguousarray(a)
        h.update(str(a.dtype).encode() + str(a.shape).encode() + a.tobytes())
    return h.hexdigest()


# -- the computations under test (also run by a fresh interpreter, which imports this module) --------------------


def batch_inputs() -> np.ndarray:
    rng = np.random.default_rng(7)
    return rng.uniform(-1.3, 1.3, size=(3001, 2))  # a little outside [-1, 1] too


def gain_matrix() -> np.ndarray:
    rng = np.random.default_rng(11)
    g = rng.uniform(-3, 3, size=(13, 24))
    g[:, 0::4] = np.abs(g[:, 0::4])  # Ke >= 0
    g[5] *= 1e8  # a candidate that diverges (wheel speeds ~1e8 m/s)
    return g


def cost(threads: int | None) -> fpid_core.PopulationCost:
    ref = infinity(duration=6.0)
    robust = fpid_core.Scenario(ref.with_initial_pose(ROBUST_START["infinity"]), disturbance="wheel_sine")
    return fpid_core.PopulationCost([fpid_core.Scenario(ref), robust], divergence_cost=1e6, threads=threads)


BOUNDS = [(0.0, 5.0), (0.0, 1.0), (-5.0, 5.0), (-5.0, 5.0)] * 6


def run_firefly(threads: int | None, seed: int = 2026):
    return firefly(cost(threads), BOUNDS, n=6, generations=3, seed=seed)


def run_pso(threads: int | None, seed: int = 2026):
    return pso(cost(threads), BOUNDS, n=6, generations=3, seed=seed)


def result_digest(res) -> str:
    return digest(res.x, np.array([res.fun, res.nfev, res.nit]), res.history, res.population, res.population_costs)


def test_fis_batch_evaluation_is_bit_identical_across_threads() -> None:
    X = batch_inputs()
    flc = fpid_core.paper_flc()
    tipper = fpid_core.read_fis(Path(__file__).resolve().parent / "data" / "all_mfs.fis")
    Xt = np.column_stack([5 + 5 * X[:, 0], X[:, 1]])
    for fis, x in ((flc, X), (tipper, Xt)):
        for sampling in ("linspace", "midpoint"):
            runs = [fis.evaluate(x, sampling=sampling, threads=t) for t in THREADS for _ in range(2)]
            assert len({digest(r) for r in runs}) == 1
            # and equal to row-by-row single evaluation
            rows = np.array([fis.evaluate(r, sampling=sampling) for r in x[:200]])
            np.testing.assert_array_equal(rows.reshape(runs[0][:200].shape), runs[0][:200])


def test_evaluate_population_is_bit_identical_across_threads() -> None:
    g = gain_matrix()
    ref = infinity(duration=6.0)
    runs = [fpid_core.evaluate_population(ref, g, threads=t) for t in THREADS for _ in range(2)]
    assert len({digest(r) for r in runs}) == 1
    assert np.isinf(runs[0][5]) and np.isfinite(runs[0]).sum() >= 10  # the diverging row stays diverged
    c = cost(None)
    multi = [c(g, threads=t) for t in THREADS]
    assert len({digest(r) for r in multi}) == 1


@pytest.mark.parametrize("run", ["run_firefly", "run_pso"])
def test_optimizers_with_population_cost_are_bit_identical(run: str) -> None:
    fn = globals()[run]
    results = [fn(t) for t in THREADS] + [fn(2)]
    assert len({result_digest(r) for r in results}) == 1
    assert results[0].nfev == 18 and results[0].seed == 2026
    # A different seed gives a different run (the comparison above is not vacuous).
    other = fn(1, seed=2027)
    assert result_digest(other) != result_digest(results[0])


def digests(threads: int) -> dict[str, str]:
    """The digests of every computation above, run with ``threads``."""
    return {
        "batch": digest(fpid_core.paper_flc().evaluate(batch_inputs(), threads=threads)),
        "population": digest(fpid_core.evaluate_population(infinity(duration=6.0), gain_matrix(), threads=threads)),
        "firefly": result_digest(run_firefly(threads)),
        "pso": result_digest(run_pso(threads)),
    }


CHILD = """
import json, sys
sys.path.insert(0, sys.argv[1])
import test_determinism
print(json.dumps(test_determinism.digests(int(sys.argv[2]))))
"""


def test_fresh_interpreter_gives_the_same_bits() -> None:
    here = str(Path(__file__).resolve().parent)
    proc = subprocess.run([sys.executable, "-c", CHILD, here, "2"], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout) == digests(1)
