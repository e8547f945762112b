"""Tuning a FuzzyPID's fuzzy system with its gains in closed loop: the in-place C++ engine behind it (the same
bits as systems built anew), the joint population cost, tune(..., tune=("gains", "mf", "rules")), its
results (save, load, rerun, cost), the [tune] what key, and the refusals."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import fpid_core
from fpid_core import FuzzyPID, PopulationCost, Scenario
from fpid_core.fuzzy import FIS, MembershipFunction, Rule, Variable, paper_flc, tunable
from fpid_core.trajectories import infinity
from fpid_core.tuning.fis_tuning import default_tunable

GRID = np.array([(a, b) for a in np.linspace(-1.2, 1.2, 13) for b in np.linspace(-1.2, 1.2, 13)])
GAINS = np.tile([1.0, 0.05, -0.2, -0.4], 6)


def _space(what=("gains", "mf", "rules")):
    return default_tunable(what, paper_flc())


def _rows(t, n, seed):
    rng = np.random.default_rng(seed)
    box = t.bounds()
    z = rng.uniform(box[:, 0], box[:, 1], size=(n, len(box)))
    return np.hstack([np.tile(GAINS, (n, 1)) * rng.uniform(0.5, 1.5, size=(n, 24)), z])


def test_the_default_space_of_the_paper_flc_is_symmetric_sets_and_every_consequent():
    t = _space()
    assert len(t.names) == 12 + 49
    assert t.names[:4] == ["input.E.NB.0", "input.E.NB.1", "input.E.NM.1", "input.E.NS.1"]
    assert all(n.startswith("rule.") and n.endswith(".consequent.0") for n in t.names[12:])
    # The searched centres stay in the lower half, so no mirror swaps two terms.
    assert np.all(t.bounds()[[1, 2, 3, 5, 6, 7, 9, 10, 11], 1] == 0.0)
    assert len(_space(("gains", "rules")).names) == 49 and len(_space(("gains", "mf")).names) == 12


def test_apply_makes_the_mirrored_system_the_ties_say():
    t = _space(("gains", "mf"))
    x = np.array([0.3, -0.9, -0.5, -0.2] * 3)
    fis = t.apply(x)
    for var in (*fis.inputs, *fis.outputs):
        centres = [mf.params[1] for mf in var.mfs]
        assert centres == [-0.9, -0.5, -0.2, 0.0, 0.2, 0.5, 0.9]
        assert {mf.params[0] for mf in var.mfs} == {0.3}
    assert [r.consequent for r in fis.rules] == [r.consequent for r in paper_flc().rules]


def test_the_in_place_engine_gives_the_bits_of_the_applied_system():
    fis = paper_flc()
    t = _space()
    engine = fis._new_engine(101, "linspace")
    pmap = t._parameter_map(fis)
    rng = np.random.default_rng(3)
    box = t.bounds()
    for _ in range(10):
        z = rng.uniform(box[:, 0], box[:, 1])
        engine.set_parameters(pmap, z)
        assert np.array_equal(engine.evaluate_batch(GRID, 1).ravel(), t.apply(z).evaluate(GRID))


def test_a_joint_population_cost_equals_costs_of_controllers_built_on_the_applied_systems():
    ref = infinity(duration=15)
    t = _space()
    rows = _rows(t, 5, seed=1)
    joint = PopulationCost(ref, tunable=t)
    assert joint.n_gains == 24 and joint.n_columns == 24 + 61
    c1, c2 = joint(rows, threads=1), joint(rows, threads=2)
    assert np.array_equal(c1, c2)
    for i, row in enumerate(rows):
        fixed = PopulationCost(ref, controller=FuzzyPID(GAINS, t.apply(row[24:])))
        assert fixed(row[None, :24])[0] == c1[i]


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_every_vector_within_the_bounds_applies_cleanly(seed):
    """Random vectors in the box give valid systems: the paper FLC's default space with weights freed, and a
    system of ordered sets (triangles, trapezoids, s/z/pi, a piecewise-linear set) with every set free."""
    rng = np.random.default_rng(seed)
    t1 = _space().free("rule.")
    sets = (MembershipFunction("T", "trimf", (-1, -0.5, 0)), MembershipFunction("P", "trapmf", (-0.5, 0, 0.2, 0.6)),
            MembershipFunction("S", "smf", (0.0, 1.0)), MembershipFunction("Z", "zmf", (-1.0, 0.0)),
            MembershipFunction("PI", "pimf", (-1, -0.5, 0.5, 1)),
            MembershipFunction("L", "pwlmf", (-1, 0.0, 0.0, 1.0, 1.0, 0.0)))
    other = FIS("ordered", inputs=[Variable("x", (-1, 1), sets)],
                outputs=[Variable("y", (-1, 1), (MembershipFunction("lo", "gaussmf", (0.3, -0.5)),
                                                  MembershipFunction("hi", "gaussmf", (0.3, 0.5))))],
                rules=[Rule((k + 1,), (1 + k % 2,)) for k in range(len(sets))])
    t2 = tunable(other).free("rule.")
    for t in (t1, t2):
        box = t.bounds()
        z = rng.uniform(box[:, 0], box[:, 1])
        edge = rng.random(len(z)) < 0.2  # some coordinates exactly on a bound
        z[edge] = np.where(rng.random(edge.sum()) < 0.5, box[edge, 0], box[edge, 1])
        fis = t.apply(z)
        y = fis.evaluate(GRID[:, :fis.n_inputs])
        assert np.all(np.isfinite(y))


def test_tune_mf_result_reproduces_its_cost_saves_loads_and_reruns(tmp_path):
    ref = infinity(duration=15)
    kw = dict(n=6, generations=3, progress=False, compare_baseline=False, seed=4)
    r = fpid_core.tune(ref, tune=("gains", "mf"), **kw)
    assert r.x.shape == (24,) and r.bounds.shape == (24, 2) and len(r.settings["fis_tuning"]["x"]) == 12
    assert r.fis != paper_flc() and r.settings["fis_tuning"]["what"] == ["gains", "mf"]
    assert r.cost()(r.x[None])[0] == r.fun  # the joint search's cost, on the tuned system alone
    sim = fpid_core.simulate(ref, r.controller())
    assert not sim.diverged and np.isfinite(sim.metrics["after_first_update"]["mse_x"])
    loaded = fpid_core.load_result(r.save(tmp_path / "r.json"))
    assert loaded.fis == r.fis and np.array_equal(loaded.x, r.x)
    again = loaded.rerun()
    assert again.fun == r.fun and np.array_equal(again.x, r.x) and again.fis == r.fis
    # The same budget on gains alone is another search (not a check of which is better: that is docs/).
    gains_only = fpid_core.tune(ref, **kw)
    assert gains_only.fis == paper_flc() and "fis_tuning" not in gains_only.settings


def test_a_single_run_with_rules_resumes_bit_for_bit(tmp_path):
    ref = infinity(duration=10)
    kw = dict(recipe="literal", n=5, progress=False, compare_baseline=False, tune=("gains", "rules"))
    whole = fpid_core.tune(ref, generations=4, **kw)
    ck = tmp_path / "ck.json"
    fpid_core.tune(ref, generations=4, checkpoint=ck, checkpoint_every=2,
                   callback=lambda i: i.nit == 2, **kw)
    resumed = fpid_core.tune(ref, generations=4, resume=ck, **kw)
    assert resumed.fun == whole.fun and np.array_equal(resumed.x, whole.x) and resumed.fis == whole.fis
    assert [r.consequent for r in whole.fis.rules] != [r.consequent for r in paper_flc().rules]


def test_scenarios_and_the_robustness_case_tune_jointly():
    sc = [Scenario(infinity(duration=10)), Scenario(infinity(duration=10), (0.69, -0.02, np.pi / 2), "wheel_sine")]
    r = fpid_core.tune(sc, tune=("gains", "mf"), n=4, generations=2, progress=False, compare_baseline=False)
    assert r.cost()(r.x[None])[0] == r.fun


@pytest.mark.parametrize("kwargs, error, says", [
    ({"tune": ("mf",)}, ValueError, "tune must include 'gains'"),
    ({"tune": ("gains", "sets")}, ValueError, "tune: unknown 'sets'"),
    ({"tune": 3}, TypeError, "tune must be a sequence"),
    ({"tune": ("gains", "mf"), "controller": "pid"}, ValueError, "needs the fuzzy_pid controller"),
    ({"tunable": tunable(paper_flc())}, ValueError, "tunes no fuzzy system"),
    ({"tune": ("gains", "mf"), "tunable": "all"}, TypeError, "tunable must be a Tunable"),
])
def test_bad_requests_are_named(kwargs, error, says):
    with pytest.raises(error, match=says.replace("(", r"\(").replace(")", r"\)")):
        fpid_core.tune(infinity(duration=5), n=3, generations=1, progress=False, compare_baseline=False, **kwargs)


def test_bad_bounds_and_other_structures_are_refused_when_the_run_is_made():
    t = _space(("gains", "mf"))
    t["input.E.NB.0"].lower = 0.0
    with pytest.raises(ValueError, match=r"lower bounds give an invalid system: .*inputs\[0\]\.mfs\[0\] 'NB'.*sigma"):
        fpid_core.tune(infinity(duration=5), tune=("gains", "mf"), tunable=t, n=3, generations=1, progress=False)
    t = _space(("gains", "mf"))
    t["input.CE.NB.1"].lower = 0.5
    with pytest.raises(ValueError, match=r"bounds of input.CE.NB.1: must be finite with lower < upper"):
        t.bounds()
    small = FIS("small", inputs=[Variable("E", (-1, 1), (MembershipFunction("a", "gaussmf", (0.5, 0)),)),
                                 Variable("CE", (-1, 1), (MembershipFunction("a", "gaussmf", (0.5, 0)),))],
                outputs=[Variable("u", (-1, 1), (MembershipFunction("a", "gaussmf", (0.5, 0)),))],
                rules=[Rule((1, 1), (1,))])
    with pytest.raises(ValueError, match="structure this Tunable was made for"):
        fpid_core.tune(infinity(duration=5), fis=small, tune=("gains", "mf"), tunable=_space(), n=3, generations=1,
                       progress=False)
    six = FuzzyPID(GAINS, [paper_flc()] * 6)
    with pytest.raises(ValueError, match="six blocks share one fuzzy system"):
        PopulationCost(infinity(duration=5), controller=six, tunable=_space())


def test_the_tune_section_of_a_configuration(tmp_path, capsys):
    from fpid_core.cli.main import main

    base = 'seed = 2\n[reference]\npath = "infinity"\nduration = 6\n[optimizer]\nname = "pso"\nn = 4\ngenerations = 2\n'
    cfg = tmp_path / "c.toml"
    cfg.write_text(base + '[tune]\nwhat = ["gains", "mf", "rules"]\n')
    assert main(["tune", str(cfg), "--out", str(tmp_path / "o")]) == 0
    r = fpid_core.load_result(tmp_path / "o" / "result.json")
    assert r.settings["fis_tuning"]["what"] == ["gains", "mf", "rules"] and len(r.settings["fis_tuning"]["x"]) == 61
    assert fpid_core.read_fis(tmp_path / "o" / "tuned.fis", clamp_inputs=r.fis.clamp_inputs) == r.fis
    # The printed next step works: the tuned gains with the tuned system simulate, and cost what tuning said.
    sim = tmp_path / "s.toml"
    sim.write_text('seed = 2\n[reference]\npath = "infinity"\nduration = 6\n[controller]\n'
                   f'gains_from = "{(tmp_path / "o" / "result.json").as_posix()}"\n'
                   f'fis = "{(tmp_path / "o" / "tuned.fis").as_posix()}"\n')
    capsys.readouterr()
    assert main(["simulate", str(sim), "--out", str(tmp_path / "sim")]) == 0
    assert "MSE" in capsys.readouterr().out
    for text, says in (('[tune]\nwhat = ["gains", "mff"]\n', "[tune] what: unknown 'mff'"),
                       ('[tune]\nwat = ["gains"]\n', "[tune] wat: unknown key (did you mean 'what'?)"),
                       ('[tune]\nwhat = "mf"\n', "[tune] what: must be a list"),
                       ('[controller]\nkind = "pid"\n[tune]\nwhat = ["gains", "mf"]\n', "needs [controller] kind")):
        cfg.write_text(base + text)
        assert main(["tune", str(cfg), "--out", str(tmp_path / "o2")]) != 0
        assert says in capsys.readouterr().err


def test_a_tuned_system_exports_to_c_and_runs_the_same_bits(tmp_path):
    from fpid_core import codegen

    if codegen.find_compiler() is None:
        pytest.skip("no C compiler")
    r = fpid_core.tune(infinity(duration=10), tune=("gains", "mf", "rules"), n=4, generations=2, progress=False,
                       compare_baseline=False, seed=7)
    src = codegen.export_result(r.save(tmp_path / "r.json"), "tuned")
    rows = codegen.closed_loop_check(r, src)
    assert rows and all(row["max_pose_difference"] == 0.0 for row in rows)


def test_a_tunable_with_nothing_searched_says_so():
    t = tunable(paper_flc()).fix("")  # every name starts with ""
    with pytest.raises(ValueError, match=r"bounds: no parameter is searched \(every one is fixed or tied\)"):
        t.bounds()
    with pytest.raises(TypeError, match=r"fix\(\) takes name prefixes \(strings\), got int 3"):
        tunable(paper_flc()).fix(3)
