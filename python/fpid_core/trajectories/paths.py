"""Built-in reference paths: the paper's infinity and star (Eq. 34-39), Lissajous curves, circles, lines.

Positions are the curves' own samples. With ``integration=None`` so are the rest: ``v`` and ``omega`` come from
exact first and second derivatives, ``v = sqrt(x'^2 + y'^2)`` and ``omega = (x' y'' - y' x'') / v^2``, and the
heading is the tangent or the chord (``heading=``). With a reading (``integration="heading_first"``, the
default of the generic paths) headings, ``v`` and ``omega`` are those a robot of that reading follows exactly
(:meth:`Reference.consistent`). The paper's paths keep their published samples unless asked.
"""

from __future__ import annotations

import math
from types import MappingProxyType
from typing import Any

import numpy as np

from .. import _checks, _libm, _names
from .consistency import heading_branch, headings, integration_reading
from .reference import Reference, made_for

HEADINGS = ("chord", "tangent")

#: The paper's start poses ``(x, y, theta)`` for the nominal tracking runs (Section 4); ``PAPER_START`` in fpid
#: 0.2.
NOMINAL_START = MappingProxyType({"infinity": (0.75, 0.0, 0.0), "star": (0.0, 0.0, -4.1243)})

#: The paper's start poses for the robustness runs (Section 4, Table 3): off the path, with the
#: ``0.1 sin(2t)`` wheel disturbance (a robot option, not part of the reference).
ROBUST_START = MappingProxyType({"infinity": (0.69, -0.02, math.pi / 2), "star": (0.2, 0.1, -4.1243)})

# Below this fraction of the path's top speed a sample counts as a standstill, where heading and omega
# are undefined.
_STANDSTILL = 1e-10


def _from_derivatives(
    where: str,
    t: np.ndarray,
    pos: tuple[np.ndarray, np.ndarray],
    vel: tuple[np.ndarray, np.ndarray],
    acc: tuple[np.ndarray, np.ndarray],
    heading: str | None,
    default_heading: str,
    integration: str | None,
    branch: float | None,
    initial_pose: Any,
    name: str,
) -> Reference:
    integration = integration_reading(integration, optional=True)
    # Eq. 36/39's chord is the heading-first heading, so asking for both is consistent.
    if integration is not None and heading is not None and (heading, integration) != ("chord", "heading_first"):
        raise ValueError(
            f"{where}: heading={heading!r} chooses the heading of the curve's own samples, with integration=None; "
            f"integration={integration!r} derives the headings itself"
        )
    heading = _checks.choice("heading", default_heading if heading is None else heading, HEADINGS)
    (x, y), (dx, dy), (ddx, ddy) = pos, vel, acc
    v = _libm.hypot(dx, dy)
    top = float(np.max(v))
    still = np.flatnonzero(v <= _STANDSTILL * top) if top > 0 else np.arange(v.size)
    if still.size:
        k = int(still[0])
        raise ValueError(
            f"{where}: the reference speed vanishes at t[{k}] = {_checks.shown(t[k])} (sample {k}), so heading and omega "
            "are undefined there; change the parameters or the time grid"
        )
    omega = (dx * ddy - dy * ddx) / v**2
    if heading == "chord" or integration is not None:
        # A chord far shorter than the top speed times the step (e.g. a period equal to dt) is rounding
        # noise, and its angle would be arbitrary.
        flat = np.flatnonzero(_libm.hypot(np.diff(x), np.diff(y)) <= _STANDSTILL * top * np.diff(t))
        if flat.size:
            k = int(flat[0])
            raise ValueError(
                f"{where}: samples {k} and {k + 1} coincide (to rounding), so the chord heading is undefined; "
                "the path may be aliased by the time step"
            )
    if heading == "tangent" or integration is not None:
        theta = heading_branch(np.unwrap(_libm.arctan2(dy, dx)), branch)
    else:
        # Eq. 36/39: theta[n] = atan2(y[n] - y[n-1], x[n] - x[n-1]), a backward chord; sample 0 takes the chord
        # to sample 1. It is the heading a robot integrating heading first follows (consistency.py).
        theta = headings(t, x, y, "heading_first", branch)
    # With a reading, the tangent heading only carries the branch.
    return made_for(Reference(t, x, y, theta, v, omega, name=name), integration, initial_pose)


