"""Which numbers of a fuzzy system a search may change, within which bounds, tied how: :func:`tunable`.

:func:`tunable` lists every membership-function parameter, every rule consequent and every rule weight of a
:class:`~fpid_core.fuzzy.FIS` as a :class:`TunableParameter` (name, value, bounds, free or fixed). By default
the MF parameters are free and the rules fixed. :meth:`Tunable.vector` reads the free, untied parameters of a
system as a real vector and :meth:`Tunable.apply` writes such a vector back as a new system, so any optimizer
over a box can search the fuzzy system itself. Rule consequents are searched as real numbers and rounded to
term indices.

Ties keep the search space small and every candidate a valid system:

- :meth:`Tunable.share`: several parameters take the value of the first (e.g. one sigma for all sets);
- :meth:`Tunable.symmetric`: the Gaussian sets of a variable mirrored about the middle of its range (centre
  of set ``n-1-i`` = the mirror of set ``i``'s, the middle set's centre fixed) with one shared sigma;
- ordered breakpoints: a candidate's triangle or trapezoid points are sorted, and Gaussian centres of a
  variable kept in increasing order (``apply(..., order_centres=True)``, the default), so a search never
  produces an invalid set or swaps the meaning of two linguistic terms.

Names: ``input.E.NB.1`` (parameter 1 of set NB of input E, MATLAB's order: gaussmf ``[sigma, c]``),
``rule.12.consequent.0``, ``rule.12.weight`` (rules counted from 0).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from .. import _core
from .fis import FIS, MembershipFunction, Variable, split_code
from .type2 import refuse_type2

#: Per MF type, which parameters are widths (searched in (0, span]); the others are positions in the range.
_WIDTHS = {"gaussmf": (0,), "gauss2mf": (0, 2), "gbellmf": (0, 1)}
_SLOPES = {"sigmf": (0,), "dsigmf": (0, 2), "psigmf": (0, 2)}


@dataclasses.dataclass
class TunableParameter:
    """One number of a fuzzy system: its name, value, search bounds and whether the search may change it."""

    name: str
    value: float
    lower: float
    upper: float
    free: bool = True


class Tunable:
    """The tunable parameters of one fuzzy system (see the module notes); made by :func:`tunable`."""

    def __init__(self, fis: FIS, parameters: list[TunableParameter], where: list[tuple]) -> None:
        self.fis = fis
        self.parameters = parameters
        self._where = where  # per parameter: ("mf", kind, var, mf, k) | ("consequent", rule, j) | ("weight", rule)
        self._index = {p.name: i for i, p in enumerate(parameters)}
        self._tie: dict[int, tuple[int, float, float]] = {}  # i -> (source, scale, offset): value = scale*src + offset

    # -- choosing --------------------------------------------------------------------------------------
    def __getitem__(self, name: str) -> TunableParameter:
        return self.parameters[self._lookup(name)]

    def _lookup(self, name: str) -> int:
        if name not in self._index:
            import difflib

            close = difflib.get_close_matches(name, list(self._index), n=1)
            raise KeyError(f"no tunable parameter {name!r}" + (f"; did you mean {close[0]!r}?" if close else ""))
        return self._index[name]

    def free(self, *patterns: str) -> Tunable:
        """Free the parameters whose names start with any of ``patterns`` (e.g. ``"rule."``)."""
        return self._set_free(patterns, True)

    def fix(self, *patterns: str) -> Tunable:
        """Fix the parameters whose names start with any of ``patterns`` (``"input.E"``: all of input E)."""
        return self._set_free(patterns, False)

    def _set_free(self, patterns: Sequence[str], free: bool) -> Tunable:
        what = "free" if free else "fix"
        for pat in patterns:
            if not isinstance(pat, str):
                raise TypeError(f"{what}() takes name prefixes (strings), got {type(pat).__name__} {pat!r}")
        hits = [p for p in self.parameters if any(p.name.startswith(pat) for pat in patterns)]
        if not hits:
            raise KeyError(f"no tunable parameter starts with {', '.join(map(repr, patterns))}")
        for p in hits:
            p.free = free
        return self

    def share(self, *names: str) -> Tunable:
        """The parameters ``names[1:]`` take the value of ``names[0]`` in every candidate."""
        src = self._lookup(names[0])
        for n in names[1:]:
            self._tie[self._lookup(n)] = (src, 1.0, 0.0)
        return self

    def symmetric(self, kind: str, variable: str) -> Tunable:
        """Mirror the Gaussian sets of a variable about the middle of its range and share one sigma (the
        searched centres, of the lower half's sets, are bounded by the middle)."""
        var = self._variable(kind, variable)
        if not var.mfs or any(mf.type != "gaussmf" for mf in var.mfs):
            raise ValueError(f"symmetric() needs a variable of gaussmf sets; {kind} {variable!r} has "
                             f"{sorted({mf.type for mf in var.mfs})}")
        mid = 0.5 * (var.range[0] + var.range[1])
        names = [mf.name for mf in var.mfs]
        n = len(names)
        self.share(*[f"{kind}.{variable}.{m}.0" for m in names])
        for i in range(n // 2):
            # centre of set n-1-i = 2 mid - centre of set i; set i stays in the lower half, so that no
            # candidate's mirror swaps the two halves' terms
            lower = self[f"{kind}.{variable}.{names[i]}.1"]
            lower.upper = min(lower.upper, mid)
            self._tie[self._lookup(f"{kind}.{variable}.{names[n - 1 - i]}.1")] = (
                self._lookup(f"{kind}.{variable}.{names[i]}.1"), -1.0, 2.0 * mid)
        if n % 2:
            p = self[f"{kind}.{variable}.{names[n // 2]}.1"]
            p.value, p.free = mid, False
        return self

    def _variable(self, kind: str, name: str) -> Variable:
        if kind not in ("input", "output"):
            raise ValueError(f"kind must be 'input' or 'output', got {kind!r}")
        for v in (self.fis.inputs if kind == "input" else self.fis.outputs):
            if v.name == name:
                return v
        raise KeyError(f"the system has no {kind} named {name!r}")

    # -- records ---------------------------------------------------------------------------------------
    def to_record(self) -> dict:
        """JSON-ready: every parameter's value, bounds and freedom, and the ties (for a saved tuning run)."""
        return {"parameters": [[p.name, p.value, p.lower, p.upper, p.free] for p in self.parameters],
                "ties": [[i, src, scale, offset] for i, (src, scale, offset) in sorted(self._tie.items())]}

    @classmethod
    def from_record(cls, fis: FIS, record: Any) -> Tunable:
        """The Tunable :meth:`to_record` wrote, for ``fis`` (a system of the same structure)."""
        t = tunable(fis)
        try:
            rows, ties = record["parameters"], record["ties"]
            if [r[0] for r in rows] != [p.name for p in t.parameters]:
                raise ValueError("tunable record: its parameters are not those of this system")
            for p, (_, value, lower, upper, free) in zip(t.parameters, rows):
                p.value, p.lower, p.upper, p.free = float(value), float(lower), float(upper), bool(free)
            for i, src, scale, offset in ties:
                t._tie[int(i)] = (int(src), float(scale), float(offset))
        except (KeyError, TypeError, ValueError, IndexError) as e:
            raise ValueError(f"tunable record is malformed: {e}") from None
        return t

    # -- the search space ------------------------------------------------------------------------------
    def _searched(self) -> list[int]:
        return [i for i, p in enumerate(self.parameters) if p.free and i not in self._tie]

    @property
    def names(self) -> list[str]:
        """The names of the searched coordinates, in the order of :meth:`vector`."""
        return [self.parameters[i].name for i in self._searched()]

    def bounds(self) -> np.ndarray:
        """The box of the searched coordinates, shape ``(n, 2)``.

        Raises
        ------
        ValueError
            When a bound is not finite, a lower bound is not below its upper one, or a corner of the box gives
            an invalid system (e.g. a sigma bound at or below 0): the message names the parameter or the set.
        """
        searched = self._searched()
        if not searched:
            raise ValueError("bounds: no parameter is searched (every one is fixed or tied); free some with .free(...)")
        box = np.array([[self.parameters[i].lower, self.parameters[i].upper] for i in searched], dtype=float)
        for (lo, hi), name in zip(box, self.names):
            if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
                raise ValueError(f"bounds of {name}: must be finite with lower < upper, got [{lo!r}, {hi!r}]")
        for corner, side in ((box[:, 0], "lower"), (box[:, 1], "upper")):
            try:
                self.apply(corner)
            except ValueError as e:
                raise ValueError(f"bounds: the {side} bounds give an invalid system: {e}") from None
        return box

    def vector(self, fis: FIS | None = None) -> np.ndarray:
        """The searched coordinates of ``fis`` (default: the system this was made from)."""
        values = self.parameters if fis is None else tunable(fis).parameters
        if len(values) != len(self.parameters):
            raise ValueError("fis does not have the structure this Tunable was made for")
        return np.array([values[i].value for i in self._searched()], dtype=float)

    def apply(self, x: Any, fis: FIS | None = None, *, order_centres: bool = True) -> FIS:
        """A new system: ``fis`` (default the original) with the searched coordinates set to ``x``.

        Tied parameters follow their sources, fixed ones take their :class:`TunableParameter` value. Then, so
        that every ``x`` gives a valid system in which each term keeps its meaning, in the sets and variables
        that change: triangle, trapezoid, s, z and pi parameters are sorted, a ``pwlmf``'s x values sorted,
        Gaussian centres kept increasing (``order_centres``); a consequent is rounded half to even and
        clipped to the output's terms (its NOT and hedge kept); a weight clipped to ``[0, 1]``. This is the
        C++ core's parameter map, the same a closed-loop tuning applies in place per candidate.

        Raises
        ------
        ValueError
            On a wrong shape, a non-finite entry, or values that make a set invalid (naming the set).
        """
        base = self.fis if fis is None else fis
        x = self._coordinates(x)
        spec = self._parameter_map(base, order_centres=order_centres).apply(x, base._to_spec())
        return FIS._from_spec(spec, clamp_inputs=base.clamp_inputs, no_fire_value=base.no_fire_value)

    def _coordinates(self, x: Any) -> np.ndarray:
        x = np.asarray(x, dtype=float).reshape(-1)
        n = len(self._searched())
        if x.shape != (n,):
            raise ValueError(f"x must have {n} entries (Tunable.names), got shape {x.shape}")
        if not np.all(np.isfinite(x)):
            raise ValueError("x must be finite")
        return x

    def _parameter_map(self, fis: FIS | None = None, *, order_centres: bool = True) -> _core.ParameterMap:
        """The C++ form of :meth:`apply` for ``fis`` (default the original): which numbers a vector sets.

        Every searched and tied parameter, and every fixed one whose value differs from ``fis``'s, becomes a
        link ``value = scale * x[source] + offset`` (``source = -1``: a constant); a chain of ties is composed.
        """
        base = self.fis if fis is None else fis
        if not isinstance(base, FIS):
            raise TypeError(f"fis must be a fpid_core.fuzzy.FIS, got {type(base).__name__}")
        current = tunable(base).parameters
        if len(current) != len(self.parameters):
            raise ValueError("fis does not have the structure this Tunable was made for")
        column = {i: k for k, i in enumerate(self._searched())}

        def resolve(i: int, seen: tuple[int, ...]) -> tuple[int, float, float]:
            # (source column or -1, scale, offset) of parameter i.
            if i in seen:
                raise ValueError(f"parameters {', '.join(self.parameters[j].name for j in seen)} are tied in a cycle")
            if i in self._tie:
                src, scale, offset = self._tie[i]
                col, s2, o2 = resolve(src, seen + (i,))
                return col, scale * s2, scale * o2 + offset
            if i in column:
                return column[i], 1.0, 0.0
            return -1, 0.0, self.parameters[i].value

        links = []
        for i, w in enumerate(self._where):
            col, scale, offset = resolve(i, ())
            if col < 0 and offset == current[i].value:
                continue  # fixed at the value fis already has
            if w[0] == "mf":
                slot = (f"{w[1]}_mf", w[2], w[3], w[4])
            elif w[0] == "consequent":
                slot = ("consequent", w[1], w[2], 0)
            else:
                slot = ("weight", w[1], 0, 0)
            links.append((*slot, col, scale if col >= 0 else 1.0, offset))
        return _core.ParameterMap(links, len(column), base._to_spec(), order_centres)


def _mf_bounds(mf: MembershipFunction, k: int, lo: float, hi: float) -> tuple[float, float]:
    span = hi - lo
    if k in _WIDTHS.get(mf.type, ()):
        return 1e-3 * span, span
    if k in _SLOPES.get(mf.type, ()):
        return -100.0 / span, 100.0 / span
    if mf.type == "gbellmf" and k == 1:
        return 0.1, 10.0
    if mf.type == "pwlmf" and k % 2 == 1:  # a point's membership
        return 0.0, 1.0
    return lo, hi


def tunable(fis: FIS) -> Tunable:
    """Every MF parameter (free), rule consequent and rule weight (fixed) of ``fis`` (see the module notes).

    Bounds: positions within the variable's range, widths in ``[1e-3, 1] x`` its span, slopes within
    ``+-100 / span``; a consequent within ``[1, number of terms]``; a weight in ``[0, 1]``. Sugeno output
    terms (``constant``, ``linear``) are free within ``+-10 x`` the output span.
    """
    refuse_type2(fis, "tunable() (the parameters a search may change)")
    if not isinstance(fis, FIS):
        raise TypeError(f"fis must be a fpid_core.fuzzy.FIS, got {type(fis).__name__}")
    params: list[TunableParameter] = []
    where: list[tuple] = []
    for kind, variables in (("input", fis.inputs), ("output", fis.outputs)):
        for vi, var in enumerate(variables):
            lo, hi = var.range
            for mi, mf in enumerate(var.mfs):
                for k, v in enumerate(mf.params):
                    if mf.type in ("constant", "linear"):
                        b = (-10.0 * (hi - lo + abs(v)), 10.0 * (hi - lo + abs(v)))
                    else:
                        b = _mf_bounds(mf, k, lo, hi)
                    params.append(TunableParameter(f"{kind}.{var.name}.{mf.name}.{k}", float(v), *b))
                    where.append(("mf", kind, vi, mi, k))
    for r, rule in enumerate(fis.rules):
        for j, c in enumerate(rule.consequent):
            n_terms = len(fis.outputs[j].mfs)
            # The term index is searched; a NOT (negative index) stays a NOT, a hedge stays that hedge.
            params.append(TunableParameter(f"rule.{r}.consequent.{j}", float(abs(split_code(c)[0])), 1.0, float(max(n_terms, 1)),
                                           False))
            where.append(("consequent", r, j))
        params.append(TunableParameter(f"rule.{r}.weight", float(rule.weight), 0.0, 1.0, False))
        where.append(("weight", r))
    return Tunable(fis, params, where)
