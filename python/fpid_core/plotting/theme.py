"""The look of every figure: one style, its colours, and how a figure is made, labelled and saved.

matplotlib is imported at the first figure, choosing the Agg backend when there is no display.
"""

from __future__ import annotations

import contextlib
import io
import os
from collections.abc import Iterator, Sequence
from typing import Any

#: The one style of every figure here (matplotlib rcParams, applied in a context: global settings are untouched).
STYLE: dict[str, Any] = {
    "font.family": "serif",
    "font.serif": ["DejaVu Serif"],
    "mathtext.fontset": "dejavuserif",
    "font.size": 9.0,
    "axes.titlesize": 9.5,
    "axes.labelsize": 9.0,
    "figure.titlesize": 10.5,
    "legend.fontsize": 8.0,
    "xtick.labelsize": 8.0,
    "ytick.labelsize": 8.0,
    "axes.grid": True,
    "grid.color": "0.85",
    "grid.linestyle": "-",
    "grid.linewidth": 0.5,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "axes.linewidth": 0.8,
    "lines.linewidth": 1.3,
    "legend.frameon": True,
    "legend.framealpha": 0.9,
    "legend.edgecolor": "0.8",
    "figure.facecolor": "white",
    "savefig.facecolor": "white",
    "image.cmap": "viridis",
}

#: Colour of the reference and the line style it is drawn with.
REFERENCE_STYLE: dict[str, Any] = {"color": "0.15", "linestyle": "--", "linewidth": 1.1, "label": "reference"}
#: Colours given to overlaid runs, in order (colour-blind safe, Okabe-Ito).
COLORS = ("#D55E00", "#0072B2", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#F0E442", "#000000")

DEFAULT_SAMPLING = "linspace 101"
DEFAULT_DPI = 150
_backend_checked = False  # the backend is chosen once, at the first figure


def load_matplotlib() -> Any:
    """Import matplotlib, choosing Agg when no display is available."""
    try:
        import matplotlib
    except ImportError as exc:
        raise ImportError(
            "fpid_core.plotting needs matplotlib; install it with `pip install fpid[plot]` "
            "(or `pip install matplotlib`)"
        ) from exc
    import sys

    global _backend_checked
    if not _backend_checked:
        _backend_checked = True
        headless = not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")) and sys.platform.startswith(
            "linux"
        )
        if headless and "matplotlib.pyplot" not in sys.modules:
            matplotlib.use("Agg")
    return matplotlib


@contextlib.contextmanager
def style() -> Iterator[None]:
    """Context manager applying :data:`STYLE` (for users who add their own figures in the same look)."""
    mpl = load_matplotlib()
    with mpl.rc_context(STYLE):
        yield


def new_figure(figsize: tuple[float, float], **kw: Any) -> Any:
    load_matplotlib()
    from matplotlib.figure import Figure

    return Figure(figsize=figsize, layout="constrained", **kw)


def finish(fig: Any, path: str | os.PathLike | None, dpi: float | None) -> Any:
    if path is not None:
        from .._io import atomic_write, output_target

        path = os.fspath(output_target(path, "the figure's path"))  # before the rendering, which takes a while
        fmt = os.path.splitext(path)[1][1:].lower()
        if not fmt:  # what matplotlib does with a name without an extension
            fmt = load_matplotlib().rcParams["savefig.format"]
            path = f"{path}.{fmt}"
        # Rendered in memory and written as every other output is: never half a figure, never through a link.
        buf = io.BytesIO()
        fig.savefig(buf, format=fmt, dpi=DEFAULT_DPI if dpi is None else dpi)
        atomic_write(path, buf.getvalue())
    return fig


def figure_legend(fig: Any, axes: Sequence[Any], ncol: int | None = None) -> None:
    """One legend for the whole figure, below the axes (a legend on the first axes with old matplotlib).

    ``ncol`` None fits as many columns as the figure's width holds for the longest entry.
    """
    seen: dict[str, Any] = {}
    for ax in axes:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            seen.setdefault(lab, h)
    handles, labels = list(seen.values()), list(seen)
    if ncol is None:
        ncol = legend_columns(fig, labels)
    try:
        fig.legend(handles, labels, loc="outside lower center", ncol=ncol, frameon=False)
    except (ValueError, TypeError, KeyError):  # pragma: no cover - matplotlib < 3.7
        axes[0].legend(handles, labels, loc="best", ncol=ncol)


def legend_columns(fig: Any, labels: Sequence[str], most: int | None = None) -> int:
    """As many legend columns (at most ``most``) as the figure's width holds for the longest of ``labels``."""
    # About 0.075 in per character at the legend's 8 pt, plus the handle and the gap.
    entry = 0.6 + 0.075 * max((len(lab) for lab in labels), default=1)
    return max(1, min(len(labels), most or len(labels), int(fig.get_figwidth() // entry)))


def label_plane(ax: Any, title: str) -> None:
    """An axes of the plane: x and y in metres, the legend below it in as many columns as fit (at most two),
    and its title."""
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    labels = ax.get_legend_handles_labels()[1]
    figure_legend(ax.figure, [ax], ncol=legend_columns(ax.figure, labels, 2))
    ax.set_title(title)


def ticker() -> Any:
    import matplotlib.ticker

    return matplotlib.ticker


def run_color(k: int) -> str:
    return COLORS[k % len(COLORS)]


def run_zorder(k: int, n: int) -> float:
    """The drawing order of run ``k`` of ``n``: the first on top (the main controller is listed first, and a
    baseline that tracks the same path must not hide it), all of them below the reference (4)."""
    return 3.0 + (n - k) / (n + 1)


__all__ = [
    "COLORS",
    "DEFAULT_DPI",
    "DEFAULT_SAMPLING",
    "REFERENCE_STYLE",
    "STYLE",
    "figure_legend",
    "finish",
    "label_plane",
    "load_matplotlib",
    "new_figure",
    "run_color",
    "run_zorder",
    "style",
    "ticker",
]
