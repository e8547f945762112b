"""fpid_core.tune: budgets, determinism, checkpoints and bit-identical resume, Ctrl-C, JSON round trip,
validation, multi-scenario costs, and the optimizers' state export / resume underneath."""

from __future__ import annotations

import _thread
import json
import math
import os

import numpy as np
import pytest

import fpid_core
from fpid_core import PopulationCost, Scenario, TuneResult, _core, load_result, tune
from fpid_core.control import FUZZY_PID_GAIN_NAMES
from fpid_core.optimize import firefly, pso
from fpid_core.trajectories import ROBUST_START, infinity

from fpid_core.tuning import container, default_bounds
from fpid_core.tuning.bounds import resolve_bounds

SHORT = infinity(duration=4.0)  # 41 samples: fast rollouts
# The paper-literal single run, whose budget these tests count; the quality check has its own tests.
FAST = dict(recipe="literal", n=6, generations=8, progress=False, compare_baseline=False)


def same(a: TuneResult, b: TuneResult) -> None:
    assert np.array_equal(a.x, b.x)
    assert a.fun == b.fun
    assert np.array_equal(a.history, b.history)
    assert (a.nfev, a.nit) == (b.nfev, b.nit)


@pytest.fixture(scope="module")
def full() -> TuneResult:
    return tune(SHORT, seed=7, **FAST)


# -- budget, determinism, quality -------------------------------------------------------------------------------


def test_exact_budget_and_history(full):
    assert (full.nfev, full.nit) == (48, 8)
    assert full.history.shape == (8,)
    assert np.all(np.diff(full.history) <= 0)
    assert full.fun == full.history[-1]
    assert full.message == "maximum number of generations reached" and full.success
    r = tune(SHORT, seed=7, max_evals=13, **FAST)
    assert (r.nfev, r.nit) == (13, 3)
    assert r.message == "maximum number of evaluations reached"


def test_same_seed_same_result_any_thread_count(full):
    same(tune(SHORT, seed=7, threads=1, **FAST), full)
    same(tune(SHORT, seed=7, threads=2, **FAST), full)
    other = tune(SHORT, seed=8, **FAST)
    assert not np.array_equal(other.x, full.x)


def test_first_generation_is_the_seeded_uniform_box_and_tuning_improves_on_it():
    # Independent check of what generation 1 evaluates: the optimizer's uniform stream mapped to the box.
    n, gens, seed = 8, 25, 3
    box = default_bounds("fuzzy_pid")
    u = _core._uniform_stream(seed, n * 24).reshape(n, 24)
    initial = box[:, 0] + (box[:, 1] - box[:, 0]) * u
    cost = PopulationCost(SHORT)
    initial_best = float(np.min(cost(initial)))
    r = tune(SHORT, seed=seed, recipe="literal", n=n, generations=gens, progress=False, compare_baseline=False)
    assert r.history[0] == initial_best
    assert r.fun < initial_best
    # The reported cost is the cost of the reported gains, recomputed independently.
    assert cost(r.x[None])[0] == r.fun
    assert np.all(r.x >= box[:, 0]) and np.all(r.x <= box[:, 1])


def test_multi_scenario_cost_is_the_weighted_sum():
    nominal = Scenario(SHORT)
    robust = Scenario(SHORT, ROBUST_START["infinity"], "wheel_sine", weight=2.0)
    r = tune([nominal, robust], seed=1, **FAST)
    parts = [PopulationCost(s)(r.x[None])[0] for s in (nominal, Scenario(SHORT, ROBUST_START["infinity"], "wheel_sine"))]
    assert r.fun == pytest.approx(parts[0] + 2.0 * parts[1], rel=1e-12)
    assert len(r.settings["scenarios"]) == 2
    assert r.settings["scenarios"][1]["weight"] == 2.0


