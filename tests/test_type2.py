"""Interval type-2 systems (fpid_core.fuzzy.Type2FIS, docs/type2.md).

References: (1) the closed form - with LowerScale 1 and LowerLag 0 the lower sets are the upper ones and the
system is its type-1 self, to the bit; (2) an independent NumPy transcription of the whole inference, with
Karnik-Mendel type reduction written from the published algorithm (Karnik & Mendel 2001, "Centroid of a
type-2 fuzzy set", and Mendel's "Uncertain Rule-Based Fuzzy Systems", ch. 9), and an exhaustive search over
switch points; (3) the closed loop. Neither simpful nor pyfuzzylite has interval type-2 systems, so no
third-party engine is compared here.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fpid_core import FIS, FuzzyPID, LowerMF, MembershipFunction, Rule, Type2FIS, Variable, paper_flc, simulate
from fpid_core.codegen import export_fis
from fpid_core.fuzzy import FisParseError, dumps_fcl, dumps_fis, dumps_fll, loads_fis, tunable
from fpid_core.trajectories import infinity

TOL = 1e-12


# -- an independent NumPy transcription ------------------------------------------------------------------------


def np_mf(kind: str, p: tuple, x: np.ndarray) -> np.ndarray:
    """MATLAB's gaussmf, trimf and trapmf (the toolbox formulas)."""
    x = np.asarray(x, dtype=float)
    if kind == "gaussmf":
        return np.exp(-((x - p[1]) ** 2) / (2 * p[0] ** 2))
    if kind == "trimf":
        a, b, c = p
        left = np.where(b > a, (x - a) / (b - a if b > a else 1), 1.0)
        right = np.where(c > b, (c - x) / (c - b if c > b else 1), 1.0)
        return np.clip(np.minimum(left, right), 0, 1) * ((x > a) | (x == b)) * ((x < c) | (x == b))
    if kind == "trapmf":
        a, b, c, d = p
        up = np.where(x < b, (x - a) / (b - a) if b > a else (x >= a) * 1.0, 1.0)
        down = np.where(x > c, (d - x) / (d - c) if d > c else (x <= d) * 1.0, 1.0)
        return np.clip(np.minimum(up, down), 0, 1)
    raise AssertionError(kind)


def np_peak(kind: str, p: tuple) -> float:
    return {"gaussmf": lambda: p[1], "trimf": lambda: p[1], "trapmf": lambda: (p[1] + p[2]) / 2}[kind]()


def np_lower(kind: str, p: tuple, lower: LowerMF, x: np.ndarray, u: np.ndarray) -> np.ndarray:
    """The lower set as docs/type2.md states it: scale * max(0, (u - lag) / (1 - lag)), lag by side of the peak."""
    left, right = lower.lag[0], lower.lag[-1]
    lag = np.where(np.asarray(x) < np_peak(kind, p), left, right)
    return lower.scale * np.maximum(0.0, (u - lag) / (1 - lag))


def km(x: np.ndarray, lo: np.ndarray, up: np.ndarray) -> tuple[float, float]:
    """Karnik-Mendel on points sorted by x: start at the midpoint weights, find the switch point k with
    x_k <= y < x_(k+1), weigh the points up to k by one bound and the rest by the other, repeat until k holds."""
    order = np.argsort(x, kind="stable")
    x, lo, up = x[order], lo[order], up[order]
    ends = []
    for left in (True, False):
        theta = (lo + up) / 2
        y = np.sum(x * theta) / np.sum(theta)
        k_prev = -1
        for _ in range(len(x) + 2):
            k = int(np.searchsorted(x, y, side="right"))
            if k == k_prev:
                break
            first = np.arange(len(x)) < k
            theta = np.where(first, up, lo) if left else np.where(first, lo, up)
            if np.sum(theta) == 0:  # all weight sits at y itself, with a zero lower bound: y is the end
                break
            y = np.sum(x * theta) / np.sum(theta)
            k_prev = k
        ends.append(float(y))
    return ends[0], ends[1]


