"""Certified lower ends of the open-loop bound: no wheel-command sequence reaches an MSE below them.

:func:`fpid_core.rollout.bound.open_loop_bound` searches the feasible motor-speed sequences locally, so what it
finds is achievable (an upper end) but not proven minimal. This module gives each cell a lower end from a
convex problem that contains every feasible sequence, solved exactly, so that the true minimum lies in
``[lower, upper]``. A cell is "out of reach" only when its lower end is above the paper's value.

The model is the bound's (:mod:`fpid_core.rollout.bound`): motor speeds from rest, ``|m_k| <= vmax``,
``|m_k - m_{k-1}| <= a dt``, ``m_k = 0`` during the delay; applied speed ``g m + d`` per wheel (``g`` the slip
and radius gain, ``d`` the known disturbance); Eq. 19-21 with the true half track.

Two facts make it tractable:

- The feasible set ``C`` of one wheel's motor speeds is convex and symmetric, so ``gL mL - gR mR`` (the turn)
  and ``gL mL + gR mR`` (twice the speed) each range over exactly ``(gL + gR) C``: the heading is linear in
  one free sequence ``s`` in that set, and ``|s_k| <= S_k = (gL + gR) min(vmax, (k - D + 1) a dt)`` (the reach
  from rest).
- Keeping only the reach box ``|s_k| <= S_k`` (a superset of ``C``) leaves a least-squares problem over
  "positions" ``p_k`` whose steps ``p_k - p_{k-1}`` lie in given intervals, which a dynamic programme over the
  convex piecewise-quadratic cost-to-go solves exactly in O(N^2).

Per cell:

- ``mse_theta``: ``e_k = wrap(theta_r,k - theta_k)``. Wherever every reachable heading at sample ``k`` keeps the
  error inside one branch of the wrap (reach ``|beta| sum S`` smaller than the distance to the branch cut),
  ``e_k`` is affine in ``s`` and enters the least squares; elsewhere it contributes at least its distance to
  the nearest multiple of 2 pi over the reachable interval, squared. When no sample needs the second rule and
  the least-squares solution also keeps the rate limit ``|s_k - s_{k-1}| <= (gL + gR) a dt``, the lower end
  is the cell's exact minimum (``method = "exact"``).
- ``mse_x`` / ``mse_y``: ``x_k = x_0 + dt sum_{j<k} v_j cos(phi_j)``; each term is boxed by the products of the
  reachable speed interval and the range of ``cos`` (``sin``) over the reachable heading interval. Always a
  relaxation: it forgets that speed and heading are one sequence.

Certified: the returned value is the objective at the programme's solution lowered by its linearisation
gap over the box (convexity makes ``f(z) + min_box grad f(z) . (y - z)`` a lower bound of the box minimum for
any feasible ``z``), less a relative 1e-9 margin for rounding in evaluating it. No limit at all (the ideal
robot) gives the trivial lower end 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from .bound import _Plant  # bound.py imports this module

# Relative margin taken off every lower end for the rounding of its own evaluation (sums of ~1e3 terms in
# float64 are exact to ~1e-13 relative).
ROUNDING_MARGIN = 1e-9
# Headings this close to the wrap's branch cut [rad] count as crossing it.
_CUT_MARGIN = 1e-9
# Samples the rate-limit programme (dense, BVLS) keeps; later ones are dropped from it.
_RATE_PROBLEM_MAX = 200


@dataclass(frozen=True)
class LowerEnd:
    """A certified lower end of one cell."""

    value: float  # [m^2 or rad^2], the MSE over the window no feasible sequence goes below
    method: str  # "exact" (the cell's minimum), "relaxation" (a convex superset) or "none" (no limit: 0)
    # Motor speeds (N, 2) [m/s] of the programme's solution where it has one (the heading cell): feasible once
    # passed through the robot's actuation chain, and a start for the search of the upper end.
    motor: np.ndarray | None = field(default=None, repr=False, compare=False)


def _stepped_least_squares(b: np.ndarray, w: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """``p`` minimising ``sum_k w_k (b_k - p_k)^2`` over ``p_0 = 0``, ``lo_k <= p_k - p_{k-1} <= hi_k``, k = 1..n.

    ``b``, ``w`` have n + 1 entries (entry 0 unused), ``lo``, ``hi`` n (step k in entry k - 1). Dynamic
    programme over the cost-to-go ``F_k(p)``, kept as its derivative, a nondecreasing piecewise-linear
    function: moving one step is an infimal convolution with the step's interval (the part left of the
    minimiser shifts by ``lo``, the part right of it by ``hi``, a flat zero in between); a sample adds the
    line ``2 w_k (p - b_k)``. The minimiser of a step's argument is clipped back into the step's window.
    """
    n = lo.size
    xs = np.array([lo[0], hi[0]])  # breakpoints of the derivative's pieces
    sl = np.zeros(1)  # slope of each piece
    ic = np.zeros(1)  # intercept of each piece
    argmins = np.zeros(n)  # argmin of F_{k-1} for the step into sample k (F_0 lives at 0 alone)
    for k in range(1, n + 1):
        if k > 1:
            q, xs, sl, ic = _shift(xs, sl, ic, lo[k - 1], hi[k - 1])
            argmins[k - 1] = q
        sl = sl + 2.0 * w[k]
        ic = ic - 2.0 * w[k] * b[k]
    p = np.empty(n + 1)
    p[n] = _argmin(xs, sl, ic)
    for k in range(n, 0, -1):
        p[k - 1] = min(max(argmins[k - 1], p[k] - hi[k - 1]), p[k] - lo[k - 1])
    p[0] = 0.0
    return p


def _argmin(xs: np.ndarray, sl: np.ndarray, ic: np.ndarray) -> float:
    """Where the nondecreasing piecewise-linear derivative first reaches 0 (the domain's end if never)."""
    ending = np.flatnonzero(sl * xs[1:] + ic >= 0.0)  # pieces ending at or above 0
    if ending.size == 0:
        return float(xs[-1])
    i = int(ending[0])
    left = sl[i] * xs[i] + ic[i]
    if left >= 0.0 or sl[i] <= 0.0:
        return float(xs[i])
    return float(min(max(-ic[i] / sl[i], xs[i]), xs[i + 1]))


def _shift(xs: np.ndarray, sl: np.ndarray, ic: np.ndarray, lo: float,
           hi: float) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
    """The derivative of ``min_{q in [p - hi, p - lo]} F(q)`` from that of ``F``, and F's minimiser ``q``."""
    q = _argmin(xs, sl, ic)
    j = int(np.searchsorted(xs, q, side="left"))  # breakpoints left of q: pieces 0..j-1 (the last cut at q)
    r = int(np.searchsorted(xs, q, side="right"))  # first breakpoint right of q: pieces r-1.. (the first cut)
    lx, ls, li = np.append(xs[:j], q), sl[:j], ic[:j]
    rx, rs, ri = np.concatenate(([q], xs[r:])), sl[r - 1:], ic[r - 1:]
    # d_new(p) = d(p - lo) left of q + lo, 0 up to q + hi, d(p - hi) beyond.
    lx, li = lx + lo, li - ls * lo
    rx, ri = rx + hi, ri - rs * hi
    if hi > lo:
        return q, np.concatenate((lx, rx)), np.concatenate((ls, [0.0], rs)), np.concatenate((li, [0.0], ri))
    return q, np.concatenate((lx, rx[1:])), np.concatenate((ls, rs)), np.concatenate((li, ri))


def _certificate(f: float, grad: np.ndarray, z: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> float:
    """A lower end of a convex objective's minimum over the box ``[lo, hi]``, from its value ``f`` and gradient
    ``grad`` at a feasible ``z``: ``f`` plus the linearisation's minimum over the box (<= 0), less the rounding
    margin."""
    gap = float(np.sum(np.minimum(grad * (lo - z), grad * (hi - z))))
    return max(0.0, f + gap - ROUNDING_MARGIN * f)


def _certified(b: np.ndarray, w: np.ndarray, lo: np.ndarray, hi: np.ndarray, scale: float) -> tuple[float, np.ndarray]:
    """Lower end of ``min sum_k w_k (b_k - p_k)^2`` over the steps ``p_k - p_{k-1} = scale * u_{k-1}``, u in [lo, hi].

    Solved by :func:`_stepped_least_squares`, then certified by the linearisation gap at the solution's
    steps (clipped into the box): returns that lower end and the steps ``u``.
    """
    p = _stepped_least_squares(b, w, scale * lo, scale * hi)
    u = np.clip(np.diff(p) / scale, lo, hi)
    p = np.concatenate(([0.0], np.cumsum(scale * u)))
    r = w * (b - p)
    f = float(np.sum(r * (b - p)))
    # d f / d u_j = -2 scale sum_{k > j} w_k (b_k - p_k)
    grad = -2.0 * scale * np.cumsum(r[::-1])[::-1][1:]
    return _certificate(f, grad, u, lo, hi), u


def _rate_relaxation(b: np.ndarray, w: np.ndarray, step: np.ndarray, scale: float) -> tuple[float, np.ndarray]:
    """Lower end of ``min sum_k w_k (b_k - scale sum_{j<k} s_j)^2`` over ``|s_j - s_{j-1}| <= step_j`` (s_{-1} = 0).

    The rate limit alone (the speed limit dropped): a bounded linear least-squares problem in the
    increments, solved by :func:`scipy.optimize.lsq_linear` (BVLS, an active-set method that ends at the
    exact optimum) on the samples that carry weight, certified like :func:`_certified`. Returns the lower end
    and the turn sequence ``s`` of the solution.
    """
    from scipy.optimize import lsq_linear

    rows = np.flatnonzero(w)
    cols = int(rows[-1]) if rows.size else 0  # s_j with j < the last weighted sample matter
    if cols == 0:
        return float(np.sum(w * b * b)), np.zeros(step.size)
    root = np.sqrt(w[rows])
    # p_k = scale sum_{j<k} sum_{i<=j} delta_i = scale sum_{i<k} (k - i) delta_i
    lag = rows[:, None] - np.arange(cols)[None, :]
    a = root[:, None] * scale * np.maximum(lag, 0)
    target = root * b[rows]
    lo, hi = -step[:cols], step[:cols]
    free = hi > lo
    z = np.zeros(cols)
    if free.any():
        # BVLS stops after n iterations by default, often before its active set settles: give it room.
        z[free] = lsq_linear(a[:, free], target, bounds=(lo[free], hi[free]), method="bvls",
                             max_iter=50 * cols).x
    z = np.clip(z, lo, hi)
    r = target - a @ z
    f = float(r @ r)  # the samples outside ``rows`` have no weight
    grad = -2.0 * (a.T @ r)
    s = np.zeros(step.size)
    s[:cols] = np.cumsum(z)
    return _certificate(f, grad, z, lo, hi), s


def _branch_distance(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Per interval ``[lo, hi]``, its distance to the nearest multiple of 2 pi (0 if it holds one)."""
    two_pi = 2.0 * math.pi
    below = np.floor(hi / two_pi) * two_pi  # the largest multiple <= hi
    return np.where(below >= lo, 0.0, np.minimum(lo - below, below + two_pi - hi))


def _trig_range(lo: np.ndarray, hi: np.ndarray, phase: float) -> tuple[np.ndarray, np.ndarray]:
    """Range of ``cos(a - phase)`` over each interval ``[lo, hi]`` (phase pi/2 gives sin)."""
    a, b = lo - phase, hi - phase
    ends = np.stack([np.cos(a), np.cos(b)])
    low, high = ends.min(axis=0), ends.max(axis=0)
    # Interior multiples m pi are extremes: cos = +1 for even m, -1 for odd m.
    first, last = np.ceil(a / math.pi), np.floor(b / math.pi)
    count = last - first + 1
    first_even = np.mod(first, 2) == 0
    has_even = (count >= 2) | ((count == 1) & first_even)
    has_odd = (count >= 2) | ((count == 1) & ~first_even)
    return np.where(has_odd, -1.0, low), np.where(has_even, 1.0, high)


def _wrap(a: np.ndarray) -> np.ndarray:
    return np.remainder(a + math.pi, 2.0 * math.pi) - math.pi


def _theta_lower(base: np.ndarray, weight: np.ndarray, reach: np.ndarray, spread: np.ndarray, scale: float,
                 rate: float, top: float, moving: np.ndarray) -> tuple[float, bool, np.ndarray]:
    """Lower end of ``sum_k weight_k wrap(base_k - scale sum_{j<k} s_j)^2`` over the feasible turns ``s``.

    ``|s_k| <= reach_k`` (the reach from rest), ``|s_k - s_{k-1}| <= rate`` where ``moving``, ``|s_k| <= top``;
    ``spread_k`` is how far sample k's heading can move. The larger of two arguments, each a lower end:

    - by sample: where the reachable headings stay inside one branch of the wrap, the error is affine in
      ``s`` (a least-squares programme over those samples); elsewhere it is at least the reachable
      interval's distance to the nearest multiple of 2 pi;
    - by crossing: a sequence whose error never leaves (-pi, pi) has the unwrapped cost (the programme over
      every sample); one that leaves it has, at the first sample outside, an error at least ``pi - delta``
      from every multiple of 2 pi, ``delta`` the largest change of the error in one step.

    Returns the lower end (a sum, not yet a mean), whether it is the exact minimum, and the turns ``s`` of the
    programme it came from (a good start for a search of the upper end).
    """

    def programme(w: np.ndarray) -> tuple[float, bool, np.ndarray]:
        total, s = _certified(base, w, -reach, reach, scale)
        exact = not math.isfinite(rate) or bool(np.all(np.abs(np.diff(s, prepend=0.0)) <= rate * (1 + 1e-12)))
        if not exact:
            # Later samples dropped (each contributes >= 0) to keep the dense programme small.
            head = np.where(np.arange(w.size) <= _RATE_PROBLEM_MAX, w, 0.0)
            by_rate, s = _rate_relaxation(base, head, moving * rate, scale)
            if by_rate > total:
                total = by_rate
                exact = bool(np.all(head == w)) and bool(np.all(np.abs(s) <= top * (1 + 1e-12)))
        return total, exact, s

    affine = (base - spread > -math.pi + _CUT_MARGIN) & (base + spread < math.pi - _CUT_MARGIN)
    fixed = float(np.sum(weight * ~affine * _branch_distance(base - spread, base + spread) ** 2))
    by_sample, exact, turns = programme(weight * affine)
    by_sample += fixed
    exact = exact and not np.any(weight * ~affine)
    delta = float(np.max(np.abs(np.diff(base)) + scale * reach[: base.size - 1], initial=0.0))
    if exact or abs(base[0]) >= math.pi - delta or delta >= math.pi:
        return by_sample, exact, turns
    unwrapped, solved, all_turns = programme(weight)
    crossing = (math.pi - delta) ** 2 * (1.0 - ROUNDING_MARGIN)
    # When the unwrapped programme's solution is feasible (and below the crossing bound), its wrapped cost is at
    # most its unwrapped one: that lower end is reached, exact.
    by_crossing, exact_crossing = min(unwrapped, crossing), solved and unwrapped <= crossing
    if exact_crossing and by_crossing >= by_sample * (1.0 - ROUNDING_MARGIN):
        return by_crossing, True, all_turns
    return max(by_sample, by_crossing), False, all_turns if by_crossing > by_sample else turns


def lower_ends(plant: _Plant, ref: np.ndarray, p0: np.ndarray, dist: np.ndarray, k0: int,
               cells: tuple[str, ...]) -> dict[str, LowerEnd]:
    """Certified lower ends of the requested cells (see the module notes).

    ``plant`` is the bound's model of the robot, ``ref`` the ``(N+1, 6)`` reference, ``p0`` the start pose,
    ``dist`` the wheel disturbance ``(N+1, 2)`` [m/s], ``k0`` the window's first sample (0 or 1).
    """
    n = ref.shape[0] - 1
    rows = n + 1 - k0
    if not (math.isfinite(plant.vmax) or math.isfinite(plant.accel)):
        return {c: LowerEnd(0.0, "none") for c in cells}
    dt, delay = plant.dt, plant.delay
    gain = float(np.sum(plant.keep * plant.scale))  # gL + gR
    steps = np.arange(n)
    ramp = np.minimum(plant.vmax, (steps - delay + 1) * plant.step_limit)
    ramp = np.where(steps < delay, 0.0, ramp)  # a motor speed's reach from rest [m/s]
    reach = gain * ramp  # |s_k| <= reach_k, s = gL mL - gR mR (and gL mL + gR mR)
    beta = plant.sign * dt / (2.0 * plant.half_track)  # heading per unit of s [rad / (m/s)]
    d = dist[:n]
    turned = np.concatenate(([0.0], np.cumsum(plant.sign * (d[:, 0] - d[:, 1]) * dt / (2.0 * plant.half_track))))
    spread = abs(beta) * np.concatenate(([0.0], np.cumsum(reach)))  # how far sample k's heading can move
    weight = np.zeros(n + 1)
    weight[k0:] = 1.0
    out: dict[str, LowerEnd] = {}
    if "mse_theta" in cells:
        base = ref[:, 3] - p0[2] - turned  # the heading error with s = 0, on a continuous branch
        base = base[0] - 2.0 * math.pi * round(base[0] / (2.0 * math.pi)) + np.concatenate(
            ([0.0], np.cumsum(_wrap(np.diff(base)))))
        value, exact, turns = _theta_lower(base, weight, reach, spread, abs(beta), gain * plant.step_limit,
                                           gain * plant.vmax, np.where(steps < delay, 0.0, 1.0))
        # Motor speeds giving those turns (the programme's |beta| s is the heading's beta s): mL = -mR = s / G.
        turn = math.copysign(1.0, beta) * turns / gain
        out["mse_theta"] = LowerEnd(value / rows, "exact" if exact else "relaxation", np.column_stack([turn, -turn]))
    speed = 0.5 * reach  # |v - v_d| <= reach / 2
    v_d = 0.5 * (d[:, 0] + d[:, 1])
    # The heading the position moves along at step j: theta_{j+1} (Eq. 19-21 as printed) or theta_j (Euler).
    at = steps + 1 if plant.heading_first else steps
    centre, radius = p0[2] + turned[at], spread[at] + _CUT_MARGIN
    for cell, col, phase in (("mse_x", 1, 0.0), ("mse_y", 2, 0.5 * math.pi)):
        if cell not in cells:
            continue
        low, high = _trig_range(centre - radius, centre + radius, phase)
        corners = np.stack([(v_d - speed) * low, (v_d - speed) * high, (v_d + speed) * low, (v_d + speed) * high])
        lo, hi = corners.min(axis=0), corners.max(axis=0)
        pad = 1e-12 * (np.abs(lo) + np.abs(hi)) + 1e-300  # the products' rounding
        b = ref[:, col] - p0[col - 1]
        total, _ = _certified(b, weight, lo - pad, hi + pad, dt)
        out[cell] = LowerEnd(total / rows, "relaxation")
    return out


__all__ = ["ROUNDING_MARGIN", "LowerEnd", "lower_ends"]
