"""The one configuration schema (fpid_core._schema): one error type, located messages, unknown keys refused once,
one spelling per concept (old spellings warn until a stated release), the cost's keywords written once."""

from __future__ import annotations

import re
import warnings
from pathlib import Path

import pytest

from fpid_core import _names, _schema
from fpid_core._schema import ConfigError, ControllerTable, CostOptions, MonteCarlo, PathTable, Where

ROOT = Path(__file__).resolve().parents[1]


def test_a_deprecation_names_the_release_that_ends_it():
    with pytest.warns(DeprecationWarning, match=r"^x is now y; the old name goes in fpid 9\.9$"):
        _schema.deprecated("x is now y; the old name goes in fpid {removed_in}", "9.9")
    with pytest.raises(ValueError, match="must name its release"):
        _schema.deprecated("x is now y", "9.9")


def test_the_moved_deprecations_keep_their_messages():
    import fpid_core

    flc = fpid_core.paper_flc()
    with pytest.warns(DeprecationWarning, match=r"^FIS\.engine\(\) exposes the compiled core and will be removed in "
                                                r"fpid 0\.3; FIS\.evaluate") as caught:
        flc.engine()
    assert caught[0].filename == __file__  # the warning points at the caller's line
    with pytest.warns(DeprecationWarning, match=r"^robot is now fpid_core\.plant\.robot"):
        from fpid_core import _names

        _names.warn_renamed("robot", "fpid_core.plant.robot", "0.4", stacklevel=1)


def test_a_located_error_names_the_file_table_and_key_and_the_closest_key():
    where = Where("x.toml", "robot")
    err = where.error("half_trak", "unknown key", ["half_track", "dt"])
    assert isinstance(err, ValueError) and str(err) == "x.toml: [robot] half_trak: unknown key (did you mean 'half_track'?)"
    assert str(Where("x.toml").sub("monte_carlo").sub("perturb").error("q", "bad")) == "x.toml: [monte_carlo.perturb] q: bad"
    with pytest.raises(ConfigError, match=r'^s: \[reference\] path: unknown path "cirle" \(did you mean \'circle\'\?\)$'):
        PathTable.from_toml({"path": "cirle"}, Where("s", "reference"), ("circle", "line"))
    with pytest.raises(ConfigError, match=r"^s: \[monte_carlo\] n: must be >= 0, got -1$"):
        MonteCarlo.from_toml({"n": -1}, Where("s", "monte_carlo"), ())
    with pytest.raises(ConfigError, match=r"^s: \[monte_carlo\] seed: must be an integer, got 1\.5$"):
        MonteCarlo.from_toml({"seed": 1.5}, Where("s", "monte_carlo"), ())
    assert MonteCarlo.from_toml({"n": 3, "perturb": {"slip": {"fixed": 0.1}}}, Where("s", "monte_carlo"),
                                ("slip",)) == MonteCarlo(n=3, perturb={"slip": {"fixed": 0.1}})


def test_every_file_kind_refuses_with_one_error_type():
    from fpid_core.cli import config
    from fpid_core.cli.fit import FitError
    from fpid_core.cli._common import CommandError
    from fpid_core.paper import protocol
    from fpid_core.study import SpecError

    assert config.ConfigError is ConfigError
    assert issubclass(SpecError, ConfigError) and issubclass(FitError, ConfigError) and issubclass(FitError, CommandError)
    with pytest.raises(ConfigError, match=r"^<protocol>: costs: unknown section \(did you mean 'cost'\?\)$"):
        protocol.load_protocol("[costs]\n")
    with pytest.raises(ConfigError, match=r"^<protocol>: \[cost\] windw: unknown key \(did you mean 'window'\?\)$"):
        protocol.load_protocol(protocol.load_protocol.__globals__["resources"].files("fpid_core.paper").joinpath(
            "protocol.toml").read_text().replace('window = "after', 'windw = "after', 1))
    # An unknown [tuning] key was ignored, and an unknown [cost] key named the setting the protocol names.
    with pytest.raises(ConfigError, match=r"^<protocol>: \[tuning\] sting: unknown key \(did you mean 'setting'\?\)$"):
        protocol.load_protocol(protocol.load_protocol.__globals__["resources"].files("fpid_core.paper").joinpath(
            "protocol.toml").read_text().replace("[tuning]\n", "[tuning]\nsting = 1\n", 1))


