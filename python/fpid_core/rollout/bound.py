"""The open-loop bound: the lowest MSE any sequence of wheel commands reaches on a case (issue 10).

For a reference path, a start pose, a wheel disturbance and a robot, :func:`open_loop_bound` minimises each
requested MSE cell (global-frame ``x_r - x``, ``y_r - y``, wrapped ``theta_r - theta``) over every wheel
motor-speed sequence the robot can realise. A controller only ever picks one such sequence (from what it
measures, without knowing the future), so no controller can go below the global minimum: tuned
controllers are reported as a ratio to it.

Model
-----
The robot of :class:`fpid_core.Robot`, run by the core's own plant (:meth:`~fpid_core.Robot.motor_speeds`,
:meth:`~fpid_core.Robot.drive`: the functions a rollout steps through): the motor speed of
each wheel follows ``m_k = clip(m_{k-1} + clip(u_k - m_{k-1}, -a dt, a dt), -vmax, vmax)`` from rest
(``m_{-1} = 0``), ``u_k`` the command delayed by ``delay_steps`` (zeros before the first), ``a`` the
wheel-acceleration limit and ``vmax`` the wheel-speed limit; the applied wheel speed is ``m_k (1 - slip)
radius_scale + d_k``; Eq. 19-21 integrate it with the true half track ``half_track * half_track_scale``
(``integration="heading_first"``: position along the new heading; ``"euler"``: along the old one). Every feasible motor-speed sequence ``m`` (``|m_k| <= vmax``,
``|m_k - m_{k-1}| <= a dt``, ``m_k = 0`` during the delay) is produced by the command ``u_k = m_{k+D}``,
so the bound searches the feasible ``m`` directly. Pose noise only changes what a controller sees, never
the true pose that is scored, so it does not enter the bound (which knows everything).

Method
------
Unrolled, the heading is a running sum of the angular speeds and the position a running sum of ``v cos``
/ ``v sin`` of the heading, so the Jacobian of the poses with respect to the wheel speeds has the closed
form ``d x_k / d omega_j = -dt (y_k - y_j)`` (``y_{j+1}`` under Euler), ``d y_k / d omega_j = dt (x_k -
x_j)``, ``d theta_k / d omega_j = dt``, ``d(x_k, y_k) / d v_j = dt (cos, sin)(phi_j)`` for ``j < k``. Its
products with a vector and its transpose are running sums: O(N) each, never an N x N matrix. Each cell is
minimised on its own by :func:`scipy.optimize.least_squares` (``trf`` with LSMR on that operator):

- no acceleration limit: over the motor speeds, with the speed limit as box bounds;
- with an acceleration limit, two exact parametrisations of the feasible set, alternated (30 / 20 / 20 /
  30 % of the budget, each phase starting from the previous one's feasible result):

  * "targets": a command per step in ``|u_k| <= vmax``, passed through the robot's own actuation chain.
    Every command gives a feasible ``m`` and every feasible ``m`` is its own command, and the Jacobian
    keeps the conditioning of the speed-only case; but a command beyond reach has no gradient, so a ramp
    at the rate limit stalls it.
  * "increments": ``delta_k = m_k - m_{k-1}`` in the box ``|delta_k| <= a dt``, ``m = clip(cumsum(delta),
    -vmax, vmax)``. Clipping a running sum never lengthens a step (the clip is 1-Lipschitz), so again every
    point is feasible and every feasible ``m`` is reached. An active rate limit is a bound here (trf's home
    ground), but the double running sum conditions the steps badly.

Exact: the model (the core's plant itself; tested against :func:`fpid_core.simulate` to the bit),
the gradient, and the feasibility of the returned sequences (each is passed through the robot's own
actuation chain, the identity on feasible sequences up to rounding, and its MSE re-evaluated from the
rollout). Local: the minimisation. The problem is not convex (the heading enters through ``cos``/``sin``),
so each start ends in a local minimum at best, and the reported cell is the best found over the starts:
an achievable upper end of the true minimum, not a proof. ``converged`` says whether the best two starts agree
(with one start: whether the optimizer stopped on a tolerance rather than on its evaluation budget).

Lower end
---------
:mod:`fpid_core.rollout.lower_bound` brackets each cell from below with a convex programme that contains
every feasible sequence, solved exactly and certified: the true minimum lies in ``[lower, cells]``. For the
heading cell the programme is often the exact problem (``lower_method = "exact"``); for the position cells it
is a relaxation (speed and heading boxed separately), tight where the reach from rest decides, loose elsewhere.
"""

