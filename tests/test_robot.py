"""Robot kinematics (Eq. 19-21) and the actuation / sensing options, against closed forms and numpy."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import fpid_core
from fpid_core import PID, Robot, wheel_sine_disturbance, simulate
from fpid_core.plant import Robot as RobotFromModule


def constant_speed_reference(v_left, v_right, *, n=201, dt=0.1, half_track=0.1, sign=1.0):
    """A reference whose (v, omega) columns ask for constant wheel speeds; the pose columns are unused."""
    v = 0.5 * (v_left + v_right)
    omega = sign * (v_left - v_right) / (2 * half_track)
    t = dt * np.arange(n)
    z = np.zeros(n)
    return SimpleNamespace(t=t, x=z, y=z, theta=z, v=np.full(n, v), omega=np.full(n, omega))


def feedforward_only():
    # Zero feedback gains + feed-forward: commands exactly the reference wheel speeds, whatever the pose.
    return PID(np.zeros(18), feedforward=True)


def eq19_21(x, y, th, v_left, v_right, dt, half_track, sign, integration="heading_first"):
    """One step of Eq. 19-21 written out independently: theta(k) first, then x(k), y(k) along it ("heading_first")
    or along theta(k-1) ("euler")."""
    v = 0.5 * (v_left + v_right)
    th_new = th + sign * (v_left - v_right) * dt / (2 * half_track)
    along = th_new if integration == "heading_first" else th
    return x + v * math.cos(along) * dt, y + v * math.sin(along) * dt, th_new


def euler_loop(p0, v_left, v_right, n, dt, half_track, sign, integration="heading_first"):
    out = np.empty((n, 3))
    x, y, th = p0
    for k in range(n):
        out[k] = x, y, th
        x, y, th = eq19_21(x, y, th, v_left, v_right, dt, half_track, sign, integration)
    return out


def test_robot_is_exported_from_the_package_and_its_module():
    assert fpid_core.Robot is RobotFromModule
    assert Robot().dt == 0.1 and Robot().half_track == 0.1 and Robot().wheel_radius == 0.1
    assert Robot().wheel_sign == "left_minus_right"


@pytest.mark.parametrize("integration", ["heading_first", "euler"])
@pytest.mark.parametrize("sign_name, sign", [("left_minus_right", 1.0), ("standard", -1.0)])
def test_single_step_is_eq_19_to_21(sign_name, sign, integration):
    r = Robot(dt=0.05, half_track=0.15, wheel_sign=sign_name, integration=integration)
    p = np.array([0.3, -1.2, 0.7])
    got = r.step(p, 0.4, -0.1)
    v, th = 0.15, 0.7 + sign * 0.5 * 0.05 / 0.3
    along = th if integration == "heading_first" else 0.7
    want = [0.3 + v * math.cos(along) * 0.05, -1.2 + v * math.sin(along) * 0.05, th]
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-15)


def test_paper_integration_follows_chords_exactly():
    """Under Eq. 19-21 as printed, steering onto the next chord heading and driving its length lands on the
    next sample: the chord reference (Eq. 36) is exactly trackable, which Table 2's tiny MSEs need."""
    ref = fpid_core.trajectories.infinity()
    robot = Robot()
    pose = np.array([ref.x[0], ref.y[0], ref.theta[0]])
    for k in range(len(ref) - 1):
        omega = (ref.theta[k + 1] - pose[2]) / robot.dt
        v = math.hypot(ref.x[k + 1] - ref.x[k], ref.y[k + 1] - ref.y[k]) / robot.dt
        vl, vr = robot.body_to_wheels(v, omega)
        pose = robot.step(pose, float(vl), float(vr))
        np.testing.assert_allclose(pose, [ref.x[k + 1], ref.y[k + 1], ref.theta[k + 1]], rtol=0, atol=1e-9)


