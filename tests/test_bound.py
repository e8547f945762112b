"""The open-loop bound (fpid_core.bound): its model against the core, known answers, and its guarantees."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from fpid_core import Kanayama, Robot, simulate, trajectories
from fpid_core.rollout import bound as B
from fpid_core.rollout.bound import CELLS, open_loop_bound

DT = 0.1  # [s]


def short_infinity(duration=10.0):
    # The first seconds of the paper's infinity path: the same geometry, a millisecond per rollout.
    return trajectories.infinity(duration=duration)


def wrap(a):
    return np.angle(np.exp(1j * np.asarray(a)))


def window_mse(ref, pose, window="after_first_update"):
    """(mse_x, mse_y, mse_theta) computed here from poses, independently of the bound's own evaluation."""
    k0 = 1 if window == "after_first_update" else 0
    e = np.column_stack([ref.x - pose[:, 0], ref.y - pose[:, 1], wrap(ref.theta - pose[:, 2])])[k0:]
    return np.mean(e**2, axis=0)


def replay(robot, ref, p0, motor, dist):
    """Poses from motor speeds (N+1, 2) stepped one by one through the C++ Robot.step (not the bound's model)."""
    pose = [np.asarray(p0, dtype=float)]
    gain = (1.0 - np.asarray(robot.slip)) * np.asarray(robot.radius_scale)
    for k in range(len(ref.t) - 1):
        w = motor[k] * gain + dist[k]
        pose.append(robot.step(pose[-1], w[0], w[1]))
    return np.array(pose)


# ------------------------------------------------------------------------------------------ model cross-check

ROBOTS = [
    {"integration": i, "wheel_sign": s} for i in ("heading_first", "euler") for s in ("left_minus_right", "standard")
] + [
    {"integration": "euler", "wheel_speed_limit": 0.25},
    {"integration": "heading_first", "wheel_speed_limit": 0.25, "wheel_sign": "standard"},
    {"integration": "heading_first", "wheel_speed_limit": 0.3, "delay_steps": 3, "slip": (0.1, 0.05),
     "radius_scale": (1.02, 0.97), "half_track": 0.15},
    {"integration": "euler", "half_track_scale": 1.3, "wheel_speed_limit": 0.3},
]


def cross_check(robot, ref):
    """Replay a closed-loop run's commands through the bound's actuation chain and rollout."""
    p0 = trajectories.ROBUST_START["infinity"]
    res = simulate(ref, Kanayama(), robot, initial_pose=p0, disturbance="wheel_sine")
    assert not res.diverged
    plant = B._plant(robot)
    dist = robot.wheel_sine_disturbance(ref.t)
    motor = B._motor_speeds(plant, res.commanded)
    # The bound runs the core's own chain and kinematics: the same bits as the closed-loop run.
    pose = robot.drive(res.pose[0], motor[:-1], dist[:-1])
    np.testing.assert_array_equal(pose, res.pose)
    gain = (1.0 - np.asarray(robot.slip)) * np.asarray(robot.radius_scale)
    np.testing.assert_allclose(motor * gain + dist, res.applied, rtol=0, atol=1e-15)
    return res


@pytest.mark.parametrize("options", ROBOTS, ids=lambda o: ",".join(f"{k}={v}" for k, v in o.items()))
def test_model_reproduces_simulate(options):
    res = cross_check(Robot(**options), short_infinity())
    if "wheel_speed_limit" in options:
        assert res.saturated.any(), "the limit must be active for the check to mean something"


def test_model_reproduces_simulate_with_accel_limit():
    for integration in ("heading_first", "euler"):
        robot = Robot(integration=integration, wheel_speed_limit=0.4, wheel_accel_limit=0.5)
        res = cross_check(robot, short_infinity())
        step = np.abs(np.diff(res.applied - robot.wheel_sine_disturbance(res.t), axis=0))
        assert step.max() <= 0.5 * DT * (1 + 1e-12)
        assert (step > 0.5 * DT * (1 - 1e-9)).any(), "the acceleration limit must be active"


