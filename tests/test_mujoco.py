"""The MuJoCo differential-drive plant (fpid_core.plant.mujoco): it agrees with the kinematic robot where physics
should, departs from it as torque or friction shrink, refuses non-physical parameters and is deterministic."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import fpid_core
from fpid_core import Kanayama, Robot, simulate
from fpid_core.plant import MujocoRobot

pytest.importorskip("mujoco", reason="MuJoCo is not installed (pip install 'fpid[physics]')")

# Measured (docs/physics.md): closed loop 2.8 mm, open loop 14.7 mm over the 100 s below.
CLOSED_LOOP_MM = 5.0
OPEN_LOOP_MM = 25.0


@pytest.fixture(scope="module")
def path():
    ref = fpid_core.trajectories.infinity()
    return ref, (ref.x[0], ref.y[0], ref.theta[0])


def _kanayama():
    return Kanayama(2.0, 30.0, 6.0)


def _gap(a, b) -> float:
    """Largest distance between two position records [m]."""
    return float(np.max(np.hypot(*(a.pose[:, :2] - b.pose[:, :2]).T)))


@pytest.fixture(scope="module")
def kinematic(path):
    ref, p0 = path
    return simulate(ref, _kanayama(), Robot(), initial_pose=p0)


@pytest.fixture(scope="module")
def dynamic(path):
    ref, p0 = path
    return simulate(ref, _kanayama(), MujocoRobot(), initial_pose=p0)


def test_closed_loop_follows_the_kinematic_robot(kinematic, dynamic):
    assert type(dynamic) is type(kinematic)
    assert dynamic.pose.shape == kinematic.pose.shape and not dynamic.diverged and not dynamic.lost
    assert _gap(dynamic, kinematic) < CLOSED_LOOP_MM * 1e-3
    # the wheels drove what was commanded, to within 1 cm/s once moving
    assert np.max(np.abs(dynamic.applied[10:-1] - dynamic.commanded[10:-1])) < 0.01
    m = dynamic.metrics["after_first_update"]
    assert set(m) == set(kinematic.metrics["after_first_update"])
    assert m["mse_path"] == pytest.approx(m["mse_x"] + m["mse_y"] + m["mse_theta"])
    assert np.sqrt(m["mse_x"]) < 5e-3 and np.sqrt(m["mse_y"]) < 5e-3


def test_open_loop_follows_the_kinematic_robot():
    robot = MujocoRobot()
    kin = robot.kinematic
    run = robot.start((0.0, 0.0, 0.3))
    p, pk, gap = run.pose(), np.array([0.0, 0.0, 0.3]), 0.0
    for k in range(1000):
        s = 0.03 * np.sin(0.005 * k)
        p, _, _, failure = run.step(0.1 + s, 0.1 - s)
        assert failure is None
        pk = kin.step(pk, 0.1 + s, 0.1 - s)
        gap = max(gap, float(np.hypot(*(p[:2] - pk[:2]))))
    assert gap < OPEN_LOOP_MM * 1e-3
    assert abs(p[2] - pk[2]) < 0.02


@pytest.mark.parametrize("weaker", [{"motor_torque": (0.3, 0.05)}, {"friction": (0.2, 0.02)}])
def test_the_gap_grows_as_torque_or_friction_shrinks(path, kinematic, dynamic, weaker):
    ref, p0 = path
    (name, (mid, low)), = weaker.items()
    gaps = [_gap(dynamic, kinematic)]
    for value in (mid, low):
        gaps.append(_gap(simulate(ref, _kanayama(), MujocoRobot(**{name: value}), initial_pose=p0), kinematic))
    assert gaps[0] < gaps[1] < gaps[2], gaps
    assert gaps[2] > 5 * gaps[0]


def test_a_weak_motor_saturates(path):
    _, p0 = path
    short = fpid_core.trajectories.infinity(duration=10.0)
    res = simulate(short, _kanayama(), MujocoRobot(motor_torque=0.05), initial_pose=p0)
    assert res.saturated.mean() > 0.3
    assert res.metrics["all_samples"]["saturated_fraction"] == pytest.approx(res.saturated.mean())


@pytest.mark.parametrize("key, value", [
    ("body_mass", 0.0), ("body_mass", -1.0), ("wheel_mass", 0.0), ("friction", 0.0), ("friction", -0.5),
    ("wheel_radius", 0.0), ("half_track", -0.1), ("motor_torque", 0.0), ("motor_gain", -1.0),
    ("caster_friction", -0.1), ("timestep", 0.003), ("body_mass", float("nan")), ("wheel_speed_limit", 0.0),
    ("body_inertia", (0.01, 0.01, 1.0)), ("body_inertia", (0.01, 0.0, 0.01)), ("com_offset", 0.01),
    ("caster_radius", 0.2),
])
def test_non_physical_parameters_are_refused(key, value):
    with pytest.raises(ValueError, match=key) as info:
        MujocoRobot(**{key: value})
    assert "got" in str(info.value)


def test_a_timestep_that_divides_dt_is_accepted():
    assert MujocoRobot(dt=0.05, timestep=0.001).substeps == 50


def test_the_reference_must_match_dt(path):
    ref, p0 = path
    with pytest.raises(ValueError, match="dt"):
        simulate(ref, _kanayama(), MujocoRobot(dt=0.05, timestep=0.001), initial_pose=p0)


def test_same_inputs_same_bits(path, dynamic):
    ref, p0 = path
    again = simulate(ref, _kanayama(), MujocoRobot(), initial_pose=p0, disturbance=None)
    for name in ("pose", "error", "commanded", "applied", "saturated"):
        np.testing.assert_array_equal(getattr(again, name), getattr(dynamic, name))
    assert again.metrics == dynamic.metrics
    # a robot that crossed a pickle (a Dask worker) builds the same model
    robot = pickle.loads(pickle.dumps(MujocoRobot()))
    np.testing.assert_array_equal(simulate(ref, _kanayama(), robot, initial_pose=p0).pose, dynamic.pose)


def test_the_disturbance_reaches_the_wheels(path, dynamic):
    ref, p0 = path
    res = simulate(ref, _kanayama(), MujocoRobot(), initial_pose=p0, disturbance="wheel_sine")
    assert not res.lost and _gap(res, dynamic) > 1e-4


def test_the_controller_is_not_modified(path):
    ref, p0 = path
    c = _kanayama()
    before = c.step(p0, p0, 0.1, 0.0)
    simulate(ref, c, MujocoRobot(), initial_pose=p0)
    assert c.step(p0, p0, 0.1, 0.0) == before


def test_a_runaway_is_flagged_not_silent(path):
    ref, p0 = path
    res = simulate(ref, _kanayama(), MujocoRobot(), initial_pose=p0, runaway_bound=0.9)
    assert res.diverged and res.lost and res.diverged_at == res.pose.shape[0]
    assert np.isinf(res.metrics["after_first_update"]["mse_path"])


def test_wheel_sign_standard_turns_the_same_way(path):
    ref, p0 = path
    std = Robot(wheel_sign="standard")
    kin = simulate(ref, _kanayama(), std, initial_pose=p0)
    dyn = simulate(ref, _kanayama(), MujocoRobot(wheel_sign="standard"), initial_pose=p0)
    assert _gap(dyn, kin) < CLOSED_LOOP_MM * 1e-3


def test_a_configuration_runs_fpid_simulate_on_the_mujoco_robot_and_fpid_tune_refuses_it(tmp_path, capsys):
    import json

    from fpid_core.cli.main import main

    cfg = tmp_path / "m.toml"
    text = ('[reference]\npath = "circle"\nradius = 1.0\nspeed = 0.2\nduration = 6.0\n[robot]\nplant = "mujoco"\n'
            'motor_torque = 1.0\n[controller]\nkind = "kanayama"\ngains = [2.0, 30.0, 6.0]\n')
    cfg.write_text(text)
    assert main(["simulate", str(cfg), "--out", str(tmp_path / "s"), "--no-plots"]) == 0
    run = json.loads((tmp_path / "s" / "simulation.json").read_text())["runs"]["circle"]
    same = simulate(fpid_core.trajectories.circle(1.0, 0.2, duration=6.0), Kanayama(2.0, 30.0, 6.0),
                    MujocoRobot(motor_torque=1.0))
    assert run["metrics"]["after_first_update"]["mse_path"] == same.metrics["after_first_update"]["mse_path"]
    assert main(["tune", str(cfg), "--out", str(tmp_path / "t")]) != 0
    assert "fpid tune tunes on the kinematic robot" in capsys.readouterr().err
    cfg.write_text(text.replace('plant = "mujoco"', 'plant = "rigid"'))
    assert main(["simulate", str(cfg), "--out", str(tmp_path / "s2")]) != 0
    assert 'unknown plant "rigid" (expected one of kinematic, mujoco)' in capsys.readouterr().err
    cfg.write_text(text.replace("motor_torque = 1.0", "mass = 3.0"))
    assert main(["simulate", str(cfg), "--out", str(tmp_path / "s3")]) != 0
    assert 'mass: unknown key for plant = "mujoco"' in capsys.readouterr().err


def test_the_dynamic_robot_that_stands_for_a_kinematic_one():
    limited = Robot(wheel_speed_limit=1.5, wheel_accel_limit=2.5, half_track=0.12, wheel_sign="standard")
    plant = MujocoRobot.matching(limited, friction=0.5)
    assert (plant.dt, plant.half_track, plant.wheel_radius, plant.wheel_sign, plant.wheel_speed_limit) == \
        (0.1, 0.12, 0.1, "standard", 1.5)
    assert plant.friction == 0.5
    # the torque that accelerates chassis and wheels (4 + 2 x 0.3 kg, spin inertia 0.0015 kg m^2) at 2.5 m/s^2
    assert plant.motor_torque == pytest.approx(2.5 * (4.6 * 0.1 / 2 + 0.0015 / 0.1))
    assert MujocoRobot.matching(limited, motor_torque=1.0).motor_torque == 1.0
    assert MujocoRobot.matching(Robot()).motor_torque == MujocoRobot().motor_torque
    # heavier chassis, more torque for the same acceleration
    assert MujocoRobot.matching(limited, body_mass=8.0).motor_torque > plant.motor_torque


@pytest.mark.parametrize("robot, keywords, error, match", [
    (Robot(delay_steps=1), {}, ValueError, r"does not model the kinematic robot's delay_steps \(robot.delay_steps = 1\)"),
    (Robot(slip=(0.1, 0.0)), {}, ValueError, "slip"),
    (Robot(pose_noise_std=0.01), {}, ValueError, "pose_noise_std"),
    (Robot(), {"half_track": 0.2}, TypeError, r"half_track is the kinematic robot's .*: set it there"),
    (Robot(), {"fricton": 1.0}, TypeError, r"no parameter 'fricton'; did you mean 'friction'\?"),
    (Robot(), {"friction": 0.0}, ValueError, "friction must be > 0, got 0.0"),
    (MujocoRobot(), {}, TypeError, "robot must be a fpid_core.Robot"),
])
def test_a_kinematic_robot_the_dynamic_plant_cannot_stand_for_is_refused(robot, keywords, error, match):
    with pytest.raises(error, match=match):
        MujocoRobot.matching(robot, **keywords)


def test_a_robot_that_flips_is_a_diverged_run_not_a_result(path):
    ref, p0 = path
    # a light chassis on strong, stiff motors told to jump to 3 m/s: it rears up about its axle and goes over
    wild = MujocoRobot(body_mass=0.2, motor_torque=20.0, motor_gain=200.0, friction=2.0)
    res = simulate(ref, _kanayama(), wild, initial_pose=p0, disturbance=np.full(len(ref.t), 3.0))
    assert res.diverged and res.lost and res.diverged_at is not None and res.diverged_at < len(ref.t) - 1
    assert res.pose.shape[0] == res.diverged_at
    assert all(np.isinf(res.metrics[w]["mse_path"]) for w in ("after_first_update", "all_samples"))
    # the same in a batch, beside a run that tracks
    batch = fpid_core.simulate_batch(ref, _kanayama(), [MujocoRobot(), wild], initial_poses=p0,
                                     disturbances=[None, np.full(len(ref.t), 3.0)])
    assert batch.diverged.tolist() == [False, True] and batch.lost.tolist() == [False, True]