def test_a_controller_kind_is_kind_and_type_still_reads_until_0_4():
    from fpid_core.cli import config
    from fpid_core.control import Kanayama

    with pytest.warns(DeprecationWarning, match=r'^x\.toml: \[controller\] type = "kanayama" is now kind = "kanayama"; '
                                                r"the old spelling will be refused in fpid 0\.4$"):
        cfg = config.loads("[controller]\ntype = 'kanayama'\ngains = [1, 2, 3]\n", "x.toml")
    assert isinstance(cfg.controller(), Kanayama) and cfg.controller_kind() == "kanayama"
    with pytest.raises(ConfigError, match=r"\[controller\] type: type is the old spelling of kind, which is set too"):
        config.loads("[controller]\ntype = 'pid'\nkind = 'pid'\n")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert config.loads("[controller]\nkind = 'pid'\n").controller_kind() == "pid"
    assert ControllerTable.from_toml({}, Where("s", "controller"), ("fuzzy_pid",)).kind == "fuzzy_pid"


def test_the_cost_keywords_are_listed_once():
    import inspect

    from fpid_core import tune
    from fpid_core.cli import config
    from fpid_core.paper import experiments
    from fpid_core.tuning.recipes import Recipe

    fields = {f for f in Recipe.__dataclass_fields__}
    assert set(CostOptions.KEYS) <= fields  # a recipe holds every cost option
    assert set(config.COST_KEYS) <= set(inspect.signature(tune).parameters)  # [cost] reaches tune()'s keywords
    assert set(CostOptions.KEYS) - set(config.COST_KEYS) == {"cell_scale"}
    assert set(experiments.SETTING_COST_KEYS) - set(CostOptions.KEYS) == {"scenarios", "cell_weighting", "cell_weights"}
    # A setting's cell weighting is not the cost's three cell weights: the names differ.
    assert "weights" not in experiments.SETTING_COST_KEYS
    # [cost] lost_cost reached tune() in no configuration before the keys were listed once.
    name, kwargs = config.loads("[cost]\nlost_cost = 5.0\n").tune_options()
    assert kwargs["lost_cost"] == 5.0
    with pytest.raises(ConfigError, match=r"\[cost\] windw: unknown key \(did you mean 'window'\?\)"):
        config.loads("[cost]\nwindw = 'all_samples'\n").tune_options()


def test_a_robot_plant_is_plant_and_model_still_reads_until_0_4():
    from fpid_core.cli import config
    from fpid_core._schema import RobotTable

    with pytest.warns(DeprecationWarning, match=r'^x\.toml: \[robot\] model = "kinematic" is now plant = "kinematic"; '
                                                r"the old spelling will be refused in fpid 0\.4$"):
        cfg = config.loads("[robot]\nmodel = 'kinematic'\nhalf_track = 0.2\n", "x.toml")
    assert cfg.robot().half_track == 0.2 and cfg.section("robot") == {"plant": "kinematic", "half_track": 0.2}
    with pytest.raises(ConfigError, match=r"\[robot\] model: model is the old spelling of plant, which is set too"):
        config.loads("[robot]\nmodel = 'kinematic'\nplant = 'kinematic'\n")
    with pytest.raises(ConfigError, match=r'^s: \[robot\] plant: unknown plant "rigid" \(expected one of kinematic\)$'):
        RobotTable.from_toml({"plant": "rigid"}, Where("s", "robot"), ("kinematic",))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert config.loads("[robot]\nplant = 'kinematic'\n").robot().dt == 0.1
        assert RobotTable.from_toml({}, Where("s", "robot"), ("kinematic",)) == RobotTable("kinematic")


