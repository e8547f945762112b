"""Tuning recipes, proved on paths the recipe was not designed on, and the quality check after tuning.

The hidden-from-design set below (circle, line, lemniscate of Bernoulli, Lissajous, spline through random
waypoints, a sharp cusp-free turn) was never used to choose the "default" recipe: its design paths are
``fpid_core.recipes.DESIGN_PATHS``. Each path is tuned once at the recipe's own default budget (firefly
20 x 60 then PSO 20 x 30, 1800 evaluations) with ``threads=1``; the paths are short (20-30 s) so the file
stays within about two minutes on a loaded two-core machine.
"""

from __future__ import annotations

import _thread
import dataclasses
import math

import numpy as np
import pytest

import fpid_core
from fpid_core import Robot, load_result, recipes, tune
from fpid_core.recipes import RECIPES, Recipe, reference_total_variation
from fpid_core.trajectories import circle, from_samples, from_waypoints, line, lissajous
from fpid_core.tuning import default_bounds
from fpid_core.tuning.bounds import search_box
from fpid_core.tuning.quality import CHATTER_K

#: Position RMSE allowed after the first SETTLE seconds from the nominal start [m].
RMSE_BOUND = 0.02
SETTLE = 5.0


def lemniscate(a: float = 1.5, period: float = 60.0, duration: float = 30.0, dt: float = 0.1) -> fpid_core.Reference:
    """Bernoulli's lemniscate ``x = a cos s / (1 + sin^2 s)``, ``y = a sin s cos s / (1 + sin^2 s)``."""
    t = np.arange(round(duration / dt) + 1) * dt
    s = 2.0 * math.pi * t / period
    d = 1.0 + np.sin(s) ** 2
    return from_samples(t, a * np.cos(s) / d, a * np.sin(s) * np.cos(s) / d, name="lemniscate")


def sharp_turn(speed: float = 0.25, radius: float = 0.25, turn: float = 0.75 * math.pi,
               dt: float = 0.1) -> fpid_core.Reference:
    """2 m straight, a 135 degree arc of radius 0.25 m, 2 m straight: a curvature jump, no cusp."""
    arc = radius * turn
    total = 4.0 + arc
    s = np.arange(round(total / speed / dt) + 1) * dt * speed
    phi = np.clip((s - 2.0) / radius, 0.0, turn)
    x = np.where(s < 2.0, s, 2.0 + radius * np.sin(phi))
    y = np.where(s < 2.0, 0.0, radius * (1.0 - np.cos(phi)))
    after = np.clip(s - 2.0 - arc, 0.0, None)
    x = x + after * math.cos(turn)
    y = y + after * math.sin(turn)
    return from_samples(s / speed, x, y, name="sharp turn")


def random_spline() -> fpid_core.Reference:
    y = np.random.default_rng(11).uniform(-1.0, 1.0, 6)
    return from_waypoints(np.column_stack([np.arange(6.0), y]), 0.25, name="random waypoints")


HIDDEN = {
    "circle": lambda: circle(1.0, 0.2, duration=25.0),
    "line": lambda: line((0.0, 0.0), 0.3, 0.3, duration=20.0),
    "lemniscate": lemniscate,
    "lissajous": lambda: lissajous(1.0, 0.8, 1.0 / 30.0, 1.0 / 20.0, phase=math.pi / 4, duration=30.0),
    "random_spline": random_spline,
    "sharp_turn": sharp_turn,
}


@pytest.fixture(scope="module", params=sorted(HIDDEN))
def tuned(request):
    ref = HIDDEN[request.param]()
    return request.param, ref, tune(ref, seed=0, threads=1, progress=False)


def _tracking(ref, result):
    sim = fpid_core.simulate(ref, result.controller(), result.robot())
    keep = sim.t >= sim.t[0] + SETTLE
    rmse = float(np.sqrt(np.mean(sim.error[keep, 0] ** 2 + sim.error[keep, 1] ** 2)))
    tv_ref = reference_total_variation(*result.robot().body_to_wheels(ref.v, ref.omega))
    return sim, rmse, sim.metrics["all_samples"]["total_variation"] / tv_ref


def test_default_recipe_tracks_every_hidden_path(tuned):
    name, ref, result = tuned
    sim, rmse, tv_ratio = _tracking(ref, result)
    print(f"{name}: rmse {100 * rmse:.2f} cm after {SETTLE:g} s, tv {tv_ratio:.2f} x the reference's, "
          f"cost {result.fun:.3g}, {result.elapsed:.1f} s")
    assert not sim.diverged
    assert rmse < RMSE_BOUND, f"{name}: position RMSE {rmse:.4f} m"
    if name == "circle":  # a consistent reference leaves no floor: issue 24 asks for mse_path <= 1e-6 here
        assert sim.metrics["after_first_update"]["mse_path"] <= 1e-6
    assert tv_ratio < CHATTER_K, f"{name}: total variation {tv_ratio:.2f} x the reference's"
    assert result.warnings == ()  # the check ran and found nothing (and pytest turns a warning into an error)
    assert result.recipe.name == "default" and result.settings["controller"]["feedforward"]


