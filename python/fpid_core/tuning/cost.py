"""The cost a tuning run minimises: one :class:`~fpid_core.PopulationCost` per scenario summed in a
:class:`CostSum`, and the same cost rebuilt from a saved result's settings (a result saved before every run was
staged holds one population cost over every scenario).

:func:`scenario_costs` is the staged cost of :func:`~fpid_core.tuning.tune` and of the paper's experiments
alike: each scenario its own cell weights and smoothness, the parts summed in the order given.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from .. import _names
from .._schema import CostOptions
from ..plant.robot import Robot
from ..rollout.simulate import PopulationCost, Scenario
from . import recipes as _recipes
from .container import real_of
from .recipes import Recipe
from .parametrization import SearchBox, expand_rows
from .records import build_controller, core_scenario, robot_from_record, scenarios_from_records


def scenario_costs(scenarios: Sequence[Scenario], robot: Robot | None, controller: Any, *,
                   weights: Sequence[Sequence[float]], smoothness: Sequence[float], threads: int | None = None,
                   **options: Any) -> CostSum:
    """The sum of one population cost per scenario, in order.

    Parameters
    ----------
    scenarios : sequence of Scenario
    robot : Robot or None
    controller : Controller
        The structure every candidate's gains are put into.
    weights : sequence of (w_x, w_y, w_theta)
        The cell weights of each scenario (e.g. the paper-ratio weights ``1 / paper cell`` times a per-cell
        extra weight).
    smoothness : sequence of float
        The raw total-variation weight of each scenario.
    threads : int or None
    **options
        ``window``, ``effort``, ``divergence_cost``, ``runaway_bound``, ``cell_scale``, ``tunable``: as for
        :class:`~fpid_core.PopulationCost`, the same for every scenario.
    """
    if not len(scenarios) == len(weights) == len(smoothness):
        raise ValueError("scenarios, weights and smoothness must have one entry per scenario")
    return CostSum([
        PopulationCost(sc, robot, controller=controller, weights=tuple(w), smoothness=sm, threads=threads, **options)
        for sc, w, sm in zip(scenarios, weights, smoothness)
    ])


def _recipe_options(rec: Recipe) -> dict:
    # The cost options every scenario of a run shares, as the one schema lists them.
    return CostOptions.of(rec).keywords(CostOptions.PER_RUN)


def staged_smoothness(rec: Recipe, records: list, robot: Robot) -> list[float]:
    """Each scenario's raw smoothness weight: the record's own ``smoothness`` where it has one (the paper's
    runner gives each case its own), else the recipe's, in units of the scenario's reference total variation
    (counted from rest) when its ``smoothness_units`` say so."""
    out = []
    for r in records:
        if r.get("smoothness") is not None:
            out.append(float(r["smoothness"]))
        elif rec.smoothness_units != "reference_tv":
            out.append(rec.smoothness)
        else:
            ref = r["reference"]
            tv = _recipes.reference_total_variation(*robot.body_to_wheels(ref["v"], ref["omega"]))
            out.append(rec.smoothness / tv)
    return out


def cell_weights(weights: Sequence[float], records: list) -> list[tuple[float, ...]]:
    """Each scenario's (w_x, w_y, w_theta): the record's own ``cell_weights`` where it has them (the paper's
    runner weighs each case by its published cells), else ``weights`` (the recipe's)."""
    return [tuple(weights if r.get("cell_weights") is None else r["cell_weights"]) for r in records]


def staged_cost(rec: Recipe, records: list, robot: Robot, template: Any, threads: int | None,
                smoothness: Sequence[float], tunable: Any = None) -> CostSum:
    """The cost of a staged run: one part per scenario record, with its cell weights."""
    return scenario_costs([core_scenario(r) for r in records], robot, template, weights=cell_weights(rec.weights, records),
                          smoothness=smoothness, threads=threads, cell_scale=rec.cell_scale, tunable=tunable,
                          **_recipe_options(rec))


def cost_record(cost: PopulationCost, smoothness: Any) -> dict:
    """The cost options a result stores (``smoothness``: one number, or a list for a staged run)."""
    return {
        "window": cost.window,
        "weights": list(cost.weights),
        "smoothness": smoothness,
        "effort": cost.effort,
        "divergence_cost": cost.divergence_cost,
        "runaway_bound": cost.runaway_bound,
        "lost_cost": cost.lost_cost,
    }


def cost_from_settings(settings: dict, threads: int | None) -> PopulationCost | CostSum:
    """The cost of a stored run, rebuilt from its settings: ``cost(result.x[None])[0] == result.fun``."""
    c = settings["cost"]
    template = build_controller(settings["controller"], np.zeros(len(settings["gain_names"])))
    scenarios = scenarios_from_records(settings["scenarios"])
    robot = robot_from_record(settings["robot"])
    options = dict(
        window=_names.current("window", c["window"], warn=False),  # a 0.1 file says "paper"
        effort=c["effort"],
        divergence_cost=real_of(c["divergence_cost"], "divergence_cost"),
        runaway_bound=c["runaway_bound"],
        # A result saved before lost paths were costed gave them their ordinary cost.
        lost_cost=None if c.get("lost_cost") is None else real_of(c["lost_cost"], "lost_cost"),
    )
    if isinstance(c["smoothness"], list):  # a staged run: one part per scenario, each its own smoothness
        return scenario_costs(scenarios, robot, template, weights=cell_weights(c["weights"], settings["scenarios"]),
                              smoothness=c["smoothness"], threads=threads, cell_scale=c["cell_scale"], **options)
    return PopulationCost(scenarios, robot, controller=template, weights=tuple(c["weights"]),
                          smoothness=c["smoothness"], threads=threads, **options)


class CostSum:
    """The sum of several population costs (each a callable on gain rows), e.g. one per scenario.

    Parameters
    ----------
    parts : sequence of callable
        ``part(gains) -> costs``, e.g. :class:`~fpid_core.PopulationCost` objects.
    """

    def __init__(self, parts: Sequence[Callable[[np.ndarray], np.ndarray]]) -> None:
        if not parts:
            raise ValueError("parts must not be empty")
        self.parts = list(parts)

    def __call__(self, gains: Any) -> np.ndarray:
        """Costs of the rows of ``gains``: the parts' costs, summed in order."""
        total = self.parts[0](gains)
        for p in self.parts[1:]:
            total = total + p(gains)
        return total

    def searched(self, kind: str, parametrization: str, box: SearchBox,
                 n_fis: int = 0) -> Callable[[np.ndarray], np.ndarray]:
        """The cost as a function of the searched coordinates of ``box`` (rows; the last ``n_fis`` a fuzzy
        system's)."""

        def cost(z: np.ndarray) -> np.ndarray:
            return self(expand_rows(kind, parametrization, box.params(z), n_fis))

        return cost
