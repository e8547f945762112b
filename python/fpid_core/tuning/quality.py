"""The quality check after tuning: does the result diverge, lose the path, saturate, chatter, or track clearly
worse than a small Kanayama baseline tuned on the same scenarios? Each finding is one sentence, issued as a
``UserWarning`` and kept in ``result.warnings``."""

from __future__ import annotations

import dataclasses
import warnings as _warnings
from typing import Any

import math

from ..rollout.convergence import halving_time
from ..rollout.simulate import LOST_COMMAND_FACTOR, LOST_COMMAND_SHARE, LOST_DISTANCE, simulate
from . import recipes as _recipes
from .conditions import is_drawn
from .recipes import Recipe
from .records import record_kind
from .result import TuneResult

#: The baseline's budget: a few hundred cheap Kanayama rollouts, enough for its 3 gains.
BASELINE_RECIPE = Recipe(
    name="baseline",
    description="Kanayama baseline of the quality check: firefly 10 x 15 on normalised distances",
    stages=({"optimizer": "firefly", "n": 10, "generations": 15, "normalized_distance": True},),
    divergence_cost=1e9,
    runaway_bound=1e3,
)
#: Warn when the tuned controller's ``mse_path`` (``mse_x + mse_y + mse_theta`` on the recipe's window,
#: summed over the tuning scenarios with their weights) exceeds ``WORSE_FACTOR`` times the baseline's plus
#: ``WORSE_FLOOR`` (1 mm RMS per cell: below it both track so well that the ratio means nothing).
WORSE_FACTOR, WORSE_FLOOR = 2.0, 1e-6
#: Warn when a scenario's commands sit at the wheel-speed limit in more than this share of its samples.
SATURATION_SHARE = 0.05
#: Warn when the commands' total variation (from rest, strict window) exceeds ``CHATTER_K`` times the
#: reference wheel speeds' own: a start off the path legitimately adds a few times the reference's on a slow
#: path (3.4 x on the paper's infinity from its 1.2 rad heading error), a badly tuned controller 100-200 x.
CHATTER_K = 5.0
#: The offset of the convergence check: a start this far beside the path [m] ...
CONVERGENCE_OFFSET = 0.05
#: ... must lose half its effect within this share of the reference's duration, but never less than
#: ``CONVERGENCE_FLOOR_S`` nor more than ``CONVERGENCE_LIMIT_S``: Kanayama's law and the coupled fuzzy PID take
#: 1-2.5 s on the paper's paths, fpid 0.2's fuzzy PID more than 100 s.
CONVERGENCE_SHARE, CONVERGENCE_FLOOR_S, CONVERGENCE_LIMIT_S = 0.25, 3.0, 10.0


def _robot(scenario: Any, robot: Any) -> Any:
    return robot if scenario.robot is None else scenario.robot


def _mse_path(scenarios: list, sims: list, window: str) -> float:
    # The paper's metric, mse_x + mse_y + mse_theta, summed over the scenarios with their weights: the cost
    # the baseline is tuned on, whatever the recipe's own cost is.
    return float(sum(sc.weight * sim.metrics[window]["mse_path"] for sc, sim in zip(scenarios, sims)))


def lost_reason(sim: Any) -> str:
    """Why a lost, not diverged rollout (of :func:`~fpid_core.simulate` with the default thresholds) is lost: how far
    its position error grew, and its runaway commands, whichever count."""
    m = sim.metrics["all_samples"]
    grown = m["max_position_error"] - math.hypot(sim.error[0, 0], sim.error[0, 1])
    why = []
    if grown > LOST_DISTANCE:
        why.append(f"its position error reaches {m['max_position_error']:.3g} m, {grown:.3g} m above the start's "
                   f"(> {LOST_DISTANCE:g} m)")
    if m["over_limit_commands"] > LOST_COMMAND_SHARE * m["samples"]:
        why.append(f"{m['over_limit_commands'] / m['samples']:.0%} of its commands exceed {LOST_COMMAND_FACTOR:g} x "
                   f"the wheel-speed limit (peak {m['max_wheel_speed']:.3g} m/s)")
    return " and ".join(why)


