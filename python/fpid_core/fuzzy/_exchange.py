"""What the FLL and FCL readers and writers share (private): reading a file under the limits, numbers, names,
the rule text both languages use (``if e is NB and de is not Z then u is PB with 0.5``), hedges, fuzzylite's
term classes, point lists and the no-fire value.

Rule text: keywords in any letter case (FCL's are upper case, fuzzylite writes lower case), parentheses
allowed. A rule whose propositions one connective joins, on distinct inputs, with hedges a rule code holds, is
a flat rule; any other (``and`` and ``or`` mixed, a variable named twice, an output read, jFuzzyLogic's ``NOT
(...)``, hedges such as ``very not``) is a rule with an antecedent expression (:class:`Rule`). Consequents are
joined by ``and``.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Callable, Sequence

from .. import _limits
from .._io import read_regular
from .fis import (DEFUZZ_COUNTERPART, DEFUZZ_MEANINGS, FIS, FUZZYLITE_HEDGES, WEIGHTED_DEFUZZ, Expression,
                  MAX_EXPRESSION_DEPTH, MembershipFunction, Negation, Operator, Proposition, Rule, Variable, _postfix, encode,
                  expression_depth, propositions, split_code)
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


class _NoCode(Exception):
    """A proposition's hedges that no flat rule code holds."""


class _RuleReader:
    def __init__(self, text: str, line: int, inputs: Sequence[Variable], outputs: Sequence[Variable],
                 error: type[FisParseError], precedence: str = "fuzzylite") -> None:
        self.toks, self.k, self.line, self.error = _tokens(text), 0, line, error
        self.precedence = precedence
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
        """A conclusion: (output index, 1-based term index, False, 1.0, its hedge words)."""
        name = self.next(f"an {kind} variable")
        if name not in table:
            known = ", ".join(table) or "none"
            raise self.fail(f"unknown {kind} variable {name!r} (the {kind}s are {known})")
        index, var = table[name]
        self.keyword("is")
        term = self.next(f"a term of '{name}'")
        # fuzzylite hedges a conclusion's activation degree, any of its words in any order: kept as words.
        words = []
        while term.lower() in HEDGES:
            words.append(term.lower())
            term = self.next(f"a term of '{name}'")
        if term not in var.mf_names:
            raise self.fail(f"'{name}' has no term {term!r} (its terms are {', '.join(var.mf_names)})")
        return index, var.mf_names.index(term) + 1, False, 1.0, " ".join(words)

    def premise(self) -> Proposition:
        """``x is [hedges] term`` in the antecedent, on an input or (fuzzylite's chained rules) an output; ``x is
        any`` needs no term (it is 1 whatever the term) and reads as the first."""
        name = self.next("an input variable")
        if name in self.inputs:
            (index, var), output = self.inputs[name], False
        elif name in self.outputs:
            (index, var), output = self.outputs[name], True
        else:
            known = ", ".join(list(self.inputs) + list(self.outputs)) or "none"
            raise self.fail(f"unknown variable {name!r} (the inputs and outputs are {known})")
        self.keyword("is")
        words: list[str] = []
        term = self.next(f"a term of '{name}'")
        while term.lower() in HEDGES:
            words.append(term.lower())
            nxt = self.peek()
            if words[-1] == "any" and (nxt is None or nxt == ")" or nxt.lower() in ("and", "or", "then", "with")):
                if not var.mfs:
                    raise self.fail(f"'{name} is any': '{name}' has no terms")
                return Proposition(index, 1, tuple(words), output)
            term = self.next(f"a term of '{name}'")
        if term not in var.mf_names:
            raise self.fail(f"'{name}' has no term {term!r} (its terms are {', '.join(var.mf_names)})")
        return Proposition(index, var.mf_names.index(term) + 1, tuple(words), output)

    def flat(self, p: Proposition) -> tuple[int, int, bool, float, str]:
        """An input proposition as a flat rule's entry: (input index, term, negated, hedge exponent, named hedge).
        fuzzylite applies hedges right to left, so ``not very A`` is 1 - mu^2, fpid's code -m.2; ``extremely``,
        ``seldom``, ``any`` are a named hedge, alone or after ``not``. Raises _NoCode for the hedges a rule code
        cannot hold (such a rule becomes an expression)."""
        name = list(self.inputs)[p.variable]
        negated, power, named = False, 1.0, ""
        for word in p.hedges:
            if named or (word == "not" and (negated or power != 1.0)) or (word in NAMED and power != 1.0):
                raise _NoCode
            if word == "not":
                negated = True
            elif word in POWERS:
                power *= POWERS[word]
            else:
                named = NAMED[word]
        if power not in WORDS and power != 1.0:
            raise self.fail(f"the hedges on '{name}' multiply to the exponent {power:g}, which fpid writes no word for")
        return p.variable, p.term, negated, power, named

    def atom(self, depth: int) -> Expression:
        t = self.peek()
        if t is not None and t.lower() == "not" and self.precedence == "left" and self.toks[self.k + 1:self.k + 2] == ["("]:
            self.k += 1  # jFuzzyLogic's NOT before a parenthesis
            return Negation(self.atom(depth))
        if t != "(":
            return self.premise()
        try:  # each level is a Python frame: 5000 of them were a RecursionError without file or line
            _limits.check("nesting", depth, "the nesting of parentheses")
        except ValueError as e:
            raise self.fail(str(e)) from None
        self.k += 1
        inner = self.condition(depth + 1)
        if self.next("')'") != ")":
            raise self.fail("missing ')'")
        return inner

    def condition(self, depth: int = 1) -> Expression:
        """fuzzylite's precedence (``and`` before ``or``, each from the left), or jFuzzyLogic's (``precedence``
        "left": both alike, from the left)."""
        def joined(operand: Callable[[], Expression], words: tuple[str, ...]) -> Expression:
            e = operand()
            while (t := self.peek()) is not None and t.lower() in words:
                self.k += 1
                e = Operator(t.lower(), e, operand())
            return e

        if self.precedence == "left":
            return joined(lambda: self.atom(depth), ("and", "or"))
        return joined(lambda: joined(lambda: self.atom(depth), ("and",)), ("or",))

    def rule(self) -> Rule:
        self.keyword("if")
        tree = self.condition()
        if self.peek() == ")":
            raise self.fail("unbalanced ')'")
        props = propositions(tree)
        operators = {n.name for n in _postfix(tree) if isinstance(n, Operator)}
        expression: Expression | None = None
        flat = []
        if (len(operators) > 1 or any(isinstance(n, Negation) for n in _postfix(tree)) or any(p.output for p in props)
                or len({p.variable for p in props}) < len(props)):
            expression = tree
        else:
            try:
                flat = [self.flat(p) for p in props]
            except _NoCode:
                expression = tree
        self.keyword("then")
        antecedent: list[int | float] = [0] * len(self.inputs)
        hedges = [""] * len(self.inputs)
        for i, m, neg, power, named in flat:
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
            return Rule(tuple(antecedent), tuple(consequent), weight,
                        operators.pop() if operators and expression is None else "and", tuple(hedges), tuple(chains),
                        expression)
        except ValueError as e:
            raise self.fail(str(e)) from None


