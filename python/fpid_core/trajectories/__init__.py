"""Reference trajectories for closed-loop tracking (docs/conventions.md: reference heading and speeds).

Every builder returns a :class:`Reference`: float64 arrays ``t, x, y, theta, v, omega`` sampled on one
time grid, plus the start pose the path suggests.

Conventions
-----------
- Time grids are ``t = k dt`` for ``k = 0..floor(duration / dt)``: the paper's infinity at dt = 0.1 has
  1001 samples.
- Headings are unwrapped (continuous). ``heading="chord"`` is the paper's Eq. 36/39, the angle of the
  chord from the previous sample, with sample 0 taking the chord to sample 1 (the heading-first consistent
  heading); ``heading="tangent"`` is the analytic ``atan2(y', x')``. With ``integration=None`` the paper's
  paths default to ``"chord"``, the generic ones to ``"tangent"``. Heading errors must be wrapped to
  (-pi, pi] by whoever compares headings.
- ``integration=`` (every builder) and :meth:`Reference.consistent`: headings, ``v`` and ``omega`` a robot of
  that integration reading follows exactly by pure feed-forward (docs/conventions.md, "Three readings, and
  consistent references"). Circle, line, Lissajous, waypoints and samples default to ``"heading_first"``,
  the default robot's; the paper's infinity and star to None, their published samples.
- With ``integration=None``, ``v`` and ``omega`` are analytic for built-in paths and the spline of
  :func:`from_waypoints`, finite differences for :func:`from_samples`.
- Start poses: :data:`NOMINAL_START` (nominal runs) and :data:`ROBUST_START` (robustness runs), e.g.
  ``star(initial_pose=ROBUST_START["star"])``.
"""

from collections.abc import Callable

from .. import _names

from .paths import HEADINGS, NOMINAL_START, ROBUST_START, circle, infinity, line, lissajous, star
from .reference import COLUMNS, Reference
from .spline import CubicSpline
from .user import from_samples, from_waypoints, read_sample_columns

#: Every path kind a configuration or a study names, and the builder that makes it from keywords; the one list
#: the CLI, the study specs and their help read. "samples" (a file of samples) is built by
#: :func:`from_samples` from the file's columns, so it is listed apart in :data:`PATH_KINDS`.
PATH_BUILDERS: dict[str, Callable[..., Reference]] = {
    "infinity": infinity,
    "star": star,
    "circle": circle,
    "line": line,
    "lissajous": lissajous,
    "waypoints": from_waypoints,
}
#: The path kinds by name: the builders' and "samples".
PATH_KINDS = (*PATH_BUILDERS, "samples")

__all__ = [
    "COLUMNS",
    "HEADINGS",
    "NOMINAL_START",
    "PATH_BUILDERS",
    "PATH_KINDS",
    "ROBUST_START",
    "CubicSpline",
    "Reference",
    "circle",
    "from_samples",
    "from_waypoints",
    "infinity",
    "line",
    "lissajous",
    "read_sample_columns",
    "star",
]
__getattr__ = _names.renamed_attributes(__name__, {"PAPER_START": "NOMINAL_START"})


def __dir__() -> list[str]:
    """The public names, those of ``__all__`` (what tab completion offers)."""
    return list(__all__)