def test_the_offset_start_is_recovered_too(tuned):
    # fpid 0.2's default (no lateral coupling, nominal and one offset start only) left the lemniscate at 2.22 cm
    # from this start at seed 0 once the user paths were made consistent; the coupled structure recovers it.
    name, ref, result = tuned
    offset = result.scenarios()[1]
    assert "offset start" in offset.reference.name
    sim = fpid_core.simulate(offset.reference, result.controller(), result.robot(), initial_pose=offset.initial_pose)
    keep = sim.t >= sim.t[0] + 2 * SETTLE
    rmse = float(np.sqrt(np.mean(sim.error[keep, 0] ** 2 + sim.error[keep, 1] ** 2)))
    print(f"{name} (offset start): rmse {100 * rmse:.2f} cm after {2 * SETTLE:g} s")
    assert not sim.diverged
    assert rmse < RMSE_BOUND, f"{name}: position RMSE {rmse:.4f} m from the offset start"


# -- the quality check -------------------------------------------------------------------------------------------

SHORT = circle(1.0, 0.2, duration=10.0)


def test_warning_fires_on_a_bad_setup_and_is_saved(tmp_path):
    # The paper recipe at a tiny budget: no feed-forward, 24 free gains, 8 evaluations.
    with pytest.warns(UserWarning, match="chatters|clearly worse|loses the path|converge") as caught:
        bad = tune(SHORT, recipe="literal", n=4, generations=2, threads=1, progress=False)
    assert bad.warnings and [str(w.message) for w in caught] == list(bad.warnings)
    assert any("Kanayama baseline" in w for w in bad.warnings)
    back = load_result(bad.save(tmp_path / "bad.json"))
    assert back.warnings == bad.warnings


def test_saturation_is_reported():
    slow = Robot(wheel_speed_limit=0.25)  # barely above the circle's fastest reference wheel (0.22 m/s)
    with pytest.warns(UserWarning) as caught:
        r = tune(SHORT, recipe="literal", n=4, generations=2, threads=1, progress=False, robot=slow)
    assert any("saturates" in str(w.message) for w in caught)
    assert any("wheel-speed limit" in w for w in r.warnings)


def test_compare_baseline_false_checks_nothing():
    r = tune(SHORT, recipe="literal", n=4, generations=2, threads=1, progress=False, compare_baseline=False)
    assert r.warnings is None


# -- recipes as data, overrides, save / load / rerun ---------------------------------------------------------------

TINY = RECIPES["default"].replace(stages=(
    {"optimizer": "firefly", "n": 4, "generations": 2, "normalized_distance": True},
    {"optimizer": "pso", "n": 4, "generations": 2, "shrink": 0.05},
))


def test_unknown_recipe_names_the_known_ones():
    with pytest.raises(ValueError, match=r"recipe must be one of default, literal, protocol; got 'fast'"):
        tune(SHORT, recipe="fast")
    with pytest.raises(ValueError, match="recipe parametrization must be one of full, mirrored"):
        Recipe("mine", parametrization="twisted")


def test_no_recipe_is_the_default_recipe_whatever_else_is_given():
    r = tune(SHORT, recipe=TINY, threads=1, progress=False, compare_baseline=False)
    # Kanayama's law first (16 evaluations), then the correction (16), then the law alone once more.
    assert r.recipe.name == "default" and r.nit == 4 and r.nfev == 16 + 16 + 1
    assert r.settings["kanayama_base_tuning"]["nfev"] == 16
    assert len(r.scenarios()) == 2 + RECIPES["default"].conditions.n  # nominal, offset start, drawn conditions
    # Search options change the default recipe's stages; they do not switch to another recipe (fpid 0.2 did).
    budget = tune(SHORT, n=4, generations=2, threads=1, progress=False, compare_baseline=False)
    assert budget.recipe == TINY.replace(stages=budget.recipe.stages)
    stages = [(s["optimizer"], s["n"], s["generations"]) for s in budget.recipe.stages]
    assert stages == [("firefly", 4, 2), ("pso", 4, 2)]
    assert np.array_equal(budget.x, r.x) and budget.fun == r.fun
    one = tune(SHORT, optimizer="pso", n=4, generations=2, threads=1, progress=False, compare_baseline=False)
    assert one.recipe.name == "default" and [s["optimizer"] for s in one.recipe.stages] == ["pso"]
    assert one.settings["controller"]["feedforward"] and "kanayama_base_tuning" in one.settings
    boxed = tune(SHORT, bounds={"Ke": (0, 2)}, n=4, generations=2, threads=1, progress=False, compare_baseline=False)
    assert boxed.recipe.name == "default" and boxed.recipe.parametrization == "full"
    assert len(boxed.scenarios()) == len(r.scenarios())  # the offset start and the drawn conditions stay
    literal = tune(SHORT, recipe="literal", n=4, generations=2, threads=1, progress=False, compare_baseline=False)
    assert literal.recipe.name == "literal" and literal.settings["optimizer"]["name"] == "firefly"
    assert literal.x.shape == (24,) and len(literal.scenarios()) == 1
    assert not literal.settings["controller"]["feedforward"]


