"""The results of the paper's experiments beside the paper's numbers: ``results.json``, ``results.md`` and verdicts.

The results dict
----------------
::

    {
      "schema": "fpid-results/1",
      "cases":    {case: {controller: {window: {"mse_x", "mse_y", "mse_theta", "mse_path", ...}}}},
      "paper":    {case: {"mse_x", ...}, ..., "ref3": {...}},   # default: fpid_core.paper
      "metadata": {"gains": {controller: [...]}, "seed": ..., "settings": {...}, "timings": {...},
                   "version": ...},                           # free-form, JSON-ready
    }

Cases are ``infinity``, ``star`` (Table 2) and ``infinity_robust``, ``star_robust`` (the robustness runs:
offset start and the ``0.1 sin(2t)`` wheel disturbance, gains not re-tuned); controllers ``fuzzy_pid``,
``fuzzy_pid_ff`` (with feed-forward), ``kanayama``, ``pid``; windows ``paper`` (``k = 1..N``) and ``strict``
(``k = 0..N``). Other case and controller names are kept and shown, without a paper column.

Verdicts
--------
Per case and window the *best fpid controller* is the fuzzy PID variant (every controller whose name
starts with ``fuzzy``, e.g. :data:`CONTENDERS`) with the
lowest ``mse_path``; one controller per case, so no cell is won by mixing controllers. Each published
number of the paper is then one cell: ``ratio = ours / paper`` and the cell is beaten when ``ratio < 1``
(a diverged or missing result never beats anything). The paper prints no path MSE for the robustness runs;
there the sum of its three MSEs is shown for reference, marked derived, and is not counted.

JSON
----
Strict JSON (no ``NaN``/``Infinity`` tokens): a non-finite float is written as the string ``"inf"``,
``"-inf"`` or ``"nan"``, and :func:`read_results` turns those strings back into floats. Files are written
atomically: a temporary file in the same folder, flushed and fsynced, then ``os.replace``.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from ..paper import published as _paper
from .._io import NONFINITE as _NONFINITE
from .._io import atomic_write_text, decode_nonfinite, jsonable

SCHEMA = "fpid-results/1"
METRICS = _paper.METRICS
WINDOWS = ("paper", "strict")
#: The fuzzy PID variants the verdict picks its best controller from (baselines are shown, not counted).
CONTENDERS = ("fuzzy_pid", "fuzzy_pid_ff")
_CONTENDER_PREFIX = "fuzzy"
CONTROLLER_ORDER = ("fuzzy_pid", "fuzzy_pid_ff", "kanayama", "pid")
CONTROLLER_NAMES = {
    "fuzzy_pid": "fuzzy PID",
    "fuzzy_pid_ff": "fuzzy PID + FF",
    "kanayama": "Kanayama",
    "pid": "PID",
}
CASE_NAMES = {
    "infinity": "infinity",
    "star": "star",
    "infinity_robust": "infinity, robust",
    "star_robust": "star, robust",
}
WINDOW_TEXT = {
    "paper": "k = 1..N, the samples after the first control update",
    "strict": "k = 0..N, every sample including the start",
}
METRIC_HEADS = {"mse_x": "MSE x [m²]", "mse_y": "MSE y [m²]", "mse_theta": "MSE θ [rad²]", "mse_path": "MSE path"}


# -- building and checking -------------------------------------------------------------------------------
def _float(where: str, v: Any) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
        if isinstance(v, str) and v in _NONFINITE:
            return _NONFINITE[v]
        raise TypeError(f"{where} must be a number, got {v!r}")
    return float(v)


def _check_cases(cases: Any) -> dict:
    if not isinstance(cases, Mapping):
        raise TypeError(f"cases must be a mapping case -> controller -> window -> metrics, got {type(cases).__name__}")
    out: dict = {}
    for case, ctrls in cases.items():
        if not isinstance(ctrls, Mapping):
            raise TypeError(
                f"cases[{case!r}] must be a mapping controller -> window -> metrics, got {type(ctrls).__name__}"
            )
        out[str(case)] = {}
        for ctrl, wins in ctrls.items():
            if not isinstance(wins, Mapping):
                raise TypeError(
                    f"cases[{case!r}][{ctrl!r}] must be a mapping window -> metrics, got {type(wins).__name__}"
                )
            out[str(case)][str(ctrl)] = {}
            for win, m in wins.items():
                where = f"cases[{case!r}][{ctrl!r}][{win!r}]"
                if win not in WINDOWS:
                    raise ValueError(f"{where}: window must be one of {', '.join(WINDOWS)}; got {win!r}")
                if not isinstance(m, Mapping):
                    raise TypeError(f"{where} must be a mapping of metrics, got {type(m).__name__}")
                mm = {str(k): (_float(f"{where}[{k!r}]", v) if k in METRICS else v) for k, v in m.items()}
                for k in ("mse_x", "mse_y", "mse_theta"):
                    if k not in mm:
                        raise ValueError(f"{where} is missing {k!r}")
                if "mse_path" not in mm:
                    mm["mse_path"] = mm["mse_x"] + mm["mse_y"] + mm["mse_theta"]
                out[str(case)][str(ctrl)][win] = mm
    return out


def cases_from_runs(runs: Mapping, *, extra: Sequence[str] = ()) -> dict:
    """The ``cases`` block from simulation results: ``runs[case][controller] -> SimulationResult``.

    Parameters
    ----------
    runs : mapping
        ``{case: {controller: SimulationResult}}``.
    extra : sequence of str, optional
        Further metric names to copy from each window (e.g. ``"rmse_x"``, ``"max_abs_theta"``, ``"effort"``).

    Returns
    -------
    dict
        ``{case: {controller: {window: {"mse_x", "mse_y", "mse_theta", "mse_path", *extra, "diverged"}}}}``.
    """
    out: dict = {}
    for case, ctrls in runs.items():
        out[str(case)] = {}
        for ctrl, r in ctrls.items():
            metrics = getattr(r, "metrics", None)
            if not isinstance(metrics, Mapping):
                raise TypeError(f"runs[{case!r}][{ctrl!r}] must be a SimulationResult, got {type(r).__name__}")
            out[str(case)][str(ctrl)] = {
                w: {**{k: float(metrics[w][k]) for k in (*METRICS, *extra)}, "diverged": bool(r.diverged)}
                for w in WINDOWS
                if w in metrics
            }
    return out


def default_paper() -> dict:
    """The paper's MSEs as the ``paper`` block: ``{case: {metric: value or None}, "ref3": {...}}``."""
    block = {case: _paper.paper_mse(case, derive_path=False) for case in _paper.CASES}
    block["ref3"] = _paper.paper_mse("ref3", derive_path=False)
    return block


