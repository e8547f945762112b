"""A GIF of the robot(s) following the path."""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from typing import Any

import numpy as np

from .._io import output_target
from .runs import as_runs, figure_title, longest, run_label
from .theme import DEFAULT_SAMPLING, REFERENCE_STYLE, label_plane, load_matplotlib, new_figure, run_color, style

def _robot_patches(ax: Any, color: str, scale: float) -> dict[str, Any]:
    from matplotlib.patches import Polygon

    wheels = [Polygon(np.zeros((4, 2)), closed=True, facecolor="0.25", edgecolor="none", zorder=6) for _ in range(2)]
    body = Polygon(np.zeros((4, 2)), closed=True, facecolor=color, edgecolor="black", alpha=0.55, lw=0.7, zorder=7)
    nose = Polygon(np.zeros((3, 2)), closed=True, facecolor="white", edgecolor="black", lw=0.6, zorder=8)
    for p in (body, *wheels, nose):
        ax.add_patch(p)
    return {"body": body, "wheels": wheels, "nose": nose, "scale": scale}


def _place(parts: dict[str, Any], x: float, y: float, th: float, dims: Mapping[str, float], half_track: float) -> None:
    s = parts["scale"]
    c, si = math.cos(th), math.sin(th)
    rot = np.array([[c, -si], [si, c]])

    def put(local: np.ndarray) -> np.ndarray:
        return (s * local) @ rot.T + np.array([x, y])

    hl, hw = 0.5 * dims["length"], 0.5 * dims["width"]
    parts["body"].set_xy(put(np.array([[-hl, -hw], [hl, -hw], [hl, hw], [-hl, hw]])))
    tl, tw = 0.5 * dims["tire_length"], 0.5 * dims["tire_width"]
    for side, wheel in zip((1.0, -1.0), parts["wheels"]):  # left wheel at +L in the robot frame
        yc = side * half_track
        wheel.set_xy(put(np.array([[-tl, yc - tw], [tl, yc - tw], [tl, yc + tw], [-tl, yc + tw]])))
    parts["nose"].set_xy(put(np.array([[hl, 0.0], [0.2 * hl, 0.6 * hw], [0.2 * hl, -0.6 * hw]])))


def animate(
    runs: Any,
    path: str | os.PathLike,
    *,
    frames: int = 60,
    fps: float = 15.0,
    robot_scale: float | None = None,
    case: str | None = None,
    sampling: str | None = DEFAULT_SAMPLING,
    title: str | None = None,
    figsize: tuple[float, float] = (4.8, 4.6),
    dpi: float = 80,
    robot_name: str | None = None,
) -> Any:
    """A GIF of the robot(s) following the path: the reference, each robot's trail and its body.

    The robot is drawn with the paper's dimensions (body 0.4 m x 0.2 m, tyres 0.2 m x 0.1 m on the axle
    at ``+-half_track``) times ``robot_scale``, with a triangle pointing along its heading.

    Parameters
    ----------
    runs : SimulationResult, mapping or sequence
        See the module notes; every run gets its own robot and colour.
    path : str or path-like
        The ``.gif`` file written (matplotlib's PillowWriter).
    frames : int, optional
        Frames in the file (>= 1), at samples evenly spread from the first to the last (one frame only:
        the last sample); at most one frame per sample.
    fps : float, optional
        Frames per second of the GIF.
    robot_scale : float, optional
        Size of the drawn robot relative to the paper's dimensions. Default: 1, or smaller on a path
        less than 4 m across, so that the body is at most 10 % of the path's extent (0.5 on the infinity
        path).
    case, sampling, title, figsize, robot_name
        As for :func:`plot_path`.
    dpi : float, optional
        Resolution of the frames. Default 80.

    Returns
    -------
    matplotlib.figure.Figure
        The figure of the last frame.
    """
    from ..paper.published import ROBOT

    if isinstance(frames, bool) or not isinstance(frames, (int, np.integer)) or frames < 1:
        raise ValueError(f"frames must be an integer >= 1, got {frames!r}")
    if not (isinstance(fps, (int, float)) and fps > 0):
        raise ValueError(f"fps must be a number > 0, got {fps!r}")
    if robot_scale is not None and not (isinstance(robot_scale, (int, float)) and robot_scale > 0):
        raise ValueError(f"robot_scale must be a number > 0 or None, got {robot_scale!r}")
    items = as_runs(runs)
    load_matplotlib()
    from matplotlib.animation import PillowWriter

    n = max(np.asarray(r.pose).shape[0] for _, r in items)
    # Distinct samples only: GIF writers merge identical consecutive frames anyway.
    idx = (
        np.unique(np.round(np.linspace(0, n - 1, min(int(frames), n))).astype(int)) if frames > 1 else np.array([n - 1])
    )
    with style():
        fig = new_figure(figsize)
        ax = fig.add_subplot()
        r0 = longest(items)
        rp = np.asarray(r0.reference_pose)
        ax.plot(rp[:, 0], rp[:, 1], **REFERENCE_STYLE)
        allx = np.concatenate([rp[:, 0]] + [np.asarray(r.pose)[:, 0] for _, r in items])
        ally = np.concatenate([rp[:, 1]] + [np.asarray(r.pose)[:, 1] for _, r in items])
        if robot_scale is None:
            robot_scale = min(1.0, 0.1 * max(np.ptp(rp[:, 0]), np.ptp(rp[:, 1]), 1e-9) / ROBOT["length"])
        pad = 0.3 * robot_scale * ROBOT["length"] + 0.05 * max(np.ptp(allx), np.ptp(ally))
        ax.set_xlim(allx.min() - pad, allx.max() + pad)
        ax.set_ylim(ally.min() - pad, ally.max() + pad)
        ax.set_aspect("equal")
        trails, robots = [], []
        for k, (label, r) in enumerate(items):
            (line,) = ax.plot([], [], color=run_color(k), label=run_label(label, r))
            trails.append(line)
            half_track = float(getattr(getattr(r, "robot", None), "half_track", 0.5 * ROBOT["width"]))
            robots.append((_robot_patches(ax, run_color(k), float(robot_scale)), half_track))
        clock = ax.text(
            0.02,
            0.98,
            "",
            transform=ax.transAxes,
            va="top",
            ha="left",
            fontsize=8,
            bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.8, "pad": 1.5},
        )
        label_plane(ax, figure_title("robot following the path", case, [k for k, _ in items], sampling, title,
                                     figsize[0], robot_name))
        output_target(path, "the animation's path")  # the GIF writer opens the path itself
        # matplotlib's stub says fps is an int; PillowWriter only divides by it (frame duration 1000 / fps ms).
        writer = PillowWriter(fps=fps)  # type: ignore[arg-type]
        with writer.saving(fig, os.fspath(path), dpi):
            for i in idx:
                for (label, r), line, (parts, half_track) in zip(items, trails, robots):
                    pose = np.asarray(r.pose)
                    j = min(int(i), pose.shape[0] - 1)
                    line.set_data(pose[: j + 1, 0], pose[: j + 1, 1])
                    x, y, th = pose[j]
                    _place(parts, x, y, th, ROBOT, half_track)
                t = np.asarray(r0.t)
                clock.set_text(f"t = {t[min(int(i), t.size - 1)]:.1f} s")
                writer.grab_frame()
        return fig


__all__ = ["animate"]
