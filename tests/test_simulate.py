"""Rollouts, metrics and population costs: metrics against numpy, divergence, determinism, validation."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from fpid_core import PID, FuzzyPID, Kanayama, Robot, Scenario, evaluate_population, wheel_sine_disturbance, simulate
from fpid_core.rollout import LOST_COMMAND_FACTOR

METRIC_KEYS = {
    "samples", "mse_x", "mse_y", "mse_theta", "mse_path", "rmse_x", "rmse_y", "rmse_theta", "max_abs_x",
    "max_abs_y", "max_abs_theta", "iae_x", "iae_y", "iae_theta", "ise_x", "ise_y", "ise_theta", "itae_x",
    "itae_y", "itae_theta", "effort", "total_variation", "max_wheel_speed", "max_wheel_accel",
    "saturated_fraction", "max_position_error", "over_limit_commands",
}  # fmt: skip


def infinity(dt=0.1, T=100.0, t0=0.0):
    """The paper's infinity path (Eq. 34-35), analytic heading and speeds, start pose (0.75, 0, 0)."""
    t = t0 + dt * np.arange(int(round(T / dt)) + 1)
    w = 2 * math.pi / 100
    xd, yd = 0.75 * w * np.cos(w * t), 2 * w * np.cos(2 * w * t)
    xdd, ydd = -0.75 * w * w * np.sin(w * t), -4 * w * w * np.sin(2 * w * t)
    return SimpleNamespace(
        t=t,
        x=0.75 + 0.75 * np.sin(w * t),
        y=np.sin(2 * w * t),
        theta=np.unwrap(np.arctan2(yd, xd)),
        v=np.hypot(xd, yd),
        omega=(xd * ydd - yd * xdd) / (xd**2 + yd**2),
        initial_pose=(0.75, 0.0, 0.0),
    )


def star(dt=0.1, T=60.0):
    """The paper's star path (Eq. 37-38), analytic derivatives."""
    t = dt * np.arange(int(round(T / dt)) + 1)
    a, b = 2 * math.pi / 30, 2 * math.pi / 20
    xd, yd = -2.5 * a * np.cos(a * t), 2.5 * b * np.cos(b * t)
    xdd, ydd = 2.5 * a * a * np.sin(a * t), -2.5 * b * b * np.sin(b * t)
    return SimpleNamespace(
        t=t,
        x=-2.5 * np.sin(a * t),
        y=2.5 * np.sin(b * t),
        theta=np.unwrap(np.arctan2(yd, xd)),
        v=np.hypot(xd, yd),
        omega=(xd * ydd - yd * xdd) / (xd**2 + yd**2),
    )


# Reasonable, untuned robot-frame fuzzy gains for the paper wheel sign. The paper FLC's output falls with E
# (Table 1: E = PB, CE = Z gives NM), so negative alpha, beta are negative feedback: drive on e1 (both wheels),
# steer on e2 and e3 (vL - vR turns left under the paper sign).
_B = (1.0, 0.2, -0.2, -0.5)
_S = (1.0, 0.2, 0.2, 0.5)
GOOD = np.array([_B, _B, _B, _S, _B, _S])


def numpy_metrics(res, window, factor=LOST_COMMAND_FACTOR):
    k0 = 1 if window == "after_first_update" else 0
    dt = res.robot.dt
    e, u, t = res.error[k0:], res.commanded, res.t
    du = np.diff(np.vstack([np.zeros((1, 2)), u]), axis=0)[k0:]
    tt = (t[k0:] - t[0])[:, None]
    m = {"samples": len(e)}
    for i, c in enumerate(("x", "y", "theta")):
        m[f"mse_{c}"] = np.mean(e[:, i] ** 2)
        m[f"rmse_{c}"] = math.sqrt(m[f"mse_{c}"])
        m[f"max_abs_{c}"] = np.max(np.abs(e[:, i]))
        m[f"iae_{c}"] = np.sum(np.abs(e[:, i])) * dt
        m[f"ise_{c}"] = np.sum(e[:, i] ** 2) * dt
        m[f"itae_{c}"] = np.sum(tt[:, 0] * np.abs(e[:, i])) * dt
    m["mse_path"] = m["mse_x"] + m["mse_y"] + m["mse_theta"]
    m["effort"] = np.sum(u[k0:] ** 2) * dt
    m["total_variation"] = np.sum(np.abs(du))
    m["max_wheel_speed"] = np.max(np.abs(u[k0:]))
    m["max_wheel_accel"] = np.max(np.abs(du)) / dt
    m["saturated_fraction"] = np.mean(res.saturated[k0:])
    m["max_position_error"] = np.max(np.hypot(e[:, 0], e[:, 1]))
    m["over_limit_commands"] = int(np.sum(np.max(np.abs(u[k0:]), axis=1) > factor * res.robot.wheel_speed_limit))
    return m


