"""IEC 61131-7 FCL (Fuzzy Control Language): read and write, in fuzzylite's and jFuzzyLogic's dialects.

A ``FUNCTION_BLOCK`` declares its inputs and outputs (``VAR_INPUT`` / ``VAR_OUTPUT``, type ``REAL``, each
optionally followed by ``RANGE := (lo .. hi);`` as jFuzzyLogic writes), a ``FUZZIFY`` block per input and a
``DEFUZZIFY`` block per output (``TERM name := ...;``, ``RANGE``, and for outputs ``METHOD``, ``ACCU``,
``DEFAULT``) and ``RULEBLOCK`` s (``AND``, ``OR``, ``ACT``, ``ACCU``, ``RULE n : IF ... THEN ... WITH w;``,
conclusions joined by ``AND`` or, as jFuzzyLogic writes, by ``,``). Keywords in any letter case; ``(* *)`` and
``/* */`` comments (across lines too), ``//`` and ``#`` line comments. A file may hold several function blocks:
``block=`` names the one to read, and without it a file with several is refused naming them (as
jFuzzyLogic's default block is). Statements end at ``;`` or at the line's end (fuzzylite ends rules so); in
jFuzzyLogic's dialect at ``;`` only, so a rule may run over lines.

What the file leaves out is read as jFuzzyLogic, the standard's reference implementation, reads it (fuzzylite
cannot evaluate such a system, so this changes nothing it computes): no RANGE, the universe from the terms
(:func:`_universe`, docs/formats.md); no METHOD, COG; no ACCU, SUM; no ACT, MIN; AND or OR alone, the other its
pair (MIN/MAX, PROD/ASUM, BDIF/BSUM, DMIN/DMAX, NIPMIN/NIPMAX, HAMACHER/EINSTEIN; neither: MIN/MAX); a rule
whose connective has neither an operator nor a pair is refused. An input without a FUZZIFY block has no terms
(a Sugeno linear term may read it) and needs a RANGE.

Rules as in FLL (:mod:`fpid_core.fuzzy.fll`: a rule mixing AND and OR, naming a variable twice or reading an
output has an antecedent expression), with each dialect's precedence: fuzzylite's AND before OR, jFuzzyLogic's
(its grammar, Fcl.g) AND and OR alike, from the left, so ``a OR b AND c`` is ``(a OR b) AND c`` there; and
jFuzzyLogic's ``NOT (...)`` of several propositions, 1 - their degree, which fuzzylite's dialect refuses. The
writer parenthesizes so that both dialects read the same tree.

Terms: the standard's point lists ``(x, mu) (x, mu) ...`` (read as trimf / trapmf when exactly a triangle or
a trapezoid, else as fpid's piecewise-linear ``pwlmf``); a number alone, a singleton: an output's Sugeno
``constant``, an input's trimf [x x x] (1 at x, 0 elsewhere, as jFuzzyLogic's); jFuzzyLogic's shapes, with its
formulas (checked against its Java code): ``TRIAN a b c``, ``TRAPE a b c d``, ``GAUSS mean sigma``, ``GAUSS2
m1 s1 m2 s2``, ``GBELL a b mean``, ``SIGM gain centre``, ``COSINE half_width centre`` (fpid's cosinemf [c 2 hw]),
``DSIGM a1 c1 a2 c2`` (jFuzzyLogic's max(s1 - s2, 0): read as dsigmf, |s1 - s2|, only where the two agree,
equal gains with s1 >= s2, else refused), ``FUNCTION`` formulas, Takagi-Sugeno terms (``linear`` where linear in
the inputs, else ``functionmf``: :class:`_Formula`, :func:`_function_mf`), a parameter given by a variable's
name (its value from ``values=``, else refused); and fuzzylite's class names (``Triangle``, ``Gaussian``, ... as
in FLL; ``Cosine`` and ``Function`` in this letter case are fuzzylite's in its dialect). ``SINGLETONS`` lists are
refused.

The dialects differ where one text means two things (``dialect=``, default ``"fuzzylite"``):

- ``AND`` and ``OR`` both given: fuzzylite takes each as written; jFuzzyLogic the last one's pair for both;
- ``NSUM``: fuzzylite's normalized sum; jFuzzyLogic's (a + b) / max(1, a + b), the bounded sum;
- ``COGS``: fuzzylite averages rule by rule (fpid's ``wtaver``), and takes monotonic sets under it as Tsukamoto
  terms (docs/fuzzy.md); jFuzzyLogic accumulates the singletons at one value by ACCU first: the same under SUM
  or when no two rules conclude one value (``wtaver``), else fpid's ``jfl_cogs`` (each value's degree the
  ACCU of its rules'; the writers refuse it), and sets under it are refused in its dialect;
- ``COA``, ``MM``, ``LM``, ``RM``: fuzzylite's Bisector, MeanOfMaximum, SmallestOfMaximum, LargestOfMaximum
  (fpid's ``fl_bisector``, ``fl_mom``, ``fl_som``, ``fl_lom``); jFuzzyLogic's mean, first and last sample at
  the maximum (``mom``, ``som``, ``lom``), its COA refused (no fpid method walks the sums in from both ends);
- ``COG`` samples: fuzzylite's 100 cell midpoints (``evaluate(X, samples=100, sampling="midpoint")``);
  jFuzzyLogic's 1000 points from lo, each the last plus (hi - lo)/1000 (``evaluate(X,
  samples=JFUZZYLOGIC_SAMPLES, sampling=JFUZZYLOGIC_SAMPLING)``: 1000 ``stepped`` samples);
- ``DEFAULT := value | NC`` and ``LOCK : PREVIOUS``: fuzzylite's lock-previous in its dialect (:class:`Variable`
  ``lock_previous``; the writer writes ``| NC``); jFuzzyLogic keeps its previous output when no rule fires unless
  DEFAULT is a number, NC or not, and fpid gives its no-fire value there.

The writer writes trimf, trapmf and pwlmf as point lists, other shapes under fuzzylite's class names (the
standard has no such shapes), ``ACCU`` inside ``DEFUZZIFY`` (where fuzzylite 6 reads it; the reader takes it
in either block) and rules with lower-case keywords (fuzzylite reads no other). It refuses what FCL cannot say:
negated consequents, names that are not identifiers. ``clamp_inputs`` is not stored, as in ``.fis`` (FCL has
no way to clip inputs; FLL has, ``lock-range``): the reader takes it as an argument.

Meaning, as in FLL (:mod:`fpid_core.fuzzy.fll`): ``DEFAULT := nan`` and a missing DEFAULT read as fpid's
no-fire value (the middle of the range); ``Function`` terms are fuzzylite's (fpid's functionmf, read and
written in fuzzylite's dialect);
the writer refuses MATLAB's ``bisector``, ``mom``, ``som``, ``lom``, which FCL cannot say (docs/fuzzy.md,
"Defuzzification").
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass, field, replace
from decimal import Decimal
from pathlib import Path
from typing import Callable

import numpy as np

from .. import _core
from .._io import atomic_write
from . import _exchange as ex
from .fis import FIS, WEIGHTED_DEFUZZ, MembershipFunction, Variable
from .fis_io import FisParseError
from .membership import OUTPUT_TERMS, by_column
from .type2 import refuse_type2

__all__ = ["DIALECTS", "JFUZZYLOGIC_SAMPLES", "JFUZZYLOGIC_SAMPLING", "FclParseError", "dumps_fcl", "function_blocks", "loads_fcl",
           "read_fcl", "write_fcl"]


class FclParseError(FisParseError):
    """A malformed or inexpressible FCL file; the message names the line (attributes as FisParseError)."""


#: How the reader takes what fuzzylite and jFuzzyLogic read differently (the module notes).
DIALECTS = ("fuzzylite", "jfuzzylogic")
#: jFuzzyLogic's COG grid: 1000 samples from lo, each the last plus the step (hi - lo)/1000 (its
#: DefuzzifierContinuous): ``evaluate(X, samples=JFUZZYLOGIC_SAMPLES, sampling=JFUZZYLOGIC_SAMPLING)``.
JFUZZYLOGIC_SAMPLES = 1000
JFUZZYLOGIC_SAMPLING = "stepped"

# FCL keywords <-> fpid's operator names (IEC 61131-7's MIN, PROD, BDIF, MAX, ASUM, BSUM, NSUM, fuzzylite's
# further ones and jFuzzyLogic's DMIN, NIPMIN, HAMACHER, DMAX, NIPMAX, EINSTEIN), read in any letter case; where
# two keywords name one operator the writer takes the first. 'sum' (MATLAB's unbounded sum) has no keyword in
# the standard or in fuzzylite, which writes and reads its class name UnboundedSum; jFuzzyLogic's SUM and PROBOR
# are read too.
OPERATORS = {
    "MIN": "min",
    "PROD": "prod",
    "BDIF": "bounded_difference",
    "DPROD": "drastic_product",
    "EPROD": "einstein_product",
    "HPROD": "hamacher_product",
    "NMIN": "nilpotent_minimum",
    "DMIN": "drastic_product",
    "NIPMIN": "nilpotent_minimum",
    "HAMACHER": "hamacher_product",
    "MAX": "max",
    "ASUM": "probor",
    "PROBOR": "probor",
    "BSUM": "bounded_sum",
    "DSUM": "drastic_sum",
    "ESUM": "einstein_sum",
    "HSUM": "hamacher_sum",
    "NMAX": "nilpotent_maximum",
    "NSUM": "normalized_sum",
    "DMAX": "drastic_sum",
    "NIPMAX": "nilpotent_maximum",
    "EINSTEIN": "einstein_sum",
    "UnboundedSum": "sum",
    "SUM": "sum",
}
_OPERATOR_KEYWORD = {v: k for k, v in reversed(OPERATORS.items())} | {"unbounded_sum": "UnboundedSum"}
_OPERATOR_UPPER = {k.upper(): v for k, v in OPERATORS.items()}
_TNORMS = ("MIN", "PROD", "BDIF", "DPROD", "EPROD", "HPROD", "NMIN", "DMIN", "NIPMIN", "HAMACHER")
# jFuzzyLogic's keywords (its grammar, Fcl.g): AND and OR come in these pairs, the last one given in a rule
# block setting both (IEC 61131-7 pairs them so that De Morgan's law holds; jFuzzyLogic pairs HAMACHER with
# EINSTEIN). Its NSUM is (a + b) / max(1, a + b), the bounded sum, not fuzzylite's normalized sum.
_JFL_PAIRS = (("MIN", "MAX"), ("PROD", "ASUM"), ("BDIF", "BSUM"), ("DMIN", "DMAX"), ("NIPMIN", "NIPMAX"),
              ("HAMACHER", "EINSTEIN"))
_JFL_ACCU = {"MAX": "max", "BSUM": "bounded_sum", "NSUM": "bounded_sum", "PROBOR": "probor", "SUM": "sum"}
_JFL_ACT = ("MIN", "PROD")
# One of AND / OR given alone: the other is its pair (what jFuzzyLogic does; fuzzylite cannot evaluate a rule
# whose connective has no operator, so reading it so changes nothing fuzzylite computes).
_PAIR = {_OPERATOR_UPPER[a]: _OPERATOR_UPPER[o] for a, o in _JFL_PAIRS} | \
        {_OPERATOR_UPPER[o]: _OPERATOR_UPPER[a] for a, o in _JFL_PAIRS}
METHODS = {"COG": "centroid", "COA": "fl_bisector", "LM": "fl_som", "RM": "fl_lom", "MM": "fl_mom", "COGS": "wtaver",
           "COGSS": "wtsum", "COGF": "wtaver"}
_METHOD_KEYWORD = {fpid: word for word, fpid in reversed(METHODS.items())}
# jFuzzyLogic's defuzzifiers on its grid: MM is the mean of every sample at the maximum (MATLAB's mom), LM the
# first and RM the last of them (som, lom); its COA walks in from both ends, which no fpid method does.
_JFL_METHODS = {"COG": "centroid", "COGS": "wtaver", "COGF": "wtaver", "MM": "mom", "LM": "som", "RM": "lom"}
# jFuzzyLogic's shape keywords (any letter case) -> (fpid type, permutation as in _exchange.TERM_CLASSES).
SHAPES = {s: (t, perm) for s, (t, perm) in by_column("jfuzzylogic").items() if perm is not None}
# Read here, not through a permutation: COSINE's first parameter is a half width, SINGLETONS and FUNCTION are
# no one set.
_JFL_OTHER = ("cosine", "singletons", "function")
_FUZZYLITE_CLASSES = set(ex.TERM_CLASSES) | {"Rectangle", "Ramp", "Linear", "Discrete", "Activated", "Aggregated",
                                             "Binary", "Concave", "Cosine", "Function", "Spike"}
_BLOCKS = {"VAR_INPUT": "END_VAR", "VAR_OUTPUT": "END_VAR", "FUZZIFY": "END_FUZZIFY",
           "DEFUZZIFY": "END_DEFUZZIFY", "RULEBLOCK": "END_RULEBLOCK"}
_NOT_BEFORE = re.compile(r"(?i)\bNOT\s*(?:\(\s*(?P<var>[A-Za-z_][\w.]*)\s+IS\s+(?P<term>[A-Za-z_][\w.]*)\s*\)|"
                         r"(?P<var2>[A-Za-z_][\w.]*)\s+IS\s+(?P<term2>[A-Za-z_][\w.]*)\b)")
_POINT = re.compile(r"\(\s*([^,()\s]+)\s*,\s*([^,()\s]+)\s*\)")
_RANGE = re.compile(r"\(\s*(\S+?)\s*\.\.\s*(\S+?)\s*\)")


@dataclass
class _Block:
    kind: str
    name: str
    line: int
    statements: list[tuple[str, str, int]] = field(default_factory=list)  # (KEYWORD, rest, line)
    raw: list[str] = field(default_factory=list)  # each statement as written


_COMMENTS = {"(*": "*)", "/*": "*/", "//": None, "#": None}


def _uncomment(lines: list[str]) -> list[str]:
    """Lines with ``(* ... *)`` and ``/* ... */`` (across lines too), ``//`` and ``#`` comments blanked;
    numbering kept."""
    out, open_at = [], 0
    closing: str | None = None
    for n, line in enumerate(lines, start=1):
        kept, k = [], 0
        while k < len(line):
            if closing is not None:
                end = line.find(closing, k)
                if end < 0:
                    k = len(line)
                    continue
                k, closing = end + 2, None
                continue
            starts = [(i, t) for t in _COMMENTS if (i := line.find(t, k)) >= 0]
            if not starts:
                kept.append(line[k:])
                break
            i, t = min(starts)
            kept.append(line[k:i])
            if _COMMENTS[t] is None:
                break
            closing, open_at, k = _COMMENTS[t], n, i + 2
        out.append(" ".join(kept))
    if closing is not None:
        opening = next(t for t, c in _COMMENTS.items() if c == closing)
        raise FclParseError(f"unterminated comment {opening!r}", open_at)
    return out


_ALONE = ("VAR_INPUT", "VAR_OUTPUT", "END_VAR", "END_FUZZIFY", "END_DEFUZZIFY", "END_RULEBLOCK", "END_FUNCTION_BLOCK")
_NAMED = ("FUNCTION_BLOCK", "FUZZIFY", "DEFUZZIFY", "RULEBLOCK")


def _first_word(statement: str) -> str:
    """The statement's first word (up to a space or ':'), possibly empty."""
    return re.split(r"[\s:]", statement, maxsplit=1)[0]


