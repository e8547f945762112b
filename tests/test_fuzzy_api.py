"""The Python FIS API: shapes, batches and threads, options, construction, equality, and bad input."""

from __future__ import annotations

import math
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import fpid_core
from fpid_core import FIS, MembershipFunction, Rule, Variable

MF = MembershipFunction


def two_outputs() -> FIS:
    x1 = Variable("x1", (0.0, 1.0), (MF("lo", "trimf", (-0.5, 0.0, 0.6)), MF("hi", "trapmf", (0.3, 0.7, 1.0, 1.4))))
    x2 = Variable("x2", (-5.0, 5.0), (MF("neg", "gaussmf", (2.0, -4.0)), MF("pos", "sigmf", (1.2, 1.0))))
    y1 = Variable("y1", (-1.0, 1.0), (MF("a", "trimf", (-1.0, -0.5, 0.2)), MF("b", "gaussmf", (0.3, 0.5))))
    y2 = Variable("y2", (0.0, 5.0), (MF("c", "trapmf", (0.0, 1.0, 2.0, 3.5)), MF("d", "gaussmf", (0.8, 4.0))))
    rules = [
        Rule((1, 1), (1, 2)),
        Rule((2, 2), (2, 1), 0.8),
        Rule((1, -2), (0, 1)),
        Rule((-1, 1), (2, 2), connective="or"),
    ]
    return FIS("two", inputs=[x1, x2], outputs=[y1, y2], rules=rules)


def sugeno() -> FIS:
    x = Variable("x", (-1.0, 1.0), (MF("A", "gaussmf", (0.4, -0.5)), MF("B", "gaussmf", (0.4, 0.5))))
    z = Variable("z", (-3.0, 3.0), (MF("k", "constant", (-2.0,)), MF("l", "linear", (1.5, 0.5))))
    return FIS("sug", "sugeno", inputs=[x], outputs=[z], rules=[Rule((1,), (1,)), Rule((2,), (2,), 0.5)])


@pytest.fixture
def paper() -> FIS:
    return fpid_core.paper_flc()


# -- shapes ------------------------------------------------------------------------------------------------


def test_shapes_one_output(paper):
    y = paper.evaluate([0.2, -0.1])
    assert type(y) is float
    assert paper([0.2, -0.1]) == y  # __call__
    assert paper.evaluate(np.zeros((5, 2))).shape == (5,)
    assert paper.evaluate(np.zeros((1, 2))).shape == (1,)
    assert paper.evaluate(np.zeros((0, 2))).shape == (0,)


def test_shapes_several_outputs():
    fis = two_outputs()
    y = fis.evaluate([0.2, 1.0])
    assert isinstance(y, np.ndarray) and y.shape == (2,) and y.dtype == np.float64
    assert fis.evaluate(np.zeros((7, 2))).shape == (7, 2)
    assert fis.evaluate(np.zeros((0, 2))).shape == (0, 2)


def test_input_forms_give_identical_results(paper):
    X = np.array([[0.1, -0.3], [0.7, 0.2], [-0.4, 0.9]])
    want = paper.evaluate(X)
    np.testing.assert_array_equal(paper.evaluate(X.tolist()), want)
    np.testing.assert_array_equal(paper.evaluate(np.asfortranarray(X)), want)
    np.testing.assert_array_equal(paper.evaluate(np.column_stack([X[:, 1], X[:, 0]])[:, ::-1]), want)  # strided
    np.testing.assert_array_equal(
        paper.evaluate(X.astype(np.float32).astype(float)), paper.evaluate(X.astype(np.float32))
    )
    assert paper.evaluate((1, 0)) == paper.evaluate(np.array([1.0, 0.0]))  # integers


# -- batches and threads -----------------------------------------------------------------------------------


@pytest.mark.parametrize("make", [fpid_core.paper_flc, two_outputs, sugeno])
def test_batch_equals_row_by_row_exactly(make, rng):
    fis = make()
    lo = np.array([v.range[0] for v in fis.inputs])
    hi = np.array([v.range[1] for v in fis.inputs])
    X = rng.uniform(lo - 0.2 * (hi - lo), hi + 0.2 * (hi - lo), size=(257, fis.n_inputs))
    rows = np.array([fis.evaluate(x) for x in X])
    for threads in (None, 1, 2, 4, 7):
        batch = fis.evaluate(X, threads=threads)
        np.testing.assert_array_equal(batch, rows.reshape(batch.shape))
    for samples, sampling in ((1001, "linspace"), (64, "midpoint")):
        rows = np.array([fis.evaluate(x, samples=samples, sampling=sampling) for x in X[:40]])
        batch = fis.evaluate(X[:40], samples=samples, sampling=sampling, threads=2)
        np.testing.assert_array_equal(batch, rows.reshape(batch.shape))