@pytest.fixture(scope="module")
def fuzzy_run():
    return simulate(infinity(t0=3.0), FuzzyPID(GOOD), Robot(wheel_speed_limit=0.3), disturbance="wheel_sine")


def test_records_have_one_row_per_sample(fuzzy_run):
    r = fuzzy_run
    assert not r.diverged and r.diverged_at is None
    assert r.t.shape == (1001,) and r.t[0] == 3.0
    for a in (r.pose, r.measured_pose, r.reference_pose, r.error):
        assert a.shape == (1001, 3)
    assert r.commanded.shape == r.applied.shape == (1001, 2)
    assert r.saturated.dtype == bool and r.saturated.shape == (1001,)
    ref = infinity(t0=3.0)
    np.testing.assert_array_equal(r.reference_pose, np.column_stack([ref.x, ref.y, ref.theta]))
    np.testing.assert_allclose(r.error[:, :2], r.reference_pose[:, :2] - r.pose[:, :2], rtol=0, atol=0)
    d = r.reference_pose[:, 2] - r.pose[:, 2]
    np.testing.assert_allclose(r.error[:, 2], np.angle(np.exp(1j * d)), rtol=0, atol=1e-12)
    assert np.all(np.abs(r.error[:, 2]) <= math.pi)


@pytest.mark.parametrize("window", ["after_first_update", "all_samples"])
def test_metrics_match_numpy_on_the_returned_arrays(fuzzy_run, window):
    got = fuzzy_run.metrics[window]
    assert set(got) == METRIC_KEYS
    want = numpy_metrics(fuzzy_run, window)
    assert 0 < got["saturated_fraction"] < 1  # the limit is active part of the time: the count is exercised
    for key, value in want.items():
        assert got[key] == pytest.approx(value, rel=1e-12, abs=1e-300), key
    assert fuzzy_run.mse(window) == (got["mse_x"], got["mse_y"], got["mse_theta"])


def test_paper_window_drops_the_first_sample_only():
    r = simulate(infinity(), Kanayama(3.0, 64.0, 16.0))
    p, s = r.metrics["after_first_update"], r.metrics["all_samples"]
    assert p["samples"] == 1000 and s["samples"] == 1001
    # The start heading error is atan2(2, 0.75) = 1.212 rad; alone it adds e0^2 / 1001 to the strict mean.
    assert r.error[0, 2] == pytest.approx(math.atan2(2.0, 0.75), abs=1e-12)
    for c, i in (("x", 0), ("y", 1), ("theta", 2)):
        assert s[f"mse_{c}"] == pytest.approx((r.error[0, i] ** 2 + 1000 * p[f"mse_{c}"]) / 1001, rel=1e-12)
    assert s["mse_theta"] - p["mse_theta"] == pytest.approx(1.5e-3, rel=0.05)
    assert p["mse_path"] < 5e-3


def test_divergence_is_reported_and_never_nan():
    g = np.zeros((6, 3))
    g[0, 0] = g[1, 0] = -50.0  # positive feedback on the longitudinal error: v grows without bound
    r = simulate(infinity(), PID(g))
    assert r.diverged
    assert isinstance(r.diverged_at, int) and 0 < r.diverged_at < 1001
    assert r.t.shape == (r.diverged_at,) and r.pose.shape == (r.diverged_at, 3)
    assert np.all(np.isfinite(r.pose)) and np.all(np.isfinite(r.commanded))
    for w in ("after_first_update", "all_samples"):
        for key, v in r.metrics[w].items():
            assert not math.isnan(v), key
            if key not in ("samples", "saturated_fraction", "over_limit_commands"):
                assert v == math.inf, key
    ref = infinity()
    costs = evaluate_population(ref, g.reshape(1, 18), controller=PID(g))
    assert costs[0] == math.inf
    assert evaluate_population(ref, g.reshape(1, 18), controller=PID(g), divergence_cost=1e3)[0] == 1e3
    two = [Scenario(ref, weight=2.0), Scenario(ref, weight=0.5)]
    assert evaluate_population(two, g.reshape(1, 18), controller=PID(g), divergence_cost=1e3)[0] == 2.5e3