from __future__ import annotations

import copy
import math
import time
import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import _checks
from .._io import jsonable
from ..plant.robot import Robot
from .lower_bound import lower_ends
from .simulate import _disturbance, _initial_pose, robot_for, _window, reference_array

CELLS = ("mse_x", "mse_y", "mse_theta")
_CELL_INDEX = {"mse_x": 0, "mse_y": 1, "mse_theta": 2}

#: The best two starts of a cell agree when they differ by at most ``AGREE_RTOL * best + AGREE_ATOL``.
AGREE_RTOL = 1e-3
#: Absolute floor of the agreement test [m^2 or rad^2]: six orders below the paper's smallest cell, so
#: two starts that both reach "zero" to that scale agree.
AGREE_ATOL = 1e-12
#: Evaluation budget of one start of one cell when ``max_nfev`` is None. With LSMR's inexact steps the
#: last digits come slowly: on the paper's cases the cells are within 0.1 % after ~20 evaluations.
DEFAULT_MAX_NFEV = 60
# Relative cost and step tolerances of least_squares: a zero-residual case still runs to rounding (its
# cost falls by orders of magnitude per step, far from a 1e-10 relative change).
_TOL = 1e-10
# Gradient tolerance (the scaled first-order optimality in MSE units).
_GTOL = 1e-15
# Largest finite wheel-speed [m/s] or acceleration [m/s^2] limit the bound takes (1000 km/s); beyond it, "no limit".
_LARGEST_LIMIT = 1e6
# Standard deviation of the random start perturbations, as a fraction of the reference's top wheel speed.
_START_SPREAD = 0.2


@dataclass(frozen=True)
class _Plant:
    """What the bound models of a :class:`~fpid_core.Robot`, in plain numbers."""

    dt: float  # [s]
    half_track: float  # L [m], the true one (nominal half_track * half_track_scale)
    sign: float  # +1 paper wheel sign (theta += (vL - vR) dt / 2L), -1 standard
    heading_first: bool  # integration "heading_first" (position along the new heading) vs "euler"
    keep: np.ndarray  # (1 - slip) per wheel, shape (2,)
    scale: np.ndarray  # radius_scale per wheel, shape (2,)
    vmax: float  # wheel-speed limit [m/s], inf = none
    accel: float  # wheel-acceleration limit [m/s^2], inf = none
    delay: int  # actuation delay [samples]
    robot: Robot  # its motors and kinematics, run by the core (Robot.motor_speeds, Robot.drive)

    @property
    def step_limit(self) -> float:
        """Largest motor-speed change in one step, ``a dt`` [m/s]."""
        return self.accel * self.dt


def _limit(name: str, value: Any) -> float:
    """A limit of the robot: None or +inf means none, otherwise finite and > 0."""
    if value is None:
        return math.inf
    if not _checks.is_real(value):
        raise TypeError(f"robot.{name} must be a number or None, got {value!r}")
    v = float(value)
    if math.isnan(v) or not v > 0:
        raise ValueError(f"robot.{name} must be > 0 (or None / inf for no limit), got {v!r}")
    if math.isfinite(v) and v > _LARGEST_LIMIT:
        # The search works with the limit as a box: a finite one this wide overflows its arithmetic.
        raise ValueError(f"robot.{name} = {v!r} is above {_LARGEST_LIMIT:g}; pass None or inf for no limit")
    return v


def _plant(robot: Robot) -> _Plant:
    if robot.integration not in ("heading_first", "euler"):
        # The closed-form Jacobian below is that of the two Euler readings; the arc's would need its own.
        raise ValueError(f"open_loop_bound models integration heading_first and euler; got robot.integration="
                         f"{robot.integration!r}")
    return _Plant(
        dt=robot.dt,
        half_track=robot.half_track * robot.half_track_scale,  # the plant's true track
        sign=1.0 if robot.wheel_sign == "left_minus_right" else -1.0,
        heading_first=robot.integration == "heading_first",
        keep=1.0 - np.asarray(robot.slip, dtype=float),
        scale=np.asarray(robot.radius_scale, dtype=float),
        vmax=_limit("wheel_speed_limit", robot.wheel_speed_limit),
        accel=_limit("wheel_accel_limit", robot.wheel_accel_limit),
        delay=robot.delay_steps,
        robot=robot,
    )


