"""fpid_core.simulate_batch: many rollouts on perturbed robots in one core call, against simulate() run by run."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fpid_core import BatchResult, FuzzyPID, Kanayama, Robot, simulate, simulate_batch, trajectories
from fpid_core.rollout.simulate import WINDOWS

REF = trajectories.infinity(duration=12.0)
# Untuned robot-frame fuzzy gains that track (as in test_simulate): feedback on e1 for both wheels, steering on e2, e3.
_B, _S = (1.0, 0.2, -0.2, -0.5), (1.0, 0.2, 0.2, 0.5)
GOOD = np.array([_B, _B, _B, _S, _B, _S]).ravel()
ROBOTS = [
    Robot(),
    Robot(radius_scale=(1.03, 0.98), slip=(0.02, 0.0)),
    Robot(half_track_scale=1.1, delay_steps=2),
    Robot(pose_noise_std=0.01, noise_seed=5, wheel_speed_limit=0.4),
    Robot(wheel_accel_limit=1.0, integration="euler"),
]
POSES = np.array([[0.0, 0.0, 0.0], [0.05, -0.02, 0.1], [-0.1, 0.0, 0.0], [0.0, 0.1, -0.2], [0.02, 0.02, 0.02]])
DISTURBANCES = [None, "wheel_sine", None, 0.05 * np.ones((len(REF.t), 2)), lambda t: 0.02 * np.cos(t)]


@pytest.mark.parametrize("controller", [Kanayama(), FuzzyPID(GOOD)], ids=["kanayama", "fuzzy_pid"])
@pytest.mark.parametrize("threads", [1, 2, None])
def test_every_run_has_the_metrics_simulate_gives_it_bit_for_bit(controller, threads):
    batch = simulate_batch(REF, controller, ROBOTS, POSES, DISTURBANCES, threads=threads)
    assert isinstance(batch, BatchResult) and len(batch) == len(ROBOTS)
    for i, (robot, pose, dist) in enumerate(zip(ROBOTS, POSES, DISTURBANCES)):
        one = simulate(REF, controller, robot, initial_pose=pose, disturbance=dist)
        assert batch.diverged[i] == one.diverged
        for w in WINDOWS:
            for name, value in one.metrics[w].items():
                assert batch.metrics[w][name][i] == value, (i, w, name)
    # The runs really differ: the perturbations reached each one.
    assert len(set(batch.metrics["after_first_update"]["mse_path"].tolist())) == len(ROBOTS)


def test_one_start_pose_for_all_and_no_disturbance_by_default():
    batch = simulate_batch(REF, Kanayama(), ROBOTS[:2])
    for i, robot in enumerate(ROBOTS[:2]):
        assert batch.metrics["all_samples"]["mse_path"][i] == simulate(REF, Kanayama(), robot).metrics["all_samples"]["mse_path"]
    shifted = simulate_batch(REF, Kanayama(), ROBOTS[:2], initial_poses=(0.1, 0.0, 0.0))
    assert shifted.metrics["all_samples"]["mse_path"][0] == \
        simulate(REF, Kanayama(), ROBOTS[0], initial_pose=(0.1, 0.0, 0.0)).metrics["all_samples"]["mse_path"]


def test_a_diverging_run_is_flagged_and_infinite_and_the_others_are_not():
    wild = FuzzyPID(np.full(24, 50.0))  # huge gains: the loop runs away on the delayed robot
    robots = [Robot(), Robot(delay_steps=5)]
    batch = simulate_batch(REF, wild, robots, runaway_bound=10.0)
    single = [simulate(REF, wild, r, runaway_bound=10.0) for r in robots]
    assert batch.diverged.tolist() == [s.diverged for s in single]
    assert any(batch.diverged)
    for i, s in enumerate(single):
        m = batch.metrics["after_first_update"]["mse_x"][i]
        assert (m == math.inf) == s.diverged and m == s.metrics["after_first_update"]["mse_x"]


def test_the_controller_passed_in_is_not_modified():
    c = FuzzyPID(GOOD)
    before = c.gains.copy()
    simulate_batch(REF, c, ROBOTS[:2])
    np.testing.assert_array_equal(c.gains, before)


@pytest.mark.parametrize(
    "kwargs, error, match",
    [
        ({"robots": []}, ValueError, "robots must name at least one robot"),
        ({"robots": Robot()}, TypeError, "robots must be a sequence of fpid_core.Robot"),
        ({"robots": [Robot(), "fast"]}, TypeError, r"robots\[1\] must be a fpid_core.Robot or MujocoRobot, got str"),
        ({"robots": [Robot(), Robot(dt=0.05)]}, ValueError, r"runs\[1\]: .*dt"),
        ({"initial_poses": np.zeros((3, 3))}, ValueError, r"initial_poses must have shape \(3,\) or \(2, 3\)"),
        ({"initial_poses": [[0, 0, 0], [0, math.nan, 0]]}, ValueError, "initial_poses must be finite; row 1"),
        ({"disturbances": [None]}, ValueError, "2 robots, 1 entries"),
        ({"disturbances": np.zeros((2, 10, 2))}, TypeError, "disturbances must be a sequence"),
        ({"disturbances": [None, np.zeros((3, 2))]}, ValueError, "disturbance must have shape"),
        ({"runaway_bound": -1.0}, ValueError, "runaway_bound"),
        ({"threads": 0}, ValueError, "threads must be a positive integer"),
    ],
)
def test_bad_input_is_refused_naming_the_parameter(kwargs, error, match):
    args = {"robots": [Robot(), Robot()], **kwargs}
    with pytest.raises(error, match=match):
        simulate_batch(REF, Kanayama(), **args)
