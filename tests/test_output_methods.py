"""Outputs with their own defuzzification method and sample count (fuzzylite's per-output defuzzifiers and
resolutions, its hybrid Mamdani + Takagi-Sugeno systems), and jFuzzyLogic's ``stepped`` sampling.

The cross-checks against fuzzylite C++ are in tests/test_formats.py (its fuzzylite fixture); here the engine's
own guarantees: an output evaluates to the bits of a system of that output alone, the one-method case keeps its
bits, and what a format or the C export cannot hold is refused naming the output.
"""

from __future__ import annotations

import numpy as np
import pytest

from fpid_core import codegen
from fpid_core.cli import main
from fpid_core.fuzzy import FIS, MembershipFunction, Rule, Type2FIS, Variable, dumps_fcl, dumps_fis, dumps_fll
from fpid_core.fuzzy import loads_fcl, loads_fll
from fpid_core.fuzzy.formats import matlab_refusal, with_defuzz

X_IN = Variable("x", (0.0, 1.0), (MembershipFunction("lo", "trimf", (-1.0, 0.0, 1.0)),
                                  MembershipFunction("hi", "gaussmf", (0.3, 1.0))))
A = (MembershipFunction("s", "trimf", (0.0, 0.2, 0.6)), MembershipFunction("b", "trimf", (0.4, 0.8, 1.0)))
B = (MembershipFunction("n", "gaussmf", (0.3, -0.5)), MembershipFunction("p", "trapmf", (-0.2, 0.3, 0.6, 1.0)))
C = (MembershipFunction("k", "constant", (2.0,)), MembershipFunction("l", "linear", (3.0, 1.0)))
RULES = (Rule((1,), (1, 2, 1)), Rule((2,), (2, 1, 2), 0.7), Rule((-1,), (2, 2, 1), 0.4))


def hybrid(**outputs) -> FIS:
    """Two Mamdani outputs and a Takagi-Sugeno one; ``outputs`` override each output's defuzz / samples."""
    a = Variable("a", (0.0, 1.0), A, **outputs.get("a", {}))
    b = Variable("b", (-1.0, 1.0), B, **outputs.get("b", {"defuzz": "fl_bisector", "samples": 37}))
    c = Variable("c", (0.0, 0.0), C, **outputs.get("c", {"defuzz": "wtaver"}))
    return FIS("hy", and_method="prod", imp_method="prod", inputs=[X_IN], outputs=[a, b, c], rules=RULES)


def alone(fis: FIS, k: int) -> FIS:
    """The system of output k alone, with its method as the system's."""
    v = fis.outputs[k]
    d = fis.output_defuzz[k]
    return FIS("one", "sugeno" if d in ("wtaver", "wtsum") else "mamdani", and_method=fis.and_method,
               imp_method=fis.imp_method, defuzz=d, inputs=fis.inputs, outputs=[Variable(v.name, v.range, v.mfs)],
               rules=[Rule(r.antecedent, (r.consequent[k],), r.weight) for r in fis.rules])


@pytest.mark.parametrize("sampling", ["linspace", "midpoint", "stepped"])
def test_each_output_evaluates_as_a_system_of_that_output_alone(sampling):
    fis = hybrid()
    X = np.linspace(0.0, 1.0, 41)[:, None]
    y = fis.evaluate(X, samples=64, sampling=sampling)
    assert y.shape == (41, 3)
    for k, samples in enumerate((64, 37, 64)):
        assert y[:, k].tolist() == alone(fis, k).evaluate(X, samples=samples, sampling=sampling).tolist()
    tr = fis.trace([0.3], samples=64, sampling=sampling)
    assert [len(p) for p in tr.sample_points] == [64, 37, 0]
    assert tr.outputs.tolist() == y[12].tolist()


def test_one_method_for_all_outputs_keeps_its_bits():
    # An output naming the system's own method, or the evaluation's sample count, changes nothing.
    plain = hybrid(b={}, c={}).outputs[:2]
    base = FIS("two", inputs=[X_IN], outputs=plain, rules=[Rule(r.antecedent, r.consequent[:2]) for r in RULES])
    named = FIS("two", inputs=[X_IN], outputs=[Variable(v.name, v.range, v.mfs, "centroid", 101) for v in plain],
                rules=base.rules)
    X = np.linspace(-0.2, 1.2, 57)[:, None]
    assert named.evaluate(X).tolist() == base.evaluate(X).tolist()
    assert named.defuzz == base.defuzz == "centroid"


