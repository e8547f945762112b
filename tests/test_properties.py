"""Property tests (hypothesis): random valid systems evaluate to finite values in range, random invalid ones are
refused with a message naming the field, random gains never give NaN metrics, random sampled references
round-trip.

Range property: every Mamdani defuzzifier (centroid, bisector, mom, som, lom) returns a weighted mean of, or one
of, the output sample points, which lie in the output range, or the range middle when no rule fires; a Sugeno
``wtaver`` output is a convex combination of its terms' values, so it stays in range when every term is a
constant inside the range. Not so for ``wtsum`` (the weights are not normalised: two rules firing fully at the
top of the range give twice its top) nor for ``linear`` terms (``p . x + k`` is unbounded in ``x``): those are
only required to be finite.
"""

from __future__ import annotations

import math
import pickle
import re

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import fpid_core
from fpid_core.fuzzy import FIS, FisParseError, MembershipFunction, Rule, Variable, dumps_fis, loads_fis
from fpid_core.fuzzy.fis import FUZZYLITE_DEFUZZ
from fpid_core.trajectories import Reference, from_samples, infinity

SETTINGS = settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
INPUT_TYPES = ("gaussmf", "gauss2mf", "trimf", "trapmf", "gbellmf", "sigmf", "dsigmf", "psigmf", "smf", "zmf", "pimf")

unit = st.floats(0.0, 1.0, allow_nan=False)


@st.composite
def ranges(draw: st.DrawFn) -> tuple[float, float]:
    lo = draw(st.floats(-1e3, 1e3, allow_nan=False))
    width = draw(st.floats(1e-3, 1e3, allow_nan=False))
    return lo, lo + width


@st.composite
def mfs(draw: st.DrawFn, rng: tuple[float, float], types: tuple[str, ...] = INPUT_TYPES) -> MembershipFunction:
    """A valid set over ``rng``: positions may fall a little outside it, widths span 1% to 2 ranges."""
    lo, hi = rng
    w = hi - lo
    pos = lambda: lo + draw(st.floats(-0.5, 1.5)) * w  # noqa: E731
    width = lambda: w * draw(st.floats(0.01, 2.0))  # noqa: E731
    slope = lambda: draw(st.sampled_from((-1.0, 1.0))) * draw(st.floats(0.5, 50.0)) / w  # noqa: E731
    kind = draw(st.sampled_from(types))
    params: tuple[float, ...]
    if kind == "gaussmf":
        params = (width(), pos())
    elif kind == "gauss2mf":
        params = (width(), pos(), width(), pos())
    elif kind == "trimf":
        params = tuple(sorted(pos() for _ in range(3)))
    elif kind in ("trapmf", "pimf"):
        params = tuple(sorted(pos() for _ in range(4)))
    elif kind == "gbellmf":
        params = (draw(st.sampled_from((-1.0, 1.0))) * width(), draw(st.floats(0.1, 5.0)), pos())
    elif kind == "sigmf":
        params = (slope(), pos())
    elif kind in ("dsigmf", "psigmf"):
        params = (slope(), pos(), slope(), pos())
    else:  # smf, zmf: a >= b is allowed (a step)
        params = (pos(), pos())
    return MembershipFunction(f"m{draw(st.integers(0, 99))}", kind, params)


@st.composite
def systems(draw: st.DrawFn) -> FIS:
    sugeno = draw(st.booleans())
    n_in, n_out = draw(st.integers(1, 3)), draw(st.integers(1, 2))
    inputs = []
    for i in range(n_in):
        r = draw(ranges())
        inputs.append(Variable(f"in{i}", r, tuple(draw(mfs(r)) for _ in range(draw(st.integers(1, 4))))))
    outputs = []
    for o in range(n_out):
        r = draw(ranges())
        if sugeno:
            terms = []
            for k in range(draw(st.integers(1, 3))):
                if draw(st.booleans()):
                    terms.append(MembershipFunction(f"c{k}", "constant", (r[0] + draw(unit) * (r[1] - r[0]),)))
                else:
                    coef = tuple(draw(st.floats(-10, 10)) for _ in range(n_in + 1))
                    terms.append(MembershipFunction(f"l{k}", "linear", coef))
        else:
            terms = [draw(mfs(r)) for _ in range(draw(st.integers(1, 4)))]
        outputs.append(Variable(f"out{o}", r, tuple(terms)))
    rules = []
    for _ in range(draw(st.integers(1, 8))):
        ant = [draw(st.integers(-len(v.mfs), len(v.mfs))) for v in inputs]
        if not any(ant):
            ant[0] = 1
        lo_c = 0 if sugeno else -1
        cons = [draw(st.integers(lo_c * len(v.mfs), len(v.mfs))) for v in outputs]
        rules.append(Rule(tuple(ant), tuple(cons), draw(unit), draw(st.sampled_from(("and", "or")))))
    return FIS(
        "random",
        "sugeno" if sugeno else "mamdani",
        and_method=draw(st.sampled_from(("min", "prod"))),
        or_method=draw(st.sampled_from(("max", "probor"))),
        imp_method=draw(st.sampled_from(("min", "prod"))),
        agg_method=draw(st.sampled_from(("max", "sum", "probor"))),
        defuzz=draw(st.sampled_from(("wtaver", "wtsum") if sugeno else ("centroid", "bisector", "mom", "som", "lom"))),
        inputs=inputs,
        outputs=outputs,
        rules=rules,
        clamp_inputs=draw(st.booleans()),
    )


