"""Randomised training conditions: a family of operating conditions a tuning draws extra scenarios from.

A controller tuned on the nominal case alone only has to track from an on-path start on a perfect robot, and
nothing stops it from relying on that: fpid's first protocol found gains that lost the path from an offset
start and went unstable with one sample of actuation delay. A :class:`Conditions` family adds ``n`` scenarios
to the tuning cost, each drawn from the tuning seed: a start off the path, a wheel disturbance of random
amplitude, frequency and phase, an actuation delay, wheel radius and half-track mismatch and wheel slip. They
are a generic family, not the cases a result is judged on: the paper's robustness case (a fixed start and
``0.1 sin(2t)`` on both wheels) is not one of them, nor is any other test condition of the protocol.

Each drawn scenario runs on the first ``duration`` seconds of the reference (recovery from a start offset and
the stability of the loop with a delay show within that time), with a robot of its own: the tuning robot
with the drawn delay, mismatch and slip (its limits kept). Draws use Python's ``random.Random`` (Mersenne
Twister, whose ``random()`` stream the standard library keeps stable) and the C library's sine, so the same
seed draws the same scenarios on every platform and numpy version.
"""

from __future__ import annotations

import dataclasses
import math
import random
from collections.abc import Mapping
from typing import Any

import numpy as np

from .. import _checks, _libm
from .._schema import hint
from ..plant.robot import Robot

__all__ = ["Conditions", "draw_records", "is_drawn"]

#: What a drawn scenario's name ends with: "<reference> (drawn condition 3)".
_DRAWN = " (drawn condition "


def is_drawn(name: Any) -> bool:
    """Whether a scenario name is one :func:`draw_records` gave (the quality check judges those for divergence
    only: a disturbance or a start offset on a short reference legitimately varies the commands more)."""
    return isinstance(name, str) and _DRAWN in name

#: Actuation delays above this many samples are refused: a rollout keeps one pending command per sample.
MAX_DELAY_STEPS = 50


def _range(name: str, value: Any, *, lo: float | None = None, hi: float | None = None, open_lo: bool = False,
           open_hi: bool = False, integer: bool = False) -> tuple[float, float]:
    where = f"conditions.{name}"
    if isinstance(value, (str, bytes)) or not hasattr(value, "__len__") or len(value) != 2:
        raise ValueError(f"{where} must be a range [low, high], got {_checks.shown(value)}")
    a, b = (_checks.real(where, v) for v in value)
    if integer and not (a == int(a) and b == int(b)):
        raise ValueError(f"{where} must be whole numbers of samples, got {_checks.shown(value)}")
    if a > b:
        raise ValueError(f"{where} is empty: low {a!r} > high {b!r}")
    for v in (a, b):
        if lo is not None and (v < lo or (open_lo and v == lo)):
            raise ValueError(f"{where} must lie {'above' if open_lo else 'at or above'} {lo!r}, got {_checks.shown(value)}")
        if hi is not None and (v > hi or (open_hi and v == hi)):
            raise ValueError(f"{where} must lie {'below' if open_hi else 'at or below'} {hi!r}, got {_checks.shown(value)}")
    return (int(a), int(b)) if integer else (a, b)


