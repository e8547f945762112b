"""The :class:`FIS` object: a Mamdani or Sugeno fuzzy inference system evaluated by the C++ core."""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import _core, _limits
from .._limits import current_limits
from .._schema import deprecated
from .._checks import choice as _choice
from .._checks import closest as _closest
from .._checks import float_array as _float_array
from .._checks import number as _number
from .._checks import threads as _threads
from .membership import MF_TYPES, OUTPUT_TERMS

FIS_TYPES = ("mamdani", "sugeno")
# The operator families (formulas in docs/fuzzy.md and cpp/include/fpid/fuzzy/spec.hpp): T-norms for AND and
# implication, S-norms for OR and aggregation. 'sum' is MATLAB's aggregation sum, 'unbounded_sum' fuzzylite's
# name for the same a + b; each is written back as it was given.
T_NORMS = (
    "min",
    "prod",
    "bounded_difference",
    "drastic_product",
    "einstein_product",
    "hamacher_product",
    "nilpotent_minimum",
)
S_NORMS = (
    "max",
    "probor",
    "sum",
    "bounded_sum",
    "drastic_sum",
    "einstein_sum",
    "hamacher_sum",
    "nilpotent_maximum",
    "normalized_sum",
    "unbounded_sum",
)
AND_METHODS = IMP_METHODS = T_NORMS
OR_METHODS = AGG_METHODS = S_NORMS
# Other writers' names for the same operators (GNU Octave's toolkit, fuzzylite's class names once snake_cased).
_T_ALIASES = {"algebraic_product": "prod", "minimum": "min"}
_S_ALIASES = {"algebraic_sum": "probor", "maximum": "max"}
# The defuzzification methods (the engine's list is spec.hpp's kDefuzzNames) and what each computes on the output's
# samples. MATLAB's (as its defuzz) and fuzzylite 6's (what a system read from FLL or FCL takes) differ for
# the bisector and the maxima: docs/fuzzy.md, "Defuzzification".
DEFUZZ_MEANINGS = {
    "centroid": "the centroid",
    "bisector": "MATLAB's bisector, the first sample where the running area reaches half",
    "mom": "MATLAB's mean of maximum, the mean of all samples at the maximum",
    "som": "MATLAB's smallest of maximum, the sample of smallest |x| at the maximum",
    "lom": "MATLAB's largest of maximum, the sample of largest |x| at the maximum",
    "wtaver": "the weighted average of the rule outputs",
    "wtsum": "the weighted sum of the rule outputs",
    "jfl_cogs": "jFuzzyLogic's COGS, the weighted average of the terms, each at the agg_method of its rules' heights",
    "fl_bisector": "fuzzylite's Bisector, the balance of the areas taken from both ends",
    "fl_mom": "fuzzylite's MeanOfMaximum, the middle of the first run of samples at the maximum",
    "fl_som": "fuzzylite's SmallestOfMaximum, the smallest x at the maximum",
    "fl_lom": "fuzzylite's LargestOfMaximum, the largest x at the maximum",
}
DEFUZZ_METHODS = tuple(DEFUZZ_MEANINGS)
FUZZYLITE_DEFUZZ = tuple(m for m in DEFUZZ_METHODS if m.startswith("fl_"))
# Each fuzzylite method and the MATLAB method of the same name, both ways.
DEFUZZ_COUNTERPART = {m: m[3:] for m in FUZZYLITE_DEFUZZ} | {m[3:]: m for m in FUZZYLITE_DEFUZZ}
# Where an output is sampled (engine.hpp): MATLAB's endpoints-included grid, fuzzylite's cell midpoints, and
# jFuzzyLogic's cell starts, stepped by a running sum of (hi - lo) / samples from lo.
SAMPLINGS = ("linspace", "midpoint", "stepped")
WEIGHTED_DEFUZZ = ("wtaver", "wtsum", "jfl_cogs")
CONNECTIVES = ("and", "or")


def norm_name(param: str, value: Any, options: tuple[str, ...]) -> str:
    """``value`` as one of ``options`` (a T-norm or S-norm family), its aliases normalised.

    Any letter case; fuzzylite's class names (``AlgebraicProduct``, ``EinsteinSum``, ...) read as their snake_case
    form; ``algebraic_product`` -> ``prod``, ``algebraic_sum`` -> ``probor``, ``minimum`` -> ``min``,
    ``maximum`` -> ``max``.

    Raises
    ------
    TypeError
        If ``value`` is not a string.
    ValueError
        If it names no operator of ``options``; the message names ``param`` and the closest known name.
    """
    if not isinstance(value, str):
        raise TypeError(f"{param} must be a string, one of {', '.join(options)}; got {value!r}")
    t = options is T_NORMS
    aliases, other = (_T_ALIASES, S_NORMS + tuple(_S_ALIASES)) if t else (_S_ALIASES, T_NORMS + tuple(_T_ALIASES))
    snake = re.sub(r"(?<=[a-z0-9])(?=[A-Z])", "_", value.strip()).lower()
    name = aliases.get(snake, snake)
    if name not in options:
        kind, wrong = ("T-norm", "an S-norm") if t else ("S-norm", "a T-norm")
        hint = f"that is {wrong}" if snake in other else _closest(snake, options + tuple(aliases))
        raise ValueError(f"{param} {value!r} is not a known {kind} ({', '.join(options)}); {hint}")
    return name


# -- hedges -----------------------------------------------------------------------------------------------
# A rule entry is an MF index with an optional hedge in its first two decimals, as MATLAB-compatible .fis
# files write it (GNU Octave's fuzzy-logic-toolkit reads the .xy of a code as the power xy / 10): 2.2 = "very
# MF 2" (mu^2), -1.05 = "not somewhat MF 1" (1 - mu^0.5), 3.3 = extremely (mu^3), 1.4 = very very (mu^4).
HEDGES = {5: "somewhat", 20: "very", 30: "extremely", 40: "very very"}
# fuzzylite 6's hedges that are not powers of mu, by name (a Rule's ``hedges``) and the core's code for each:
# fl_extremely 2 mu^2 up to mu = 0.5, 1 - 2 (1 - mu)^2 above (not the toolkit's cube, code .3); fl_seldom
# sqrt(mu / 2) up to 0.5, 1 - sqrt((1 - mu) / 2) above; fl_any 1 whatever mu.
FUZZYLITE_HEDGES = {"fl_extremely": -1.0, "fl_seldom": -2.0, "fl_any": -3.0}
_HEDGE_NAMES = {v: k for k, v in FUZZYLITE_HEDGES.items()}
# fuzzylite's hedge words on a consequent (a Rule's ``consequent_hedges``), which apply to the rule's activation
# degree w: the core's code for each (very w^2, somewhat sqrt(w), the others as above; not 1 - w).
DEGREE_HEDGES = {"very": 2.0, "somewhat": 0.5, "extremely": -1.0, "seldom": -2.0, "any": -3.0, "not": -4.0}
_DEGREE_WORDS = {v: k for k, v in DEGREE_HEDGES.items()}
_MAX_DEGREE_HEDGES = 16  # the core's kMaxDegreeHedges (spec.hpp)


