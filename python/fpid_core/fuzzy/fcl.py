"""IEC 61131-7 FCL (Fuzzy Control Language): read and write.

A ``FUNCTION_BLOCK`` declares its inputs and outputs (``VAR_INPUT`` / ``VAR_OUTPUT``, type ``REAL``), a
``FUZZIFY`` block per input and a ``DEFUZZIFY`` block per output (``TERM name := ...;``, ``RANGE := (lo ..
hi);``, and for outputs ``METHOD``, ``ACCU``, ``DEFAULT``) and ``RULEBLOCK`` s (``AND``, ``OR``, ``ACT``,
``ACCU``, ``RULE n : IF ... THEN ... WITH w;``). Keywords in any letter case; ``(* *)`` comments, and ``//``
and ``#`` line comments as jFuzzyLogic and fuzzylite write them; one or more statements per line, each ended
by ``;`` or by the line's end (fuzzylite ends rules so).

Terms: the standard's point lists ``(x, mu) (x, mu) ...`` (read as trimf / trapmf when exactly a triangle or
a trapezoid, else as fpid's piecewise-linear ``pwlmf``); a number alone, a singleton: fpid's Sugeno
``constant`` (with ``METHOD : COGS`` fuzzylite evaluates it as a Takagi-Sugeno term, rule by rule, and so does
fpid; jFuzzyLogic accumulates singletons per term first, which differs when two rules conclude the same term);
the shapes jFuzzyLogic names (``trian a b c``, ``trape a b c d``, ``gauss mean sigma``, ``gbell a b mean``,
``sigm gain centre``) and fuzzylite's class names (``Triangle``, ``Gaussian``, ... as in FLL).

The writer writes trimf, trapmf and pwlmf as point lists, other shapes under fuzzylite's class names (the
standard has no such shapes), ``ACCU`` inside ``DEFUZZIFY`` (where fuzzylite 6 reads it; the reader takes it
in either block) and rules with lower-case keywords (fuzzylite reads no other). It refuses what FCL cannot say:
negated consequents, names that are not identifiers. ``clamp_inputs`` is not stored, as in ``.fis`` (FCL has
no way to clip inputs; FLL has, ``lock-range``): the reader takes it as an argument.

Meaning, as in FLL (:mod:`fpid_core.fuzzy.fll`): ``DEFAULT := nan`` and a missing DEFAULT read as fpid's
no-fire value (the middle of the range), ``NC`` (keep the previous value) is refused; fuzzylite's COG samples
100 cell midpoints (``evaluate(X, samples=100, sampling="midpoint")``). ``COA``, ``MM``, ``LM`` and ``RM`` are
fuzzylite's Bisector, MeanOfMaximum, SmallestOfMaximum and LargestOfMaximum (left- and right-most maximum, as
the standard names them): fpid's ``fl_bisector``, ``fl_mom``, ``fl_som``, ``fl_lom``; the writer refuses
MATLAB's ``bisector``, ``mom``, ``som``, ``lom``, which FCL cannot say (docs/fuzzy.md, "Defuzzification").
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass, field
from pathlib import Path

from .._io import atomic_write
from . import _exchange as ex
from .fis import FIS, MembershipFunction, Variable
from .fis_io import FisParseError
from .membership import by_column
from .type2 import refuse_type2

__all__ = ["FclParseError", "dumps_fcl", "loads_fcl", "read_fcl", "write_fcl"]


class FclParseError(FisParseError):
    """A malformed or inexpressible FCL file; the message names the line (attributes as FisParseError)."""


# FCL keywords <-> fpid's operator names (IEC 61131-7's MIN, PROD, BDIF, MAX, ASUM, BSUM, NSUM and fuzzylite's
# further ones), read in any letter case; where two keywords name one operator the writer takes the first.
# 'sum' (MATLAB's unbounded sum) has no keyword in the standard or in fuzzylite, which writes and reads its class
# name UnboundedSum; jFuzzyLogic's SUM and PROBOR are read too.
OPERATORS = {
    "MIN": "min",
    "PROD": "prod",
    "BDIF": "bounded_difference",
    "DPROD": "drastic_product",
    "EPROD": "einstein_product",
    "HPROD": "hamacher_product",
    "NMIN": "nilpotent_minimum",
    "MAX": "max",
    "ASUM": "probor",
    "PROBOR": "probor",
    "BSUM": "bounded_sum",
    "DSUM": "drastic_sum",
    "ESUM": "einstein_sum",
    "HSUM": "hamacher_sum",
    "NMAX": "nilpotent_maximum",
    "NSUM": "normalized_sum",
    "UnboundedSum": "sum",
    "SUM": "sum",
}
_OPERATOR_KEYWORD = {v: k for k, v in reversed(OPERATORS.items())} | {"unbounded_sum": "UnboundedSum"}
_OPERATOR_UPPER = {k.upper(): v for k, v in OPERATORS.items()}
_TNORMS = ("MIN", "PROD", "BDIF", "DPROD", "EPROD", "HPROD", "NMIN")
METHODS = {"COG": "centroid", "COA": "fl_bisector", "LM": "fl_som", "RM": "fl_lom", "MM": "fl_mom", "COGS": "wtaver",
           "COGSS": "wtsum"}
_METHOD_KEYWORD = {v: k for k, v in METHODS.items()}
# jFuzzyLogic's shape names -> (fpid type, permutation as in _exchange.TERM_CLASSES): the registry's column.
SHAPES = {s: (t, perm) for s, (t, perm) in by_column("jfuzzylogic").items() if perm is not None}
_FUZZYLITE_CLASSES = set(ex.TERM_CLASSES) | {"Rectangle", "Ramp", "Linear", "Discrete", "Activated", "Aggregated",
                                             "Binary", "Concave", "Cosine", "Function", "Spike"}
_BLOCKS = {"VAR_INPUT": "END_VAR", "VAR_OUTPUT": "END_VAR", "FUZZIFY": "END_FUZZIFY",
           "DEFUZZIFY": "END_DEFUZZIFY", "RULEBLOCK": "END_RULEBLOCK"}
_POINT = re.compile(r"\(\s*([^,()\s]+)\s*,\s*([^,()\s]+)\s*\)")
_RANGE = re.compile(r"\(\s*(\S+?)\s*\.\.\s*(\S+?)\s*\)")


@dataclass
class _Block:
    kind: str
    name: str
    line: int
    statements: list[tuple[str, str, int]] = field(default_factory=list)  # (KEYWORD, rest, line)
    raw: list[str] = field(default_factory=list)  # each statement as written


def _uncomment(lines: list[str]) -> list[str]:
    """Lines with ``(* ... *)`` (across lines too), ``//`` and ``#`` comments blanked; numbering kept."""
    out, open_at = [], 0
    in_comment = False
    for n, line in enumerate(lines, start=1):
        kept, k = [], 0
        while k < len(line):
            if in_comment:
                end = line.find("*)", k)
                if end < 0:
                    k = len(line)
                    continue
                in_comment, k = False, end + 2
                continue
            starts = [(i, t) for t in ("(*", "//", "#") if (i := line.find(t, k)) >= 0]
            if not starts:
                kept.append(line[k:])
                break
            i, t = min(starts)
            kept.append(line[k:i])
            if t != "(*":
                break
            in_comment, open_at, k = True, n, i + 2
        out.append(" ".join(kept))
    if in_comment:
        raise FclParseError("unterminated comment '(*'", open_at)
    return out


