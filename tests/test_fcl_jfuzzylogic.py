"""FCL as jFuzzyLogic writes and reads it (fuzzy/fcl.py, issue 27): comments, several function blocks, no
RANGE, its term syntax with its formulas, linear FUNCTION consequents, variables as parameters, its defaults and
what its dialect reads differently. The files are written here; the expected values are closed forms of
jFuzzyLogic's Java formulas (net.sourceforge.jFuzzyLogic.membership.*, defuzzifier.*), or fpid's engine on the
same system built in Python. tools/jfuzzylogic_corpus.py checks jFuzzyLogic's own files and tables."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

import fpid_core
from fpid_core.fuzzy import (FIS, FclParseError, MembershipFunction, Negation, Rule, Variable, dumps_fcl, dumps_fll, fcl,
                             loads_fcl, read_fcl)

HEAD = """\
/* A block comment before the block,
   over two lines */
FUNCTION_BLOCK {name}   // a line comment
VAR_INPUT
    x : REAL;
    y : REAL;
END_VAR
VAR_OUTPUT
    z : REAL;
END_VAR
"""

MAMDANI = HEAD.format(name="mamdani") + """\
FUZZIFY x
    TERM low := TRIAN 0 2 4;   (* no RANGE: the universe comes from the terms *)
    TERM high := TRAPE 3 5 8 10;
END_FUZZIFY
FUZZIFY y
    TERM low := GAUSS 2 1;
    TERM high := SIGM 2 6;
END_FUZZIFY
DEFUZZIFY z
    TERM small := (0, 0) (2, 1) (4, 0);
    TERM large := TRIAN 3 6 9;
    DEFAULT := 0;
END_DEFUZZIFY
RULEBLOCK rules
    AND : PROD;
    RULE 1 : IF x IS low OR y IS low
             THEN z IS small;
    RULE 2 : IF x IS high AND y IS NOT low THEN z IS large WITH 0.5;