def rule_code(name: str, value: Any) -> int | float:
    """A rule entry: an int, or a float code whose two decimals are a hedge (see ``HEDGES``).

    Raises
    ------
    TypeError
        If ``value`` is not a real number.
    ValueError
        If it has more than two decimals, or a hedge without a membership function (``0.2``).
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"{name} must be an MF index (an integer, or a hedged code such as 2.2), got {value!r}")
    if isinstance(value, (int, np.integer)):
        return int(value)
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite, got {v!r}")
    if v.is_integer():
        return int(v)
    hundredths = round(abs(v) * 100)
    if abs(abs(v) * 100 - hundredths) > 1e-6:
        raise ValueError(
            f"{name} = {v!r} is not a hedge code: a hedge takes the first two decimals of an MF index "
            "(.05 somewhat, .2 very, .3 extremely, .4 very very, any other .xy the power xy/10)"
        )
    if hundredths < 100:
        raise ValueError(f"{name} = {v!r} hedges no membership function (its index part is 0)")
    return math.copysign(hundredths / 100, v) if hundredths % 100 else int(math.copysign(hundredths // 100, v))


def split_code(code: int | float) -> tuple[int, float]:
    """(signed MF index, hedge exponent) of a rule entry; exponent 1.0 means no hedge."""
    if isinstance(code, int):
        return code, 1.0
    hundredths = round(abs(code) * 100)
    index = hundredths // 100
    return (index if code > 0 else -index), (hundredths % 100) / 10


def encode(index: int, power: float) -> int | float:
    """The rule entry of signed MF ``index`` with hedge exponent ``power`` (1.0: none); inverse of split_code.

    Raises
    ------
    ValueError
        If ``power`` is not one of the exponents a code can carry (0.1, 0.2, ..., 9.9).
    """
    if power == 1.0 or index == 0:
        return index
    xy = round(power * 10)
    if not (1 <= xy <= 99 and abs(xy - power * 10) < 1e-9):  # 0.3 * 10 is 3.0000000000000004
        raise ValueError(f"hedge exponent {power!r} has no rule code (codes .01 to .99 carry the powers 0.1 to 9.9)")
    return rule_code("index", math.copysign(abs(index) + xy / 100, index))


def with_index(code: int | float, index: int) -> int | float:
    """``code`` with its MF number replaced by ``index`` (>= 1), its NOT and hedge kept."""
    signed, power = split_code(code)
    return encode(int(math.copysign(index, signed)), power)


@dataclass(frozen=True)
class MembershipFunction:
    """One fuzzy set (or a Sugeno output term).

    Parameters
    ----------
    name : str
        Linguistic label, e.g. ``"NB"``.
    type : str
        One of ``MF_TYPES`` (the registry: fpid_core/fuzzy/membership.py). MATLAB's name: gaussmf, gauss2mf,
        trimf, trapmf, gbellmf, sigmf, dsigmf, psigmf, smf, zmf, pimf, or for Sugeno outputs constant and
        linear; or ``pwlmf``, fpid's piecewise-linear set (MATLAB has none; FCL point lists and fuzzylite's
        Discrete read as it).
    params : sequence of float
        Parameters in MATLAB's order, e.g. gaussmf ``[sigma, c]``, trimf ``[a, b, c]``; pwlmf takes points
        ``[x1, mu1, x2, mu2, ...]`` (two or more, x non-decreasing, mu in [0, 1]), holding mu1 left of x1 and
        the last mu right of the last x. ``functionmf`` takes none.
    expression : str, optional
        ``functionmf`` only (fuzzylite's Function): a formula of ``x`` and the system's inputs by name in
        fuzzylite's grammar (numbers, ``+ - * / % ^``, ``~`` to negate, ``!``, ``and``, ``or``, parentheses,
        and its functions: sin, cos, exp, log, sqrt, fabs, pow, min, max, gt, eq, ... ; docs/fuzzy.md). On an
        input ``x`` is the input's value; on a Mamdani output the sample point (and the formula may read
        ``x`` only); as a Sugeno output term ``x`` is the rule's activation degree and the value the term's
        output. Not clipped to [0, 1], as fuzzylite does not clip it. Parsed in the core, bounded by the limits
        ``function_chars`` and ``function_depth``; names are checked when the system is.
    """

    name: str
    type: str
    params: tuple[float, ...]
    expression: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.name, str):
            raise TypeError(f"name must be a string, got {self.name!r}")
        _choice("type", self.type, MF_TYPES)
        try:
            raw = tuple(self.params)
        except TypeError:
            raise TypeError(f"params of '{self.name}' must be a sequence of numbers, got {self.params!r}") from None
        params = tuple(_number(f"params[{k}]", p) for k, p in enumerate(raw))
        object.__setattr__(self, "params", params)
        if not isinstance(self.expression, str):
            raise TypeError(f"expression of '{self.name}' must be a string, got {self.expression!r}")
        if self.type == "functionmf":
            _limits.check("function_chars", len(self.expression), f"the formula of '{self.name}' (characters)")
            _core.check_function(self.expression, current_limits().function_depth)  # syntax; names: the FIS
        elif self.expression:
            raise ValueError(f"expression of '{self.name}': only a functionmf takes one, this is a {self.type}")
        if self.type not in OUTPUT_TERMS:
            _core.membership(self._to_core(), np.zeros(0))  # validates count and shape constraints

    def _to_core(self) -> _core.MembershipFunction:
        return _core.MembershipFunction(self.name, self.type, list(self.params), self.expression)

    def __call__(self, x: Any) -> np.ndarray:
        """Membership degree of each element of ``x`` (an array of the same shape)."""
        return _core.membership(self._to_core(), np.asarray(x, dtype=float))


@dataclass(frozen=True)
class Variable:
    """An input or output variable: a range and the fuzzy sets over it.

    Parameters
    ----------
    name : str
    range : (float, float)
        Universe of discourse ``(lo, hi)`` with ``lo < hi``; a Sugeno output may have ``lo == hi`` (its range
        gives only the no-fire value; fuzzylite's examples have such outputs), which the FIS checks.
    mfs : sequence of MembershipFunction
    defuzz : str or None, optional
        An output's own defuzzification method (one of ``DEFUZZ_METHODS``), as each of fuzzylite's outputs has
        its defuzzifier; None (default): the system's ``defuzz``. In a Mamdani system an output of ``wtaver``
        or ``wtsum`` is a Takagi-Sugeno output (constant, linear or functionmf terms, or fuzzylite's Tsukamoto
        sets: docs/fuzzy.md), as in fuzzylite's hybrid systems; a Sugeno system's outputs take ``wtaver`` or
        ``wtsum``. Inputs take None.
    samples : int or None, optional
        An output's own sample count (>= 2), as each fuzzylite output has its resolution; None (default): the
        ``samples`` of the evaluation. Only on an output that samples (not ``wtaver``, ``wtsum``).
    lock_previous : bool, optional
        fuzzylite's lock-previous, on an output: in a row where no rule concludes it (with a degree > 0) the
        output keeps its last finite value of the earlier rows, instead of the no-fire value (which it still
        gives while it has none). It makes the system stateful (:attr:`FIS.is_stateful`). Default False.
    """

    name: str
    range: tuple[float, float]
    mfs: tuple[MembershipFunction, ...] = ()
    defuzz: str | None = None
    samples: int | None = None
    lock_previous: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.name, str):
            raise TypeError(f"name must be a string, got {self.name!r}")
        try:
            lo, hi = self.range
        except (TypeError, ValueError):
            raise ValueError(f"range of '{self.name}' must be a pair (lo, hi), got {self.range!r}") from None
        lo, hi = _number(f"range[0] of '{self.name}'", lo), _number(f"range[1] of '{self.name}'", hi)
        if not lo <= hi:
            raise ValueError(f"range of '{self.name}' must be increasing, got [{lo}, {hi}]")
        object.__setattr__(self, "range", (lo, hi))
        mfs = tuple(self.mfs)
        for mf in mfs:
            if not isinstance(mf, MembershipFunction):
                raise TypeError(f"mfs of '{self.name}' must be MembershipFunction objects, got {mf!r}")
        object.__setattr__(self, "mfs", mfs)
        if self.defuzz is not None:
            _choice(f"defuzz of '{self.name}'", self.defuzz, DEFUZZ_METHODS)
        if self.samples is not None:
            if isinstance(self.samples, bool) or not isinstance(self.samples, (int, np.integer)):
                raise TypeError(f"samples of '{self.name}' must be an integer or None, got {self.samples!r}")
            if self.samples < 2:
                raise ValueError(f"samples of '{self.name}' must be >= 2, got {self.samples}")
            _limits.check("output_samples", int(self.samples), f"samples of '{self.name}' (its sample points)")
            object.__setattr__(self, "samples", int(self.samples))
        if not isinstance(self.lock_previous, (bool, np.bool_)):
            raise TypeError(f"lock_previous of '{self.name}' must be True or False, got {self.lock_previous!r}")
        object.__setattr__(self, "lock_previous", bool(self.lock_previous))

    @property
    def mf_names(self) -> tuple[str, ...]:
        return tuple(mf.name for mf in self.mfs)

    def _to_core(self) -> _core.Variable:
        return _core.Variable(self.name, self.range[0], self.range[1], [mf._to_core() for mf in self.mfs])


#: The most nodes and the deepest nesting of one antecedent expression (the core's kMaxAntecedentNodes and
#: kMaxAntecedentDepth, spec.hpp).
MAX_EXPRESSION_NODES = 4096
MAX_EXPRESSION_DEPTH = 64


@dataclass(frozen=True)
class Proposition:
    """``variable is [hedges] term`` in a rule's antecedent expression (:attr:`Rule.expression`).

    Parameters
    ----------
    variable : int
        0-based index of an input, or of an output when ``output`` is true.
    term : int
        1-based index of the variable's membership function.
    hedges : sequence of str, optional
        fuzzylite's hedge words as the rule text writes them before the term, e.g. ``("not", "very")``
        (``DEGREE_HEDGES``: very, somewhat, extremely, seldom, any, not); they apply right to left, so
        ``not very`` is 1 - mu^2.
    output : bool, optional
        The proposition reads an output (fuzzylite's chained rules): its degree is the activation degree of the
        term in that output as the rules *before* this one concluded it, the system's ``agg_method`` over the
        heights (after their ``consequent_hedges``) of the earlier rules that fired with that term there; 0 when
        none did. Rule order therefore matters.
    """

    variable: int
    term: int
    hedges: tuple[str, ...] = ()
    output: bool = False

    def __post_init__(self) -> None:
        for name in ("variable", "term"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
                raise TypeError(f"{name} must be an int, got {v!r}")
            object.__setattr__(self, name, int(v))
        if self.variable < 0:
            raise ValueError(f"variable must be >= 0 (a 0-based index), got {self.variable}")
        if self.term < 1:
            raise ValueError(f"term must be >= 1 (a 1-based index), got {self.term}")
        if isinstance(self.hedges, str):
            raise TypeError(f"hedges must be a sequence of hedge words, got {self.hedges!r}")
        hedges = tuple(self.hedges)
        for word in hedges:
            if word not in DEGREE_HEDGES:
                raise ValueError(f"hedges: {word!r} is not one of fuzzylite's hedges ({', '.join(DEGREE_HEDGES)})")
        if len(hedges) > _MAX_DEGREE_HEDGES:
            raise ValueError(f"hedges has {len(hedges)} words, more than {_MAX_DEGREE_HEDGES}")
        object.__setattr__(self, "hedges", hedges)
        object.__setattr__(self, "output", bool(self.output))


@dataclass(frozen=True)
class Operator:
    """``left and right`` or ``left or right`` in a rule's antecedent expression: the system's ``and_method``
    (T-norm) or ``or_method`` (S-norm) of the two degrees.

    Parameters
    ----------
    name : {"and", "or"}
    left, right : Proposition, Operator or Negation
    """

    name: str
    left: Expression
    right: Expression

    def __post_init__(self) -> None:
        _choice("name", self.name, CONNECTIVES)
        for side in ("left", "right"):
            if not isinstance(getattr(self, side), (Proposition, Operator, Negation)):
                raise TypeError(f"{side} must be a Proposition, Operator or Negation, got {getattr(self, side)!r}")


@dataclass(frozen=True)
class Negation:
    """``not (operand)`` in a rule's antecedent expression (jFuzzyLogic's NOT before a condition): 1 - its
    degree. fuzzylite has no such node (its ``not`` is a hedge on one proposition).

    Parameters
    ----------
    operand : Proposition, Operator or Negation
    """

    operand: Expression

    def __post_init__(self) -> None:
        if not isinstance(self.operand, (Proposition, Operator, Negation)):
            raise TypeError(f"operand must be a Proposition, Operator or Negation, got {self.operand!r}")


Expression = Proposition | Operator | Negation


def _postfix(e: Expression) -> list[Expression]:
    """The nodes of ``e`` in postfix order, without recursion (a deep expression is refused by its caller)."""
    out: list[Expression] = []
    stack: list[tuple[Expression, bool]] = [(e, False)]
    while stack:
        node, expanded = stack.pop()
        if isinstance(node, Proposition) or expanded:
            out.append(node)
        elif isinstance(node, Operator):
            stack += [(node, True), (node.right, False), (node.left, False)]
        else:
            stack += [(node, True), (node.operand, False)]
    return out


def expression_depth(e: Expression) -> int:
    """The nesting depth of ``e`` (a proposition: 1), without recursion."""
    deepest, stack = 0, [(e, 1)]
    while stack:
        node, d = stack.pop()
        deepest = max(deepest, d)
        if isinstance(node, Operator):
            stack += [(node.left, d + 1), (node.right, d + 1)]
        elif isinstance(node, Negation):
            stack.append((node.operand, d + 1))
    return deepest


def propositions(e: Expression) -> list[Proposition]:
    """The propositions of ``e``, left to right."""
    return [n for n in _postfix(e) if isinstance(n, Proposition)]


@dataclass(frozen=True)
class Rule:
    """One rule: 1-based MF index per input and per output, 0 = not used, negative = NOT.

    Parameters
    ----------
    antecedent : sequence of int or float
        One index per input. A float code carries a hedge in its first two decimals, as MATLAB-compatible
        ``.fis`` files write it: ``2.2`` very (mu^2), ``2.05`` somewhat (mu^0.5), ``2.3`` extremely (mu^3),
        ``2.4`` very very (mu^4), any other ``.xy`` the power xy/10 (GNU Octave's fuzzy-logic-toolkit); the
        hedge applies before NOT: ``-2.2`` is 1 - mu^2.
    consequent : sequence of int or float
        One index per output, hedged the same way. On a Mamdani output the set is hedged (and negated); on a
        Sugeno output the rule's height w becomes w^(1/p), and NOT makes it 1 - w^(1/p) (the toolkit's
        definitions).
    weight : float, optional
        In ``[0, 1]``; multiplies the firing strength.
    connective : {"and", "or"}, optional
    hedges : sequence of str, optional
        Empty, or one entry per input: ``""`` (the code's own hedge, if any) or one of fuzzylite's hedges that
        are not powers, ``"fl_extremely"``, ``"fl_seldom"``, ``"fl_any"`` (``FUZZYLITE_HEDGES``), on an entry
        whose code is a plain index; NOT (a negative index) applies after it. A ``.fis`` file cannot hold
        them (no rule code means them); FLL and FCL write them as ``extremely``, ``seldom``, ``any``.
    consequent_hedges : sequence of str, optional
        Empty, or one entry per output: ``""`` or fuzzylite's hedge words as its rule text writes them before
        the term, e.g. ``"very very"`` or ``"not extremely"`` (``DEGREE_HEDGES``: very, somewhat, extremely,
        seldom, any, not), on an entry whose code is a plain positive index. As in fuzzylite they apply right
        to left to the rule's activation degree w (after the weight), not to the output set: ``"very very"``
        makes the rule's height on that output w^4 (Mamdani: the level its set is implied at; Sugeno: its
        term's weight). A rule that does not fire (w = 0) concludes nothing whatever its hedges. ``.fis``
        files, the C export and type-2 systems cannot hold them; FLL and FCL can.
    expression : Proposition, Operator or Negation, optional
        The antecedent as an expression rather than one index per input: ``and`` / ``or`` mixed (the system's
        T-norm and S-norm), nested, ``not`` of a sub-expression, hedges per proposition, an input named more
        than once, propositions on outputs (fuzzylite's chained rules, :class:`Proposition`). With it,
        ``antecedent`` is all zeros (one per input), ``connective`` is ``"and"`` and ``hedges`` is empty. At most
        ``MAX_EXPRESSION_NODES`` nodes, nested at most ``MAX_EXPRESSION_DEPTH`` deep. ``.fis`` files, the C
        export and type-2 systems cannot hold it; FLL and FCL can (FLL no :class:`Negation`).
    """

    antecedent: tuple[int | float, ...]
    consequent: tuple[int | float, ...]
    weight: float = 1.0
    connective: str = "and"
    hedges: tuple[str, ...] = ()
    consequent_hedges: tuple[str, ...] = ()
    expression: Expression | None = None

    def __post_init__(self) -> None:
        for name in ("antecedent", "consequent"):
            seq = tuple(getattr(self, name))
            object.__setattr__(self, name, tuple(rule_code(f"{name}[{k}]", v) for k, v in enumerate(seq)))
        w = _number("weight", self.weight)
        if not 0.0 <= w <= 1.0:
            raise ValueError(f"weight must be in [0, 1], got {w}")
        object.__setattr__(self, "weight", w)
        _choice("connective", self.connective, CONNECTIVES)
        if isinstance(self.hedges, str):
            raise TypeError(f"hedges must be a sequence of hedge names, one per input, got {self.hedges!r}")
        hedges = tuple(self.hedges)
        if hedges and len(hedges) != len(self.antecedent):
            raise ValueError(f"hedges has {len(hedges)} entries, expected one per input ({len(self.antecedent)})")
        for k, (h, code) in enumerate(zip(hedges, self.antecedent)):
            _choice(f"hedges[{k}]", h, ("",) + tuple(FUZZYLITE_HEDGES))
            if h and (not isinstance(code, int) or code == 0):
                raise ValueError(f"hedges[{k}] = {h!r} needs a plain membership-function index at antecedent[{k}] "
                                 f"(not 0, no hedge code), got {code!r}")
        object.__setattr__(self, "hedges", hedges if any(hedges) else ())
        if isinstance(self.consequent_hedges, str):
            raise TypeError("consequent_hedges must be a sequence of hedge words, one entry per output, got "
                            f"{self.consequent_hedges!r}")
        chains = tuple(self.consequent_hedges)
        if chains and len(chains) != len(self.consequent):
            raise ValueError(f"consequent_hedges has {len(chains)} entries, expected one per output "
                             f"({len(self.consequent)})")
        for k, (words, code) in enumerate(zip(chains, self.consequent)):
            if not isinstance(words, str):
                raise TypeError(f"consequent_hedges[{k}] must be a string of hedge words, got {words!r}")
            split = words.split()
            for word in split:
                if word not in DEGREE_HEDGES:
                    raise ValueError(f"consequent_hedges[{k}] = {words!r}: {word!r} is not one of fuzzylite's hedges "
                                     f"({', '.join(DEGREE_HEDGES)})")
            if len(split) > _MAX_DEGREE_HEDGES:
                raise ValueError(f"consequent_hedges[{k}] = {words!r} has {len(split)} hedges, more than "
                                 f"{_MAX_DEGREE_HEDGES}")
            if split and (not isinstance(code, int) or code <= 0):
                raise ValueError(f"consequent_hedges[{k}] = {words!r} needs a plain membership-function index at "
                                 f"consequent[{k}] (not 0, not negated, no hedge code), got {code!r}")
        chains = tuple(" ".join(w.split()) for w in chains)
        object.__setattr__(self, "consequent_hedges", chains if any(chains) else ())
        if self.expression is not None:
            e = self.expression
            if not isinstance(e, (Proposition, Operator, Negation)):
                raise TypeError(f"expression must be a Proposition, Operator or Negation, got {e!r}")
            if any(self.antecedent) or self.hedges or self.connective != "and":
                raise ValueError("a rule with an expression has an antecedent of zeros, connective 'and' and no "
                                 f"hedges; got antecedent {self.antecedent!r}, connective {self.connective!r}, "
                                 f"hedges {self.hedges!r}")
            if (depth := expression_depth(e)) > MAX_EXPRESSION_DEPTH:
                raise ValueError(f"expression nests {depth} deep, more than {MAX_EXPRESSION_DEPTH}")
            if (n := len(_postfix(e))) > MAX_EXPRESSION_NODES:
                raise ValueError(f"expression has {n} nodes, more than {MAX_EXPRESSION_NODES}")

    @property
    def hedged(self) -> bool:
        """True if some entry carries a hedge."""
        return (bool(self.hedges) or bool(self.consequent_hedges)
                or any(isinstance(c, float) for c in self.antecedent + self.consequent)
                or (self.expression is not None and any(p.hedges for p in propositions(self.expression))))

    @property
    def chained(self) -> bool:
        """True if the antecedent reads an output (fuzzylite's chained rules)."""
        return self.expression is not None and any(p.output for p in propositions(self.expression))

    def _to_core(self) -> _core.Rule:
        ant = [split_code(c) for c in self.antecedent]
        for k, h in enumerate(self.hedges):
            if h:
                ant[k] = (ant[k][0], FUZZYLITE_HEDGES[h])
        cons = [split_code(c) for c in self.consequent]
        hedged = self.hedged
        return _core.Rule(
            [i for i, _ in ant],
            [i for i, _ in cons],
            self.weight,
            self.connective,
            [p for _, p in ant] if hedged and self.expression is None else [],
            [p for _, p in cons] if hedged else [],
            # Applied right to left, as fuzzylite reads the words: the core applies its list first to last.
            [[DEGREE_HEDGES[w] for w in reversed(c.split())] for c in self.consequent_hedges],
            [] if self.expression is None else [_node_to_core(n) for n in _postfix(self.expression)],
        )

    @classmethod
    def _from_core(cls, r: _core.Rule) -> Rule:
        def codes(index: list[int], hedge: list[float]) -> tuple[int | float, ...]:
            return tuple(index) if not hedge else tuple(i if p < 0 else encode(i, p) for i, p in zip(index, hedge))

        hedges = tuple(_HEDGE_NAMES.get(p, "") for p in r.antecedent_hedge)
        chains = tuple(" ".join(_DEGREE_WORDS[c] for c in reversed(list(codes_))) for codes_ in r.degree_hedge)
        stack: list[Expression] = []
        for n in r.expression:
            if n.kind == "is":
                words = tuple(_DEGREE_WORDS[c] for c in reversed(list(n.hedges)))
                stack.append(Proposition(n.variable, n.term, words, n.output))
            elif n.kind == "not":
                stack.append(Negation(stack.pop()))
            else:
                right = stack.pop()
                stack.append(Operator(n.kind, stack.pop(), right))
        return cls(codes(r.antecedent, r.antecedent_hedge), codes(r.consequent, r.consequent_hedge), r.weight,
                   r.connective, hedges, chains, stack[0] if stack else None)


def _node_to_core(n: Expression) -> _core.AntecedentNode:
    if isinstance(n, Proposition):
        # Applied right to left, as fuzzylite reads the words: the core applies its list first to last.
        return _core.AntecedentNode("is", n.output, n.variable, n.term, [DEGREE_HEDGES[w] for w in reversed(n.hedges)])
    return _core.AntecedentNode("not" if isinstance(n, Negation) else n.name)


@dataclass(frozen=True)
class Trace:
    """What happened inside one inference (see :meth:`FIS.trace`).

    Attributes
    ----------
    input_memberships : list of ndarray
        Membership of the input in each set, one array per input.
    firing_strengths : ndarray
        Firing strength of each rule, after its weight.
    aggregated : list of ndarray
        Mamdani only: the aggregated output fuzzy set sampled at ``sample_points``, one per output.
    sample_points : list of ndarray
        Mamdani only: where each output was sampled.
    outputs : ndarray
        The crisp outputs.
    """

    input_memberships: list[np.ndarray]
    firing_strengths: np.ndarray
    aggregated: list[np.ndarray] = field(default_factory=list)
    sample_points: list[np.ndarray] = field(default_factory=list)
    outputs: np.ndarray = field(default_factory=lambda: np.zeros(0))


def own_output_settings(fis: FIS) -> list[str]:
    """The outputs of ``fis`` with their own defuzzification method or sample count, each in words."""
    return [f"'{v.name}' {m}" + (f" at {v.samples} samples" if v.samples else "")
            for v, m in zip(fis.outputs, fis.output_defuzz) if v.defuzz is not None or v.samples is not None]


def outputs_read(fis: FIS) -> list[tuple[str, str, tuple[str, ...]]]:
    """``(output, term, outputs)`` for each Function term of an output of ``fis`` that names outputs (the
    operands of its formula: what lies between operators, parentheses, commas and spaces)."""
    names = [v.name for v in fis.outputs]
    out = []
    for v in fis.outputs:
        for mf in v.mfs:
            if mf.type == "functionmf":
                words = set(re.split(r"[\s()+\-*/%^,!~]+", mf.expression))
                if read := tuple(n for n in names if n in words):
                    out.append((v.name, mf.name, read))
    return out


def sampling_key(samples: Any, sampling: Any) -> tuple[int, str]:
    """``(samples, sampling)`` checked: an engine cache key (shared with :class:`~fpid_core.fuzzy.Type2FIS`)."""
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)):
        raise TypeError(f"samples must be an integer, got {samples!r}")
    if samples < 2:
        raise ValueError(f"samples must be >= 2, got {samples}")
    _limits.check("output_samples", int(samples), "samples (the output's sample points)")
    _choice("sampling", sampling, SAMPLINGS)
    return int(samples), sampling


def evaluate_rows(eng: Any, X: Any, threads: int | None) -> Any:
    """One row (a float, or one value per output) or a batch of rows through a compiled engine."""
    x = _float_array("X", X)
    if x.ndim == 1:
        y = eng.evaluate(x)
        return float(y[0]) if y.shape[0] == 1 else y
    if x.ndim == 2:
        y = eng.evaluate_batch(x, _threads(threads))
        return y[:, 0] if y.shape[1] == 1 else y
    raise ValueError(f"X must have shape (n_inputs,) or (n, n_inputs); got shape {x.shape}")


def sequence_state(state: Any, n_out: int) -> np.ndarray:
    """A stateful system's state before its first row, checked: ``state`` of shape (2, n_out), or None (NaN)."""
    if state is None:
        return np.full((2, n_out), np.nan)
    s = np.asarray(state, dtype=float)
    if s.shape != (2, n_out):
        raise ValueError(f"state must have shape (2, {n_out}), got shape {s.shape}")
    if np.isinf(s[1]).any():
        raise ValueError(f"state[1] holds each output's last finite value (or NaN), got {s[1].tolist()}")
    return s


def evaluate_sequence(eng: Any, X: Any, state: np.ndarray, return_state: bool) -> Any:
    """Rows in order through a stateful engine from ``state`` (sequence_state's); the shapes of evaluate_rows."""
    x = _float_array("X", X)
    if x.ndim not in (1, 2):
        raise ValueError(f"X must have shape (n_inputs,) or (n, n_inputs); got shape {x.shape}")
    n_out = eng.n_outputs
    y, s = eng.evaluate_sequence(np.atleast_2d(x), state)
    if x.ndim == 1:
        y = float(y[0, 0]) if n_out == 1 else y[0]
    elif n_out == 1:
        y = y[:, 0]
    return (y, s) if return_state else y


def _deprecated(what: str) -> None:
    deprecated(f"{what} exposes the compiled core and will be removed in fpid {{removed_in}}; FIS.evaluate, FIS.trace "
               "and read_fis/write_fis cover what it was used for", "0.3", stacklevel=3)


class FIS:
    """A fuzzy inference system with MATLAB Fuzzy Logic Toolbox semantics.

    Parameters
    ----------
    name : str, optional
    type : {"mamdani", "sugeno"}, optional
    and_method : str, optional
        A T-norm: min (default), prod, bounded_difference, drastic_product, einstein_product,
        hamacher_product, nilpotent_minimum (formulas in docs/fuzzy.md). Other writers' names are accepted
        and normalised: algebraic_product -> prod, minimum -> min, fuzzylite's class names (EinsteinProduct).
    or_method : str, optional
        An S-norm: max (default), probor, sum, bounded_sum, drastic_sum, einstein_sum, hamacher_sum,
        nilpotent_maximum, normalized_sum, unbounded_sum (algebraic_sum -> probor, maximum -> max). The
        unbounded sum and unbounded_sum can fire a rule above 1; a Mamdani system then needs imp_method min.
    imp_method : str, optional
        Implication (Mamdani only): a T-norm, as ``and_method``.
    agg_method : str, optional
        Aggregation (Mamdani only): an S-norm, as ``or_method``.
    defuzz : str, optional
        centroid, bisector, mom, som, lom (MATLAB's), fl_bisector, fl_mom, fl_som, fl_lom (fuzzylite 6's, as a
        system read from FLL or FCL has them; docs/fuzzy.md) for Mamdani, or wtaver, wtsum (Sugeno). Default:
        centroid for Mamdani, wtaver for Sugeno. The method of every output that does not name its own
        (:class:`Variable` ``defuzz``; ``output_defuzz`` lists each output's).
    inputs, outputs : sequence of Variable, optional
    rules : sequence of Rule, optional
    clamp_inputs : bool, optional
        Clip each input to its range before fuzzification. Default False (MATLAB evaluates the sets at the
        raw value).
    no_fire_value : float or None, optional
        Output when no rule fires; None (default) gives the middle of the output range, as MATLAB.

    Notes
    -----
    A FIS changes only through its ``add_*`` methods, so the compiled engines it caches stay valid.
    Evaluation is thread-safe.
    """

    def __init__(
        self,
        name: str = "fis",
        type: str = "mamdani",
        *,
        and_method: str = "min",
        or_method: str = "max",
        imp_method: str = "min",
        agg_method: str = "max",
        defuzz: str | None = None,
        inputs: Iterable[Variable] = (),
        outputs: Iterable[Variable] = (),
        rules: Iterable[Rule] = (),
        clamp_inputs: bool = False,
        no_fire_value: float | None = None,
    ) -> None:
        if not isinstance(name, str):
            raise TypeError(f"name must be a string, got {name!r}")
        self._name = name
        self._type = _choice("type", type, FIS_TYPES)
        self._and = norm_name("and_method", and_method, T_NORMS)
        self._or = norm_name("or_method", or_method, S_NORMS)
        self._imp = norm_name("imp_method", imp_method, T_NORMS)
        self._agg = norm_name("agg_method", agg_method, S_NORMS)
        if defuzz is None:
            defuzz = "centroid" if self._type == "mamdani" else "wtaver"
        self._defuzz = _choice("defuzz", defuzz, DEFUZZ_METHODS)
        self._inputs: tuple[Variable, ...] = ()
        self._outputs: tuple[Variable, ...] = ()
        # A list, and the tuple `rules` shows built once per change: appending to a tuple copies it, which
        # made building a system rule by rule quadratic.
        self._rule_list: list[Rule] = []
        self._rule_tuple: tuple[Rule, ...] | None = ()
        self._n_mfs = 0
        self._clamp = bool(clamp_inputs)
        self._no_fire = None if no_fire_value is None else _number("no_fire_value", no_fire_value)
        self._engines: dict[tuple[int, str], _core.FuzzyEngine] = {}
        for v in inputs:
            self.add_input(v)
        for v in outputs:
            self.add_output(v)
        for r in rules:
            self.add_rule(r)

    # -- structure -------------------------------------------------------------------------------------
    name = property(lambda self: self._name)
    type = property(lambda self: self._type)
    and_method = property(lambda self: self._and)
    or_method = property(lambda self: self._or)
    imp_method = property(lambda self: self._imp)
    agg_method = property(lambda self: self._agg)

    @property
    def defuzz(self) -> str:
        """The defuzzification method of every output.

        Raises
        ------
        ValueError
            If the outputs have different methods (``output_defuzz`` lists them).
        """
        methods = self.output_defuzz
        if len(set(methods)) > 1:
            raise ValueError(f"FIS '{self._name}' has no one defuzz: its outputs differ ("
                             + ", ".join(f"'{v.name}' {m}" for v, m in zip(self._outputs, methods))
                             + "); read output_defuzz")
        return methods[0] if methods else self._defuzz

    @property
    def output_defuzz(self) -> tuple[str, ...]:
        """Each output's defuzzification method: its own, else the system's."""
        return tuple(v.defuzz or self._defuzz for v in self._outputs)

    @property
    def output_samples(self) -> tuple[int | None, ...]:
        """Each output's own sample count, None where it takes the evaluation's ``samples``."""
        return tuple(v.samples for v in self._outputs)

    @property
    def mixed(self) -> bool:
        """True if some output has its own defuzzification method or sample count (a file format with one method
        and one resolution per system cannot hold it)."""
        return any(v.defuzz is not None or v.samples is not None for v in self._outputs)

    inputs = property(lambda self: self._inputs, doc="Input variables (a tuple; use add_input to extend).")
    outputs = property(lambda self: self._outputs, doc="Output variables (a tuple; use add_output to extend).")
    clamp_inputs = property(lambda self: self._clamp)
    no_fire_value = property(lambda self: self._no_fire)

    @property
    def n_inputs(self) -> int:
        return len(self._inputs)

    @property
    def n_outputs(self) -> int:
        return len(self._outputs)

    @property
    def rules(self) -> tuple[Rule, ...]:
        """Rules (a tuple; use add_rule to extend)."""
        if self._rule_tuple is None:
            self._rule_tuple = tuple(self._rule_list)
        return self._rule_tuple

    def _changed(self) -> None:
        self._engines.clear()

    def _count_mfs(self, added: int) -> None:
        _limits.check("mfs", self._n_mfs + added, f"FIS '{self._name}': the number of membership functions")
        self._n_mfs += added

    @staticmethod
    def _variable(var: Variable | str, range: tuple[float, float] | None, mfs: Iterable[MembershipFunction]) -> Variable:
        if isinstance(var, Variable):
            return var
        if range is None:
            raise ValueError(f"range is required for variable '{var}'")
        return Variable(var, range, tuple(mfs))

    def add_input(
        self, var: Variable | str, range: tuple[float, float] | None = None, mfs: Iterable[MembershipFunction] = ()
    ) -> FIS:
        """Append an input, given as a :class:`Variable` or as ``name, range, mfs``. Returns self."""
        v = self._variable(var, range, mfs)
        if v.defuzz is not None or v.samples is not None or v.lock_previous:
            raise ValueError(f"input '{v.name}': defuzz, samples and lock_previous are an output's (got "
                             f"defuzz={v.defuzz!r}, samples={v.samples!r}, lock_previous={v.lock_previous!r})")
        self._count_mfs(len(v.mfs))
        self._inputs += (v,)
        self._changed()
        return self

    def add_output(
        self, var: Variable | str, range: tuple[float, float] | None = None, mfs: Iterable[MembershipFunction] = ()
    ) -> FIS:
        """Append an output, given as a :class:`Variable` or as ``name, range, mfs``. Returns self."""
        v = self._variable(var, range, mfs)
        self._count_mfs(len(v.mfs))
        self._outputs += (v,)
        self._changed()
        return self

    def add_mf(self, kind: str, index: int, mf: MembershipFunction) -> FIS:
        """Append a membership function to input or output ``index`` (``kind`` is "input" or "output")."""
        _choice("kind", kind, ("input", "output"))
        if not isinstance(mf, MembershipFunction):
            raise TypeError(f"mf must be a MembershipFunction, got {mf!r}")
        vars_ = list(self._inputs if kind == "input" else self._outputs)
        if not isinstance(index, int) or not 0 <= index < len(vars_):
            raise ValueError(f"index must be in [0, {len(vars_)}) for an {kind}, got {index!r}")
        v = vars_[index]
        self._count_mfs(1)
        vars_[index] = Variable(v.name, v.range, v.mfs + (mf,), v.defuzz, v.samples)
        if kind == "input":
            self._inputs = tuple(vars_)
        else:
            self._outputs = tuple(vars_)
        self._changed()
        return self

    def add_rule(
        self,
        rule: Rule | Sequence[int],
        consequent: Sequence[int] | None = None,
        weight: float = 1.0,
        connective: str = "and",
    ) -> FIS:
        """Append a rule, given as a :class:`Rule` or as ``antecedent, consequent, weight, connective``."""
        if not isinstance(rule, Rule):
            if consequent is None:
                raise ValueError("consequent is required when the rule is given as an antecedent")
            rule = Rule(tuple(rule), tuple(consequent), weight, connective)
        _limits.check("rules", len(self._rule_list) + 1, f"FIS '{self._name}': the number of rules")
        self._rule_list.append(rule)
        self._rule_tuple = None
        self._changed()
        return self

    # -- conversion ------------------------------------------------------------------------------------
    def _to_spec(self) -> _core.FisSpec:
        """The plain C++ description of this system (validated on use)."""
        s = _core.FisSpec()
        s.name = self._name
        s.type = self._type
        s.and_method, s.or_method = self._and, self._or
        s.imp_method, s.agg_method = self._imp, self._agg
        s.defuzz = self._defuzz
        s.inputs = [v._to_core() for v in self._inputs]
        s.outputs = [v._to_core() for v in self._outputs]
        if any(v.defuzz is not None for v in self._outputs):
            s.output_defuzz = list(self.output_defuzz)
        if any(v.samples is not None for v in self._outputs):
            s.output_samples = [v.samples or 0 for v in self._outputs]
        if any(v.lock_previous for v in self._outputs):
            s.output_lock_previous = [v.lock_previous for v in self._outputs]
        s.rules = [r._to_core() for r in self._rule_list]
        return s

    @classmethod
    def _from_spec(cls, spec: _core.FisSpec, *, clamp_inputs: bool = False, no_fire_value: float | None = None) -> FIS:
        """Build a FIS from a :class:`fpid_core._core.FisSpec`."""

        def var(v: _core.Variable, defuzz: str | None = None, samples: int | None = None, lock: bool = False) -> Variable:
            mfs = tuple(MembershipFunction(f.name, f.type, tuple(f.params)) for f in v.mfs)
            return Variable(v.name, (v.lo, v.hi), mfs, defuzz, samples, lock)

        n_out = len(spec.outputs)
        own = [None if d == spec.defuzz else d for d in spec.output_defuzz] or [None] * n_out
        counts = [n or None for n in spec.output_samples] or [None] * n_out
        locks = list(spec.output_lock_previous) or [False] * n_out

        return cls(
            spec.name,
            spec.type,
            and_method=spec.and_method,
            or_method=spec.or_method,
            imp_method=spec.imp_method,
            agg_method=spec.agg_method,
            defuzz=spec.defuzz,
            inputs=[var(v) for v in spec.inputs],
            outputs=[var(v, d, n, k) for v, d, n, k in zip(spec.outputs, own, counts, locks)],
            rules=[Rule._from_core(r) for r in spec.rules],
            clamp_inputs=clamp_inputs,
            no_fire_value=no_fire_value,
        )

    def _engine(self, samples: int = 101, sampling: str = "linspace") -> _core.FuzzyEngine:
        """The compiled C++ engine for this system and output sampling (cached).

        Raises
        ------
        ValueError
            If the system is not valid (the message names the part at fault).
        """
        key = sampling_key(samples, sampling)
        eng = self._engines.get(key)
        if eng is None:
            eng = self._new_engine(int(samples), sampling)
            self._engines[key] = eng
        return eng

    def _new_engine(self, samples: int, sampling: str) -> _core.FuzzyEngine:
        """An engine of its own (not the cached one), for a caller that changes it in place."""
        samples, sampling = sampling_key(samples, sampling)  # such callers (a fit) pass theirs unchecked
        return _core.FuzzyEngine(self._to_spec(), samples, sampling, self._clamp, self._no_fire)

    # The core's types are not part of the public API; these names stay for one release.
    def to_spec(self) -> _core.FisSpec:
        """Deprecated: the core's description of this system (private from fpid 0.2)."""
        _deprecated("FIS.to_spec()")
        return self._to_spec()

    @classmethod
    def from_spec(cls, spec: _core.FisSpec, **kwargs: Any) -> FIS:
        """Deprecated: build a FIS from the core's description (private from fpid 0.2)."""
        _deprecated("FIS.from_spec()")
        return cls._from_spec(spec, **kwargs)

    def engine(self, samples: int = 101, sampling: str = "linspace") -> _core.FuzzyEngine:
        """Deprecated: the compiled engine (private from fpid 0.2); use :meth:`evaluate` or :meth:`trace`."""
        _deprecated("FIS.engine()")
        return self._engine(samples, sampling)

    def validate(self) -> None:
        """Raise ValueError if the system cannot be evaluated."""
        self._engine()

    # -- evaluation ------------------------------------------------------------------------------------
    @property
    def is_stateful(self) -> bool:
        """Whether a row's outputs depend on the rows before it: some output is ``lock_previous``, or some
        Function term of a Takagi-Sugeno output reads an output (fuzzylite's semantics, docs/fuzzy.md).
        :meth:`evaluate` then takes a batch's rows in order, as a sequence."""
        return bool(self._engine().stateful)

    def evaluate(self, X: Any, samples: int = 101, sampling: str = "linspace", threads: int | None = None,
                 *, state: Any = None, return_state: bool = False) -> Any:
        """Crisp outputs for one input vector or a batch of them.

        Parameters
        ----------
        X : array_like
            Shape ``(n_inputs,)`` for one evaluation or ``(n, n_inputs)`` for a batch.
        samples : int, optional
            Output sample count for Mamdani defuzzification (MATLAB's NumSamplePoints; default 101), of every
            output without its own (:class:`Variable` ``samples``).
        sampling : {"linspace", "midpoint", "stepped"}, optional
            ``linspace``: ``samples`` points from lo to hi, endpoints included (MATLAB). ``midpoint``:
            cell midpoints ``lo + (k + 1/2)(hi - lo)/samples`` (fuzzylite). ``stepped``: cell starts from lo,
            each the last plus the step ``(hi - lo)/samples`` (jFuzzyLogic's running sum).
        threads : int or None, optional
            Threads for a batch; None uses all cores. The result does not depend on it. A stateful system
            (:attr:`is_stateful`) evaluates its rows in order on one thread, as fuzzylite's ``Engine::process()``
            row after row: each row sees the outputs of the row before it.
        state : array_like or None, optional
            A stateful system's state before the first row, shape ``(2, n_outputs)``: row 0 each output's value
            of the last row (what a Function reading it sees before it is defuzzified; NaN: none), row 1 each
            output's last finite value (what a ``lock_previous`` output keeps; finite or NaN: none). None
            (default): all NaN, a new sequence. A state returned by an earlier call continues its sequence. A
            stateless system checks its shape and does not depend on it.
        return_state : bool, optional
            Also return the state after the last row (default False), to pass as ``state`` to the next call
            (all NaN for a stateless system).

        Returns
        -------
        float, or ndarray
            One row: a float (one output) or shape ``(n_outputs,)``. A batch: shape ``(n,)`` (one output)
            or ``(n, n_outputs)``.
        state : ndarray
            Shape ``(2, n_outputs)``, only with ``return_state``.

        Raises
        ------
        ValueError
            If ``state`` has another shape or holds an infinity in row 1.
        """
        eng = self._engine(samples, sampling)
        if not eng.stateful:
            if state is not None:
                sequence_state(state, self.n_outputs)  # checked, then unused: nothing carries over
            y = evaluate_rows(eng, X, threads)
            return (y, np.full((2, self.n_outputs), np.nan)) if return_state else y
        return evaluate_sequence(eng, X, sequence_state(state, self.n_outputs), return_state)

    __call__ = evaluate

    def trace(self, x: Any, samples: int = 101, sampling: str = "linspace") -> Trace:
        """Fuzzified inputs, rule firing strengths and aggregated output sets for one evaluation."""
        d = self._engine(samples, sampling).trace(_float_array("x", x))
        return Trace(
            input_memberships=[np.asarray(m) for m in d["input_memberships"]],
            firing_strengths=np.asarray(d["firing_strengths"]),
            aggregated=[np.asarray(a) for a in d["aggregated"]],
            sample_points=[np.asarray(p) for p in d["sample_points"]],
            outputs=np.asarray(d["outputs"]),
        )

    # -- display and comparison ------------------------------------------------------------------------
    def _key(self) -> tuple:
        return (
            self._name,
            self._type,
            self._and,
            self._or,
            self._imp,
            self._agg,
            self._defuzz,
            self._inputs,
            self._outputs,
            self.rules,
            self._clamp,
            self._no_fire,
        )

    def __eq__(self, other: object) -> bool:
        return isinstance(other, FIS) and self._key() == other._key()

    # Unhashable, as __eq__ compares values; typeshed declares object.__hash__ a method, so None is "wrong".
    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        def vars_(vs: tuple[Variable, ...]) -> str:
            return "\n".join(
                f"    {v.name} [{v.range[0]:g}, {v.range[1]:g}]: {len(v.mfs)} MFs ({', '.join(v.mf_names)})"
                + (f", defuzz={v.defuzz}" if v.defuzz else "") + (f", samples={v.samples}" if v.samples else "")
                + (", lock_previous" if v.lock_previous else "")
                for v in vs
            )

        methods = (
            f"and={self._and}, or={self._or}, defuzz={self._defuzz}"
            if self._type == "sugeno"
            else f"and={self._and}, or={self._or}, imp={self._imp}, agg={self._agg}, defuzz={self._defuzz}"
        )
        return (
            f"<FIS '{self._name}' {self._type}: {methods}\n"
            f"  inputs:\n{vars_(self._inputs)}\n  outputs:\n{vars_(self._outputs)}\n"
            f"  rules: {len(self._rule_list)}>"
        )
