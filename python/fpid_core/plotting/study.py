"""A study's distributions: every MSE cell of every tuned controller under the Monte Carlo perturbations, the
seed spread of the unperturbed runs, and the success rate."""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from typing import Any

from ..study.report import WINDOW, group_of, succeeded
from ..study.tasks import CELLS
from .theme import COLORS, finish, new_figure, style


def _ok(r: dict[str, Any], column: str) -> bool:
    # Drawn: a run that tracked (or one of an older fpid that did not record lost), with a value a log axis shows.
    return succeeded(r) is not False and math.isfinite(r[column]) and r[column] > 0


def study_figure(rows: Sequence[dict[str, Any]], title: str = "", path: str | os.PathLike | None = None,
                 dpi: float | None = None) -> Any:
    """One panel per MSE cell (window after_first_update, log scale): box plots of the Monte Carlo runs per
    path, controller, optimizer and plant, the unperturbed run of each seed as a dot (the seed spread); a last panel
    gives the Monte Carlo success rate (no error, no divergence, the path not lost), and the groups are named
    beside it. Failed, diverged and lost runs are counted there, not drawn."""
    groups: dict[tuple, list[dict[str, Any]]] = {}
    for r in rows:
        groups.setdefault(group_of(r), []).append(r)
    keys = sorted(groups)
    # Groups are numbered on the axes and named in the last panel: their labels are too long for ticks.
    ticks = [str(i) for i in range(1, len(keys) + 1)]
    width = max(8.0, 0.5 * len(keys) * 3 + 2.0)
    with style():
        fig = new_figure((width, 6.4))
        axes = fig.subplots(2, 3, squeeze=False).ravel()
        for ax, cell in zip(axes, CELLS):
            column = f"{cell}_{WINDOW}"
            mc = [[r[column] for r in groups[k] if r["kind"] == "monte_carlo" and _ok(r, column)] or [math.nan]
                  for k in keys]
            ax.boxplot(mc, showfliers=True, flierprops={"marker": "+", "markersize": 4})
            for i, k in enumerate(keys, start=1):
                nominal = [r[column] for r in groups[k] if r["kind"] == "nominal" and _ok(r, column)]
                ax.plot([i] * len(nominal), nominal, "o", color="black", markersize=3)
            ax.set_xticks(range(1, len(keys) + 1), ticks)
            ax.set_yscale("log")
            ax.set_title(cell)
        ax = axes[len(CELLS)]
        rates = []
        for k in keys:
            drawn = [r for r in groups[k] if r["kind"] == "monte_carlo"]
            rates.append(100.0 * sum(succeeded(r) is True for r in drawn) / len(drawn) if drawn else 0.0)
        ax.bar(range(1, len(keys) + 1), rates, color=COLORS[1])
        ax.set_xticks(range(1, len(keys) + 1), ticks)
        ax.set_ylim(0, 105)
        ax.set_ylabel("%")
        ax.set_title("Monte Carlo success")
        key = axes[len(CELLS) + 1]
        key.set_axis_off()
        key.text(0.0, 1.0, "\n".join(f"{i}: {' / '.join(k)}" for i, k in enumerate(keys, start=1)),
                 va="top", ha="left", fontsize=7, transform=key.transAxes, wrap=True)
        fig.suptitle(title or "study")
    return finish(fig, path, dpi)
