"""The wheel-speed disturbance observer of the six-loop controllers (LoopOptions.observer_gain), from Python.

The closed forms (a constant disturbance cancelled after delay + 1 steps, every integration reading inverted
exactly, an undeclared delay fed back) are cpp/tests/test_controllers.cpp's; here: the options checked, the
robot's delay bound by reset() as by a rollout, what the observer buys on the paper's disturbance, records and
configurations, and the generated C's bits.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import fpid_core
from fpid_core import FuzzyPID, Kanayama, PID, Robot
from fpid_core import codegen
from fpid_core.trajectories import ROBUST_START, infinity, lissajous
from fpid_core.tuning import records

from conftest import LOOP_TEST_GAINS, assert_generated_c_same_bits

ROBOT = Robot(wheel_speed_limit=1.5, wheel_accel_limit=2.5)
LAW = (2.0, 30.0, 6.0)  # Kanayama gains that hold the infinity path on ROBOT
PATH = lissajous(1.0, 0.8, 1.0 / 30.0, 1.0 / 20.0, phase=math.pi / 4, duration=30.0)


def _observed(cls=FuzzyPID, n=24, **kw):
    return cls(np.zeros(n), feedforward=True, anti_windup="clamping", kanayama_base=LAW, **kw)


@pytest.mark.parametrize("cls, n", [(FuzzyPID, 24), (PID, 18)])
def test_bad_observer_options_are_refused_naming_the_key(cls, n):
    with pytest.raises(ValueError, match="observer_gain must be <= 1.0, got 1.5"):
        cls(np.zeros(n), observer_gain=1.5)
    with pytest.raises(ValueError, match="observer_gain must be >= 0.0, got -0.1"):
        cls(np.zeros(n), observer_gain=-0.1)
    with pytest.raises(ValueError, match="observer_gain must be finite"):
        cls(np.zeros(n), observer_gain=math.nan)
    with pytest.raises(TypeError, match="observer_lead must be True or False, got 'yes'"):
        cls(np.zeros(n), observer_lead="yes")
    c = cls(np.zeros(n), observer_gain=0.5, observer_lead=True)
    assert (c.observer_gain, c.observer_lead) == (0.5, True)
    assert c._core.loop["observer_gain"] == 0.5 and c._core.loop["observer_lead"]
    assert c.with_gains(np.ones(n)).structure == c.structure
    assert "observer_gain=0.5 observer_lead=True" in repr(c)


def test_the_observer_off_changes_no_bit():
    ref = infinity()
    start = ROBUST_START["infinity"]
    dist = fpid_core.wheel_sine_disturbance(ref.t)
    a = fpid_core.simulate(ref, Kanayama(*LAW), ROBOT, initial_pose=start, disturbance=dist)
    b = fpid_core.simulate(ref, _observed(observer_gain=0.0, observer_lead=True), ROBOT, initial_pose=start,
                           disturbance=dist)
    assert np.array_equal(a.pose, b.pose) and np.array_equal(a.commanded, b.commanded)


def test_the_observer_cancels_the_papers_wheel_disturbance():
    # The infinity robustness case: the law alone leaves the 0.1 sin(2t) on both wheels to its feedback; the
    # observer (lambda = 1 and lead, as the controllers of experiments.toml) gives most of it back before it
    # moves the robot. Judged after the start's transient (the second half), where only the disturbance acts.
    ref = infinity()
    start = ROBUST_START["infinity"]
    dist = fpid_core.wheel_sine_disturbance(ref.t)
    half = len(ref.t) // 2

    def late(ctrl):
        r = fpid_core.simulate(ref, ctrl, ROBOT, initial_pose=start, disturbance=dist)
        assert not r.lost
        return float(np.sqrt(np.mean(np.sum(r.error[half:, :2] ** 2, axis=1))))

    law, observed = late(Kanayama(*LAW)), late(_observed(observer_gain=1.0, observer_lead=True))
    assert observed < 0.25 * law, (observed, law)


def test_reset_binds_the_robots_delay_as_a_rollout_does():
    # Stepping the controller by hand after reset(robot) gives the rollout's commands: the observer's motors
    # know the robot's delay either way.
    robot = Robot(wheel_speed_limit=1.5, wheel_accel_limit=2.5, delay_steps=2, integration="exact")
    ctrl = _observed(observer_gain=1.0)
    sim = fpid_core.simulate(PATH, ctrl, robot, initial_pose=(PATH.x[0], PATH.y[0] + 0.05, PATH.theta[0]))
    ctrl.reset(robot)
    by_hand = [ctrl.step(sim.measured_pose[k], (PATH.x[k], PATH.y[k], PATH.theta[k]), PATH.v[k], PATH.omega[k])
               for k in range(40)]
    np.testing.assert_array_equal(np.array(by_hand), sim.commanded[:40])
    ctrl.reset(Robot(wheel_speed_limit=1.5, wheel_accel_limit=2.5))  # no delay: other commands once it acts
    other = [ctrl.step(sim.measured_pose[k], (PATH.x[k], PATH.y[k], PATH.theta[k]), PATH.v[k], PATH.omega[k])
             for k in range(40)]
    assert not np.array_equal(np.array(other), sim.commanded[:40])


def test_records_and_configurations_carry_the_observer(tmp_path):
    from fpid_core.cli.config import load as load_config

    ctrl = _observed(observer_gain=0.7, observer_lead=True)
    rec = records.controller_settings(ctrl, {})
    assert (rec["observer_gain"], rec["observer_lead"]) == (0.7, True)
    back = records.build_controller(rec, ctrl.gains)
    assert back.structure == ctrl.structure
    # A record written before the observer existed builds the controller without it.
    old = {k: v for k, v in rec.items() if not k.startswith("observer")}
    assert records.build_controller(old, ctrl.gains).observer_gain == 0.0
    path = tmp_path / "c.toml"
    path.write_text('[reference]\npath = "infinity"\n[controller]\nkind = "pid"\nobserver_gain = 0.5\n'
                    f'observer_lead = true\ngains = {[0.0] * 18}\n', encoding="utf-8")
    c = load_config(path).controller()
    assert (c.observer_gain, c.observer_lead) == (0.5, True)


@pytest.mark.parametrize("lead", [False, True])
@pytest.mark.parametrize("robot", [Robot(wheel_speed_limit=0.6, wheel_accel_limit=1.5, delay_steps=2),
                                   Robot(integration="exact", slip=(0.03, 0.0), radius_scale=(1.0, 1.04)),
                                   Robot(integration="euler", wheel_speed_limit=1.0, delay_steps=1)],
                         ids=["limits-delay", "exact-mismatch", "euler-delay"])
@pytest.mark.parametrize("kind, mode", [("fuzzy_pid", "clamping"), ("fuzzy_pid", "none"), ("pid", "clamping")])
def test_generated_c_with_the_observer_gives_the_same_bits(kind, mode, robot, lead):
    cls = FuzzyPID if kind == "fuzzy_pid" else PID
    ctrl = cls(LOOP_TEST_GAINS[kind] * 0.1, feedforward=True, anti_windup=mode, lateral_gain=3.0, kanayama_base=LAW,
               observer_gain=0.6, observer_lead=lead)
    assert_generated_c_same_bits(ctrl, robot, PATH, "obs", {"observer_gain": 0.0})


def test_export_needs_the_robot_the_observer_models():
    with pytest.raises(ValueError, match="disturbance observer models a robot's motors .* pass robot="):
        codegen.export_controller(FuzzyPID(np.zeros(24), observer_gain=1.0), "obs")
