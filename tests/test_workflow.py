"""The documented command-line workflow end to end, for every controller type and every path kind:
``fpid config`` -> edit -> ``fpid tune`` -> ``fpid simulate`` with ``gains_from`` the tune result -> ``fpid plot``.

Budgets are tiny (2 fireflies, 2 generations) and paths short, so each chain takes about a second.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from fpid_core import load_result, plotting
from fpid_core._io import decode_nonfinite
from fpid_core.cli import default_config_text, main

CONTROLLERS = ("fuzzy_pid", "pid", "kanayama")
# What a user writes in place of the default's `path = "infinity"` line, per path kind (short durations).
PATHS = {
    "infinity": 'path = "infinity"\nduration = 8.0',
    "star": 'path = "star"\nduration = 8.0',
    "circle": 'path = "circle"\nradius = 1.0\nspeed = 0.5\nduration = 6.0',
    "line": 'path = "line"\nstart = [0.0, 0.0]\nheading = 0.5\nspeed = 0.3\nduration = 6.0',
    "lissajous": 'path = "lissajous"\nax = 1.0\nay = 0.5\nfx = 0.05\nfy = 0.1\nduration = 8.0',
    "waypoints": 'path = "waypoints"\npoints = [[0.0, 0.0], [1.0, 1.0], [2.0, 0.0], [3.0, 1.0]]\nspeed = 0.5',
    "samples": 'path = "samples"\nfile = "my_path.csv"',
}
# Paths whose builder has no `heading` keyword (line's `heading` is its direction), or no `dt` (samples).
NO_HEADING = ("line", "waypoints", "samples")


def edited_config(folder: Path, path: str, controller: str) -> str:
    """The default configuration as a user edits it for ``path`` and ``controller``, with a tiny budget."""
    text = default_config_text().replace('\npath = "infinity"', '\n' + PATHS[path])
    if path in NO_HEADING:
        text = text.replace('heading = "chord"', "")
    if path == "samples":
        text = text.replace("dt = 0.1 ", "")
        t = np.arange(0.0, 6.01, 0.1)
        rows = "\n".join(f"{a:.1f},{np.cos(a / 3):.12g},{np.sin(a / 3):.12g}" for a in t)
        (folder / "my_path.csv").write_text("t,x,y\n" + rows + "\n")
    # One optimizer with a tiny budget and the unit cost (the commented block of the default), so a chain
    # takes a second and the tuned cost is the simulated mse_path.
    return (
        text.replace('kind = "fuzzy_pid"', f'kind = "{controller}"')
        .replace('recipe = "default"', 'recipe = "literal"')
        .replace('# name = "firefly"', 'name = "firefly"')
        .replace("# n = 20", "n = 2")
        .replace("# generations = 1000", "generations = 2")
        .replace("# [cost]\n# window", "[cost]\nwindow")
        .replace("# weights = ", "weights = ")
        .replace("# smoothness = ", "smoothness = ")
    )


def use_tuned_gains(text: str, result: str) -> str:
    """Uncomment the default's ``gains_from`` line, pointing it at ``result``."""
    line = '# gains_from = "fpid-tune/result.json"'
    assert line in text
    return text.replace(line, f'gains_from = "{result}"')


@pytest.mark.parametrize("path", PATHS)
@pytest.mark.parametrize("controller", CONTROLLERS)
def test_config_tune_simulate_plot(tmp_path, monkeypatch, capsys, controller, path):
    monkeypatch.chdir(tmp_path)
    assert main(["config"]) == 0
    cfg = tmp_path / "my.toml"
    cfg.write_text(edited_config(tmp_path, path, controller))
    capsys.readouterr()
    assert main(["tune", "my.toml"]) == 0, capsys.readouterr().err
    result = load_result(tmp_path / "fpid-tune" / "result.json")
    assert result.settings["controller"]["kind"] == controller
    cfg.write_text(use_tuned_gains(cfg.read_text(), "fpid-tune/result.json"))
    assert main(["simulate", "my.toml", "--no-plots"]) == 0, capsys.readouterr().err
    # A diverged run's MSEs are +inf, written as "inf" (strict JSON has no Infinity).
    data = decode_nonfinite(json.loads((tmp_path / "fpid-simulate" / "simulation.json").read_text()))
    assert data["controller"] == controller and data["gains"] == result.x.tolist()
    (run,) = data["runs"].values()
    assert set(run["metrics"]) == {"after_first_update", "all_samples"}
    # The simulation of the tuned gains on the tuned scenario costs what the tuning reported.
    if not run["diverged"]:
        m = run["metrics"]["after_first_update"]
        assert m["mse_x"] + m["mse_y"] + m["mse_theta"] == pytest.approx(result.fun, rel=1e-9)
    if path != "infinity":
        # Rendering is the same for every path (and costs seconds): the other paths check what is drawn.
        drawn = {}
        monkeypatch.setattr(plotting, "figure_set", lambda runs, folder, **kw: drawn.setdefault(kw["case"], runs))
    assert main(["plot", "fpid-tune/result.json", "--out", "figures"]) == 0, capsys.readouterr().err
    if path == "infinity":
        assert (tmp_path / "figures" / "infinity_path.png").stat().st_size > 0
    else:
        (case, runs), = drawn.items()
        assert case == path and runs["tuned"].metrics == run["metrics"]


