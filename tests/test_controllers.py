"""Controllers against independent numpy implementations of the same discrete loops and hand-checkable cases."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from fpid_core import PID, FIS, FuzzyPID, Kanayama, MembershipFunction, Robot, Rule, Variable, paper_flc, simulate
from fpid_core.control import FUZZY_PID_GAIN_NAMES, PID_GAIN_NAMES


def circle(dt=0.1, T=30.0, radius=1.0, period=30.0):
    """Counter-clockwise circle with analytic tangent heading and speeds."""
    t = dt * np.arange(int(round(T / dt)) + 1)
    w = 2 * math.pi / period
    return SimpleNamespace(
        t=t,
        x=radius * np.cos(w * t),
        y=radius * np.sin(w * t),
        theta=w * t + math.pi / 2,
        v=np.full_like(t, radius * w),
        omega=np.full_like(t, w),
    )


def infinity(dt=0.1, T=100.0):
    """The paper's infinity path (Eq. 34-35) with analytic derivatives; start pose (0.75, 0, 0)."""
    t = dt * np.arange(int(round(T / dt)) + 1)
    w = 2 * math.pi / 100
    xd, yd = 0.75 * w * np.cos(w * t), 2 * w * np.cos(2 * w * t)
    xdd, ydd = -0.75 * w * w * np.sin(w * t), -4 * w * w * np.sin(2 * w * t)
    return SimpleNamespace(
        t=t,
        x=0.75 + 0.75 * np.sin(w * t),
        y=np.sin(2 * w * t),
        theta=np.unwrap(np.arctan2(yd, xd)),
        v=np.hypot(xd, yd),
        omega=(xd * ydd - yd * xdd) / (xd**2 + yd**2),
        initial_pose=(0.75, 0.0, 0.0),
    )


def wrap(a):
    return math.atan2(math.sin(a), math.cos(a))


def robot_errors(ref, k, x, y, th):
    dx, dy = ref.x[k] - x, ref.y[k] - y
    return (math.cos(th) * dx + math.sin(th) * dy, -math.sin(th) * dx + math.cos(th) * dy, wrap(ref.theta[k] - th))


def integrate(x, y, th, vl, vr, dt, L, s):
    """Eq. 19-21 as printed (the robot's default integration): theta first, then x, y along the new theta."""
    v = 0.5 * (vl + vr)
    th_new = th + s * (vl - vr) * dt / (2 * L)
    return x + v * math.cos(th_new) * dt, y + v * math.sin(th_new) * dt, th_new


def kanayama_loop(ref, p0, kx, ky, kth, dt, L, s):
    n = len(ref.t)
    pose = np.empty((n, 3))
    x, y, th = p0
    for k in range(n):
        pose[k] = x, y, th
        e1, e2, e3 = robot_errors(ref, k, x, y, th)
        v = ref.v[k] * math.cos(e3) + kx * e1
        w = ref.omega[k] + ref.v[k] * (ky * e2 + kth * math.sin(e3))
        x, y, th = integrate(x, y, th, v + s * L * w, v - s * L * w, dt, L, s)
    return pose


@pytest.mark.parametrize("sign_name, s", [("left_minus_right", 1.0), ("standard", -1.0)])
def test_kanayama_matches_an_independent_numpy_loop(sign_name, s):
    ref = infinity()
    p0 = (0.69, -0.02, math.pi / 2)
    robot = Robot(wheel_sign=sign_name)
    res = simulate(ref, Kanayama(2.0, 30.0, 6.0), robot, initial_pose=p0)
    assert not res.diverged
    np.testing.assert_allclose(res.pose, kanayama_loop(ref, p0, 2.0, 30.0, 6.0, 0.1, 0.1, s), rtol=0, atol=1e-12)
    # It tracks: the error at the end is small.
    assert np.all(np.abs(res.error[-1]) < 1e-2)