def _statements(lines: list[str], at_semicolons: bool = False) -> list[tuple[str, str, int, str]]:
    """(KEYWORD, rest, line, statement) per statement: split at ';', at line ends and after the block keywords,
    which take no ';' (``VAR_INPUT x : REAL; END_VAR`` on one line). A block's name is optional (jFuzzyLogic
    reads ``RULEBLOCK`` alone), so a keyword statement is not taken for one. ``at_semicolons``: a statement
    ends at its ';' only and may run on over lines (jFuzzyLogic's grammar); it keeps the line it starts on."""
    out = []
    carry, carry_line = "", 0
    for n, line in enumerate(lines, start=1):
        pieces = line.split(";")
        for i, part in enumerate(pieces):
            start = n
            if carry:
                part, start, carry = f"{carry} {part}", carry_line, ""
            part = part.strip()
            while part:
                key = _first_word(part)
                rest = part[len(key):].strip()
                if key.upper() in _ALONE:
                    out.append((key.upper(), "", start, key))
                    part, start = rest, n
                elif key.upper() in _NAMED:
                    name, _, after = rest.partition(" ")
                    if name.upper() in _ALONE + _NAMED or name.upper() in ("TERM", "RULE", "AND", "OR", "ACT",
                                                                           "ACCU", "METHOD", "DEFAULT", "RANGE"):
                        name, after = "", rest
                    out.append((key.upper(), name, start, f"{key} {name}".strip()))
                    part, start = after.strip(), n
                elif at_semicolons and i == len(pieces) - 1:  # no ';' yet: the statement goes on
                    carry, carry_line, part = part, start, ""
                else:
                    out.append((key.upper(), rest, start, part))
                    part = ""
    if carry:
        key = _first_word(carry)
        out.append((key.upper(), carry[len(key):].strip(), carry_line, carry))
    return out


@dataclass
class _FunctionBlock:
    name: str
    line: int
    blocks: list[_Block] = field(default_factory=list)


def _function_blocks(statements: list[tuple[str, str, int, str]], last: int) -> list[_FunctionBlock]:
    fbs: list[_FunctionBlock] = []
    fb: _FunctionBlock | None = None
    current: _Block | None = None
    for key, rest, n, raw in statements:
        if current is not None:
            if key == _BLOCKS[current.kind]:
                current = None
            elif key in _BLOCKS or key in ("FUNCTION_BLOCK", "END_FUNCTION_BLOCK"):
                raise FclParseError(f"{key} inside {current.kind} (line {current.line}); expected "
                                    f"{_BLOCKS[current.kind]} first", n)
            else:
                current.statements.append((key, rest, n))
                current.raw.append(raw)
            continue
        if key == "FUNCTION_BLOCK":
            if fb is not None:
                raise FclParseError(f"FUNCTION_BLOCK inside FUNCTION_BLOCK '{fb.name}' (line {fb.line}); expected "
                                    "END_FUNCTION_BLOCK first", n)
            fb = _FunctionBlock(rest or "fis", n)
            fbs.append(fb)
        elif key == "END_FUNCTION_BLOCK":
            if fb is None:
                raise FclParseError("END_FUNCTION_BLOCK without FUNCTION_BLOCK", n)
            fb = None
        elif key in _BLOCKS:
            if fb is None:
                raise FclParseError(f"{key} outside a FUNCTION_BLOCK (before it or after END_FUNCTION_BLOCK)", n)
            current = _Block(key, rest, n)
            fb.blocks.append(current)
        else:
            raise FclParseError(f"unexpected {key!r} outside a block; expected FUNCTION_BLOCK, VAR_INPUT, "
                                "VAR_OUTPUT, FUZZIFY, DEFUZZIFY or RULEBLOCK", n)
    if not fbs:
        raise FclParseError("no FUNCTION_BLOCK", last)
    if current is not None:
        raise FclParseError(f"{current.kind} '{current.name}' is not closed by {_BLOCKS[current.kind]}", current.line)
    if fb is not None:
        raise FclParseError(f"missing END_FUNCTION_BLOCK (FUNCTION_BLOCK '{fb.name}', line {fb.line})", last)
    return fbs