def exhaustive(x: np.ndarray, lo: np.ndarray, up: np.ndarray) -> tuple[float, float]:
    """The interval's ends by definition: min / max over every switch point."""
    order = np.argsort(x, kind="stable")
    x, lo, up = x[order], lo[order], up[order]
    ls, rs = [], []
    for k in range(len(x) + 1):
        first = np.arange(len(x)) < k
        for w, out in ((np.where(first, up, lo), ls), (np.where(first, lo, up), rs)):
            if w.sum() > 0:
                out.append(np.sum(x * w) / np.sum(w))
    return min(ls), max(rs)


def np_type2(t2: Type2FIS, xs: np.ndarray, samples: int = 101) -> np.ndarray:
    """The whole type-2 inference of a system of gaussmf / trimf / trapmf sets, AND rules (min or prod), min
    or prod implication, max aggregation, Mamdani centroid or Sugeno wtaver, Karnik-Mendel reduction."""
    fis = t2.upper
    tnorm = np.minimum if fis.and_method == "min" else np.multiply
    out = []
    for x in np.atleast_2d(xs):
        wl, wu = [], []
        for r in fis.rules:
            lo_r, up_r = 1.0, 1.0
            for i, a in enumerate(r.antecedent):
                if a == 0:
                    continue
                mf = fis.inputs[i].mfs[a - 1]
                u = float(np_mf(mf.type, mf.params, x[i]))
                lo_r = tnorm(lo_r, float(np_lower(mf.type, mf.params, t2.input_lower[i][a - 1], x[i], u)))
                up_r = tnorm(up_r, u)
            wl.append(lo_r * r.weight)
            wu.append(up_r * r.weight)
        wl, wu = np.array(wl), np.array(wu)
        v = fis.outputs[0]
        if wu.sum() == 0:
            out.append((v.range[0] + v.range[1]) / 2)
            continue
        if fis.type == "sugeno":
            z = np.array([v.mfs[r.consequent[0] - 1].params[-1] + sum(
                c * xi for c, xi in zip(v.mfs[r.consequent[0] - 1].params[:-1], x)) for r in fis.rules])
            yl, yr = km(z, wl, wu)
        else:
            z = np.linspace(v.range[0], v.range[1], samples)
            imp = np.minimum if fis.imp_method == "min" else np.multiply
            agg_l, agg_u = np.zeros(samples), np.zeros(samples)
            for r, a, b in zip(fis.rules, wl, wu):
                mf = v.mfs[r.consequent[0] - 1]
                u = np_mf(mf.type, mf.params, z)
                lo = np_lower(mf.type, mf.params, t2.output_lower[0][r.consequent[0] - 1], z, u)
                agg_l = np.maximum(agg_l, imp(a, lo))
                agg_u = np.maximum(agg_u, imp(b, u))
            yl, yr = km(z, agg_l, agg_u)
        out.append((yl + yr) / 2)
    return np.array(out)


def random_set(rng: np.random.Generator, lo: float, hi: float) -> MembershipFunction:
    kind = rng.choice(["gaussmf", "trimf", "trapmf"])
    c = rng.uniform(lo, hi)
    w = rng.uniform(0.1, 0.6) * (hi - lo)
    if kind == "gaussmf":
        return MembershipFunction("g", "gaussmf", (w / 2, c))
    if kind == "trimf":
        return MembershipFunction("t", "trimf", (c - w, c + rng.uniform(-0.3, 0.3) * w, c + w))
    return MembershipFunction("p", "trapmf", (c - w, c - w / 3, c + w / 4, c + w))


def random_lower(rng: np.random.Generator) -> LowerMF:
    lags = tuple(rng.uniform(0, 0.6, size=rng.integers(1, 3)))
    return LowerMF(float(rng.uniform(0.3, 1.0)), lags)


def random_system(rng: np.random.Generator, kind: str) -> Type2FIS:
    ranges = [(-1.0, 1.0), (0.0, 3.0)]
    inputs = [Variable(f"x{i}", r, tuple(random_set(rng, *r) for _ in range(rng.integers(2, 5)))) for i, r in enumerate(ranges)]
    if kind == "sugeno":
        outs = tuple(MembershipFunction(f"o{k}", "linear", tuple(rng.uniform(-2, 2, 3))) for k in range(3))
    else:
        outs = tuple(random_set(rng, -2.0, 2.0) for _ in range(rng.integers(2, 5)))
    output = Variable("y", (-2.0, 2.0), outs)
    rules = [Rule((a + 1, b + 1), (int(rng.integers(1, len(outs) + 1)),), float(rng.uniform(0.2, 1.0)))
             for a, b in itertools.product(range(len(inputs[0].mfs)), range(len(inputs[1].mfs)))]
    fis = FIS("r", kind, and_method=str(rng.choice(["min", "prod"])), imp_method=str(rng.choice(["min", "prod"])),
              inputs=inputs, outputs=[output], rules=rules)
    return Type2FIS(fis, [[random_lower(rng) for _ in v.mfs] for v in inputs],
                    None if kind == "sugeno" else [[random_lower(rng) for _ in outs]])


