"""MATLAB ``.fis`` files: read and write.

The format is MATLAB Fuzzy Logic Toolbox's INI-like text: a ``[System]`` section, one ``[InputK]`` section per
input, one ``[OutputK]`` per output and a ``[Rules]`` section. The writer emits MATLAB's own layout
(``Version=2.0``) with every number written as its shortest exact decimal, so ``loads_fis(dumps_fis(f)) == f``
bit for bit. The reader accepts what MATLAB and fuzzylite write and the looser hand-written variants:

- ``%`` and ``#`` comments, whole-line or trailing (outside quotes); blank lines; LF, CRLF or CR line ends;
  a UTF-8 byte-order mark;
- spaces around ``=``, ``,``, ``:`` and inside brackets; commas or spaces between numbers in ``[ ]``;
- quotes around names and method values are optional where the value is unambiguous;
- section and key names in any letter case; keys in any order within a section, sections in any order;
- rule indices written as integral floats (``1.000``), as fuzzylite does;
- unknown keys (e.g. MATLAB's ``DisableStructuralChecks``, fuzzylite's ``Enabled``) are ignored in every
  section, because writers add such keys over time without changing the meaning of the ones we read.

Unknown sections are rejected: a section carries content, and dropping it silently could change the system.
Missing keys take the :class:`~fpid_core.fuzzy.FIS` defaults (methods), ``'fis'`` / ``'input1'`` / ...
(names); ``NumMFs`` and ``NumRules`` are optional but checked against the content when present. ``Type``,
``NumInputs``, ``NumOutputs`` and each variable's ``Range`` are required.

- operator names of GNU Octave's fuzzy-logic-toolkit and fuzzylite (``einstein_product``, ``algebraic_sum``,
  ``OrMethod='sum'``, ...; see :class:`~fpid_core.fuzzy.FIS`), normalised to fpid's names on reading;
- hedges in rule indices, as the toolkit and fuzzylite's FIS importer write them: the first two decimals of an
  index (``2.2`` very, ``-1.05`` not somewhat, ``3.3`` extremely, ``1.4`` very very; any ``.xy`` is the power
  xy/10, the toolkit's rule). The writer writes them back the same way.

One fpid extension: ``pwlmf``, a piecewise-linear set through points ``[x1 mu1 x2 mu2 ...]`` (MATLAB has no
such type, so MATLAB refuses a file that uses it; fpid writes it only for systems that have one, e.g. read from
FCL point lists).

Interval type-2 systems (:class:`~fpid_core.fuzzy.Type2FIS`, docs/type2.md) as MATLAB writes them:
``Type='mamdanitype2'`` or ``'sugenotype2'``, ``TypeReductionMethod=`` in ``[System]`` (karnikmendel, ekm,
iasc, eiasc; default karnikmendel), and each input set (and Mamdani output set) followed by its lower MF
``[LowerScale LowerLag]`` or ``[LowerScale LowerLagLeft LowerLagRight]``:
``MF1='NB':'gaussmf',[0.1416 -1],[0.9 0.2]``. The readers return a Type2FIS for them.

Not supported (rejected with a message): custom MF or method functions, rule codes with more than two
decimals or a hedge on index 0, NaN or Inf parameters.
"""

from __future__ import annotations

import decimal
import math
import os
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .. import _limits
from .._io import atomic_write, read_regular
from .fis import (
    AGG_METHODS,
    AND_METHODS,
    DEFUZZ_METHODS,
    FIS,
    FIS_TYPES,
    IMP_METHODS,
    OR_METHODS,
    MembershipFunction,
    Rule,
    Variable,
    _number,
    norm_name,
    own_output_settings,
    rule_code,
)
from .membership import MF_KINDS, MF_TYPES, OUTPUT_TERMS
from .type2 import TYPE_REDUCTION_METHODS, LowerMF, Type2FIS

__all__ = ["FisParseError", "dumps_fis", "loads_fis", "read_fis", "write_fis"]

