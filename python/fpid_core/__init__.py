"""fpid: fuzzy PID controllers for differential-drive trajectory tracking.

The compiled core lives in the private module ``fpid_core._core``; this package is the public API.
"""

from importlib.metadata import PackageNotFoundError, version

from . import fuzzy, optimize, trajectories
from .fuzzy import FIS, MembershipFunction, Rule, Variable, paper_flc, read_fis, write_fis
from .trajectories import Reference
from .robot import Robot, paper_disturbance
from .controllers import PID, FuzzyPID, Kanayama
from .simulate import PopulationCost, Scenario, SimulationResult, evaluate_population, simulate
from .tuning import TuneResult, load_result, tune
from . import recipes
from .recipes import RECIPES, Recipe

try:
    __version__ = version("fpid")
except PackageNotFoundError:  # pragma: no cover - running from a source tree without metadata
    __version__ = "0+unknown"

__all__ = [
    "FIS",
    "FuzzyPID",
    "Kanayama",
    "MembershipFunction",
    "PID",
    "PopulationCost",
    "RECIPES",
    "Recipe",
    "Reference",
    "Robot",
    "Rule",
    "Scenario",
    "SimulationResult",
    "TuneResult",
    "Variable",
    "__version__",
    "evaluate_population",
    "fuzzy",
    "load_result",
    "optimize",
    "paper_disturbance",
    "paper_flc",
    "read_fis",
    "recipes",
    "simulate",
    "trajectories",
    "tune",
    "write_fis",
]