# -- the closed form ----------------------------------------------------------------------------------------------


def test_upper_equal_lower_is_the_type1_paper_flc_to_the_bit():
    fis = paper_flc()
    X = np.random.default_rng(1).uniform(-1.3, 1.3, (4000, 2))
    t2 = Type2FIS.from_type1(fis)
    np.testing.assert_array_equal(t2.evaluate(X), fis.evaluate(X))
    np.testing.assert_array_equal(t2.evaluate(X, samples=57, sampling="midpoint"), fis.evaluate(X, samples=57, sampling="midpoint"))


@pytest.mark.parametrize("kind", ["mamdani", "sugeno"])
def test_upper_equal_lower_is_the_type1_system_to_the_bit(kind):
    rng = np.random.default_rng(2)
    for _ in range(10):
        fis = random_system(rng, kind).upper
        X = rng.uniform([-1.2, -0.2], [1.2, 3.2], (500, 2))
        np.testing.assert_array_equal(Type2FIS.from_type1(fis).evaluate(X), fis.evaluate(X))


def test_upper_equal_lower_with_not_hedges_and_or_rules_is_type1_to_the_bit():
    fis = FIS("h", and_method="prod", or_method="probor", imp_method="prod",
              inputs=[Variable("a", (0, 1), (MembershipFunction("l", "trimf", (-1, 0, 1)), MembershipFunction("h", "gbellmf", (0.3, 2, 1)))),
                      Variable("b", (0, 1), (MembershipFunction("l", "zmf", (0.2, 0.8)), MembershipFunction("h", "sigmf", (9, 0.5))))],
              outputs=[Variable("y", (0, 1), (MembershipFunction("lo", "trapmf", (0, 0, 0.3, 0.6)), MembershipFunction("hi", "gaussmf", (0.2, 1))))],
              rules=[Rule((1.2, -2), (1,), 0.9), Rule((-1, 2.05), (-2.4,), 1.0, "or"), Rule((2, 0), (2,), 0.5)])
    X = np.random.default_rng(3).uniform(-0.1, 1.1, (2000, 2))
    np.testing.assert_array_equal(Type2FIS.from_type1(fis).evaluate(X), fis.evaluate(X))


# -- against the NumPy transcription -----------------------------------------------------------------------------


@pytest.mark.parametrize("kind", ["mamdani", "sugeno"])
def test_random_type2_systems_match_the_numpy_karnik_mendel(kind):
    rng = np.random.default_rng(4)
    for _ in range(12):
        t2 = random_system(rng, kind)
        X = rng.uniform([-1.1, -0.1], [1.1, 3.1], (60, 2))
        want = np_type2(t2, X)
        for method in ("karnikmendel", "ekm", "iasc", "eiasc"):
            got = Type2FIS(t2.upper, t2.input_lower, t2.output_lower or None, type_reduction=method).evaluate(X)
            np.testing.assert_allclose(got, want, rtol=0, atol=TOL, err_msg=method)


def test_the_paper_flc_made_type2_matches_the_numpy_karnik_mendel():
    rng = np.random.default_rng(5)
    X = rng.uniform(-1, 1, (300, 2))
    for scale, lag in ((0.9, 0.1), (0.6, (0.0, 0.4)), (1.0, 0.3), (0.3, 0.0)):
        t2 = Type2FIS.from_type1(paper_flc(), scale, lag)
        np.testing.assert_allclose(t2.evaluate(X), np_type2(t2, X), rtol=0, atol=TOL)
        t1 = paper_flc().evaluate(X)
        assert np.abs(t2.evaluate(X) - t1).max() > 1e-6  # the footprint changes the output


