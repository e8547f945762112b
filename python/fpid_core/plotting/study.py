"""A study's Monte Carlo distributions: ``mse_path`` of every tuned controller under the perturbations."""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from typing import Any

from ..study.report import GROUP, METRIC
from .theme import finish, new_figure, style


def study_figure(rows: Sequence[dict[str, Any]], title: str = "", path: str | os.PathLike | None = None,
                 dpi: float | None = None) -> Any:
    """Box plots of the Monte Carlo ``mse_path`` (log scale) per path, controller and optimizer, with the
    unperturbed values as dots; runs that failed or diverged are counted in the labels, not drawn."""
    groups: dict[tuple, dict[str, list[float]]] = {}
    for r in rows:
        g = groups.setdefault(tuple(r[k] for k in GROUP), {"mc": [], "nominal": [], "lost": []})
        ok = r["error"] is None and not r["diverged"] and math.isfinite(r[METRIC]) and r[METRIC] > 0
        if not ok:
            g["lost"].append(1.0)
        else:
            g["nominal" if r["kind"] == "nominal" else "mc"].append(r[METRIC])
    keys = sorted(groups)
    with style():
        fig = new_figure((max(4.0, 1.1 * len(keys) + 2.0), 4.0))
        ax = fig.add_subplot()
        data = [groups[k]["mc"] or [math.nan] for k in keys]
        ax.boxplot(data, showfliers=True)
        for i, k in enumerate(keys, start=1):
            ax.plot([i] * len(groups[k]["nominal"]), groups[k]["nominal"], "o", color="black", markersize=3)
        ax.set_xticks(range(1, len(keys) + 1),
                      [f"{p}\n{c}\n{o}" + (f"\n({len(groups[(p, c, o)]['lost'])} lost)" if groups[(p, c, o)]["lost"] else "")
                       for p, c, o in keys], fontsize=7)
        ax.set_yscale("log")
        ax.set_ylabel("mse_path (after first update)")
        ax.set_title(title or "study")
    return finish(fig, path, dpi)
