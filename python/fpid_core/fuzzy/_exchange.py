"""What the FLL and FCL readers and writers share (private): reading a file under the limits, numbers, names,
the rule text both languages use (``if e is NB and de is not Z then u is PB with 0.5``), hedges, fuzzylite's
term classes, point lists and the no-fire value.

Rule text: keywords in any letter case (FCL's are upper case, fuzzylite writes lower case), parentheses
allowed; an fpid rule joins its propositions with one connective, so a rule mixing ``and`` and ``or``, or
naming a variable twice, is refused. Consequents are joined by ``and``.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Callable, Sequence

from .. import _limits
from .._io import read_regular
from .fis import (DEFUZZ_COUNTERPART, DEFUZZ_MEANINGS, FIS, FUZZYLITE_HEDGES, WEIGHTED_DEFUZZ, MembershipFunction, Rule,
                  Variable, encode, split_code)
from .fis_io import FisParseError, _lines, _parse_number
from .membership import OUTPUT_TERMS, by_column

NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_.]*", re.ASCII)
RULE_KEYWORDS = ("if", "then", "is", "and", "or", "with")
HEDGES = ("any", "extremely", "not", "seldom", "somewhat", "very")


def number(token: str, line: int, what: str, error: type[FisParseError], nan: bool = False) -> float:
    """A finite decimal number (``nan`` too when ``nan``), else ``error`` naming ``what`` and the token."""
    if nan and token.strip().lower() == "nan":
        return math.nan
    try:
        return _parse_number(token, line, what)
    except FisParseError as e:
        raise error(e.message, line) from None


def lines_of(text: str, what: str, error: type[FisParseError]) -> list[str]:
    """The lines of ``text`` under the .fis size and line limits (see fis_io._lines)."""
    try:
        return _lines(text, what)
    except FisParseError as e:
        raise error(e.message, e.line) from None


def read_file(path: str | os.PathLike, what: str, parse: Callable[[str], FIS], error: type[FisParseError]) -> FIS:
    """Read a regular file of at most ``fis_bytes`` bytes (UTF-8, else Latin-1) and parse it; errors name it."""
    data = read_regular(path, what, "fis_bytes")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        text = data.decode("latin-1")
    try:
        return parse(text)
    except FisParseError as e:
        raise error(e.message, e.line, os.fspath(path)) from None


def check_count(name: str, value: int, line: int, what: str, error: type[FisParseError]) -> None:
    try:
        _limits.check(name, value, what)
    except ValueError as e:
        raise error(str(e), line) from None


def writable_name(name: str, what: str, language: str) -> str:
    """``name`` if it is an identifier both languages read (not a rule keyword or hedge), else ValueError."""
    if not NAME.fullmatch(name) or name.lower() in RULE_KEYWORDS + HEDGES:
        raise ValueError(f"{what} {name!r} cannot be written to {language}: names there are identifiers "
                         "(letters, digits, '_' and '.', not starting with a digit) other than the rule "
                         f"keywords and hedges ({', '.join(RULE_KEYWORDS + HEDGES)})")
    return name


def fmt(x: float) -> str:
    """Shortest decimal that reads back to exactly ``x``."""
    s = repr(float(x))
    return s[:-2] if s.endswith(".0") else s


# -- hedges ----------------------------------------------------------------------------------------------


#: Hedge words with the exponent they mean in both engines (fuzzylite's Very is mu^2, Somewhat sqrt(mu)); a
#: word applied twice multiplies. fuzzylite's Extremely, Seldom and Any are not powers of mu (Extremely is
#: piecewise, not the toolkit's cube): they read as a Rule's named hedges (NAMED), one per proposition.
POWERS = {"very": 2.0, "somewhat": 0.5}
#: The exponents written back as words (one or two of them), in the order fuzzylite reads them.
WORDS = {2.0: "very", 0.5: "somewhat", 4.0: "very very"}  # sqrt(sqrt(mu)), .025, has no rule code
#: fuzzylite's words for the Rule hedges FUZZYLITE_HEDGES names.
NAMED = {"extremely": "fl_extremely", "seldom": "fl_seldom", "any": "fl_any"}
_NAMED_WORD = {v: k for k, v in NAMED.items()}
assert set(_NAMED_WORD) == set(FUZZYLITE_HEDGES)


# -- rules -------------------------------------------------------------------------------------------------


def _tokens(text: str) -> list[str]:
    return re.findall(r"\(|\)|[^\s()]+", text)


class _RuleReader:
    def __init__(self, text: str, line: int, inputs: Sequence[Variable], outputs: Sequence[Variable],
                 error: type[FisParseError]) -> None:
        self.toks, self.k, self.line, self.error = _tokens(text), 0, line, error
        self.text = text.strip()
        self.inputs = {v.name: (i, v) for i, v in enumerate(inputs)}
        self.outputs = {v.name: (i, v) for i, v in enumerate(outputs)}

    def fail(self, message: str) -> FisParseError:
        return self.error(f"rule {self.text!r}: {message}", self.line)

    def peek(self) -> str | None:
        return self.toks[self.k] if self.k < len(self.toks) else None

    def next(self, what: str) -> str:
        t = self.peek()
        if t is None:
            raise self.fail(f"ends where {what} was expected")
        self.k += 1
        return t

    def keyword(self, word: str) -> None:
        t = self.next(f"'{word}'")
        if t.lower() != word:
            raise self.fail(f"expected '{word}', got {t!r}")

    def proposition(self, table: dict, kind: str) -> tuple[int, int, bool, float, str]:
        """(variable index, 1-based term index, negated, hedge exponent, named hedge). fuzzylite applies hedges
        right to left, so ``not very A`` is 1 - mu^2, fpid's code -m.2; ``very not A`` has no code and is refused;
        ``extremely``, ``seldom``, ``any`` are a named hedge, alone or after ``not``; ``x is any`` needs no term
        (it is 1 whatever the term), and reads as the first."""
        name = self.next(f"an {kind} variable")
        if kind == "input" and name in self.outputs:
            raise self.fail(f"'{name}' is an output; fpid's antecedents take inputs (rules that chain outputs are "
                            "not supported)")
        if name not in table:
            known = ", ".join(table) or "none"
            raise self.fail(f"unknown {kind} variable {name!r} (the {kind}s are {known})")
        index, var = table[name]
        self.keyword("is")
        negated, power, named = False, 1.0, ""
        term = self.next(f"a term of '{name}'")
        if kind == "output":
            # fuzzylite hedges a conclusion's activation degree, any of its words in any order: kept as words.
            words = []
            while term.lower() in HEDGES:
                words.append(term.lower())
                term = self.next(f"a term of '{name}'")
            if term not in var.mf_names:
                raise self.fail(f"'{name}' has no term {term!r} (its terms are {', '.join(var.mf_names)})")
            return index, var.mf_names.index(term) + 1, False, 1.0, " ".join(words)
        while term.lower() in HEDGES:
            word = term.lower()
            if named:
                raise self.fail(f"'{word}' after '{_NAMED_WORD[named]}' on '{name}': fpid takes fuzzylite's "
                                "extremely, seldom and any alone on a proposition (after 'not' at most)")
            if word == "not":
                if negated:
                    raise self.fail(f"'not not' on '{name}' (write the proposition without both)")
                if power != 1.0:
                    raise self.fail(f"'not' after a hedge on '{name}' ({word} of a negation has no fpid rule code; "
                                    "write 'not' first)")
                negated = True
            elif word in POWERS:
                power *= POWERS[word]
            else:
                if power != 1.0:
                    raise self.fail(f"'{word}' after 'very' or 'somewhat' on '{name}': fpid takes fuzzylite's "
                                    "extremely, seldom and any alone on a proposition (after 'not' at most)")
                named = NAMED[word]
            nxt = self.peek()
            if named == "fl_any" and (nxt is None or nxt == ")" or nxt.lower() in ("and", "or", "then", "with")):
                if not var.mfs:
                    raise self.fail(f"'{name} is any': '{name}' has no terms")
                return index, 1, negated, power, named
            term = self.next(f"a term of '{name}'")
        if term not in var.mf_names:
            raise self.fail(f"'{name}' has no term {term!r} (its terms are {', '.join(var.mf_names)})")
        if power not in WORDS and power != 1.0:
            raise self.fail(f"the hedges on '{name}' multiply to the exponent {power:g}, which fpid writes no word for")
        return index, var.mf_names.index(term) + 1, negated, power, named

    def expression(self, connectives: set[str], props: list, depth: int = 1) -> None:
        while True:
            if self.peek() == "(":
                try:  # each level is a Python frame: 5000 of them were a RecursionError without file or line
                    _limits.check("nesting", depth, "the nesting of parentheses")
                except ValueError as e:
                    raise self.fail(str(e)) from None
                self.k += 1
                self.expression(connectives, props, depth + 1)
                if self.next("')'") != ")":
                    raise self.fail("missing ')'")
            else:
                props.append(self.proposition(self.inputs, "input"))
            t = self.peek()
            if t is None or t.lower() not in ("and", "or"):
                return
            connectives.add(t.lower())
            self.k += 1

    def rule(self) -> Rule:
        self.keyword("if")
        connectives: set[str] = set()
        props: list = []
        self.expression(connectives, props)
        if len(connectives) > 1:
            raise self.fail("mixes 'and' and 'or'; an fpid rule joins its propositions with one connective")
        self.keyword("then")
        antecedent: list[int | float] = [0] * len(self.inputs)
        hedges = [""] * len(self.inputs)
        for i, m, neg, power, named in props:
            if antecedent[i]:
                raise self.fail(f"names input '{list(self.inputs)[i]}' twice")
            antecedent[i] = encode(-m if neg else m, power)
            hedges[i] = named
        consequent = [0] * len(self.outputs)
        chains = [""] * len(self.outputs)
        # fuzzylite 6 hedges the activation degree in place, conclusion after conclusion, so a conclusion's
        # hedges also apply to every conclusion after it: each output's chain ends with its predecessor's.
        carried = ""
        while True:
            o, m, _, _, words = self.proposition(self.outputs, "output")
            if consequent[o]:
                raise self.fail(f"names output '{list(self.outputs)[o]}' twice")
            consequent[o] = m
            carried = f"{words} {carried}".strip()
            chains[o] = carried
            t = self.peek()
            if t is None or t.lower() != "and":
                break
            self.k += 1
        weight = 1.0
        t = self.peek()
        if t is not None and t.lower() == "with":
            self.k += 1
            weight = number(self.next("a weight"), self.line, "rule weight", self.error)
            if not 0.0 <= weight <= 1.0:
                raise self.fail(f"weight must be in [0, 1], got {weight!r}")
        if self.peek() is not None:
            raise self.fail(f"unexpected {self.peek()!r} after the consequent")
        try:
            return Rule(tuple(antecedent), tuple(consequent), weight, connectives.pop() if connectives else "and",
                        tuple(hedges), tuple(chains))
        except ValueError as e:
            raise self.fail(str(e)) from None


def parse_rule(text: str, line: int, inputs: Sequence[Variable], outputs: Sequence[Variable],
               error: type[FisParseError]) -> Rule:
    """One rule's text as an fpid :class:`Rule` (``error`` at ``line`` naming the token at fault)."""
    return _RuleReader(text, line, inputs, outputs, error).rule()