def test_the_system_method_where_outputs_agree_and_a_named_error_where_not():
    fis = hybrid()
    assert fis.output_defuzz == ("centroid", "fl_bisector", "wtaver")
    assert fis.output_samples == (None, 37, None)
    assert fis.type == "mamdani" and fis.mixed
    assert FIS._from_spec(fis._to_spec()) == fis  # the core's spec carries them (tuning rebuilds systems from it)
    with pytest.raises(ValueError, match=r"FIS 'hy' has no one defuzz: its outputs differ \('a' centroid, "
                                         r"'b' fl_bisector, 'c' wtaver\); read output_defuzz"):
        fis.defuzz
    assert "c [0, 0]: 2 MFs (k, l), defuzz=wtaver" in repr(fis)
    assert "b [-1, 1]: 2 MFs (n, p), defuzz=fl_bisector, samples=37" in repr(fis)


def test_bad_output_settings_name_the_output_and_value():
    with pytest.raises(ValueError, match=r"defuzz of 'a' must be one of .*; got 'cog'"):
        Variable("a", (0.0, 1.0), A, defuzz="cog")
    with pytest.raises(ValueError, match=r"samples of 'a' must be >= 2, got 1"):
        Variable("a", (0.0, 1.0), A, samples=1)
    with pytest.raises(TypeError, match=r"samples of 'a' must be an integer or None, got 2.5"):
        Variable("a", (0.0, 1.0), A, samples=2.5)
    with pytest.raises(ValueError, match=r"input 'x': defuzz, samples and lock_previous are an output's"):
        FIS(inputs=[Variable("x", (0.0, 1.0), X_IN.mfs, defuzz="centroid")])
    with pytest.raises(ValueError, match=r"outputs\[2\] 'c': samples 50 on a wtaver output, which samples nothing"):
        hybrid(c={"defuzz": "wtaver", "samples": 50}).validate()
    with pytest.raises(ValueError, match=r"outputs\[1\].mfs\[0\] 'n' \(gaussmf\): a Sugeno output takes constant"):
        hybrid(b={"defuzz": "wtsum"}).validate()
    sugeno = FIS("s", "sugeno", inputs=[X_IN], outputs=[Variable("c", (0.0, 0.0), C, defuzz="centroid")],
                 rules=[Rule((1,), (1,))])
    with pytest.raises(ValueError, match=r"outputs\[0\] 'c': defuzz centroid in a Sugeno FIS, whose outputs take "
                                         "wtaver or wtsum"):
        sugeno.validate()


def test_fll_and_fcl_carry_each_output_method_fis_and_the_c_export_refuse_it():
    fis = hybrid()
    # FLL writes a resolution for every output, the others' at samples= (100): read back, each keeps its own.
    back = loads_fll(dumps_fll(fis))
    assert back.output_samples == (100, 37, None) and back.output_defuzz == fis.output_defuzz
    X = np.linspace(0.0, 1.0, 21)[:, None]
    assert back.evaluate(X, sampling="midpoint").tolist() == fis.evaluate(X, 100, "midpoint").tolist()
    assert loads_fll(dumps_fll(back, samples=7)) == back
    text = dumps_fll(fis)
    assert "defuzzifier: Centroid 100\n" in text and "defuzzifier: Bisector 37\n" in text
    assert "defuzzifier: WeightedAverage TakagiSugeno\n" in text
    with pytest.raises(ValueError, match=r"output 'b' has its own samples \(37\), which FCL cannot say"):
        dumps_fcl(fis)
    same_samples = hybrid(b={"defuzz": "fl_bisector"})
    assert loads_fcl(dumps_fcl(same_samples)) == same_samples
    message = (r"FIS 'hy': outputs with their own defuzzification or samples \('b' fl_bisector at 37 samples, "
               r"'c' wtaver\) cannot be written to .fis")
    with pytest.raises(ValueError, match=message):
        dumps_fis(fis)
    assert matlab_refusal(fis) is not None and "'b' fl_bisector at 37 samples" in matlab_refusal(fis)
    with pytest.raises(ValueError, match=r"the C export does not generate outputs with their own defuzzification"):
        codegen.export_fis(fis, "hy")
    with pytest.raises(ValueError, match=r"one defuzzification and one sampling for all outputs"):
        Type2FIS.from_type1(fis).evaluate([0.5])


