"""The numbered examples are the tutorial: each one runs to the end (with small budgets)."""

import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


@pytest.mark.parametrize(
    ("script", "args"),
    [
        ("01_paper_flc.py", []),
        ("02_simulate.py", []),
        ("03_tune_infinity.py", ["--generations", "3", "--fireflies", "4"]),
        ("05_fit_fis.py", []),
        ("06_export_c.py", ["--generations", "2"]),
        ("07_tune_fis.py", ["--generations", "2"]),
        ("08_robustness_baselines.py", ["--generations", "2"]),
        ("09_study.py", ["--runs", "3"]),
        ("10_formats.py", []),
        ("11_your_path.py", ["--generations", "2"]),
    ],
)
def test_example_runs(script, args, tmp_path):
    if script == "09_study.py":
        pytest.importorskip("pyarrow", reason="the study example writes its rows with pyarrow (the study extra)")
    # A deprecated spelling in the tutorial is an error, as in the suite (a user copies what it teaches).
    done = subprocess.run(
        [sys.executable, "-W", "error::DeprecationWarning", str(EXAMPLES / script), *args], cwd=tmp_path,
        capture_output=True, text=True, timeout=300,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip()
