"""The paper's figures from simulation results: paths, responses, wheel speeds, errors, convergence, FLC surfaces.

matplotlib (a dependency of fpid) is imported only when a function here is called. When
there is no display the Agg backend is selected, and every figure is a plain
:class:`matplotlib.figure.Figure` (not registered with pyplot), so scripts and tests never leak figures or
need a GUI; in a notebook the returned figure displays as usual.

Every figure function returns the Figure and, given ``path``, also saves it (the format follows the
extension; PNG at ``dpi``, default 150). One style (:data:`STYLE`) applies to all of them.

Runs
----
Where a function takes ``runs`` it accepts one :class:`fpid_core.SimulationResult`, a mapping
``{label: SimulationResult}`` (overlaid, in order) or a sequence of results. Labels such as
``"fuzzy_pid"`` are shown by their display names (:data:`CONTROLLER_NAMES`), with the time a diverged run
stopped. The reference drawn is the ``reference_pose`` of the longest run (the runs are expected to share
one reference).

Sampling
--------
The centroid of the fuzzy controllers is computed on sampled output points; figures name the sampling in
their title (``sampling="linspace 101"`` by default, MATLAB's ``evalfis``; pass e.g. ``"midpoint 101"``
when the runs used fuzzylite's, or None to leave it out).
"""

from __future__ import annotations

import contextlib
import math
import os
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

#: The one style of every figure here (matplotlib rcParams, applied in a context: global settings are untouched).
STYLE: dict[str, Any] = {
    "font.family": "serif",
    "font.serif": ["DejaVu Serif"],
    "mathtext.fontset": "dejavuserif",
    "font.size": 9.0,
    "axes.titlesize": 9.5,
    "axes.labelsize": 9.0,
    "figure.titlesize": 10.5,
    "legend.fontsize": 8.0,
    "xtick.labelsize": 8.0,
    "ytick.labelsize": 8.0,
    "axes.grid": True,
    "grid.color": "0.85",
    "grid.linestyle": "-",
    "grid.linewidth": 0.5,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "axes.linewidth": 0.8,
    "lines.linewidth": 1.3,
    "legend.frameon": True,
    "legend.framealpha": 0.9,
    "legend.edgecolor": "0.8",
    "figure.facecolor": "white",
    "savefig.facecolor": "white",
    "image.cmap": "viridis",
}

#: Colour of the reference and the line style it is drawn with.
REFERENCE_STYLE: dict[str, Any] = {"color": "0.15", "linestyle": "--", "linewidth": 1.1, "label": "reference"}
#: Colours given to overlaid runs, in order (colour-blind safe, Okabe-Ito).
COLORS = ("#D55E00", "#0072B2", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#F0E442", "#000000")

#: Display names of the controllers the experiments run.
CONTROLLER_NAMES: dict[str, str] = {
    "fuzzy_pid": "fuzzy PID",
    "fuzzy_pid_ff": "fuzzy PID + feed-forward",
    "kanayama": "Kanayama",
    "pid": "PID",
}
#: Display names of the paper's cases.
CASE_NAMES: dict[str, str] = {
    "infinity": "Infinity path",
    "star": "Star path",
    "infinity_robust": "Infinity path, robustness test",
    "star_robust": "Star path, robustness test",
}
#: Titles of the built-in systems, whose ``name`` is an identifier; a name the user set is shown as it is.
_FIS_TITLES: dict[str, str] = {"paper_flc": "Paper FLC (Table 1)"}
#: Axis labels of their variables (the paper's inputs and output are scaled to [-1, 1], without unit).
_FIS_AXES: dict[str, dict[str, str]] = {
    "paper_flc": {"E": "E (scaled error)", "CE": "CE (scaled change of error)", "u": "u (FLC output)"}
}
DEFAULT_SAMPLING = "linspace 101"
DEFAULT_DPI = 150
_backend_checked = False  # the backend is chosen once, at the first figure


# -- matplotlib access -----------------------------------------------------------------------------------
def _mpl() -> Any:
    """Import matplotlib, choosing Agg when no display is available."""
    try:
        import matplotlib
    except ImportError as exc:
        raise ImportError(
            "fpid_core.plotting needs matplotlib; install it with `pip install fpid[plot]` "
            "(or `pip install matplotlib`)"
        ) from exc
    import sys

    global _backend_checked
    if not _backend_checked:
        _backend_checked = True
        headless = not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")) and sys.platform.startswith(
            "linux"
        )
        if headless and "matplotlib.pyplot" not in sys.modules:
            matplotlib.use("Agg")
    return matplotlib


@contextlib.contextmanager
def style() -> Iterator[None]:
    """Context manager applying :data:`STYLE` (for users who add their own figures in the same look)."""
    mpl = _mpl()
    with mpl.rc_context(STYLE):
        yield


def _figure(figsize: tuple[float, float], **kw: Any) -> Any:
    _mpl()
    from matplotlib.figure import Figure

    return Figure(figsize=figsize, layout="constrained", **kw)


def _finish(fig: Any, path: str | os.PathLike | None, dpi: float | None) -> Any:
    if path is not None:
        path = os.fspath(path)
        folder = os.path.dirname(path)
        if folder:
            os.makedirs(folder, exist_ok=True)
        fig.savefig(path, dpi=DEFAULT_DPI if dpi is None else dpi)
    return fig


# -- inputs ----------------------------------------------------------------------------------------------
def _display(label: str) -> str:
    return CONTROLLER_NAMES.get(label, label)


def _run_label(label: str, r: Any) -> str:
    """Display name, with where the run stopped if it diverged."""
    name = _display(label)
    if getattr(r, "diverged", False):
        t = np.asarray(r.t)
        name += (
            f" (diverged at t = {t[-1] + (t[-1] - t[-2] if t.size > 1 else 0.0):.4g} s)" if t.size else " (diverged)"
        )
    return name


