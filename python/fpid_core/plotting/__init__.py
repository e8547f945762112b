"""The paper's figures from simulation results: paths, responses, wheel speeds, errors, convergence, FLC surfaces.

matplotlib (a dependency of fpid) is imported only when a function here is called. When
there is no display the Agg backend is selected, and every figure is a plain
:class:`matplotlib.figure.Figure` (not registered with pyplot), so scripts and tests never leak figures or
need a GUI; in a notebook the returned figure displays as usual.

Every figure function returns the Figure and, given ``path``, also saves it (the format follows the
extension; PNG at ``dpi``, default 150). One style (:data:`STYLE`) applies to all of them.

Runs
----
Where a function takes ``runs`` it accepts one :class:`fpid_core.SimulationResult`, a mapping
``{label: SimulationResult}`` (overlaid, in order) or a sequence of results. Labels such as
``"fuzzy_pid"`` are shown by their display names (:data:`CONTROLLER_NAMES`, owned by
:mod:`fpid_core.report.labels`), with the time a diverged run stopped. The reference drawn is the
``reference_pose`` of the longest run (the runs are expected to share one reference).

Sampling
--------
The centroid of the fuzzy controllers is computed on sampled output points; figures name the sampling in
their title (``sampling="linspace 101"`` by default, MATLAB's ``evalfis``; pass e.g. ``"midpoint 101"``
when the runs used fuzzylite's, or None to leave it out).

Modules
-------
- :mod:`~fpid_core.plotting.theme`: the one style (:data:`STYLE`, :data:`COLORS`), how a figure is made and saved;
- :mod:`~fpid_core.plotting.runs`: the runs a figure is given, their display names and the titles;
- :mod:`~fpid_core.plotting.stacked`: rows of time plots with one legend and an optional detail column;
- :mod:`~fpid_core.plotting.trajectories`: :func:`plot_path`, :func:`plot_states`, :func:`plot_wheels`,
  :func:`plot_errors`;
- :mod:`~fpid_core.plotting.convergence`: :func:`plot_convergence`;
- :mod:`~fpid_core.plotting.surface`: :func:`surface_grid`, :func:`plot_surface`;
- :mod:`~fpid_core.plotting.animation`: :func:`animate`;
- :mod:`~fpid_core.plotting.figures`: :func:`figure_set`, :func:`distinct_histories`.
"""

from __future__ import annotations

from ..report.labels import CASE_NAMES, CONTROLLER_NAMES
from .animation import animate
from .convergence import plot_convergence
from .figures import distinct_histories, figure_set
from .theme import COLORS, DEFAULT_SAMPLING, REFERENCE_STYLE, STYLE, style
from .surface import plot_surface, surface_grid
from .trajectories import plot_errors, plot_path, plot_states, plot_wheels

__all__ = [
    "CASE_NAMES",
    "COLORS",
    "CONTROLLER_NAMES",
    "DEFAULT_SAMPLING",
    "REFERENCE_STYLE",
    "STYLE",
    "animate",
    "distinct_histories",
    "figure_set",
    "plot_convergence",
    "plot_errors",
    "plot_path",
    "plot_states",
    "plot_surface",
    "plot_wheels",
    "style",
    "surface_grid",
]


def __dir__() -> list[str]:
    """The public names, those of ``__all__`` (what tab completion offers)."""
    return list(__all__)
