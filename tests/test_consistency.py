"""Consistent references: pure feed-forward of (v, omega) on the ideal robot lands on every reference sample,
for every path kind under every integration reading (docs/conventions.md, "Consistent references")."""

from __future__ import annotations

import math

import numpy as np
import pytest

import fpid_core
from fpid_core import trajectories as tr
from fpid_core.plant.robot import INTEGRATIONS
from fpid_core.rollout.bound import open_loop_bound

WAYPOINTS = [[0.0, 0.0], [1.0, 1.0], [2.0, 0.0], [3.0, 1.0], [3.5, 2.5], [2.0, 3.0]]


def _samples(integration):
    # Positions of the infinity path with a standstill at the start, in the middle and at the end.
    t = np.arange(501) * 0.1
    s = np.clip(t - 2.0, 0.0, 40.0) - np.clip(t - 20.0, 0.0, 3.0)
    x, y = 0.75 + 0.75 * np.sin(2 * np.pi * s / 50), np.sin(4 * np.pi * s / 50)
    return tr.from_samples(t, x, y, integration=integration)


PATHS = {
    "infinity": lambda i: tr.infinity(integration=i),
    "star": lambda i: tr.star(integration=i),
    "circle": lambda i: tr.circle(0.8, 0.15, integration=i),
    "circle_clockwise": lambda i: tr.circle(0.5, 0.4, duration=20.0, clockwise=True, integration=i),
    "line": lambda i: tr.line((1.0, 2.0), 3.0, 0.5, integration=i),
    "lissajous": lambda i: tr.lissajous(1.0, 0.5, 0.05, 0.1, 0.3, duration=40.0, integration=i),
    "waypoints": lambda i: tr.from_waypoints(WAYPOINTS, 0.2, integration=i),
    "samples": _samples,
}


def feedforward_error(ref, integration):
    """Largest position [m] and heading [rad] gap between the reference and pure feed-forward of its speeds."""
    run = fpid_core.simulate(ref, fpid_core.PID(np.zeros(18), feedforward=True),
                             robot=fpid_core.Robot(dt=ref.dt, integration=integration), initial_pose=ref.poses[0])
    gap = run.pose - ref.poses
    return float(np.max(np.hypot(gap[:, 0], gap[:, 1]))), float(np.max(np.abs(gap[:, 2])))


@pytest.mark.parametrize("integration", INTEGRATIONS)
@pytest.mark.parametrize("path", list(PATHS))
def test_feedforward_reproduces_every_path_under_its_reading(path, integration):
    position, heading = feedforward_error(PATHS[path](integration), integration)
    assert position <= 1e-9 and heading <= 1e-9


@pytest.mark.parametrize("integration", INTEGRATIONS)
def test_consistent_is_the_builders_keyword_and_keeps_times_and_positions(integration):
    analytic = tr.star(heading="tangent")
    ref = analytic.consistent(integration)
    np.testing.assert_array_equal(ref.as_array(), tr.star(integration=integration).as_array())
    for col in ("t", "x", "y"):
        np.testing.assert_array_equal(getattr(ref, col), getattr(analytic, col))
    # The branch of the source: the paper's start heading -4.1243, not the principal value 2.1588.
    assert abs(ref.theta[0] + 4.1243) < 1e-3
    np.testing.assert_array_equal(ref.initial_pose, tr.NOMINAL_START["star"])  # set apart from the path: kept
    assert np.max(np.abs(np.diff(ref.theta))) < 0.3  # unwrapped


@pytest.mark.parametrize("integration", INTEGRATIONS)
def test_a_user_reference_becomes_consistent(integration):
    # Any Reference, here the tangent Lissajous rebuilt from its array, with a start pose on its first sample.
    src = tr.Reference.from_array(tr.lissajous(1.0, 0.5, 0.05, 0.1, 0.3, duration=30.0, integration=None).as_array())
    ref = src.consistent(integration)
    np.testing.assert_array_equal(ref.initial_pose, ref.poses[0])  # the default start follows the new heading
    position, heading = feedforward_error(ref, integration)
    assert position <= 1e-9 and heading <= 1e-9


def test_the_paper_paths_keep_their_samples_and_heading_first_keeps_their_headings():
    for build in (tr.infinity, tr.star):
        paper, consistent = build(), build(integration="heading_first")
        # Eq. 36/39's chord heading is the heading-first one: only v and omega change.
        np.testing.assert_array_equal(consistent.theta, paper.theta)
        assert 1e-4 < np.max(np.abs(consistent.v - paper.v)) < 0.02
        np.testing.assert_array_equal(build(integration=None).as_array(), paper.as_array())