def make_results(cases: Mapping, *, metadata: Mapping | None = None, paper: Mapping | None = None) -> dict:
    """A checked results dict (see the module notes).

    Parameters
    ----------
    cases : mapping
        ``cases[case][controller][window] -> {"mse_x", "mse_y", "mse_theta"[, "mse_path", ...]}``; a missing
        ``mse_path`` is filled in as the sum of the three. Values may be numpy scalars; ``+inf`` marks a
        diverged run.
    metadata : mapping, optional
        Gains, seed, settings, timings, version, ...: anything JSON-ready (numpy arrays and scalars are
        converted when written).
    paper : mapping, optional
        The published numbers; default :func:`default_paper`.

    Returns
    -------
    dict

    Raises
    ------
    TypeError, ValueError
        A malformed ``cases`` (the message names the entry).
    """
    if metadata is not None and not isinstance(metadata, Mapping):
        raise TypeError(f"metadata must be a mapping, got {type(metadata).__name__}")
    if paper is not None and not isinstance(paper, Mapping):
        raise TypeError(f"paper must be a mapping case -> metrics, got {type(paper).__name__}")
    return {
        "schema": SCHEMA,
        "cases": _check_cases(cases),
        "paper": default_paper() if paper is None else {str(k): dict(v) for k, v in paper.items()},
        "metadata": {} if metadata is None else dict(metadata),
    }


def _normalised(results: Mapping) -> dict:
    if not isinstance(results, Mapping):
        raise TypeError(f"results must be a mapping, got {type(results).__name__}")
    if "cases" not in results:
        raise ValueError("results must have a 'cases' entry (see fpid_core.report.make_results)")
    return {
        "schema": results.get("schema", SCHEMA),
        "cases": _check_cases(results["cases"]),
        "paper": dict(results.get("paper") or default_paper()),
        "metadata": dict(results.get("metadata") or {}),
    }


# -- verdicts --------------------------------------------------------------------------------------------
def _paper_value(paper: Mapping, case: str, metric: str) -> float | None:
    v = (paper.get(case) or {}).get(metric)
    return None if v is None else float(v)


def _cell(ours: float | None, ref: float | None, derived: bool = False) -> dict:
    if ours is None or ref is None:
        return {"ours": ours, "paper": ref, "ratio": None, "beats": False, "derived": derived}
    ratio = ours / ref if ref > 0 and math.isfinite(ours) else (math.inf if not math.isnan(ours) else math.nan)
    beats = bool(math.isfinite(ours) and ours < ref)
    return {"ours": ours, "paper": ref, "ratio": ratio, "beats": beats, "derived": derived}


