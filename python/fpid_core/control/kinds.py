"""The controller kinds fpid tunes, registered once: every layer that names a kind (records, search boxes,
configurations, studies, labels, the C export) reads this table instead of keeping its own list.

A new kind is one :class:`ControllerKind` passed to :func:`register_kind` (docs/architecture.md, "Adding a
controller kind"); the tables below are read when they are used, so a kind registered later is known to all.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, overload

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
    box : callable
        ``box(dt)`` -> one ``(lo, hi)`` per gain: the default search box of the full gains, for a control
        period ``dt`` [s] (:func:`fpid_core.tuning.default_bounds`).
    mirrored : mapping
        The box of the mirrored parametrisation: per loop ``{"x": {gain: bound}, "y": ..., "theta": ...}`` of
        :attr:`loop_gains` magnitudes, or ``{gain: bound}`` for a kind without loops; a bound is ``[lo, hi]`` or
        ``[lo, hi, "log"]`` (the recipes' ``bounds = "mirrored"``).
    label : str
        Its display name in tables and figures (default: the name).
    fixed : mapping
        Structure keywords the kind always has, ``{keyword: value}``: a configuration may state them (with that
        value), any other value is refused.
    """

    name: str
    cls: type
    gain_names: tuple[str, ...]
    loop_gains: tuple[str, ...]
    structure: tuple[str, ...]
    loop_signs: tuple[float | None, ...] = ()
    box: Callable[[float], Sequence[tuple[float, float]]] = field(default=lambda dt: (), compare=False)
    mirrored: Mapping[str, Any] = field(default_factory=dict)
    label: str = ""
    fixed: Mapping[str, Any] = field(default_factory=dict)

    @property
    def display_name(self) -> str:
        return self.label or self.name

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


def _per_loop(gains: tuple[str, ...], x: list[Any], y: list[Any], theta: list[Any]) -> dict[str, dict[str, Any]]:
    return {loop: dict(zip(gains, r)) for loop, r in (("x", x), ("y", y), ("theta", theta))}


_FUZZY_LOOP = ("Ke", "Kd", "alpha", "beta")
_PID_LOOP = ("kp", "ki", "kd")

#: Every controller kind by name, in the order messages list them (:func:`register_kind` adds one).
# Why each default range: fpid_core.tuning.bounds. The mirrored magnitudes (the "best" setting's box): x and
# theta are near a velocity-form PI (beta small, Kd ~ Ke dt, alpha Ke ~ 1/dt^2 for x and ~ L/dt^2 for theta);
# y is wide open.
KINDS: dict[str, ControllerKind] = {k.name: k for k in (
    ControllerKind(
        "fuzzy_pid", FuzzyPID, FUZZY_PID_GAIN_NAMES, _FUZZY_LOOP, (*_LOOP, "fis", "samples", "sampling"),
        (None, None, -1.0, -1.0), box=lambda dt: [(0.0, 5.0), (0.0, 1.0), (-5.0, 5.0), (-5.0, 5.0)] * 6,
        mirrored=_per_loop(_FUZZY_LOOP,
                           [[0.1, 10.0, "log"], [1e-3, 1.0, "log"], [1.0, 1000.0, "log"], [1e-3, 10.0, "log"]],
                           [[1e-2, 100.0, "log"], [1e-4, 10.0, "log"], [1e-3, 1000.0, "log"], [1e-3, 100.0, "log"]],
                           [[0.05, 5.0, "log"], [1e-3, 1.0, "log"], [1.0, 1000.0, "log"], [1e-3, 10.0, "log"]]),
        label="fuzzy PID"),
    ControllerKind(
        "pid", PID, PID_GAIN_NAMES, _PID_LOOP, _LOOP, (1.0, 1.0, 1.0),
        box=lambda dt: [(-30.0, 30.0), (-25.0, 25.0), (-5.0, 5.0)] * 6,
        mirrored=_per_loop(_PID_LOOP, [[1e-2, 100.0, "log"], [1e-3, 1000.0, "log"], [1e-4, 10.0, "log"]],
                           [[1e-2, 100.0, "log"], [1e-3, 1000.0, "log"], [1e-4, 10.0, "log"]],
                           [[1e-2, 10.0, "log"], [1e-3, 100.0, "log"], [1e-4, 1.0, "log"]]),
        label="PID"),
    ControllerKind(
        "kanayama", Kanayama, KANAYAMA_GAIN_NAMES, (), (),
        box=lambda dt: [(0.0, 2.0 / dt), (0.0, 256.0), (0.0, 64.0)],
        mirrored={"kx": [0.0, 20.0], "ky": [0.0, 200.0], "ktheta": [0.0, 30.0]},
        label="Kanayama", fixed={"error_frame": "robot", "feedforward": True}),
)}


