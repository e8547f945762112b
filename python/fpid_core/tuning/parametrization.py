"""How the gains are searched: the parametrisations, the search box and its log-scaled coordinates.

- ``"full"``: the controller's own gain vector (24 FuzzyPID, 18 PID, 3 Kanayama).
- ``"mirrored"``: one gain set per error loop (x, y, theta), copied to the L and R blocks with the sign each
  loop needs under the paper's wheel sign (:func:`expand_gains`): 12 fuzzy gains, 9 PID. Kanayama has no
  mirrored form.

A bound is ``[lo, hi]`` (linear) or ``[lo, hi, "log"]`` (searched in log10, ``lo > 0``); :class:`SearchBox`
maps between the searched coordinates and the parameters.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from .. import _libm
from ..control.kinds import KINDS, kind_of

PARAMETRIZATIONS = ("full", "mirrored")
LOOPS = ("x", "y", "theta")
FUZZY_GAINS = KINDS["fuzzy_pid"].loop_gains
PID_GAINS = KINDS["pid"].loop_gains
# Sign of each block's output needed for a positive error, blocks (x,L),(x,R),(y,L),(y,R),(theta,L),(theta,R)
# under the paper wheel sign: x pushes both wheels forward, y and theta turn left with vL > vR.
BLOCK_SIGN = (1.0, 1.0, 1.0, -1.0, 1.0, -1.0)
# The paper FLC's output falls with E and CE (slope about -1 at the origin), so its alpha and beta carry
# the opposite sign (the fuzzy kind's loop_signs).
FLC_SLOPE_SIGN = KINDS["fuzzy_pid"].loop_signs[2]


def flat_bounds(kind: str, parametrization: str, bounds: Mapping[str, Any], where: str) -> list[tuple[str, Any]]:
    """(name, bound) per searched coordinate, in the order :func:`expand_gains` reads them.

    Raises
    ------
    ValueError
        ``"<where>: must give every gain ..."`` when ``bounds`` misses one.
    """
    registered = kind_of(kind)
    if not registered.loop_gains:  # no loops to mirror: its own gains
        return [(g, bounds[g]) for g in registered.gain_names]
    names = registered.loop_gains
    try:
        if parametrization == "mirrored":
            return [(f"{g}_{loop}", bounds[loop][g]) for loop in LOOPS for g in names]
        blocks = ("x_L", "x_R", "y_L", "y_R", "theta_L", "theta_R")
        return [(f"{g}_{b}", bounds[g]) for b in blocks for g in names]
    except (KeyError, TypeError):
        per = "per loop x, y, theta" if parametrization == "mirrored" else "once"
        raise ValueError(f"{where}: must give every gain of {names} ({per})") from None


def expand_gains(kind: str, parametrization: str, params: Any) -> np.ndarray:
    """Map searched coordinates (rows) to the controller's gain vectors.

    Parameters
    ----------
    kind : {"fuzzy_pid", "pid", "kanayama"}
    parametrization : {"full", "mirrored"}
    params : array_like, shape (m, d) or (d,)
        ``d`` = 24 / 18 / 3 for ``"full"``; 12 (Ke, Kd, alpha, beta per loop x, y, theta) or 9 (kp, ki, kd
        per loop) for ``"mirrored"``, magnitudes.

    Returns
    -------
    ndarray, shape (m, n_gains)
    """
    p = np.atleast_2d(np.asarray(params, dtype=float))
    registered = kind_of(kind)
    if parametrization == "full" or not registered.loop_gains:
        return p
    per = len(registered.loop_gains)
    if p.shape[1] != 3 * per:
        raise ValueError(f"params must have {3 * per} columns for mirrored {kind}, got {p.shape[1]}")
    out = np.empty((p.shape[0], 6 * per))
    for j in range(3):
        for w in range(2):
            b = 2 * j + w
            s = BLOCK_SIGN[b]
            blk = p[:, per * j: per * (j + 1)].copy()
            for i, f in enumerate(registered.loop_signs):
                if f is not None:
                    blk[:, i] *= s * f
            out[:, per * b: per * (b + 1)] = blk
    return out


def expand_rows(kind: str, parametrization: str, params: Any, n_fis: int = 0) -> np.ndarray:
    """Searched coordinates (rows) to cost rows: the controller's gains (:func:`expand_gains`), then the last
    ``n_fis`` coordinates (a fuzzy system's, searched linearly) as they are."""
    p = np.atleast_2d(np.asarray(params, dtype=float))
    if n_fis == 0:
        return expand_gains(kind, parametrization, p)
    return np.hstack([expand_gains(kind, parametrization, p[:, :-n_fis]), p[:, -n_fis:]])


class SearchBox:
    """The box an optimizer searches: ``[lo, hi]`` bounds, the log-scaled ones searched in log10.

    Parameters
    ----------
    flat : sequence of (name, bound)
        As :func:`flat_bounds` returns; a bound is ``[lo, hi]`` or ``[lo, hi, "log"]``.
    """

    def __init__(self, flat: Sequence[tuple[str, Any]]) -> None:
        self.flat = list(flat)
        self.names = [n for n, _ in flat]
        lo = np.array([float(b[0]) for _, b in flat])
        hi = np.array([float(b[1]) for _, b in flat])
        self.log = np.array([len(b) == 3 and b[2] == "log" for _, b in flat])
        self.lo = np.where(self.log, _libm.log10(np.where(self.log, lo, 1.0)), lo)
        self.hi = np.where(self.log, _libm.log10(np.where(self.log, hi, 1.0)), hi)

    def params(self, z: np.ndarray) -> np.ndarray:
        """Searched coordinates -> parameters (rows)."""
        z = np.atleast_2d(z)
        return np.where(self.log, _libm.exp10(z), z)
