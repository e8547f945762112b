"""The :class:`Reference` container: a sampled reference trajectory for closed-loop tracking."""

from __future__ import annotations

from typing import Any

import numpy as np

from .. import _checks, _limits
from . import consistency
from .spline import CubicSpline

COLUMNS = ("t", "x", "y", "theta", "v", "omega")


def _frozen(arr: np.ndarray) -> np.ndarray:
    arr = np.ascontiguousarray(arr, dtype=np.float64)
    arr.flags.writeable = False
    return arr


def _rebuild(t: np.ndarray, x: np.ndarray, y: np.ndarray, theta: np.ndarray, v: np.ndarray, omega: np.ndarray,
             initial_pose: np.ndarray, name: str, waypoints: np.ndarray | None = None) -> Reference:
    return Reference(t, x, y, theta, v, omega, initial_pose=initial_pose, name=name, waypoints=waypoints)


def made_for(ref: Reference, integration: str | None, initial_pose: Any) -> Reference:
    """A builder's result: ``ref`` consistent with ``integration`` (as it is for None), then its start pose."""
    if integration is not None:
        ref = ref.consistent(integration)
    return ref if initial_pose is None else ref.with_initial_pose(initial_pose)


class Reference:
    """A reference trajectory sampled at times ``t``: pose ``(x, y, theta)`` and speeds ``(v, omega)``.

    Parameters
    ----------
    t : array_like, shape (N+1,)
        Sample times in [s], strictly increasing.
    x, y : array_like, shape (N+1,)
        Reference position in [m], global frame.
    theta : array_like, shape (N+1,)
        Reference heading in [rad], counter-clockwise from the x axis. Kept as given: the builders in
        this module return it unwrapped (continuous); controllers wrap heading errors to (-pi, pi].
    v : array_like, shape (N+1,)
        Reference linear speed in [m/s] (feed-forward).
    omega : array_like, shape (N+1,)
        Reference angular speed in [rad/s], counter-clockwise positive (feed-forward).
    initial_pose : array_like, shape (3,), optional
        The robot start pose ``(x, y, theta)`` this path suggests, e.g. the paper's start poses, which
        need not lie on the path. Default: the first reference pose.
    name : str
        A label for reports and plots.
    waypoints : array_like, shape (M, 2), optional
        The points ``(x, y)`` in [m] the path was built through (:func:`from_waypoints` sets them), kept
        so that plots can mark them; they play no part in tracking. Default None.

    Raises
    ------
    ValueError
        If a column is not 1-D, the lengths differ, there are fewer than 2 samples, a value is not
        finite or ``t`` is not strictly increasing; the message names the field and the first bad index.
    TypeError
        If a column is not real-valued numeric data or ``name`` is not a string.

    Notes
    -----
    A Reference is immutable: its arrays are private read-only copies, and the methods return new
    objects. ``dt`` is set when the samples are evenly spaced (to a relative 1e-9), else it is ``None``.
    """

    __slots__ = ("_t", "_x", "_y", "_theta", "_v", "_omega", "_dt", "_initial_pose", "_name", "_waypoints")
    # The slots' types (annotations only: each is set once, in __init__, through object.__setattr__).
    _t: np.ndarray
    _x: np.ndarray
    _y: np.ndarray
    _theta: np.ndarray
    _v: np.ndarray
    _omega: np.ndarray
    _dt: float | None
    _initial_pose: np.ndarray
    _name: str
    _waypoints: np.ndarray | None

    def __init__(
        self,
        t: Any,
        x: Any,
        y: Any,
        theta: Any,
        v: Any,
        omega: Any,
        *,
        initial_pose: Any = None,
        name: str = "reference",
        waypoints: Any = None,
    ) -> None:
        if not isinstance(name, str):
            raise TypeError(f"name must be a string, got {name!r}")
        cols = {}
        for field, value in zip(COLUMNS, (t, x, y, theta, v, omega)):
            arr = _checks.float_array(field, value)
            if arr.ndim != 1:
                raise ValueError(f"Reference: {field!r} must be 1-D, got shape {arr.shape}")
            cols[field] = arr
        size = cols["t"].size
        if size < 2:
            raise ValueError(f"Reference: 't' needs at least 2 samples, got {size}")
        _limits.check("samples", size, "Reference: the number of samples")
        for field, arr in cols.items():
            if arr.size != size:
                raise ValueError(f"Reference: {field!r} has length {arr.size}, expected {size} (the length of 't')")
        for field, arr in cols.items():
            bad = np.flatnonzero(~np.isfinite(arr))
            if bad.size:
                k = int(bad[0])
                raise ValueError(f"Reference: {field!r} is not finite at index {k}: {_checks.shown(arr[k])}")
        _checks.strictly_increasing("t", cols["t"])
        if initial_pose is None:
            pose = np.array([cols["x"][0], cols["y"][0], cols["theta"][0]])
        else:
            pose = _checks.pose("initial_pose", initial_pose)
        if waypoints is not None:
            waypoints = _checks.float_array("waypoints", waypoints)
            if waypoints.ndim != 2 or waypoints.shape[1] != 2 or waypoints.shape[0] < 1:
                raise ValueError(f"Reference: 'waypoints' must have shape (M, 2), got {waypoints.shape}")
            _checks.finite("waypoints", waypoints)
            waypoints = _frozen(waypoints)
        for field, arr in cols.items():
            object.__setattr__(self, "_" + field, _frozen(arr))
        object.__setattr__(self, "_initial_pose", _frozen(pose))
        object.__setattr__(self, "_name", name)
        object.__setattr__(self, "_waypoints", waypoints)
        object.__setattr__(self, "_dt", self._uniform_step())

    def _uniform_step(self) -> float | None:
        t = self._t
        steps = t.size - 1
        mean = (t[-1] - t[0]) / steps
        # Times built as k * dt carry one rounding each, so allow a few ulps of the largest time too.
        slack = 1e-9 * mean + 8.0 * np.finfo(np.float64).eps * max(abs(t[0]), abs(t[-1]))
        if np.max(np.abs(np.diff(t) - mean)) <= slack:
            return float(mean)
        return None

    def __setattr__(self, key: str, value: Any) -> None:
        raise AttributeError(f"Reference is immutable; cannot set {key!r} (use with_initial_pose() or resample())")

    def __delattr__(self, key: str) -> None:
        raise AttributeError(f"Reference is immutable; cannot delete {key!r}")

    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]:
        cols = (self._t, self._x, self._y, self._theta, self._v, self._omega)
        return (_rebuild, (*cols, self._initial_pose, self._name, self._waypoints))

    # -- data -----------------------------------------------------------------------------------------------
    @property
    def t(self) -> np.ndarray:
        """Sample times in [s] (read-only)."""
        return self._t

    @property
    def x(self) -> np.ndarray:
        """Reference x in [m] (read-only)."""
        return self._x

    @property
    def y(self) -> np.ndarray:
        """Reference y in [m] (read-only)."""
        return self._y

    @property
    def theta(self) -> np.ndarray:
        """Reference heading in [rad] (read-only)."""
        return self._theta

    @property
    def v(self) -> np.ndarray:
        """Reference linear speed in [m/s] (read-only)."""
        return self._v

    @property
    def omega(self) -> np.ndarray:
        """Reference angular speed in [rad/s] (read-only)."""
        return self._omega

    @property
    def dt(self) -> float | None:
        """The time step in [s] when the samples are evenly spaced, else ``None``."""
        return self._dt

    @property
    def initial_pose(self) -> np.ndarray:
        """The suggested robot start pose ``(x, y, theta)`` (read-only, shape (3,))."""
        return self._initial_pose

    @property
    def name(self) -> str:
        """The label given at construction."""
        return self._name

    @property
    def waypoints(self) -> np.ndarray | None:
        """The waypoints ``(x, y)`` [m] the path was built through (read-only, shape (M, 2)), or None."""
        return self._waypoints

    @property
    def duration(self) -> float:
        """``t[-1] - t[0]`` in [s]."""
        return float(self._t[-1] - self._t[0])

    @property
    def poses(self) -> np.ndarray:
        """The reference poses as an (N+1, 3) array ``[x y theta]`` (a new array)."""
        return np.column_stack([self._x, self._y, self._theta])

    def __len__(self) -> int:
        return int(self._t.size)

    def as_array(self) -> np.ndarray:
        """All columns as a new C-contiguous float64 array of shape (N+1, 6): ``[t x y theta v omega]``."""
        return np.ascontiguousarray(np.column_stack([self._t, self._x, self._y, self._theta, self._v, self._omega]))

    @classmethod
    def from_array(cls, array: Any, *, initial_pose: Any = None, name: str = "reference") -> Reference:
        """Build from an (N+1, 6) array ``[t x y theta v omega]``, the inverse of :meth:`as_array`."""
        arr = _checks.float_array("array", array)
        if arr.ndim != 2 or arr.shape[1] != 6:
            raise ValueError(f"array must have shape (N+1, 6) with columns t x y theta v omega, got {arr.shape}")
        return cls(*arr.T, initial_pose=initial_pose, name=name)

    # -- derived references ---------------------------------------------------------------------------------
    def with_initial_pose(self, pose: Any) -> Reference:
        """A copy with another suggested start pose ``(x, y, theta)``; the path itself is unchanged.

        Use it for robustness tests, e.g. ``star().with_initial_pose(ROBUST_START["star"])``.
        """
        return Reference(
            self._t, self._x, self._y, self._theta, self._v, self._omega, initial_pose=pose, name=self._name,
            waypoints=self._waypoints,
        )

    def consistent(self, integration: str = "heading_first") -> Reference:
        """A copy whose headings, ``v`` and ``omega`` a robot integrating by ``integration`` follows exactly.

        Pure feed-forward of the copy's ``(v_k, omega_k)`` on the ideal :class:`~fpid_core.Robot` of that
        reading, from the first reference pose, lands on every later sample (x, y and heading) up to rounding.
        The positions and times are kept; the headings are derived from the positions (docs/conventions.md,
        "Consistent references"), on the branch of this reference's ``theta[0]``:

        - ``"heading_first"``: ``theta[k+1]`` is the direction of the chord from sample k to k+1 (the paper's
          Eq. 36/39; ``theta[0] = theta[1]``), ``v[k]`` the chord's length over the step;
        - ``"euler"``: ``theta[k]`` is that chord's direction (``theta[N] = theta[N-1]``), ``v[k]`` its length
          over the step;
        - ``"exact"``: ``theta[k+1] = 2 phi_k - theta[k]`` (``phi_k`` the chord's direction), so the arc tangent to
          ``theta[k]`` passes through both samples; ``theta[0]`` is the tangent of the circle through the first
          three samples and ``v[k]`` the arc's length over the step.

        In each, ``omega[k] = (theta[k+1] - theta[k]) / (t[k+1] - t[k])``; the last sample repeats the last
        step's speeds. A start pose set apart from the path is kept; one on the first sample (the default)
        moves with that sample's new heading.

        Parameters
        ----------
        integration : {"heading_first", "euler", "exact"}
            The reading of the robot that will follow the reference (:class:`~fpid_core.Robot`).

        Raises
        ------
        ValueError
            If ``integration`` is not a reading, or the path never moves (no chord has a direction).

        Notes
        -----
        Under ``"exact"`` each heading is fixed by the one before it and the two positions, and an error in a
        heading comes back with the opposite sign one step later without dying out: on noisy samples the
        headings zig-zag. Smooth such samples first, or use one of the Euler readings, whose headings are
        those of single chords.
        """
        integration = consistency.integration_reading(integration)
        theta = consistency.headings(self._t, self._x, self._y, integration, near=float(self._theta[0]))
        v, omega = consistency.speeds(self._t, self._x, self._y, theta, integration)
        start = (self._x[0], self._y[0], self._theta[0])
        pose = None if tuple(self._initial_pose) == start else self._initial_pose
        return Reference(self._t, self._x, self._y, theta, v, omega, initial_pose=pose, name=self._name,
                         waypoints=self._waypoints)

    def resample(self, dt: Any) -> Reference:
        """Resample onto the even grid ``t[0] + k dt``, ``k = 0..floor(duration / dt)``.

        Every column is interpolated by a not-a-knot cubic spline in time (error O(h^4) for smooth
        signals, h the old step), so the heading must be continuous, as the builders return it.
        The grid stops at the last step that fits: if ``duration`` is not a multiple of ``dt`` the end
        is cut short by less than ``dt``.

        Notes
        -----
        The paper's chord heading (Eq. 36) depends on the step; resampling interpolates it and does not
        recompute it. To get the chord heading at another step, call the builder with that ``dt``.
        """
        dt = _checks.positive("dt", dt)
        steps = _checks.steps(self.duration, dt, f"of the resampled reference (duration {self.duration!r}, dt={dt!r})")
        if steps < 1:
            raise ValueError(f"dt={dt!r} is longer than the reference duration {self.duration!r}")
        t_new = self._t[0] + np.arange(steps + 1) * dt
        # Keep the end time exact when the grid lands on it, so values there are the original samples.
        if abs(t_new[-1] - self._t[-1]) <= 1e-9 * dt:
            t_new[-1] = self._t[-1]
        t_new = np.minimum(t_new, self._t[-1])
        values = np.column_stack([self._x, self._y, self._theta, self._v, self._omega])
        cols = CubicSpline(self._t, values, bc="not-a-knot")(t_new)
        return Reference(t_new, *cols.T, initial_pose=self._initial_pose, name=self._name, waypoints=self._waypoints)

    def __repr__(self) -> str:
        dt = "None" if self._dt is None else f"{self._dt:g}"
        pose = ", ".join(f"{p:.6g}" for p in self._initial_pose)
        return (
            f"Reference(name={self._name!r}, samples={len(self)}, t=[{self._t[0]:g}, {self._t[-1]:g}], "
            f"dt={dt}, initial_pose=({pose}))"
        )