def test_numpy_km_is_the_exhaustive_extremes_and_the_engine_reports_that_interval():
    rng = np.random.default_rng(6)
    for n in range(1, 15):
        x = rng.uniform(-1, 1, n)
        up = rng.uniform(0, 1, n)
        lo = up * rng.uniform(0, 1, n)
        np.testing.assert_allclose(km(x, lo, up), exhaustive(x, lo, up), rtol=0, atol=TOL)
    t2 = Type2FIS.from_type1(paper_flc(), 0.7, 0.2)
    tr = t2.trace([0.3, -0.5])
    assert tr.y_lower[0] < tr.outputs[0] < tr.y_upper[0]
    assert tr.outputs[0] == pytest.approx((tr.y_lower[0] + tr.y_upper[0]) / 2, abs=1e-15)
    assert np.all(tr.firing_lower <= tr.firing_upper)


def test_lower_mf_values_worked_by_hand():
    tri = MembershipFunction("t", "trimf", (5, 7, 9))
    lower = LowerMF(0.8, 0.3)
    np.testing.assert_allclose(lower(tri, [5.5, 6.0, 7.0, 8.0]), [0.0, 0.8 * 0.2 / 0.7, 0.8, 0.8 * 0.2 / 0.7], atol=1e-15)
    np.testing.assert_allclose(LowerMF(1.0, (0.0, 0.5))(tri, [6.0, 8.0, 7.5]), [0.5, 0.0, 0.5], atol=1e-15)


# -- bad input ----------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"scale": 1.5}, "LowerScale must be in (0, 1], got 1.5"),
    ({"scale": 0.0}, "LowerScale must be in (0, 1], got 0.0"),
    ({"scale": math.nan}, "LowerScale"),
    ({"lag": 1.0}, "LowerLag[0] must be in [0, 1), got 1.0"),
    ({"lag": (0.1, -0.2)}, "LowerLag[1] must be in [0, 1), got -0.2"),
    ({"lag": (0.1, 0.2, 0.3)}, "LowerLag must hold one or two values, got 3"),
])
def test_lower_mf_out_of_range_is_refused_by_value(kwargs, message):
    with pytest.raises(ValueError) as e:
        LowerMF(**kwargs)
    assert message in str(e.value)


def test_bad_systems_are_refused_naming_the_part():
    with pytest.raises(ValueError, match="type_reduction must be one of karnikmendel, ekm, iasc, eiasc; got 'km'"):
        Type2FIS(paper_flc(), type_reduction="km")
    sig = FIS("s", "sugeno", inputs=[Variable("x", (0, 1), (MembershipFunction("s", "sigmf", (5, 0.5)),))],
              outputs=[Variable("y", (0, 1), (MembershipFunction("k", "constant", (1,)),))], rules=[Rule((1,), (1,))])
    with pytest.raises(ValueError, match=r"input_lower\[0\]\[0\] 's' \(sigmf\): LowerLag takes one value for sigmf"):
        Type2FIS(sig, LowerMF(1.0, (0.1, 0.2))).validate()
    with pytest.raises(ValueError, match="output_lower: a type-2 Sugeno system's outputs are type-1"):
        Type2FIS(sig, LowerMF(), LowerMF())
    with pytest.raises(ValueError, match=r"input_lower\[0\] must have 1 LowerMF"):
        Type2FIS(sig, [[LowerMF(), LowerMF()]])
    bis = FIS("b", defuzz="bisector", inputs=paper_flc().inputs, outputs=paper_flc().outputs, rules=paper_flc().rules)
    with pytest.raises(ValueError, match="a type-2 Mamdani system takes centroid"):
        Type2FIS.from_type1(bis).validate()
    with pytest.raises(TypeError, match="upper must be a FIS"):
        Type2FIS("paper")  # type: ignore[arg-type]


