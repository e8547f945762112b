"""A study's results summarised: per path, controller and optimizer, the nominal ``mse_path`` over the seeds and
the Monte Carlo distribution of every cell (success rate, lost runs, 10th / 50th / 90th percentiles).

A run succeeds when it tracked: no error, no divergence, and it did not lose the path (``lost``: its position
error grew more than 0.5 m above the start's, or its commands ran away; :func:`fpid_core.simulate`). Rows of a
study written before fpid recorded ``lost`` have it null: their success and lost counts are "not recorded"."""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from .._markdown import md_table
from .store import _pyarrow
from .tasks import CELLS

GROUP = ("path", "controller", "optimizer", "plant")
#: The plant of a row written before studies had plants: the kinematic robot, the only one then.
DEFAULT_PLANT = "kinematic"
WINDOW = "after_first_update"
METRIC = f"mse_path_{WINDOW}"
QUANTILES = (0.1, 0.5, 0.9)


def read_rows(folder: str | os.PathLike) -> list[dict[str, Any]]:
    """Every row of a study's results folder (``pandas.read_parquet(folder / "rows")`` reads the same)."""
    rows = Path(folder) / "rows"
    if not rows.is_dir():
        raise ValueError(f"{folder}: not a study results folder (no rows/ in it)")
    pa = _pyarrow()
    out = []
    for f in sorted(rows.glob("*.parquet")):
        try:
            table = pa.parquet.read_table(f).to_pylist()
        except (OSError, ValueError, pa.lib.ArrowException) as e:
            raise ValueError(f"{f} is not a readable rows file ({e}); `fpid study --resume` runs its task again") from None
        # A rows file is named after its task: a copy under another name would count that task twice.
        if any(r.get("task") != f.stem for r in table):
            raise ValueError(f"{f} holds rows of another task than {f.stem}; move it out of rows/ (a copy?)")
        out.extend(table)
    return out


def group_of(r: dict[str, Any]) -> tuple:
    """The (path, controller, optimizer, plant) a row belongs to."""
    return tuple(r.get(k) or DEFAULT_PLANT if k == "plant" else r[k] for k in GROUP)


def _q(values: list[float], q: float) -> float:
    return float(np.quantile(values, q)) if values else math.nan


def succeeded(r: dict[str, Any]) -> bool | None:
    """Whether a row's run tracked: no error, not diverged, not lost; None when it may have and ``lost`` was not
    recorded (a row of an older fpid)."""
    if r["error"] is not None or r["diverged"]:
        return False
    lost = r.get("lost")
    return None if lost is None else not lost


def _ok(r: dict[str, Any]) -> bool:
    # The rows the percentiles are over: those not known to have failed (an older row's lost is unknown).
    return succeeded(r) is not False


def _share(rows: list[dict[str, Any]]) -> tuple[float | None, int | None]:
    # (success rate, lost runs); None where any row did not record lost.
    if not rows:
        return math.nan, 0
    verdicts = [v for v in (succeeded(r) for r in rows) if v is not None]
    if len(verdicts) < len(rows):
        return None, None
    return sum(verdicts) / len(rows), sum(r["error"] is None and bool(r.get("lost")) for r in rows)


def summarize(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """One record per (path, controller, optimizer, plant): seeds, failed tunings, lost nominal runs, the nominal
    ``mse_path`` over the seeds that tracked (median, min, max: the seed spread), and over the Monte Carlo rows
    the success rate (:func:`succeeded`) and the lost runs (``mc_lost``, diverged ones included) with the
    10th, 50th and 90th percentile of every cell (``mc_<cell>_p10`` ...) among the successful ones;
    ``mc_median`` / ``mc_p90`` are those of ``mse_path``. ``mc_success``, ``mc_lost`` and ``nominal_lost`` are
    None when the rows did not record ``lost``."""
    groups: dict[tuple, dict[str, list]] = {}
    for r in rows:
        g = groups.setdefault(group_of(r), {"nominal": [], "mc": []})
        g["nominal" if r["kind"] == "nominal" else "mc"].append(r)
    out = []
    for key in sorted(groups):
        g = groups[key]
        ok_nom = [r[METRIC] for r in g["nominal"] if _ok(r)]
        ok_mc = [r for r in g["mc"] if _ok(r)]
        mc_success, mc_lost = _share(g["mc"])
        record = {
            **dict(zip(GROUP, key)),
            "seeds": len(g["nominal"]),
            "failed_tunings": sum(r["error"] is not None for r in g["nominal"]),
            "nominal_lost": _share(g["nominal"])[1],
            "nominal_median": _q(ok_nom, 0.5), "nominal_min": min(ok_nom, default=math.nan),
            "nominal_max": max(ok_nom, default=math.nan),
            "mc_runs": len(g["mc"]),
            "mc_success": mc_success,
            "mc_lost": mc_lost,
        }
        for cell in CELLS:
            values = [r[f"{cell}_{WINDOW}"] for r in ok_mc]
            for q in QUANTILES:
                record[f"mc_{cell}_p{round(100 * q)}"] = _q(values, q)
        record["mc_median"], record["mc_p90"] = record["mc_mse_path_p50"], record["mc_mse_path_p90"]
        out.append(record)
    return out


def _f(v: float) -> str:
    return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.3g}"


def _count(lost: int | None, runs: int) -> str:
    return "not recorded" if lost is None else "-" if not runs else f"{lost}/{runs}"


def _rate(success: float | None) -> str:
    return "not recorded" if success is None else "-" if math.isnan(success) else f"{100 * success:.0f} %"


def markdown(summary: list[dict[str, Any]], name: str) -> str:
    """The summary as markdown: ``mse_path`` nominal and under the perturbations, then every cell's Monte Carlo
    distribution (window after_first_update; [m^2], [rad^2], and their sum for ``mse_path``)."""
    lines = [f"# Study {name}", "",
             "`mse_path` (window after_first_update) of each tuned controller: unperturbed over the seeds that "
             "tracked, and over the Monte Carlo perturbations (success: no error, no divergence and the path not "
             "lost, i.e. the position error never grew more than 0.5 m above the start's and the commands did not "
             "run away; lost runs are counted, and the percentiles are among the successful runs).", ""]
    axes = ["path", "controller", "optimizer", "plant"]
    lines += md_table([*axes, "seeds", "failed tunings", "nominal lost", "nominal median [min, max]", "MC runs",
                       "MC lost", "MC success", "MC median", "MC p90"],
                      [[*(str(s[a]) for a in axes), str(s["seeds"]), str(s["failed_tunings"]),
                        _count(s["nominal_lost"], s["seeds"]),
                        f"{_f(s['nominal_median'])} [{_f(s['nominal_min'])}, {_f(s['nominal_max'])}]", str(s["mc_runs"]),
                        _count(s["mc_lost"], s["mc_runs"]), _rate(s["mc_success"]), _f(s["mc_median"]),
                        _f(s["mc_p90"])] for s in summary], left=len(axes))
    if any(s["mc_runs"] for s in summary):
        lines += ["", "Every cell under the Monte Carlo perturbations: median [10th, 90th percentile] of the "
                  "successful runs.", ""]
        lines += md_table([*axes, *CELLS],
                          [[*(str(s[a]) for a in axes),
                            *(f"{_f(s[f'mc_{c}_p50'])} [{_f(s[f'mc_{c}_p10'])}, {_f(s[f'mc_{c}_p90'])}]" for c in CELLS)]
                           for s in summary], left=len(axes))
    return "\n".join(lines) + "\n"