@pytest.mark.parametrize("integration", ["heading_first", "euler"])
def test_constant_wheel_speeds_follow_the_discrete_circle_in_closed_form(integration):
    vl, vr, dt, L = 0.3, 0.2, 0.1, 0.1
    robot = Robot(dt=dt, half_track=L, integration=integration)
    p0 = np.array([0.5, -0.25, 0.3])
    res = simulate(constant_speed_reference(vl, vr), feedforward_only(), robot, initial_pose=p0)
    np.testing.assert_allclose(res.commanded, np.tile([vl, vr], (201, 1)), rtol=0, atol=1e-15)
    # Closed form of the Euler recurrence: theta_k = theta_0 + k D, and sum_{i<k} cos(theta_0 + i D) is a
    # telescoping difference of sines over 2 sin(D/2), so the samples lie on a circle of radius
    # rho = v dt / (2 sin(D / 2)). Under "heading_first" every step moves along the heading after it, one D later.
    v, D = 0.5 * (vl + vr), (vl - vr) * dt / (2 * L)
    rho = v * dt / (2 * math.sin(D / 2))
    k = np.arange(201)
    th0 = p0[2] + (D if integration == "heading_first" else 0.0)
    x = p0[0] + rho * (np.sin(th0 + (k - 0.5) * D) - math.sin(th0 - 0.5 * D))
    y = p0[1] - rho * (np.cos(th0 + (k - 0.5) * D) - math.cos(th0 - 0.5 * D))
    np.testing.assert_allclose(res.x, x, rtol=0, atol=1e-12)
    np.testing.assert_allclose(res.y, y, rtol=0, atol=1e-12)
    np.testing.assert_allclose(res.theta, p0[2] + k * D, rtol=0, atol=1e-12)
    np.testing.assert_allclose(res.pose, euler_loop(p0, vl, vr, 201, dt, L, 1.0, integration), rtol=0, atol=1e-12)
    # The discrete radius tends to the continuous L (vL + vR) / (vL - vR) with error O(dt^2).
    radius = L * (vl + vr) / (vl - vr)
    assert rho == pytest.approx(radius * (1 + D**2 / 24), rel=1e-6)
    centre = p0[:2] + rho * np.array([-math.sin(th0 - D / 2), math.cos(th0 - D / 2)])
    np.testing.assert_allclose(np.hypot(res.x - centre[0], res.y - centre[1]), rho, rtol=1e-12)


def test_equal_wheel_speeds_drive_a_straight_line():
    p0 = np.array([1.0, 2.0, -0.4])
    res = simulate(constant_speed_reference(0.2, 0.2), feedforward_only(), Robot(), initial_pose=p0)
    k = np.arange(201)
    np.testing.assert_allclose(res.theta, -0.4, rtol=0, atol=0)
    np.testing.assert_allclose(res.x, 1.0 + 0.2 * 0.1 * k * math.cos(-0.4), rtol=0, atol=1e-12)
    np.testing.assert_allclose(res.y, 2.0 + 0.2 * 0.1 * k * math.sin(-0.4), rtol=0, atol=1e-12)


@pytest.mark.parametrize("sign_name, sign", [("left_minus_right", 1.0), ("standard", -1.0)])
def test_opposite_wheel_speeds_rotate_in_place(sign_name, sign):
    robot = Robot(wheel_sign=sign_name)
    ref = constant_speed_reference(0.1, -0.1, sign=sign)
    res = simulate(ref, feedforward_only(), robot, initial_pose=(0.5, 0.5, 0.0))
    np.testing.assert_allclose(res.commanded, np.tile([0.1, -0.1], (201, 1)), rtol=0, atol=1e-15)
    np.testing.assert_allclose(res.pose[:, :2], 0.5, rtol=0, atol=0)
    np.testing.assert_allclose(res.theta, sign * np.arange(201) * 0.2 * 0.1 / 0.2, rtol=0, atol=1e-12)


def test_standard_sign_mirrors_the_heading_for_the_same_wheel_speeds():
    p = np.array([0.0, 0.0, 0.2])
    a = Robot(wheel_sign="left_minus_right", integration="euler").step(p, 0.3, 0.1)
    b = Robot(wheel_sign="standard", integration="euler").step(p, 0.3, 0.1)
    assert a[0] == b[0] and a[1] == b[1]
    assert a[2] - 0.2 == pytest.approx(-(b[2] - 0.2), abs=1e-15)
    # Under Eq. 19-21 as printed the position moves along the new heading, so it mirrors too.
    a = Robot(wheel_sign="left_minus_right").step(p, 0.3, 0.1)
    b = Robot(wheel_sign="standard").step(p, 0.3, 0.1)
    assert a[2] - 0.2 == pytest.approx(-(b[2] - 0.2), abs=1e-15)
    np.testing.assert_allclose(a[:2], 0.2 * 0.1 * np.array([math.cos(a[2]), math.sin(a[2])]), atol=1e-15)
    np.testing.assert_allclose(b[:2], 0.2 * 0.1 * np.array([math.cos(b[2]), math.sin(b[2])]), atol=1e-15)