def _runs(runs: Any) -> list[tuple[str, Any]]:
    if isinstance(runs, Mapping):
        items = [(str(k), v) for k, v in runs.items()]
    elif hasattr(runs, "pose") and hasattr(runs, "t"):
        items = [("actual", runs)]
    elif isinstance(runs, Sequence) and not isinstance(runs, str):
        items = [(f"run {k + 1}", r) for k, r in enumerate(runs)]
    else:
        raise TypeError(
            f"runs must be a SimulationResult, a mapping {{label: SimulationResult}} or a sequence of them; "
            f"got {type(runs).__name__}"
        )
    if not items:
        raise ValueError("runs must hold at least one SimulationResult, got none")
    for label, r in items:
        for attr in ("t", "pose", "reference_pose", "error", "commanded"):
            if not hasattr(r, attr):
                raise TypeError(
                    f"runs[{label!r}] must be a SimulationResult (no attribute '{attr}'), got {type(r).__name__}"
                )
    return items


def _longest(items: list[tuple[str, Any]]) -> Any:
    """The run with the most samples (a diverged run stops early), whose reference is drawn."""
    return max((r for _, r in items), key=lambda r: np.asarray(r.t).size)


def _title(
    what: str, case: str | None, labels: Sequence[str], sampling: str | None, title: str | None, width_in: float = 6.0
) -> str:
    """``<Case>: <what>`` then the controllers and the centroid sampling, wrapped to the figure width."""
    if title is not None:
        return title
    import textwrap

    head = CASE_NAMES.get(case, case) if case else None
    line = f"{head}: {what}" if head else what[:1].upper() + what[1:]
    who = ", ".join(_display(k) for k in labels if k not in ("actual",))
    samp = f"centroid sampling: {sampling}" if sampling else ""
    width = max(40, int(12.5 * width_in))
    both = "; ".join(p for p in (who, samp) if p)
    subs = [both] if len(both) <= width else [*textwrap.wrap(who, width), samp]
    return "\n".join([*textwrap.wrap(line, width), *[x for x in subs if x]])


