"""Batches of rollouts: one controller on one reference, each run on its own robot, start and disturbance.

The Monte Carlo evaluation of a tuned controller (radius, track and slip mismatch, delays, noise, start
offsets, disturbances) is many rollouts that differ only in the plant around the controller. They run as one
call into the C++ core, on worker threads with the GIL released, and return metrics only (no records): per
run, bit for bit the metrics :func:`~fpid_core.simulate` gives for it, for any number of threads.

A batch of dynamic robots (:class:`~fpid_core.plant.MujocoRobot`) runs its rollouts one after the other in this
process, each the loop :func:`~fpid_core.simulate` runs on it (:mod:`.dynamic`). Threads would not pay: the loop
steps MuJoCo from Python, holding the GIL (two threads ran two rollouts each no faster than one thread ran
four), and a study's workers are its parallelism. A batch holds kinematic or dynamic robots, not both: the two are
different plants, and a Monte Carlo over one would be silently averaged with the other.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import _checks, _core, _limits, _names
from ..plant.compiled import core_params
from ..plant.mujoco import MujocoRobot
from ..plant.robot import Robot
from .simulate import (LOST_COMMAND_FACTOR, LOST_COMMAND_SHARE, LOST_DISTANCE, WINDOWS, LostThresholds, _core_controller,
                       _disturbance, _initial_pose, lost_thresholds, reference_array)


@dataclass(frozen=True)
class BatchResult:
    """The metrics of a batch of rollouts, one value per run.

    Attributes
    ----------
    diverged : ndarray of bool, shape (n,)
    lost : ndarray of bool, shape (n,)
        Each run lost the path (as :attr:`SimulationResult.lost <fpid_core.SimulationResult>`).
    metrics : dict
        ``{"after_first_update": {name: ndarray (n,)}, "all_samples": {...}}`` with the names of
        :attr:`SimulationResult.metrics <fpid_core.SimulationResult>` (``mse_x`` ... ``saturated_fraction``,
        ``samples``, ``max_position_error``, ``over_limit_commands``); a diverged run's error and command
        metrics are ``+inf``.
    robots : tuple of Robot or tuple of MujocoRobot
    """

    diverged: np.ndarray
    lost: np.ndarray
    metrics: dict[str, dict[str, np.ndarray]]
    robots: tuple[Robot, ...] | tuple[MujocoRobot, ...]

    def __len__(self) -> int:
        return len(self.robots)


def simulate_batch(
    reference: Any,
    controller: Any,
    robots: Sequence[Robot] | Sequence[MujocoRobot],
    initial_poses: Any = None,
    disturbances: Sequence[Any] | None = None,
    *,
    runaway_bound: float = 1e6,
    lost_distance: float = LOST_DISTANCE,
    lost_command_factor: float = LOST_COMMAND_FACTOR,
    lost_command_share: float = LOST_COMMAND_SHARE,
    threads: int | None = None,
) -> BatchResult:
    """Roll ``controller`` out on ``reference`` once per robot, in one call into the core (kinematic robots) or
    one rollout after the other (dynamic robots).

    Parameters
    ----------
    reference : object
        As for :func:`fpid_core.simulate`; every robot's ``dt`` must be its step.
    controller : FuzzyPID, PID or Kanayama
        Not modified: each worker runs a private copy, reset at the start of every run.
    robots : sequence of Robot, or sequence of MujocoRobot
        One per run (length n >= 1), all kinematic or all dynamic.
    initial_poses : array_like, shape (3,) or (n, 3), optional
        Start pose of every run, or one for all; default as for :func:`fpid_core.simulate`.
    disturbances : sequence, optional
        One entry per run, each anything :func:`fpid_core.simulate` takes as ``disturbance`` (None: none).
        Default: no run is disturbed.
    runaway_bound, lost_distance, lost_command_factor, lost_command_share : float, optional
        As for :func:`fpid_core.simulate`; each run's command limit is its own robot's.
    threads : int, optional
        Worker threads of a kinematic batch; None (default) uses every core. The results do not depend on it.
        A dynamic batch runs in this thread.

    Returns
    -------
    BatchResult

    Raises
    ------
    TypeError
        A robot that is neither a Robot nor a MujocoRobot, or a batch that mixes the two (naming the first of
        the other kind).
    """
    ref = reference_array(reference)
    if isinstance(robots, (Robot, MujocoRobot)) or not isinstance(robots, Sequence):
        raise TypeError(f"robots must be a sequence of fpid_core.Robot or of MujocoRobot, got {type(robots).__name__}")
    given = tuple(robots)
    if not given:
        raise ValueError("robots must name at least one robot, got an empty sequence")
    _limits.check("population", len(given), "the number of runs in a batch")
    dynamic = isinstance(given[0], MujocoRobot)
    kind, other = (MujocoRobot, Robot) if dynamic else (Robot, MujocoRobot)
    kinematic: list[Robot] = []
    mujoco: list[MujocoRobot] = []  # one of the two lists holds every robot, in order
    for i, r in enumerate(given):
        if isinstance(r, other):
            raise TypeError(f"robots[{i}] is a {other.__name__} but robots[0] a {kind.__name__}: a batch runs on "
                            "kinematic robots or on dynamic ones, not both (run one batch per plant)")
        if isinstance(r, Robot):
            r.check_delay(ref.shape[0], f"robots[{i}]")
            kinematic.append(r)
        elif isinstance(r, MujocoRobot):
            mujoco.append(r)
        else:
            raise TypeError(f"robots[{i}] must be a fpid_core.Robot or MujocoRobot, got {type(r).__name__}")
    n = len(given)
    if initial_poses is None or np.ndim(initial_poses) == 1:
        p0 = np.tile(_initial_pose(reference, ref, initial_poses), (n, 1))
    else:
        p0 = _checks.float_array("initial_poses", initial_poses)
        if p0.shape != (n, 3):
            raise ValueError(f"initial_poses must have shape (3,) or ({n}, 3), got {p0.shape}")
        if not np.all(np.isfinite(p0)):
            raise ValueError(f"initial_poses must be finite; row {int(np.argmax(~np.isfinite(p0).all(axis=1)))} is not")
    if disturbances is None:
        dist: list[Any] = [None] * n
    else:
        if isinstance(disturbances, (str, np.ndarray)) or not isinstance(disturbances, Sequence):
            raise TypeError("disturbances must be a sequence with one entry per robot (None, 'wheel_sine', a "
                            f"callable or an array), got {type(disturbances).__name__}")
        if len(disturbances) != n:
            raise ValueError(f"disturbances must have one entry per robot: {n} robots, {len(disturbances)} entries")
        dist = [_disturbance(d, ref[:, 0]) for d in disturbances]
    bound = _checks.magnitude("runaway_bound", runaway_bound)
    lost = lost_thresholds(lost_distance, lost_command_factor, lost_command_share)
    if dynamic:
        return _dynamic_batch(ref, controller, tuple(mujoco), p0, dist, bound, lost)
    d = _core.simulate_runs(ref, _core_controller(controller), [core_params(r) for r in kinematic],
                            np.ascontiguousarray(p0), dist, bound, _checks.threads(threads), **lost)
    metrics = _names.WindowMetrics({w: dict(d["metrics"][w]) for w in WINDOWS})
    return BatchResult(diverged=d["diverged"], lost=d["lost"], metrics=metrics, robots=tuple(kinematic))


def _dynamic_batch(ref: np.ndarray, controller: Any, robots: tuple[MujocoRobot, ...], p0: np.ndarray,
                   dist: list[Any], bound: float, lost: LostThresholds) -> BatchResult:
    # Each run is simulate()'s own rollout on its robot, so a run's metrics are simulate()'s bit for bit.
    from .dynamic import rollout

    _core_controller(controller)  # refused before the first rollout, as the core refuses it for a kinematic batch
    runs = [rollout(ref, controller, r, p0[i], dist[i], bound, lost) for i, r in enumerate(robots)]
    metrics = _names.WindowMetrics({w: {name: np.array([run.metrics[w][name] for run in runs])
                                        for name in runs[0].metrics[w]} for w in WINDOWS})
    return BatchResult(diverged=np.array([run.diverged for run in runs]), lost=np.array([run.lost for run in runs]),
                       metrics=metrics, robots=robots)