def test_saturation_clips_and_is_reported():
    robot = Robot(wheel_speed_limit=0.25)
    res = simulate(constant_speed_reference(0.3, 0.2), feedforward_only(), robot)
    np.testing.assert_array_equal(res.commanded[:, 0], 0.3)
    np.testing.assert_array_equal(res.applied, np.tile([0.25, 0.2], (201, 1)))
    assert res.saturated.all()
    assert res.metrics["after_first_update"]["saturated_fraction"] == 1.0
    np.testing.assert_allclose(res.pose, euler_loop((0, 0, 0), 0.25, 0.2, 201, 0.1, 0.1, 1.0), atol=1e-12)
    below = simulate(constant_speed_reference(0.2, 0.1), feedforward_only(), robot)
    assert not below.saturated.any() and below.metrics["all_samples"]["saturated_fraction"] == 0.0


def motor_chain(commands, dt, accel_limit, speed_limit):
    """The motor speeds a rate- and speed-limited wheel holds, written out step by step (starts at rest)."""
    m, out = np.zeros(2), []
    for u in commands:
        step = np.clip(u - m, -accel_limit * dt, accel_limit * dt)
        m = np.clip(m + step, -speed_limit, speed_limit)
        out.append(m.copy())
    return np.array(out)


def test_acceleration_limit_ramps_from_rest_and_follows_the_motor_chain():
    ref = constant_speed_reference(0.3, 0.2)
    # A command that jumps and chatters: the limited motor must ramp and smooth it.
    ref.v = ref.v * (1 + 0.5 * np.sign(np.sin(0.7 * np.arange(201))))
    robot = Robot(wheel_accel_limit=1.0, wheel_speed_limit=0.4)
    res = simulate(ref, feedforward_only(), robot)
    want = motor_chain(res.commanded, 0.1, 1.0, 0.4)
    np.testing.assert_array_equal(res.applied, want)
    # From rest, one step moves a wheel by at most a dt = 0.1 m/s.
    np.testing.assert_allclose(res.applied[0], [0.1, 0.1], rtol=0, atol=1e-15)
    assert np.max(np.abs(np.diff(res.applied, axis=0))) <= 0.1 + 1e-15
    assert np.max(np.abs(res.applied)) <= 0.4
    assert res.saturated[0] and res.metrics["all_samples"]["saturated_fraction"] > 0.1
    unlimited = simulate(ref, feedforward_only(), Robot())
    np.testing.assert_array_equal(unlimited.applied, unlimited.commanded)
    assert not unlimited.saturated.any()


def test_command_metrics_report_the_peak_speed_and_acceleration():
    ref = constant_speed_reference(0.3, 0.2)
    res = simulate(ref, feedforward_only(), Robot())
    m = res.metrics["all_samples"]
    # Constant commands (0.3, 0.2) from rest: the only change is the first step's jump.
    assert m["max_wheel_speed"] == pytest.approx(0.3, abs=1e-15)
    assert m["max_wheel_accel"] == pytest.approx(0.3 / 0.1, rel=1e-12)
    assert res.metrics["after_first_update"]["max_wheel_accel"] == pytest.approx(0.0, abs=1e-12)


def test_delay_shifts_the_applied_commands_and_starts_at_rest():
    ref = constant_speed_reference(0.3, 0.2)
    ref.v = ref.v * (1 + 0.01 * np.arange(201))  # a changing command shows the shift
    res = simulate(ref, feedforward_only(), Robot(delay_steps=3))
    np.testing.assert_array_equal(res.applied[:3], 0.0)
    np.testing.assert_array_equal(res.applied[3:], res.commanded[:-3])
    np.testing.assert_array_equal(res.pose[:4], 0.0)


def test_slip_and_radius_mismatch_scale_each_wheel():
    robot = Robot(slip=(0.1, 0.0), radius_scale=(1.0, 1.2))
    res = simulate(constant_speed_reference(0.3, 0.2), feedforward_only(), robot)
    np.testing.assert_allclose(res.applied, np.tile([0.3 * 0.9, 0.2 * 1.2], (201, 1)), rtol=1e-15)
    np.testing.assert_allclose(res.pose, euler_loop((0, 0, 0), 0.27, 0.24, 201, 0.1, 0.1, 1.0), atol=1e-12)