def _points(fis: FIS, u: np.ndarray) -> np.ndarray:
    lo = np.array([v.range[0] for v in fis.inputs])
    hi = np.array([v.range[1] for v in fis.inputs])
    return lo + u * (hi - lo)


@SETTINGS
@given(fis=systems(), data=st.data())
def test_random_valid_systems_give_finite_outputs_in_range(fis: FIS, data: st.DataObject) -> None:
    n = data.draw(st.integers(1, 20))
    u = np.array(data.draw(st.lists(st.floats(-0.5, 1.5), min_size=n * fis.n_inputs, max_size=n * fis.n_inputs)))
    X = _points(fis, u.reshape(n, fis.n_inputs))
    samples = data.draw(st.integers(2, 151))
    sampling = data.draw(st.sampled_from(("linspace", "midpoint")))
    Y = np.asarray(fis.evaluate(X, samples=samples, sampling=sampling, threads=1)).reshape(n, fis.n_outputs)
    assert np.all(np.isfinite(Y)), Y
    for o, v in enumerate(fis.outputs):
        lo, hi = v.range
        bounded = fis.type == "mamdani" or (fis.defuzz == "wtaver" and all(m.type == "constant" for m in v.mfs))
        if bounded:
            slack = 1e-12 * (hi - lo + abs(lo) + abs(hi))  # a weighted mean of values in range rounds by ulps
            assert np.all(Y[:, o] >= lo - slack) and np.all(Y[:, o] <= hi + slack), (Y[:, o], v.range)
    # One row at a time gives the batch's answer.
    for k in range(n):
        row = np.asarray(fis.evaluate(X[k], samples=samples, sampling=sampling)).reshape(-1)
        np.testing.assert_array_equal(row, Y[k])
    # The .fis text keeps everything the engine uses.
    assert loads_fis(dumps_fis(fis), clamp_inputs=fis.clamp_inputs) == fis


# -- invalid systems: refused, and the message names the field --------------------------------------------------


def _system(mf: MembershipFunction | None = None, rule: Rule | None = None) -> FIS:
    good = MembershipFunction("ok", "trimf", (0.0, 0.5, 1.0))
    return FIS(
        "bad",
        inputs=[Variable("e", (0.0, 1.0), (good, mf or good))],
        outputs=[Variable("u", (0.0, 1.0), (good,))],
        rules=[Rule((1,), (1,)), rule or Rule((2,), (1,))],
    )


@settings(max_examples=60, deadline=None)
@given(
    sigma=st.one_of(st.floats(max_value=0.0, allow_nan=False, allow_infinity=False), st.just(-0.0)), c=st.floats(-5, 5)
)
def test_bad_sigma_is_refused(sigma: float, c: float) -> None:
    with pytest.raises(ValueError, match=r"'s' \(gaussmf\): sigma must be > 0, got "):
        MembershipFunction("s", "gaussmf", (sigma, c))
    with pytest.raises(ValueError, match=r"sigma1 and sigma2 must be > 0"):
        MembershipFunction("s", "gauss2mf", (1.0, c, sigma, c))
    # In a file, the error points at the MF line and names the set.
    text = dumps_fis(_system()).replace("MF2='ok':'trimf',[0 0.5 1]", f"MF2='s':'gaussmf',[{sigma!r} {c!r}]", 1)
    with pytest.raises(FisParseError, match=r"MF2 's': sigma must be > 0") as e:
        loads_fis(text)
    assert text.split("\n")[e.value.line - 1].startswith("MF2='s':'gaussmf'")


