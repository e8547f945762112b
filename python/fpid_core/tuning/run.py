"""One tuning run, fully specified: :class:`Tuning`.

:func:`~fpid_core.tune` and the paper's runner (:func:`fpid_core.paper.experiments.tune_path`) each turn their
arguments into a :class:`Tuning` and run it, so both search the same box with the same driver, cost the same
scenario records, judge a correction on Kanayama's law by the same gate and return a
:class:`~fpid_core.TuneResult` that saves, reloads and re-evaluates alike. What differs between them is only
how the records are made: ``tune`` from its reference argument and the recipe's offset start and drawn
conditions, the paper's runner from its cases, each record with its own cell weights (the paper's cells) and
smoothness.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from ..plant.robot import Robot
from . import fis_tuning
from .checkpoint import Checkpoints
from .conditions import Conditions
from .correction import gated, holding, validation_records
from .cost import staged_cost, staged_smoothness
from .recipes import Recipe
from .records import GAIN_NAMES, build_controller, record_kind, robot_record
from .result import TuneResult
from .staged import tune_staged

__all__ = ["Tuning"]


@dataclasses.dataclass(frozen=True)
class Tuning:
    """A tuning run: what it searches, on which scenarios and robot, with which seed.

    Attributes
    ----------
    recipe : Recipe
        With every override applied (stages, box, cost options).
    records : list of dict
        The scenario records the cost sums (:func:`~fpid_core.tuning.records.scenario_records`), each
        optionally with its own ``cell_weights`` (w_x, w_y, w_theta) and raw ``smoothness``.
    robot : Robot
    controller : dict
        The controller record (``name`` and structure; a Kanayama base as its three gains, not "tuned").
    seed : int
    stage_seeds : sequence of int, optional
        One per stage (None: derived from ``seed``).
    what, tunable
        What of the fuzzy system is searched with the gains (:mod:`.fis_tuning`).
    judge : (Conditions, dict, int), optional
        For a correction on Kanayama's law: the family, the nominal record and the seed whose fresh
        scenarios validate it and whose conditions it must hold after (:mod:`.correction`). None: training
        alone decides.
    """

    recipe: Recipe
    records: list[dict]
    robot: Robot
    controller: dict
    seed: int
    stage_seeds: Sequence[int] | None = None
    what: tuple[str, ...] = ("gains",)
    tunable: Any = None
    judge: tuple[Conditions, dict, int] | None = None

    def run(self, *, threads: int | None = None, show: bool = False, callback: Callable | None = None,
            checkpoints: Checkpoints | None = None, base: Mapping[str, Any] | None = None,
            t_start: float | None = None) -> TuneResult:
        """Search (the recipe's stages, one after the other: a single optimizer run is a one-stage recipe),
        then, for a correction on Kanayama's law, gate the correction.

        ``base``: the law's own tuning (``x``, ``fun``, ``nfev``, ``elapsed``) when it was tuned for this run,
        counted into the result; ``t_start``: when the caller's work began (default now), for ``elapsed``.
        """
        t_start = time.perf_counter() if t_start is None else t_start
        checkpoints = Checkpoints() if checkpoints is None else checkpoints
        rec, ctrl = self.recipe, self.controller
        names = GAIN_NAMES[record_kind(ctrl)]
        template = build_controller(ctrl, np.zeros(len(names)))
        searched = fis_tuning.flc_tunable(self.what, self.tunable, template)
        flc = None if searched is None else searched[0]
        common = {"controller": ctrl, "gain_names": list(names), "recipe": rec.to_record(),
                  "robot": robot_record(self.robot), "seed": self.seed}
        if searched is not None:
            common["fis_tuning"] = fis_tuning.record(self.what, *searched)
        args = (rec, self.records, self.robot, template, common, threads, show, callback, checkpoints, t_start, flc)
        result = tune_staged(*args, seeds=self.stage_seeds)
        if searched is not None:
            result = fis_tuning.with_tuned_fis(result, *searched)
        if ctrl.get("kanayama_base") is not None and result.message != "interrupted":
            result = self._gated(result, template, threads, base)
        return result

    def _gated(self, result: TuneResult, template: Any, threads: int | None,
               base: Mapping[str, Any] | None) -> TuneResult:
        # The structure contains its Kanayama base (every gain zero): the correction passes the gate
        # (tuning.correction) or is dropped.
        validation = hold = None
        if self.judge is not None:
            family, nominal, seed = self.judge
            if family.validation:
                fresh = validation_records(family, nominal, self.robot, seed)  # weighed as the nominal record is
                validation = staged_cost(self.recipe, fresh, self.robot, template, threads,
                                         staged_smoothness(self.recipe, fresh, self.robot))
            hold = holding(family, nominal, self.robot, seed, result.settings["controller"])
        x, fun, verdict = gated(result.cost(threads), result.x, result.fun, validation, hold)
        tuned = {} if base is None else {"fun": base["fun"], "nfev": base["nfev"]}
        changes: dict[str, Any] = {"settings": {**result.settings, "kanayama_base_tuning": {**tuned, **verdict}},
                                   "nfev": result.nfev + (0 if base is None else base["nfev"]) + 1,
                                   "elapsed": result.elapsed + (0.0 if base is None else base["elapsed"])}
        if verdict["correction"] == "dropped":
            changes.update(x=x, fun=fun, history=np.append(result.history, fun))
        return dataclasses.replace(result, **changes)