END_RULEBLOCK
END_FUNCTION_BLOCK
"""


ONE_LINE = MAMDANI.replace("\n             THEN", " THEN")  # fuzzylite ends a statement at the line's end


def jfl(text, **kw):
    return loads_fcl(text, dialect="jfuzzylogic", **kw)


def line_of(text, snippet, k=0):
    """The 1-based line of the k-th line holding ``snippet``."""
    return [n for n, line in enumerate(text.splitlines(), start=1) if snippet in line][k]


def test_comments_no_range_multiline_rules_and_defaults_read_as_jfuzzylogic():
    fis = jfl(MAMDANI)
    # Universes: TRIAN/TRAPE their support, GAUSS mean +- 4 sigma, SIGM centre +- 9 / |gain|; the output's terms.
    assert fis.inputs[0].range == (0.0, 10.0)
    assert fis.inputs[1].range == (2.0 - 4.0, 6.0 + 4.5)
    assert fis.outputs[0].range == (0.0, 9.0)
    # No METHOD: COG; no ACCU: SUM; no ACT: MIN; AND : PROD alone: OR is its pair, ASUM.
    assert (fis.defuzz, fis.agg_method, fis.imp_method, fis.and_method, fis.or_method) == \
        ("centroid", "sum", "min", "prod", "probor")
    built = FIS("mamdani", and_method="prod", or_method="probor", agg_method="sum", no_fire_value=0.0,
                inputs=[Variable("x", (0, 10), (MembershipFunction("low", "trimf", (0, 2, 4)),
                                                 MembershipFunction("high", "trapmf", (3, 5, 8, 10)))),
                        Variable("y", (-2, 10.5), (MembershipFunction("low", "gaussmf", (1, 2)),
                                                   MembershipFunction("high", "sigmf", (2, 6))))],
                outputs=[Variable("z", (0, 9), (MembershipFunction("small", "trimf", (0, 2, 4)),
                                                MembershipFunction("large", "trimf", (3, 6, 9))))],
                rules=[Rule((1, 1), (1,), connective="or"), Rule((2, -1), (2,), 0.5)])
    assert fis == built


def test_what_a_file_leaves_out_reads_so_in_both_dialects():
    # fuzzylite cannot evaluate a system without ACCU or METHOD, or an OR rule without OR: jFuzzyLogic's reading
    # changes nothing it computes.
    assert loads_fcl(ONE_LINE) == jfl(MAMDANI)
    alone = ONE_LINE.replace("AND : PROD;", "AND : EPROD;")
    with pytest.raises(FclParseError, match=r"the rule joins terms with OR, and no rule block gives OR; AND : EPROD "
                                            rf"\(line {line_of(alone, 'EPROD')}\) has no pair") as e:
        loads_fcl(alone)
    assert e.value.line == line_of(alone, "RULE 1")


def jfl_cog(fis, x, n=1000):
    """jFuzzyLogic's COG (DefuzzifierCenterOfGravity): sum over lo + k (hi - lo)/n, k < n, of x mu / sum mu,
    mu the rules' implications accumulated; written from its Java code, for this test's systems."""
    lo, hi = fis.outputs[0].range
    z = np.cumsum(np.r_[lo, np.full(n - 1, (hi - lo) / n)])  # x += stepSize, sample by sample
    tr = fis.trace(x)
    mu = np.zeros(n)
    for r, w in zip(fis.rules, tr.firing_strengths):
        mf = fis.outputs[0].mfs[r.consequent[0] - 1]
        mu = mu + np.minimum(w, mf(z))  # ACT MIN, ACCU SUM
    return float((z * mu).sum() / mu.sum())


def test_cog_on_jfuzzylogic_grid_is_fpid_stepped_sampling():
    fis = jfl(MAMDANI)
    lo, hi = fis.outputs[0].range
    z = fis.trace([1.0, 3.0], samples=fcl.JFUZZYLOGIC_SAMPLES, sampling=fcl.JFUZZYLOGIC_SAMPLING).sample_points[0]
    assert z.tolist() == np.cumsum(np.r_[lo, np.full(999, (hi - lo) / 1000)]).tolist()  # its points, to the bit
    for x in ([1.0, 3.0], [3.5, 7.0], [6.0, 1.0], [9.0, 9.0]):
        got = fis.evaluate(x, samples=fcl.JFUZZYLOGIC_SAMPLES, sampling=fcl.JFUZZYLOGIC_SAMPLING)
        assert got == pytest.approx(jfl_cog(fis, x), abs=1e-12)
        # The earlier stand-in, 1001 linspace samples (its 1000 and hi), where the set ends at 0 before hi.
        assert fis.evaluate(x, samples=1001) == pytest.approx(got, abs=1e-9)


def one_input(inputs: str, terms: str) -> str:
    """A system of input x (``terms``, the first one in its rule) and one output, ``inputs`` declared."""
    first = terms.split(":=")[0].split()[-1]
    return HEAD.format(name="one").replace("    x : REAL;\n    y : REAL;\n", inputs) + f"""\
FUZZIFY x
{terms}
END_FUZZIFY
DEFUZZIFY z
    TERM s := TRIAN 0 1 2;
END_DEFUZZIFY
RULEBLOCK r
    RULE 1 : IF x IS {first} THEN z IS s;
