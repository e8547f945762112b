"""The fuzzy engine against independent references.

Three references, each used where it computes the same thing as MATLAB's Fuzzy Logic Toolbox:

* ``simpful`` (2.12). Read from its source: ``Mamdani_inference(subdivisions=N)`` samples the output on
  ``numpy.linspace(lo, hi, N)`` and returns ``sum(mu * z) / sum(mu)``, i.e. MATLAB's centroid on N points;
  implication is always min (``get_value_cut``); AND is min or, with ``operators=["AND_PRODUCT"]``, prod; OR
  is max only; NOT is ``1 - mu``; the aggregation is any callable over the per-rule clipped sets (``max``,
  ``sum``, ``simpful.probor``); a rule weight multiplies the firing strength. Where it differs from MATLAB by
  design: its Sugeno average multiplies the weight into the numerator only (``num += w * z * weight``,
  ``den += w``), its triangle/trapezoid with ``a == b`` is a left shoulder (1 for ``x < a``; MATLAB gives 0),
  its double Gaussian picks one side instead of multiplying both when ``c1 > c2``, and it returns 0 when no
  rule fires (MATLAB: the middle of the range). So simpful sees Sugeno systems with unit weights only, and
  no such MFs.
* ``pyfuzzylite`` (8). Samples the output at cell midpoints ``lo + (k + 1/2)(hi - lo)/N`` (fpid's
  ``sampling="midpoint"``), supports every MF type and operator here, and is vectorised. Where it differs:
  som / lom choose by value (``nanmin`` / ``nanmax``) where MATLAB's ``defuzz`` chooses by absolute value; its
  bisector takes the sample whose cumulative area is nearest to half (MATLAB: the first sample where it
  reaches half); a NOT in a consequent is a hedge on the activation degree (MATLAB: ``1 - mu`` of the output
  set); smf/zmf with ``a >= b`` differ from MATLAB's step at ``(a + b)/2``; no rule fired gives NaN. Its
  Sugeno defuzzifiers first merge rules that share an output term with the aggregation operator (None ->
  unbounded sum), which for a sum is exactly MATLAB's rule-by-rule weighted average.
* ``matlab_reference`` below: a small numpy re-implementation of MATLAB's documented algorithm (the MF
  formulas of ``trimf.m`` ... ``pimf.m``, ``evalfis``, ``defuzz.m``). It is checked against both peers
  wherever they agree with MATLAB, and then decides the cases where they do not (bisector, som/lom on ranges
  that straddle 0, negated consequents, Sugeno weights on linspace grids).
"""

from __future__ import annotations

import itertools
import math
import warnings
from fractions import Fraction

import numpy as np
import pytest
import simpful as sf
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import fpid_core
from fpid_core import FIS, MembershipFunction, Rule, Variable
from fpid_core.fuzzy.fis import encode

# pyfuzzylite caps numpy below 2, so it is in the `crosscheck` extra, not `test`: its comparisons skip without it.
_NO_FUZZYLITE = "pyfuzzylite is not installed (pip install 'fpid[crosscheck]'; it needs numpy < 2)"
try:
    import fuzzylite as fl
except ImportError:
    fl = None

TOL = 1e-12

# --------------------------------------------------------------------------------------------------------
# Independent numpy re-implementation of MATLAB's evalfis
# --------------------------------------------------------------------------------------------------------


def _smf(x: np.ndarray, a: float, b: float) -> np.ndarray:
    if a >= b:  # smf.m: a step at the mid point
        return (x >= (a + b) / 2).astype(float)
    y = np.zeros_like(x)
    m = (a + b) / 2
    i2 = (a < x) & (x <= m)
    y[i2] = 2 * ((x[i2] - a) / (b - a)) ** 2
    i3 = (m < x) & (x <= b)
    y[i3] = 1 - 2 * ((b - x[i3]) / (b - a)) ** 2
    y[x >= b] = 1.0
    return y


def _zmf(x: np.ndarray, a: float, b: float) -> np.ndarray:
    if a >= b:
        return (x <= (a + b) / 2).astype(float)
    y = np.ones_like(x)
    m = (a + b) / 2
    i2 = (a < x) & (x <= m)
    y[i2] = 1 - 2 * ((x[i2] - a) / (b - a)) ** 2
    i3 = (m < x) & (x <= b)
    y[i3] = 2 * ((b - x[i3]) / (b - a)) ** 2
    y[x >= b] = 0.0
    return y


def _sig(x: np.ndarray, a: float, c: float) -> np.ndarray:
    return 1 / (1 + np.exp(-a * (x - c)))


def ref_mf(kind: str, p: tuple[float, ...], x) -> np.ndarray:
    """MATLAB's membership functions, written from their documented definitions (index-mask style)."""
    x = np.atleast_1d(np.asarray(x, dtype=float))
    if kind == "gaussmf":
        s, c = p
        return np.exp(-((x - c) ** 2) / (2 * s**2))
    if kind == "gauss2mf":
        s1, c1, s2, c2 = p
        y1 = np.ones_like(x)
        y2 = np.ones_like(x)
        y1[x <= c1] = np.exp(-((x[x <= c1] - c1) ** 2) / (2 * s1**2))
        y2[x >= c2] = np.exp(-((x[x >= c2] - c2) ** 2) / (2 * s2**2))
        return y1 * y2
    if kind == "trimf":
        a, b, c = p
        y = np.zeros_like(x)
        if a != b:
            i = (a < x) & (x < b)
            y[i] = (x[i] - a) / (b - a)
        if b != c:
            i = (b < x) & (x < c)
            y[i] = (c - x[i]) / (c - b)
        y[x == b] = 1.0
        return y
    if kind == "trapmf":
        a, b, c, d = p
        y1 = np.zeros_like(x)
        y2 = np.zeros_like(x)
        y1[x >= b] = 1.0
        if a != b:
            i = (a <= x) & (x < b)
            y1[i] = (x[i] - a) / (b - a)
        y2[x <= c] = 1.0
        if c != d:
            i = (c < x) & (x <= d)
            y2[i] = (d - x[i]) / (d - c)
        return np.minimum(y1, y2)
    if kind == "gbellmf":
        a, b, c = p
        # b < 0 at x = c is 0 ** negative = inf (MATLAB's value is then 0); numpy 2 warns for scalars too.
        with np.errstate(divide="ignore"):
            return 1 / (1 + np.abs((x - c) / a) ** (2 * b))
    if kind == "sigmf":
        return _sig(x, *p)
    if kind == "dsigmf":
        a1, c1, a2, c2 = p
        return np.abs(_sig(x, a1, c1) - _sig(x, a2, c2))
    if kind == "psigmf":
        a1, c1, a2, c2 = p
        return _sig(x, a1, c1) * _sig(x, a2, c2)
    if kind == "smf":
        return _smf(x, *p)
    if kind == "zmf":
        return _zmf(x, *p)
    if kind == "pimf":
        a, b, c, d = p
        return _smf(x, a, b) * _zmf(x, c, d)
    raise AssertionError(kind)


def ref_grid(lo: float, hi: float, n: int, sampling: str) -> np.ndarray:
    k = np.arange(n, dtype=float)
    if sampling == "midpoint":
        return lo + (k + 0.5) * (hi - lo) / n
    z = lo + (k * (hi - lo)) / (n - 1)  # MATLAB's linspace.m: d1 + (0:n1).*(d2 - d1)/n1, last point = d2
    z[-1] = hi
    return z


def ref_defuzz(z: np.ndarray, mu: np.ndarray, method: str) -> float:
    """MATLAB's defuzz.m for a sampled set with positive area."""
    total = mu.sum()
    if method == "centroid":
        return float((mu * z).sum() / total)
    if method == "bisector":  # first sample where the running area reaches half
        run = np.cumsum(mu)  # left to right, as defuzz.m's loop; its last entry is the total summed the same way
        k = int(np.argmax(run >= run[-1] / 2))
        return float(z[k])
    at_max = z[mu == mu.max()]
    if method == "mom":
        return float(at_max.mean())
    if method == "som":  # smallest by absolute value; the first one on ties (MATLAB's min)
        return float(at_max[np.argmin(np.abs(at_max))])
    if method == "lom":
        return float(at_max[np.argmax(np.abs(at_max))])
    raise AssertionError(method)