def test_kanayama_single_step_formula():
    c = Kanayama(10.0, 64.0, 16.0)
    c.reset(Robot(half_track=0.2))
    pose, ref = (0.1, 0.2, 0.3), (0.4, 0.1, 0.5)
    dx, dy = 0.3, -0.1
    e1 = math.cos(0.3) * dx + math.sin(0.3) * dy
    e2 = -math.sin(0.3) * dx + math.cos(0.3) * dy
    e3 = 0.2
    v = 0.5 * math.cos(e3) + 10 * e1
    w = 0.1 + 0.5 * (64 * e2 + 16 * math.sin(e3))
    vl, vr = c.step(pose, ref, v_r=0.5, omega_r=0.1)
    assert vl == pytest.approx(v + 0.2 * w, abs=1e-14)
    assert vr == pytest.approx(v - 0.2 * w, abs=1e-14)


def test_fuzzy_pid_with_one_pd_block_is_beta_times_the_flc():
    fis = paper_flc()
    g = np.zeros((6, 4))
    Ke, Kd, beta = 2.0, 0.5, 1.5
    g[0] = Ke, Kd, 0.0, beta  # block (x, L)
    c = FuzzyPID(g)
    c.reset(Robot(dt=0.1))
    rng = np.random.default_rng(3)
    ref = (1.0, 0.5, 0.2)
    e_prev = None
    for _ in range(25):
        pose = rng.normal(0.0, 0.4, 3)
        e1 = math.cos(pose[2]) * (ref[0] - pose[0]) + math.sin(pose[2]) * (ref[1] - pose[1])
        de = 0.0 if e_prev is None else (e1 - e_prev) / 0.1
        e_prev = e1
        uf = fis.evaluate([np.clip(Ke * e1, -1, 1), np.clip(Kd * de, -1, 1)])
        vl, vr = c.step(pose, ref)
        assert vl == pytest.approx(beta * uf, abs=1e-13)
        assert vr == 0.0
        assert c.last_uf[0] == pytest.approx(uf, abs=1e-13)


def test_fuzzy_pid_first_step_has_no_derivative_kick():
    c = FuzzyPID(np.tile([0.8, 5.0, 0.0, 1.0], 6))
    c.reset()
    c.step((0.0, 0.0, 0.0), (0.5, 0.0, 0.0))
    want = paper_flc().evaluate([0.4, 0.0])
    assert c.last_uf[0] == pytest.approx(want, abs=1e-14)
    assert c.last_uf[2] == pytest.approx(paper_flc().evaluate([0.0, 0.0]), abs=1e-14)


def test_fuzzy_pid_pi_branch_integrates_the_flc_output():
    fis = paper_flc()
    g = np.zeros(24)
    g[20:24] = 1.2, 0.3, 0.7, 0.0  # block (theta, R): alpha = 0.7, beta = 0
    c = FuzzyPID(g)
    c.reset(Robot(dt=0.1))
    thetas = np.linspace(-1.0, 2.0, 30)
    integral, e_prev = 0.0, None
    for th in thetas:
        e3 = wrap(0.4 - th)
        de = 0.0 if e_prev is None else (e3 - e_prev) / 0.1
        e_prev = e3
        integral += fis.evaluate([np.clip(1.2 * e3, -1, 1), np.clip(0.3 * de, -1, 1)]) * 0.1
        vl, vr = c.step((0.0, 0.0, th), (0.0, 0.0, 0.4))
        assert vl == 0.0
        assert vr == pytest.approx(0.7 * integral, abs=1e-13)


