"""A study's results summarised: per path, controller and optimizer, the nominal cells over the seeds and the
Monte Carlo distribution (success rate, median and 90th percentile of ``mse_path``)."""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from .store import _pyarrow

GROUP = ("path", "controller", "optimizer")
METRIC = "mse_path_after_first_update"


def read_rows(folder: str | os.PathLike) -> list[dict[str, Any]]:
    """Every row of a study's results folder (``pandas.read_parquet(folder / "rows")`` reads the same)."""
    rows = Path(folder) / "rows"
    if not rows.is_dir():
        raise ValueError(f"{folder}: not a study results folder (no rows/ in it)")
    pa = _pyarrow()
    files = sorted(rows.glob("*.parquet"))
    if not files:
        return []
    return [r for f in files for r in pa.parquet.read_table(f).to_pylist()]


def _q(values: list[float], q: float) -> float:
    return float(np.quantile(values, q)) if values else math.nan


def summarize(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """One record per (path, controller, optimizer): seeds, failed tunings, the nominal ``mse_path`` over the
    seeds (median, min, max), and over the Monte Carlo rows the success rate (no error, not diverged) with
    the median and 90th percentile of ``mse_path`` among the successful ones."""
    groups: dict[tuple, dict[str, list]] = {}
    for r in rows:
        g = groups.setdefault(tuple(r[k] for k in GROUP), {"nominal": [], "mc": []})
        g["nominal" if r["kind"] == "nominal" else "mc"].append(r)
    out = []
    for key in sorted(groups):
        g = groups[key]
        ok_nom = [r[METRIC] for r in g["nominal"] if r["error"] is None and not r["diverged"]]
        ok_mc = [r[METRIC] for r in g["mc"] if r["error"] is None and not r["diverged"]]
        out.append({
            **dict(zip(GROUP, key)),
            "seeds": len(g["nominal"]),
            "failed_tunings": sum(r["error"] is not None for r in g["nominal"]),
            "nominal_median": _q(ok_nom, 0.5), "nominal_min": min(ok_nom, default=math.nan),
            "nominal_max": max(ok_nom, default=math.nan),
            "mc_runs": len(g["mc"]),
            "mc_success": (len(ok_mc) / len(g["mc"])) if g["mc"] else math.nan,
            "mc_median": _q(ok_mc, 0.5), "mc_p90": _q(ok_mc, 0.9),
        })
    return out


def markdown(summary: list[dict[str, Any]], name: str) -> str:
    """The summary as a markdown table (``mse_path`` over k = 1..N, [m^2] + [rad^2])."""
    def f(v: float) -> str:
        return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.3g}"

    lines = [f"# Study {name}", "",
             "`mse_path` (window after_first_update) of each tuned controller: unperturbed over the seeds, and "
             "over the Monte Carlo perturbations (success: no error and no divergence; percentiles among the "
             "successful runs).", "",
             "| path | controller | optimizer | seeds | failed tunings | nominal median [min, max] | MC runs | "
             "MC success | MC median | MC p90 |", "|---|---|---|---|---|---|---|---|---|---|"]
    for s in summary:
        success = "-" if math.isnan(s["mc_success"]) else f"{100 * s['mc_success']:.0f} %"
        lines.append(f"| {s['path']} | {s['controller']} | {s['optimizer']} | {s['seeds']} | {s['failed_tunings']} | "
                     f"{f(s['nominal_median'])} [{f(s['nominal_min'])}, {f(s['nominal_max'])}] | {s['mc_runs']} | "
                     f"{success} | {f(s['mc_median'])} | {f(s['mc_p90'])} |")
    return "\n".join(lines) + "\n"