def rule_text(fis: FIS, rule: Rule) -> str:
    """The rule as text both languages read (lower-case keywords, as fuzzylite requires)."""
    props = []
    for v, a, named in zip(fis.inputs, rule.antecedent, rule.hedges or ("",) * len(rule.antecedent)):
        if not a:
            continue
        signed, power = split_code(a)
        if named:
            words = ("not " if signed < 0 else "") + _NAMED_WORD[named]
            props.append(f"{v.name} is {words}" + ("" if named == "fl_any" else f" {v.mfs[abs(signed) - 1].name}"))
            continue
        if power != 1.0 and power not in WORDS:
            raise ValueError(f"input '{v.name}' is hedged with the exponent {power:g}, which fuzzylite has no hedge "
                             f"for ({', '.join(f'{w}: {p:g}' for p, w in WORDS.items())})")
        words = ("not " if signed < 0 else "") + (WORDS[power] + " " if power != 1.0 else "")
        props.append(f"{v.name} is {words}{v.mfs[abs(signed) - 1].name}")
    for o, c in zip(fis.outputs, rule.consequent):
        signed, power = split_code(c)
        if signed < 0 or power != 1.0:
            raise ValueError(f"a rule negates or hedges output '{o.name}' in the set (MATLAB's meaning): fuzzylite "
                             "applies 'not' and hedges on a consequent to the activation degree, so it cannot be "
                             "written (consequent_hedges hold fuzzylite's meaning)")
    chains = rule.consequent_hedges or ("",) * len(rule.consequent)
    cons: list[str] = []
    carried: list[str] = []
    before = ""
    # fuzzylite carries each conclusion's hedges on to the next (parse_rule): the conclusions go shortest chain
    # first (output order among equals), each writing only the words its predecessor's chain lacks.
    concluded = sorted(((o, c, chain) for o, c, chain in zip(fis.outputs, rule.consequent, chains) if c),
                       key=lambda t: len(t[2].split()))
    for o, c, chain in concluded:
        chain_words = chain.split()
        if len(chain_words) < len(carried) or chain_words[len(chain_words) - len(carried):] != carried:
            raise ValueError(f"output '{o.name}' is hedged {chain!r} after '{before}' is hedged "
                             f"{' '.join(carried)!r}: fuzzylite applies a conclusion's hedges to every conclusion "
                             "after it, so of two outputs' hedges one must end with the other")
        own = chain_words[:len(chain_words) - len(carried)]
        cons.append(f"{o.name} is {' '.join(own + [o.mfs[c - 1].name])}")
        carried, before = chain_words, o.name
    if not cons:
        raise ValueError("a rule with no consequent (all output indices 0) cannot be written as text")
    text = f"if {f' {rule.connective} '.join(props)} then {' and '.join(cons)}"
    return text if rule.weight == 1.0 else f"{text} with {fmt(rule.weight)}"