def _figure_legend(fig: Any, axes: Sequence[Any], ncol: int | None = None) -> None:
    """One legend for the whole figure, below the axes (a legend on the first axes with old matplotlib).

    ``ncol`` None fits as many columns as the figure's width holds for the longest entry.
    """
    seen: dict[str, Any] = {}
    for ax in axes:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            seen.setdefault(lab, h)
    handles, labels = list(seen.values()), list(seen)
    if ncol is None:
        # About 0.075 in per character at the legend's 8 pt, plus the handle and the gap.
        entry = 0.6 + 0.075 * max((len(lab) for lab in labels), default=1)
        ncol = max(1, min(len(labels), int(fig.get_figwidth() // entry)))
    try:
        fig.legend(handles, labels, loc="outside lower center", ncol=ncol, frameon=False)
    except (ValueError, TypeError, KeyError):  # pragma: no cover - matplotlib < 3.7
        axes[0].legend(handles, labels, loc="best", ncol=ncol)


def _ticker() -> Any:
    import matplotlib.ticker

    return matplotlib.ticker


def _color(k: int) -> str:
    return COLORS[k % len(COLORS)]


# -- figures from rollouts ------------------------------------------------------------------------------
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
    items = _runs(runs)
    if waypoints is None and reference is not None:
        waypoints = getattr(reference, "waypoints", None)
    if waypoints is not None:
        waypoints = np.asarray(waypoints, dtype=float)
        if waypoints.ndim != 2 or waypoints.shape[1] != 2:
            raise ValueError(f"waypoints must have shape (M, 2), got {waypoints.shape}")
    with style():
        fig = _figure(figsize)
        ax = fig.add_subplot()
        if reference is not None:
            rx, ry = np.asarray(reference.x, dtype=float), np.asarray(reference.y, dtype=float)
        else:
            rp = np.asarray(_longest(items).reference_pose)
            rx, ry = rp[:, 0], rp[:, 1]
        span = max(float(np.ptp(rx)), float(np.ptp(ry)), 1e-9)
        for k, (label, r) in enumerate(items):
            pose = np.asarray(r.pose)
            ax.plot(pose[:, 0], pose[:, 1], color=_color(k), label=_run_label(label, r), zorder=3)
        # The reference on top, thin and dashed, so that it stays visible where a run tracks it closely.
        ax.plot(rx, ry, **{**REFERENCE_STYLE, "linewidth": 0.9}, zorder=4)
        if waypoints is not None:
            ax.plot(waypoints[:, 0], waypoints[:, 1], linestyle="none", marker="D", markersize=4.5,
                    markerfacecolor="white", markeredgecolor=REFERENCE_STYLE["color"], markeredgewidth=1.0,
                    label=f"waypoints ({len(waypoints)})", zorder=5)  # fmt: skip
        if show_start:
            starts = [np.asarray(r.pose)[0] for _, r in items if np.asarray(r.pose).shape[0]]
            same = all(np.allclose(p, starts[0]) for p in starts)
            for k, p0 in enumerate(starts[:1] if same else starts):
                c = "black" if same else _color(k)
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
        if any(getattr(r, "diverged", False) for _, r in items):
            # A run that ran away would shrink the reference to a dot: keep the view on the reference.
            cx, cy = 0.5 * (rx.min() + rx.max()), 0.5 * (ry.min() + ry.max())
            ax.set_xlim(cx - 0.8 * span, cx + 0.8 * span)
            ax.set_ylim(cy - 0.8 * span, cy + 0.8 * span)
            ax.set_aspect("equal", adjustable="box")
        else:
            ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2, frameon=False)
        ax.set_title(_title("reference and actual path", case, [k for k, _ in items], sampling, title, figsize[0]))
        return _finish(fig, path, dpi)


@dataclass(frozen=True)
class _Row:
    """One panel of a stacked time plot.

    ``value(run)`` gives the samples drawn against ``time(run)`` (default ``run.t``), ``ref(run)`` the
    reference drawn dashed (or None), and ``bounds`` the values drawn as dashed horizontal lines, with
    ``bounds_label`` in the legend.
    """

    panel: str
    ylabel: str
    value: Callable[[Any], np.ndarray]
    ref: Callable[[Any], np.ndarray] | None = None
    time: Callable[[Any], np.ndarray] | None = None
    bounds: tuple[float, ...] = ()
    bounds_label: str | None = None


def _detail(value: Any, items: list[tuple[str, Any]]) -> tuple[str, float] | None:
    """The right-hand column of the error figure: ``("log", 0)``, ``("zoom", t0)`` or None (see :func:`plot_errors`)."""
    if value is None:
        return None
    if value == "log":
        return ("log", 0.0)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"detail must be 'log', a time in [s] or None, got {value!r}")
    t_end = max(float(np.asarray(r.t)[-1]) for _, r in items if np.asarray(r.t).size)
    t_start = min(float(np.asarray(r.t)[0]) for _, r in items if np.asarray(r.t).size)
    if not t_start < value < t_end:
        raise ValueError(f"detail must lie inside the runs' time span ({t_start:g} s, {t_end:g} s), got {value!r}")
    return ("zoom", float(value))


def _stacked(
    items: list[tuple[str, Any]],
    rows: list[_Row],
    what: str,
    case: str | None,
    sampling: str | None,
    title: str | None,
    figsize: tuple[float, float],
    path: Any,
    dpi: Any,
    label_of: Any = None,
    detail: tuple[str, float] | None = None,
) -> Any:
    """Rows of time plots sharing one legend below them.

    ``label_of(label, run)`` replaces a run's legend entry. ``detail`` adds a second column repeating every
    row, so that the steady state is readable next to a start transient many times larger: ``("log", 0)``
    draws ``|value|`` on a log axis, ``("zoom", t0)`` the values from ``t0`` [s] on, y scaled to that part.
    """
    t_end = max(float(np.asarray(r.t)[-1]) for _, r in items if np.asarray(r.t).size)
    t_start = min(float(np.asarray(r.t)[0]) for _, r in items if np.asarray(r.t).size)
    mode, t0 = detail if detail is not None else (None, t_start)
    with style():
        fig = _figure(figsize)
        ncols = 1 if detail is None else 2
        grid = fig.subplots(len(rows), ncols, sharex="col", squeeze=False)
        for i, row in enumerate(rows):
            for col in range(ncols):
                ax = grid[i, col]
                shown = []
                for k, (label, r) in enumerate(items):
                    lab = label_of(label, r) if label_of else _run_label(label, r)
                    t = np.asarray(row.time(r) if row.time else r.t)
                    y = np.asarray(row.value(r), dtype=float)
                    if col and mode == "log":
                        y = np.abs(y)
                    ax.plot(t, y, color=_color(k), label=lab, zorder=3, **({"linewidth": 0.9} if col else {}))
                    shown.append(y[t >= t0] if col else y)
                if row.ref is not None and not (col and mode == "log"):
                    r0 = _longest(items)
                    ref = np.asarray(row.ref(r0), dtype=float)
                    ax.plot(np.asarray(r0.t), ref, **{**REFERENCE_STYLE, "linewidth": 0.9}, zorder=4)
                    shown.append(ref[np.asarray(r0.t) >= t0] if col else ref)
                for b, bound in enumerate(row.bounds if not (col and mode == "log") else ()):
                    ax.axhline(bound, color="0.35", linestyle=(0, (5, 3)), linewidth=0.9, zorder=2,
                               label=row.bounds_label if b == 0 else None)  # fmt: skip
                letter = chr(ord("a") + i + col * len(rows))
                if col == 0:
                    ax.set_ylabel(row.ylabel)
                    ax.set_title(f"({letter}) {row.panel}", loc="left", fontsize=STYLE["axes.titlesize"])
                    if t_end > t_start:
                        ax.set_xlim(t_start, t_end)
                elif mode == "log":
                    same = chr(ord("a") + i)
                    ax.set_title(f"({letter}) as ({same}), magnitude on a log scale", loc="left",
                                 fontsize=STYLE["axes.titlesize"])  # fmt: skip
                    name, bracket, unit = row.ylabel.partition(" [")
                    ax.set_ylabel(f"|{name}|{bracket}{unit}")
                    ax.set_yscale("log")
                    _fit_log(ax, shown)
                    if t_end > t_start:
                        ax.set_xlim(t_start, t_end)
                else:
                    ax.set_title(f"({letter}) {row.panel}, t ≥ {t0:g} s", loc="left", fontsize=STYLE["axes.titlesize"])
                    ax.set_xlim(t0, t_end)
                    _fit_y(ax, shown, row.bounds)
        for col in range(ncols):
            grid[-1, col].set_xlabel("time [s]")
        _figure_legend(fig, list(grid.ravel()), ncol=1 if label_of else None)
        fig.suptitle(_title(what, case, [k for k, _ in items], sampling, title, figsize[0]))
        return _finish(fig, path, dpi)


def _fit_y(ax: Any, values: list[np.ndarray], bounds: Sequence[float]) -> None:
    """Scale the y axis to the finite values shown (and the bounds drawn), with a margin."""
    finite = [v[np.isfinite(v)] for v in values]
    finite = [v for v in finite if v.size]
    if not finite:
        return
    lo = min(float(v.min()) for v in finite)
    hi = max(float(v.max()) for v in finite)
    if bounds:
        lo, hi = min(lo, *bounds), max(hi, *bounds)
    pad = 0.08 * (hi - lo) if hi > lo else max(abs(hi), 1e-12) * 0.5
    ax.set_ylim(lo - pad, hi + pad)


def _fit_log(ax: Any, values: list[np.ndarray], decades: float = 6.0) -> None:
    """Log y axis from the largest value down ``decades`` (a zero crossing would pull it to 1e-300)."""
    positive = [v[np.isfinite(v) & (v > 0)] for v in values]
    positive = [v for v in positive if v.size]
    if not positive:
        return
    hi = max(float(v.max()) for v in positive)
    lo = max(min(float(v.min()) for v in positive), hi * 10.0**-decades)
    ax.set_ylim(lo / 1.5, hi * 1.5)


def plot_states(
    runs: Any,
    *,
    case: str | None = None,
    sampling: str | None = DEFAULT_SAMPLING,
    title: str | None = None,
    figsize: tuple[float, float] = (6.0, 6.2),
    path: str | os.PathLike | None = None,
    dpi: float | None = None,
) -> Any:
    """x, y and theta against their references over time (the paper's Fig. 7, 12).

    The heading is the robot's integrated, continuous heading; the reference is the unwrapped reference
    heading. Parameters as for :func:`plot_path`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    items = _runs(runs)

    def pose(j: int) -> Callable[[Any], np.ndarray]:
        return lambda r: np.asarray(r.pose)[:, j]

    def reference(j: int) -> Callable[[Any], np.ndarray]:
        return lambda r: np.asarray(r.reference_pose)[:, j]

    rows = [_Row(f"response of {name}", unit, pose(j), reference(j))
            for j, (name, unit) in enumerate((("x", "x [m]"), ("y", "y [m]"), (r"$\theta$", r"$\theta$ [rad]")))]  # fmt: skip
    return _stacked(items, rows, "x, y and heading responses", case, sampling, title, figsize, path, dpi)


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
    runs, case, sampling, title, path, dpi
        As for :func:`plot_path`.
    figsize : (float, float), optional
        Inches. Default (6.0, 4.4), or (6.0, 7.6) with the acceleration rows.

    Returns
    -------
    matplotlib.figure.Figure
    """
    if which not in ("commanded", "applied"):
        raise ValueError(f"which must be 'commanded' or 'applied', got {which!r}")
    items = _runs(runs)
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
    rows = [_Row("right wheel speed", r"$v_R$ [m/s]", wheel(1), bounds=sb, bounds_label=s_label),
            _Row("left wheel speed", r"$v_L$ [m/s]", wheel(0), bounds=sb, bounds_label=s_label)]  # fmt: skip
    if accel is not None:
        rows += [_Row("right wheel acceleration", r"$\Delta v_R / \Delta t$ [m/s²]", rate(1), time=later, bounds=ab,
                      bounds_label=a_label),
                 _Row("left wheel acceleration", r"$\Delta v_L / \Delta t$ [m/s²]", rate(0), time=later, bounds=ab,
                      bounds_label=a_label)]  # fmt: skip
    if figsize is None:
        figsize = (6.0, 4.4) if accel is None else (6.0, 7.6)
    return _stacked(items, rows, f"{which} wheel speeds", case, sampling, title, figsize, path, dpi)


def plot_errors(
    runs: Any,
    *,
    window: str | None = "paper",
    case: str | None = None,
    sampling: str | None = DEFAULT_SAMPLING,
    title: str | None = None,
    figsize: tuple[float, float] | None = None,
    path: str | os.PathLike | None = None,
    dpi: float | None = None,
    detail: float | str | None = "log",
) -> Any:
    """Tracking errors ``x_r - x``, ``y_r - y``, ``wrap(theta_r - theta)`` over time (the paper's Fig. 9, 14).

    Parameters
    ----------
    window : {"paper", "strict"} or None, optional
        Put each run's MSEs on this window in its legend entry (and name the window); None leaves them out.
    detail : "log", float or None, optional
        A second column that shows the steady state, which the start transient (a heading error of a
        radian from the paper's start poses) hides on a linear axis: "log" (default) draws ``|e|`` on a log
        axis (six decades below the largest error), a time [s] repeats the errors from then on with the y
        axis scaled to that part, None draws only the whole run.
    runs, case, sampling, title, path, dpi
        As for :func:`plot_path`.
    figsize : (float, float), optional
        Inches. Default (8.6, 6.4) with the zoomed column, (6.0, 6.2) without.

    Returns
    -------
    matplotlib.figure.Figure
    """
    items = _runs(runs)
    names = (("error of x", "$e_x$ [m]", "mse_x"), ("error of y", "$e_y$ [m]", "mse_y"),
             (r"error of $\theta$ (wrapped)", r"$e_\theta$ [rad]", "mse_theta"))  # fmt: skip

    def label_of(label: str, r: Any) -> str:
        m = getattr(r, "metrics", {}).get(window, {})
        if not all(k in m for k in ("mse_x", "mse_y", "mse_theta")):
            return _run_label(label, r)
        if getattr(r, "diverged", False):
            return _run_label(label, r)
        return f"{_display(label)}: MSE x {m['mse_x']:.3g} m², y {m['mse_y']:.3g} m², θ {m['mse_theta']:.3g} rad²"

    def column(j: int) -> Callable[[Any], np.ndarray]:
        return lambda r: np.asarray(r.error)[:, j]

    second = _detail(detail, items)
    if figsize is None:
        figsize = (6.0, 6.2) if second is None else (8.6, 6.4)
    rows = [_Row(panel, lab, column(j)) for j, (panel, lab, _) in enumerate(names)]
    what = "tracking errors" + (f", MSE on window '{window}'" if window else "")
    return _stacked(items, rows, what, case, sampling, title, figsize, path, dpi, label_of if window else None,
                    detail=second)  # fmt: skip


# -- optimizer convergence ---------------------------------------------------------------------------------
def _histories(histories: Any) -> list[tuple[str, np.ndarray]]:
    def one(h: Any) -> np.ndarray:
        if isinstance(h, Mapping) and "history" in h:
            h = h["history"]
        a = np.asarray(h, dtype=float)
        if a.ndim != 1 or a.size == 0:
            raise ValueError(f"a cost history must be a non-empty 1-d array, got shape {a.shape}")
        return a

    if isinstance(histories, Mapping) and "history" not in histories:
        items = [(str(k), one(v)) for k, v in histories.items()]
    elif isinstance(histories, Mapping) or isinstance(histories, np.ndarray) and histories.ndim == 1:
        items = [("run 1", one(histories))]
    elif isinstance(histories, np.ndarray) and histories.ndim == 2:
        items = [(f"run {k + 1}", one(h)) for k, h in enumerate(histories)]
    elif isinstance(histories, Sequence) and histories and np.ndim(histories[0]) == 0:
        items = [("run 1", one(histories))]
    elif isinstance(histories, Sequence):
        items = [(f"run {k + 1}", one(h)) for k, h in enumerate(histories)]
    else:
        raise TypeError(
            f"histories must be an array, a sequence or a mapping of cost histories, got {type(histories).__name__}"
        )
    if not items:
        raise ValueError("histories must hold at least one cost history, got none")
    return items


def _switches(stages: Any, labels: Sequence[str]) -> dict[str, list[tuple[float, str]]]:
    """``{run label: [(x, text), ...]}`` from the ``stages`` of :func:`plot_convergence`."""

    def one(spec: Any, who: str) -> list[tuple[float, str]]:
        if isinstance(spec, (int, float, np.integer, np.floating)) and not isinstance(spec, bool):
            spec = [spec]
        elif isinstance(spec, Sequence) and len(spec) == 2 and isinstance(spec[1], str):
            spec = [spec]
        if not isinstance(spec, Sequence) or isinstance(spec, str):
            raise TypeError(f"stages[{who!r}] must be a number, an (x, text) pair or a sequence of them, got {spec!r}")
        out = []
        for item in spec:
            x, text = (item, "stage switch") if not isinstance(item, Sequence) else item
            if isinstance(x, bool) or not isinstance(x, (int, float, np.integer, np.floating)) or not math.isfinite(x):
                raise ValueError(f"stages[{who!r}]: a stage switch must be at a finite x, got {x!r}")
            out.append((float(x), str(text)))
        return out

    if stages is None:
        return {}
    if isinstance(stages, Mapping):
        unknown = set(map(str, stages)) - set(labels)
        if unknown:
            raise ValueError(f"stages names runs that have no history: {', '.join(sorted(unknown))}")
        return {str(k): one(v, str(k)) for k, v in stages.items()}
    # One specification for every run (e.g. the same stage budgets for all of them).
    return {lab: one(stages, lab) for lab in labels}


def plot_convergence(
    histories: Any,
    *,
    case: str | None = None,
    controller: str | None = None,
    ylabel: str | None = None,
    median: bool = False,
    sampling: str | None = DEFAULT_SAMPLING,
    title: str | None = None,
    figsize: tuple[float, float] = (5.6, 4.0),
    path: str | os.PathLike | None = None,
    dpi: float | None = None,
    cost: str | None = None,
    xaxis: str = "generation",
    stages: Any = None,
) -> Any:
    """Best cost so far on a log scale, one line per run (the paper's Fig. 10, 15).

    Parameters
    ----------
    histories : array, sequence, mapping or OptimizeResult
        One history (best cost so far after each generation, e.g. ``OptimizeResult.history``), a sequence
        or ``(runs, generations)`` array of them, or a mapping ``{label: history or OptimizeResult}``, e.g.
        one per controller. Entry ``k`` is drawn at ``x = k + 1``.
    case, controller : str, optional
        Named in the title.
    ylabel : str, optional
        Replaces the y label (default: ``cost``, else "tuning cost (as configured)": the tuning cost is
        whatever the run's configuration weighted, not the paper's MSE of path).
    median : bool, optional
        With three or more runs of equal length (seeds of one tuning run, not different controllers), also
        draw their median in black. Default False.
    cost : str, optional
        What the cost is, e.g. "MSE of path (Table 2)"; the y label.
    xaxis : {"generation", "evaluations"}, optional
        What one history entry is: the x label. Default "generation".
    stages : number, (x, text), sequence of them, or mapping, optional
        Where the optimizer changed, in units of ``xaxis``: the number of entries of the earlier stages
        (350 when PSO followed 350 firefly generations), optionally with a text such as "firefly → PSO"
        (default "stage switch"). A mapping ``{label: ...}`` gives them per run. Each switch is a dotted
        vertical line with its text; black when all runs switch there, else in the run's colour.
    sampling, title, figsize, path, dpi
        As for :func:`plot_path`.

    Returns
    -------
    matplotlib.figure.Figure

    Notes
    -----
    Non-positive and non-finite costs cannot be shown on a log axis; they are left out of the lines.
    """
    if xaxis not in ("generation", "evaluations"):
        raise ValueError(f"xaxis must be 'generation' or 'evaluations', got {xaxis!r}")
    items = _histories(histories)
    labels = [lab for lab, _ in items]
    switches = _switches(stages, labels)
    many = len(items) > 4
    with style():
        fig = _figure(figsize)
        ax = fig.add_subplot()
        for k, (label, h) in enumerate(items):
            g = np.arange(1, h.size + 1)
            shown = np.where(np.isfinite(h) & (h > 0), h, np.nan)
            kw = {"color": _color(k), "linewidth": 0.9 if many else 1.3, "alpha": 0.75 if many else 1.0}
            ax.plot(g, shown, label=None if many else _display(label), drawstyle="steps-post", **kw)
        lengths = {h.size for _, h in items}
        if median and len(items) >= 3 and len(lengths) == 1:
            stack = np.vstack([h for _, h in items])
            with np.errstate(invalid="ignore"):
                med = np.median(stack, axis=0)
            med = np.where(np.isfinite(med) & (med > 0), med, np.nan)
            ax.plot(
                np.arange(1, med.size + 1),
                med,
                color="black",
                linewidth=1.8,
                drawstyle="steps-post",
                label=f"median of {len(items)} runs",
            )
        if many:
            ax.plot([], [], color="0.5", linewidth=0.9, label=f"{len(items)} runs")
        _draw_switches(ax, switches, labels, xaxis)
        ax.set_yscale("log")
        ax.set_xlabel(xaxis)
        ax.set_ylabel(ylabel if ylabel is not None else cost if cost else "tuning cost (as configured)")
        ax.set_xlim(1, max(lengths))
        _figure_legend(fig, [ax])
        who = [controller] if controller else []
        ax.set_title(_title("convergence of the tuning cost (best so far)", case, who, sampling, title, figsize[0]))
        return _finish(fig, path, dpi)


def _draw_switches(
    ax: Any, switches: Mapping[str, list[tuple[float, str]]], labels: Sequence[str], xaxis: str
) -> None:
    """Dotted vertical lines where the optimizer stage changed, with their text at the top of the axes."""
    import matplotlib.transforms

    at: dict[tuple[float, str], list[str]] = {}
    for lab, items in switches.items():
        for x, text in items:
            at.setdefault((x, text), []).append(lab)
    top = matplotlib.transforms.blended_transform_factory(ax.transData, ax.transAxes)
    for (x, text), who in at.items():
        shared = len(who) == len(labels)
        color = "black" if shared else _color(labels.index(who[0]))
        name = text if shared else f"{text} ({', '.join(_display(w) for w in who)})"
        after = f"after {xaxis} {x:g}" if xaxis == "generation" else f"after {x:g} {xaxis}"
        ax.axvline(x, color=color, linestyle=":", linewidth=1.2, zorder=5, label=f"{name}, {after}")
        ax.text(x, 0.98, f" {text}", transform=top, rotation=90, va="top", ha="right", fontsize=7.5, color=color)


# -- the FLC surface ---------------------------------------------------------------------------------------
def surface_grid(
    fis: Any,
    *,
    inputs: tuple[int, int] = (0, 1),
    output: int = 0,
    resolution: int = 41,
    fixed: Sequence[float] | None = None,
    samples: int = 101,
    sampling: str = "linspace",
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The control surface of a FIS on a grid over two of its inputs.

    Parameters
    ----------
    fis : fpid_core.FIS
    inputs : (int, int), optional
        Indices of the inputs on the two axes. Default (0, 1).
    output : int, optional
        Index of the output shown.
    resolution : int, optional
        Grid points per axis (>= 2), evenly spaced over each input's range, endpoints included.
    fixed : sequence of float, optional
        Values of all inputs (one per input; those on the axes are ignored). Default the middle of each
        input's range.
    samples, sampling : optional
        Centroid sampling, as :meth:`FIS.evaluate`.

    Returns
    -------
    X, Y, Z : ndarray, shape (resolution, resolution)
        ``X[i, j]`` is input ``inputs[0]``, ``Y[i, j]`` input ``inputs[1]`` (``np.meshgrid`` order) and ``Z``
        the output there.
    """
    n_in = getattr(fis, "n_inputs", None)
    if n_in is None or not hasattr(fis, "evaluate"):
        raise TypeError(f"fis must be a fpid_core.FIS, got {type(fis).__name__}")
    if n_in < 2:
        raise ValueError(f"a control surface needs a FIS with at least 2 inputs, got {n_in}")
    try:
        a, b = (int(i) for i in inputs)
    except (TypeError, ValueError):
        raise TypeError(f"inputs must be two input indices, got {inputs!r}") from None
    if not (0 <= a < n_in and 0 <= b < n_in and a != b):
        raise ValueError(f"inputs must be two different indices in [0, {n_in}), got {inputs!r}")
    if not (isinstance(output, (int, np.integer)) and 0 <= output < fis.n_outputs):
        raise ValueError(f"output must be an index in [0, {fis.n_outputs}), got {output!r}")
    if isinstance(resolution, bool) or not isinstance(resolution, (int, np.integer)) or resolution < 2:
        raise ValueError(f"resolution must be an integer >= 2, got {resolution!r}")
    ranges = [v.range for v in fis.inputs]
    base = np.array([0.5 * (lo + hi) for lo, hi in ranges]) if fixed is None else np.asarray(fixed, dtype=float)
    if base.shape != (n_in,):
        raise ValueError(f"fixed must hold one value per input ({n_in}), got shape {base.shape}")
    ga = np.linspace(*ranges[a], resolution)
    gb = np.linspace(*ranges[b], resolution)
    X, Y = np.meshgrid(ga, gb)
    pts = np.tile(base, (X.size, 1))
    pts[:, a] = X.ravel()
    pts[:, b] = Y.ravel()
    z = np.asarray(fis.evaluate(pts, samples=samples, sampling=sampling), dtype=float)
    if z.ndim == 2:
        z = z[:, output]
    return X, Y, z.reshape(X.shape)


def plot_surface(
    fis: Any,
    *,
    kind: str = "both",
    inputs: tuple[int, int] = (0, 1),
    output: int = 0,
    resolution: int = 41,
    fixed: Sequence[float] | None = None,
    samples: int = 101,
    sampling: str = "linspace",
    title: str | None = None,
    figsize: tuple[float, float] | None = None,
    path: str | os.PathLike | None = None,
    dpi: float | None = None,
) -> Any:
    """The control surface of any FIS: a 3-D surface, a filled contour map, or both side by side.

    Parameters
    ----------
    kind : {"surface", "contour", "both"}, optional
        Default "both".
    fis, inputs, output, resolution, fixed, samples, sampling
        See :func:`surface_grid`.
    title, figsize, path, dpi
        As for :func:`plot_path`; the default title names the system and the sampling.

    Returns
    -------
    matplotlib.figure.Figure
    """
    if kind not in ("surface", "contour", "both"):
        raise ValueError(f"kind must be 'surface', 'contour' or 'both', got {kind!r}")
    X, Y, Z = surface_grid(
        fis, inputs=inputs, output=output, resolution=resolution, fixed=fixed, samples=samples, sampling=sampling
    )
    a, b = inputs
    xa, xb, out = fis.inputs[a], fis.inputs[b], fis.outputs[output]
    if figsize is None:
        figsize = (9.6, 4.2) if kind == "both" else (5.2, 4.4)
    if title is None:
        title = f"{_FIS_TITLES.get(fis.name, fis.name)}: output {out.name} vs {xa.name}, {xb.name}"
        if fis.type == "mamdani":
            title += f"\n{fis.defuzz} on {sampling} {samples}"
        others = [v.name for k, v in enumerate(fis.inputs) if k not in (a, b)]
        if others:
            title += "; " + ", ".join(others) + " held fixed"
    names = _FIS_AXES.get(fis.name, {})

    def axis_name(variable: str) -> str:
        return names.get(variable, variable)

    with style():
        fig = _figure(figsize)
        panels = ["surface", "contour"] if kind == "both" else [kind]
        # Mamdani outputs stay inside their range, a natural common scale; Sugeno outputs need not.
        zlo, zhi = out.range if fis.type == "mamdani" else (float(np.min(Z)), float(np.max(Z)))
        if not zhi > zlo:
            zlo, zhi = zlo - 0.5, zhi + 0.5
        levels = np.linspace(zlo, zhi, 21)
        for k, p in enumerate(panels, start=1):
            if p == "surface":
                ax = fig.add_subplot(1, len(panels), k, projection="3d")
                surf = ax.plot_surface(
                    X,
                    Y,
                    Z,
                    cmap=STYLE["image.cmap"],
                    vmin=zlo,
                    vmax=zhi,
                    rstride=1,
                    cstride=1,
                    # Grid lines help read a coarse surface; on a fine one they merge into dark streaks.
                    linewidth=0.2 if resolution <= 45 else 0.0,
                    edgecolor=(0, 0, 0, 0.15) if resolution <= 45 else "none",
                    antialiased=resolution <= 45,
                )
                ax.set_zlim(zlo, zhi)
                # Short names on the 3-D axes: long labels there are drawn across the tick labels.
                ax.set_zlabel(out.name, labelpad=2)
                ax.view_init(elev=28, azim=-45)
                for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
                    axis.set_major_locator(_ticker().MaxNLocator(5))
                ax.set_box_aspect(None, zoom=0.9)
            else:
                ax = fig.add_subplot(1, len(panels), k)
                surf = ax.contourf(X, Y, Z, levels=levels, cmap=STYLE["image.cmap"])
                ax.contour(X, Y, Z, levels=levels[::2], colors="k", linewidths=0.4, alpha=0.5)
                ax.set_box_aspect(1)  # square whatever the units of the two inputs
                ax.grid(False)
                fig.colorbar(surf, ax=ax, shrink=0.85, label=axis_name(out.name))
            flat = p == "contour"
            ax.set_xlabel(axis_name(xa.name) if flat else xa.name)
            ax.set_ylabel(axis_name(xb.name) if flat else xb.name)
        fig.suptitle(title)
        return _finish(fig, path, dpi)


# -- animation ------------------------------------------------------------------------------------------
def _robot_patches(ax: Any, color: str, scale: float) -> dict[str, Any]:
    from matplotlib.patches import Polygon

    wheels = [Polygon(np.zeros((4, 2)), closed=True, facecolor="0.25", edgecolor="none", zorder=6) for _ in range(2)]
    body = Polygon(np.zeros((4, 2)), closed=True, facecolor=color, edgecolor="black", alpha=0.55, lw=0.7, zorder=7)
    nose = Polygon(np.zeros((3, 2)), closed=True, facecolor="white", edgecolor="black", lw=0.6, zorder=8)
    for p in (body, *wheels, nose):
        ax.add_patch(p)
    return {"body": body, "wheels": wheels, "nose": nose, "scale": scale}


def _place(parts: dict[str, Any], x: float, y: float, th: float, dims: Mapping[str, float], half_track: float) -> None:
    s = parts["scale"]
    c, si = math.cos(th), math.sin(th)
    rot = np.array([[c, -si], [si, c]])

    def put(local: np.ndarray) -> np.ndarray:
        return (s * local) @ rot.T + np.array([x, y])

    hl, hw = 0.5 * dims["length"], 0.5 * dims["width"]
    parts["body"].set_xy(put(np.array([[-hl, -hw], [hl, -hw], [hl, hw], [-hl, hw]])))
    tl, tw = 0.5 * dims["tire_length"], 0.5 * dims["tire_width"]
    for side, wheel in zip((1.0, -1.0), parts["wheels"]):  # left wheel at +L in the robot frame
        yc = side * half_track
        wheel.set_xy(put(np.array([[-tl, yc - tw], [tl, yc - tw], [tl, yc + tw], [-tl, yc + tw]])))
    parts["nose"].set_xy(put(np.array([[hl, 0.0], [0.2 * hl, 0.6 * hw], [0.2 * hl, -0.6 * hw]])))


def animate(
    runs: Any,
    path: str | os.PathLike,
    *,
    frames: int = 60,
    fps: float = 15.0,
    robot_scale: float | None = None,
    case: str | None = None,
    sampling: str | None = DEFAULT_SAMPLING,
    title: str | None = None,
    figsize: tuple[float, float] = (4.8, 4.6),
    dpi: float = 80,
) -> Any:
    """A GIF of the robot(s) following the path: the reference, each robot's trail and its body.

    The robot is drawn with the paper's dimensions (body 0.4 m x 0.2 m, tyres 0.2 m x 0.1 m on the axle
    at ``+-half_track``) times ``robot_scale``, with a triangle pointing along its heading.

    Parameters
    ----------
    runs : SimulationResult, mapping or sequence
        See the module notes; every run gets its own robot and colour.
    path : str or path-like
        The ``.gif`` file written (matplotlib's PillowWriter).
    frames : int, optional
        Frames in the file (>= 1), at samples evenly spread from the first to the last (one frame only:
        the last sample); at most one frame per sample.
    fps : float, optional
        Frames per second of the GIF.
    robot_scale : float, optional
        Size of the drawn robot relative to the paper's dimensions. Default: 1, or smaller on a path
        less than 4 m across, so that the body is at most 10 % of the path's extent (0.5 on the infinity
        path).
    case, sampling, title, figsize
        As for :func:`plot_path`.
    dpi : float, optional
        Resolution of the frames. Default 80.

    Returns
    -------
    matplotlib.figure.Figure
        The figure of the last frame.
    """
    from ..paper.published import ROBOT

    if isinstance(frames, bool) or not isinstance(frames, (int, np.integer)) or frames < 1:
        raise ValueError(f"frames must be an integer >= 1, got {frames!r}")
    if not (isinstance(fps, (int, float)) and fps > 0):
        raise ValueError(f"fps must be a number > 0, got {fps!r}")
    if robot_scale is not None and not (isinstance(robot_scale, (int, float)) and robot_scale > 0):
        raise ValueError(f"robot_scale must be a number > 0 or None, got {robot_scale!r}")
    items = _runs(runs)
    _mpl()
    from matplotlib.animation import PillowWriter

    n = max(np.asarray(r.pose).shape[0] for _, r in items)
    # Distinct samples only: GIF writers merge identical consecutive frames anyway.
    idx = (
        np.unique(np.round(np.linspace(0, n - 1, min(int(frames), n))).astype(int)) if frames > 1 else np.array([n - 1])
    )
    with style():
        fig = _figure(figsize)
        ax = fig.add_subplot()
        r0 = _longest(items)
        rp = np.asarray(r0.reference_pose)
        ax.plot(rp[:, 0], rp[:, 1], **REFERENCE_STYLE)
        allx = np.concatenate([rp[:, 0]] + [np.asarray(r.pose)[:, 0] for _, r in items])
        ally = np.concatenate([rp[:, 1]] + [np.asarray(r.pose)[:, 1] for _, r in items])
        if robot_scale is None:
            robot_scale = min(1.0, 0.1 * max(np.ptp(rp[:, 0]), np.ptp(rp[:, 1]), 1e-9) / ROBOT["length"])
        pad = 0.3 * robot_scale * ROBOT["length"] + 0.05 * max(np.ptp(allx), np.ptp(ally))
        ax.set_xlim(allx.min() - pad, allx.max() + pad)
        ax.set_ylim(ally.min() - pad, ally.max() + pad)
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        trails, robots = [], []
        for k, (label, r) in enumerate(items):
            (line,) = ax.plot([], [], color=_color(k), label=_run_label(label, r))
            trails.append(line)
            half_track = float(getattr(getattr(r, "robot", None), "half_track", 0.5 * ROBOT["width"]))
            robots.append((_robot_patches(ax, _color(k), float(robot_scale)), half_track))
        clock = ax.text(
            0.02,
            0.98,
            "",
            transform=ax.transAxes,
            va="top",
            ha="left",
            fontsize=8,
            bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.8, "pad": 1.5},
        )
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2, frameon=False)
        ax.set_title(_title("robot following the path", case, [k for k, _ in items], sampling, title, figsize[0]))
        writer = PillowWriter(fps=fps)
        with writer.saving(fig, os.fspath(path), dpi):
            for i in idx:
                for (label, r), line, (parts, half_track) in zip(items, trails, robots):
                    pose = np.asarray(r.pose)
                    j = min(int(i), pose.shape[0] - 1)
                    line.set_data(pose[: j + 1, 0], pose[: j + 1, 1])
                    _place(parts, *pose[j], ROBOT, half_track)
                t = np.asarray(r0.t)
                clock.set_text(f"t = {t[min(int(i), t.size - 1)]:.1f} s")
                writer.grab_frame()
        return fig


# -- the whole set ----------------------------------------------------------------------------------------
def distinct_histories(by_case: Mapping[str, Any]) -> dict[str, Any]:
    """The cost histories of each case, None where they repeat those of an earlier case.

    A robustness case simulates the gains tuned for its path, so it carries the very histories of the
    nominal case; passing these on to :func:`figure_set` writes one convergence figure per tuning run
    instead of identical copies.

    Parameters
    ----------
    by_case : mapping
        ``{case: histories or None}``, in the order the figures are written; histories as for
        :func:`plot_convergence`.

    Returns
    -------
    dict
        ``{case: histories or None}`` with the same keys.
    """
    seen: list[list[tuple[str, np.ndarray]]] = []
    out: dict[str, Any] = {}
    for case, h in by_case.items():
        if h is None:
            out[case] = None
            continue
        items = _histories(h)
        repeat = any(
            [a for a, _ in items] == [b for b, _ in other]
            and all(x.shape == y.shape and np.array_equal(x, y, equal_nan=True) for (_, x), (_, y) in zip(items, other))
            for other in seen
        )
        out[case] = None if repeat else h
        if not repeat:
            seen.append(items)
    return out


def _relabel(obj: Any, labels: Mapping[str, str] | None) -> Any:
    """``obj`` with the keys of a ``{label: ...}`` mapping replaced by ``labels[label]`` where given."""
    if not labels or not isinstance(obj, Mapping) or "history" in obj:
        return obj
    return {labels.get(str(k), k): v for k, v in obj.items()}


def figure_set(
    runs: Any,
    folder: str | os.PathLike,
    *,
    case: str,
    histories: Any = None,
    sampling: str | None = DEFAULT_SAMPLING,
    window: str | None = "paper",
    dpi: float | None = None,
    fmt: str = "png",
    gif_frames: int | None = None,
    stages: Any = None,
    limits: Any = None,
    labels: Mapping[str, str] | None = None,
    reference: Any = None,
    cost: str | None = None,
    xaxis: str = "generation",
) -> dict[str, str]:
    """Write the paper's figure set for one case: path, responses, wheel speeds, errors (and convergence).

    Parameters
    ----------
    runs : SimulationResult, mapping or sequence
        The controllers to overlay.
    folder : str or path-like
        Created if missing. Files are named ``<case>_<figure>.<fmt>``.
    case : str
        The case, for titles and file names.
    histories : optional
        Cost histories for :func:`plot_convergence`; no convergence figure when None. The histories belong
        to a tuning run, not to a case: pass them with one case only (e.g. the nominal case) and None with
        the cases that reuse its gains, such as the robustness cases. :func:`distinct_histories` does that
        for a mapping ``{case: histories}``.
    sampling, window, dpi
        As for the figure functions.
    fmt : str, optional
        File extension, default "png".
    gif_frames : int, optional
        Also write ``<case>_robot.gif`` (:func:`animate`) with this many frames. Default None: no GIF.
    stages : optional
        Where the optimizer stage changed, per controller; see :func:`plot_convergence`.
    limits : optional
        Wheel speed [m/s] and acceleration [m/s^2] limits; see :func:`plot_wheels`.
    labels : mapping, optional
        ``{key: name shown}`` for the keys of ``runs``, ``histories`` and ``stages``, replacing the
        built-in display names (:data:`CONTROLLER_NAMES`).
    reference : Reference, optional
        Drawn on the path figure instead of the runs' reference, with its waypoints if it has them.
    cost, xaxis : optional
        What the tuning cost is and what one history entry is; see :func:`plot_convergence`.

    Returns
    -------
    dict
        ``{"path", "states", "wheels", "errors"[, "convergence"][, "robot"]}`` -> file written.
    """
    folder = os.fspath(folder)
    os.makedirs(folder, exist_ok=True)
    out: dict[str, str] = {}
    runs, histories, stages = (_relabel(x, labels) for x in (runs, histories, stages))

    def name(what: str) -> str:
        out[what] = os.path.join(folder, f"{case}_{what}.{fmt}")
        return out[what]

    plot_path(runs, case=case, sampling=sampling, reference=reference, path=name("path"), dpi=dpi)
    plot_states(runs, case=case, sampling=sampling, path=name("states"), dpi=dpi)
    plot_wheels(runs, case=case, sampling=sampling, limits=limits, path=name("wheels"), dpi=dpi)
    plot_errors(runs, case=case, sampling=sampling, window=window, path=name("errors"), dpi=dpi)
    if histories is not None:
        plot_convergence(histories, case=case, sampling=sampling, stages=stages, cost=cost, xaxis=xaxis,
                         path=name("convergence"), dpi=dpi)  # fmt: skip
    if gif_frames is not None:
        out["robot"] = os.path.join(folder, f"{case}_robot.gif")
        animate(runs, out["robot"], frames=gif_frames, case=case, sampling=sampling)
    return out


__all__ = [
    "CASE_NAMES",
    "COLORS",
    "CONTROLLER_NAMES",
    "DEFAULT_SAMPLING",
    "STYLE",
    "animate",
    "distinct_histories",
    "figure_set",
    "plot_convergence",
    "plot_errors",
    "plot_path",
    "plot_states",
    "plot_surface",
    "plot_wheels",
    "style",
    "surface_grid",
]
