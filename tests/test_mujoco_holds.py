"""The default recipe's controller on dynamic plants it was never tuned on, next to Kanayama's law (issue 29).

Both are tuned by the ``default`` recipe on the kinematic limited robot, then judged on MuJoCo robots standing
for it (``MujocoRobot.matching``) with other masses, friction coefficients and torque limits. The set below was
written down before anything was run on it, and no choice of the recipe was made on a dynamic plant.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import fpid_core
from fpid_core import Robot, tune
from fpid_core.trajectories import from_waypoints
from fpid_core.tuning.correction import HOLD_RATIO, HOLD_SLACK

pytest.importorskip("mujoco", reason="MuJoCo is not installed (pip install 'fpid[physics]')")
from fpid_core.plant import MujocoRobot  # noqa: E402

ROBOT = Robot(wheel_speed_limit=1.0, wheel_accel_limit=2.0)
PATH = from_waypoints([(0, 0), (1.0, 1.0), (2.0, 0.0), (3.0, 1.0)], 0.2)
# (chassis mass [kg], friction, motor torque limit [N m]): light and heavy, slippery and grippy, weak and strong.
PLANTS = [(2.5, 1.2, 0.9), (6.0, 0.4, 0.9), (2.5, 0.4, 0.35), (6.0, 1.2, 0.35)]


@pytest.fixture(scope="module")
def pair():
    # The tuning's own quality check may warn on this short path (first run: the fuzzy PID halves a 5 cm
    # offset in 6.1 s, above a quarter of the 22 s path); that is tune's business, judged in tests/test_recipe.py.
    # Here the warnings are kept on the result and the plants alone are judged.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        fuzzy = tune(PATH, robot=ROBOT, seed=0, threads=1, progress=False)
    kanayama = tune(PATH, "kanayama", robot=ROBOT, seed=0, threads=1, progress=False, compare_baseline=False)
    return fuzzy, kanayama


def _late(result, plant):
    sim = fpid_core.simulate(PATH, result.controller(), plant)
    keep = sim.t >= sim.t[0] + 8.0
    return float(np.sqrt(np.mean(np.sum(sim.error[keep, :2] ** 2, axis=1)))), sim


@pytest.mark.parametrize("mass, friction, torque", PLANTS)
def test_the_default_controller_holds_on_dynamic_plants_as_well_as_kanayama(pair, mass, friction, torque):
    fuzzy, kanayama = pair
    plant = MujocoRobot.matching(ROBOT, body_mass=mass, friction=friction, motor_torque=torque)
    mine, sim = _late(fuzzy, plant)
    theirs, _ = _late(kanayama, plant)
    print(f"mass {mass} kg, friction {friction}, torque {torque} N m: fuzzy PID {100 * mine:.2f} cm, "
          f"Kanayama {100 * theirs:.2f} cm (correction {fuzzy.settings['kanayama_base_tuning']['correction']})")
    assert not sim.diverged and not sim.lost
    assert mine <= HOLD_RATIO * theirs + HOLD_SLACK