def test_the_tangent_circle_is_consistent_with_the_exact_reading_only():
    tangent = tr.circle(0.8, 0.15, integration=None)
    assert feedforward_error(tangent, "exact")[0] <= 1e-12
    # Under the Euler readings each step turns half a step too late or too early: the 15 mm.
    for integration in ("heading_first", "euler"):
        assert 0.014 < feedforward_error(tangent, integration)[0] < 0.016
    exact = tr.circle(0.8, 0.15, integration="exact")
    np.testing.assert_allclose(exact.theta, tangent.theta, rtol=0, atol=1e-12)
    np.testing.assert_allclose(exact.v, 0.15, rtol=1e-13)
    np.testing.assert_allclose(exact.omega, 0.15 / 0.8, rtol=1e-10)


def test_the_chord_readings_of_the_circle():
    dt, rate = 0.1, 0.15 / 0.8
    tangent = tr.circle(0.8, 0.15, integration=None)
    first, euler = tr.circle(0.8, 0.15), tr.circle(0.8, 0.15, integration="euler")
    # heading_first: half a step behind the tangent (theta[0] = theta[1]); euler: half a step ahead.
    np.testing.assert_allclose(first.theta[1:], tangent.theta[1:] - rate * dt / 2, atol=1e-12)
    assert first.theta[0] == first.theta[1] and first.omega[0] == 0.0
    np.testing.assert_allclose(euler.theta[:-1], tangent.theta[:-1] + rate * dt / 2, atol=1e-12)
    chord = 2 * 0.8 * math.sin(rate * dt / 2) / dt
    for ref in (first, euler):
        np.testing.assert_allclose(ref.v, chord, rtol=1e-12)


def test_a_given_heading_is_followed_and_the_speed_projected():
    c = tr.circle(1.0, 0.5, 0.1, duration=10.0, integration=None)
    backwards = tr.from_samples(c.t, c.x, c.y, theta=c.theta + math.pi)
    np.testing.assert_array_equal(backwards.theta, c.theta + math.pi)
    assert np.all(backwards.v < 0)
    given = tr.from_samples(c.t, c.x, c.y, theta=c.theta, v=c.v, omega=c.omega, integration="exact")
    np.testing.assert_array_equal(given.as_array(), c.as_array())


def test_bad_readings_are_refused_naming_the_value():
    with pytest.raises(ValueError, match="integration must be one of heading_first, euler, exact; got 'arc'"):
        tr.circle(1.0, 0.2, integration="arc")
    with pytest.raises(ValueError, match="integration must be one of heading_first, euler, exact; got 'arc'"):
        tr.star().consistent("arc")
    with pytest.raises(ValueError, match="integration must be one of heading_first, euler, exact; got 'rk4'"):
        fpid_core.Robot(integration="rk4")
    with pytest.raises(TypeError, match="integration must be a string"):
        tr.line((0, 0), 0.0, 1.0, integration=3)
    with pytest.raises(ValueError, match=r"heading='tangent' chooses .* integration='heading_first' derives"):
        tr.circle(1.0, 0.2, heading="tangent")
    with pytest.raises(ValueError, match="cannot derive theta: .*never moves; pass theta"):
        tr.from_samples([0, 1, 2], [1, 1, 1], [2, 2, 2])
    with pytest.raises(ValueError, match="open_loop_bound models integration heading_first and euler; .*'exact'"):
        open_loop_bound(tr.circle(1.0, 0.2), robot=fpid_core.Robot(integration="exact"))


def test_the_0_1_spelling_of_heading_first_is_accepted_with_a_warning():
    with pytest.warns(DeprecationWarning, match='integration="paper" is now integration="heading_first"'):
        ref = tr.star().consistent("paper")
    np.testing.assert_array_equal(ref.as_array(), tr.star(integration="heading_first").as_array())


def test_a_configuration_asks_for_the_curves_own_columns_with_none(tmp_path):
    from fpid_core.cli import config

    (tmp_path / "c.toml").write_text('[reference]\npath = "circle"\nradius = 0.8\nspeed = 0.15\nintegration = "none"\n'
                                     'heading = "tangent"\n')
    ref = config.load(tmp_path / "c.toml").reference()
    np.testing.assert_array_equal(ref.as_array(), tr.circle(0.8, 0.15, integration=None).as_array())
    # The chord heading is the heading-first one: both may be asked for together.
    np.testing.assert_array_equal(tr.circle(0.8, 0.15, heading="chord").as_array(), tr.circle(0.8, 0.15).as_array())
    with pytest.raises(ValueError, match="integration must be one of heading_first, euler, exact; got 'none'"):
        fpid_core.Robot(integration="none")