def quality_warnings(result: TuneResult, rec: Recipe, threads: Any) -> list[str]:
    """The result's problems, one sentence each: divergence, a lost path, saturation, chatter, slow convergence
    from a start beside the path (:func:`~fpid_core.rollout.halving_time` on the first scenario), worse than the
    baseline. A scenario drawn from a randomised family is judged for divergence and a lost path only."""
    from .tuner import tune

    rob, scenarios, ctrl = result.robot(), result.scenarios(), result.controller()
    window = rec.window
    name = record_kind(result.settings["controller"])
    sims = [simulate(s.reference, ctrl, _robot(s, rob), s.initial_pose, s.disturbance) for s in scenarios]
    out = []
    for s, sim in zip(scenarios, sims):
        label = s.reference.name
        if sim.diverged:
            out.append(f"{name} diverged on {label!r} at sample {sim.diverged_at}")
            continue
        if sim.lost:
            out.append(f"{name} loses the path on {label!r}: {lost_reason(sim)}")
        if is_drawn(label):
            continue
        m = sim.metrics[window]
        if rob.wheel_speed_limit is not None and m["saturated_fraction"] > SATURATION_SHARE:
            out.append(
                f"{name} saturates on {label!r}: the commands sit at the wheel-speed limit in "
                f"{m['saturated_fraction']:.0%} of the samples (> {SATURATION_SHARE:.0%})"
            )
        tv_ref = _recipes.reference_total_variation(*rob.body_to_wheels(s.reference.v, s.reference.omega))
        tv = sim.metrics["all_samples"]["total_variation"]  # counted from rest, as tv_ref
        if tv > CHATTER_K * tv_ref:
            out.append(
                f"{name} chatters on {label!r}: the commands' total variation is "
                f"{tv / tv_ref:.3g} x the reference wheel speeds' own (> {CHATTER_K:g} x)"
            )
    first = scenarios[0]
    if not sims[0].diverged:
        share = CONVERGENCE_SHARE * float(first.reference.t[-1] - first.reference.t[0])
        limit = min(CONVERGENCE_LIMIT_S, max(CONVERGENCE_FLOOR_S, share))
        t_half = halving_time(first.reference, ctrl, _robot(first, rob), lateral=CONVERGENCE_OFFSET)
        if not t_half <= limit:
            how = "does not converge" if t_half == float("inf") else f"converges slowly ({t_half:.3g} s)"
            out.append(
                f"{name} {how} from a start {100 * CONVERGENCE_OFFSET:g} cm beside {first.reference.name!r}: "
                f"the offset's effect should halve within {limit:.3g} s; try anti_windup='clamping' and a "
                f"lateral_gain > 0 (recipe='default')"
            )
    if name != "kanayama":
        base = tune(scenarios, "kanayama", recipe=BASELINE_RECIPE.replace(window=window), seed=result.seed,
                    robot=rob, threads=threads, progress=False, compare_baseline=False)
        bctrl = base.controller()
        bsims = [simulate(s.reference, bctrl, _robot(s, rob), s.initial_pose, s.disturbance) for s in scenarios]
        mine, theirs = _mse_path(scenarios, sims, window), _mse_path(scenarios, bsims, window)
        if not mine <= WORSE_FACTOR * theirs + WORSE_FLOOR:
            out.append(
                f"{name} is clearly worse than a Kanayama baseline tuned with {base.nfev} evaluations: "
                f"mse_path {mine:.3g} vs {theirs:.3g} (> {WORSE_FACTOR:g} x + {WORSE_FLOOR:g}); try "
                f"recipe='default' or a larger budget"
            )
    return out


def checked(result: TuneResult, rec: Recipe, threads: Any, stacklevel: int = 2) -> TuneResult:
    """``result`` with its :func:`quality_warnings`, each also issued as a ``UserWarning``
    (``stacklevel`` as for :func:`warnings.warn`, counted from the caller of this function)."""
    found = quality_warnings(result, rec, threads)
    for w in found:
        _warnings.warn(w, UserWarning, stacklevel=stacklevel + 1)
    return dataclasses.replace(result, warnings=tuple(found))
