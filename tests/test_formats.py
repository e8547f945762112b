"""fuzzylite's FLL and IEC 61131-7 FCL, read and written (fuzzy/fll.py, fuzzy/fcl.py, fuzzy/formats.py), and the
piecewise-linear set ``pwlmf`` they need.

The reference is fuzzylite 6 itself (Debian's libfuzzylite-dev, C++): a small program built here imports a
file with fuzzylite's FllImporter / FclImporter / FisImporter and either evaluates it on a grid or exports it
with fuzzylite's FllExporter / FclExporter / FisExporter. Both directions are checked: systems fpid writes,
evaluated by fuzzylite, and systems fuzzylite writes, read and evaluated by fpid.

fuzzylite compares with a tolerance (``fuzzylite::macheps``, 1e-6): it does not fire a rule whose activation
is below it, and it snaps memberships within it of a breakpoint. The exact comparisons run with macheps 0; the
deviation with fuzzylite's default is tested on its own.
"""

from __future__ import annotations

import os
import re
import subprocess
from pathlib import Path

import numpy as np
import pytest
from conftest import build_fuzzylite_program
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fpid_core import override_limits
from fpid_core.fuzzy import (
    FIS,
    FclParseError,
    FisParseError,
    FllParseError,
    MembershipFunction,
    Negation,
    Operator,
    Proposition,
    Rule,
    Type2FIS,
    Variable,
    dumps_fcl,
    dumps_fis,
    dumps_fll,
    loads_fcl,
    loads_fis,
    loads_fll,
    read_fcl,
    read_fis,
    read_fll,
    read_system,
    write_system,
)

DATA = Path(__file__).parent / "data"
SYSTEMS = ["paper_flc", "tipper", "sugeno", "all_mfs"]

HARNESS = (Path(__file__).parent.parent / "tools" / "fuzzylite_harness.cpp").read_text()


@pytest.fixture(scope="session")
def fuzzylite(tmp_path_factory):
    """fuzzylite(frm, to, text, X=None, macheps=0.0): export text (to = fll/fcl/fis) or evaluate it on X."""
    exe = build_fuzzylite_program(tmp_path_factory, "fl", HARNESS)
    folder = exe.parent

    def run(frm: str, to: str, text: str, X: np.ndarray | None = None, macheps: float | None = 0.0):
        path = folder / f"system.{frm}"
        path.write_text(text)
        env = dict(os.environ)
        if macheps is not None:
            env["FL_MACHEPS"] = repr(macheps)
        stdin = "" if X is None else "\n".join(" ".join(repr(float(v)) for v in row) for row in X) + "\n"
        r = subprocess.run([str(exe), frm, to, str(path)], input=stdin, capture_output=True, text=True, env=env)
        assert r.returncode == 0, r.stderr
        if X is None:
            return r.stdout
        return np.array([[float(t) for t in line.split()] for line in r.stdout.strip().split("\n")])

    return run


def grid(fis: FIS, n: int = 11) -> np.ndarray:
    axes = [np.linspace(lo, hi, n) for lo, hi in (v.range for v in fis.inputs)]
    return np.array(np.meshgrid(*axes)).reshape(len(axes), -1).T


def as_fuzzylite(fis: FIS, X: np.ndarray, samples: int = 100) -> np.ndarray:
    """fpid's outputs as fuzzylite computes them: integral defuzzifiers on ``samples`` cell midpoints."""
    y = fis.evaluate(X, samples=samples, sampling="midpoint") if fis.type == "mamdani" else fis.evaluate(X)
    return np.asarray(y).reshape(len(X), -1)


DUMPS = {"fll": dumps_fll, "fcl": dumps_fcl, "fis": dumps_fis}
LOADS = {"fll": loads_fll, "fcl": loads_fcl, "fis": loads_fis}

# Sets the data files do not use: points (pwlmf), fuzzylite's Rectangle / Ramp / Discrete, a NOT, OR rules,
# weights, probor / prod / sum operators.
POINTS_FLL = """\
# hand-written, fuzzylite 6 syntax
Engine: points
InputVariable: x
  enabled: true
  range: 0.000 10.000
  lock-range: false
  term: low Ramp 4.000 0.000
  term: box Rectangle 3.000 6.000
  term: steps Discrete 0.000 0.200 2.000 0.200 5.000 1.000 8.000 0.300 10.000 0.300
  term: high Ramp 6.000 10.000
InputVariable: y
  enabled: true
  range: -1.000 1.000
  lock-range: false
  term: neg Triangle -1.000 -1.000 0.500
  term: tri Discrete -0.500 0.000 0.000 1.000 0.500 0.000
  term: pos Trapezoid -0.200 0.400 1.000 1.000
OutputVariable: z
  enabled: true
  range: 0.000 1.000
  lock-range: false
  aggregation: AlgebraicSum
  defuzzifier: Centroid 300
  default: nan
  lock-previous: false
  term: small Discrete 0.000 1.000 0.300 1.000 0.600 0.000
  term: medium Triangle 0.200 0.500 0.800
  term: large Ramp 0.400 1.000
RuleBlock: rules
  enabled: true
  conjunction: AlgebraicProduct
  disjunction: AlgebraicSum
  implication: AlgebraicProduct
  activation: General
  rule: if x is low and y is not pos then z is small
  rule: if x is box or y is tri then z is medium with 0.75
  rule: if (x is steps) and (y is neg) then z is large with 0.5
  rule: if x is high then z is large
"""


def test_pwlmf_is_linear_interpolation_held_constant_outside():
    mf = MembershipFunction("p", "pwlmf", (0.0, 0.2, 1.0, 1.0, 3.0, 0.0, 5.0, 0.5))
    x = np.linspace(-2.0, 7.0, 181)
    np.testing.assert_allclose(mf(x), np.interp(x, [0, 1, 3, 5], [0.2, 1.0, 0.0, 0.5]), rtol=0, atol=1e-15)
    step = MembershipFunction("s", "pwlmf", (0.0, 0.0, 1.0, 0.25, 1.0, 0.75, 2.0, 1.0))
    assert step(np.array([1.0]))[0] == 0.25  # at a step the first point holds, as fuzzylite's Discrete
    assert step(np.array([np.nextafter(1.0, 2.0)]))[0] == pytest.approx(0.75)
    for params, message in [((0.0, 0.0, 1.0), "an even number >= 4"), ((1.0, 0.0, 0.0, 1.0), "point 2: x must not"),
                            ((0.0, 1.5, 1.0, 0.0), "point 1: membership must be in [0, 1]")]:
        with pytest.raises(ValueError, match=message.replace("[", r"\[").replace("]", r"\]")):
            MembershipFunction("p", "pwlmf", params)


def test_pwlmf_in_fis_files_and_codegen():
    fis = loads_fll(POINTS_FLL)
    assert [mf.type for mf in fis.inputs[0].mfs] == ["pwlmf", "trapmf", "pwlmf", "pwlmf"]
    assert [mf.type for mf in fis.inputs[1].mfs] == ["trimf", "trimf", "trapmf"]  # the Discrete triangle too
    text = dumps_fis(fis)
    assert "'pwlmf',[0 0.2 2 0.2 5 1 8 0.3 10 0.3]" in text
    assert loads_fis(text) == FIS(fis.name, fis.type, and_method="prod", or_method="probor", imp_method="prod",
                                  agg_method="probor", inputs=fis.inputs, outputs=fis.outputs, rules=fis.rules)
    with pytest.raises(FisParseError, match="line 20: MF3 .steps.: pwlmf takes points"):
        loads_fis(text.replace("[0 0.2 2 0.2 5 1 8 0.3 10 0.3]", "[0 0.2 2]"))
    from fpid_core import codegen

    with pytest.raises(ValueError, match="set 'low': the exact C form has no pwlmf"):
        codegen.export_fis(fis, "pts")
    assert codegen.export_fis(fis, "pts", form="table").deviation is not None


# -- fuzzylite evaluates what fpid writes ---------------------------------------------------------------------


@pytest.mark.parametrize("fmt", ["fll", "fcl"])
@pytest.mark.parametrize("name", SYSTEMS + ["points"])
def test_fuzzylite_evaluates_our_files_as_fpid(name, fmt, fuzzylite):
    fis = loads_fll(POINTS_FLL) if name == "points" else read_fis(DATA / f"{name}.fis")
    X = grid(fis)
    Y = fuzzylite(fmt, "eval", DUMPS[fmt](fis), X)
    np.testing.assert_allclose(as_fuzzylite(fis, X), Y, rtol=0, atol=1e-12)
    assert np.ptp(Y, axis=0).min() > 0.1  # the grid exercises the rules


@pytest.mark.parametrize("samples", [2, 37, 1000])
def test_fll_resolution_is_fpid_midpoint_samples(samples, fuzzylite):
    fis = read_fis(DATA / "tipper.fis")
    X = grid(fis, 7)
    text = dumps_fll(fis, samples=samples)
    assert f"defuzzifier: Centroid {samples}\n" in text
    np.testing.assert_allclose(as_fuzzylite(fis, X, samples), fuzzylite("fll", "eval", text, X), rtol=0, atol=1e-12)


def test_deviation_fuzzylite_tolerance(fuzzylite):
    # With fuzzylite's default macheps (1e-6) a rule activated below it does not fire: the paper controller's
    # far Gaussian tails then move the output by a few 1e-6.
    fis = read_fis(DATA / "paper_flc.fis")
    X = grid(fis)
    diff = np.abs(fuzzylite("fll", "eval", dumps_fll(fis), X, macheps=None) - as_fuzzylite(fis, X))
    assert 1e-7 < diff.max() < 1e-5


def test_deviation_no_rule_fires(fuzzylite):
    # fuzzylite's `default: nan` is fuzzylite's output when no rule fires; fpid reads it as its own default,
    # the middle of the range, and writes that value, so fuzzylite then agrees.
    fis = loads_fll(POINTS_FLL.replace("rule: if x is high then z is large\n", ""))
    X = np.array([[9.0, 0.9]])  # x only 'high', y only 'pos': no rule left fires
    assert fis.evaluate(X, samples=300, sampling="midpoint")[0] == 0.5
    assert np.isnan(fuzzylite("fll", "eval", POINTS_FLL.replace("rule: if x is high then z is large\n", ""), X))
    assert fuzzylite("fll", "eval", dumps_fll(fis, samples=300), X)[0, 0] == 0.5
    assert "default: 0.5" in dumps_fll(fis)
    assert loads_fll(dumps_fll(fis)).no_fire_value is None  # the middle of the range reads back as None
    seven = FIS("s", inputs=fis.inputs, outputs=fis.outputs, rules=fis.rules, no_fire_value=0.7)
    assert loads_fll(dumps_fll(seven)).no_fire_value == 0.7
    assert fuzzylite("fcl", "eval", dumps_fcl(seven), X)[0, 0] == 0.7


# -- fpid reads what fuzzylite writes -------------------------------------------------------------------------