_ALONE = ("VAR_INPUT", "VAR_OUTPUT", "END_VAR", "END_FUZZIFY", "END_DEFUZZIFY", "END_RULEBLOCK", "END_FUNCTION_BLOCK")
_NAMED = ("FUNCTION_BLOCK", "FUZZIFY", "DEFUZZIFY", "RULEBLOCK")


def _statements(lines: list[str]) -> list[tuple[str, str, int, str]]:
    """(KEYWORD, rest, line, statement) per statement: split at ';', at line ends and after the block keywords,
    which take no ';' (``VAR_INPUT x : REAL; END_VAR`` on one line)."""
    out = []
    for n, line in enumerate(lines, start=1):
        for part in line.split(";"):
            part = part.strip()
            while part:
                head = re.match(r"[^\s:]*", part)
                assert head is not None  # the pattern matches the empty string too
                key = head.group(0)
                rest = part[len(key):].strip()
                if key.upper() in _ALONE:
                    out.append((key.upper(), "", n, key))
                    part = rest
                elif key.upper() in _NAMED:
                    name, _, part = rest.partition(" ")
                    out.append((key.upper(), name, n, f"{key} {name}"))
                    part = part.strip()
                else:
                    out.append((key.upper(), rest, n, part))
                    part = ""
    return out