def _lissajous(
    where: str,
    ax: Any,
    ay: Any,
    fx: Any,
    fy: Any,
    phase: Any,
    dt: Any,
    duration: Any,
    center: Any,
    heading: str | None,
    default_heading: str,
    integration: str | None,
    branch: float | None,
    initial_pose: Any,
    name: str,
) -> Reference:
    ax, ay = _checks.number("ax", ax), _checks.number("ay", ay)
    wx, wy = 2.0 * math.pi * _checks.number("fx", fx), 2.0 * math.pi * _checks.number("fy", fy)
    phase = _checks.number("phase", phase)
    cx, cy = _checks.pose("center", center, size=2)
    t = _checks.time_grid(dt, duration)
    sx, cxs = _libm.sin(wx * t + phase), _libm.cos(wx * t + phase)
    sy, cys = _libm.sin(wy * t), _libm.cos(wy * t)
    return _from_derivatives(
        where,
        t,
        (cx + ax * sx, cy + ay * sy),
        (ax * wx * cxs, ay * wy * cys),
        (-ax * wx**2 * sx, -ay * wy**2 * sy),
        heading,
        default_heading,
        integration,
        branch,
        initial_pose,
        name,
    )


def lissajous(
    ax: float,
    ay: float,
    fx: float,
    fy: float,
    phase: float = 0.0,
    dt: float = 0.1,
    duration: float = 100.0,
    center: Any = (0.0, 0.0),
    *,
    heading: str | None = None,
    integration: str | None = "heading_first",
    initial_pose: Any = None,
    name: str = "lissajous",
) -> Reference:
    """The Lissajous curve ``x = cx + ax sin(2 pi fx t + phase)``, ``y = cy + ay sin(2 pi fy t)``.

    Parameters
    ----------
    ax, ay : float
        Amplitudes in [m] (a negative amplitude mirrors the axis).
    fx, fy : float
        Frequencies in [Hz].
    phase : float
        Phase of the x component in [rad].
    dt : float
        Time step in [s].
    duration : float
        In [s]; the grid is ``t = k dt``, ``k = 0..floor(duration / dt)``.
    center : (float, float)
        ``(cx, cy)`` in [m].
    heading : {"tangent", "chord"}, optional
        With ``integration=None`` (``"chord"`` also with ``"heading_first"``, whose heading it is).
        ``"tangent"`` (default): the analytic ``atan2(y', x')``. ``"chord"``: the paper's Eq. 36, the angle of
        the chord from the previous sample (sample 0 takes the chord to sample 1). Either way unwrapped,
        starting on the principal branch ``theta[0]`` in (-pi, pi].
    integration : {"heading_first", "euler", "exact"} or None, optional
        The reading of the robot (:class:`~fpid_core.Robot`) the reference is made for: headings, ``v`` and
        ``omega`` are those its ideal robot follows exactly by pure feed-forward, landing on every sample
        (:meth:`Reference.consistent`). Default ``"heading_first"``, the default robot's. None (``"none"`` in
        a TOML file): the curve's own heading (``heading=``) and analytic ``v``, ``omega`` (the columns of
        fpid 0.2), which only the tangent circle under ``"exact"`` follows exactly.
    initial_pose : (float, float, float), optional
        Suggested start pose; default the first reference pose.
    name : str
        Label.

    Raises
    ------
    ValueError
        If the speed vanishes at a sample (e.g. the turning points of ``fx == fy, phase == 0``), where
        heading and omega are undefined.
    """
    return _lissajous("lissajous", ax, ay, fx, fy, phase, dt, duration, center, heading, "tangent", integration,
                      None, initial_pose, name)