@dataclasses.dataclass(frozen=True)
class Conditions:
    """A family of operating conditions; each tuning draws ``n`` scenarios from it with its seed.

    Parameters
    ----------
    n : int
        Scenarios drawn per tuning, >= 0 (0: none, the nominal case alone).
    weight : float
        Weight of each drawn scenario's cost relative to the nominal scenario's (weight 1), >= 0.
    duration : float or None
        [s] > 0: each drawn scenario runs on the first ``duration`` seconds of the reference. None: all of it.
    lateral : [low, high]
        Start offset [m] to the left of the first reference pose (negative: to the right).
    along : [low, high]
        Start offset [m] along the first reference heading (negative: behind).
    heading : [low, high]
        Start heading offset [rad], within [-pi, pi].
    disturbance_amplitude : [low, high]
        Amplitude [m/s] >= 0 of a sine added to each wheel's speed, drawn per wheel; below the robot's wheel
        speed limit.
    disturbance_frequency : [low, high]
        Its angular frequency [rad/s] > 0, shared by both wheels (the phase is drawn per wheel in [0, 2 pi)).
    delay_steps : [low, high]
        Actuation delay in whole samples, drawn uniformly among the integers of the range, >= 0.
    radius_scale : [low, high]
        True / nominal wheel radius, per wheel, > 0.
    half_track_scale : [low, high]
        True / nominal half track, > 0.
    slip : [low, high]
        Fraction of wheel speed lost to slip, per wheel, in [0, 1).
    validation : int
        Fresh scenarios drawn from the family with a seed of their own (not trained on), >= 0: a correction on a
        Kanayama base is kept only when it also beats the law alone on them (:mod:`~fpid_core.tuning.correction`).
        0: the training cost alone decides.
    holding : int
        Scenarios per kind of condition (:data:`FACTORS`: a start offset, a wheel disturbance, a delay, a
        mismatch; each drawn alone, the others nominal, over the whole reference), >= 0: a correction on a
        Kanayama base is kept only when, on each kind, it holds the path in the second half of those scenarios
        at least about as well as the law alone (:mod:`~fpid_core.tuning.correction`). 0: not judged so.
    """

    n: int = 0
    weight: float = 1.0
    duration: float | None = None
    lateral: Any = (0.0, 0.0)
    along: Any = (0.0, 0.0)
    heading: Any = (0.0, 0.0)
    disturbance_amplitude: Any = (0.0, 0.0)
    disturbance_frequency: Any = (1.0, 1.0)
    delay_steps: Any = (0, 0)
    radius_scale: Any = (1.0, 1.0)
    half_track_scale: Any = (1.0, 1.0)
    slip: Any = (0.0, 0.0)
    validation: int = 0
    holding: int = 0

    def __post_init__(self) -> None:
        for field in ("n", "validation", "holding"):
            value = getattr(self, field)
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 0:
                raise ValueError(f"conditions.{field} must be a whole number >= 0, got {_checks.shown(value)}")
            object.__setattr__(self, field, int(value))
        object.__setattr__(self, "weight", _checks.real("conditions.weight", self.weight, minimum=0.0))
        if self.duration is not None:
            object.__setattr__(self, "duration", _checks.real("conditions.duration", self.duration, positive=True))
        checks: dict[str, dict[str, Any]] = {
            "lateral": {}, "along": {}, "heading": {"lo": -math.pi, "hi": math.pi},
            "disturbance_amplitude": {"lo": 0.0}, "disturbance_frequency": {"lo": 0.0, "open_lo": True},
            "delay_steps": {"lo": 0, "hi": MAX_DELAY_STEPS, "integer": True},
            "radius_scale": {"lo": 0.0, "open_lo": True}, "half_track_scale": {"lo": 0.0, "open_lo": True},
            "slip": {"lo": 0.0, "hi": 1.0, "open_hi": True},
        }
        for name, kw in checks.items():
            object.__setattr__(self, name, _range(name, getattr(self, name), **kw))

    @classmethod
    def of(cls, value: Any) -> Conditions | None:
        """``value`` as a family: a Conditions, a mapping of its fields (unknown keys refused), or None."""
        if value is None or isinstance(value, cls):
            return value
        if not isinstance(value, Mapping):
            raise TypeError(f"conditions must be a Conditions, a table of its fields or None, got {type(value).__name__}")
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(value) - known)
        if unknown:
            raise ValueError(f"conditions.{unknown[0]}: unknown key{hint(unknown[0], sorted(known))}")
        return cls(**dict(value))

    def factor(self, kind: str) -> Conditions:
        """The family with only ``kind``'s quantities (a key of :data:`FACTORS`) drawn, every other one at its
        nominal value, over the whole reference; nothing drawn for training or judged."""
        if kind not in FACTORS:
            raise ValueError(f"kind must be one of {', '.join(FACTORS)}, got {kind!r}")
        nominal = Conditions()
        kept = {f: getattr(self, f) for f in FACTORS[kind]}
        return dataclasses.replace(nominal, weight=self.weight, **kept)

    def to_record(self) -> dict[str, Any]:
        return {f.name: (list(v) if isinstance(v, tuple) else v)
                for f in dataclasses.fields(self) for v in (getattr(self, f.name),)}

    def check_robot(self, robot: Robot) -> None:
        """Refuses a family the robot cannot run: a disturbance at or beyond its wheel speed limit."""
        if robot.wheel_speed_limit is not None and self.disturbance_amplitude[1] >= robot.wheel_speed_limit:
            raise ValueError(f"conditions.disturbance_amplitude must stay below the robot's wheel_speed_limit "
                             f"{robot.wheel_speed_limit!r}, got {list(self.disturbance_amplitude)}")