def _path_key(v: float) -> float:
    return math.inf if math.isnan(v) else v


def _contenders(cases: Mapping, contenders: Sequence[str] | None) -> tuple[str, ...]:
    if contenders is not None:
        if isinstance(contenders, str):
            raise TypeError(f"contenders must be a sequence of controller names, got the string {contenders!r}")
        return tuple(contenders)
    names = {c for ctrls in cases.values() for c in ctrls if c.startswith(_CONTENDER_PREFIX)}
    return tuple(_ordered(sorted(names), CONTROLLER_ORDER))


def _best(cases: Mapping, case: str, window: str, contenders: Sequence[str]) -> str | None:
    present = [c for c in contenders if window in cases.get(case, {}).get(c, {})]
    if not present:
        return None
    return min(present, key=lambda c: (_path_key(cases[case][c][window]["mse_path"]), contenders.index(c)))


def _verdict(
    cases: Mapping, paper: Mapping, case: str, window: str, contenders: Sequence[str], against: str
) -> dict | None:
    refs = {m: _paper_value(paper, against, m) for m in METRICS}
    if all(v is None for v in refs.values()):
        return None
    best = _best(cases, case, window, contenders)
    ours = cases[case][best][window] if best else {}
    cells = {}
    for m in METRICS:
        ref, derived = refs[m], False
        if ref is None and m == "mse_path" and all(refs[k] is not None for k in ("mse_x", "mse_y", "mse_theta")):
            ref, derived = refs["mse_x"] + refs["mse_y"] + refs["mse_theta"], True  # type: ignore[operator]
        if ref is None:
            continue
        # Table 2's path MSE is the sum of the other three cells, not an independent result: shown, not counted.
        cells[m] = _cell(ours.get(m), ref, derived or m == "mse_path")
    counted = [c for c in cells.values() if not c["derived"]]
    beaten = sum(c["beats"] for c in counted)
    return {
        "controller": best,
        "against": against,
        "cells": cells,
        "beaten": beaten,
        "published": len(counted),
        "beats_all": bool(best) and beaten == len(counted),
    }


def summarize(results: Mapping, *, window: str = "paper", contenders: Sequence[str] | None = None) -> dict:
    """The verdict: does the best fpid controller beat the paper, cell by cell?

    Parameters
    ----------
    results : mapping
        A results dict (see the module notes).
    window : {"paper", "strict"}, optional
        The MSE window compared. Default "paper" (the reading under which the paper's Table 2 is
        consistent).
    contenders : sequence of str, optional
        Controllers the best one is chosen from. Default: every controller whose name starts with
        ``fuzzy`` (``fuzzy_pid``, ``fuzzy_pid_ff``, and e.g. a ``fuzzy_pid_faithful`` if the run has one).

    Returns
    -------
    dict
        ``{"window", "contenders", "cases": {case: verdict}, "ref3": verdict or None, "beaten", "published",
        "beats_all"}``; a verdict is ``{"controller", "against", "cells": {metric: {"ours", "paper",
        "ratio", "beats", "derived"}}, "beaten", "published", "beats_all"}``. ``controller`` is None when
        no contender ran the case (every cell then counts as not beaten). Only cases with published
        numbers appear.
    """
    if window not in WINDOWS:
        raise ValueError(f"window must be one of {', '.join(WINDOWS)}; got {window!r}")
    r = _normalised(results)
    cases, paper = r["cases"], r["paper"]
    contenders = _contenders(cases, contenders)
    out_cases = {}
    for case in _ordered(cases, _paper.CASES):
        v = _verdict(cases, paper, case, window, contenders, case)
        if v is not None:
            out_cases[case] = v
    ref3 = _verdict(cases, paper, "star_robust", window, contenders, "ref3") if "star_robust" in cases else None
    # The paper's own 12 cells are counted; ref [3]'s are another controller's and are reported apart.
    verdicts = list(out_cases.values())
    beaten = sum(v["beaten"] for v in verdicts)
    published = sum(v["published"] for v in verdicts)
    return {
        "window": window,
        "contenders": list(contenders),
        "cases": out_cases,
        "ref3": ref3,
        "beaten": beaten,
        "published": published,
        "beats_all": bool(verdicts) and beaten == published,
    }


# -- formatting ------------------------------------------------------------------------------------------
def _ordered(keys: Any, order: Sequence[str]) -> list[str]:
    keys = list(keys)
    return [k for k in order if k in keys] + [k for k in keys if k not in order]