def infinity(
    dt: float = 0.1,
    duration: float = 100.0,
    heading: str | None = None,
    *,
    integration: str | None = None,
    initial_pose: Any = None,
) -> Reference:
    """The paper's infinity path, Eq. 34-36: ``x = 0.75 + 0.75 sin(2 pi t/100)``, ``y = sin(4 pi t/100)``.

    Parameters
    ----------
    dt : float
        Time step in [s]; the paper's is 0.1 (1001 samples over 100 s).
    duration : float
        In [s]; one lap is 100 s.
    heading : {"chord", "tangent"}, optional
        ``"chord"`` (default) is Eq. 36; see :func:`lissajous`. The unwrapped heading starts near the
        paper's start heading 0: ``theta[0]`` is about 1.21 rad, so the paper's start pose has a 1.21 rad
        heading error, which its Table 2 includes.
    integration : {"heading_first", "euler", "exact"} or None, optional
        See :func:`lissajous`; default None, the paper's samples (chord heading, analytic ``v`` and
        ``omega``). ``"heading_first"`` keeps these headings and replaces ``v``, ``omega``.
    initial_pose : (float, float, float), optional
        Default ``NOMINAL_START["infinity"] = (0.75, 0, 0)``; ``ROBUST_START["infinity"]`` is the
        robustness test's.
    """
    start = NOMINAL_START["infinity"] if initial_pose is None else initial_pose
    return _lissajous(
        "infinity", 0.75, 1.0, 1.0 / 100.0, 2.0 / 100.0, 0.0, dt, duration, (0.75, 0.0), heading, "chord",
        integration, NOMINAL_START["infinity"][2], start, "infinity",
    )  # fmt: skip


def star(
    dt: float = 0.1,
    duration: float = 60.0,
    heading: str | None = None,
    *,
    integration: str | None = None,
    initial_pose: Any = None,
) -> Reference:
    """The paper's star path, Eq. 37-39: ``x = -2.5 sin(2 pi t/30)``, ``y = 2.5 sin(2 pi t/20)``.

    Parameters
    ----------
    dt : float
        Time step in [s]; the paper's is 0.1.
    duration : float
        In [s]; the curve closes after 60 s.
    heading : {"chord", "tangent"}, optional
        ``"chord"`` (default) is Eq. 39; see :func:`lissajous`.
    integration : {"heading_first", "euler", "exact"} or None, optional
        See :func:`infinity`.
    initial_pose : (float, float, float), optional
        Default ``NOMINAL_START["star"] = (0, 0, -4.1243)``; ``ROBUST_START["star"]`` is the robustness
        test's.

    Notes
    -----
    The paper's start heading -4.1243 is the chord angle from sample 0 to sample 1 at dt = 0.1
    (2.15884 rad) shifted by -2 pi; the exact tangent is -4.12439 and the chord at dt = 0.5 is -4.12333.
    The unwrapped heading is put on the branch nearest -4.1243, so ``star().theta[0]`` rounds to
    -4.1243 and the paper's start pose has no heading error.
    """
    start = NOMINAL_START["star"] if initial_pose is None else initial_pose
    return _lissajous(
        "star", -2.5, 2.5, 1.0 / 30.0, 1.0 / 20.0, 0.0, dt, duration, (0.0, 0.0), heading, "chord",
        integration, NOMINAL_START["star"][2], start, "star",
    )  # fmt: skip