@pytest.mark.parametrize("to", ["fll", "fcl", "fis"])
@pytest.mark.parametrize("name", SYSTEMS + ["points"])
def test_fpid_reads_fuzzylite_exports(name, to, fuzzylite):
    ours = loads_fll(POINTS_FLL) if name == "points" else read_fis(DATA / f"{name}.fis")
    text = fuzzylite("fll", to, dumps_fll(ours))
    if name == "points" and to == "fis":
        # fuzzylite's FisExporter writes Discrete and Ramp under names of its own, which MATLAB lacks too
        with pytest.raises(FisParseError, match="unknown membership function type '(discretemf|rampmf)'"):
            loads_fis(text)
        return
    theirs = LOADS[to](text)
    X = grid(ours)
    np.testing.assert_allclose(as_fuzzylite(theirs, X), fuzzylite("fll", "eval", dumps_fll(ours), X), rtol=0,
                               atol=1e-12)
    np.testing.assert_allclose(as_fuzzylite(theirs, X), as_fuzzylite(ours, X), rtol=0, atol=1e-12)


def test_fuzzylite_fll_as_written_by_fuzzylite(fuzzylite):
    # fuzzylite writes 3 decimals by default, `default: nan`, `implication: none` for Sugeno systems,
    # `WeightedAverage TakagiSugeno`: all read.
    text = fuzzylite("fis", "fll", (DATA / "sugeno.fis").read_text())
    assert "defuzzifier: WeightedAverage" in text and "default: nan" in text
    fis = loads_fll(text)
    assert fis.type == "sugeno" and fis.no_fire_value is None


# -- round trips ----------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", SYSTEMS)
def test_fis_fll_fcl_fis_round_trip_keeps_evaluation(name, tmp_path):
    fis = read_fis(DATA / f"{name}.fis")
    a = write_system(fis, tmp_path / "a.fll")
    b = write_system(read_system(a), tmp_path / "b.fcl")
    c = write_system(read_system(b), tmp_path / "c.fis")
    back = read_system(c)
    X = grid(fis, 9)
    for samples, sampling in ((101, "linspace"), (100, "midpoint")):
        np.testing.assert_array_equal(back.evaluate(X, samples, sampling), fis.evaluate(X, samples, sampling))
    assert back == fis


def test_dispatch_by_extension_and_format(tmp_path):
    fis = read_fis(DATA / "tipper.fis")
    write_system(fis, tmp_path / "sys.txt", format="FCL")
    assert (tmp_path / "sys.txt").read_text().startswith("FUNCTION_BLOCK tipper")
    assert read_system(tmp_path / "sys.txt", format="fcl") == fis
    with pytest.raises(ValueError, match="cannot tell the format of .*'txt'"):
        read_system(tmp_path / "sys.txt")
    with pytest.raises(ValueError, match="format must be one of fis, fll, fcl; got 'xml'"):
        write_system(fis, tmp_path / "sys.fis", format="xml")
    with pytest.raises(FclParseError, match=r"sys\.txt, line 1: unexpected 'ENGINE' outside a block"):
        (tmp_path / "sys.txt").write_text("Engine: x\n")
        read_system(tmp_path / "sys.txt", format="fcl")


# -- FCL written by hand, from the standard (and jFuzzyLogic's shape names) -----------------------------------

HAND_FCL = """\
(* A tipper written from IEC 61131-7, with jFuzzyLogic's shapes;
   comments may span lines *)
function_block hand_tipper

VAR_INPUT
    service : REAL;   // how good the service was
    food : REAL;
END_VAR
VAR_OUTPUT
    tip : REAL;
END_VAR

FUZZIFY service
    TERM poor := (0, 1) (4, 0) ;
    TERM good := trian 1 5 9;
    TERM excellent := (6, 0) (9, 1);
    RANGE := (0 .. 10);
END_FUZZIFY
FUZZIFY food
    TERM rancid := trape 0 0 1 3;
    TERM delicious := gauss 10 1.5;
    RANGE := (0 .. 10);
END_FUZZIFY

DEFUZZIFY tip
    TERM cheap := (0,0) (5,1) (10,0);
    TERM average := (10,0) (15,1) (20,0);
    TERM generous := gbell 5 2 25;
    METHOD : COG;
    DEFAULT := 0;
    RANGE := (0 .. 30);
END_DEFUZZIFY

RULEBLOCK No1
    AND : MIN;
    ACT : PROD;
    ACCU : MAX;
    RULE 1 : IF service IS poor OR food IS rancid THEN tip IS cheap;
    RULE 2 : IF service IS good THEN tip IS average WITH 0.8;
    RULE 3 : IF service IS excellent AND food IS NOT rancid THEN tip IS generous;
END_RULEBLOCK
END_FUNCTION_BLOCK
"""


def test_hand_written_fcl_is_the_system_built_in_fpid():
    built = FIS(
        "hand_tipper", imp_method="prod", no_fire_value=0.0,
        inputs=[Variable("service", (0, 10), (MembershipFunction("poor", "pwlmf", (0, 1, 4, 0)),
                                               MembershipFunction("good", "trimf", (1, 5, 9)),
                                               MembershipFunction("excellent", "pwlmf", (6, 0, 9, 1)))),
                Variable("food", (0, 10), (MembershipFunction("rancid", "trapmf", (0, 0, 1, 3)),
                                           MembershipFunction("delicious", "gaussmf", (1.5, 10))))],
        outputs=[Variable("tip", (0, 30), (MembershipFunction("cheap", "trimf", (0, 5, 10)),
                                           MembershipFunction("average", "trimf", (10, 15, 20)),
                                           MembershipFunction("generous", "gbellmf", (5, 2, 25))))],
        rules=[Rule((1, 1), (1,), 1.0, "or"), Rule((2, 0), (2,), 0.8), Rule((3, -1), (3,))],
    )
    assert loads_fcl(HAND_FCL) == built
    assert loads_fcl(HAND_FCL.replace("\n", "\r\n")) == built
    # one statement per line is not required
    one_line = HAND_FCL.replace("VAR_OUTPUT\n    tip : REAL;\nEND_VAR", "VAR_OUTPUT tip : REAL; END_VAR")
    assert loads_fcl(one_line) == built


def test_fcl_singletons_are_sugeno_constants(fuzzylite):
    text = """FUNCTION_BLOCK s
VAR_INPUT
  x : REAL;
END_VAR
VAR_OUTPUT
  y : REAL;
END_VAR
FUZZIFY x
  RANGE := (-1 .. 1);
  TERM n := (-1, 1) (1, 0);
  TERM p := (-1, 0) (1, 1);
END_FUZZIFY
DEFUZZIFY y
  RANGE := (-5 .. 5);
  TERM lo := -4;
  TERM hi := 3;
  METHOD : COGS;
  DEFAULT := 0;
END_DEFUZZIFY
RULEBLOCK r
  AND : PROD;
  RULE 1 : if x is n then y is lo;
  RULE 2 : if x is p then y is hi;
END_RULEBLOCK
END_FUNCTION_BLOCK
"""
    fis = loads_fcl(text)
    assert fis.type == "sugeno" and fis.outputs[0].mfs[0] == MembershipFunction("lo", "constant", (-4.0,))
    x = np.linspace(-1, 1, 9)[:, None]
    np.testing.assert_allclose(fis.evaluate(x), (1 - x[:, 0]) / 2 * -4 + (1 + x[:, 0]) / 2 * 3, atol=1e-15)
    np.testing.assert_allclose(fis.evaluate(x)[:, None], fuzzylite("fcl", "eval", text, x), rtol=0, atol=1e-12)


# -- operators and hedges: one table per format, refusals name them --------------------------------------------

TNORMS = ["min", "prod", "bounded_difference", "drastic_product", "einstein_product", "hamacher_product",
          "nilpotent_minimum"]
SNORMS = ["max", "probor", "sum", "bounded_sum", "drastic_sum", "einstein_sum", "hamacher_sum",
          "nilpotent_maximum", "normalized_sum", "unbounded_sum"]


def test_operator_tables_cover_every_canonical_name():
    from fpid_core.fuzzy import fcl, fll

    for module in (fll, fcl):
        assert set(module.OPERATORS.values()) | {"unbounded_sum"} == set(TNORMS + SNORMS)
        assert set(module._OPERATOR_KEYWORD if module is fcl else module._OPERATOR_CLASS) == set(TNORMS + SNORMS)


@pytest.mark.parametrize("name", TNORMS[2:] + SNORMS[3:-1])
def test_every_operator_family_reads_and_round_trips_in_both_languages(name):
    # The engine has every family (issue 15, part 1): FLL's class name and FCL's keyword both reach it.
    from fpid_core.fuzzy import fcl, fll

    is_t = name in TNORMS
    cls = {v: k for k, v in fll.OPERATORS.items()}[name]
    key = "conjunction" if is_t else "aggregation"
    base = {"conjunction": "AlgebraicProduct", "aggregation": "AlgebraicSum"}[key]
    fis = loads_fll(POINTS_FLL.replace(f"{key}: {base}", f"{key}: {cls}"))
    assert (fis.and_method if is_t else fis.agg_method) == name
    assert loads_fll(fll.dumps_fll(fis)) == fis
    word = {v: k for k, v in reversed(fcl.OPERATORS.items())}[name]
    fkey = "AND" if is_t else "ACCU"
    # OR given too: an AND outside jFuzzyLogic's pairs (EPROD) leaves rule 1's OR without an operator.
    g = loads_fcl(HAND_FCL.replace("AND : MIN;" if is_t else "ACCU : MAX;",
                                   f"{fkey} : {word};" + ("\n    OR : MAX;" if is_t else "")))
    assert (g.and_method if is_t else g.agg_method) == name
    assert loads_fcl(fcl.dumps_fcl(g)) == g


@pytest.mark.parametrize("words, code", [("very", 4.2), ("somewhat", 4.05), ("very very", 4.4), ("not very", -4.2),
                                         ("not somewhat", -4.05)])
def test_power_hedges_read_as_rule_codes_and_evaluate_as_fuzzylite(words, code, fuzzylite):
    # very / somewhat are mu^2 / sqrt(mu) in both engines, applied right to left (not very = 1 - mu^2); "high" is
    # x's fourth term.
    text = POINTS_FLL.replace("if x is high then", f"if x is {words} high then")
    fis = loads_fll(text)
    assert [r.antecedent[0] for r in fis.rules if isinstance(r.antecedent[0], float)] == [code]
    assert loads_fll(dumps_fll(fis)) == fis
    X = grid(fis, 41)
    np.testing.assert_allclose(as_fuzzylite(fis, X), fuzzylite("fll", "eval", dumps_fll(fis), X), rtol=0, atol=1e-12)
    g = loads_fcl(HAND_FCL.replace("IF service IS poor", f"IF service IS {words} poor"))
    assert loads_fcl(dumps_fcl(g)) == g