def test_runaway_bound_stops_at_the_first_sample_beyond_it():
    ref = infinity()
    free = simulate(ref, Kanayama(1.0, 16.0, 4.0))
    first = int(np.argmax(np.max(np.abs(free.pose), axis=1) > 1.2))
    assert first > 0
    r = simulate(ref, Kanayama(1.0, 16.0, 4.0), runaway_bound=1.2)
    assert r.diverged and r.diverged_at == first
    np.testing.assert_array_equal(r.pose, free.pose[:first])
    at_start = simulate(ref, Kanayama(), runaway_bound=0.5)  # |x0| = 0.75 is already beyond
    assert at_start.diverged and at_start.diverged_at == 0 and at_start.pose.shape == (0, 3)
    assert at_start.metrics["after_first_update"]["mse_x"] == math.inf


def random_gains(n, seed=0):
    rng = np.random.default_rng(seed)
    return GOOD.reshape(1, 24) * rng.uniform(0.5, 1.5, (n, 24))


def test_population_equals_single_rollouts_exactly_and_ignores_thread_count():
    ref = infinity()
    gains = random_gains(7)
    c1 = evaluate_population(ref, gains, threads=1)
    c2 = evaluate_population(ref, gains, threads=2)
    np.testing.assert_array_equal(c1, c2)
    for i in range(7):
        m = simulate(ref, FuzzyPID(gains[i])).metrics["after_first_update"]
        assert c1[i] == m["mse_x"] + m["mse_y"] + m["mse_theta"]
    assert len(set(c1.tolist())) == 7  # the rows really are different candidates


def test_population_sums_scenarios_with_weights_window_and_smoothness():
    inf_ref = infinity(T=50.0)
    robust = Scenario(inf_ref, initial_pose=(0.69, -0.02, math.pi / 2), disturbance="wheel_sine", weight=0.5)
    gains = random_gains(3, seed=1)
    ctrl = FuzzyPID(np.zeros(24), feedforward=True)
    costs = evaluate_population(
        [Scenario(inf_ref), robust], gains, controller=ctrl, window="all_samples", weights=(1.0, 2.0, 0.5),
        smoothness=0.01, effort=0.001, threads=2,
    )  # fmt: skip
    for i in range(3):
        c = ctrl.with_gains(gains[i])
        total = 0.0
        for ref, p0, dist, w in ((inf_ref, None, None, 1.0), (inf_ref, (0.69, -0.02, math.pi / 2), "wheel_sine", 0.5)):
            m = simulate(ref, c, initial_pose=p0, disturbance=dist).metrics["all_samples"]
            cost = 1.0 * m["mse_x"] + 2.0 * m["mse_y"] + 0.5 * m["mse_theta"]
            cost += 0.01 * m["total_variation"]
            cost += 0.001 * m["effort"]
            total += w * cost
        assert costs[i] == total


def test_log_cell_scale_sums_the_logs_of_the_weighted_cells_and_drops_zero_weights():
    ref = infinity(T=30.0)
    gains = random_gains(3, seed=4)
    ctrl = FuzzyPID(np.zeros(24), feedforward=True)
    w = (1 / 1.6529e-6, 0.0, 1 / 6.7944e-7)
    costs = evaluate_population(ref, gains, controller=ctrl, weights=w, smoothness=0.02, cell_scale="log")
    for i in range(3):
        m = simulate(ref, ctrl.with_gains(gains[i])).metrics["after_first_update"]
        want = math.log(w[0] * m["mse_x"] + 1e-300) + math.log(w[2] * m["mse_theta"] + 1e-300)
        want += 0.02 * m["total_variation"]
        assert costs[i] == pytest.approx(want, rel=1e-14, abs=1e-14)
    # Scaling a cell's weight shifts every candidate's cost alike: the ranking is that of the product of ratios.
    shifted = evaluate_population(ref, gains, controller=ctrl, weights=(2 * w[0], 0.0, w[2]), smoothness=0.02,
                                  cell_scale="log")
    np.testing.assert_allclose(shifted - costs, math.log(2.0), rtol=1e-12)
    with pytest.raises(ValueError, match="cell_scale must be one of linear, log"):
        evaluate_population(ref, gains, controller=ctrl, cell_scale="sqrt")


