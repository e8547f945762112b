"""fuzzylite's own defuzzifiers: fl_bisector, fl_mom, fl_som, fl_lom, what a system read from FLL or FCL takes.

fuzzylite 6 (the C++ library, Debian's libfuzzylite-dev, through the harness of test_formats.py, macheps 0) is
the reference for all four, on generated systems: random output ranges (negative-only ones among them),
trapezoids whose plateaus make runs of maxima, rules with the same strength so that several sets reach the same
height, terms partly or wholly outside the range. fpid evaluates them on fuzzylite's grid, ``samples=R,
sampling="midpoint"``: the tolerance is 1e-12. The two engines tabulate the same sets at the same points but for
the last bit of the sample point (fpid computes lo + span (k + 1/2) / R, fuzzylite lo + (k + 1/2) (span / R),
and its Bisector steps down from hi), so a difference is the slope of a set times an ulp of x; the choice of
the maximum samples is exact in both. pyfuzzylite 8 (fuzzylite 7's definitions) agrees on SmallestOfMaximum
and LargestOfMaximum and is checked there; its MeanOfMaximum (the mean of all maxima) and Bisector (the sample
whose running area is nearest half) are not fuzzylite 6's, which is shown rather than followed
(docs/fuzzy.md, "Defuzzification").
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from test_formats import fuzzylite  # noqa: F401 (the fixture)

from fpid_core import _core
from fpid_core.cli.main import main
from fpid_core.fuzzy import FIS, FisParseError, Rule, Type2FIS, Variable, read_system, with_defuzz
from fpid_core.fuzzy import MembershipFunction as MF
from fpid_core.fuzzy.fcl import dumps_fcl, loads_fcl
from fpid_core.fuzzy.fis_io import dumps_fis, loads_fis, write_fis
from fpid_core.fuzzy.fll import dumps_fll, loads_fll
from fpid_core.fuzzy.fis import DEFUZZ_COUNTERPART, FUZZYLITE_DEFUZZ

TOL = 1e-12
FLL_CLASS = {"fl_bisector": "Bisector", "fl_mom": "MeanOfMaximum", "fl_som": "SmallestOfMaximum",
             "fl_lom": "LargestOfMaximum"}
FCL_WORD = {"fl_bisector": "COA", "fl_mom": "MM", "fl_som": "LM", "fl_lom": "RM"}


def generated(seed: int, defuzz: str) -> FIS:
    """Two inputs on [0, 1], one output on a random range (a third of them below 0), 3 to 5 output sets (most
    of them trapezoids with plateaus, some reaching out of the range or lying outside it), every pair of input
    sets firing one or two output sets (the same strength for both: several maxima)."""
    rng = np.random.default_rng(seed)
    kind = seed % 3
    lo = rng.uniform(-20.0, -2.0) if kind == 0 else rng.uniform(-5.0, 5.0)
    width = rng.uniform(0.5, 15.0)
    hi = min(lo + width, rng.uniform(-1.5, -0.1)) if kind == 0 else lo + width
    lo, hi = float(lo), float(hi)
    span = hi - lo

    def inputs(name: str) -> Variable:
        c = np.sort(rng.uniform(0.0, 1.0, 3))
        return Variable(name, (0.0, 1.0), (MF("a", "trapmf", (-1.0, -0.5, c[0], c[1] + 0.05)),
                                           MF("b", "trimf", (c[0] - 0.1, c[1], c[2] + 0.1)),
                                           MF("c", "trapmf", (c[1], c[2] + 0.05, 1.5, 2.0))))

    sets = []
    for k in range(int(rng.integers(3, 6))):
        x = np.sort(rng.uniform(lo - 0.2 * span, hi + 0.2 * span, 4))
        if k == 0 and seed % 4 == 0:  # wholly outside the range: its rules fire onto nothing
            x = hi + span * np.array([0.5, 0.6, 0.7, 0.8])
        shape = rng.choice(["trapmf", "trapmf", "trimf", "gaussmf"])
        if shape == "trapmf":
            sets.append(MF(f"t{k}", "trapmf", tuple(float(v) for v in x)))
        elif shape == "trimf":
            sets.append(MF(f"t{k}", "trimf", tuple(float(v) for v in x[:3])))
        else:
            sets.append(MF(f"t{k}", "gaussmf", (float(rng.uniform(0.05, 0.3) * span), float(x[1]))))
    out = Variable("y", (lo, hi), tuple(sets))
    rules = []
    for i in range(3):
        for j in range(3):
            picks = rng.choice(len(sets), size=int(rng.integers(1, 3)), replace=False)
            for t in picks:
                rules.append(Rule((i + 1, j + 1), (int(t) + 1,), float(rng.choice([1.0, 1.0, 0.5]))))
    imp, agg = [("min", "max"), ("prod", "max"), ("min", "sum")][seed % 3 if defuzz != "fl_bisector" else 0]
    if defuzz == "fl_bisector" and seed % 2:
        imp, agg = "prod", "probor"
    return FIS(f"g{seed}", and_method="min" if seed % 2 else "prod", imp_method=imp, agg_method=agg, defuzz=defuzz,
               inputs=[inputs("u"), inputs("v")], outputs=[out], rules=rules)


def grid(n: int = 9) -> np.ndarray:
    a = np.linspace(0.0, 1.0, n)
    return np.array(np.meshgrid(a, a)).reshape(2, -1).T


SEEDS = range(24)


@pytest.mark.parametrize("defuzz", FUZZYLITE_DEFUZZ)
@pytest.mark.parametrize("resolution", [100, 37])
def test_generated_systems_evaluate_as_fuzzylite_6(defuzz, resolution, fuzzylite):  # noqa: F811
    X = grid()
    differs, empty = 0, 0
    for seed in SEEDS:
        fis = generated(seed, defuzz)
        text = dumps_fll(fis, samples=resolution)
        assert f"defuzzifier: {FLL_CLASS[defuzz]} {resolution}\n" in text
        want = fuzzylite("fll", "eval", text, X)
        got = fis.evaluate(X, samples=resolution, sampling="midpoint").reshape(-1, 1)
        np.testing.assert_allclose(got, want, rtol=0, atol=TOL, err_msg=f"seed {seed}")
        matlab = with_defuzz(fis, DEFUZZ_COUNTERPART[defuzz]).evaluate(X, samples=resolution, sampling="midpoint")
        differs += int(np.abs(matlab.reshape(-1, 1) - want).max() > 1e-6)
        trace = fis.trace(X[0], samples=resolution, sampling="midpoint")
        empty += int(max(trace.firing_strengths) > 0 and not np.any(trace.aggregated[0]))
    assert differs >= 6, "the generated systems tell the fuzzylite method from MATLAB's"
    assert empty >= 1, "some system fires rules onto an empty set"


@pytest.mark.parametrize("defuzz", FUZZYLITE_DEFUZZ)
def test_fcl_methods_evaluate_as_fuzzylite_6(defuzz, fuzzylite):  # noqa: F811
    X = grid(7)
    for seed in range(0, 24, 5):
        fis = generated(seed, defuzz)
        text = dumps_fcl(fis)
        assert f"METHOD : {FCL_WORD[defuzz]};" in text
        want = fuzzylite("fcl", "eval", text, X)  # fuzzylite's default resolution, 100
        np.testing.assert_allclose(fis.evaluate(X, samples=100, sampling="midpoint").reshape(-1, 1), want,
                                   rtol=0, atol=TOL)


def test_rules_fire_onto_an_empty_set_as_fuzzylite(fuzzylite):  # noqa: F811
    # the only output set lies beyond the range: fuzzylite's loops run on zeros (NaN for the bisector, the
    # middle / first / last sample for the maxima); no rule firing stays the no-fire value in both
    x = Variable("x", (0.0, 1.0), (MF("lowx", "trimf", (-1.0, 0.0, 0.6)),))
    y = Variable("y", (-3.0, -1.0), (MF("far", "trimf", (2.0, 3.0, 4.0)),))
    X = np.array([[0.2], [0.9]])  # fires, does not fire
    for defuzz, first in (("fl_bisector", np.nan), ("fl_mom", -2.0), ("fl_som", -3.0 + 0.01), ("fl_lom", -1.01)):
        fis = FIS("e", defuzz=defuzz, inputs=[x], outputs=[y], rules=[Rule((1,), (1,))], no_fire_value=-2.5)
        got = fis.evaluate(X, samples=100, sampling="midpoint")
        np.testing.assert_allclose(got, [first, -2.5], rtol=0, atol=1e-12)
        np.testing.assert_allclose(fuzzylite("fll", "eval", dumps_fll(fis), X)[:, 0], got, rtol=0, atol=1e-12)
        matlab = with_defuzz(fis, DEFUZZ_COUNTERPART[defuzz])
        np.testing.assert_array_equal(matlab.evaluate(X, samples=100, sampling="midpoint"), [-2.5, -2.5])


def test_pyfuzzylite_8_smallest_and_largest_of_maximum():
    fl = pytest.importorskip("fuzzylite", reason="pyfuzzylite is not installed (the crosscheck extra; numpy < 2)")
    X = grid()
    for defuzz in ("fl_som", "fl_lom"):
        for seed in SEEDS:
            fis = generated(seed, defuzz)
            eng = fl.FllImporter().from_string(dumps_fll(fis, samples=200))
            eng.input_values = X
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                eng.process()
            want = np.asarray(eng.output_values, dtype=float).reshape(-1)
            got = fis.evaluate(X, samples=200, sampling="midpoint")
            # where rules fire onto a set that is 0 everywhere pyfuzzylite 8 gives the default, fuzzylite 6 a range end
            known = np.array([np.any(fis.trace(x, 200, "midpoint").aggregated[0]) for x in X])
            assert known.mean() > 0.5
            np.testing.assert_allclose(got[known], want[known], rtol=0, atol=TOL, err_msg=f"{defuzz} seed {seed}")


def test_pyfuzzylite_8_mean_of_maximum_and_bisector_are_not_fuzzylite_6s(fuzzylite):  # noqa: F811
    # Two plateaus at one height on [-1, 0]: fuzzylite 6's MeanOfMaximum is the middle of the first (fl_mom),
    # pyfuzzylite 8's the mean of all maxima (MATLAB's mom on the same grid).
    fl = pytest.importorskip("fuzzylite", reason="pyfuzzylite is not installed (the crosscheck extra; numpy < 2)")
    x = Variable("x", (0.0, 1.0), (MF("all", "trapmf", (-1.0, 0.0, 1.0, 2.0)),))
    y = Variable("y", (-1.0, 0.0), (MF("A", "trapmf", (-1.2, -0.9, -0.7, -0.65)),
                                    MF("B", "trapmf", (-0.45, -0.4, -0.2, 0.1))))
    fis = FIS("two", defuzz="fl_mom", inputs=[x], outputs=[y], rules=[Rule((1,), (1,)), Rule((1,), (2,))])
    text = dumps_fll(fis, samples=10)
    eng = fl.FllImporter().from_string(text)
    eng.input_values = np.array([[0.5]])
    eng.process()
    v6 = fuzzylite("fll", "eval", text, np.array([[0.5]]))[0, 0]
    assert fis.evaluate([0.5], samples=10, sampling="midpoint") == pytest.approx(v6, abs=1e-15)
    assert v6 == pytest.approx(-0.8, abs=1e-15)
    mean_of_all = with_defuzz(fis, "mom").evaluate([0.5], samples=10, sampling="midpoint")
    assert float(eng.output_values.reshape(-1)[0]) == pytest.approx(mean_of_all, abs=1e-15) == pytest.approx(-0.55)
    # 1 on the first five of ten samples: fuzzylite 6's area balance gives 0.31 (fl_bisector), pyfuzzylite 8 the
    # mean of the two samples whose running area is nearest half (0.15 and 0.25: 0.2), MATLAB the first to reach
    # it (0.25)
    half = FIS("h", defuzz="fl_bisector", inputs=[x], rules=[Rule((1,), (1,))],
               outputs=[Variable("y", (0.0, 1.0), (MF("H", "trapmf", (-1.0, -0.5, 0.5, 0.5)),))])
    text = dumps_fll(half, samples=10)
    eng = fl.FllImporter().from_string(text)
    eng.input_values = np.array([[0.5]])
    eng.process()
    assert half.evaluate([0.5], samples=10, sampling="midpoint") == pytest.approx(0.31, abs=1e-15)
    assert fuzzylite("fll", "eval", text, np.array([[0.5]]))[0, 0] == pytest.approx(0.31, abs=1e-15)
    assert float(eng.output_values.reshape(-1)[0]) == pytest.approx(0.2, abs=1e-15)
    assert with_defuzz(half, "bisector").evaluate([0.5], samples=10, sampling="midpoint") == pytest.approx(0.25)


# -- the name is part of the system, and every format keeps it -------------------------------------------------


@pytest.mark.parametrize("defuzz", FUZZYLITE_DEFUZZ)
def test_round_trips_keep_the_method(defuzz, tmp_path):
    fis = generated(3, defuzz)
    X = grid(7)
    for dumps, loads in ((dumps_fll, loads_fll), (dumps_fcl, loads_fcl), (dumps_fis, loads_fis)):
        back = loads(dumps(fis))
        assert back.defuzz == defuzz and back == fis
        np.testing.assert_array_equal(back.evaluate(X, 100, "midpoint"), fis.evaluate(X, 100, "midpoint"))
    assert dumps_fll(loads_fll(dumps_fll(fis))) == dumps_fll(fis)
    assert dumps_fcl(loads_fcl(dumps_fcl(fis))) == dumps_fcl(fis)
    assert f"DefuzzMethod='{defuzz}'" in dumps_fis(fis)  # the .fis text (and so a saved tuning record) keeps it
    assert f"defuzz={defuzz}" in repr(fis)


def test_fll_and_fcl_read_fuzzylites_names():
    base = dumps_fll(generated(1, "fl_mom"))
    for defuzz, cls in FLL_CLASS.items():
        assert loads_fll(base.replace("MeanOfMaximum", cls)).defuzz == defuzz
    fcl = dumps_fcl(generated(1, "fl_mom"))
    for defuzz, word in FCL_WORD.items():
        assert loads_fcl(fcl.replace("METHOD : MM;", f"METHOD : {word};")).defuzz == defuzz
    assert loads_fll(base.replace("MeanOfMaximum 100", "Centroid 100")).defuzz == "centroid"


@pytest.mark.parametrize("matlab", ["bisector", "mom", "som", "lom"])
def test_writers_refuse_matlabs_methods_where_the_file_would_mean_fuzzylites(matlab):
    fis = generated(2, matlab)
    with pytest.raises(ValueError, match=f"defuzz '{matlab}' .*cannot be written to FLL: .*'fl_{matlab}'"):
        dumps_fll(fis)
    with pytest.raises(ValueError, match=f"defuzz '{matlab}' .*cannot be written to FCL: .*'fl_{matlab}'"):
        dumps_fcl(fis)
    assert loads_fll(dumps_fll(with_defuzz(fis, f"fl_{matlab}"))).defuzz == f"fl_{matlab}"


def test_bad_names_are_refused():
    fis = generated(1, "fl_mom")
    for bad in ("fl_centroid", "fl_MOM", "fuzzylite_mom", "fl_"):
        with pytest.raises(ValueError, match=f"defuzz must be one of .*fl_lom; got '{bad}'"):
            with_defuzz(fis, bad)
    spec = _core.FisSpec()
    with pytest.raises(ValueError, match="defuzz must be one of .*fl_bisector, fl_mom, fl_som, fl_lom; got 'fl_x'"):
        spec.defuzz = "fl_x"
    with pytest.raises(FisParseError, match="DefuzzMethod must be one of .*fl_lom; got 'fl_wtaver'"):
        loads_fis(dumps_fis(fis).replace("'fl_mom'", "'fl_wtaver'"))
    with pytest.raises(ValueError, match="defuzz: a Sugeno FIS takes wtaver or wtsum"):
        FIS("s", "sugeno", defuzz="fl_mom", inputs=fis.inputs,
            outputs=[Variable("z", (0.0, 1.0), (MF("k", "constant", (1.0,)),))], rules=[Rule((1, 1), (1,))]).validate()
    with pytest.raises(ValueError, match="type-2 Mamdani system takes centroid .*got fl_som"):
        Type2FIS(with_defuzz(fis, "fl_som")).validate()


# -- fpid convert ---------------------------------------------------------------------------------------------


def test_convert_refuses_a_fuzzylite_method_for_matlab_unless_told(tmp_path, capsys):
    src = tmp_path / "g.fll"
    src.write_text(dumps_fll(generated(5, "fl_lom")))
    assert main(["convert", str(src), str(tmp_path / "g.fis")]) == 1
    err = capsys.readouterr().err
    assert "defuzz 'fl_lom' (fuzzylite's LargestOfMaximum" in err and "--defuzz lom" in err
    assert not (tmp_path / "g.fis").exists()
    assert main(["convert", str(src), str(tmp_path / "g.fis"), "--defuzz", "lom"]) == 0
    err = capsys.readouterr().err
    assert "defuzz fl_lom -> lom (fuzzylite's LargestOfMaximum" in err and "the outputs can change" in err
    assert read_system(tmp_path / "g.fis").defuzz == "lom"
    # FLL to FCL keeps fuzzylite's meaning without a word; a MATLAB method to FLL needs --defuzz
    assert main(["convert", str(src), str(tmp_path / "g.fcl")]) == 0
    assert capsys.readouterr().err == ""
    assert read_system(tmp_path / "g.fcl").defuzz == "fl_lom"
    assert main(["convert", str(tmp_path / "g.fis"), str(tmp_path / "h.fll")]) == 1
    assert "--defuzz fl_lom" in capsys.readouterr().err
    assert main(["convert", str(tmp_path / "g.fis"), str(tmp_path / "h.fll"), "--defuzz", "fl_lom"]) == 0
    assert read_system(tmp_path / "h.fll") == read_system(src)
    assert main(["convert", str(src), str(tmp_path / "k.fll"), "--defuzz", "fl_nope"]) == 1
    assert "defuzz must be one of" in capsys.readouterr().err
    # a type-2 system (its reduction is a centroid) converts as before
    write_fis(Type2FIS(generated(5, "centroid")), tmp_path / "t2.fis")
    assert main(["convert", str(tmp_path / "t2.fis"), str(tmp_path / "t2b.fis")]) == 0
    assert read_system(tmp_path / "t2b.fis") == read_system(tmp_path / "t2.fis")
