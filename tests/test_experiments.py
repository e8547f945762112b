"""The paper-experiment configuration and its runner (quick budgets only: never a full tuning here)."""

import copy
import json
import math

import numpy as np
import pytest

from fpid_core import FuzzyPID, PID, RECIPES, Robot, wheel_sine_disturbance, simulate, trajectories
from fpid_core._io import decode_nonfinite, dumps_envelope
from fpid_core.cli import main
from fpid_core.control import FUZZY_PID_GAIN_NAMES
from fpid_core.paper.experiments import DEFAULT, LITERAL, PAPER_TABLES, expand_gains, run_paper_experiments, validate_config

CASES = ("infinity", "star", "infinity_robust", "star_robust")
MSE_KEYS = ("mse_x", "mse_y", "mse_theta", "mse_path")


@pytest.fixture(scope="module")
def quick():
    return run_paper_experiments(quick=True, seed=3, threads=2)


def test_configs_validate_and_round_trip_through_json():
    for cfg in (DEFAULT, LITERAL):
        validate_config(cfg)
        again = json.loads(json.dumps(cfg))
        assert again == cfg
        validate_config(again)
    assert DEFAULT["setting"] == "best" and LITERAL["setting"] == "literal"


def test_configs_round_trip_through_toml():
    tomllib = pytest.importorskip("tomllib")
    # TOML has no null: the writer below turns None into "none", which the config accepts.

    def toml_value(v):
        if v is None:
            return '"none"'
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, str):
            return json.dumps(v)
        if isinstance(v, float):
            return repr(v)
        if isinstance(v, int):
            return str(v)
        if isinstance(v, list):
            return "[" + ", ".join(toml_value(x) for x in v) + "]"
        if isinstance(v, dict):
            return "{" + ", ".join(f"{json.dumps(k)} = {toml_value(x)}" for k, x in v.items()) + "}"
        raise TypeError(type(v))

    text = "\n".join(f"{json.dumps(k)} = {toml_value(v)}" for k, v in DEFAULT.items())
    back = tomllib.loads(text)
    validate_config(back)
    assert back["cases"]["infinity"]["disturbance"] == "none"
    assert back["settings"]["best"]["bounds"] == DEFAULT["settings"]["best"]["bounds"]


def test_config_holds_the_paper_cases_and_tables():
    cases = DEFAULT["cases"]
    assert cases["infinity"]["initial_pose"] == list(trajectories.NOMINAL_START["infinity"])
    assert cases["star_robust"]["initial_pose"] == list(trajectories.ROBUST_START["star"])
    assert cases["infinity"]["disturbance"] is None and cases["infinity_robust"]["disturbance"] == "wheel_sine"
    # Table 2's "MSE of path" is the sum of the three cells (docs/conventions.md, MSE of path).
    assert math.isclose(sum(PAPER_TABLES["infinity"]), 8.55e-6, rel_tol=2e-3)
    paper = LITERAL["settings"]["literal"]
    fa = paper["stages"][0]
    assert (fa["n"], fa["generations"], fa["alpha"], fa["beta_min"], fa["gamma"]) == (20, 1000, 0.5, 0.2, 1.0)
    assert fa["normalized_distance"] is False and paper["cost"]["scenarios"] == ["nominal"]
    assert set(DEFAULT["controllers"]) == {"fuzzy_pid", "fuzzy_pid_ff", "fuzzy_pid_coupled", "fuzzy_pid_kanayama", "kanayama", "pid",
                                           "pid_coupled"}
    assert DEFAULT["controllers"]["fuzzy_pid"]["feedforward"] is False
    assert DEFAULT["controllers"]["fuzzy_pid_ff"]["feedforward"] is True


@pytest.mark.parametrize(
    "path, value, needle",
    [
        (("setting",), "nope", "setting"),
        (("settings", "best", "stages", 0, "optimizer"), "cmaes", "optimizer"),
        (("settings", "best", "stages", 0, "n"), 0, ".n"),
        (("settings", "best", "cost", "cell_weighting"), "max", "cell_weighting"),
        (("settings", "best", "bounds", "fuzzy_pid", "x", "Ke"), [0.0, 1.0, "log"], "log bound"),
        (("settings", "literal", "bounds", "fuzzy_pid", "Ke"), [5.0, 0.0], "lo < hi"),
        (("cases", "star", "disturbance"), "wind", "disturbance"),
        (("settings", "best", "cost", "cell_weights", "moon"), [1.0, 1.0, 1.0], "cell_weights.moon"),
        (("settings", "best", "cost", "cell_weights", "star_robust"), [1.0, -1.0, 2.0], "weights >= 0"),
        (("settings", "best", "cost", "cell_weights", "star_robust"), [1.0, 2.0], "3 finite"),
        (("paths", "star", "robust"), "moon", "names no case"),
    ],
)
def test_validate_config_names_the_bad_entry(path, value, needle):
    cfg = copy.deepcopy(DEFAULT)
    node = cfg
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    with pytest.raises(ValueError, match=needle):
        validate_config(cfg)


