"""How numbers, ratios and tables are written in the reports (markdown and the plain-text summary)."""

from __future__ import annotations

import math
from typing import Any

from .._markdown import md_table


def num(v: float | None) -> str:
    """A result: 3 significant digits, "diverged" for +inf, "—" when missing."""
    if v is None:
        return "—"
    if math.isnan(v):
        return "nan"
    if math.isinf(v):
        return "diverged" if v > 0 else "-inf"
    return f"{v:.3g}"


def published(v: float | None) -> str:
    """A paper value with the digits the paper prints (up to 5 significant)."""
    return "—" if v is None else f"{v:.5g}"


def ratio(r: float | None, *, ascii: bool = False) -> str:
    """``ours / paper`` as ``0.49×``; ``ascii`` writes ``0.49x`` (and keeps 2 digits up to 100, not 10)."""
    if r is None or (math.isnan(r) and not ascii):
        return ""
    times = "x" if ascii else "×"
    if math.isinf(r):
        return ("inf" if ascii else "∞") + times
    plain = 100 if ascii else 10
    if 0.01 <= r < plain:
        return f"{r:.2g}{times}"
    if plain <= r < 1e5:
        return f"{r:.0f}{times}"
    return (f"{r:.0e}" if ascii else f"{r:.1e}") + times


def meta_text(v: Any) -> str:
    """A metadata value: floats to 6 digits, long lists by their length."""
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, (list, tuple)) and len(v) > 8:
        return f"[{len(v)} values]"
    return str(v)


__all__ = ["md_table", "meta_text", "num", "published", "ratio"]
