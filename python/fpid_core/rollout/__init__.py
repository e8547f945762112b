"""The closed loop: one rollout, batches of rollouts on perturbed robots, populations of rollouts as a cost, and
the open-loop bound of a rollout.

Stage 3 of the data flow: reference + robot + controller in, trajectories and metrics out.
"""

from .batch import BatchResult, simulate_batch
from .convergence import halving_time
from .simulate import WINDOWS, PopulationCost, Scenario, SimulationResult, evaluate_population, reference_array, simulate

__all__ = ["WINDOWS", "BatchResult", "halving_time", "simulate_batch", "PopulationCost", "Scenario", "SimulationResult", "evaluate_population", "reference_array", "simulate"]