def test_reset_clears_the_state_and_simulate_leaves_the_controller_alone():
    gains = np.tile([1.0, 0.2, 0.5, 0.5], 6)
    history = [((0.0, 0.0, 0.0), (0.3 * k, 0.1, 0.0)) for k in range(5)]
    c = FuzzyPID(gains)
    c.reset()
    first = [c.step(*h) for h in history]
    c.reset()
    assert [c.step(*h) for h in history] == first
    twin = FuzzyPID(gains)
    twin.reset()
    for h in history:
        twin.step(*h)
    ref = infinity(T=10.0)
    r1 = simulate(ref, c)
    # c kept its own state through the rollout: it continues exactly like its twin.
    assert c.step((0.0, 0.0, 0.0), (1.0, 0.0, 0.0)) == twin.step((0.0, 0.0, 0.0), (1.0, 0.0, 0.0))
    # and rollouts always start from a reset state, whatever the controller did before.
    np.testing.assert_array_equal(simulate(ref, c).pose, r1.pose)
    np.testing.assert_array_equal(simulate(ref, FuzzyPID(gains)).pose, r1.pose)


def test_error_frames():
    g = np.zeros((6, 3))
    g[0, 0] = 1.0  # kp of block (x, L)
    g[3, 0] = 1.0  # kp of block (y, R)
    pose, ref = (0.0, 0.0, math.pi / 2), (1.0, 0.0, math.pi / 2)  # reference 1 m to the robot's right
    robot_frame = PID(g, error_frame="robot")
    glob = PID(g, error_frame="global")
    vl, vr = robot_frame.step(pose, ref)
    assert vl == pytest.approx(0.0, abs=1e-15) and vr == pytest.approx(-1.0, abs=1e-15)
    vl, vr = glob.step(pose, ref)
    assert vl == 1.0 and vr == 0.0


def pid_loop(ref, p0, gains, dt, L, s, feedforward):
    g = np.asarray(gains).reshape(6, 3)
    n = len(ref.t)
    pose = np.empty((n, 3))
    x, y, th = p0
    integ, prev = np.zeros(3), None
    for k in range(n):
        pose[k] = x, y, th
        e = np.array(robot_errors(ref, k, x, y, th))
        integ += e * dt
        de = np.zeros(3) if prev is None else (e - prev) / dt
        prev = e
        u = g[:, 0] * np.repeat(e, 2) + g[:, 1] * np.repeat(integ, 2) + g[:, 2] * np.repeat(de, 2)
        vl, vr = u[0::2].sum(), u[1::2].sum()
        if feedforward:
            vl += ref.v[k] + s * L * ref.omega[k]
            vr += ref.v[k] - s * L * ref.omega[k]
        x, y, th = integrate(x, y, th, vl, vr, dt, L, s)
    return pose


@pytest.mark.parametrize("feedforward", [False, True])
def test_pid_matches_an_independent_numpy_loop(feedforward):
    g = np.array([[1.0, 0.1, 0.05], [1.0, 0.1, 0.05], [1.5, 0.0, 0.0], [-1.5, 0.0, 0.0], [0.4, 0.0, 0.02], [-0.4, 0.0, 0.02]])
    ref = circle()
    p0 = (1.2, -0.1, 1.3)
    res = simulate(ref, PID(g, feedforward=feedforward), Robot(), initial_pose=p0)
    assert not res.diverged
    np.testing.assert_allclose(res.pose, pid_loop(ref, p0, g, 0.1, 0.1, 1.0, feedforward), rtol=0, atol=1e-12)


def test_wheel_sign_does_not_change_the_pose_of_body_speed_controllers():
    ref, p0 = infinity(), (0.69, -0.02, math.pi / 2)
    for c in (Kanayama(1.0, 20.0, 4.0), FuzzyPID(np.zeros(24), feedforward=True), PID(np.zeros(18), feedforward=True)):
        a = simulate(ref, c, Robot(wheel_sign="left_minus_right"), initial_pose=p0)
        b = simulate(ref, c, Robot(wheel_sign="standard"), initial_pose=p0)
        np.testing.assert_allclose(a.pose, b.pose, rtol=0, atol=1e-13)
        assert not np.allclose(a.commanded, b.commanded)


