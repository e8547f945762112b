"""Stateful systems: fuzzylite's lock-previous outputs and Function terms that read outputs.

A stateful system's rows are evaluated in order, as fuzzylite's ``Engine::process()`` row after row: closed-form
sequences first, then fuzzylite 6 C++ itself on the same rows in the same order (skipped without it).
"""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import numpy as np
import pytest
from conftest import build_fuzzylite_program

from fpid_core.fuzzy import FIS, MembershipFunction, Rule, Type2FIS, Variable, dumps_fcl, dumps_fll, loads_fcl, loads_fll
from fpid_core.fuzzy.compiled import engine_of
from fpid_core.fuzzy.formats import dropped_settings

HARNESS = (Path(__file__).parent.parent / "tools" / "fuzzylite_harness.cpp").read_text()
NAN = float("nan")

# x near 2 (0 < x < 4) fires the one rule; elsewhere no rule fires.
NEAR = MembershipFunction("near", "trimf", (0.0, 2.0, 4.0))
ALL = MembershipFunction("all", "pwlmf", (0.0, 1.0, 10.0, 1.0))  # 1 everywhere: its rule always fires


def locked_system(lock: bool = True) -> FIS:
    """y = x where x is near 2, over [0, 10]; its no-fire value is 5 (the middle of the range)."""
    y = Variable("y", (0.0, 10.0), (MembershipFunction("line", "linear", (1.0, 0.0)),), lock_previous=lock)
    return FIS("locked", "sugeno", inputs=[Variable("x", (0.0, 10.0), (NEAR,))], outputs=[y], rules=[Rule((1,), (1,))])


def reading_system() -> FIS:
    """a = x (where x is near 2), b = 2 a + 1 (a of this row), c = d + 1 (d of the previous row), d = x,
    n = max(n, 0) + 1 (itself, the previous row: the row count)."""
    f = lambda name, e: (MembershipFunction(name, "functionmf", (), e),)  # noqa: E731
    outs = [Variable("a", (0.0, 10.0), (MembershipFunction("line", "linear", (1.0, 0.0)),)),
            Variable("b", (0.0, 30.0), f("twice", "a * 2 + 1")),
            Variable("c", (0.0, 30.0), f("later", "d + 1")),
            Variable("d", (0.0, 10.0), (MembershipFunction("line", "linear", (1.0, 0.0)),)),
            Variable("n", (0.0, 100.0), f("count", "max(n, 0) + 1"))]
    return FIS("reading", "sugeno", inputs=[Variable("x", (0.0, 10.0), (NEAR, ALL))], outputs=outs,
               rules=[Rule((1,), (1, 0, 0, 0, 0)), Rule((2,), (0, 1, 1, 1, 1))])


def mamdani_locked() -> FIS:
    """A Mamdani y of two triangles concluded where x is near 2 or near 8; between them it keeps its last value."""
    x = Variable("x", (0.0, 10.0), (NEAR, MembershipFunction("far", "trimf", (6.0, 8.0, 10.0))))
    y = Variable("y", (0.0, 1.0), (MembershipFunction("lo", "trimf", (0.0, 0.2, 0.5)),
                                   MembershipFunction("hi", "trimf", (0.4, 0.8, 1.0))), lock_previous=True)
    return FIS("mamdani", inputs=[x], outputs=[y], rules=[Rule((1,), (1,)), Rule((2,), (2,))])


def earlier_system() -> FIS:
    """A locked a = x where x is near 2, and b = 2 a + 1, which FLL holds (a Function reading an earlier output)."""
    f = reading_system()
    a = Variable("a", (0.0, 10.0), f.outputs[0].mfs, lock_previous=True)
    return FIS("earlier", "sugeno", inputs=f.inputs, outputs=[a, f.outputs[1]],
               rules=[Rule((1,), (1, 0)), Rule((2,), (0, 1))])


X = np.array([[1.0], [2.0], [5.0], [6.0], [3.0], [9.0]])


def test_a_locked_output_keeps_its_last_value_where_no_rule_fires():
    fis = locked_system()
    assert fis.is_stateful and not locked_system(False).is_stateful
    np.testing.assert_array_equal(fis.evaluate(X), [1.0, 2.0, 2.0, 2.0, 3.0, 3.0])
    np.testing.assert_array_equal(locked_system(False).evaluate(X), [1.0, 2.0, 5.0, 5.0, 3.0, 5.0])
    # No previous value yet: the no-fire value, as an unlocked output; the next rows keep it until a rule fires.
    np.testing.assert_array_equal(fis.evaluate(np.array([[5.0], [9.0], [1.0], [9.0]])), [5.0, 5.0, 1.0, 1.0])
    assert fis.evaluate([9.0]) == 5.0  # one row: a sequence of one, from no previous value