def test_chain_is_the_rate_and_speed_clip():
    plant = B._plant(Robot(wheel_accel_limit=2.0, wheel_speed_limit=0.5))  # a dt = 0.2 m/s per step
    u = np.array([[1.0, -1.0], [1.0, -1.0], [1.0, -1.0], [0.0, 0.0], [0.45, 0.0]])
    want = np.array([[0.2, -0.2], [0.4, -0.4], [0.5, -0.5], [0.3, -0.3], [0.45, -0.1]])
    np.testing.assert_allclose(B._chain(plant, u), want, atol=1e-15)
    # Feasible sequences pass unchanged: the chain is a projection.
    np.testing.assert_array_equal(B._chain(plant, want), want)
    # The derivative's sources: reached (its own step), ramping (the ramp's start: none from rest), pinned (none).
    _, source = B._chain_source(plant, u)
    np.testing.assert_array_equal(source, [[-1, -1], [-1, -1], [-1, -1], [-1, -1], [4, -1]])
    np.testing.assert_array_equal(Robot(wheel_accel_limit=2.0, wheel_speed_limit=0.5).motor_speeds(u)[1],
                                  [[1, 1], [1, 1], [2, 2], [1, 1], [0, 1]])


def test_motor_speeds_and_drive_refuse_bad_shapes_by_name():
    robot = Robot()
    with pytest.raises(ValueError, match=r"delayed must have shape \(n, 2\)"):
        robot.motor_speeds(np.zeros((4, 3)))
    with pytest.raises(ValueError, match="motor must be finite|motor.*finite"):
        robot.drive([0.0, 0.0, 0.0], [[0.1, float("nan")]])
    with pytest.raises(ValueError, match="disturbance must have one row per motor row"):
        robot.drive([0.0, 0.0, 0.0], np.zeros((3, 2)), np.zeros((2, 2)))
    with pytest.raises(ValueError, match="start"):
        robot.drive([0.0, 0.0], np.zeros((3, 2)))


# ------------------------------------------------------------------------------------------------ known answers


@pytest.mark.parametrize("window", ["after_first_update", "all_samples"])
def test_zero_on_the_chord_infinity_under_the_printed_order(window):
    ref = short_infinity()
    p0 = (ref.x[0], ref.y[0], ref.theta[0])
    res = open_loop_bound(ref, initial_pose=p0, robot=Robot(integration="heading_first"), window=window, starts=1)
    for c in CELLS:
        assert res.cells[c] < 1e-20, (c, res.cells[c])


def theta_in_place(e0, n, rates):
    """Heading errors e_1..e_n of a robot turning towards zero error at the largest rate ``rates[k]`` [rad/s]
    it can reach in step k, stopping exactly on zero."""
    e, out = e0, []
    for k in range(n):
        e = math.copysign(max(abs(e) - rates[k] * DT, 0.0), e)
        out.append(e)
    return np.array(out)


def line_case(e0, duration):
    ref = trajectories.line((0.0, 0.0), 0.3, 0.5, dt=DT, duration=duration)
    return ref, (0.0, 0.0, 0.3 + e0)


@pytest.mark.parametrize("integration", ["heading_first", "euler"])
@pytest.mark.parametrize("e0", [1.3, -2.0])
def test_theta_alone_with_a_speed_limit_turns_at_the_top_rate(integration, e0):
    vmax, L = 0.2, 0.1  # [m/s], [m]: top turn rate vmax / L = 2 rad/s
    ref, p0 = line_case(e0, 3.0)
    robot = Robot(integration=integration, wheel_speed_limit=vmax, half_track=L)
    res = open_loop_bound(ref, initial_pose=p0, robot=robot, cells=["mse_theta"], starts=2)
    want = np.mean(theta_in_place(e0, 30, [vmax / L] * 30) ** 2)
    assert res.cells["mse_theta"] == pytest.approx(want, rel=1e-6)
    assert res.converged["mse_theta"]


@pytest.mark.parametrize("vmax", [None, 0.05])
def test_theta_alone_with_an_accel_limit_ramps_the_turn(vmax):
    # e0 large enough that even the fastest turn never reaches zero error in the 2 s: then turning as
    # fast as the ramp (and the speed limit) allow is optimal at every sample at once.
    a, L, e0, n = 0.05, 0.1, 3.0, 20  # [m/s^2], [m], [rad], steps: at most 1.05 rad turned
    ref, p0 = line_case(e0, n * DT)
    robot = Robot(wheel_accel_limit=a, wheel_speed_limit=vmax, half_track=L)
    rates = [min((k + 1) * a * DT, math.inf if vmax is None else vmax) / L for k in range(n)]
    errors = theta_in_place(e0, n, rates)
    assert errors[-1] > 0.1
    res = open_loop_bound(ref, initial_pose=p0, robot=robot, cells=["mse_theta"], starts=2)
    assert res.cells["mse_theta"] == pytest.approx(np.mean(errors**2), rel=1e-6)
    m = res.commands["mse_theta"]
    assert np.abs(np.diff(m, axis=0, prepend=0.0)).max() <= a * DT * (1 + 1e-12)