# fuzzylite's own shapes and hedges (issue 27): Concave, Cosine, Spike, Binary; extremely, seldom, any (after
# not too); in the Sugeno system an input without terms read by a linear term, and an output range 0 .. 0.
SHAPES_FLL = """\
Engine: shapes
InputVariable: x
  enabled: true
  range: 0.000 10.000
  lock-range: false
  term: rising Concave 2.000 6.000
  term: falling Concave 8.000 4.000
  term: bump Cosine 5.000 4.000
  term: spike Spike 3.000 2.000
  term: above Binary 7.000 10.000
InputVariable: y
  enabled: true
  range: -1.000 1.000
  lock-range: false
  term: neg Triangle -1.000 -1.000 0.500
  term: pos Cosine 0.500 1.500
OutputVariable: z
  enabled: true
  range: 0.000 1.000
  lock-range: false
  aggregation: Maximum
  defuzzifier: Centroid 300
  default: nan
  lock-previous: false
  term: small Triangle 0.000 0.200 0.500
  term: medium Cosine 0.500 0.600
  term: large Concave 0.700 0.950
RuleBlock: rules
  enabled: true
  conjunction: Minimum
  disjunction: Maximum
  implication: Minimum
  activation: General
  rule: if x is extremely rising and y is neg then z is small
  rule: if x is not extremely falling or y is seldom pos then z is medium with 0.75
  rule: if x is seldom bump then z is large
  rule: if x is spike and y is any then z is medium
  rule: if x is above then z is large with 0.5
  rule: if x is not seldom spike and y is not any then z is small
"""
SUGENO_SHAPES_FLL = """\
Engine: sugeno_shapes
InputVariable: a
  enabled: true
  range: 0.000 1.000
  lock-range: false
  term: lo Concave 0.600 0.200
  term: hi Cosine 0.700 0.800
InputVariable: b
  enabled: true
  range: -2.000 2.000
  lock-range: false
OutputVariable: out
  enabled: true
  range: 0.000 0.000
  lock-range: false
  aggregation: none
  defuzzifier: WeightedAverage TakagiSugeno
  default: nan
  lock-previous: false
  term: line Linear 1.500 -0.500 0.250
  term: k Constant 2.000
RuleBlock: rules
  enabled: true
  conjunction: none
  disjunction: none
  implication: none
  activation: General
  rule: if a is extremely lo then out is line
  rule: if a is seldom hi then out is k
"""


@pytest.mark.parametrize("text", [SHAPES_FLL, SUGENO_SHAPES_FLL], ids=["mamdani", "sugeno"])
def test_fuzzylite_shapes_and_hedges_evaluate_as_fuzzylite(text, fuzzylite):
    fis = loads_fll(text)
    assert loads_fll(dumps_fll(fis)) == fis and loads_fcl(dumps_fcl(fis)) == fis
    X = grid(fis, 41)
    ours = as_fuzzylite(fis, X, samples=300)
    for frm, written in (("fll", text), ("fll", dumps_fll(fis, samples=300)), ("fcl", dumps_fcl(fis))):
        theirs = fuzzylite(frm, "eval", written, X)
        fired = ~np.isnan(theirs)  # the hand-written file's default is NaN where no rule fires
        assert fired.mean() > 0.8 if written is text else fired.all()
        if frm == "fcl" and fis.type == "mamdani":  # fuzzylite reads no resolution from FCL: its 100
            theirs, ours_here = theirs, as_fuzzylite(fis, X, samples=100)
        else:
            ours_here = ours
        np.testing.assert_allclose(ours_here[fired], theirs[fired], rtol=0, atol=1e-12)


def test_fuzzylite_shapes_and_hedges_in_fpid_terms():
    fis = loads_fll(SHAPES_FLL)
    assert [mf.type for mf in fis.inputs[0].mfs] == ["concavemf", "concavemf", "cosinemf", "spikemf", "binarymf"]
    assert fis.rules[0].hedges == ("fl_extremely", "") and fis.rules[1].antecedent == (-2, 2)
    assert fis.rules[3].hedges == ("", "fl_any") and fis.rules[3].antecedent == (4, 1)  # 'y is any': the first
    e = Rule((1,), (1,), hedges=("fl_extremely",))
    assert e.hedged and Rule._from_core(e._to_core()) == e
    cos = MembershipFunction("c", "cosinemf", (5.0, 4.0))
    np.testing.assert_allclose(cos([2.9, 3.0, 5.0, 6.0]), [0.0, 0.0, 1.0, 0.5], atol=1e-15)
    cav = MembershipFunction("c", "concavemf", (2.0, 6.0))
    assert list(cav([6.0, 9.0, 2.0])) == [1.0, 1.0, 0.5]  # (e - i) / (2e - i - x) below the end
    for kind, params, message in [("cosinemf", (0.0, 0.0), "width w must be > 0"),
                                  ("spikemf", (0.0, 0.0), "width w must be non-zero"),
                                  ("concavemf", (0.0,), "expected 2 parameters, got 1")]:
        with pytest.raises(ValueError, match=message):
            MembershipFunction("c", kind, params)
    for bad, message in [(("fl_extremely",), "one per input"), (("very", ""), "hedges\\[0\\] must be one of"),
                         (("", "fl_seldom"), "needs a plain membership-function index at antecedent\\[1\\]")]:
        with pytest.raises(ValueError, match=message):
            Rule((1, 0), (1,), hedges=bad)
    with pytest.raises(ValueError, match="plain membership-function index"):
        Rule((1.2,), (1,), hedges=("fl_seldom",))


def refused_by_c_type2_and_convert(fis: FIS, type2_message: str, fll_text: str, convert_message: str, tmp_path,
                                   capsys) -> None:
    """The exact C form refuses ``fis``'s hedge in rule 1, type-2 says ``type2_message``, and ``fpid convert``
    of ``fll_text`` to .fis fails with ``convert_message`` on stderr, writing nothing."""
    from fpid_core import codegen
    from fpid_core.cli.main import main
    from fpid_core.fuzzy import Type2FIS

    with pytest.raises(ValueError, match="the hedge in rule 1"):
        codegen.export_fis(fis, "hedged")
    with pytest.raises(ValueError, match=type2_message):
        Type2FIS(fis).validate()
    (tmp_path / "s.fll").write_text(fll_text)
    assert main(["convert", str(tmp_path / "s.fll"), str(tmp_path / "s.fis")]) == 1
    assert convert_message in capsys.readouterr().err
    assert not (tmp_path / "s.fis").exists()


def test_fuzzylite_shapes_and_hedges_that_other_targets_cannot_hold(tmp_path, capsys):
    from fpid_core import codegen
    from fpid_core.cli.main import main

    fis = loads_fll(SHAPES_FLL)
    with pytest.raises(ValueError, match="set 'rising' of 'x' \\(concavemf, fuzzylite's shape\\) cannot be written to a .fis"):
        dumps_fis(fis)
    no_shapes = loads_fll(SHAPES_FLL.replace("Concave 2.000 6.000", "Triangle 2 6 8").replace(
        "Concave 8.000 4.000", "Triangle 2 6 8").replace("Cosine 5.000 4.000", "Triangle 2 6 8").replace(
        "Spike 3.000 2.000", "Triangle 2 6 8").replace("Binary 7.000 10.000", "Triangle 2 6 8").replace(
        "Cosine 0.500 1.500", "Triangle 2 6 8").replace("Cosine 0.500 0.600", "Triangle 0 1 1").replace(
        "Concave 0.700 0.950", "Triangle 0 1 1"))
    with pytest.raises(ValueError, match="rule 1: fuzzylite's hedge 'fl_extremely' cannot be written to a .fis"):
        dumps_fis(no_shapes)
    plain = FIS("c", inputs=fis.inputs, outputs=fis.outputs, rules=[Rule((1, 2), (1,))])
    with pytest.raises(ValueError, match="set 'rising': the exact C form has no concavemf"):
        codegen.export_fis(plain, "shapes")
    assert codegen.export_fis(plain, "shapes", form="table").deviation is not None
    refused_by_c_type2_and_convert(no_shapes, "fuzzylite's hedges .* not supported in a type-2 system", SHAPES_FLL,
                                   "set 'rising' of 'x' (concavemf, fuzzylite's shape) cannot be written", tmp_path,
                                   capsys)
    assert main(["convert", str(tmp_path / "s.fll"), str(tmp_path / "s.fcl")]) == 0
    assert loads_fcl((tmp_path / "s.fcl").read_text()) == fis


@pytest.mark.parametrize("new", ["x is extremely seldom bump then z is large", "x is very seldom bump then z is large",
                                 "x is very not bump then z is large", "x is not not bump then z is large"])
def test_hedge_chains_no_rule_code_holds_read_as_expressions_and_evaluate_as_fuzzylite(new, fuzzylite):
    text = SHAPES_FLL.replace("x is seldom bump then z is large", new)
    fis = loads_fll(text)
    assert fis.rules[2].expression is not None and loads_fll(dumps_fll(fis)) == fis
    X = grid(fis, 41)
    theirs = fuzzylite("fll", "eval", dumps_fll(fis, samples=300), X)
    np.testing.assert_allclose(as_fuzzylite(fis, X, samples=300), theirs, rtol=0, atol=1e-12)


def test_hedges_fpid_cannot_say_in_text_are_refused():
    fis = loads_fll(POINTS_FLL)
    cube = FIS(fis.name, fis.type, and_method=fis.and_method, or_method=fis.or_method, imp_method=fis.imp_method,
               agg_method=fis.agg_method, defuzz=fis.defuzz, inputs=fis.inputs, outputs=fis.outputs,
               rules=[Rule((2.3, 0), fis.rules[0].consequent)])  # the toolkit's "extremely", mu^3
    with pytest.raises(ValueError, match="exponent 3, which fuzzylite has no hedge for"):
        dumps_fll(cube)


# Antecedents as expressions (and / or mixed, nested, a variable twice, hedges per proposition) and fuzzylite's
# chained rules (an output's term in an antecedent: its activation degree so far), on generated systems.
_TNORMS = {"min": "Minimum", "prod": "AlgebraicProduct", "bounded_difference": "BoundedDifference",
           "einstein_product": "EinsteinProduct", "hamacher_product": "HamacherProduct"}
# Not hamacher_sum: fpid evaluates it without fuzzylite's cancellation near a b = 1 (docs/fuzzy.md), which an
# OR of two degrees near 1 meets (fuzzylite's S(1 - 2^-53, 1) is 2).
_SNORMS = {"max": "Maximum", "probor": "AlgebraicSum", "bounded_sum": "BoundedSum", "einstein_sum": "EinsteinSum",
           "normalized_sum": "NormalizedSum"}


