"""References from user data: sampled paths (:func:`from_samples`) and waypoints (:func:`from_waypoints`)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Literal

import numpy as np

from .. import _checks, _io, _libm
from .consistency import fill_standstill, headings, integration_reading, speeds
from .reference import Reference, made_for
from .spline import BOUNDARY_CONDITIONS, CubicSpline

# Below this fraction of the top speed a sample counts as a standstill (see from_samples).
_STANDSTILL = 1e-10


def from_samples(
    t: Any,
    x: Any,
    y: Any,
    theta: Any = None,
    v: Any = None,
    omega: Any = None,
    *,
    integration: str | None = "heading_first",
    initial_pose: Any = None,
    name: str = "samples",
) -> Reference:
    """A reference from sampled positions, deriving the missing columns.

    By default the derived columns are those the robot of ``integration`` follows exactly
    (:meth:`Reference.consistent`); with ``integration=None`` they are finite differences, ``np.gradient``
    with second-order central differences inside and second-order one-sided ones at the ends (first order
    when there are only 2 samples). ``t`` may be uneven.

    Parameters
    ----------
    t, x, y : array_like, shape (N+1,)
        Times in [s] (strictly increasing) and positions in [m].
    theta : array_like, optional
        Heading in [rad]; unwrapped if given. Default: the consistent heading, which drives forwards (with
        ``integration=None``: ``atan2(y', x')``, unwrapped). Where the path stands still (a chord, or with
        None a speed, below 1e-10 of the largest) the heading is held from the previous moving sample (the
        first moving sample's, at the start).
    v : array_like, optional
        Linear speed in [m/s]. Default the velocity along the direction each step moves in: the chord's
        component along it per step (with None, ``x' cos(theta) + y' sin(theta)``); the speed when theta is
        derived, negative where a given heading points backwards.
    omega : array_like, optional
        Angular speed in [rad/s]. Default the heading's change over each step (with None, ``d theta / dt``
        of the unwrapped heading).
    integration : {"heading_first", "euler", "exact"} or None, optional
        The reading of the robot the derived columns are for; see :func:`~fpid_core.trajectories.lissajous`.
        Given columns are kept: with a given theta the derived ``v``, ``omega`` follow it exactly and the positions as closely
        as that heading allows.
    initial_pose, name
        See :class:`Reference`.

    Raises
    ------
    ValueError
        As :class:`Reference`, and if theta has to be derived from a path that never moves.
    """
    integration = integration_reading(integration, optional=True)
    t_arr = _checks.column("t", t)
    if t_arr.size < 2:
        raise ValueError(f"t needs at least 2 samples, got {t_arr.size}")
    _checks.strictly_increasing("t", t_arr)
    cols = {}
    for field, value in (("x", x), ("y", y), ("theta", theta), ("v", v), ("omega", omega)):
        if value is None:
            continue
        arr = _checks.column(field, value)
        if arr.size != t_arr.size:
            raise ValueError(f"{field} has length {arr.size}, expected {t_arr.size} (the length of t)")
        cols[field] = arr
    if integration is not None:
        return _consistent_samples(t_arr, cols, integration, initial_pose, name)
    order: Literal[1, 2] = 2 if t_arr.size >= 3 else 1
    dx = np.gradient(cols["x"], t_arr, edge_order=order)
    dy = np.gradient(cols["y"], t_arr, edge_order=order)
    if "theta" in cols:
        heading = np.unwrap(cols["theta"])
    else:
        speed = _libm.hypot(dx, dy)
        top = float(np.max(speed))
        moving = speed > _STANDSTILL * top
        if top == 0.0 or not moving.any():
            raise ValueError("cannot derive theta: the path never moves; pass theta explicitly")
        heading = np.unwrap(fill_standstill(_libm.arctan2(dy, dx), moving))
    speed_along = cols["v"] if "v" in cols else dx * _libm.cos(heading) + dy * _libm.sin(heading)
    rate = cols["omega"] if "omega" in cols else np.gradient(heading, t_arr, edge_order=order)
    return Reference(
        t_arr, cols["x"], cols["y"], heading, speed_along, rate, initial_pose=initial_pose, name=name
    )


def _consistent_samples(t: np.ndarray, cols: dict[str, np.ndarray], integration: str, initial_pose: Any,
                        name: str) -> Reference:
    x, y = cols["x"], cols["y"]
    if "theta" in cols:
        heading = np.unwrap(cols["theta"])
    else:
        try:
            heading = headings(t, x, y, integration, near=None)
        except ValueError:  # the only refusal of finite positions
            raise ValueError("cannot derive theta: the path never moves; pass theta explicitly") from None
    v, omega = speeds(t, x, y, heading, integration)
    return Reference(t, x, y, heading, cols.get("v", v), cols.get("omega", omega), initial_pose=initial_pose,
                     name=name)


# Gauss-Legendre rule for the arc-length integrals: exact for polynomials of degree 9, and |p'(u)| of a
# cubic segment is smooth, so a few sub-intervals per segment give the length to rounding error.
_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(5)
_SUBDIVISIONS = 8


def _arc_length(spline: CubicSpline, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Length of the curve between parameters ``lo`` and ``hi`` (arrays of equal shape)."""
    half = 0.5 * (hi - lo)
    u = 0.5 * (hi + lo)[:, None] + half[:, None] * _GL_NODES[None, :]
    d = spline(u.reshape(-1), nu=1).reshape(u.shape + (2,))
    return half * (_libm.hypot(d[..., 0], d[..., 1]) @ _GL_WEIGHTS)


