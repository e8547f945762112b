"""The optimizer's convergence: best cost so far per run, with the stage switches."""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from ..report.labels import controller_name
from .runs import figure_title
from .theme import DEFAULT_SAMPLING, figure_legend, finish, new_figure, run_color, style

def as_histories(histories: Any) -> list[tuple[str, np.ndarray]]:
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
    robot_name: str | None = None,
) -> Any:
    """Best cost so far, on a log scale where it stays positive, one line per run (the paper's Fig. 10, 15).

    Parameters
    ----------
    histories : array, sequence, mapping or OptimizeResult
        One history (best cost so far after each generation, e.g. ``OptimizeResult.history``), a sequence
        or ``(runs, generations)`` array of them, or a mapping ``{label: history or OptimizeResult}``, e.g.
        one per controller. Entry ``k`` is drawn at ``x = k + 1``.
    case, controller, robot_name : str, optional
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
    The axis is logarithmic while every finite cost is positive. A cost that reaches zero or below (a cost
    of log ratios does, once a run beats the reference values) is drawn on a linear axis instead, so its
    curve does not vanish; non-finite costs are left out of the lines.
    """
    if xaxis not in ("generation", "evaluations"):
        raise ValueError(f"xaxis must be 'generation' or 'evaluations', got {xaxis!r}")
    items = as_histories(histories)
    labels = [lab for lab, _ in items]
    switches = _switches(stages, labels)
    many = len(items) > 4
    with style():
        fig = new_figure(figsize)
        ax = fig.add_subplot()
        finite = [h[np.isfinite(h)] for _, h in items]
        log = all(np.all(f > 0) for f in finite)
        for k, (label, h) in enumerate(items):
            g = np.arange(1, h.size + 1)
            shown = np.where(np.isfinite(h) & ((h > 0) | (not log)), h, np.nan)
            kw = {"color": run_color(k), "linewidth": 0.9 if many else 1.3, "alpha": 0.75 if many else 1.0}
            ax.plot(g, shown, label=None if many else controller_name(label), drawstyle="steps-post", **kw)
        lengths = {h.size for _, h in items}
        if median and len(items) >= 3 and len(lengths) == 1:
            stack = np.vstack([h for _, h in items])
            with np.errstate(invalid="ignore"):
                med = np.median(stack, axis=0)
            med = np.where(np.isfinite(med) & ((med > 0) | (not log)), med, np.nan)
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
        ax.set_yscale("log" if log else "linear")
        ax.set_xlabel(xaxis)
        ax.set_ylabel(ylabel if ylabel is not None else cost if cost else "tuning cost (as configured)")
        ax.set_xlim(1, max(lengths))
        figure_legend(fig, [ax])
        who = [controller] if controller else []
        what = "convergence of the tuning cost (best so far)"
        ax.set_title(figure_title(what, case, who, sampling, title, figsize[0], robot_name))
        return finish(fig, path, dpi)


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
        color = "black" if shared else run_color(labels.index(who[0]))
        name = text if shared else f"{text} ({', '.join(controller_name(w) for w in who)})"
        after = f"after {xaxis} {x:g}" if xaxis == "generation" else f"after {x:g} {xaxis}"
        ax.axvline(x, color=color, linestyle=":", linewidth=1.2, zorder=5, label=f"{name}, {after}")
        ax.text(x, 0.98, f" {text}", transform=top, rotation=90, va="top", ha="right", fontsize=7.5, color=color)


__all__ = ["as_histories", "plot_convergence"]
