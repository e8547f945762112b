"""fuzzylite's FLL (the fuzzylite language, as fuzzylite 6 writes and reads it): read and write.

An FLL file is ``key: value`` lines under ``Engine:``, ``InputVariable:``, ``OutputVariable:`` and
``RuleBlock:`` headers, ``#`` comments. The reader maps fuzzylite's terms, operators and defuzzifiers to
fpid's (tables below) and refuses, naming the line, what fpid cannot evaluate as fuzzylite does:

- terms with a height other than 1 (Concave, Cosine, Spike, Binary and Function read as fpid's concavemf,
  cosinemf, spikemf, binarymf, functionmf: the registry, fuzzy/membership.py); SShape, ZShape
  and PiShape with a zero-width edge (fuzzylite's step differs from MATLAB's there); a Ramp with start = end;
- ``enabled: false``, ``lock-range: true`` on a Sugeno output
  or with a default outside the range (fpid does not clip outputs; a Mamdani output's defuzzified value is
  inside its range anyway), inputs that disagree on ``lock-range`` (fpid clamps all inputs or none);
- activations other than General; several rule blocks with different operators; outputs with different
  aggregations; a rule reading an output without an aggregation (fuzzylite sums its degrees there);
- operators fpid's engine does not evaluate: the name maps to fpid's (table), and :class:`FIS` refuses it.

Rules: ``and`` binds before ``or`` (fuzzylite's precedence), each from the left. A rule that mixes them, names
a variable twice, reads an output (fuzzylite's chained rules) or hedges a proposition in a way no rule code
holds (``very not``) has an antecedent expression (:class:`Rule`); a chained proposition's degree is the
term's activation degree in that output from the rules before it, rule blocks in file order, so that rule
order counts as in fuzzylite. The writer writes such a rule with the parentheses that keep its tree, and
refuses a ``not (...)`` of several propositions (FCL's jFuzzyLogic dialect holds it).

``lock-previous: true`` reads as :class:`Variable` ``lock_previous``, and a Function term of a Takagi-Sugeno
output may name outputs (fuzzylite's current values: docs/fuzzy.md); either makes the system stateful, and
:meth:`FIS.evaluate` then takes a batch's rows in order, as fuzzylite's ``Engine::process()`` row after row.

What changes meaning, documented rather than refused:

- ``default: nan`` (fuzzylite's output when no rule fires) reads as fpid's default, the middle of the output
  range; any other default must be the same for all outputs and becomes ``no_fire_value``. The writer writes
  fpid's actual no-fire value, so fuzzylite then agrees with fpid;
- an integral defuzzifier's ``resolution`` R, when the outputs share it, is not part of an fpid system:
  fuzzylite's result is fpid's ``evaluate(X, samples=R, sampling="midpoint")``; outputs with different
  resolutions each keep theirs (:class:`Variable` ``samples``; one without a resolution, fuzzylite's 100), and
  ``evaluate(X, sampling="midpoint")`` is fuzzylite's. The writer writes each output's own ``samples``, else
  its ``samples`` argument (default 100, fuzzylite's);
- each output's defuzzifier is its own (:class:`Variable` ``defuzz`` where it differs from the system's): a
  file mixing integral and weighted defuzzifiers (fuzzylite's hybrid systems) reads as a Mamdani system whose
  weighted outputs are Takagi-Sugeno ones; a weighted output of monotonic sets (``Tsukamoto``, or
  ``Automatic`` with such a first term, as fuzzylite infers it) is a Tsukamoto one (docs/fuzzy.md), whose
  ramps the writer writes as ``Ramp``;
- fuzzylite compares with a tolerance (``fuzzylite::macheps``, 1e-6): within it of a set's breakpoint the
  two engines can differ by up to that tolerance over the set's slope width;
- ``Bisector``, ``MeanOfMaximum``, ``SmallestOfMaximum`` and ``LargestOfMaximum`` read as fpid's
  ``fl_bisector``, ``fl_mom``, ``fl_som``, ``fl_lom``: fuzzylite 6's definitions, which are not MATLAB's
  ``bisector``, ``mom``, ``som``, ``lom`` (docs/fuzzy.md, "Defuzzification"); the writer refuses the MATLAB
  ones, which FLL cannot say;
- a Sugeno system's implication and aggregation, which fuzzylite's weighted defuzzifiers ignore (as fpid's),
  are written and read so that a round trip keeps them;
- ``Discrete`` and ``Ramp`` read as fpid's ``pwlmf`` (a Discrete that is exactly a triangle or trapezoid as
  trimf / trapmf), ``Rectangle`` as a trapmf with vertical edges.
"""

