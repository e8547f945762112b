"""MATLAB .fis import and export (MATLAB's format, as docs/conventions.md and the .fis notes in fuzzy/fis_io.py describe it).

References: the paper's Table 1 typed from the text, the C++ preset ``paper_flc()``, and fuzzylite's own
FIS importer (the C++ library, Debian's libfuzzylite-dev: pyfuzzylite 8 has no FIS importer), whose result
is evaluated by pyfuzzylite.
"""

from __future__ import annotations

import math
import os
import pickle
import re
import subprocess
from pathlib import Path

import numpy as np
import pytest
from conftest import build_fuzzylite_program
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from fpid_core.fuzzy import (
    FIS,
    FisParseError,
    MembershipFunction,
    Rule,
    Variable,
    dumps_fis,
    fis_io,
    loads_fis,
    paper_flc,
    read_fis,
    write_fis,
)
from fpid_core.fuzzy.fis import AGG_METHODS, AND_METHODS, FUZZYLITE_DEFUZZ, IMP_METHODS, OR_METHODS, split_code

DATA = Path(__file__).parent / "data"
SAMPLES = ["paper_flc", "tipper", "sugeno", "all_mfs", "fuzzylite_style"]
TIPPER = (DATA / "tipper.fis").read_text()
SUGENO = (DATA / "sugeno.fis").read_text()


def grid(fis: FIS, n: int = 13, margin: float = 0.0) -> np.ndarray:
    """Points on a regular grid over the input ranges (widened by ``margin`` of each span)."""
    axes = [
        np.linspace(lo - margin * (hi - lo), hi + margin * (hi - lo), n) for lo, hi in (v.range for v in fis.inputs)
    ]
    return np.array(np.meshgrid(*axes)).reshape(len(axes), -1).T


def _bits(fis: FIS) -> list[str]:
    """Bit patterns of every number in the system (== alone would accept -0.0 for 0.0)."""
    out = []
    for v in fis.inputs + fis.outputs:
        out += [x.hex() for x in v.range] + [p.hex() for mf in v.mfs for p in mf.params]
    return out + [r.weight.hex() for r in fis.rules]


def replace(text: str, old: str, new: str) -> str:
    assert old in text, old  # the test itself would be wrong otherwise
    return text.replace(old, new)


# -- round trips --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", SAMPLES)
def test_round_trip_is_exact(name, tmp_path):
    f = read_fis(DATA / f"{name}.fis")
    g = read_fis(write_fis(f, tmp_path / f"{name}.fis"))
    assert g == f
    X = grid(f, margin=0.2)
    for sampling in ("linspace", "midpoint"):
        assert np.array_equal(f.evaluate(X, sampling=sampling), g.evaluate(X, sampling=sampling))
    assert dumps_fis(g) == dumps_fis(f)


def test_paper_file_is_the_paper_controller():
    f = read_fis(DATA / "paper_flc.fis", clamp_inputs=True)
    assert f == paper_flc()
    X = grid(f, n=21, margin=0.5)  # outside [-1, 1] too: clamping is an option, not file content
    assert np.array_equal(f.evaluate(X), paper_flc().evaluate(X))


def test_paper_file_rules_are_table_1():
    # Rows: change of error NB..PB; columns: error NB..PB; as printed in the paper.
    table1 = """PB PB PB PB PM PS Z
                PB PB PB PM PS Z NS
                PB PM PM PS Z NS NS
                PM PM PS Z NS NM NM
                PS PS Z NS NM NM NB
                PS Z NS NM NB NB NB
                Z NS NM NB NB NB NB"""
    rows = [r.split() for r in table1.splitlines()]
    f = read_fis(DATA / "paper_flc.fis")
    labels = f.outputs[0].mf_names
    assert labels == ("NB", "NM", "NS", "Z", "PS", "PM", "PB")
    assert len(f.rules) == 49
    seen = set()
    for r in f.rules:
        e, ce = r.antecedent
        assert r.consequent[0] > 0 and r.weight == 1.0 and r.connective == "and"
        assert labels[r.consequent[0] - 1] == rows[ce - 1][e - 1]
        seen.add((e, ce))
    assert len(seen) == 49
    centres = [mf.params[1] for mf in f.inputs[0].mfs]
    assert np.allclose(centres, np.linspace(-1, 1, 7), rtol=0, atol=1e-15)
    assert all(mf.type == "gaussmf" and mf.params[0] == 0.1416 for v in f.inputs + f.outputs for mf in v.mfs)


def test_paper_file_is_what_the_writer_emits():
    assert (DATA / "paper_flc.fis").read_text() == dumps_fis(paper_flc())


def test_writer_uses_matlab_layout():
    text = dumps_fis(paper_flc())
    lines = text.splitlines()
    assert lines[:12] == [
        "[System]",
        "Name='paper_flc'",
        "Type='mamdani'",
        "Version=2.0",
        "NumInputs=2",
        "NumOutputs=1",
        "NumRules=49",
        "AndMethod='min'",
        "OrMethod='max'",
        "ImpMethod='min'",
        "AggMethod='max'",
        "DefuzzMethod='centroid'",
    ]
    assert "[Input1]\nName='E'\nRange=[-1 1]\nNumMFs=7\nMF1='NB':'gaussmf',[0.1416 -1]\n" in text
    assert "MF2='NM':'gaussmf',[0.1416 -0.6666666666666667]" in text
    assert "\n[Rules]\n1 1, 7 (1) : 1\n" in text  # E = NB, CE = NB -> PB
    assert text.endswith("7 7, 1 (1) : 1\n") and "\r" not in text
    sugeno = dumps_fis(loads_fis(SUGENO))
    assert "MF2='line':'linear',[1.5 -2 0.25]" in sugeno and "MF1='zero':'constant',[0]" in sugeno
    assert "2 1, 3 (0.75) : 1" in sugeno and "2 -2, 2 (1) : 2" in sugeno


