"""fpid 0.1 called six things "paper"; each has its own name now, and the old spelling still works for one
release with a DeprecationWarning that names the new one."""

import numpy as np
import pytest

import fpid_core
from fpid_core import _names
from fpid_core.cli import config
from fpid_core.cli import main
from fpid_core.trajectories import circle


@pytest.mark.parametrize("field, new", [("integration", "heading_first"), ("wheel_sign", "left_minus_right")])
def test_robot_old_spelling_warns_and_means_the_new_name(field, new):
    with pytest.warns(DeprecationWarning, match=f'{field}="paper" is now {field}="{new}"'):
        old = fpid_core.Robot(**{field: "paper"})
    assert getattr(old, field) == new and old == fpid_core.Robot(**{field: new})
    assert getattr(fpid_core.Robot(), field) == new  # the default


def test_disturbance_old_spelling_gives_the_same_run():
    ref = circle(1.0, 0.5, duration=3.0)
    with pytest.warns(DeprecationWarning, match='disturbance="paper" is now disturbance="wheel_sine"'):
        old = fpid_core.simulate(ref, fpid_core.Kanayama(), disturbance="paper")
    new = fpid_core.simulate(ref, fpid_core.Kanayama(), disturbance="wheel_sine")
    np.testing.assert_array_equal(old.pose, new.pose)
    assert not np.array_equal(new.pose, fpid_core.simulate(ref, fpid_core.Kanayama()).pose)


def test_recipe_old_name():
    from fpid_core.tuning.recipes import get_recipe

    with pytest.warns(DeprecationWarning, match='recipe="paper" is now recipe="literal"'):
        assert get_recipe("paper") is fpid_core.RECIPES["literal"]


def test_config_old_spellings_warn_with_the_file_location():
    text = "[reference]\npath = 'infinity'\nstart = 'paper'\n[disturbance]\ntype = 'paper'\n"
    cfg = config.loads(text, source="old.toml")
    with pytest.warns(DeprecationWarning, match=r'old.toml: \[reference\] start = "paper" is now "nominal"'):
        ref = cfg.reference()
    np.testing.assert_array_equal(ref.initial_pose, config.loads("[reference]\nstart = 'nominal'\n").reference().initial_pose)
    with pytest.warns(DeprecationWarning, match=r'old.toml: \[disturbance\] type = "paper" is now "wheel_sine"'):
        assert cfg.disturbance() == "wheel_sine"
    old = config.loads("[optimizer]\nrecipe = 'paper'\n", source="old.toml")
    with pytest.warns(DeprecationWarning, match=r'old.toml: \[optimizer\] recipe = "paper" is now "literal"'):
        assert old.tune_options() == (None, {"recipe": "literal"})


def test_cli_old_spellings_say_the_new_name(capsys):
    assert main(["bound", "--case", "star", "--integration", "paper", "--starts", "1", "--max-nfev", "1"]) == 0
    assert "fpid bound: --integration paper is now --integration heading_first" in capsys.readouterr().err


def test_records_fpid_wrote_are_read_without_a_warning():
    from fpid_core.paper import protocol
    from fpid_core.tuning.records import robot_from_record

    assert robot_from_record({"wheel_sign": "paper", "integration": "paper"}) == fpid_core.Robot()
    assert protocol.robot_of({"integration": "paper"}).integration == "heading_first"


def test_every_old_spelling_has_a_new_name_that_differs():
    for kind, names in _names.RENAMED.items():
        for old, new in names.items():
            assert old in ("paper", "strict") and new != old


def test_the_core_takes_the_current_names_only():
    from fpid_core import _core

    p = _core.RobotParams()
    assert (p.wheel_sign, p.integration) == ("left_minus_right", "heading_first")
    for field, new in (("wheel_sign", "left_minus_right"), ("integration", "heading_first")):
        setattr(p, field, new)
        assert getattr(p, field) == new
        with pytest.raises(ValueError, match=f"{field} must be one of {new}"):
            setattr(p, field, "paper")
    run = fpid_core.simulate(fpid_core.trajectories.circle(1.0, 0.2, duration=2.0), fpid_core.Kanayama())
    assert set(run.metrics) == {"after_first_update", "all_samples"}


def test_the_architecture_page_lists_every_rename():
    from pathlib import Path

    text = (Path(__file__).resolve().parents[1] / "docs" / "architecture.md").read_text(encoding="utf-8")
    for names in _names.RENAMED.values():
        for old, new in names.items():
            assert f'| `"{old}"` | `"{new}"` |' in text


def test_a_01_metrics_key_still_finds_its_window():
    run = fpid_core.simulate(circle(1.0, 0.5, duration=2.0), fpid_core.Kanayama())
    with pytest.warns(DeprecationWarning, match='window="paper" is now window="after_first_update"'):
        assert run.metrics["paper"] is run.metrics["after_first_update"]
    with pytest.warns(DeprecationWarning, match='window="strict" is now window="all_samples"'):
        assert run.mse("strict") == run.mse("all_samples")
    with pytest.raises(KeyError):
        run.metrics["nope"]


