"""Input checks shared across the package: every failure names the parameter and the value."""

from __future__ import annotations

import math
import operator
import secrets
from typing import Any, Optional

import numpy as np

from . import _limits

# A step count within this of an integer counts as that integer, so that duration=60, dt=0.1 (60/0.1 =
# 599.99999999999989 in binary) gives 600 steps rather than 599.
STEP_SLACK = 1e-9


def shown(value: Any) -> str:
    """``repr(value)`` with numpy scalars and arrays written as the Python numbers and lists they hold.

    numpy 2 writes a scalar as ``np.float64(0.2)``; a message should read ``0.2`` under every numpy.
    """
    if isinstance(value, np.generic):
        value = value.item()
    elif isinstance(value, np.ndarray):
        value = value.tolist()
    return repr(value)


def is_real(value: Any) -> bool:
    """A Python or numpy int or float, not a bool (``True`` as a speed is a bug, not 1.0)."""
    return not isinstance(value, (bool, np.bool_)) and isinstance(value, (int, float, np.integer, np.floating))


def number(name: str, value: Any) -> float:
    """A finite real number (bool is refused: ``True`` as a speed is a bug, not 1.0)."""
    if not is_real(value):
        raise TypeError(f"{name} must be a number, got {shown(value)}")
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite, got {v!r}")
    return v


def positive(name: str, value: Any) -> float:
    v = number(name, value)
    if v <= 0.0:
        raise ValueError(f"{name} must be > 0, got {v!r}")
    return v


def closest(value: Any, known: Any) -> str:
    """``"did you mean 'x'?"`` with the known name closest to ``value``, or ``"use a, b, ..."`` when none is."""
    import difflib

    close = difflib.get_close_matches(str(value), list(known), n=1)
    return f"did you mean {close[0]!r}?" if close else f"use {', '.join(known)}"


def choice(name: str, value: Any, options: tuple[str, ...]) -> str:
    if not isinstance(value, str):
        raise TypeError(f"{name} must be a string, one of {', '.join(options)}; got {value!r}")
    if value not in options:
        raise ValueError(f"{name} must be one of {', '.join(options)}; got {value!r}")
    return value


def float_array(name: str, value: Any) -> np.ndarray:
    """Convert to a float64 array without silently dropping imaginary parts or accepting strings."""
    if isinstance(value, (str, bytes)):
        raise TypeError(f"{name} must be an array of real numbers, got {value!r}")
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError):  # a ragged nested list, an object numpy cannot read
        raise TypeError(f"{name} must be an array of real numbers, got {type(value).__name__} {value!r:.80}") from None
    if np.iscomplexobj(arr):
        raise TypeError(f"{name} must be real, got a complex array")
    if not np.issubdtype(arr.dtype, np.number):
        raise TypeError(f"{name} must be an array of real numbers, got dtype {arr.dtype}")
    return np.array(arr, dtype=np.float64)


def finite(name: str, arr: np.ndarray) -> None:
    bad = np.flatnonzero(~np.isfinite(arr.reshape(-1)))
    if bad.size:
        k = int(bad[0])
        where = tuple(map(int, np.unravel_index(k, arr.shape))) if arr.ndim > 1 else k
        raise ValueError(f"{name} is not finite at index {where}: {shown(arr.reshape(-1)[k])}")


def column(name: str, value: Any) -> np.ndarray:
    """A finite 1-D float64 array."""
    arr = float_array(name, value)
    if arr.ndim != 1:
        raise ValueError(f"{name} must be 1-D, got shape {arr.shape}")
    finite(name, arr)
    return arr


def pose(name: str, value: Any, size: int = 3) -> np.ndarray:
    arr = float_array(name, value)
    if arr.shape != (size,):
        what = "(x, y, theta)" if size == 3 else "(x, y)"
        raise ValueError(f"{name} must have {size} entries {what}, got shape {arr.shape}")
    finite(name, arr)
    return arr


