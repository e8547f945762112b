"""What every tracking controller shares: the error frames, the block layout, gain checks and the base class.

Every controller is a state machine evaluated in C++: :meth:`reset` binds a robot's ``dt``, half track
and wheel sign and clears the state, :meth:`step` maps one measured pose and reference sample to wheel
speeds ``(vL, vR)``. :func:`fpid_core.simulate` works on a private copy, so a controller object can be
reused for any number of rollouts.

Errors, per sample, with ``dx = x_r - x``, ``dy = y_r - y``:

* ``error_frame="robot"`` (default): ``e1 = cos(th) dx + sin(th) dy``, ``e2 = -sin(th) dx + cos(th) dy``,
  ``e3 = wrap(theta_r - theta)``;
* ``error_frame="global"`` (the paper written literally): ``(dx, dy, wrap(theta_r - theta))``.

Blocks ``b = 0..5`` pair error ``j`` with wheel ``w``: ``b = 2 j + w`` for ``j`` in (x, y, theta) and
``w`` in (L, R), i.e. ``(x,L), (x,R), (y,L), (y,R), (theta,L), (theta,R)``; ``vL`` sums the L blocks,
``vR`` the R blocks.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .. import _checks
from .. import _core as _native
from ..plant.robot import Robot

ERROR_FRAMES = ("robot", "global")
#: How an integrating controller holds its integrators against the wheel limits (see :class:`LoopController`).
ANTI_WINDUP = ("none", "clamping", "back_calculation")
#: The six-loop controllers' structure options beyond the paper's, with the paper controller's values: the
#: constructors' defaults, a recipe's, and what a record written before the options existed reads as.
LOOP_DEFAULTS: dict[str, Any] = {"anti_windup": "none", "tracking_time": 1.0, "lateral_gain": 0.0, "kanayama_base": None,
                 "observer_gain": 0.0, "observer_lead": False, "integral_leak": 0.0, "integral_band": 0.0}
#: The gains of a Kanayama base (``kanayama_base``), in order.
KANAYAMA_GAIN_NAMES = ("kx", "ky", "ktheta")
BLOCKS = ("x_L", "x_R", "y_L", "y_R", "theta_L", "theta_R")
#: Names of the 24 FuzzyPID gains in order (block-major: Ke, Kd, alpha, beta of each block).
FUZZY_PID_GAIN_NAMES = tuple(f"{g}_{b}" for b in BLOCKS for g in ("Ke", "Kd", "alpha", "beta"))
#: Names of the 18 PID gains in order (block-major: kp, ki, kd of each block).
PID_GAIN_NAMES = tuple(f"{g}_{b}" for b in BLOCKS for g in ("kp", "ki", "kd"))


def _gains(value: Any, n: int, shape2: tuple[int, int], who: str) -> np.ndarray:
    g = _checks.float_array(f"{who}: gains", value)
    if g.shape == shape2:
        g = g.reshape(-1)
    if g.shape != (n,):
        raise ValueError(f"{who}: gains must have shape ({n},) or {shape2}, got {g.shape}")
    bad = np.flatnonzero(~np.isfinite(g))
    if bad.size:
        raise ValueError(f"{who}: gains must be finite; gains[{bad[0]}] is {g[bad[0]]}")
    return g


def checked_error_frame(value: Any) -> str:
    if not isinstance(value, str) or value not in ERROR_FRAMES:
        raise ValueError(f"error_frame must be one of {', '.join(ERROR_FRAMES)}; got {_checks.shown(value)}")
    return value


class Controller:
    """Common interface of the tracking controllers (not instantiated directly)."""

    _core: _native.Controller
    gain_names: tuple[str, ...] = ()

    @property
    def n_gains(self) -> int:
        """Number of tunable gains."""
        return int(self._core.n_gains)

    @property
    def gains(self) -> np.ndarray:
        """A copy of the gain vector, in the order of :attr:`gain_names`."""
        return np.array(self._core.gains)

    def with_gains(self, gains: Any) -> Controller:
        """A new controller of the same kind and settings with other gains."""
        raise NotImplementedError

    def reset(self, robot: Robot | None = None) -> None:
        """Clear the state; with ``robot``, also bind its ``dt``, ``half_track``, ``wheel_sign``, wheel limits,
        actuation delay and integration reading.

        A new controller is bound to ``Robot()`` (dt 0.1 s, L 0.1 m, paper sign).
        """
        if robot is not None:
            if not isinstance(robot, Robot):
                raise TypeError(f"robot must be a fpid_core.Robot, got {type(robot).__name__}")
            inf = float("inf")
            self._core.setup(robot.dt, robot.half_track, robot.wheel_sign,
                             inf if robot.wheel_speed_limit is None else robot.wheel_speed_limit,
                             inf if robot.wheel_accel_limit is None else robot.wheel_accel_limit,
                             robot.delay_steps, robot.integration)
        self._core.reset()

    def step(
        self, pose: Any, reference_pose: Any, v_r: float = 0.0, omega_r: float = 0.0, t: float = 0.0
    ) -> tuple[float, float]:
        """One control update.

        Parameters
        ----------
        pose : array_like, shape (3,)
            Measured ``(x [m], y [m], theta [rad])``.
        reference_pose : array_like, shape (3,)
            Reference ``(x_r, y_r, theta_r)`` at the same instant.
        v_r, omega_r : float, optional
            Reference linear [m/s] and angular [rad/s] speeds (used by feed-forward and Kanayama).
        t : float, optional
            Time [s] (no controller here depends on it).

        Returns
        -------
        (float, float)
            Wheel speed commands ``(vL, vR)`` [m/s].
        """
        return self._core.step(pose, reference_pose, float(v_r), float(omega_r), float(t))

    def __repr__(self) -> str:
        return f"<{type(self).__name__} {self._describe()}>"

    def _describe(self) -> str:
        return ""


def checked_kanayama_base(value: Any) -> tuple[float, float, float] | None:
    """None, or the three gains (kx, ky, ktheta) of a Kanayama base, finite and >= 0."""
    if value is None:
        return None
    if isinstance(value, (str, bytes)) or not hasattr(value, "__len__") or len(value) != 3:
        raise ValueError(f"kanayama_base must be None or 3 gains (kx, ky, ktheta); got {_checks.shown(value)}")
    kx, ky, ktheta = (_checks.real(f"kanayama_base {n}", v, minimum=0.0) for n, v in zip(KANAYAMA_GAIN_NAMES, value))
    return kx, ky, ktheta


def checked_loop_options(anti_windup: Any = "none", tracking_time: Any = 1.0, lateral_gain: Any = 0.0,
                         kanayama_base: Any = None, observer_gain: Any = 0.0, observer_lead: Any = False,
                         integral_leak: Any = 0.0, integral_band: Any = 0.0) -> dict:
    """The structure options of the six-loop controllers (the keys of :data:`LOOP_DEFAULTS`, in order), checked:
    ValueError / TypeError naming the key."""
    if not isinstance(anti_windup, str) or anti_windup not in ANTI_WINDUP:
        raise ValueError(f"anti_windup must be one of {', '.join(ANTI_WINDUP)}; got {_checks.shown(anti_windup)}")
    return {
        "anti_windup": anti_windup,
        "tracking_time": _checks.real("tracking_time", tracking_time, positive=True),
        "lateral_gain": _checks.real("lateral_gain", lateral_gain, minimum=0.0),
        "kanayama_base": checked_kanayama_base(kanayama_base),
        "observer_gain": _checks.real("observer_gain", observer_gain, minimum=0.0, maximum=1.0),
        "observer_lead": _checks.flag("observer_lead", observer_lead),
        "integral_leak": _checks.real("integral_leak", integral_leak, minimum=0.0),
        "integral_band": _checks.real("integral_band", integral_band, minimum=0.0),
    }


class LoopController(Controller):
    """What the six-loop controllers (:class:`~fpid_core.FuzzyPID`, :class:`~fpid_core.PID`) share beyond the
    paper's structure: the error frame, feed-forward, anti-windup and lateral convergence.

    Anti-windup (``anti_windup``) acts against the wheel limits of the robot the controller runs on (its
    ``wheel_speed_limit`` and ``wheel_accel_limit``, bound by :meth:`reset` and by every rollout): the
    controller models the motors as the robot does and calls a wheel saturated when its command is outside what
    the motor can reach this step. ``"clamping"`` (conditional integration) holds each integrator whose
    increment would push a saturated wheel further out; ``"back_calculation"`` integrates and then pulls the
    wheel's integral terms back towards the reachable command with time constant ``tracking_time`` [s]. With
    either, the command is clipped to the speed limit. On a robot without limits neither does anything.

    Lateral convergence (``lateral_gain`` k [1/m]): the heading loops track ``theta_r + atan(k e2)``, ``e2``
    the robot-frame lateral error, so a robot beside the path turns towards it (``1 / k`` is the look-ahead
    distance). 0 is the paper's controller, where nothing turns a lateral error into a heading command.

    Kanayama base (``kanayama_base`` = ``(kx, ky, ktheta)``, with ``feedforward=True``): the fed-forward term
    is Kanayama's law ``v = v_r cos e3 + kx e1``, ``omega = omega_r + v_r (ky e2 + ktheta sin e3)`` (robot-frame
    errors) instead of the bare reference speeds, and the blocks add their correction on top of it: with
    every block at zero the controller is :class:`~fpid_core.Kanayama`. None (default) = off.

    Disturbance observer (``observer_gain`` lambda in [0, 1], 0 = off): each step the controller turns the
    change of the measured pose over the last period into the wheel speeds that moved it, subtracts the speeds
    its own copy of the motors says were applied (the robot's wheel limits and its ``delay_steps``, bound by
    :meth:`reset` and by every rollout), low-passes the difference, ``d += lambda (difference - d)``, and
    subtracts ``d`` from the next command. A wheel disturbance, slip or a radius or track mismatch is then
    cancelled within a step or two. ``observer_lead=True`` extrapolates ``d`` one step (``2 d - d_prev``),
    since the estimate is one period old when it acts. The copy of the motors must know the robot's actuation
    delay: on a robot whose delay is longer than its ``delay_steps`` says, the observer feeds the delay back
    and can lose the path (docs/holds.md).

    Integrators that forget (0 = off for both): ``integral_leak`` [1/s] multiplies each integral by
    ``1 / (1 + integral_leak dt)`` before the step's increment (time constant ``1 / integral_leak``), and
    ``integral_band`` [m] holds every integrator while the robot is farther than that from its reference
    point, so what a start offset or a transient put into the PI branches does not stay there.
    """

    def _set_structure(self, error_frame: Any, feedforward: Any, **loop: Any) -> dict:
        self._error_frame = checked_error_frame(error_frame)
        self._feedforward = bool(feedforward)
        self._loop = checked_loop_options(**loop)
        if self._loop["kanayama_base"] is not None and not self._feedforward:
            raise ValueError("kanayama_base needs feedforward=True: it replaces the fed-forward reference speeds")
        return {"error_frame": self._error_frame, "feedforward": self._feedforward, **self._loop}

    error_frame = property(lambda self: self._error_frame, doc='"robot" or "global".')
    feedforward = property(lambda self: self._feedforward, doc="Whether the reference speeds are fed forward.")
    anti_windup = property(lambda self: self._loop["anti_windup"], doc="One of :data:`ANTI_WINDUP`.")
    tracking_time = property(lambda self: self._loop["tracking_time"], doc="Back-calculation's Tt [s].")
    lateral_gain = property(lambda self: self._loop["lateral_gain"], doc="k [1/m] of theta_r + atan(k e2).")
    kanayama_base = property(lambda self: self._loop["kanayama_base"],
                             doc="(kx, ky, ktheta) of the Kanayama law fed forward, or None.")
    observer_gain = property(lambda self: self._loop["observer_gain"],
                             doc="lambda in [0, 1] of the disturbance observer; 0 = off.")
    observer_lead = property(lambda self: self._loop["observer_lead"],
                             doc="Whether the observer's estimate is extrapolated one step.")
    integral_leak = property(lambda self: self._loop["integral_leak"],
                             doc="Leak [1/s] of the integrators; 0 = off.")
    integral_band = property(lambda self: self._loop["integral_band"],
                             doc="Distance [m] from the reference point beyond which the integrators hold; 0 = off.")

    @property
    def structure(self) -> dict:
        """Every structure option as keywords of the constructor: ``error_frame``, ``feedforward`` and the keys
        of :data:`LOOP_DEFAULTS`."""
        return {"error_frame": self._error_frame, "feedforward": self._feedforward, **self._loop}

    def _describe(self) -> str:
        extra = "" if self._loop["anti_windup"] == "none" else f" anti_windup={self._loop['anti_windup']!r}"
        if self._loop["lateral_gain"]:
            extra += f" lateral_gain={self._loop['lateral_gain']!r}"
        if self._loop["kanayama_base"] is not None:
            extra += f" kanayama_base={self._loop['kanayama_base']!r}"
        if self._loop["observer_gain"]:
            extra += f" observer_gain={self._loop['observer_gain']!r} observer_lead={self._loop['observer_lead']}"
        for key in ("integral_leak", "integral_band"):
            if self._loop[key]:
                extra += f" {key}={self._loop[key]!r}"
        return f"error_frame={self._error_frame!r} feedforward={self._feedforward}{extra}"
