"""Figures of one rollout over time and in the plane: path, responses, wheel speeds and tracking errors."""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from typing import Any

import numpy as np

from ..report.labels import controller_name
from .runs import as_runs, figure_title, longest, run_label
from .stacked import Row, detail_column, stacked
from .theme import DEFAULT_SAMPLING, REFERENCE_STYLE, label_plane, finish, new_figure, run_color, run_zorder, style

def plot_path(
    runs: Any,
    *,
    case: str | None = None,
    sampling: str | None = DEFAULT_SAMPLING,
    title: str | None = None,
    reference: Any = None,
    show_start: bool = True,
    figsize: tuple[float, float] = (5.0, 4.6),
    path: str | os.PathLike | None = None,
    dpi: float | None = None,
    waypoints: Any = None,
    robot_name: str | None = None,
) -> Any:
    """Reference and actual path in the plane (the paper's Fig. 6, 11, 16).

    Parameters
    ----------
    runs : SimulationResult, mapping or sequence
        See the module notes; several are overlaid.
    case : str, optional
        "infinity", "star", "infinity_robust", "star_robust" or any label, for the title.
    sampling : str or None, optional
        Centroid sampling named in the title. Default "linspace 101".
    title : str, optional
        Replaces the generated title.
    robot_name : str, optional
        The robot the runs ran on, named in the title after the case (e.g. a protocol robot's label).
    reference : object, optional
        Anything with ``x`` and ``y`` arrays (e.g. a :class:`fpid_core.Reference`) drawn instead of the
        first run's reference; its ``waypoints``, when it has them (:func:`fpid_core.trajectories.from_waypoints`),
        are marked.
    show_start : bool, optional
        Mark each run's start pose with a dot and a heading arrow, and the reference's first point.
    figsize : (float, float), optional
        Inches.
    path : str or path-like, optional
        Save the figure there.
    dpi : float, optional
        Resolution of the saved file. Default 150.
    waypoints : array_like, shape (M, 2), optional
        Points ``(x, y)`` [m] marked on the path; default those of ``reference``, if any.

    Returns
    -------
    matplotlib.figure.Figure
    """
    items = as_runs(runs)
    if waypoints is None and reference is not None:
        waypoints = getattr(reference, "waypoints", None)
    if waypoints is not None:
        waypoints = np.asarray(waypoints, dtype=float)
        if waypoints.ndim != 2 or waypoints.shape[1] != 2:
            raise ValueError(f"waypoints must have shape (M, 2), got {waypoints.shape}")
    with style():
        fig = new_figure(figsize)
        ax = fig.add_subplot()
        if reference is not None:
            rx, ry = np.asarray(reference.x, dtype=float), np.asarray(reference.y, dtype=float)
        else:
            rp = np.asarray(longest(items).reference_pose)
            rx, ry = rp[:, 0], rp[:, 1]
        span = max(float(np.ptp(rx)), float(np.ptp(ry)), 1e-9)
        for k, (label, r) in enumerate(items):
            pose = np.asarray(r.pose)
            ax.plot(pose[:, 0], pose[:, 1], color=run_color(k), label=run_label(label, r), zorder=run_zorder(k, len(items)))
        # The reference on top, thin and dashed, so that it stays visible where a run tracks it closely.
        ax.plot(rx, ry, **{**REFERENCE_STYLE, "linewidth": 0.9}, zorder=4)
        if waypoints is not None:
            ax.plot(waypoints[:, 0], waypoints[:, 1], linestyle="none", marker="D", markersize=4.5,
                    markerfacecolor="white", markeredgecolor=REFERENCE_STYLE["color"], markeredgewidth=1.0,
                    label=f"waypoints ({len(waypoints)})", zorder=5)  # fmt: skip
        if show_start:
            _mark_starts(ax, items, rx, ry, span)
        if any(getattr(r, "diverged", False) for _, r in items):
            # A run that ran away would shrink the reference to a dot: keep the view on the reference.
            cx, cy = 0.5 * (rx.min() + rx.max()), 0.5 * (ry.min() + ry.max())
            ax.set_xlim(cx - 0.8 * span, cx + 0.8 * span)
            ax.set_ylim(cy - 0.8 * span, cy + 0.8 * span)
            ax.set_aspect("equal", adjustable="box")
        else:
            ax.set_aspect("equal", adjustable="datalim")
        label_plane(ax, figure_title("reference and actual path", case, [k for k, _ in items], sampling, title,
                                     figsize[0], robot_name))
        return finish(fig, path, dpi)