def _num(v: float | None) -> str:
    if v is None:
        return "—"
    if math.isnan(v):
        return "nan"
    if math.isinf(v):
        return "diverged" if v > 0 else "-inf"
    return f"{v:.3g}"


def _published(v: float | None) -> str:
    """A paper value with the digits the paper prints (up to 5 significant)."""
    return "—" if v is None else f"{v:.5g}"


def _ratio(r: float | None) -> str:
    if r is None or math.isnan(r):
        return ""
    if math.isinf(r):
        return "∞×"
    if 0.01 <= r < 10:
        return f"{r:.2g}×"
    return f"{r:.0f}×" if 10 <= r < 1e5 else f"{r:.1e}×"


def _ours_cell(v: float | None, ref: float | None, mark: bool) -> str:
    s = _num(v)
    if v is None or ref is None:
        return s
    c = _cell(v, ref)
    s += f" ({_ratio(c['ratio'])})" if c["ratio"] is not None and math.isfinite(v) else ""
    if mark:
        s += " ✓" if c["beats"] else " ✗"
    return s


def _md_table(head: list[str], rows: list[list[str]]) -> list[str]:
    left = 2 if len(head) > 2 and head[1] == "controller" else 1
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join(["---"] * left + ["---:"] * (len(head) - left)) + "|"]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return lines


def _case_table(
    r: dict, case_list: Sequence[str], window: str, source: dict[str, str], against: dict[str, str]
) -> list[str]:
    cases, paper = r["cases"], r["paper"]
    head = ["case", "controller"] + [METRIC_HEADS[m] for m in METRICS]
    rows: list[list[str]] = []
    for case in case_list:
        if case not in cases:
            continue
        ref_case = against.get(case, case)
        refs = {m: _paper_value(paper, ref_case, m) for m in METRICS}
        derived_path = refs["mse_path"] is None and all(refs[k] is not None for k in ("mse_x", "mse_y", "mse_theta"))
        if derived_path:
            refs["mse_path"] = refs["mse_x"] + refs["mse_y"] + refs["mse_theta"]  # type: ignore[operator]
        has_paper = any(v is not None for v in refs.values())
        if has_paper:
            cells = [_published(refs[m]) + (" Σ" if m == "mse_path" and derived_path else "") for m in METRICS]
            who = "ref [3]" if ref_case == "ref3" else "paper"
            rows.append([CASE_NAMES.get(case, case), f"**{who}** ({source.get(case, 'published')})"] + cells)
        best = _best(cases, case, window, _contenders(cases, None))
        for ctrl in _ordered(cases[case], CONTROLLER_ORDER):
            m = cases[case][ctrl].get(window)
            if m is None:
                continue
            name = CONTROLLER_NAMES.get(ctrl, ctrl)
            is_best = has_paper and ctrl == best
            label = f"**{name}** (best fpid)" if is_best else name
            rows.append(
                ["" if has_paper else CASE_NAMES.get(case, case), label]
                + [_ours_cell(m.get(k), refs[k], is_best and not (k == "mse_path" and derived_path)) for k in METRICS]
            )
    return _md_table(head, rows)


def _verdict_line(case_label: str, v: dict, against_label: str) -> str:
    if v["controller"] is None:
        return f"- {case_label}: no fuzzy PID result, nothing beaten ({v['published']} cells)."
    name = CONTROLLER_NAMES.get(v["controller"], v["controller"])
    counted = {m: c for m, c in v["cells"].items() if not c["derived"]}
    lost = [
        f"{METRIC_HEADS[m].split(' [')[0]} {_ratio(c['ratio']) or _num(c['ours'])}"
        for m, c in counted.items()
        if not c["beats"]
    ]
    if not lost:
        return f"- {case_label}: **{name}** beats {against_label} in all {v['published']} cells."
    if not v["beaten"]:
        return (
            f"- {case_label}: **{name}** beats {against_label} in none of the {v['published']} cells "
            f"(ours / {against_label.removeprefix('the ')}: {', '.join(lost)})."
        )
    return (
        f"- {case_label}: **{name}** beats {against_label} in {v['beaten']} of {v['published']} cells; "
        f"not in {', '.join(lost)} (ours / {against_label.removeprefix('the ')})."
    )


