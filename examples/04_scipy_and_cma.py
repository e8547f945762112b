"""Example 4: the closed-loop cost in other optimizers - SciPy's differential evolution and, if installed, CMA-ES
==============================================================================================================

A :class:`fpid_core.PopulationCost` is a plain callable ``cost(G) -> costs`` for a gain matrix ``G`` of shape
``(n, n_gains)``: one C++ rollout per row and scenario, rows spread over threads, the GIL released. Any
optimizer that evaluates a whole population at once can use it:

- ``scipy.optimize.differential_evolution(..., vectorized=True)`` passes its population as ``(n_gains, S)``,
  the transpose of the cost's layout: hand it ``lambda X: cost(X.T)``;
- ``cma`` (pycma) asks for a list of points: ``cost(np.array(es.ask()))``.

Both average or compare costs numerically, so ``divergence_cost`` is set to a large finite number instead of
the default ``+inf``. All three runs below get the same evaluation budget; the firefly is :func:`fpid_core.tune`.

Run: ``python examples/04_scipy_and_cma.py`` (``--budget 2000`` evaluations each, on the infinity path).
"""

import argparse
import time

import numpy as np
from scipy.optimize import differential_evolution

import fpid_core
from fpid_core.trajectories import infinity
from fpid_core.tuning import default_bounds

parser = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
parser.add_argument("--budget", type=int, default=2000, help="closed-loop evaluations per optimizer")
parser.add_argument("--seed", type=int, default=1)
args = parser.parse_args()

ref = infinity(dt=0.1)
bounds = default_bounds("fuzzy_pid")  # Ke [0, 5], Kd [0, 1], alpha and beta [-5, 5], per block
cost = fpid_core.PopulationCost(ref, divergence_cost=1e3)
popsize = 20
rows = []

# -- SciPy differential evolution ------------------------------------------------------------------------------------
evaluations = 0


def de_cost(X):
    """DE's vectorized layout is (n_gains, S); a single point (polishing) comes as (n_gains,)."""
    global evaluations
    G = np.asarray(X, dtype=float).reshape(len(bounds), -1).T
    evaluations += G.shape[0]
    return cost(G)


t0 = time.perf_counter()
# SciPy's population is popsize * n_gains; its budget is (maxiter + 1) * that.
de_pop = popsize * len(bounds)
de = differential_evolution(
    de_cost,
    bounds,
    vectorized=True,
    updating="deferred",
    popsize=popsize,
    polish=False,
    maxiter=max(0, args.budget // de_pop - 1),
    tol=0,
    seed=args.seed,
)
rows.append(("scipy differential_evolution", de.fun, evaluations, time.perf_counter() - t0))

# -- CMA-ES (pycma), on the box scaled to [0, 1]^24 ------------------------------------------------------------------
try:
    import cma
except ImportError:
    print("cma not installed (pip install cma): skipping CMA-ES")
else:
    lo, width = bounds[:, 0], bounds[:, 1] - bounds[:, 0]
    # pycma reads seed 0 as "from the clock": use any other value to repeat a run.
    es = cma.CMAEvolutionStrategy(
        np.full(len(bounds), 0.5),
        0.3,
        {"bounds": [0, 1], "popsize": popsize, "maxfevals": args.budget, "seed": args.seed + 1, "verbose": -9},
    )
    t0 = time.perf_counter()
    evaluations = 0
    while not es.stop():
        Z = np.array(es.ask())
        evaluations += len(Z)
        es.tell(list(Z), cost(lo + width * Z).tolist())
    rows.append(("cma CMA-ES", es.result.fbest, evaluations, time.perf_counter() - t0))

# -- the package's firefly, same budget ------------------------------------------------------------------------------
res = fpid_core.tune(
    ref, recipe="literal", n=popsize, generations=max(1, args.budget // popsize), seed=args.seed, progress=False,
    divergence_cost=1e3,
)
rows.append(("fpid firefly (paper settings)", res.fun, res.nfev, res.elapsed))
res = fpid_core.tune(
    ref,
    recipe="literal",
    n=popsize,
    generations=max(1, args.budget // popsize),
    seed=args.seed,
    progress=False,
    divergence_cost=1e3,
    normalized_distance=True,
)
rows.append(("fpid firefly (normalized distance)", res.fun, res.nfev, res.elapsed))

print(f"{'optimizer':36s} {'best cost':>12s} {'evaluations':>12s} {'time [s]':>9s}")
for name, fun, nfev, seconds in rows:
    print(f"{name:36s} {fun:12.4g} {nfev:12d} {seconds:9.1f}")
print("cost = MSE_x + MSE_y + MSE_theta on the paper window (k = 1..N), infinity path, dt = 0.1 s")
