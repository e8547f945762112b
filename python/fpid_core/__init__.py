"""fpid: fuzzy PID controllers for differential-drive trajectory tracking.

The compiled core lives in the private module ``fpid_core._core``; this package is the public API.
"""

from importlib.metadata import PackageNotFoundError, version

from . import fuzzy, optimize, trajectories
from .fuzzy import FIS, MembershipFunction, Rule, Variable, paper_flc, read_fis, write_fis
from .trajectories import Reference

try:
    __version__ = version("fpid")
except PackageNotFoundError:  # pragma: no cover - running from a source tree without metadata
    __version__ = "0+unknown"

__all__ = [
    "FIS",
    "MembershipFunction",
    "Rule",
    "Reference",
    "Variable",
    "__version__",
    "fuzzy",
    "optimize",
    "paper_flc",
    "read_fis",
    "trajectories",
    "write_fis",
]
