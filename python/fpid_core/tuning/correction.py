"""The gate a correction on a Kanayama base passes before it is kept.

A six-loop controller with ``kanayama_base`` contains its base: with every gain at zero it is Kanayama's law
(:class:`~fpid_core.control.LoopController`). After the correction is tuned, the law alone is evaluated on the
same training cost and, when the training family asks for it (``Conditions.validation``), on that many fresh
scenarios drawn from the same family with a seed of their own. The correction is kept only when it costs less
than the law alone on both; otherwise every gain is set to zero and the controller is the law. A correction
that loses to its own base in training is a failed search; one that wins in training and loses on fresh
conditions has learned its few training scenarios, not the family (docs/holds.md).

With ``Conditions.holding``, the correction must also hold the path: on scenarios of each kind of condition
alone (a start offset, a wheel disturbance, a delay, a mismatch; :data:`~fpid_core.tuning.conditions.FACTORS`),
run over the whole reference, its position error in the second half of the run may not exceed the law's by
more than a factor :data:`HOLD_RATIO` plus :data:`HOLD_SLACK`. The costs above are mean squares over whole runs, which a
start's transient dominates; a correction can buy a faster transient with an integrator that then drifts for
the rest of the path, and only a judgement after the transient sees that.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any, Callable

import numpy as np

from ..plant.robot import Robot
from .conditions import FACTORS, Conditions, draw_records
from .records import build_controller, scenarios_from_records

# A seed for the validation draws that no tuning seed's training draws share (a fixed odd multiplier and offset:
# distinct for every seed, the same on every platform); the holding draws add their kind's index to the offset.
_VALIDATION_MULTIPLIER, _VALIDATION_OFFSET, _HOLDING_OFFSET = 1_000_003, 7_919, 104_729

# How much worse than the law alone a correction may hold the path, per kind of condition: 10 % of the law's
# late RMS position error plus HOLD_SLACK [m] (below a millimetre two controllers hold alike).
HOLD_RATIO, HOLD_SLACK = 1.1, 1e-3


def validation_records(family: Conditions, record: dict, robot: Robot, seed: int) -> list[dict]:
    """The ``family.validation`` fresh scenario records the gate judges on, drawn as :func:`draw_records` draws
    the training ones (from the nominal ``record`` on ``robot``), with a seed derived from the tuning's ``seed``."""
    fresh = dataclasses.replace(family, n=family.validation)
    return draw_records(fresh, record, robot, (int(seed) * _VALIDATION_MULTIPLIER + _VALIDATION_OFFSET) % 2**63)


def holding_records(family: Conditions, record: dict, robot: Robot, seed: int) -> dict[str, list[dict]]:
    """``{kind: records}``: ``family.holding`` scenarios of each kind of condition alone (``family.factor``),
    over the whole reference, drawn from the nominal ``record`` on ``robot`` with seeds of their own."""
    out = {}
    for i, kind in enumerate(FACTORS):
        alone = dataclasses.replace(family.factor(kind), n=family.holding)
        kind_seed = (int(seed) * _VALIDATION_MULTIPLIER + _HOLDING_OFFSET + i) % 2**63
        out[kind] = draw_records(alone, record, robot, kind_seed)
    return out


def late_position_error(sim: Any) -> float:
    """The RMS position error [m] over the second half of a simulated run; inf when it diverged or lost the path."""
    if sim.diverged or sim.lost:
        return math.inf
    e = np.asarray(sim.error)[len(sim.t) // 2:, :2]
    return float(np.sqrt(np.mean(np.sum(e * e, axis=1))))


def holding(family: Conditions, record: dict, robot: Robot, seed: int,
            spec: Mapping[str, Any]) -> Callable[[np.ndarray], dict[str, float]] | None:
    """A function of controller gains: ``{kind: late RMS position error [m]}`` over the kind's
    :func:`holding_records` (drawn from ``family`` around the nominal ``record`` on ``robot`` with ``seed``), each
    run by :func:`fpid_core.simulate` with the controller record ``spec`` and those gains; the scenarios' own
    robots, else ``robot``. None when the family asks for no holding scenarios."""
    from ..rollout.simulate import simulate  # rollout -> tuning at import time; needed only when judged

    if not family.holding:
        return None
    scenarios = {kind: scenarios_from_records(recs)
                 for kind, recs in holding_records(family, record, robot, seed).items()}

    def late(gains: np.ndarray) -> dict[str, float]:
        out = {}
        for kind, scs in scenarios.items():
            errs = [late_position_error(simulate(s.reference, build_controller(spec, gains), s.robot or robot,
                                                 initial_pose=s.initial_pose, disturbance=s.disturbance))
                    for s in scs]
            out[kind] = float(np.sqrt(np.mean(np.square(errs))))
        return out

    return late


def gated(train: Callable[[np.ndarray], np.ndarray], gains: Any, fun: float,
          validation: Callable[[np.ndarray], np.ndarray] | None = None,
          hold: Callable[[np.ndarray], dict[str, float]] | None = None) -> tuple[np.ndarray, float, dict[str, Any]]:
    """``(gains, cost, verdict)``: the tuned correction, or all zeros (the law alone) with its training cost.

    Parameters
    ----------
    train, validation : callable
        Costs of rows of controller gains (a :class:`~fpid_core.tuning.cost.CostSum`): the training cost the
        correction was tuned on, and the cost over the fresh scenarios (None: training alone decides).
    gains, fun : the tuned gains and their training cost.
    hold : callable, optional
        Late position errors per kind of condition of a gain vector (:func:`holding`); None: not judged.

    Returns
    -------
    verdict : dict
        ``alone`` (the law's training cost), with validation ``validation_alone`` and ``validation`` (the law's
        and the correction's), with ``hold`` ``holding``: ``{kind: {"alone": m, "correction": m}}``, and
        ``correction``: ``"kept"`` or ``"dropped"``.
    """
    gains = np.asarray(gains, dtype=float)
    zeros = np.zeros_like(gains)
    alone = float(train(zeros[None])[0])
    verdict: dict[str, Any] = {"alone": alone}
    keep = fun < alone
    if validation is not None:
        v = validation(np.vstack([zeros, gains]))
        verdict.update(validation_alone=float(v[0]), validation=float(v[1]))
        keep = keep and v[1] < v[0]
    if hold is not None and keep:  # only a correction still in the running is simulated
        law, mine = hold(zeros), hold(gains)
        verdict["holding"] = {k: {"alone": law[k], "correction": mine[k]} for k in law}
        keep = all(mine[k] <= HOLD_RATIO * law[k] + HOLD_SLACK for k in law)
    verdict["correction"] = "kept" if keep else "dropped"
    return (gains, float(fun), verdict) if keep else (zeros, alone, verdict)
