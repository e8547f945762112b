"""tools/sim2sim.py (issue 29): the committed sim-to-sim record re-simulates, its kinematic numbers are the held-out
run's, and docs/physics.md renders from it."""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import pytest

from fpid_core._io import decode_nonfinite

pytest.importorskip("mujoco", reason="MuJoCo is not installed (pip install 'fpid[physics]')")

ROOT = Path(__file__).resolve().parents[1]
TOOL = ROOT / "tools" / "sim2sim.py"
RECORD = ROOT / "docs" / "sim2sim.json"


def _load(path: Path):
    return decode_nonfinite(json.loads(path.read_text()))


@pytest.fixture(scope="module")
def first_seed(tmp_path_factory):
    out = tmp_path_factory.mktemp("sim2sim") / "sim2sim.json"
    done = subprocess.run([sys.executable, str(TOOL), "--seeds", "1", "--no-figures", "--out", str(out)],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout + done.stderr
    return _load(out)


def test_the_committed_record_re_simulates_bit_for_bit(first_seed):
    committed = _load(RECORD)
    assert first_seed["plant"] == committed["plant"] and first_seed["mapping"] == committed["mapping"]
    seed = first_seed["seeds"][0]
    mine = [r for r in committed["runs"] if r["seed"] == seed]
    assert len(first_seed["runs"]) == len(mine) == 8
    for a, b in zip(first_seed["runs"], mine):
        assert a == b


def test_the_kinematic_numbers_are_the_held_out_run_s(first_seed):
    results = _load(ROOT / "docs" / "results.json")
    for r in first_seed["runs"]:
        stored = results["runs"][str(r["seed"])]["limited"][r["path"]][r["controller"]]["cases"][r["case"]]
        assert all(r["kinematic"][c] == stored["after_first_update"][c] for c in ("mse_x", "mse_y", "mse_theta"))
        assert r["kinematic"]["lost"] == stored["lost"]


def test_the_record_says_where_and_how_it_was_measured():
    m = _load(RECORD)["machine"]
    for key in ("cpu", "cores", "load_average_start", "load_average_end", "fpid", "numpy", "mujoco", "wall_s",
                "dynamic_rollouts", "processes"):
        assert m.get(key) is not None, key
    assert m["processes"] <= 2 and m["dynamic_rollouts"] == 20 * 8


def test_physics_md_renders_the_table_from_the_record():
    spec = importlib.util.spec_from_file_location("render_readme", ROOT / "tools" / "render_readme.py")
    R = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(R)
    body = R.renderers(ROOT)["sim2sim"]()
    text = (ROOT / "docs" / "physics.md").read_text()
    assert body and body in text
    rows = [line for line in body.splitlines() if line.startswith("| ") and "MSE" in line]
    assert len(rows) == 12


def test_results_md_says_how_the_controllers_fare_on_the_dynamic_plant():
    from fpid_core.report.protocol import sim2sim_text

    record = _load(RECORD)
    lines = sim2sim_text(record, len(record["seeds"]))
    assert lines[0] == "## On a physical robot model"
    for role, key in record["controllers"].items():
        worse = sum(c[role]["dynamic"] > c[role]["kinematic"] for c in record["cells"])
        lost = sum(r["dynamic"]["lost"] for r in record["runs"] if r["controller"] == key)
        assert f"worse at the median in {worse} of 12 cells, {lost} lost run" in lines[2]
    assert "\n".join(lines) in (ROOT / "docs" / "results.md").read_text()
