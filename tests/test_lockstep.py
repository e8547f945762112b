"""Lockstep population rollouts against the one-by-one path, bit for bit, from Python.

A PopulationCost of a fuzzy PID whose six blocks share one grid FLC steps the rollouts of a block of rows together
(the core's rollout/lockstep.cpp); ``FPID_LOCKSTEP=off`` (read at every call) forces one row at a time, the path
before lockstep. Compared as raw bytes, on every option of the loop, scenario robots, rows that diverge or lose
the path early, threads 1, 2 and 4, and tuned FLCs (each row its own fuzzy system, the rows' inferences still in
one call per sample). cpp/tests/test_lockstep.cpp does the same in C++, on every kernel set.
"""

from __future__ import annotations

import numpy as np
import pytest

from fpid_core import FuzzyPID, PopulationCost, Robot, Scenario
from fpid_core.fuzzy import Type2FIS, paper_flc
from fpid_core.trajectories import ROBUST_START, infinity, star
from fpid_core.tuning.fis_tuning import default_tunable

THREADS = (1, 2, 4)


def rows(n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    g = rng.uniform(-3, 3, size=(n, 24))
    g[:, 0::4] = np.abs(g[:, 0::4])
    g[3] *= 1e8  # diverges within a few samples
    g[7] *= 30  # loses the path
    g[9] = 0.0
    return g


def scenarios() -> list[Scenario]:
    ref = infinity(duration=12.0)
    limited = Robot(wheel_speed_limit=0.6, wheel_accel_limit=2.0, delay_steps=2, slip=(0.05, 0.0),
                    pose_noise_std=(0.01, 0.01, 0.02), noise_seed=5, integration="euler")
    return [
        Scenario(ref),
        Scenario(ref.with_initial_pose(ROBUST_START["infinity"]), disturbance="wheel_sine", weight=0.5),
        Scenario(star(duration=8.0), robot=limited, weight=2.0),
        Scenario(infinity(duration=3.0), weight=0.0),
    ]


def both(cost: PopulationCost, x: np.ndarray, monkeypatch: pytest.MonkeyPatch, threads: int):
    monkeypatch.setenv("FPID_LOCKSTEP", "off")
    one = cost.outcomes(x, threads=1)
    monkeypatch.delenv("FPID_LOCKSTEP")
    return one, cost.outcomes(x, threads=threads)


def assert_same(a, b) -> None:
    for name in ("cost", "diverged", "lost", "max_position_error", "over_limit_commands"):
        assert getattr(a, name).tobytes() == getattr(b, name).tobytes(), name


LOOPS = [
    {},
    {"anti_windup": "clamping", "lateral_gain": 1.5},
    {"anti_windup": "back_calculation", "tracking_time": 0.7},
    {"kanayama_base": (1.0, 16.0, 4.0), "lateral_gain": 0.5},
]


@pytest.mark.parametrize("loop", LOOPS, ids=["paper", "clamping-lateral", "back-calculation", "kanayama-base"])
@pytest.mark.parametrize("frame", ["robot", "global"])
def test_lockstep_gives_the_one_by_one_bits(loop, frame, monkeypatch):
    x = rows(11, 1)
    controller = FuzzyPID(x[0], error_frame=frame, feedforward=True, **loop)
    cost = PopulationCost(scenarios(), controller=controller, lost_cost=2.0)
    for threads in THREADS:
        one, lock = both(cost, x, monkeypatch, threads)
        assert_same(one, lock)
    assert one.diverged.any() and one.lost.any() and not one.lost.all()  # the rows cover what they should


def test_lockstep_at_the_population_of_an_optimizer_and_through_firefly(monkeypatch):
    """20 rows as a generation of the paper's firefly, and a short firefly run on the native objective."""
    from fpid_core.optimize import firefly

    cost = PopulationCost(infinity(duration=10.0), threads=2)
    x = rows(20, 2)
    one, lock = both(cost, x, monkeypatch, 2)
    assert_same(one, lock)
    bounds = [(0.0, 5.0), (0.0, 1.0), (-5.0, 5.0), (-5.0, 5.0)] * 6
    monkeypatch.setenv("FPID_LOCKSTEP", "off")
    a = firefly(cost, bounds, n=8, generations=3, seed=3)
    monkeypatch.delenv("FPID_LOCKSTEP")
    b = firefly(cost, bounds, n=8, generations=3, seed=3)
    assert a.x.tobytes() == b.x.tobytes() and np.float64(a.fun).tobytes() == np.float64(b.fun).tobytes()


@pytest.mark.parametrize("what", [("mf",), ("mf", "rules")], ids=["sets", "sets-and-consequents"])
def test_per_row_fuzzy_systems_step_in_lockstep_with_the_one_by_one_bits(what, monkeypatch):
    """Each row tunes the sets (and the consequents): its rollouts run its own system in lockstep with the other
    rows'; with and without outcomes (a weight-0 scenario is then not rolled out at all)."""
    x = rows(11, 3)
    t = default_tunable(what, paper_flc())
    rng = np.random.default_rng(4)
    box = t.bounds()
    joint = np.hstack([x, rng.uniform(box[:, 0], box[:, 1], size=(11, len(box)))])
    controller = FuzzyPID(x[0], feedforward=True, anti_windup="clamping", lateral_gain=1.5)
    cost = PopulationCost(scenarios(), controller=controller, tunable=t, lost_cost=2.0)
    monkeypatch.setenv("FPID_LOCKSTEP", "off")
    one_costs = cost(joint, threads=1)
    monkeypatch.delenv("FPID_LOCKSTEP")
    for threads in THREADS:
        one, lock = both(cost, joint, monkeypatch, threads)
        assert_same(one, lock)
        assert cost(joint, threads=threads).tobytes() == one_costs.tobytes()
    assert one.diverged.any() and one.lost.any() and not one.lost.all()


def test_a_type2_or_per_block_system_runs_one_by_one_with_the_same_costs(monkeypatch):
    x = rows(10, 3)
    six = FuzzyPID(x[0], [paper_flc() for _ in range(6)])  # six systems, not one shared
    one, lock = both(PopulationCost(scenarios(), controller=six), x, monkeypatch, 2)
    assert_same(one, lock)
    type2 = FuzzyPID(x[0], Type2FIS.from_type1(paper_flc(), scale=0.9))
    one, lock = both(PopulationCost(scenarios(), controller=type2), x, monkeypatch, 2)
    assert_same(one, lock)