def _blocks(statements: list[tuple[str, str, int, str]], last: int) -> tuple[str, list[_Block]]:
    name, blocks, k = None, [], 0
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
            if name is not None:
                raise FclParseError("a second FUNCTION_BLOCK; fpid reads one per file", n)
            name = rest or "fis"
        elif key == "END_FUNCTION_BLOCK":
            if name is None:
                raise FclParseError("END_FUNCTION_BLOCK without FUNCTION_BLOCK", n)
            k += 1
        elif key in _BLOCKS:
            if name is None:
                raise FclParseError(f"{key} before FUNCTION_BLOCK", n)
            if k:
                raise FclParseError(f"{key} after END_FUNCTION_BLOCK", n)
            current = _Block(key, rest, n)
            blocks.append(current)
        else:
            raise FclParseError(f"unexpected {key!r} outside a block; expected FUNCTION_BLOCK, VAR_INPUT, "
                                "VAR_OUTPUT, FUZZIFY, DEFUZZIFY or RULEBLOCK", n)
    if name is None:
        raise FclParseError("no FUNCTION_BLOCK", last)
    if current is not None:
        raise FclParseError(f"{current.kind} '{current.name}' is not closed by {_BLOCKS[current.kind]}", current.line)
    if not k:
        raise FclParseError("missing END_FUNCTION_BLOCK", last)
    return name, blocks


def _assigned(rest: str, n: int, key: str, op: str) -> str:
    rest = rest.strip()
    if not rest.startswith(op):
        raise FclParseError(f"expected '{key} {op} ...', got {key} {rest!r}", n)
    return rest[len(op):].strip()


def _term(text: str, n: int, n_inputs: int) -> MembershipFunction:
    name, _, value = text.partition(":=")
    name = name.strip()
    if not name or not _ or " " in name:
        raise FclParseError(f"expected 'TERM name := ...', got TERM {text!r}", n)
    value = value.strip()
    if value.startswith("("):
        points = _POINT.findall(value)
        if _POINT.sub("", value).strip():
            raise FclParseError(f"term '{name}': expected points '(x, mu) (x, mu) ...', got {value!r}", n)
        if len(points) < 2:
            raise FclParseError(f"term '{name}': a point list needs two or more points", n)
        xy = [ex.number(t, n, f"point of term '{name}'", FclParseError) for p in points for t in p]
        try:
            return ex.points_mf(name, xy)
        except ValueError as e:
            raise FclParseError(f"term '{name}': {e}", n) from None
    parts = value.split()
    if not parts:
        raise FclParseError(f"term '{name}' has no value", n)
    if len(parts) == 1 and not parts[0][0].isalpha():
        return MembershipFunction(name, "constant", (ex.number(parts[0], n, f"value of term '{name}'", FclParseError),))
    if parts[0] == "Function":  # before its parameters, which are a formula
        raise FclParseError(f"term '{name}': fuzzylite's Function is read from FLL only (fpid's FCL has no formula "
                            "terms)", n)
    if parts[0] in ex.REFUSED:
        ex.term(name, parts[0], [], n_inputs, n, FclParseError)
    shape, args = parts[0], [ex.number(t, n, f"parameter of term '{name}'", FclParseError) for t in parts[1:]]
    if shape.lower() in SHAPES:
        kind, perm = SHAPES[shape.lower()]
        if len(args) != len(perm):
            raise FclParseError(f"term '{name}': {shape} takes {len(perm)} parameters, got {len(args)}", n)
        try:
            return MembershipFunction(name, kind, tuple(args[k] for k in perm))
        except ValueError as e:
            raise FclParseError(f"term '{name}' ({shape}): {e}", n) from None
    if shape in _FUZZYLITE_CLASSES:
        return ex.term(name, shape, args, n_inputs, n, FclParseError)
    raise FclParseError(f"term '{name}': unknown shape {shape!r} (points, a number, {', '.join(SHAPES)} or "
                        "fuzzylite's class names)", n)


def _keyword(rest: str, n: int, key: str, table: dict[str, str]) -> tuple[str, int]:
    word = _assigned(rest, n, key, ":").upper()
    if word not in table:
        raise FclParseError(f"{key} must be one of {', '.join(table)}; got {word!r}", n)
    return table[word], n