def test_the_state_carries_a_sequence_across_calls_and_threads_do_not_matter():
    fis = locked_system()
    whole, end = fis.evaluate(X, return_state=True)
    first, mid = fis.evaluate(X[:3], return_state=True)
    rest, end2 = fis.evaluate(X[3:], state=mid, return_state=True)
    np.testing.assert_array_equal(np.concatenate([first, rest]), whole)
    np.testing.assert_array_equal(end, end2)
    np.testing.assert_array_equal(mid, [[2.0], [2.0]])
    y, s = fis.evaluate([9.0], state=[[NAN], [7.0]], return_state=True)  # a state given by the caller
    assert y == 7.0 and s.tolist() == [[7.0], [7.0]]
    big = np.random.default_rng(1).uniform(0, 10, (3000, 1))
    np.testing.assert_array_equal(fis.evaluate(big, threads=1), fis.evaluate(big, threads=2))


def test_functions_read_earlier_outputs_of_this_row_and_later_ones_of_the_previous_row():
    fis = reading_system()
    assert fis.is_stateful
    Y = fis.evaluate(X)
    a, b, c, d, n = Y.T
    np.testing.assert_array_equal(a, [1.0, 2.0, 5.0, 5.0, 3.0, 5.0])  # no-fire: 5, the middle of [0, 10]
    np.testing.assert_array_equal(b, 2 * a + 1)
    np.testing.assert_array_equal(d, X[:, 0])
    np.testing.assert_array_equal(c[1:], d[:-1] + 1)
    assert np.isnan(c[0])  # d has no previous value before the first row
    np.testing.assert_array_equal(n, np.arange(1, len(X) + 1))
    _, s = fis.evaluate(X, return_state=True)
    np.testing.assert_array_equal(fis.evaluate([4.5], state=s), fis.evaluate(np.vstack([X, [[4.5]]]))[-1])


def test_bad_states_and_bad_formulas_are_refused_naming_them():
    fis = locked_system()
    with pytest.raises(ValueError, match=r"state must have shape \(2, 1\), got shape \(1,\)"):
        fis.evaluate(X, state=[NAN])
    with pytest.raises(ValueError, match=r"state\[1\] holds each output's last finite value .*inf"):
        fis.evaluate(X, state=[[0.0], [np.inf]])
    # A stateless system checks the state's shape, and does not depend on it.
    y, s = locked_system(False).evaluate(X, state=[[1.0], [2.0]], return_state=True)
    np.testing.assert_array_equal(y, locked_system(False).evaluate(X))
    assert np.isnan(s).all() and s.shape == (2, 1)
    with pytest.raises(ValueError, match=r"state must have shape \(2, 1\), got shape \(2, 2\)"):
        locked_system(False).evaluate(X, state=np.zeros((2, 2)))
    with pytest.raises(ValueError, match="inputs\\[0\\].mfs\\[1\\] 'f' .*unknown variable 'y'.*an input's Function "
                                         "may not read outputs"):
        FIS("s", "sugeno", inputs=[Variable("x", (0.0, 10.0), (NEAR, MembershipFunction("f", "functionmf", (), "y")))],
            outputs=locked_system().outputs, rules=[Rule((1,), (1,))]).validate()
    with pytest.raises(ValueError, match="outputs\\[0\\].mfs\\[0\\] .f. .*unknown variable .z. \\(it may use x, u, y\\)"):
        FIS("s", "sugeno", inputs=[Variable("u", (0.0, 10.0), (NEAR,))],
            outputs=[Variable("y", (0.0, 1.0), (MembershipFunction("f", "functionmf", (), "z"),))],
            rules=[Rule((1,), (1,))]).validate()
    with pytest.raises(ValueError, match="input 'x': defuzz, samples and lock_previous are an output's"):
        FIS("s", inputs=[Variable("x", (0.0, 1.0), (NEAR,), lock_previous=True)])
    with pytest.raises(TypeError, match="lock_previous of 'y' must be True or False, got 1"):
        Variable("y", (0.0, 1.0), (), lock_previous=1)  # type: ignore[arg-type]


def test_what_cannot_carry_the_state_refuses_it():
    from fpid_core import FISTree, codegen

    for fis in (locked_system(), reading_system()):
        with pytest.raises(ValueError, match=f"FIS '{fis.name}' is stateful .*evaluates each row on its own"):
            engine_of(fis)
    with pytest.raises(ValueError, match="lock_previous on 'y'"):
        engine_of(locked_system())
    with pytest.raises(ValueError, match="Functions reading outputs in 'b', 'c', 'n'"):
        engine_of(reading_system())
    with pytest.raises(ValueError, match="FIS 'locked' is stateful"):
        FISTree([locked_system()]).evaluate([1.0])
    with pytest.raises(ValueError, match="the C export does not generate lock-previous on output 'y'"):
        codegen.export_fis(locked_system(), "fn")
    with pytest.raises(ValueError, match="'y': lock-previous is not supported in a type-2 system"):
        Type2FIS.from_type1(locked_system()).validate()
    assert dropped_settings(locked_system(), "fis") == [
        "lock-previous on 'y' (an output no rule concludes keeps its previous value)"]
    assert dropped_settings(locked_system(), "fll") == dropped_settings(locked_system(), "fcl") == []


