"""The closed loop on a dynamic plant (:class:`fpid_core.plant.mujoco.MujocoRobot`): what :func:`simulate` runs
when its robot is one.

The loop is the core's (``rollout.cpp``) with the plant stepped in Python: at sample ``k`` the controller sees the
pose and the reference at ``t_k`` and its command, plus the disturbance, is held as the wheels' set point over
``[t_k, t_k+1]``. The records, the metrics and the lost verdict are the core's own (``_core.rollout_metrics``,
the accumulator every rollout uses), so the result reads as a kinematic one does, with two differences of
meaning: ``applied`` holds the wheels' mean rim speeds over each period (what the robot actually drove; at the
last sample, never stepped, their speed at ``t_N``), and ``saturated`` marks a period in which a motor reached
its torque limit or a set point the speed limit.

Divergence: a non-finite command, a pose beyond ``runaway_bound``, MuJoCo's accelerations blowing up or the
chassis tilting past 60 degrees stop the run there, as a diverged rollout of the core stops.
"""

from __future__ import annotations

import math

import numpy as np

from .. import _core, _names
from ..control import Controller
from ..control.compiled import with_core
from ..plant.mujoco import MujocoRobot
from .simulate import WINDOWS, LostThresholds, SimulationResult, _core_controller


def _private(controller: Controller, robot: MujocoRobot) -> Controller:
    # A copy bound to the kinematic twin (dt, half track, sign, speed limit), so the caller's controller is untouched.
    ctrl = with_core(controller, _core_controller(controller).clone())
    ctrl.reset(robot.kinematic)
    return ctrl


def rollout(ref: np.ndarray, controller: Controller, robot: MujocoRobot, p0: np.ndarray, dist: np.ndarray | None,
            bound: float, lost: LostThresholds) -> SimulationResult:
    """One closed-loop rollout on a MuJoCo robot, for :func:`fpid_core.simulate` (which checked the arguments
    but the reference's step, and returns this): the reference array, the start pose, the disturbance samples or
    None, the runaway bound and the lost-path thresholds."""
    _core.check_reference(ref, robot.dt)
    ctrl = _private(controller, robot)

    n = ref.shape[0]
    pose = np.empty((n, 3))
    commanded = np.empty((n, 2))
    applied = np.empty((n, 2))
    saturated = np.zeros(n, dtype=bool)
    run = robot.start(p0)
    p = run.pose()
    diverged_at = None
    for k in range(n):
        u = ctrl.step(p, ref[k, 1:4], ref[k, 4], ref[k, 5], ref[k, 0])
        if not (math.isfinite(u[0]) and math.isfinite(u[1])):
            diverged_at = k
            break
        pose[k], commanded[k] = p, u
        set_point = (u[0] + dist[k, 0], u[1] + dist[k, 1]) if dist is not None else u
        if k == n - 1:
            applied[k] = run.wheel_speeds()
            lim = robot.wheel_speed_limit
            saturated[k] = lim is not None and max(abs(set_point[0]), abs(set_point[1])) > lim
            break
        p, applied[k], saturated[k], failure = run.step(*set_point)
        if failure is not None or not (np.all(np.isfinite(p)) and np.all(np.abs(p) <= bound)):
            diverged_at = k + 1
            break

    m = n if diverged_at is None else diverged_at
    error = ref[:m, 1:4] - pose[:m]
    error[:, 2] = _core.wrap_angle(error[:, 2])
    limit = math.inf if robot.wheel_speed_limit is None else robot.wheel_speed_limit
    scored = _core.rollout_metrics(ref[0, 0], robot.dt, ref[:m, 0], error, commanded[:m], saturated[:m],
                                   diverged_at is not None, limit, **lost)
    return SimulationResult(
        t=ref[:m, 0].copy(),
        pose=pose[:m].copy(),
        measured_pose=pose[:m].copy(),
        reference_pose=ref[:m, 1:4].copy(),
        error=error,
        commanded=commanded[:m].copy(),
        applied=applied[:m].copy(),
        saturated=saturated[:m].copy(),
        diverged=diverged_at is not None,
        diverged_at=diverged_at,
        lost=bool(scored["lost"]),
        metrics=_names.WindowMetrics({w: dict(scored["metrics"][w]) for w in WINDOWS}),
        robot=robot,
    )


__all__ = ["rollout"]
