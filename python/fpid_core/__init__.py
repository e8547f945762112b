"""fpid: fuzzy PID controllers for differential-drive trajectory tracking.

The compiled core lives in the private module ``fpid_core._core``; this package is the public API. Its
sub-packages follow the data flow: :mod:`.trajectories` and :mod:`.fuzzy` (inputs), :mod:`.plant` (the
robot), :mod:`.control` (controllers), :mod:`.rollout` (closed loop, costs), :mod:`.optimize`,
:mod:`.tuning`, :mod:`.paper` (the paper's numbers and experiments), :mod:`.report`, :mod:`.plotting`,
:mod:`.cli`.
"""

import sys as _sys

from . import _compat, _names, fuzzy, optimize, trajectories
from ._limits import Limits, current_limits, override_limits
from ._version import __version__
from .control import PID, FuzzyPID, Kanayama
from .fuzzy import (
    FIS,
    FISTree,
    LowerMF,
    MembershipFunction,
    Rule,
    Type2FIS,
    Variable,
    paper_flc,
    read_fis,
    read_system,
    write_fis,
    write_system,
)
from .plant import Robot, wheel_sine_disturbance
from .rollout import BatchResult, PopulationCost, Scenario, SimulationResult, evaluate_population, simulate, simulate_batch
from .trajectories import Reference
from .tuning import RECIPES, FitResult, Recipe, TuneResult, fit, load_result, recipes, tune

# `fpid_core.recipes` is public (the recipe catalogue); its module lives in the tuning stage.
_sys.modules.setdefault(__name__ + ".recipes", recipes)
_compat.install()

__all__ = [
    "BatchResult",
    "FIS",
    "FISTree",
    "FitResult",
    "FuzzyPID",
    "Kanayama",
    "Limits",
    "LowerMF",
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
    "Type2FIS",
    "Variable",
    "__version__",
    "current_limits",
    "evaluate_population",
    "fit",
    "fuzzy",
    "load_result",
    "optimize",
    "override_limits",
    "paper_flc",
    "read_fis",
    "read_system",
    "recipes",
    "simulate",
    "simulate_batch",
    "trajectories",
    "tune",
    "wheel_sine_disturbance",
    "write_fis",
    "write_system",
]
__getattr__ = _names.renamed_attributes(__name__, {"paper_disturbance": "wheel_sine_disturbance"})


def __dir__() -> list[str]:
    """The public names, those of ``__all__`` (what tab completion offers)."""
    return list(__all__)
