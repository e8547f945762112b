"""The paper's figure set for one case, written to a folder."""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Any, TypedDict

import numpy as np

from .animation import animate
from .convergence import as_histories, plot_convergence
from .theme import DEFAULT_SAMPLING
from .trajectories import plot_errors, plot_path, plot_states, plot_wheels

def distinct_histories(by_case: Mapping[str, Any]) -> dict[str, Any]:
    """The cost histories of each case, None where they repeat those of an earlier case.

    A robustness case simulates the gains tuned for its path, so it carries the very histories of the
    nominal case; passing these on to :func:`figure_set` writes one convergence figure per tuning run
    instead of identical copies.

    Parameters
    ----------
    by_case : mapping
        ``{case: histories or None}``, in the order the figures are written; histories as for
        :func:`plot_convergence`.

    Returns
    -------
    dict
        ``{case: histories or None}`` with the same keys.
    """
    seen: list[list[tuple[str, np.ndarray]]] = []
    out: dict[str, Any] = {}
    for case, h in by_case.items():
        if h is None:
            out[case] = None
            continue
        items = as_histories(h)
        repeat = any(
            [a for a, _ in items] == [b for b, _ in other]
            and all(x.shape == y.shape and np.array_equal(x, y, equal_nan=True) for (_, x), (_, y) in zip(items, other))
            for other in seen
        )
        out[case] = None if repeat else h
        if not repeat:
            seen.append(items)
    return out


def _relabel(obj: Any, labels: Mapping[str, str] | None) -> Any:
    """``obj`` with the keys of a ``{label: ...}`` mapping replaced by ``labels[label]`` where given."""
    if not labels or not isinstance(obj, Mapping) or "history" in obj:
        return obj
    return {labels.get(str(k), k): v for k, v in obj.items()}


class _Named(TypedDict):
    """What every figure of a set names in its title."""

    case: str
    sampling: str | None
    robot_name: str | None


def figure_set(
    runs: Any,
    folder: str | os.PathLike,
    *,
    case: str,
    histories: Any = None,
    sampling: str | None = DEFAULT_SAMPLING,
    window: str | None = "after_first_update",
    dpi: float | None = None,
    fmt: str = "png",
    gif_frames: int | None = None,
    stages: Any = None,
    limits: Any = None,
    labels: Mapping[str, str] | None = None,
    reference: Any = None,
    cost: str | None = None,
    xaxis: str = "generation",
    robot_name: str | None = None,
) -> dict[str, str]:
    """Write the paper's figure set for one case: path, responses, wheel speeds, errors (and convergence).

    Parameters
    ----------
    runs : SimulationResult, mapping or sequence
        The controllers to overlay.
    folder : str or path-like
        Created if missing. Files are named ``<case>_<figure>.<fmt>``.
    case : str
        The case, for titles and file names.
    histories : optional
        Cost histories for :func:`plot_convergence`; no convergence figure when None. The histories belong
        to a tuning run, not to a case: pass them with one case only (e.g. the nominal case) and None with
        the cases that reuse its gains, such as the robustness cases. :func:`distinct_histories` does that
        for a mapping ``{case: histories}``.
    sampling, window, dpi
        As for the figure functions.
    fmt : str, optional
        File extension, default "png".
    gif_frames : int, optional
        Also write ``<case>_robot.gif`` (:func:`animate`) with this many frames. Default None: no GIF.
    stages : optional
        Where the optimizer stage changed, per controller; see :func:`plot_convergence`.
    limits : optional
        Wheel speed [m/s] and acceleration [m/s^2] limits; see :func:`plot_wheels`.
    labels : mapping, optional
        ``{key: name shown}`` for the keys of ``runs``, ``histories`` and ``stages``, replacing the
        built-in display names (:data:`CONTROLLER_NAMES`).
    reference : Reference, optional
        Drawn on the path figure instead of the runs' reference, with its waypoints if it has them.
    cost, xaxis : optional
        What the tuning cost is and what one history entry is; see :func:`plot_convergence`.
    robot_name : str, optional
        The robot the runs ran on, named in every title after the case.

    Returns
    -------
    dict
        ``{"path", "states", "wheels", "errors"[, "convergence"][, "robot"]}`` -> file written.
    """
    folder = os.fspath(folder)
    os.makedirs(folder, exist_ok=True)
    out: dict[str, str] = {}
    runs, histories, stages = (_relabel(x, labels) for x in (runs, histories, stages))

    def name(what: str) -> str:  # one of FIGURES
        out[what] = os.path.join(folder, f"{case}_{what}.{fmt}")
        return out[what]

    named = _Named(case=case, sampling=sampling, robot_name=robot_name)
    plot_path(runs, **named, reference=reference, path=name("path"), dpi=dpi)
    plot_states(runs, **named, path=name("states"), dpi=dpi)
    plot_wheels(runs, **named, limits=limits, path=name("wheels"), dpi=dpi)
    plot_errors(runs, **named, window=window, path=name("errors"), dpi=dpi)
    if histories is not None:
        plot_convergence(histories, **named, stages=stages, cost=cost, xaxis=xaxis, path=name("convergence"),
                         dpi=dpi)  # fmt: skip
    if gif_frames is not None:
        out["robot"] = os.path.join(folder, f"{case}_robot.gif")
        animate(runs, out["robot"], frames=gif_frames, **named)
    return out


#: The figures of :func:`figure_set`, as ``<case>_<figure>.png`` (the robot animation as ``.gif``).
FIGURES = ("path", "states", "wheels", "errors", "convergence", "robot")

__all__ = ["FIGURES", "distinct_histories", "figure_set"]