def test_with_defuzz_sets_the_outputs_of_its_kind(tmp_path, capsys):
    fis = with_defuzz(hybrid(), "fl_mom")
    assert fis.output_defuzz == ("fl_mom", "fl_mom", "wtaver")
    assert fis.output_samples == (None, 37, None)  # the method changes, the samples stay
    (tmp_path / "hy.fll").write_text(dumps_fll(hybrid(b={"defuzz": "fl_bisector"})))
    assert main(["convert", str(tmp_path / "hy.fll"), str(tmp_path / "hy.fis")]) == 1
    assert "'c' wtaver) cannot be written to .fis" in capsys.readouterr().err
    assert main(["convert", str(tmp_path / "hy.fll"), str(tmp_path / "hy.fcl"), "--defuzz", "fl_lom"]) == 0
    err = capsys.readouterr().err
    assert "defuzz centroid -> fl_lom" in err and "defuzz fl_bisector -> fl_lom" in err
    assert loads_fcl((tmp_path / "hy.fcl").read_text()).output_defuzz == ("fl_lom", "fl_lom", "wtaver")


def test_stepped_sampling_is_a_running_sum_of_the_step():
    fis = alone(hybrid(), 0)
    z = fis.trace([0.4], samples=1000, sampling="stepped").sample_points[0]
    step = (1.0 - 0.0) / 1000
    expected = [0.0]
    for _ in range(999):
        expected.append(expected[-1] + step)
    assert z.tolist() == expected
    # A type-2 system of equal lower and upper sets reduces to the type-1 centroid, on the same grid.
    t2 = Type2FIS.from_type1(fis)
    for x in (0.1, 0.4, 0.9):
        assert t2.evaluate([x], samples=1000, sampling="stepped") == pytest.approx(
            fis.evaluate([x], samples=1000, sampling="stepped"), abs=1e-12)


def tsukamoto_system(*terms: MembershipFunction, defuzz: str = "wtaver") -> FIS:
    out = Variable("z", (0.0, 1.0), terms)
    return FIS("ts", "sugeno", defuzz=defuzz, inputs=[X_IN], outputs=[out],
               rules=[Rule((k % 2 + 1,), (k + 1,)) for k in range(len(terms))])


def test_tsukamoto_terms_are_fuzzylites_inverses_at_the_rule_heights():
    ramp_up = MembershipFunction("u", "pwlmf", (0.2, 0.0, 0.7, 1.0))
    ramp_down = MembershipFunction("d", "pwlmf", (0.1, 1.0, 0.9, 0.0))
    fis = tsukamoto_system(ramp_up, ramp_down, defuzz="wtsum")
    for x in (0.0, 0.3, 0.8):
        w = fis.trace([x]).firing_strengths
        expected = w[0] * ((0.7 - 0.2) * w[0] + 0.2) + w[1] * ((0.1 - 0.9) * w[1] + 0.9)
        assert fis.evaluate([x]) == expected
    # A sigmoid at height 1 is the range's end its slope points to (fuzzylite's special case).
    sig = tsukamoto_system(MembershipFunction("s", "sigmf", (12.0, 0.5)), MembershipFunction("t", "sigmf", (-8.0, 0.4)))
    w = sig.trace([0.0]).firing_strengths
    assert w[0] == 1.0
    assert sig.evaluate([0.0]) == (1.0 * 1.0 + w[1] * (0.4 + np.log(1.0 / w[1] - 1.0) / 8.0)) / (1.0 + w[1])


def test_what_cannot_hold_a_tsukamoto_output_refuses_it_by_name():
    fis = tsukamoto_system(MembershipFunction("u", "smf", (0.2, 0.7)), MembershipFunction("d", "zmf", (0.1, 0.9)))
    with pytest.raises(ValueError, match=r"output 'z' holds fuzzylite's Tsukamoto sets \('u' smf\)"):
        dumps_fis(fis)
    with pytest.raises(ValueError, match=r"the C export does not generate the Tsukamoto output 'z'"):
        codegen.export_fis(fis, "ts")
    with pytest.raises(ValueError, match=r"the Tsukamoto term 'u' \(smf\) is not supported in a type-2 system"):
        Type2FIS.from_type1(fis).evaluate([0.5])
    with pytest.raises(ValueError, match=r"a Sugeno output takes constant or linear \(or a functionmf\), or "
                                         r"fuzzylite's Tsukamoto sets"):
        tsukamoto_system(MembershipFunction("g", "gaussmf", (0.2, 0.5))).validate()
    # jFuzzyLogic cannot evaluate sets under COGS: its dialect still refuses them.
    with pytest.raises(ValueError, match=r"term 'u' is a set, and METHOD is COGS"):
        loads_fcl(dumps_fcl(fis), dialect="jfuzzylogic")
    assert loads_fcl(dumps_fcl(fis)) == fis