def _system(draw) -> Type2FIS:
    n_sets = draw(st.integers(1, 4))
    unit = st.floats(0.0, 1.0, allow_nan=False)

    def a_set(k):
        kind = draw(st.sampled_from(["gaussmf", "trimf", "trapmf", "gbellmf", "sigmf"]))
        c = draw(unit)
        w = draw(st.floats(1e-3, 1.0))
        params = {"gaussmf": (w, c), "trimf": (c - w, c, c + w), "trapmf": (c - w, c, c, c + w),
                  "gbellmf": (w, 2.0, c), "sigmf": (1 / w, c)}[kind]
        return MembershipFunction(f"m{k}", kind, params)

    def a_lower(mf):
        two = mf.type != "sigmf" and draw(st.booleans())
        lag = st.floats(0.0, 0.999, allow_nan=False)
        return LowerMF(draw(st.floats(1e-3, 1.0)), (draw(lag), draw(lag)) if two else (draw(lag),))

    inputs = [Variable(f"x{i}", (0.0, 1.0), tuple(a_set(k) for k in range(n_sets))) for i in range(2)]
    mamdani = draw(st.booleans())
    outs = tuple(a_set(k) for k in range(n_sets)) if mamdani else tuple(
        MembershipFunction(f"o{k}", "linear", (draw(unit), draw(unit), draw(unit))) for k in range(n_sets))
    code = st.integers(-n_sets, n_sets)
    rules = [Rule((draw(code), draw(st.integers(1, n_sets))), (draw(st.integers(1, n_sets)),), draw(unit),
                  draw(st.sampled_from(["and", "or"]))) for _ in range(draw(st.integers(1, 6)))]
    fis = FIS("h", "mamdani" if mamdani else "sugeno", and_method=draw(st.sampled_from(["min", "prod", "einstein_product"])),
              or_method=draw(st.sampled_from(["max", "probor", "bounded_sum"])),
              imp_method=draw(st.sampled_from(["min", "prod"])), agg_method=draw(st.sampled_from(["max", "probor"])),
              inputs=inputs, outputs=[Variable("y", (0.0, 1.0), outs)], rules=rules)
    return Type2FIS(fis, [[a_lower(m) for m in v.mfs] for v in inputs],
                    [[a_lower(m) for m in outs]] if mamdani else None,
                    type_reduction=draw(st.sampled_from(["karnikmendel", "ekm", "iasc", "eiasc"])))


@settings(max_examples=150, deadline=None)
@given(st.data())
def test_valid_random_type2_systems_never_give_nan(data):
    t2 = _system(data.draw)
    X = np.array(data.draw(st.lists(st.tuples(st.floats(-0.5, 1.5), st.floats(-0.5, 1.5)), min_size=1, max_size=20)))
    y = t2.evaluate(X)
    assert np.all(np.isfinite(y))
    tr = t2.trace(X[0])
    assert tr.y_lower[0] <= tr.y_upper[0] + 1e-12


# -- .fis files and the other formats ------------------------------------------------------------------------------


def test_fis_round_trip_is_exact():
    rng = np.random.default_rng(7)
    for kind in ("mamdani", "sugeno", "mamdani"):
        t2 = random_system(rng, kind)
        t2 = Type2FIS(t2.upper, t2.input_lower, t2.output_lower or None, type_reduction="eiasc")
        back = loads_fis(dumps_fis(t2))
        assert isinstance(back, Type2FIS) and back == t2
        assert dumps_fis(back) == dumps_fis(t2)
        X = rng.uniform([-1, 0], [1, 3], (50, 2))
        np.testing.assert_array_equal(back.evaluate(X), t2.evaluate(X))
    text = dumps_fis(Type2FIS.from_type1(paper_flc(), 0.9, (0.1, 0.25)))
    assert "Type='mamdanitype2'" in text and "TypeReductionMethod='karnikmendel'" in text
    assert "MF1='NB':'gaussmf',[0.1416 -1],[0.9 0.1 0.25]" in text


def _paper_type2_text() -> str:
    return dumps_fis(Type2FIS.from_type1(paper_flc(), 0.9, 0.2))