def _gain_table(name: str, gains: Any) -> list[str]:
    g = np.asarray(gains, dtype=float).ravel() if not isinstance(gains, Mapping) else None
    if g is None:
        return [f"- {name}: " + ", ".join(f"{k} = {_fmt_meta(v)}" for k, v in gains.items()), ""]
    blocks = ("x, L", "x, R", "y, L", "y, R", "θ, L", "θ, R")
    if g.size == 24:
        cols = ("Ke", "Kd", "α", "β")
    elif g.size == 18:
        cols = ("Kp", "Ki", "Kd")
    else:
        return [f"- {name}: " + ", ".join(f"{x:.6g}" for x in g), ""]
    rows = [[b] + [f"{x:.6g}" for x in g[i * len(cols) : (i + 1) * len(cols)]] for i, b in enumerate(blocks)]
    return [f"**{name}**", ""] + _md_table(["block (error, wheel)", *cols], rows) + [""]


def _fmt_meta(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, (list, tuple)) and len(v) > 8:
        return f"[{len(v)} values]"
    return str(v)


def results_markdown(results: Mapping) -> str:
    """``results.md``: the tables a person reads, ours beside the paper's, with verdicts.

    Every table names its MSE window. Rows: the paper's numbers, then one row per controller; the best
    fuzzy PID controller of each case is in bold and its cells carry ✓ (below the paper) or ✗ with the
    ratio ours / paper in parentheses.
    """
    r = _normalised(results)
    cases = r["cases"]
    meta = r["metadata"]
    windows = [w for w in WINDOWS if any(w in wins for ctrls in cases.values() for wins in ctrls.values())]
    out = ["# fpid: the experiments of Mohamed & Abbas, reproduced", ""]
    intro = (
        "MSEs of the global-frame tracking errors; MSE path = MSE x + MSE y + MSE θ (as the paper's Table 2). "
        "The best fuzzy PID controller of each case (lowest MSE path) is in **bold**; its cells show ours / paper "
        "and ✓ when below the paper's number, ✗ when not. Kanayama and PID are baselines, not counted."
    )
    out += [intro, ""]
    sums = {w: summarize(r, window=w) for w in windows}
    out += ["## Verdict", ""]
    for w in windows:
        s = sums[w]
        out.append(f"Window `{w}` ({WINDOW_TEXT[w]}): {s['beaten']} of {s['published']} published cells beaten.")
        out.append("")
        for case, v in s["cases"].items():
            out.append(_verdict_line(CASE_NAMES.get(case, case), v, "the paper"))
        if s["ref3"]:
            out.append(_verdict_line("star, robust vs ref [3]", s["ref3"], "ref [3]"))
        out.append("")
    if any(c in cases for c in _paper.ROBUST_CASES):
        out += [
            (
                "Σ: the paper gives no path MSE for the robustness runs; the sum of its three MSEs is shown for "
                "reference and not counted."
            ),
            "",
        ]
    nominal = [c for c in _paper.NOMINAL_CASES if c in cases]
    robust = [c for c in _paper.ROBUST_CASES if c in cases]
    others = [c for c in cases if c not in _paper.CASES]
    src = {"infinity": "Table 2", "star": "Table 2", "infinity_robust": "text, Sec. 4", "star_robust": "Table 3"}
    for w in windows:
        if nominal:
            out += [f"## Table 2: nominal tracking — MSE window `{w}` ({WINDOW_TEXT[w]})", ""]
            out += _case_table(r, nominal, w, src, {}) + [""]
        if robust:
            out += [
                (
                    "## Table 3: robustness (offset start, 0.1 sin(2t) on both wheels, gains not re-tuned) — "
                    f"MSE window `{w}` ({WINDOW_TEXT[w]})"
                ),
                "",
            ]
            out += _case_table(r, robust, w, src, {}) + [""]
        if "star_robust" in cases and r["paper"].get("ref3"):
            out += [f"## Against ref [3] (nonlinear PID neural controller, PSO; star, robust) — MSE window `{w}`", ""]
            out += _case_table(r, ["star_robust"], w, {"star_robust": "Table 3"}, {"star_robust": "ref3"}) + [""]
        if others:
            out += [f"## Other cases — MSE window `{w}`", ""]
            out += _case_table(r, others, w, src, {}) + [""]
    if meta:
        out += ["## Settings", ""]
        for key in ("version", "seed"):
            if key in meta:
                out.append(f"- {key}: {_fmt_meta(meta[key])}")
        settings = meta.get("settings")
        if isinstance(settings, Mapping):
            out += [f"- {k}: {_fmt_meta(v)}" for k, v in settings.items()]
        rest = [k for k in meta if k not in ("version", "seed", "settings", "gains", "timings")]
        out += [f"- {k}: {_fmt_meta(meta[k])}" for k in rest]
        out.append("")
        timings = meta.get("timings")
        if isinstance(timings, Mapping) and timings:
            out += ["### Timings", ""]
            out += _md_table(["step", "time [s]"], [[str(k), _fmt_meta(v)] for k, v in timings.items()]) + [""]
        gains = meta.get("gains")
        if isinstance(gains, Mapping) and gains:
            out += ["### Gains", ""]
            for ctrl in _ordered(gains, CONTROLLER_ORDER):
                out += _gain_table(CONTROLLER_NAMES.get(ctrl, ctrl), gains[ctrl])
            out.append("")
    return "\n".join(out).rstrip() + "\n"