def test_explicit_arguments_override_the_recipe():
    r = tune(SHORT, recipe=TINY, generations=3, feedforward=False, threads=1, progress=False, compare_baseline=False)
    assert [s["generations"] for s in r.recipe.stages] == [3, 3] and r.nit == 6
    assert not r.settings["controller"]["feedforward"]
    one = tune(SHORT, recipe=TINY, optimizer="pso", n=4, generations=2, threads=1, progress=False,
               compare_baseline=False)
    assert [s["optimizer"] for s in one.recipe.stages] == ["pso"] and one.nfev == 8 + 8 + 1  # base, correction, law
    # An option goes only to the stages whose optimizer takes it.
    routed = tune(SHORT, recipe=TINY, normalized_distance=False, threads=1, progress=False, compare_baseline=False)
    assert [s.get("normalized_distance") for s in routed.recipe.stages] == [False, None]


@pytest.mark.parametrize("controller, n_gains", [("pid", 18), ("kanayama", 3)])
def test_every_controller_follows_a_mirrored_recipe(controller, n_gains):
    r = tune(SHORT, controller, recipe=TINY, threads=1, progress=False, compare_baseline=False)
    assert r.x.shape == (n_gains,) and r.bounds.shape == (n_gains, 2)
    if r.settings.get("kanayama_base_tuning", {}).get("correction") == "dropped":
        assert not r.x.any()  # the correction cost more than the Kanayama law alone: all gains zero
    else:
        assert np.all(r.x >= r.bounds[:, 0]) and np.all(r.x <= r.bounds[:, 1])
    assert ("kanayama_base_tuning" in r.settings) == (controller == "pid")


def test_staged_result_saves_loads_and_reruns_bit_identically(tmp_path):
    r = tune(SHORT, recipe=TINY, seed=4, threads=1, progress=False, compare_baseline=False)
    assert r.cost(threads=1)(r.x[None])[0] == r.fun
    back = load_result(r.save(tmp_path / "r.json"))
    assert back.recipe == r.recipe and back.warnings is None
    again = back.rerun(threads=1)
    assert np.array_equal(again.x, r.x) and again.fun == r.fun and np.array_equal(again.history, r.history)
    assert again.settings == r.settings


def test_protocol_recipe_is_what_fpid_reproduce_runs():
    from fpid_core.paper import experiments, protocol

    proto = protocol.load_protocol()
    rec = RECIPES["protocol"]
    assert list(rec.stages) == proto["tuning"]["stages"] and rec.smoothness == proto["cost"]["smoothness"]
    assert rec.parametrization == experiments.DEFAULT["settings"]["best"]["parametrization"] == "mirrored"
    assert experiments.DEFAULT["settings"]["best"]["bounds"] == recipes.mirrored_bounds() == recipes.MIRRORED_BOUNDS
    assert rec.feedforward


def test_the_default_recipe_is_the_protocols_primary_structure_and_family():
    # The tuning stage keeps its own defaults (tuning/defaults.toml) and the protocol its frozen choices
    # (paper/protocol.toml, experiments.toml); the default recipe is documented as the protocol's design, so the
    # two must stay equal, and changing one is a deliberate change to both.
    from fpid_core.control.base import LOOP_DEFAULTS
    from fpid_core.paper import experiments, protocol

    proto = protocol.load_protocol()
    primary = experiments.DEFAULT["controllers"][proto["controllers"]["infinity"]]
    default = RECIPES["default"]
    assert {k: getattr(default, k) for k in LOOP_DEFAULTS if k in primary} == {k: primary[k] for k in LOOP_DEFAULTS
                                                                             if k in primary}
    assert default.conditions == RECIPES["protocol"].conditions
    assert default.conditions.to_record() == {**default.conditions.to_record(), **proto["conditions"]}
    assert {"anti_windup", "lateral_gain", "kanayama_base", "integral_band"} <= set(primary)