def _extreme_sigmas() -> tuple[float, float]:
    """The smallest and largest sigma the engine accepts (2 sigma^2 a normal finite double), found bit by bit."""
    lo = float(np.nextafter(np.sqrt(2.2250738585072014e-308 / 2), 0.0))
    while not 2.0 * lo * lo >= 2.2250738585072014e-308:
        lo = np.nextafter(lo, 1.0)
    hi = float(np.nextafter(np.sqrt(1.7976931348623157e308 / 2), np.inf))
    while not 2.0 * hi * hi <= 1.7976931348623157e308:
        hi = np.nextafter(hi, 0.0)
    return float(lo), float(hi)


SIGMA_MIN, SIGMA_MAX = _extreme_sigmas()


def test_writer_numbers_are_bit_exact():
    awkward = [0.1 + 0.2, 1e-300, 5e-324, 1.7976931348623157e308, -0.0, 1 / 3, 2.0**-1074 * 3, 123456789.123456789]
    f = FIS("awkward", "sugeno")
    # The extreme sigmas the engine accepts (a subnormal sigma is refused; subnormals stay in the linear term).
    f.add_input("x", (-1e-300, 1e300), [MembershipFunction("g", "gaussmf", (SIGMA_MIN, -0.0)),
                                        MembershipFunction("h", "gaussmf", (SIGMA_MAX, 5e-324))])
    f.add_input("y", (0.1, 0.30000000000000004), [MembershipFunction("s", "sigmf", (awkward[0], awkward[1]))])
    f.add_output(
        "z",
        (-1.7976931348623157e308, 1.7976931348623157e308),
        [
            MembershipFunction("c", "constant", (awkward[7],)),
            MembershipFunction("l", "linear", tuple(awkward[2:5])),
        ],
    )
    f.add_rule([1, -1], [2], weight=awkward[5])
    g = loads_fis(dumps_fis(f))
    assert g == f

    assert _bits(g) == _bits(f)
    assert "-0" in dumps_fis(f).split("MF1='g':'gaussmf',[")[1].split("]")[0]


# -- loose syntax -------------------------------------------------------------------------------------------


def _reorder_keys(text: str) -> str:
    blocks = text.strip("\n").split("\n\n")
    out = []
    for b in blocks:
        head, *body = b.split("\n")
        out.append("\n".join([head] + (body if head == "[Rules]" else body[::-1])))
    return "\n\n".join(out) + "\n"


def _reorder_sections(text: str) -> str:
    blocks = text.strip("\n").split("\n\n")
    return "\n\n".join(blocks[::-1]) + "\n"


def _fuzzylite_rules(text: str) -> str:
    """Rules rewritten as fuzzylite's writer does: ``1.000 1.000 , 7.000 (1.000) : 1``."""
    head, rules = text.split("[Rules]\n")

    def one(line: str) -> str:
        m = re.fullmatch(r"(.*), (.*) \((.*)\) : (\d)", line)
        ant, cons = (" ".join(f"{float(x):.3f}" for x in g.split()) for g in m.group(1, 2))
        return f"{ant} , {cons} ({float(m.group(3)):.3f}) : {m.group(4)}"

    return head + "[Rules]\n" + "".join(one(r) + "\n" for r in rules.splitlines())


LOOSE = {
    "float_indices": lambda t: _fuzzylite_rules(t),
    "spaces_around_separators": lambda t: replace(
        replace(t, "1 1, 1 (1) : 2", "  1   1 ,  1  ( 1 )  :  2  "), "3 -1, 3 (0.5) : 1", "3 -1,3(0.5):1"
    ),
    "spaces_inside_brackets": lambda t: replace(
        replace(t, "[0 5 10]", "[  0   5\t10 ]"), "Range=[0 30]", "Range=[ 0  30 ]"
    ),
    "commas_in_brackets": lambda t: replace(replace(t, "[0 5 10]", "[0, 5, 10]"), "[2.5 15]", "[2.5,15]"),
    "spaces_around_equals_and_colon": lambda t: replace(
        replace(t, "NumMFs=3", "NumMFs = 3"), "MF1='poor':'trapmf',[", "MF1 = 'poor' : 'trapmf' , ["
    ),
    "whole_line_comments": lambda t: (
        "% written by hand\n"
        + replace(replace(t, "[Input2]\n", "% the food\n[Input2]\n"), "[Rules]\n", "[Rules]\n   % rule list\n")
    ),
    "trailing_comments": lambda t: re.sub(r"^(\S.*)$", r"\1 % note, with [brackets] and 'quotes'", t, flags=re.M),
    "hash_comments": lambda t: "#Code automatically generated\n" + replace(t, "NumRules=4", "NumRules=4 # four"),
    "blank_lines": lambda t: t.replace("\n", "\n\n  \n"),
    "crlf": lambda t: t.replace("\n", "\r\n"),
    "cr_only": lambda t: t.replace("\n", "\r"),
    "byte_order_mark": lambda t: "\ufeff" + t,
    "no_final_newline": lambda t: t.rstrip("\n"),
    "unquoted_values": lambda t: t.replace("'", ""),
    "keys_in_any_order": _reorder_keys,
    "sections_in_any_order": _reorder_sections,
    "letter_case": lambda t: replace(
        replace(replace(replace(t, "[System]", "[system]"), "NumInputs", "numinputs"), "'trimf'", "'TriMF'"),
        "AndMethod='min'",
        "ANDMETHOD='Min'",
    ),
    "unknown_keys_ignored": lambda t: replace(
        replace(t, "Version=2.0", "Version=2.0\nDisableStructuralChecks=0"), "Name='food'", "Name='food'\nEnabled=1"
    ),
    "optional_counts": lambda t: re.sub(r"^Num(MFs|Rules)=\d+\n", "", t, flags=re.M),
    "number_spellings": lambda t: replace(replace(t, "[2.5 15]", "[25e-1 1.5E+1]"), "[0 5 10]", "[0. .5e1 +10]"),
}