from __future__ import annotations

import re

import math
import os
from dataclasses import dataclass, field, replace
from pathlib import Path

from .._io import atomic_write
from . import _exchange as ex
from .fis import FIS, WEIGHTED_DEFUZZ, MembershipFunction, Variable, outputs_read
from .fis_io import FisParseError
from .type2 import refuse_type2

__all__ = ["FllParseError", "dumps_fll", "loads_fll", "read_fll", "write_fll"]


class FllParseError(FisParseError):
    """A malformed or inexpressible FLL file; the message names the line (attributes as FisParseError)."""


# fuzzylite's class names <-> fpid's operator names: T-norms (conjunction, implication), S-norms (disjunction,
# aggregation). MATLAB's 'sum' aggregation is fuzzylite's UnboundedSum; 'unbounded_sum' writes the same class.
OPERATORS = {
    "Minimum": "min",
    "AlgebraicProduct": "prod",
    "BoundedDifference": "bounded_difference",
    "DrasticProduct": "drastic_product",
    "EinsteinProduct": "einstein_product",
    "HamacherProduct": "hamacher_product",
    "NilpotentMinimum": "nilpotent_minimum",
    "Maximum": "max",
    "AlgebraicSum": "probor",
    "BoundedSum": "bounded_sum",
    "DrasticSum": "drastic_sum",
    "EinsteinSum": "einstein_sum",
    "HamacherSum": "hamacher_sum",
    "NilpotentMaximum": "nilpotent_maximum",
    "NormalizedSum": "normalized_sum",
    "UnboundedSum": "sum",
}
_OPERATOR_CLASS = {v: k for k, v in OPERATORS.items()} | {"unbounded_sum": "UnboundedSum"}
_TNORMS = tuple(OPERATORS)[:7]
DEFUZZIFIERS = {
    "Centroid": "centroid",
    "Bisector": "fl_bisector",
    "MeanOfMaximum": "fl_mom",
    "SmallestOfMaximum": "fl_som",
    "LargestOfMaximum": "fl_lom",
    "WeightedAverage": "wtaver",
    "WeightedSum": "wtsum",
}
_DEFUZZIFIER_CLASS = {v: k for k, v in DEFUZZIFIERS.items()}
RESOLUTION = 100  # fuzzylite's IntegralDefuzzifier default resolution
_SECTIONS = ("Engine", "InputVariable", "OutputVariable", "RuleBlock")
_KEYS = {
    "Engine": ("description",),
    "InputVariable": ("description", "enabled", "range", "lock-range", "term"),
    "OutputVariable": ("description", "enabled", "range", "lock-range", "aggregation", "defuzzifier", "default",
                       "lock-previous", "term"),
    "RuleBlock": ("description", "enabled", "conjunction", "disjunction", "implication", "activation", "rule"),
}


@dataclass
class _Block:
    kind: str
    name: str
    line: int
    keys: dict[str, tuple[str, int]] = field(default_factory=dict)
    terms: list[tuple[str, int]] = field(default_factory=list)
    rules: list[tuple[str, int]] = field(default_factory=list)


def _lex(lines: list[str]) -> list[_Block]:
    blocks: list[_Block] = []
    for n, raw in enumerate(lines, start=1):
        text = raw.split("#", 1)[0].strip()
        if not text:
            continue
        key, colon, value = text.partition(":")
        key, value = key.strip(), value.strip()
        if not colon:
            raise FllParseError(f"expected 'key: value', got {text!r}", n)
        if key in _SECTIONS:
            blocks.append(_Block(key, value, n))
            continue
        if not blocks:
            raise FllParseError(f"{key!r} before any Engine:, InputVariable:, OutputVariable: or RuleBlock:", n)
        b = blocks[-1]
        if key not in _KEYS[b.kind]:
            raise FllParseError(f"unknown key {key!r} in {b.kind} '{b.name}'; it takes {', '.join(_KEYS[b.kind])}", n)
        if key == "term":
            b.terms.append((value, n))
        elif key == "rule":
            b.rules.append((value, n))
        elif key in b.keys:
            raise FllParseError(f"duplicate key {key!r} in {b.kind} '{b.name}' (first at line {b.keys[key][1]})", n)
        else:
            b.keys[key] = (value, n)
    return blocks


