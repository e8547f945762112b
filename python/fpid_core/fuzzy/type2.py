"""Interval type-2 fuzzy systems (MATLAB's ``mamfistype2`` / ``sugfistype2``): a type-1 system of upper
membership functions, a lower one under each set, and type reduction (docs/type2.md)."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import _core
from .._checks import choice as _choice
from .._checks import float_array as _float_array
from .._checks import number as _number
from .fis import FIS, MembershipFunction, Variable, evaluate_rows, sampling_key

__all__ = ["TYPE_REDUCTION_METHODS", "LowerMF", "Type2FIS", "Type2Trace", "refuse_type2"]

# MATLAB's TypeReductionMethod names; karnikmendel is its default and fpid's.
TYPE_REDUCTION_METHODS = ("karnikmendel", "ekm", "iasc", "eiasc")


@dataclass(frozen=True)
class LowerMF:
    """The lower membership function under a type-2 set, from its upper one ``u``:
    ``scale * max(0, (u - lag) / (1 - lag))``, with the left lag left of the set's peak and the right lag
    right of it.

    Parameters
    ----------
    scale : float, optional
        MATLAB's ``LowerScale``, the lower set's height, in (0, 1]. Default 1.
    lag : float or sequence of 1 or 2 floats, optional
        MATLAB's ``LowerLag``: the upper membership at which the lower set starts rising, one value or
        ``(left, right)``, each in [0, 1). Two values only for sets with two sides (trimf, trapmf, pimf,
        gaussmf, gauss2mf, gbellmf). Default 0: with scale 1, the lower set is the upper one.
    """

    scale: float = 1.0
    lag: tuple[float, ...] = (0.0,)

    def __post_init__(self) -> None:
        scale = _number("LowerScale", self.scale)
        lag = (self.lag,) if isinstance(self.lag, (int, float, np.floating, np.integer)) else self.lag
        if isinstance(lag, (str, bytes)) or not isinstance(lag, Iterable):
            raise TypeError(f"LowerLag must be a number or a sequence of 1 or 2 numbers, got {self.lag!r}")
        lag = tuple(_number("LowerLag", v) for v in lag)
        if not 0.0 < scale <= 1.0:
            raise ValueError(f"LowerScale must be in (0, 1], got {scale!r}")
        if len(lag) not in (1, 2):
            raise ValueError(f"LowerLag must hold one or two values, got {len(lag)}: {lag!r}")
        for k, v in enumerate(lag):
            if not 0.0 <= v < 1.0:
                raise ValueError(f"LowerLag[{k}] must be in [0, 1), got {v!r}")
        object.__setattr__(self, "scale", scale)
        object.__setattr__(self, "lag", lag)

    def _to_core(self) -> _core.LowerMF:
        return _core.LowerMF(self.scale, list(self.lag))

    def __call__(self, upper: MembershipFunction, x: Any) -> np.ndarray:
        """The lower membership under ``upper`` at ``x``."""
        return _core.lower_membership(upper._to_core(), self._to_core(), _float_array("x", x))


@dataclass
class Type2Trace:
    """One type-2 evaluation seen from inside: ``firing_lower <= firing_upper`` per rule (after the rule weight),
    the type-reduced interval ``[y_lower, y_upper]`` of each output and the crisp outputs, its midpoints."""

    firing_lower: np.ndarray
    firing_upper: np.ndarray
    y_lower: np.ndarray
    y_upper: np.ndarray
    outputs: np.ndarray


def _table(kind: str, vars_: Sequence[Variable], lower: Any) -> tuple[tuple[LowerMF, ...], ...]:
    """One LowerMF per set: ``lower`` is a LowerMF for all, or one sequence of them per variable."""
    if isinstance(lower, LowerMF):
        return tuple((lower,) * len(v.mfs) for v in vars_)
    rows = tuple(tuple(r) for r in lower)
    if len(rows) != len(vars_):
        raise ValueError(f"{kind}_lower must have {len(vars_)} entries (one per {kind}), got {len(rows)}")
    for i, (row, v) in enumerate(zip(rows, vars_)):
        if len(row) != len(v.mfs):
            raise ValueError(f"{kind}_lower[{i}] must have {len(v.mfs)} LowerMF (one per set of '{v.name}'), got {len(row)}")
        for m, item in enumerate(row):
            if not isinstance(item, LowerMF):
                raise TypeError(f"{kind}_lower[{i}][{m}] must be a LowerMF, got {item!r}")
    return rows


class Type2FIS:
    """An interval type-2 fuzzy system: MATLAB's ``mamfistype2`` (Mamdani) or ``sugfistype2`` (Sugeno).

    Parameters
    ----------
    upper : FIS
        The type-1 system of upper membership functions: variables, rules, operators. Mamdani systems take
        ``defuzz="centroid"`` (the type reduction is a centroid); Sugeno ``wtaver`` or ``wtsum``.
    input_lower : LowerMF or sequence of sequences of LowerMF, optional
        The lower set under every input set (one LowerMF for all, or ``[input][set]``). Default
        ``LowerMF()``: lower = upper.
    output_lower : LowerMF or sequence of sequences of LowerMF, optional
        The same for Mamdani output sets. Sugeno outputs stay type-1 (constant, linear), as in MATLAB.
    type_reduction : {"karnikmendel", "ekm", "iasc", "eiasc"}, optional
        MATLAB's ``TypeReductionMethod``. All four find the same interval (within 1e-12); Karnik-Mendel
        (default) reproduces the type-1 system to the bit when lower = upper.

    Notes
    -----
    Firing intervals: the AND / OR operators applied to the lower memberships give ``w_lower``, to the upper
    ones ``w_upper``; NOT swaps the bounds (``[1 - u, 1 - l]``). The crisp output is the midpoint of the
    type-reduced interval. Not supported: NOT and hedges on Sugeno consequents. Evaluation is thread-safe.
    """

    def __init__(
        self,
        upper: FIS,
        input_lower: Any = None,
        output_lower: Any = None,
        *,
        type_reduction: str = "karnikmendel",
    ) -> None:
        if not isinstance(upper, FIS):
            raise TypeError(f"upper must be a FIS, got {type(upper).__name__}")
        self._upper = upper
        self._in = _table("input", upper.inputs, LowerMF() if input_lower is None else input_lower)
        if upper.type == "sugeno" and output_lower is not None:
            raise ValueError("output_lower: a type-2 Sugeno system's outputs are type-1 (constant or linear); "
                             "leave output_lower None")
        self._out = () if upper.type == "sugeno" else _table(
            "output", upper.outputs, LowerMF() if output_lower is None else output_lower)
        self._tr = _choice("type_reduction", type_reduction, TYPE_REDUCTION_METHODS)
        self._engines: dict[tuple[int, str], _core.Type2Engine] = {}

    @classmethod
    def from_type1(cls, fis: FIS, scale: float = 1.0, lag: Any = 0.0, *, type_reduction: str = "karnikmendel") -> Type2FIS:
        """``fis`` made type-2 with the same footprint ``LowerMF(scale, lag)`` under every set."""
        lower = LowerMF(scale, lag)
        return cls(fis, lower, None if fis.type == "sugeno" else lower, type_reduction=type_reduction)

    upper = property(lambda self: self._upper, doc="The type-1 system of upper membership functions.")
    input_lower = property(lambda self: self._in, doc="LowerMF of each input set, [input][set].")
    output_lower = property(lambda self: self._out, doc="LowerMF of each Mamdani output set, [output][set].")
    type_reduction = property(lambda self: self._tr)
    name = property(lambda self: self._upper.name)
    type = property(lambda self: self._upper.type)
    inputs = property(lambda self: self._upper.inputs)
    outputs = property(lambda self: self._upper.outputs)
    rules = property(lambda self: self._upper.rules)
    n_inputs = property(lambda self: self._upper.n_inputs)
    n_outputs = property(lambda self: self._upper.n_outputs)
    clamp_inputs = property(lambda self: self._upper.clamp_inputs)
    no_fire_value = property(lambda self: self._upper.no_fire_value)

    def _engine(self, samples: int = 101, sampling: str = "linspace") -> _core.Type2Engine:
        """The compiled C++ engine for this system and output sampling (cached); ValueError names the part at fault."""
        key = sampling_key(samples, sampling)
        eng = self._engines.get(key)
        if eng is None:
            spec = _core.Type2Spec(
                self._upper._to_spec(),
                [[m._to_core() for m in row] for row in self._in],
                [[m._to_core() for m in row] for row in self._out],
                self._tr,
            )
            eng = _core.Type2Engine(spec, key[0], key[1], self._upper.clamp_inputs, self._upper.no_fire_value)
            self._engines[key] = eng
        return eng

    def validate(self) -> None:
        """Raise ValueError if the system cannot be evaluated."""
        self._engine()

    def evaluate(self, X: Any, samples: int = 101, sampling: str = "linspace", threads: int | None = None) -> Any:
        """Crisp outputs (midpoints of the type-reduced intervals), as :meth:`FIS.evaluate`: one input vector
        ``(n_inputs,)`` or a batch ``(n, n_inputs)``, evaluated in C++ without the GIL."""
        return evaluate_rows(self._engine(samples, sampling), X, threads)

    __call__ = evaluate

    def trace(self, x: Any, samples: int = 101, sampling: str = "linspace") -> Type2Trace:
        """Firing intervals and the type-reduced output intervals of one evaluation."""
        d = self._engine(samples, sampling).trace(_float_array("x", x))
        return Type2Trace(**{k: np.asarray(v) for k, v in d.items()})

    def _key(self) -> tuple:
        return (self._upper._key(), self._in, self._out, self._tr)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Type2FIS) and self._key() == other._key()

    # Unhashable, as __eq__ compares values; typeshed declares object.__hash__ a method, so None is "wrong".
    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return f"<Type2FIS '{self.name}' {self.type}, type reduction {self._tr}, upper:\n{self._upper!r}>"


def refuse_type2(fis: Any, what: str) -> None:
    """Raise TypeError naming type-2 when ``fis`` is a :class:`Type2FIS` that ``what`` cannot take."""
    if isinstance(fis, Type2FIS):
        raise TypeError(f"{what} does not support interval type-2 systems (Type2FIS '{fis.name}'); "
                        "MATLAB's .fis format (write_fis) holds them")
