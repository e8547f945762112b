"""The closed loop: one rollout, batches of rollouts on perturbed robots, populations of rollouts as a cost, and
the open-loop bound of a rollout.

Stage 3 of the data flow: reference + robot + controller in, trajectories and metrics out.
"""

from .batch import BatchResult, simulate_batch
from .convergence import halving_time
from .simulate import (LOST_COMMAND_FACTOR, LOST_COMMAND_SHARE, LOST_DISTANCE, WINDOWS, PopulationCost, PopulationOutcome,
                       Scenario, SimulationResult, evaluate_population, reference_array, simulate)

__all__ = ["LOST_COMMAND_FACTOR", "LOST_COMMAND_SHARE", "LOST_DISTANCE", "WINDOWS", "BatchResult", "halving_time",
           "simulate_batch",
           "PopulationCost", "PopulationOutcome", "Scenario", "SimulationResult", "evaluate_population",
           "reference_array", "simulate"]


def __dir__() -> list[str]:
    """The public names, those of ``__all__`` (what tab completion offers)."""
    return list(__all__)