def _bool(b: _Block, key: str, default: bool) -> bool:
    if key not in b.keys:
        return default
    value, n = b.keys[key]
    if value not in ("true", "false"):
        raise FllParseError(f"{key} must be true or false, got {value!r}", n)
    return value == "true"


def _enabled(b: _Block) -> None:
    if not _bool(b, "enabled", True):
        raise FllParseError(f"{b.kind} '{b.name}' is disabled (enabled: false); fpid has no disabled parts",
                            b.keys["enabled"][1])


# The characters fuzzylite keeps in a name (its validName); fpid's FLL writer refuses the others, so the reader
# does too rather than read a file it could not write back.
_NAME_CHARS = re.compile(r"[A-Za-z0-9_.]+", re.ASCII)


def _valid_name(name: str, what: str, line: int) -> str:
    if not _NAME_CHARS.fullmatch(name):
        raise FllParseError(f"{what} {name!r} is not an FLL name: letters, digits, '_' and '.' only (ASCII)", line)
    return name


def _name(b: _Block) -> str:
    if not b.name:
        raise FllParseError(f"{b.kind} needs a name", b.line)
    return _valid_name(b.name, f"{b.kind} name", b.line)


def _variable(b: _Block, n_inputs: int) -> Variable:
    _enabled(b)
    name = _name(b)
    if "range" not in b.keys:
        raise FllParseError(f"{b.kind} '{name}' has no range", b.line)
    value, n = b.keys["range"]
    bounds = value.split()
    if len(bounds) != 2:
        raise FllParseError(f"range must be two numbers 'lo hi', got {value!r}", n)
    lo, hi = (ex.number(t, n, "range bound", FllParseError) for t in bounds)
    if not lo <= hi:  # lo = hi: a Sugeno output may have it (the core refuses it elsewhere, at this line)
        raise FllParseError(f"range must be increasing, got {value!r}", n)
    mfs = []
    for text, tn in b.terms:
        parts = text.split()
        if len(parts) < 2:
            raise FllParseError(f"expected 'term: name Class parameters', got {text!r}", tn)
        _valid_name(parts[0], "term name", tn)
        if parts[1] == "Function":  # a formula, spaces and all, checked against the inputs with the system
            formula = text.split(None, 2)[2] if len(parts) > 2 else ""
            try:
                mfs.append(MembershipFunction(parts[0], "functionmf", (), formula))
            except ValueError as e:
                raise FllParseError(f"term '{parts[0]}' (Function): {e}", tn) from None
            continue
        if parts[1] in ex.REFUSED:  # before its parameters, which need not be numbers (Function)
            ex.term(parts[0], parts[1], [], n_inputs, tn, FllParseError)
        params = [ex.number(t, tn, f"parameter of term '{parts[0]}'", FllParseError) for t in parts[2:]]
        mfs.append(ex.term(parts[0], parts[1], params, n_inputs, tn, FllParseError))
    if not mfs and b.kind == "OutputVariable":  # an input without terms feeds only Sugeno linear terms
        raise FllParseError(f"{b.kind} '{name}' has no terms", b.line)
    return Variable(name, (lo, hi), tuple(mfs))


def _operator(b: _Block, key: str, tnorm: bool) -> tuple[str | None, int]:
    if key not in b.keys:
        return None, b.line
    value, n = b.keys[key]
    if value == "none":
        return None, n
    if value not in OPERATORS or (value in _TNORMS) != tnorm:
        kind = "a T-norm" if tnorm else "an S-norm"
        options = [c for c in OPERATORS if (c in _TNORMS) == tnorm]
        raise FllParseError(f"{key} must be none or {kind}: {', '.join(options)}; got {value!r}", n)
    return OPERATORS[value], n