def _mark_starts(ax: Any, items: list[tuple[str, Any]], rx: np.ndarray, ry: np.ndarray, span: float) -> None:
    """Each run's start pose as a dot with a heading arrow (one for all when they share it), and the reference's
    first point."""
    starts = [np.asarray(r.pose)[0] for _, r in items if np.asarray(r.pose).shape[0]]
    same = all(np.allclose(p, starts[0]) for p in starts)
    for k, p0 in enumerate(starts[:1] if same else starts):
        c = "black" if same else run_color(k)
        x0, y0, th0 = p0
        ax.annotate(
            "",
            xy=(x0 + 0.09 * span * math.cos(th0), y0 + 0.09 * span * math.sin(th0)),
            xytext=(x0, y0),
            arrowprops={"arrowstyle": "-|>", "color": c, "lw": 1.3, "shrinkA": 0, "shrinkB": 0},
            zorder=6,
        )
        ax.plot(
            [x0],
            [y0],
            "o",
            color=c,
            markersize=5.5,
            markeredgecolor="white",
            zorder=7,
            label=(
                f"start ({x0:.4g} m, {y0:.4g} m, {th0:.5g} rad)"
                if same
                else "start of each run"
                if k == 0
                else None
            ),
        )
    ax.plot(
        [rx[0]],
        [ry[0]],
        marker="s",
        color=REFERENCE_STYLE["color"],
        markersize=4.5,
        linestyle="none",
        markerfacecolor="white",
        label="reference at t = 0",
        zorder=5,
    )


