"""Elementwise math from the C library, for the numbers a result depends on outside the closed loop.

numpy's own kernels for ``sin``, ``arctan2``, ``power``, ``log10``, ... are SIMD code that changes between
numpy releases (and CPUs): from numpy 1.26 to 2.x ``np.arctan2`` moves by 1 ulp on most chords of the
infinity path, and a 1-ulp change of a reference sample sends a tuning run elsewhere. Reference paths and the
tuner's log-scaled coordinates are therefore computed here, by the core's plain ``std::`` calls, so the
same seed gives the same bits whatever numpy is installed. Plain arithmetic (``+ - * /``, ``sqrt``) is
correctly rounded in IEEE 754 and needs no such care.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from . import _core


def _unary(f: Any, x: Any) -> np.ndarray:
    a = np.asarray(x, dtype=float)
    return np.asarray(f(np.ascontiguousarray(a.reshape(-1)))).reshape(a.shape)


def _binary(f: Any, a: Any, b: Any) -> np.ndarray:
    a, b = np.broadcast_arrays(np.asarray(a, dtype=float), np.asarray(b, dtype=float))
    out = f(np.ascontiguousarray(a.reshape(-1)), np.ascontiguousarray(b.reshape(-1)))
    return np.asarray(out).reshape(a.shape)


def sin(x: Any) -> np.ndarray:
    return _unary(_core.libm_sin, x)


def cos(x: Any) -> np.ndarray:
    return _unary(_core.libm_cos, x)


def exp10(x: Any) -> np.ndarray:
    """``10 ** x``."""
    return _unary(_core.libm_exp10, x)


def log10(x: Any) -> np.ndarray:
    return _unary(_core.libm_log10, x)


def arctan2(y: Any, x: Any) -> np.ndarray:
    return _binary(_core.libm_atan2, y, x)


def hypot(x: Any, y: Any) -> np.ndarray:
    return _binary(_core.libm_hypot, x, y)