def _same(items: list[tuple[str | None, int]], what: str) -> tuple[str | None, int]:
    given = [(v, n) for v, n in items if v is not None]
    for v, n in given[1:]:
        if v != given[0][0]:
            raise FllParseError(f"{what} {v!r} differs from {given[0][0]!r} (line {given[0][1]}); fpid has one "
                                f"{what} for the whole system", n)
    return given[0] if given else (None, items[0][1] if items else 1)


def _reads_ahead(fis: FIS) -> tuple[int, int, str] | None:
    """The first (output, term, name) of a Function term naming its own output or a later one: fuzzylite's FLL
    importer evaluates a formula as it reads it (Function::load), when only the blocks before it exist."""
    position = {v.name: k for k, v in enumerate(fis.outputs)}
    for output, term, read in outputs_read(fis):
        k = position[output]
        if ahead := [n for n in read if position[n] >= k]:
            return k, fis.outputs[k].mf_names.index(term), ahead[0]
    return None


_AHEAD = ("fuzzylite's FLL importer evaluates a Function as it reads it, so it may read only the variables "
          "of the blocks before its own (fuzzylite's FCL, which declares every variable first, holds it)")


def _blocks(text: str) -> tuple[str, list[_Block], list[_Block], list[_Block], int]:
    """The engine's name, its input, output and rule blocks, and the file's last line; the counts checked."""
    lines = ex.lines_of(text, "FLL", FllParseError)
    blocks = _lex(lines)
    engines = [b for b in blocks if b.kind == "Engine"]
    if len(engines) > 1:
        raise FllParseError(f"a second Engine (the first at line {engines[0].line})", engines[1].line)
    name = engines[0].name if engines and engines[0].name else "fis"
    ins = [b for b in blocks if b.kind == "InputVariable"]
    outs = [b for b in blocks if b.kind == "OutputVariable"]
    rbs = [b for b in blocks if b.kind == "RuleBlock"]
    last = max(1, len(lines) - (lines[-1] == ""))
    n_terms = sum(len(b.terms) for b in ins + outs)
    ex.check_count("mfs", n_terms, (ins + outs)[0].line if ins + outs else last, "the number of terms", FllParseError)
    ex.check_count("rules", sum(len(b.rules) for b in rbs), rbs[0].line if rbs else last, "the number of rules",
                   FllParseError)
    seen: dict[str, int] = {}
    for b in ins + outs:
        if _name(b) in seen:
            raise FllParseError(f"variable '{b.name}' defined twice (first at line {seen[b.name]})", b.line)
        seen[b.name] = b.line
    return name, ins, outs, rbs, last


def _clamp(ins: list[_Block]) -> bool:
    """The inputs' lock-range, which fpid has once for all of them."""
    locks = [(_bool(b, "lock-range", False), b) for b in ins]
    if len({lk for lk, _ in locks}) > 1:
        b = next(b for lk, b in locks if lk != locks[0][0])
        raise FllParseError(f"lock-range of input '{b.name}' differs from input '{ins[0].name}'; fpid clamps all "
                            "inputs or none", b.keys.get("lock-range", ("", b.line))[1])
    return locks[0][0]


