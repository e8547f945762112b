"""Tracking controllers: the paper's six-block fuzzy PI+PD, a linear PID with the same loops, and Kanayama's.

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

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from . import _checks, _core
from .fuzzy import FIS, paper_flc
from .robot import Robot

ERROR_FRAMES = ("robot", "global")
BLOCKS = ("x_L", "x_R", "y_L", "y_R", "theta_L", "theta_R")
#: Names of the 24 FuzzyPID gains in order (block-major: Ke, Kd, alpha, beta of each block).
FUZZY_PID_GAIN_NAMES = tuple(f"{g}_{b}" for b in BLOCKS for g in ("Ke", "Kd", "alpha", "beta"))
#: Names of the 18 PID gains in order (block-major: kp, ki, kd of each block).
PID_GAIN_NAMES = tuple(f"{g}_{b}" for b in BLOCKS for g in ("kp", "ki", "kd"))


def _gains(value: Any, n: int, shape2: tuple[int, int], who: str) -> np.ndarray:
    try:
        g = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{who}: gains must be an array of numbers, got {type(value).__name__}") from None
    if g.shape == shape2:
        g = g.reshape(-1)
    if g.shape != (n,):
        raise ValueError(f"{who}: gains must have shape ({n},) or {shape2}, got {g.shape}")
    bad = np.flatnonzero(~np.isfinite(g))
    if bad.size:
        raise ValueError(f"{who}: gains must be finite; gains[{bad[0]}] is {g[bad[0]]}")
    return g


def _frame(value: Any) -> str:
    if not isinstance(value, str) or value not in ERROR_FRAMES:
        raise ValueError(f"error_frame must be one of {', '.join(ERROR_FRAMES)}; got {_checks.shown(value)}")
    return value


class Controller:
    """Common interface of the tracking controllers (not instantiated directly)."""

    _core: _core.Controller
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
        """Clear the state; with ``robot``, also bind its ``dt``, ``half_track`` and ``wheel_sign``.

        A new controller is bound to ``Robot()`` (dt 0.1 s, L 0.1 m, paper sign).
        """
        if robot is not None:
            if not isinstance(robot, Robot):
                raise TypeError(f"robot must be a fpid_core.Robot, got {type(robot).__name__}")
            self._core.setup(robot.dt, robot.half_track, robot.wheel_sign)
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


class FuzzyPID(Controller):
    """The paper's tracking controller: six fuzzy PI+PD blocks, one per (error, wheel) pair.

    Each block computes ``E = sat(Ke e)``, ``CE = sat(Kd (e_k - e_{k-1}) / dt)`` (clipped to the FLC input
    ranges, ``[-1, 1]`` for the paper FLC), ``uf = FLC(E, CE)`` and ``u_k = alpha sum_{i<=k} uf_i dt +
    beta uf_k``. At the first step after :meth:`reset` the previous error is the current one, so ``CE = 0``.

    Parameters
    ----------
    gains : array_like, shape (24,) or (6, 4)
        Block-major: for blocks ``(x,L), (x,R), (y,L), (y,R), (theta,L), (theta,R)`` in this order, the four
        gains ``Ke, Kd, alpha, beta``. So ``gains[4 b + 0..3]`` belong to block ``b = 2 j + w`` (error
        ``j`` in x, y, theta; wheel ``w`` in L, R). Names: :data:`FUZZY_PID_GAIN_NAMES`.
    fis : FIS or sequence of 6 FIS, optional
        The fuzzy logic controller (2 inputs E, CE; 1 output), shared by all blocks or one per block.
        Default: :func:`fpid_core.paper_flc` (inputs clamped to their range).
    error_frame : {"robot", "global"}, optional
        Frame of the position errors (see the module notes). Default "robot".
    feedforward : bool, optional
        Add the reference speeds ``(v_r, omega_r)`` mapped to wheels (off in the paper-literal controller).
    samples : int, optional
        Output samples for centroid defuzzification (MATLAB: 101).
    sampling : {"linspace", "midpoint"}, optional
        Output sample placement: MATLAB's (endpoints included) or fuzzylite's (cell midpoints).

    Notes
    -----
    The blocks drive the wheels directly, so the gains' meaning depends on the robot's ``wheel_sign``: gains
    tuned under one convention behave identically under the other with the L and R blocks swapped
    (``gains.reshape(3, 2, 4)[:, ::-1]``). Feed-forward already follows the convention.
    """

    gain_names = FUZZY_PID_GAIN_NAMES

    def __init__(
        self,
        gains: Any,
        fis: FIS | Sequence[FIS] | None = None,
        error_frame: str = "robot",
        feedforward: bool = False,
        *,
        samples: int = 101,
        sampling: str = "linspace",
    ) -> None:
        g = _gains(gains, 24, (6, 4), "FuzzyPID")
        if fis is None:
            fis = paper_flc()
        systems = [fis] if isinstance(fis, FIS) else list(fis) if isinstance(fis, Sequence) else None
        if systems is None or len(systems) not in (1, 6) or not all(isinstance(s, FIS) for s in systems):
            raise TypeError("fis must be a FIS or a sequence of 6 FIS objects")
        for k, s in enumerate(systems):
            if s.n_inputs != 2 or s.n_outputs != 1:
                raise ValueError(
                    f"fis[{k}] must have 2 inputs (E, CE) and 1 output, got {s.n_inputs} inputs and {s.n_outputs} outputs"
                )
        self._fis = tuple(systems)
        self._samples, self._sampling = samples, sampling
        self._error_frame = _frame(error_frame)
        self._feedforward = bool(feedforward)
        engines = [s.engine(samples, sampling) for s in systems]
        self._core = _core.FuzzyPID(engines, g, self._error_frame, self._feedforward)

    error_frame = property(lambda self: self._error_frame)
    feedforward = property(lambda self: self._feedforward)

    @property
    def fis(self) -> FIS | tuple[FIS, ...]:
        """The FLC shared by all blocks, or the six per-block systems."""
        return self._fis[0] if len(self._fis) == 1 else self._fis

    @property
    def last_uf(self) -> np.ndarray:
        """FLC output ``uf`` of each block at the last :meth:`step`, shape (6,)."""
        return np.array(self._core.last_uf)

    def with_gains(self, gains: Any) -> FuzzyPID:
        return FuzzyPID(gains, self.fis, self._error_frame, self._feedforward, samples=self._samples,
                        sampling=self._sampling)

    def _describe(self) -> str:
        return f"error_frame={self._error_frame!r} feedforward={self._feedforward}"


class PID(Controller):
    """Linear PID with the FuzzyPID's six loops (the baseline tuned with the same budget).

    ``u = kp e + ki sum_{i<=k} e_i dt + kd (e_k - e_{k-1}) / dt`` per block, derivative 0 at the first step.

    Parameters
    ----------
    gains : array_like, shape (18,) or (6, 3)
        Block-major ``kp, ki, kd`` for blocks ``(x,L), (x,R), (y,L), (y,R), (theta,L), (theta,R)``; names in
        :data:`PID_GAIN_NAMES`.
    error_frame : {"robot", "global"}, optional
    feedforward : bool, optional
        Add the reference speeds mapped to wheels.
    """

    gain_names = PID_GAIN_NAMES

    def __init__(self, gains: Any, error_frame: str = "robot", feedforward: bool = False) -> None:
        g = _gains(gains, 18, (6, 3), "PID")
        self._error_frame = _frame(error_frame)
        self._feedforward = bool(feedforward)
        self._core = _core.LinearPID(g, self._error_frame, self._feedforward)

    error_frame = property(lambda self: self._error_frame)
    feedforward = property(lambda self: self._feedforward)

    def with_gains(self, gains: Any) -> PID:
        return PID(gains, self._error_frame, self._feedforward)

    def _describe(self) -> str:
        return f"error_frame={self._error_frame!r} feedforward={self._feedforward}"


class Kanayama(Controller):
    """Kanayama et al. (1990) kinematic tracking controller, with feed-forward.

    ``v = v_r cos(e3) + kx e1``, ``omega = omega_r + v_r (ky e2 + ktheta sin(e3))`` on robot-frame errors,
    mapped to wheel speeds through the robot's wheel-sign convention.

    Parameters
    ----------
    kx : float, optional
        [1/s]. Default 10.
    ky : float, optional
        [1/m^2]. Default 64.
    ktheta : float, optional
        [1/m]. Default 16. (The defaults are the usual textbook values; at dt = 0.5 s they are unstable.)
    """

    gain_names = ("kx", "ky", "ktheta")

    def __init__(self, kx: float = 10.0, ky: float = 64.0, ktheta: float = 16.0) -> None:
        vals = []
        for name, v in (("kx", kx), ("ky", ky), ("ktheta", ktheta)):
            if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
                raise TypeError(f"{name} must be a number, got {_checks.shown(v)}")
            if not math.isfinite(v):
                raise ValueError(f"{name} must be finite, got {_checks.shown(v)}")
            vals.append(float(v))
        self._core = _core.Kanayama(*vals)

    def with_gains(self, gains: Any) -> Kanayama:
        g = _gains(gains, 3, (1, 3), "Kanayama")
        return Kanayama(*g)

    def _describe(self) -> str:
        kx, ky, kt = self.gains
        return f"kx={kx:g} ky={ky:g} ktheta={kt:g}"


__all__ = [
    "BLOCKS",
    "ERROR_FRAMES",
    "FUZZY_PID_GAIN_NAMES",
    "PID_GAIN_NAMES",
    "Controller",
    "FuzzyPID",
    "Kanayama",
    "PID",
]
