"""The controller kinds fpid tunes, registered once: every layer that names a kind (records, search boxes,
configurations, studies) reads this table instead of keeping its own list."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .base import FUZZY_PID_GAIN_NAMES, KANAYAMA_GAIN_NAMES, LOOP_DEFAULTS, PID_GAIN_NAMES
from .fuzzy_pid import FuzzyPID
from .kanayama import Kanayama
from .pid import PID


@dataclass(frozen=True)
class ControllerKind:
    """One kind of tracking controller.

    Attributes
    ----------
    name : str
        What configurations, records and ``tune(controller=...)`` call it.
    cls : type
        The :class:`~fpid_core.control.Controller` subclass it builds.
    gain_names : tuple of str
        Its gain vector's names, in order.
    loop_gains : tuple of str
        The gains of one error loop (x, y, theta) in the mirrored parametrisation, copied to the L and R
        blocks; empty for a kind without loops (it is searched on its own gains only).
    structure : tuple of str
        The constructor keywords beyond the gains that a record and a configuration carry.
    loop_signs : tuple of (float or None)
        Per loop gain, how its sign follows the block it is copied to in the mirrored parametrisation: None
        keeps it as searched (>= 0), a number f multiplies it by the block's sign times f. The paper FLC's
        output falls with E and CE, so the fuzzy PI and PD gains carry the opposite sign (f = -1).
    """

    name: str
    cls: type
    gain_names: tuple[str, ...]
    loop_gains: tuple[str, ...]
    structure: tuple[str, ...]
    loop_signs: tuple[float | None, ...] = ()

    @property
    def n_gains(self) -> int:
        return len(self.gain_names)

    def build(self, gains: Any = None, **structure: Any) -> Any:
        """A new controller of this kind with ``gains`` (None: zeros for a kind with loops, the textbook
        gains otherwise) and the structure keywords given (the constructor's defaults for the others)."""
        if not self.loop_gains:  # a kind without loops takes its few gains as arguments
            return self.cls(**structure) if gains is None else self.cls(*np.asarray(gains, dtype=float), **structure)
        return self.cls(np.zeros(self.n_gains) if gains is None else gains, **structure)

    def structure_of(self, controller: Any) -> dict[str, Any]:
        """The structure keywords of ``controller`` (one of this kind), in :attr:`structure` order."""
        loop = getattr(controller, "structure", {})
        return {k: loop[k] if k in loop else getattr(controller, k) for k in self.structure}


_LOOP = ("error_frame", "feedforward", *LOOP_DEFAULTS)

#: Every controller kind by name, in the order messages list them.
KINDS: dict[str, ControllerKind] = {k.name: k for k in (
    ControllerKind("fuzzy_pid", FuzzyPID, FUZZY_PID_GAIN_NAMES, ("Ke", "Kd", "alpha", "beta"),
                   (*_LOOP, "fis", "samples", "sampling"), (None, None, -1.0, -1.0)),
    ControllerKind("pid", PID, PID_GAIN_NAMES, ("kp", "ki", "kd"), _LOOP, (1.0, 1.0, 1.0)),
    ControllerKind("kanayama", Kanayama, KANAYAMA_GAIN_NAMES, (), ()),
)}


def kind_for(controller: Any) -> ControllerKind | None:
    """The registered kind of a controller object; None for a controller of no registered kind."""
    return next((k for k in KINDS.values() if isinstance(controller, k.cls)), None)


def kind_of(name: str) -> ControllerKind:
    """The registered kind ``name``; ValueError naming the known ones otherwise."""
    try:
        return KINDS[name]
    except (KeyError, TypeError):
        raise ValueError(f"controller kind must be one of {', '.join(KINDS)}, got {name!r}") from None