def from_waypoints(
    points: Any,
    speed: float,
    dt: float = 0.1,
    *,
    bc: str = "natural",
    integration: str | None = "heading_first",
    initial_pose: Any = None,
    name: str = "waypoints",
) -> Reference:
    """A smooth (C2) path through waypoints, driven at constant ``speed``.

    The path is a cubic spline in ``x(u), y(u)`` with ``u`` the cumulative chord length between
    waypoints. It is sampled at equal arc-length steps ``speed * dt``, so ``t = s / speed``. By default
    heading, ``v`` and ``omega`` are those the robot of ``integration`` follows exactly
    (:meth:`Reference.consistent`); with ``integration=None`` they are the spline's own: ``v = speed``,
    ``theta = atan2(y_u, x_u)`` (unwrapped) and ``omega = speed * (x_u y_uu - y_u x_uu) / |p_u|^3``.

    Parameters
    ----------
    points : array_like, shape (M, 2)
        Waypoints ``(x, y)`` in [m], ``M >= 2``, no two consecutive ones equal.
    speed : float
        In [m/s], > 0.
    dt : float
        Time step in [s].
    bc : {"natural", "not-a-knot"}
        Spline end conditions (see :class:`CubicSpline`). ``"natural"`` makes the curvature, so omega,
        zero at both ends.
    integration : {"heading_first", "euler", "exact"} or None, optional
        See :func:`~fpid_core.trajectories.lissajous`.
    initial_pose : (float, float, float), optional
        Default the first reference pose: the first waypoint, facing along the path.
    name : str
        Label.

    Returns
    -------
    Reference
        Starting exactly at the first waypoint and passing through the others; the last sample is the
        last whole step along the path, less than ``speed * dt`` short of the last waypoint.

    Raises
    ------
    ValueError
        If ``points`` is not (M, 2) with M >= 2 and finite, two consecutive waypoints coincide, the path
        is shorter than one step, or the spline has a cusp (zero tangent), where heading is undefined.
    """
    integration = integration_reading(integration, optional=True)
    pts = _checks.float_array("points", points)
    if pts.ndim != 2 or pts.shape[1] != 2 or pts.shape[0] < 2:
        raise ValueError(f"points must have shape (M, 2) with M >= 2, got {pts.shape}")
    _checks.finite("points", pts)
    speed = _checks.positive("speed", speed)
    dt = _checks.positive("dt", dt)
    _checks.choice("bc", bc, BOUNDARY_CONDITIONS)
    chords = _libm.hypot(*np.diff(pts, axis=0).T)
    same = np.flatnonzero(chords == 0.0)
    if same.size:
        k = int(same[0])
        raise ValueError(f"points[{k}] and points[{k + 1}] coincide; consecutive waypoints must differ")
    knots = np.concatenate([[0.0], np.cumsum(chords)])
    spline = CubicSpline(knots, pts, bc=bc)

    # Arc length at a fine table of parameters; bracket each target s there, then Newton in u.
    table_u = np.concatenate(
        [np.linspace(a, b, _SUBDIVISIONS, endpoint=False) for a, b in zip(knots[:-1], knots[1:])] + [knots[-1:]]
    )
    tangent_norm = _libm.hypot(*spline(table_u, nu=1).T)
    if np.min(tangent_norm) <= 1e-9:
        k = int(np.argmin(tangent_norm))
        raise ValueError(
            f"the spline through points has a cusp near parameter u = {table_u[k]:.6g}; move the waypoints"
        )
    table_s = np.concatenate([[0.0], np.cumsum(_arc_length(spline, table_u[:-1], table_u[1:]))])
    length = float(table_s[-1])
    steps = _checks.steps(length, speed * dt, f"along the {length:.6g} m path at speed*dt = {speed * dt:.6g} m")
    if steps < 1:
        raise ValueError(f"the path is {length:.6g} m long, shorter than one step speed*dt = {speed * dt:.6g} m")
    s = np.minimum(np.arange(steps + 1) * (speed * dt), length)
    j = np.clip(np.searchsorted(table_s, s, side="right") - 1, 0, table_u.size - 2)
    lo, hi = table_u[j], table_u[j + 1]
    u = lo + (s - table_s[j]) / (table_s[j + 1] - table_s[j]) * (hi - lo)
    for _ in range(8):
        residual = table_s[j] + _arc_length(spline, lo, u) - s
        u = np.clip(u - residual / _libm.hypot(*spline(u, nu=1).T), lo, hi)
        if np.max(np.abs(residual)) <= 1e-13 * max(length, 1.0):
            break

    p, d1, d2 = spline(u), spline(u, nu=1), spline(u, nu=2)
    norm = _libm.hypot(d1[:, 0], d1[:, 1])
    theta = np.unwrap(_libm.arctan2(d1[:, 1], d1[:, 0]))
    omega = speed * (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]) / norm**3
    t = np.arange(steps + 1) * dt
    ref = Reference(t, p[:, 0], p[:, 1], theta, np.full(t.size, speed), omega, name=name, waypoints=pts)
    return made_for(ref, integration, initial_pose)


def read_sample_columns(path: str | os.PathLike) -> list[np.ndarray]:
    """The columns of a samples file: rows of 3 to 6 numbers ``t, x, y[, theta, v, omega]``.

    Commas or semicolons separate the numbers; ``#`` starts a comment; lines before the first row of numbers
    may be a header. :func:`from_samples` makes the reference (``from_samples(*columns)``).

    Raises
    ------
    ValueError
        Naming the file (and the line) when it cannot be read, is not a regular file, is larger than the
        ``samples_file_bytes`` limit or has more lines than the ``samples`` limit, or a row is not numbers of
        one width.
    """
    path = Path(path)
    rows = _io.read_number_rows(path, "samples file", "samples_file_bytes")
    if not 3 <= rows.shape[1] <= 6:
        raise ValueError(f"{path}: expected rows of 3 to 6 numbers (t, x, y[, theta, v, omega]), got {rows.shape[1]}")
    return list(rows.T)