def _short_ratio(r: float) -> str:
    if math.isinf(r):
        return "infx"
    if 0.01 <= r < 100:
        return f"{r:.2g}x"
    return f"{r:.0f}x" if 100 <= r < 1e5 else f"{r:.0e}x"


def summary_text(results: Mapping, *, windows: Sequence[str] = WINDOWS) -> str:
    """A one-screen plain-text summary for the end of a run (ASCII only, at most 100 columns).

    Per window and case: the best fuzzy PID controller, and per published number ``ours ratio mark``
    with ``ratio = ours / paper`` and mark ``+`` (below the paper), ``-`` (not) or ``.`` (no published
    number: the sum of the paper's three, not counted).
    """
    r = _normalised(results)
    lines = ["fpid vs Mohamed & Abbas: best fuzzy PID per case; ours, ours/paper, + beats / - does not"]
    titles = ("MSE x", "MSE y", "MSE theta", "MSE path")
    for w in windows:
        s = summarize(r, window=w)
        if not s["cases"] and not s["ref3"]:
            continue
        lines.append("")
        lines.append(f"MSE window '{w}' ({WINDOW_TEXT[w]})")
        lines.append(f"  {'case':<18}{'controller':<15}" + "".join(f"{h:<16}" for h in titles).rstrip())
        rows = list(s["cases"].items()) + ([("ref3", s["ref3"])] if s["ref3"] else [])
        for case, v in rows:
            name = CONTROLLER_NAMES.get(v["controller"], v["controller"]) if v["controller"] else "(none)"
            cells = []
            for m in METRICS:
                c = v["cells"].get(m)
                if c is None:
                    cells.append("-")
                    continue
                ours = c["ours"]
                txt = (
                    "missing"
                    if ours is None
                    else ("diverged" if math.isinf(ours) else _num(ours) if math.isnan(ours) else f"{ours:.2g}")
                )
                if ours is not None and math.isfinite(ours) and c["ratio"] is not None:
                    txt += " " + _short_ratio(c["ratio"])
                txt += "." if c["derived"] else ("+" if c["beats"] else "-")
                cells.append(txt)
            label = "star rob. vs [3]" if case == "ref3" else CASE_NAMES.get(case, case)
            lines.append(f"  {label:<18}{name:<15}" + "".join(f"{c:<16}" for c in cells).rstrip())
        verdict = "all beaten" if s["beats_all"] else f"{s['beaten']} of {s['published']} published cells beaten"
        lines.append(f"  {verdict}")
    lines.append("")
    lines.append("'.': the paper gives no number (sum of its three shown, not counted). Tables: results.md")
    return "\n".join(lines) + "\n"


# -- JSON ------------------------------------------------------------------------------------------------
def results_json(results: Mapping) -> str:
    """The text of ``results.json`` (strict JSON, sorted keys not imposed: the dict's order is kept)."""
    return json.dumps(jsonable(_normalised(results), "results"), indent=2, allow_nan=False) + "\n"


def write_results(results: Mapping, folder: str | os.PathLike, *, markdown: bool = True) -> dict[str, str]:
    """Write ``results.json`` (and ``results.md``) into ``folder``, each atomically.

    Both texts are built before anything is written, so a malformed results dict leaves the folder as it
    was.

    Returns
    -------
    dict
        ``{"json": path[, "markdown": path]}``.
    """
    folder = os.fspath(folder)
    text = results_json(results)
    md = results_markdown(results) if markdown else None
    out = {"json": os.path.join(folder, "results.json")}
    atomic_write_text(out["json"], text)
    if md is not None:
        out["markdown"] = os.path.join(folder, "results.md")
        atomic_write_text(out["markdown"], md)
    return out


def read_results(path: str | os.PathLike) -> dict:
    """Read a ``results.json`` written by :func:`write_results` (non-finite floats restored)."""
    with open(os.fspath(path), encoding="utf-8") as f:
        return decode_nonfinite(json.load(f))