@pytest.mark.parametrize("feedforward", [False, True])
def test_swapping_wheel_blocks_compensates_the_wheel_sign(feedforward):
    g = np.array([[1.0, 0.2, -0.2, -0.5], [1.0, 0.2, -0.2, -0.5], [1.0, 0.2, -0.2, -0.5], [1.0, 0.2, 0.2, 0.5],
                  [1.0, 0.2, -0.2, -0.5], [1.0, 0.2, 0.2, 0.5]])  # fmt: skip
    swapped = g.reshape(3, 2, 4)[:, ::-1].reshape(24)
    ref, p0 = infinity(), (0.69, -0.02, math.pi / 2)
    a = simulate(ref, FuzzyPID(g, feedforward=feedforward), Robot(wheel_sign="left_minus_right"), initial_pose=p0)
    b = simulate(ref, FuzzyPID(swapped, feedforward=feedforward), Robot(wheel_sign="standard"), initial_pose=p0)
    np.testing.assert_allclose(a.pose, b.pose, rtol=0, atol=1e-12)
    np.testing.assert_allclose(a.commanded, b.commanded[:, ::-1], rtol=0, atol=1e-12)
    # Without the swap the same gains steer the wrong way.
    c = simulate(ref, FuzzyPID(g, feedforward=feedforward), Robot(wheel_sign="standard"), initial_pose=p0)
    assert c.metrics["after_first_update"]["mse_path"] > 10 * a.metrics["after_first_update"]["mse_path"]


def test_feedforward_alone_reproduces_the_reference_speeds():
    c = FuzzyPID(np.zeros(24), feedforward=True)
    c.reset(Robot(half_track=0.2))
    vl, vr = c.step((5.0, 5.0, 1.0), (0.0, 0.0, 0.0), v_r=0.4, omega_r=0.5)
    assert (vl, vr) == pytest.approx((0.5, 0.3), abs=1e-15)


def test_per_block_fis_and_sampling_options():
    g = np.tile([1.0, 0.3, 0.4, 0.8], 6)
    ref = infinity(T=20.0)
    one = simulate(ref, FuzzyPID(g))
    six = simulate(ref, FuzzyPID(g, fis=[paper_flc()] * 6))
    np.testing.assert_array_equal(one.pose, six.pose)
    mid = simulate(ref, FuzzyPID(g, sampling="midpoint"))
    assert not np.array_equal(mid.pose, one.pose)
    # Same first measurement: the two samplings differ by at most ~1e-2 per FLC call (three blocks, beta 0.8).
    d0 = np.abs(mid.commanded[0] - one.commanded[0])
    assert 0 < d0.max() < 3 * 0.8 * 1e-2
    narrow = simulate(ref, FuzzyPID(g, fis=paper_flc(sigma=0.08)))
    assert not np.array_equal(narrow.pose, one.pose)


def test_gain_names_and_round_trip():
    assert len(FUZZY_PID_GAIN_NAMES) == 24 and len(PID_GAIN_NAMES) == 18
    assert FUZZY_PID_GAIN_NAMES[:5] == ("Ke_x_L", "Kd_x_L", "alpha_x_L", "beta_x_L", "Ke_x_R")
    assert FUZZY_PID_GAIN_NAMES[-1] == "beta_theta_R"
    g = np.arange(24.0)
    c = FuzzyPID(g)
    np.testing.assert_array_equal(c.gains, g)
    np.testing.assert_array_equal(FuzzyPID(g.reshape(6, 4)).gains, g)
    np.testing.assert_array_equal(c.with_gains(2 * g).gains, 2 * g)
    assert c.with_gains(g).error_frame == "robot"
    np.testing.assert_array_equal(Kanayama(1, 2, 3).gains, [1, 2, 3])
    assert c.n_gains == 24 and PID(np.zeros(18)).n_gains == 18 and Kanayama().n_gains == 3


def one_input_fis():
    mf = (MembershipFunction("z", "gaussmf", (0.3, 0.0)),)
    return FIS(inputs=[Variable("a", (-1.0, 1.0), mf)], outputs=[Variable("u", (-1.0, 1.0), mf)], rules=[Rule((1,), (1,))])


