"""Integrators that forget (LoopOptions.integral_leak, integral_band) in the six-loop controllers.

Closed forms on a constant error (the leak's geometric sum, the band's held integral), the options checked and
carried by records, recipes and configurations, the paper's controller unchanged when both are off, and the
generated C's bits.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import fpid_core
from fpid_core import FuzzyPID, PID, Robot
from fpid_core.trajectories import lissajous
from fpid_core.tuning import records
from fpid_core.tuning.recipes import RECIPES

from conftest import LOOP_TEST_GAINS, assert_generated_c_same_bits

LAW = (2.0, 30.0, 6.0)
PATH = lissajous(1.0, 0.8, 1.0 / 30.0, 1.0 / 20.0, phase=math.pi / 4, duration=20.0)
DT = 0.1


def _pid_integrating_x(ki: float = 2.0, **loop) -> PID:
    # Only the x loop's integral, on the left wheel: the command is ki * I_x.
    g = np.zeros(18)
    g[1] = ki
    return PID(g, error_frame="global", **loop)


def _steps(ctrl, pose, n: int) -> np.ndarray:
    ctrl.reset(Robot(dt=DT))
    return np.array([ctrl.step(pose, (0.0, 0.0, 0.0))[0] for _ in range(n)])


@pytest.mark.parametrize("cls, n", [(FuzzyPID, 24), (PID, 18)])
def test_bad_options_are_refused_naming_the_key(cls, n):
    for key in ("integral_leak", "integral_band"):
        with pytest.raises(ValueError, match=f"{key} must be >= 0.0, got -0.5"):
            cls(np.zeros(n), **{key: -0.5})
        with pytest.raises(ValueError, match=f"{key} must be finite"):
            cls(np.zeros(n), **{key: math.inf})
        with pytest.raises(TypeError, match=key):
            cls(np.zeros(n), **{key: "0.1"})
    c = cls(np.zeros(n), integral_leak=0.5, integral_band=0.05)
    assert (c.integral_leak, c.integral_band) == (0.5, 0.05)
    assert c._core.loop["integral_leak"] == 0.5 and c._core.loop["integral_band"] == 0.05
    assert c.with_gains(np.ones(n)).structure == c.structure
    assert "integral_leak=0.5 integral_band=0.05" in repr(c)


def test_the_core_refuses_what_python_would_and_unknown_keys():
    from fpid_core import _core

    with pytest.raises(ValueError, match="integral_band must be finite and >= 0, got -1"):
        _core.LinearPID(np.zeros(18), integral_band=-1.0)
    with pytest.raises(TypeError, match="unexpected keyword argument 'integral_lek'"):
        _core.LinearPID(np.zeros(18), integral_lek=1.0)


def test_the_leak_is_the_backward_euler_geometric_sum():
    # A constant error e = -x (the robot at x = 0.3 behind a reference at 0): I_n = e dt (1 - q^n) / (1 - q)
    # with q = 1 / (1 + leak dt), so the command levels off at ki e / leak instead of growing without end.
    leak, ki, e, n = 0.5, 2.0, -0.3, 60
    out = _steps(_pid_integrating_x(ki, integral_leak=leak), (0.3, 0.0, 0.0), n)
    q = 1.0 / (1.0 + leak * DT)
    k = np.arange(1, n + 1)
    np.testing.assert_allclose(out, ki * e * DT * (1 - q**k) / (1 - q), rtol=1e-12)
    plain = _steps(_pid_integrating_x(ki), (0.3, 0.0, 0.0), n)
    np.testing.assert_allclose(plain, ki * e * DT * k, rtol=1e-12)


def test_the_band_holds_the_integrators_far_from_the_reference_point():
    # 0.3 m from the reference point: outside a 0.2 m band nothing is integrated, inside a 0.5 m one it is.
    far = _steps(_pid_integrating_x(integral_band=0.2), (0.3, 0.0, 0.0), 10)
    near = _steps(_pid_integrating_x(integral_band=0.5), (0.3, 0.0, 0.0), 10)
    assert np.array_equal(far, np.zeros(10))
    np.testing.assert_allclose(near, 2.0 * -0.3 * DT * np.arange(1, 11), rtol=1e-12)
    # The fuzzy PI branch alike: with beta = 0 its output is alpha sum uf dt, zero while held.
    g = np.zeros(24)
    g[0], g[2] = 1.0, 1.0  # Ke, alpha of the (x, L) block
    held = _steps(FuzzyPID(g, error_frame="global", integral_band=0.2), (0.3, 0.0, 0.0), 5)
    free = _steps(FuzzyPID(g, error_frame="global", integral_band=0.5), (0.3, 0.0, 0.0), 5)
    assert np.array_equal(held, np.zeros(5)) and np.all(np.abs(np.diff(free)) > 0)


@pytest.mark.parametrize("cls, n", [(FuzzyPID, 24), (PID, 18)])
def test_both_off_is_the_controller_without_them_to_the_bit(cls, n):
    rng = np.random.default_rng(3)
    g = rng.uniform(-0.5, 0.5, n)
    start = (PATH.x[0], PATH.y[0] + 0.1, PATH.theta[0])
    robot = Robot(wheel_speed_limit=1.0, wheel_accel_limit=2.0)
    a = fpid_core.simulate(PATH, cls(g, feedforward=True, anti_windup="clamping"), robot, initial_pose=start)
    b = fpid_core.simulate(PATH, cls(g, feedforward=True, anti_windup="clamping", integral_leak=0.0,
                                     integral_band=0.0), robot, initial_pose=start)
    # A band no robot leaves never holds: the same bits as no band.
    c = fpid_core.simulate(PATH, cls(g, feedforward=True, anti_windup="clamping", integral_band=1e6), robot,
                           initial_pose=start)
    assert np.array_equal(a.commanded, b.commanded) and np.array_equal(a.commanded, c.commanded)


def test_records_recipes_and_configurations_carry_them(tmp_path):
    import dataclasses

    from fpid_core.cli.config import load as load_config

    ctrl = PID(np.zeros(18), feedforward=True, kanayama_base=LAW, integral_leak=0.2, integral_band=0.05)
    rec = records.controller_settings(ctrl, {})
    assert (rec["integral_leak"], rec["integral_band"]) == (0.2, 0.05)
    assert records.build_controller(rec, ctrl.gains).structure == ctrl.structure
    old = {k: v for k, v in rec.items() if not k.startswith("integral_")}
    assert records.build_controller(old, ctrl.gains).integral_leak == 0.0
    recipe = dataclasses.replace(RECIPES["default"], integral_leak=0.3)
    assert recipe.integral_leak == 0.3
    with pytest.raises(ValueError, match="integral_band must be >= 0.0"):
        dataclasses.replace(RECIPES["default"], integral_band=-1.0)
    path = tmp_path / "c.toml"
    path.write_text('[reference]\npath = "infinity"\n[controller]\nkind = "pid"\nintegral_leak = 0.5\n'
                    f'integral_band = 0.1\ngains = {[0.0] * 18}\n', encoding="utf-8")
    c = load_config(path).controller()
    assert (c.integral_leak, c.integral_band) == (0.5, 0.1)


@pytest.mark.parametrize("kind, mode", [("fuzzy_pid", "clamping"), ("fuzzy_pid", "none"), ("pid", "clamping"),
                                        ("pid", "back_calculation")])
@pytest.mark.parametrize("leak, band", [(0.4, 0.0), (0.0, 0.04), (0.4, 0.04)])
def test_generated_c_gives_the_same_bits(kind, mode, leak, band):
    cls = FuzzyPID if kind == "fuzzy_pid" else PID
    robot = Robot(wheel_speed_limit=1.0, wheel_accel_limit=2.0, delay_steps=1)
    ctrl = cls(LOOP_TEST_GAINS[kind] * 0.1, feedforward=True, anti_windup=mode, lateral_gain=3.0, kanayama_base=LAW,
               integral_leak=leak, integral_band=band)
    assert_generated_c_same_bits(ctrl, robot, PATH, "fgt", {"integral_leak": 0.0, "integral_band": 0.0})