# -- terms: fuzzylite's classes (FLL, and FCL as fuzzylite writes it) --------------------------------------

# fuzzylite class -> (fpid type, permutation: fpid parameter k is fuzzylite parameter perm[k]), from the
# registry's fuzzylite column. Rectangle, Ramp, Discrete and Linear are rebuilt in `term`; classes not here are
# refused by name.
TERM_CLASSES = {c: (t, perm) for c, (t, perm) in by_column("fuzzylite").items() if perm is not None}
_FPID_CLASSES = {t: (c, perm) for c, (t, perm) in by_column("fuzzylite").items()}
REFUSED = ("Activated", "Aggregated")


def points_mf(name: str, xy: Sequence[float]) -> MembershipFunction:
    """A point list as an MF: trimf / trapmf when it is exactly one (increasing x, memberships 0 1 0 or 0 1 1 0;
    a trapezoid's top may be one point, as trapmf(a, b, b, d) is written), else pwlmf."""
    xs, ys = tuple(xy[0::2]), tuple(xy[1::2])
    increasing = all(a < b for a, b in zip(xs, xs[1:]))
    if increasing and ys == (0.0, 1.0, 0.0):
        return MembershipFunction(name, "trimf", xs)
    if ys == (0.0, 1.0, 1.0, 0.0) and xs[0] < xs[1] <= xs[2] < xs[3]:
        return MembershipFunction(name, "trapmf", xs)
    return MembershipFunction(name, "pwlmf", tuple(xy))


