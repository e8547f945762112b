"""Tuning the fuzzy system itself from data: fuzzy.tunable (vector <-> system, ties, bounds) and fpid_core.fit
(identifiability: a known system sampled on a grid is recovered from another start)."""

from __future__ import annotations

import json

import numpy as np
import pytest

import fpid_core
from fpid_core.fuzzy import FIS, MembershipFunction, Rule, Variable, paper_flc, tunable

GRID = np.array([(a, b) for a in np.linspace(-1, 1, 15) for b in np.linspace(-1, 1, 15)])


def _symmetric_paper():
    t = tunable(paper_flc())
    for kind, var in (("input", "E"), ("input", "CE"), ("output", "u")):
        t.symmetric(kind, var)
    return t


def test_vector_and_apply_round_trip_bit_for_bit():
    fis = paper_flc()
    t = tunable(fis)
    assert len(t.names) == 3 * 7 * 2 and t.bounds().shape == (42, 2)
    again = t.apply(t.vector())
    assert again == fis
    assert np.array_equal(again.evaluate(GRID), fis.evaluate(GRID))
    assert np.all(t.bounds()[:, 0] < t.bounds()[:, 1])


def test_symmetric_sets_stay_symmetric_for_any_candidate():
    t = _symmetric_paper()
    assert t.names == [f"{k}.{v}.NB.0" if i % 4 == 0 else f"{k}.{v}.{m}.1"
                       for k, v in (("input", "E"), ("input", "CE"), ("output", "u"))
                       for i, m in enumerate(("NB", "NB", "NM", "NS"))]
    rng = np.random.default_rng(0)
    box = t.bounds()
    for _ in range(5):
        fis = t.apply(rng.uniform(box[:, 0], box[:, 1]))
        for var in (*fis.inputs, *fis.outputs):
            c = np.array([mf.params[1] for mf in var.mfs])
            s = {mf.params[0] for mf in var.mfs}
            assert len(s) == 1 and np.all(np.diff(c) >= 0) and c[3] == 0.0
            assert np.allclose(c, -c[::-1], rtol=0, atol=1e-15)
        # Table 1 is antisymmetric, so any symmetric candidate is too: u(-e, -ce) = -u(e, ce).
        assert np.allclose(fis.evaluate(GRID), -fis.evaluate(-GRID), rtol=0, atol=1e-12)


def test_rules_searched_as_rounded_term_indices_keep_their_not():
    fis = FIS("f", inputs=[Variable("x", (0.0, 1.0), [MembershipFunction("lo", "trimf", (-1.0, 0.0, 1.0)),
                                                       MembershipFunction("hi", "trimf", (0.0, 1.0, 2.0))])],
              outputs=[Variable("y", (0.0, 1.0), [MembershipFunction(n, "trimf", (c - 0.5, c, c + 0.5))
                                                  for n, c in (("a", 0.0), ("b", 0.5), ("c", 1.0))])],
              rules=[Rule((1,), (1,)), Rule((2,), (-3,), 0.5)])
    t = tunable(fis).fix("input.", "output.").free("rule.")
    assert t.names == ["rule.0.consequent.0", "rule.0.weight", "rule.1.consequent.0", "rule.1.weight"]
    out = t.apply([2.6, 0.25, 1.4, 7.0])
    assert [r.consequent for r in out.rules] == [(3,), (-1,)] and [r.weight for r in out.rules] == [0.25, 1.0]


def test_ordered_breakpoints_make_every_candidate_a_valid_system():
    fis = FIS("f", inputs=[Variable("x", (0.0, 1.0), [MembershipFunction("m", "trapmf", (0.1, 0.3, 0.6, 0.9))])],
              outputs=[Variable("y", (0.0, 1.0), [MembershipFunction("o", "trimf", (0.0, 0.5, 1.0))])],
              rules=[Rule((1,), (1,))])
    t = tunable(fis)
    rng = np.random.default_rng(1)
    for _ in range(20):
        cand = t.apply(rng.uniform(t.bounds()[:, 0], t.bounds()[:, 1]))
        assert list(cand.inputs[0].mfs[0].params) == sorted(cand.inputs[0].mfs[0].params)
        cand.evaluate(np.array([[0.5]]))