def expression_system(seed: int, weighted_first: bool = False) -> FIS:
    """Two inputs, two Mamdani outputs (the second's rules read the first's terms), random expression rules;
    ``weighted_first``: the first output is a Takagi-Sugeno one (constants, wtaver) of a hybrid system."""
    rng = np.random.default_rng(seed)
    def tri(name, a, b, c):
        return MembershipFunction(name, "trimf", (a, b, c))
    x = Variable("x", (0.0, 1.0), [tri("lo", -0.5, 0.0, 0.6), tri("mid", 0.1, 0.5, 0.9), tri("hi", 0.4, 1.0, 1.5)])
    y = Variable("y", (-1.0, 1.0), [tri("neg", -2.0, -1.0, 0.3), tri("pos", -0.3, 1.0, 2.0)])
    a = Variable("a", (0.0, 10.0), [tri("small", -5.0, 0.0, 6.0), tri("big", 4.0, 10.0, 15.0)])
    if weighted_first:
        a = Variable("a", (0.0, 10.0), [MembershipFunction("small", "constant", (2.0,)),
                                        MembershipFunction("big", "constant", (8.0,))], defuzz="wtaver")
    b = Variable("b", (-5.0, 5.0), [tri("down", -10.0, -5.0, 2.0), tri("up", -2.0, 5.0, 10.0),
                                    tri("flat", -3.0, 0.0, 3.0)])
    words = ["very", "somewhat", "not", "extremely", "seldom"]

    def prop(chained: bool) -> Proposition:
        hedges = tuple(rng.choice(words, size=int(rng.integers(0, 3))))
        if chained and rng.random() < 0.5:
            return Proposition(0, int(rng.integers(1, 3)), hedges, output=True)
        v = int(rng.integers(0, 2))
        return Proposition(v, int(rng.integers(1, len((x, y)[v].mfs) + 1)), hedges)

    def tree(depth: int, chained: bool):
        if depth == 0 or rng.random() < 0.3:
            return prop(chained)
        return Operator(str(rng.choice(["and", "or"])), tree(depth - 1, chained), tree(depth - 1, chained))

    rules = []
    for k in range(9):
        chained = k >= 4  # the rules after the first four may read output a
        cons = (int(rng.integers(1, 3)), 0) if k < 4 or rng.random() < 0.3 else (0, int(rng.integers(1, 4)))
        rules.append(Rule((0, 0), cons, float(rng.choice([1.0, 0.75])), expression=tree(3, chained)))
    rules.append(Rule((1, 0), (0, 3)))  # a flat rule among them
    return FIS("expressions", "mamdani", inputs=[x, y], outputs=[a, b], rules=rules,
               and_method=str(rng.choice(list(_TNORMS))), or_method=str(rng.choice(list(_SNORMS))),
               agg_method=str(rng.choice(["max", "probor", "bounded_sum"])), imp_method=str(rng.choice(["min", "prod"])))


@pytest.mark.parametrize("seed, weighted_first", [(seed, False) for seed in range(8)] + [(8, True), (9, True)])
def test_expression_and_chained_rules_evaluate_as_fuzzylite(seed, weighted_first, fuzzylite):
    fis = expression_system(seed, weighted_first)
    assert any(r.chained for r in fis.rules)
    text = dumps_fll(fis, samples=200)
    X = grid(fis, 15)
    # Read back, a rule one connective joins on distinct inputs is a flat rule again (evaluated in input order).
    for back in (loads_fll(text), loads_fcl(dumps_fcl(fis))):
        assert dumps_fll(back, samples=200) == dumps_fll(loads_fll(dumps_fll(back, samples=200)), samples=200)
        np.testing.assert_allclose(back.evaluate(X), fis.evaluate(X), rtol=0, atol=1e-12)
    theirs = fuzzylite("fll", "eval", text, X)
    np.testing.assert_allclose(as_fuzzylite(fis, X, samples=200), theirs, rtol=0, atol=1e-12)
    # fuzzylite reads FCL at 100 samples, and reads the point lists fpid's FCL writer makes of triangles as
    # Discrete terms, whose interpolation rounds otherwise: up to 9e-9 apart (seeds 2 and 3), where fpid agrees
    # with fuzzylite's FLL import of the same system within 1e-14.
    theirs_fcl = fuzzylite("fcl", "eval", dumps_fcl(fis), X)
    np.testing.assert_allclose(as_fuzzylite(fis, X, samples=100), theirs_fcl, rtol=0, atol=1e-7)


def test_chained_rules_follow_rule_order():
    fis = expression_system(0)
    chained = next(k for k, r in enumerate(fis.rules) if r.chained)
    reordered = fis.rules[chained:] + fis.rules[:chained]  # the chained rule first: it sees no activation yet
    other = FIS(fis.name, fis.type, inputs=fis.inputs, outputs=fis.outputs, rules=reordered,
                and_method=fis.and_method, or_method=fis.or_method, agg_method=fis.agg_method,
                imp_method=fis.imp_method)
    X = grid(fis, 15)
    assert not np.array_equal(fis.evaluate(X), other.evaluate(X))


@pytest.mark.parametrize("text, precedence", [
    ("if x is lo or x is mid and y is neg then a is small", "and first"),
    ("if (x is lo or x is mid) and y is neg then a is small", "parentheses"),
])
def test_fuzzylite_reads_and_before_or(text, precedence):
    fis = expression_system(0)
    base = dumps_fll(FIS(fis.name, inputs=fis.inputs, outputs=fis.outputs[:1], rules=[Rule((1, 0), (1,))]))
    rule = loads_fll(base.replace("if x is lo then a is small", text)).rules[0]
    lo, mid, neg = Proposition(0, 1), Proposition(0, 2), Proposition(1, 1)
    want = (Operator("or", lo, Operator("and", mid, neg)) if precedence == "and first"
            else Operator("and", Operator("or", lo, mid), neg))
    assert rule.expression == want


def test_jfuzzylogic_reads_and_or_from_the_left_and_not_of_a_parenthesis():
    fis = expression_system(0)
    one = FIS(fis.name, inputs=fis.inputs, outputs=fis.outputs[:1], rules=[Rule((1, 0), (1,))])
    # jFuzzyLogic accumulates per rule block (SUM where the block names none).
    text = dumps_fcl(one).replace("RULEBLOCK rules", "RULEBLOCK rules\n    ACCU : MAX;")
    lo, mid, neg = Proposition(0, 1), Proposition(0, 2), Proposition(1, 1)
    jfl = loads_fcl(text.replace("IF x IS lo THEN", "IF x IS lo OR x IS mid AND y IS neg THEN")
                    .replace("if x is lo then", "if x is lo or x is mid and y is neg then"), dialect="jfuzzylogic")
    assert jfl.rules[0].expression == Operator("and", Operator("or", lo, mid), neg)
    neg_text = text.replace("if x is lo then", "if NOT (x is lo or y is neg) then")
    rule = loads_fcl(neg_text, dialect="jfuzzylogic").rules[0]
    assert rule.expression == Negation(Operator("or", lo, neg))
    assert "not (x is lo or y is neg)" in dumps_fcl(loads_fcl(neg_text, dialect="jfuzzylogic"))
    with pytest.raises(FclParseError, match="NOT of a parenthesis"):
        loads_fcl(neg_text)
    with pytest.raises(ValueError, match="fuzzylite cannot say"):
        dumps_fll(loads_fcl(neg_text, dialect="jfuzzylogic"))


@pytest.mark.parametrize("rule, message", [
    ("if (x is lo or y is neg then a is small", "missing '\\)'|ends where"),
    ("if x is lo or y is neg) then a is small", "unbalanced '\\)'"),
    ("if x is lo or z is neg then a is small", "unknown variable 'z'"),
    ("if x is lo or y is wide then a is small", "'y' has no term 'wide'"),
    ("if " + "(" * 3 + "x is lo and y is neg" + ")" * 3 + " or " + " or ".join(["x is mid and y is pos"] * 70)
     + " then a is small", "nests .* deep, more than 64"),
])
def test_bad_expressions_are_refused_naming_the_line_and_the_rule(rule, message):
    fis = expression_system(0)
    base = dumps_fll(FIS(fis.name, inputs=fis.inputs, outputs=fis.outputs[:1], rules=[Rule((1, 0), (1,))]))
    line = base.split("\n").index("  rule: if x is lo then a is small") + 1
    with pytest.raises(FllParseError, match=f"line {line}: rule 'if .*{message}"):
        loads_fll(base.replace("if x is lo then a is small", rule))


def test_expression_rules_other_targets_refuse_by_name(tmp_path, capsys):
    from fpid_core import codegen
    from fpid_core.cli.main import main
    e = expression_system(1)
    fis = FIS(e.name, inputs=e.inputs, outputs=e.outputs, rules=e.rules)  # min, max: what the exact C form has
    with pytest.raises(ValueError, match="rule 1: its antecedent is an expression"):
        dumps_fis(fis)
    (tmp_path / "e.fll").write_text(dumps_fll(fis))
    assert main(["convert", str(tmp_path / "e.fll"), str(tmp_path / "e.fis")]) != 0
    assert "rule 1: its antecedent is an expression" in capsys.readouterr().err
    with pytest.raises(ValueError, match="rule 1's antecedent expression"):
        codegen.export_fis(fis, "ex")
    with pytest.raises(ValueError, match="antecedent expression .* not supported in a type-2 system"):
        Type2FIS.from_type1(fis, 0.1).evaluate([[0.5, 0.0]])


# fuzzylite's hedges on consequents (issue 27): on the activation degree, carried from a conclusion to the
# ones after it (fuzzylite 6 hedges the degree in place), on Mamdani and Takagi-Sugeno outputs.
def consequent_hedged(kind: str) -> FIS:
    x = Variable("x", (0.0, 10.0), [MembershipFunction("low", "trimf", (0.0, 0.0, 6.0)),
                                    MembershipFunction("high", "trimf", (4.0, 10.0, 10.0))])
    y = Variable("y", (-1.0, 1.0), [MembershipFunction("neg", "trimf", (-1.0, -1.0, 0.5)),
                                    MembershipFunction("pos", "trimf", (-0.5, 1.0, 1.0))])
    if kind == "sugeno":
        outs = [Variable("a", (0.0, 1.0), [MembershipFunction("one", "constant", (1.0,)),
                                           MembershipFunction("line", "linear", (0.5, 0.0, -1.0))]),
                Variable("b", (0.0, 1.0), [MembershipFunction("two", "constant", (2.0,)),
                                           MembershipFunction("line", "linear", (-0.25, 0.5, 3.0))])]
    else:
        outs = [Variable("u", (0.0, 1.0), [MembershipFunction("small", "trimf", (0.0, 0.2, 0.5)),
                                           MembershipFunction("large", "trimf", (0.4, 0.8, 1.0))]),
                Variable("v", (-1.0, 1.0), [MembershipFunction("down", "trimf", (-1.0, -0.5, 0.2)),
                                            MembershipFunction("up", "trimf", (-0.2, 0.5, 1.0))])]
    rules = [Rule((1, 1), (1, 2), consequent_hedges=("very very", "very very")),
             Rule((2, 2), (2, 1), 0.8, "or", consequent_hedges=("extremely", "somewhat extremely")),
             Rule((1, 2), (1, 2), consequent_hedges=("not seldom", "seldom")),
             Rule((2, 1), (1, 0), consequent_hedges=("any", ""))]
    return FIS(kind, kind, imp_method="prod" if kind == "mamdani" else "min", defuzz="centroid" if kind == "mamdani"
               else "wtaver", inputs=[x, y], outputs=outs, rules=rules)