@pytest.mark.parametrize("feature", sorted(LOOSE))
def test_loose_syntax_is_accepted(feature):
    text = LOOSE[feature](TIPPER)
    assert text != TIPPER
    assert loads_fis(text) == loads_fis(TIPPER)


def test_float_indices_variant_is_fuzzylite_style():
    text = LOOSE["float_indices"](TIPPER)
    assert "1.000 1.000 , 1.000 (1.000) : 2" in text and "3.000 -1.000 , 3.000 (0.500) : 1" in text


def test_fuzzylite_written_file_with_crlf_and_comments():
    raw = (DATA / "fuzzylite_style.fis").read_bytes()
    assert raw.count(b"\r\n") > 40 and b"\n" not in raw.replace(b"\r\n", b"")  # CRLF throughout
    assert raw.startswith(b"#Code automatically generated with fuzzylite") and b"   % a generalised bell" in raw
    assert b"1.000 1.000 , 1.000 (1.000) : 2" in raw
    assert read_fis(DATA / "fuzzylite_style.fis") == read_fis(DATA / "tipper.fis")


def test_comment_characters_inside_quotes_are_kept():
    text = replace(replace(TIPPER, "Name='tipper'", "Name='50% off # today'"), "'cheap'", "'[cheap], 100%: yes'")
    f = loads_fis(text)
    assert f.name == "50% off # today"
    assert f.outputs[0].mfs[0].name == "[cheap], 100%: yes"
    assert loads_fis(dumps_fis(f)) == f


def test_missing_keys_take_defaults():
    text = re.sub(r"^(Name|AndMethod|OrMethod|ImpMethod|AggMethod|DefuzzMethod|Version)=.*\n", "", TIPPER, flags=re.M)
    f = loads_fis(text)
    ref = FIS()
    assert (f.name, f.and_method, f.or_method, f.imp_method, f.agg_method, f.defuzz) == (
        ref.name,
        ref.and_method,
        ref.or_method,
        ref.imp_method,
        ref.agg_method,
        ref.defuzz,
    )
    assert [v.name for v in f.inputs + f.outputs] == ["input1", "input2", "output1"]
    assert loads_fis(re.sub(r"^DefuzzMethod=.*\n", "", SUGENO, flags=re.M)).defuzz == "wtaver"


def test_negated_consequent_and_zero_rules():
    text = replace(TIPPER, "2 0, 2 (1) : 1", "2 0, -2 (1) : 1")
    assert loads_fis(text).rules[1] == Rule((2, 0), (-2,), 1.0, "and")
    empty = loads_fis(re.sub(r"\[Rules\][\s\S]*", "[Rules]\n", replace(TIPPER, "NumRules=4", "NumRules=0")))
    assert empty.rules == () and empty.evaluate([5.0, 5.0]) == 15.0  # no rule: middle of the output range


# -- errors -------------------------------------------------------------------------------------------------