# The operator families as fuzzylite (pyfuzzylite 8, exact comparisons) and the toolkit define them.
REF_T = {
    "min": min,
    "prod": lambda a, b: a * b,
    "bounded_difference": lambda a, b: max(0.0, a + b - 1.0),
    "drastic_product": lambda a, b: min(a, b) if max(a, b) == 1.0 else 0.0,
    "einstein_product": lambda a, b: (a * b) / (2.0 - (a + b - a * b)),
    "hamacher_product": lambda a, b: 0.0 if a + b == 0.0 else (a * b) / (a + b - a * b),
    "nilpotent_minimum": lambda a, b: min(a, b) if a + b > 1.0 else 0.0,
}
REF_S = {
    "max": max,
    "probor": lambda a, b: a + b - a * b,
    "sum": lambda a, b: a + b,
    "unbounded_sum": lambda a, b: a + b,
    "bounded_sum": lambda a, b: min(1.0, a + b),
    "drastic_sum": lambda a, b: max(a, b) if min(a, b) == 0.0 else 1.0,
    "einstein_sum": lambda a, b: (a + b) / (1.0 + a * b),
    # exactly, then rounded once: the formula as written cancels as ab nears 1 (fuzzylite and the toolkit use it)
    "hamacher_sum": lambda a, b: 1.0 if a * b == 1.0 else float(
        (Fraction(a) + Fraction(b) - 2 * Fraction(a) * Fraction(b)) / (1 - Fraction(a) * Fraction(b))
    ),
    "nilpotent_maximum": lambda a, b: max(a, b) if a + b < 1.0 else 1.0,
    "normalized_sum": lambda a, b: (a + b) / max(1.0, a + b),
}


def ref_code(code) -> tuple[int, float, bool]:
    """(MF number, hedge power or 0, NOT) of a rule entry, as the toolkit's get_mf_index_and_hedge.m reads it."""
    a = abs(code)
    index = int(a)
    return index, (round(100 * (a - index)) / 10 if index else 0.0), code < 0


def _ufunc(op):
    return np.frompyfunc(op, 2, 1)


def matlab_reference(
    fis: FIS, x, samples: int = 101, sampling: str = "linspace", sets: list | None = None
) -> np.ndarray:
    """Crisp outputs of ``fis`` at one input vector, following MATLAB's evalfis step by step.

    ``sets``, if given, receives the (samples, aggregated set) pair of each Mamdani output.
    """
    x = np.asarray(x, dtype=float)
    if fis.clamp_inputs:
        x = np.array([min(max(xi, v.range[0]), v.range[1]) for xi, v in zip(x, fis.inputs)])
    mu = [[ref_mf(m.type, m.params, xi)[0] for m in v.mfs] for xi, v in zip(x, fis.inputs)]
    strengths = []
    for r in fis.rules:
        vals = []
        for i, a in enumerate(r.antecedent):
            index, power, neg = ref_code(a)
            if index:
                m = mu[i][index - 1] ** power if power else mu[i][index - 1]
                vals.append(1 - m if neg else m)
        op = REF_T[fis.and_method] if r.connective == "and" else REF_S[fis.or_method]
        s = vals[0]
        for v in vals[1:]:
            s = op(s, v)
        strengths.append(s * r.weight)
    out = []
    for o, var in enumerate(fis.outputs):
        lo, hi = var.range
        no_fire = (lo + hi) / 2 if fis.no_fire_value is None else fis.no_fire_value
        used = [(w, r.consequent[o]) for w, r in zip(strengths, fis.rules) if r.consequent[o] != 0]
        if fis.type == "sugeno":
            num = den = 0.0
            for w, c in used:
                index, power, neg = ref_code(c)
                if w == 0:  # the toolkit skips a rule that does not fire, NOT or not
                    continue
                h = w ** (1 / power) if power else w
                h = 1 - h if neg else h
                mf = var.mfs[index - 1]
                zr = mf.params[-1] + (float(np.dot(mf.params[:-1], x)) if mf.type == "linear" else 0.0)
                num += h * zr
                den += h
            out.append(no_fire if den == 0 else (num / den if fis.defuzz == "wtaver" else num))
            continue
        z = ref_grid(lo, hi, samples, sampling)
        agg = np.zeros_like(z)
        for w, c in used:
            index, power, neg = ref_code(c)
            m = ref_mf(var.mfs[index - 1].type, var.mfs[index - 1].params, z)
            m = m**power if power else m
            m = 1 - m if neg else m
            imp = _ufunc(REF_T[fis.imp_method])(w, m).astype(float)
            agg = _ufunc(REF_S[fis.agg_method])(agg, imp).astype(float)
        if sets is not None:
            sets.append((z, agg))
        out.append(no_fire if agg.sum() == 0 else ref_defuzz(z, agg, fis.defuzz))
    return np.array(out)


def reference_batch(fis: FIS, X: np.ndarray, **kw) -> np.ndarray:
    return np.array([matlab_reference(fis, x, **kw) for x in X])


def fpid_batch(fis: FIS, X: np.ndarray, **kw) -> np.ndarray:
    y = fis.evaluate(X, **kw)
    return y.reshape(len(X), fis.n_outputs)


# --------------------------------------------------------------------------------------------------------
# Peers: the same system built in fuzzylite and in simpful
# --------------------------------------------------------------------------------------------------------


def _fl_term(mf: MembershipFunction, engine: fl.Engine) -> fl.Term:
    p = mf.params
    t = mf.type
    if t == "gaussmf":
        return fl.Gaussian(mf.name, mean=p[1], standard_deviation=p[0])
    if t == "gauss2mf":
        return fl.GaussianProduct(
            mf.name, mean_a=p[1], standard_deviation_a=p[0], mean_b=p[3], standard_deviation_b=p[2]
        )
    if t == "trimf":
        return fl.Triangle(mf.name, *p)
    if t == "trapmf":
        return fl.Trapezoid(mf.name, *p)
    if t == "gbellmf":
        return fl.Bell(mf.name, center=p[2], width=p[0], slope=p[1])
    if t == "sigmf":
        return fl.Sigmoid(mf.name, inflection=p[1], slope=p[0])
    if t == "dsigmf":
        return fl.SigmoidDifference(mf.name, left=p[1], rising=p[0], falling=p[2], right=p[3])
    if t == "psigmf":
        return fl.SigmoidProduct(mf.name, left=p[1], rising=p[0], falling=p[2], right=p[3])
    if t == "smf":
        assert p[0] < p[1], "fuzzylite's SShape differs from MATLAB's smf when a >= b"
        return fl.SShape(mf.name, start=p[0], end=p[1])
    if t == "zmf":
        assert p[0] < p[1], "fuzzylite's ZShape differs from MATLAB's zmf when a >= b"
        return fl.ZShape(mf.name, start=p[0], end=p[1])
    if t == "pimf":
        return fl.PiShape(mf.name, *p)
    if t == "constant":
        return fl.Constant(mf.name, p[0])
    if t == "linear":
        return fl.Linear(mf.name, list(p), engine)
    raise AssertionError(t)


def to_fuzzylite(fis: FIS, resolution: int) -> fl.Engine:
    """The same system as a fuzzylite engine; Mamdani outputs sampled at ``resolution`` midpoints."""
    pytest.importorskip("fuzzylite", reason=_NO_FUZZYLITE)
    defuzzifiers = {
        "centroid": fl.Centroid,
        "bisector": fl.Bisector,
        "mom": fl.MeanOfMaximum,
        "som": fl.SmallestOfMaximum,
        "lom": fl.LargestOfMaximum,
    }
    eng = fl.Engine(name="peer")
    tnorm = {"min": fl.Minimum, "prod": fl.AlgebraicProduct, "bounded_difference": fl.BoundedDifference,
             "drastic_product": fl.DrasticProduct, "einstein_product": fl.EinsteinProduct,
             "hamacher_product": fl.HamacherProduct, "nilpotent_minimum": fl.NilpotentMinimum}
    snorm = {"max": fl.Maximum, "probor": fl.AlgebraicSum, "sum": fl.UnboundedSum, "unbounded_sum": fl.UnboundedSum,
             "bounded_sum": fl.BoundedSum, "drastic_sum": fl.DrasticSum, "einstein_sum": fl.EinsteinSum,
             "hamacher_sum": fl.HamacherSum, "nilpotent_maximum": fl.NilpotentMaximum,
             "normalized_sum": fl.NormalizedSum}
    eng.input_variables = [
        fl.InputVariable(
            name=v.name,
            minimum=v.range[0],
            maximum=v.range[1],
            lock_range=False,
            terms=[_fl_term(m, eng) for m in v.mfs],
        )
        for v in fis.inputs
    ]
    sugeno = fis.type == "sugeno"
    outputs = []
    for v in fis.outputs:
        if sugeno:
            defuzz = fl.WeightedAverage("TakagiSugeno") if fis.defuzz == "wtaver" else fl.WeightedSum("TakagiSugeno")
            aggregation = None  # fuzzylite then merges rules with the same term by an unbounded sum
        else:
            defuzz = defuzzifiers[fis.defuzz](resolution)
            aggregation = snorm[fis.agg_method]()
        outputs.append(
            fl.OutputVariable(
                name=v.name,
                minimum=v.range[0],
                maximum=v.range[1],
                lock_range=False,
                lock_previous=False,
                default_value=math.nan,
                aggregation=aggregation,
                defuzzifier=defuzz,
                terms=[_fl_term(m, eng) for m in v.mfs],
            )
        )
    eng.output_variables = outputs
    rules = []
    # fuzzylite's hedges that are the toolkit's powers (its 'extremely' is a piecewise square, not the cube)
    words = {1.0: "", 2.0: "very ", 0.5: "somewhat ", 4.0: "very very "}

    def prop(v, code):
        index, power = fpid_core.fuzzy.fis.split_code(code)
        assert power in words, f"fuzzylite has no hedge for the power {power}"
        return f"{v.name} is {'not ' if index < 0 else ''}{words[power]}{v.mfs[abs(index) - 1].name}"

    for r in fis.rules:
        props = [prop(v, a) for v, a in zip(fis.inputs, r.antecedent) if a != 0]
        assert all(c >= 0 for c in r.consequent), "a NOT in a fuzzylite consequent is a hedge, not MATLAB's 1 - mu"
        assert all(isinstance(c, int) for c in r.consequent), "fuzzylite hedges a consequent's degree, not its set"
        cons = [f"{v.name} is {v.mfs[c - 1].name}" for v, c in zip(fis.outputs, r.consequent) if c != 0]
        text = f"if {f' {r.connective} '.join(props)} then {' and '.join(cons)}"
        if r.weight != 1.0:
            text += f" with {r.weight!r}"
        rules.append(text)
    eng.rule_blocks = [
        fl.RuleBlock(
            "rules",
            conjunction=tnorm[fis.and_method](),
            disjunction=snorm[fis.or_method](),
            implication=None if sugeno else tnorm[fis.imp_method](),
            activation=fl.General(),
        )
    ]
    eng.rule_blocks[0].rules = [fl.Rule.create(t, eng) for t in rules]
    return eng