def test_a_01_results_file_is_read_with_its_windows_renamed():
    from fpid_core.paper import protocol

    case = {"paper": {"mse_x": 1.0}, "strict": {"mse_x": 2.0}, "diverged": False}
    published = {"star": {"mse_x": 3.0, "mse_y": 4.0, "mse_theta": 5.0}}
    old = {"schema": "fpid-protocol/1", "paper": published, "runs": {"100": {"limited": {"star": {"v": {"cases": {"star": case}}}}}}}
    new = protocol.upgrade(old)
    assert new["schema"] == protocol.SCHEMA == "fpid-protocol/2"
    got = new["runs"]["100"]["limited"]["star"]["v"]["cases"]["star"]
    assert got == {"after_first_update": {"mse_x": 1.0}, "all_samples": {"mse_x": 2.0}, "diverged": False}
    assert new["paper"] == published  # the published cells are not a window pair
    assert protocol.upgrade(new) == new
    with pytest.raises(ValueError, match="results schema must be one of 'fpid-protocol/1', 'fpid-protocol/2'"):
        protocol.upgrade({"schema": "fpid-results/1"})


def test_a_hand_built_case_with_the_old_disturbance_name_still_runs():
    import copy

    from fpid_core.paper import experiments

    cfg = copy.deepcopy(experiments.DEFAULT)
    cfg["cases"]["star_robust"]["disturbance"] = "paper"
    experiments.validate_config(cfg)
    spec, gains = cfg["controllers"]["kanayama"], [10.0, 64.0, 16.0]
    with pytest.warns(DeprecationWarning, match='disturbance="paper" is now disturbance="wheel_sine"'):
        old = experiments.simulate_case(cfg, spec, gains, "star_robust")
    new = experiments.simulate_case(experiments.DEFAULT, spec, gains, "star_robust")
    assert old.metrics["after_first_update"] == new.metrics["after_first_update"]
    cfg["cases"]["star_robust"]["disturbance"] = "wind"
    with pytest.raises(ValueError, match=r'\[cases\.star_robust\] disturbance: must be left out, "none" or "wheel_sine", got "wind"'):
        experiments.validate_config(cfg)


def test_docs_and_examples_teach_no_old_spelling():
    # What a user copies (README, docs pages, examples) uses the current names; a page may name an old spelling
    # only where it says it is old (a line mentioning "0.1", "old" or "still").
    import re
    from pathlib import Path

    from fpid_core import _compat

    root = Path(__file__).resolve().parents[1]
    files = [root / "README.md", *sorted((root / "docs").glob("*.md")), *sorted((root / "examples").glob("*.py"))]
    windows = "|".join(_names.RENAMED["window"])
    patterns = [re.compile(rf'metrics\[["\']({windows})["\']\]'),
                re.compile(r'\b(?:integration|wheel_sign|disturbance|start|setting|recipe)\s*=\s*["\']paper["\']'),
                *(re.compile(rf"\b(?:import|from)\s+{re.escape(old)}\b") for old in _compat.MOVED)]
    found = []
    for path in files:
        for i, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            if any(p.search(line) for p in patterns) and not re.search(r"\b(0\.1|old|still)\b", line):
                found.append(f"{path.relative_to(root)}:{i}: {line.strip()}")
    assert found == []


def test_the_literal_settings_old_name_warns_and_is_the_same_object():
    from fpid_core.paper import experiments

    with pytest.warns(DeprecationWarning, match=r"experiments.PAPER is now fpid_core.paper.experiments.LITERAL; "
                                                r"the old name will be removed in fpid 0.4"):
        assert experiments.PAPER is experiments.LITERAL
    assert experiments.LITERAL["setting"] == "literal"
    with pytest.raises(AttributeError, match="has no attribute 'PAPERS'"):
        experiments.PAPERS


@pytest.mark.parametrize("module, old, new", [
    ("fpid_core", "paper_disturbance", "wheel_sine_disturbance"),
    ("fpid_core.plant", "paper_disturbance", "wheel_sine_disturbance"),
    ("fpid_core.plant.robot", "paper_disturbance", "wheel_sine_disturbance"),
    ("fpid_core.trajectories", "PAPER_START", "NOMINAL_START"),
    ("fpid_core.trajectories.paths", "PAPER_START", "NOMINAL_START"),
])
def test_renamed_attributes_warn_and_are_the_new_objects(module, old, new):
    import importlib

    mod = importlib.import_module(module)
    with pytest.warns(DeprecationWarning, match=rf"{module}.{old} is now {module}.{new}; the old name will be removed"):
        assert getattr(mod, old) is getattr(mod, new)


def test_robots_old_disturbance_method_warns_and_gives_the_same_values():
    t = np.linspace(0.0, 3.0, 31)
    with pytest.warns(DeprecationWarning, match="Robot.paper_disturbance is now Robot.wheel_sine_disturbance"):
        old = fpid_core.Robot.paper_disturbance(t)
    np.testing.assert_array_equal(old, fpid_core.Robot.wheel_sine_disturbance(t))
