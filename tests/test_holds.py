"""A controller that holds: anti-windup, lateral coupling, randomised training conditions and the convergence
diagnostic, through the Python API, the records, the TOML configuration and the generated C.

The closed-loop checks tune on a path of the hidden-from-design set of tests/test_recipe.py (a Lissajous
curve) and judge on perturbations the randomised family does not contain exactly (a start 12 cm to the right
turned 0.4 rad, one sample of delay with a radius mismatch, a wheel disturbance of 0.06 m/s at 1.1 rad/s),
against Kanayama's law tuned by the same recipe on the same robot.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import fpid_core
from fpid_core import codegen
from fpid_core import FuzzyPID, Kanayama, PID, Robot, load_result, tune
from fpid_core.recipes import RECIPES
from fpid_core.rollout import halving_time
from fpid_core.trajectories import from_waypoints, line, lissajous
from fpid_core.tuning.conditions import Conditions, draw_records
from fpid_core.tuning import records
from fpid_core.tuning.records import scenario_records

ROBOT = Robot(wheel_speed_limit=1.0, wheel_accel_limit=2.0)
PATH = lissajous(1.0, 0.8, 1.0 / 30.0, 1.0 / 20.0, phase=math.pi / 4, duration=30.0)


# -- options, checked ----------------------------------------------------------------------------------------------


@pytest.mark.parametrize("cls, n", [(FuzzyPID, 24), (PID, 18)])
def test_bad_loop_options_are_refused_naming_the_key(cls, n):
    with pytest.raises(ValueError, match="anti_windup must be one of none, clamping, back_calculation; got 'clip'"):
        cls(np.zeros(n), anti_windup="clip")
    with pytest.raises(ValueError, match="lateral_gain must be >= 0.0, got -1.0"):
        cls(np.zeros(n), lateral_gain=-1.0)
    with pytest.raises(ValueError, match="tracking_time must be > 0, got 0.0"):
        cls(np.zeros(n), tracking_time=0.0)
    with pytest.raises(ValueError, match="lateral_gain must be finite"):
        cls(np.zeros(n), lateral_gain=math.inf)
    c = cls(np.zeros(n), anti_windup="back_calculation", tracking_time=0.5, lateral_gain=2.0)
    assert (c.anti_windup, c.tracking_time, c.lateral_gain) == ("back_calculation", 0.5, 2.0)
    assert c.with_gains(np.ones(n)).structure == c.structure
    assert "anti_windup='back_calculation' lateral_gain=2.0" in repr(c)


@pytest.mark.parametrize("cls, n", [(FuzzyPID, 24), (PID, 18)])
def test_a_kanayama_base_with_the_blocks_at_zero_is_kanayamas_law(cls, n):
    start = (PATH.x[0], PATH.y[0] - 0.1, PATH.theta[0] + 0.4)
    law = fpid_core.simulate(PATH, Kanayama(1.5, 30.0, 4.0), ROBOT, initial_pose=start)
    based = cls(np.zeros(n), feedforward=True, anti_windup="clamping", kanayama_base=(1.5, 30.0, 4.0))
    assert based.kanayama_base == (1.5, 30.0, 4.0) and based.with_gains(np.ones(n)).structure == based.structure
    assert "kanayama_base=(1.5, 30.0, 4.0)" in repr(based)
    got = fpid_core.simulate(PATH, based, ROBOT, initial_pose=start)
    assert np.array_equal(got.pose, law.pose) and np.array_equal(got.commanded, law.commanded)
    # The record a result saves carries the base, and builds the same controller back.
    rec = records.controller_settings(based, {})
    assert rec["kanayama_base"] == (1.5, 30.0, 4.0)
    again = records.build_controller(json.loads(json.dumps(rec)), np.zeros(n))
    assert again.structure == based.structure


@pytest.mark.parametrize("value, error, message", [
    ((1.0, 2.0), ValueError, r"kanayama_base must be None or 3 gains \(kx, ky, ktheta\); got \(1.0, 2.0\)"),
    ("tuned", ValueError, r"kanayama_base must be None or 3 gains"),
    ((1.0, -2.0, 3.0), ValueError, r"kanayama_base ky must be >= 0.0, got -2.0"),
    ((1.0, math.nan, 3.0), ValueError, r"kanayama_base ky must be finite, got nan"),
    ((1.0, "2", 3.0), TypeError, r"kanayama_base ky must be a real number, got str '2'"),
])
def test_bad_kanayama_bases_are_refused_naming_the_gain(value, error, message):
    with pytest.raises(error, match=message):
        FuzzyPID(np.zeros(24), feedforward=True, kanayama_base=value)


def test_the_correction_gate_keeps_only_what_beats_the_law_on_training_and_fresh_conditions():
    from fpid_core.tuning.correction import gated, validation_records

    # Costs of gain rows: the law alone (zeros) costs 1 in training and 1 on validation.
    def cost_of(at_gains):
        return lambda rows: np.array([1.0 if not np.any(r) else at_gains for r in rows])

    gains = np.full(24, 0.5)
    kept = gated(cost_of(0.5), gains, 0.5, cost_of(0.8))
    assert np.array_equal(kept[0], gains) and kept[1] == 0.5 and kept[2]["correction"] == "kept"
    learned = gated(cost_of(0.5), gains, 0.5, cost_of(1.2))  # better in training, worse on fresh scenarios
    assert not learned[0].any() and learned[1] == 1.0 and learned[2] == {
        "alone": 1.0, "validation_alone": 1.0, "validation": 1.2, "correction": "dropped"}
    failed = gated(cost_of(1.5), gains, 1.5)  # a search that did not even match its base
    assert not failed[0].any() and failed[2] == {"alone": 1.0, "correction": "dropped"}
    # The fresh scenarios are the family's, drawn apart from the training ones.
    family = Conditions.of({**RECIPES["default"].conditions.to_record(), "validation": 3})
    nominal = scenario_records(PATH, None, None)[0]
    fresh = validation_records(family, nominal, ROBOT, 0)
    trained = draw_records(family, nominal, ROBOT, 0)
    assert len(fresh) == 3 and len(trained) == family.n
    assert not any(np.array_equal(f["initial_pose"], t["initial_pose"]) for f in fresh for t in trained)


def test_the_holding_scenarios_draw_one_kind_of_condition_each_over_the_whole_path():
    from fpid_core.tuning.conditions import FACTORS
    from fpid_core.tuning.correction import holding_records

    family = Conditions.of({**RECIPES["default"].conditions.to_record(), "holding": 2})
    nominal = scenario_records(PATH, None, None)[0]
    drawn = holding_records(family, nominal, ROBOT, 0)
    assert list(drawn) == list(FACTORS) and all(len(recs) == 2 for recs in drawn.values())
    for kind, recs in drawn.items():
        for r in recs:
            rob = r["robot"]
            assert len(r["reference"]["t"]) == len(PATH.t)  # the whole path: a drift shows after the transient
            assert (r["initial_pose"] != np.asarray(nominal["initial_pose"])).any() == (kind == "start offset")
            assert (r["disturbance"] is not None) == (kind == "wheel disturbance")
            assert rob["delay_steps"] == 0 or kind == "delay"  # (a delay drawn in [0, 2] may be 0 too)
            assert (tuple(rob["radius_scale"]) != (1.0, 1.0)) == (kind == "mismatch and slip")
    assert max(r["robot"]["delay_steps"] for r in drawn["delay"]) > 0
    again = holding_records(family, nominal, ROBOT, 0)["start offset"][0]["initial_pose"]
    assert np.array_equal(drawn["start offset"][0]["initial_pose"], again)  # seeded
    with pytest.raises(ValueError, match=r"kind must be one of start offset, .*, got 'noise'"):
        family.factor("noise")


def test_the_gate_drops_a_correction_that_holds_worse_after_any_kind_of_condition():
    from fpid_core.tuning.correction import HOLD_RATIO, HOLD_SLACK, gated

    def cost_of(at_gains):
        return lambda rows: np.array([1.0 if not np.any(r) else at_gains for r in rows])

    def hold_of(worse):  # the law holds to 2 mm after every kind; the correction to 1 mm, except `worse`
        return lambda g: {k: (0.002 if not np.any(g) else (HOLD_RATIO * 0.002 + HOLD_SLACK) * (1 + 1e-9)
                              if k == worse else 0.001) for k in ("start offset", "delay")}

    gains = np.full(24, 0.5)
    kept = gated(cost_of(0.5), gains, 0.5, cost_of(0.8), hold_of(None))
    assert kept[2]["correction"] == "kept"
    assert kept[2]["holding"] == {"start offset": {"alone": 0.002, "correction": 0.001},
                                  "delay": {"alone": 0.002, "correction": 0.001}}
    drifting = gated(cost_of(0.5), gains, 0.5, cost_of(0.8), hold_of("start offset"))
    assert drifting[2]["correction"] == "dropped" and not drifting[0].any() and drifting[1] == 1.0
    # A correction already dropped by its costs is not simulated.
    assert "holding" not in gated(cost_of(0.5), gains, 0.5, cost_of(1.2), hold_of(None))[2]


def test_a_lost_run_never_holds():
    from fpid_core.tuning.correction import late_position_error

    sim = fpid_core.simulate(PATH, fpid_core.Kanayama(), ROBOT)
    assert late_position_error(sim) == pytest.approx(
        math.sqrt(np.mean(np.sum(sim.error[len(sim.t) // 2:, :2] ** 2, axis=1))), rel=1e-15)
    far = (PATH.x[0] + 2.0, PATH.y[0], PATH.theta[0])
    lost = fpid_core.simulate(PATH, fpid_core.Kanayama(), ROBOT, initial_pose=far)
    assert lost.lost and late_position_error(lost) == math.inf


def test_a_kanayama_base_needs_feedforward():
    with pytest.raises(ValueError, match=r"kanayama_base needs feedforward=True"):
        PID(np.zeros(18), kanayama_base=(1.0, 2.0, 3.0))


@pytest.mark.parametrize("changes, message", [
    ({"lateral": [0.1, -0.1]}, r"conditions.lateral is empty: low 0.1 > high -0.1"),
    ({"disturbance_amplitude": [-0.1, 0.1]}, r"conditions.disturbance_amplitude must lie at or above 0.0"),
    ({"disturbance_frequency": [0.0, 1.0]}, r"conditions.disturbance_frequency must lie above 0.0"),
    ({"slip": [0.0, 1.0]}, r"conditions.slip must lie below 1.0"),
    ({"delay_steps": [0, 1.5]}, r"conditions.delay_steps must be whole numbers"),
    ({"delay_steps": [0, 10**6]}, r"conditions.delay_steps must lie at or below 50"),
    ({"heading": [-4.0, 0.0]}, r"conditions.heading must lie at or above -3.14"),
    ({"radius_scale": [0.0, 1.0]}, r"conditions.radius_scale must lie above 0.0"),
    ({"n": -1}, r"conditions.n must be a whole number >= 0, got -1"),
    ({"validation": 2.5}, r"conditions.validation must be a whole number >= 0, got 2.5"),
    ({"holding": -1}, r"conditions.holding must be a whole number >= 0, got -1"),
    ({"weight": -0.5}, r"conditions.weight must be >= 0.0, got -0.5"),
    ({"duration": 0.0}, r"conditions.duration must be > 0"),
    ({"lateral": "wide"}, r"conditions.lateral must be a range \[low, high\], got 'wide'"),
    ({"latral": [0, 1]}, r"conditions\.latral: unknown key \(did you mean 'lateral'\?\)"),
])
def test_a_bad_family_is_refused_naming_the_key_and_the_value(changes, message):
    with pytest.raises(ValueError, match=message):
        Conditions.of({"n": 2, **changes})


def test_a_family_beyond_the_robots_limit_is_refused():
    family = Conditions(n=1, disturbance_amplitude=(0.0, 1.5))
    with pytest.raises(ValueError, match=r"disturbance_amplitude must stay below the robot's wheel_speed_limit 1.0"):
        tune(PATH, recipe=RECIPES["default"].replace(conditions=family), robot=ROBOT, progress=False)


def test_draws_are_seeded_and_stay_in_their_ranges():
    family = RECIPES["default"].conditions
    base = scenario_records(PATH, None, None)[0]
    a, b = draw_records(family, base, ROBOT, 7), draw_records(family, base, ROBOT, 7)
    c = draw_records(family, base, ROBOT, 8)
    assert len(a) == family.n
    for ra, rb in zip(a, b):
        assert np.array_equal(ra["initial_pose"], rb["initial_pose"]) and ra["robot"] == rb["robot"]
        assert np.array_equal(ra["disturbance"], rb["disturbance"])
    assert not np.array_equal(a[0]["initial_pose"], c[0]["initial_pose"])
    for r in a:
        assert r["reference"]["t"].size == round(family.duration / ROBOT.dt) + 1
        assert r["weight"] == family.weight
        rob = r["robot"]
        assert family.delay_steps[0] <= rob["delay_steps"] <= family.delay_steps[1]
        assert rob["wheel_speed_limit"] == ROBOT.wheel_speed_limit  # the limits stay the robot's
        assert np.max(np.abs(r["disturbance"])) <= family.disturbance_amplitude[1]
        # The start is within the lateral and along ranges of the path's first pose.
        x0, y0, th0 = base["initial_pose"]
        dx, dy = r["initial_pose"][0] - x0, r["initial_pose"][1] - y0
        assert abs(-math.sin(th0) * dx + math.cos(th0) * dy) <= family.lateral[1] + 1e-12
        assert abs(math.cos(th0) * dx + math.sin(th0) * dy) <= family.along[1] + 1e-12


def test_a_scenario_runs_on_its_own_robot_in_the_population_cost():
    delayed = Robot(delay_steps=2, radius_scale=(1.03, 0.98))
    g = fpid_core.Kanayama(5.0, 40.0, 10.0)
    cost = fpid_core.PopulationCost([fpid_core.Scenario(PATH, robot=delayed)], Robot(), controller=g)
    sim = fpid_core.simulate(PATH, g, delayed)
    assert cost(g.gains[None], threads=1)[0] == sim.metrics["after_first_update"]["mse_path"]
    with pytest.raises(TypeError, match="scenario robot must be a fpid_core.Robot or None, got dict"):
        fpid_core.Scenario(PATH, robot={"delay_steps": 1})
    with pytest.raises(ValueError, match="a scenario's robot must have the population robot's dt"):
        fpid_core.PopulationCost([fpid_core.Scenario(PATH, robot=Robot(dt=0.05))], Robot(), controller=g)(g.gains[None])


# -- the convergence diagnostic -------------------------------------------------------------------------------------


def test_halving_time_tells_an_open_lateral_loop_from_a_closed_one():
    ref = line((0.0, 0.0), 0.0, 0.2, duration=30.0)
    heading_only = np.zeros(18)
    heading_only[12], heading_only[15] = 0.2, -0.2  # omega = 2 e3 through the theta blocks
    assert halving_time(ref, PID(heading_only, feedforward=True), lateral=0.1) == math.inf
    coupled = halving_time(ref, PID(heading_only, feedforward=True, lateral_gain=5.0), lateral=0.1)
    # Once the heading has turned, e2' = -v sin(atan(k e2)) ~ -k v e2: a time constant of 1 s, half in ~0.7 s,
    # plus the heading loop's own lag (0.5 s).
    assert 0.5 < coupled < 2.5
    assert halving_time(ref, fpid_core.Kanayama(), lateral=0.1) < 2.5
    with pytest.raises(ValueError, match="lateral must be != 0"):
        halving_time(ref, fpid_core.Kanayama(), lateral=0.0)


# -- the default recipe holds --------------------------------------------------------------------------------------


# Paths the default recipe was never designed on. The Lissajous curve's offset start showed the drift the
# correction's holding judgement was then made for (docs/holds.md), so it is no longer an independent check of
# that judgement; the S-curve and its perturbations were written down before anything was run on them.
HELD_BACK = {"lissajous": PATH, "s-curve": from_waypoints([(0, 0), (1.5, 0.8), (3.0, 0.0), (4.5, -0.8)], 0.2)}
_PAIRS: dict = {}


def _default_pair(name):
    if name not in _PAIRS:
        ref = HELD_BACK[name]
        fuzzy = tune(ref, robot=ROBOT, seed=0, threads=1, progress=False)
        kanayama = tune(ref, "kanayama", robot=ROBOT, seed=0, threads=1, progress=False, compare_baseline=False)
        _PAIRS[name] = fuzzy, kanayama
    return _PAIRS[name]


@pytest.fixture(scope="module")
def default_pair():
    return _default_pair("lissajous")


def _late_rmse(result, robot, initial_pose=None, disturbance=None, settle=8.0, path=PATH):
    sim = fpid_core.simulate(path, result.controller(), robot, initial_pose=initial_pose, disturbance=disturbance)
    keep = sim.t >= sim.t[0] + settle
    return float(np.sqrt(np.mean(sim.error[keep, 0] ** 2 + sim.error[keep, 1] ** 2))), sim


def test_the_default_recipe_is_the_coupled_structure_trained_on_drawn_conditions(default_pair):
    fuzzy, kanayama = default_pair
    c = fuzzy.settings["controller"]
    assert (c["anti_windup"], c["lateral_gain"], c["feedforward"]) == ("clamping", 3.0, True)
    # The base is the Kanayama law the same recipe, path, robot and seed tune: the baseline itself.
    assert np.array_equal(c["kanayama_base"], kanayama.x)
    base = fuzzy.settings["kanayama_base_tuning"]
    assert base["fun"] == kanayama.fun and base["correction"] in ("kept", "dropped")
    assert fuzzy.fun <= base["alone"]  # never a correction that costs more than the law alone
    drawn = [s for s in fuzzy.scenarios() if s.robot is not None]
    assert len(drawn) == RECIPES["default"].conditions.n
    assert fuzzy.warnings == ()  # no saturation, chatter, slow convergence or worse-than-Kanayama warning


def _perturbations(name):
    path = HELD_BACK[name]
    x0, y0, th0 = path.x[0], path.y[0], path.theta[0]
    t = path.t
    limited = {"wheel_speed_limit": 1.0, "wheel_accel_limit": 2.0}
    if name == "lissajous":
        return {
            "offset start": (ROBOT, (x0 + 0.12 * math.sin(th0), y0 - 0.12 * math.cos(th0), th0 + 0.4), None),
            "delay and mismatch": (Robot(**limited, delay_steps=1, radius_scale=(1.03, 0.98)),
                                                     None, None),
            "wheel disturbance": (ROBOT, None, np.column_stack([0.06 * np.sin(1.1 * t), 0.06 * np.sin(1.1 * t + 2.0)])),
        }
    return {
        "offset start": (ROBOT, (x0 + 0.09 * math.sin(th0), y0 - 0.09 * math.cos(th0), th0 + 0.35), None),
        "delay and mismatch": (Robot(**limited, delay_steps=2, half_track_scale=0.96), None, None),
        "wheel disturbance": (ROBOT, None, np.column_stack([0.05 * np.sin(1.7 * t)] * 2)),
    }


@pytest.mark.parametrize("path, case", [
    # The Lissajous curve was measured after the family's weight and the Kanayama base were chosen on design
    # paths and seeds (tools/holds_design.py, tools/recipe_design.py): the default recipe held (never lost,
    # never 20 cm off) and was at least as good as Kanayama's law in two of the three cases (0.78 cm against
    # 0.27 cm from the offset start; without the base, in one). The correction's holding judgement was made
    # for that offset start: it drops this path's correction, so its cases are the law's own now.
    ("lissajous", "offset start"),
    ("lissajous", "delay and mismatch"),
    ("lissajous", "wheel disturbance"),
    # Kept back until the holding judgement was in the recipe (two samples of delay and a track mismatch; a
    # disturbance in phase on both wheels). First run: 0.70 against 1.26 cm, 0.13 against 0.11 cm, 1.95 against
    # 1.92 cm, the correction kept.
    ("s-curve", "offset start"),
    ("s-curve", "delay and mismatch"),
    ("s-curve", "wheel disturbance"),
])
def test_the_default_controller_survives_perturbations_it_was_not_tuned_on(path, case):
    from fpid_core.tuning.correction import HOLD_RATIO, HOLD_SLACK

    fuzzy, kanayama = _default_pair(path)
    robot, pose, dist = _perturbations(path)[case]
    mine, sim = _late_rmse(fuzzy, robot, pose, dist, path=HELD_BACK[path])
    theirs, _ = _late_rmse(kanayama, robot, pose, dist, path=HELD_BACK[path])
    print(f"{path}, {case}: fuzzy PID {100 * mine:.2f} cm, Kanayama {100 * theirs:.2f} cm "
          f"(correction {fuzzy.settings['kanayama_base_tuning']['correction']})")
    assert not sim.diverged and not sim.lost
    assert np.max(np.hypot(sim.error[:, 0], sim.error[:, 1])) < 0.2, case  # never far from the path
    assert mine <= HOLD_RATIO * theirs + HOLD_SLACK, case  # at least as good, within 10 % or a millimetre


def test_the_coupled_result_saves_loads_and_exports_with_its_structure(default_pair, tmp_path):
    fuzzy, _ = default_pair
    back = load_result(fuzzy.save(tmp_path / "r.json"))
    assert back.controller().structure == fuzzy.controller().structure
    assert back.cost(threads=1)(back.x[None])[0] == fuzzy.fun  # the drawn scenarios and their robots came back
    src = codegen.export_result(back, "holds")
    text = "".join(src.files.values())
    assert "anti-windup clamping, lateral gain" in text
    assert "holds_limit[2] = {1.0, 2.0}" in text
    with pytest.raises(ValueError, match="anti_windup = 'clamping' holds against a robot's wheel limits: pass robot="):
        codegen.export_controller(back.controller(), "holds")


@pytest.mark.parametrize("base", [None, (1.5, 30.0, 4.0)])
@pytest.mark.parametrize("mode", ["clamping", "back_calculation"])
@pytest.mark.parametrize("kind", ["fuzzy_pid", "pid"])
def test_generated_c_with_anti_windup_and_coupling_gives_the_same_bits(mode, kind, base):
    robot = Robot(wheel_speed_limit=0.35, wheel_accel_limit=1.0, delay_steps=1)
    gains = (np.tile([1.5, 0.1, 20.0, 0.5, 1.5, 0.1, 20.0, 0.5], 3) * np.repeat([1, 1, -1], 8) if kind == "fuzzy_pid"
             else np.array([1.0, 0.5, 0.0, 1.0, 0.5, 0.0, 2, 1, 0, -2, -1, 0, 1, 0.2, 0, -1, -0.2, 0]))
    cls = FuzzyPID if kind == "fuzzy_pid" else PID
    ctrl = cls(gains, feedforward=True, anti_windup=mode, tracking_time=0.5, lateral_gain=3.0, kanayama_base=base)
    gen = codegen.compile_and_load(codegen.export_controller(ctrl, "aw", robot=robot))
    a = fpid_core.simulate(PATH, ctrl, robot, initial_pose=(PATH.x[0], PATH.y[0] + 0.2, PATH.theta[0] + 0.5))
    b = fpid_core.simulate(PATH, gen, robot, initial_pose=(PATH.x[0], PATH.y[0] + 0.2, PATH.theta[0] + 0.5))
    assert a.saturated.mean() > 0.0  # the anti-windup was exercised
    assert np.array_equal(a.pose, b.pose) and np.array_equal(a.commanded, b.commanded)


def test_toml_configuration_takes_the_structure_keys(tmp_path):
    from fpid_core.cli.config import ConfigError, load as load_config

    path = tmp_path / "c.toml"
    path.write_text('[reference]\npath = "infinity"\n[controller]\nkind = "pid"\nanti_windup = "clamping"\nlateral_gain = 2.0\n'
                    f'gains = {[0.0] * 18}\n', encoding="utf-8")
    c = load_config(path).controller()
    assert (c.anti_windup, c.lateral_gain) == ("clamping", 2.0)
    path.write_text('[reference]\npath = "infinity"\n[controller]\nkind = "kanayama"\nlateral_gain = 2.0\n', encoding="utf-8")
    with pytest.raises(ConfigError, match="lateral_gain"):
        load_config(path).controller()