__all__ = [
    "CONTENDERS",
    "SCHEMA",
    "WINDOWS",
    "atomic_write_text",
    "cases_from_runs",
    "default_paper",
    "make_results",
    "read_results",
    "results_json",
    "results_markdown",
    "summarize",
    "summary_text",
    "write_results",
]


# -- the held-out protocol (fpid_core.protocol results) ----------------------------------------------------
_CELL_HEADS = {"mse_x": "MSE x", "mse_y": "MSE y", "mse_theta": "MSE θ"}
_TRAINING_TEXT = {"nominal": "nominal-trained", "robust": "robust-trained"}

def differences(proto: Mapping) -> str:
    """The box "how fpid's tuned controller differs from the paper's", from the protocol it ran under."""
    stages = proto["tuning"]["stages"]
    budget = sum(st["n"] * st["generations"] for st in stages)
    plan = " then ".join(f"{st['optimizer']} {st['n']} x {st['generations']}" for st in stages)
    scale = "the sum of the log ratios of the MSE cells to the paper's" if proto["cost"].get("cell_scale") == "log" \
        else "the sum of the MSE cells in units of the paper's"
    return f"""\
> **How fpid's tuned controller differs from the paper's.** Same FLC (Table 1, 7 Gaussian sets, min/max/
> centroid on 101 points) and the same six PI+PD blocks, but: errors in the robot frame (the paper's global
> ex, ey cannot steer once the heading sweeps all directions); feed-forward of the reference wheel speeds;
> the gains of the L and R blocks of each loop mirrored (12 searched instead of 24) in log-scaled bounds
> from the linearised gains; {plan} ({budget:,} evaluations, firefly on bound-normalised distances, PSO in a
> box shrunk around the firefly's best) instead of the paper's firefly 20 x 1000; a cost of {scale} plus
> {proto['cost']['smoothness']:g} x the commands' total variation over the reference's. The paper-literal setting
> (`fpid reproduce --setting paper`) keeps the paper's choices."""


def variant_label(key: str) -> str:
    """``"fuzzy_pid_ff/nominal"`` -> ``"fuzzy PID + FF (nominal-trained)"``, for tables and figure legends."""
    controller, training = key.split("/")
    return f"{CONTROLLER_NAMES.get(controller, controller)} ({_TRAINING_TEXT.get(training, training)})"


def _seed_text(results: Mapping) -> str:
    roles = list(results["seeds"].values())
    seeds = sorted(int(s) for s in results["seeds"])
    kinds = sorted(set(roles))
    span = f"{seeds[0]}" if len(seeds) == 1 else f"{seeds[0]}-{seeds[-1]}" if seeds == list(
        range(seeds[0], seeds[-1] + 1)) else ", ".join(map(str, seeds))
    what = " and ".join({"design": "design", "heldout": "held-out", "other": "unplanned"}[k] for k in kinds)
    return f"{len(seeds)} {what} seed{'s' if len(seeds) > 1 else ''} ({span})"


def _protocol_cell_row(case: str, cell: str, results: Mapping, robot: str, keys: Sequence[str]) -> list[str]:
    s = results["summary"]["cells"][robot][case]
    bound = results.get("bounds", {}).get(robot, {}).get(case, {}).get(cell)
    paper = results["paper"][case][cell]
    shown = _num(bound) + (" (out of reach)" if bound is not None and bound >= paper else "")
    row = [CASE_NAMES.get(case, case), _CELL_HEADS[cell], _published(paper), shown]
    for k in keys:
        c = s[k][cell]
        text = f"{_num(c['median'])} ({_ratio(c['median_ratio'])})"
        if c["seeds"] > 1:
            text += f", {c['share_beat']:.0%} beat, worst {_ratio(c['worst_ratio'])}"
        else:
            text += " ✓" if c["share_beat"] == 1.0 else " ✗"
        row.append(text)
    return row


def _primary_keys(results: Mapping, path: str, robot: str) -> list[str]:
    """The variants run for one path and robot, the primary fpid controller first."""
    per_variant = next(iter(results["runs"].values()))[robot][path]
    return list(per_variant)


def _headline_line(results: Mapping, robot: Mapping) -> str:
    h = results["summary"]["headline"][robot["name"]]
    n = results["summary"]["seeds"]
    text = (f"**{robot.get('label', robot['name'])}**: {h['median_beats']} of the paper's {h['cells']} cells beaten "
            f"at the median over {n} seed{'s' if n > 1 else ''}, {h['all_seeds_beat']} at every seed")
    if h["out_of_reach"]:
        text += (f"; {h['out_of_reach']} cells are out of reach of any command sequence on this robot (open-loop "
                 f"bound above the paper's value), and in {h['within_2x_bound']} of those fpid comes within 2x of "
                 "the bound")
    return text + "."