def test_population_of_other_controllers_and_noisy_robots():
    ref = star()
    robot = Robot(pose_noise_std=0.002, noise_seed=5, wheel_speed_limit=2.0)
    kg = np.array([[1.0, 16.0, 4.0], [0.5, 9.0, 3.0]])
    costs = evaluate_population(ref, kg, robot, controller=Kanayama(), initial_pose=(0.2, 0.1, -4.1243), threads=2)
    for i in range(2):
        r = simulate(ref, Kanayama(*kg[i]), robot, initial_pose=(0.2, 0.1, -4.1243))
        assert costs[i] == r.metrics["after_first_update"]["mse_x"] + r.metrics["after_first_update"]["mse_y"] + r.metrics["after_first_update"]["mse_theta"]
    pg = np.zeros((2, 18))
    pg[:, 0] = pg[:, 3] = 1.0
    p = evaluate_population(ref, pg, robot, controller=PID(np.zeros(18), feedforward=True))
    m = simulate(ref, PID(pg[0], feedforward=True), robot).metrics["after_first_update"]
    assert p[0] == p[1] == m["mse_x"] + m["mse_y"] + m["mse_theta"]


def test_initial_pose_and_robot_defaults():
    ref = infinity(dt=0.05, T=10.0)
    r = simulate(ref, Kanayama())
    assert r.robot.dt == pytest.approx(0.05, rel=1e-12)
    np.testing.assert_array_equal(r.pose[0], (0.75, 0.0, 0.0))
    del ref.initial_pose
    r2 = simulate(ref, Kanayama())
    np.testing.assert_array_equal(r2.pose[0], (ref.x[0], ref.y[0], ref.theta[0]))
    r3 = simulate(ref, Kanayama(), initial_pose=(0.7, 0.1, 0.2))
    np.testing.assert_array_equal(r3.pose[0], (0.7, 0.1, 0.2))
    arr = np.column_stack([ref.t, ref.x, ref.y, ref.theta, ref.v, ref.omega])
    np.testing.assert_array_equal(simulate(arr, Kanayama()).pose, r2.pose)


def bad_ref(**changes):
    r = infinity(T=5.0)
    for k, v in changes.items():
        setattr(r, k, v)
    return r


@pytest.mark.parametrize(
    "args, kwargs, exc, match",
    [
        ((SimpleNamespace(t=np.zeros(3), x=np.zeros(3)),), {}, TypeError, "has no 'y'"),
        ((bad_ref(x=np.zeros(10)),), {}, ValueError, "reference arrays must have equal lengths"),
        ((bad_ref(t=np.r_[0.0, 0.1, 0.1, np.arange(3, 51) * 0.1]),), {}, ValueError, "reference.t must be strictly increasing"),
        ((bad_ref(y=np.r_[np.nan, np.zeros(50)]),), {}, ValueError, r"reference.y must be finite; element 0"),
        ((bad_ref(),), {"robot": Robot(dt=0.05)}, ValueError, "reference.t step must equal the robot dt"),
        ((bad_ref(t=np.zeros(1), x=np.zeros(1), y=np.zeros(1), theta=np.zeros(1), v=np.zeros(1), omega=np.zeros(1)),), {}, ValueError, "at least 2 samples"),
        ((bad_ref(),), {"initial_pose": (0.0, math.nan, 0.0)}, ValueError, "initial_pose must be finite"),
        ((bad_ref(),), {"initial_pose": (0.0, 0.0)}, ValueError, r"initial_pose must be \(x, y, theta\)"),
        ((bad_ref(),), {"disturbance": np.zeros((7, 2))}, ValueError, r"disturbance must have shape \(51,\) or \(51, 2\)"),
        ((bad_ref(),), {"disturbance": "wind"}, ValueError, "disturbance must be None, 'wheel_sine'"),
        ((bad_ref(),), {"disturbance": np.full(51, np.inf)}, ValueError, "disturbance must be finite"),
        ((bad_ref(),), {"runaway_bound": 0.0}, ValueError, "runaway_bound must be > 0"),
        ((bad_ref(),), {"robot": "robot"}, TypeError, "robot must be a fpid_core.Robot"),
    ],
)
def test_simulate_validation(args, kwargs, exc, match):
    with pytest.raises(exc, match=match):
        simulate(*args, Kanayama(), **kwargs)