def test_mirrored_fuzzy_gains_make_pure_speed_and_pure_turn_loops():
    # x loop only: both wheels get the same command (no turning); theta loop only: opposite commands.
    p = np.zeros(12)
    p[0:4] = [2.0, 0.1, 3.0, 1.5]
    g = expand_gains("fuzzy_pid", "mirrored", p)[0].reshape(6, 4)
    np.testing.assert_array_equal(g[0], g[1])
    assert g[0, 2] < 0 and g[0, 3] < 0  # FLC slope -1: negative alpha/beta push forward
    ctl = FuzzyPID(g.reshape(-1))
    ctl.reset(Robot())
    vl, vr = ctl.step((0.0, 0.0, 0.0), (0.05, 0.0, 0.0))  # reference ahead: e1 > 0
    assert vl == vr and vl > 0
    p = np.zeros(12)
    p[8:12] = [0.5, 0.05, 10.0, 2.0]
    g = expand_gains("fuzzy_pid", "mirrored", p)[0]
    ctl = FuzzyPID(g)
    ctl.reset(Robot())
    vl, vr = ctl.step((0.0, 0.0, 0.0), (0.0, 0.0, 0.3))  # heading error > 0: turn left
    assert vl == pytest.approx(-vr) and vl > 0
    # Paper wheel sign: theta grows with vL - vR, so this command reduces the heading error.
    assert Robot().step((0.0, 0.0, 0.0), vl, vr)[2] > 0


def test_mirrored_pid_gains_follow_the_same_signs():
    g = expand_gains("pid", "mirrored", np.arange(1.0, 10.0))[0].reshape(6, 3)
    np.testing.assert_array_equal(g[0], g[1])
    np.testing.assert_array_equal(g[2], -g[3])
    np.testing.assert_array_equal(g[4], -g[5])
    assert np.all(g[4] > 0)
    with pytest.raises(ValueError, match="9 columns"):
        expand_gains("pid", "mirrored", np.ones(12))


def test_quick_run_has_the_documented_shape(quick):
    assert set(quick["cases"]) == set(CASES)
    for case in CASES:
        assert set(quick["cases"][case]) == set(DEFAULT["controllers"])
        for ctl, per in quick["cases"][case].items():
            for w in ("after_first_update", "all_samples"):
                assert set(per[w]) == set(MSE_KEYS)
                if not per["diverged"]:
                    assert all(math.isfinite(per[w][k]) and per[w][k] >= 0 for k in MSE_KEYS)
                    assert per[w]["mse_path"] == pytest.approx(per[w]["mse_x"] + per[w]["mse_y"] + per[w]["mse_theta"])
            assert len(quick["beats"][case][ctl]) == 3
    for path in ("infinity", "star"):
        for ctl, t in quick["tuning"][path].items():
            n_gains = {"fuzzy_pid": 24, "fuzzy_pid_ff": 24, "fuzzy_pid_coupled": 24, "fuzzy_pid_kanayama": 24,
                       "kanayama": 3, "pid": 18, "pid_coupled": 18}[ctl]
            assert len(t["gains"]) == n_gains and all(math.isfinite(v) for v in t["gains"])
            h = np.asarray(t["history"])
            assert h.size > 0 and np.all(np.diff(h) <= 0) and h[-1] == pytest.approx(t["cost"])
            stages = DEFAULT["settings"]["best"]["quick_stages"]
            # A Kanayama base is tuned with the same budget first; the base alone is one more evaluation.
            based = "kanayama_base" in t
            assert t["nfev"] <= (2 if based else 1) * sum(s["n"] * s["generations"] for s in stages) + based
            assert based == (ctl == "fuzzy_pid_kanayama")
    assert quick["setting"]["name"] == "best" and quick["quick"] is True
    assert quick["timings"]["total_s"] >= 0
    json.dumps(quick)