def test_theta_alone_with_an_accel_limit_matches_the_convex_program():
    # With a landing the optimum brakes early; the heading is linear in the wheel-speed increments, so
    # min mse_theta is a bounded linear least-squares problem, solved here globally by lsq_linear.
    from scipy.optimize import lsq_linear

    a, L, e0, n = 0.5, 0.1, 0.8, 30
    ref, p0 = line_case(e0, n * DT)
    robot = Robot(wheel_accel_limit=a, half_track=L)
    # theta_k = theta_0 + dt sum_{j<k} omega_j, omega_j = (mL_j - mR_j)/(2L), m = cumsum(delta)
    ones = np.tril(np.ones((n, n)))
    per_wheel = DT / (2 * L) * ones @ ones
    A = np.hstack([per_wheel, -per_wheel])  # columns: delta_L, delta_R
    b = np.full(n, e0)  # e_k = e0 - (theta_k - theta_0)
    # BVLS's default n iterations stop before its active set settles here (an earlier version of this test
    # took that unconverged point, 3e-4 above the optimum, for the minimum).
    ls = lsq_linear(A, b, bounds=(-a * DT, a * DT), method="bvls", max_iter=100 * A.shape[1])
    assert ls.status > 0
    want = np.mean((b - A @ ls.x) ** 2)
    res = open_loop_bound(ref, initial_pose=p0, robot=robot, cells=["mse_theta"], starts=3)
    # The search is local: it ends a little above the optimum (3.3e-4 relative on this case).
    assert want <= res.cells["mse_theta"] <= want * (1 + 1e-3)


# ---------------------------------------------------------------------------------------------------- properties


def robust_case(**robot):
    ref = short_infinity(4.0)
    return ref, trajectories.ROBUST_START["infinity"], Robot(dt=DT, **robot)


@pytest.mark.parametrize("options", [{}, {"integration": "euler", "wheel_speed_limit": 0.3}])
def test_bound_is_below_feasible_sequences(options):
    ref, p0, robot = robust_case(**options)
    res = open_loop_bound(ref, initial_pose=p0, robot=robot, disturbance="wheel_sine", starts=2)
    dist = robot.wheel_sine_disturbance(ref.t)
    plant = B._plant(robot)
    # The reference wheel speeds as they are (no disturbance compensation), through the robot's chain.
    vl, vr = robot.body_to_wheels(ref.v, ref.omega)
    feed = replay(robot, ref, p0, B._motor_speeds(plant, np.column_stack([vl, vr])), dist)
    tracked = simulate(ref, Kanayama(), robot, initial_pose=p0, disturbance="wheel_sine")
    for c, fed, closed in zip(CELLS, window_mse(ref, feed), window_mse(ref, tracked.pose)):
        assert res.cells[c] <= fed and res.cells[c] <= closed, (c, res.cells[c], fed, closed)
        assert res.cells[c] == min(res.per_start[c])


def test_bound_respects_the_reach_from_rest():
    # A wheel starting at rest covers at most dt * sum_{j<k} min((j+1) a dt, vmax) in k steps, and the
    # heading turns at most that over L: a lower limit on the heading error no sequence can beat.
    a, vmax, L, n = 2.5, 1.5, 0.1, 10
    ref = short_infinity(4.0)
    p0 = trajectories.NOMINAL_START["infinity"]  # 1.21 rad off the path's heading
    reach = np.cumsum(np.minimum(np.arange(1, n + 1) * a * DT, vmax)) * DT
    floor = np.sum(np.maximum(np.abs(wrap(ref.theta[1:n + 1] - p0[2])) - reach / L, 0.0) ** 2) / (len(ref.t) - 1)
    robot = Robot(wheel_accel_limit=a, wheel_speed_limit=vmax, half_track=L)
    res = open_loop_bound(ref, initial_pose=p0, robot=robot, cells=["mse_theta"], starts=1)
    assert floor > 1e-2
    assert floor <= res.cells["mse_theta"] <= 1.1 * floor