def test_bad_use_is_named():
    t = tunable(paper_flc())
    with pytest.raises(KeyError, match="did you mean 'input.E.NB.1'"):
        t["input.E.NB.l"]
    with pytest.raises(ValueError, match=r"x must have 42 entries"):
        t.apply(np.zeros(3))
    with pytest.raises(ValueError, match="x must be finite"):
        t.apply(np.full(42, np.nan))
    with pytest.raises(KeyError, match="no tunable parameter starts with 'rules.'"):
        t.free("rules.")
    with pytest.raises(TypeError, match="fis must be a fpid_core.fuzzy.FIS"):
        tunable("paper")
    fis = FIS("f", inputs=[Variable("x", (0.0, 1.0), [MembershipFunction("m", "trimf", (0.0, 0.5, 1.0))])])
    with pytest.raises(ValueError, match=r"symmetric\(\) needs a variable of gaussmf sets"):
        tunable(fis).symmetric("input", "x")


def test_fit_recovers_a_known_system_from_another_start():
    # A known system: the paper FLC with other sigmas and centres (symmetric, inside the box); fit starts
    # from the paper FLC itself and must recover both the outputs and the parameters.
    t = _symmetric_paper()
    truth_x = np.array([0.12, -0.95, -0.6, -0.3, 0.16, -0.9, -0.7, -0.35, 0.13, -0.97, -0.62, -0.28])
    truth = t.apply(truth_x)
    y = truth.evaluate(GRID)
    X_val = np.random.default_rng(2).uniform(-1, 1, (200, 2))
    r = fpid_core.fit(paper_flc(), GRID, y, tunable=t, X_validation=X_val, y_validation=truth.evaluate(X_val))
    assert r.rmse <= 1e-6 and r.rmse_validation <= 1e-6
    assert np.max(np.abs(r.x - truth_x)) <= 1e-3
    assert np.max(np.abs(r.fis.evaluate(X_val) - truth.evaluate(X_val))) <= 1e-6


def test_a_population_search_finds_rule_consequents_a_local_search_cannot_move():
    # Two rules of the paper FLC given wrong consequents: least squares cannot move a rounded index, the
    # PSO over the whole box (with its least-squares polish) puts them back.
    fis = paper_flc()
    t = tunable(fis).fix("input.", "output.").free("rule.24.consequent", "rule.16.consequent")
    wrong = t.apply([1.0, 7.0])
    y = fis.evaluate(GRID)
    local = fpid_core.fit(wrong, GRID, y, tunable=tunable(wrong).fix("input.", "output.").free(
        "rule.24.consequent", "rule.16.consequent"))
    assert local.rmse > 1e-3
    found = fpid_core.fit(wrong, GRID, y, tunable=tunable(wrong).fix("input.", "output.").free(
        "rule.24.consequent", "rule.16.consequent"), method="pso", n=8, generations=10, tol=1e-12)
    assert found.rmse == 0.0 and found.fis.rules == fis.rules


def test_fit_names_bad_data():
    fis = paper_flc()
    with pytest.raises(ValueError, match=r"training X must have shape \(n, 2\)"):
        fpid_core.fit(fis, np.zeros((4, 3)), np.zeros(4))
    with pytest.raises(ValueError, match=r"training y must have shape \(4, 1\)"):
        fpid_core.fit(fis, np.zeros((4, 2)), np.zeros(5))
    with pytest.raises(ValueError, match="training y is not finite"):
        fpid_core.fit(fis, np.zeros((2, 2)), [0.0, np.nan])
    with pytest.raises(ValueError, match="method must be one of least_squares, firefly, pso"):
        fpid_core.fit(fis, np.zeros((2, 2)), [0.0, 0.0], method="ga")
    with pytest.raises(ValueError, match="X_validation and y_validation go together"):
        fpid_core.fit(fis, np.zeros((2, 2)), [0.0, 0.0], X_validation=np.zeros((2, 2)))


