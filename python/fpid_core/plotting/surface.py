"""The control surface of a FIS over two of its inputs: the grid, and the 3-D surface and contour figure."""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any

import numpy as np

from .theme import STYLE, finish, new_figure, style, ticker

#: Titles of the built-in systems, whose ``name`` is an identifier; a name the user set is shown as it is.
_FIS_TITLES: dict[str, str] = {"paper_flc": "Paper FLC (Table 1)"}
#: Axis labels of their variables (the paper's inputs and output are scaled to [-1, 1], without unit).
_FIS_AXES: dict[str, dict[str, str]] = {
    "paper_flc": {"E": "E (scaled error)", "CE": "CE (scaled change of error)", "u": "u (FLC output)"}
}


def surface_grid(
    fis: Any,
    *,
    inputs: tuple[int, int] = (0, 1),
    output: int = 0,
    resolution: int = 41,
    fixed: Sequence[float] | None = None,
    samples: int = 101,
    sampling: str = "linspace",
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The control surface of a FIS on a grid over two of its inputs.

    Parameters
    ----------
    fis : fpid_core.FIS
    inputs : (int, int), optional
        Indices of the inputs on the two axes. Default (0, 1).
    output : int, optional
        Index of the output shown.
    resolution : int, optional
        Grid points per axis (>= 2), evenly spaced over each input's range, endpoints included.
    fixed : sequence of float, optional
        Values of all inputs (one per input; those on the axes are ignored). Default the middle of each
        input's range.
    samples, sampling : optional
        Centroid sampling, as :meth:`FIS.evaluate`.

    Returns
    -------
    X, Y, Z : ndarray, shape (resolution, resolution)
        ``X[i, j]`` is input ``inputs[0]``, ``Y[i, j]`` input ``inputs[1]`` (``np.meshgrid`` order) and ``Z``
        the output there.
    """
    n_in = getattr(fis, "n_inputs", None)
    if n_in is None or not hasattr(fis, "evaluate"):
        raise TypeError(f"fis must be a fpid_core.FIS, got {type(fis).__name__}")
    if n_in < 2:
        raise ValueError(f"a control surface needs a FIS with at least 2 inputs, got {n_in}")
    try:
        a, b = (int(i) for i in inputs)
    except (TypeError, ValueError):
        raise TypeError(f"inputs must be two input indices, got {inputs!r}") from None
    if not (0 <= a < n_in and 0 <= b < n_in and a != b):
        raise ValueError(f"inputs must be two different indices in [0, {n_in}), got {inputs!r}")
    if not (isinstance(output, (int, np.integer)) and 0 <= output < fis.n_outputs):
        raise ValueError(f"output must be an index in [0, {fis.n_outputs}), got {output!r}")
    if isinstance(resolution, bool) or not isinstance(resolution, (int, np.integer)) or resolution < 2:
        raise ValueError(f"resolution must be an integer >= 2, got {resolution!r}")
    ranges = [v.range for v in fis.inputs]
    base = np.array([0.5 * (lo + hi) for lo, hi in ranges]) if fixed is None else np.asarray(fixed, dtype=float)
    if base.shape != (n_in,):
        raise ValueError(f"fixed must hold one value per input ({n_in}), got shape {base.shape}")
    ga = np.linspace(ranges[a][0], ranges[a][1], resolution)
    gb = np.linspace(ranges[b][0], ranges[b][1], resolution)
    X, Y = np.meshgrid(ga, gb)
    pts = np.tile(base, (X.size, 1))
    pts[:, a] = X.ravel()
    pts[:, b] = Y.ravel()
    z = np.asarray(fis.evaluate(pts, samples=samples, sampling=sampling), dtype=float)
    if z.ndim == 2:
        z = z[:, output]
    return X, Y, z.reshape(X.shape)


def plot_surface(
    fis: Any,
    *,
    kind: str = "both",
    inputs: tuple[int, int] = (0, 1),
    output: int = 0,
    resolution: int = 41,
    fixed: Sequence[float] | None = None,
    samples: int = 101,
    sampling: str = "linspace",
    title: str | None = None,
    figsize: tuple[float, float] | None = None,
    path: str | os.PathLike | None = None,
    dpi: float | None = None,
) -> Any:
    """The control surface of any FIS: a 3-D surface, a filled contour map, or both side by side.

    Parameters
    ----------
    kind : {"surface", "contour", "both"}, optional
        Default "both".
    fis, inputs, output, resolution, fixed, samples, sampling
        See :func:`surface_grid`.
    title, figsize, path, dpi
        As for :func:`plot_path`; the default title names the system and the sampling.

    Returns
    -------
    matplotlib.figure.Figure
    """
    if kind not in ("surface", "contour", "both"):
        raise ValueError(f"kind must be 'surface', 'contour' or 'both', got {kind!r}")
    X, Y, Z = surface_grid(
        fis, inputs=inputs, output=output, resolution=resolution, fixed=fixed, samples=samples, sampling=sampling
    )
    a, b = inputs
    xa, xb, out = fis.inputs[a], fis.inputs[b], fis.outputs[output]
    if figsize is None:
        figsize = (9.6, 4.2) if kind == "both" else (5.2, 4.4)
    if title is None:
        title = _title(fis, inputs, output, samples, sampling)
    names = _FIS_AXES.get(fis.name, {})

    def axis_name(variable: str) -> str:
        return names.get(variable, variable)

    with style():
        fig = new_figure(figsize)
        panels = ["surface", "contour"] if kind == "both" else [kind]
        # Mamdani outputs stay inside their range, a natural common scale; Sugeno outputs need not.
        zlo, zhi = out.range if fis.type == "mamdani" else (float(np.min(Z)), float(np.max(Z)))
        if not zhi > zlo:
            zlo, zhi = zlo - 0.5, zhi + 0.5
        levels = np.linspace(zlo, zhi, 21)
        for k, p in enumerate(panels, start=1):
            if p == "surface":
                ax = fig.add_subplot(1, len(panels), k, projection="3d")
                surf = ax.plot_surface(
                    X,
                    Y,
                    Z,
                    cmap=STYLE["image.cmap"],
                    vmin=zlo,
                    vmax=zhi,
                    rstride=1,
                    cstride=1,
                    # Grid lines help read a coarse surface; on a fine one they merge into dark streaks.
                    linewidth=0.2 if resolution <= 45 else 0.0,
                    edgecolor=(0, 0, 0, 0.15) if resolution <= 45 else "none",
                    antialiased=resolution <= 45,
                )
                ax.set_zlim(zlo, zhi)
                # Short names on the 3-D axes: long labels there are drawn across the tick labels.
                ax.set_zlabel(out.name, labelpad=2)
                ax.view_init(elev=28, azim=-45)
                for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
                    axis.set_major_locator(ticker().MaxNLocator(5))
                ax.set_box_aspect(None, zoom=0.9)
            else:
                ax = fig.add_subplot(1, len(panels), k)
                surf = ax.contourf(X, Y, Z, levels=levels, cmap=STYLE["image.cmap"])
                ax.contour(X, Y, Z, levels=levels[::2], colors="k", linewidths=0.4, alpha=0.5)
                ax.set_box_aspect(1)  # square whatever the units of the two inputs
                ax.grid(False)
                fig.colorbar(surf, ax=ax, shrink=0.85, label=axis_name(out.name))
            flat = p == "contour"
            ax.set_xlabel(axis_name(xa.name) if flat else xa.name)
            ax.set_ylabel(axis_name(xb.name) if flat else xb.name)
        fig.suptitle(title)
        return finish(fig, path, dpi)


def _title(fis: Any, inputs: tuple[int, int], output: int, samples: int, sampling: str) -> str:
    """The system, the output against the two inputs, the defuzzification and what is held fixed."""
    (a, b), out = inputs, fis.outputs[output]
    title = f"{_FIS_TITLES.get(fis.name, fis.name)}: output {out.name} vs {fis.inputs[a].name}, {fis.inputs[b].name}"
    method = fis.output_defuzz[output]  # the plotted output's own (a hybrid system's outputs differ)
    if method not in ("wtaver", "wtsum"):
        title += f"\n{method} on {sampling} {out.samples or samples}"
    others = [v.name for k, v in enumerate(fis.inputs) if k not in (a, b)]
    if others:
        title += "; " + ", ".join(others) + " held fixed"
    return title


__all__ = ["plot_surface", "surface_grid"]
