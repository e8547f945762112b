"""The certified lower end of the open-loop bound (fpid_core.rollout.lower_bound): exact where it says so,
never above a sequence the robot can realise, and the paper's out-of-reach cells proved."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import lsq_linear

from fpid_core import Kanayama, Robot, simulate, trajectories
from fpid_core.paper import experiments
from fpid_core.rollout import bound as B
from fpid_core.rollout.bound import CELLS, open_loop_bound
from fpid_core.rollout.lower_bound import _stepped_least_squares

DT = 0.1  # [s]


def box_least_squares(b, w, lo, hi):
    """min sum_k w_k (b_k - p_k)^2, p_k = sum_{j<k} u_j, lo <= u <= hi, by BVLS on the dense matrix."""
    n = lo.size
    root = np.sqrt(w[1:])
    a = root[:, None] * np.tril(np.ones((n, n)))
    free = hi > lo
    target = root * b[1:] - a[:, ~free] @ lo[~free]
    value = np.sum(w[:1] * b[:1] ** 2)
    if not free.any():
        return value + np.sum(target**2)
    fit = lsq_linear(a[:, free], target, bounds=(lo[free], hi[free]), method="bvls", max_iter=100 * n)
    assert fit.status > 0  # converged: BVLS's default n iterations are often not enough
    return value + np.sum((target - a[:, free] @ fit.x) ** 2)


@pytest.mark.parametrize("seed", range(40))
def test_dynamic_programme_matches_bvls(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 60))
    b = np.concatenate(([0.0], np.cumsum(rng.standard_normal(n)) * rng.uniform(0.1, 2.0)))
    w = np.concatenate(([0.0], (rng.uniform(size=n) < 0.8) * 1.0))
    lo = rng.uniform(-1.0, 0.3, size=n)
    hi = lo + rng.uniform(0.0, 1.0, size=n) * (rng.uniform(size=n) < 0.9)  # some steps fixed
    p = _stepped_least_squares(b, w, lo, hi)
    steps = np.diff(p)
    assert p[0] == 0.0
    assert np.all(steps >= lo - 1e-12) and np.all(steps <= hi + 1e-12)
    want = box_least_squares(b, w, lo, hi)
    assert np.sum(w * (b - p) ** 2) == pytest.approx(want, rel=1e-9, abs=1e-12)


def line_case(e0, duration):
    ref = trajectories.line((0.0, 0.0), 0.3, 0.5, dt=DT, duration=duration)
    return ref, (0.0, 0.0, 0.3 + e0)


def test_heading_with_an_accel_limit_is_the_convex_programme():
    # The heading is linear in the wheel-speed increments, so min mse_theta is a bounded linear least-squares
    # problem (BVLS here, on the dense matrix): the lower end must be that minimum, and say it is exact.
    a, L, e0, n = 0.5, 0.1, 0.8, 30
    ref, p0 = line_case(e0, n * DT)
    ones = np.tril(np.ones((n, n)))
    per_wheel = DT / (2 * L) * ones @ ones
    A = np.hstack([per_wheel, -per_wheel])  # columns: delta_L, delta_R
    b = np.full(n, e0)
    fit = lsq_linear(A, b, bounds=(-a * DT, a * DT), method="bvls", max_iter=100 * A.shape[1])
    assert fit.status > 0
    want = np.mean((b - A @ fit.x) ** 2)
    res = open_loop_bound(ref, initial_pose=p0, robot=Robot(wheel_accel_limit=a, half_track=L), cells=["mse_theta"],
                          starts=3)
    assert res.lower_method["mse_theta"] == "exact"
    assert res.lower["mse_theta"] == pytest.approx(want, rel=1e-8)
    # The local search lands close above it (3e-4 relative on this case).
    assert res.lower["mse_theta"] <= res.cells["mse_theta"] <= want * (1 + 1e-3)


@pytest.mark.parametrize("e0", [1.3, -2.0, 3.0])
def test_heading_with_a_speed_limit_turns_at_the_top_rate(e0):
    vmax, L, n = 0.2, 0.1, 30  # top turn rate vmax / L = 2 rad/s
    ref, p0 = line_case(e0, n * DT)
    errors, e = [], e0
    for _ in range(n):
        e = math.copysign(max(abs(e) - vmax / L * DT, 0.0), e)
        errors.append(e)
    res = open_loop_bound(ref, initial_pose=p0, robot=Robot(wheel_speed_limit=vmax, half_track=L),
                          cells=["mse_theta"], starts=2)
    want = np.mean(np.square(errors))
    # Near pi the robot could also turn the other way round: the lower end must stay below what it finds.
    assert res.lower["mse_theta"] <= res.cells["mse_theta"] * (1 + 1e-12)
    if abs(e0) < 1.5:  # nearer pi the crossing argument is too weak to close the bracket
        assert res.lower_method["mse_theta"] == "exact"
        assert res.lower["mse_theta"] == pytest.approx(want, rel=1e-8)  # less the 1e-9 rounding margin


def feasible_sequences(robot, n, rng, count):
    """Random motor-speed sequences (n, 2) the robot can realise: through its own actuation chain."""
    plant = B._plant(robot)
    top = plant.vmax if math.isfinite(plant.vmax) else 1.0
    for _ in range(count):
        wish = np.cumsum(rng.standard_normal((n, 2)), axis=0) * 0.2 * top
        yield B._motor_speeds(plant, wish)


@pytest.mark.parametrize("options", [
    {"wheel_speed_limit": 0.3, "wheel_accel_limit": 0.8},
    {"integration": "euler", "wheel_speed_limit": 0.5, "wheel_accel_limit": 2.5, "delay_steps": 2},
    {"wheel_speed_limit": 0.4, "slip": (0.1, 0.0), "radius_scale": (1.05, 0.97), "half_track_scale": 1.1,
     "wheel_sign": "standard"},
])
def test_lower_end_is_below_every_realisable_sequence(options):
    ref = trajectories.infinity(duration=6.0)
    p0 = trajectories.ROBUST_START["infinity"]
    robot = Robot(dt=DT, **options)
    res = open_loop_bound(ref, initial_pose=p0, robot=robot, disturbance="wheel_sine", starts=1, max_nfev=10)
    plant = B._plant(robot)
    dist = robot.wheel_sine_disturbance(ref.t)
    problem = B._Problem(plant, B.reference_array(ref), np.asarray(p0, dtype=float), dist, k0=1)
    n = len(ref.t) - 1
    rng = np.random.default_rng(3)
    tried = [problem.mse(m) for m in feasible_sequences(robot, n, rng, 30)]
    closed = simulate(ref, Kanayama(), robot, initial_pose=p0, disturbance="wheel_sine")
    tried.append(np.array(closed.mse()))
    for k, c in enumerate(CELLS):
        assert res.lower[c] <= res.cells[c] * (1 + 1e-12), c
        assert all(res.lower[c] <= t[k] for t in tried), c
    assert set(res.gap) == set(CELLS) and all(0.0 <= g <= 1.0 for g in res.gap.values())


def test_no_limit_gives_the_trivial_lower_end():
    ref, p0 = line_case(0.5, 1.0)
    res = open_loop_bound(ref, initial_pose=p0, robot=Robot(), starts=1)
    assert res.lower == {c: 0.0 for c in CELLS}
    assert set(res.lower_method.values()) == {"none"}
    assert "lower" in res.to_dict() and "lower_method" in res.to_dict()


def paper_lower(case):
    config = experiments.DEFAULT
    spec = config["cases"][case]
    robot = Robot(dt=config["dt"], wheel_speed_limit=1.5, wheel_accel_limit=2.5)
    return B.certified_lower_ends(experiments.path_reference(config, spec["path"]), initial_pose=spec["initial_pose"],
                                  disturbance=experiments.case_disturbance(spec["disturbance"]), robot=robot)


def test_the_paper_cells_out_of_reach_on_the_limited_robot_are_proved():
    paper = dict(zip(CELLS, experiments.PAPER_TABLES["infinity"]))
    theta = paper_lower("infinity")["mse_theta"].value
    assert theta > 1000 * paper["mse_theta"]  # motors from rest cannot turn onto the path in time
    star = dict(zip(CELLS, experiments.PAPER_TABLES["star"]))
    assert paper_lower("star")["mse_y"].value > 5 * star["mse_y"]
    robust = dict(zip(CELLS, experiments.PAPER_TABLES["star_robust"]))
    assert paper_lower("star_robust")["mse_x"].value > 1.3 * robust["mse_x"]


def test_the_infinity_heading_bracket_closes_with_the_default_budget():
    # The out-of-reach cell that matters most: the search started from the lower end's own solution must reach
    # it (to the agreement tolerance), so the cell is known, not only bracketed.
    config = experiments.DEFAULT
    spec = config["cases"]["infinity"]
    robot = Robot(dt=config["dt"], wheel_speed_limit=1.5, wheel_accel_limit=2.5)
    res = open_loop_bound(experiments.path_reference(config, spec["path"]), initial_pose=spec["initial_pose"],
                          robot=robot, cells=["mse_theta"], starts=1)
    assert res.converged["mse_theta"]
    assert res.lower["mse_theta"] <= res.cells["mse_theta"] <= res.lower["mse_theta"] * (1 + B.AGREE_RTOL)
