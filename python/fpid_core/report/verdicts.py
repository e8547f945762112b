"""Verdicts: does the best fpid controller beat the paper, cell by cell?

Per case and window the *best fpid controller* is the fuzzy PID variant (every controller whose name
starts with ``fuzzy``, e.g. :data:`CONTENDERS`) with the
lowest ``mse_path``; one controller per case, so no cell is won by mixing controllers. Each published
number of the paper is then one cell: ``ratio = ours / paper`` and the cell is beaten when ``ratio < 1``
(a diverged or missing result never beats anything). The paper prints no path MSE for the robustness runs;
there the sum of its three MSEs is shown for reference, marked derived, and is not counted.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

from ..paper import published as _paper
from .results import CONTROLLER_ORDER, METRICS, WINDOWS, normalised, ordered

#: The fuzzy PID variants the verdict picks its best controller from (baselines are shown, not counted).
CONTENDERS = ("fuzzy_pid", "fuzzy_pid_ff", "fuzzy_pid_coupled")
_CONTENDER_PREFIX = "fuzzy"


def paper_refs(paper: Mapping, case: str) -> tuple[dict[str, float | None], bool]:
    """The paper's numbers for ``case`` (``{metric: value or None}``), and whether ``mse_path`` is derived.

    Where the paper prints no path MSE but the three others, ``mse_path`` is their sum (derived: shown for
    reference, never counted).
    """
    refs = {m: None if (v := (paper.get(case) or {}).get(m)) is None else float(v) for m in METRICS}
    x, y, theta = refs["mse_x"], refs["mse_y"], refs["mse_theta"]
    derived = False
    if refs["mse_path"] is None and x is not None and y is not None and theta is not None:
        refs["mse_path"], derived = x + y + theta, True
    return refs, derived


def ratio_cell(ours: float | None, ref: float | None, derived: bool = False) -> dict:
    """One published number beside ours: ``{"ours", "paper", "ratio", "beats", "derived"}``."""
    if ours is None or ref is None:
        return {"ours": ours, "paper": ref, "ratio": None, "beats": False, "derived": derived}
    ratio = ours / ref if ref > 0 and math.isfinite(ours) else (math.inf if not math.isnan(ours) else math.nan)
    beats = bool(math.isfinite(ours) and ours < ref)
    return {"ours": ours, "paper": ref, "ratio": ratio, "beats": beats, "derived": derived}


def _path_key(v: float) -> float:
    return math.inf if math.isnan(v) else v


def contender_names(cases: Mapping, contenders: Sequence[str] | None) -> tuple[str, ...]:
    """The controllers the best is chosen from: ``contenders``, or every ``fuzzy*`` controller of the cases."""
    if contenders is not None:
        if isinstance(contenders, str):
            raise TypeError(f"contenders must be a sequence of controller names, got the string {contenders!r}")
        return tuple(contenders)
    names = {c for ctrls in cases.values() for c in ctrls if c.startswith(_CONTENDER_PREFIX)}
    return tuple(ordered(sorted(names), CONTROLLER_ORDER))


def best_controller(cases: Mapping, case: str, window: str, contenders: Sequence[str]) -> str | None:
    """The contender with the lowest ``mse_path`` on ``case`` and ``window`` (ties: the earlier), or None."""
    present = [c for c in contenders if window in cases.get(case, {}).get(c, {})]
    if not present:
        return None
    return min(present, key=lambda c: (_path_key(cases[case][c][window]["mse_path"]), contenders.index(c)))


def _verdict(
    cases: Mapping, paper: Mapping, case: str, window: str, contenders: Sequence[str], against: str
) -> dict | None:
    refs, _ = paper_refs(paper, against)
    if all(v is None for v in refs.values()):
        return None
    best = best_controller(cases, case, window, contenders)
    ours = cases[case][best][window] if best else {}
    # Table 2's path MSE is the sum of the other three cells, not an independent result: shown, not counted.
    cells = {m: ratio_cell(ours.get(m), ref, m == "mse_path") for m, ref in refs.items() if ref is not None}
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


def summarize(results: Mapping, *, window: str = "after_first_update", contenders: Sequence[str] | None = None) -> dict:
    """The verdict: does the best fpid controller beat the paper, cell by cell?

    Parameters
    ----------
    results : mapping
        A results dict (see the module notes).
    window : {"after_first_update", "all_samples"}, optional
        The MSE window compared. Default "after_first_update" (the reading under which the paper's Table 2 is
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
    r = normalised(results)
    cases, paper = r["cases"], r["paper"]
    contenders = contender_names(cases, contenders)
    out_cases = {}
    for case in ordered(cases, _paper.CASES):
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


__all__ = ["CONTENDERS", "best_controller", "contender_names", "paper_refs", "ratio_cell", "summarize"]