# (tipper.fis line numbers: 1 [System], 3 Type, 5 NumInputs, 7 NumRules, 12 DefuzzMethod, 14 [Input1],
#  16 Range, 17 NumMFs, 18-20 MF1-3, 22 [Input2], 31 output Range, 33-35 output MF1-3, 37 [Rules], 38-41 rules)
ERRORS = {
    "no_system": (lambda t: t[t.index("[Input1]") :], 1, "no [System] section"),
    "no_rules": (lambda t: t[: t.index("[Rules]")], 36, "no [Rules] section"),
    "missing_input_section": (lambda t: t.replace(t[t.index("[Input2]") : t.index("[Output1]")], ""), 5, "no [Input2]"),
    "numinputs_too_large": (
        lambda t: replace(t, "NumInputs=2", "NumInputs=3"),
        5,
        "NumInputs=3 but there is no [Input3]",
    ),
    "numoutputs_too_large": (lambda t: replace(t, "NumOutputs=1", "NumOutputs=2"), 6, "no [Output2]"),
    "numinputs_zero": (lambda t: replace(t, "NumInputs=2", "NumInputs=0"), 5, "NumInputs must be >= 1"),
    "extra_input_section": (lambda t: replace(t, "[Input2]", "[Input3]"), 22, "[Input3] but NumInputs=2"),
    "unknown_section": (lambda t: t + "\n[Foo]\nbar=1\n", 43, "unknown section '[Foo]'"),
    "unnumbered_input": (lambda t: replace(t, "[Input2]", "[Input]"), 22, "needs a number"),
    "duplicate_section": (
        lambda t: replace(t, "[Input2]", "[Input1]"),
        22,
        "duplicate section '[Input1]' (first at line 14)",
    ),
    "duplicate_key": (
        lambda t: replace(
            t,
            "NumMFs=3\n",
            "NumMFs=3\nNumMFs=3\n",
        ),
        18,
        "duplicate key 'NumMFs'",
    ),
    "malformed_header": (lambda t: replace(t, "[Input1]", "[Input1"), 14, "malformed section header"),
    "text_before_sections": (lambda t: "hello\n" + t, 1, "text before the first section"),
    "line_without_equals": (lambda t: replace(t, "NumMFs=3", "NumMFs 3"), 17, "expected 'Key=value'"),
    "nummfs_disagrees": (lambda t: replace(t, "NumMFs=3", "NumMFs=4"), 17, "NumMFs=4 but [Input1] defines 3"),
    "numrules_disagrees": (
        lambda t: replace(t, "NumRules=4", "NumRules=5"),
        7,
        "NumRules=5 but [Rules] (line 37) holds 4",
    ),
    "mf_key_repeated": (lambda t: replace(t, "MF3='excellent'", "MF01='excellent'"), 20, "MF01 repeats MF1 (line 18)"),
    "mf_key_gap": (lambda t: replace(t, "MF3='excellent'", "MF4='excellent'"), 20, "MF4 without MF3"),
    "no_type": (lambda t: replace(t, "Type='mamdani'\n", ""), 1, "[System] has no Type= line"),
    "no_range": (lambda t: replace(t, "Range=[0 10]\nNumMFs=2", "NumMFs=2"), 22, "[Input2] has no Range= line"),
    "unknown_type": (lambda t: replace(t, "'mamdani'", "'tsk'"), 3, "Type must be one of mamdani, sugeno"),
    # A type-2 file reads (tests/test_type2.py); one whose sets lack their lower MFs is refused at the first set.
    "type_2": (lambda t: replace(t, "'mamdani'", "'mamdanitype2'"), 18, "a set of a type-2 system needs its lower MF"),
    "unknown_method": (
        lambda t: replace(t, "AndMethod='min'", "AndMethod='mymin'"),
        8,
        "AndMethod 'mymin' is not a known T-norm (min, prod, bounded_difference, drastic_product, einstein_product, "
        "hamacher_product, nilpotent_minimum); did you mean 'min'?",
    ),
    "unknown_mf_type": (
        lambda t: replace(t, "'trimf',[0 5 10]", "'trimg',[0 5 10]"),
        33,
        "unknown membership function type 'trimg'",
    ),
    "sugeno_term_on_input": (lambda t: replace(t, "'trimf',[6 10 14]", "'constant',[6]"), 20, "Sugeno output term"),
    "wrong_parameter_count": (
        lambda t: replace(t, "[2.5 15]", "[2.5 15 3]"),
        34,
        "gaussmf takes 2 parameters [sigma c], got 3",
    ),
    "unparsable_parameter": (lambda t: replace(t, "[2 3 5]", "[2 3 x5]"), 19, "cannot read MF2 parameter value 'x5'"),
    "unparsable_count": (lambda t: replace(t, "NumRules=4", "NumRules=four"), 7, "cannot read NumRules 'four'"),
    "fractional_count": (lambda t: replace(t, "NumMFs=3", "NumMFs=3.5"), 17, "NumMFs must be an integer"),
    "nan_parameter": (lambda t: replace(t, "[0 5 10]", "[0 NaN 10]"), 33, "not finite: 'NaN'"),
    "inf_parameter": (lambda t: replace(t, "[2.5 15]", "[2.5 -Inf]"), 34, "not finite: '-Inf'"),
    "overflowing_parameter": (lambda t: replace(t, "[2.5 15]", "[2.5 1e999]"), 34, "overflows"),
    "missing_bracket": (lambda t: replace(t, "[-1 0 2 4]", "[-1 0 2 4"), 18, "missing ']'"),
    "mf_without_colon": (
        lambda t: replace(t, "'poor':'trapmf'", "'poor','trapmf'"),
        18,
        "must look like 'name':'type',[params]",
    ),
    "text_after_parameters": (
        lambda t: replace(t, "[-1 0 2 4]", "[-1 0 2 4] 5"),
        18,
        "unexpected text after the parameter list",
    ),
    "unterminated_quote": (lambda t: replace(t, "Name='service'", "Name='service"), 15, "unterminated quote"),
    "text_after_quote": (
        lambda t: replace(t, "Name='service'", "Name='service'x"),
        15,
        "unexpected text after the closing quote",
    ),
    "range_decreasing": (lambda t: replace(t, "Range=[0 30]", "Range=[30 0]"), 31, "Range must be increasing"),
    "range_empty": (lambda t: replace(t, "Range=[0 30]", "Range=[5 5]"), 31, "Range must be increasing"),
    "range_three_numbers": (lambda t: replace(t, "Range=[0 30]", "Range=[0 30 60]"), 31, "two numbers"),
    "range_not_bracketed": (lambda t: replace(t, "Range=[0 30]", "Range=0 30"), 31, "bracketed list"),
    "range_nan": (lambda t: replace(t, "Range=[0 30]", "Range=[0 nan]"), 31, "not finite"),
    "rule_input_out_of_range": (
        lambda t: replace(t, "3 2, 3 (1) : 2", "3 3, 3 (1) : 2"),
        40,
        "input 2 index 3 out of range: 'food' has 2",
    ),
    "rule_not_out_of_range": (
        lambda t: replace(t, "3 2, 3 (1) : 2", "-4 2, 3 (1) : 2"),
        40,
        "input 1 index -4 out of range",
    ),
    "rule_output_out_of_range": (
        lambda t: replace(t, "3 2, 3 (1) : 2", "3 2, 4 (1) : 2"),
        40,
        "output 1 index 4 out of range",
    ),
    "rule_too_many_inputs": (
        lambda t: replace(t, "3 2, 3 (1) : 2", "3 2 1, 3 (1) : 2"),
        40,
        "3 input indices, expected 2",
    ),
    "rule_three_decimal_code": (
        lambda t: replace(t, "1 1, 1 (1) : 2", "1.234 1, 1 (1) : 2"),
        38,
        "input 1 index '1.234' is not a hedge code: a hedge takes the first two decimals",
    ),
    "rule_hedge_on_index_0": (
        lambda t: replace(t, "1 1, 1 (1) : 2", "1 -0.2, 1 (1) : 2"),
        38,
        "input 2 index '-0.2' hedges no membership function (index 0)",
    ),
    "rule_hedged_index_out_of_range": (
        lambda t: replace(t, "1 1, 1 (1) : 2", "1 1, -4.2 (1) : 2"),
        38,
        "output 1 index -4 out of range",
    ),
    "unknown_and_method": (
        lambda t: replace(t, "AndMethod='min'", "AndMethod='einstein_prod'"),
        8,
        "AndMethod 'einstein_prod' is not a known T-norm (min, prod, bounded_difference, drastic_product, "
        "einstein_product, hamacher_product, nilpotent_minimum); did you mean 'einstein_product'?",
    ),
    "s_norm_as_implication": (
        lambda t: replace(t, "ImpMethod='min'", "ImpMethod='max'"),
        10,
        "ImpMethod 'max' is not a known T-norm",
    ),
    "rule_unparsable_index": (
        lambda t: replace(t, "1 1, 1 (1) : 2", "1 x, 1 (1) : 2"),
        38,
        "cannot read input 2 index 'x'",
    ),
    "rule_weight_too_large": (lambda t: replace(t, "(0.5)", "(1.5)"), 41, "weight must be in [0, 1]"),
    "rule_bad_connective": (lambda t: replace(t, "(0.5) : 1", "(0.5) : 3"), 41, "connective must be 1 (AND) or 2 (OR)"),
    "rule_without_comma": (lambda t: replace(t, "1 1, 1 (1) : 2", "1 1 1 (1) : 2"), 38, "expected a rule"),
    "rule_without_weight": (lambda t: replace(t, "1 1, 1 (1) : 2", "1 1, 1 : 2"), 38, "expected a rule"),
    # checked by the C++ core (FIS.validate) and pointed back at the line
    "core_sigma_zero": (lambda t: replace(t, "[2.5 15]", "[0 15]"), 34, "MF2 'average': sigma must be > 0"),
    "core_trimf_unsorted": (
        lambda t: replace(t, "[6 10 14]", "[16 10 14]"),
        20,
        "MF3 'excellent': parameters must satisfy a <= b <= c",
    ),
    "core_gbell_zero_width": (lambda t: replace(t, "[2 3 5]", "[0 3 5]"), 19, "width a must be non-zero"),
    "core_rule_uses_no_input": (lambda t: replace(t, "2 0, 2 (1) : 1", "0 0, 2 (1) : 1"), 39, "rule 2: uses no input"),
    "core_defuzz_wrong_family": (
        lambda t: replace(t, "'centroid'", "'wtaver'"),
        12,
        "DefuzzMethod: a Mamdani FIS takes centroid",
    ),
    "core_constant_in_mamdani": (
        lambda t: replace(t, "'gaussmf',[2.5 15]", "'constant',[2]"),
        34,
        "[Output1] MF2 'average': constant and linear need a Sugeno FIS",
    ),
    # An input without sets (NumMFs=0) is valid, as in MATLAB and fuzzylite: a Sugeno linear term may read it.
}