def _chain_source(plant: _Plant, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Motor speeds (n, 2) [m/s] from already-delayed commands ``u`` (n, 2): the robot's rate and speed clip
    (:meth:`Robot.motor_speeds <fpid_core.Robot.motor_speeds>`, the core's own chain).

    Also returns, per sample and wheel, the index ``j`` of the command the motor speed moves with (``m_k =
    u_j + const``: ``j = k`` where the command is reached, the ramp's start while the rate is clipped), or -1
    where it is pinned at the speed limit (or ramping from rest): the derivative of the chain.
    """
    motor, limit = plant.robot.motor_speeds(u)
    k = np.arange(u.shape[0])[:, None]
    own = np.where(limit == 0, k, -1)  # reached: moves with its own command; pinned: with none
    # While the rate limit alone acts, the motor keeps the source of the last step it did not ramp in.
    last = np.maximum.accumulate(np.where(limit != 1, k, -1), axis=0)
    source = np.where(last >= 0, own[np.maximum(last, 0), np.arange(2)[None, :]], -1)
    return motor, source.astype(np.intp)


def _chain(plant: _Plant, u: np.ndarray) -> np.ndarray:
    """Motor speeds (n, 2) [m/s] from already-delayed commands ``u`` (n, 2) (see :func:`_chain_source`).

    Feasible sequences pass unchanged (to rounding), so this is also the projection of an optimizer's
    sequence onto what the robot can do.
    """
    return _chain_source(plant, u)[0]


def _motor_speeds(plant: _Plant, commanded: np.ndarray) -> np.ndarray:
    """Motor speeds (n, 2) [m/s] a robot reaches from the controller commands (n, 2): delay, then the chain."""
    delayed = np.zeros_like(commanded)
    delayed[plant.delay:] = commanded[: commanded.shape[0] - plant.delay]
    return _chain(plant, delayed)


def _wrap(a: np.ndarray) -> np.ndarray:
    """Angles wrapped to (-pi, pi]."""
    r = np.remainder(a + math.pi, 2.0 * math.pi) - math.pi
    return np.where(r <= -math.pi, r + 2.0 * math.pi, r)


def _errors(ref: np.ndarray, pose: np.ndarray) -> np.ndarray:
    """Global-frame errors (N+1, 3): ``x_r - x``, ``y_r - y``, ``wrap(theta_r - theta)``."""
    e = ref[:, 1:4] - pose
    e[:, 2] = _wrap(e[:, 2])
    return e


def _revsum(a: np.ndarray) -> np.ndarray:
    """``out[j] = sum(a[j:])``."""
    return np.cumsum(a[::-1])[::-1]


class _Problem:
    """One case: the residuals of one cell and their Jacobian operator, in the optimizer's variables."""

    def __init__(self, plant: _Plant, ref: np.ndarray, p0: np.ndarray, dist: np.ndarray, k0: int) -> None:
        self.plant, self.ref, self.p0, self.k0 = plant, ref, p0, k0
        self.N = ref.shape[0] - 1
        self.dist = dist[: self.N]  # the disturbance at sample N is never integrated
        self.free = self.N - plant.delay  # motor speeds the delay leaves free (steps delay..N-1)
        self.rate = math.isfinite(plant.accel)
        # Variables: "speeds" (no rate limit), else "targets" or "increments" (see the module notes).
        self.mode = "targets" if self.rate else "speeds"
        self.rows = self.N + 1 - k0  # samples in the MSE window
        g = plant.keep * plant.scale
        # d(v, omega)/d(mL, mR) per wheel: v = (gL mL + gR mR)/2, omega = s (gL mL - gR mR) / (2 L)
        self.dv = 0.5 * g
        self.dw = plant.sign / (2.0 * plant.half_track) * np.array([1.0, -1.0]) * g

    # -- variables -> motor speeds -------------------------------------------------------------------------

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        lim = self.plant.step_limit if self.mode == "increments" else self.plant.vmax
        n = 2 * self.free
        return np.full(n, -lim), np.full(n, lim)

    def motor(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Motor speeds (N, 2) of steps 0..N-1 for variables ``z``, and what their derivative needs: the
        chain's source indices ("targets") or the unclipped mask of the running sum ("increments"); nothing
        (an empty array) for plain speeds."""
        m = np.zeros((self.N, 2))
        free = z.reshape(self.free, 2)
        aux = np.empty((0, 2))
        if self.mode == "targets":
            free, aux = _chain_source(self.plant, free)
        elif self.mode == "increments":
            c = np.cumsum(free, axis=0)
            aux = np.abs(c) <= self.plant.vmax
            free = np.clip(c, -self.plant.vmax, self.plant.vmax)
        m[self.plant.delay:] = free
        return m, aux

    def variables(self, m: np.ndarray) -> np.ndarray:
        """Variables ``z`` of a feasible motor-speed sequence (N, 2)."""
        free = m[self.plant.delay: self.N]
        if self.mode == "increments":
            free = np.diff(free, axis=0, prepend=np.zeros((1, 2)))
        # Rounding can put a value a hair past the box; trf needs a start inside it.
        lo, hi = self.bounds()
        return np.clip(free.ravel(), lo, hi)

    def project(self, m: np.ndarray) -> np.ndarray:
        """The feasible sequence (N, 2) the robot makes of motor-speed targets ``m`` (the actuation chain)."""
        held = m.copy()
        held[: self.plant.delay] = 0.0
        return _chain(self.plant, held)

    # -- evaluation ----------------------------------------------------------------------------------------

    def poses(self, m: np.ndarray) -> np.ndarray:
        return self.plant.robot.drive(self.p0, m, self.dist)

    def mse(self, m: np.ndarray) -> np.ndarray:
        """``(mse_x, mse_y, mse_theta)`` on the window for motor speeds ``m`` (N, 2)."""
        e = _errors(self.ref, self.poses(m))[self.k0:]
        return np.mean(e * e, axis=0)

    def residuals(self, z: np.ndarray, cell: int) -> np.ndarray:
        m, _ = self.motor(z)
        e = _errors(self.ref, self.poses(m))[self.k0:, cell]
        return e / math.sqrt(self.rows)

    def jacobian(self, z: np.ndarray, cell: int) -> Any:
        from scipy.sparse.linalg import LinearOperator

        plant, N, delay = self.plant, self.N, self.plant.delay
        m, aux = self.motor(z)
        pose = self.poses(m)
        dt = plant.dt
        along = pose[1:, 2] if plant.heading_first else pose[:-1, 2]
        c, s = np.cos(along), np.sin(along)
        # Where omega_j starts to move the position: x_j under Eq. 19-21 as printed, x_{j+1} under Euler.
        xs, ys = (pose[:-1, 0], pose[:-1, 1]) if plant.heading_first else (pose[1:, 0], pose[1:, 1])
        xk, yk = pose[1:, 0], pose[1:, 1]
        # d(residual)/d(pose) = -1 / sqrt(rows); the all_samples window's sample 0 is fixed by the start pose.
        scale = -dt / math.sqrt(self.rows)
        skip = 1 - self.k0  # the rows of the window before sample 1 (0 or 1)

        def body(p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            pm = np.zeros((N, 2))
            free = p.reshape(self.free, 2)
            if self.mode == "targets":
                free = np.where(aux >= 0, free[np.maximum(aux, 0), [0, 1]], 0.0)
            elif self.mode == "increments":
                free = np.cumsum(free, axis=0) * aux
            pm[delay:] = free
            return pm @ self.dv, pm @ self.dw

        def matvec(p: np.ndarray) -> np.ndarray:
            pv, pw = body(np.ravel(p))
            if cell == 2:
                d = np.cumsum(pw)
            else:
                cw, trig = np.cumsum(pw), c if cell == 0 else s
                if cell == 0:
                    d = np.cumsum(trig * pv) - yk * cw + np.cumsum(ys * pw)
                else:
                    d = np.cumsum(trig * pv) + xk * cw - np.cumsum(xs * pw)
            return np.concatenate((np.zeros(skip), scale * d))

        def rmatvec(q: np.ndarray) -> np.ndarray:
            q = np.ravel(q)[skip:]
            rq = _revsum(q)
            if cell == 2:
                gv, gw = np.zeros(N), rq
            elif cell == 0:
                gv, gw = c * rq, -(_revsum(yk * q) - ys * rq)
            else:
                gv, gw = s * rq, _revsum(xk * q) - xs * rq
            gm = scale * (np.outer(gv, self.dv) + np.outer(gw, self.dw))[delay:]
            if self.mode == "targets":
                moved = aux >= 0
                gm = np.column_stack([np.bincount(aux[moved[:, w], w], gm[moved[:, w], w], self.free)
                                      for w in range(2)])
            elif self.mode == "increments":
                gm = np.cumsum((gm * aux)[::-1], axis=0)[::-1]
            return gm.ravel()

        shape = (self.rows, 2 * self.free)
        return LinearOperator(shape, matvec=matvec, rmatvec=rmatvec, dtype=float)


@dataclass(frozen=True)
class BoundResult:
    """What :func:`open_loop_bound` found.

    Attributes
    ----------
    cells : dict of str to float
        Per requested cell, the lowest MSE found over the starts [m^2 or rad^2], re-evaluated on the
        projected (exactly feasible) sequence: the upper end, achieved by :attr:`commands`.
    lower : dict of str to float
        Per requested cell, a certified lower end [m^2 or rad^2]: no feasible sequence goes below it
        (:mod:`fpid_core.rollout.lower_bound`). The true minimum lies in ``[lower, cells]``.
    lower_method : dict of str to str
        ``"exact"`` (the lower end is the cell's minimum), ``"relaxation"`` (the minimum of a convex superset)
        or ``"none"`` (a robot without limits: 0).
    per_start : dict of str to list of float
        The same for every start, in start order (start 0: the reference's wheel speeds; for ``mse_theta`` on a
        robot with limits, one more at the end: the solution of the lower end's programme).
    converged : dict of str to bool
        The best two starts agree to ``AGREE_RTOL`` relative plus ``AGREE_ATOL`` absolute (with one start,
        whether the optimizer stopped on a tolerance rather than on its budget), or the best is that close to
        the certified lower end (then it is the minimum to that tolerance). Agreement of local optima
        from different starts is evidence, not a proof, that the best is global.
    status : dict of str to list of int
        :func:`scipy.optimize.least_squares` status per start (0: evaluation budget exhausted).
    commands : dict of str to ndarray, shape (N+1, 2)
        Motor speeds ``(left, right)`` [m/s] reaching each cell; row ``k`` is used over ``[t_k, t_k+1]``
        (row N, never integrated, repeats row N-1). Fed to the robot as commands (shifted earlier by
        ``delay_steps``), they reproduce the cell.
    nfev : dict of str to int
        Residual evaluations per cell, summed over the starts.
    time_s : float
        Wall time of the whole call [s].
    settings : dict
        What was computed (JSON-ready): case, robot model, window, cells, starts, seed, budget, method.
    """

    cells: dict[str, float]
    per_start: dict[str, list[float]]
    converged: dict[str, bool]
    status: dict[str, list[int]]
    commands: dict[str, np.ndarray] = field(repr=False)
    nfev: dict[str, int]
    time_s: float
    settings: dict[str, Any]
    lower: dict[str, float] = field(default_factory=dict)
    lower_method: dict[str, str] = field(default_factory=dict)

    @property
    def gap(self) -> dict[str, float]:
        """Per cell, ``(upper - lower) / upper``: 0 when the bracket is closed, 1 when the lower end is 0."""
        return {c: (self.cells[c] - self.lower[c]) / self.cells[c] if self.cells[c] > 0 else 0.0
                for c in self.lower}

    def to_dict(self, commands: bool = False) -> dict[str, Any]:
        """JSON-ready contents; the command arrays only with ``commands=True`` (as nested lists)."""
        out: dict[str, Any] = {
            "cells": self.cells,
            "lower": self.lower,
            "lower_method": self.lower_method,
            "per_start": self.per_start,
            "converged": self.converged,
            "status": self.status,
            "nfev": self.nfev,
            "time_s": self.time_s,
            "settings": self.settings,
        }
        if commands:
            out["commands"] = self.commands
        return jsonable(copy.deepcopy(out))


def _cells(cells: Any) -> tuple[str, ...]:
    if isinstance(cells, str):
        cells = (cells,)
    try:
        names = tuple(cells)
    except TypeError:
        raise TypeError(f"cells must be a sequence of {', '.join(CELLS)}; got {cells!r}") from None
    if not names:
        raise ValueError(f"cells must name at least one of {', '.join(CELLS)}; got {cells!r}")
    for c in names:
        if not isinstance(c, str) or c not in CELLS:
            raise ValueError(f"cells must be among {', '.join(CELLS)}; got {c!r}")
    if len(set(names)) != len(names):
        raise ValueError(f"cells must not repeat a cell; got {cells!r}")
    return names


def _count(name: str, value: Any, lo: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an integer, got {value!r}")
    if value < lo:
        raise ValueError(f"{name} must be >= {lo}, got {value!r}")
    return int(value)


def _check_reference(ref: np.ndarray, dt: float) -> None:
    if ref.shape[0] < 2:
        raise ValueError(f"reference must have at least 2 samples, got {ref.shape[0]}")
    _checks.finite("reference", ref)
    step = np.diff(ref[:, 0])
    bad = np.flatnonzero(np.abs(step - dt) > 1e-6 * dt)
    if bad.size:
        k = int(bad[0]) + 1
        raise ValueError(f"reference.t step must equal the robot dt = {dt!r}; t[{k}] - t[{k - 1}] = {step[k - 1]!r}")


def _describe(value: Any) -> Any:
    if value is None or isinstance(value, str):
        return "none" if value is None else value
    return "array" if not callable(value) else "callable"


def _case(reference: Any, initial_pose: Any, disturbance: Any,
          robot: Robot | None) -> tuple[np.ndarray, Robot, np.ndarray, np.ndarray, _Plant]:
    """The checked arrays of one case: reference ``(N+1, 6)``, robot, start pose, disturbance ``(N+1, 2)``, plant."""
    ref = reference_array(reference)
    rob = robot_for(robot, ref)
    _check_reference(ref, rob.dt)
    p0 = _initial_pose(reference, ref, initial_pose)
    dist = _disturbance(disturbance, ref[:, 0])
    dist = np.zeros((ref.shape[0], 2)) if dist is None else dist
    _checks.finite("disturbance", dist)
    plant = _plant(rob)
    if plant.delay >= ref.shape[0] - 1:
        raise ValueError(f"robot.delay_steps = {plant.delay} leaves no command of the {ref.shape[0] - 1} steps free")
    return ref, rob, p0, dist, plant


def certified_lower_ends(
    reference: Any,
    *,
    initial_pose: Any = None,
    disturbance: Any = None,
    robot: Robot | None = None,
    window: str = "after_first_update",
    cells: Any = CELLS,
) -> dict[str, Any]:
    """The lower ends of :func:`open_loop_bound` alone, without its search (milliseconds, not minutes).

    Arguments as for :func:`open_loop_bound`. Returns ``{cell: LowerEnd(value, method)}``
    (:class:`fpid_core.rollout.lower_bound.LowerEnd`).
    """
    names = _cells(cells)
    k0 = 1 if _window(window) == "after_first_update" else 0
    ref, _, p0, dist, plant = _case(reference, initial_pose, disturbance, robot)
    return lower_ends(plant, ref, p0, dist, k0, names)


def _starts(problem: _Problem, rob: Robot, ref: np.ndarray, starts: int, seed: int) -> list[np.ndarray]:
    """The feasible motor-speed sequences the search starts from: the reference's own wheel speeds,
    compensated for the known disturbance and wheel gain, then ``starts - 1`` random perturbations of them."""
    plant = problem.plant
    v_l, v_r = rob.body_to_wheels(ref[:-1, 4], ref[:-1, 5])
    wheels = np.column_stack([v_l, v_r])
    target = (wheels - problem.dist) / (plant.keep * plant.scale)
    rng = np.random.default_rng(seed)
    spread = _START_SPREAD * max(float(np.max(np.abs(wheels))), 1e-3)
    seeds = [target] + [target + spread * rng.standard_normal(target.shape) for _ in range(starts - 1)]
    return [problem.project(s) for s in seeds]


def _minimise(problem: _Problem, cell: int, start: np.ndarray, budget: int) -> tuple[np.ndarray, int, int]:
    """One start of one cell: the feasible sequence reached, least_squares' last status and the evaluations."""
    from scipy.optimize import least_squares

    # Under a rate limit: most of the budget on the chain's targets (well conditioned, but a command beyond
    # reach has no gradient), then a polish on the increments (smooth where the targets have kinks).
    phases = [("speeds", 1.0)]
    if problem.rate:
        phases = [("targets", 0.3), ("increments", 0.2), ("targets", 0.2), ("increments", 0.3)]
    m, used, status = start, 0, 0
    for mode, share in phases:
        problem.mode = mode
        lo, hi = problem.bounds()
        fit = least_squares(
            problem.residuals, problem.variables(m), jac=problem.jacobian, bounds=(lo, hi), method="trf",
            tr_solver="lsmr", x_scale=1.0, ftol=_TOL, xtol=_TOL, gtol=_GTOL,
            max_nfev=max(1, round(share * budget)), args=(cell,),
        )
        m = problem.project(problem.motor(fit.x)[0])
        used += int(fit.nfev)
        status = int(fit.status)
    return m, status, used


def _settings(reference: Any, ref: np.ndarray, rob: Robot, p0: np.ndarray, disturbance: Any, plant: _Plant,
              problem: _Problem, win: str, names: tuple[str, ...], starts: int, seed: int, budget: int,
              notes: list[str]) -> dict[str, Any]:
    # What a bound depended on, as its result stores it.
    return {
        "reference": {"name": getattr(reference, "name", None), "samples": int(ref.shape[0]), "dt": rob.dt},
        "initial_pose": p0.tolist(),
        "disturbance": _describe(disturbance),
        "robot": {
            "integration": rob.integration,
            "wheel_sign": rob.wheel_sign,
            "half_track": rob.half_track,
            "half_track_scale": rob.half_track_scale,
            "wheel_speed_limit": plant.vmax,
            "wheel_accel_limit": plant.accel,
            "delay_steps": plant.delay,
            "slip": list(rob.slip),
            "radius_scale": list(rob.radius_scale),
            "pose_noise_std": list(rob.pose_noise_std),
        },
        "window": win,
        "cells": list(names),
        "starts": starts,
        "seed": seed,
        "max_nfev": budget,
        "method": (
            "scipy least_squares trf + LSMR on the O(N) Jacobian operator, each cell alone; variables: "
            + ("commands through the actuation chain, alternated with motor-speed increments in |delta| <= a dt"
               if problem.rate else "motor speeds in |m| <= vmax")
            + "; result projected through the actuation chain and re-evaluated; local: best of the starts"
        ),
        "convergence": (f"best two starts within {AGREE_RTOL} relative + {AGREE_ATOL} absolute"
                        if starts > 1 else "least_squares status > 0 (one start)"),
        "lower": "certified convex programme per cell (fpid_core.rollout.lower_bound)",
        "notes": notes,
    }


def open_loop_bound(
    reference: Any,
    *,
    initial_pose: Any = None,
    disturbance: Any = None,
    robot: Robot | None = None,
    window: str = "after_first_update",
    cells: Any = CELLS,
    starts: int = 4,
    seed: int = 0,
    max_nfev: int | None = None,
) -> BoundResult:
    """The lowest MSE per cell found over all feasible wheel-command sequences (a local, multi-start search).

    Parameters
    ----------
    reference : object
        As for :func:`fpid_core.simulate`: a :class:`~fpid_core.trajectories.Reference` or an ``(N+1, 6)``
        array ``[t x y theta v omega]``, sampled with the robot's ``dt``.
    initial_pose : array_like, shape (3,), optional
        Start pose ``(x [m], y [m], theta [rad])``; default as for :func:`fpid_core.simulate` (the
        reference's suggested start, else its first sample).
    disturbance : None, "wheel_sine", callable or array_like, optional
        Additive wheel-speed disturbance [m/s], as for :func:`fpid_core.simulate`.
    robot : Robot, optional
        Default ``Robot(dt=<reference step>)``. Modelled: ``dt``, ``half_track``, ``wheel_sign``,
        ``integration``, ``wheel_speed_limit``, ``wheel_accel_limit`` (where the Robot has it),
        ``delay_steps``, ``slip``, ``radius_scale``, ``half_track_scale``; ``pose_noise_std`` does not change the true pose and so
        not the bound (see the module notes).
    window : {"after_first_update", "all_samples"}, optional
        MSE window: samples ``k = 1..N`` (default) or ``k = 0..N``.
    cells : sequence of {"mse_x", "mse_y", "mse_theta"}, optional
        Cells to bound, each minimised on its own. Default all three.
    starts : int, optional
        Starts per cell (>= 1): start 0 is the reference's wheel speeds ``v_r +- L omega_r`` (under the
        robot's wheel sign, less the disturbance, divided by the slip / radius gain) made feasible; the
        others add Gaussian noise of 0.2 times the reference's top wheel speed (from ``seed``) to it.
        Default 4.
    seed : int, optional
        Seed of the random starts (>= 0). Default 0.
    max_nfev : int, optional
        Residual evaluations per start and cell; default :data:`DEFAULT_MAX_NFEV`.

    Returns
    -------
    BoundResult

    Raises
    ------
    TypeError, ValueError
        A bad argument, named with its value.

    Warns
    -----
    UserWarning
        If the wheel-speed limit is below the disturbance's amplitude (the robot cannot even hold still
        against it); the note is also in ``settings["notes"]``.

    Notes
    -----
    The minimisation is local: each cell is the best of ``starts`` local optima, an upper end of the minimum
    over all sequences. The model, the gradients and the feasibility of the returned sequences are exact (see
    the module notes). ``lower`` brackets the minimum from below, certified.
    """
    t_start = time.perf_counter()
    names = _cells(cells)
    starts = _count("starts", starts, 1)
    seed = _count("seed", seed, 0)
    budget = DEFAULT_MAX_NFEV if max_nfev is None else _count("max_nfev", max_nfev, 1)
    win = _window(window)
    ref, rob, p0, dist, plant = _case(reference, initial_pose, disturbance, robot)
    problem = _Problem(plant, ref, p0, dist, k0=1 if win == "after_first_update" else 0)

    notes = []
    top_disturbance = float(np.max(np.abs(dist))) if dist.size else 0.0
    reach = plant.vmax * float(np.min(plant.keep * plant.scale))
    if top_disturbance > reach:
        notes.append(
            f"robot.wheel_speed_limit = {plant.vmax!r} m/s (times slip / radius gain: {reach!r}) is below the "
            f"disturbance amplitude {top_disturbance!r} m/s: the robot cannot even hold still against it"
        )
        warnings.warn(notes[-1], UserWarning, stacklevel=2)

    feasible = _starts(problem, rob, ref, starts, seed)

    # The lower ends first: the heading programme's solution is one more start for that cell.
    lower = lower_ends(plant, ref, p0, dist, problem.k0, names)
    best: dict[str, float] = {}
    per_start: dict[str, list[float]] = {}
    status: dict[str, list[int]] = {}
    commands: dict[str, np.ndarray] = {}
    nfev: dict[str, int] = {}
    converged: dict[str, bool] = {}
    for name in names:
        cell = _CELL_INDEX[name]
        values, codes, used, sequences = [], [], 0, []
        lower_motor = lower[name].motor
        extra = [] if lower_motor is None else [problem.project(lower_motor)]
        for start in feasible + extra:
            m, code, n = _minimise(problem, cell, start, budget)
            values.append(float(problem.mse(m)[cell]))
            codes.append(code)
            sequences.append(m)
            used += n
        order = np.argsort(values, kind="stable")
        i = int(order[0])
        best[name], per_start[name], status[name], nfev[name] = values[i], values, codes, used
        if starts == 1 and not extra:
            converged[name] = codes[i] > 0
        else:
            converged[name] = bool(values[int(order[1])] - values[i] <= AGREE_RTOL * values[i] + AGREE_ATOL)
        # A bracket closed to the agreement tolerance is converged whatever the starts did.
        converged[name] = converged[name] or values[i] - lower[name].value <= AGREE_RTOL * values[i] + AGREE_ATOL
        commands[name] = np.vstack([sequences[i], sequences[i][-1:]])

    settings = _settings(reference, ref, rob, p0, disturbance, plant, problem, win, names, starts, seed, budget,
                         notes)
    return BoundResult(
        cells=best,
        per_start=per_start,
        converged=converged,
        status=status,
        commands=commands,
        nfev=nfev,
        time_s=time.perf_counter() - t_start,
        settings=jsonable(settings),
        lower={c: lower[c].value for c in names},
        lower_method={c: lower[c].method for c in names},
    )


__all__ = [
    "AGREE_ATOL", "AGREE_RTOL", "CELLS", "DEFAULT_MAX_NFEV", "BoundResult", "certified_lower_ends", "open_loop_bound",
]