def test_half_track_mismatch_turns_the_plant_with_the_true_track_and_the_controller_with_the_nominal():
    # The controller maps the reference's (v, omega) to wheels with the nominal L = 0.1: the commands are the
    # nominal robot's. The plant turns with the true L = 0.1 * 1.5, so it drives the wider circle of that track.
    ref = constant_speed_reference(0.3, 0.2)
    nominal = simulate(ref, feedforward_only(), Robot())
    wide = simulate(ref, feedforward_only(), Robot(half_track_scale=1.5))
    np.testing.assert_array_equal(wide.commanded, nominal.commanded)
    np.testing.assert_allclose(wide.pose, euler_loop((0, 0, 0), 0.3, 0.2, 201, 0.1, 0.15, 1.0), atol=1e-12)
    assert not np.allclose(wide.pose, nominal.pose, atol=1e-3)
    step = Robot(half_track_scale=2.0).step((0, 0, 0), 0.1, -0.1)
    np.testing.assert_allclose(step, eq19_21(0, 0, 0, 0.1, -0.1, 0.1, 0.2, 1.0), rtol=0, atol=1e-15)


def test_paper_disturbance_is_added_to_both_wheels_after_the_controller():
    t = 0.1 * np.arange(201)
    d = wheel_sine_disturbance(t)
    assert d.shape == (201, 2)
    # The C library's sin, element by element: the disturbance must not depend on numpy's SIMD kernels.
    np.testing.assert_array_equal(d[:, 0], 0.1 * np.array([math.sin(2 * x) for x in t]))
    np.testing.assert_array_equal(d[:, 0], d[:, 1])
    assert Robot.wheel_sine_disturbance is wheel_sine_disturbance
    ref = constant_speed_reference(0.3, 0.2)
    res = simulate(ref, feedforward_only(), Robot(), disturbance="wheel_sine")
    np.testing.assert_allclose(res.applied, res.commanded + d, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(simulate(ref, feedforward_only(), disturbance=wheel_sine_disturbance).pose, res.pose)
    # Equal on both wheels it leaves the heading alone.
    np.testing.assert_allclose(res.theta, simulate(ref, feedforward_only()).theta, rtol=0, atol=1e-12)
    # A per-wheel array is applied as given.
    own = np.column_stack([np.full(201, 0.05), np.zeros(201)])
    res2 = simulate(ref, feedforward_only(), disturbance=own)
    np.testing.assert_allclose(res2.applied, res2.commanded + own, rtol=0, atol=1e-15)


def test_pose_noise_reaches_the_controller_only_and_is_seeded():
    ref = constant_speed_reference(0.3, 0.2, n=2001)
    clean = simulate(ref, feedforward_only(), Robot())
    noisy = simulate(ref, feedforward_only(), Robot(pose_noise_std=(0.01, 0.02, 0.03), noise_seed=7))
    # A feed-forward-only controller ignores the pose, so the true trajectory is untouched.
    np.testing.assert_array_equal(noisy.pose, clean.pose)
    noise = noisy.measured_pose - noisy.pose
    np.testing.assert_allclose(noise.std(axis=0), [0.01, 0.02, 0.03], rtol=0.1)
    assert np.all(np.abs(noise.mean(axis=0)) < 4 * np.array([0.01, 0.02, 0.03]) / math.sqrt(2001))
    # Uncorrelated across coordinates and in time.
    c = np.corrcoef(np.column_stack([noise, np.roll(noise[:, 0], 1)]).T)
    assert np.all(np.abs(c[np.triu_indices(4, 1)]) < 0.1)
    again = simulate(ref, feedforward_only(), Robot(pose_noise_std=(0.01, 0.02, 0.03), noise_seed=7))
    np.testing.assert_array_equal(again.measured_pose, noisy.measured_pose)
    other = simulate(ref, feedforward_only(), Robot(pose_noise_std=(0.01, 0.02, 0.03), noise_seed=8))
    assert not np.array_equal(other.measured_pose, noisy.measured_pose)
    np.testing.assert_array_equal(clean.measured_pose, clean.pose)


def test_wheel_angular_speed_uses_the_radius():
    res = simulate(constant_speed_reference(0.3, 0.2), feedforward_only(), Robot(wheel_radius=0.05))
    np.testing.assert_allclose(res.wheel_angular_speed, res.applied / 0.05)


def test_body_to_wheels_inverts_the_model():
    for sign in ("left_minus_right", "standard"):
        r = Robot(wheel_sign=sign)
        vl, vr = r.body_to_wheels(0.3, 1.5)
        p = r.step((0, 0, 0), float(vl), float(vr))
        assert p[2] == pytest.approx(1.5 * r.dt, abs=1e-15)
        assert np.hypot(p[0], p[1]) == pytest.approx(0.3 * r.dt, abs=1e-15)
        assert math.atan2(p[1], p[0]) == pytest.approx(p[2], abs=1e-12)  # along the new heading


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"dt": 0.0}, "dt must be finite and > 0"),
        ({"dt": -0.1}, "dt must be finite and > 0"),
        ({"dt": math.nan}, "dt must be finite and > 0"),
        ({"half_track": 0.0}, "half_track must be finite and > 0"),
        ({"half_track": -1.0}, "half_track must be finite and > 0"),
        ({"wheel_radius": 0.0}, "wheel_radius must be finite and > 0"),
        ({"wheel_sign": "left"}, "wheel_sign must be one of left_minus_right, standard"),
        ({"wheel_speed_limit": 0.0}, "wheel_speed_limit must be > 0"),
        ({"wheel_accel_limit": 0.0}, "wheel_accel_limit must be > 0"),
        ({"wheel_accel_limit": -2.5}, "wheel_accel_limit must be > 0"),
        ({"wheel_accel_limit": math.nan}, "wheel_accel_limit must be > 0"),
        ({"delay_steps": -1}, "delay_steps must be >= 0"),
        ({"slip": (0.0, 1.0)}, r"slip must be in \[0, 1\)"),
        ({"slip": (0.0, 0.1, 0.2)}, "slip must have 2 values"),
        ({"radius_scale": (1.0, 0.0)}, "radius_scale must be finite and > 0"),
        ({"half_track_scale": 0.0}, "half_track_scale must be finite and > 0"),
        ({"half_track_scale": math.inf}, "half_track_scale must be finite and > 0"),
        ({"pose_noise_std": -0.1}, "pose_noise_std must be finite and >= 0"),
        ({"noise_seed": -3}, "noise_seed must be >= 0"),
    ],
)
def test_bad_robot_parameters_raise_value_error(kwargs, match):
    with pytest.raises(ValueError, match=match):
        Robot(**kwargs)