def _operator(rest: str, n: int, key: str, tnorm: bool) -> tuple[str, int]:
    word = _assigned(rest, n, key, ":")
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
    mfs: list[MembershipFunction] = field(default_factory=list)
    term_lines: list[int] = field(default_factory=list)
    block: int = 0
    extra: dict[str, tuple[str, int]] = field(default_factory=dict)


def _parse(text: str, clamp_inputs: bool) -> FIS:
    lines = ex.lines_of(text, "FCL", FclParseError)
    last = max(1, len(lines) - (lines[-1] == ""))
    name, blocks = _blocks(_statements(_uncomment(lines)), last)
    declared: dict[str, dict[str, _Var]] = {"VAR_INPUT": {}, "VAR_OUTPUT": {}}
    for b in blocks:
        if b.kind in declared:
            for (_, _, n), raw in zip(b.statements, b.raw):
                var_name, colon, kind = raw.partition(":")
                var_name = var_name.strip()
                if not colon or not ex.NAME.fullmatch(var_name):
                    raise FclParseError(f"expected 'name : REAL', got {raw!r}", n)
                if kind.strip().upper() != "REAL":
                    raise FclParseError(f"variable '{var_name}' is {kind.strip()!r}; fpid reads REAL variables", n)
                names = [v for d in declared.values() for v in d]
                if var_name in names:
                    raise FclParseError(f"variable '{var_name}' declared twice", n)
                declared[b.kind][var_name] = _Var(var_name, n)
    ins, outs = declared["VAR_INPUT"], declared["VAR_OUTPUT"]
    if not ins:
        raise FclParseError("no VAR_INPUT variables", last)
    if not outs:
        raise FclParseError("no VAR_OUTPUT variables", last)
    n_terms = sum(1 for b in blocks for key, _, _ in b.statements if key == "TERM")
    ex.check_count("mfs", n_terms, blocks[0].line, "the number of terms", FclParseError)
    n_rules = sum(1 for b in blocks for key, _, _ in b.statements if key == "RULE")
    ex.check_count("rules", n_rules, blocks[0].line, "the number of rules", FclParseError)

    rule_blocks = []
    accu: list[tuple[str, int]] = []
    for b in blocks:
        if b.kind in ("FUZZIFY", "DEFUZZIFY"):
            table = ins if b.kind == "FUZZIFY" else outs
            if b.name not in table:
                kind = "VAR_INPUT" if b.kind == "FUZZIFY" else "VAR_OUTPUT"
                raise FclParseError(f"{b.kind} '{b.name}': no such variable in {kind}", b.line)
            v = table[b.name]
            if v.block:
                raise FclParseError(f"a second {b.kind} '{b.name}' (the first at line {v.block})", b.line)
            v.block = b.line
            for key, rest, n in b.statements:
                if key == "TERM":
                    v.mfs.append(_term(rest, n, len(ins)))
                    v.term_lines.append(n)
                elif key == "RANGE":
                    m = _RANGE.fullmatch(_assigned(rest, n, key, ":="))
                    if m is None:
                        raise FclParseError(f"expected 'RANGE := (lo .. hi)', got RANGE {rest!r}", n)
                    lo, hi = (ex.number(t, n, "RANGE bound", FclParseError) for t in m.groups())
                    if not lo <= hi:  # lo = hi: as in FLL
                        raise FclParseError(f"RANGE must be increasing, got ({m.group(1)} .. {m.group(2)})", n)
                    v.range = (lo, hi)
                elif key == "ENABLED":
                    _enabled(rest, n, f"{b.kind} '{b.name}'")
                elif b.kind == "DEFUZZIFY" and key in ("METHOD", "DEFAULT", "LOCK"):
                    if key in v.extra:
                        raise FclParseError(f"a second {key} (the first at line {v.extra[key][1]})", n)
                    v.extra[key] = (rest, n)
                elif b.kind == "DEFUZZIFY" and key == "ACCU":
                    accu.append(_operator(rest, n, key, tnorm=False))
                else:
                    raise FclParseError(f"unexpected {key!r} in {b.kind} '{b.name}'", n)
        elif b.kind == "RULEBLOCK":
            rule_blocks.append(b)
    for table, kind in ((ins, "FUZZIFY"), (outs, "DEFUZZIFY")):
        for v in table.values():
            if not v.block:
                raise FclParseError(f"variable '{v.name}' has no {kind} block", v.line)
            if v.range is None:
                raise FclParseError(f"{kind} '{v.name}' has no RANGE := (lo .. hi)", v.block)
            if not v.mfs and kind == "DEFUZZIFY":  # an input without terms feeds only Sugeno linear terms
                raise FclParseError(f"{kind} '{v.name}' has no TERM", v.block)

    methods: list[tuple[str, int]] = []
    default_values = []
    for v in outs.values():
        if "METHOD" not in v.extra:
            raise FclParseError(f"DEFUZZIFY '{v.name}' has no METHOD", v.block)
        methods.append(_keyword(*v.extra["METHOD"], "METHOD", METHODS))
        if "LOCK" in v.extra:
            rest, n = v.extra["LOCK"]
            word = _assigned(rest, n, "LOCK", ":").upper()
            if word != "RANGE" or methods[-1][0] in ("wtaver", "wtsum"):
                raise FclParseError(f"LOCK : {word}: fpid neither keeps a previous output nor clips a Sugeno one", n)
        rest, n = v.extra.get("DEFAULT", ("nan", v.block))
        value, _, nc = _assigned(rest, n, "DEFAULT", ":=").partition("|") if "DEFAULT" in v.extra else (rest, "", "")
        if nc.strip():
            raise FclParseError(f"DEFAULT ... | {nc.strip()}: keeping the previous output needs state; fpid's "
                                "systems are stateless", n)
        default_values.append((ex.number(value, n, "DEFAULT", FclParseError, nan=True), n))

    ops: dict[str, list[tuple[str, int]]] = {"AND": [], "OR": [], "ACT": []}
    rules_text: list[tuple[str, int]] = []
    for b in rule_blocks:
        for key, rest, n in b.statements:
            if key in ops:
                ops[key].append(_operator(rest, n, key, tnorm=key != "OR"))
            elif key == "ACCU":
                accu.append(_operator(rest, n, key, tnorm=False))
            elif key == "ENABLED":
                _enabled(rest, n, f"RULEBLOCK '{b.name}'")
            elif key == "RULE":
                label, colon, body = rest.partition(":")
                if not colon:
                    raise FclParseError(f"expected 'RULE n : IF ... THEN ...', got RULE {rest!r}", n)
                rules_text.append((body, n))
            else:
                raise FclParseError(f"unexpected {key!r} in RULEBLOCK '{b.name}'", n)

    def same(items: list[tuple[str, int]], what: str) -> tuple[str, int] | None:
        for value, n in items[1:]:
            if value != items[0][0]:
                raise FclParseError(f"{what} {value!r} differs from {items[0][0]!r} (line {items[0][1]}); fpid has "
                                    f"one {what} for the whole system", n)
        return items[0] if items else None

    def variable(v: _Var) -> Variable:
        assert v.range is not None  # refused above
        return Variable(v.name, v.range, tuple(v.mfs))

    inputs = [variable(v) for v in ins.values()]
    outputs = [variable(v) for v in outs.values()]
    method = same(methods, "METHOD")
    assert method is not None
    sugeno = method[0] in ("wtaver", "wtsum")
    chosen = {"and_method": same(ops["AND"], "AND"), "or_method": same(ops["OR"], "OR"),
              "imp_method": same(ops["ACT"], "ACT"), "agg_method": same(accu, "ACCU")}
    given = {k: v for k, v in chosen.items() if v is not None}
    rules = [ex.parse_rule(t, n, inputs, outputs, FclParseError) for t, n in rules_text]
    no_fire = ex.no_fire(default_values, outputs, FclParseError, "DEFAULT")
    try:
        fis = FIS(name, "sugeno" if sugeno else "mamdani", defuzz=method[0], inputs=inputs, outputs=outputs,
                  rules=rules, no_fire_value=no_fire, clamp_inputs=clamp_inputs, **{k: v for k, (v, _) in given.items()})
    except ValueError as e:
        arg = str(e).split(" ", 1)[0]
        raise FclParseError(str(e), given[arg][1] if arg in given else method[1]) from None
    lines_of = {"inputs": [(v.block, v.term_lines) for v in ins.values()],
                "outputs": [(v.block, v.term_lines) for v in outs.values()]}
    return ex.validated(fis, lines_of, [n for _, n in rules_text], FclParseError)