# The types a .fis file holds (MATLAB's, and fpid's pwlmf).
_FIS_TYPES = tuple(t for t in MF_TYPES if MF_KINDS[t].fis)
# re.ASCII: Python's \d also matches other scripts' digits ("١"), which float() and int() would accept.
_NUMBER = re.compile(r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?", re.ASCII)
_NONFINITE = re.compile(r"[+-]?(?:inf|infinity|nan)", re.IGNORECASE)
_HEADER = re.compile(r"\[\s*([A-Za-z]+)\s*(\d*)\s*\]", re.ASCII)
_KEY = re.compile(r"[A-Za-z][A-Za-z0-9_]*")
_MF_KEY = re.compile(r"mf(\d+)", re.ASCII)
# A section or MF number longer than this is refused before int() (Python refuses over 4300 digits itself,
# with a message that names no file or line); the MF limit is far below it anyway.
_INDEX_DIGITS = 9
_RULE = re.compile(r"(?P<ant>[^,():]*),(?P<cons>[^,():]*)\((?P<w>[^()]*)\)\s*:\s*(?P<conn>[^,():]*)")
_COMMENT = "%#"
_COMMENT_CHAR = re.compile("[%#]")


class FisParseError(ValueError):
    """A malformed ``.fis`` file; the message names the line.

    Attributes
    ----------
    message : str
        What is wrong, without the location.
    line : int or None
        1-based line number in the file.
    source : str or None
        The file path, when the text came from a file.
    """

    def __init__(self, message: str, line: int | None = None, source: str | None = None) -> None:
        self.message, self.line, self.source = message, line, source
        where = ", ".join(p for p in (source, None if line is None else f"line {line}") if p)
        super().__init__(f"{where}: {message}" if where else message)

    def __reduce__(self) -> tuple:
        return (type(self), (self.message, self.line, self.source))


# -- lexing -----------------------------------------------------------------------------------------------


def _strip_comment(text: str) -> str:
    """The line without its ``%`` or ``#`` comment; comment characters inside single quotes are kept."""
    if "'" not in text:  # the usual line, without a character loop in Python
        m = _COMMENT_CHAR.search(text)
        return text if m is None else text[: m.start()]
    quoted = False
    for k, ch in enumerate(text):
        if ch == "'":
            quoted = not quoted
        elif ch in _COMMENT and not quoted:
            return text[:k]
    return text


@dataclass
class _Entry:
    key: str  # as written in the file
    value: str
    line: int


@dataclass
class _Section:
    kind: str  # system, input, output, rules
    index: int  # 1-based for input/output, 0 otherwise
    line: int
    entries: dict[str, _Entry] = field(default_factory=dict)  # lower-case key -> entry
    rows: list[tuple[str, int]] = field(default_factory=list)  # [Rules] lines

    @property
    def title(self) -> str:
        return {"system": "[System]", "rules": "[Rules]"}.get(self.kind) or f"[{self.kind.capitalize()}{self.index}]"


def _lex(lines: Sequence[str]) -> list[_Section]:
    sections: list[_Section] = []
    seen: dict[tuple[str, int], int] = {}
    for n, raw in enumerate(lines, start=1):
        text = _strip_comment(raw).strip()
        if not text:
            continue
        if text.startswith("["):
            m = _HEADER.fullmatch(text)
            if m is None:
                raise FisParseError(f"malformed section header {text!r}", n)
            kind, number = m.group(1).lower(), m.group(2)
            if kind in ("system", "rules"):
                if number:
                    raise FisParseError(f"unknown section {text!r} (expected [{kind.capitalize()}])", n)
                index = 0
            elif kind in ("input", "output"):
                if len(number) > _INDEX_DIGITS:
                    raise FisParseError(f"section number {number[:20]}... ({len(number)} digits) is too large", n)
                if not number or int(number) < 1:
                    raise FisParseError(f"section {text!r} needs a number from 1, e.g. [{kind.capitalize()}1]", n)
                index = int(number)
            else:
                raise FisParseError(
                    f"unknown section {text!r}; a .fis file has [System], [InputK], [OutputK] and [Rules]", n
                )
            if (kind, index) in seen:
                raise FisParseError(f"duplicate section {text!r} (first at line {seen[kind, index]})", n)
            seen[kind, index] = n
            sections.append(_Section(kind, index, n))
            continue
        if not sections:
            raise FisParseError(f"text before the first section: {text!r}", n)
        sec = sections[-1]
        if sec.kind == "rules":
            sec.rows.append((text, n))
            continue
        key, eq, value = text.partition("=")
        key = key.strip()
        if not eq or not _KEY.fullmatch(key):
            raise FisParseError(f"expected 'Key=value' in {sec.title}, got {text!r}", n)
        low = key.lower()
        if low in sec.entries:
            raise FisParseError(f"duplicate key {key!r} in {sec.title} (first at line {sec.entries[low].line})", n)
        sec.entries[low] = _Entry(key, value.strip(), n)
    return sections


def _string(text: str, n: int, what: str, stop: str = "") -> tuple[str, str]:
    """Read a possibly quoted string from the start of ``text``; returns (string, rest)."""
    s = text.lstrip()
    if s.startswith("'"):
        end = s.find("'", 1)
        if end < 0:
            raise FisParseError(f"unterminated quote in {what}: {text!r}", n)
        return s[1:end], s[end + 1 :]
    cut = min((i for i in (s.find(c) for c in stop) if i >= 0), default=len(s))
    value = s[:cut].strip()
    if "'" in value:
        raise FisParseError(f"stray quote in {what}: {text!r}", n)
    return value, s[cut:]


def _whole_string(entry: _Entry, what: str) -> str:
    value, rest = _string(entry.value, entry.line, what)
    if rest.strip():
        raise FisParseError(f"unexpected text after the closing quote of {what}: {entry.value!r}", entry.line)
    return value


def _choice(entry: _Entry, options: Sequence[str]) -> str:
    value = _whole_string(entry, entry.key).lower()
    if value not in options:
        raise FisParseError(f"{entry.key} must be one of {', '.join(options)}; got {value!r}", entry.line)
    return value


def _parse_number(token: str, n: int, what: str) -> float:
    token = token.strip()
    if _NONFINITE.fullmatch(token):
        raise FisParseError(f"{what} is not finite: {token!r}", n)
    if not _NUMBER.fullmatch(token):
        raise FisParseError(f"cannot read {what} {token!r} as a number", n)
    value = float(token)
    if not math.isfinite(value):
        raise FisParseError(f"{what} overflows: {token!r}", n)
    return value


def _parse_integer(token: str, n: int, what: str) -> int:
    value = _parse_number(token, n, what)
    if not value.is_integer():
        raise FisParseError(f"{what} must be an integer, got {token.strip()!r}", n)
    return int(value)


def _count(entry: _Entry) -> int:
    value = _parse_integer(_whole_string(entry, entry.key), entry.line, entry.key)
    if value < 0:
        raise FisParseError(f"{entry.key} must be >= 0, got {value}", entry.line)
    return value


def _bracket(text: str, n: int, what: str) -> tuple[list[float], str]:
    """Numbers in a leading ``[ ... ]`` list (space and/or comma separated); returns (numbers, rest)."""
    s = text.lstrip()
    if not s.startswith("["):
        raise FisParseError(f"{what} must be a bracketed list such as [0 1], got {text.strip()!r}", n)
    end = s.find("]")
    if end < 0:
        raise FisParseError(f"missing ']' in {what}: {text.strip()!r}", n)
    tokens = [t for t in re.split(r"[\s,]+", s[1:end]) if t]
    return [_parse_number(t, n, f"{what} value") for t in tokens], s[end + 1 :]


# -- interpretation ---------------------------------------------------------------------------------------


def _required(sec: _Section, key: str) -> _Entry:
    entry = sec.entries.get(key.lower())
    if entry is None:
        raise FisParseError(f"{sec.title} has no {key}= line", sec.line)
    return entry


def _mf(entry: _Entry, kind: str, n_inputs: int, type2: bool = False) -> tuple[MembershipFunction, LowerMF | None]:
    """The set of an MFk line, and its lower MF when ``type2`` (and the set is not a Sugeno output term)."""
    n, at = entry.line, entry.key
    name, rest = _string(entry.value, n, f"{at} name", ":")
    rest = rest.lstrip()
    if not rest.startswith(":"):
        raise FisParseError(f"{at} must look like 'name':'type',[params], got {entry.value!r}", n)
    mf_type, rest = _string(rest[1:], n, f"{at} type", ",[")
    mf_type = mf_type.lower()
    rest = rest.lstrip()
    if not rest.startswith(","):
        raise FisParseError(f"{at} must look like 'name':'type',[params], got {entry.value!r}", n)
    if mf_type not in MF_TYPES or not MF_KINDS[mf_type].fis:
        raise FisParseError(
            f"{at} '{name}': unknown membership function type {mf_type!r}; supported: {', '.join(_FIS_TYPES)}", n
        )
    if kind == "input" and mf_type in OUTPUT_TERMS:
        raise FisParseError(f"{at} '{name}': {mf_type} is a Sugeno output term, not an input set", n)
    params, rest = _bracket(rest[1:], n, f"{at} parameter")
    lower = None
    rest = rest.strip()
    if type2 and mf_type not in OUTPUT_TERMS:
        if not rest.startswith(","):
            raise FisParseError(
                f"{at} '{name}': a set of a type-2 system needs its lower MF [LowerScale LowerLag] after the "
                "parameters, e.g. ,[1 0.2]", n)
        values, rest = _bracket(rest[1:], n, f"{at} lower MF")
        if len(values) not in (2, 3):
            raise FisParseError(
                f"{at} '{name}': the lower MF takes [LowerScale LowerLag] or [LowerScale LowerLagLeft "
                f"LowerLagRight], got {len(values)} numbers", n)
        try:
            lower = LowerMF(values[0], tuple(values[1:]))
        except ValueError as e:
            raise FisParseError(f"{at} '{name}': {e}", n) from None
        rest = rest.strip()
    elif rest.startswith(",") and rest[1:].lstrip().startswith("["):
        raise FisParseError(
            f"{at} '{name}': a lower MF [LowerScale LowerLag] belongs to a type-2 system (Type='mamdanitype2' or "
            "'sugenotype2'; a Sugeno system's outputs stay type-1)", n)
    if rest:
        raise FisParseError(f"{at}: unexpected text after the parameter list: {rest!r}", n)
    mf_kind = MF_KINDS[mf_type]
    want = n_inputs + 1 if mf_type == "linear" else mf_kind.count
    if want is None:
        if len(params) < 4 or len(params) % 2:
            raise FisParseError(
                f"{at} '{name}': {mf_type} takes points {mf_kind.signature}, an even number >= 4, got {len(params)}", n
            )
    elif len(params) != want:
        order = f"[p1 .. p{n_inputs} k]" if mf_type == "linear" else mf_kind.signature
        raise FisParseError(f"{at} '{name}': {mf_type} takes {want} parameters {order}, got {len(params)}", n)
    try:
        return MembershipFunction(name, mf_type, tuple(params)), lower
    except ValueError as e:
        raise FisParseError(f"{at} '{name}': {_CORE_MF.sub('', str(e), count=1)}", n) from None


@dataclass
class _VarInfo:
    variable: Variable
    header: int
    mf_lines: list[int]
    lower: tuple[LowerMF, ...] = ()  # type-2: one per set


def _variable(sec: _Section, n_inputs: int, type2: bool = False) -> _VarInfo:
    entry = sec.entries.get("name")
    name = _whole_string(entry, "Name") if entry else f"{sec.kind}{sec.index}"
    rng = _required(sec, "Range")
    bounds, rest = _bracket(rng.value, rng.line, "Range")
    if rest.strip():
        raise FisParseError(f"unexpected text after Range: {rest.strip()!r}", rng.line)
    if len(bounds) != 2:
        raise FisParseError(f"Range must hold two numbers [lo hi], got {len(bounds)}", rng.line)
    if not bounds[0] < bounds[1]:
        raise FisParseError(f"Range must be increasing, got [{bounds[0]!r} {bounds[1]!r}]", rng.line)
    mf_entries: dict[int, _Entry] = {}
    for low, e in sec.entries.items():
        m = _MF_KEY.fullmatch(low)
        if m:
            if len(m.group(1)) > _INDEX_DIGITS:
                raise FisParseError(f"{e.key[:22]}... ({len(m.group(1))} digits): the MF number is too large", e.line)
            k = int(m.group(1))
            if k in mf_entries:  # MF1 and MF01
                raise FisParseError(f"{e.key} repeats {mf_entries[k].key} (line {mf_entries[k].line})", e.line)
            mf_entries[k] = e
    for k in sorted(mf_entries):
        if k < 1 or (k > 1 and k - 1 not in mf_entries):
            missing = "" if k < 1 else f" without MF{k - 1}"
            raise FisParseError(f"{mf_entries[k].key}{missing}: MF keys must run MF1, MF2, ...", mf_entries[k].line)
    count = sec.entries.get("nummfs")
    if count is not None and _count(count) != len(mf_entries):
        raise FisParseError(
            f"NumMFs={_count(count)} but {sec.title} defines {len(mf_entries)} membership functions", count.line
        )
    parsed = [_mf(mf_entries[k], sec.kind, n_inputs, type2) for k in sorted(mf_entries)]
    return _VarInfo(
        Variable(name, (bounds[0], bounds[1]), tuple(mf for mf, _ in parsed)),
        sec.line,
        [mf_entries[k].line for k in sorted(mf_entries)],
        tuple(lo for _, lo in parsed if lo is not None),
    )


def _rule(text: str, n: int, inputs: Sequence[Variable], outputs: Sequence[Variable]) -> Rule:
    m = _RULE.fullmatch(text)
    if m is None:
        raise FisParseError(f"expected a rule 'i1 .. im, o1 .. on (weight) : 1|2', got {text!r}", n)

    def indices(part: str, vars_: Sequence[Variable], kind: str) -> tuple[int | float, ...]:
        tokens = part.split()
        if len(tokens) != len(vars_):
            raise FisParseError(
                f"rule has {len(tokens)} {kind} indices, expected {len(vars_)} (Num{kind.capitalize()}s)", n
            )
        out: list[int | float] = []
        for k, (tok, var) in enumerate(zip(tokens, vars_), start=1):
            _parse_number(tok, n, f"{kind} {k} index")
            # The decimal text, not its binary value, says whether a code has two decimals ("1.30" from the
            # toolkit, "3.200" from fuzzylite): 1.3 * 100 is 130.00000000000003 in binary.
            hundredths = decimal.Decimal(tok) * 100
            if hundredths != hundredths.to_integral_value():
                raise FisParseError(
                    f"{kind} {k} index {tok!r} is not a hedge code: a hedge takes the first two decimals of an MF "
                    "index (.05 somewhat, .2 very, .3 extremely, .4 very very, any other .xy the power xy/10)",
                    n,
                )
            h = int(hundredths)
            idx, hedge = divmod(abs(h), 100)
            if hedge and idx == 0:
                raise FisParseError(f"{kind} {k} index {tok!r} hedges no membership function (index 0)", n)
            if idx > len(var.mfs):
                signed = -idx if h < 0 else idx
                raise FisParseError(
                    f"{kind} {k} index {signed} out of range: '{var.name}' has {len(var.mfs)} membership functions", n
                )
            code = rule_code(f"{kind} {k} index", h / 100 if hedge else (-idx if h < 0 else idx))
            out.append(code)
        return tuple(out)

    antecedent = indices(m.group("ant"), inputs, "input")
    consequent = indices(m.group("cons"), outputs, "output")
    weight = _parse_number(m.group("w"), n, "rule weight")
    if not 0.0 <= weight <= 1.0:
        raise FisParseError(f"rule weight must be in [0, 1], got {weight!r}", n)
    conn = _parse_number(m.group("conn"), n, "rule connective")
    if conn not in (1.0, 2.0):
        raise FisParseError(f"rule connective must be 1 (AND) or 2 (OR), got {m.group('conn').strip()!r}", n)
    return Rule(antecedent, consequent, weight, "and" if conn == 1.0 else "or")


_CORE_VAR = re.compile(r"(inputs|outputs)(?:\[(\d+)\](?: '[^']*')?)?(?:\.mfs\[(\d+)\] '([^']*)' \(\w+\))?: (.*)", re.S)
_CORE_RULE = re.compile(r"rules\[(\d+)\]: (.*)", re.S)
_CORE_LOWER = re.compile(r"(input|output)_lower\[(\d+)\]\[(\d+)\] '([^']*)' \(\w+\): (.*)", re.S)
_CORE_MF = re.compile(r"^membership '[^']*' \(\w+\): ")


def _locate(
    msg: str, sys_: _Section, rs: _Section, infos: dict[str, list[_VarInfo]], count_line: dict[str, int]
) -> FisParseError:
    """The C++ core's structural message ("inputs[1].mfs[2] ...", 0-based) as a FisParseError at its line."""
    m = _CORE_LOWER.fullmatch(msg)
    if m:
        kind, i, k = m.group(1), int(m.group(2)), int(m.group(3))
        return FisParseError(f"[{kind.capitalize()}{i + 1}] MF{k + 1} '{m.group(4)}': {m.group(5)}",
                             infos[kind][i].mf_lines[k])
    m = _CORE_RULE.fullmatch(msg)
    if m:
        r = int(m.group(1))
        return FisParseError(f"rule {r + 1}: {m.group(2)}", rs.rows[r][1])
    m = _CORE_VAR.fullmatch(msg)
    if m:
        kind = m.group(1)[:-1]
        if m.group(2) is None:
            return FisParseError(m.group(5), count_line[kind])
        i = int(m.group(2))
        info, title = infos[kind][i], f"[{kind.capitalize()}{i + 1}]"
        if m.group(3) is None:
            return FisParseError(f"{title}: {m.group(5)}", info.header)
        k = int(m.group(3))
        return FisParseError(f"{title} MF{k + 1} '{m.group(4)}': {m.group(5)}", info.mf_lines[k])
    if msg.startswith("defuzz"):
        entry = sys_.entries.get("defuzzmethod") or sys_.entries["type"]
        return FisParseError(f"DefuzzMethod{msg[len('defuzz') :]}", entry.line)
    return FisParseError(msg, sys_.line)


def _lines(text: str, what: str = ".fis") -> list[str]:
    """The lines of ``text`` (any line ends, a byte-order mark dropped) under the fis_bytes and fis_line limits
    (also the FLL and FCL readers')."""
    _limits.check("fis_bytes", len(text), f"the length of the {what} text in characters")
    lines = text.lstrip("\ufeff").replace("\r\n", "\n").replace("\r", "\n").split("\n")
    longest = max(range(len(lines)), key=lambda k: len(lines[k]))
    try:
        _limits.check("fis_line", len(lines[longest]), "the length of this line in characters")
    except ValueError as e:
        raise FisParseError(str(e), longest + 1) from None
    return lines


def _system_type(sys_: _Section) -> tuple[str, bool, str]:
    # [System] Type (type-1 or type-2 Mamdani / Sugeno) and a type-2 system's TypeReductionMethod.
    type_entry = _required(sys_, "Type")
    fis_type = _whole_string(type_entry, "Type").lower()
    type2 = fis_type in ("mamdanitype2", "sugenotype2")
    if type2:
        fis_type = fis_type[: -len("type2")]
    if fis_type not in FIS_TYPES:
        raise FisParseError(
            f"Type must be one of {', '.join(FIS_TYPES)}, mamdanitype2, sugenotype2; got {fis_type!r}", type_entry.line
        )
    reduction = "karnikmendel"
    tr_entry = sys_.entries.get("typereductionmethod")
    if tr_entry is not None:
        if not type2:
            raise FisParseError(f"TypeReductionMethod belongs to a type-2 system; Type='{fis_type}' is type-1",
                                tr_entry.line)
        reduction = _choice(tr_entry, TYPE_REDUCTION_METHODS)
    return fis_type, type2, reduction


def _methods(sys_: _Section) -> dict[str, Any]:
    # The operator and defuzzification methods [System] names (FIS's keywords; absent ones keep its defaults).
    methods: dict[str, Any] = {}
    for key, arg, options in (
        ("AndMethod", "and_method", AND_METHODS),
        ("OrMethod", "or_method", OR_METHODS),
        ("ImpMethod", "imp_method", IMP_METHODS),
        ("AggMethod", "agg_method", AGG_METHODS),
        ("DefuzzMethod", "defuzz", DEFUZZ_METHODS),
    ):
        entry = sys_.entries.get(key.lower())
        if entry is not None:
            if options is DEFUZZ_METHODS:
                methods[arg] = _choice(entry, options)
                continue
            try:
                methods[arg] = norm_name(entry.key, _whole_string(entry, entry.key), options)
            except ValueError as e:
                raise FisParseError(str(e), entry.line) from None
    return methods


def _variables(sys_: _Section, sections: list[_Section], type2: bool) -> tuple[dict[str, list[_VarInfo]], dict[str, int]]:
    # The [InputN] and [OutputN] sections NumInputs / NumOutputs announce, and the line of each count.
    infos: dict[str, list[_VarInfo]] = {}
    count_line: dict[str, int] = {}
    for kind in ("input", "output"):
        key = f"Num{kind.capitalize()}s"
        entry = _required(sys_, key)
        want = _count(entry)
        count_line[kind] = entry.line
        if want < 1:
            raise FisParseError(f"{key} must be >= 1, got {want}", entry.line)
        secs = {s.index: s for s in sections if s.kind == kind}
        for idx, s in sorted(secs.items()):
            if idx > want:
                raise FisParseError(f"section {s.title} but {key}={want} (line {entry.line})", s.line)
        for idx in range(1, want + 1):
            if idx not in secs:
                raise FisParseError(f"{key}={want} but there is no [{kind.capitalize()}{idx}] section", entry.line)
        n_in = _count(sys_.entries["numinputs"])
        infos[kind] = [_variable(secs[idx], n_in, type2) for idx in range(1, want + 1)]
    return infos, count_line


def _check_sugeno_sets(outputs: list[_VarInfo]) -> None:
    # fpid reads other sets on a weighted output from FLL and FCL as fuzzylite's Tsukamoto outputs; MATLAB has none.
    for info in outputs:
        for mf, line in zip(info.variable.mfs, info.mf_lines):
            if mf.type not in OUTPUT_TERMS + ("functionmf",):
                raise FisParseError(f"output '{info.variable.name}' MF '{mf.name}' is {mf.type}: a Sugeno output's "
                                    "MFs are constant or linear in a .fis file", line)


def _parse(text: str, clamp_inputs: bool, no_fire_value: float | None) -> FIS | Type2FIS:
    lines = _lines(text)
    sections = _lex(lines)
    mf_keys = [e.line for s in sections if s.kind in ("input", "output") for k, e in s.entries.items() if _MF_KEY.fullmatch(k)]
    try:
        _limits.check("mfs", len(mf_keys), "the number of membership functions")
    except ValueError as e:
        raise FisParseError(str(e), mf_keys[0]) from None
    last_line = max(1, len(lines) - (lines[-1] == ""))
    system = [s for s in sections if s.kind == "system"]
    if not system:
        raise FisParseError("the file has no [System] section", 1)
    sys_ = system[0]
    rules_sec = [s for s in sections if s.kind == "rules"]
    if not rules_sec:
        raise FisParseError("the file has no [Rules] section", last_line)

    fis_type, type2, reduction = _system_type(sys_)
    name_entry = sys_.entries.get("name")
    name = _whole_string(name_entry, "Name") if name_entry else "fis"
    methods = _methods(sys_)
    infos, count_line = _variables(sys_, sections, type2)
    if fis_type == "sugeno":
        _check_sugeno_sets(infos["output"])
    inputs = [v.variable for v in infos["input"]]
    outputs = [v.variable for v in infos["output"]]
    rs = rules_sec[0]
    try:
        _limits.check("rules", len(rs.rows), "the number of rules")
    except ValueError as e:
        raise FisParseError(str(e), rs.line) from None
    rules = [_rule(t, n, inputs, outputs) for t, n in rs.rows]
    nr = sys_.entries.get("numrules")
    if nr is not None and _count(nr) != len(rules):
        raise FisParseError(f"NumRules={_count(nr)} but [Rules] (line {rs.line}) holds {len(rules)} rules", nr.line)

    fis = FIS(
        name,
        fis_type,
        inputs=inputs,
        outputs=outputs,
        rules=rules,
        clamp_inputs=clamp_inputs,
        no_fire_value=no_fire_value,
        **methods,
    )
    try:
        fis.validate()
        if not type2:
            return fis
        t2 = Type2FIS(
            fis,
            [v.lower for v in infos["input"]],
            None if fis_type == "sugeno" else [v.lower for v in infos["output"]],
            type_reduction=reduction,
        )
        t2.validate()
    except ValueError as e:
        raise _locate(str(e), sys_, rs, infos, count_line) from None
    return t2


def _options(clamp_inputs: Any, no_fire_value: Any) -> tuple[bool, float | None]:
    if not isinstance(clamp_inputs, bool):
        raise TypeError(f"clamp_inputs must be True or False, got {clamp_inputs!r}")
    return clamp_inputs, None if no_fire_value is None else _number("no_fire_value", no_fire_value)


def loads_fis(text: str, *, clamp_inputs: bool = False, no_fire_value: float | None = None) -> FIS | Type2FIS:
    """Parse the text of a MATLAB ``.fis`` file.

    Parameters
    ----------
    text : str
        The file's content.
    clamp_inputs : bool, optional
        Passed to :class:`FIS` (not part of the ``.fis`` format). Default False.
    no_fire_value : float or None, optional
        Passed to :class:`FIS` (not part of the ``.fis`` format). Default None (middle of the output range).

    Returns
    -------
    FIS, or Type2FIS for a type-2 file (``Type='mamdanitype2'`` / ``'sugenotype2'``)

    Raises
    ------
    FisParseError
        If the text is not a valid ``.fis`` file; ``line`` is the 1-based line at fault.
    """
    if not isinstance(text, str):
        raise TypeError(f"text must be a str, got {type(text).__name__}")
    clamp, no_fire = _options(clamp_inputs, no_fire_value)
    return _parse(text, clamp, no_fire)


def read_fis(path: str | os.PathLike, *, clamp_inputs: bool = False, no_fire_value: float | None = None) -> FIS | Type2FIS:
    """Read a MATLAB ``.fis`` file.

    Parameters
    ----------
    path : str or path-like
    clamp_inputs : bool, optional
        Passed to :class:`FIS` (not part of the ``.fis`` format). Default False.
    no_fire_value : float or None, optional
        Passed to :class:`FIS` (not part of the ``.fis`` format). Default None (middle of the output range).

    Returns
    -------
    FIS, or Type2FIS for a type-2 file (``Type='mamdanitype2'`` / ``'sugenotype2'``)

    Raises
    ------
    FisParseError
        If the file is not a valid ``.fis`` file; the message names the file and the line.
    OSError
        If the file cannot be read.

    Notes
    -----
    The accepted syntax (comments, spacing, optional quotes, ignored keys) is described in the module
    documentation of :mod:`fpid_core.fuzzy.fis_io`. The file is decoded as UTF-8 and, failing that, as
    Latin-1 (what MATLAB writes on many Windows systems).
    """
    clamp, no_fire = _options(clamp_inputs, no_fire_value)
    data = read_regular(path, ".fis file", "fis_bytes")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        text = data.decode("latin-1")
    try:
        return _parse(text, clamp, no_fire)
    except FisParseError as e:
        raise FisParseError(e.message, e.line, os.fspath(path)) from None


# -- writing ----------------------------------------------------------------------------------------------


def _fmt(x: float) -> str:
    """Shortest decimal that reads back to exactly ``x`` (integral values without '.0', as MATLAB)."""
    s = repr(float(x))
    return s[:-2] if s.endswith(".0") else s


def _quoted(name: str, what: str) -> str:
    if "'" in name or "\n" in name or "\r" in name:
        raise ValueError(f"{what} {name!r} cannot be written to a .fis file: it contains a quote or a line break")
    return f"'{name}'"


def own_settings_refusal(fis: FIS, what: str) -> str:
    """Why ``what`` (a format with one method and one sample count per system) cannot hold ``fis``, whose outputs
    have their own: the outputs and their settings named."""
    own = own_output_settings(fis)
    return (f"FIS '{fis.name}': outputs with their own defuzzification or samples ({', '.join(own)}) cannot be "
            f"written to {what}, which has one DefuzzMethod per system and no sample count: write FLL, which holds "
            "both per output")


def dumps_fis(fis: FIS | Type2FIS) -> str:
    """The text of a MATLAB ``.fis`` file describing ``fis``.

    MATLAB's layout (``Version=2.0``); numbers are written as their shortest exact decimal, so reading the
    text back gives a bit-identical system. ``clamp_inputs``, ``no_fire_value`` and the outputs'
    ``lock_previous`` are not stored (:func:`~fpid_core.fuzzy.formats.dropped_settings` names them).
    Names are written inside single quotes as they are; this reader keeps ``%`` and ``#`` inside quotes,
    but fuzzylite's importer treats ``#`` as a comment anywhere, so portable names avoid both.

    Raises
    ------
    ValueError
        If the system is not valid, or a name holds a quote or a line break.
    """
    t2 = fis if isinstance(fis, Type2FIS) else None
    if t2 is not None:
        t2.validate()
        fis = t2.upper
    if not isinstance(fis, FIS):
        raise TypeError(f"fis must be a FIS or Type2FIS, got {type(fis).__name__}")
    fis.validate()
    if fis.mixed:
        raise ValueError(own_settings_refusal(fis, ".fis"))
    for v in fis.outputs:
        if fis.type == "sugeno" and v.mfs[0].type not in OUTPUT_TERMS + ("functionmf",):
            raise ValueError(f"output '{v.name}' holds fuzzylite's Tsukamoto sets ('{v.mfs[0].name}' {v.mfs[0].type}), "
                             "which a .fis Sugeno output cannot (constant or linear): write FLL or FCL")
    out = [
        "[System]",
        f"Name={_quoted(fis.name, 'FIS name')}",
        f"Type='{fis.type}type2'" if t2 else f"Type='{fis.type}'",
        "Version=3.0" if t2 else "Version=2.0",
        f"NumInputs={fis.n_inputs}",
        f"NumOutputs={fis.n_outputs}",
        f"NumRules={len(fis.rules)}",
        f"AndMethod='{fis.and_method}'",
        f"OrMethod='{fis.or_method}'",
        f"ImpMethod='{fis.imp_method}'",
        f"AggMethod='{fis.agg_method}'",
        f"DefuzzMethod='{fis.defuzz}'",
    ]
    if t2 is not None:
        out.append(f"TypeReductionMethod='{t2.type_reduction}'")
    lowers = {"Input": t2.input_lower if t2 else (), "Output": t2.output_lower if t2 else ()}
    for kind, vars_ in (("Input", fis.inputs), ("Output", fis.outputs)):
        for i, v in enumerate(vars_, start=1):
            out += [
                "",
                f"[{kind}{i}]",
                f"Name={_quoted(v.name, f'{kind.lower()} name')}",
                f"Range=[{_fmt(v.range[0])} {_fmt(v.range[1])}]",
                f"NumMFs={len(v.mfs)}",
            ]
            for k, mf in enumerate(v.mfs, start=1):
                params = " ".join(_fmt(p) for p in mf.params)
                line = f"MF{k}={_quoted(mf.name, 'membership function name')}:'{mf.type}',[{params}]"
                if lowers[kind]:
                    lo = lowers[kind][i - 1][k - 1]
                    line += f",[{' '.join(_fmt(p) for p in (lo.scale, *lo.lag))}]"
                out.append(line)
    for v in fis.inputs + fis.outputs:
        for mf in v.mfs:
            if not MF_KINDS[mf.type].fis:
                raise ValueError(f"set '{mf.name}' of '{v.name}' ({mf.type}, fuzzylite's shape) cannot be written to a "
                                 ".fis file: MATLAB has no such type (FLL and FCL hold it)")
    out += ["", "[Rules]"]
    for k, r in enumerate(fis.rules, start=1):
        if r.expression is not None:
            raise ValueError(f"rule {k}: its antecedent is an expression (and / or mixed, not (...), a variable named "
                             "twice or an output read by the rule), which a .fis rule row cannot say: one index per "
                             "input and one connective (FLL and FCL hold it)")
        if r.consequent_hedges:
            h = next(h for h in r.consequent_hedges if h)
            raise ValueError(f"rule {k}: fuzzylite's consequent hedge {h!r} (on the activation degree) cannot be "
                             "written to a .fis file: a .fis consequent's hedge code hedges the output set (FLL and "
                             "FCL hold it)")
        if r.hedges:
            h = next(h for h in r.hedges if h)
            raise ValueError(f"rule {k}: fuzzylite's hedge {h!r} cannot be written to a .fis file: no rule code means "
                             "it (the toolkit reads .3 as mu^3, fuzzylite's importer as its Extremely; FLL and FCL "
                             "hold it)")
        # A hedged code is a float with two decimals ("2.2", "-1.05"); _fmt writes it as its shortest decimal.
        ant = " ".join(_fmt(a) if isinstance(a, float) else str(a) for a in r.antecedent)
        cons = " ".join(_fmt(c) if isinstance(c, float) else str(c) for c in r.consequent)
        out.append(f"{ant}, {cons} ({_fmt(r.weight)}) : {1 if r.connective == 'and' else 2}")
    return "\n".join(out) + "\n"


def write_fis(fis: FIS | Type2FIS, path: str | os.PathLike) -> Path:
    """Write ``fis`` to a MATLAB ``.fis`` file, atomically.

    The text goes to a temporary file in the destination folder, which then replaces ``path`` in one step,
    so a reader never sees a half-written file and a failed write leaves any previous file untouched.

    Parameters
    ----------
    fis : FIS
    path : str or path-like

    Returns
    -------
    pathlib.Path
        ``path``, so that ``read_fis(write_fis(fis, path))`` reads it back.

    Raises
    ------
    ValueError
        If the system is not valid or cannot be written (see :func:`dumps_fis`).
    OSError
        If the folder is not writable.
    """
    return atomic_write(path, dumps_fis(fis).encode("utf-8"))
