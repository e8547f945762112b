"""How fast the closed loop pulls a robot back onto the path: the time for a start offset's effect to halve.

A controller can track well from an on-path start and still hardly converge from beside the path: fpid 0.2's
tuned fuzzy PID took more than 100 s to halve a 6 cm lateral error, because nothing in its structure turned a
lateral error into a heading command and nothing in its tuning ever started off the path. The diagnostic
runs the controller twice on the same reference and robot, from the reference's start and from a start shifted
sideways (and turned), and measures the distance between the two trajectories: the deviation the offset
causes, apart from whatever tracking error both runs share.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .. import _checks
from .simulate import simulate


def halving_time(reference: Any, controller: Any, robot: Any = None, *, lateral: float = 0.05,
                 heading: float = 0.0) -> float:
    """Time [s] after which the deviation caused by a start offset stays below half its initial size.

    Parameters
    ----------
    reference, controller, robot
        As for :func:`~fpid_core.simulate`.
    lateral : float, optional
        Start offset [m] to the left of the reference's first pose (its normal), != 0. Default 5 cm.
    heading : float, optional
        Start heading offset [rad]. Default 0.

    Returns
    -------
    float
        The first time from which ``|p_offset(t) - p_nominal(t)| <= |p_offset(0) - p_nominal(0)| / 2`` holds
        to the end of the reference; ``inf`` when it does not hold at the end (no convergence within the
        reference) or when either run diverges.
    """
    lateral = _checks.real("lateral", lateral)
    heading = _checks.real("heading", heading)
    if lateral == 0.0:
        raise ValueError("lateral must be != 0: the diagnostic measures the decay of a start offset")
    nominal = simulate(reference, controller, robot)
    x0, y0, th0 = (float(v) for v in nominal.pose[0])
    start = (x0 - lateral * math.sin(th0), y0 + lateral * math.cos(th0), th0 + heading)
    offset = simulate(reference, controller, robot, initial_pose=start)
    if nominal.diverged or offset.diverged:
        return math.inf
    d = np.hypot(offset.pose[:, 0] - nominal.pose[:, 0], offset.pose[:, 1] - nominal.pose[:, 1])
    above = np.flatnonzero(d > 0.5 * d[0])
    if above.size and above[-1] == d.size - 1:
        return math.inf
    k = 0 if above.size == 0 else above[-1] + 1
    return float(nominal.t[k] - nominal.t[0])