@pytest.mark.parametrize("kind", ["mamdani", "sugeno"])
def test_consequent_hedges_evaluate_as_fuzzylite(kind, fuzzylite):
    fis = consequent_hedged(kind)
    text = dumps_fll(fis, samples=300)
    assert loads_fll(text) == fis and loads_fcl(dumps_fcl(fis)) == fis
    X = grid(fis, 41)
    theirs = fuzzylite("fll", "eval", text, X)
    assert np.isfinite(theirs).all()
    np.testing.assert_allclose(as_fuzzylite(fis, X, samples=300), theirs, rtol=0, atol=1e-12)

def test_consequent_hedges_in_fpid_terms(tmp_path, capsys):
    fis = consequent_hedged("mamdani")
    text = dumps_fll(fis)
    # Each conclusion carries the hedges of the ones before it: written shortest chain first, new words only.
    assert "then u is very very small and v is up\n" in text
    assert "then u is extremely large and v is somewhat down with 0.8\n" in text
    assert "then v is seldom up and u is not small\n" in text
    r = fis.rules[1]
    assert r.hedged and Rule._from_core(r._to_core()) == r
    assert r._to_core().degree_hedge == [[-1.0], [-1.0, 0.5]]  # applied right to left
    # A hedged height: "very very" is w^4, on both outputs.
    w = min(1 - 3.0 / 6.0, 1 - (-0.8 + 1) / 1.5)
    assert fis.trace([3.0, -0.8]).firing_strengths[0] == pytest.approx(w)
    for bad, message in [(("very",), "one per output"), (("", "quite"), "'quite' is not one of fuzzylite's hedges"),
                         (("very", ""), "needs a plain membership-function index at consequent\\[0\\]")]:
        with pytest.raises(ValueError, match=message):
            Rule((1, 0), (0, 1), consequent_hedges=bad)
    with pytest.raises(ValueError, match="more than 16"):
        Rule((1,), (1,), consequent_hedges=("very " * 17,))
    # fuzzylite's text cannot say two chains neither of which ends with the other.
    odd = FIS("c", inputs=fis.inputs, outputs=fis.outputs,
              rules=[Rule((1, 1), (1, 1), consequent_hedges=("very", "somewhat"))])
    with pytest.raises(ValueError, match="output 'v' is hedged 'somewhat' after 'u' is hedged 'very'"):
        dumps_fll(odd)
    ordered = FIS("c", inputs=fis.inputs, outputs=fis.outputs,
                  rules=[Rule((1, 1), (1, 1), consequent_hedges=("not very", "very"))])
    assert "then v is very down and u is not small" in dumps_fll(ordered) and loads_fll(dumps_fll(ordered)) == ordered
    with pytest.raises(ValueError, match="rule 1: fuzzylite's consequent hedge 'very very' .* cannot be written to a .fis"):
        dumps_fis(fis)
    refused_by_c_type2_and_convert(fis, "rules\\[0\\]: fuzzylite's hedges on a consequent .* not supported in a type-2",
                                   text, "fuzzylite's consequent hedge 'very very'", tmp_path, capsys)
    with pytest.raises(FllParseError, match="line 43: .*no term 'quite'"):
        loads_fll(text.replace("u is any small", "u is any quite"))


# fuzzylite's Function terms (issue 27): on inputs (x, an earlier input), as Takagi-Sugeno terms (the inputs,
# x the activation degree) and as Mamdani sets of x; fuzzylite's operators, precedence and functions.
FUNCTION_INPUTS = [
    ("a", (-3.0, 3.0), [MembershipFunction("wave", "functionmf", (), "(1 + sin(x * 2)) / 2"),
                        MembershipFunction("tri", "trimf", (-3.0, 0.0, 3.0)),
                        MembershipFunction("cmp", "functionmf", (), "max(0, min(1, ~x / 3 + gt(x, 1) * 0.5))")]),
    ("b", (0.0, 2.0), [MembershipFunction("lo", "trimf", (0.0, 0.0, 2.0)),
                       MembershipFunction("hi", "functionmf", (), "x ^ 2 / 4 + a * 0.01 - 2 ^ 3 ^ 0.5 % 1")]),
]
FUNCTION_OUTPUTS = {
    "sugeno": [MembershipFunction("f", "functionmf", (), "fabs(a) % 2 + sqrt(b) * x"),
               MembershipFunction("k", "constant", (1.5,)),
               MembershipFunction("g", "functionmf", (), "pow(b, 2) - atan2(a, 1) and 1 or eq(a, a) + round(~2.5)")],
    "mamdani": [MembershipFunction("f", "functionmf", (), "exp(~((x - 0.3) ^ 2) * 20)"),
                MembershipFunction("k", "trimf", (0.2, 0.5, 0.8)),
                MembershipFunction("g", "functionmf", (), "max(0, 1 - fabs(x - 0.7) * 4) * le(x, 0.9)")],
}


def function_system(kind: str) -> FIS:
    inputs = [Variable(n, r, mfs) for n, r, mfs in FUNCTION_INPUTS]
    out = Variable("y", (0.0, 1.0), FUNCTION_OUTPUTS[kind])
    rules = [Rule((1, 1), (1,)), Rule((3, 2), (2,), connective="or"), Rule((2, 0), (3,), 0.5)]
    return FIS(kind, kind, defuzz="wtaver" if kind == "sugeno" else "centroid", inputs=inputs, outputs=[out],
               rules=rules)


@pytest.mark.parametrize("kind", ["mamdani", "sugeno"])
def test_function_terms_evaluate_as_fuzzylite(kind, fuzzylite):
    fis = function_system(kind)
    text = dumps_fll(fis, samples=200)
    assert loads_fll(text) == fis
    X = grid(fis, 31)
    theirs = fuzzylite("fll", "eval", text, X)
    assert np.isfinite(theirs).all()
    np.testing.assert_allclose(as_fuzzylite(fis, X, samples=200), theirs, rtol=0, atol=1e-12)


@pytest.mark.parametrize("formula, message", [
    ("", "the formula is empty"),
    ("sin(x", "mismatched parentheses"),
    ("x)", "mismatched parentheses"),
    ("-x", "operator '-' takes 2 operands, found 1 .*write ~ to negate"),
    ("max(x)", "function 'max' takes 2 operands, found 1"),
    ("x x", "ill-formed, 2 values left"),
    ("q + 1", "unknown variable 'q' \\(it may use x, a, b\\)"),
    ("__import__", "unknown variable '__import__'"),
    ("sin(" * 40 + "x" + ")" * 40, "nested deeper than 32"),
    ("x + " * 300 + "x", "the formula of 'hi' \\(characters\\) is 1201, more than the limit of 1000"),
])
def test_bad_function_terms_are_refused_at_their_line(formula, message):
    text = dumps_fll(function_system("sugeno")).replace("term: hi Function x ^ 2 / 4 + a * 0.01 - 2 ^ 3 ^ 0.5 % 1",
                                                        f"term: hi Function {formula}")
    with pytest.raises(FllParseError, match=f"line 14: .*{message}"):
        loads_fll(text)


def test_function_terms_in_fpid_terms(tmp_path, capsys):
    from fpid_core import codegen
    from fpid_core.cli.main import main

    wave = FUNCTION_INPUTS[0][2][0]
    np.testing.assert_allclose(wave([0.0, np.pi / 4]), [0.5, 1.0], rtol=0, atol=1e-15)
    with pytest.raises(ValueError, match="only a functionmf takes one"):
        MembershipFunction("t", "trimf", (0.0, 1.0, 2.0), "x")
    with override_limits(function_depth=100):  # the core's own bound
        with pytest.raises(ValueError, match="nested deeper than 64"):
            MembershipFunction("f", "functionmf", (), "sin(" * 70 + "x" + ")" * 70)
    with pytest.raises(ValueError, match="outputs\\[0\\].mfs\\[0\\] 'f' .*unknown variable 'a'.*may read x only"):
        FIS("m", inputs=function_system("mamdani").inputs,
            outputs=[Variable("y", (0.0, 1.0), [MembershipFunction("f", "functionmf", (), "x * a")])],
            rules=[Rule((1, 1), (1,))]).validate()
    fis = function_system("sugeno")
    with pytest.raises(ValueError, match="set 'wave' of 'a' \\(functionmf, fuzzylite's shape\\) cannot be written"):
        dumps_fis(fis)
    assert loads_fcl(dumps_fcl(fis)) == fis  # fuzzylite's FCL dialect holds its Function terms
    with pytest.raises(ValueError, match="does not generate fuzzylite's Function term 'wave' of 'a'"):
        codegen.export_fis(fis, "fn")
    (tmp_path / "f.fll").write_text(dumps_fll(fis))
    assert main(["convert", str(tmp_path / "f.fll"), str(tmp_path / "f.fis")]) == 1
    assert "set 'wave' of 'a' (functionmf, fuzzylite's shape) cannot be written" in capsys.readouterr().err


def test_fll_none_operators_are_fine_where_no_rule_needs_them():
    text = (_IN + "InputVariable: z\n  range: 0 1\n  term: c Triangle 0 0.5 1\n" + _OUT
            + "RuleBlock: r\n  conjunction: none\n  disjunction: none\n  rule: if x is a then y is b\n")
    fis = loads_fll(text)
    assert len(fis.rules) == 1


# -- malformed files: every one a line-numbered error ---------------------------------------------------------