def test_a_setting_weighs_its_cells_by_cell_weighting_and_weights_still_reads_until_0_4():
    import copy

    from fpid_core.paper import experiments, protocol

    cfg = copy.deepcopy(experiments.DEFAULT)
    cost = cfg["settings"]["best"]["cost"]
    cfg["settings"]["best"]["cost"] = {("weights" if k == "cell_weighting" else k): v for k, v in cost.items()}
    with pytest.warns(DeprecationWarning, match=r'^config: \[settings\.best\.cost\] weights = "paper_ratio" is now '
                                                r'cell_weighting = "paper_ratio"; the old spelling will be refused in '
                                                r"fpid 0\.4$"):
        read = experiments.read_config(cfg)
    assert read == experiments.read_config(experiments.DEFAULT)
    assert read.settings["best"].cost.cell_weighting == "paper_ratio"
    cfg["settings"]["best"]["cost"]["cell_weighting"] = "unit"
    with pytest.raises(ConfigError, match=r"\[settings\.best\.cost\] weights: weights is the old spelling of "
                                          r"cell_weighting, which is set too"):
        experiments.validate_config(cfg)
    text = protocol.load_protocol.__globals__["resources"].files("fpid_core.paper").joinpath(
        "protocol.toml").read_text().replace('cell_weighting = "paper_ratio"', 'weights = "paper_ratio"', 1)
    with pytest.warns(DeprecationWarning, match=r'^<protocol>: \[cost\] weights = "paper_ratio" is now cell_weighting'):
        old = protocol.load_protocol(text)
    assert old == protocol.load_protocol()
    # A protocol stored in a results file of fpid 0.2 (docs/results.json's) is read as it was written, silently.
    stored = {**old, "cost": {("weights" if k == "cell_weighting" else k): v for k, v in old["cost"].items()}}
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert protocol.tuner_config(stored) == protocol.tuner_config(old)


def test_the_paper_configuration_is_read_into_the_schema_tables():
    from fpid_core.paper import experiments
    from fpid_core._schema import ScenarioTable

    cfg = experiments.read_config(experiments.DEFAULT)
    assert cfg.setting == "best" and cfg.dt == experiments.DEFAULT["dt"]
    assert cfg.cases["star_robust"] == experiments.Case(PathTable("star"), ScenarioTable(
        tuple(experiments.DEFAULT["cases"]["star_robust"]["initial_pose"]), "wheel_sine"))
    assert cfg.paths["star"] == ("star", "star_robust")
    assert isinstance(cfg.controllers["pid"], ControllerTable) and cfg.controllers["pid"].kind == "pid"
    best = cfg.settings["best"]
    assert best.cost.scenarios == ("nominal", "robust") and best.cost.options.runaway_bound == 1e3
    assert best.cost.case_weights("star_robust", experiments.PAPER_TABLES["star_robust"]) == tuple(
        w / p for w, p in zip((1.0, 1.0, 2.0), experiments.PAPER_TABLES["star_robust"]))
    assert best.recipe(quick=True) == experiments.setting_recipe("best", experiments.DEFAULT["settings"]["best"], True)
    with pytest.raises(ConfigError, match=r'^config: \[cases\.star\] path: must be "infinity" or "star", got "moon"$'):
        experiments.read_config({**experiments.DEFAULT, "cases": {**experiments.DEFAULT["cases"], "star": {"path": "moon"}}})


def test_the_protocol_is_read_into_the_schema_tables():
    from fpid_core.paper import experiments, protocol
    from fpid_core._schema import RobotTable

    raw = protocol.load_protocol()
    proto = protocol.read_protocol(raw)
    first = raw["robot"][0]
    assert proto.robots[0] == protocol.ProtocolRobot(first["name"], first["label"], RobotTable("kinematic", tuple(
        (k, v) for k, v in first.items() if k not in ("name", "label"))))
    assert proto.training.primary == raw["training"]["primary"] and proto.heldout_start == raw["seeds"]["heldout_start"]
    assert proto.cost.cell_scale == raw["cost"]["cell_scale"] and proto.setting.cost.cell_weighting == "paper_ratio"
    # The setting it tunes with is the one tune_path is given: the protocol's stages and cost on the named setting.
    config = protocol.tuner_config(raw)
    assert proto.setting == experiments.read_config(config).settings[raw["tuning"]["setting"]]
    with pytest.raises(ConfigError, match=r"^p\.toml: \[robot\[0\]\] name: must be a string$"):
        protocol.read_protocol({**raw, "robot": [{**first, "name": 3}]}, "p.toml")