def circle(
    radius: float,
    speed: float,
    dt: float = 0.1,
    duration: float | None = None,
    center: Any = (0.0, 0.0),
    *,
    start_angle: float = 0.0,
    clockwise: bool = False,
    heading: str | None = None,
    integration: str | None = "heading_first",
    initial_pose: Any = None,
    name: str = "circle",
) -> Reference:
    """A circle driven forwards at constant ``speed``, turning at ``omega = +-speed / radius``.

    With ``integration=None``, ``v = speed``, ``omega = +-speed / radius`` and the tangent heading: these are
    consistent with ``integration="exact"`` as they are. The default, ``"heading_first"``, gives the heading of
    the chord (half a step behind the tangent), ``v`` the chord's length per step (``2 radius sin(omega dt / 2)
    / dt``) and the same ``omega`` (but 0 at sample 0, whose heading is the first chord's too).

    Parameters
    ----------
    radius : float
        In [m], > 0.
    speed : float
        In [m/s], > 0.
    dt : float
        Time step in [s].
    duration : float, optional
        In [s]; default one lap, ``2 pi radius / speed`` (rounded down to whole steps).
    center : (float, float)
        In [m].
    start_angle : float
        Polar angle of the start point about the centre in [rad]; 0 starts at ``center + (radius, 0)``.
    clockwise : bool
        Direction of travel; counter-clockwise (positive omega) by default.
    heading : {"tangent", "chord"}, optional
        With ``integration=None`` only; see :func:`lissajous`. The chord heading lags the tangent by
        ``omega dt / 2``.
    integration : {"heading_first", "euler", "exact"} or None, optional
        See :func:`lissajous`.
    initial_pose, name
        See :func:`lissajous`.
    """
    radius = _checks.positive("radius", radius)
    speed = _checks.positive("speed", speed)
    start_angle = _checks.number("start_angle", start_angle)
    if not isinstance(clockwise, (bool, np.bool_)):
        raise TypeError(f"clockwise must be a bool, got {clockwise!r}")
    if duration is None:
        duration = 2.0 * math.pi * radius / speed
    cx, cy = _checks.pose("center", center, size=2)
    t = _checks.time_grid(dt, duration)
    rate = (-1.0 if clockwise else 1.0) * speed / radius
    phi = start_angle + rate * t
    s, c = _libm.sin(phi), _libm.cos(phi)
    return _from_derivatives(
        "circle",
        t,
        (cx + radius * c, cy + radius * s),
        (-radius * rate * s, radius * rate * c),
        (-radius * rate**2 * c, -radius * rate**2 * s),
        heading,
        "tangent",
        integration,
        None,
        initial_pose,
        name,
    )


def line(
    start: Any,
    heading: float,
    speed: float,
    dt: float = 0.1,
    duration: float = 10.0,
    *,
    integration: str | None = "heading_first",
    initial_pose: Any = None,
    name: str = "line",
) -> Reference:
    """A straight line from ``start`` at constant ``speed`` along ``heading``: ``omega = 0``.

    Parameters
    ----------
    start : (float, float)
        Start point in [m].
    heading : float
        Direction of travel in [rad]; ``theta`` equals it exactly (it is not wrapped).
    speed : float
        In [m/s], > 0.
    dt, duration : float
        Time step and duration in [s].
    integration : {"heading_first", "euler", "exact"} or None, optional
        Accepted for every path alike (see :func:`lissajous`): a line that never turns is consistent with
        every reading as it is, so the columns do not depend on it.
    initial_pose, name
        See :func:`lissajous`.
    """
    integration_reading(integration, optional=True)
    x0, y0 = _checks.pose("start", start, size=2)
    angle = _checks.number("heading", heading)
    speed = _checks.positive("speed", speed)
    t = _checks.time_grid(dt, duration)
    n = t.size
    return Reference(
        t,
        x0 + speed * math.cos(angle) * t,
        y0 + speed * math.sin(angle) * t,
        np.full(n, angle),
        np.full(n, speed),
        np.zeros(n),
        initial_pose=initial_pose,
        name=name,
    )

__getattr__ = _names.renamed_attributes(__name__, {"PAPER_START": "NOMINAL_START"})
