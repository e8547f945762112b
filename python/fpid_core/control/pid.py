"""A linear PID with the fuzzy PID's six loops: the baseline tuned with the same budget."""

from __future__ import annotations

from typing import Any

from .. import _core
from .base import PID_GAIN_NAMES, Controller, checked_error_frame, _gains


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
        self._error_frame = checked_error_frame(error_frame)
        self._feedforward = bool(feedforward)
        self._core = _core.LinearPID(g, self._error_frame, self._feedforward)

    error_frame = property(lambda self: self._error_frame)
    feedforward = property(lambda self: self._feedforward)

    def with_gains(self, gains: Any) -> PID:
        return PID(gains, self._error_frame, self._feedforward)

    def _describe(self) -> str:
        return f"error_frame={self._error_frame!r} feedforward={self._feedforward}"
