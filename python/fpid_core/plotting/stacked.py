"""Rows of time plots sharing one legend (responses, wheel speeds, errors), with an optional detail column."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .runs import figure_title, longest, run_label, time_span
from .theme import REFERENCE_STYLE, STYLE, figure_legend, finish, new_figure, run_color, run_zorder, style

@dataclass(frozen=True)
class Row:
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


def detail_column(value: Any, items: list[tuple[str, Any]]) -> tuple[str, float] | None:
    """The right-hand column of the error figure: ``("log", 0)``, ``("zoom", t0)`` or None (see :func:`plot_errors`)."""
    if value is None:
        return None
    if value == "log":
        return ("log", 0.0)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"detail must be 'log', a time in [s] or None, got {value!r}")
    t_start, t_end = time_span(items)
    if not t_start < value < t_end:
        raise ValueError(f"detail must lie inside the runs' time span ({t_start:g} s, {t_end:g} s), got {value!r}")
    return ("zoom", float(value))


def stacked(
    items: list[tuple[str, Any]],
    rows: list[Row],
    what: str,
    case: str | None,
    sampling: str | None,
    title: str | None,
    figsize: tuple[float, float],
    path: Any,
    dpi: Any,
    label_of: Any = None,
    detail: tuple[str, float] | None = None,
    robot_name: str | None = None,
) -> Any:
    """Rows of time plots sharing one legend below them.

    ``label_of(label, run)`` replaces a run's legend entry. ``detail`` adds a second column repeating every
    row, so that the steady state is readable next to a start transient many times larger: ``("log", 0)``
    draws ``|value|`` on a log axis, ``("zoom", t0)`` the values from ``t0`` [s] on, y scaled to that part.
    """
    t_start, t_end = time_span(items)
    mode, t0 = detail if detail is not None else (None, t_start)
    with style():
        fig = new_figure(figsize)
        ncols = 1 if detail is None else 2
        grid = fig.subplots(len(rows), ncols, sharex="col", squeeze=False)
        for i, row in enumerate(rows):
            for col in range(ncols):
                ax = grid[i, col]
                shown = []
                for k, (label, r) in enumerate(items):
                    lab = label_of(label, r) if label_of else run_label(label, r)
                    t = np.asarray(row.time(r) if row.time else r.t)
                    y = np.asarray(row.value(r), dtype=float)
                    if col and mode == "log":
                        y = np.abs(y)
                    ax.plot(t, y, color=run_color(k), label=lab, zorder=run_zorder(k, len(items)),
                            **({"linewidth": 0.9} if col else {}))
                    shown.append(y[t >= t0] if col else y)
                if row.ref is not None and not (col and mode == "log"):
                    r0 = longest(items)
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
        figure_legend(fig, list(grid.ravel()), ncol=1 if label_of else None)
        fig.suptitle(figure_title(what, case, [k for k, _ in items], sampling, title, figsize[0], robot_name))
        return finish(fig, path, dpi)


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


__all__ = ["Row", "detail_column", "stacked"]