def test_convert_says_what_a_fis_file_drops(tmp_path, capsys):
    from fpid_core.cli.main import main

    (tmp_path / "locked.fll").write_text(dumps_fll(locked_system()))
    assert main(["convert", str(tmp_path / "locked.fll"), str(tmp_path / "locked.fis")]) == 0
    assert "a .fis file cannot hold lock-previous on 'y'" in capsys.readouterr().err
    assert main(["convert", str(tmp_path / "locked.fll"), str(tmp_path / "locked.fcl")]) == 0
    assert "lock-previous" not in capsys.readouterr().err
    assert loads_fcl((tmp_path / "locked.fcl").read_text()) == locked_system()


def test_fll_and_fcl_hold_lock_previous_and_functions_reading_outputs():
    for fis in (locked_system(), earlier_system()):
        assert loads_fll(dumps_fll(fis)) == fis
    for fis in (locked_system(), reading_system(), earlier_system()):
        assert loads_fcl(dumps_fcl(fis)) == fis
    np.testing.assert_array_equal(earlier_system().evaluate(X), [[1, 3], [2, 5], [2, 5], [2, 5], [3, 7], [3, 7]])
    # fuzzylite's FLL importer evaluates a formula as it reads it: only the variables of earlier blocks exist.
    with pytest.raises(ValueError, match="term 'later' \\(Function\\) of output 'c' reads output 'd', which FLL "
                                         "cannot say: fuzzylite's FLL importer"):
        dumps_fll(reading_system())
    text = dumps_fll(earlier_system()).replace("Function a * 2 + 1", "Function b * 2 + 1")
    line = text[:text.index("Function b")].count("\n") + 1
    with pytest.raises(ValueError, match=f"line {line}: term 'twice' \\(Function\\) of output 'b' reads output 'b'"):
        loads_fll(text)
    assert "lock-previous: true" in dumps_fll(locked_system())
    assert "DEFAULT := 5 | NC;" in dumps_fcl(locked_system())
    assert "TERM twice := Function a * 2 + 1;" in dumps_fcl(reading_system())
    # fuzzylite's FCL also says lock-previous as LOCK : PREVIOUS; jFuzzyLogic's dialect keeps its own NC.
    text = dumps_fcl(locked_system(False)).replace("    DEFAULT := 5;", "    LOCK : PREVIOUS;\n    DEFAULT := nan;")
    assert loads_fcl(text).outputs[0].lock_previous
    assert "lock_previous" in repr(locked_system()) and "lock_previous" not in repr(locked_system(False))


@pytest.fixture(scope="module")
def fuzzylite(tmp_path_factory):
    """fuzzylite(frm, text, X): fuzzylite 6 evaluating the rows of X in order on one engine."""
    exe = build_fuzzylite_program(tmp_path_factory, "fl", HARNESS)

    def run(frm: str, text: str, X: np.ndarray) -> np.ndarray:
        path = exe.parent / f"system.{frm}"
        path.write_text(text)
        stdin = "\n".join(" ".join(repr(float(v)) for v in row) for row in X) + "\n"
        r = subprocess.run([str(exe), frm, "eval", str(path)], input=stdin, capture_output=True, text=True,
                           env=dict(os.environ, FL_MACHEPS="0"))
        assert r.returncode == 0, r.stderr
        return np.array([[float(t) for t in line.split()] for line in r.stdout.strip().split("\n")])

    return run


def test_a_locked_mamdani_output_keeps_its_defuzzified_value():
    fis = mamdani_locked()
    y = fis.evaluate(np.array([[2.0], [5.0], [8.0], [5.0], [0.0]]))
    assert y[1] == y[0] and y[3] == y[4] == y[2] and y[0] < 0.5 < y[2]


@pytest.mark.parametrize("frm, make", [("fll", locked_system), ("fcl", locked_system), ("fll", earlier_system),
                                       ("fcl", earlier_system), ("fcl", reading_system), ("fll", mamdani_locked)])
def test_sequences_agree_with_fuzzylite(frm, make, fuzzylite):
    fis = make()
    X = np.random.default_rng(2).uniform(0.0, 10.0, (400, 1))
    X[::7] = 5.0  # rows where no rule fires
    theirs = fuzzylite(frm, (dumps_fll if frm == "fll" else dumps_fcl)(fis), X)
    # fuzzylite's integral defuzzifiers: 100 cell midpoints (the FLL writer's resolution).
    ours = np.asarray(fis.evaluate(X, samples=100, sampling="midpoint")).reshape(len(X), -1)
    np.testing.assert_array_equal(np.isnan(ours), np.isnan(theirs))
    np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-12)