@pytest.mark.parametrize(
    "make, exc, match",
    [
        (lambda: FuzzyPID(np.zeros(23)), ValueError, r"FuzzyPID: gains must have shape \(24,\)"),
        (lambda: FuzzyPID(np.full(24, np.nan)), ValueError, r"FuzzyPID: gains must be finite; gains\[0\]"),
        (lambda: FuzzyPID(np.zeros(24), error_frame="world"), ValueError, "error_frame must be one of robot, global"),
        (lambda: FuzzyPID(np.zeros(24), fis=one_input_fis()), ValueError, "must have 2 inputs"),
        (lambda: FuzzyPID(np.zeros(24), fis=[paper_flc()] * 3), TypeError, "fis must be a FIS or Type2FIS, or a sequence of 6"),
        (lambda: FuzzyPID(np.zeros(24), fis="paper"), TypeError, "fis must be a FIS"),
        (lambda: FuzzyPID(np.zeros(24), samples=1), ValueError, "samples must be >= 2"),
        (lambda: PID(np.zeros(24)), ValueError, r"PID: gains must have shape \(18,\)"),
        (lambda: PID([0.0] * 17 + [math.inf]), ValueError, r"gains must be finite; gains\[17\]"),
        (lambda: Kanayama(kx=math.nan), ValueError, "kx must be finite"),
        (lambda: Kanayama(ky="1"), TypeError, "ky must be a number"),
        (lambda: FuzzyPID("abc"), TypeError, "gains must be an array of real numbers"),
    ],
)
def test_bad_controller_arguments(make, exc, match):
    with pytest.raises(exc, match=match):
        make()


def test_step_and_reset_validate():
    c = Kanayama()
    with pytest.raises(ValueError, match="pose must be finite"):
        c.step((0.0, math.nan, 0.0), (0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match=r"reference_pose must be \(x, y, theta\)"):
        c.step((0.0, 0.0, 0.0), (0.0, 0.0))
    with pytest.raises(ValueError, match="v_r, omega_r and t must be finite"):
        c.step((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), v_r=math.inf)
    with pytest.raises(TypeError, match="robot must be a fpid_core.Robot"):
        c.reset(robot="robot")


def test_the_controller_registry_matches_the_classes_and_refuses_unknown_kinds():
    import inspect

    from fpid_core.control import KINDS, kind_for, kind_of
    from fpid_core.tuning import parametrization

    for name, kind in KINDS.items():
        c = kind.cls(np.zeros(kind.n_gains)) if kind.loop_gains else kind.cls()
        assert len(c.gains) == kind.n_gains and tuple(c.gain_names) == kind.gain_names
        # The structure a record carries is exactly the constructor's keywords beyond the gains.
        params = [p for p in inspect.signature(kind.cls).parameters if p != "gains"]
        assert set(kind.structure) == (set(params) if kind.loop_gains else set()), name
        assert len(kind.loop_signs) == len(kind.loop_gains)
        # build() and structure_of() go both ways: a controller made from another's structure is the same.
        gains = np.linspace(0.1, 2.0, kind.n_gains)
        built = kind.build(gains, **kind.structure_of(c))
        assert np.array_equal(built.gains, gains) and kind_for(built) is kind
        assert kind.structure_of(built) == kind.structure_of(c)
    assert kind_for(object()) is None
    # A kind no one registered is refused by name, not searched as a PID.
    with pytest.raises(ValueError, match="controller kind must be one of fuzzy_pid, pid, kanayama, got 'lqr'"):
        kind_of("lqr")
    with pytest.raises(ValueError, match="got 'lqr'"):
        parametrization.expand_gains("lqr", "mirrored", np.zeros(9))
    with pytest.raises(ValueError, match="got 'lqr'"):
        parametrization.flat_bounds("lqr", "mirrored", {}, "bounds")