def protocol_markdown(results: Mapping) -> str:
    """``results.md`` of a :func:`fpid_core.protocol.run` result: headline, per-robot tables, commands."""
    proto = results["protocol"]
    meta = results.get("metadata", {})
    out = ["# fpid: the experiments of Mohamed & Abbas under a held-out protocol", ""]
    out.append(f"From {_seed_text(results)}; written by `{meta.get('command', 'fpid reproduce')}` "
               f"(fpid {meta.get('version', '?')}, numpy {meta.get('numpy', '?')}, {meta.get('machine', '?')}, "
               f"{results['timings']['total_s']:.0f} s wall).")
    if results.get("partial"):
        out += ["", f"**PARTIAL**: interrupted; seeds not run: {results.get('missing_seeds')}."]
    if results.get("quick"):
        out += ["", "**QUICK**: a smoke run with a reduced budget; these numbers are not results."]
    out += ["", "Cells are MSEs over k = 1..N (the paper window); ratios are ours / paper; one fpid controller "
            "per path, fixed before evaluation; the robustness cases are out of sample for nominal-trained "
            "controllers (gains not re-tuned); robust-trained controllers saw the robustness case in their "
            "tuning cost and are reported apart.", "", "## Headline", ""]
    out += [f"- {_headline_line(results, r)}" for r in proto["robot"]]
    out += ["", differences(proto), ""]
    for robot in proto["robot"]:
        name = robot["name"]
        out += [f"## {robot.get('label', name)}", ""]
        for path, (nominal, robust) in (("infinity", ("infinity", "infinity_robust")),
                                        ("star", ("star", "star_robust"))):
            keys = _primary_keys(results, path, name)
            head = ["case", "cell", "paper", "open-loop bound"] + [variant_label(k) for k in keys]
            rows = [_protocol_cell_row(case, cell, results, name, keys) for case in (nominal, robust) for cell in
                    ("mse_x", "mse_y", "mse_theta")]
            out += _md_table(head, rows) + [""]
            cmd_head = ["case", "commands of", "max abs wheel speed [m/s]", "max abs wheel accel [m/s²]",
                        "total variation [m/s]"]
            cmd_rows = []
            for case in (nominal, robust):
                ref = results["reference_commands"][name][case]
                cmd_rows.append([CASE_NAMES.get(case, case), "reference"] + [
                    _num(ref[m]) for m in ("max_wheel_speed", "max_wheel_accel", "total_variation")])
                for k in keys:
                    c = results["summary"]["commands"][name][case][k]
                    cmd_rows.append(["", variant_label(k)] + [
                        _num(c[m]) for m in ("max_wheel_speed", "max_wheel_accel", "total_variation")])
            out += _md_table(cmd_head, cmd_rows) + [""]
    ref3 = results["ref3"]
    out += ["## The paper's ref [3] (Table 3), shown apart", "",
            f"Neural PID tuned by PSO, star robustness case: MSE x {_published(ref3['mse_x'])}, y "
            f"{_published(ref3['mse_y'])}, θ {_published(ref3['mse_theta'])} (the θ value is likely a 2π wrapping "
            "slip). Every controller above beats it; it is not counted.", ""]
    return "\n".join(out)


def readme_results(results: Mapping) -> str:
    """The README's results region: the headline and the primary robot's fpid cells beside the paper's."""
    proto = results["protocol"]
    primary = proto["robot"][0]["name"]
    meta = results.get("metadata", {})
    out = [f"From {_seed_text(results)}: `{meta.get('command', 'fpid reproduce')}` took "
           f"{results['timings']['total_s']:.0f} s on {meta.get('machine', '?')} (fpid {meta.get('version', '?')}, "
           f"numpy {meta.get('numpy', '?')}); full tables, the other robots' and the commands in "
           "[docs/results.md](docs/results.md).", ""]
    out += [f"- {_headline_line(results, r)}" for r in proto["robot"]]
    out += [""]
    head = ["case", "cell", "paper", "open-loop bound"]
    rows = []
    for path, cases in (("infinity", ("infinity", "infinity_robust")), ("star", ("star", "star_robust"))):
        key = _primary_keys(results, path, primary)[0]
        for case in cases:
            for cell in ("mse_x", "mse_y", "mse_theta"):
                rows.append(_protocol_cell_row(case, cell, results, primary, [key]))
    head.append(f"fpid, {proto['robot'][0].get('label', primary)}")
    out += _md_table(head, rows) + ["", differences(proto)]
    return "\n".join(out)