def plot_states(
    runs: Any,
    *,
    case: str | None = None,
    sampling: str | None = DEFAULT_SAMPLING,
    title: str | None = None,
    figsize: tuple[float, float] = (6.0, 6.2),
    path: str | os.PathLike | None = None,
    dpi: float | None = None,
    robot_name: str | None = None,
) -> Any:
    """x, y and theta against their references over time (the paper's Fig. 7, 12).

    The heading is the robot's integrated, continuous heading; the reference is the unwrapped reference
    heading. Parameters as for :func:`plot_path`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    items = as_runs(runs)

    def pose(j: int) -> Callable[[Any], np.ndarray]:
        return lambda r: np.asarray(r.pose)[:, j]

    def reference(j: int) -> Callable[[Any], np.ndarray]:
        return lambda r: np.asarray(r.reference_pose)[:, j]

    rows = [Row(f"response of {name}", unit, pose(j), reference(j))
            for j, (name, unit) in enumerate((("x", "x [m]"), ("y", "y [m]"), (r"$\theta$", r"$\theta$ [rad]")))]  # fmt: skip
    return stacked(items, rows, "x, y and heading responses", case, sampling, title, figsize, path, dpi,
                   robot_name=robot_name)


def _limits(items: list[tuple[str, Any]], limits: Any) -> tuple[float | None, float | None]:
    """``(wheel speed limit [m/s], acceleration limit [m/s^2])``: as given, else the runs' robots' speed limit."""
    if limits is None:
        speed, accel = None, None
    elif isinstance(limits, (int, float)) and not isinstance(limits, bool):
        speed, accel = limits, None
    else:
        try:
            speed, accel = limits
        except (TypeError, ValueError):
            raise TypeError(f"limits must be None, a speed limit or a pair (speed [m/s], acceleration [m/s^2]), "
                            f"got {limits!r}") from None  # fmt: skip
    if speed is None:
        # A limit the simulation applied is a fact about the runs: draw it unless the caller says otherwise.
        found = {float(lim) for _, r in items
                 if (lim := getattr(getattr(r, "robot", None), "wheel_speed_limit", None)) is not None}  # fmt: skip
        speed = max(found) if found else None
    for name, v in (("speed", speed), ("acceleration", accel)):
        if v is not None and not (isinstance(v, (int, float)) and not isinstance(v, bool) and v > 0):
            raise ValueError(f"the wheel {name} limit must be a number > 0 or None, got {v!r}")
    return (None if speed is None else float(speed)), (None if accel is None else float(accel))


def plot_wheels(
    runs: Any,
    *,
    which: str = "commanded",
    case: str | None = None,
    sampling: str | None = DEFAULT_SAMPLING,
    title: str | None = None,
    figsize: tuple[float, float] | None = None,
    path: str | os.PathLike | None = None,
    dpi: float | None = None,
    limits: Any = None,
    robot_name: str | None = None,
) -> Any:
    """Right and left wheel linear speeds ``vR``, ``vL`` over time (the paper's Fig. 8, 13; right first).

    Parameters
    ----------
    which : {"commanded", "applied"}, optional
        The controller's output, or what the robot integrated (after delay, saturation, slip and the
        disturbance). Default "commanded".
    limits : float or (float or None, float or None), optional
        The wheel speed limit [m/s], or ``(speed limit [m/s], acceleration limit [m/s^2])``, drawn as
        dashed lines at plus and minus the limit. Without a speed limit, the ``wheel_speed_limit`` of the
        runs' robots is drawn (the largest, if they differ). An acceleration limit adds two rows with
        each wheel's acceleration, the forward difference ``(v[k+1] - v[k]) / dt`` drawn at ``t[k+1]``.
    runs, case, sampling, title, path, dpi, robot_name
        As for :func:`plot_path`.
    figsize : (float, float), optional
        Inches. Default (6.0, 4.4), or (6.0, 7.6) with the acceleration rows.

    Returns
    -------
    matplotlib.figure.Figure
    """
    if which not in ("commanded", "applied"):
        raise ValueError(f"which must be 'commanded' or 'applied', got {which!r}")
    items = as_runs(runs)
    speed, accel = _limits(items, limits)

    def wheel(j: int) -> Callable[[Any], np.ndarray]:
        return lambda r: np.asarray(getattr(r, which))[:, j]

    def rate(j: int) -> Callable[[Any], np.ndarray]:
        return lambda r: np.diff(np.asarray(getattr(r, which))[:, j]) / np.diff(np.asarray(r.t))

    def later(r: Any) -> np.ndarray:
        return np.asarray(r.t)[1:]

    sb = (speed, -speed) if speed is not None else ()
    ab = (accel, -accel) if accel is not None else ()
    s_label = f"wheel speed limit ±{speed:g} m/s" if speed is not None else None
    a_label = f"acceleration limit ±{accel:g} m/s²" if accel is not None else None
    rows = [Row("right wheel speed", r"$v_R$ [m/s]", wheel(1), bounds=sb, bounds_label=s_label),
            Row("left wheel speed", r"$v_L$ [m/s]", wheel(0), bounds=sb, bounds_label=s_label)]  # fmt: skip
    if accel is not None:
        rows += [Row("right wheel acceleration", r"$\Delta v_R / \Delta t$ [m/s²]", rate(1), time=later, bounds=ab,
                      bounds_label=a_label),
                 Row("left wheel acceleration", r"$\Delta v_L / \Delta t$ [m/s²]", rate(0), time=later, bounds=ab,
                      bounds_label=a_label)]  # fmt: skip
    if figsize is None:
        figsize = (6.0, 4.4) if accel is None else (6.0, 7.6)
    return stacked(items, rows, f"{which} wheel speeds", case, sampling, title, figsize, path, dpi,
                   robot_name=robot_name)


def plot_errors(
    runs: Any,
    *,
    window: str | None = "after_first_update",
    case: str | None = None,
    sampling: str | None = DEFAULT_SAMPLING,
    title: str | None = None,
    figsize: tuple[float, float] | None = None,
    path: str | os.PathLike | None = None,
    dpi: float | None = None,
    detail: float | str | None = "log",
    robot_name: str | None = None,
) -> Any:
    """Tracking errors ``x_r - x``, ``y_r - y``, ``wrap(theta_r - theta)`` over time (the paper's Fig. 9, 14).

    Parameters
    ----------
    window : {"after_first_update", "all_samples"} or None, optional
        Put each run's MSEs on this window in its legend entry (and name the window); None leaves them out.
    detail : "log", float or None, optional
        A second column that shows the steady state, which the start transient (a heading error of a
        radian from the paper's start poses) hides on a linear axis: "log" (default) draws ``|e|`` on a log
        axis (six decades below the largest error), a time [s] repeats the errors from then on with the y
        axis scaled to that part, None draws only the whole run.
    runs, case, sampling, title, path, dpi, robot_name
        As for :func:`plot_path`.
    figsize : (float, float), optional
        Inches. Default (8.6, 6.4) with the zoomed column, (6.0, 6.2) without.

    Returns
    -------
    matplotlib.figure.Figure
    """
    items = as_runs(runs)
    names = (("error of x", "$e_x$ [m]", "mse_x"), ("error of y", "$e_y$ [m]", "mse_y"),
             (r"error of $\theta$ (wrapped)", r"$e_\theta$ [rad]", "mse_theta"))  # fmt: skip

    def label_of(label: str, r: Any) -> str:
        m = getattr(r, "metrics", {}).get(window, {})
        if not all(k in m for k in ("mse_x", "mse_y", "mse_theta")):
            return run_label(label, r)
        if getattr(r, "diverged", False):
            return run_label(label, r)
        return f"{controller_name(label)}: MSE x {m['mse_x']:.3g} m², y {m['mse_y']:.3g} m², θ {m['mse_theta']:.3g} rad²"

    def column(j: int) -> Callable[[Any], np.ndarray]:
        return lambda r: np.asarray(r.error)[:, j]

    second = detail_column(detail, items)
    if figsize is None:
        figsize = (6.0, 6.2) if second is None else (8.6, 6.4)
    rows = [Row(panel, lab, column(j)) for j, (panel, lab, _) in enumerate(names)]
    what = "tracking errors" + (f", MSE on window '{window}'" if window else "")
    return stacked(items, rows, what, case, sampling, title, figsize, path, dpi, label_of if window else None,
                    detail=second, robot_name=robot_name)  # fmt: skip


__all__ = ["plot_errors", "plot_path", "plot_states", "plot_wheels"]