def _chosen(fbs: list[_FunctionBlock], block: str | None, last: int) -> _FunctionBlock:
    names = ", ".join(f"'{fb.name}' (line {fb.line})" for fb in fbs)
    if block is None:
        if len(fbs) > 1:
            raise FclParseError(f"{len(fbs)} FUNCTION_BLOCKs: {names}; name the one to read (block=...)", fbs[1].line)
        return fbs[0]
    chosen = [fb for fb in fbs if fb.name == block]
    if not chosen:
        raise FclParseError(f"no FUNCTION_BLOCK {block!r}; the file has {names}", last)
    if len(chosen) > 1:
        raise FclParseError(f"two FUNCTION_BLOCKs {block!r} (lines {chosen[0].line} and {chosen[1].line})",
                            chosen[1].line)
    return chosen[0]


def _assigned(rest: str, n: int, key: str, op: str) -> str:
    rest = rest.strip()
    if not rest.startswith(op):
        # jFuzzyLogic reports such a statement and reads on as if ':=' and ';' were there: fpid refuses it.
        run_on = re.search(r"(?i)\b(TERM|METHOD|DEFAULT|RANGE|ACCU|ACT|RULE|ENABLED|LOCK)\b", rest)
        hint = f" (and no ';' before {run_on[1]})" if run_on else ""
        raise FclParseError(f"expected '{key} {op} ...', got {key} {rest!r}{hint}", n)
    return rest[len(op):].strip()


# -- terms -------------------------------------------------------------------------------------------------


@dataclass
class _Term:
    """A term as read: its set, or (a FUNCTION) its formula, resolved once the inputs are known."""

    name: str
    line: int
    mf: MembershipFunction | None = None
    function: _Formula | None = None

    @property
    def discrete(self) -> bool:
        """A singleton or a FUNCTION (a Sugeno term): jFuzzyLogic's COGS / COGF terms."""
        return self.function is not None or self.mf is not None and self.mf.type in OUTPUT_TERMS

    @property
    def resolved(self) -> MembershipFunction:
        """The set, once a FUNCTION has been resolved (only an output's term is one, and _parse resolves them
        before it reads the sets)."""
        assert self.mf is not None
        return self.mf


class _Values:
    """Numbers of a term: literals, or jFuzzyLogic's variable references, which take the value the caller
    gives (``values``); a reference to a variable without one is refused, naming it."""

    def __init__(self, values: dict[str, float], variables: set[str], reader: str) -> None:
        self.values, self.variables, self.reader = values, variables, reader
        self.used: dict[str, int] = {}

    def __call__(self, token: str, n: int, what: str) -> float:
        if ex.NAME.fullmatch(token) and token.lower() not in ("nan", "inf", "infinity"):
            if token in self.values:
                self.used.setdefault(token, n)
                return self.values[token]
            if token in self.variables:
                raise FclParseError(f"{what} is variable '{token}', whose value jFuzzyLogic reads at run time; an fpid "
                                    f"set is fixed: give it, {self.reader}(..., values={{'{token}': ...}})", n)
            raise FclParseError(f"{what}: no variable {token!r}", n)
        return ex.number(token, n, what, FclParseError)


def _term(text: str, n: int, n_inputs: int, output: bool, value: _Values, dialect: str) -> _Term:
    name, _, spec = text.partition(":=")
    name = name.strip()
    if not name or not _ or " " in name:
        raise FclParseError(f"expected 'TERM name := ...', got TERM {text!r}", n)
    spec = spec.strip()
    what = f"term '{name}'"
    if spec.startswith("("):
        points = _POINT.findall(spec)
        if _POINT.sub("", spec).strip():
            raise FclParseError(f"{what}: expected points '(x, mu) (x, mu) ...', got {spec!r}", n)
        if len(points) < 2:
            raise FclParseError(f"{what}: a point list needs two or more points (jFuzzyLogic's one point is its mu "
                                "everywhere, which no fpid set is)", n)
        xy = [value(t, n, f"point of {what}") for p in points for t in p]
        try:
            return _Term(name, n, ex.points_mf(name, xy))
        except ValueError as e:
            raise FclParseError(f"{what}: {e}", n) from None
    parts = spec.split()
    if not parts:
        raise FclParseError(f"{what} has no value", n)
    shape = parts[0]
    fuzzylite_class = shape in _FUZZYLITE_CLASSES and (dialect == "fuzzylite" or shape.lower() not in
                                                       tuple(SHAPES) + _JFL_OTHER)
    if len(parts) == 1 and not fuzzylite_class and shape.lower() not in tuple(SHAPES) + _JFL_OTHER:
        x = value(shape, n, f"value of {what}")
        if output:
            return _Term(name, n, MembershipFunction(name, "constant", (x,)))
        # jFuzzyLogic's singleton input set: 1 at x, 0 elsewhere, which is trimf [x x x] exactly.
        return _Term(name, n, MembershipFunction(name, "trimf", (x, x, x)))
    if fuzzylite_class:
        if shape == "Function":  # before its parameters, which are a formula: fpid's functionmf, as in FLL
            try:
                return _Term(name, n, MembershipFunction(name, "functionmf", (), spec[len(shape):].strip()))
            except ValueError as e:
                raise FclParseError(f"{what} (Function): {e}", n) from None
        if shape in ex.REFUSED:
            ex.term(name, shape, [], n_inputs, n, FclParseError)
        args = [ex.number(t, n, f"parameter of {what}", FclParseError) for t in parts[1:]]
        return _Term(name, n, ex.term(name, shape, args, n_inputs, n, FclParseError))
    key = shape.lower()
    if key == "function":
        if not output:
            raise FclParseError(f"{what}: FUNCTION in FUZZIFY; jFuzzyLogic's FUNCTION is an output's "
                                "Takagi-Sugeno consequent", n)
        return _Term(name, n, function=_Formula(spec[len(shape):], n, what, value))
    if key == "singletons":
        raise FclParseError(f"{what}: SINGLETONS (several weighted singletons in one term) has no fpid term; a "
                            "Sugeno term is one value (write one term per singleton)", n)
    if key not in tuple(SHAPES) + _JFL_OTHER:
        raise FclParseError(f"{what}: unknown shape {shape!r} (points, a number, {', '.join(SHAPES)}, cosine, "
                            "function, or fuzzylite's class names)", n)
    args = [value(t, n, f"parameter of {what}") for t in parts[1:]]
    want = 2 if key == "cosine" else len(SHAPES[key][1])
    if len(args) != want:
        raise FclParseError(f"{what}: {shape} takes {want} parameters, got {len(args)}", n)
    params: tuple[float, ...]
    if key == "cosine":  # jFuzzyLogic's (net_max, offset): (cos(pi (x - offset) / net_max) + 1) / 2 within net_max
        kind, params = "cosinemf", (args[1], 2.0 * args[0])
    else:
        kind, perm = SHAPES[key]
        params = tuple(args[k] for k in perm)
    if kind == "dsigmf":
        a1, c1, a2, c2 = params
        if not (a1 == a2 and (a1 == 0 or (c1 - c2) * a1 <= 0)):
            raise FclParseError(f"{what}: DSIGM {' '.join(parts[1:])}: jFuzzyLogic's DSIGM is max(s1 - s2, 0) and "
                                "fpid's dsigmf |s1 - s2|; they agree only where s1 >= s2 everywhere (equal gains, "
                                "the first centre on the rising side), not here", n)
    try:
        return _Term(name, n, MembershipFunction(name, kind, params))
    except ValueError as e:
        raise FclParseError(f"{what} ({shape}): {e}", n) from None


# jFuzzyLogic's FUNCTION functions (Fcl.g's fun_atom; its Mff* classes call java.lang.Math) -> their names in
# fpid's formula grammar (cpp/include/fpid/fuzzy/expression.hpp) and in Python, for the parts without variables.
_JFL_FUNCTIONS: dict[str, tuple[str, Callable[[float], float]]] = {
    "EXP": ("exp", math.exp), "LN": ("log", math.log), "LOG": ("log10", math.log10), "SIN": ("sin", math.sin),
    "COS": ("cos", math.cos), "TAN": ("tan", math.tan), "ABS": ("abs", abs)}
_NUMPY_FUNCTIONS: dict[str, Callable[..., float]] = {
    "EXP": np.exp, "LN": np.log, "LOG": np.log10, "SIN": np.sin, "COS": np.cos, "TAN": np.tan, "ABS": np.abs,
    "^": np.power, "%": np.fmod, "/": np.divide}
_ARITHMETIC: dict[str, Callable[[float, float], float]] = {
    "+": lambda a, b: a + b, "-": lambda a, b: a - b, "*": lambda a, b: a * b, "/": lambda a, b: a / b,
    "^": math.pow, "%": math.fmod}
# A FUNCTION's tree: ("num", value), ("var", name), ("fn", NAME, argument), ("op", symbol, left, right).
_Node = tuple