@settings(max_examples=60, deadline=None)
@given(p=st.lists(st.floats(-10, 10), min_size=3, max_size=3).filter(lambda p: not p[0] <= p[1] <= p[2]))
def test_unordered_trimf_is_refused(p: list[float]) -> None:
    with pytest.raises(ValueError, match=r"'t' \(trimf\): parameters must satisfy a <= b <= c"):
        MembershipFunction("t", "trimf", tuple(p))
    q = sorted(p) + [max(p) + 1.0]
    q[1], q[2] = q[2], q[1]  # b > c
    assume(q[1] > q[2])
    with pytest.raises(ValueError, match=r"a <= b <= c <= d"):
        MembershipFunction("t", "trapmf", tuple(q))


@settings(max_examples=60, deadline=None)
@given(index=st.one_of(st.integers(3, 10**6), st.integers(-(10**6), -3)), which=st.sampled_from(("input", "output")))
def test_out_of_range_rule_index_is_refused(index: int, which: str) -> None:
    rule = Rule((index,), (1,)) if which == "input" else Rule((1,), (index,))
    n_mfs = 2 if which == "input" else 1
    fis = _system(rule=rule)
    with pytest.raises(ValueError, match=rf"rules\[1\]: {which} 1 index {index} out of range \({n_mfs} MFs\)"):
        fis.evaluate([0.5])
    text = dumps_fis(_system()).replace(
        "2, 1 (1) : 1", f"{index if which == 'input' else 2}, {index if which == 'output' else 1} (1) : 1"
    )
    with pytest.raises(FisParseError, match=rf"{which} 1 index {index} out of range") as e:
        loads_fis(text)
    assert e.value.line == len(text.rstrip("\n").split("\n"))  # the last line: the bad rule


BAD_NUMBERS = st.sampled_from((math.nan, math.inf, -math.inf, float("-nan")))


@settings(max_examples=60, deadline=None)
@given(kind=st.sampled_from(INPUT_TYPES), data=st.data(), bad=BAD_NUMBERS)
def test_non_finite_parameters_are_refused(kind: str, data: st.DataObject, bad: float) -> None:
    good = data.draw(mfs((0.0, 1.0), (kind,)))
    k = data.draw(st.integers(0, len(good.params) - 1))
    params = list(good.params)
    params[k] = bad
    with pytest.raises(ValueError, match=rf"params\[{k}\] must be finite"):
        MembershipFunction("n", kind, tuple(params))
    with pytest.raises(ValueError, match=r"range\[1\] of 'e' must be finite"):
        Variable("e", (0.0, bad), ())
    with pytest.raises(ValueError, match=r"weight must be finite"):
        Rule((1,), (1,), weight=bad)
    with pytest.raises(TypeError, match=rf"params\[{k}\] must be a number"):
        MembershipFunction("n", kind, tuple(params[:k] + ["1"] + params[k + 1 :]))
    # In a file: refused at the MF line, the message says which value.
    text = dumps_fis(_system(good))
    line = next(i for i, s in enumerate(text.split("\n")) if s.startswith("MF2="))
    nums = re.search(r"\[(.*)\]", text.split("\n")[line]).group(1).split()
    nums[k] = repr(bad)
    lines = text.split("\n")
    lines[line] = re.sub(r"\[.*\]", "[" + " ".join(nums) + "]", lines[line])
    with pytest.raises(FisParseError, match=r"MF2 parameter value is not finite") as e:
        loads_fis("\n".join(lines))
    assert e.value.line == line + 1


@pytest.mark.parametrize("defuzz", ["centroid", "bisector", "mom", "som", "lom", *FUZZYLITE_DEFUZZ])
@pytest.mark.parametrize("sampling", ["linspace", "midpoint"])
def test_extreme_output_ranges_stay_finite(defuzz: str, sampling: str) -> None:
    """Output ranges near the double limit, where hi - lo or the centroid moment overflows (they gave NaN),
    defuzzify to a value in range; an ordinary range nearby gives the same result scaled."""
    for lo, hi in [
        (-1e308, 1e308),
        (-1.7976931348623157e308, 1.7976931348623157e308),
        (0.0, 1.7e308),
        (1e308, 1.7e308),
    ]:
        span = [lo * (1 - f) + hi * f for f in (0.2, 0.5, 0.9)]
        out = Variable("u", (lo, hi), (MembershipFunction("t", "trimf", tuple(span)),))
        fis = FIS(
            defuzz=defuzz,
            inputs=[Variable("e", (0.0, 1.0), (MembershipFunction("g", "gaussmf", (0.3, 0.5)),))],
            outputs=[out],
            rules=[Rule((1,), (1,))],
        )
        y = fis.evaluate(np.array([[0.0], [0.5], [1.0]]), sampling=sampling)
        assert np.all(np.isfinite(y)) and np.all(y >= lo) and np.all(y <= hi), (lo, hi, y)
        # The same system on [lo, hi] / 2^600 (exactly representable) gives the same answer / 2^600, to rounding.
        small = FIS(
            defuzz=defuzz,
            inputs=fis.inputs,
            rules=fis.rules,
            outputs=[
                Variable(
                    "u",
                    (math.ldexp(lo, -600), math.ldexp(hi, -600)),
                    (MembershipFunction("t", "trimf", tuple(math.ldexp(p, -600) for p in span)),),
                )
            ],
        )
        ys = small.evaluate(np.array([[0.0], [0.5], [1.0]]), sampling=sampling)
        np.testing.assert_allclose(
            np.ldexp(ys, 600), y, rtol=1e-12, atol=1e-12 * abs(hi - lo) if math.isfinite(hi - lo) else 1e296
        )