def test_a_result_saved_before_recipes_reruns_as_the_paper_run():
    r = tune(SHORT, recipe="literal", n=4, generations=2, threads=1, progress=False, compare_baseline=False)
    # Such a result recorded a single run's cost: one smoothness number, no cell scale.
    cost = {k: v for k, v in r.settings["cost"].items() if k != "cell_scale"}
    cost["smoothness"] = cost["smoothness"][0]
    old = dataclasses.replace(r, settings={**{k: v for k, v in r.settings.items() if k not in ("recipe", "search")},
                                           "cost": cost})
    again = old.rerun(threads=1)
    assert np.array_equal(again.x, r.x) and again.fun == r.fun
    # It passes its stored box explicitly, so the recipe records it instead of "default".
    assert again.recipe.name == "literal" and np.array_equal(again.bounds, r.bounds)


def _box(recipe, kind, robot=None):
    # The (lower, upper) bounds a recipe searches for a kind (all linear here).
    searched = search_box(recipe, kind, robot or Robot())
    return np.column_stack([searched.lo, searched.hi])


def test_the_literal_recipe_is_the_literal_settings_search():
    # One search under one name: `fpid reproduce --setting literal` takes its search from the recipe
    # (tuning/defaults.toml [literal]), so the two cannot drift apart again.
    from fpid_core.paper import experiments

    literal = RECIPES["literal"]
    setting = experiments.LITERAL["settings"]["literal"]
    assert experiments.setting_recipe("literal", setting).replace(description=literal.description) == literal
    assert setting["bounds"] == literal.bounds and setting["stages"] == [dict(st) for st in literal.stages]
    assert (literal.divergence_cost, literal.runaway_bound) == (1e3, 1e3)
    # Its box per kind: the prototype's, the fuzzy PID's being default_bounds'; a kind it does not list keeps
    # default_bounds.
    box = {kind: _box(literal, kind) for kind in ("fuzzy_pid", "pid", "kanayama")}
    assert np.array_equal(box["fuzzy_pid"], default_bounds("fuzzy_pid"))
    assert np.array_equal(box["pid"][:3], [[-50.0, 50.0], [-50.0, 50.0], [-5.0, 5.0]])
    assert np.array_equal(box["kanayama"], [[0.0, 20.0], [0.0, 200.0], [0.0, 30.0]])
    bare = literal.replace(bounds={"pid": literal.bounds["pid"]})
    assert np.array_equal(_box(bare, "kanayama", Robot(dt=0.5)), default_bounds("kanayama", Robot(dt=0.5)))


def test_a_result_of_the_literal_recipe_before_it_was_the_settings_reruns_as_it_ran(tmp_path):
    # fpid 0.2's "literal" recipe searched default_bounds with an infinite divergence cost and runaway bound
    # 1e6; a result stores the recipe it ran, so it reruns as it ran, not as today's "literal".
    record = {**RECIPES["literal"].to_record(), "bounds": "default", "divergence_cost": "inf", "runaway_bound": 1e6,
              "stages": [{"optimizer": "firefly"}]}
    old = Recipe.from_record(record)
    assert old.bounds == "default" and old.divergence_cost == math.inf and old.runaway_bound == 1e6
    r = tune(SHORT, "pid", recipe=old, n=4, generations=2, threads=1, progress=False, compare_baseline=False)
    assert np.array_equal(r.bounds, default_bounds("pid"))
    again = load_result(r.save(tmp_path / "old.json")).rerun(threads=1)
    assert again.recipe == r.recipe and np.array_equal(again.x, r.x) and again.fun == r.fun
    assert np.array_equal(again.bounds, default_bounds("pid")) and again.recipe.divergence_cost == math.inf


def test_ctrl_c_in_a_staged_run_returns_the_best_so_far():
    calls = []

    def press_ctrl_c(intermediate):
        calls.append(intermediate.nit)
        if len(calls) == 3:  # the first generation of the PSO polish
            _thread.interrupt_main()

    r = tune(SHORT, recipe=TINY, threads=1, progress=False, callback=press_ctrl_c)
    assert r.message == "interrupted" and not r.success and r.warnings is None
    assert r.nit == 3 and r.fun == min(r.history) and r.cost(threads=1)(r.x[None])[0] == r.fun


def test_a_later_stage_registers_a_recipe_by_name():
    from fpid_core.tuning.recipes import register_recipe

    assert list(RECIPES)[:2] == ["default", "literal"] and "protocol" in RECIPES and len(RECIPES) == 3
    mine = RECIPES["literal"].replace(name="test-only", description="a registered copy of the literal recipe")
    register_recipe(mine)
    try:
        assert RECIPES["test-only"] is mine and "test-only" in list(RECIPES)
        assert fpid_core.tuning.recipes.get_recipe("test-only") is mine
    finally:
        RECIPES._own.pop("test-only")
    with pytest.raises(TypeError, match="recipe must be a Recipe, got dict"):
        register_recipe({"name": "x"})
    with pytest.raises(ValueError, match="recipe must be one of default, literal, protocol; got 'nope'"):
        fpid_core.tuning.recipes.get_recipe("nope")