class _Formula:
    """jFuzzyLogic's FUNCTION formula read as its grammar reads it (Fcl.g's fun_pm, fun_md, fun_mp, fun_atom): +
    and -, then * and /, then ^ and % (fmod, as Java's % of doubles), each from the left (2 ^ 3 ^ 2 is 64), the
    functions EXP LN LOG SIN COS TAN ABS of a parenthesis (in any letter case), numbers and variable names. Its
    lexer joins a sign to the digits after it, so ``x -3`` is two values side by side and ``-x`` an operator
    without its left operand: jFuzzyLogic reports both as syntax errors (and drops the rest), fpid refuses them.
    A part without variables whose value is NaN (``LN(-1)``, ``0 / 0``) is refused too: jFuzzyLogic's + - * /
    skip a NaN operand (``LN(-1) + 3`` is 3 there, ``LN(-1) - 3`` is 3 as well), fpid's give NaN."""

    _TOKENS = re.compile(r"[+-]?\d+(?:\.\d+)?(?:[eE][+-]?\d+)?|[A-Za-z_][A-Za-z0-9_]*|\S")
    # Bounds that keep the reader's recursion (and the walks of the tree) well inside Python's: parentheses and
    # functions nested, and operations in a chain (fpid's formulas hold 32 at most; linear ones any depth).
    MAX_NESTING, MAX_DEPTH = 50, 200

    def __init__(self, text: str, n: int, what: str, value: _Values) -> None:
        self.toks = self._TOKENS.findall(text)
        self.k, self.n, self.what, self.value, self.text = 0, n, what, value, text.strip()
        self.nesting = 0
        self.depth: dict[int, int] = {}  # id(node) -> its depth
        self.tree = self.sum()
        if self.peek() is not None:
            raise self.unexpected("the end")
        nan = _nan_part(self.tree)
        if nan is not None:
            raise self.fail(f"{_jfl_text(nan)} is NaN, and jFuzzyLogic's + - * / skip a NaN operand (LN(-1) + 3 is 3 "
                            "there), fpid's do not")

    def fail(self, message: str) -> FclParseError:
        return FclParseError(f"{self.what}: FUNCTION {self.text!r}: {message}", self.n)

    def unexpected(self, wanted: str) -> FclParseError:
        t = self.peek() or ""
        signed = " (jFuzzyLogic's lexer reads a sign before digits as the number's sign: put a space after it, " \
            f"'{t[0]} {t[1:]}')" if t[:1] in ("+", "-") and len(t) > 1 else ""
        return self.fail(f"{t!r} where {wanted} was expected{signed}")

    def peek(self) -> str | None:
        return self.toks[self.k] if self.k < len(self.toks) else None

    def take(self) -> str:
        t = self.peek()
        if t is None:
            raise self.fail("ends where a value was expected")
        self.k += 1
        return t

    def chain(self, symbols: str, operand: Callable[[], _Node]) -> _Node:
        f = operand()
        while (t := self.peek()) is not None and t in symbols:
            self.take()
            f = self.node("op", t, f, operand())
        return f

    def node(self, kind: str, name: str, *children: _Node) -> _Node:
        depth = 1 + max((self.depth.get(id(c), 0) for c in children), default=0)
        if depth > self.MAX_DEPTH:
            raise self.fail(f"more than {self.MAX_DEPTH} operations nested")
        made = (kind, name, *children)
        self.depth[id(made)] = depth
        return made

    def sum(self) -> _Node:
        return self.chain("+-", self.product)

    def product(self) -> _Node:
        return self.chain("*/", self.power)

    def power(self) -> _Node:
        return self.chain("^%", self.atom)

    def atom(self) -> _Node:
        t = self.take()
        if t in ("+", "-"):
            unary = "minus" if t == "-" else "plus"
            raise self.fail(f"'{t}' where a value was expected: jFuzzyLogic has no unary {unary} (a sign belongs to "
                            "the digits after it): write -1 * ... or (0 - ...)")
        if t == "(" or t.upper() in _JFL_FUNCTIONS:
            if t != "(" and self.take() != "(":
                raise self.fail(f"{t.upper()} takes a parenthesis, {t.upper()}(...)")
            self.nesting += 1
            if self.nesting > self.MAX_NESTING:
                raise self.fail(f"parentheses nested more than {self.MAX_NESTING} deep")
            f = self.sum()
            if self.peek() != ")":
                raise self.fail("missing ')'") if self.peek() is None else self.unexpected("')'")
            self.take()
            self.nesting -= 1
            return f if t == "(" else self.node("fn", t.upper(), f)
        if ex.NAME.fullmatch(t):
            if t in self.value.values:
                return ("num", self.value(t, self.n, self.what))
            if t not in self.value.variables:
                raise self.fail(f"no variable {t!r}")
            return ("var", t)
        return ("num", ex.number(t, self.n, f"number in {self.what}", FclParseError))


def _ieee(symbol: str, *args: float) -> float:
    """A function or operator of numbers as Java computes it: Python's, or where Python raises (a domain error,
    an overflow) numpy's IEEE value (NaN, an infinity)."""
    python: Callable[..., float] = _JFL_FUNCTIONS[symbol][1] if symbol in _JFL_FUNCTIONS else _ARITHMETIC[symbol]
    try:
        return float(python(*args))
    except (ValueError, OverflowError, ZeroDivisionError):
        with np.errstate(all="ignore"):
            return float(_NUMPY_FUNCTIONS[symbol](*args))


def _constant(node: _Node) -> float | None:
    """The value of a part without variables (None where it reads one)."""
    if node[0] == "num":
        return float(node[1])
    if node[0] == "var":
        return None
    args = [_constant(a) for a in node[2:]]
    return None if any(a is None for a in args) else _ieee(node[1], *args)  # type: ignore[arg-type]


def _nan_part(node: _Node) -> _Node | None:
    """The innermost part without variables whose value is NaN, or None."""
    for a in node[2:] if node[0] in ("fn", "op") else ():
        if (inner := _nan_part(a)) is not None:
            return inner
    c = _constant(node)
    return node if c is not None and math.isnan(c) else None


def _jfl_text(node: _Node) -> str:
    if node[0] == "num":
        return ex.fmt(node[1])
    if node[0] == "var":
        return str(node[1])
    if node[0] == "fn":
        return f"{node[1]}({_jfl_text(node[2])})"
    return f"({_jfl_text(node[2])} {node[1]} {_jfl_text(node[3])})"


def _variables(node: _Node) -> list[str]:
    if node[0] == "var":
        return [node[1]]
    return [v for a in node[2:] if node[0] in ("fn", "op") for v in _variables(a)]


def _linear(node: _Node) -> tuple[dict[str, float], float] | None:
    """The formula as a linear form of the variables, ``({name: coefficient}, constant)``, or None where it is not
    one (a product of variables, a function, power or division of one)."""
    kind = node[0]
    if kind == "num":
        return {}, float(node[1])
    if kind == "var":
        return {node[1]: 1.0}, 0.0
    if kind == "fn" or node[1] in "^%":
        c = _constant(node)
        return None if c is None else ({}, c)
    f, g = _linear(node[2]), _linear(node[3])
    if f is None or g is None:
        return None
    op = node[1]
    if op in "+-":
        sign = 1.0 if op == "+" else -1.0
        return {v: f[0].get(v, 0.0) + sign * g[0].get(v, 0.0) for v in f[0] | g[0]}, f[1] + sign * g[1]
    if op == "*":
        if f[0] and g[0]:
            return None
        c, lin = (f[1], g) if not f[0] else (g[1], f)
        return {v: c * a for v, a in lin[0].items()}, c * lin[1]
    if g[0] or g[1] == 0:
        return None
    return {v: a / g[1] for v, a in f[0].items()}, f[1] / g[1]


def _fl_number(v: float) -> str:
    """``v`` in fpid's formula grammar, fuzzylite's: digits, a point and an exponent without a sign (fuzzylite
    splits '1e-3' at its '-'), '~' to negate."""
    if v < 0 or (v == 0 and math.copysign(1.0, v) < 0):
        return f"(~{_fl_number(-v)})"
    if math.isinf(v):
        return "inf"
    s = repr(v)
    if "e" in s:
        exponent = int(s.split("e")[1])
        s = f"{s.split('e')[0]}e{exponent}" if exponent > 0 else format(Decimal(s), "f")
    return s


def _fl_text(node: _Node) -> str:
    """The formula in fpid's grammar, every operation in parentheses (its ^ is right-associative, and binds
    tighter than its '~')."""
    if node[0] == "num":
        return _fl_number(float(node[1]))
    if node[0] == "var":
        return str(node[1])
    if node[0] == "fn":
        return f"{_JFL_FUNCTIONS[node[1]][0]}({_fl_text(node[2])})"
    return f"({_fl_text(node[2])} {node[1]} {_fl_text(node[3])})"


def _unreadable(name: str) -> str | None:
    """Why fpid's formula grammar cannot read input ``name`` as that input (None: it can)."""
    if name == "x":
        return "fpid's functionmf (fuzzylite's Function) takes x for the rule's activation degree"
    if name in ("nan", "inf"):
        return f"'{name}' is a number in fpid's formulas"
    try:
        _core.check_function(name, 1)
    except ValueError:
        return f"'{name}' is a function or operator in fpid's formulas (fuzzylite's)"
    return None


def _function_mf(t: _Term, inputs: list[str]) -> MembershipFunction:
    """A FUNCTION term as fpid's Takagi-Sugeno term: ``constant`` or ``linear`` where it is linear in the inputs,
    else ``functionmf`` with the formula in fpid's grammar (as a Sugeno term its value; its x, the rule's
    degree, is not read: jFuzzyLogic's FUNCTION is a singleton at the formula's value, implied at the rule's
    degree). Refused: a formula reading an output, or an input fpid's grammar reads as something else."""
    assert t.function is not None
    f = t.function
    for name in _variables(f.tree):
        if name not in inputs:
            raise FclParseError(f"term '{t.name}': FUNCTION reads output '{name}': jFuzzyLogic reads its previous "
                                "value there (fpid's Functions read outputs as fuzzylite does: an earlier output's "
                                "value of the same row)", t.line)
    form = _linear(f.tree)
    if form is not None and all(math.isfinite(c) for c in (*form[0].values(), form[1])):  # else a formula's inf
        coefs, k = form
        return MembershipFunction(t.name, "linear", tuple(coefs.get(i, 0.0) for i in inputs) + (k,)) if coefs else \
            MembershipFunction(t.name, "constant", (k,))
    for name in dict.fromkeys(_variables(f.tree)):
        if (why := _unreadable(name)) is not None:
            raise FclParseError(f"term '{t.name}': FUNCTION {f.text!r} reads input '{name}', and {why}: rename the "
                                "input", t.line)
    expression = _fl_text(f.tree)
    try:
        return MembershipFunction(t.name, "functionmf", (), expression)
    except ValueError as e:
        raise FclParseError(f"term '{t.name}': FUNCTION {f.text!r}, as fpid's formula {expression!r}: {e}",
                            t.line) from None