@pytest.mark.parametrize(("edit", "line", "message"), [
    (lambda t: t.replace(",[0.9 0.2]", ",[1.5 0.2]", 1), 19, "LowerScale must be in (0, 1], got 1.5"),
    (lambda t: t.replace(",[0.9 0.2]", ",[0.9 1]", 1), 19, "LowerLag[0] must be in [0, 1), got 1.0"),
    (lambda t: t.replace(",[0.9 0.2]", ",[0.9]", 1), 19, "the lower MF takes [LowerScale LowerLag]"),
    (lambda t: t.replace(",[0.9 0.2]", "", 1), 19, "a set of a type-2 system needs its lower MF"),
    (lambda t: t.replace("'karnikmendel'", "'km'"), 13, "TypeReductionMethod must be one of karnikmendel, ekm"),
    (lambda t: t.replace("'mamdanitype2'", "'mamdani'"), 13, "TypeReductionMethod belongs to a type-2 system"),
    (lambda t: t.replace("'mamdanitype2'", "'mamdani'").replace("TypeReductionMethod='karnikmendel'\n", ""), 18,
     "a lower MF [LowerScale LowerLag] belongs to a type-2 system"),
])
def test_fis_errors_name_the_line(edit, line, message):
    with pytest.raises(FisParseError) as e:
        loads_fis(edit(_paper_type2_text()))
    assert e.value.line == line and message in e.value.message, (e.value.line, e.value.message)


def test_other_formats_refuse_type2_by_name():
    t2 = Type2FIS.from_type1(paper_flc(), 0.9, 0.2)
    for call, what in ((lambda: dumps_fll(t2), "FLL"), (lambda: dumps_fcl(t2), "FCL"),
                       (lambda: export_fis(t2, "flc"), "C code generation"), (lambda: tunable(t2), "tunable")):
        with pytest.raises(TypeError, match=f"{what}.*does not support interval type-2 systems"):
            call()


# -- the closed loop -----------------------------------------------------------------------------------------------


def test_fuzzy_pid_with_a_type2_flc_equals_type1_when_upper_is_lower_and_differs_otherwise():
    gains = np.tile([1.0, 0.2, 0.5, 0.5], 6)
    ref = infinity(duration=20.0)
    t1 = simulate(ref, FuzzyPID(gains, fis=paper_flc()))
    same = simulate(ref, FuzzyPID(gains, fis=Type2FIS.from_type1(paper_flc())))
    np.testing.assert_array_equal(same.pose, t1.pose)
    wide = simulate(ref, FuzzyPID(gains, fis=[Type2FIS.from_type1(paper_flc(), 0.6, 0.2)] * 6))
    assert np.all(np.isfinite(wide.pose)) and np.abs(wide.pose - t1.pose).max() > 1e-6
    with pytest.raises(TypeError, match="all FIS .type-1. or all Type2FIS"):
        FuzzyPID(gains, fis=[paper_flc()] * 5 + [Type2FIS.from_type1(paper_flc())])


def test_the_core_controller_takes_either_kind_as_one_flc_for_all_blocks_or_one_per_block():
    from fpid_core import _core
    from fpid_core.fuzzy.compiled import engine_of

    t1, t2 = engine_of(paper_flc()), engine_of(Type2FIS.from_type1(paper_flc(), 0.6, 0.2))
    assert isinstance(t1, _core.Flc) and isinstance(t2, _core.Flc)
    gains = np.tile([1.0, 0.2, 0.5, 0.5], 6)
    one, six = _core.FuzzyPID([t2], gains), _core.FuzzyPID([t2] * 6, gains)
    for c in (one, six):
        c.setup(0.1, 0.1, "left_minus_right")
        c.reset()
    for k in range(30):
        ref = (0.3 * np.cos(0.1 * k), 0.2 * np.sin(0.2 * k), 0.05 * k)
        assert one.step((0.0, 0.0, 0.0), ref, 0.2) == six.step((0.0, 0.0, 0.0), ref, 0.2)
    with pytest.raises(ValueError, match=r"fis must be one engine or 6 \(one per block\), got 2"):
        _core.FuzzyPID([t1, t2], gains)


def test_tune_tunes_a_type2_fuzzy_pid_and_refuses_to_search_its_sets():
    from fpid_core import Scenario, tune

    t2 = Type2FIS.from_type1(paper_flc(), 0.8, 0.2)
    sc = [Scenario(infinity(duration=10.0))]
    r = tune(sc, FuzzyPID(np.ones(24), fis=t2), "pso", seed=0, compare_baseline=False, threads=1, n=4, generations=2)
    assert np.isfinite(r.fun) and r.controller().fis == t2
    with pytest.raises(TypeError, match="does not support interval type-2 systems"):
        tune(sc, FuzzyPID(np.ones(24), fis=t2), "pso", seed=0, compare_baseline=False, threads=1, n=4, generations=2,
             tune=("gains", "mf"))