def _defuzzifier(b: _Block, v: Variable) -> tuple[str, int, int | None]:
    """An output's method, its line, and its resolution (None for a weighted method)."""
    if "defuzzifier" not in b.keys:
        raise FllParseError(f"output '{b.name}' has no defuzzifier", b.line)
    value, n = b.keys["defuzzifier"]
    parts = value.split()
    if not parts or parts[0] not in DEFUZZIFIERS:
        raise FllParseError(f"defuzzifier must be one of {', '.join(DEFUZZIFIERS)}; got {value!r}", n)
    method = DEFUZZIFIERS[parts[0]]
    if method in ("wtaver", "wtsum"):
        if parts[1:] not in ([], ["Automatic"], ["TakagiSugeno"], ["Tsukamoto"]):
            raise FllParseError(f"{parts[0]} of type {' '.join(parts[1:])!r}: fpid evaluates Automatic, "
                                "TakagiSugeno and Tsukamoto", n)
        # fuzzylite takes the type from the first term unless the file names it; the core checks the rest.
        terms_kind = ex.weighted_kind(v)
        if parts[1:] and parts[1] != "Automatic" and parts[1] != terms_kind:
            raise FllParseError(f"{parts[0]} {parts[1]}: output '{b.name}' has {terms_kind} terms (its first, "
                                f"'{v.mfs[0].name}')", n)
        return method, n, None
    if len(parts) > 2:
        raise FllParseError(f"expected '{parts[0]} resolution', got {value!r}", n)
    if len(parts) == 1:
        return method, n, RESOLUTION
    r = ex.number(parts[1], n, "resolution", FllParseError)
    if not (r.is_integer() and r >= 2):
        raise FllParseError(f"resolution must be an integer >= 2, got {parts[1]!r}", n)
    return method, n, int(r)


def _default(b: _Block, v: Variable, method: str) -> tuple[float, int]:
    """An output's default and its line, after the checks of its lock-range."""
    if method in ("wtaver", "wtsum") and _bool(b, "lock-range", False):
        raise FllParseError(f"output '{b.name}': lock-range: true clips a Sugeno output to its range; fpid does "
                            "not clip outputs", b.keys["lock-range"][1])
    d = b.keys.get("default", ("nan", b.line))
    fallback, (lo, hi) = ex.number(d[0], d[1], "default", FllParseError, nan=True), v.range
    if _bool(b, "lock-range", False) and not (math.isnan(fallback) or lo <= fallback <= hi):
        raise FllParseError(f"output '{b.name}': lock-range: true clips the default {d[0]} into "
                            f"[{ex.fmt(lo)}, {ex.fmt(hi)}]; fpid does not clip its no-fire value", d[1])
    return fallback, d[1]


def _outputs(outs: list[_Block], read: list[Variable]) -> tuple[str, str, int, list[Variable], tuple[str | None, int],
                                                                 list[tuple[float, int]]]:
    """The system's kind, method and the method's line, the outputs with their own settings, the aggregation
    and each output's default."""
    defuzz: list[tuple[str, int]] = []
    resolutions: list[int | None] = []  # per output: its resolution; None for a weighted one
    aggs: list[tuple[str | None, int]] = []
    default_values = []
    for b, v in zip(outs, read):
        method, n, resolution = _defuzzifier(b, v)
        defuzz.append((method, n))
        resolutions.append(resolution)
        agg = b.keys.get("aggregation")
        if agg is not None and agg[0] != "none":
            aggs.append(_operator(b, "aggregation", tnorm=False))
        default_values.append(_default(b, v, method))
    kind, defuzz_method, own = ex.output_methods([m for m, _ in defuzz])
    # One resolution (or none given): not part of the system, as before; several: each output's own.
    counts = [r for r in resolutions if r is not None]
    samples = resolutions if len(set(counts)) > 1 else [None] * len(read)
    outputs = [replace(v, defuzz=d, samples=r, lock_previous=_bool(b, "lock-previous", False))
               for v, d, r, b in zip(read, own, samples, outs)]
    return kind, defuzz_method, defuzz[0][1], outputs, _same(aggs, "aggregation"), default_values


def _rule_methods(rbs: list[_Block]) -> dict[str, tuple[str, int]]:
    """The rule blocks' operators (and their lines) as FIS arguments, each the same in every block."""
    ops: dict[str, list[tuple[str | None, int]]] = {"conjunction": [], "disjunction": [], "implication": []}
    for b in rbs:
        _enabled(b)
        act = b.keys.get("activation")
        if act is not None and act[0] not in ("none", "General"):
            raise FllParseError(f"activation {act[0]!r}: fpid fires every rule (fuzzylite's General)", act[1])
        for key in ops:
            ops[key].append(_operator(b, key, tnorm=key != "disjunction"))
    methods: dict[str, tuple[str, int]] = {}
    for key, arg in (("conjunction", "and_method"), ("disjunction", "or_method"), ("implication", "imp_method")):
        op, n_op = _same(ops[key], key)
        if op is not None:
            methods[arg] = (op, n_op)
    return methods