@pytest.mark.parametrize(
    "kwargs, match",
    [({"dt": "0.1"}, "dt must be a number"), ({"delay_steps": 1.5}, "delay_steps must be an integer")],
)
def test_wrong_robot_parameter_types_raise_type_error(kwargs, match):
    with pytest.raises(TypeError, match=match):
        Robot(**kwargs)


def test_step_rejects_bad_pose():
    with pytest.raises(ValueError, match="pose must be finite"):
        Robot().step((0.0, math.nan, 0.0), 0.1, 0.1)
    with pytest.raises(ValueError, match=r"pose must be \(x, y, theta\)"):
        Robot().step((0.0, 0.0), 0.1, 0.1)
    with pytest.raises(ValueError, match="wheel speeds must be finite"):
        Robot().step((0.0, 0.0, 0.0), math.inf, 0.1)


def test_robot_options_normalise_replace_and_pickle():
    import dataclasses
    import pickle

    r = Robot(slip=0.1, radius_scale=1.1, pose_noise_std=0.01)
    assert r.slip == (0.1, 0.1) and r.radius_scale == (1.1, 1.1) and r.pose_noise_std == (0.01, 0.01, 0.01)
    assert dataclasses.replace(r, dt=0.05).dt == 0.05
    assert pickle.loads(pickle.dumps(r)) == r
    with pytest.raises(ValueError, match="dt must be finite and > 0"):
        dataclasses.replace(r, dt=0.0)


_f = st.floats(-10, 10, allow_nan=False)


@settings(max_examples=200, deadline=None)
@given(x=_f, y=_f, th=st.floats(-50, 50), vl=_f, vr=_f, dt=st.floats(1e-3, 1.0), L=st.floats(0.01, 1.0),
       sign=st.sampled_from(["left_minus_right", "standard"]), integration=st.sampled_from(["heading_first", "euler"]))  # fmt: skip
def test_step_matches_eq_19_to_21_for_any_input(x, y, th, vl, vr, dt, L, sign, integration):
    got = Robot(dt=dt, half_track=L, wheel_sign=sign, integration=integration).step((x, y, th), vl, vr)
    want = eq19_21(x, y, th, vl, vr, dt, L, 1.0 if sign == "left_minus_right" else -1.0, integration)
    np.testing.assert_allclose(got, want, rtol=1e-14, atol=1e-14)