def test_a_controller_record_names_its_kind_and_one_of_fpid_0_2_still_loads(tmp_path):
    import fpid_core
    from fpid_core.tuning import records

    rec = records.controller_settings("pid", {})
    assert rec["kind"] == "pid" and "name" not in rec
    old = {("name" if k == "kind" else k): v for k, v in rec.items()}
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a stored record is read as it was written
        assert records.record_kind(old) == "pid"
        assert records.controller_options(old) == records.controller_options(rec) == {"controller": "pid", **{
            k: v for k, v in rec.items() if k != "kind"}}
        assert type(records.build_controller(old)) is type(records.build_controller(rec))
    # A saved result of fpid 0.2 (its controller record says name) loads and reports its kind.
    ref = fpid_core.trajectories.circle(1.0, 0.2, duration=2.0)
    result = fpid_core.tune(ref, controller="kanayama", optimizer="pso", n=4, generations=1, seed=1)
    assert result.settings["controller"]["kind"] == "kanayama"
    result.settings["controller"] = {("name" if k == "kind" else k): v for k, v in result.settings["controller"].items()}
    result.save(tmp_path / "old.json")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        back = fpid_core.load_result(tmp_path / "old.json")
    assert repr(back).startswith("<TuneResult kanayama by pso") and type(back.controller()) is fpid_core.Kanayama


# The spellings of fpid 0.1 and 0.2 that have a new name: (pattern, what to write instead).
OLD_SPELLINGS = [
    (re.compile(r"""(?<![\w.])type\s*=\s*\\?["'](fuzzy_pid|pid|kanayama)\\?["']"""), 'kind = "..." for a controller'),
    (re.compile(r"\[controller\]\s*`?\s*type\b"), "[controller] kind"),
    *((re.compile(rf"""\b{kind}\s*=\s*\\?["']{old}\\?["']"""), f'{kind} = "{new}"')
      for kind, renamed in _names.RENAMED.items() for old, new in renamed.items()),
    (re.compile(r"--setting[ =]paper\b"), "--setting literal"),
    (re.compile(r"""(?<![\w.])model\s*=\s*\\?["'](kinematic|mujoco)\\?["']"""), 'plant = "..." for a robot'),
    (re.compile(r"\[robot\]\s*`?\s*model\b"), "[robot] plant"),
    (re.compile(r"""(?<![\w.])weights\s*=\s*\\?["'](unit|paper_ratio)\\?["']"""), 'cell_weighting = "..." for a setting'),
    (re.compile(r"cost\.weights\b"), "cost.cell_weighting (a setting's)"),
]


def _documents():
    for folder in ("docs", "examples"):
        for f in sorted((ROOT / folder).rglob("*")):
            if f.suffix in (".md", ".toml", ".py", ".rst") and "archive" not in f.parts:
                yield f
    yield ROOT / "README.md"
    yield from sorted((ROOT / "python" / "fpid_core").rglob("*.toml"))


def test_docs_and_examples_use_no_old_spelling():
    found = []
    for f in _documents():
        for n, line in enumerate(f.read_text(encoding="utf-8").splitlines(), 1):
            for pattern, instead in OLD_SPELLINGS:
                # A line that names the release of the old spelling documents it.
                if pattern.search(line) and not re.search(r"fpid 0\.[12]\b|until fpid", line):
                    found.append(f"{f.relative_to(ROOT)}:{n}: {line.strip()}  (write {instead})")
    assert found == []