def _parse(text: str) -> FIS:
    name, ins, outs, rbs, last = _blocks(text)
    inputs = [_variable(b, len(ins)) for b in ins]
    outputs = [_variable(b, len(ins)) for b in outs]
    if not ins:
        raise FllParseError("the file has no InputVariable", last)
    if not outs:
        raise FllParseError("the file has no OutputVariable", last)
    clamp = _clamp(ins)
    kind, defuzz_method, n_method, outputs, (agg_method, n_agg), default_values = _outputs(outs, outputs)
    no_fire = ex.no_fire(default_values, outputs, FllParseError, "default")
    methods = _rule_methods(rbs)
    if agg_method is not None:
        methods["agg_method"] = (agg_method, n_agg)
    rules = [ex.parse_rule(t, n, inputs, outputs, FllParseError) for b in rbs for t, n in b.rules]
    _operators_in_use(rbs, rules)
    _chained_aggregations(rbs, rules, outs)
    try:
        fis = FIS(name, kind, inputs=inputs, outputs=outputs, rules=rules,
                  clamp_inputs=clamp, no_fire_value=no_fire, defuzz=defuzz_method, **{k: v for k, (v, _) in methods.items()})
    except ValueError as e:
        arg = str(e).split(" ", 1)[0]
        line = methods[arg][1] if arg in methods else n_method if arg == "defuzz" else 1
        raise FllParseError(str(e), line) from None
    lines_of = {"inputs": [(b.line, [n for _, n in b.terms]) for b in ins],
                "outputs": [(b.line, [n for _, n in b.terms]) for b in outs]}
    fis = ex.validated(fis, lines_of, [n for b in rbs for _, n in b.rules], FllParseError)
    if ahead := _reads_ahead(fis):
        k, m, read = ahead
        raise FllParseError(f"term '{fis.outputs[k].mfs[m].name}' (Function) of output '{fis.outputs[k].name}' "
                            f"reads output '{read}': {_AHEAD}", outs[k].terms[m][1])
    return fis


def _operators_in_use(rbs: list[_Block], rules: list) -> None:
    """Refuse a rule joining terms with "and" ("or") in a block whose conjunction (disjunction) is "none":
    fuzzylite cannot evaluate it, and reading it with fpid's default operator would be a silent guess."""
    it = iter(rules)
    for b in rbs:
        for (_, n), rule in zip(b.rules, it):
            for key, word in (("conjunction", "and"), ("disjunction", "or")):
                value, at = b.keys.get(key, ("", b.line))
                if value == "none" and ex.joins(rule, word):
                    raise FllParseError(f"the rule joins terms with '{word}' but its rule block's {key} is none "
                                        f"(line {at}): name a {key} to evaluate it", n)


def _chained_aggregations(rbs: list[_Block], rules: list, outs: list[_Block]) -> None:
    """Refuse a rule reading an output without an aggregation: fuzzylite then adds its activated degrees up,
    fpid takes the system's agg_method."""
    lines = [n for b in rbs for _, n in b.rules]
    for rule, n in zip(rules, lines):
        if rule.expression is None:
            continue
        for p in ex.propositions(rule.expression):
            b = outs[p.variable] if p.output else None
            if b is not None and b.keys.get("aggregation", ("none", b.line))[0] == "none":
                raise FllParseError(f"the rule reads output '{b.name}', which has no aggregation (fuzzylite then "
                                    "sums its activated degrees): name one", n)


def loads_fll(text: str) -> FIS:
    """Parse the text of an FLL file (see the module notes for what is mapped and what refused).

    Returns
    -------
    FIS

    Raises
    ------
    FllParseError
        If the text is not valid FLL or fpid cannot evaluate it as fuzzylite does; ``line`` is 1-based.
    """
    if not isinstance(text, str):
        raise TypeError(f"text must be a str, got {type(text).__name__}")
    return _parse(text)


def read_fll(path: str | os.PathLike) -> FIS:
    """Read an FLL file (a regular file, at most the ``fis_bytes`` limit); errors name the file and line."""
    return ex.read_file(path, "FLL file", _parse, FllParseError)