FLL_BROKEN = [
    ("Engine: e\nInputVariable x\n", 2, "expected 'key: value'"),
    ("range: 0 1\n", 1, "before any Engine"),
    ("InputVariable: x\n  range: 0 1\n  colour: red\n", 3, "unknown key 'colour'"),
    ("InputVariable: x\n  range: 0\n", 2, "range must be two numbers"),
    ("InputVariable: x\n  range: 1 0\n", 2, "range must be increasing"),
    ("InputVariable: x\n  range: 0 1\n  range: 0 2\n", 3, "duplicate key 'range'"),
    ("InputVariable: x\n  range: 0 1\n  term: f Function sin(x\n", 3, "Function 'sin(x': mismatched parentheses"),
    ("InputVariable: x\n  range: 0 1\n  term: a Wobble 0 1\n", 3, "unknown term type 'Wobble'"),
    ("InputVariable: x\n  range: 0 1\n  term: a Triangle 0 1\n", 3, "Triangle takes 3 parameters, got 2"),
    ("InputVariable: x\n  range: 0 1\n  term: a Triangle 0 0.5 1 0.8\n", 3, "a height (0.8)"),
    ("InputVariable: x\n  range: 0 1\n  term: a Triangle 1 0.5 0\n", 3, "a <= b <= c"),
    ("InputVariable: x\n  range: 0 1\n  term: a Triangle 0 x 1\n", 3, "cannot read parameter of term 'a' 'x'"),
    ("InputVariable: x\n  range: 0 1\n  term: a Gaussian 0 inf\n", 3, "is not finite: 'inf'"),
    ("InputVariable: x\n  range: 0 1\n  term: a SShape 1 1\n", 3, "zero-width edge"),
    ("InputVariable: x\n  enabled: false\n  range: 0 1\n", 2, "disabled"),
    ("InputVariable: x\n  enabled: maybe\n", 2, "enabled must be true or false"),
]
_OUT = "OutputVariable: y\n  range: 0 1\n  defuzzifier: Centroid 100\n  term: b Triangle 0 0.5 1\n"
_IN = "InputVariable: x\n  range: 0 1\n  term: a Triangle 0 0.5 1\n"
FLL_BROKEN += [
    (_IN + _OUT + "RuleBlock: r\n  rule: if x is c then y is b\n", 9, "'x' has no term 'c'"),
    (_IN + _OUT + "RuleBlock: r\n  rule: if z is a then y is b\n", 9, "unknown variable 'z'"),
    (_IN + _OUT + "RuleBlock: r\n  rule: if x is a then y is b with 2\n", 9, "weight must be in [0, 1]"),
    (_IN + _OUT + "RuleBlock: r\n  rule: x is a then y is b\n", 9, "expected 'if', got 'x'"),
    (_IN + _OUT + "RuleBlock: r\n  rule: if x is a\n", 9, "ends where 'then' was expected"),
    (_IN + _OUT + "RuleBlock: r\n  rule: if (x is a then y is b\n", 9, "missing ')'"),
    (_IN + _OUT + "RuleBlock: r\n  rule: if x is a then y is not\n", 9, "ends where a term of 'y' was expected"),
    (_IN + _OUT + "RuleBlock: r\n  activation: Highest 2\n", 9, "activation 'Highest 2'"),
    (_IN + _OUT + "RuleBlock: r\n  conjunction: Maximum\n", 9, "conjunction must be none or a T-norm"),
    (_IN + _OUT.replace("Centroid 100", "Centroid 1.5"), 6, "resolution must be an integer >= 2"),
    (_IN + _OUT.replace("Centroid 100", "Wobble"), 6, "defuzzifier must be one of"),
    (_IN + _OUT + "  lock-previous: yes\n", 8, "lock-previous"),
    (_IN + _OUT + "  default: zero\n", 8, "cannot read default 'zero'"),
    (_IN + _OUT + "  lock-range: true\n  default: 2\n", 9, "lock-range: true clips the default 2 into [0, 1]"),
    (_IN + _OUT.replace("Triangle 0 0.5 1", "Constant 1"), 7, "constant and linear need a Sugeno FIS"),
    (_IN, 3, "no OutputVariable"),
    ("InputVariable: Geschwindigkeit_ü\n  range: 0 1\n", 1, "InputVariable name 'Geschwindigkeit_ü' is not an FLL name"),
    ("InputVariable: x\n  range: 0 1\n  term: schnell€ Triangle 0 0.5 1\n", 3, "term name 'schnell€' is not an FLL name"),
    # fuzzylite cannot evaluate "and" without a conjunction; fpid used to read it as min without a word
    (_IN + "InputVariable: z\n  range: 0 1\n  term: c Triangle 0 0.5 1\n" + _OUT
     + "RuleBlock: r\n  conjunction: none\n  rule: if x is a and z is c then y is b\n", 13,
     "joins terms with 'and' but its rule block's conjunction is none (line 12)"),
    (_IN + "InputVariable: z\n  range: 0 1\n  term: c Triangle 0 0.5 1\n" + _OUT
     + "RuleBlock: r\n  disjunction: none\n  rule: if x is a or z is c then y is b\n", 13,
     "joins terms with 'or' but its rule block's disjunction is none"),
]

FCL_BROKEN = [
    ("VAR_INPUT\nEND_VAR\n", 1, "VAR_INPUT outside a FUNCTION_BLOCK"),
    ("FUNCTION_BLOCK f\nVAR_INPUT\n x : REAL;\n", 2, "VAR_INPUT '' is not closed by END_VAR"),
    ("FUNCTION_BLOCK f\nVAR_INPUT\n x : INT;\nEND_VAR\nEND_FUNCTION_BLOCK\n", 3, "fpid reads REAL variables"),
    ("FUNCTION_BLOCK f\n(* never closed\n", 2, "unterminated comment"),
    ("FUNCTION_BLOCK f\nWIBBLE\n", 2, "unexpected 'WIBBLE' outside a block"),
    ("FUNCTION_BLOCK f\nVAR_INPUT\nFUZZIFY x\n", 3, "FUZZIFY inside VAR_INPUT"),
]
_FCL_HEAD = "FUNCTION_BLOCK f\nVAR_INPUT\n x : REAL;\nEND_VAR\nVAR_OUTPUT\n y : REAL;\nEND_VAR\n"
_FZ = "FUZZIFY x\n RANGE := (0 .. 1);\n TERM a := (0, 0) (1, 1);\nEND_FUZZIFY\n"
_DF = "DEFUZZIFY y\n RANGE := (0 .. 1);\n TERM b := trian 0 0.5 1;\n METHOD : COG;\nEND_DEFUZZIFY\n"
_RB = "RULEBLOCK r\n RULE 1 : IF x IS a THEN y IS b;\nEND_RULEBLOCK\nEND_FUNCTION_BLOCK\n"
FCL_BROKEN += [
    (_FCL_HEAD + _FZ.replace("(0 .. 1)", "(0, 1)") + _DF + _RB, 9, "expected 'RANGE := (lo .. hi)'"),
    (_FCL_HEAD + _FZ.replace("(0 .. 1)", "(1 .. 0)") + _DF + _RB, 9, "RANGE must be increasing"),
    (_FCL_HEAD + _FZ.replace("(0, 0) (1, 1)", "(0, 0) (1, 1") + _DF + _RB, 10, "expected points"),
    (_FCL_HEAD + _FZ.replace("(0, 0) (1, 1)", "(0, 0)") + _DF + _RB, 10, "two or more points"),
    (_FCL_HEAD + _FZ.replace("(0, 0) (1, 1)", "(1, 0) (0, 1)") + _DF + _RB, 10, "x must not decrease"),
    (_FCL_HEAD + _FZ.replace("(0, 0) (1, 1)", "(0, 0) (1, 2)") + _DF + _RB, 10, "membership must be in [0, 1]"),
    (_FCL_HEAD + _FZ.replace("(0, 0) (1, 1)", "wobble 0 1") + _DF + _RB, 10, "unknown shape 'wobble'"),
    (_FCL_HEAD + _FZ.replace("(0, 0) (1, 1)", "Function 2*y") + _DF + _RB, 10, "an input's Function may not read outputs"),
    (_FCL_HEAD + _FZ.replace("(0, 0) (1, 1)", "trian 0 1") + _DF + _RB, 10, "trian takes 3 parameters"),
    (_FCL_HEAD + _FZ.replace("RANGE := (0 .. 1);\n", "").replace("(0, 0) (1, 1)", "Concave 0.5 1") + _DF + _RB, 9,
     "FUZZIFY 'x' has no RANGE, and term 'a' (concavemf) is no jFuzzyLogic shape"),
    (_FCL_HEAD + _FZ.replace("FUZZIFY x", "FUZZIFY z") + _DF + _RB, 8, "FUZZIFY 'z': no such variable"),
    (_FCL_HEAD + _DF + _RB, 3, "input 'x' has no terms and no RANGE"),
    (_FCL_HEAD + _FZ + _DF.replace(" METHOD : COG;\n", "").replace("trian 0 0.5 1", "0.5") + _RB, 14,
     "term 'b' is a singleton or FUNCTION, and METHOD is COG"),
    (_FCL_HEAD + _FZ + _DF.replace("COG", "XYZ") + _RB, 15, "METHOD must be one of COG"),
    (_FCL_HEAD + _FZ + _DF.replace("METHOD : COG;", "METHOD : COG;\n DEFAULT := 0 | KEEP;") + _RB, 16, "takes 'value' or 'value | NC'"),
    (_FCL_HEAD + _FZ + _DF.replace("METHOD : COG;", "LOCK : FOREVER;\n METHOD : COG;") + _RB, 15, "LOCK : FOREVER"),
    (_FCL_HEAD + _FZ + _DF + _RB.replace("IF x IS a", "IF x IS q"), 18, "'x' has no term 'q'"),
    (_FCL_HEAD + _FZ + _DF + _RB.replace("RULE 1 :", "RULE 1"), 18, "expected 'RULE n : IF"),
    (_FCL_HEAD + _FZ + _DF + _RB.replace(" RULE", " ACT : MAX;\n RULE"), 18, "ACT must be a T-norm"),
    (_FCL_HEAD + _FZ + _DF + _RB.replace("END_FUNCTION_BLOCK\n", ""), 19, "missing END_FUNCTION_BLOCK"),
]


BROKEN = [("fll", *case) for case in FLL_BROKEN] + [("fcl", *case) for case in FCL_BROKEN]


@pytest.mark.parametrize("fmt, text, line, message", BROKEN, ids=[f"{c[0]}{k}" for k, c in enumerate(BROKEN)])
def test_malformed_files_name_the_line(fmt, text, line, message, tmp_path):
    error = {"fll": FllParseError, "fcl": FclParseError}[fmt]
    with pytest.raises(error) as e:
        LOADS[fmt](text)
    assert message in e.value.message and e.value.line == line, (e.value.line, e.value.message)
    path = tmp_path / f"bad.{fmt}"
    path.write_text(text)
    with pytest.raises(error, match=f"{path}, line {line}: "):
        read_system(path)


def test_readers_check_the_file_and_the_limits(tmp_path):
    for read in (read_fll, read_fcl):
        with pytest.raises(ValueError, match="is a folder, not a regular file"):
            read(tmp_path)
        with pytest.raises(FileNotFoundError, match="does not exist"):
            read(tmp_path / "missing")
    tipper = read_fis(DATA / "tipper.fis")
    big = dumps_fll(tipper)
    (tmp_path / "big.fcl").write_text(dumps_fcl(tipper))
    with override_limits(fis_bytes=100):
        with pytest.raises(ValueError, match="more than the limit of 100 \\(fis_bytes\\)"):
            loads_fll(big)
        with pytest.raises(ValueError, match="fis_bytes"):
            read_fcl(tmp_path / "big.fcl")
    with override_limits(fis_line=30):
        with pytest.raises(FllParseError, match=r"line \d+: the length of this line .* \(fis_line\)"):
            loads_fll(big)
    with override_limits(rules=3):
        with pytest.raises(FllParseError, match="the number of rules is 4, more than the limit of 3"):
            loads_fll(big)
    with override_limits(mfs=5):
        with pytest.raises(FclParseError, match="the number of terms is 8, more than the limit of 5"):
            loads_fcl(dumps_fcl(tipper))


