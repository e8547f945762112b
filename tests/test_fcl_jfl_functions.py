"""jFuzzyLogic's FUNCTION terms that are not linear (fuzzy/fcl.py, ``dialect="jfuzzylogic"``): read as fpid's
``functionmf`` with the formula in fpid's grammar, evaluated as jFuzzyLogic evaluates them (a singleton at the
formula's value, implied at the rule's degree), checked against the closed form of tests/data/jfl_functions.fcl;
and what fpid refuses, naming the line and the term. tools/jfuzzylogic_corpus.py checks jFuzzyLogic's own
tests/junit_functions.fcl against its table and against jFuzzyLogic itself."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from fpid_core.fuzzy import FclParseError, dumps_fcl, dumps_fll, loads_fcl, loads_fll, read_fcl

PUMP = Path(__file__).parent / "data" / "jfl_functions.fcl"


def jfl(text: str, **kw):
    return loads_fcl(text, dialect="jfuzzylogic", **kw)


def line_of(text: str, needle: str) -> int:
    return next(k for k, line in enumerate(text.splitlines(), start=1) if needle in line)


def pump_closed_form(speed: float, load: float) -> float:
    """The file's system by hand: its point-list sets, PROD, NOT as 1 - mu, and COGS's weighted average under
    SUM, each FUNCTION as jFuzzyLogic's grammar groups it (^ and % from the left, % as Java's, fmod)."""
    slow, fast, light = 1 - speed / 10, speed / 10, 1 - load / 4
    w = np.array([slow, 0.5 * fast * (1 - light), light])
    idle = speed * 2 + 1
    surge = (2.0 ** 3.0) ** load * 0.015 + math.fmod(abs(speed - 6.5), 1.5)
    wave = 5 * math.sin(speed) - math.exp(load / -4) * math.log10(speed + 10) + 25.0 * -0.125
    return float((w * np.array([idle, surge, wave])).sum() / w.sum())


def test_non_linear_functions_read_as_formulas_and_evaluate_as_their_closed_form():
    fis = read_fcl(PUMP, dialect="jfuzzylogic")
    assert fis.type == "sugeno" and fis.defuzz == "wtaver"
    idle, surge, wave = fis.outputs[0].mfs
    assert (idle.type, idle.params) == ("linear", (2.0, 0.0, 1.0))  # linear stays linear
    # The tree in fpid's grammar, every operation in parentheses: 2 ^ 3 ^ load is (2 ^ 3) ^ load in jFuzzyLogic.
    assert surge.type == "functionmf"
    assert surge.expression == "((((2.0 ^ 3.0) ^ load) * 0.015) + (abs((speed - 6.5)) % 1.5))"
    assert wave.expression == ("(((5.0 * sin(speed)) - (exp((load / (~4.0))) * log10((speed + 10.0)))) + "
                               "(25.0 * (~0.125)))")
    grid = [(s, ld) for s in np.linspace(0, 10, 11) for ld in np.linspace(0, 4, 9)]
    ours = np.asarray(fis.evaluate(np.array(grid)), dtype=float).reshape(-1)
    want = np.array([pump_closed_form(s, ld) for s, ld in grid])
    assert np.abs(ours - want).max() < 1e-12
    # A linear formula with an infinite part is a formula (a linear term holds finite numbers): inf, as in Java.
    inf = jfl(PUMP.read_text().replace("2 ^ 3 ^ load * 1.5e-2 + ABS(speed - 6.5) % 1.5", "speed + EXP(1000)"))
    assert inf.outputs[0].mfs[1].expression == "(speed + exp(1000.0))"
    assert float(inf.evaluate([10.0, 4.0])) == math.inf
    # Not 2 ^ (3 ^ load): the grouping is checked, not only the value somewhere.
    assert abs(float(fis.evaluate([10.0, 4.0])) - pump_closed_form(10.0, 4.0)) < 1e-12
    assert pump_closed_form(10.0, 4.0) == pytest.approx(61.94, abs=1e-9)  # jFuzzyLogic 1f421d1 gives 61.94 there


def test_the_formula_does_not_read_the_rule_degree_and_survives_fll():
    fis = read_fcl(PUMP, dialect="jfuzzylogic")
    # A rule weight scales the degree, which moves the average but not the term's value: surge alone fires
    # when slow = light = 0 (speed 10, load 4).
    heavier = jfl(PUMP.read_text().replace("WITH 0.5", "WITH 0.9"))
    assert float(heavier.evaluate([10.0, 4.0])) == float(fis.evaluate([10.0, 4.0]))
    # FLL and fuzzylite's FCL hold fuzzylite's Function, whose x (the degree) the formula does not read: same
    # outputs.
    X = np.array([[s, ld] for s in (0.0, 2.5, 9.0) for ld in (0.0, 1.0, 3.5)])
    for back in (loads_fll(dumps_fll(fis)), loads_fcl(dumps_fcl(fis))):
        assert np.array_equal(back.evaluate(X), fis.evaluate(X))
    assert "Function" in dumps_fcl(fis)


@pytest.mark.parametrize("formula, message", [
    ("speed -1", r"'-1' where the end was expected \(jFuzzyLogic's lexer .*'- 1'"),
    ("(speed+1) * load", r"'\+1' where '\)' was expected"),
    ("-speed * load", "no unary minus"),
    ("SIN speed", r"SIN takes a parenthesis"),
    ("LN(0 - 1) * speed + 3", r"LN\(\(0 - 1\)\) is NaN, and jFuzzyLogic's \+ - \* / skip a NaN operand"),
    ("0 / 0 + speed * load", r"\(0 / 0\) is NaN"),
    ("power * speed", "reads output 'power'"),
    ("speed * torque", "no variable 'torque'"),
])
def test_what_fpid_cannot_evaluate_as_jfuzzylogic_is_refused_at_its_line(formula, message):
    text = PUMP.read_text().replace("5 * Sin(speed) - exp(load / -4) * LOG(speed + 10) + 2.5E+1 * -0.125", formula)
    with pytest.raises(FclParseError, match=message) as e:
        jfl(text)
    assert e.value.line == line_of(text, "TERM wave") and "term 'wave'" in str(e.value)


@pytest.mark.parametrize("name, why", [
    ("x", "takes x for the rule's activation degree"),
    ("sqrt", "'sqrt' is a function or operator in fpid's formulas"),
    ("inf", "'inf' is a number in fpid's formulas"),
])
def test_inputs_fpid_formulas_read_as_something_else_are_refused(name, why):
    text = PUMP.read_text().replace("load", name)
    with pytest.raises(FclParseError, match=f"reads input '{name}', and .*{why}") as e:
        jfl(text)
    assert e.value.line == line_of(text, "TERM surge")
    # A linear FUNCTION of such an input is a linear term, which names no variable: read.
    linear = text.replace(f"2 ^ 3 ^ {name} * 1.5e-2 + ABS(speed - 6.5) % 1.5", f"{name} * 2").replace(
        f"5 * Sin(speed) - exp({name} / -4) * LOG(speed + 10) + 2.5E+1 * -0.125", "3")
    assert [m.type for m in jfl(linear).outputs[0].mfs] == ["linear", "linear", "constant"]


def test_accumulation_other_than_sum_is_refused_with_a_formula():
    text = PUMP.read_text().replace("AND : PROD;", "AND : PROD;\n    ACCU : MAX;")
    with pytest.raises(FclParseError, match="FUNCTION 'surge' is not linear, and ACCU is MAX, not SUM") as e:
        jfl(text)
    assert e.value.line == line_of(text, "ACCU : MAX")


def test_default_without_assignment_names_the_missing_semicolon():
    text = PUMP.read_text().replace("    DEFAULT := 0;\n", "")
    text = text.replace("    TERM idle", "    DEFAULT = 0\n    TERM idle")
    with pytest.raises(FclParseError, match=r"expected 'DEFAULT := \.\.\.', got DEFAULT '= 0\s+TERM idle.*\(and no ';' "
                                            "before TERM\\)") as e:
        jfl(text)
    assert e.value.line == line_of(text, "DEFAULT = 0")


@pytest.mark.parametrize("formula, message", [
    ("(" * 60 + "speed" + ")" * 60, "parentheses nested more than 50 deep"),
    (" + ".join(["speed"] * 250), "more than 200 operations nested"),
    ("SIN(" * 40 + "speed" + ")" * 40, "nested deeper than 32"),  # fpid's function_depth limit
])
def test_deep_formulas_are_refused_at_their_line_not_by_python(formula, message):
    text = PUMP.read_text().replace("2 ^ 3 ^ load * 1.5e-2 + ABS(speed - 6.5) % 1.5", formula)
    with pytest.raises(FclParseError, match=message) as e:
        jfl(text)
    assert e.value.line == line_of(text, "TERM surge")
    # A long linear sum within the bounds is one linear term.
    assert jfl(PUMP.read_text().replace("2 ^ 3 ^ load * 1.5e-2 + ABS(speed - 6.5) % 1.5",
                                        " + ".join(["speed"] * 150))).outputs[0].mfs[1].params == (150.0, 0.0, 0.0)