def _three_input_sugeno(centres=(-0.5, 0.5), sigma=0.4, levels=(-1.0, -0.3, 0.2, 0.9)):
    sets = lambda c, s: (MembershipFunction("lo", "gaussmf", (s, c[0])), MembershipFunction("hi", "gaussmf", (s, c[1])))  # noqa: E731
    inputs = [Variable(name, (-1.0, 1.0), sets(centres, sigma)) for name in ("a", "b", "c")]
    out = Variable("z", (-1.0, 1.0), tuple(MembershipFunction(f"k{i}", "constant", (v,)) for i, v in enumerate(levels)))
    rules = [Rule((i, j, k), (1 + (i + j + k - 3) % 4,)) for i in (1, 2) for j in (1, 2) for k in (1, 2)]
    return FIS("three", "sugeno", and_method="prod", inputs=inputs, outputs=[out], rules=rules)


def test_fit_recovers_a_three_input_system_s_sets_and_levels():
    # The second identifiability case: three inputs, 8 rules, constant consequents. The truth differs from the
    # start in every centre and every output level; 6^3 grid samples determine them all.
    start = _three_input_sugeno()
    truth = _three_input_sugeno(centres=(-0.62, 0.41), levels=(-0.8, -0.45, 0.3, 0.75))
    # The sigmas stay fixed: with product AND and a weighted average, an input of two Gaussian sets enters the
    # output only through log(mu_hi / mu_lo), linear in x for one shared sigma, so sigma and the two centres are
    # not separately identifiable (only (c_hi - c_lo) / sigma^2 and the midpoint are). The test below shows it.
    t = tunable(start).fix("input.a.lo.0", "input.a.hi.0", "input.b.lo.0", "input.b.hi.0", "input.c.lo.0",
                           "input.c.hi.0")
    grid = np.array([(a, b, c) for a in np.linspace(-1, 1, 6) for b in np.linspace(-1, 1, 6)
                     for c in np.linspace(-1, 1, 6)])
    r = fpid_core.fit(start, grid, truth.evaluate(grid), tunable=t)
    assert len(t.names) == 6 + 4 and r.rmse <= 1e-6
    assert np.max(np.abs(r.x - t.vector(truth))) <= 1e-3


def test_a_shared_sigma_and_two_centres_are_confounded_as_the_algebra_says():
    start = _three_input_sugeno()
    truth = _three_input_sugeno(centres=(-0.62, 0.41), sigma=0.47, levels=(-0.8, -0.45, 0.3, 0.75))
    t = tunable(start)
    for v in ("a", "b", "c"):
        t.share(f"input.{v}.lo.0", f"input.{v}.hi.0")
    grid = np.array([(a, b, c) for a in np.linspace(-1, 1, 6) for b in np.linspace(-1, 1, 6)
                     for c in np.linspace(-1, 1, 6)])
    r = fpid_core.fit(start, grid, truth.evaluate(grid), tunable=t)
    assert r.rmse <= 1e-6  # the outputs are matched ...
    found = dict(zip(t.names, r.x))
    sigma, lo, hi = found["input.a.lo.0"], found["input.a.lo.1"], found["input.a.hi.1"]
    assert abs(sigma - 0.47) > 1e-3  # ... by another sigma ...
    # ... and the two combinations the data determine.
    assert (hi - lo) / sigma**2 == pytest.approx((0.41 + 0.62) / 0.47**2, rel=1e-5)
    assert (hi + lo) / 2 == pytest.approx((0.41 - 0.62) / 2, abs=1e-5)