def fuzzylite_batch(fis: FIS, X: np.ndarray, resolution: int = 101) -> np.ndarray:
    eng = to_fuzzylite(fis, resolution)
    eng.input_values = np.asarray(X, dtype=float)
    with np.errstate(invalid="ignore", divide="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # 0/0 where no rule fires: fuzzylite then gives NaN
        eng.process()
    return np.asarray(eng.output_values, dtype=float).reshape(len(X), fis.n_outputs)


def _sf_function(mf: MembershipFunction) -> sf.MF_object:
    p = mf.params
    if mf.type == "gaussmf":
        return sf.Gaussian_MF(mu=p[1], sigma=p[0])
    if mf.type == "gauss2mf":
        assert p[1] <= p[3], "simpful's double Gaussian differs from gauss2mf when c1 > c2"
        return sf.DoubleGaussian_MF(mu1=p[1], sigma1=p[0], mu2=p[3], sigma2=p[2])
    if mf.type == "trimf":
        assert p[0] < p[1] < p[2], "simpful's triangle is a shoulder when a == b"
        return sf.Triangular_MF(*p)
    if mf.type == "trapmf":
        assert p[0] < p[1] <= p[2] < p[3], "simpful's trapezoid is a shoulder when a == b"
        return sf.Trapezoidal_MF(*p)
    if mf.type == "sigmf":
        return sf.Sigmoid_MF(c=p[1], a=p[0])
    raise AssertionError(f"no simpful equivalent of {mf.type}")


def to_simpful(fis: FIS) -> sf.FuzzySystem:
    assert fis.or_method == "max" and fis.defuzz in ("centroid", "wtaver")
    assert fis.type == "sugeno" or fis.imp_method == "min"
    S = sf.FuzzySystem(
        operators=["AND_PRODUCT"] if fis.and_method == "prod" else None, show_banner=False, verbose=False
    )
    for v in fis.inputs:
        sets = [sf.FuzzySet(function=_sf_function(m), term=m.name) for m in v.mfs]
        S.add_linguistic_variable(
            v.name, sf.LinguisticVariable(sets, universe_of_discourse=list(v.range)), verbose=False
        )
    names = {}
    for o, v in enumerate(fis.outputs):
        if fis.type == "mamdani":
            sets = [sf.FuzzySet(function=_sf_function(m), term=m.name) for m in v.mfs]
            S.add_linguistic_variable(
                v.name, sf.LinguisticVariable(sets, universe_of_discourse=list(v.range)), verbose=False
            )
            continue
        for k, m in enumerate(v.mfs):
            names[o, k] = f"{v.name}_{m.name}"
            if m.type == "constant":
                S.set_crisp_output_value(names[o, k], m.params[0], verbose=False)
            else:
                terms = [f"({c!r})*({iv.name})" for c, iv in zip(m.params[:-1], fis.inputs)]
                S.set_output_function(names[o, k], "+".join([*terms, f"({m.params[-1]!r})"]), verbose=False)
    rules = []
    for r in fis.rules:
        assert (
            fis.type == "mamdani" or r.weight == 1.0
        ), "simpful's Sugeno average leaves the weight out of the denominator"
        clauses = [
            # the extra parentheses keep simpful's parser from reading "(NOT A) AND B" as "NOT (A AND B)"
            f"((NOT ({v.name} IS {v.mfs[abs(a) - 1].name})))" if a < 0 else f"({v.name} IS {v.mfs[a - 1].name})"
            for v, a in zip(fis.inputs, r.antecedent)
            if a != 0
        ]
        expr = clauses[0]
        for c in clauses[1:]:
            expr = f"({expr} {r.connective.upper()} {c})"
        for o, (v, c) in enumerate(zip(fis.outputs, r.consequent)):  # one simpful rule per output
            if c == 0:
                continue
            assert c > 0
            term = v.mfs[c - 1].name if fis.type == "mamdani" else names[o, c - 1]
            rule = f"IF {expr} THEN ({v.name} IS {term})"
            if r.weight != 1.0:
                rule += f" WEIGHT {r.weight!r}"
            rules.append(rule)
    S.add_rules(rules, verbose=False)
    return S


def simpful_batch(fis: FIS, X: np.ndarray, samples: int = 101) -> np.ndarray:
    S = to_simpful(fis)
    agg = {"max": max, "sum": sum, "probor": sf.probor}[fis.agg_method]
    out = np.empty((len(X), fis.n_outputs))
    names = [v.name for v in fis.outputs]
    for n, x in enumerate(X):
        for v, xi in zip(fis.inputs, x):
            S.set_variable(v.name, float(xi), verbose=False)
        if fis.type == "mamdani":
            res = S.Mamdani_inference(names, subdivisions=samples, aggregation_function=agg, ignore_warnings=True)
        else:
            res = S.Sugeno_inference(names, ignore_warnings=True)
        out[n] = [res[k] for k in names]
    return out


# --------------------------------------------------------------------------------------------------------
# Systems under test
# --------------------------------------------------------------------------------------------------------

MF = MembershipFunction


def mixed_system(**methods) -> FIS:
    """Two inputs with every MATLAB MF type, NOT antecedents, rules that skip an input, weights, OR rules."""
    x1 = Variable(
        "x1",
        (-1.0, 1.0),
        (
            MF("A", "trimf", (-1.2, -0.6, 0.1)),
            MF("B", "trapmf", (-0.5, -0.1, 0.2, 0.7)),
            MF("C", "gbellmf", (0.3, 2.5, 0.8)),
            MF("D", "gaussmf", (0.25, 0.1)),
        ),
    )
    x2 = Variable(
        "x2",
        (0.0, 10.0),
        (
            MF("P", "sigmf", (1.5, 3.0)),
            MF("Q", "gauss2mf", (1.0, 4.0, 2.0, 6.0)),
            MF("R", "pimf", (2.0, 5.0, 6.0, 9.0)),
            MF("S", "smf", (5.0, 9.0)),
            MF("T", "zmf", (1.0, 4.0)),
            MF("U", "dsigmf", (2.0, 2.0, 1.5, 7.0)),
            MF("V", "psigmf", (2.0, 3.0, -1.5, 8.0)),
        ),
    )
    y = Variable(
        "y",
        (-2.0, 3.0),
        (
            MF("L", "trimf", (-2.0, -1.0, 0.5)),
            MF("M", "trapmf", (-1.0, 0.0, 0.5, 1.5)),
            MF("H", "gaussmf", (0.6, 2.0)),
            MF("G", "gbellmf", (0.5, 3.0, 1.0)),
            MF("K", "pimf", (0.5, 1.5, 2.0, 2.8)),
            # sigmas 0.31 and 0.41, not 0.3 and 0.4: with those the samples y = -0.8 and 0.6 sat exactly at exp(-1/2)
            # on W's flanks, the same value as Q's membership at x2 = 3, so mom/lom hung on one ulp of exp.
            MF("W", "gauss2mf", (0.31, -0.5, 0.41, 0.2)),
        ),
    )
    rules = [
        Rule((1, 1), (1,)),
        Rule((2, -3), (2,)),
        Rule((3, 0), (3,), 0.7),
        Rule((0, 4), (4,)),
        Rule((4, 5), (5,), connective="or"),
        Rule((-1, 6), (2,), 0.4),
        Rule((2, 7), (3,), 0.9, "or"),
        Rule((1, 2), (6,)),
        Rule((-4, -2), (1,), 0.6, "or"),
    ]
    return FIS("mixed", inputs=[x1, x2], outputs=[y], rules=rules, **methods)


def simpful_system(**methods) -> FIS:
    """The MF types simpful shares with MATLAB, with NOT, skipped inputs, weights and OR rules."""
    x1 = Variable(
        "x1",
        (-1.0, 1.0),
        (
            MF("A", "trimf", (-1.2, -0.6, 0.1)),
            MF("B", "trapmf", (-0.5, -0.1, 0.2, 0.7)),
            MF("D", "gaussmf", (0.25, 0.1)),
        ),
    )
    x2 = Variable(
        "x2",
        (0.0, 10.0),
        (
            MF("P", "sigmf", (1.5, 3.0)),
            MF("Q", "gauss2mf", (1.0, 4.0, 2.0, 6.0)),
            MF("N", "sigmf", (-2.0, 6.5)),
        ),
    )
    y = Variable(
        "y",
        (-2.0, 3.0),
        (
            MF("L", "trimf", (-2.0, -1.0, 0.5)),
            MF("M", "trapmf", (-1.0, 0.0, 0.5, 1.5)),
            MF("H", "gaussmf", (0.6, 2.0)),
            # sigmas 0.31 and 0.41, not 0.3 and 0.4: with those the samples y = -0.8 and 0.6 sat exactly at exp(-1/2)
            # on W's flanks, the same value as Q's membership at x2 = 3, so mom/lom hung on one ulp of exp.
            MF("W", "gauss2mf", (0.31, -0.5, 0.41, 0.2)),
        ),
    )
    rules = [
        Rule((1, 1), (1,)),
        Rule((2, -3), (2,)),
        Rule((3, 0), (3,), 0.7),
        Rule((0, 2), (4,)),
        Rule((3, 3), (2,), connective="or"),
        Rule((-1, 2), (3,), 0.4),
        Rule((2, -1), (4,), 0.9, "or"),
    ]
    return FIS("simpful", inputs=[x1, x2], outputs=[y], rules=rules, **methods)


def two_output_system(**methods) -> FIS:
    """Two outputs on different ranges; some rules leave one output out."""
    x1 = Variable("x1", (0.0, 1.0), (MF("lo", "trimf", (-0.5, 0.0, 0.6)), MF("hi", "trapmf", (0.3, 0.7, 1.0, 1.4))))
    x2 = Variable("x2", (-5.0, 5.0), (MF("neg", "gaussmf", (2.0, -4.0)), MF("pos", "sigmf", (1.2, 1.0))))
    y1 = Variable("y1", (-1.0, 1.0), (MF("a", "trimf", (-1.0, -0.5, 0.2)), MF("b", "gaussmf", (0.3, 0.5))))
    y2 = Variable("y2", (0.0, 5.0), (MF("c", "trapmf", (0.0, 1.0, 2.0, 3.5)), MF("d", "gaussmf", (0.8, 4.0))))
    rules = [
        Rule((1, 1), (1, 2)),
        Rule((2, 2), (2, 1), 0.8),
        Rule((1, -2), (0, 1)),
        Rule((2, 0), (1, 0), 0.5),
        Rule((-1, 1), (2, 2), connective="or"),
    ]
    return FIS("two_outputs", inputs=[x1, x2], outputs=[y1, y2], rules=rules, **methods)


def sugeno_system(defuzz: str = "wtaver", weights: bool = True, **methods) -> FIS:
    """Sugeno with constant and linear terms, two outputs, NOT, skipped inputs, OR rules, shared terms."""
    x1 = Variable("x1", (-1.0, 1.0), (MF("A", "gaussmf", (0.4, -0.5)), MF("B", "trimf", (-0.3, 0.4, 1.2))))
    x2 = Variable("x2", (0.0, 4.0), (MF("P", "sigmf", (2.0, 1.5)), MF("Q", "gauss2mf", (0.5, 2.5, 0.8, 3.0))))
    z1 = Variable(
        "z1",
        (-3.0, 3.0),
        (
            MF("k1", "constant", (-2.0,)),
            MF("l1", "linear", (1.5, -0.25, 0.5)),
            MF("k2", "constant", (1.25,)),
        ),
    )
    z2 = Variable("z2", (0.0, 10.0), (MF("l2", "linear", (-2.0, 0.75, 3.0)), MF("k3", "constant", (7.0,))))
    w = (lambda v: v) if weights else (lambda v: 1.0)
    rules = [
        Rule((1, 1), (1, 1)),
        Rule((2, 2), (2, 2), w(0.6)),
        Rule((-1, 2), (3, 0)),
        Rule((0, 1), (2, 1), w(0.3)),  # shares both terms with other rules
        Rule((2, -1), (0, 2), connective="or"),
    ]
    return FIS("sugeno", "sugeno", defuzz=defuzz, inputs=[x1, x2], outputs=[z1, z2], rules=rules, **methods)


def grid(var_ranges, n: int, margin: float = 0.0) -> np.ndarray:
    """An n^m grid over the input ranges, widened by ``margin`` of the span on each side."""
    axes = [np.linspace(lo - margin * (hi - lo), hi + margin * (hi - lo), n) for lo, hi in var_ranges]
    return np.array(list(itertools.product(*axes)))


def ranges(fis: FIS):
    return [v.range for v in fis.inputs]


OPERATORS = [
    dict(and_method=a, or_method=o, imp_method=i, agg_method=g)
    for a, o, i, g in itertools.product(("min", "prod"), ("max", "probor"), ("min", "prod"), ("max", "sum", "probor"))
]


def _opid(m: dict) -> str:
    return "-".join(m.values())


# --------------------------------------------------------------------------------------------------------
# The paper's controller
# --------------------------------------------------------------------------------------------------------


def test_paper_flc_matches_simpful_linspace_101(paper_raw):
    X = grid(ranges(paper_raw), 9, margin=0.25)  # includes inputs outside [-1, 1], not clamped
    got = fpid_batch(paper_raw, X)
    want = simpful_batch(paper_raw, X, samples=101)
    np.testing.assert_allclose(got, want, rtol=0, atol=TOL)


@pytest.mark.parametrize("resolution", [101, 1000])
def test_paper_flc_matches_fuzzylite_midpoint(paper_raw, resolution):
    X = grid(ranges(paper_raw), 41, margin=0.2)
    got = fpid_batch(paper_raw, X, samples=resolution, sampling="midpoint")
    want = fuzzylite_batch(paper_raw, X, resolution)
    np.testing.assert_allclose(got, want, rtol=0, atol=TOL)


def test_paper_flc_matches_reference_linspace(paper_raw, rng):
    X = rng.uniform(-1.3, 1.3, size=(60, 2))
    np.testing.assert_allclose(fpid_batch(paper_raw, X), reference_batch(paper_raw, X), rtol=0, atol=TOL)


def test_linspace_and_midpoint_centroids_differ_as_documented(paper_raw):
    """docs/conventions.md, centroid: the two samplings differ by up to ~1e-2 on [-1, 1]; they are not interchangeable."""
    X = grid(ranges(paper_raw), 21)
    diff = np.abs(fpid_batch(paper_raw, X) - fpid_batch(paper_raw, X, sampling="midpoint"))
    assert 1e-3 < diff.max() < 2e-2


# --------------------------------------------------------------------------------------------------------
# Every MF type and operator combination
# --------------------------------------------------------------------------------------------------------


def test_reference_mfs_agree_with_fuzzylite_terms():
    """The numpy reference's MF formulas against fuzzylite's, away from the degenerate cases."""
    fis = mixed_system()
    eng = to_fuzzylite(fis, 10)
    x = {"x1": np.linspace(-1.5, 1.5, 601), "x2": np.linspace(-2, 12, 701), "y": np.linspace(-2.5, 3.5, 601)}
    for v in (*fis.inputs, *fis.outputs):
        flv = eng.variable(v.name)
        for m in v.mfs:
            np.testing.assert_allclose(
                ref_mf(m.type, m.params, x[v.name]), flv.term(m.name).membership(x[v.name]), atol=1e-15
            )
            np.testing.assert_allclose(m(x[v.name]), ref_mf(m.type, m.params, x[v.name]), atol=1e-15)


# Every family in each of its roles at least once (T-norms: AND and implication; S-norms: OR and
# aggregation); an unbounded OR takes min implication in a Mamdani system.
FAMILIES = [
    dict(and_method="bounded_difference", or_method="bounded_sum", imp_method="einstein_product", agg_method="hamacher_sum"),
    dict(and_method="drastic_product", or_method="drastic_sum", imp_method="hamacher_product", agg_method="nilpotent_maximum"),
    dict(and_method="einstein_product", or_method="einstein_sum", imp_method="nilpotent_minimum", agg_method="normalized_sum"),
    dict(and_method="hamacher_product", or_method="hamacher_sum", imp_method="bounded_difference", agg_method="einstein_sum"),
    dict(and_method="nilpotent_minimum", or_method="nilpotent_maximum", imp_method="drastic_product", agg_method="bounded_sum"),
    dict(and_method="prod", or_method="normalized_sum", imp_method="prod", agg_method="drastic_sum"),
    dict(and_method="min", or_method="unbounded_sum", imp_method="min", agg_method="unbounded_sum"),
    dict(and_method="einstein_product", or_method="sum", imp_method="min", agg_method="max"),
    dict(and_method="hamacher_product", or_method="max", imp_method="einstein_product", agg_method="max"),
]


def hedged_system(**methods) -> FIS:
    """mixed_system with hedges fuzzylite also has on antecedents (very, somewhat, very very), NOT included."""
    f = mixed_system(**methods)
    codes = [((1.2, 1), (1,)), ((2, -3.05), (2,)), ((3.4, 0), (3,)), ((0, 4.2), (4,)), ((-4.2, 5.05), (5,)),
             ((-1.05, 6), (2,)), ((2.2, -7.4), (3,)), ((1, 2), (6,)), ((-4, -2.2), (1,))]
    rules = [Rule(a, c, r.weight, r.connective) for (a, c), r in zip(codes, f.rules)]
    return FIS("hedged", inputs=f.inputs, outputs=f.outputs, rules=rules, **methods)


@pytest.mark.parametrize("build", [mixed_system, hedged_system], ids=["plain", "hedged"])
@pytest.mark.parametrize("methods", OPERATORS + FAMILIES, ids=_opid)
def test_mixed_system_matches_fuzzylite(methods, build):
    fis = build(**methods)
    X = grid(ranges(fis), 25, margin=0.1)
    got = fpid_batch(fis, X, samples=200, sampling="midpoint")
    want = fuzzylite_batch(fis, X, 200)
    fired = ~np.isnan(want[:, 0])
    assert fired.mean() > (0.9 if methods in OPERATORS else 0.5)  # drastic and nilpotent norms fire less
    agree = np.ones(len(X), dtype=bool)
    if "hamacher_sum" in methods.values():
        # fuzzylite's Hamacher sum, (a + b - 2ab) / (1 - ab) as written, cancels as ab nears 1 (memberships near
        # 1, and 'somewhat' brings them there): up to 1e-4 here. Where the engines differ, the reference with the
        # Hamacher sum computed exactly decides, and it is fpid (docs/fuzzy.md).
        agree = np.abs(got - want)[:, 0] <= TOL
        exact = reference_batch(fis, X[fired & ~agree], samples=200, sampling="midpoint").reshape(-1, 1)
        np.testing.assert_allclose(got[fired & ~agree], exact, rtol=0, atol=TOL)
        assert agree[fired].mean() > 0.9
    np.testing.assert_allclose(got[fired & agree], want[fired & agree], rtol=0, atol=TOL)
    np.testing.assert_array_equal(got[~fired], 0.5)  # no rule fired: the middle of the range (fuzzylite: NaN)


@pytest.mark.parametrize("build", [mixed_system, hedged_system], ids=["plain", "hedged"])
@pytest.mark.parametrize("methods", OPERATORS + FAMILIES, ids=_opid)
def test_mixed_system_matches_reference_both_samplings(methods, build, rng):
    fis = build(**methods)
    X = np.column_stack([rng.uniform(-1.2, 1.2, 40), rng.uniform(-1, 11, 40)])
    for samples, sampling in ((101, "linspace"), (57, "midpoint")):
        got = fpid_batch(fis, X, samples=samples, sampling=sampling)
        want = reference_batch(fis, X, samples=samples, sampling=sampling)
        np.testing.assert_allclose(got, want, rtol=0, atol=TOL)


def test_fuzzylite_hedges_that_are_not_the_toolkits():
    """fuzzylite's 'extremely' (the FIS importer's .3) is 2 mu^2 below 1/2 and 1 - 2 (1 - mu)^2 above, not mu^3;
    it reads .01 as 'seldom' and .99 as 'any', where the toolkit (and fpid) read the powers 0.1 and 9.9; and it
    hedges a consequent's activation degree (w^2 for 'very') where the toolkit hedges the output set (Mamdani) or
    takes w^(1/2) (Sugeno)."""
    pytest.importorskip("fuzzylite", reason=_NO_FUZZYLITE)
    mu = np.linspace(0.0, 1.0, 11)
    np.testing.assert_allclose(fl.Extremely().hedge(mu), np.where(mu <= 0.5, 2 * mu**2, 1 - 2 * (1 - mu) ** 2))
    assert np.abs(fl.Extremely().hedge(mu) - mu**3).max() > 0.1
    a = Variable("a", (0.0, 1.0), (MF("A", "trimf", (0.0, 1.0, 2.0)),))  # mu = a
    z = Variable("z", (0.0, 1.0), (MF("one", "constant", (1.0,)),))
    sugeno = FIS("s", "sugeno", defuzz="wtsum", inputs=[a], outputs=[z], rules=[Rule((1.3,), (1,))])
    np.testing.assert_allclose(sugeno.evaluate(mu[1:, None]), mu[1:] ** 3, rtol=0, atol=TOL)  # the cube
    very_out = FIS("s", "sugeno", defuzz="wtsum", inputs=[a], outputs=[z], rules=[Rule((1,), (1.2,))])
    np.testing.assert_allclose(very_out.evaluate(mu[1:, None]), np.sqrt(mu[1:]), rtol=0, atol=TOL)  # w^(1/2)


@pytest.mark.parametrize("and_method", ["min", "prod"])
@pytest.mark.parametrize("agg_method", ["max", "sum", "probor"])
def test_simpful_subset_matches_simpful(and_method, agg_method):
    fis = simpful_system(and_method=and_method, agg_method=agg_method)
    X = grid(ranges(fis), 7, margin=0.1)
    got = fpid_batch(fis, X)
    want = simpful_batch(fis, X)
    np.testing.assert_allclose(got, want, rtol=0, atol=TOL)
    # and the numpy reference agrees with simpful on the same grid: it is trustworthy on linspace too
    np.testing.assert_allclose(reference_batch(fis, X), want, rtol=0, atol=TOL)


@pytest.mark.parametrize("methods", [OPERATORS[0], OPERATORS[-1], dict(agg_method="sum", imp_method="prod")], ids=_opid)
def test_two_outputs_match_fuzzylite_and_reference(methods):
    fis = two_output_system(**methods)
    X = grid(ranges(fis), 15, margin=0.1)
    got = fpid_batch(fis, X, samples=300, sampling="midpoint")
    want = fuzzylite_batch(fis, X, 300)
    fired = ~np.isnan(want)
    assert fired.mean() > 0.6
    np.testing.assert_allclose(got[fired], want[fired], rtol=0, atol=TOL)
    np.testing.assert_allclose(fpid_batch(fis, X), reference_batch(fis, X), rtol=0, atol=TOL)


def test_two_outputs_match_simpful():
    fis = two_output_system()
    X = grid(ranges(fis), 6, margin=0.05)
    assert not np.isnan(fuzzylite_batch(fis, X)).any()  # some rule fires everywhere (simpful would give 0)
    np.testing.assert_allclose(fpid_batch(fis, X), simpful_batch(fis, X), rtol=0, atol=TOL)


# --------------------------------------------------------------------------------------------------------
# Defuzzification methods
# --------------------------------------------------------------------------------------------------------


def positive_range_system(defuzz: str) -> FIS:
    """An output range of positive numbers only, so choosing by value and by |value| coincide."""
    fis = mixed_system(defuzz=defuzz)
    y = fis.outputs[0]
    shifted = Variable(
        "y",
        (1.0, 6.0),
        tuple(
            MF(m.name, m.type, tuple(p + 3.0 if k in _location_params(m.type) else p for k, p in enumerate(m.params)))
            for m in y.mfs
        ),
    )
    return FIS(defuzz=defuzz, inputs=fis.inputs, outputs=[shifted], rules=fis.rules)


def _location_params(kind: str) -> tuple[int, ...]:
    return {
        "trimf": (0, 1, 2),
        "trapmf": (0, 1, 2, 3),
        "gaussmf": (1,),
        "gbellmf": (2,),
        "pimf": (0, 1, 2, 3),
        "gauss2mf": (1, 3),
    }[kind]


@pytest.mark.parametrize("defuzz", ["mom", "som", "lom"])
def test_maximum_defuzzifiers_match_fuzzylite_on_positive_range(defuzz):
    fis = positive_range_system(defuzz)
    X = grid(ranges(fis), 21, margin=0.1)
    got = fpid_batch(fis, X, samples=400, sampling="midpoint")
    want = fuzzylite_batch(fis, X, 400)
    fired = ~np.isnan(want[:, 0])
    np.testing.assert_allclose(got[fired], want[fired], rtol=0, atol=TOL)


# Not mom/som/lom with probor aggregation: there the set of samples at the maximum is decided by the last bit
# (1 - (1 - a)(1 - b) rounds to 1.0 at some samples of a plateau and to 1 - 2^-53 at others), so two correct
# implementations that round memberships differently legitimately disagree.
DEFUZZ_CASES = [
    (d, m)
    for d in ("mom", "som", "lom", "bisector", "centroid")
    for m in (OPERATORS[0], dict(imp_method="prod", agg_method="sum"), dict(agg_method="probor"))
    if not (d in ("mom", "som", "lom") and m.get("agg_method") == "probor")
]


@pytest.mark.parametrize(("defuzz", "methods"), DEFUZZ_CASES, ids=[f"{d}-{_opid(m)}" for d, m in DEFUZZ_CASES])
def test_defuzzifiers_match_matlab_reference(defuzz, methods):
    """Ranges straddling 0: som/lom by |value| and MATLAB's bisector, which fuzzylite defines differently."""
    fis = mixed_system(defuzz=defuzz, **methods)
    X = grid(ranges(fis), 13, margin=0.1)
    np.testing.assert_allclose(fpid_batch(fis, X), reference_batch(fis, X), rtol=0, atol=TOL)


def _one_rule(out_mf: MembershipFunction, out_range, defuzz: str, weight: float = 1.0, **kw) -> FIS:
    x = Variable("x", (0.0, 1.0), (MF("all", "trapmf", (-1.0, 0.0, 1.0, 2.0)),))
    return FIS(
        defuzz=defuzz, inputs=[x], outputs=[Variable("y", out_range, (out_mf,))], rules=[Rule((1,), (1,), weight)], **kw
    )


def test_som_lom_choose_by_absolute_value_as_matlab():
    """A plateau on [-0.6, 0.2]: MATLAB's som is the point nearest 0 (0.0 here), lom the farthest (-0.6)."""
    fis = _one_rule(MF("T", "trapmf", (-0.8, -0.6, 0.2, 0.4)), (-1.0, 1.0), "som")
    assert fis.evaluate([0.5]) == pytest.approx(0.0, abs=1e-15)
    lom = FIS(defuzz="lom", inputs=fis.inputs, outputs=fis.outputs, rules=fis.rules)
    assert lom.evaluate([0.5]) == pytest.approx(-0.6, abs=1e-15)
    mom = FIS(defuzz="mom", inputs=fis.inputs, outputs=fis.outputs, rules=fis.rules)
    assert mom.evaluate([0.5]) == pytest.approx(-0.2, abs=1e-15)
    # fuzzylite chooses by value instead: som = -0.6 (its smallest), lom = 0.2
    for f, by_value in ((fis, -0.6), (lom, 0.2)):
        assert fuzzylite_batch(f, np.array([[0.5]]), 100)[0, 0] == pytest.approx(by_value, abs=0.02)


def test_bisector_is_first_sample_reaching_half_area():
    """A right triangle 0..1 on 11 samples of [0, 1]: areas k/10, cumulative area reaches half at z = 0.7."""
    fis = _one_rule(MF("T", "trimf", (0.0, 1.0, 1.0)), (0.0, 1.0), "bisector")
    # mu_k = k/10, total 5.5; cumulative sums 0, .1, .3, .6, 1.0, 1.5, 2.1, 2.8, ...: first >= 2.75 at k = 7
    assert fis.evaluate([0.5], samples=11) == pytest.approx(0.7, abs=1e-15)


# --------------------------------------------------------------------------------------------------------
# Sugeno
# --------------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("defuzz", ["wtaver", "wtsum"])
@pytest.mark.parametrize("methods", [dict(), dict(and_method="prod", or_method="probor")], ids=_opid)
def test_sugeno_matches_fuzzylite_and_reference(defuzz, methods):
    fis = sugeno_system(defuzz, **methods)
    X = grid(ranges(fis), 21, margin=0.1)
    got = fpid_batch(fis, X)
    want = fuzzylite_batch(fis, X)
    fired = ~np.isnan(want)
    assert fired.mean() > 0.9
    np.testing.assert_allclose(got[fired], want[fired], rtol=0, atol=TOL)
    np.testing.assert_allclose(got, reference_batch(fis, X), rtol=0, atol=TOL)


def test_sugeno_matches_simpful_with_unit_weights():
    fis = sugeno_system("wtaver", weights=False)
    X = grid(ranges(fis), 9, margin=0.05)
    np.testing.assert_allclose(fpid_batch(fis, X), simpful_batch(fis, X), rtol=0, atol=TOL)


def test_sugeno_weight_is_in_numerator_and_denominator():
    """MATLAB: out = sum(w_r z_r) / sum(w_r) with w_r = weight * strength. simpful would give 0.5 * z here."""
    x = Variable("x", (0.0, 1.0), (MF("all", "trapmf", (-1.0, 0.0, 1.0, 2.0)),))
    z = Variable("z", (-10.0, 10.0), (MF("k", "constant", (4.0,)),))
    fis = FIS(type="sugeno", inputs=[x], outputs=[z], rules=[Rule((1,), (1,), 0.5)])
    assert fis.evaluate([0.3]) == 4.0
    wtsum = FIS(type="sugeno", defuzz="wtsum", inputs=[x], outputs=[z], rules=[Rule((1,), (1,), 0.5)])
    assert wtsum.evaluate([0.3]) == 2.0


# --------------------------------------------------------------------------------------------------------
# Closed forms
# --------------------------------------------------------------------------------------------------------


def test_symmetric_systems_give_zero(paper_raw):
    assert abs(paper_raw.evaluate([0.0, 0.0])) <= 1e-15
    assert abs(paper_raw.evaluate([0.0, 0.0], sampling="midpoint", samples=1000)) <= 1e-15
    # Table 1 is odd: u(-e, -ce) = -u(e, ce)
    X = grid(ranges(paper_raw), 15, margin=0.2)
    # (to 1e-14 only: -e and e meet the sets through different roundings of the centres -1 + k/3)
    np.testing.assert_allclose(paper_raw.evaluate(-X), -paper_raw.evaluate(X), rtol=0, atol=1e-14)
    # one input, mirror-image sets, mirror-image rules
    x = Variable("x", (-2.0, 2.0), (MF("n", "trimf", (-3.0, -2.0, 0.5)), MF("p", "trimf", (-0.5, 2.0, 3.0))))
    y = Variable("y", (-1.0, 1.0), (MF("n", "gbellmf", (0.4, 2.0, -0.5)), MF("p", "gbellmf", (0.4, 2.0, 0.5))))
    fis = FIS(inputs=[x], outputs=[y], rules=[Rule((1,), (1,)), Rule((2,), (2,))])
    for defuzz in ("centroid", "mom", "bisector"):
        f = FIS(defuzz=defuzz, inputs=[x], outputs=[y], rules=fis.rules)
        assert abs(f.evaluate([0.0])) <= 1e-15, defuzz


def _exact_centroid(mu, n: int, lo: Fraction, hi: Fraction) -> Fraction:
    z = [lo + (hi - lo) * k / (n - 1) for k in range(n)]
    m = [mu(zk) for zk in z]
    return sum(mk * zk for mk, zk in zip(m, z)) / sum(m)


def _tri(a: Fraction, b: Fraction, c: Fraction):
    return lambda z: Fraction(0) if z <= a or z >= c else ((z - a) / (b - a) if z <= b else (c - z) / (c - b))


@pytest.mark.parametrize("weight", [1.0, 0.5, 0.25])
@pytest.mark.parametrize("samples", [101, 37])
def test_single_fired_rule_gives_the_set_centroid_on_the_grid(weight, samples):
    """Only one rule fires (disjoint triangles): the output is the centroid, on the sample grid, of the set
    clipped at the rule's strength. Computed in exact rational arithmetic."""
    a, b, c = Fraction(-2, 5), Fraction(1, 5), Fraction(7, 5)
    lo, hi = Fraction(-1), Fraction(2)
    x = Variable("x", (0.0, 4.0), (MF("A", "trimf", (0.0, 1.0, 2.0)), MF("B", "trimf", (2.0, 3.0, 4.0))))
    y = Variable(
        "y",
        (float(lo), float(hi)),
        (
            MF("T", "trimf", (float(a), float(b), float(c))),
            MF("U", "gaussmf", (0.3, 1.0)),
        ),
    )
    fis = FIS(inputs=[x], outputs=[y], rules=[Rule((1,), (1,), weight), Rule((2,), (2,))])
    w = Fraction(weight)
    tri = _tri(a, b, c)
    want = _exact_centroid(lambda z: min(w, tri(z)), samples, lo, hi)
    assert fis.evaluate([1.0], samples=samples) == pytest.approx(float(want), abs=1e-15)
    # prod implication: the strength scales the set and cancels
    prod = FIS(imp_method="prod", inputs=[x], outputs=[y], rules=fis.rules)
    want = _exact_centroid(tri, samples, lo, hi)
    assert prod.evaluate([1.0], samples=samples) == pytest.approx(float(want), abs=1e-15)
    if samples == 101:
        # vertices on the grid (step 3/100): the sums are trapezoid rules, exact here, so the discrete
        # centroid is the continuous one, (a + b + c)/3
        assert want == (a + b + c) / 3


def test_no_rule_fired_gives_mid_range_or_no_fire_value():
    x = Variable("x", (0.0, 10.0), (MF("A", "trimf", (1.0, 2.0, 3.0)), MF("B", "trapmf", (6.0, 7.0, 8.0, 9.0))))
    y = Variable("y", (-1.0, 4.0), (MF("T", "trimf", (0.0, 1.0, 2.0)), MF("U", "gaussmf", (0.5, 3.0))))
    z = Variable("z", (2.0, 3.0), (MF("k", "constant", (7.0,)),))
    rules = [Rule((1,), (1,)), Rule((2,), (2,))]
    for defuzz in ("centroid", "bisector", "mom", "som", "lom"):
        fis = FIS(defuzz=defuzz, inputs=[x], outputs=[y], rules=rules)
        assert fis.evaluate([5.0]) == 1.5, defuzz
        assert fis.evaluate(np.array([[5.0], [0.5], [9.5]])).tolist() == [1.5, 1.5, 1.5]
        assert FIS(defuzz=defuzz, inputs=[x], outputs=[y], rules=rules, no_fire_value=-7.25).evaluate([5.0]) == -7.25
    for defuzz in ("wtaver", "wtsum"):
        sug = FIS(type="sugeno", defuzz=defuzz, inputs=[x], outputs=[z], rules=[Rule((1,), (1,))])
        assert sug.evaluate([5.0]) == 2.5
        assert sug.evaluate([2.0]) == 7.0
        sug = FIS(type="sugeno", defuzz=defuzz, inputs=[x], outputs=[z], rules=[Rule((1,), (1,))], no_fire_value=0.0)
        assert sug.evaluate([5.0]) == 0.0
    # a rule of zero weight does not fire
    fis = FIS(inputs=[x], outputs=[y], rules=[Rule((1,), (1,), 0.0)])
    assert fis.evaluate([2.0]) == 1.5
    # the paper FLC far outside its range: every Gaussian underflows to 0
    assert fpid_core.paper_flc(clamp_inputs=False).evaluate([40.0, -40.0]) == 0.0


def test_clamp_inputs():
    clamped = fpid_core.paper_flc()  # the preset clamps by default
    raw = fpid_core.paper_flc(clamp_inputs=False)
    assert clamped.clamp_inputs and not raw.clamp_inputs
    for outside, edge in (([3.0, -2.0], [1.0, -1.0]), ([0.3, 1.7], [0.3, 1.0]), ([-9.0, 0.2], [-1.0, 0.2])):
        assert clamped.evaluate(outside) == raw.evaluate(edge)
        assert raw.evaluate(outside) != raw.evaluate(edge)
    X = grid(ranges(raw), 9, margin=0.5)
    np.testing.assert_array_equal(clamped.evaluate(X), raw.evaluate(np.clip(X, -1, 1)))
    # within the range, clamping changes nothing
    inside = grid(ranges(raw), 9)
    np.testing.assert_array_equal(clamped.evaluate(inside), raw.evaluate(inside))
    # the trace shows the memberships of the clamped value
    tr = clamped.trace([3.0, -2.0])
    for i, edge in enumerate((1.0, -1.0)):
        want = [ref_mf("gaussmf", (0.1416, -1 + k / 3), edge)[0] for k in range(7)]
        np.testing.assert_allclose(tr.input_memberships[i], want, rtol=0, atol=1e-15)


def test_negated_consequent_is_one_minus_the_output_set():
    fis = mixed_system()
    rules = [*fis.rules[:3], Rule((0, 4), (-4,)), Rule((4, 5), (-2,), 0.8, "or")]
    neg = FIS(inputs=fis.inputs, outputs=fis.outputs, rules=rules)
    X = grid(ranges(neg), 11)
    np.testing.assert_allclose(fpid_batch(neg, X), reference_batch(neg, X), rtol=0, atol=TOL)


def test_trace_contents(paper_raw, rng):
    sigma = 0.1416
    centres = [-1 + k / 3 for k in range(7)]
    for x in [(0.3, -0.55), (-0.9, 0.05), *rng.uniform(-1.2, 1.2, size=(5, 2))]:
        tr = paper_raw.trace(x)
        assert len(tr.input_memberships) == 2 and all(m.shape == (7,) for m in tr.input_memberships)
        for i in range(2):
            want = [math.exp(-((x[i] - c) ** 2) / (2 * sigma**2)) for c in centres]
            np.testing.assert_allclose(tr.input_memberships[i], want, rtol=0, atol=1e-15)
        assert tr.firing_strengths.shape == (49,)
        for r, rule in enumerate(paper_raw.rules):
            e, ce = rule.antecedent
            assert tr.firing_strengths[r] == min(tr.input_memberships[0][e - 1], tr.input_memberships[1][ce - 1])
        z = ref_grid(-1.0, 1.0, 101, "linspace")
        np.testing.assert_allclose(tr.sample_points[0], z, rtol=0, atol=1e-15)
        agg = np.zeros(101)
        for w, rule in zip(tr.firing_strengths, paper_raw.rules):
            agg = np.maximum(agg, np.minimum(w, ref_mf("gaussmf", (sigma, centres[rule.consequent[0] - 1]), z)))
        np.testing.assert_allclose(tr.aggregated[0], agg, rtol=0, atol=1e-15)
        # 1e-14: numpy sums pairwise, the engine left to right
        assert tr.outputs[0] == pytest.approx(float((agg * z).sum() / agg.sum()), abs=1e-14)
        assert tr.outputs[0] == paper_raw.evaluate(x)


def test_trace_weights_and_sugeno():
    fis = sugeno_system()
    x = (0.2, 1.1)
    tr = fis.trace(x)
    mu = [[ref_mf(m.type, m.params, xi)[0] for m in v.mfs] for xi, v in zip(x, fis.inputs)]
    np.testing.assert_allclose(tr.input_memberships[0], mu[0], atol=1e-15)
    np.testing.assert_allclose(tr.input_memberships[1], mu[1], atol=1e-15)
    want = [
        min(mu[0][0], mu[1][0]),
        0.6 * min(mu[0][1], mu[1][1]),
        min(1 - mu[0][0], mu[1][1]),
        0.3 * mu[1][0],
        max(mu[0][1], 1 - mu[1][0]),
    ]
    np.testing.assert_allclose(tr.firing_strengths, want, rtol=0, atol=1e-15)
    assert tr.aggregated == [] and tr.sample_points == []
    np.testing.assert_array_equal(tr.outputs, fis.evaluate(x))


# Degenerate and edge parameters, evaluated exactly at the break points (where < versus <= decides).
EDGE_MFS = [
    ("trimf", (1.0, 1.0, 3.0)),
    ("trimf", (0.0, 2.0, 2.0)),
    ("trimf", (1.0, 1.0, 1.0)),
    ("trapmf", (1.0, 1.0, 2.0, 3.0)),
    ("trapmf", (0.0, 1.0, 2.0, 2.0)),
    ("trapmf", (0.0, 1.0, 1.0, 2.0)),
    ("smf", (1.0, 3.0)),
    ("smf", (2.0, 2.0)),
    ("smf", (3.0, 1.0)),
    ("zmf", (1.0, 3.0)),
    ("zmf", (2.0, 2.0)),
    ("zmf", (3.0, 1.0)),
    ("pimf", (0.0, 1.0, 2.0, 4.0)),
    ("pimf", (1.0, 1.0, 1.0, 1.0)),
    ("gauss2mf", (1.0, 2.0, 0.5, 4.0)),
    ("gauss2mf", (1.0, 4.0, 1.0, 2.0)),  # c1 > c2: both sides multiply
    ("gbellmf", (1.0, -1.0, 0.0)),
    ("dsigmf", (5.0, 7.0, 5.0, 2.0)),
    ("psigmf", (2.0, 3.0, -2.0, 3.0)),
    ("sigmf", (0.0, 1.0)),
]


@pytest.mark.parametrize(("kind", "params"), EDGE_MFS, ids=[f"{k}{p}" for k, p in EDGE_MFS])
def test_membership_at_break_points_matches_matlab_definitions(kind, params):
    points = sorted({*params, *(0.5 * (a + b) for a, b in itertools.combinations(params, 2)), -10.0, 10.0})
    x = np.array([p + d for p in points for d in (-1e-9, 0.0, 1e-9)])
    np.testing.assert_allclose(MF("m", kind, params)(x), ref_mf(kind, params, x), rtol=0, atol=1e-15)


def test_bisector_tie_stops_at_first_sample_reaching_half():
    """Clipped at 0.25 on 5 samples: 0, .25, .25, .25, .25; the running area is exactly half at z = 0.5."""
    fis = _one_rule(MF("T", "trimf", (0.0, 1.0, 1.0)), (0.0, 1.0), "bisector", weight=0.25)
    assert fis.evaluate([0.5], samples=5) == 0.5
    assert matlab_reference(fis, [0.5], samples=5)[0] == 0.5


# --------------------------------------------------------------------------------------------------------
# Random systems against the reference
# --------------------------------------------------------------------------------------------------------


_INPUT_KINDS = ("gaussmf", "gauss2mf", "trimf", "trapmf", "gbellmf", "sigmf", "dsigmf", "psigmf", "smf", "zmf", "pimf")


@st.composite
def _mf(draw, kind: str, lo: float, hi: float, n_inputs: int) -> MembershipFunction:
    span = hi - lo
    loc = st.floats(lo - 0.3 * span, hi + 0.3 * span)
    width = st.floats(0.02 * span, span)
    slope = st.floats(-20 / span, 20 / span)
    if kind == "gaussmf":
        p = (draw(width), draw(loc))
    elif kind == "gauss2mf":
        p = (draw(width), draw(loc), draw(width), draw(loc))
    elif kind == "trimf":
        p = tuple(sorted(draw(loc) for _ in range(3)))
    elif kind in ("trapmf", "pimf"):
        p = tuple(sorted(draw(loc) for _ in range(4)))
    elif kind == "gbellmf":
        p = (draw(width) * draw(st.sampled_from((-1, 1))), draw(st.floats(0.3, 4.0)), draw(loc))
    elif kind == "sigmf":
        p = (draw(slope), draw(loc))
    elif kind in ("dsigmf", "psigmf"):
        p = (draw(slope), draw(loc), draw(slope), draw(loc))
    elif kind in ("smf", "zmf"):
        p = (draw(loc), draw(loc))  # either order: a >= b is MATLAB's step
    elif kind == "constant":
        p = (draw(st.floats(-10, 10)),)
    else:
        p = tuple(draw(st.floats(-3, 3)) for _ in range(n_inputs + 1))
    return MF(f"m{draw(st.integers(0, 10**6))}", kind, p)


T_NORMS = tuple(REF_T)
S_NORMS = tuple(REF_S)


@st.composite
def random_fis(draw) -> FIS:
    sugeno = draw(st.booleans())
    n_in, n_out = draw(st.integers(1, 3)), draw(st.integers(1, 2))

    def variable(name: str, kinds) -> Variable:
        lo = draw(st.floats(-5, 5))
        hi = lo + draw(st.floats(0.5, 10))
        mfs = [draw(_mf(draw(st.sampled_from(kinds)), lo, hi, n_in)) for _ in range(draw(st.integers(1, 4)))]
        return Variable(name, (lo, hi), tuple(MF(f"{m.name}_{k}", m.type, m.params) for k, m in enumerate(mfs)))

    inputs = [variable(f"x{i}", _INPUT_KINDS) for i in range(n_in)]
    outputs = [variable(f"y{o}", ("constant", "linear") if sugeno else _INPUT_KINDS) for o in range(n_out)]
    # Every operator family; OR by an unbounded sum fires above 1, which the engine accepts only where it is
    # defined (a Sugeno NOT consequent and a Mamdani implication other than min are refused: validate.cpp).
    methods = dict(and_method=draw(st.sampled_from(T_NORMS)), or_method=draw(st.sampled_from(S_NORMS)))
    unbounded_or = methods["or_method"] in ("sum", "unbounded_sum")
    # Hedges as rule codes: none most of the time, else the toolkit's named ones or any other .xy power.
    hedge = st.sampled_from((1.0, 1.0, 1.0, 0.5, 2.0, 3.0, 4.0, draw(st.integers(1, 99)) / 10))
    rules = []
    for _ in range(draw(st.integers(1, 8))):
        ant = [draw(st.integers(-len(v.mfs), len(v.mfs))) for v in inputs]
        if not any(ant):
            ant[0] = 1
        cons = [draw(st.integers(0 if sugeno and unbounded_or else -len(v.mfs), len(v.mfs))) for v in outputs]
        weight = draw(st.sampled_from((1.0, 0.0, 0.5, draw(st.floats(0, 1)))))
        rules.append(Rule(tuple(encode(a, draw(hedge)) for a in ant), tuple(encode(c, draw(hedge)) for c in cons),
                          weight, draw(st.sampled_from(("and", "or")))))
    if sugeno:
        return FIS(
            type="sugeno",
            defuzz=draw(st.sampled_from(("wtaver", "wtsum"))),
            inputs=inputs,
            outputs=outputs,
            rules=rules,
            **methods,
        )
    agg = draw(st.sampled_from(S_NORMS))
    # mom/som/lom only with max: with another S-norm the samples at the maximum are decided by the last bit
    defuzz = draw(
        st.sampled_from(("centroid", "bisector", "mom", "som", "lom") if agg == "max" else ("centroid", "bisector"))
    )
    return FIS(
        imp_method="min" if unbounded_or else draw(st.sampled_from(T_NORMS)),
        agg_method=agg,
        defuzz=defuzz,
        inputs=inputs,
        outputs=outputs,
        rules=rules,
        clamp_inputs=draw(st.booleans()),
        **methods,
    )


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(
    fis=random_fis(),
    seed=st.integers(0, 2**32 - 1),
    samples=st.sampled_from((101, 2, 33)),
    sampling=st.sampled_from(("linspace", "midpoint")),
)
def test_random_systems_match_reference(fis, seed, samples, sampling):
    rng = np.random.default_rng(seed)
    lo = np.array([v.range[0] for v in fis.inputs])
    hi = np.array([v.range[1] for v in fis.inputs])
    X = rng.uniform(lo - 0.3 * (hi - lo), hi + 0.3 * (hi - lo), size=(8, fis.n_inputs))
    got = fpid_batch(fis, X, samples=samples, sampling=sampling)
    scale = max(1.0, *(abs(v.range[0]) + abs(v.range[1]) for v in fis.outputs))
    if fis.type == "sugeno" or fis.defuzz == "centroid":
        if fis.type == "sugeno":
            scale *= 1 + float(np.abs(X).max())  # linear terms grow with the inputs
        want = reference_batch(fis, X, samples=samples, sampling=sampling)
        # Where the rules barely fire (total strength below 1e-12) the output jumps between the rules' answer and
        # the no-fire value as the last bit of a membership rounds to 0 or not (a dsigmf of slope 6e-17 gives
        # 5.6e-17 in one exp and 0 in another); the no-fire value itself is tested on its own. A NOT consequent
        # weighs 1 - w, so a rule that fires fully (w within an ulp of 1) barely weighs too: a probor of
        # 0.2 and 1 - 1e-42 is 1 in one order of operations and 1 - 1e-16 in another. The drastic norms jump at
        # exactly 1 (drastic_product(w, mu) is mu at w = 1 and 0 just below), so with any of them a strength or
        # membership within an ulp of 1 is such an edge too.
        drastic = any(str(m).startswith("drastic") for m in (fis.and_method, fis.or_method, fis.imp_method,
                                                             fis.agg_method))

        def barely_weighs(x: np.ndarray) -> bool:
            tr = fis.trace(x, samples=samples, sampling=sampling)
            w = tr.firing_strengths
            if sum(w) < 1e-12:
                return True
            near_one = [wi for wi, r in zip(w, fis.rules) for c in r.consequent if c < 0]
            if drastic:
                near_one += [*w, *np.concatenate([np.ravel(m) for m in tr.input_memberships])]
            return any(abs(1.0 - v) < 1e-12 for v in near_one)

        barely = np.array([barely_weighs(x) for x in X])
        np.testing.assert_allclose(got[~barely], want[~barely], rtol=0, atol=TOL * scale)
        return
    # bisector, mom, som, lom pick one sample by comparisons that random sets often tie exactly (a set clipped
    # flat over the whole range): an ulp in a membership then moves the answer by a sample. So check the two
    # halves apart: the aggregated set against the reference, and the pick against defuzz.m on fpid's own set.
    for x, y in zip(X, got):
        sets: list = []
        want = matlab_reference(fis, x, samples=samples, sampling=sampling, sets=sets)
        tr = fis.trace(x, samples=samples, sampling=sampling)
        for o, (z, agg) in enumerate(sets):
            np.testing.assert_allclose(tr.sample_points[o], z, rtol=0, atol=1e-15 * scale)
            np.testing.assert_allclose(tr.aggregated[o], agg, rtol=0, atol=TOL)
            own = tr.aggregated[o]
            pick = want[o] if own.sum() == 0 else ref_defuzz(tr.sample_points[o], own, fis.defuzz)
            assert y[o] == pytest.approx(pick, abs=TOL * scale)
