"""The compiled form of a robot, for the stages after this one (rollout).

A robot's C++ parameter block is private: users drive the Python :class:`~fpid_core.Robot`. The rollouts pass
the block to the core; this function is the one named way the later stages reach it (docs/architecture.md,
"Crossings between stages"; tests/test_layout.py refuses the private method used directly elsewhere).
"""

from __future__ import annotations

from .. import _core
from .robot import Robot


def core_params(robot: Robot) -> _core.RobotParams:
    """The C++ parameter block the rollouts run ``robot`` with."""
    return robot._core_params()
