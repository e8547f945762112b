"""The closed loop: one rollout, populations of rollouts as a cost, and the open-loop bound of a rollout.

Stage 3 of the data flow: reference + robot + controller in, trajectories and metrics out.
"""

from .simulate import WINDOWS, PopulationCost, Scenario, SimulationResult, evaluate_population, reference_array, simulate

__all__ = ["WINDOWS", "PopulationCost", "Scenario", "SimulationResult", "evaluate_population", "reference_array", "simulate"]