# The kinds of condition a family mixes, each judged alone by `holding`: the fields each one draws.
FACTORS: dict[str, tuple[str, ...]] = {
    "start offset": ("lateral", "along", "heading"),
    "wheel disturbance": ("disturbance_amplitude", "disturbance_frequency"),
    "delay": ("delay_steps",),
    "mismatch and slip": ("radius_scale", "half_track_scale", "slip"),
}


def _uniform(rng: random.Random, bounds: tuple[float, float]) -> float:
    a, b = bounds
    return a + (b - a) * rng.random()


def draw_records(family: Conditions, record: dict, robot: Robot, seed: int) -> list[dict]:
    """The ``family.n`` scenario records drawn for one tuning from the scenario record ``record`` (its
    nominal case) on ``robot``, with ``seed``: each a truncated reference, an offset start, a disturbance
    and a robot of its own, weighted ``family.weight`` times the nominal record's weight (and with its
    ``cell_weights`` and ``smoothness``, where it has them)."""
    from .records import robot_record  # records -> settings -> recipes -> here: imported when drawn

    family.check_robot(robot)
    rng = random.Random(int(seed))
    ref = record["reference"]
    t = np.asarray(ref["t"], dtype=float)
    n_samples = t.size if family.duration is None else min(t.size, int(round(family.duration / robot.dt)) + 1)
    n_samples = max(n_samples, 2)
    x0, y0, th0 = (float(v) for v in record["initial_pose"])
    out = []
    for k in range(family.n):
        # One fixed draw order per scenario, so changing a range moves only that quantity's draws.
        lateral, along, heading = (_uniform(rng, getattr(family, f)) for f in ("lateral", "along", "heading"))
        amp = [_uniform(rng, family.disturbance_amplitude) for _ in range(2)]
        freq = _uniform(rng, family.disturbance_frequency)
        phase = [2.0 * math.pi * rng.random() for _ in range(2)]
        lo, hi = family.delay_steps
        delay = lo + min(int((hi - lo + 1) * rng.random()), hi - lo)
        radius = [_uniform(rng, family.radius_scale) for _ in range(2)]
        track = _uniform(rng, family.half_track_scale)
        slip = [_uniform(rng, family.slip) for _ in range(2)]
        tt = t[:n_samples]
        dist = np.column_stack([a * _libm.sin(freq * (tt - tt[0]) + p) for a, p in zip(amp, phase)])
        c, s = math.cos(th0), math.sin(th0)
        pose = np.array([x0 + along * c - lateral * s, y0 + along * s + lateral * c, th0 + heading])
        rob = dataclasses.replace(robot, delay_steps=delay, radius_scale=tuple(radius), half_track_scale=track,
                                  slip=tuple(slip))
        out.append({
            "name": f"{record['name'] or 'reference'}{_DRAWN}{k + 1})",
            "reference": {c_: np.asarray(v, dtype=float)[:n_samples] for c_, v in ref.items()},
            "initial_pose": pose,
            "disturbance": dist if any(amp) else None,
            "weight": float(record["weight"]) * family.weight,
            "robot": robot_record(rob),
            # Weighed as the nominal case is, where it has weights of its own (the paper's runner: its cells).
            **{key: record[key] for key in ("cell_weights", "smoothness") if record.get(key) is not None},
        })
    return out
