"""Reference trajectories: closed forms, the paper's numbers, finite-difference cross-checks, validation."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import fpid_core
from fpid_core import trajectories as tr
from fpid_core.trajectories import CubicSpline, Reference

TWO_PI = 2.0 * math.pi


def wrap(a):
    return (np.asarray(a) + math.pi) % TWO_PI - math.pi


# Closed-form derivatives of the paper's paths, written out here independently of the module.
def infinity_derivs(t):
    w = TWO_PI / 100.0
    return (
        np.column_stack([0.75 + 0.75 * np.sin(w * t), np.sin(2 * w * t)]),
        np.column_stack([0.75 * w * np.cos(w * t), 2 * w * np.cos(2 * w * t)]),
        # third derivative, for error bounds
        np.column_stack([-0.75 * w**3 * np.cos(w * t), -((2 * w) ** 3) * np.cos(2 * w * t)]),
    )


def star_derivs(t):
    wx, wy = TWO_PI / 30.0, TWO_PI / 20.0
    return (
        np.column_stack([-2.5 * np.sin(wx * t), 2.5 * np.sin(wy * t)]),
        np.column_stack([-2.5 * wx * np.cos(wx * t), 2.5 * wy * np.cos(wy * t)]),
        np.column_stack([2.5 * wx**3 * np.cos(wx * t), -2.5 * wy**3 * np.cos(wy * t)]),
    )


PAPER_PATHS = [("infinity", tr.infinity, infinity_derivs), ("star", tr.star, star_derivs)]


# -- the paper's paths (Eq. 34-39) -------------------------------------------------------------------------
def test_infinity_grid_and_equations():
    ref = tr.infinity()
    assert len(ref) == 1001
    assert ref.dt == pytest.approx(0.1, rel=1e-12)
    assert ref.t[0] == 0.0 and ref.t[-1] == pytest.approx(100.0, rel=1e-12)
    assert ref.duration == pytest.approx(100.0, rel=1e-12)
    t = np.arange(1001) * 0.1
    np.testing.assert_allclose(ref.x, 0.75 + 0.75 * np.sin(2 * np.pi * t / 100), rtol=0, atol=1e-14)
    np.testing.assert_allclose(ref.y, np.sin(4 * np.pi * t / 100), rtol=0, atol=1e-14)
    np.testing.assert_array_equal(ref.initial_pose, [0.75, 0.0, 0.0])
    # The paper's infinity start pose faces along x while the path leaves at about 1.21 rad.
    assert ref.theta[0] - ref.initial_pose[2] == pytest.approx(1.21, abs=5e-3)


def test_star_grid_equations_and_start_heading():
    ref = tr.star()
    assert len(ref) == 601 and ref.dt == pytest.approx(0.1, rel=1e-12)
    t = np.arange(601) * 0.1
    np.testing.assert_allclose(ref.x, -2.5 * np.sin(2 * np.pi * t / 30), rtol=0, atol=1e-14)
    np.testing.assert_allclose(ref.y, 2.5 * np.sin(2 * np.pi * t / 20), rtol=0, atol=1e-14)
    np.testing.assert_array_equal(ref.initial_pose, [0.0, 0.0, -4.1243])
    assert round(ref.theta[0], 4) == -4.1243
    assert ref.theta[0] - ref.initial_pose[2] == pytest.approx(0.0, abs=5e-5)
    # docs/conventions.md, time step: the chord at dt = 0.5 gives -4.1233, the exact tangent -4.12439.
    assert round(tr.star(dt=0.5).theta[0], 4) == -4.1233
    assert tr.star(heading="tangent").theta[0] == pytest.approx(-4.12439, abs=5e-6)


def test_start_pose_constants():
    assert tr.NOMINAL_START["infinity"] == (0.75, 0.0, 0.0)
    assert tr.ROBUST_START["infinity"] == (0.69, -0.02, math.pi / 2)
    assert tr.ROBUST_START["star"] == (0.2, 0.1, -4.1243)
    with pytest.raises(TypeError):
        tr.ROBUST_START["star"] = (0.0, 0.0, 0.0)  # type: ignore[index]
    robust = tr.star(initial_pose=tr.ROBUST_START["star"])
    np.testing.assert_array_equal(robust.initial_pose, [0.2, 0.1, -4.1243])
    # The start pose does not move the path or its heading branch.
    np.testing.assert_array_equal(robust.theta, tr.star().theta)


@pytest.mark.parametrize("name, build, derivs", PAPER_PATHS)
def test_chord_heading_is_eq36(name, build, derivs):
    ref = build()
    raw = np.arctan2(np.diff(ref.y), np.diff(ref.x))
    np.testing.assert_allclose(wrap(ref.theta[1:] - raw), 0.0, atol=1e-12)
    assert ref.theta[0] == ref.theta[1]
    # A chord points along the tangent at the mid-time to second order: the angle error is at most
    # h^2/24 |p'''| / |p'| (Taylor expansion of p(t) - p(t - h)).
    h = ref.dt
    tm = ref.t[1:] - h / 2
    _, d1, d3 = derivs(tm)
    mid_tangent = np.arctan2(d1[:, 1], d1[:, 0])
    bound = h**2 / 24 * np.max(np.hypot(*d3.T)) / np.min(np.hypot(*d1.T))
    err = np.max(np.abs(wrap(ref.theta[1:] - mid_tangent)))
    assert err <= bound * 1.01
    assert err > bound / 100  # the chord really is not the mid-time tangent computed some other way


@pytest.mark.parametrize("name, build, derivs", PAPER_PATHS)
@pytest.mark.parametrize("heading", ["chord", "tangent"])
def test_heading_is_continuous(name, build, derivs, heading):
    ref = build(heading=heading)
    # The raw atan2 crosses +-pi on both paths; the stored heading never jumps more than |omega| dt.
    raw = np.arctan2(np.diff(ref.y), np.diff(ref.x))
    assert np.max(np.abs(np.diff(raw))) > math.pi
    assert np.max(np.abs(np.diff(ref.theta))) <= 1.05 * np.max(np.abs(ref.omega)) * ref.dt


@pytest.mark.parametrize("name, build, derivs", PAPER_PATHS)
def test_speed_matches_analytic_and_finite_differences(name, build, derivs):
    ref = build(heading="tangent")
    _, d1, d3 = derivs(ref.t)
    np.testing.assert_allclose(ref.v, np.hypot(*d1.T), rtol=1e-13)
    np.testing.assert_allclose(wrap(ref.theta - np.arctan2(d1[:, 1], d1[:, 0])), 0.0, atol=1e-12)
    # Central differences of the positions: |v_fd - v| <= |p_fd' - p'| <= h^2/6 max|p'''|.
    h = ref.dt
    v_fd = np.hypot(ref.x[2:] - ref.x[:-2], ref.y[2:] - ref.y[:-2]) / (2 * h)
    bound = h**2 / 6 * np.max(np.hypot(*d3.T))
    err = np.max(np.abs(v_fd - ref.v[1:-1]))
    assert err <= bound * 1.01
    assert err > bound / 100


@pytest.mark.parametrize("name, build, derivs", PAPER_PATHS)
def test_omega_matches_finite_difference_of_heading(name, build, derivs):
    # omega is d theta / dt: the central difference of the tangent heading converges to it as h^2.
    # Its error is h^2/6 max|theta'''|, with theta''' = omega'' taken from second differences on a fine grid.
    def error(dt):
        ref = build(dt=dt, heading="tangent")
        fd = (ref.theta[2:] - ref.theta[:-2]) / (2 * dt)
        return np.max(np.abs(fd - ref.omega[1:-1]))

    fine = build(dt=0.01, heading="tangent")
    omega_dd = np.max(np.abs(np.diff(fine.omega, 2))) / 0.01**2
    err_h, err_h2 = error(0.1), error(0.05)
    assert err_h <= 0.1**2 / 6 * omega_dd * 1.05
    assert 3.6 < err_h / err_h2 < 4.4


def test_omega_closed_form_values():
    # Infinity at t = 0: x'' = y'' = 0, so omega = 0; star at t = 0 likewise.
    assert tr.infinity().omega[0] == pytest.approx(0.0, abs=1e-15)
    assert tr.star().omega[0] == pytest.approx(0.0, abs=1e-15)
    # Infinity at t = 25 (x' = 0, y' = -2w, x'' = -0.75 w^2, y'' = 0): omega = -0.75 w^2 * 2w / (4 w^2).
    w = TWO_PI / 100
    assert tr.infinity().omega[250] == pytest.approx(-0.375 * w, rel=1e-9)


# -- generic paths -----------------------------------------------------------------------------------------
@pytest.mark.parametrize("clockwise", [False, True])
def test_circle_closed_form(clockwise):
    radius, speed, dt = 0.8, 0.4, 0.1
    ref = tr.circle(radius, speed, dt, duration=40.0, center=(1.0, -2.0), start_angle=0.3, clockwise=clockwise,
                    integration=None)
    sign = -1.0 if clockwise else 1.0
    rate = sign * speed / radius
    np.testing.assert_allclose(ref.v, speed, rtol=1e-13)
    np.testing.assert_allclose(ref.omega, rate, rtol=1e-13)
    phi = 0.3 + rate * ref.t
    np.testing.assert_allclose(ref.x, 1.0 + radius * np.cos(phi), atol=1e-13)
    np.testing.assert_allclose(ref.y, -2.0 + radius * np.sin(phi), atol=1e-13)
    # 40 s at 0.5 rad/s is 20 rad: the heading crosses +-pi three times and must stay the straight line
    # phi +- pi/2.
    np.testing.assert_allclose(ref.theta, phi + sign * math.pi / 2, atol=1e-12)
    chord = tr.circle(radius, speed, dt, 40.0, (1.0, -2.0), start_angle=0.3, clockwise=clockwise, heading="chord",
                      integration=None)
    # The chord of a circle lags the tangent by exactly half the swept angle.
    np.testing.assert_allclose(chord.theta[1:], ref.theta[1:] - rate * dt / 2, atol=1e-12)


def test_circle_default_duration_is_one_lap():
    ref = tr.circle(1.0, 0.5, dt=0.1)
    assert len(ref) == math.floor(TWO_PI / 0.5 / 0.1) + 1


def test_line_closed_form():
    ref = tr.line((1.0, 2.0), 3.0, 0.5, dt=0.1, duration=10.0)
    assert len(ref) == 101
    np.testing.assert_array_equal(ref.omega, 0.0)
    np.testing.assert_array_equal(ref.v, 0.5)
    np.testing.assert_array_equal(ref.theta, 3.0)
    np.testing.assert_allclose(ref.x, 1.0 + 0.5 * math.cos(3.0) * ref.t, atol=1e-14)
    np.testing.assert_allclose(ref.y, 2.0 + 0.5 * math.sin(3.0) * ref.t, atol=1e-14)


def test_lissajous_is_the_paper_path():
    ours = tr.lissajous(0.75, 1.0, 0.01, 0.02, 0.0, 0.1, 100.0, (0.75, 0.0), heading="chord", integration=None)
    paper = tr.infinity()
    np.testing.assert_array_equal(ours.as_array(), paper.as_array())
    shifted = tr.lissajous(1.0, 1.0, 0.1, 0.2, phase=0.5, dt=0.1, duration=10.0, integration=None)
    np.testing.assert_allclose(shifted.x, np.sin(TWO_PI * 0.1 * shifted.t + 0.5), atol=1e-14)
    assert -math.pi < shifted.theta[0] <= math.pi


# -- user paths --------------------------------------------------------------------------------------------
def test_from_samples_recovers_circle():
    radius, speed, dt = 1.0, 0.5, 0.1
    exact = tr.circle(radius, speed, dt, duration=30.0, integration=None)
    ref = tr.from_samples(exact.t, exact.x, exact.y, integration=None)
    # np.gradient: the central difference of a sinusoid of angular rate w shrinks it by sin(wh)/(wh),
    # about (wh)^2/6; the one-sided second-order end formula errs by up to (wh)^2/3.
    wh = speed / radius * dt
    np.testing.assert_allclose(ref.v[1:-1], speed, rtol=wh**2 / 6 * 1.01)
    np.testing.assert_allclose(ref.v, speed, rtol=wh**2 / 3 * 1.01)
    # Central differences of evenly spaced circle points are exactly tangent, so the interior heading and
    # the turn rate far from the ends are exact up to rounding.
    np.testing.assert_allclose(ref.theta[1:-1], exact.theta[1:-1], atol=1e-12)
    np.testing.assert_allclose(ref.omega[3:-3], speed / radius, rtol=1e-10)
    np.testing.assert_allclose(ref.omega, speed / radius, atol=speed / radius * wh**2)
    assert np.max(np.abs(np.diff(ref.theta))) < 2 * wh  # unwrapped across the +-pi crossings


def test_from_samples_uneven_times_recovers_infinity():
    rng = np.random.default_rng(7)
    t = np.sort(np.concatenate([[0.0, 100.0], rng.uniform(0.0, 100.0, 1500)]))
    w = TWO_PI / 100
    p, d1, d3 = infinity_derivs(t)
    d2 = np.column_stack([-0.75 * w**2 * np.sin(w * t), -4 * w**2 * np.sin(2 * w * t)])
    v = np.hypot(*d1.T)
    omega = (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]) / v**2
    ref = tr.from_samples(t, p[:, 0], p[:, 1], integration=None)
    assert ref.dt is None
    # The uneven 3-point derivative errs by h_left h_right / 6 * p''' at each interior sample.
    h = np.diff(t)
    bound = h[:-1] * h[1:] / 6 * np.max(np.hypot(*d3.T))
    assert np.all(np.abs(ref.v - v)[1:-1] <= bound * 1.05)
    # omega differences a differenced heading: O(h_max^2), with theta''' = omega''.
    fine = tr.infinity(dt=0.01, heading="tangent")
    omega_dd = np.max(np.abs(np.diff(fine.omega, 2))) / 0.01**2
    assert np.max(np.abs(ref.omega - omega)) <= np.max(h) ** 2 / 6 * omega_dd


def test_from_samples_keeps_given_columns_and_unwraps_theta():
    exact = tr.circle(1.0, 0.5, 0.1, duration=30.0)
    wrapped = wrap(exact.theta)
    assert np.max(np.abs(np.diff(wrapped))) > 6.0
    ref = tr.from_samples(exact.t, exact.x, exact.y, theta=wrapped, v=exact.v, omega=exact.omega)
    np.testing.assert_allclose(ref.theta - ref.theta[0], exact.theta - exact.theta[0], atol=1e-12)
    np.testing.assert_array_equal(ref.v, exact.v)
    np.testing.assert_array_equal(ref.omega, exact.omega)
    # A heading pointing backwards along the path makes the derived speed negative (reversing).
    backwards = tr.from_samples(exact.t, exact.x, exact.y, theta=exact.theta + math.pi)
    assert np.all(backwards.v < 0)


def test_from_samples_holds_heading_while_standing():
    t = np.arange(8) * 0.5
    x = np.array([0.0, 0.0, 0.0, 0.0, 0.5, 1.0, 1.0, 1.0])
    y = np.array([0.0, 0.0, 0.0, 0.0, 0.5, 1.0, 1.0, 1.0])
    ref = tr.from_samples(t, x, y)
    # Samples 0-1 stand still: they take the first moving heading; 6-7 keep the last one.
    np.testing.assert_allclose(ref.theta, math.pi / 4, atol=1e-12)
    assert np.all(np.isfinite(ref.omega))


def _segment_distance(p, a, b):
    ab = b - a
    s = np.clip(np.sum((p - a) * ab, axis=1) / np.sum(ab * ab, axis=1), 0.0, 1.0)
    return np.hypot(*(a + s[:, None] * ab - p).T)


WAYPOINTS = np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0], [3.0, 1.0], [3.5, 2.5], [2.0, 3.0]])


@pytest.mark.parametrize("bc", ["natural", "not-a-knot"])
def test_from_waypoints_passes_through_and_keeps_speed(bc):
    speed, dt = 0.2, 0.1
    ref = tr.from_waypoints(WAYPOINTS, speed, dt, bc=bc, integration=None)
    ds = speed * dt
    np.testing.assert_array_equal(ref.v, speed)
    assert ref.dt == pytest.approx(dt)
    np.testing.assert_allclose([ref.x[0], ref.y[0]], WAYPOINTS[0], atol=1e-15)
    kappa = np.max(np.abs(ref.omega)) / speed
    # Samples lie on the curve, so a polyline through them strays by at most kappa ds^2 / 8.
    pts = np.column_stack([ref.x, ref.y])
    for wp in WAYPOINTS[1:-1]:
        assert np.min(_segment_distance(wp[None, :], pts[:-1], pts[1:])) <= kappa * ds**2 / 8 + 1e-12
    assert 0.0 <= np.hypot(*(WAYPOINTS[-1] - pts[-1])) < ds
    # Equal arc-length steps: each chord is ds shortened by at most kappa^2 ds^3 / 24.
    chords = np.hypot(np.diff(ref.x), np.diff(ref.y))
    assert np.all(chords <= ds * (1 + 1e-12))
    assert np.all(chords >= ds * (1 - 1.01 * kappa**2 * ds**2 / 24))
    # Analytic heading and turn rate agree with finite differences of the samples.
    fd = np.arctan2(ref.y[2:] - ref.y[:-2], ref.x[2:] - ref.x[:-2])
    np.testing.assert_allclose(wrap(ref.theta[1:-1] - fd), 0.0, atol=kappa * ds / 2)
    assert np.max(np.abs(np.diff(ref.theta))) < kappa * ds * 1.01
    omega_fd = (ref.theta[2:] - ref.theta[:-2]) / (2 * dt)
    assert np.max(np.abs(omega_fd - ref.omega[1:-1])) < 0.02 * kappa * speed
    if bc == "natural":
        assert abs(ref.omega[0]) < 0.01 * kappa * speed  # zero curvature at the start


def test_from_waypoints_on_a_circle_recovers_curvature():
    radius, speed = 2.0, 0.3
    ang = np.linspace(0.0, 1.5 * math.pi, 40)
    pts = np.column_stack([radius * np.cos(ang), radius * np.sin(ang)])
    ref = tr.from_waypoints(pts, speed, dt=0.1, integration=None)
    middle = slice(len(ref) // 4, 3 * len(ref) // 4)
    # Spline curvature converges as O(h^2) in the waypoint spacing h (here h / r = 0.12).
    h = radius * (ang[1] - ang[0])
    np.testing.assert_allclose(ref.omega[middle], speed / radius, rtol=(h / radius) ** 2 / 4)
    np.testing.assert_allclose(np.hypot(ref.x, ref.y)[middle], radius, rtol=1e-4)
    # Arc length along the spline matches the circle's, 1.5 pi r, to well under one step.
    assert ref.t[-1] * speed == pytest.approx(1.5 * math.pi * radius, abs=speed * 0.1)


def test_from_waypoints_two_points_is_a_line():
    ref = tr.from_waypoints([[0.0, 0.0], [3.0, 4.0]], speed=0.5, dt=0.1)
    assert len(ref) == 101  # 5 m at 0.05 m per step
    np.testing.assert_allclose(ref.theta, math.atan2(4.0, 3.0), atol=1e-14)
    # The heading is each chord's angle, rounded: omega is that rounding over dt.
    np.testing.assert_allclose(ref.omega, 0.0, atol=1e-12)
    np.testing.assert_allclose(ref.x, 0.6 * 0.5 * ref.t, atol=1e-13)


# -- the spline ---------------------------------------------------------------------------------------------
@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(0.05, 2.0), min_size=3, max_size=12), st.lists(st.floats(-2, 2), min_size=4, max_size=4))
def test_not_a_knot_spline_reproduces_cubics(gaps, coef):
    knots = np.concatenate([[0.0], np.cumsum(gaps)])
    poly = np.polynomial.Polynomial(coef)
    spline = CubicSpline(knots, poly(knots))
    q = np.linspace(knots[0], knots[-1], 57)
    scale = 1.0 + np.max(np.abs(poly(q)))
    np.testing.assert_allclose(spline(q), poly(q), atol=1e-9 * scale)
    np.testing.assert_allclose(spline(q, 1), poly.deriv()(q), atol=1e-8 * scale)


def test_natural_spline_ends_and_scipy_agreement():
    knots = np.array([0.0, 0.4, 1.1, 1.5, 2.6, 3.0])
    values = np.column_stack([np.sin(knots), np.cos(2 * knots)])
    nat = CubicSpline(knots, values, bc="natural")
    np.testing.assert_allclose(nat(knots), values, atol=1e-15)
    np.testing.assert_allclose(nat(knots[[0, -1]], 2), 0.0, atol=1e-12)
    interpolate = pytest.importorskip("scipy.interpolate")
    q = np.linspace(-0.2, 3.2, 91)
    for bc in ("natural", "not-a-knot"):
        ours = CubicSpline(knots, values, bc=bc)
        theirs = interpolate.CubicSpline(knots, values, bc_type=bc)
        for nu in range(4):
            np.testing.assert_allclose(ours(q, nu), theirs(q, nu), atol=1e-10)


# -- the Reference container -------------------------------------------------------------------------------
def test_reference_is_immutable_and_copies_input():
    t = np.array([0.0, 0.1, 0.2])
    x = np.array([1.0, 2.0, 3.0])
    ref = Reference(t, x, x, x, x, x)
    x[0] = 99.0
    assert ref.x[0] == 1.0
    for name in ("t", "x", "y", "theta", "v", "omega", "initial_pose"):
        with pytest.raises(ValueError, match="read-only"):
            getattr(ref, name)[0] = 5.0
    with pytest.raises(AttributeError, match="immutable"):
        ref.x = x  # type: ignore[misc]
    with pytest.raises(AttributeError, match="immutable"):
        ref.name = "other"  # type: ignore[misc]
    np.testing.assert_array_equal(ref.initial_pose, [1.0, 1.0, 1.0])


def test_as_array_round_trip_and_pickle():
    ref = tr.star()
    arr = ref.as_array()
    assert arr.shape == (601, 6) and arr.dtype == np.float64 and arr.flags.c_contiguous
    np.testing.assert_array_equal(arr[:, 3], ref.theta)
    np.testing.assert_array_equal(arr[:, 5], ref.omega)
    back = Reference.from_array(arr, initial_pose=ref.initial_pose, name="star")
    np.testing.assert_array_equal(back.as_array(), arr)
    clone = pickle.loads(pickle.dumps(ref))
    np.testing.assert_array_equal(clone.as_array(), arr)
    np.testing.assert_array_equal(clone.initial_pose, ref.initial_pose)
    assert clone.name == "star" and clone.dt == ref.dt


def test_with_initial_pose_and_repr():
    ref = tr.infinity()
    moved = ref.with_initial_pose(tr.ROBUST_START["infinity"])
    np.testing.assert_array_equal(moved.initial_pose, [0.69, -0.02, math.pi / 2])
    np.testing.assert_array_equal(ref.initial_pose, [0.75, 0.0, 0.0])
    np.testing.assert_array_equal(moved.as_array(), ref.as_array())
    text = repr(moved)
    assert "infinity" in text and "samples=1001" in text and "dt=0.1" in text and "0.69" in text
    assert fpid_core.Reference is Reference


def test_uneven_times_have_no_dt():
    ref = Reference([0.0, 0.1, 0.3], [0, 1, 2], [0, 0, 0], [0, 0, 0], [1, 1, 1], [0, 0, 0])
    assert ref.dt is None
    assert ref.duration == pytest.approx(0.3)


def test_resample_matches_the_analytic_path():
    coarse = tr.star(dt=0.1, heading="tangent")
    fine = tr.star(dt=0.05, heading="tangent")
    got = coarse.resample(0.05)
    assert len(got) == len(fine) and got.dt == pytest.approx(0.05)
    np.testing.assert_array_equal(got.initial_pose, coarse.initial_pose)
    # Cubic-spline interpolation error: at most (5/384) h^4 max|f''''| for each position component.
    h = 0.1
    for col, amp, w in (("x", 2.5, TWO_PI / 30), ("y", 2.5, TWO_PI / 20)):
        bound = 5 / 384 * h**4 * amp * w**4
        assert np.max(np.abs(getattr(got, col) - getattr(fine, col))) <= bound
    for col in ("theta", "v", "omega"):
        scale = np.max(np.abs(getattr(fine, col)))
        np.testing.assert_allclose(getattr(got, col), getattr(fine, col), atol=1e-4 * scale)


def test_resample_stops_at_the_last_whole_step():
    ref = tr.infinity().resample(0.3)
    assert len(ref) == 334
    assert ref.t[-1] == pytest.approx(99.9)
    assert ref.dt == pytest.approx(0.3)


# -- validation ----------------------------------------------------------------------------------------------
GOOD = dict(t=[0.0, 0.1, 0.2, 0.3], x=[0.0] * 4, y=[0.0] * 4, theta=[0.0] * 4, v=[1.0] * 4, omega=[0.0] * 4)


def make(**changes):
    cols = {**GOOD, **changes}
    pose = cols.pop("initial_pose", None)
    name = cols.pop("name", "reference")
    return Reference(**cols, initial_pose=pose, name=name)


@pytest.mark.parametrize(
    "changes, error, message",
    [
        (dict(x=[[0.0] * 4]), ValueError, r"'x' must be 1-D, got shape \(1, 4\)"),
        (dict(y=[0.0] * 3), ValueError, r"'y' has length 3, expected 4"),
        (dict(t=[0.0], x=[0.0], y=[0.0], theta=[0.0], v=[0.0], omega=[0.0]), ValueError, "at least 2 samples"),
        (dict(theta=[0.0, 0.0, np.nan, 0.0]), ValueError, r"'theta' is not finite at index 2"),
        (dict(omega=[0.0, np.inf, 0.0, 0.0]), ValueError, r"'omega' is not finite at index 1"),
        (dict(t=[0.0, 0.1, 0.3, 0.2]), ValueError, r"t\[3\] = 0.2 <= t\[2\] = 0.3 \(first bad index 3\)"),
        (dict(t=[0.0, 0.0, 0.1, 0.2]), ValueError, r"strictly increasing.*first bad index 1"),
        (dict(initial_pose=[0.0, 1.0]), ValueError, r"initial_pose must have 3 entries"),
        (dict(initial_pose=[0.0, np.nan, 1.0]), ValueError, r"initial_pose is not finite at index 1"),
        (dict(name=3), TypeError, "name must be a string"),
        (dict(v=[1j] * 4), TypeError, "v must be real"),
        (dict(x=["a", "b", "c", "d"]), TypeError, "x must be an array of real numbers"),
    ],
)
def test_reference_validation(changes, error, message):
    with pytest.raises(error, match=message):
        make(**changes)


def test_from_array_validation():
    with pytest.raises(ValueError, match=r"shape \(N\+1, 6\)"):
        Reference.from_array(np.zeros((5, 5)))


@pytest.mark.parametrize(
    "call, error, message",
    [
        (lambda: tr.infinity(dt=0.0), ValueError, "dt must be > 0, got 0.0"),
        (lambda: tr.infinity(dt=float("nan")), ValueError, "dt must be finite"),
        (lambda: tr.star(duration=0.05), ValueError, "shorter than one time step"),
        (lambda: tr.star(heading="exact"), ValueError, "heading must be one of chord, tangent; got 'exact'"),
        (lambda: tr.star(heading=1), TypeError, "heading must be a string"),
        (lambda: tr.circle(0.0, 1.0), ValueError, "radius must be > 0"),
        (lambda: tr.circle(1.0, -1.0), ValueError, "speed must be > 0"),
        (lambda: tr.circle(1.0, True), TypeError, "speed must be a number"),
        (lambda: tr.circle(1.0, 1.0, clockwise="yes"), TypeError, "clockwise must be a bool"),
        (lambda: tr.circle(1.0, 1.0, center=(0.0,)), ValueError, r"center must have 2 entries"),
        (lambda: tr.line((0.0, 0.0), 0.0, 0.0), ValueError, "speed must be > 0"),
        (lambda: tr.line((0.0, 0.0, 0.0), 0.0, 1.0), ValueError, "start must have 2 entries"),
        # x = y = sin(2 pi 0.25 t): the speed vanishes at t = 1 s, sample 10.
        (lambda: tr.lissajous(1.0, 1.0, 0.25, 0.25), ValueError, r"speed vanishes at t\[10\] = 1.0"),
        (lambda: tr.lissajous(0.0, 0.0, 0.1, 0.1), ValueError, r"speed vanishes at t\[0\]"),
        # 10 Hz sampled at 10 Hz: every sample is the same point.
        (
            lambda: tr.lissajous(1.0, 1.0, 10.0, 10.0, phase=1.0, heading="chord", integration=None),
            ValueError,
            "samples 0 and 1 coincide",
        ),
        (lambda: tr.infinity().resample(-1.0), ValueError, "dt must be > 0"),
        (lambda: tr.infinity().resample(200.0), ValueError, "longer than the reference duration"),
    ],
)
def test_builder_validation(call, error, message):
    with pytest.raises(error, match=message):
        call()


@pytest.mark.parametrize(
    "call, error, message",
    [
        (lambda: tr.from_samples([0.0, 0.1], [0.0, 1.0], [0.0]), ValueError, "y has length 1, expected 2"),
        (lambda: tr.from_samples([0.0], [0.0], [0.0]), ValueError, "at least 2 samples"),
        (lambda: tr.from_samples([0.0, 0.2, 0.1], [0, 1, 2], [0, 1, 2]), ValueError, r"first bad index 2"),
        (lambda: tr.from_samples([0, 1, 2], [0, np.nan, 2], [0, 1, 2]), ValueError, "x is not finite at index 1"),
        (lambda: tr.from_samples([0, 1, 2], [1, 1, 1], [2, 2, 2]), ValueError, "never moves; pass theta"),
        (lambda: tr.from_waypoints([[0.0, 0.0]], 1.0), ValueError, r"shape \(M, 2\) with M >= 2"),
        (lambda: tr.from_waypoints([0.0, 1.0, 2.0], 1.0), ValueError, r"shape \(M, 2\)"),
        (lambda: tr.from_waypoints([[0, 0], [1, 1], [1, 1]], 1.0), ValueError, r"points\[1\] and points\[2\] coincide"),
        (lambda: tr.from_waypoints([[0, 0], [np.inf, 1]], 1.0), ValueError, r"points is not finite at index \(1, 0\)"),
        (lambda: tr.from_waypoints([[0, 0], [0.01, 0]], 1.0), ValueError, "shorter than one step"),
        (lambda: tr.from_waypoints([[0, 0], [1, 0]], 0.0), ValueError, "speed must be > 0"),
        (lambda: tr.from_waypoints([[0, 0], [1, 0]], 1.0, bc="clamped"), ValueError, "bc must be one of"),
    ],
)
def test_user_path_validation(call, error, message):
    with pytest.raises(error, match=message):
        call()


def test_spline_validation():
    with pytest.raises(ValueError, match="at least 2 entries"):
        CubicSpline([0.0], [1.0])
    with pytest.raises(ValueError, match=r"values must have shape \(3,\) or \(3, k\)"):
        CubicSpline([0.0, 1.0, 2.0], [1.0, 2.0])
    with pytest.raises(ValueError, match="knots must be strictly increasing"):
        CubicSpline([0.0, 2.0, 1.0], [1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="nu must be 0, 1, 2 or 3"):
        CubicSpline([0.0, 1.0], [1.0, 2.0])(0.5, nu=4)


def test_from_waypoints_keeps_its_waypoints_through_copies():
    pts = np.array([[0.0, 0.0], [1.0, 0.5], [2.0, 0.0]])
    ref = tr.from_waypoints(pts, 0.5)
    np.testing.assert_array_equal(ref.waypoints, pts)
    assert not ref.waypoints.flags.writeable
    pts[0, 0] = 9.0  # a private copy: the caller's array can change
    assert ref.waypoints[0, 0] == 0.0
    for copy in (ref.with_initial_pose((0.0, 0.0, 0.0)), ref.resample(0.05), pickle.loads(pickle.dumps(ref))):
        np.testing.assert_array_equal(copy.waypoints, ref.waypoints)
    assert tr.infinity().waypoints is None
    with pytest.raises(ValueError, match=r"'waypoints' must have shape \(M, 2\)"):
        Reference(ref.t, ref.x, ref.y, ref.theta, ref.v, ref.omega, waypoints=[1.0, 2.0])