def term(name: str, cls: str, params: Sequence[float], n_inputs: int, line: int,
         error: type[FisParseError]) -> MembershipFunction:
    """fuzzylite's term ``cls`` with its parameters as an fpid MF (``error`` when fpid cannot express it)."""
    if cls in REFUSED:
        raise error(f"term '{name}': fuzzylite's {cls} has no fpid membership function", line)
    want = {"Rectangle": 2, "Ramp": 2, "Linear": n_inputs + 1}.get(cls)
    if cls in TERM_CLASSES:
        want = len(TERM_CLASSES[cls][1])
    if want is None and cls != "Discrete":
        raise error(f"term '{name}': unknown term type {cls!r}", line)
    p = list(params)
    if cls == "Discrete":
        if len(p) % 2:  # a trailing height
            if p[-1] != 1.0:
                raise error(f"term '{name}': a height ({fmt(p[-1])}) other than 1 has no fpid equivalent", line)
            p.pop()
        if len(p) < 4:
            raise error(f"term '{name}': Discrete needs two or more points (x y pairs), got {len(p)} numbers", line)
    else:
        assert want is not None  # refused above unless Discrete
        if len(p) == want + 1 and cls not in ("Linear", "Constant"):
            if p[-1] != 1.0:
                raise error(f"term '{name}': a height ({fmt(p[-1])}) other than 1 has no fpid equivalent", line)
            p.pop()
        if len(p) != want:
            raise error(f"term '{name}': {cls} takes {want} parameters, got {len(p)}", line)
    try:
        if cls == "Discrete":
            return points_mf(name, p)
        if cls == "Rectangle":
            return MembershipFunction(name, "trapmf", (p[0], p[0], p[1], p[1]))
        if cls == "Ramp":
            if p[0] == p[1]:
                raise error(f"term '{name}': a Ramp with start = end is 0 everywhere; fpid refuses it", line)
            return MembershipFunction(name, "pwlmf", (p[0], 0.0, p[1], 1.0) if p[0] < p[1] else (p[1], 1.0, p[0], 0.0))
        if cls == "Linear":
            return MembershipFunction(name, "linear", tuple(p))
        kind, perm = TERM_CLASSES[cls]
        if kind in ("smf", "zmf") and not p[0] < p[1] or kind == "pimf" and not (p[0] < p[1] and p[2] < p[3]):
            raise error(f"term '{name}': {cls} with a zero-width edge (start >= end) differs from MATLAB's "
                        f"{kind}; fpid refuses it", line)
        return MembershipFunction(name, kind, tuple(p[k] for k in perm))
    except ValueError as e:
        if isinstance(e, FisParseError):
            raise
        raise error(f"term '{name}' ({cls}): {e}", line) from None