@pytest.mark.parametrize("controller, n_gains, kind", [("pid", 18, fpid_core.PID), ("kanayama", 3, fpid_core.Kanayama)])
def test_other_controllers_and_pso(controller, n_gains, kind):
    r = tune(SHORT, controller=controller, optimizer="pso", seed=2, **FAST)
    assert r.x.shape == (n_gains,) and r.nfev == 48
    c = r.controller()
    assert isinstance(c, kind) and np.array_equal(c.gains, r.x)
    # The literal recipe's cost: a rollout that diverges or runs away past its bound costs its divergence cost.
    cost = PopulationCost(SHORT, controller=c, divergence_cost=r.recipe.divergence_cost,
                          runaway_bound=r.recipe.runaway_bound)
    assert cost(r.x[None])[0] == r.fun


def test_controller_structure_is_kept():
    r = tune(SHORT, feedforward=True, error_frame="global", fis=fpid_core.paper_flc(), seed=1, **FAST)
    c = r.controller()
    assert isinstance(c, fpid_core.FuzzyPID) and c.feedforward and c.error_frame == "global"
    assert np.array_equal(c.gains, r.x)
    sim = fpid_core.simulate(SHORT, c)
    assert sim.metrics["after_first_update"]["mse_path"] == pytest.approx(r.fun, rel=1e-12)
    # A controller object gives the structure too.
    r2 = tune(
        SHORT, controller=fpid_core.FuzzyPID(np.zeros(24), feedforward=True, error_frame="global"), seed=1, **FAST
    )
    same(r2, r)


# -- checkpoints and resume -----------------------------------------------------------------------------------


def test_resume_after_callback_stop_is_bit_identical(full, tmp_path):
    path = tmp_path / "run.json"
    head = tune(SHORT, seed=7, checkpoint=path, checkpoint_every=2, callback=lambda r: r.nit == 5, **FAST)
    assert head.message == "stopped by callback" and head.nit == 5
    # The final checkpoint: the run's one stage, stopped at generation 5.
    assert json.loads(path.read_text())["content"]["state"]["running"]["generation"] == 5
    same(tune(SHORT, seed=7, resume=path, **FAST), full)
    # Resuming the finished run returns the same result again.
    done = tmp_path / "done.json"
    tune(SHORT, seed=7, checkpoint=done, **FAST)
    same(tune(SHORT, seed=7, resume=done, **FAST), full)


def test_resume_after_a_crash_from_the_last_periodic_checkpoint(full, tmp_path):
    path = tmp_path / "run.json"

    def crash(r):
        if r.nit == 5:
            raise RuntimeError("power cut")

    with pytest.raises(RuntimeError, match="power cut"):
        tune(SHORT, seed=7, checkpoint=path, checkpoint_every=2, callback=crash, **FAST)
    assert json.loads(path.read_text())["content"]["state"]["running"]["generation"] == 4
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.json"]  # no temporary file left
    resumed = tune(SHORT, seed=7, resume=path, checkpoint=path, threads=1, **FAST)
    same(resumed, full)
    assert resumed.elapsed > 0


def test_pso_resume_is_bit_identical(tmp_path):
    ref = tune(SHORT, optimizer="pso", seed=4, **FAST)
    path = tmp_path / "pso.json"
    tune(SHORT, optimizer="pso", seed=4, checkpoint=path, callback=lambda r: r.nit == 3, **FAST)
    same(tune(SHORT, optimizer="pso", seed=4, resume=path, **FAST), ref)


def test_ctrl_c_returns_the_best_so_far_and_checkpoints(full, tmp_path):
    path = tmp_path / "run.json"

    def press_ctrl_c(r):
        if r.nit == 3:
            _thread.interrupt_main()  # delivered as KeyboardInterrupt in the main thread, during the run

    r = tune(SHORT, seed=7, checkpoint=path, checkpoint_every=100, callback=press_ctrl_c, **FAST)
    assert r.message == "interrupted" and not r.success
    assert r.nit == 3 and r.nfev == 18
    assert np.array_equal(r.history, full.history[:3])
    assert r.fun == r.history[-1] and PopulationCost(SHORT)(r.x[None])[0] == r.fun
    same(tune(SHORT, seed=7, resume=path, **FAST), full)


