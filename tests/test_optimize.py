"""fpid_core.optimize: the firefly algorithm against a numpy transcription of Yang's fa_ndim.m, budgets,
seeding, validation, NaN handling, callbacks and Ctrl-C."""

from __future__ import annotations

import _thread
import math
import random
import threading

import numpy as np
import pytest

from fpid_core import _core, optimize
from fpid_core.optimize import OptimizeResult, benchmark_function, firefly, pso


def interrupted(run, delay=0.3, attempts=3):
    """``run()`` with Ctrl-C (``interrupt_main``, what a real SIGINT does) ``delay`` seconds after it starts.

    On a loaded machine the timer can fire while the call is still in its Python prelude, before the core runs:
    the KeyboardInterrupt then leaves from Python, which says nothing about the core's handling. Such an attempt
    is repeated; one that never reaches the core fails the test. (A run that ends before its timer fails the
    test's own assertions; the timer is cancelled, so its interrupt cannot land in the next test.)
    """
    for _ in range(attempts):
        timer = threading.Timer(delay, _thread.interrupt_main)
        timer.start()
        try:
            return run()
        except KeyboardInterrupt:
            continue
        finally:
            timer.cancel()
    pytest.fail(f"Ctrl-C never reached the run in {attempts} attempts")


def shifted_rastrigin(x):
    z = np.asarray(x) - 0.3
    return float(10 * z.size + np.sum(z * z - 10 * np.cos(2 * np.pi * z)))


def fa_ndim_reference(f, lo, hi, n, generations, alpha, betamin, gamma, seed, normalized=False):
    """Yang's fa_ndim.m / ffa_move transcribed loop for loop (MATLAB's j = 1..n, its if-test, its clipping),
    fed with the optimizer's own uniform stream, in the documented draw order."""
    d = lo.size
    stream = iter(_core._uniform_stream(seed, 200_000))

    def rand(k):
        return np.array([next(stream) for _ in range(k)])

    scale = np.abs(hi - lo)
    ns = np.array([lo + (hi - lo) * rand(d) for _ in range(n)])
    best, history = math.inf, []
    for k in range(generations):
        alpha = alpha * (1e-4 / 0.9) ** (1 / generations)
        zn = np.array([f(ns[i]) for i in range(n)])
        index = np.argsort(zn, kind="stable")  # MATLAB's sort is stable
        lightn, ns = zn[index], ns[index]
        best = min(best, lightn[0])
        history.append(best)
        if k == generations - 1:
            break  # the final move of fa_ndim.m is never evaluated
        nso, lighto = ns.copy(), lightn.copy()
        for i in range(n):
            for j in range(n):
                diff = (ns[i] - ns[j]) / scale if normalized else ns[i] - ns[j]
                r = math.sqrt(float(np.sum(diff**2)))
                if lightn[i] > lighto[j]:
                    beta0 = 1.0
                    beta = (beta0 - betamin) * math.exp(-gamma * r**2) + betamin
                    ns[i] = ns[i] * (1 - beta) + nso[j] * beta + alpha * (rand(d) - 0.5) * scale
        ns = np.clip(ns, lo, hi)
    return ns, lightn, np.array(history)


