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
    assert set(experiments.SETTING_COST_KEYS) - set(CostOptions.KEYS) == {"scenarios", "cell_weights"}
    # [cost] lost_cost reached tune() in no configuration before the keys were listed once.
    name, kwargs = config.loads("[cost]\nlost_cost = 5.0\n").tune_options()
    assert kwargs["lost_cost"] == 5.0
    with pytest.raises(ConfigError, match=r"\[cost\] windw: unknown key \(did you mean 'window'\?\)"):
        config.loads("[cost]\nwindw = 'all_samples'\n").tune_options()


# The spellings of fpid 0.1 and 0.2 that have a new name: (pattern, what to write instead).
OLD_SPELLINGS = [
    (re.compile(r"""(?<![\w.])type\s*=\s*\\?["'](fuzzy_pid|pid|kanayama)\\?["']"""), 'kind = "..." for a controller'),
    (re.compile(r"\[controller\]\s*`?\s*type\b"), "[controller] kind"),
    *((re.compile(rf"""\b{kind}\s*=\s*\\?["']{old}\\?["']"""), f'{kind} = "{new}"')
      for kind, renamed in _names.RENAMED.items() for old, new in renamed.items()),
    (re.compile(r"--setting[ =]paper\b"), "--setting literal"),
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