def _universe(mf: MembershipFunction) -> tuple[float, float] | None:
    """Where jFuzzyLogic puts a set's universe (each MembershipFunction*.estimateUniverse): the support of the
    linear shapes; mean +- 4 sigma (gaussians); where a bell falls to 1/1000; centre +- 9 / |gain| (sigmoids);
    None for the shapes jFuzzyLogic does not have."""
    p, t = mf.params, mf.type
    if t in ("trimf", "trapmf"):
        return p[0], p[-1]
    if t == "pwlmf":
        return p[0], p[-2]
    if t == "constant":
        return p[0], p[0]
    if t == "gaussmf":
        return p[1] - 4.0 * p[0], p[1] + 4.0 * p[0]
    if t == "gauss2mf":
        return p[1] - 4.0 * p[0], p[3] + 4.0 * p[2]
    if t == "gbellmf":
        d = math.pow(999.0, 1.0 / (2.0 * p[1])) * p[0]
        return p[2] - d, p[2] + d
    if t == "sigmf":
        return p[1] - 9.0 / abs(p[0]), p[1] + 9.0 / abs(p[0])
    if t == "dsigmf":
        return (min(p[1] - 9.0 / abs(p[0]), p[3] - 9.0 / abs(p[2])),
                max(p[1] + 9.0 / abs(p[0]), p[3] + 9.0 / abs(p[2])))
    if t == "cosinemf":
        return p[0] - 0.5 * p[1], p[0] + 0.5 * p[1]
    return None


def _keyword(rest: str, n: int, key: str, table: dict[str, str]) -> tuple[str, int]:
    word = _assigned(rest, n, key, ":").upper()
    if word not in table:
        raise FclParseError(f"{key} must be one of {', '.join(table)}; got {word!r}", n)
    return table[word], n


def _operator(rest: str, n: int, key: str, tnorm: bool, dialect: str = "fuzzylite") -> tuple[str, int]:
    word = _assigned(rest, n, key, ":")
    if dialect == "jfuzzylogic":
        options = {"AND": [a for a, _ in _JFL_PAIRS], "OR": [o for _, o in _JFL_PAIRS], "ACT": list(_JFL_ACT),
                   "ACCU": list(_JFL_ACCU)}[key]
        if word.upper() not in options:
            raise FclParseError(f"{key} must be one of {', '.join(options)} (jFuzzyLogic's grammar); got {word!r}", n)
        return (_JFL_ACCU[word.upper()] if key == "ACCU" else _OPERATOR_UPPER[word.upper()]), n
    options = [k for k in OPERATORS if (k in _TNORMS) == tnorm]
    if word.upper() not in (k.upper() for k in options):
        raise FclParseError(f"{key} must be {'a T-norm' if tnorm else 'an S-norm'}: {', '.join(options)}; "
                            f"got {word!r}", n)
    return _OPERATOR_UPPER[word.upper()], n


def _enabled(rest: str, n: int, what: str) -> None:
    if _assigned(rest, n, "ENABLED", ":").upper() != "TRUE":
        raise FclParseError(f"{what} is not ENABLED : TRUE; fpid has no disabled parts", n)


@dataclass
class _Var:
    name: str
    line: int
    range: tuple[float, float] | None = None
    terms: list[_Term] = field(default_factory=list)
    block: int = 0
    extra: dict[str, tuple[str, int]] = field(default_factory=dict)
    lock_previous: bool = False  # fuzzylite's (DEFAULT := value | NC, LOCK : PREVIOUS): outputs only


def _range(rest: str, n: int) -> tuple[float, float]:
    m = _RANGE.fullmatch(_assigned(rest, n, "RANGE", ":="))
    if m is None:
        raise FclParseError(f"expected 'RANGE := (lo .. hi)', got RANGE {rest!r}", n)
    lo, hi = (ex.number(t, n, "RANGE bound", FclParseError) for t in m.groups())
    if not lo <= hi:  # lo = hi: as in FLL
        raise FclParseError(f"RANGE must be increasing, got ({m.group(1)} .. {m.group(2)})", n)
    return lo, hi


def _declarations(blocks: list[_Block]) -> dict[str, dict[str, _Var]]:
    declared: dict[str, dict[str, _Var]] = {"VAR_INPUT": {}, "VAR_OUTPUT": {}}
    for b in blocks:
        if b.kind not in declared:
            continue
        previous: _Var | None = None
        for (key, rest, n), raw in zip(b.statements, b.raw):
            if key == "RANGE":  # jFuzzyLogic's 'x : REAL; RANGE := (lo .. hi);'
                if previous is None or previous.range is not None:
                    raise FclParseError("RANGE in a VAR block must follow its variable's 'name : REAL;'", n)
                previous.range = _range(rest, n)
                continue
            var_name, colon, kind = raw.partition(":")
            var_name = var_name.strip()
            if not colon or not ex.NAME.fullmatch(var_name):
                raise FclParseError(f"expected 'name : REAL', got {raw!r}", n)
            if kind.strip().upper() != "REAL":
                raise FclParseError(f"variable '{var_name}' is {kind.strip()!r}; fpid reads REAL variables", n)
            if var_name in {v for d in declared.values() for v in d}:
                raise FclParseError(f"variable '{var_name}' declared twice", n)
            previous = declared[b.kind][var_name] = _Var(var_name, n)
    return declared


_VAR_OF_BLOCK = {"FUZZIFY": "VAR_INPUT", "DEFUZZIFY": "VAR_OUTPUT"}
# What each block may say (anything else is refused at its line); an output's METHOD, DEFAULT and LOCK are kept
# until its terms are resolved (_output_method, _default).
_STATEMENTS = {"FUZZIFY": ("TERM", "RANGE", "ENABLED"),
               "DEFUZZIFY": ("TERM", "RANGE", "ENABLED", "METHOD", "DEFAULT", "LOCK", "ACCU"),
               "RULEBLOCK": ("AND", "OR", "ACT", "ACCU", "ENABLED", "RULE")}
_KEPT = ("METHOD", "DEFAULT", "LOCK")


def _parse(text: str, clamp_inputs: bool, block: str | None = None, dialect: str = "fuzzylite",
           values: dict[str, float] | None = None, reader: str = "loads_fcl") -> FIS:
    jfl = dialect == "jfuzzylogic"
    lines = ex.lines_of(text, "FCL", FclParseError)
    last = max(1, len(lines) - (lines[-1] == ""))
    fb = _chosen(_function_blocks(_statements(_uncomment(lines), jfl), last), block, last)
    ins, outs = _variables_declared(fb)
    value = _Values(dict(values or {}), set(ins) | set(outs), reader)
    rule_blocks, accu = _variable_blocks(fb.blocks, ins, outs, value, dialect)
    _parameter_inputs(fb, value, ins, outs, rule_blocks)
    for v in outs.values():
        for t in v.terms:
            if t.function is not None:
                t.mf = _function_mf(t, list(ins))
    methods, defaults = [], []
    for v in outs.values():  # the method (jFuzzyLogic's default COG), DEFAULT, then the range
        methods.append(_output_method(v, jfl))
        defaults.append(_default(v, jfl))
        if v.range is None:
            v.range = _output_universe(v, methods[-1][0], defaults[-1][0])
    for v in ins.values():
        if v.range is None:
            if not v.terms:
                raise FclParseError(f"input '{v.name}' has no terms and no RANGE: fpid needs its range (RANGE := "
                                    "(lo .. hi) after its declaration or in a FUZZIFY block)", v.block or v.line)
            v.range = _terms_universe(v, "FUZZIFY")
    ops: dict[str, list[tuple[str, int]]] = {"AND": [], "OR": [], "ACT": []}
    rules_text: list[tuple[str, int]] = []
    for b in rule_blocks:
        block_ops, block_accu, block_rules = _rule_block(b, dialect)
        for key, item in block_ops.items():
            ops[key].append(item)
        accu += block_accu
        rules_text += block_rules
    return _system(fb, ins, outs, methods, defaults, ops, accu, rules_text, clamp_inputs, jfl)


def _variables_declared(fb: _FunctionBlock) -> tuple[dict[str, _Var], dict[str, _Var]]:
    """The inputs and outputs the VAR blocks declare; a block without either, or with more terms or rules than
    the limits, is refused."""
    declared = _declarations(fb.blocks)
    ins, outs = declared["VAR_INPUT"], declared["VAR_OUTPUT"]
    if not ins:
        raise FclParseError(f"FUNCTION_BLOCK '{fb.name}' has no VAR_INPUT variables", fb.line)
    if not outs:
        raise FclParseError(f"FUNCTION_BLOCK '{fb.name}' has no VAR_OUTPUT variables: an fpid system needs an output",
                            fb.line)
    for key, limit, what in (("TERM", "mfs", "the number of terms"), ("RULE", "rules", "the number of rules")):
        count = sum(1 for b in fb.blocks for k, _, _ in b.statements if k == key)
        ex.check_count(limit, count, fb.line, what, FclParseError)
    return ins, outs


