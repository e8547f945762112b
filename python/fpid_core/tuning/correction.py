"""The gate a correction on a Kanayama base passes before it is kept.

A six-loop controller with ``kanayama_base`` contains its base: with every gain at zero it is Kanayama's law
(:class:`~fpid_core.control.LoopController`). After the correction is tuned, the law alone is evaluated on the
same training cost and, when the training family asks for it (``Conditions.validation``), on that many fresh
scenarios drawn from the same family with a seed of their own. The correction is kept only when it costs less
than the law alone on both; otherwise every gain is set to zero and the controller is the law. A correction
that loses to its own base in training is a failed search; one that wins in training and loses on fresh
conditions has learned its few training scenarios, not the family (docs/holds.md).
"""

from __future__ import annotations

import dataclasses
from typing import Any, Callable

import numpy as np

from ..plant.robot import Robot
from .conditions import Conditions, draw_records

# A seed for the validation draws that no tuning seed's training draws share (a fixed odd multiplier and offset:
# distinct for every seed, the same on every platform).
_VALIDATION_MULTIPLIER, _VALIDATION_OFFSET = 1_000_003, 7_919


def validation_records(family: Conditions, record: dict, robot: Robot, seed: int) -> list[dict]:
    """The ``family.validation`` fresh scenario records the gate judges on, drawn as :func:`draw_records` draws
    the training ones (from the nominal ``record`` on ``robot``), with a seed derived from the tuning's ``seed``."""
    fresh = dataclasses.replace(family, n=family.validation)
    return draw_records(fresh, record, robot, (int(seed) * _VALIDATION_MULTIPLIER + _VALIDATION_OFFSET) % 2**63)


def gated(train: Callable[[np.ndarray], np.ndarray], gains: Any, fun: float,
          validation: Callable[[np.ndarray], np.ndarray] | None = None) -> tuple[np.ndarray, float, dict[str, Any]]:
    """``(gains, cost, verdict)``: the tuned correction, or all zeros (the law alone) with its training cost.

    Parameters
    ----------
    train, validation : callable
        Costs of rows of controller gains (a :class:`~fpid_core.tuning.cost.CostSum`): the training cost the
        correction was tuned on, and the cost over the fresh scenarios (None: training alone decides).
    gains, fun : the tuned gains and their training cost.

    Returns
    -------
    verdict : dict
        ``alone`` (the law's training cost), with validation ``validation_alone`` and ``validation`` (the law's
        and the correction's), and ``correction``: ``"kept"`` or ``"dropped"``.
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
    verdict["correction"] = "kept" if keep else "dropped"
    return (gains, float(fun), verdict) if keep else (zeros, alone, verdict)
