"""The paper's fuzzy PI+PD tracking controller: six FLC blocks, one per (error, wheel) pair."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from .. import _core as _native
from ..fuzzy import FIS, Type2FIS, paper_flc
from ..fuzzy.compiled import engine_of
from .base import FUZZY_PID_GAIN_NAMES, LoopController, _gains


class FuzzyPID(LoopController):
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
    fis : FIS, Type2FIS or sequence of 6 of them, optional
        The fuzzy logic controller (2 inputs E, CE; 1 output), shared by all blocks or one per block: type-1
        (:class:`FIS`) or interval type-2 (:class:`~fpid_core.fuzzy.Type2FIS`), all six of one kind.
        Default: :func:`fpid_core.paper_flc` (inputs clamped to their range).
    error_frame : {"robot", "global"}, optional
        Frame of the position errors (see the module notes). Default "robot".
    feedforward : bool, optional
        Add the reference speeds ``(v_r, omega_r)`` mapped to wheels (off in the paper-literal controller).
    samples : int, optional
        Output samples for centroid defuzzification (MATLAB: 101).
    sampling : {"linspace", "midpoint"}, optional
        Output sample placement: MATLAB's (endpoints included) or fuzzylite's (cell midpoints).
    anti_windup : {"none", "clamping", "back_calculation"}, optional
        How the blocks' integrators are held against the robot's wheel limits (:class:`LoopController`).
        Default "none", the paper's controller.
    tracking_time : float, optional
        Back-calculation's time constant [s], > 0.
    lateral_gain : float, optional
        k [1/m], >= 0: the heading blocks track ``theta_r + atan(k e2)``. 0 (default) = the paper's.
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

    Notes
    -----
    The blocks drive the wheels directly, so the gains' meaning depends on the robot's ``wheel_sign``: gains
    tuned under one convention behave identically under the other with the L and R blocks swapped
    (``gains.reshape(3, 2, 4)[:, ::-1]``). Feed-forward already follows the convention.
    """

    gain_names = FUZZY_PID_GAIN_NAMES
    _core: _native.FuzzyPID

    def __init__(
        self,
        gains: Any,
        fis: FIS | Type2FIS | Sequence[FIS | Type2FIS] | None = None,
        error_frame: str = "robot",
        feedforward: bool = False,
        *,
        samples: int = 101,
        sampling: str = "linspace",
        anti_windup: str = "none",
        tracking_time: float = 1.0,
        lateral_gain: float = 0.0,
        kanayama_base: Any = None,
        observer_gain: float = 0.0,
        observer_lead: bool = False,
        integral_leak: float = 0.0,
        integral_band: float = 0.0,
    ) -> None:
        g = _gains(gains, 24, (6, 4), "FuzzyPID")
        if fis is None:
            fis = paper_flc()
        kinds = (FIS, Type2FIS)
        systems = [fis] if isinstance(fis, kinds) else list(fis) if isinstance(fis, Sequence) else None
        if systems is None or len(systems) not in (1, 6) or not all(isinstance(s, kinds) for s in systems):
            raise TypeError("fis must be a FIS or Type2FIS, or a sequence of 6 of them")
        type1 = [s for s in systems if isinstance(s, FIS)]
        type2 = [s for s in systems if isinstance(s, Type2FIS)]
        if type1 and type2:
            raise TypeError("fis: the six blocks take FLCs of one kind, all FIS (type-1) or all Type2FIS (type-2)")
        for k, s in enumerate(systems):
            if s.n_inputs != 2 or s.n_outputs != 1:
                raise ValueError(
                    f"fis[{k}] must have 2 inputs (E, CE) and 1 output, got {s.n_inputs} inputs and {s.n_outputs} outputs"
                )
        self._fis = tuple(systems)
        self._samples, self._sampling = samples, sampling
        structure = self._set_structure(error_frame, feedforward, anti_windup=anti_windup,
                                        tracking_time=tracking_time, lateral_gain=lateral_gain,
                                        kanayama_base=kanayama_base, observer_gain=observer_gain,
                                        observer_lead=observer_lead, integral_leak=integral_leak,
                                        integral_band=integral_band)
        self._core = _native.FuzzyPID([engine_of(s, samples, sampling) for s in systems], g, **structure)
    samples = property(lambda self: self._samples, doc="Output samples of each FLC's defuzzification.")
    sampling = property(lambda self: self._sampling, doc='"linspace" (MATLAB) or "midpoint" (fuzzylite).')

    @property
    def fis(self) -> FIS | Type2FIS | tuple[FIS | Type2FIS, ...]:
        """The FLC shared by all blocks, or the six per-block systems."""
        return self._fis[0] if len(self._fis) == 1 else self._fis

    @property
    def last_uf(self) -> np.ndarray:
        """FLC output ``uf`` of each block at the last :meth:`step`, shape (6,)."""
        return np.array(self._core.last_uf)

    def with_gains(self, gains: Any) -> FuzzyPID:
        return FuzzyPID(gains, self.fis, samples=self._samples, sampling=self._sampling, **self.structure)