def test_quick_run_evaluations_match_an_independent_simulation(quick):
    # The reported cells are the MSEs of a plain simulate() with the tuned gains.
    g = quick["tuning"]["star"]["pid"]["gains"]
    ref = trajectories.star()
    res = simulate(ref, PID(g), initial_pose=trajectories.ROBUST_START["star"], disturbance=wheel_sine_disturbance)
    got = quick["cases"]["star_robust"]["pid"]
    assert got["after_first_update"]["mse_x"] == res.metrics["after_first_update"]["mse_x"]
    assert got["all_samples"]["mse_theta"] == res.metrics["all_samples"]["mse_theta"]
    # And the tuned cost is the paper-ratio weighted sum over the nominal and the robust case, each cell
    # times its extra weight (the star's robust theta cell counts twice). A diverged scenario costs the
    # setting's divergence_cost instead.
    extra = quick["setting"]["cost"]["cell_weights"]
    assert extra["star_robust"] == [1.0, 1.0, 2.0]

    def term(case):
        cell = quick["cases"][case]["pid"]
        if cell["diverged"]:
            return quick["setting"]["cost"]["divergence_cost"]
        w = extra.get(case, [1.0, 1.0, 1.0])
        return sum(e * cell["after_first_update"][k] / p for k, p, e in zip(MSE_KEYS, PAPER_TABLES[case], w))

    expected = term("star") + term("star_robust")
    assert quick["tuning"]["star"]["pid"]["cost"] == pytest.approx(expected, rel=1e-9)


def test_quick_run_is_deterministic_for_a_seed(quick):
    again = run_paper_experiments(quick=True, seed=3, threads=1)
    other = run_paper_experiments(quick=True, seed=4, threads=2)
    for path in ("infinity", "star"):
        for ctl in DEFAULT["controllers"]:
            assert again["tuning"][path][ctl]["gains"] == quick["tuning"][path][ctl]["gains"]
            assert again["tuning"][path][ctl]["history"] == quick["tuning"][path][ctl]["history"]
    assert again["cases"] == quick["cases"]
    assert other["tuning"]["infinity"]["fuzzy_pid"]["gains"] != quick["tuning"]["infinity"]["fuzzy_pid"]["gains"]


def test_paper_setting_runs_quick_with_full_gains():
    res = run_paper_experiments(LITERAL, quick=True, seed=0)
    assert res["setting"]["name"] == "literal"
    g = np.asarray(res["tuning"]["infinity"]["fuzzy_pid"]["gains"])
    lo = np.array([0.0, 0.0, -5.0, -5.0] * 6)
    hi = np.array([5.0, 1.0, 5.0, 5.0] * 6)
    assert np.all(g >= lo) and np.all(g <= hi)
    assert set(res["tuning"]["infinity"]["fuzzy_pid"]["params"]) == set(FUZZY_PID_GAIN_NAMES)


def test_bad_arguments_raise():
    with pytest.raises(ValueError, match="seed"):
        run_paper_experiments(quick=True, seed=-1)
    cfg = copy.deepcopy(DEFAULT)
    cfg["setting"] = "missing"
    with pytest.raises(ValueError, match="setting"):
        run_paper_experiments(cfg, quick=True)


def test_the_settings_are_the_shipped_toml_files():
    from importlib import resources

    from fpid_core.paper import experiments

    from fpid_core._io import parse_toml

    for name in experiments.SETTINGS:
        text = resources.files("fpid_core.paper").joinpath(f"settings/{name}.toml").read_text()
        shipped = parse_toml(text, name)
        ours = DEFAULT["settings"][name]
        # A file naming a recipe ("literal") gives what is the paper's own; the recipe fills in its search.
        recipe = RECIPES[shipped["recipe"]] if "recipe" in shipped else None
        stages = shipped["stages"] if recipe is None else [dict(st) for st in recipe.stages]
        assert ours["stages"] == stages and ours["quick_stages"] == shipped["quick_stages"]
        assert {k: v for k, v in ours["cost"].items() if k in shipped["cost"]} == shipped["cost"]
        if recipe is not None:
            assert ours["bounds"] == recipe.bounds and ours["cost"]["divergence_cost"] == recipe.divergence_cost
        assert ours["description"] == shipped["description"]


def test_a_setting_naming_a_recipe_does_not_give_its_search_again():
    from fpid_core.paper import experiments

    with pytest.raises(ValueError, match=r"^x.toml: bounds, cost.runaway_bound come from recipe 'literal'; a "
                                         r"setting naming a recipe does not give them$"):
        experiments._with_recipe({"recipe": "literal", "bounds": {}, "cost": {"runaway_bound": 1.0}}, "x.toml")