def test_concurrent_python_threads_agree(paper, rng):
    """The batch releases the GIL; engines are shared read-only between threads."""
    X = rng.uniform(-1.2, 1.2, size=(2000, 2))
    want = paper.evaluate(X, threads=1)
    with ThreadPoolExecutor(4) as pool:
        results = list(pool.map(lambda t: paper.evaluate(X, threads=t), [1, 2, 2, 4, 1, 3]))
    for r in results:
        np.testing.assert_array_equal(r, want)


# -- options -----------------------------------------------------------------------------------------------


def test_samples_and_sampling_options():
    # one rule, triangle (0, 0.2, 1) on [0, 1]: the continuous centroid is 0.4
    x = Variable("x", (0.0, 1.0), (MF("all", "trapmf", (-1.0, 0.0, 1.0, 2.0)),))
    y = Variable("y", (0.0, 1.0), (MF("T", "trimf", (0.0, 0.2, 1.0)),))
    fis = FIS(inputs=[x], outputs=[y], rules=[Rule((1,), (1,))])
    assert fis.evaluate([0.5]) == pytest.approx(0.4, abs=1e-15)  # vertices on the 101-point grid: exact
    # 7 midpoints (k + 1/2)/7: mu = 2.5/7*5, ... computed by hand from the triangle's two slopes
    z = (np.arange(7) + 0.5) / 7
    mu = np.where(z <= 0.2, z / 0.2, (1 - z) / 0.8)
    assert fis.evaluate([0.5], samples=7, sampling="midpoint") == pytest.approx(
        float((mu * z).sum() / mu.sum()), abs=1e-15
    )
    tr = fis.trace([0.5], samples=7, sampling="midpoint")
    np.testing.assert_allclose(tr.sample_points[0], z, rtol=0, atol=1e-16)
    tr = fis.trace([0.5], samples=5)
    np.testing.assert_array_equal(tr.sample_points[0], [0.0, 0.25, 0.5, 0.75, 1.0])
    # more samples approach the continuous centroid of a set whose vertices are off the grid
    off = FIS(
        inputs=[x], outputs=[Variable("y", (0.0, 1.0), (MF("T", "trimf", (0.013, 0.2, 0.977)),))], rules=fis.rules
    )
    exact = (0.013 + 0.2 + 0.977) / 3
    errors = [abs(off.evaluate([0.5], samples=n) - exact) for n in (11, 101, 1001)]
    assert errors[0] > errors[1] > errors[2] and errors[2] < 1e-5
    # engines are cached per (samples, sampling)
    assert fis._engine() is fis._engine(101, "linspace")
    assert fis._engine(7, "midpoint") is not fis._engine(7, "linspace")
    assert fis._engine(7, "midpoint").samples == 7 and fis._engine(7, "midpoint").sampling == "midpoint"


def test_no_fire_value_and_clamp_are_reported():
    fis = FIS(
        inputs=[Variable("x", (0.0, 1.0), (MF("A", "trimf", (0.0, 0.1, 0.2)),))],
        outputs=[Variable("y", (2.0, 4.0), (MF("T", "gaussmf", (0.3, 3.0)),))],
        rules=[Rule((1,), (1,))],
        no_fire_value=-1.0,
        clamp_inputs=True,
    )
    assert fis.no_fire_value == -1.0 and fis.clamp_inputs
    assert fis._engine().no_fire_value == -1.0 and fis._engine().clamp_inputs
    assert fis.evaluate([0.5]) == -1.0
    assert fis.evaluate([-3.0]) == fis.evaluate([0.0]) == -1.0  # clamped to 0, where A is 0
    assert fis.evaluate([0.1]) == pytest.approx(3.0, abs=1e-12)


# -- construction, repr, equality --------------------------------------------------------------------------


