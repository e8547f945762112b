"""The ready input files under examples/ (a study spec, a fit with its data) run as their comments say."""

from __future__ import annotations

import json
import runpy
import shutil
from pathlib import Path

import numpy as np
import pytest

from fpid_core.cli import main
from fpid_core.fuzzy import paper_flc

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def test_the_fit_example_fits_its_data_and_the_data_comes_from_its_script(tmp_path, capsys):
    folder = tmp_path / "fit"
    shutil.copytree(EXAMPLES / "fit", folder)
    runpy.run_path(str(folder / "make_measured.py"), run_name="__main__")
    assert (folder / "measured.csv").read_bytes() == (EXAMPLES / "fit" / "measured.csv").read_bytes()
    assert main(["fit", str(folder / "fit.toml"), "--out", str(tmp_path / "fitted")]) == 0
    record = json.loads((tmp_path / "fitted" / "fit.json").read_text())
    data = np.loadtxt(folder / "measured.csv", delimiter=",", skiprows=1)
    start = float(np.sqrt(np.mean((paper_flc().evaluate(data[:, :2]) - data[:, 2]) ** 2)))
    assert len(record["names"]) == 12 and record["rmse"] < 0.5 * start, (record["rmse"], start)


def test_the_study_example_runs_and_reports(tmp_path, capsys):
    pytest.importorskip("dask")
    out = tmp_path / "robustness"
    assert main(["study", str(EXAMPLES / "study" / "robustness.toml"), "--out", str(out), "--workers", "0"]) == 0
    assert main(["study-report", str(out)]) == 0
    report = capsys.readouterr().out
    assert "fuzzy_pid" in report and "kanayama" in report


def test_the_plants_study_example_runs_and_reports_both_plants(tmp_path, capsys):
    pytest.importorskip("dask")
    pytest.importorskip("mujoco", reason="MuJoCo is not installed (pip install 'fpid[physics]')")
    out = tmp_path / "plants"
    assert main(["study", str(EXAMPLES / "study" / "plants.toml"), "--out", str(out), "--workers", "0"]) == 0
    assert main(["study-report", str(out), "--no-plot"]) == 0
    report = capsys.readouterr().out
    for controller in ("fuzzy_pid", "kanayama"):
        for plant in ("kinematic", "mujoco"):
            assert f"| {controller} | default | {plant} | 1 | 0 |" in report, (controller, plant)