def strictly_increasing(name: str, t: np.ndarray) -> None:
    bad = np.flatnonzero(np.diff(t) <= 0.0)
    if bad.size:
        k = int(bad[0]) + 1
        raise ValueError(
            f"{name} must be strictly increasing: {name}[{k}] = {shown(t[k])} <= {name}[{k - 1}] = {shown(t[k - 1])} "
            f"(first bad index {k})"
        )


def steps(span: float, step: float, what: str) -> int:
    """``floor(span / step)`` up to STEP_SLACK, the number of whole steps of a path, refused before anything is
    allocated when the path's samples (steps + 1) would pass the ``samples`` limit or the ratio overflows."""
    ratio = span / step
    _limits.check("samples", ratio + 1.0, f"the number of samples {what}")
    return math.floor(ratio + STEP_SLACK)


def time_grid(dt: Any, duration: Any) -> np.ndarray:
    """``t = k dt`` for ``k = 0..N``, ``N = floor(duration / dt)`` (up to STEP_SLACK)."""
    dt = positive("dt", dt)
    duration = positive("duration", duration)
    n = steps(duration, dt, f"of duration={duration!r} at dt={dt!r}")
    if n < 1:
        raise ValueError(f"duration={duration!r} is shorter than one time step dt={dt!r}")
    return np.arange(n + 1, dtype=np.float64) * dt


def threads(value: Any) -> int:
    """A thread count for the C++ core: None means all cores (0 in the core), else a positive integer."""
    if value is None:
        return 0
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise ValueError(f"threads must be a positive integer or None, got {shown(value)}")
    return int(value)


def integer(name: str, value: Any, minimum: int) -> int:
    """An integer >= ``minimum`` (bool refused)."""
    if isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name} must be an integer, got {shown(value)}")
    try:
        v = operator.index(value)
    except TypeError:
        raise TypeError(f"{name} must be an integer, got {type(value).__name__} {value!r}") from None
    if v < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {v}")
    return v


def flag(name: str, value: Any) -> bool:
    """``value`` if it is True or False (numpy's too); TypeError naming ``name`` otherwise."""
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name} must be True or False, got {value!r}")
    return bool(value)


def real(name: str, value: Any, *, minimum: Optional[float] = None, positive: bool = False,
         maximum: Optional[float] = None) -> float:
    """A finite real, optionally >= ``minimum``, <= ``maximum`` or > 0 (bool refused)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"{name} must be a real number, got {type(value).__name__} {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite, got {v}")
    if positive and not v > 0:
        raise ValueError(f"{name} must be > 0, got {v}")
    if minimum is not None and v < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {v}")
    if maximum is not None and v > maximum:
        raise ValueError(f"{name} must be <= {maximum}, got {v}")
    return v


def magnitude(name: str, value: Any, *, positive: bool = False, why: str = "") -> float:
    """A number >= 0 (> 0 when ``positive``) where +inf means "none" or "never": a cost, a bound, a limit."""
    if not is_real(value):
        raise TypeError(f"{name} must be a number, got {shown(value)}")
    v = float(value)
    if math.isnan(v) or v < 0 or (positive and v == 0):
        raise ValueError(f"{name} must be {'> 0' if positive else '>= 0'}{why}, got {shown(value)}")
    return v


def seed(seed: Any) -> int:
    """A 64-bit seed: an int, a numpy Generator (one draw from it) or None (fresh entropy)."""
    if seed is None:
        return secrets.randbits(64)
    if isinstance(seed, np.random.Generator):
        return int(seed.integers(0, 2**64, dtype=np.uint64))
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)):
        raise TypeError(f"seed must be None, an int or a numpy.random.Generator, got {type(seed).__name__}")
    s = int(seed)
    if not 0 <= s < 2**64:
        raise ValueError(f"seed must be in [0, 2**64), got {s}")
    return s