def weighted_kind(v: Variable) -> str:
    """fuzzylite's type of a weighted output, from its first term as fuzzylite infers it: "TakagiSugeno"
    (constant, linear, Function) or "Tsukamoto" (monotonic sets)."""
    return "TakagiSugeno" if not v.mfs or v.mfs[0].type in OUTPUT_TERMS + ("functionmf",) else "Tsukamoto"


def term_text(mf: MembershipFunction, ramp: bool = False) -> tuple[str, list[float]]:
    """(fuzzylite class, its parameters) for an fpid MF, or ValueError naming what fuzzylite lacks. ``ramp``: a
    two-point pwlmf from 0 to 1 is fuzzylite's Ramp (start at mu 0), as a Tsukamoto output needs it."""
    p = mf.params
    if ramp and mf.type == "pwlmf" and len(p) == 4:
        return "Ramp", [p[0], p[2]] if p[1] == 0.0 else [p[2], p[0]]
    cls, perm = _FPID_CLASSES[mf.type]
    if mf.type in ("smf", "zmf") and not p[0] < p[1] or mf.type == "pimf" and not (p[0] < p[1] and p[2] < p[3]):
        raise ValueError(f"set '{mf.name}': a {mf.type} with a zero-width edge differs from fuzzylite's {cls}; "
                         "it cannot be written")
    if perm is None:
        return cls, list(p)
    out = [0.0] * len(p)
    for k, j in enumerate(perm):
        out[j] = p[k]
    return cls, out