def test_fit_refuses_fewer_samples_than_free_parameters():
    t = _symmetric_paper()  # 12 free parameters
    with pytest.raises(ValueError, match=r"training data has 11 samples for 12 free parameters"):
        fpid_core.fit(paper_flc(), GRID[:11], paper_flc().evaluate(GRID[:11]), tunable=t)


def test_the_fit_command_fits_writes_and_refuses_by_key(tmp_path, capsys):
    from fpid_core.cli.main import main
    from fpid_core.fuzzy import read_fis

    t = _symmetric_paper()
    truth = t.apply(np.array([0.12, -0.95, -0.6, -0.3, 0.16, -0.9, -0.7, -0.35, 0.13, -0.97, -0.62, -0.28]))
    rows = np.column_stack([GRID, truth.evaluate(GRID)])
    (tmp_path / "data.csv").write_text("e,ce,u\n" + "\n".join(",".join(repr(float(v)) for v in r) for r in rows))
    spec = tmp_path / "fit.toml"
    spec.write_text('fis = "paper"\ndata = "data.csv"\n[tunable]\n'
                    'symmetric = [["input", "E"], ["input", "CE"], ["output", "u"]]\n[fit]\nmethod = "least_squares"\n')
    assert main(["fit", str(spec), "--out", str(tmp_path / "out")]) == 0
    assert "fitted 12 parameter(s) on 225 samples" in capsys.readouterr().out
    fitted = read_fis(tmp_path / "out" / "fitted.fis")
    assert np.max(np.abs(fitted.evaluate(GRID) - truth.evaluate(GRID))) <= 1e-6
    record = json.loads((tmp_path / "out" / "fit.json").read_text())
    assert record["names"] == t.names and record["rmse"] <= 1e-6
    assert record["schema"] == "fpid-fit/1" and len(record["sha256"]) == 64  # fpid's envelope
    # Any format in and out: the fitted system as FLL, started from the paper FLC written as FCL.
    from fpid_core.fuzzy import read_system, write_system

    write_system(paper_flc(), tmp_path / "start.fcl")
    spec.write_text(spec.read_text().replace('fis = "paper"', 'fis = "start.fcl"'))
    assert main(["fit", str(spec), "--out", str(tmp_path / "out2"), "--format", "fll"]) == 0
    capsys.readouterr()
    assert read_system(tmp_path / "out2" / "fitted.fll") == read_system(tmp_path / "out" / "fitted.fis")
    for text, message in [
        ('fis = "paper"\ndata = "data.csv"\n[fitt]\n', "fitt: unknown key (did you mean 'fit'?)"),
        ('fis = "paper"\n', "data: missing"),
        ('fis = "paper"\ndata = "data.csv"\n[tunable]\nfix = ["input.X"]\n', "[tunable] no tunable parameter starts with"),
        ('fis = "paper"\ndata = "data.csv"\n[tunable]\nsymmetric = ["input"]\n', "[tunable] symmetric: must be a list of lists of 2"),
        ('fis = "paper"\ndata = "data.csv"\n[fit]\nmethod = "ga"\n', "method must be one of"),
        ('fis = "paper"\ndata = "short.csv"\n', "short.csv has 2 columns; the system needs 2 inputs + 1 outputs = 3"),
        # One header line is allowed; a second non-numeric line was skipped as a header too, with the data after it.
        ('fis = "paper"\ndata = "two_headers.csv"\n', "line 2: not a row of numbers (line 1 was taken for the header)"),
    ]:
        (tmp_path / "short.csv").write_text("1,2\n3,4\n")
        (tmp_path / "two_headers.csv").write_text("e,ce,u\nerror;change;output\n0,0,0\n")
        spec.write_text(text)
        assert main(["fit", str(spec), "--out", str(tmp_path / "bad")]) == 1
        assert message in capsys.readouterr().err
