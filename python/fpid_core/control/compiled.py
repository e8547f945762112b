"""The compiled form of a controller, for the stages after this one (rollout, codegen).

A controller's C++ object is private: users step and simulate the Python controller. The rollouts run the
compiled one, and the MuJoCo rollout binds a clone of it to a kinematic twin; these functions are the one named
way the later stages reach it (docs/architecture.md, "Crossings between stages"; tests/test_layout.py refuses
the private attributes used directly elsewhere).
"""

from __future__ import annotations

import copy
from typing import TypeVar

from .. import _core
from ..fuzzy import FIS, Type2FIS
from .base import Controller
from .fuzzy_pid import FuzzyPID

C = TypeVar("C", bound=Controller)


def core_of(controller: Controller) -> _core.Controller:
    """The compiled controller the rollouts run."""
    return controller._core


def with_core(controller: C, core: _core.Controller) -> C:
    """A shallow copy of ``controller`` that runs ``core`` (e.g. a clone bound to another robot), leaving the
    original untouched."""
    out = copy.copy(controller)
    out._core = core
    return out


def systems_of(controller: FuzzyPID) -> tuple[FIS | Type2FIS, ...]:
    """The FuzzyPID's fuzzy systems: one shared by the six blocks, or six (``controller.fis`` returns the one
    system itself in the first case)."""
    return controller._fis