def test_writers_refuse_what_the_formats_cannot_say():
    fis = read_fis(DATA / "tipper.fis")
    renamed = FIS("t", inputs=[Variable("the service", fis.inputs[0].range, fis.inputs[0].mfs), fis.inputs[1]],
                  outputs=fis.outputs, rules=fis.rules)
    for dumps in (dumps_fll, dumps_fcl):
        with pytest.raises(ValueError, match="'the service' cannot be written"):
            dumps(renamed)
    negated = FIS("t", inputs=fis.inputs, outputs=fis.outputs, rules=[Rule((1, 0), (-1,))])
    with pytest.raises(ValueError, match="negates or hedges output 'tip'"):
        dumps_fll(negated)
    with pytest.raises(ValueError, match="samples must be an integer >= 2"):
        dumps_fll(fis, samples=1)
    step = FIS("t", inputs=[Variable("x", (0, 1), (MembershipFunction("s", "smf", (0.5, 0.5)),))],
               outputs=fis.outputs, rules=[Rule((1,), (1,))])
    with pytest.raises(ValueError, match="zero-width edge"):
        dumps_fcl(step)


# -- property: any system the formats can say survives each of them -------------------------------------------

_name = st.from_regex(r"[A-Za-z][A-Za-z0-9_]{0,5}", fullmatch=True).filter(
    lambda s: s.lower() not in ("if", "then", "is", "and", "or", "with", "any", "extremely", "not", "seldom",
                                "somewhat", "very"))
_float = st.floats(-10.0, 10.0)


def _sorted(n):
    return st.lists(_float, min_size=n, max_size=n).map(lambda v: tuple(sorted(v)))


def _strict(n):
    return st.lists(_float, min_size=n, max_size=n, unique=True).map(lambda v: tuple(sorted(v)))


_SETS = {
    "gaussmf": st.tuples(st.floats(0.01, 10.0), _float),
    "gauss2mf": st.tuples(st.floats(0.01, 10.0), _float, st.floats(0.01, 10.0), _float),
    "trimf": _sorted(3),
    "trapmf": _sorted(4),
    "gbellmf": st.tuples(st.floats(0.1, 10.0), st.floats(0.1, 5.0), _float),
    "sigmf": st.tuples(_float, _float),
    "dsigmf": st.tuples(_float, _float, _float, _float),
    "psigmf": st.tuples(_float, _float, _float, _float),
    "smf": _strict(2),
    "zmf": _strict(2),
    "pimf": _strict(4),
    # not exactly a triangle or trapezoid, which the readers return as trimf / trapmf (equal but for rounding)
    "pwlmf": st.integers(2, 5).flatmap(lambda n: st.tuples(_sorted(n), st.lists(st.floats(0, 1), min_size=n,
                                                                                 max_size=n))).filter(
        lambda p: tuple(p[1]) not in ((0.0, 1.0, 0.0), (0.0, 1.0, 1.0, 0.0))).map(
        lambda p: tuple(v for xy in zip(*p) for v in xy)),
}


@st.composite
def random_fis(draw):
    sugeno = draw(st.booleans())
    n_in, n_out = draw(st.integers(1, 3)), draw(st.integers(1, 2))
    names = draw(st.lists(_name, min_size=n_in + n_out, max_size=n_in + n_out, unique=True))

    def sets(n):
        labels = draw(st.lists(_name, min_size=n, max_size=n, unique=True))
        out = []
        for label in labels:
            kind = draw(st.sampled_from(sorted(_SETS)))
            out.append(MembershipFunction(label, kind, draw(_SETS[kind])))
        return tuple(out)

    def terms(n):
        labels = draw(st.lists(_name, min_size=n, max_size=n, unique=True))
        if draw(st.booleans()):
            return tuple(MembershipFunction(t, "constant", (draw(_float),)) for t in labels)
        return tuple(MembershipFunction(t, "linear", tuple(draw(_float) for _ in range(n_in + 1))) for t in labels)

    inputs = [Variable(names[i], (-10.0, 10.0), sets(draw(st.integers(1, 3)))) for i in range(n_in)]
    outputs = [Variable(names[n_in + o], (-10.0, 10.0), terms(draw(st.integers(1, 3))) if sugeno
                        else sets(draw(st.integers(1, 3)))) for o in range(n_out)]
    rules = []
    for _ in range(draw(st.integers(1, 5))):
        ant = [draw(st.integers(-len(v.mfs), len(v.mfs))) for v in inputs]
        if not any(ant):
            ant[0] = 1
        cons = [draw(st.integers(0, len(v.mfs))) for v in outputs]
        if not any(cons):
            cons[0] = 1
        rules.append(Rule(tuple(ant), tuple(cons), draw(st.sampled_from([1.0, 0.5, 0.25])),
                          draw(st.sampled_from(["and", "or"]))))
    kw = dict(and_method=draw(st.sampled_from(["min", "prod"])), or_method=draw(st.sampled_from(["max", "probor"])))
    if not sugeno:
        kw |= dict(imp_method=draw(st.sampled_from(["min", "prod"])), agg_method=draw(st.sampled_from(["max", "sum",
                                                                                                       "probor"])),
                   defuzz=draw(st.sampled_from(["centroid", "fl_bisector", "fl_mom", "fl_som", "fl_lom"])))
    else:
        kw["defuzz"] = draw(st.sampled_from(["wtaver", "wtsum"]))
    return FIS(draw(_name), "sugeno" if sugeno else "mamdani", inputs=inputs, outputs=outputs, rules=rules,
               no_fire_value=draw(st.sampled_from([None, 0.25])), **kw)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(random_fis(), st.sampled_from(["fll", "fcl"]))
def test_random_systems_survive_each_format(fis, fmt):
    back = LOADS[fmt](DUMPS[fmt](fis))
    X = np.random.default_rng(0).uniform(-11, 11, (25, fis.n_inputs))
    np.testing.assert_array_equal(back.evaluate(X), fis.evaluate(X))

    def connective(r: Rule) -> str:  # a rule of one proposition has none in the text
        return r.connective if sum(a != 0 for a in r.antecedent) > 1 else "and"

    rules = [Rule(r.antecedent, r.consequent, r.weight, connective(r)) for r in fis.rules]
    same = FIS(fis.name, fis.type, and_method=fis.and_method, or_method=fis.or_method, imp_method=fis.imp_method,
               agg_method=fis.agg_method, defuzz=fis.defuzz, inputs=fis.inputs, outputs=fis.outputs, rules=rules,
               no_fire_value=fis.no_fire_value)
    assert back == same


def test_tunable_keeps_pwlmf_points_valid():
    from fpid_core.fuzzy import tunable

    fis = loads_fll(POINTS_FLL)
    t = tunable(fis).fix("input", "output").free("input.x.steps.")
    assert t["input.x.steps.1"].lower == 0.0 and t["input.x.steps.1"].upper == 1.0  # a membership
    assert (t["input.x.steps.0"].lower, t["input.x.steps.0"].upper) == (0.0, 10.0)  # a position
    x = t.vector()
    x[0::2], x[1::2] = x[0::2][::-1], np.clip(x[1::2] + 0.5, 0.0, 1.0)  # x out of order
    steps = t.apply(x).inputs[0].mfs[2]
    assert list(steps.params[0::2]) == sorted(steps.params[0::2]) and steps.type == "pwlmf"


def test_clamped_inputs_are_fll_lock_range(fuzzylite):
    from fpid_core import paper_flc

    fis = paper_flc()  # clamp_inputs=True
    assert dumps_fll(fis).count("lock-range: true") == 2 and loads_fll(dumps_fll(fis)) == fis
    X = np.random.default_rng(1).uniform(-3.0, 3.0, (200, 2))  # mostly outside [-1, 1]
    np.testing.assert_allclose(as_fuzzylite(fis, X), fuzzylite("fll", "eval", dumps_fll(fis), X), rtol=0, atol=1e-12)
    raw = paper_flc(clamp_inputs=False)
    assert np.abs(as_fuzzylite(raw, X) - as_fuzzylite(fis, X)).max() > 0.1  # the clamp matters on these points
    mixed = dumps_fll(fis).replace("lock-range: true", "lock-range: false", 1)
    with pytest.raises(FllParseError, match="lock-range of input 'CE' differs from input 'E'"):
        loads_fll(mixed)


_PIECES = ["(", ")", ":", ";", ":=", "..", ",", "#", "(*", "*)", "nan", "inf", "1e999", "-", " ", "\n", "is", "not",
           "and", "or", "with", "then", "if", "END_VAR", "TERM", "RANGE", "0", "1e-320", "'", "\t", "é", "\x00"]


@settings(max_examples=300, deadline=None)
@given(st.sampled_from(["fll", "fcl"]), st.sampled_from(["tipper", "sugeno", "all_mfs", "hand"]),
       st.lists(st.tuples(st.floats(0, 1), st.integers(0, 12), st.sampled_from(["cut", "insert", "repeat"]),
                          st.sampled_from(_PIECES)), min_size=1, max_size=4))
def test_damaged_files_give_a_located_error_or_a_system(fmt, name, edits):
    text = (HAND_FCL if fmt == "fcl" else POINTS_FLL) if name == "hand" else DUMPS[fmt](read_fis(DATA / f"{name}.fis"))
    for where, width, kind, piece in edits:
        i = int(where * (len(text) - 1))
        text = {"cut": text[:i] + text[i + width:], "insert": text[:i] + piece + text[i:],
                "repeat": text[:i + width] + text[i:]}[kind]
    try:
        fis = LOADS[fmt](text)
    except FisParseError as e:  # FllParseError / FclParseError
        assert e.line is not None and 1 <= e.line <= text.count("\n") + 1, str(e)
    else:
        fis.validate()


# Outputs of their own defuzzifier and resolution, Mamdani and Takagi-Sugeno ones in one system (fuzzylite's
# hybrid examples): integral outputs at three resolutions, a weighted average and a weighted sum.
MIXED_FLL = """\
Engine: mixed
InputVariable: x
  enabled: true
  range: 0.000 10.000
  lock-range: false
  term: low Triangle 0.000 0.000 6.000
  term: mid Trapezoid 2.000 4.000 6.000 8.000
  term: high Gaussian 8.000 1.500
InputVariable: y
  enabled: true
  range: -1.000 1.000
  lock-range: false
  term: neg Ramp 0.500 -1.000
  term: pos Bell 0.600 0.400 2.000
OutputVariable: a
  enabled: true
  range: 0.000 1.000
  lock-range: false
  aggregation: Maximum
  defuzzifier: Centroid 37
  default: nan
  lock-previous: false
  term: s Triangle 0.000 0.200 0.600
  term: b Triangle 0.400 0.800 1.000
OutputVariable: b
  enabled: true
  range: -1.000 1.000
  lock-range: false
  aggregation: Maximum
  defuzzifier: Bisector 250
  default: nan
  lock-previous: false
  term: n Gaussian -0.500 0.300
  term: p Trapezoid -0.200 0.300 0.600 1.000
OutputVariable: c
  enabled: true
  range: 0.000 5.000
  lock-range: false
  aggregation: Maximum
  defuzzifier: LargestOfMaximum 81
  default: nan
  lock-previous: false
  term: lo Triangle 0.000 1.000 3.000
  term: hi Trapezoid 2.000 3.500 4.000 5.000
OutputVariable: d
  enabled: true
  range: 0.000 10.000
  lock-range: false
  aggregation: none
  defuzzifier: WeightedAverage TakagiSugeno
  default: nan
  lock-previous: false
  term: k Constant 2.000
  term: l Linear 0.300 2.000 1.000
OutputVariable: e
  enabled: true
  range: 0.000 10.000
  lock-range: false
  aggregation: none
  defuzzifier: WeightedSum TakagiSugeno
  default: nan
  lock-previous: false
  term: k Constant 3.000
  term: l Linear -0.200 1.000 4.000
RuleBlock: rules
  enabled: true
  conjunction: Minimum
  disjunction: Maximum
  implication: AlgebraicProduct
  activation: General
  rule: if x is low and y is neg then a is s and b is n and c is lo and d is k and e is l
  rule: if x is mid then a is b and b is p and c is hi and d is l and e is k with 0.8
  rule: if x is high or y is pos then a is b and b is n and c is hi and d is l and e is l with 0.6
  rule: if x is not mid and y is pos then a is s and b is p and c is lo and d is k and e is k
"""