SUGENO_ERRORS = {
    # sugeno.fis: 33 MF2 'line' (linear), 38 rule 2
    "linear_parameter_count": (
        lambda t: replace(t, "[1.5 -2 0.25]", "[1.5 0.25]"),
        33,
        "linear takes 3 parameters [p1 .. p2 k], got 2",
    ),
    "sugeno_hedge_exponent_on_index_0": (
        lambda t: replace(t, "1 2, 2 (1) : 1", "1 2, 0.3 (1) : 1"),
        38,
        "output 1 index '0.3' hedges no membership function",
    ),
    "mamdani_set_in_sugeno_output": (
        lambda t: replace(t, "'constant',[0]", "'gaussmf',[1 0]"),
        32,
        "output 'z' MF 'zero' is gaussmf: a Sugeno output's MFs are constant or linear",
    ),
    # A monotonic set reads from FLL and FCL as fuzzylite's Tsukamoto output; MATLAB has no such output.
    "tsukamoto_set_in_sugeno_output": (
        lambda t: replace(t, "'constant',[0]", "'sigmf',[1 0]"),
        32,
        "output 'z' MF 'zero' is sigmf: a Sugeno output's MFs are constant or linear in a .fis file",
    ),
}


def _check_error(text: str, line: int, fragment: str) -> FisParseError:
    with pytest.raises(FisParseError) as info:
        loads_fis(text)
    err = info.value
    assert err.line == line, str(err)
    assert str(err).startswith(f"line {line}: "), str(err)
    assert fragment in err.message, str(err)
    return err