def test_build_with_add_methods_equals_constructor():
    ref = two_outputs()
    fis = FIS("two")
    fis.add_input("x1", (0.0, 1.0)).add_mf("input", 0, MF("lo", "trimf", (-0.5, 0.0, 0.6)))
    fis.add_mf("input", 0, MF("hi", "trapmf", (0.3, 0.7, 1.0, 1.4)))
    fis.add_input(ref.inputs[1])
    fis.add_output("y1", (-1.0, 1.0), ref.outputs[0].mfs)
    fis.add_output("y2", (0.0, 5.0), [ref.outputs[1].mfs[0]])
    fis.add_mf("output", 1, ref.outputs[1].mfs[1])
    assert fis != ref  # no rules yet
    fis.add_rule((1, 1), (1, 2)).add_rule(Rule((2, 2), (2, 1), 0.8))
    fis.add_rule([1, -2], [0, 1]).add_rule((-1, 1), (2, 2), connective="or")
    assert fis == ref
    X = np.random.default_rng(3).uniform(-0.2, 1.2, size=(50, 2)) * [1, 8]
    np.testing.assert_array_equal(fis.evaluate(X), ref.evaluate(X))
    assert fis.n_inputs == 2 and fis.n_outputs == 2 and len(fis.rules) == 4
    assert fis.inputs[0].mf_names == ("lo", "hi")


def test_changes_reach_the_engine():
    fis = sugeno()
    before = fis.evaluate([0.5])
    fis.add_rule((2,), (1,))
    assert fis.evaluate([0.5]) != before


def test_spec_round_trip_and_equality(paper):
    again = FIS._from_spec(paper._to_spec(), clamp_inputs=True)
    assert again == paper
    assert FIS._from_spec(paper._to_spec(), clamp_inputs=False) != paper
    assert fpid_core.paper_flc(sigma=0.2) != paper
    assert fpid_core.paper_flc(no_fire_value=0.0) != paper
    assert FIS._from_spec(paper._to_spec()) != FIS._from_spec(paper._to_spec(), no_fire_value=1.0)
    assert paper != "paper" and paper != paper._to_spec()
    other_method = FIS._from_spec(paper._to_spec(), clamp_inputs=True)
    assert other_method == paper
    with pytest.raises(TypeError):
        hash(paper)
    spec = paper._to_spec()
    assert spec.type == "mamdani" and spec.defuzz == "centroid" and len(spec.rules) == 49
    assert spec.inputs[0].mfs[3].params == [0.1416, 0.0]


def test_repr(paper):
    r = repr(paper)
    assert r.startswith("<FIS 'paper_flc' mamdani: and=min, or=max, imp=min, agg=max, defuzz=centroid")
    assert "E [-1, 1]: 7 MFs (NB, NM, NS, Z, PS, PM, PB)" in r
    assert "CE [-1, 1]: 7 MFs" in r and "u [-1, 1]: 7 MFs" in r
    assert r.endswith("rules: 49>")
    s = repr(sugeno())
    assert "sugeno: and=min, or=max, defuzz=wtaver" in s and "imp=" not in s
    assert "z [-3, 3]: 2 MFs (k, l)" in s


def test_properties(paper):
    assert (
        paper.name,
        paper.type,
        paper.and_method,
        paper.or_method,
        paper.imp_method,
        paper.agg_method,
        paper.defuzz,
    ) == ("paper_flc", "mamdani", "min", "max", "min", "max", "centroid")
    assert sugeno().defuzz == "wtaver"
    mf = paper.inputs[0].mfs[0]
    assert (mf.name, mf.type, mf.params) == ("NB", "gaussmf", (0.1416, -1.0))
    np.testing.assert_allclose(mf([-1.0, -1.0 + 0.1416]), [1.0, math.exp(-0.5)], rtol=0, atol=1e-15)
    assert mf(np.zeros((2, 3))).shape == (2, 3)


# -- bad input ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("bad", [[np.nan, 0.0], [0.0, np.inf], [-np.inf, 0.0]])
def test_non_finite_inputs_rejected(paper, bad):
    with pytest.raises(ValueError, match=r"x must be finite"):
        paper.evaluate(bad)
    with pytest.raises(ValueError, match=r"X must be finite"):
        paper.evaluate(np.array([[0.0, 0.0], bad]))
    with pytest.raises(ValueError, match=r"x must be finite"):
        paper.trace(bad)
    with pytest.raises(ValueError, match=r"x must be finite"):
        paper.inputs[0].mfs[0]([0.0, bad[0] + bad[1]])


