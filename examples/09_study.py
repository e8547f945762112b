"""Example 9: a small study - two controllers tuned on two seeds, each judged on perturbed robots
===============================================================================================

A study crosses paths x controllers x optimizers x seeds, tunes every combination, and runs each tuned
controller on Monte Carlo perturbations of the robot (start pose, wheel disturbance, wheel radii, slip,
actuation delay). ``fpid study FILE.toml`` runs it on Dask (docs/study.md); here the same spec runs serially
in this process, sized to take seconds, and its rows are summarised and drawn. It needs pyarrow
(``pip install "fpid[study]"``) for the rows it writes.

Run: ``python examples/09_study.py`` (``--runs`` perturbed runs per tuned controller).
"""

import argparse
import tempfile
from pathlib import Path

from fpid_core import study
from fpid_core.plotting.study import study_figure
from fpid_core.study.report import markdown, read_rows, summarize

parser = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
parser.add_argument("--runs", type=int, default=40)
args = parser.parse_args()

# %%
# The spec, as a TOML file would hold it (examples/study/robustness.toml is a larger one). The optimizer is
# the default recipe, the one ``fpid_core.tune`` uses; a few seconds for the four tunings on one core.
spec = study.loads(f"""
name = "small"

[axes]
paths = [{{ path = "circle", radius = 1.0, speed = 0.2, duration = 20.0 }}]
controllers = ["fuzzy_pid", "kanayama"]
optimizers = ["default"]
seeds = [0, 1]

[robot]
wheel_speed_limit = 1.5
wheel_accel_limit = 2.5

[tuning]
threads = 1

[monte_carlo]
n = {args.runs}
seed = 7
[monte_carlo.perturb]
start_lateral = {{ normal = [0.0, 0.05] }}
disturbance_amplitude = {{ uniform = [0.0, 0.1] }}
disturbance_frequency = {{ fixed = 2.0 }}
radius_scale = {{ normal = [1.0, 0.02] }}
slip = {{ uniform = [0.0, 0.05] }}
delay_steps = {{ choice = [0, 1] }}
""")

# %%
# Run it serially (``client=None``); ``fpid study`` would hand the same tasks to a Dask cluster.
out = Path(tempfile.mkdtemp()) / "small"
done = study.run(spec, out)
print(f"{done['tasks']} tasks, {done['ran']} ran, {done['elapsed_s']:.1f} s")

# %%
# One row per tuning (``kind = "nominal"``) and per perturbed run (``"monte_carlo"``); the summary is what
# ``fpid study-report`` prints, the figure what it draws.
rows = read_rows(out)
print(len(rows), "rows; columns:", ", ".join(sorted(rows[0])[:8]), "...")
print(markdown(summarize(rows), spec.name))
study_figure(rows, title="small study", path="study.png")