def test_outputs_of_their_own_defuzzifier_and_resolution_evaluate_as_fuzzylite(fuzzylite):
    fis = loads_fll(MIXED_FLL)
    assert fis.type == "mamdani"
    assert fis.output_defuzz == ("centroid", "fl_bisector", "fl_lom", "wtaver", "wtsum")
    assert fis.output_samples == (37, 250, 81, None, None)
    X = grid(fis, 13)
    theirs = fuzzylite("fll", "eval", MIXED_FLL, X)
    ours = np.asarray(fis.evaluate(X, sampling="midpoint"))  # each output at its own resolution
    fired = ~np.isnan(theirs)
    assert fired.sum() > 0.9 * theirs.size
    np.testing.assert_allclose(ours[fired], theirs[fired], rtol=0, atol=1e-12)
    # Written back, fuzzylite reads the same system, and fpid too.
    text = dumps_fll(fis)
    assert loads_fll(text) == fis
    np.testing.assert_allclose(ours[fired], fuzzylite("fll", "eval", text, X)[fired], rtol=0, atol=1e-12)


def test_hybrid_outputs_of_one_resolution_evaluate_as_fuzzylite_in_fll_and_fcl(fuzzylite):
    # One resolution is not part of the system, as before (samples=R when evaluating); FCL holds the methods.
    text = MIXED_FLL.replace("Centroid 37", "Centroid 64").replace("Bisector 250", "Bisector 64")
    text = text.replace("LargestOfMaximum 81", "LargestOfMaximum 64")
    fis = loads_fll(text)
    assert fis.output_samples == (None,) * 5
    X = grid(fis, 9)
    ours = np.asarray(fis.evaluate(X, samples=64, sampling="midpoint"))
    theirs = fuzzylite("fll", "eval", text, X)
    fired = ~np.isnan(theirs)
    np.testing.assert_allclose(ours[fired], theirs[fired], rtol=0, atol=1e-12)
    fcl = dumps_fcl(fis)
    assert "METHOD : COG;" in fcl and "METHOD : RM;" in fcl and "METHOD : COGS;" in fcl
    assert loads_fcl(fcl).output_defuzz == fis.output_defuzz
    # fuzzylite reads an FCL COG at its default 100 samples.
    np.testing.assert_allclose(np.asarray(fis.evaluate(X, samples=100, sampling="midpoint"))[fired],
                               fuzzylite("fcl", "eval", fcl, X)[fired], rtol=0, atol=1e-12)


# fuzzylite's Tsukamoto outputs: each rule's value is the inverse of its monotonic term at its activation degree
# (Ramp, Sigmoid, SShape, ZShape, Concave), weighted as its defuzzifier weighs; beside a Mamdani output.
TSUKAMOTO_FLL = """\
Engine: tsukamoto
InputVariable: x
  enabled: true
  range: -10.000 10.000
  lock-range: false
  term: small Bell -10.000 5.000 3.000
  term: medium Bell 0.000 5.000 3.000
  term: large Bell 10.000 5.000 3.000
InputVariable: y
  enabled: true
  range: 0.000 1.000
  lock-range: false
  term: low Ramp 1.000 0.000
  term: high Triangle 0.200 1.000 1.800
OutputVariable: ramps
  enabled: true
  range: 0.000 1.000
  lock-range: false
  aggregation: none
  defuzzifier: WeightedAverage Tsukamoto
  default: nan
  lock-previous: false
  term: b Ramp 0.600 0.400
  term: a Ramp 0.000 0.250
  term: c Ramp 0.700 1.000
OutputVariable: sigmoids
  enabled: true
  range: 0.020 1.000
  lock-range: false
  aggregation: none
  defuzzifier: WeightedSum Automatic
  default: nan
  lock-previous: false
  term: b Sigmoid 0.500 -30.000
  term: a Sigmoid 0.130 30.000
  term: c Sigmoid 0.830 12.000
OutputVariable: shapes
  enabled: true
  range: 0.000 1.000
  lock-range: false
  aggregation: none
  defuzzifier: WeightedAverage Automatic
  default: nan
  lock-previous: false
  term: b ZShape 0.300 0.600
  term: a SShape 0.000 0.250
  term: c SShape 0.700 1.000
OutputVariable: concaves
  enabled: true
  range: 0.000 1.000
  lock-range: false
  aggregation: none
  defuzzifier: WeightedAverage Tsukamoto
  default: nan
  lock-previous: false
  term: b Concave 0.500 0.400
  term: a Concave 0.240 0.250
  term: c Concave 0.900 1.000
OutputVariable: tip
  enabled: true
  range: 0.000 30.000
  lock-range: false
  aggregation: Maximum
  defuzzifier: Centroid 80
  default: nan
  lock-previous: false
  term: cheap Triangle 0.000 5.000 10.000
  term: generous Triangle 10.000 20.000 30.000
RuleBlock: rules
  enabled: true
  conjunction: AlgebraicProduct
  disjunction: Maximum
  implication: Minimum
  activation: General
  rule: if x is small then ramps is a and sigmoids is a and shapes is a and concaves is a and tip is cheap
  rule: if x is medium and y is low then ramps is b and sigmoids is b and shapes is b and concaves is b and tip is cheap
  rule: if x is large or y is high then ramps is c and sigmoids is c and shapes is c and concaves is c and tip is generous with 0.7
"""


def test_tsukamoto_outputs_evaluate_as_fuzzylite(fuzzylite):
    fis = loads_fll(TSUKAMOTO_FLL)
    assert fis.type == "mamdani"  # the Centroid output; the others are weighted ones
    assert fis.output_defuzz == ("wtaver", "wtsum", "wtaver", "wtaver", "centroid")
    X = grid(fis, 15)
    theirs = fuzzylite("fll", "eval", TSUKAMOTO_FLL, X)
    ours = np.asarray(fis.evaluate(X, samples=80, sampling="midpoint"))
    fired = ~np.isnan(theirs)
    assert fired.all()
    np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-12)
    # Written back as FLL and FCL (Tsukamoto ramps as Ramp, not Discrete), fuzzylite and fpid read the same.
    for fmt, text in (("fll", dumps_fll(fis, samples=80)), ("fcl", dumps_fcl(fis))):
        assert "Ramp 0.6 0.4" in text
        assert LOADS[fmt](text).output_defuzz == fis.output_defuzz
        samples = 80 if fmt == "fll" else 100
        np.testing.assert_allclose(np.asarray(fis.evaluate(X, samples=samples, sampling="midpoint")),
                                   fuzzylite(fmt, "eval", text, X), rtol=0, atol=1e-12)
    assert loads_fll(dumps_fll(fis, samples=80)) == fis


@pytest.mark.parametrize(("old", "new", "message"), [
    ("defuzzifier: WeightedAverage Tsukamoto", "defuzzifier: WeightedAverage TakagiSugeno",
     "WeightedAverage TakagiSugeno: output 'ramps' has Tsukamoto terms"),
    ("term: a Ramp 0.000 0.250", "term: a Constant 0.250", "a Takagi-Sugeno term beside outputs[0].mfs[0] 'b'"),
    ("term: a Ramp 0.000 0.250", "term: a Triangle 0.000 0.250 0.500",
     "a Sugeno output takes constant or linear (or a functionmf), or fuzzylite's Tsukamoto sets"),
])
def test_tsukamoto_outputs_fpid_cannot_evaluate_as_fuzzylite_are_refused_at_their_line(old, new, message):
    with pytest.raises(FllParseError, match=re.escape(message)):
        loads_fll(TSUKAMOTO_FLL.replace(old, new))


def test_expression_rules_survive_the_core_and_tuning():
    from fpid_core.fuzzy import tunable
    fis = expression_system(4)
    assert FIS._from_spec(fis._to_spec()) == fis
    t = tunable(fis)
    again = t.apply(t.vector())
    assert again.rules == fis.rules
    X = grid(fis, 9)
    np.testing.assert_array_equal(again.evaluate(X), fis.evaluate(X))


@pytest.mark.parametrize("and_method, or_method", [("min", "max"), ("prod", "probor"),
                                                    ("bounded_difference", "bounded_sum")])
def test_jfuzzylogic_not_of_a_parenthesis_keeps_de_morgans_laws(and_method, or_method):
    # jFuzzyLogic's testDeMorgan, on sets that are not 1 everywhere (its files' are): under a dual pair,
    # NOT (a OR b) fires as NOT a AND NOT b, NOT (a AND b) as NOT a OR NOT b.
    base = expression_system(0)
    one = FIS(base.name, inputs=base.inputs, outputs=base.outputs[:1], rules=[Rule((1, 0), (1,))],
              and_method=and_method, or_method=or_method)
    text = dumps_fcl(one).replace("RULEBLOCK rules", "RULEBLOCK rules\n    ACCU : MAX;")
    rules = ["if NOT (x is mid OR y is pos) then a is small", "if NOT x is mid AND NOT y is pos then a is small",
             "if NOT (x is mid AND y is pos) then a is small", "if NOT x is mid OR NOT y is pos then a is small"]
    text = text.replace("RULE 1 : if x is lo then a is small;",
                        "\n".join(f"    RULE {k} : {r};" for k, r in enumerate(rules, start=1)))
    fis = loads_fcl(text, dialect="jfuzzylogic")
    for x in grid(fis, 41):
        w = fis.trace(x).firing_strengths
        assert abs(w[0] - w[1]) <= 1e-15 and abs(w[2] - w[3]) <= 1e-15


def test_a_rule_reading_an_output_without_aggregation_is_refused_at_its_line():
    fis = expression_system(0)
    text = dumps_fll(fis).replace("  aggregation: AlgebraicSum\n  defuzzifier: Centroid 100\n  default: 5",
                                  "  aggregation: none\n  defuzzifier: Centroid 100\n  default: 5", 1)
    assert "aggregation: none" in text
    chained = next(k for k, r in enumerate(fis.rules) if r.chained)
    line = text.split("\n").index(f"  rule: {text.split('  rule: ')[chained + 1].splitlines()[0]}") + 1
    with pytest.raises(FllParseError, match=f"line {line}: the rule reads output 'a', which has no aggregation"):
        loads_fll(text)
