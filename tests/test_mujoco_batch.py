"""fpid_core.simulate_batch on dynamic robots (issue 29): each run is simulate()'s on its MujocoRobot, bit for bit;
kinematic and dynamic robots are not mixed in one batch."""

from __future__ import annotations

import numpy as np
import pytest

from fpid_core import Kanayama, Robot, simulate, simulate_batch, trajectories
from fpid_core.plant import MujocoRobot
from fpid_core.rollout.simulate import WINDOWS

pytest.importorskip("mujoco", reason="MuJoCo is not installed (pip install 'fpid[physics]')")

REF = trajectories.infinity(duration=8.0)
ROBOTS = [MujocoRobot(), MujocoRobot(friction=0.05, motor_torque=0.1), MujocoRobot(body_mass=8.0, wheel_speed_limit=0.1)]
POSES = np.array([[0.0, 0.0, 0.0], [0.05, -0.02, 0.1], [0.0, 0.1, -0.2]])
DISTURBANCES = [None, "wheel_sine", lambda t: 0.02 * np.cos(t)]


def test_every_dynamic_run_has_the_metrics_simulate_gives_it_bit_for_bit():
    batch = simulate_batch(REF, Kanayama(), ROBOTS, POSES, DISTURBANCES)
    assert batch.robots == tuple(ROBOTS) and len(batch) == 3
    for i, (robot, pose, dist) in enumerate(zip(ROBOTS, POSES, DISTURBANCES)):
        one = simulate(REF, Kanayama(), robot, initial_pose=pose, disturbance=dist)
        assert batch.diverged[i] == one.diverged and batch.lost[i] == one.lost
        for w in WINDOWS:
            assert set(batch.metrics[w]) == set(one.metrics[w])
            for name, value in one.metrics[w].items():
                assert batch.metrics[w][name][i] == value, (i, w, name)
    assert len(set(batch.metrics["after_first_update"]["mse_path"].tolist())) == 3


def test_a_dynamic_batch_reads_as_a_kinematic_one():
    dyn = simulate_batch(REF, Kanayama(), ROBOTS[:1])
    kin = simulate_batch(REF, Kanayama(), [Robot()])
    assert dyn.diverged.dtype == kin.diverged.dtype and dyn.lost.dtype == kin.lost.dtype
    for w in WINDOWS:
        assert {k: v.dtype for k, v in dyn.metrics[w].items()} == {k: v.dtype for k, v in kin.metrics[w].items()}
    # a window's metrics are found under the 0.1 name too, as for a kinematic batch
    assert dyn.metrics.keys() == kin.metrics.keys()


def test_a_diverging_dynamic_run_is_flagged_and_the_others_are_not():
    # the second starts beyond a runaway bound (on x, y and the heading) the path itself stays inside
    batch = simulate_batch(REF, Kanayama(), ROBOTS[:2], initial_poses=[(0.75, 0.0, 1.57), (9.0, 0.0, 0.0)],
                           runaway_bound=8.0)
    assert batch.diverged.tolist() == [False, True] and batch.lost.tolist() == [False, True]
    assert np.isinf(batch.metrics["after_first_update"]["mse_path"][1])


@pytest.mark.parametrize("robots, first", [([MujocoRobot(), Robot()], 1), ([Robot(), Robot(), MujocoRobot()], 2)])
def test_kinematic_and_dynamic_robots_are_not_mixed(robots, first):
    with pytest.raises(TypeError, match=rf"robots\[{first}\].*not both"):
        simulate_batch(REF, Kanayama(), robots)


def test_bad_dynamic_batches_are_refused_before_any_rollout():
    with pytest.raises(TypeError, match="sequence"):
        simulate_batch(REF, Kanayama(), MujocoRobot())
    with pytest.raises(TypeError, match=r"robots\[1\]"):
        simulate_batch(REF, Kanayama(), [MujocoRobot(), "robot"])
    with pytest.raises(ValueError, match="dt"):
        simulate_batch(REF, Kanayama(), [MujocoRobot(dt=0.05, timestep=0.001)])
    with pytest.raises(TypeError, match="controller"):
        simulate_batch(REF, "kanayama", [MujocoRobot()])
    with pytest.raises(ValueError, match="one entry per robot"):
        simulate_batch(REF, Kanayama(), ROBOTS, disturbances=[None])