def test_wrong_shapes_rejected(paper):
    with pytest.raises(ValueError, match=r"x must have shape \(2,\)"):
        paper.evaluate([0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"x must have shape \(2,\)"):
        paper.evaluate([])
    with pytest.raises(ValueError, match=r"X must have shape \(n, 2\)"):
        paper.evaluate(np.zeros((3, 3)))
    with pytest.raises(ValueError, match=r"X must have shape \(n_inputs,\) or \(n, n_inputs\); got shape \(3, 2, 1\)"):
        paper.evaluate(np.zeros((3, 2, 1)))
    with pytest.raises(ValueError, match=r"got shape \(\)"):
        paper.evaluate(0.5)
    with pytest.raises(ValueError, match=r"x must have shape \(2,\)"):
        paper.trace(np.zeros((2, 2)))
    with pytest.raises(TypeError, match=r"X must be an array of real numbers"):
        paper.evaluate("ab")
    with pytest.raises(TypeError, match=r"X must be an array of real numbers"):
        paper.evaluate([[1.0, 2.0], [3.0]])


@pytest.mark.parametrize("threads", [0, -1, 2.0, True])
def test_bad_threads(paper, threads):
    with pytest.raises(ValueError, match=r"threads must be a positive integer"):
        paper.evaluate(np.zeros((2, 2)), threads=threads)


def test_bad_sampling_options(paper):
    with pytest.raises(ValueError, match=r"samples must be >= 2, got 1"):
        paper.evaluate([0.0, 0.0], samples=1)
    with pytest.raises(TypeError, match=r"samples must be an integer"):
        paper.evaluate([0.0, 0.0], samples=2.5)
    with pytest.raises(TypeError, match=r"samples must be an integer"):
        paper._engine(samples=True)
    with pytest.raises(ValueError, match=r"sampling must be one of linspace, midpoint, stepped; got 'foo'"):
        paper.evaluate([0.0, 0.0], sampling="foo")
    with pytest.raises(TypeError, match=r"sampling must be a string"):
        paper.trace([0.0, 0.0], sampling=3)


@pytest.mark.parametrize(
    ("kind", "params", "error", "message"),
    [
        ("gaussmf", (0.0, 0.0), ValueError, r"'a' \(gaussmf\): sigma must be > 0"),
        ("gaussmf", (-1.0, 0.0), ValueError, r"sigma must be > 0, got -1$"),
        ("gaussmf", (-1e-9, 0.0), ValueError, r"sigma must be > 0, got -1e-09$"),
        ("gaussmf", (1.0,), ValueError, r"expected 2 parameters, got 1"),
        ("trimf", (0.0, 1.0, 2.0, 3.0), ValueError, r"expected 3 parameters, got 4"),
        ("pimf", (0.0, 1.0), ValueError, r"expected 4 parameters, got 2"),
        ("gauss2mf", (1.0, 0.0, 0.0, 1.0), ValueError, r"sigma1 and sigma2 must be > 0"),
        ("trimf", (1.0, 0.0, 3.0), ValueError, r"a <= b <= c, got \[1, 0, 3\]"),
        ("trapmf", (0.0, 1.0, 0.5, 3.0), ValueError, r"a <= b <= c <= d, got \[0, 1, 0.5, 3\]"),
        ("pimf", (0.0, 1.0, 0.5, 3.0), ValueError, r"a <= b <= c <= d"),
        ("gbellmf", (0.0, 1.0, 0.5), ValueError, r"width a must be non-zero"),
        ("gaussmf", (np.nan, 1.0), ValueError, r"params\[0\] must be finite"),
        ("sigmf", (1.0, np.inf), ValueError, r"params\[1\] must be finite"),
        ("gaussmf", ("x", 1.0), TypeError, r"params\[0\] must be a number"),
        ("gaussmf", (True, 1.0), TypeError, r"params\[0\] must be a number"),
        ("foo", (0.0, 1.0), ValueError, r"type must be one of gaussmf, .*; got 'foo'"),
        (3, (0.0, 1.0), TypeError, r"type must be a string"),
    ],
)
def test_bad_membership_functions(kind, params, error, message):
    with pytest.raises(error, match=message):
        MF("a", kind, params)


def test_bad_variables_and_rules():
    point = Variable("v", (1, 1), (MF("a", "trimf", (0, 1, 2)),))  # a Sugeno output may have it, nothing else
    with pytest.raises(ValueError, match=r"inputs\[0\] 'v': range must be finite and increasing, got \[1, 1\]"):
        FIS(inputs=[point], outputs=[Variable("o", (0, 1), (MF("a", "trimf", (0, 1, 2)),))]).validate()
    with pytest.raises(ValueError, match=r"range of 'v' must be increasing, got \[2.0, 1.0\]"):
        Variable("v", (2.0, 1.0))
    with pytest.raises(ValueError, match=r"range\[1\] of 'v' must be finite"):
        Variable("v", (0.0, np.inf))
    with pytest.raises(ValueError, match=r"range of 'v' must be a pair"):
        Variable("v", 5)
    with pytest.raises(TypeError, match=r"mfs of 'v' must be MembershipFunction objects"):
        Variable("v", (0.0, 1.0), [3])
    with pytest.raises(TypeError, match=r"name must be a string"):
        Variable(3, (0.0, 1.0))
    with pytest.raises(ValueError, match=r"weight must be in \[0, 1\], got 1.5"):
        Rule((1, 2), (1,), 1.5)
    with pytest.raises(ValueError, match=r"weight must be finite"):
        Rule((1, 2), (1,), math.nan)
    with pytest.raises(ValueError, match=r"antecedent\[1\] = 2.505 is not a hedge code"):
        Rule((1, 2.505), (1,))
    with pytest.raises(ValueError, match=r"antecedent\[0\] = 0.2 hedges no membership function"):
        Rule((0.2, 1), (1,))
    with pytest.raises(TypeError, match=r"consequent\[0\] must be an MF index \(an integer, or a hedged code such as 2.2\), got True"):
        Rule((1, 2), (True,))
    with pytest.raises(ValueError, match=r"connective must be one of and, or; got 'xor'"):
        Rule((1, 2), (1,), connective="xor")


@pytest.mark.parametrize(
    ("kwargs", "error", "message"),
    [
        (dict(type="tsk"), ValueError, r"type must be one of mamdani, sugeno; got 'tsk'"),
        (dict(and_method="max"), ValueError, r"and_method 'max' is not a known T-norm \(min, prod, .*\); that is an S-norm"),
        (dict(or_method="min"), ValueError, r"or_method 'min' is not a known S-norm \(max, probor, sum, .*\); that is a T-norm"),
        (dict(imp_method="sum"), ValueError, r"imp_method 'sum' is not a known T-norm"),
        (dict(agg_method="minimum"), ValueError, r"agg_method 'minimum' is not a known S-norm .*; that is a T-norm"),
        (dict(and_method="einstien_product"), ValueError, r"and_method 'einstien_product' .*did you mean 'einstein_product'\?"),
        (dict(agg_method=None), TypeError, r"agg_method must be a string"),
        (dict(defuzz="median"), ValueError, r"defuzz must be one of centroid, .*; got 'median'"),
        (dict(no_fire_value=math.nan), ValueError, r"no_fire_value must be finite"),
        (dict(no_fire_value="0"), TypeError, r"no_fire_value must be a number"),
        (dict(name=3), TypeError, r"name must be a string"),
    ],
)
def test_bad_fis_options(kwargs, error, message):
    with pytest.raises(error, match=message):
        FIS(**kwargs)


def _flc_parts():
    p = fpid_core.paper_flc()
    return p.inputs, p.outputs


@pytest.mark.parametrize(
    ("rules", "message"),
    [
        ([Rule((8, 1), (1,))], r"rules\[0\]: input 1 index 8 out of range \(7 MFs\)"),
        ([Rule((1, 1), (1,)), Rule((1, -8), (1,))], r"rules\[1\]: input 2 index -8 out of range"),
        ([Rule((1, 1), (9,))], r"rules\[0\]: output 1 index 9 out of range"),
        ([Rule((1, 1), (-9,))], r"rules\[0\]: output 1 index -9 out of range"),
        ([Rule((1,), (1,))], r"rules\[0\]: antecedent has 1 entries, expected 2"),
        ([Rule((1, 1), (1, 1))], r"rules\[0\]: consequent has 2 entries, expected 1"),
        ([Rule((0, 0), (1,))], r"rules\[0\]: uses no input"),
    ],
)
def test_bad_rules_named_at_evaluation(rules, message):
    inputs, outputs = _flc_parts()
    fis = FIS(inputs=inputs, outputs=outputs, rules=rules)
    with pytest.raises(ValueError, match=message):
        fis.evaluate([0.0, 0.0])
    with pytest.raises(ValueError, match=message):
        fis.validate()


def test_bad_systems_named():
    inputs, outputs = _flc_parts()
    with pytest.raises(ValueError, match=r"inputs: a FIS needs at least one input"):
        FIS().evaluate([0.0])
    with pytest.raises(ValueError, match=r"outputs: a FIS needs at least one output"):
        FIS(inputs=inputs).validate()
    with pytest.raises(ValueError, match=r"outputs\[0\] 'u': needs at least one membership function"):
        FIS(inputs=inputs, outputs=[Variable("u", (0.0, 1.0))]).validate()
    FIS(inputs=[Variable("e", (0.0, 1.0))], outputs=outputs).validate()  # an input without sets (a linear term's)
    with pytest.raises(
        ValueError, match=r"outputs\[0\].mfs\[0\] 'NB' \(gaussmf\): a Sugeno output takes constant or linear"
    ):
        FIS(type="sugeno", inputs=inputs, outputs=outputs).validate()
    with pytest.raises(ValueError, match=r"defuzz: a Mamdani FIS takes centroid, bisector, mom, som, lom, "
                                         r"fl_bisector, fl_mom, fl_som or fl_lom"):
        FIS(defuzz="wtaver", inputs=inputs, outputs=outputs).validate()
    with pytest.raises(ValueError, match=r"defuzz: a Sugeno FIS takes wtaver or wtsum"):
        FIS(type="sugeno", defuzz="centroid", inputs=inputs, outputs=sugeno().outputs).validate()
    z = Variable("z", (0.0, 1.0), (MF("k", "constant", (1.0,)), MF("l", "linear", (1.0, 2.0))))
    with pytest.raises(
        ValueError, match=r"outputs\[0\].mfs\[0\] 'k' \(constant\): constant and linear need a Sugeno FIS"
    ):
        FIS(inputs=inputs, outputs=[z]).validate()
    with pytest.raises(ValueError, match=r"outputs\[0\].mfs\[1\] 'l' \(linear\): expected 3 parameters, got 2"):
        FIS(type="sugeno", inputs=inputs, outputs=[z]).validate()
    # NOT on a Sugeno consequent has the toolkit's meaning (height 1 - w): valid
    FIS(type="sugeno", inputs=sugeno().inputs, outputs=sugeno().outputs, rules=[Rule((1,), (-1,))]).validate()
    with pytest.raises(
        ValueError, match=r"inputs\[0\].mfs\[0\] 'k' \(constant\): constant and linear are output terms"
    ):
        FIS(inputs=[z], outputs=outputs, rules=[]).validate()
    with pytest.raises(ValueError, match=r"membership: linear is a Sugeno output term"):
        z.mfs[1]([0.0])


def test_bad_add_calls(paper):
    with pytest.raises(ValueError, match=r"kind must be one of input, output; got 'in'"):
        paper.add_mf("in", 0, MF("a", "gaussmf", (1.0, 1.0)))
    with pytest.raises(ValueError, match=r"index must be in \[0, 2\) for an input, got 5"):
        paper.add_mf("input", 5, MF("a", "gaussmf", (1.0, 1.0)))
    with pytest.raises(TypeError, match=r"mf must be a MembershipFunction"):
        paper.add_mf("input", 0, 3)
    with pytest.raises(ValueError, match=r"consequent is required"):
        paper.add_rule((1, 2))
    with pytest.raises(ValueError, match=r"range is required for variable 'x'"):
        paper.add_input("x")
    with pytest.raises(ValueError, match=r"sigma must be a positive number"):
        fpid_core.paper_flc(sigma=0.0)
    assert paper == fpid_core.paper_flc()  # the failed calls changed nothing


# -- properties over random input ------------------------------------------------------------------------


finite = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False)


@settings(max_examples=150, deadline=None)
@given(e=finite, ce=finite)
def test_paper_output_stays_in_range_and_batch_agrees(e, ce):
    """A centroid is a convex combination of samples of [-1, 1]; the clamped FLC always has a rule firing."""
    raw = fpid_core.paper_flc(clamp_inputs=False)
    clamped = fpid_core.paper_flc()
    for fis in (raw, clamped):
        y = fis.evaluate([e, ce])
        assert -1.0 <= y <= 1.0
        assert fis.evaluate(np.array([[e, ce], [0.0, 0.0]]))[0] == y
    assert clamped.evaluate([e, ce]) == raw.evaluate([min(max(e, -1), 1), min(max(ce, -1), 1)])


@settings(max_examples=100, deadline=None)
@given(a=st.floats(-5, 5), db=st.floats(0, 3), dc=st.floats(0, 3), x=st.floats(-10, 10))
def test_trimf_in_unit_interval_with_peak_one(a, db, dc, x):
    b, c = a + db, a + db + dc
    mf = MF("t", "trimf", (a, b, c))
    y = mf([x, b])
    assert 0.0 <= y[0] <= 1.0 and y[1] == 1.0
    if x <= a and x != b or x >= c and x != b:
        assert y[0] == 0.0