@pytest.mark.parametrize("normalized", [False, True])
def test_firefly_replays_fa_ndim_draw_for_draw(normalized):
    lo, hi = np.array([-2.0, -1.0, 0.0]), np.array([2.0, 3.0, 0.5])
    seed = 12345
    ref_x, ref_f, ref_history = fa_ndim_reference(
        shifted_rastrigin, lo, hi, n=5, generations=6, alpha=0.5, betamin=0.2, gamma=1.0, seed=seed,
        normalized=normalized,
    )
    res = firefly(shifted_rastrigin, np.column_stack([lo, hi]), n=5, generations=6, seed=seed,
                  normalized_distance=normalized)
    np.testing.assert_allclose(res.population, ref_x, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(res.population_costs, ref_f, rtol=1e-12)
    np.testing.assert_allclose(res.history, ref_history, rtol=1e-12)
    assert res.fun == pytest.approx(ref_history[-1], rel=1e-12)
    assert res.nfev == 30 and res.nit == 6


def test_normalized_distance_changes_the_run_when_widths_differ():
    bounds = [(-100, 100), (0, 0.01)]
    a = firefly(shifted_rastrigin, bounds, n=6, generations=5, seed=4)
    b = firefly(shifted_rastrigin, bounds, n=6, generations=5, seed=4, normalized_distance=True)
    assert not np.array_equal(a.population, b.population)


def test_invariants_best_never_moves_bounds_budget():
    rows = []

    def f(x):
        rows.append(x.copy())
        return shifted_rastrigin(x)

    n, generations = 6, 15
    bounds = np.array([(-1.0, 2.0), (-3.0, 0.5)])
    res = firefly(f, bounds, n=n, generations=generations, seed=7)
    assert res.nfev == len(rows) == n * generations
    X = np.array(rows)
    assert np.all(X >= bounds[:, 0]) and np.all(X <= bounds[:, 1])
    costs = np.array([shifted_rastrigin(x) for x in X])
    for g in range(generations - 1):
        block = slice(g * n, (g + 1) * n)
        best_row = X[block][np.argmin(costs[block])]
        # fa_ndim.m sorts, so the generation's best is the first firefly evaluated next generation, unmoved.
        np.testing.assert_array_equal(X[(g + 1) * n], best_row)
    assert res.fun == costs.min()
    np.testing.assert_array_equal(res.x, X[np.argmin(costs)])
    assert np.all(np.diff(res.history) <= 0)
    assert res.population.shape == (n, 2) and res.population_costs.shape == (n,)
    np.testing.assert_array_equal(res.population_costs, [shifted_rastrigin(x) for x in res.population])
    assert np.all(np.diff(res.population_costs) >= 0)


@pytest.mark.parametrize("optimizer", [firefly, pso])
@pytest.mark.parametrize("budget", [1, 9, 10, 11, 57, 100])
def test_max_evals_is_exact(optimizer, budget):
    calls = []
    res = optimizer(lambda x: calls.append(1) or float(x @ x), [(-1, 1)] * 3, n=10, generations=1000,
                    max_evals=budget, seed=0)
    assert res.nfev == len(calls) == budget
    assert res.nit == math.ceil(budget / 10)
    assert res.message == "maximum number of evaluations reached" and res.success
    assert len(res.history) == res.nit
    assert len(res.population_costs) == min(budget, 10)


@pytest.mark.parametrize("optimizer", [firefly, pso])
def test_generations_end_the_run_before_a_larger_max_evals(optimizer):
    res = optimizer("sphere", [(-1, 1)] * 3, n=10, generations=3, max_evals=1000, seed=0)
    assert res.nfev == 30 and res.nit == 3
    assert res.message == "maximum number of generations reached" and res.success


@pytest.mark.parametrize("optimizer", [firefly, pso])
def test_same_seed_same_result_and_zero_is_a_seed(optimizer):
    kw = dict(n=8, generations=40)
    a = optimizer("ackley", [(-32, 32)] * 5, seed=0, **kw)
    b = optimizer("ackley", [(-32, 32)] * 5, seed=0, **kw)
    c = optimizer("ackley", [(-32, 32)] * 5, seed=1, **kw)
    np.testing.assert_array_equal(a.x, b.x)
    np.testing.assert_array_equal(a.history, b.history)
    np.testing.assert_array_equal(a.population, b.population)
    assert a.seed == 0
    assert not np.array_equal(a.x, c.x)


def test_seed_from_generator_and_from_entropy_are_reported_and_repeatable():
    np_state, py_state = np.random.get_state(), random.getstate()
    a = firefly("sphere", [(-5, 5)] * 4, n=6, generations=20, seed=np.random.default_rng(3))
    b = firefly("sphere", [(-5, 5)] * 4, n=6, generations=20, seed=np.random.default_rng(3))
    np.testing.assert_array_equal(a.x, b.x)
    assert a.seed == int(np.random.default_rng(3).integers(0, 2**64, dtype=np.uint64))
    c = firefly("sphere", [(-5, 5)] * 4, n=6, generations=20)
    d = firefly("sphere", [(-5, 5)] * 4, n=6, generations=20, seed=c.seed)
    np.testing.assert_array_equal(c.x, d.x)
    assert 0 <= c.seed < 2**64
    assert firefly("sphere", [(-5, 5)] * 4, n=6, generations=1, seed=2**64 - 1).nfev == 6
    # Global random state is neither used nor touched.
    assert random.getstate() == py_state
    after = np.random.get_state()
    assert after[0] == np_state[0] and np.array_equal(after[1], np_state[1]) and after[2:] == np_state[2:]


def test_scalar_vectorized_and_builtin_paths_agree_bit_for_bit():
    bounds = [(-5, 5)] * 6
    kw = dict(n=10, generations=50, seed=99)
    builtin = firefly("rosenbrock", bounds, **kw)
    scalar = firefly(lambda x: float(benchmark_function("rosenbrock", x)), bounds, **kw)
    vector = firefly(lambda X: benchmark_function("rosenbrock", X), bounds, vectorized=True, **kw)
    for r in (scalar, vector):
        np.testing.assert_array_equal(r.x, builtin.x)
        np.testing.assert_array_equal(r.history, builtin.history)


@pytest.mark.parametrize("optimizer", [firefly, pso])
def test_native_objective_protocol_runs_in_cpp(optimizer):
    kw = dict(n=10, generations=30, seed=5)
    native = optimizer(_core._NativeBenchmark("rastrigin"), [(-5, 5)] * 4, **kw)
    named = optimizer("rastrigin", [(-5, 5)] * 4, **kw)
    np.testing.assert_array_equal(native.x, named.x)
    np.testing.assert_array_equal(native.history, named.history)

    class Fake:
        def _batch_objective(self):
            return 1

    with pytest.raises(TypeError, match="capsule named 'fpid.BatchObjective'"):
        optimizer(Fake(), [(-1, 1)], generations=2)


def test_vectorized_receives_whole_generations_and_a_partial_last_one():
    shapes = []

    def f(X):
        shapes.append(X.shape)
        return np.sum(X**2, axis=1)

    firefly(f, [(-1, 1)] * 3, n=7, generations=5, vectorized=True, max_evals=31, seed=0)
    assert shapes == [(7, 3)] * 4 + [(3, 3)]


def test_benchmark_functions_match_closed_forms():
    X = np.random.default_rng(0).uniform(-4, 4, size=(50, 7))
    d = X.shape[1]
    np.testing.assert_allclose(benchmark_function("sphere", X), np.sum(X**2, axis=1), rtol=1e-13)
    np.testing.assert_allclose(
        benchmark_function("rosenbrock", X),
        np.sum(100 * (X[:, 1:] - X[:, :-1] ** 2) ** 2 + (1 - X[:, :-1]) ** 2, axis=1), rtol=1e-13)
    np.testing.assert_allclose(
        benchmark_function("rastrigin", X), 10 * d + np.sum(X**2 - 10 * np.cos(2 * np.pi * X), axis=1),
        rtol=1e-12)
    ackley = (-20 * np.exp(-0.2 * np.sqrt(np.mean(X**2, axis=1))) - np.exp(np.mean(np.cos(2 * np.pi * X), axis=1))
              + 20 + np.e)
    np.testing.assert_allclose(benchmark_function("ackley", X), ackley, rtol=1e-12)
    assert benchmark_function("rosenbrock", np.ones(5)) == 0.0


@pytest.mark.parametrize("optimizer", [firefly, pso])
def test_two_dimensional_known_optimum(optimizer):
    # Booth's function: minimum 0 at (1, 3).
    def booth(x):
        return float((x[0] + 2 * x[1] - 7) ** 2 + (2 * x[0] + x[1] - 5) ** 2)

    res = optimizer(booth, [(-10, 10), (-10, 10)], n=20, generations=300, seed=5)
    np.testing.assert_allclose(res.x, [1.0, 3.0], atol=1e-3)
    assert res.fun < 1e-6


@pytest.mark.parametrize(
    "name, bound, reference",
    [("sphere", 5, 1e-6), ("rosenbrock", 5, 22.0), ("rastrigin", 5, 23.0), ("ackley", 32, 5e-3)],
)
def test_quality_at_equal_budget_matches_faithful_reference(name, bound, reference):
    # docs/conventions.md, firefly: 24-D, 20,000 evaluations, alpha0 = 0.25, betamin = 0.2, gamma = 1, median of 10
    # seeds. NiaPy's FA gives 0.74 / 102 / 153 / 20.0 at this budget: a factor of 3 separates the two.
    best = [firefly(name, [(-bound, bound)] * 24, n=20, generations=1000, alpha=0.25, beta_min=0.2, gamma=1.0,
                    seed=s).fun for s in range(10)]
    median = float(np.median(best))
    assert reference / 3 < median < reference * 3, median


def test_nan_costs_rank_last_and_warn():
    calls = []

    def f(x):
        calls.append(1)
        return math.nan if len(calls) % 4 == 0 else float(x @ x)

    with pytest.warns(RuntimeWarning, match="NaN for 25 of 100"):
        res = firefly(f, [(-1, 1)] * 2, n=10, generations=10, seed=0)
    assert res.nan_count == 25
    assert math.isfinite(res.fun)
    assert not np.any(np.isnan(res.population_costs))
    assert np.isinf(res.population_costs[-1])


def test_all_nan_still_returns_an_evaluated_point():
    with pytest.warns(RuntimeWarning):
        res = pso(lambda x: math.nan, [(-1, 1)] * 2, n=4, generations=3, seed=0)
    assert res.fun == math.inf and res.x.shape == (2,) and np.all(np.abs(res.x) <= 1)


def test_callback_sees_each_generation_and_can_stop():
    seen = []

    def cb(intermediate):
        seen.append((intermediate.nit, intermediate["nfev"], intermediate.fun, intermediate.x.copy()))
        return intermediate.nit == 4

    res = firefly("sphere", [(-5, 5)] * 3, n=5, generations=100, callback=cb, seed=0)
    assert [s[0] for s in seen] == [1, 2, 3, 4] and [s[1] for s in seen] == [5, 10, 15, 20]
    assert res.nit == 4 and res.nfev == 20
    assert res.message == "stopped by callback" and not res.success
    np.testing.assert_array_equal(seen[-1][3], res.x)
    assert [s[2] for s in seen] == list(res.history)

    def stop_iteration(_):
        raise StopIteration

    assert pso("sphere", [(-5, 5)] * 3, n=5, generations=100, callback=stop_iteration, seed=0).nit == 1


def test_exceptions_from_fun_and_callback_propagate():
    def boom(x):
        raise ZeroDivisionError("inside fun")

    with pytest.raises(ZeroDivisionError, match="inside fun"):
        firefly(boom, [(-1, 1)], generations=3)

    def bad_cb(_):
        raise LookupError("inside callback")

    with pytest.raises(LookupError, match="inside callback"):
        pso("sphere", [(-1, 1)], generations=3, callback=bad_cb)


def test_keyboard_interrupt_in_fun_returns_best_so_far():
    calls = []

    def f(x):
        if len(calls) == 23:
            raise KeyboardInterrupt
        calls.append(float(x @ x))
        return calls[-1]

    res = firefly(f, [(-1, 1)] * 2, n=10, generations=100, seed=0)
    assert res.message == "interrupted" and not res.success
    assert res.nfev == 23 and res.nit == 3
    assert res.fun == min(calls)


def test_keyboard_interrupt_in_callback_returns_best_so_far():
    def cb(r):
        if r.nit == 3:
            raise KeyboardInterrupt

    res = pso("sphere", [(-1, 1)] * 2, n=10, generations=100, callback=cb, seed=0)
    assert res.message == "interrupted" and res.nit == 3 and res.nfev == 30


def test_keyboard_interrupt_at_the_last_generation_is_not_lost():
    # The run is complete, but the caller asked to stop: a staged tuning must not start its next stage.
    def cb(r):
        if r.nit == 5:
            raise KeyboardInterrupt

    for opt in (firefly, pso):
        full = opt("sphere", [(-1, 1)] * 2, n=4, generations=5, seed=0)
        res = opt("sphere", [(-1, 1)] * 2, n=4, generations=5, callback=cb, seed=0)
        assert full.message != "interrupted" and res.message == "interrupted"
        assert res.nit == 5 and np.array_equal(res.x, full.x) and res.fun == full.fun


@pytest.mark.parametrize("kind", ["builtin", "vectorized"])
def test_ctrl_c_stops_a_long_run(kind):
    # interrupt_main() is what a real SIGINT does: it trips the signal flag; the run must notice it
    # while in C++ (builtin, GIL released) or in Python (the objective).
    fun = "sphere" if kind == "builtin" else (lambda X: np.sum(X**2, axis=1))
    # Long enough for the 0.3 s timer on a loaded machine, and on a quiet one too (2 x 10^6 generations of the
    # builtin sphere took 0.4 s there, and the timer lost the race about one run in three), short enough
    # (seconds) that a lost interrupt fails the test instead of hanging the suite.
    generations = 2 * 10**7 if kind == "builtin" else 2 * 10**6
    res = interrupted(lambda: firefly(fun, [(-1, 1)] * 2, n=2, generations=generations, vectorized=True,
                                      max_evals=10**8, seed=0))
    assert res.message == "interrupted"
    assert 0 < res.nfev < 2 * generations and len(res.history) == res.nit


def test_ctrl_c_acts_inside_one_large_generation_of_a_builtin_cost():
    # 3000 closed-loop candidates in one generation take seconds; the cost runs in C++ without the GIL and checks
    # for Ctrl-C between blocks of rows, so the run stops inside the first generation with what it evaluated.
    from fpid_core import PopulationCost, trajectories

    # 60 s of circle: a generation of 3000 rollouts must outlast the 0.3 s timer even on a fast, quiet machine.
    cost = PopulationCost(trajectories.circle(1.0, 0.2, duration=60.0))
    n = 3000
    res = interrupted(lambda: firefly(cost, [(-1.0, 1.0)] * 24, n=n, generations=1, seed=0))
    assert res.message == "interrupted" and not res.success
    assert 0 < res.nfev < n and res.nfev % 256 == 0  # whole blocks of rows, fewer than the generation
    assert res.nit == 1 and np.isfinite(res.fun) and res.population.shape == (res.nfev, 24)  # the partial generation
    # The rows it kept are the costs of those candidates, as a fresh evaluation gives them.
    assert res.fun == min(cost(res.population[: res.nfev]))


@pytest.mark.parametrize(
    "bounds, error, match",
    [
        ([1, 2], ValueError, r"shape \(d, 2\)"),
        ([(0, 1, 2)], ValueError, r"shape \(d, 2\)"),
        (np.zeros((0, 2)), ValueError, "d >= 1"),
        ([(0, 1), (2, 2)], ValueError, r"bounds\[1\]"),
        ([(0, math.inf)], ValueError, "finite"),
        ([(0, math.nan)], ValueError, "finite"),
        ([("a", "b")], TypeError, "numbers"),
    ],
)
def test_bounds_validation(bounds, error, match):
    with pytest.raises(error, match=match):
        firefly("sphere", bounds)


@pytest.mark.parametrize(
    "kwargs, error, match",
    [
        (dict(n=1), ValueError, "n must be >= 2"),
        (dict(n=2.5), TypeError, "n must be an integer"),
        (dict(n=True), TypeError, "n must be an integer"),
        (dict(generations=0), ValueError, "generations must be >= 1"),
        (dict(max_evals=0), ValueError, "max_evals must be >= 1"),
        (dict(alpha=-0.1), ValueError, "alpha must be >= 0"),
        (dict(gamma=math.nan), ValueError, "gamma must be finite"),
        (dict(beta0="1"), TypeError, "beta0 must be a real number"),
        (dict(alpha_decay=0), ValueError, "alpha_decay must be > 0"),
        (dict(seed=-1), ValueError, "seed must be in"),
        (dict(seed=2**64), ValueError, "seed must be in"),
        (dict(seed="x"), TypeError, "seed must be"),
        (dict(seed=np.random.RandomState(0)), TypeError, "seed must be"),
        (dict(callback=3), TypeError, "callback must be callable"),
    ],
)
def test_parameter_validation(kwargs, error, match):
    with pytest.raises(error, match=match):
        firefly("sphere", [(-1, 1)], **kwargs)


def test_pso_parameter_validation():
    with pytest.raises(ValueError, match="velocity_clamp must be > 0"):
        pso("sphere", [(-1, 1)], velocity_clamp=0)
    with pytest.raises(ValueError, match="chi must be > 0"):
        pso("sphere", [(-1, 1)], chi=0)


@pytest.mark.parametrize(
    "fun, vectorized, error, match",
    [
        ("himmelblau", False, ValueError, "sphere, rosenbrock"),
        (42, False, TypeError, "fun must be a callable"),
        (lambda x: "1.0", False, TypeError, "real numbers; got str"),
        (lambda x: None, False, TypeError, "real numbers; got NoneType"),
        (lambda x: 1j, False, TypeError, "real numbers"),
        (lambda x: True, False, TypeError, "real numbers"),
        (lambda x: np.ones(2), False, ValueError, r"scalar; got an array of shape \(2,\)"),
        (lambda X: np.ones((len(X), 1)), True, ValueError, r"shape \(20,\).*got \(20, 1\)"),
        (lambda X: 1.0, True, ValueError, r"shape \(20,\)"),
        (lambda X: ["a"] * len(X), True, TypeError, "real numbers"),
    ],
)
def test_objective_validation(fun, vectorized, error, match):
    with pytest.raises(error, match=match):
        firefly(fun, [(-1, 1)], n=20, generations=2, vectorized=vectorized)


def test_numeric_return_types_are_accepted():
    for fun in (lambda x: 1, lambda x: np.float32(2.0), lambda x: np.array([3.0]), lambda x: np.int64(4)):
        assert firefly(fun, [(-1, 1)], n=2, generations=2, seed=0).nfev == 4


def test_result_is_attribute_and_mapping():
    res = pso("sphere", [(-1, 1)] * 2, n=4, generations=3, seed=0)
    assert isinstance(res, OptimizeResult) and isinstance(res, dict)
    for key in ("x", "fun", "nfev", "nit", "history", "population", "population_costs", "message", "success",
                "seed", "nan_count"):
        assert res[key] is getattr(res, key)
    assert res.message == "maximum number of generations reached" and res.success
    assert "population_costs" in repr(res)
    with pytest.raises(AttributeError):
        _ = res.nonexistent


def test_pso_respects_bounds_and_clamps_velocity():
    rows = []

    def f(x):
        rows.append(x.copy())
        return float(np.sum(x))  # pushes the particles against the bounds

    res = pso(f, [(-1, 3), (2, 5)], n=6, generations=40, velocity_clamp=0.1, seed=3)
    X = np.array(rows)
    assert np.all(X >= [-1, 2]) and np.all(X <= [3, 5])
    # With |v| <= 0.1 (hi - lo) a coordinate moves at most that far per generation.
    steps = np.abs(np.diff(X.reshape(40, 6, 2), axis=0))
    assert np.all(steps <= 0.1 * np.array([4, 3]) + 1e-12)
    assert res.fun == X.sum(axis=1).min()


def test_module_is_exported():
    import fpid_core

    assert fpid_core.optimize is optimize


def test_a_box_whose_width_overflows_is_refused_in_python_and_in_the_core():
    from fpid_core import _core

    wide = [[-1e308, 1e308], [0.0, 1.0]]
    with pytest.raises(ValueError, match=r"bounds\[0\] = \(-1e\+308, 1e\+308\): the width upper - lower overflows"):
        firefly("sphere", wide, n=2, generations=1, seed=0)
    # The core checks its own boundary too (a caller of the C++ library has no Python in front of it).
    with pytest.raises(ValueError, match=r"bounds\[0\]: the width upper - lower overflows the double range"):
        _core.firefly(lambda X: np.sum(X**2, axis=1), np.array([-1e308, 0.0]), np.array([1e308, 1.0]),
                      vectorized=True, n=2, generations=1, alpha=0.5, beta_min=0.2, beta0=1.0, gamma=1.0,
                      alpha_decay=1.0, normalized_distance=False, max_evals=0, seed=0, progress=None)
    # The widest box that does not overflow is accepted and searched inside it.
    r = firefly("sphere", [[-8e307, 8e307], [0.0, 1.0]], n=4, generations=2, seed=0)
    assert np.all(np.isfinite(r.x)) and -8e307 <= r.x[0] <= 8e307


def test_ctrl_c_inside_a_large_population_cost_call_raises_keyboard_interrupt():
    from fpid_core import PopulationCost, trajectories

    # 60 s of circle: a generation of 3000 rollouts must outlast the 0.3 s timer even on a fast, quiet machine.
    cost = PopulationCost(trajectories.circle(1.0, 0.2, duration=60.0))
    timer = threading.Timer(0.3, _thread.interrupt_main)
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            cost(np.random.default_rng(0).uniform(-1, 1, (3000, 24)))
    finally:
        timer.cancel()