# -- the value when no rule fires --------------------------------------------------------------------------


def no_fire(defaults: Sequence[tuple[float, int]], outputs: Sequence[Variable], error: type[FisParseError],
            keyword: str) -> float | None:
    """fpid's single no_fire_value from each output's default: NaN (fuzzylite's) and the middle of the range
    (MATLAB's) read as None; otherwise every output must give the same value."""
    mids = [0.5 * v.range[0] + 0.5 * v.range[1] for v in outputs]
    if all(math.isnan(value) or value == mid for (value, _), mid in zip(defaults, mids)):
        return None
    first = next(value for value, _ in defaults if not math.isnan(value))
    for value, line in defaults:
        if not value == first:
            raise error(f"{keyword} {fmt(value)}: fpid has one no-fire value for all outputs, and another output "
                        f"has {keyword} {fmt(first)}", line)
    return first


def defaults(fis: FIS) -> list[float]:
    """Each output's value when no rule fires, as fpid evaluates it."""
    return [fis.no_fire_value if fis.no_fire_value is not None else 0.5 * v.range[0] + 0.5 * v.range[1]
            for v in fis.outputs]


_CORE_AT = re.compile(r"(inputs|outputs)\[(\d+)\](?:\.mfs\[(\d+)\])?|rules\[(\d+)\]")


def validated(fis: FIS, variable_lines: dict[str, list[tuple[int, list[int]]]], rule_lines: Sequence[int],
              error: type[FisParseError]) -> FIS:
    """``fis`` once valid; else the core's message at the line of the part it names (0-based indices there)."""
    try:
        fis.validate()
    except ValueError as e:
        msg = str(e)
        m = _CORE_AT.match(msg)
        line = 1
        if m and m.group(4) is not None:
            line = rule_lines[int(m.group(4))]
        elif m:
            header, terms = variable_lines[m.group(1)][int(m.group(2))]
            line = header if m.group(3) is None else terms[int(m.group(3))]
        raise error(msg, line) from None
    return fis


def output_methods(methods: Sequence[str]) -> tuple[str, str, list[str | None]]:
    """The type, the system's ``defuzz`` and each output's own method (None: the system's) of a file whose outputs
    each name their method: Mamdani, with the first sampled output's method, when some output samples (a
    hybrid system when others are weighted); else Sugeno, with the first output's."""
    sampled = [m for m in methods if m not in WEIGHTED_DEFUZZ]
    default = sampled[0] if sampled else methods[0]
    return ("mamdani" if sampled else "sugeno"), default, [None if m == default else m for m in methods]


def defuzz_keyword(d: str, keywords: dict[str, str], language: str) -> str:
    """The FLL class / FCL keyword of the method ``d``; a MATLAB bisector, mom, som or lom is refused (the file
    would read back as fuzzylite's method of that name, which computes another value)."""
    if d in keywords:
        return keywords[d]
    other = DEFUZZ_COUNTERPART[d]
    raise ValueError(f"defuzz {d!r} ({DEFUZZ_MEANINGS[d]}) cannot be written to {language}: {language}'s "
                     f"{keywords[other]} is fpid's {other!r} ({DEFUZZ_MEANINGS[other]}); convert explicitly: "
                     f"fpid convert --defuzz {other}, or fpid_core.fuzzy.with_defuzz(fis, {other!r})")
