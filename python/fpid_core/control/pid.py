"""A linear PID with the fuzzy PID's six loops: the baseline tuned with the same budget."""

from __future__ import annotations

from typing import Any

from .. import _core
from .base import PID_GAIN_NAMES, LoopController, _gains


class PID(LoopController):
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
    anti_windup : {"none", "clamping", "back_calculation"}, optional
        How each loop's integrator is held against the robot's wheel limits (:class:`LoopController`;
        one integral per loop feeds both wheels, so it holds when either saturated wheel would be pushed out).
    tracking_time : float, optional
        Back-calculation's time constant [s], > 0.
    lateral_gain : float, optional
        k [1/m], >= 0: the heading loop tracks ``theta_r + atan(k e2)``. 0 = off.
    kanayama_base : sequence of 3 floats, optional
        ``(kx, ky, ktheta)``, >= 0, with ``feedforward=True``: Kanayama's law is fed forward and the
        controller adds its correction to it (:class:`LoopController`). None (default) = off.
    observer_gain : float, optional
        lambda in [0, 1] of the wheel-speed disturbance observer (:class:`LoopController`); 0 (default) = off.
    observer_lead : bool, optional
        Extrapolate the observer's estimate one step. Default False.
    integral_leak : float, optional
        Leak [1/s], >= 0, of the integrators (:class:`LoopController`); 0 (default) = off.
    integral_band : float, optional
        Distance [m], >= 0, from the reference point beyond which the integrators hold; 0 (default) = off.
    """

    gain_names = PID_GAIN_NAMES

    def __init__(self, gains: Any, error_frame: str = "robot", feedforward: bool = False, *,
                 anti_windup: str = "none", tracking_time: float = 1.0, lateral_gain: float = 0.0,
                 kanayama_base: Any = None, observer_gain: float = 0.0, observer_lead: bool = False,
                 integral_leak: float = 0.0, integral_band: float = 0.0) -> None:
        g = _gains(gains, 18, (6, 3), "PID")
        structure = self._set_structure(error_frame, feedforward, anti_windup=anti_windup,
                                        tracking_time=tracking_time, lateral_gain=lateral_gain,
                                        kanayama_base=kanayama_base, observer_gain=observer_gain,
                                        observer_lead=observer_lead, integral_leak=integral_leak,
                                        integral_band=integral_band)
        self._core = _core.LinearPID(g, **structure)

    def with_gains(self, gains: Any) -> PID:
        return PID(gains, **self.structure)