def test_an_unknown_setting_key_is_named_with_the_closest_known_one():
    cfg = copy.deepcopy(DEFAULT)
    cfg["settings"]["best"]["cost"]["windw"] = "paper"
    with pytest.raises(ValueError, match=r"^config: \[settings\.best\.cost\] windw: unknown key \(did you mean 'window'\?\)$"):
        validate_config(cfg)
    cfg = copy.deepcopy(DEFAULT)
    cfg["settings"]["literal"]["stage"] = []
    with pytest.raises(ValueError, match=r"^config: \[settings\.literal\] stage: unknown key \(did you mean 'stages'\?\)$"):
        validate_config(cfg)


def test_fpid_reproduce_literal_writes_figures_and_fpid_verify_reads_it(tmp_path, capsys):
    # The literal setting tunes a Kanayama base for its correction; the figures and verify re-simulate on it
    # (they once took the spec's "tuned" as gains and failed after the tuning).
    out = tmp_path / "lit"
    assert main(["reproduce", "--setting", "literal", "--quick", "--out", str(out)]) == 0
    assert (out / "figures" / "infinity_path.png").is_file() and (out / "figures" / "star_robust_path.png").is_file()
    capsys.readouterr()
    assert main(["verify", str(out / "results.json")]) == 0
    assert "re-simulates bit for bit (the literal setting, 14 tunings)" in capsys.readouterr().out
    stored = decode_nonfinite(json.loads((out / "results.json").read_text()))
    assert set(stored["metadata"]["kanayama_base"]["star"]) == {"fuzzy_pid_kanayama"}

    def verdict(edit):
        data = copy.deepcopy(stored)
        edit(data)
        path = tmp_path / "edited.json"
        path.write_text(dumps_envelope(data["schema"], data))  # sealed again: re-simulation finds it
        assert main(["verify", str(path)]) == 1
        return capsys.readouterr().err

    def halve(data):
        data["cases"]["star_robust"]["kanayama"]["after_first_update"]["mse_y"] *= 0.5

    assert "star kanayama, case star_robust, after_first_update mse_y" in verdict(halve)
    assert "no Kanayama base for infinity fuzzy_pid_kanayama" in verdict(
        lambda d: d["metadata"]["kanayama_base"].pop("infinity"))
    # Results without stored gains (report.write_results of one's own cases) have only their checksum to check.
    bare = copy.deepcopy(stored)
    bare["metadata"].pop("gains")
    (tmp_path / "bare.json").write_text(dumps_envelope(bare["schema"], bare))
    assert main(["verify", str(tmp_path / "bare.json")]) == 0
    assert "a fpid-results/2 file, intact (its checksum)" in capsys.readouterr().out


def test_tune_path_is_a_tuning_of_the_tuning_stage_and_its_result_reevaluates():
    # One tuning path: the paper's runner returns the TuneResult tune() returns, whose stored settings rebuild
    # its cost (each case weighed by its own cells) to the bit, and which says why tune() cannot repeat it.
    from fpid_core import TuneResult
    from fpid_core.paper.experiments import tune_path, tuning_record

    setting = DEFAULT["settings"][DEFAULT["setting"]]
    stages = setting["quick_stages"]
    res = tune_path(DEFAULT, setting, "star", DEFAULT["controllers"]["fuzzy_pid_kanayama"], stages,
                    [11, 12][: len(stages)], 1)
    assert isinstance(res, TuneResult)
    assert res.cost(1)(res.x[None])[0] == res.fun
    weights = [tuple(r["cell_weights"]) for r in res.settings["scenarios"]]
    assert weights[0] == tuple(1.0 / v for v in PAPER_TABLES["star"])  # paper_ratio: the nominal case's cells
    assert weights[1] == tuple(w / v for w, v in zip((1.0, 1.0, 2.0), PAPER_TABLES["star_robust"]))
    assert [st["seed"] for st in res.stages] == [11, 12][: len(stages)]
    record = tuning_record(res)
    assert record["correction"]["correction"] in ("kept", "dropped")
    assert record["nfev"] == res.nfev and len(record["kanayama_base"]) == 3
    assert set(record["params"]) == set(res.settings["search"]["names"])
    with pytest.raises(ValueError, match="own cell_weights and smoothness and seeds per stage .*fpid reproduce"):
        res.rerun()