def _variable_blocks(blocks: list[_Block], ins: dict[str, _Var], outs: dict[str, _Var], value: _Values,
                     dialect: str) -> tuple[list[_Block], list[tuple[str, int]]]:
    """Each FUZZIFY / DEFUZZIFY block's statements onto its variable; the RULEBLOCKs (for _rule_block) and the
    ACCUs given in DEFUZZIFY blocks."""
    rule_blocks, accu = [], []
    for b in blocks:
        if b.kind == "RULEBLOCK":
            rule_blocks.append(b)
        if b.kind not in _VAR_OF_BLOCK:
            continue
        table = ins if b.kind == "FUZZIFY" else outs
        if b.name not in table:
            raise FclParseError(f"{b.kind} '{b.name}': no such variable in {_VAR_OF_BLOCK[b.kind]}", b.line)
        v = table[b.name]
        if v.block:
            raise FclParseError(f"a second {b.kind} '{b.name}' (the first at line {v.block})", b.line)
        v.block = b.line
        for key, rest, n in b.statements:
            if key not in _STATEMENTS[b.kind]:
                raise FclParseError(f"unexpected {key!r} in {b.kind} '{b.name}'", n)
            if key == "TERM":
                v.terms.append(_term(rest, n, len(ins), b.kind == "DEFUZZIFY", value, dialect))
            elif key == "RANGE":
                if v.range is not None:
                    raise FclParseError(f"a second RANGE for '{b.name}'", n)
                v.range = _range(rest, n)
            elif key == "ENABLED":
                _enabled(rest, n, f"{b.kind} '{b.name}'")
            elif key in _KEPT:
                if key in v.extra:
                    raise FclParseError(f"a second {key} (the first at line {v.extra[key][1]})", n)
                v.extra[key] = (rest, n)
            else:  # ACCU
                accu.append(_operator(rest, n, key, tnorm=False, dialect=dialect))
    return rule_blocks, accu


def _parameter_inputs(fb: _FunctionBlock, value: _Values, ins: dict[str, _Var], outs: dict[str, _Var],
                      rule_blocks: list[_Block]) -> None:
    """Variables that only set parameters (given in ``values``, no FUZZIFY, read by no rule or FUNCTION) are
    jFuzzyLogic inputs of the run, not of the fpid system: taken out of ``ins``. One a rule reads would need its
    sets to move: refused."""
    rule_lines = [(rest.partition(":")[2], n) for b in rule_blocks for key, rest, n in b.statements if key == "RULE"]
    for var_name in value.values:
        if var_name not in value.used:
            raise FclParseError(f"values names {var_name!r}, which no term of FUNCTION_BLOCK '{fb.name}' reads",
                                fb.line)
        if var_name in outs:
            raise FclParseError(f"values names output '{var_name}': jFuzzyLogic reads an output's previous result "
                                "there, which fpid's sets (fixed parameters) cannot follow", value.used[var_name])
        v = ins[var_name]
        reading = [n for body, n in rule_lines if re.search(rf"(?i)(?<![\w.]){re.escape(var_name)}\s+IS\b", body)]
        if v.block or reading:
            where = f"FUZZIFY at line {v.block}" if v.block else f"a rule at line {reading[0]}"
            raise FclParseError(f"input '{var_name}' sets a term's parameter (line {value.used[var_name]}) and is also "
                                f"read by {where}: an fpid set cannot follow an input", value.used[var_name])
        del ins[var_name]
    if not ins:
        raise FclParseError(f"FUNCTION_BLOCK '{fb.name}' has no VAR_INPUT left once the values are set", fb.line)


def _output_method(v: _Var, jfl: bool) -> tuple[str, int]:
    """An output's METHOD (without one, jFuzzyLogic's COG; fuzzylite has none), checked against its terms and
    its LOCK."""
    if not v.block:
        raise FclParseError(f"variable '{v.name}' has no DEFUZZIFY block", v.line)
    if not v.terms:
        raise FclParseError(f"DEFUZZIFY '{v.name}' has no TERM", v.block)
    method = ("centroid", v.block)
    if "METHOD" in v.extra:
        rest, n = v.extra["METHOD"]
        if jfl and _assigned(rest, n, "METHOD", ":").upper() == "COA":
            raise FclParseError("METHOD : COA: jFuzzyLogic's centre of area (its two sums walking in from the "
                                "ends) is none of fpid's methods", n)
        method = _keyword(rest, n, "METHOD", _JFL_METHODS if jfl else METHODS)
    sugeno = method[0] in ("wtaver", "wtsum")
    for t in v.terms:
        # fuzzylite reads sets under COGS as Tsukamoto terms (the core checks they are monotonic ones).
        if t.discrete != sugeno and (jfl or t.discrete):
            kind = "a singleton or FUNCTION" if t.discrete else "a set"
            raise FclParseError(f"term '{t.name}' is {kind}, and METHOD is "
                                f"{_METHOD_KEYWORD.get(method[0], method[0])}: "
                                + ("COGS / COGF take singletons and FUNCTIONs" if sugeno else
                                   "COG, COA, MM, LM, RM take sets; singletons need COGS (without METHOD, "
                                   "jFuzzyLogic takes COG and cannot evaluate them either)"), t.line)
    if "LOCK" in v.extra:
        rest, n = v.extra["LOCK"]
        words = {w.strip() for w in _assigned(rest, n, "LOCK", ":").upper().split("|")}
        if not jfl and "PREVIOUS" in words:  # fuzzylite's lock-previous
            words.discard("PREVIOUS")
            v.lock_previous = True
        if words - {"RANGE"}:
            raise FclParseError(f"LOCK : {' | '.join(sorted(words))}: fpid reads " + (
                "RANGE in jFuzzyLogic's dialect" if jfl else "fuzzylite's PREVIOUS and RANGE"), n)
        if words and sugeno:
            raise FclParseError("LOCK : RANGE clips a Sugeno output to its range; fpid does not clip outputs", n)
    return method


def _default(v: _Var, jfl: bool) -> tuple[float, int]:
    """An output's DEFAULT (NaN without one). fuzzylite's ``value | NC`` locks the previous output
    (lock-previous); jFuzzyLogic's ``NC`` reads as no DEFAULT (it keeps its previous output where no rule
    fires, as without one)."""
    rest, n = v.extra.get("DEFAULT", ("nan", v.block))
    raw_default = _assigned(rest, n, "DEFAULT", ":=") if "DEFAULT" in v.extra else rest
    val, _, nc = raw_default.partition("|")
    if jfl and val.strip().upper() == "NC":  # jFuzzyLogic keeps the previous output, as without DEFAULT
        val = "nan"
    if not jfl and nc.strip().upper() == "NC":  # fuzzylite's lock-previous
        v.lock_previous = True
    elif nc.strip() or val.strip().upper() == "NC":
        raise FclParseError(f"DEFAULT := {raw_default}: " + ("jFuzzyLogic's dialect takes a number or NC ("
                            "fuzzylite's 'value | NC', lock-previous, is read in fuzzylite's dialect)" if jfl else
                            "fuzzylite's dialect takes 'value' or 'value | NC' (lock-previous)"), n)
    return ex.number(val, n, "DEFAULT", FclParseError, nan=True), n


def _output_universe(v: _Var, method: str, default: float) -> tuple[float, float]:
    """jFuzzyLogic's universe of an output without RANGE: its constants' span under COGS (else the DEFAULT, else
    0), its sets' otherwise."""
    if method not in ("wtaver", "wtsum"):
        return _terms_universe(v, "DEFUZZIFY")
    spans = [t.resolved.params[0] for t in v.terms if t.resolved.type == "constant"]
    spans = spans or ([] if math.isnan(default) else [default]) or [0.0]
    return min(spans), max(spans)


def _rule_block(b: _Block, dialect: str) -> tuple[dict[str, tuple[str, int]], list[tuple[str, int]],
                                                  list[tuple[str, int]]]:
    """A RULEBLOCK's operators (AND, OR, ACT; one of AND / OR given alone, its pair for the other), its ACCUs
    (jFuzzyLogic's default SUM where it has rules) and its rules' texts, as fpid's rule parser reads them."""
    jfl = dialect == "jfuzzylogic"
    block_ops: dict[str, tuple[str, int]] = {}
    block_accu: list[tuple[str, int]] = []
    rules_text: list[tuple[str, int]] = []
    first_rule = 0
    for key, rest, n in b.statements:
        if key not in _STATEMENTS["RULEBLOCK"]:
            raise FclParseError(f"unexpected {key!r} in RULEBLOCK '{b.name}'", n)
        if key in ("AND", "OR", "ACT"):
            if jfl and key != "ACT" and first_rule:
                raise FclParseError(f"{key} after a RULE (line {first_rule}): jFuzzyLogic takes AND and OR "
                                    "before the rules only", n)
            block_ops[key] = _operator(rest, n, key, tnorm=key != "OR", dialect=dialect)
            if jfl and key != "ACT":  # the last of AND / OR sets both
                other = "OR" if key == "AND" else "AND"
                block_ops[other] = (_PAIR[block_ops[key][0]], n)
        elif key == "ACCU":
            block_accu.append(_operator(rest, n, key, tnorm=False, dialect=dialect))
        elif key == "ENABLED":
            _enabled(rest, n, f"RULEBLOCK '{b.name}'")
        else:  # RULE
            rules_text += [(part, n) for part in _rule_text(rest, n, jfl)]
            first_rule = first_rule or n
    for key in ("AND", "OR"):  # one given alone: the other is its pair
        other = "OR" if key == "AND" else "AND"
        if key in block_ops and other not in block_ops and block_ops[key][0] in _PAIR:
            block_ops[other] = (_PAIR[block_ops[key][0]], block_ops[key][1])
    if jfl and not block_accu and any(k == "RULE" for k, _, _ in b.statements):
        block_accu.append(("sum", b.line))  # jFuzzyLogic's default, per rule block
    return block_ops, block_accu, rules_text