def test_bad_checkpoints_raise_clear_errors(full, tmp_path):
    path = tmp_path / "run.json"
    tune(SHORT, seed=7, checkpoint=path, callback=lambda r: r.nit == 4, **FAST)
    text = path.read_text()

    truncated = tmp_path / "truncated.json"
    truncated.write_text(text[: len(text) // 2])
    with pytest.raises(ValueError, match="corrupt: not valid JSON"):
        tune(SHORT, seed=7, resume=truncated, **FAST)

    edited = tmp_path / "edited.json"
    doc = json.loads(text)
    running = doc["content"]["state"]["running"]  # the one stage, stopped at generation 4
    running["x"][0][0] = 0.5 * running["x"][0][0]
    edited.write_text(json.dumps(doc))
    with pytest.raises(ValueError, match="does not match its checksum"):
        tune(SHORT, seed=7, resume=edited, **FAST)

    with pytest.raises(ValueError, match=r"other settings: optimizer\.generations: checkpoint 8, now 9"):
        tune(SHORT, seed=7, resume=path, **{**FAST, "generations": 9})
    with pytest.raises(ValueError, match="seed: checkpoint 7, now 8"):
        tune(SHORT, seed=8, resume=path, **FAST)
    with pytest.raises(ValueError, match="scenarios"):
        tune(infinity(duration=5.0), seed=7, resume=path, **FAST)
    with pytest.raises(ValueError, match="bounds"):
        tune(SHORT, seed=7, resume=path, bounds={"Ke": (0, 4)}, **FAST)

    saved = tmp_path / "result.json"
    full.save(saved)
    with pytest.raises(ValueError, match="is a saved result, not a checkpoint"):
        tune(SHORT, seed=7, resume=saved, **FAST)
    with pytest.raises(FileNotFoundError):
        tune(SHORT, seed=7, resume=tmp_path / "missing.json", **FAST)


def test_checkpoint_of_another_version_is_refused(tmp_path, monkeypatch):
    path = tmp_path / "run.json"
    tune(SHORT, seed=7, checkpoint=path, **FAST)
    monkeypatch.setattr("fpid_core._version.__version__", "99.0")
    with pytest.raises(ValueError, match=r"written by fpid .*; this is fpid 99\.0"):
        tune(SHORT, seed=7, resume=path, **FAST)


def test_internally_inconsistent_state_is_refused(tmp_path):
    # A checkpoint whose checksum is right but whose state does not fit the run (hand-made).
    path = tmp_path / "run.json"
    tune(SHORT, seed=7, checkpoint=path, callback=lambda r: r.nit == 4, **FAST)
    doc = json.loads(path.read_text())
    running = doc["content"]["state"]["running"]
    running["history"] = running["history"][:-1]
    container.write_container(path, container.CHECKPOINT_FORMAT, doc["content"])
    with pytest.raises(ValueError, match="resume state: 'history' has 3 values, expected 4"):
        tune(SHORT, seed=7, resume=path, **FAST)


# -- checkpoints of staged recipes -------------------------------------------------------------------------------

# The default recipe with 3 generations per stage: the fuzzy PID's run is Kanayama's law (firefly, then PSO), then
# the correction (firefly, then PSO): 12 generations, the callback's calls 1-3, 4-6, 7-9 and 10-12.
STAGED = dict(n=4, generations=3, seed=3, threads=1, progress=False, compare_baseline=False)


@pytest.fixture(scope="module")
def staged_full() -> TuneResult:
    return tune(SHORT, **STAGED)


def identical(a: TuneResult, b: TuneResult) -> None:
    same(a, b)
    assert a.settings == b.settings and a.message == b.message


def interrupt_at(call: int):
    calls = []

    def callback(intermediate):
        calls.append(intermediate.nit)
        if len(calls) == call:
            raise KeyboardInterrupt  # what a Ctrl-C during the generation does

    return callback


@pytest.mark.parametrize("call, search, finished", [
    (2, "law", 0), (5, "law", 1),                # the Kanayama base's firefly, then its PSO polish
    (8, "correction", 0), (11, "correction", 1),  # the fuzzy correction's firefly, then its PSO polish
])
def test_default_recipe_interrupted_in_any_stage_resumes_bit_identically(staged_full, tmp_path, call, search,
                                                                          finished):
    assert staged_full.recipe.name == "default" and staged_full.nit == 6 and "kanayama_base_tuning" in staged_full.settings
    path = tmp_path / "run.json"
    head = tune(SHORT, checkpoint=path, checkpoint_every=100, callback=interrupt_at(call), **STAGED)
    assert head.message == "interrupted"
    content = json.loads(path.read_text())["content"]
    # The checkpoint says which search and stage was running, and where that stage's optimizer stood.
    assert ("kanayama_base" in content) == (search == "correction")
    assert len(content["state"]["finished"]) == finished
    assert content["state"]["running"]["generation"] == 2
    identical(tune(SHORT, resume=path, checkpoint=path, **STAGED), staged_full)
    # The finished run's checkpoint holds every stage: resuming it searches nothing and returns the same.
    assert json.loads(path.read_text())["content"]["state"]["running"] is None
    identical(tune(SHORT, resume=path, **STAGED), staged_full)


@pytest.mark.parametrize("call", [3, 9])  # the last generation of the law's firefly, of the correction's
def test_a_ctrl_c_at_a_stages_last_generation_stops_the_run(staged_full, tmp_path, call):
    # The stage is complete when the interrupt comes, but the run must still end there: not the next stage.
    path = tmp_path / "run.json"
    seen = []

    def callback(intermediate):
        seen.append(intermediate.nit)
        if len(seen) == call:
            raise KeyboardInterrupt

    head = tune(SHORT, checkpoint=path, checkpoint_every=100, callback=callback, **STAGED)
    assert head.message == "interrupted" and len(seen) == call
    identical(tune(SHORT, resume=path, checkpoint=path, **STAGED), staged_full)


def test_staged_run_resumes_from_the_last_periodic_checkpoint_and_after_a_callback_stop(tmp_path):
    # Kanayama's law on the default recipe: one search of two stages, 3 generations each.
    full = tune(SHORT, "kanayama", **STAGED)
    path = tmp_path / "run.json"

    calls = []

    def crash(intermediate):
        calls.append(intermediate.nit)
        if len(calls) == 5:  # the PSO polish's second generation
            raise RuntimeError("power cut")

    with pytest.raises(RuntimeError, match="power cut"):
        tune(SHORT, "kanayama", checkpoint=path, checkpoint_every=1, callback=crash, **STAGED)
    state = json.loads(path.read_text())["content"]["state"]
    assert len(state["finished"]) == 1 and state["running"]["generation"] == 2  # written before the callback ran
    identical(tune(SHORT, "kanayama", resume=path, **STAGED), full)

    stopped = tune(SHORT, "kanayama", checkpoint=path, callback=lambda r: r.nit == 2, **STAGED)
    assert stopped.message == "stopped by callback" and stopped.nit == 2
    identical(tune(SHORT, "kanayama", resume=path, **STAGED), full)


def test_a_resumed_staged_run_interrupted_again_reports_as_the_uninterrupted_one(tmp_path):
    full = tune(SHORT, "kanayama", **STAGED)
    path = tmp_path / "run.json"
    tune(SHORT, "kanayama", checkpoint=path, checkpoint_every=1, callback=interrupt_at(2), **STAGED)
    # Resumed in the firefly's third generation, interrupted in the PSO polish's second.
    again = tune(SHORT, "kanayama", resume=path, checkpoint=path, checkpoint_every=1, callback=interrupt_at(3),
                 **STAGED)
    assert again.message == "interrupted" and (again.nit, again.nfev) == (5, 20)
    assert np.array_equal(again.history, full.history[:5]) and again.fun == again.history[-1]
    assert again.cost(threads=1)(again.x[None])[0] == again.fun
    identical(tune(SHORT, "kanayama", resume=path, **STAGED), full)


def test_a_callback_stop_while_the_law_is_tuned_stops_the_run(staged_full, tmp_path):
    path = tmp_path / "run.json"
    law = tune(SHORT, checkpoint=path, callback=lambda r: r.nit == 2, **STAGED)
    # The law's own result, as for a Ctrl-C: the correction would have started from it.
    assert law.message == "stopped by callback" and law.settings["controller"]["kind"] == "kanayama"
    identical(tune(SHORT, resume=path, **STAGED), staged_full)


def test_staged_checkpoints_of_another_run_are_refused(tmp_path, monkeypatch):
    path = tmp_path / "run.json"
    tune(SHORT, checkpoint=path, callback=interrupt_at(8), **STAGED)  # in the correction's firefly
    with pytest.raises(ValueError, match="other settings: .*seed: checkpoint 3, now 4"):  # and its drawn scenarios
        tune(SHORT, resume=path, **{**STAGED, "seed": 4})
    with pytest.raises(ValueError, match=r"other settings: .*recipe\.stages differs"):
        tune(SHORT, resume=path, **{**STAGED, "generations": 4})
    with pytest.raises(ValueError, match=r"other settings: .*recipe\.name: checkpoint 'default', now 'protocol'"):
        tune(SHORT, resume=path, recipe="protocol", **STAGED)
    with pytest.raises(ValueError, match="scenarios"):
        tune(infinity(duration=5.0), resume=path, **STAGED)
    literal = tmp_path / "literal.json"
    tune(SHORT, checkpoint=literal, **{**STAGED, "recipe": "literal"})
    with pytest.raises(ValueError, match="other settings"):
        tune(SHORT, resume=literal, **STAGED)
    monkeypatch.setattr("fpid_core._version.__version__", "99.0")
    with pytest.raises(ValueError, match=r"written by fpid .*; this is fpid 99\.0"):
        tune(SHORT, resume=path, **STAGED)


# -- saved results ------------------------------------------------------------------------------------------------


def test_json_round_trip_and_rerun(full, tmp_path):
    path = full.save(tmp_path / "result.json")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["result.json"]
    back = load_result(path)
    same(back, full)
    assert back.settings == full.settings
    assert (back.seed, back.version, back.message, back.elapsed) == (
        full.seed,
        fpid_core.__version__,
        full.message,
        full.elapsed,
    )
    assert back.gains == dict(zip(FUZZY_PID_GAIN_NAMES, full.x))
    assert np.array_equal(back.controller().gains, full.x)
    assert back.cost()(back.x[None])[0] == full.fun
    same(back.rerun(progress=False), full)
    with pytest.raises(ValueError, match="not an fpid tuning file"):
        (tmp_path / "other.json").write_text('{"a": 1}')
        load_result(tmp_path / "other.json")


def test_non_finite_costs_survive_json(tmp_path):
    # Unstable gains diverge: +inf costs (an infinite divergence cost; the literal recipe's is 1e3) must
    # round-trip through strict JSON.
    bad = tune(SHORT, controller="kanayama", bounds=[(1e3, 2e3), (1e5, 2e5), (1e3, 2e3)], seed=0,
               divergence_cost=math.inf, **FAST)
    assert math.isinf(bad.fun)
    text = bad.save(tmp_path / "r.json").read_text()
    assert '"inf"' in text and "NaN" not in text and "Infinity" not in text
    json.loads(text, parse_constant=lambda c: pytest.fail(f"non-standard JSON constant {c}"))
    back = load_result(tmp_path / "r.json")
    assert math.isinf(back.fun) and np.all(np.isinf(back.history))
    assert back.settings["cost"]["divergence_cost"] == "inf"  # stored form; rerun decodes it
    same(back.rerun(progress=False), bad)


def test_save_is_atomic(full, tmp_path, monkeypatch):
    path = tmp_path / "result.json"
    path.write_text("old")

    def fail(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", fail)
    with pytest.raises(OSError, match="disk full"):
        full.save(path)
    assert path.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["result.json"]


# -- progress bar -----------------------------------------------------------------------------------------------------


def test_progress_bar_on_stderr(capsys):
    r = tune(SHORT, seed=1, recipe="literal", n=4, generations=3, compare_baseline=False, progress=True)
    err = capsys.readouterr().err
    last = err.rsplit("\r", 1)[-1]  # the line as the run left it
    assert last.startswith("tune 100%|") and "| 3/3 gen [" in last
    assert f"12 evals, best {r.fun:.4g} (maximum number of generations reached)]" in last
    assert err.endswith("]\n") and err.count("\n") == 1
    tune(SHORT, seed=1, recipe="literal", n=4, generations=3, compare_baseline=False, progress=False)
    tune(SHORT, seed=1, recipe="literal", n=4, generations=3, compare_baseline=False)  # stderr is no terminal here
    assert capsys.readouterr().err == ""


# -- validation -----------------------------------------------------------------------------------------------------


def test_default_bounds_are_the_documented_ones():
    b = default_bounds("fuzzy_pid").reshape(6, 4, 2)
    assert np.all(b[:, 0] == (0, 5)) and np.all(b[:, 1] == (0, 1))
    assert np.all(b[:, 2] == (-5, 5)) and np.all(b[:, 3] == (-5, 5))
    # PID: the image of the fuzzy box under Kp = beta Ke + alpha Kd, Ki = alpha Ke, Kd = beta Kd.
    corners = np.array(np.meshgrid([0, 5], [0, 1], [-5, 5], [-5, 5])).reshape(4, -1)
    ke, kd, al, be = corners
    p = default_bounds("pid").reshape(6, 3, 2)[0]
    assert p[0, 1] == np.max(be * ke + al * kd) and p[1, 1] == np.max(al * ke) and p[2, 1] == np.max(be * kd)
    assert np.array_equal(p[:, 0], -p[:, 1])
    k = default_bounds("kanayama", fpid_core.Robot(dt=0.5))
    assert k[0, 1] == 4.0 and np.all(k[:, 0] == 0)


def test_bounds_validation():
    with pytest.raises(ValueError, match=r"bounds for alpha_x_L must satisfy lower < upper, got \(1.0, 1.0\)"):
        tune(SHORT, bounds={"alpha_x_L": (1, 1)}, **FAST)
    with pytest.raises(ValueError, match="bounds for Ke_x_L must be finite"):
        tune(SHORT, bounds={"Ke_x_L": (0, np.inf)}, **FAST)
    b = default_bounds("fuzzy_pid")
    b[5] = (2, 1)
    with pytest.raises(ValueError, match="bounds for Kd_x_R must satisfy lower < upper"):
        tune(SHORT, bounds=b, **FAST)
    with pytest.raises(ValueError, match=r"bounds must have shape \(24, 2\) for controller 'fuzzy_pid'.*\(18, 2\)"):
        tune(SHORT, bounds=np.ones((18, 2)) * (0, 1), **FAST)
    with pytest.raises(ValueError, match=r"bounds must have shape \(3, 2\) for controller 'kanayama'"):
        tune(SHORT, controller="kanayama", bounds=[(0, 1)] * 4, **FAST)
    with pytest.raises(ValueError, match="unknown gain 'Kp_x_L'"):
        tune(SHORT, bounds={"Kp_x_L": (0, 1)}, **FAST)
    with pytest.raises(TypeError, match="bounds"):
        tune(SHORT, bounds="wide", **FAST)
    with pytest.raises(ValueError, match=r"bounds\['Ke'\] must be a pair"):
        tune(SHORT, bounds={"Ke": (0, 1, 2)}, **FAST)


def test_dict_bounds_by_kind_and_name():
    b = resolve_bounds(
        {"Ke": (0, 2), "Ke_y_R": (0, 3), "beta_theta_L": (-1, 1)}, "fuzzy_pid", fpid_core.Robot()
    )
    names = FUZZY_PID_GAIN_NAMES
    assert all(tuple(b[i]) == ((0, 3) if n == "Ke_y_R" else (0, 2)) for i, n in enumerate(names) if n.startswith("Ke_"))
    assert tuple(b[names.index("beta_theta_L")]) == (-1, 1)
    assert tuple(b[names.index("beta_theta_R")]) == (-5, 5)
    r = tune(SHORT, bounds={"Ke": (0, 2)}, **FAST)
    assert np.all(r.x[0::4] <= 2)


def test_argument_validation():
    with pytest.raises(ValueError, match="controller must be one of"):
        tune(SHORT, controller="fuzzy")
    with pytest.raises(TypeError, match="controller must be one of"):
        tune(SHORT, controller=3)
    with pytest.raises(ValueError, match="optimizer must be one of"):
        tune(SHORT, optimizer="ga")
    with pytest.raises(TypeError, match="unknown option.*'swarm'.*firefly"):
        tune(SHORT, swarm=10)
    with pytest.raises(TypeError, match="unknown option.*'chi'"):
        tune(SHORT, optimizer="firefly", chi=0.7)
    with pytest.raises(TypeError, match="n must be an integer"):
        tune(SHORT, n=2.5)
    with pytest.raises(ValueError, match="n must be >= 2"):
        tune(SHORT, n=1)
    with pytest.raises(TypeError, match="alpha must be a real number"):
        tune(SHORT, alpha="0.5")
    with pytest.raises(TypeError, match="normalized_distance must be True or False"):
        tune(SHORT, normalized_distance=1)
    with pytest.raises(TypeError, match="progress must be"):
        tune(SHORT, progress="yes")
    with pytest.raises(ValueError, match="checkpoint_every must be >= 1"):
        tune(SHORT, checkpoint_every=0)
    with pytest.raises(TypeError, match="checkpoint must be a path"):
        tune(SHORT, checkpoint=3)
    with pytest.raises(ValueError, match="'kanayama' takes no options"):
        tune(SHORT, controller="kanayama", feedforward=True)
    with pytest.raises(ValueError, match="'pid' takes error_frame, feedforward, anti_windup"):
        tune(SHORT, controller="pid", fis=fpid_core.paper_flc())
    with pytest.raises(ValueError, match="error_frame must be one of"):
        tune(SHORT, error_frame="world")
    with pytest.raises(TypeError, match="feedforward must be True or False"):
        tune(SHORT, feedforward="on")
    with pytest.raises(ValueError, match="window must be one of"):
        tune(SHORT, window="all", **FAST)
    with pytest.raises(ValueError, match="threads"):
        tune(SHORT, threads=0, **FAST)
    with pytest.raises(TypeError, match="callback must be callable"):
        tune(SHORT, callback=1, **FAST)


# -- the optimizers' state underneath ---------------------------------------------------------------------------------


@pytest.mark.parametrize("optimizer", [firefly, pso])
def test_optimizer_state_resume(optimizer):
    kw = dict(n=7, generations=12, seed=11)
    box = [(-3, 3)] * 4
    whole = optimizer("ackley", box, **kw)
    seen = {}

    def stop(r):
        if r.nit == 5:
            seen["state"] = r.state
            return True

    head = optimizer("ackley", box, callback=stop, **kw)
    assert head.state["generation"] == 5 and seen["state"]["generation"] == 5
    assert np.array_equal(head.state["x"], seen["state"]["x"])
    for state in (seen["state"], head.state):
        tail = optimizer("ackley", box, resume=state, n=7, generations=12)  # seed=None: the state's
        assert np.array_equal(tail.x, whole.x) and np.array_equal(tail.history, whole.history)
        assert np.array_equal(tail.population, whole.population) and tail.seed == 11
    with pytest.raises(ValueError, match="other settings.*generations: state 12, now 13"):
        optimizer("ackley", box, resume=head.state, n=7, generations=13)
    with pytest.raises(ValueError, match="other settings.*upper"):
        optimizer("ackley", [(-3, 4)] * 4, resume=head.state, **kw)
    bare = {k: v for k, v in head.state.items() if k != "settings"}
    with pytest.raises(ValueError, match="resume state: population size 7, expected n = 8"):
        optimizer("ackley", box, resume=bare, n=8, generations=12)
    with pytest.raises(ValueError, match="resume state: missing 'x'"):
        optimizer("ackley", box, resume={k: v for k, v in bare.items() if k != "x"}, **kw)


def test_intermediate_state_is_only_readable_during_the_callback():
    kept = []
    firefly("sphere", [(-1, 1)] * 2, n=4, generations=3, seed=0, callback=lambda r: kept.append(r) and False)
    assert kept[0]["nit"] == 1 and "state" not in kept[0]
    with pytest.raises(ValueError, match="only be read during the callback"):
        _ = kept[0].state