def joins(rule: Rule, word: str) -> bool:
    """Whether the rule joins degrees with ``word`` ("and" or "or"), so that its rule block needs that operator."""
    if rule.expression is not None:
        return any(isinstance(n, Operator) and n.name == word for n in _postfix(rule.expression))
    return rule.connective == word and sum(1 for a in rule.antecedent if a != 0) > 1


def parse_rule(text: str, line: int, inputs: Sequence[Variable], outputs: Sequence[Variable],
               error: type[FisParseError], precedence: str = "fuzzylite") -> Rule:
    """One rule's text as an fpid :class:`Rule` (``error`` at ``line`` naming the token at fault): a flat rule
    where one connective joins distinct inputs with hedges a rule code holds, else one with an expression.
    ``precedence``: "fuzzylite" (``and`` binds before ``or``) or "left" (jFuzzyLogic: both alike, from the
    left; and ``not (...)``)."""
    return _RuleReader(text, line, inputs, outputs, error, precedence).rule()


def expression_text(fis: FIS, e: Expression, negation: bool) -> str:
    """An antecedent expression as text that fuzzylite's precedence (``and`` before ``or``) and jFuzzyLogic's
    (both alike, from the left) read as the same tree: an operand is parenthesized unless it is a proposition,
    or the left operand of its own connective. ``negation``: the language says ``not (...)`` (FCL)."""
    def text(node: Expression, parent: Operator | None, left: bool) -> str:
        if isinstance(node, Proposition):
            v = (fis.outputs if node.output else fis.inputs)[node.variable]
            words = list(node.hedges)
            if words and words[-1] == "any":  # fuzzylite reads no term after 'any'
                return f"{v.name} is {' '.join(words)}"
            return f"{v.name} is {' '.join(words + [v.mfs[node.term - 1].name])}"
        if isinstance(node, Negation):
            if not negation:
                raise ValueError("a rule negates a sub-expression (not (...)), which fuzzylite cannot say (its 'not' "
                                 "is a hedge on one proposition)")
            inner = text(node.operand, None, False)
            return f"not {inner}" if isinstance(node.operand, Negation) else f"not ({inner})"
        inner = f"{text(node.left, node, True)} {node.name} {text(node.right, node, False)}"
        return inner if parent is None or (left and parent.name == node.name) else f"({inner})"

    if expression_depth(e) > MAX_EXPRESSION_DEPTH:
        raise ValueError(f"the expression nests deeper than {MAX_EXPRESSION_DEPTH}")
    return text(e, None, False)


def rule_text(fis: FIS, rule: Rule, negation: bool = False) -> str:
    """The rule as text both languages read (lower-case keywords, as fuzzylite requires); ``negation``: the
    language says ``not (...)`` of a sub-expression (FCL; FLL cannot)."""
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
    if rule.expression is not None:
        props = [expression_text(fis, rule.expression, negation)]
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
    if d not in DEFUZZ_COUNTERPART:
        raise ValueError(f"defuzz {d!r} ({DEFUZZ_MEANINGS[d]}) cannot be written to {language}: fuzzylite has no "
                         "such method (its WeightedAverage, FCL's COGS, is fpid's 'wtaver', the average rule by rule)")
    other = DEFUZZ_COUNTERPART[d]
    raise ValueError(f"defuzz {d!r} ({DEFUZZ_MEANINGS[d]}) cannot be written to {language}: {language}'s "
                     f"{keywords[other]} is fpid's {other!r} ({DEFUZZ_MEANINGS[other]}); convert explicitly: "
                     f"fpid convert --defuzz {other}, or fpid_core.fuzzy.with_defuzz(fis, {other!r})")