def _rule_text(rest: str, n: int, jfl: bool) -> list[str]:
    """A RULE statement's body as fpid's rule parser reads it: jFuzzyLogic's ',' between conclusions as 'and',
    its NOT before one proposition as the proposition's NOT, and (its dialect) a rule concluding one output
    twice as several (_conclusions_apart)."""
    label, colon, body = rest.partition(":")
    if not colon:
        raise FclParseError(f"expected 'RULE n : IF ... THEN ...', got RULE {rest!r}", n)
    then = re.search(r"(?i)\bTHEN\b", body)
    if then:  # jFuzzyLogic joins conclusions with ',': 'THEN a IS x, b IS y'
        body = body[:then.end()] + re.sub(r"\s*,\s*", " and ", body[then.end():])
    # jFuzzyLogic's NOT before one proposition, 'NOT x IS a' or 'NOT (x IS a)': fpid's 'x IS NOT a'.
    body = _NOT_BEFORE.sub(lambda m: f"{m['var'] or m['var2']} IS NOT {m['term'] or m['term2']}", body)
    if not jfl and re.search(r"(?i)(?<!\bIS)\s+NOT\s*\(|^\s*IF\s+NOT\s*\(", body):
        raise FclParseError(f"rule {body.strip()!r}: NOT of a parenthesis of several propositions has no "
                            "fuzzylite rule (its NOT is a hedge on one proposition: x IS NOT a); jFuzzyLogic's dialect reads it", n)
    return _conclusions_apart(body) if jfl else [body]


def _one(items: list[tuple[str, int]], what: str) -> tuple[str, int] | None:
    """The one operator ``items`` give (with its line), or None; two that differ are refused."""
    for item, n in items[1:]:
        if item != items[0][0]:
            raise FclParseError(f"{what} {item!r} differs from {items[0][0]!r} (line {items[0][1]}); fpid has "
                                f"one {what} for the whole system", n)
    return items[0] if items else None


def _variable(v: _Var, defuzz: str | None = None) -> Variable:
    assert v.range is not None  # given, or the universe of the terms
    return Variable(v.name, v.range, tuple(t.resolved for t in v.terms), defuzz, lock_previous=v.lock_previous)


def _system(fb: _FunctionBlock, ins: dict[str, _Var], outs: dict[str, _Var], methods: list[tuple[str, int]],
            defaults: list[tuple[float, int]], ops: dict[str, list[tuple[str, int]]], accu: list[tuple[str, int]],
            rules_text: list[tuple[str, int]], clamp_inputs: bool, jfl: bool) -> FIS:
    """The FIS of what was read: one operator of each kind for the system, the rules parsed, jFuzzyLogic's COGS
    accumulation where it differs (_accumulated_singletons), validated with each part's line."""
    kind, default_method, own = ex.output_methods([m for m, _ in methods])
    inputs = [_variable(v) for v in ins.values()]
    outputs = [_variable(v, d) for v, d in zip(outs.values(), own)]
    method = (default_method, methods[[m for m, _ in methods].index(default_method)][1])
    chosen = {"and_method": _one(ops["AND"], "AND"), "or_method": _one(ops["OR"], "OR"),
              "imp_method": _one(ops["ACT"], "ACT"), "agg_method": _one(accu, "ACCU") or ("sum", fb.line)}
    given = {k: v for k, v in chosen.items() if v is not None}
    rules = [ex.parse_rule(t, n, inputs, outputs, FclParseError, "left" if jfl else "fuzzylite") for t, n in rules_text]
    # Neither AND nor OR given: MIN and MAX, in both tools. One given without a pair: a rule with the other
    # connective has no operator (fuzzylite cannot evaluate it), and fpid does not guess one.
    unpaired = [] if not ops["AND"] and not ops["OR"] else [k for k in ("AND", "OR") if not ops[k]]
    for rule, (_, n) in zip(rules, rules_text):
        for key in (k for k in unpaired if ex.joins(rule, k.lower())):
            other = "OR" if key == "AND" else "AND"
            raise FclParseError(f"the rule joins terms with {key}, and no rule block gives {key}; {other} : "
                                f"{_OPERATOR_KEYWORD[ops[other][0][0]]} (line {ops[other][0][1]}) has no pair in "
                                f"jFuzzyLogic's table: name one ({key} : ...)", n)
    if jfl and any(m in WEIGHTED_DEFUZZ for m, _ in methods):
        rules, outputs = _accumulated_singletons(rules, outputs, default_method, chosen["agg_method"])
        if all(v.defuzz == "jfl_cogs" for v in outputs):  # the system's method, as one method for all is
            outputs, method = [replace(v, defuzz=None) for v in outputs], ("jfl_cogs", method[1])
    no_fire = ex.no_fire(defaults, outputs, FclParseError, "DEFAULT")
    try:
        fis = FIS(fb.name, kind, defuzz=method[0], inputs=inputs, outputs=outputs,
                  rules=rules, no_fire_value=no_fire, clamp_inputs=clamp_inputs, **{k: v for k, (v, _) in given.items()})
    except ValueError as e:
        arg = str(e).split(" ", 1)[0]
        raise FclParseError(str(e), given[arg][1] if arg in given else method[1]) from None
    lines_of = {"inputs": [(v.block or v.line, [t.line for t in v.terms]) for v in ins.values()],
                "outputs": [(v.block, [t.line for t in v.terms]) for v in outs.values()]}
    return ex.validated(fis, lines_of, [n for _, n in rules_text], FclParseError)


def _terms_universe(v: _Var, kind: str) -> tuple[float, float]:
    """jFuzzyLogic's universe of a variable without RANGE: from the smallest to the largest of its terms'."""
    spans = []
    for t in v.terms:
        u = _universe(t.resolved)
        if u is None:
            raise FclParseError(f"{kind} '{v.name}' has no RANGE, and term '{t.name}' ({t.resolved.type}) is no jFuzzyLogic "
                                "shape to take a universe from: give RANGE := (lo .. hi)", t.line)
        spans.append(u)
    lo, hi = min(u[0] for u in spans), max(u[1] for u in spans)
    if not lo < hi:
        raise FclParseError(f"{kind} '{v.name}' has no RANGE, and its terms span only [{ex.fmt(lo)}, {ex.fmt(hi)}]: "
                            "give RANGE := (lo .. hi)", v.block)
    return lo, hi


def _conclusions_apart(body: str) -> list[str]:
    """A jFuzzyLogic rule concluding one output more than once (``THEN v IS a, v IS b``) implies each of those
    sets, in order; an fpid rule has one set per output, so such a rule reads as several with its antecedent and
    weight: the k-th concludes each output's k-th conclusion (the aggregation meets them in jFuzzyLogic's order)."""
    m = re.fullmatch(r"(?is)(.*?\bTHEN\s+)(.*?)(\s+WITH\s+\S+\s*)?", body.strip())
    if m is None:
        return [body]
    conclusions = re.split(r"(?i)\s+AND\s+", m[2].strip())
    layers: list[list[str]] = []
    seen: dict[str, int] = {}
    for c in conclusions:
        var = c.split()[0] if c.split() else ""
        k = seen.get(var, 0)
        seen[var] = k + 1
        if k == len(layers):
            layers.append([])
        layers[k].append(c)
    if len(layers) == 1:
        return [body]
    return [f"{m[1]}{' and '.join(layer)}{m[3] or ''}" for layer in layers]


def _value_key(mf: MembershipFunction) -> object:
    """What a Takagi-Sugeno term computes, so that terms of equal values compare equal: a constant (or a linear
    term without coefficients) by its value, a linear term by its coefficients, anything else by its name."""
    if mf.type == "constant" or (mf.type == "linear" and not any(mf.params[:-1])):
        return ("value", mf.params[-1])
    if mf.type == "linear":
        return ("linear", tuple(mf.params))
    return ("name", mf.name)


def _accumulated_singletons(rules: list, outputs: list[Variable], default: str,
                            agg: tuple[str, int] | None) -> tuple[list, list[Variable]]:
    """jFuzzyLogic's COGS accumulates (ACCU) each singleton value's activations before the average: the same as
    fpid's rule-by-rule weighted average under SUM, or when no two rules conclude singletons at one value (read
    as ``wtaver``); otherwise the output takes ``jfl_cogs`` (each term accumulated by agg_method), the rules
    concluding one value (one constant, or one linear FUNCTION: jFuzzyLogic merges them at every input) naming
    its first term. (Different linear FUNCTIONs that happen to take one value are merged by jFuzzyLogic too, on
    a set of inputs of measure zero: left as it is.) A formula that is not linear may meet another on a whole
    region: such an output concluded by two rules or more is refused."""
    if agg is None or agg[0] == "sum":
        return rules, outputs
    for o, v in enumerate(outputs):
        if (v.defuzz or default) not in WEIGHTED_DEFUZZ:
            continue
        first: dict[object, int] = {}  # what a term computes -> the first term computing it
        keys = [_value_key(mf) for mf in v.mfs]
        for m, key in enumerate(keys, start=1):
            first.setdefault(key, m)
        at = [first[key] for key in keys]
        concluded = [at[abs(int(r.consequent[o])) - 1] for r in rules if r.consequent[o]]
        formulas = [mf.name for mf in v.mfs if mf.type == "functionmf"]
        if formulas and len(concluded) > 1:
            accu = _OPERATOR_KEYWORD.get(agg[0], agg[0]).upper()
            raise FclParseError(f"output '{v.name}': FUNCTION '{formulas[0]}' is not linear, and ACCU is {accu}, not "
                                "SUM: jFuzzyLogic's COGS accumulates the terms that take one value at the inputs, which fpid cannot tell for a formula "
                                "(ABS(a) and a meet wherever a >= 0); under SUM (jFuzzyLogic's default) it reads",
                                agg[1])
        if len(set(concluded)) == len(concluded):
            continue
        outputs[o] = replace(v, defuzz="jfl_cogs")
        rules = [r if not r.consequent[o] else
                 replace(r, consequent=tuple(c if k != o else (1 if c > 0 else -1) * at[abs(int(c)) - 1]
                                             for k, c in enumerate(r.consequent)))
                 for r in rules]
    return rules, outputs