def test_the_installed_command_runs_the_chain(tmp_path):
    """The same chain through ``python -m fpid_core`` in a fresh process."""

    def fpid(*args: str) -> str:
        done = subprocess.run([sys.executable, "-m", "fpid_core", *args], cwd=tmp_path, capture_output=True,
                              text=True, env={**os.environ, "MPLBACKEND": "Agg"})
        assert done.returncode == 0, done.stderr
        return done.stdout

    (tmp_path / "my.toml").write_text(fpid("config"))
    text = edited_config(tmp_path, "circle", "pid")
    (tmp_path / "my.toml").write_text(text)
    assert "next: set [controller] gains_from" in fpid("tune", "my.toml")
    (tmp_path / "my.toml").write_text(use_tuned_gains(text, "fpid-tune/result.json"))
    assert "circle: PID" in fpid("simulate", "my.toml")
    assert (tmp_path / "fpid-simulate" / "circle_path.png").stat().st_size > 0
    fpid("plot", "fpid-tune/result.json")
    assert (tmp_path / "fpid-tune" / "result" / "circle_path.png").stat().st_size > 0


def test_simulate_runs_every_scenario(tmp_path, capsys):
    """One run per [[scenario]] besides the nominal one, each in simulation.json."""
    text = edited_config(tmp_path, "circle", "kanayama").replace("# gains = [10.0", "gains = [10.0")
    text += '[[scenario]]\nstart = [0.9, -0.1, 1.5]\ndisturbance = "wheel_sine"\n[[scenario]]\nweight = 2.0\n'
    (tmp_path / "my.toml").write_text(text)
    out = tmp_path / "sim"
    assert main(["simulate", str(tmp_path / "my.toml"), "--out", str(out), "--no-plots"]) == 0
    printed = capsys.readouterr().out
    assert all(f"{n}: Kanayama" in printed for n in ("circle", "circle_scenario1", "circle_scenario2"))
    runs = json.loads((out / "simulation.json").read_text())["runs"]
    assert list(runs) == ["circle", "circle_scenario1", "circle_scenario2"]
    assert runs["circle_scenario1"]["initial_pose"] == [0.9, -0.1, 1.5]
    assert runs["circle_scenario1"]["disturbance"] == "wheel_sine" and runs["circle"]["disturbance"] == "none"
    assert runs["circle_scenario2"]["metrics"] == runs["circle"]["metrics"]  # only the weight differs
    assert runs["circle_scenario1"]["metrics"] != runs["circle"]["metrics"]
    assert not list(out.glob("*.png"))


def test_simulate_writes_into_a_default_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    text = edited_config(tmp_path, "line", "kanayama").replace("# gains = [10.0", "gains = [10.0")
    (tmp_path / "my.toml").write_text(text)
    assert main(["simulate", "my.toml"]) == 0
    assert json.loads((tmp_path / "fpid-simulate" / "simulation.json").read_text())["gains"] == [10.0, 64.0, 16.0]
    assert (tmp_path / "fpid-simulate" / "line_path.png").stat().st_size > 0


def test_the_default_configuration_tunes_with_the_default_recipe(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    text = default_config_text().replace('\npath = "infinity"', '\n' + PATHS["circle"])
    (tmp_path / "my.toml").write_text(text)
    assert main(["tune", "my.toml"]) == 0, capsys.readouterr().err
    result = load_result(tmp_path / "fpid-tune" / "result.json")
    assert result.recipe.name == "default" and result.warnings == ()
    # A staged recipe checkpoints too: resuming the finished run reads its stages back, to the same result.
    assert main(["tune", "my.toml", "--resume"]) == 0, capsys.readouterr().err
    again = load_result(tmp_path / "fpid-tune" / "result.json")
    assert np.array_equal(again.x, result.x) and again.fun == result.fun and again.settings == result.settings


def test_the_tune_hint_works_from_the_configuration_folder_and_gains_from_is_noted(tmp_path, monkeypatch, capsys):
    # gains_from is read relative to the TOML file: the hint `fpid tune` prints is too, so pasting it into a
    # configuration that sits in another folder than the one fpid runs in finds the result.
    monkeypatch.chdir(tmp_path)
    (tmp_path / "cfg").mkdir()
    text = edited_config(tmp_path / "cfg", "circle", "pid")
    (tmp_path / "cfg" / "my.toml").write_text(text)
    assert main(["tune", "cfg/my.toml"]) == 0
    out = capsys.readouterr().out
    hint = out.split("next: set [controller] ", 1)[1].split(" and run", 1)[0]
    assert hint == 'gains_from = "../fpid-tune/result.json"'
    (tmp_path / "cfg" / "my.toml").write_text(use_tuned_gains(text, "../fpid-tune/result.json"))
    assert main(["simulate", "cfg/my.toml", "--no-plots"]) == 0
    # The same configuration tuned again: the gains it names are not used, and fpid says so.
    capsys.readouterr()
    assert main(["tune", "cfg/my.toml", "--out", "again"]) == 0
    assert "note: [controller] gains_from not used: fpid tune searches the gains" in capsys.readouterr().err