END_RULEBLOCK
END_FUNCTION_BLOCK
"""


def test_universe_formulas_of_each_shape():
    text = one_input("    x : REAL;\n", "    TERM a := GBELL 2 3 5;\n    TERM b := GAUSS2 1 0.5 2 0.25;\n"
                     "    TERM c := DSIGM 2 4 2 7;\n    TERM d := COSINE 2 8;")
    sets = dict(fcl._sets(text)["x"])
    d = 999 ** (1 / 6) * 2
    assert fcl._universe(sets["a"]) == (5 - d, 5 + d)            # where the bell is 1/1000
    assert fcl._universe(sets["b"]) == (1 - 2.0, 2 + 1.0)         # left mean - 4 sd, right mean + 4 sd
    assert fcl._universe(sets["c"]) == (4 - 4.5, 7 + 4.5)
    assert fcl._universe(sets["d"]) == (6.0, 10.0)                 # centre +- half width
    assert jfl(text).inputs[0].range == (5 - d, 11.5)


X = np.linspace(-3.0, 13.0, 641)


def sig(a, c):
    return 1 / (1 + np.exp(-a * (X - c)))


# jFuzzyLogic's term text -> its Java formula (membership(double in) of each class), on X.
SHAPES = [
    ("GAUSS 5 1.5", np.exp(-(X - 5) ** 2 / (2 * 1.5 ** 2))),
    ("GAUSS2 3 1 6 2", np.where(X < 3, np.exp(-(X - 3) ** 2 / 2), np.where(X > 6, np.exp(-(X - 6) ** 2 / 8), 1.0))),
    ("GBELL 2 3 5", 1 / (1 + np.abs((X - 5) / 2) ** 6)),
    ("SIGM -1.5 4", sig(-1.5, 4)),
    ("DSIGM 2 3 2 7", np.maximum(sig(2, 3) - sig(2, 7), 0)),
    ("DSIGM -1 8 -1 2", np.maximum(sig(-1, 8) - sig(-1, 2), 0)),
    ("COSINE 3 5", np.where(np.abs(X - 5) <= 3, (np.cos((X - 5) * np.pi / 3) + 1) / 2, 0.0)),
    ("TRIAN 1 4 9", np.clip(np.minimum((X - 1) / 3, 1 - (X - 4) / 5), 0, 1)),
    ("TRAPE 0 2 6 6", np.where((X >= 0) & (X <= 6), np.minimum(X / 2, 1.0), 0.0)),
    ("(1, 0.2) (3, 1) (5, 0.5)", np.interp(X, [1, 3, 5], [0.2, 1, 0.5])),
    ("4", (X == 4).astype(float)),
    ("xm", (X == 4).astype(float)),  # a singleton at variable xm's value (values=)
]


@pytest.mark.parametrize("term, expected", SHAPES, ids=[s for s, _ in SHAPES])
def test_each_term_syntax_is_jfuzzylogics_formula(term, expected):
    text = one_input("    x : REAL; RANGE := (-3 .. 13);\n    xm : REAL; RANGE := (0 .. 1);\n", f"    TERM t := {term};")
    fis = jfl(text, values={"xm": 4.0} if "xm" in term else None)
    assert [v.name for v in fis.inputs] == ["x"] + ([] if "xm" in term else ["xm"])
    np.testing.assert_allclose(fis.inputs[0].mfs[0](X), expected, rtol=0, atol=1e-12)


def test_several_function_blocks_need_a_name():
    text = MAMDANI + "\n" + MAMDANI.replace("FUNCTION_BLOCK mamdani", "FUNCTION_BLOCK other").split("*/\n", 1)[1]
    assert fcl.function_blocks(text) == ("mamdani", "other")
    second = line_of(text, "FUNCTION_BLOCK other")
    with pytest.raises(FclParseError, match=rf"2 FUNCTION_BLOCKs: 'mamdani' \(line 3\), 'other' \(line {second}\); "
                                            r"name the one to read \(block=...\)") as e:
        jfl(text)
    assert e.value.line == second
    assert jfl(text, block="other").name == "other"
    with pytest.raises(FclParseError, match="no FUNCTION_BLOCK 'third'; the file has 'mamdani'"):
        jfl(text, block="third")


SUGENO = HEAD.format(name="ts") + """\
FUZZIFY x
    TERM low := (0, 1) (10, 0);
    TERM high := (0, 0) (10, 1);
END_FUZZIFY
FUZZIFY y
    TERM any := (0, 1) (10, 1);
END_FUZZIFY
DEFUZZIFY z
    TERM flat := 3;
    TERM slope := FUNCTION 2 * x + (y * 0.5) - 1;
    TERM other := FUNCTION (x / 4) + EXP(0);
    METHOD : COGS;
END_DEFUZZIFY
RULEBLOCK rules
    ACCU : MAX;
    RULE 1 : IF x IS low THEN z IS flat;
    RULE 2 : IF x IS high AND y IS any THEN z IS slope;
    RULE 3 : IF y IS any THEN z IS other WITH 0.25;