def _sets(text: str, block: str | None = None, dialect: str = "jfuzzylogic",
          values: dict[str, float] | None = None) -> dict[str, list[tuple[str, MembershipFunction | str]]]:
    """Each FUZZIFY / DEFUZZIFY variable's terms as read, (name, set or the refusal's message), also of a block
    that is no fpid system (jFuzzyLogic's membership demos have no output): for tools/jfuzzylogic_corpus.py,
    which checks them against jFuzzyLogic's membership tables."""
    clamp, block, dialect, values = _options(False, block, dialect, values)
    lines = ex.lines_of(text, "FCL", FclParseError)
    last = max(1, len(lines) - (lines[-1] == ""))
    fb = _chosen(_function_blocks(_statements(_uncomment(lines), dialect == "jfuzzylogic"), last), block, last)
    declared = _declarations(fb.blocks)
    value = _Values(values, {v for d in declared.values() for v in d}, "loads_fcl")
    out: dict[str, list[tuple[str, MembershipFunction | str]]] = {}
    for b in fb.blocks:
        if b.kind in ("FUZZIFY", "DEFUZZIFY"):
            for key, rest, n in b.statements:
                if key == "TERM":
                    try:
                        t = _term(rest, n, len(declared["VAR_INPUT"]), b.kind == "DEFUZZIFY", value, dialect)
                        out.setdefault(b.name, []).append((t.name, t.mf if t.mf is not None else "a FUNCTION"))
                    except FclParseError as e:
                        out.setdefault(b.name, []).append((rest.partition(":=")[0].strip(), str(e)))
    return out


def function_blocks(text: str, dialect: str = "fuzzylite") -> tuple[str, ...]:
    """The names of the ``FUNCTION_BLOCK`` s in FCL ``text``, in file order (pass one to ``block=``)."""
    if not isinstance(text, str):
        raise TypeError(f"text must be a str, got {type(text).__name__}")
    _options(False, None, dialect, None)
    lines = ex.lines_of(text, "FCL", FclParseError)
    last = max(1, len(lines) - (lines[-1] == ""))
    return tuple(fb.name for fb in _function_blocks(_statements(_uncomment(lines), dialect == "jfuzzylogic"), last))


def _options(clamp_inputs: object, block: object, dialect: object,
             values: object) -> tuple[bool, str | None, str, dict[str, float]]:
    if not isinstance(clamp_inputs, bool):
        raise TypeError(f"clamp_inputs must be True or False, got {clamp_inputs!r}")
    if block is not None and not isinstance(block, str):
        raise TypeError(f"block must be a FUNCTION_BLOCK name or None, got {block!r}")
    if not isinstance(dialect, str) or dialect not in DIALECTS:
        raise ValueError(f"dialect must be one of {', '.join(DIALECTS)}; got {dialect!r}")
    if values is None:
        return clamp_inputs, block, dialect, {}
    if not isinstance(values, dict):
        raise TypeError(f"values must be a dict of variable name -> number, got {type(values).__name__}")
    out = {}
    for k, v in values.items():
        if not isinstance(k, str) or isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ValueError(f"values must map variable names to finite numbers, got {k!r}: {v!r}")
        out[k] = float(v)
    return clamp_inputs, block, dialect, out


def loads_fcl(text: str, *, clamp_inputs: bool = False, block: str | None = None, dialect: str = "fuzzylite",
              values: dict[str, float] | None = None) -> FIS:
    """Parse the text of an FCL file (see the module notes).

    Parameters
    ----------
    text : str
    clamp_inputs : bool, optional
        Passed to :class:`FIS` (FCL cannot say it). Default False.
    block : str, optional
        The ``FUNCTION_BLOCK`` to read; None (default) reads the only one and refuses a file with several,
        naming them (as jFuzzyLogic's default block does).
    dialect : {"fuzzylite", "jfuzzylogic"}, optional
        Whose meaning to take where fuzzylite 6 and jFuzzyLogic read the same text differently (the module
        notes): ``"fuzzylite"`` (default) or ``"jfuzzylogic"``.
    values : dict, optional
        The values of the variables that jFuzzyLogic terms take as parameters (``TERM good := (lo, 0)
        (mid, 1) (hi, 0);``); an input that only sets parameters is then no input of the system.

    Raises
    ------
    FclParseError
        If the text is not valid FCL or fpid cannot evaluate it; ``line`` is 1-based.
    """
    if not isinstance(text, str):
        raise TypeError(f"text must be a str, got {type(text).__name__}")
    return _parse(text, *_options(clamp_inputs, block, dialect, values), reader="loads_fcl")


def read_fcl(path: str | os.PathLike, *, clamp_inputs: bool = False, block: str | None = None,
             dialect: str = "fuzzylite", values: dict[str, float] | None = None) -> FIS:
    """Read an FCL file (a regular file, at most the ``fis_bytes`` limit); errors name the file and line.
    The options as in :func:`loads_fcl`."""
    options = _options(clamp_inputs, block, dialect, values)
    return ex.read_file(path, "FCL file", lambda text: _parse(text, *options, reader="read_fcl"), FclParseError)


def _term_text(mf: MembershipFunction, ramp: bool = False) -> str:
    if mf.type == "functionmf":  # fuzzylite's dialect (jFuzzyLogic's FUNCTION is another grammar)
        return f"Function {mf.expression}"
    p = mf.params
    if mf.type == "trimf" and p[0] < p[1] < p[2]:
        return f"({ex.fmt(p[0])}, 0) ({ex.fmt(p[1])}, 1) ({ex.fmt(p[2])}, 0)"
    if mf.type == "trapmf" and p[0] < p[1] <= p[2] < p[3]:
        return f"({ex.fmt(p[0])}, 0) ({ex.fmt(p[1])}, 1) ({ex.fmt(p[2])}, 1) ({ex.fmt(p[3])}, 0)"
    if mf.type == "pwlmf" and not ramp:
        return " ".join(f"({ex.fmt(x)}, {ex.fmt(y)})" for x, y in zip(p[0::2], p[1::2]))
    if mf.type == "constant":
        return ex.fmt(p[0])
    cls, params = ex.term_text(mf, ramp)
    return f"{cls} {' '.join(ex.fmt(x) for x in params)}"


def dumps_fcl(fis: FIS) -> str:
    """The FCL text of ``fis`` (see the module notes for the layout and what is refused).

    Raises
    ------
    ValueError
        If the system is invalid or FCL cannot express it.
    """
    refuse_type2(fis, "FCL (IEC 61131-7)")
    if not isinstance(fis, FIS):
        raise TypeError(f"fis must be a FIS, got {type(fis).__name__}")
    fis.validate()
    if not re.fullmatch(r"[^\s;#]*", fis.name) or "(*" in fis.name or "//" in fis.name:
        raise ValueError(f"FIS name {fis.name!r} cannot be written to FCL: it holds a space, ';', '#' or a comment")
    keywords = [ex.defuzz_keyword(d, _METHOD_KEYWORD, "FCL") for d in fis.output_defuzz]
    for v in fis.outputs:
        if v.samples is not None:
            raise ValueError(f"output '{v.name}' has its own samples ({v.samples}), which FCL cannot say (fuzzylite "
                             "reads every COG at 100 samples): write FLL, which holds a resolution per output")
    out = [f"FUNCTION_BLOCK {fis.name}".rstrip(), ""]
    for kind, vars_ in (("VAR_INPUT", fis.inputs), ("VAR_OUTPUT", fis.outputs)):
        out.append(kind)
        out += [f"    {ex.writable_name(v.name, 'variable name', 'FCL')} : REAL;" for v in vars_]
        out += ["END_VAR", ""]

    def terms(v: Variable, ramp: bool = False) -> None:
        out.append(f"    RANGE := ({ex.fmt(v.range[0])} .. {ex.fmt(v.range[1])});")
        out.extend(f"    TERM {ex.writable_name(mf.name, 'term name', 'FCL')} := {_term_text(mf, ramp)};" for mf in v.mfs)

    for v in fis.inputs:
        out.append(f"FUZZIFY {v.name}")
        terms(v)
        out += ["END_FUZZIFY", ""]
    for v, default, method, d in zip(fis.outputs, ex.defaults(fis), keywords, fis.output_defuzz):
        out.append(f"DEFUZZIFY {v.name}")
        terms(v, ramp=d in WEIGHTED_DEFUZZ and ex.weighted_kind(v) == "Tsukamoto")
        out.append(f"    METHOD : {method};")
        out.append(f"    ACCU : {_OPERATOR_KEYWORD[fis.agg_method]};")
        out += [f"    DEFAULT := {ex.fmt(default)}{' | NC' if v.lock_previous else ''};", "END_DEFUZZIFY", ""]
    out += ["RULEBLOCK rules", f"    AND : {_OPERATOR_KEYWORD[fis.and_method]};",
            f"    OR : {_OPERATOR_KEYWORD[fis.or_method]};", f"    ACT : {_OPERATOR_KEYWORD[fis.imp_method]};"]
    out += [f"    RULE {k} : {ex.rule_text(fis, r, negation=True)};" for k, r in enumerate(fis.rules, start=1)]
    out += ["END_RULEBLOCK", "", "END_FUNCTION_BLOCK"]
    return "\n".join(out) + "\n"


def write_fcl(fis: FIS, path: str | os.PathLike) -> Path:
    """Write :func:`dumps_fcl` of ``fis`` to ``path`` atomically (as :func:`write_fis`); returns the path."""
    return atomic_write(path, dumps_fcl(fis).encode("utf-8"))
