"""Concurrent calls from several Python threads on SHARED objects give the sequential answers, and never deadlock.

The C++ calls release the GIL, so these threads really overlap inside the engine, the rollout and the population
cost (each of which may start its own worker threads). Every wait has a timeout: a deadlock fails the test
instead of hanging the suite.
"""

from __future__ import annotations

import threading
from concurrent.futures import ThreadPoolExecutor

import numpy as np

import fpid_core
from fpid_core.trajectories import ROBUST_START, infinity, star

WORKERS = 6
TIMEOUT = 120.0  # seconds for a whole group of calls


def run_concurrently(calls: list, workers: int = WORKERS) -> list:
    """Run the zero-argument callables together (all released by one event); results in call order."""
    go = threading.Event()

    def start(call):
        assert go.wait(TIMEOUT)
        return call()

    with ThreadPoolExecutor(max_workers=workers) as pool:
        futures = [pool.submit(start, c) for c in calls]
        go.set()
        return [f.result(timeout=TIMEOUT) for f in futures]


def test_shared_fis_evaluate_from_many_threads() -> None:
    fis = fpid_core.paper_flc(clamp_inputs=False)
    rng = np.random.default_rng(3)
    batches = [rng.uniform(-1.2, 1.2, size=(500, 2)) for _ in range(12)]
    rows = rng.uniform(-1, 1, size=(40, 2))
    expected_batches = [fis.evaluate(b, threads=1) for b in batches]
    expected_rows = [fis.evaluate(r) for r in rows]
    # Batches with inner threads, single rows, and first use of a new sampling (engine cache fill) all at once.
    calls = [lambda b=b, k=k: fis.evaluate(b, threads=1 + k % 3) for k, b in enumerate(batches)]
    calls += [lambda r=r: fis.evaluate(r) for r in rows]
    calls += [lambda: fis.evaluate(batches[0], samples=201, sampling="midpoint", threads=2) for _ in range(4)]
    got = run_concurrently(calls)
    for e, g in zip(expected_batches, got[: len(batches)]):
        np.testing.assert_array_equal(g, e)
    assert got[len(batches) : len(batches) + len(rows)] == expected_rows
    midpoint = fis.evaluate(batches[0], samples=201, sampling="midpoint", threads=1)
    for g in got[len(batches) + len(rows) :]:
        np.testing.assert_array_equal(g, midpoint)


def _gains(seed: int) -> np.ndarray:
    g = np.random.default_rng(seed).uniform(-2, 2, size=24)
    g[0::4] = np.abs(g[0::4])
    return g


def test_shared_controller_and_reference_in_simulate() -> None:
    """One controller and one reference shared by all threads: each rollout works on a private copy."""
    ref = infinity(duration=8.0)
    controllers = [fpid_core.FuzzyPID(_gains(s)) for s in range(3)] + [fpid_core.Kanayama(), fpid_core.PID(np.ones(18))]
    poses = [None, ROBUST_START["infinity"]]
    jobs = [(c, p, d) for c in controllers for p in poses for d in (None, "wheel_sine")]
    expected = [fpid_core.simulate(ref, c, initial_pose=p, disturbance=d) for c, p, d in jobs]
    got = run_concurrently(
        [lambda j=j: fpid_core.simulate(ref, j[0], initial_pose=j[1], disturbance=j[2]) for j in jobs * 2]
    )
    for e, g in zip(expected * 2, got):
        np.testing.assert_array_equal(g.pose, e.pose)
        np.testing.assert_array_equal(g.commanded, e.commanded)
        assert g.metrics == e.metrics and g.diverged == e.diverged
    # The shared controller's own state is untouched by the rollouts.
    c = controllers[0]
    fresh = fpid_core.FuzzyPID(_gains(0))
    assert c.step((0.1, 0.2, 0.0), (0.0, 0.0, 0.0)) == fresh.step((0.1, 0.2, 0.0), (0.0, 0.0, 0.0))


def test_shared_population_cost_and_evaluate_population() -> None:
    ref = star(duration=6.0)
    cost = fpid_core.PopulationCost(
        [fpid_core.Scenario(ref), fpid_core.Scenario(ref.with_initial_pose(ROBUST_START["star"]), disturbance="wheel_sine")],
        threads=2,
    )
    populations = [np.stack([_gains(10 * k + i) for i in range(5)]) for k in range(6)]
    expected = [cost(p, threads=1) for p in populations]
    calls = [lambda p=p, k=k: cost(p, threads=1 + k % 2) for k, p in enumerate(populations)]
    calls += [lambda p=p: fpid_core.evaluate_population(ref, p, threads=2) for p in populations]
    got = run_concurrently(calls)
    for e, g in zip(expected, got[: len(populations)]):
        np.testing.assert_array_equal(g, e)
    for p, g in zip(populations, got[len(populations) :]):
        np.testing.assert_array_equal(g, fpid_core.evaluate_population(ref, p, threads=1))


def test_optimizers_on_a_shared_cost_run_in_parallel() -> None:
    """Two optimizer runs on the same PopulationCost from two threads: each equals its sequential run."""
    from fpid_core.optimize import firefly, pso

    cost = fpid_core.PopulationCost(infinity(duration=4.0), threads=1)
    bounds = [(0.0, 5.0), (0.0, 1.0), (-5.0, 5.0), (-5.0, 5.0)] * 6
    runs = [
        lambda: firefly(cost, bounds, n=5, generations=3, seed=1),
        lambda: pso(cost, bounds, n=5, generations=3, seed=1),
    ]
    expected = [r() for r in runs]
    got = run_concurrently(runs * 2)
    for e, g in zip(expected * 2, got):
        np.testing.assert_array_equal(g.x, e.x)
        np.testing.assert_array_equal(g.history, e.history)
        assert g.fun == e.fun and g.nfev == e.nfev


def test_python_callback_objectives_from_two_threads_do_not_deadlock() -> None:
    """A Python objective takes the GIL back inside the C++ optimizer loop; two such runs at once must finish."""
    from fpid_core.optimize import firefly

    def sphere(x):
        return float(np.sum(x * x))

    runs = [lambda s=s: firefly(sphere, [(-1.0, 1.0)] * 3, n=6, generations=20, seed=s) for s in range(4)]
    expected = [r() for r in runs]
    got = run_concurrently(runs, workers=4)
    for e, g in zip(expected, got):
        np.testing.assert_array_equal(g.x, e.x)
