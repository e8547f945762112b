"""Headings and speeds a robot follows exactly: the columns of a reference consistent with one reading of Eq. 19-21.

A reference is *consistent* with an integration reading when pure feed-forward of its ``(v_k, omega_k)`` on
the ideal robot of that reading, from the first reference pose, lands on every later sample (position and
heading), up to rounding. Step ``k`` goes from sample ``k`` to ``k + 1``, so with ``phi_k`` the direction and
``c_k`` the length of the chord between them, and ``dt_k = t_{k+1} - t_k``:

- ``heading_first`` (Eq. 19-21 as printed: the position moves along the new heading): ``theta_{k+1} = phi_k``,
  the paper's backward chord heading (Eq. 36/39), with ``theta_0 = theta_1``; ``v_k = c_k / dt_k``.
- ``euler`` (along the old heading): ``theta_k = phi_k``, the forward chord, with ``theta_N = theta_{N-1}``;
  ``v_k = c_k / dt_k``.
- ``exact`` (the zero-order-hold arc): the arc from sample ``k`` tangent to ``theta_k`` through sample ``k + 1``
  turns by twice its angle to the chord, ``theta_{k+1} = 2 phi_k - theta_k``, and is ``h / sin(h)`` times the
  chord long, ``h = phi_k - theta_k``. ``theta_0`` is the tangent at sample 0 of the circle through samples 0, 1
  and 2, so a sampled circle gives back its tangent headings.

In every reading ``omega_k = (theta_{k+1} - theta_k) / dt_k``; the last sample, which starts no step, repeats
the last step's speeds. Headings are unwrapped and drive forwards; the source reference's heading at sample 0
only picks the branch (multiple of 2 pi). Standing samples (a chord below 1e-10 of the longest) do not turn.

Everything is computed with the C library's math (:mod:`fpid_core._libm`), so the bits do not depend on numpy.
"""

from __future__ import annotations

import math
from typing import Any, Literal, overload

import numpy as np

from .. import _checks, _core, _libm, _names

#: The readings of Eq. 19-21 a reference can be consistent with, as the core names them.
INTEGRATIONS: tuple[str, ...] = tuple(_core.INTEGRATIONS)

# Below this fraction of the longest chord a step counts as a standstill, where the chord has no direction.
_STANDSTILL = 1e-10


@overload
def integration_reading(value: Any, *, optional: Literal[False] = ...) -> str: ...
@overload
def integration_reading(value: Any, *, optional: bool) -> str | None: ...
def integration_reading(value: Any, *, optional: bool = False) -> str | None:
    """``value`` checked as a reading (its 0.1 spelling accepted with a warning).

    If ``optional``, None passes, and so does ``"none"``, its spelling in TOML files (which have no None).
    """
    if optional and (value is None or value == "none"):
        return None
    value = _names.current("integration", value, stacklevel=4)
    return _checks.choice("integration", value, INTEGRATIONS)


def heading_branch(theta: np.ndarray, near: float | None) -> np.ndarray:
    """Shift an unwrapped heading by the multiple of 2 pi that puts ``theta[0]`` closest to ``near``."""
    if near is None:
        return theta
    return theta + 2.0 * math.pi * round((near - theta[0]) / (2.0 * math.pi))


def fill_standstill(theta: np.ndarray, moving: np.ndarray) -> np.ndarray:
    """Give every standing entry the heading of the nearest earlier moving one (the first moving one for a
    standstill at the start)."""
    idx = np.where(moving, np.arange(theta.size), -1)
    idx = np.maximum.accumulate(idx)
    first = int(np.flatnonzero(moving)[0])
    idx[idx < 0] = first
    return theta[idx]


def _chords(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per step: the chord's direction (unwrapped; held over standstills), its length, and whether it moves."""
    dx, dy = np.diff(x), np.diff(y)
    length = _libm.hypot(dx, dy)
    moving = length > _STANDSTILL * float(np.max(length))
    if not moving.any():
        raise ValueError("cannot derive headings: the path never moves")
    return np.unwrap(fill_standstill(_libm.arctan2(dy, dx), moving)), length, moving


def _start_tangent(x: np.ndarray, y: np.ndarray, phi: np.ndarray, moving: np.ndarray) -> float:
    """The tangent at sample 0 of the circle through samples 0, 1, 2 (the chord itself when there is no circle).

    A chord of a circle points along the mean of the tangents at its ends, so ``phi_01 + phi_02 - phi_12`` is
    the tangent at sample 0: exact on a circle, O(h^2) off the tangent of a smooth curve.
    """
    if x.size < 3 or not (moving[0] and moving[1]):
        return float(phi[0])
    phi02 = float(_libm.arctan2(y[2:3] - y[0], x[2:3] - x[0])[0])
    phi02 = phi[0] + math.remainder(phi02 - phi[0], 2.0 * math.pi)
    return float(phi[0] + phi02 - phi[1])


def headings(t: np.ndarray, x: np.ndarray, y: np.ndarray, integration: str, near: float | None) -> np.ndarray:
    """The headings of samples ``(t, x, y)`` consistent with ``integration``, on the branch nearest ``near``.

    ``heading_first`` gives the paper's chord heading (Eq. 36/39) bit for bit.
    """
    phi, _, moving = _chords(x, y)
    if integration == "heading_first":
        theta = np.unwrap(np.concatenate([phi[:1], phi]))
    elif integration == "euler":
        theta = np.unwrap(np.concatenate([phi, phi[-1:]]))
    else:
        # theta_{k+1} = a_k theta_k + b_k with (a, b) = (-1, 2 phi_k) on a moving step, (1, 0) on a standing one:
        # theta_k = P_k (theta_0 + sum_{j<k} P_{j+1} b_j), P_k = a_0 ... a_{k-1} = +-1, all sums sequential.
        a = np.where(moving, -1.0, 1.0)
        sign = np.cumprod(np.concatenate([[1.0], a]))
        b = np.where(moving, 2.0 * phi, 0.0)
        theta0 = _start_tangent(x, y, phi, moving)
        theta = sign * np.cumsum(np.concatenate([[theta0], sign[1:] * b]))
    return heading_branch(theta, near)


def speeds(
    t: np.ndarray, x: np.ndarray, y: np.ndarray, theta: np.ndarray, integration: str
) -> tuple[np.ndarray, np.ndarray]:
    """``v`` and ``omega`` that drive ``integration``'s robot from each sample towards the next along ``theta``.

    With consistent headings they land on the next sample; with any other headings the heading is followed
    exactly and ``v`` is the chord's component along the direction the step moves in (negative where the
    heading points backwards).
    """
    step_dt = np.diff(t)
    turn = np.diff(theta)
    omega = turn / step_dt
    if integration == "heading_first":
        along = theta[1:]
    elif integration == "euler":
        along = theta[:-1]
    else:
        along = theta[:-1] + 0.5 * turn
    v = (np.diff(x) * _libm.cos(along) + np.diff(y) * _libm.sin(along)) / step_dt
    if integration == "exact":
        # The chord is sin(h) / h of the arc, h = half the turn (no cancellation in sin(h) / h; h = 0 is 1).
        h = 0.5 * turn
        nonzero = h != 0.0
        v[nonzero] *= h[nonzero] / _libm.sin(h[nonzero])
    return np.concatenate([v, v[-1:]]), np.concatenate([omega, omega[-1:]])


__all__ = ["INTEGRATIONS", "heading_branch", "headings", "integration_reading", "speeds"]
