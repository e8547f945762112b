"""The results dict of the paper's experiments: its schema, how it is built from runs, and how it is checked.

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
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from .._io import NONFINITE as _NONFINITE
from ..paper import published as _paper
from ..rollout import WINDOWS

SCHEMA = "fpid-results/2"
METRICS = _paper.METRICS
#: The order controllers are shown and chosen in; others follow in their own order.
CONTROLLER_ORDER = ("fuzzy_pid", "fuzzy_pid_ff", "fuzzy_pid_coupled", "kanayama", "pid", "pid_coupled")


def ordered(keys: Any, order: Sequence[str]) -> list[str]:
    """``keys`` with those named in ``order`` first, in that order, then the rest as they come."""
    keys = list(keys)
    return [k for k in order if k in keys] + [k for k in keys if k not in order]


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


def normalised(results: Mapping) -> dict:
    """A results dict with every entry present and its cases checked (as :func:`make_results` would)."""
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


__all__ = ["CONTROLLER_ORDER", "METRICS", "SCHEMA", "WINDOWS", "cases_from_runs", "default_paper", "make_results",
           "normalised"]