def test_commands_are_feasible_and_reproduce_the_cells():
    ref, p0, _ = robust_case()
    robot = Robot(wheel_accel_limit=0.8, wheel_speed_limit=0.3, integration="euler")
    res = open_loop_bound(ref, initial_pose=p0, robot=robot, disturbance="wheel_sine", starts=1, max_nfev=20)
    dist = robot.wheel_sine_disturbance(ref.t)
    for k, c in enumerate(CELLS):
        m = res.commands[c]
        assert m.shape == (len(ref.t), 2)
        assert np.abs(m).max() <= 0.3
        assert np.abs(np.diff(m, axis=0, prepend=0.0)).max() <= 0.8 * DT * (1 + 1e-12)
        # Robot.step integrates the given wheel speeds: the limits live in the commands already.
        stepper = Robot(integration="euler")
        assert window_mse(ref, replay(stepper, ref, p0, m, dist))[k] == pytest.approx(res.cells[c], rel=1e-9)


def test_delay_holds_the_robot_at_rest():
    ref, p0, _ = robust_case()
    robot = Robot(delay_steps=4)
    res = open_loop_bound(ref, initial_pose=p0, robot=robot, disturbance="wheel_sine", cells="mse_y", starts=1)
    np.testing.assert_array_equal(res.commands["mse_y"][:4], 0.0)
    # Poses 1..4 come from the four held steps, moved only by the disturbance: their error is fixed.
    drift = replay(robot, ref, p0, np.zeros((len(ref.t), 2)), robot.wheel_sine_disturbance(ref.t))
    fixed = np.sum((ref.y[1:5] - drift[1:5, 1]) ** 2) / (len(ref.t) - 1)
    assert fixed <= res.cells["mse_y"] <= fixed * (1 + 1e-3)


def test_starts_agree_on_an_easy_case_and_result_is_json_ready():
    ref, p0 = line_case(0.5, 1.0)
    res = open_loop_bound(ref, initial_pose=p0, robot=Robot(wheel_speed_limit=0.2), starts=3, seed=5, max_nfev=25)
    assert all(res.converged.values())
    # The heading cell has one start more: the lower end's programme, which closes its bracket here.
    assert {c: len(v) for c, v in res.per_start.items()} == {"mse_x": 3, "mse_y": 3, "mse_theta": 4}
    assert res.per_start["mse_theta"][-1] == res.cells["mse_theta"]
    assert res.lower_method["mse_theta"] == "exact"
    assert res.cells["mse_theta"] == pytest.approx(res.lower["mse_theta"], rel=1e-8)
    d = res.to_dict()
    assert "commands" not in d
    text = json.dumps(d, allow_nan=False)
    assert json.loads(text)["settings"]["robot"]["wheel_speed_limit"] == 0.2
    assert len(res.to_dict(commands=True)["commands"]["mse_x"]) == len(ref.t)
    assert res.settings["starts"] == 3 and res.settings["seed"] == 5 and res.time_s > 0


def test_seed_reproduces():
    ref, p0, robot = robust_case(wheel_speed_limit=0.3)
    a, b = (open_loop_bound(ref, initial_pose=p0, robot=robot, cells=["mse_x"], starts=2, seed=3, max_nfev=5)
            for _ in range(2))
    assert a.per_start == b.per_start


def test_small_speed_limit_against_the_disturbance_is_reported():
    ref, p0, _ = robust_case()
    with pytest.warns(UserWarning, match="wheel_speed_limit"):
        res = open_loop_bound(ref, initial_pose=p0, robot=Robot(wheel_speed_limit=0.05), disturbance="wheel_sine",
                              cells=["mse_theta"], starts=1, max_nfev=3)
    assert "hold still" in res.settings["notes"][0]