class _Names(Sequence[str]):
    """The registered kinds' names, read when used (so a kind registered later is among them)."""

    @overload
    def __getitem__(self, i: int) -> str: ...
    @overload
    def __getitem__(self, i: slice) -> Sequence[str]: ...
    def __getitem__(self, i: int | slice) -> str | Sequence[str]:
        return tuple(KINDS)[i]

    def __len__(self) -> int:
        return len(KINDS)

    def __iter__(self) -> Iterator[str]:
        return iter(tuple(KINDS))

    def __contains__(self, name: object) -> bool:
        return name in KINDS

    def __repr__(self) -> str:
        return repr(tuple(KINDS))


#: The registered kinds' names, always current.
KIND_NAMES: Sequence[str] = _Names()


def register_kind(kind: ControllerKind) -> ControllerKind:
    """Register a controller kind: from then on ``tune``, the configuration files, studies, records, labels
    and (for a kind whose class derives from a kind the C export knows) ``fpid export-c`` know it by name.

    Raises
    ------
    ValueError
        A name already registered, or a kind whose parts disagree (named).
    TypeError
        A class that is not a :class:`~fpid_core.control.Controller`.
    """
    from .base import Controller

    if not isinstance(kind, ControllerKind):
        raise TypeError(f"register_kind takes a ControllerKind, got {type(kind).__name__}")
    if not (isinstance(kind.name, str) and kind.name.isidentifier()):
        raise ValueError(f"controller kind name must be an identifier, got {kind.name!r}")
    if kind.name in KINDS:
        raise ValueError(f"controller kind {kind.name!r} is already registered")
    if not (isinstance(kind.cls, type) and issubclass(kind.cls, Controller)):
        raise TypeError(f"controller kind {kind.name!r}: cls must be a Controller subclass, got {kind.cls!r}")
    if kind.loop_gains and len(kind.gain_names) != 6 * len(kind.loop_gains):
        raise ValueError(f"controller kind {kind.name!r}: {len(kind.gain_names)} gain names for six blocks of "
                         f"{len(kind.loop_gains)} loop gains")
    if kind.loop_signs and len(kind.loop_signs) != len(kind.loop_gains):
        raise ValueError(f"controller kind {kind.name!r}: loop_signs needs one entry per loop gain")
    box = list(kind.box(0.1))
    if len(box) != len(kind.gain_names):
        raise ValueError(f"controller kind {kind.name!r}: box(dt) gives {len(box)} bounds for "
                         f"{len(kind.gain_names)} gains")
    KINDS[kind.name] = kind
    return kind


def kind_for(controller: Any) -> ControllerKind | None:
    """The registered kind of a controller object (the one of its own class, else of the nearest base class
    registered); None for a controller of no registered kind."""
    by_class = {k.cls: k for k in KINDS.values()}
    return next((by_class[c] for c in type(controller).__mro__ if c in by_class), None)


def kind_of(name: str) -> ControllerKind:
    """The registered kind ``name``; ValueError naming the known ones otherwise."""
    try:
        return KINDS[name]
    except (KeyError, TypeError):
        raise ValueError(f"controller kind must be one of {', '.join(KINDS)}, got {name!r}") from None
