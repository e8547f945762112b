"""The differential-drive robot: discrete kinematics (Mohamed & Abbas, Eq. 19-21) and its non-ideal options."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import _checks, _core, _libm, _limits, _names, _schema

WHEEL_SIGNS = ("left_minus_right", "standard")
#: The readings of Eq. 19-21 (docs/conventions.md), as the core names them.
INTEGRATIONS: tuple[str, ...] = tuple(_core.INTEGRATIONS)


def _number(name: str, value: Any) -> float:
    if not _checks.is_real(value):
        raise TypeError(f"{name} must be a number, got {_checks.shown(value)}")
    return float(value)


def _pair(name: str, value: Any, n: int) -> tuple[float, ...]:
    if _checks.is_real(value):
        return (float(value),) * n
    try:
        items = tuple(value)
    except TypeError:
        raise TypeError(f"{name} must be a number or a sequence of {n} numbers, got {_checks.shown(value)}") from None
    if len(items) != n:
        raise ValueError(f"{name} must have {n} values, got {len(items)}")
    return tuple(_number(f"{name}[{k}]", v) for k, v in enumerate(items))


def wheel_sine_disturbance(t: Any) -> np.ndarray:
    """The paper's unmodelled disturbance: ``0.1 sin(2 t)`` m/s added to both wheel speeds.

    Parameters
    ----------
    t : array_like
        Sample times [s].

    Returns
    -------
    ndarray, shape (len(t), 2)
        Columns ``[left, right]`` in m/s. Equal on both wheels, it cancels in the angular speed.
    """
    tt = np.asarray(t, dtype=float).reshape(-1)
    d = 0.1 * _libm.sin(2.0 * tt)
    return np.column_stack([d, d])


@dataclass(frozen=True)
class Robot:
    """A differential-drive robot stepped by Eq. 19-21 on the wheel linear speeds.

    ``theta += s (vL - vR) dt / (2 L)``, then ``x += (vL + vR)/2 cos(theta) dt`` and
    ``y += (vL + vR)/2 sin(theta) dt`` with the new heading (``integration="heading_first"``; ``"euler"`` uses
    the old one; ``"exact"`` drives the arc), ``s = +1`` for ``wheel_sign="left_minus_right"`` and ``s = -1``
    for ``"standard"``.

    Parameters
    ----------
    dt : float, optional
        Sampling interval [s]; the reference must be sampled with this step. Default 0.1.
    half_track : float, optional
        Half the distance between the wheels, L [m]. Default 0.1 (platform width 0.2 m).
    wheel_radius : float, optional
        R [m]; only used to report wheel angular speeds. Default 0.1.
    wheel_sign : {"left_minus_right", "standard"}, optional
        ``"left_minus_right"`` (default) turns with ``vL - vR`` as the paper writes it (Eq. 10, 21);
        ``"standard"`` with ``vR - vL``. (0.1 spelled the first ``"paper"``; still accepted, with a warning.)
        Controllers that think in (v, omega) map to wheels through the same convention.
    integration : {"heading_first", "euler", "exact"}, optional
        How one step is integrated. ``"heading_first"`` (default; 0.1: ``"paper"``) reads Eq. 19-21 as printed:
        the heading ``theta(k)`` is updated first and ``x(k)``, ``y(k)`` move along it (semi-implicit Euler);
        only then can a robot follow the chord headings of Eq. 36/39 and the positions at once, as Table 2's
        MSEs require.
        ``"euler"`` is explicit forward Euler, moving along the heading at the start of the step. ``"exact"``
        (not the paper's) is the arc a robot drives holding its wheel speeds over the step (zero-order hold):
        the position moves ``v dt sin(h)/h`` along ``theta + h``, ``h = omega dt / 2``. A path's references are
        consistent with one reading (:meth:`fpid_core.trajectories.Reference.consistent`).
    wheel_speed_limit : float or None, optional
        Saturation of each wheel's speed [m/s]; None (default) = no limit.
    wheel_accel_limit : float or None, optional
        Limit of each wheel's acceleration [m/s^2]: a motor moves from the speed it holds towards the command
        by at most ``wheel_accel_limit * dt`` per step, starting at rest. None (default) = no limit.
    delay_steps : int, optional
        Actuation delay in samples (commands before the first one are zero: the robot starts at rest).
    slip : float or (float, float), optional
        Fraction of the (left, right) wheel speed lost to slip, in ``[0, 1)``. Default 0.
    radius_scale : float or (float, float), optional
        True / nominal wheel radius for (left, right), > 0 (radius mismatch). Default 1.
    half_track_scale : float, optional
        True / nominal half track, > 0 (track-width mismatch): the robot turns with ``half_track *
        half_track_scale`` while controllers map to wheels with the nominal ``half_track``. Default 1.
    pose_noise_std : float or (float, float, float), optional
        Standard deviation of the Gaussian noise on the (x [m], y [m], theta [rad]) the controller sees; the
        true pose is integrated and scored. A single number applies to all three. Default 0 (off).
    noise_seed : int, optional
        Seed of the noise generator, reset at the start of every rollout (so rollouts are reproducible and
        candidates in a population see the same noise).

    Notes
    -----
    Actuation chain per step: commanded ``u_k`` -> delayed -> motor speed ``m_k = clip(m_{k-1} +
    clip(u_k - m_{k-1}, +-wheel_accel_limit dt), +-wheel_speed_limit)`` with ``m_{-1} = 0`` -> times ``(1 -
    slip) * radius_scale`` -> plus the additive disturbance (an argument of :func:`fpid_core.simulate`) ->
    integrated with the true half track ``half_track * half_track_scale``.
    """

    dt: float = 0.1
    half_track: float = 0.1
    wheel_radius: float = 0.1
    wheel_sign: str = "left_minus_right"
    integration: str = "heading_first"
    wheel_speed_limit: float | None = None
    wheel_accel_limit: float | None = None
    delay_steps: int = 0
    slip: Any = (0.0, 0.0)
    radius_scale: Any = (1.0, 1.0)
    half_track_scale: float = 1.0
    pose_noise_std: Any = (0.0, 0.0, 0.0)
    noise_seed: int = 0

    wheel_sine_disturbance = staticmethod(wheel_sine_disturbance)

    @staticmethod
    def paper_disturbance(t: Any) -> np.ndarray:
        """fpid 0.2's name of :meth:`wheel_sine_disturbance` (removed in 0.4)."""
        _names.warn_renamed("Robot.paper_disturbance", "Robot.wheel_sine_disturbance", stacklevel=3)
        return wheel_sine_disturbance(t)

    def __post_init__(self) -> None:
        for name in ("dt", "half_track", "wheel_radius", "half_track_scale"):
            v = _number(name, getattr(self, name))
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be finite and > 0, got {_checks.shown(v)}")
            object.__setattr__(self, name, v)
        for name in ("wheel_sign", "integration"):
            object.__setattr__(self, name, _names.current(name, getattr(self, name), stacklevel=4))
        if not isinstance(self.wheel_sign, str) or self.wheel_sign not in WHEEL_SIGNS:
            raise ValueError(f"wheel_sign must be one of {', '.join(WHEEL_SIGNS)}; got {self.wheel_sign!r}")
        if not isinstance(self.integration, str) or self.integration not in INTEGRATIONS:
            raise ValueError(f"integration must be one of {', '.join(INTEGRATIONS)}; got {self.integration!r}")
        for name in ("wheel_speed_limit", "wheel_accel_limit"):
            if getattr(self, name) is not None:
                lim = _number(name, getattr(self, name))
                if not lim > 0:
                    raise ValueError(f"{name} must be > 0 or None, got {_checks.shown(lim)}")
                object.__setattr__(self, name, lim)
        for name in ("delay_steps", "noise_seed"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
                raise TypeError(f"{name} must be an integer, got {_checks.shown(v)}")
            if not 0 <= v < 2**64:
                raise ValueError(f"{name} must be >= 0 (and < 2**64), got {v}")
            object.__setattr__(self, name, int(v))
        _limits.check("delay_steps", self.delay_steps, "delay_steps")
        if self.delay_steps >= 2**31:  # the core's int, whatever the limit was raised to
            raise ValueError(f"delay_steps must be < 2**31, got {self.delay_steps}")
        slip = _pair("slip", self.slip, 2)
        for s in slip:
            if not (math.isfinite(s) and 0.0 <= s < 1.0):
                raise ValueError(f"slip must be in [0, 1), got {_checks.shown(slip)}")
        scale = _pair("radius_scale", self.radius_scale, 2)
        for s in scale:
            if not (math.isfinite(s) and s > 0):
                raise ValueError(f"radius_scale must be finite and > 0, got {_checks.shown(scale)}")
        noise = _pair("pose_noise_std", self.pose_noise_std, 3)
        for s in noise:
            if not (math.isfinite(s) and s >= 0):
                raise ValueError(f"pose_noise_std must be finite and >= 0, got {_checks.shown(noise)}")
        object.__setattr__(self, "slip", slip)
        object.__setattr__(self, "radius_scale", scale)
        object.__setattr__(self, "pose_noise_std", noise)

        self._core_params().validate()

    def check_delay(self, samples: int, where: str = "robot") -> None:
        """ValueError unless the delay is shorter than a run of ``samples`` samples (``where`` names the robot):
        with a delay of the run's steps or more no command reaches the wheels."""
        if self.delay_steps and self.delay_steps >= samples - 1:
            raise ValueError(f"{where}.delay_steps = {self.delay_steps} is not shorter than the run's "
                             f"{samples - 1} steps: no command would reach the wheels")

    def to_core(self) -> _core.RobotParams:
        """The C++ parameter block (deprecated: the core types are private; :meth:`motor_speeds`,
        :meth:`drive` and :meth:`step` run the core's plant)."""
        _schema.deprecated("Robot.to_core() is deprecated and will be removed in fpid {removed_in}: the core's types "
                           "are private; use Robot.motor_speeds, Robot.drive or Robot.step", "0.4")
        return self._core_params()

    def _core_params(self) -> _core.RobotParams:
        # The C++ parameter block for these options (plant/compiled.py is the later stages' way to it).
        p = _core.RobotParams()
        p.dt, p.half_track, p.wheel_radius = self.dt, self.half_track, self.wheel_radius
        p.wheel_sign = self.wheel_sign
        p.integration = self.integration
        p.wheel_speed_limit = math.inf if self.wheel_speed_limit is None else self.wheel_speed_limit
        p.wheel_accel_limit = math.inf if self.wheel_accel_limit is None else self.wheel_accel_limit
        p.delay_steps = self.delay_steps
        p.slip_left, p.slip_right = self.slip
        p.radius_scale_left, p.radius_scale_right = self.radius_scale
        p.half_track_scale = self.half_track_scale
        p.noise_std_x, p.noise_std_y, p.noise_std_theta = self.pose_noise_std
        p.noise_seed = self.noise_seed
        return p

    def motor_speeds(self, delayed: Any) -> tuple[np.ndarray, np.ndarray]:
        """The motor speeds the actuation chain makes of a command sequence, from rest, as a rollout does.

        Parameters
        ----------
        delayed : array_like, shape (n, 2)
            Wheel-speed commands [m/s] (left, right) per step, as they reach the motors: after the actuation
            delay (``delay_steps`` zeros first, for commands as a controller sends them).

        Returns
        -------
        motor : ndarray, shape (n, 2)
            Motor speeds [m/s]: ``m_k = clip(m_{k-1} + clip(u_k - m_{k-1}, +-a dt), +-vmax)``, ``m_{-1} = 0``.
        limit : ndarray of uint8, shape (n, 2)
            Which limit set each: 0 none (the motor reached its command), 1 the acceleration limit alone (it
            ramped), 2 the speed limit (it is pinned).
        """
        motor, limit = _core.motor_sequence(self._core_params(), delayed)
        return motor, limit

    def drive(self, start: Any, motor: Any, disturbance: Any = None) -> np.ndarray:
        """The poses the robot drives through when its motors run at ``motor``, as a rollout integrates them.

        Parameters
        ----------
        start : array_like, shape (3,)
            ``(x [m], y [m], theta [rad])`` at the first sample.
        motor : array_like, shape (n, 2)
            Motor speeds [m/s] (left, right) of steps 0 .. n-1 (e.g. :meth:`motor_speeds`).
        disturbance : array_like, shape (n, 2), optional
            Added to the wheel speeds after slip and radius mismatch [m/s].

        Returns
        -------
        ndarray, shape (n + 1, 3)
            The poses at samples 0 .. n: each step's wheel speeds ``m (1 - slip) radius_scale + d`` integrated
            by Eq. 19-21 with the true half track, in :attr:`integration`'s reading.
        """
        poses: np.ndarray = _core.drive_sequence(self._core_params(), start, motor, disturbance)
        return poses

    def step(self, pose: Any, v_left: float, v_right: float) -> np.ndarray:
        """One step of Eq. 19-21 with the given (already actuated) wheel speeds.

        Parameters
        ----------
        pose : array_like, shape (3,)
            ``(x [m], y [m], theta [rad])`` at ``t_k``.
        v_left, v_right : float
            Wheel linear speeds [m/s] over ``[t_k, t_k + dt]``.

        Returns
        -------
        ndarray, shape (3,)
            The pose at ``t_k + dt``.
        """
        return _core.robot_step(self._core_params(), np.asarray(pose, dtype=float), _number("v_left", v_left),
                                _number("v_right", v_right))

    def wheel_angular_speed(self, v: Any) -> np.ndarray:
        """Wheel angular speed [rad/s] for wheel linear speed(s) ``v`` [m/s]: ``v / wheel_radius``."""
        return np.asarray(v, dtype=float) / self.wheel_radius

    def body_to_wheels(self, v: Any, omega: Any) -> tuple[np.ndarray, np.ndarray]:
        """Wheel speeds ``(vL, vR)`` that give body speeds ``v`` [m/s], ``omega`` [rad/s] under this wheel sign."""
        s = 1.0 if self.wheel_sign == "left_minus_right" else -1.0
        v = np.asarray(v, dtype=float)
        d = s * self.half_track * np.asarray(omega, dtype=float)
        return v + d, v - d


__all__ = ["WHEEL_SIGNS", "Robot", "wheel_sine_disturbance"]
__getattr__ = _names.renamed_attributes(__name__, {"paper_disturbance": "wheel_sine_disturbance"})
