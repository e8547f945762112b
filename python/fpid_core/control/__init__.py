"""Tracking controllers (stage 2 of the data flow: reference and measured pose in, wheel speeds out).

See :mod:`.base` for the error frames and the block layout every controller shares.
"""

from .base import ANTI_WINDUP, BLOCKS, ERROR_FRAMES, FUZZY_PID_GAIN_NAMES, PID_GAIN_NAMES, Controller, LoopController
from .fuzzy_pid import FuzzyPID
from .kanayama import Kanayama
from .pid import PID
from .kinds import KIND_NAMES, KINDS, ControllerKind, kind_for, kind_of, register_kind

__all__ = [
    "ANTI_WINDUP",
    "BLOCKS",
    "ERROR_FRAMES",
    "FUZZY_PID_GAIN_NAMES",
    "KIND_NAMES",
    "KINDS",
    "PID_GAIN_NAMES",
    "Controller",
    "ControllerKind",
    "FuzzyPID",
    "Kanayama",
    "LoopController",
    "PID",
    "kind_for",
    "kind_of",
    "register_kind",
]


def __dir__() -> list[str]:
    """The public names, those of ``__all__`` (what tab completion offers)."""
    return list(__all__)
