"""Kanayama et al. (1990): the classical kinematic tracking controller, with feed-forward."""

from __future__ import annotations

from typing import Any

from .. import _checks, _core
from .base import Controller, _gains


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
        vals = [_checks.number(name, v) for name, v in (("kx", kx), ("ky", ky), ("ktheta", ktheta))]
        self._core = _core.Kanayama(*vals)

    def with_gains(self, gains: Any) -> Kanayama:
        g = _gains(gains, 3, (1, 3), "Kanayama")
        return Kanayama(*g)

    def _describe(self) -> str:
        kx, ky, kt = self.gains
        return f"kx={kx:g} ky={ky:g} ktheta={kt:g}"