def test_sugeno_rules_that_do_not_fire_do_not_poison_the_mean() -> None:
    """A linear term that overflows in a rule that does not fire used to give 0 * inf = NaN. Within the input
    ranges no term may overflow (such a system is refused where it is made); outside them, unclamped, it can."""
    tri = MembershipFunction("t", "trimf", (0.0, 1.0, 2000.0))
    far = MembershipFunction("f", "trimf", (8.0, 9.0, 10.0))

    def system(coefficient):
        out = Variable("z", (0.0, 1.0), (MembershipFunction("c", "constant", (0.25,)),
                                         MembershipFunction("l", "linear", (coefficient, 0.0))))
        return FIS(type="sugeno", inputs=[Variable("e", (0.0, 10.0), (tri, far))], outputs=[out],
                   rules=[Rule((1,), (1,)), Rule((2,), (2,))])

    with pytest.raises(ValueError, match=r"outputs\[0\].mfs\[1\] 'l' \(linear\): the linear term reaches inf"):
        system(1e308).validate()
    fis = system(5e306)  # 5e307 at the range's end: two rules can still add it up
    assert fis.evaluate([1.0]) == 0.25  # only the first rule fires
    # Far outside the range the second term is 5e306 * 1000 = inf where its rule does not fire.
    assert fis.evaluate([1000.0]) == 0.25
    assert fis.evaluate([-5.0]) == 0.5  # none fires: the range middle
    # A Sugeno range whose middle 0.5 (lo + hi) would overflow answers the middle when no rule fires.
    big = FIS(
        type="sugeno",
        inputs=fis.inputs,
        rules=[Rule((1,), (1,))],
        outputs=[Variable("z", (1e308, 1.7e308), (MembershipFunction("c", "constant", (1.5e308,)),))],
    )
    assert big.evaluate([-5.0]) == 0.5 * 1e308 + 0.5 * 1.7e308


# -- gains of any magnitude: metrics are never NaN ----------------------------------------------------------------

SHORT = infinity(duration=4.0)
any_gain = st.floats(allow_nan=False, allow_infinity=False)
gain_vectors = st.lists(any_gain, min_size=24, max_size=24) | st.lists(
    st.floats(-1e3, 1e3, allow_nan=False), min_size=24, max_size=24
)
ERROR_METRICS = ("mse_x", "mse_y", "mse_theta", "mse_path", "rmse_x", "max_abs_theta", "iae_y", "ise_x", "itae_theta",
                 "effort", "total_variation")  # fmt: skip


@SETTINGS
@given(gains=gain_vectors)
def test_any_finite_gains_give_no_nan_metrics(gains: list[float]) -> None:
    res = fpid_core.simulate(SHORT, fpid_core.FuzzyPID(np.array(gains)))
    for window in ("after_first_update", "all_samples"):
        m = res.metrics[window]
        assert not any(math.isnan(v) for v in m.values()), m
        if res.diverged:
            assert all(m[k] == math.inf for k in ERROR_METRICS), m
        else:
            assert all(math.isfinite(v) for v in m.values()), m
    assert res.diverged == (res.diverged_at is not None)
    if res.diverged:
        assert len(res.t) == res.diverged_at and 1 <= res.diverged_at <= len(SHORT)
        assert np.all(np.isfinite(res.pose)) and np.all(np.abs(res.pose) <= 1e6)
    else:
        assert len(res.t) == len(SHORT) and np.all(np.isfinite(res.commanded))