END_RULEBLOCK
END_FUNCTION_BLOCK
"""


def test_takagi_sugeno_linear_functions():
    fis = jfl(SUGENO)
    assert fis.type == "sugeno" and fis.defuzz == "wtaver"
    assert [(m.type, m.params) for m in fis.outputs[0].mfs] == \
        [("constant", (3.0,)), ("linear", (2.0, 0.5, -1.0)), ("linear", (0.25, 0.0, 1.0))]
    for x, y in ((0.0, 0.0), (2.5, 4.0), (10.0, 7.0)):
        w = np.array([1 - x / 10, x / 10, 0.25])
        f = np.array([3.0, 2 * x + 0.5 * y - 1, x / 4 + 1])
        assert fis.evaluate([x, y]) == pytest.approx((w * f).sum() / w.sum(), abs=1e-12)


@pytest.mark.parametrize("formula, message", [
    ("x * y", "reads input 'x', and fpid's functionmf .*takes x for the rule's activation degree"),
    ("SIN(y) + x ^ 2", "reads input 'x'"),
    ("(x + 1", "missing '\\)'"),
    ("x + w", "no variable 'w'"),
    ("x -1", "'-1' where the end was expected"),
    ("- x", "no unary minus"),
])
def test_functions_fpid_cannot_read_are_refused_at_their_line(formula, message):
    # Formulas that are not linear read as functionmf (tests/test_fcl_jfl_functions.py), but not of an input 'x'.
    text = SUGENO.replace("2 * x + (y * 0.5) - 1", formula)
    with pytest.raises(FclParseError, match=f"term 'slope': FUNCTION .*{message}") as e:
        jfl(text)
    assert e.value.line == line_of(text, "TERM slope")


def test_cogs_accumulates_each_singleton_by_accu_where_two_rules_conclude_it():
    twice = SUGENO.replace("THEN z IS other WITH 0.25", "THEN z IS flat WITH 0.25")
    fis = jfl(twice)
    assert fis.output_defuzz == ("jfl_cogs",) and fis.agg_method == "max"
    for x in (0.0, 4.0, 9.5):
        flat, slope = max(1 - x / 10, 0.25), x / 10  # flat: the MAX of rules 1 and 3, not their sum
        want = (flat * 3 + slope * (2 * x + 0.5 - 1)) / (flat + slope)
        assert fis.evaluate([x, 1.0]) == pytest.approx(want, abs=1e-12)
    # Two terms at one value are one singleton to jFuzzyLogic: the rules name the first.
    same = SUGENO.replace("TERM other := FUNCTION (x / 4) + EXP(0);", "TERM other := 3;")
    assert [r.consequent for r in jfl(same).rules] == [(1,), (2,), (1,)]
    with pytest.raises(ValueError, match="jfl_cogs.* cannot be written to FLL"):
        dumps_fll(fis)
    with pytest.raises(ValueError, match="jfl_cogs.* cannot be written to FCL"):
        dumps_fcl(fis)
    from fpid_core import codegen
    with pytest.raises(ValueError, match="does not generate jfl_cogs"):
        codegen.export_fis(fis, "cogs")
    # Under SUM (jFuzzyLogic's default) per-value accumulation is the rule-by-rule average: read.
    fis = jfl(twice.replace("    ACCU : MAX;\n", ""))
    x = 4.0
    assert fis.evaluate([x, 1.0]) == pytest.approx(((1 - x / 10) * 3 + x / 10 * (2 * x + 0.5 - 1) + 0.25 * 3)
                                                   / (1 - x / 10 + x / 10 + 0.25), abs=1e-12)
    # fuzzylite's dialect averages rule by rule, as fuzzylite does.
    assert loads_fcl(twice).agg_method == "max"


def test_what_the_two_dialects_read_differently():
    both = ONE_LINE.replace("AND : PROD;", "AND : MIN;\n    OR : ASUM;\n    ACCU : NSUM;")
    f, j = loads_fcl(both), jfl(both)
    assert (f.and_method, f.or_method, f.agg_method) == ("min", "probor", "normalized_sum")
    # jFuzzyLogic: the last of AND / OR sets both; its NSUM is (a + b) / max(1, a + b), the bounded sum.
    assert (j.and_method, j.or_method, j.agg_method) == ("prod", "probor", "bounded_sum")
    mm = ONE_LINE.replace("DEFAULT := 0;", "DEFAULT := 0;\n    METHOD : MM;")
    assert loads_fcl(mm).defuzz == "fl_mom" and jfl(mm).defuzz == "mom"
    nc = ONE_LINE.replace("DEFAULT := 0;", "DEFAULT := NC;")
    assert jfl(nc).no_fire_value is None  # jFuzzyLogic keeps its previous output; fpid gives its no-fire value
    with pytest.raises(FclParseError, match=r"DEFAULT := NC: fuzzylite.s dialect takes .value. or .value \| NC."):
        loads_fcl(nc)
    # A rule over lines is jFuzzyLogic's: fuzzylite ends a statement at the line's end too.
    with pytest.raises(FclParseError, match="unexpected 'THEN' in RULEBLOCK 'rules'"):
        loads_fcl(MAMDANI)


def test_not_before_a_proposition_is_its_negation():
    for words in ("NOT y IS low", "NOT (y IS low)", "NOT(y IS low)"):
        assert jfl(MAMDANI.replace("y IS NOT low", words)) == jfl(MAMDANI)
    # Of several propositions: an expression (1 - the OR), which fuzzylite's dialect cannot say.
    negated = MAMDANI.replace("x IS high AND y IS NOT low", "NOT (x IS high OR y IS low)")
    assert isinstance(jfl(negated).rules[1].expression, Negation)


def test_conclusions_joined_by_comma_and_outputs_of_several_rules():
    text = MAMDANI.replace("    z : REAL;\n", "    z : REAL;\n    w : REAL;\n").replace(
        "END_DEFUZZIFY\n", "END_DEFUZZIFY\nDEFUZZIFY w\n    TERM one := TRIAN 0 1 2;\n    DEFAULT := 0;\nEND_DEFUZZIFY\n"
    ).replace("THEN z IS large WITH 0.5", "THEN z IS large, w IS one WITH 0.5")
    fis = jfl(text)
    assert fis.rules[1].consequent == (2, 1) and fis.rules[1].weight == 0.5


def test_parameters_given_by_variables():
    text = HEAD.format(name="v").replace("    y : REAL;\n", "    lo : REAL;\n    mid : REAL;\n") + """\