def loads_fcl(text: str, *, clamp_inputs: bool = False) -> FIS:
    """Parse the text of an FCL file (see the module notes).

    Parameters
    ----------
    text : str
    clamp_inputs : bool, optional
        Passed to :class:`FIS` (FCL cannot say it). Default False.

    Raises
    ------
    FclParseError
        If the text is not valid FCL or fpid cannot evaluate it; ``line`` is 1-based.
    """
    if not isinstance(text, str):
        raise TypeError(f"text must be a str, got {type(text).__name__}")
    return _parse(text, _clamp(clamp_inputs))


def _clamp(clamp_inputs: object) -> bool:
    if not isinstance(clamp_inputs, bool):
        raise TypeError(f"clamp_inputs must be True or False, got {clamp_inputs!r}")
    return clamp_inputs


def read_fcl(path: str | os.PathLike, *, clamp_inputs: bool = False) -> FIS:
    """Read an FCL file (a regular file, at most the ``fis_bytes`` limit); errors name the file and line.
    ``clamp_inputs`` as in :func:`loads_fcl`."""
    clamp = _clamp(clamp_inputs)
    return ex.read_file(path, "FCL file", lambda text: _parse(text, clamp), FclParseError)


def _term_text(mf: MembershipFunction) -> str:
    if mf.type == "functionmf":
        raise ValueError(f"set '{mf.name}' (functionmf, fuzzylite's Function {mf.expression!r}) cannot be written to "
                         "FCL: the standard has no formula terms (FLL holds it)")
    p = mf.params
    if mf.type == "trimf" and p[0] < p[1] < p[2]:
        return f"({ex.fmt(p[0])}, 0) ({ex.fmt(p[1])}, 1) ({ex.fmt(p[2])}, 0)"
    if mf.type == "trapmf" and p[0] < p[1] <= p[2] < p[3]:
        return f"({ex.fmt(p[0])}, 0) ({ex.fmt(p[1])}, 1) ({ex.fmt(p[2])}, 1) ({ex.fmt(p[3])}, 0)"
    if mf.type == "pwlmf":
        return " ".join(f"({ex.fmt(x)}, {ex.fmt(y)})" for x, y in zip(p[0::2], p[1::2]))
    if mf.type == "constant":
        return ex.fmt(p[0])
    cls, params = ex.term_text(mf)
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
    method = ex.defuzz_keyword(fis, _METHOD_KEYWORD, "FCL")
    out = [f"FUNCTION_BLOCK {fis.name}".rstrip(), ""]
    for kind, vars_ in (("VAR_INPUT", fis.inputs), ("VAR_OUTPUT", fis.outputs)):
        out.append(kind)
        out += [f"    {ex.writable_name(v.name, 'variable name', 'FCL')} : REAL;" for v in vars_]
        out += ["END_VAR", ""]

    def terms(v: Variable) -> None:
        out.append(f"    RANGE := ({ex.fmt(v.range[0])} .. {ex.fmt(v.range[1])});")
        out.extend(f"    TERM {ex.writable_name(mf.name, 'term name', 'FCL')} := {_term_text(mf)};" for mf in v.mfs)

    for v in fis.inputs:
        out.append(f"FUZZIFY {v.name}")
        terms(v)
        out += ["END_FUZZIFY", ""]
    for v, default in zip(fis.outputs, ex.defaults(fis)):
        out.append(f"DEFUZZIFY {v.name}")
        terms(v)
        out.append(f"    METHOD : {method};")
        out.append(f"    ACCU : {_OPERATOR_KEYWORD[fis.agg_method]};")
        out += [f"    DEFAULT := {ex.fmt(default)};", "END_DEFUZZIFY", ""]
    out += ["RULEBLOCK rules", f"    AND : {_OPERATOR_KEYWORD[fis.and_method]};",
            f"    OR : {_OPERATOR_KEYWORD[fis.or_method]};", f"    ACT : {_OPERATOR_KEYWORD[fis.imp_method]};"]
    out += [f"    RULE {k} : {ex.rule_text(fis, r)};" for k, r in enumerate(fis.rules, start=1)]
    out += ["END_RULEBLOCK", "", "END_FUNCTION_BLOCK"]
    return "\n".join(out) + "\n"


def write_fcl(fis: FIS, path: str | os.PathLike) -> Path:
    """Write :func:`dumps_fcl` of ``fis`` to ``path`` atomically (as :func:`write_fis`); returns the path."""
    return atomic_write(path, dumps_fcl(fis).encode("utf-8"))
