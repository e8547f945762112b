"""``results.md``: the tables a person reads, ours beside the paper's, with the verdicts."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from ..paper import published as _paper
from .formatting import md_table, meta_text, num, published, ratio
from .labels import WINDOW_TEXT, case_name, controller_name
from .results import CONTROLLER_ORDER, METRICS, WINDOWS, normalised, ordered
from .verdicts import best_controller, contender_names, paper_refs, ratio_cell, summarize

METRIC_HEADS = {"mse_x": "MSE x [m²]", "mse_y": "MSE y [m²]", "mse_theta": "MSE θ [rad²]", "mse_path": "MSE path"}


def _ours_cell(v: float | None, ref: float | None, mark: bool) -> str:
    s = num(v)
    if v is None or ref is None:
        return s
    c = ratio_cell(v, ref)
    s += f" ({ratio(c['ratio'])})" if c["ratio"] is not None and math.isfinite(v) else ""
    if mark:
        s += " ✓" if c["beats"] else " ✗"
    return s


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
        refs, derived_path = paper_refs(paper, ref_case)
        has_paper = any(v is not None for v in refs.values())
        if has_paper:
            cells = [published(refs[m]) + (" Σ" if m == "mse_path" and derived_path else "") for m in METRICS]
            who = "ref [3]" if ref_case == "ref3" else "paper"
            rows.append([case_name(case), f"**{who}** ({source.get(case, 'published')})"] + cells)
        best = best_controller(cases, case, window, contender_names(cases, None))
        for ctrl in ordered(cases[case], CONTROLLER_ORDER):
            m = cases[case][ctrl].get(window)
            if m is None:
                continue
            name = controller_name(ctrl)
            is_best = has_paper and ctrl == best
            label = f"**{name}** (best fpid)" if is_best else name
            rows.append(
                ["" if has_paper else case_name(case), label]
                + [_ours_cell(m.get(k), refs[k], is_best and not (k == "mse_path" and derived_path)) for k in METRICS]
            )
    return md_table(head, rows)


def _verdict_line(case_label: str, v: dict, against_label: str) -> str:
    if v["controller"] is None:
        return f"- {case_label}: no fuzzy PID result, nothing beaten ({v['published']} cells)."
    name = controller_name(v["controller"])
    counted = {m: c for m, c in v["cells"].items() if not c["derived"]}
    lost = [
        f"{METRIC_HEADS[m].split(' [')[0]} {ratio(c['ratio']) or num(c['ours'])}"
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
        return [f"- {name}: " + ", ".join(f"{k} = {meta_text(v)}" for k, v in gains.items()), ""]
    blocks = ("x, L", "x, R", "y, L", "y, R", "θ, L", "θ, R")
    cols: tuple[str, ...]
    if g.size == 24:
        cols = ("Ke", "Kd", "α", "β")
    elif g.size == 18:
        cols = ("Kp", "Ki", "Kd")
    else:
        return [f"- {name}: " + ", ".join(f"{x:.6g}" for x in g), ""]
    rows = [[b] + [f"{x:.6g}" for x in g[i * len(cols) : (i + 1) * len(cols)]] for i, b in enumerate(blocks)]
    return [f"**{name}**", ""] + md_table(["block (error, wheel)", *cols], rows) + [""]


def results_markdown(results: Mapping) -> str:
    """``results.md``: the tables a person reads, ours beside the paper's, with verdicts.

    Every table names its MSE window. Rows: the paper's numbers, then one row per controller; the best
    fuzzy PID controller of each case is in bold and its cells carry ✓ (below the paper) or ✗ with the
    ratio ours / paper in parentheses.
    """
    r = normalised(results)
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
            out.append(_verdict_line(case_name(case), v, "the paper"))
        if s["ref3"]:
            out.append(_verdict_line(f"{case_name('star_robust')} vs ref [3]", s["ref3"], "ref [3]"))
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
            out += [f"## Against ref [3] (nonlinear PID neural controller, PSO; {case_name('star_robust')}) — "
                    f"MSE window `{w}`", ""]
            out += _case_table(r, ["star_robust"], w, {"star_robust": "Table 3"}, {"star_robust": "ref3"}) + [""]
        if others:
            out += [f"## Other cases — MSE window `{w}`", ""]
            out += _case_table(r, others, w, src, {}) + [""]
    if meta:
        out += ["## Settings", ""]
        for key in ("version", "seed"):
            if key in meta:
                out.append(f"- {key}: {meta_text(meta[key])}")
        settings = meta.get("settings")
        if isinstance(settings, Mapping):
            out += [f"- {k}: {meta_text(v)}" for k, v in settings.items()]
        rest = [k for k in meta if k not in ("version", "seed", "settings", "gains", "timings")]
        out += [f"- {k}: {meta_text(meta[k])}" for k in rest]
        out.append("")
        timings = meta.get("timings")
        if isinstance(timings, Mapping) and timings:
            out += ["### Timings", ""]
            out += md_table(["step", "time [s]"], [[str(k), meta_text(v)] for k, v in timings.items()]) + [""]
        gains = meta.get("gains")
        if isinstance(gains, Mapping) and gains:
            out += ["### Gains", ""]
            for ctrl in ordered(gains, CONTROLLER_ORDER):
                out += _gain_table(controller_name(ctrl), gains[ctrl])
            out.append("")
    return "\n".join(out).rstrip() + "\n"


__all__ = ["METRIC_HEADS", "results_markdown"]