@pytest.mark.parametrize("case", sorted(ERRORS))
def test_malformed_file_names_the_line(case):
    mutate, line, fragment = ERRORS[case]
    _check_error(mutate(TIPPER), line, fragment)


@pytest.mark.parametrize("case", sorted(SUGENO_ERRORS))
def test_malformed_sugeno_file_names_the_line(case):
    mutate, line, fragment = SUGENO_ERRORS[case]
    _check_error(mutate(SUGENO), line, fragment)


def test_line_numbers_count_crlf_and_blank_lines():
    text = LOOSE["blank_lines"](replace(TIPPER, "[2.5 15]", "[0 15]")).replace("\n", "\r\n")
    # every original line k became line 3k - 2
    _check_error(text, 3 * 34 - 2, "sigma must be > 0")


def test_read_fis_error_names_the_file(tmp_path):
    path = tmp_path / "bad.fis"
    path.write_text(replace(TIPPER, "[6 10 14]", "[6 10 nan]"))
    with pytest.raises(FisParseError, match=r"bad\.fis, line 20: MF3 parameter value is not finite") as info:
        read_fis(path)
    assert info.value.source == str(path) and info.value.line == 20
    assert isinstance(info.value, ValueError)
    copy = pickle.loads(pickle.dumps(info.value))
    assert (str(copy), copy.line, copy.source) == (str(info.value), 20, str(path))


# -- options and arguments ------------------------------------------------------------------------------------


def test_engine_options_are_keywords():
    path = DATA / "paper_flc.fis"
    far = [100.0, 100.0]  # every Gaussian underflows to 0 here: no rule fires
    assert read_fis(path).evaluate(far) == 0.0  # MATLAB: middle of the output range
    f = read_fis(path, no_fire_value=0.25)
    assert f.no_fire_value == 0.25 and f.evaluate(far) == 0.25
    g = read_fis(path, clamp_inputs=True)
    assert g.clamp_inputs and g.evaluate(far) == paper_flc().evaluate([1.0, 1.0])
    assert loads_fis(TIPPER, no_fire_value=-1).no_fire_value == -1.0
    assert read_fis(str(DATA / "tipper.fis")) == loads_fis(TIPPER)
    with pytest.raises(TypeError, match="clamp_inputs"):
        read_fis(path, clamp_inputs="yes")
    with pytest.raises(ValueError, match="no_fire_value"):
        loads_fis(TIPPER, no_fire_value=float("nan"))
    with pytest.raises(TypeError, match="text must be a str"):
        loads_fis(TIPPER.encode())
    with pytest.raises(TypeError):
        read_fis(path, True)  # keyword-only


def test_read_fis_decodes_latin1(tmp_path):
    path = tmp_path / "latin.fis"
    path.write_bytes(replace(TIPPER, "'tipper'", "'café'").encode("latin-1"))
    assert read_fis(path).name == "café"
    f = read_fis(DATA / "tipper.fis")
    g = FIS("Ω-système", inputs=f.inputs, outputs=f.outputs, rules=f.rules)
    assert read_fis(write_fis(g, tmp_path / "utf8.fis")) == g


# -- writer ---------------------------------------------------------------------------------------------------


