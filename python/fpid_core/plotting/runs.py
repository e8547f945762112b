"""What the figures are given: runs and their display names, and the titles that name them."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from ..report.labels import case_name, controller_name


def run_label(label: str, r: Any) -> str:
    """Display name, with where the run stopped if it diverged."""
    name = controller_name(label)
    if getattr(r, "diverged", False):
        t = np.asarray(r.t)
        name += (
            f" (diverged at t = {t[-1] + (t[-1] - t[-2] if t.size > 1 else 0.0):.4g} s)" if t.size else " (diverged)"
        )
    return name


def as_runs(runs: Any) -> list[tuple[str, Any]]:
    if isinstance(runs, Mapping):
        items = [(str(k), v) for k, v in runs.items()]
    elif hasattr(runs, "pose") and hasattr(runs, "t"):
        items = [("actual", runs)]
    elif isinstance(runs, Sequence) and not isinstance(runs, str):
        items = [(f"run {k + 1}", r) for k, r in enumerate(runs)]
    else:
        raise TypeError(
            f"runs must be a SimulationResult, a mapping {{label: SimulationResult}} or a sequence of them; "
            f"got {type(runs).__name__}"
        )
    if not items:
        raise ValueError("runs must hold at least one SimulationResult, got none")
    for label, r in items:
        for attr in ("t", "pose", "reference_pose", "error", "commanded"):
            if not hasattr(r, attr):
                raise TypeError(
                    f"runs[{label!r}] must be a SimulationResult (no attribute '{attr}'), got {type(r).__name__}"
                )
    return items


def longest(items: list[tuple[str, Any]]) -> Any:
    """The run with the most samples (a diverged run stops early), whose reference is drawn."""
    return max((r for _, r in items), key=lambda r: np.asarray(r.t).size)


def time_span(items: list[tuple[str, Any]]) -> tuple[float, float]:
    """``(first, last)`` time [s] over the runs that have samples."""
    t_start = min(float(np.asarray(r.t)[0]) for _, r in items if np.asarray(r.t).size)
    t_end = max(float(np.asarray(r.t)[-1]) for _, r in items if np.asarray(r.t).size)
    return t_start, t_end


def figure_title(
    what: str, case: str | None, labels: Sequence[str], sampling: str | None, title: str | None, width_in: float = 6.0,
    robot_name: str | None = None,
) -> str:
    """``<Case>, <robot>: <what>`` then the controllers and the centroid sampling, wrapped to the figure width."""
    if title is not None:
        return title
    import textwrap

    head = ", ".join(p for p in (case_name(case) if case else None, robot_name) if p) or None
    line = f"{head}: {what}" if head else what[:1].upper() + what[1:]
    who = ", ".join(controller_name(k) for k in labels if k not in ("actual",))
    samp = f"centroid sampling: {sampling}" if sampling else ""
    width = max(40, int(12.5 * width_in))
    both = "; ".join(p for p in (who, samp) if p)
    subs = [both] if len(both) <= width else [*textwrap.wrap(who, width), samp]
    return "\n".join([*textwrap.wrap(line, width), *[x for x in subs if x]])


__all__ = ["as_runs", "figure_title", "longest", "run_label", "time_span"]