@settings(max_examples=25, deadline=None)
@given(rows=st.lists(gain_vectors, min_size=1, max_size=6))
def test_population_costs_of_any_gains_are_never_nan(rows: list[list[float]]) -> None:
    gains = np.array(rows)
    costs = fpid_core.evaluate_population(SHORT, gains, threads=2)
    assert costs.shape == (len(rows),) and not np.any(np.isnan(costs))
    for g, c in zip(gains, costs):
        res = fpid_core.simulate(SHORT, fpid_core.FuzzyPID(g))
        assert c == (math.inf if res.diverged else res.metrics["after_first_update"]["mse_path"])


# -- sampled references round-trip --------------------------------------------------------------------------------


@st.composite
def sampled_paths(draw: st.DrawFn) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    n = draw(st.integers(2, 40))
    steps = np.array(draw(st.lists(st.floats(1e-3, 10.0), min_size=n - 1, max_size=n - 1)))
    t = draw(st.floats(-100, 100)) + np.concatenate([[0.0], np.cumsum(steps)])
    assume(np.all(np.diff(t) > 0))
    xy = np.array(draw(st.lists(st.floats(-1e3, 1e3), min_size=2 * n, max_size=2 * n))).reshape(2, n)
    return t, xy[0], xy[1]


@SETTINGS
@given(path=sampled_paths())
def test_from_samples_round_trips(path: tuple[np.ndarray, np.ndarray, np.ndarray]) -> None:
    t, x, y = path
    try:
        ref = from_samples(t, x, y)
    except ValueError as e:  # the only refusal for finite, increasing data: a path that never moves
        assert "never moves" in str(e)
        assert np.all(np.gradient(x, t) == 0) and np.all(np.gradient(y, t) == 0)
        return
    cols = [ref.t, ref.x, ref.y, ref.theta, ref.v, ref.omega]
    assert all(np.all(np.isfinite(c)) for c in cols)
    np.testing.assert_array_equal(ref.t, t)
    np.testing.assert_array_equal(ref.x, x)
    np.testing.assert_array_equal(ref.y, y)
    assert np.all(np.abs(np.diff(ref.theta)) <= math.pi + 1e-9)  # unwrapped
    again = from_samples(*cols, initial_pose=ref.initial_pose)
    for a, b in zip(cols[:3] + cols[4:], [again.t, again.x, again.y, again.v, again.omega]):
        np.testing.assert_array_equal(a, b)
    # np.unwrap is not idempotent at a step of exactly +-pi (a path that doubles back on itself): the heading may
    # then move by 2 pi, the same direction. Anywhere else it is kept bit for bit.
    turn = np.abs(np.diff(ref.theta))
    if np.all(turn < math.pi * (1 - 1e-12)):
        np.testing.assert_array_equal(again.theta, ref.theta)
    else:
        np.testing.assert_allclose(np.cos(again.theta), np.cos(ref.theta), atol=1e-12)
        np.testing.assert_allclose(np.sin(again.theta), np.sin(ref.theta), atol=1e-12)
    back = Reference.from_array(ref.as_array(), initial_pose=ref.initial_pose, name=ref.name)
    np.testing.assert_array_equal(back.as_array(), ref.as_array())
    np.testing.assert_array_equal(pickle.loads(pickle.dumps(ref)).as_array(), ref.as_array())


@SETTINGS
@given(
    path=sampled_paths(),
    vx=st.floats(-10, 10).filter(lambda v: abs(v) > 1e-3),
    vy=st.floats(-10, 10),
)
def test_from_samples_of_a_straight_line(path: tuple[np.ndarray, np.ndarray, np.ndarray], vx: float, vy: float) -> None:
    """Constant velocity: heading atan2(vy, vx), speed hypot(vx, vy), zero turn rate, on any uneven time grid.

    np.gradient is exact on linear data up to rounding, but on an uneven grid its weights do not cancel exactly,
    so a constant offset c leaves a slope error ~ |c| eps / h_min; the tolerances follow that.
    """
    t, x0, y0 = path
    ref = from_samples(t, x0[0] + vx * (t - t[0]), y0[0] + vy * (t - t[0]))
    speed, h = math.hypot(vx, vy), float(np.min(np.diff(t)))
    slope_err = 64 * np.finfo(float).eps * (abs(x0[0]) + abs(y0[0]) + speed * (abs(t).max() + 1)) / h
    heading_err = slope_err / speed + 1e-12
    np.testing.assert_allclose(np.cos(ref.theta), vx / speed, atol=heading_err)
    np.testing.assert_allclose(np.sin(ref.theta), vy / speed, atol=heading_err)
    np.testing.assert_allclose(ref.v, speed, atol=2 * slope_err + 1e-12)
    np.testing.assert_allclose(ref.omega, 0.0, atol=8 * heading_err / h)