@pytest.mark.parametrize(
    "kwargs, exc, match",
    [
        ({"cells": ["mse_z"]}, ValueError, "cells.*mse_z"),
        ({"cells": []}, ValueError, "cells"),
        ({"cells": ["mse_x", "mse_x"]}, ValueError, "cells"),
        ({"cells": 3}, TypeError, "cells"),
        ({"starts": 0}, ValueError, "starts.*0"),
        ({"starts": 1.5}, TypeError, "starts"),
        ({"seed": -1}, ValueError, "seed"),
        ({"max_nfev": 0}, ValueError, "max_nfev"),
        ({"window": "loose"}, ValueError, "window.*loose"),
        ({"robot": "fast"}, TypeError, "robot"),
        ({"robot": Robot(dt=0.05)}, ValueError, "dt"),
        ({"robot": Robot(delay_steps=200)}, ValueError, "delay_steps"),
        ({"initial_pose": (0.0, 1.0)}, ValueError, "initial_pose"),
        ({"disturbance": "wind"}, ValueError, "disturbance"),
        ({"disturbance": np.full((101, 2), np.nan)}, ValueError, "disturbance"),
    ],
)
def test_bad_arguments_name_the_parameter(kwargs, exc, match):
    with pytest.raises(exc, match=match):
        open_loop_bound(short_infinity(), **kwargs)


@pytest.mark.parametrize("a", [0.0, -1.0, math.nan])
def test_bad_accel_limit_is_refused(a):
    with pytest.raises(ValueError, match="wheel_accel_limit"):
        Robot(wheel_accel_limit=a)


@pytest.mark.parametrize("limit", ["wheel_speed_limit", "wheel_accel_limit"])
def test_a_limit_too_wide_for_the_search_is_refused_naming_it(limit, capsys):
    # 1e308 m/s was accepted and ended in SciPy's "array must not contain infs or NaNs" from overflowed sums.
    from fpid_core.cli import main

    ref, p0 = line_case(0.5, 1.0)
    with pytest.raises(ValueError, match=rf"robot.{limit} = 1e\+308 is above 1e\+06; pass None or inf"):
        open_loop_bound(ref, initial_pose=p0, robot=Robot(**{limit: 1e308}), starts=1)
    res = open_loop_bound(ref, initial_pose=p0, robot=Robot(**{limit: math.inf}), starts=1, max_nfev=2)
    assert res.settings["robot"][limit] == "inf"  # JSON-ready
    option = "--" + limit.replace("_", "-")
    assert main(["bound", "--case", "infinity", option, "1e308", "--starts", "1", "--max-nfev", "1"]) == 1
    assert f"robot.{limit} = 1e+308 is above" in capsys.readouterr().err


# ----------------------------------------------------------------------------------------------------- fpid bound


def test_cli_writes_the_table_and_json(tmp_path, capsys):
    from fpid_core.cli import main

    out = tmp_path / "bound.json"
    argv = ["bound", "--case", "star_robust", "--integration", "euler", "--wheel-speed-limit", "1.5",
            "--wheel-accel-limit", "2.5", "--starts", "1", "--max-nfev", "2", "--out", str(out)]
    assert main(argv) == 0
    table = capsys.readouterr().out
    assert "upper/paper" in table and table.count("star_robust") == 3
    # The certified lower end puts star_robust x out of reach on this robot whatever the search's budget.
    assert [line.split()[1] for line in table.splitlines() if "out of reach (proved)" in line] == ["mse_x"]
    data = json.loads(out.read_text())
    case = data["cases"]["star_robust"]
    assert case["lower"]["mse_x"] > case["paper"]["mse_x"] and case["lower_method"]["mse_x"] == "relaxation"
    assert case["settings"]["robot"]["wheel_accel_limit"] == 2.5
    assert case["settings"]["robot"]["integration"] == "euler"
    assert case["ratio"]["mse_x"] == pytest.approx(case["cells"]["mse_x"] / case["paper"]["mse_x"])


@pytest.mark.parametrize("argv, option", [
    (["--starts", "0"], "--starts"),
    (["--seed", "-2"], "--seed"),
    (["--max-nfev", "0"], "--max-nfev"),
    (["--wheel-speed-limit", "-1"], "--wheel-speed-limit"),
    (["--wheel-accel-limit", "nan"], "--wheel-accel-limit"),
])
def test_cli_bad_values_exit_1_naming_the_option(argv, option, capsys):
    from fpid_core.cli import EXIT_ERROR, main

    assert main(["bound", *argv]) == EXIT_ERROR
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and option in err[0]