FUZZIFY x
    TERM a := (lo, 0) (mid, 1) (10, 0);
END_FUZZIFY
DEFUZZIFY z
    TERM s := TRIAN 0 mid 10;
    DEFAULT := 0;
END_DEFUZZIFY
RULEBLOCK r
    RULE 1 : IF x IS a THEN z IS s;
END_RULEBLOCK
END_FUNCTION_BLOCK
"""
    fis = jfl(text, values={"lo": 1, "mid": 4})
    assert [v.name for v in fis.inputs] == ["x"]  # lo and mid only set parameters
    assert fis.inputs[0].mfs[0] == MembershipFunction("a", "trimf", (1, 4, 10))  # the points are a triangle
    assert fis.outputs[0].mfs[0].params == (0.0, 4.0, 10.0) and fis.inputs[0].range == (1.0, 10.0)
    with pytest.raises(FclParseError, match=r"point of term 'a' is variable 'lo', whose value jFuzzyLogic reads at "
                                            r"run time; an fpid set is fixed: give it, loads_fcl\(\.\.\., values=") as e:
        jfl(text)
    assert e.value.line == line_of(text, "TERM a :=")
    with pytest.raises(FclParseError, match="values names 'hi', which no term"):
        jfl(text, values={"lo": 1, "mid": 4, "hi": 2})
    read = text.replace("IF x IS a", "IF x IS a AND lo IS a2").replace("END_FUZZIFY\n", "END_FUZZIFY\nFUZZIFY lo\n"
                                                                       "    TERM a2 := TRIAN 0 1 2;\nEND_FUZZIFY\n", 1)
    with pytest.raises(FclParseError, match=rf"input 'lo' sets a term's parameter \(line {line_of(read, 'TERM a :=')}\) "
                                            rf"and is also read by FUZZIFY at line {line_of(read, 'FUZZIFY lo')}"):
        jfl(read, values={"lo": 1, "mid": 4})


@pytest.mark.parametrize("old, new, at, message", [
    ("TRIAN 3 6 9;", "TRIAN 3 6 9;\n    METHOD : COA;", "COA", "METHOD : COA: jFuzzyLogic's centre of area"),
    ("GAUSS 2 1;", "SINGLETONS (1, 1) (2, 0.5);", "SINGLETONS", "SINGLETONS .* has no fpid term"),
    ("GAUSS 2 1;", "FUNCTION x + 1;", "FUNCTION x", "FUNCTION in FUZZIFY"),
    ("GAUSS 2 1;", "DSIGM 1 8 5 9;", "DSIGM", r"DSIGM 1 8 5 9: jFuzzyLogic's DSIGM is max\(s1 - s2, 0\)"),
    ("GAUSS 2 1;", "(2, 1);", "(2, 1);", "a point list needs two or more points"),
    ("AND : PROD;", "AND : EPROD;", "EPROD", "AND must be one of MIN, PROD, BDIF, DMIN, NIPMIN, HAMACHER"),
    ("    AND : PROD;\n", "", None, None),
    ("WITH 0.5;", "WITH 0.5;\n    OR : MAX;", "OR : MAX", r"OR after a RULE \(line \d+\)"),
    ("DEFAULT := 0;", "DEFAULT = 0;", "DEFAULT", "expected 'DEFAULT := ...'"),
    ("TERM small := (0, 0) (2, 1) (4, 0);", "TERM small := 2;", "TERM small", "term 'small' is a singleton or "
     "FUNCTION, and METHOD is COG"),
])
def test_refusals_name_the_line_and_the_construct(old, new, at, message):
    text = MAMDANI.replace(old, new)
    if message is None:  # no AND nor OR: MIN and MAX, as in both tools
        assert (jfl(text).and_method, jfl(text).or_method) == ("min", "max")
        return
    with pytest.raises(FclParseError, match=message) as e:
        jfl(text)
    assert e.value.line == line_of(text, at)


def test_read_fcl_names_the_file_and_checks_its_options(tmp_path):
    p = tmp_path / "two.fcl"
    text = MAMDANI + MAMDANI.replace("mamdani", "b")
    p.write_text(text)
    with pytest.raises(FclParseError, match=f"{p}, line {line_of(text, 'FUNCTION_BLOCK b')}: 2 FUNCTION_BLOCKs"):
        read_fcl(p, dialect="jfuzzylogic")
    assert read_fcl(p, block="b", dialect="jfuzzylogic").name == "b"
    with pytest.raises(ValueError, match="dialect must be one of fuzzylite, jfuzzylogic; got 'java'"):
        read_fcl(p, dialect="java")
    with pytest.raises(TypeError, match="block must be a FUNCTION_BLOCK name"):
        loads_fcl(MAMDANI, block=1)
    with pytest.raises(ValueError, match="values must map variable names to finite numbers"):
        loads_fcl(MAMDANI, values={"x": math.nan})


def test_input_singletons_and_the_fuzzylite_letter_case():
    # fuzzylite's Cosine (centre, width) in its dialect; jFuzzyLogic's COSINE (half width, centre) in any case.
    text = ONE_LINE.replace("TERM high := SIGM 2 6;", "TERM high := Cosine 6 4;")
    assert loads_fcl(text).inputs[1].mfs[1].params == (6.0, 4.0)
    assert jfl(text).inputs[1].mfs[1].params == (4.0, 12.0)
    assert jfl(MAMDANI.replace("TRIAN 0 2 4;", "2;")).inputs[0].mfs[0] == MembershipFunction("low", "trimf", (2, 2, 2))


def test_read_system_and_convert_pass_the_fcl_options(tmp_path, capsys):
    from fpid_core.cli import main
    from fpid_core.fuzzy import read_system

    two = tmp_path / "two.fcl"
    one = fcl.dumps_fcl(fpid_core.paper_flc())
    named = [re.sub(r"FUNCTION_BLOCK \S+", f"FUNCTION_BLOCK {name}", one, count=1) for name in ("first", "second")]
    two.write_text("\n".join(named), encoding="utf-8")
    with pytest.raises(ValueError, match="first|second"):
        read_system(two)  # several blocks and none named
    got = read_system(two, block="second", dialect="fuzzylite")
    assert got.n_inputs == 2
    with pytest.raises(TypeError, match="block is not an option of fis files"):
        read_system(tmp_path / "x.fis", block="a")
    assert main(["convert", str(two), str(tmp_path / "second.fis"), "--block", "second"]) == 0
    assert read_system(tmp_path / "second.fis").n_inputs == 2
    assert main(["convert", str(tmp_path / "second.fis"), str(tmp_path / "y.fll"), "--dialect", "jfuzzylogic"]) == 1
    assert "read an FCL input" in capsys.readouterr().err


def test_a_rule_concluding_one_output_twice_reads_as_consecutive_rules():
    twice = SUGENO.replace("THEN z IS other WITH 0.25", "THEN z IS flat, z IS other WITH 0.25")
    fis = jfl(twice)
    assert [(r.consequent, r.weight) for r in fis.rules[2:]] == [((1,), 0.25), ((3,), 0.25)]
    assert fis.rules[2].antecedent == fis.rules[3].antecedent
    x = 4.0  # under MAX, flat is the MAX of rules 1 and 3; other comes from the second conclusion
    flat, slope, other = max(1 - x / 10, 0.25), x / 10, 0.25
    want = (flat * 3 + slope * (2 * x + 0.5 - 1) + other * (x / 4 + 1)) / (flat + slope + other)
    assert fis.evaluate([x, 1.0]) == pytest.approx(want, abs=1e-12)
    with pytest.raises(FclParseError, match="names output 'z' twice"):
        loads_fcl(twice.replace("\n    ", " ").replace("THEN z IS flat, z IS other", "THEN z IS flat and z IS other"))