def dumps_fll(fis: FIS, samples: int = 100) -> str:
    """The FLL text of ``fis``, as fuzzylite 6 writes it.

    Parameters
    ----------
    fis : FIS
    samples : int, optional
        The integral defuzzifiers' resolution of every output without its own ``samples``: fuzzylite then
        computes what ``fis.evaluate(X, samples=samples, sampling="midpoint")`` does. Default 100, fuzzylite's.

    Raises
    ------
    ValueError
        If the system is invalid or FLL cannot express it (a name that is not an identifier, a negated
        consequent, a zero-width smf / zmf / pimf edge, an operator fuzzylite lacks).
    """
    refuse_type2(fis, "FLL (fuzzylite)")
    if not isinstance(fis, FIS):
        raise TypeError(f"fis must be a FIS, got {type(fis).__name__}")
    if isinstance(samples, bool) or not isinstance(samples, int) or samples < 2:
        raise ValueError(f"samples must be an integer >= 2, got {samples!r}")
    fis.validate()
    if "\n" in fis.name or "#" in fis.name:
        raise ValueError(f"FIS name {fis.name!r} cannot be written to FLL: it holds a line break or '#'")
    classes = [ex.defuzz_keyword(d, _DEFUZZIFIER_CLASS, "FLL") for d in fis.output_defuzz]  # before any output
    if ahead := _reads_ahead(fis):
        k, m, read = ahead
        raise ValueError(f"term '{fis.outputs[k].mfs[m].name}' (Function) of output '{fis.outputs[k].name}' reads "
                         f"output '{read}', which FLL cannot say: {_AHEAD}")
    out = [f"Engine: {fis.name}".rstrip()]

    def variable(kind: str, v: Variable) -> None:
        out.append(f"{kind}: {ex.writable_name(v.name, f'{kind} name', 'FLL')}")
        out.extend(["  enabled: true", f"  range: {ex.fmt(v.range[0])} {ex.fmt(v.range[1])}"])
        out.append(f"  lock-range: {'true' if kind == 'InputVariable' and fis.clamp_inputs else 'false'}")

    def terms(v: Variable) -> None:
        for mf in v.mfs:
            if mf.type == "functionmf":
                out.append(f"  term: {ex.writable_name(mf.name, 'term name', 'FLL')} Function {mf.expression}")
                continue
            cls, params = ex.term_text(mf, ramp=v in tsukamoto)
            out.append(f"  term: {ex.writable_name(mf.name, 'term name', 'FLL')} {cls} "
                       + " ".join(ex.fmt(p) for p in params))

    tsukamoto = [v for v, d in zip(fis.outputs, fis.output_defuzz) if d in WEIGHTED_DEFUZZ
                 and ex.weighted_kind(v) == "Tsukamoto"]
    for v in fis.inputs:
        variable("InputVariable", v)
        terms(v)
    for v, default, d, cls in zip(fis.outputs, ex.defaults(fis), fis.output_defuzz, classes):
        variable("OutputVariable", v)
        out.append(f"  aggregation: {_OPERATOR_CLASS[fis.agg_method]}")
        out.append(f"  defuzzifier: {cls} {ex.weighted_kind(v) if d in WEIGHTED_DEFUZZ else v.samples or samples}")
        out += [f"  default: {ex.fmt(default)}", f"  lock-previous: {'true' if v.lock_previous else 'false'}"]
        terms(v)
    out += ["RuleBlock: rules", "  enabled: true", f"  conjunction: {_OPERATOR_CLASS[fis.and_method]}",
            f"  disjunction: {_OPERATOR_CLASS[fis.or_method]}",
            f"  implication: {_OPERATOR_CLASS[fis.imp_method]}", "  activation: General"]
    out += [f"  rule: {ex.rule_text(fis, r)}" for r in fis.rules]
    return "\n".join(out) + "\n"


def write_fll(fis: FIS, path: str | os.PathLike, samples: int = 100) -> Path:
    """Write :func:`dumps_fll` of ``fis`` to ``path`` atomically (as :func:`write_fis`); returns the path."""
    return atomic_write(path, dumps_fll(fis, samples).encode("utf-8"))