def test_simulate_rejects_non_controllers():
    with pytest.raises(TypeError, match="controller must be a fpid_core controller"):
        simulate(infinity(T=5.0), object())


@pytest.mark.parametrize(
    "gains, kwargs, exc, match",
    [
        (np.zeros((2, 23)), {}, ValueError, r"gains must have shape \(n, 24\) for FuzzyPID"),
        (np.zeros(24), {}, ValueError, r"gains must have shape \(n, 24\); got a single row"),
        (np.full((2, 24), np.nan), {}, ValueError, "gains must be finite"),
        (np.zeros((2, 24)), {"threads": 0}, ValueError, "threads must be a positive integer or None"),
        (np.zeros((2, 24)), {"window": "all"}, ValueError, "window must be one of after_first_update, all_samples"),
        (np.zeros((2, 24)), {"weights": (1.0, 1.0)}, ValueError, r"weights must be \(w_x, w_y, w_theta\)"),
        (np.zeros((2, 24)), {"weights": (1.0, -1.0, 1.0)}, ValueError, "weight_y must be finite and >= 0"),
        (np.zeros((2, 24)), {"smoothness": math.nan}, ValueError, "smoothness must be finite and >= 0"),
        (np.zeros((2, 24)), {"robot": Robot(dt=0.2)}, ValueError, "reference.t step must equal the robot dt"),
        (np.zeros((2, 18)), {"controller": PID(np.zeros(18)), "threads": 1.5}, ValueError, "threads must be"),
    ],
)
def test_population_validation(gains, kwargs, exc, match):
    with pytest.raises(exc, match=match):
        evaluate_population(infinity(T=5.0), gains, **kwargs)


def test_population_scenario_validation():
    ref = infinity(T=5.0)
    with pytest.raises(ValueError, match="scenario weight must be a finite number >= 0"):
        evaluate_population([Scenario(ref, weight=-1.0)], np.zeros((1, 24)))
    with pytest.raises(ValueError, match="non-empty sequence"):
        evaluate_population([], np.zeros((1, 24)))
    with pytest.raises(ValueError, match="put them in each Scenario"):
        evaluate_population([Scenario(ref)], np.zeros((1, 24)), initial_pose=(0.0, 0.0, 0.0))
    assert evaluate_population(ref, np.zeros((0, 24))).shape == (0,)


def test_prepared_population_cost_matches_the_one_shot_function():
    from fpid_core import PopulationCost

    ref = infinity(T=30.0)
    scen = [Scenario(ref), Scenario(ref, initial_pose=(0.69, -0.02, math.pi / 2), disturbance="wheel_sine")]
    cost = PopulationCost(scen, smoothness=0.001, threads=1)
    assert cost.n_gains == 24 and cost.robot.dt == pytest.approx(0.1)
    gains = random_gains(4, seed=2)
    a = cost(gains)
    np.testing.assert_array_equal(a, cost(gains, threads=2))
    np.testing.assert_array_equal(a, evaluate_population(scen, gains, smoothness=0.001))
    np.testing.assert_array_equal(cost(gains[::-1]), a[::-1])
    with pytest.raises(TypeError, match="divergence_cost must be a number"):
        PopulationCost(ref, divergence_cost="big")
    for bad in (math.nan, -1.0, -math.inf):
        with pytest.raises(ValueError, match=r"divergence_cost must be >= 0 \(inf: a diverged candidate is never chosen\)"):
            PopulationCost(ref, divergence_cost=bad)
    assert PopulationCost(ref, divergence_cost=0.0).divergence_cost == 0.0


def test_population_cost_offers_the_native_objective_capsule():
    import ctypes

    from fpid_core import PopulationCost

    cap = PopulationCost(infinity(T=5.0))._batch_objective()
    get_name = ctypes.pythonapi.PyCapsule_GetName
    get_name.restype, get_name.argtypes = ctypes.c_char_p, [ctypes.py_object]
    assert get_name(cap) == b"fpid.BatchObjective"
