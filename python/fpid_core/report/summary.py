"""The one-screen plain-text summary printed at the end of a run."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

from .formatting import num, ratio
from .labels import WINDOW_TEXT
from .results import METRICS, WINDOWS, normalised
from .verdicts import summarize


def summary_text(results: Mapping, *, windows: Sequence[str] = WINDOWS) -> str:
    """A one-screen plain-text summary for the end of a run (ASCII only, at most 100 columns).

    Per window and case: the best fuzzy PID controller, and per published number ``ours ratio mark``
    with ``ratio = ours / paper`` and mark ``+`` (below the paper), ``-`` (not) or ``.`` (no published
    number: the sum of the paper's three, not counted). Cases and controllers are named by their keys
    (``infinity_robust``, ``fuzzy_pid_ff``): the display names of :mod:`~fpid_core.report.labels` would not
    fit the columns; row ``star_robust/ref3`` is that case against ref [3].
    """
    r = normalised(results)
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
            name = v["controller"] or "(none)"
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
                    else ("diverged" if math.isinf(ours) else num(ours) if math.isnan(ours) else f"{ours:.2g}")
                )
                if ours is not None and math.isfinite(ours) and c["ratio"] is not None:
                    txt += " " + ratio(c["ratio"], ascii=True)
                txt += "." if c["derived"] else ("+" if c["beats"] else "-")
                cells.append(txt)
            label = "star_robust/ref3" if case == "ref3" else case
            lines.append(f"  {label:<18}{name:<15}" + "".join(f"{c:<16}" for c in cells).rstrip())
        verdict = "all beaten" if s["beats_all"] else f"{s['beaten']} of {s['published']} published cells beaten"
        lines.append(f"  {verdict}")
    lines.append("")
    lines.append("'.': the paper gives no number (sum of its three shown, not counted). Tables: results.md")
    return "\n".join(lines) + "\n"


__all__ = ["summary_text"]
