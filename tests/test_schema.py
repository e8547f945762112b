"""One schema for how a search runs: tune()'s keywords, a Recipe, a paper setting and the protocol are checked
by the same validator, and each names where the bad value sits."""

from __future__ import annotations

import copy
import re

import pytest

from fpid_core import trajectories, tune
from fpid_core.paper import experiments, protocol
from fpid_core.tuning import options
from fpid_core.tuning.recipes import RECIPES, Recipe

BAD_STAGES = [
    ({"optimizer": "firefly", "n": 1}, r"stages\[0\]\.n must be >= 2, got 1"),
    ({"optimizer": "firefly", "generations": 2.5}, r"stages\[0\]\.generations must be an integer"),
    ({"optimizer": "pso", "alpha": 0.5}, r"stages\[0\] got unknown option\(s\) 'alpha' for optimizer 'pso'"),
    ({"optimizer": "cmaes"}, r"stages\[0\]\.optimizer must be one of firefly, pso, got 'cmaes'"),
    ({"optimizer": "pso", "shrink": 0.0}, r"stages\[0\]\.shrink must be in \(0, 1\], got 0\.0"),
    ({"optimizer": "firefly", "normalized_distance": 1}, r"stages\[0\]\.normalized_distance must be True or False"),
]


@pytest.mark.parametrize("stage, message", BAD_STAGES)
def test_a_bad_stage_is_refused_the_same_way_everywhere(stage, message):
    with pytest.raises((TypeError, ValueError), match="recipe " + message):
        Recipe("mine", stages=[stage])
    with pytest.raises((TypeError, ValueError), match="recipe " + message):
        RECIPES["default"].replace(stages=(stage,))

    cfg = copy.deepcopy(experiments.DEFAULT)
    cfg["settings"]["best"]["stages"] = [stage]
    with pytest.raises((TypeError, ValueError), match=r"config: \[settings\.best\] " + message):
        experiments.validate_config(cfg)
    cfg = copy.deepcopy(experiments.DEFAULT)
    cfg["settings"]["literal"]["quick_stages"] = [stage]
    with pytest.raises((TypeError, ValueError), match=r"config: \[settings\.literal\] quick_" + message):
        experiments.validate_config(cfg)


def _protocol_text(old: str, new: str) -> str:
    from importlib import resources

    text = resources.files("fpid_core.paper").joinpath("protocol.toml").read_text(encoding="utf-8")
    assert old in text
    return text.replace(old, new, 1)


def test_the_protocol_names_its_own_keys():
    text = _protocol_text("n = 20, generations = 80", "n = 1, generations = 80")
    with pytest.raises(ValueError, match=r"^<protocol>: \[tuning\] stages\[0\]\.n must be >= 2, got 1$"):
        protocol.load_protocol(text)
    text = _protocol_text("{ optimizer = \"pso\", n = 4, generations = 2, shrink = 0.05 }",
                          "{ optimizer = \"pso\", n = 4, generations = 2, shrink = 2.0 }")
    with pytest.raises(ValueError, match=r"^<protocol>: \[tuning\] quick_stages\[1\]\.shrink must be in \(0, 1\]"):
        protocol.load_protocol(text)
    text = _protocol_text('cell_scale = "log"', 'cell_scale = "cubic"')
    with pytest.raises(ValueError, match=r"^<protocol>: \[cost\] cell_scale must be one of linear, log, got \"cubic\""):
        protocol.load_protocol(text)
    text = _protocol_text("smoothness = 0.01", "smoothness = -0.01")
    with pytest.raises(ValueError, match=r"^<protocol>: \[cost\] smoothness must be >= 0"):
        protocol.load_protocol(text)


def test_tune_keywords_reach_the_same_check():
    ref = trajectories.infinity(duration=2.0)
    with pytest.raises(ValueError, match=r"^n must be >= 2, got 1$"):
        tune(ref, n=1, progress=False)
    with pytest.raises(TypeError, match=r"^tune\(\) got unknown option\(s\) 'alpha' for optimizer 'pso'"):
        tune(ref, optimizer="pso", alpha=0.5, progress=False)


@pytest.mark.parametrize(
    "changes, message",
    [
        ({"window": "paper_window"}, r"recipe window must be one of after_first_update, all_samples"),
        ({"cell_scale": "cubic"}, r"recipe cell_scale must be one of linear, log"),
        ({"divergence_cost": -1.0}, r"recipe divergence_cost must be >= 0 \(inf allowed\), got -1.0"),
        ({"runaway_bound": 0.0}, r"recipe runaway_bound must be > 0 \(inf allowed\), got 0.0"),
        ({"weights": (1.0, 1.0)}, r"recipe weights must be 3 numbers"),
        ({"weights": (1.0, -1.0, 1.0)}, r"recipe weights must be >= 0"),
        ({"smoothness": float("nan")}, r"recipe smoothness must be finite"),
        ({"bounds": "wide"}, r"recipe bounds must be one of default, mirrored"),
        ({"bounds": {"fuzzy": {}}}, r"recipe bounds: unknown controller kind 'fuzzy'"),
        ({"bounds": [[0.0, 1.0], [2.0, 1.0]]}, r"recipe bounds\[1\]: bound must satisfy lo < hi"),
        ({"bounds": [[0.0, 1.0, "log"]]}, r"recipe bounds\[0\]: a log bound needs lo > 0"),
        ({"bounds": [[-1e308, 1e308]]}, r"recipe bounds\[0\]: the width hi - lo of \[-1e\+308, 1e\+308\] overflows"),
    ],
)
def test_a_recipe_checks_its_cost_and_box(changes, message):
    with pytest.raises((TypeError, ValueError), match=message):
        Recipe("mine", **changes)


def test_a_mirrored_box_names_the_bad_gain():
    bounds = copy.deepcopy(RECIPES["default"].bounds)
    bounds["fuzzy_pid"]["y"]["Kd"] = [0.0, 1.0, "log"]
    with pytest.raises(ValueError, match=re.escape("recipe bounds.fuzzy_pid.Kd_y: a log bound needs lo > 0")):
        RECIPES["default"].replace(bounds=bounds)


def test_the_shipped_settings_are_recipes():
    for name in experiments.SETTINGS:
        setting = experiments.DEFAULT["settings"][name]
        rec = experiments.setting_recipe(name, setting)
        assert rec.parametrization == setting["parametrization"]
        assert [dict(s) for s in rec.stages] == setting["stages"]
        assert rec.window == setting["cost"]["window"]
        assert experiments.setting_recipe(name, setting, quick=True).stages == tuple(setting["quick_stages"])


def test_check_bound_accepts_what_the_boxes_use():
    for bound in ([0.0, 1.0], [1e-3, 10.0, "log"], [-5, 5, "lin"]):
        options.check_bound("b", bound)
    for bound, message in (("0..1", "a bound must be"), ([0.0, float("inf")], "finite numbers"),
                           ([True, 2.0], "finite numbers"), ([1.0, 2.0, "ln"], "scale must be")):
        with pytest.raises(ValueError, match=message):
            options.check_bound("b", bound)