def test_writer_rejects_unwritable_names_and_invalid_systems():
    f = read_fis(DATA / "tipper.fis")
    for bad in ("it's", "two\nlines", "cr\r"):
        g = FIS(bad, inputs=f.inputs, outputs=f.outputs, rules=f.rules)
        with pytest.raises(ValueError, match="FIS name .* quote or a line break"):
            dumps_fis(g)
    v = Variable("x", (0, 1), (MembershipFunction("o'k", "trimf", (0, 0.5, 1)),))
    with pytest.raises(ValueError, match="membership function name"):
        dumps_fis(FIS("f", inputs=[v], outputs=f.outputs, rules=[Rule((1,), (1,))]))
    with pytest.raises(ValueError, match="at least one input"):
        dumps_fis(FIS("empty"))
    with pytest.raises(TypeError, match="fis must be a FIS"):
        dumps_fis("not a fis")


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def test_write_fis_replaces_atomically(tmp_path, monkeypatch):
    path = tmp_path / "ctrl.fis"
    path.write_text("old content")
    f = read_fis(DATA / "tipper.fis")
    assert write_fis(f, str(path)) == path
    assert path.read_text() == dumps_fis(f)
    assert os.stat(path).st_mode & 0o777 == 0o666 & ~_umask()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ctrl.fis"]

    def fail(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(fis_io.os, "replace", fail)
    with pytest.raises(OSError, match="disk full"):
        write_fis(paper_flc(), path)
    assert path.read_text() == dumps_fis(f)  # the old file is untouched
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ctrl.fis"]  # and no temporary file is left
    monkeypatch.undo()
    with pytest.raises(ValueError):
        write_fis(FIS("empty"), path)
    assert path.read_text() == dumps_fis(f)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ctrl.fis"]


# -- cross-check with fuzzylite -------------------------------------------------------------------------------

FIS2FLL = r"""
#include <fl/Headers.h>
#include <iostream>
#include <sstream>
int main() {
    std::stringstream in;
    in << std::cin.rdbuf();
    fl::fuzzylite::setDecimals(17);
    try {
        fl::Engine* engine = fl::FisImporter().fromString(in.str());
        std::cout << fl::FllExporter().toString(engine) << std::endl;
        delete engine;
    } catch (std::exception& e) {
        std::cerr << e.what() << std::endl;
        return 1;
    }
    return 0;
}
"""


@pytest.fixture(scope="session")
def fuzzylite_fis_importer(tmp_path_factory):
    """Text of a .fis file -> FLL text, through fuzzylite's C++ FisImporter (skips if it is not installed)."""
    exe = build_fuzzylite_program(tmp_path_factory, "fis2fll", FIS2FLL)

    def to_fll(text: str) -> str:
        return subprocess.run([str(exe)], input=text, capture_output=True, text=True, check=True).stdout

    return to_fll


def _fuzzylite_evaluate(fll: str, X: np.ndarray) -> tuple[np.ndarray, list, list[str]]:
    fl = pytest.importorskip("fuzzylite", reason="pyfuzzylite is not installed (the crosscheck extra; it needs numpy < 2)")
    engine = fl.FllImporter().from_string(fll)
    engine.input_values = X
    engine.process()
    # an output that no rule touches stays a scalar NaN: broadcast it
    Y = np.column_stack([np.broadcast_to(o.value, (len(X),)) for o in engine.output_variables])
    resolution = [getattr(o.defuzzifier, "resolution", None) for o in engine.output_variables]
    names = [v.name for v in engine.input_variables + engine.output_variables]
    return Y, resolution, names


@pytest.mark.parametrize("source", ["file", "our_writer"])
@pytest.mark.parametrize("name", ["paper_flc", "tipper", "sugeno", "all_mfs"])
def test_fuzzylite_reads_the_same_system(name, source, fuzzylite_fis_importer):
    # Not in the cross-check: negated consequents (fuzzylite applies NOT to the rule's activation degree and
    # carries it into the next consequent; MATLAB and we use 1 - mu of the output set) and trailing % comments
    # (fuzzylite accepts only whole-line ones): tests/data files avoid both.
    text = (DATA / f"{name}.fis").read_text()
    ours = loads_fis(text)
    if source == "our_writer":
        text = dumps_fis(ours)
    X = grid(ours, n=15)
    Y, resolution, names = _fuzzylite_evaluate(fuzzylite_fis_importer(text), X)
    assert names == [v.name for v in ours.inputs + ours.outputs]
    assert not np.isnan(Y).any()  # every sample system fires some rule everywhere
    if ours.type == "mamdani":
        assert len(set(resolution)) == 1
        mine = ours.evaluate(X, samples=resolution[0], sampling="midpoint")
    else:
        mine = ours.evaluate(X)
    mine = mine.reshape(len(X), -1)
    np.testing.assert_allclose(mine, Y, rtol=0, atol=1e-12)
    assert np.ptp(Y, axis=0).min() > 0.1  # the grid exercises the rules (a constant output would prove little)


@pytest.mark.parametrize(
    "methods",
    [
        ("einstein_product", "bounded_sum", "hamacher_product", "einstein_sum"),
        ("bounded_difference", "einstein_sum", "einstein_product", "sum"),
        ("hamacher_product", "normalized_sum", "prod", "bounded_sum"),
    ],
)
def test_fuzzylite_reads_operator_families_and_hedges(methods, fuzzylite_fis_importer):
    """fuzzylite's C++ FisImporter translates the family names and the hedge codes it shares with the toolkit
    (.2 very, .05 somewhat, .4 very very, with NOT) as fpid reads them. Not here: its 1e-6 comparisons in the
    drastic, Hamacher-sum and nilpotent norms, and its other readings of .3, .01 and .99 (docs/fuzzy.md)."""
    and_, or_, imp, agg = methods
    text = (
        TIPPER.replace("AndMethod='min'", f"AndMethod='{and_}'")
        .replace("OrMethod='max'", f"OrMethod='{or_}'")
        .replace("ImpMethod='min'", f"ImpMethod='{imp}'")
        .replace("AggMethod='max'", f"AggMethod='{agg}'")
        .replace("1 1, 1 (1) : 2", "1.2 1, 1 (1) : 2")
        .replace("3 2, 3 (1) : 2", "-3.05 2.4, 3 (1) : 2")
        .replace("3 -1, 3 (0.5) : 1", "3.4 -1.2, 3 (0.5) : 1")
    )
    ours = loads_fis(text)
    assert [r.antecedent for r in ours.rules] == [(1.2, 1), (2, 0), (-3.05, 2.4), (3.4, -1.2)]
    X = grid(ours, n=15)
    Y, resolution, _ = _fuzzylite_evaluate(fuzzylite_fis_importer(dumps_fis(ours)), X)
    mine = ours.evaluate(X, samples=resolution[0], sampling="midpoint")
    fired = ~np.isnan(Y[:, 0])
    assert fired.mean() > 0.8
    np.testing.assert_allclose(mine[fired], Y[fired, 0], rtol=0, atol=1e-12)


def test_fuzzylite_reads_three_codes_as_other_hedges(fuzzylite_fis_importer):
    """Where fuzzylite's FisImporter and the toolkit part: .3 is fuzzylite's piecewise 'extremely', .01 'seldom'
    and .99 'any'; fpid reads the toolkit's powers 3, 0.1 and 9.9 (docs/fuzzy.md)."""
    text = TIPPER.replace("1 1, 1 (1) : 2", "1.3 1.01, 1 (1) : 2").replace("3 2, 3 (1) : 2", "3.99 2, 3 (1) : 2")
    fll = fuzzylite_fis_importer(text)
    assert "if service is extremely poor or food is seldom rancid then tip is cheap" in fll
    assert "if service is any excellent or food is delicious then tip is generous" in fll
    ours = loads_fis(text)
    assert [split_code(c) for c in ours.rules[0].antecedent] == [(1, 3.0), (1, 0.1)]
    assert split_code(ours.rules[2].antecedent[0]) == (3, 9.9)


# -- property: any valid system survives dumps -> loads exactly -----------------------------------------------

_any_float = st.floats(allow_nan=False, allow_infinity=False)
UNBOUNDED_OR = ("sum", "unbounded_sum")
_float = st.one_of(st.floats(-10.0, 10.0), _any_float)
# Any sigma the engine accepts, the extremes included.
_positive = st.one_of(st.floats(1e-3, 10.0), st.floats(SIGMA_MIN, SIGMA_MAX), st.sampled_from([SIGMA_MIN, SIGMA_MAX]))
_name = st.text(st.characters(blacklist_characters="'\r\n", blacklist_categories=("Cs",)), max_size=8)


def _sorted(n):
    return st.lists(_float, min_size=n, max_size=n).map(lambda v: tuple(sorted(v)))


_MF_PARAMS = {
    "gaussmf": st.tuples(_positive, _float),
    "gauss2mf": st.tuples(_positive, _float, _positive, _float),
    "trimf": _sorted(3),
    "trapmf": _sorted(4),
    "pimf": _sorted(4),
    "gbellmf": st.tuples(_float.filter(lambda a: a != 0), _float, _float),
    "sigmf": st.tuples(_float, _float),
    "smf": st.tuples(_float, _float),
    "zmf": st.tuples(_float, _float),
    "dsigmf": st.tuples(_float, _float, _float, _float),
    "psigmf": st.tuples(_float, _float, _float, _float),
}


@st.composite
def _range(draw):
    lo, hi = draw(st.tuples(_float, _float).filter(lambda p: p[0] != p[1]).map(sorted))
    return (lo, hi)


@st.composite
def random_fis(draw):
    sugeno = draw(st.booleans())
    n_in, n_out = draw(st.integers(1, 3)), draw(st.integers(1, 2))

    def set_mf(draw):
        kind = draw(st.sampled_from(sorted(_MF_PARAMS)))
        return MembershipFunction(draw(_name), kind, draw(_MF_PARAMS[kind]))

    def out_mf(draw):
        if not sugeno:
            return set_mf(draw)
        if draw(st.booleans()):
            return MembershipFunction(draw(_name), "constant", (draw(_float),))
        return MembershipFunction(
            draw(_name), "linear", tuple(draw(st.lists(_float, min_size=n_in + 1, max_size=n_in + 1)))
        )

    inputs = [
        Variable(draw(_name), draw(_range()), tuple(set_mf(draw) for _ in range(draw(st.integers(1, 4)))))
        for _ in range(n_in)
    ]
    outputs = [
        Variable(draw(_name), draw(_range()), tuple(out_mf(draw) for _ in range(draw(st.integers(1, 3)))))
        for _ in range(n_out)
    ]
    def hedged(index):  # a hedge code on a used entry now and then: .05, .2, .3, .4 or any .xy
        if index == 0 or not draw(st.booleans()):
            return index
        xy = draw(st.one_of(st.sampled_from([5, 20, 30, 40]), st.integers(1, 99)))
        return math.copysign(abs(index) + xy / 100, index)

    or_method = draw(st.sampled_from(OR_METHODS))
    # a Sugeno OR rule under an unbounded OR cannot negate its consequent (its height 1 - w would be negative)
    no_not = sugeno and or_method in UNBOUNDED_OR
    rules = []
    for _ in range(draw(st.integers(0, 6))):
        ant = [draw(st.integers(-len(v.mfs), len(v.mfs))) for v in inputs]
        if not any(ant):
            ant[0] = 1
        ant = [hedged(a) for a in ant]
        cons = [hedged(draw(st.integers(0 if no_not else -len(v.mfs), len(v.mfs)))) for v in outputs]
        weight = draw(st.one_of(st.just(1.0), st.floats(0.0, 1.0)))
        rules.append(Rule(tuple(ant), tuple(cons), weight, draw(st.sampled_from(("and", "or")))))
    defuzz = ("wtaver", "wtsum") if sugeno else ("centroid", "bisector", "mom", "som", "lom", *FUZZYLITE_DEFUZZ)
    # an unbounded OR fires Mamdani rules above 1: only min implication is then defined
    imp = "min" if or_method in UNBOUNDED_OR else draw(st.sampled_from(IMP_METHODS))
    try:
        f = FIS(
            draw(_name),
            "sugeno" if sugeno else "mamdani",
            and_method=draw(st.sampled_from(AND_METHODS)),
            or_method=or_method,
            imp_method=imp,
            agg_method=draw(st.sampled_from(AGG_METHODS)),
            defuzz=draw(st.sampled_from(defuzz)),
            inputs=inputs,
            outputs=outputs,
            rules=rules,
        )
        if sugeno:
            f.validate()
    except ValueError as e:
        # Only valid systems: a linear term whose value leaves the double range over huge ranges is refused.
        assume("the linear term reaches" not in str(e))
        raise
    return f


@settings(max_examples=150, deadline=None)
@given(random_fis())
def test_dumps_loads_round_trip_property(f):
    text = dumps_fis(f)
    g = loads_fis(text)
    assert g == f
    assert _bits(g) == _bits(f)
    assert dumps_fis(g) == text
