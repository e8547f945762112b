"""A study's plants axis (issue 29): tuned controllers judged on the kinematic robot and on dynamic MuJoCo plants,
Monte Carlo over the dynamic plant's mass, friction and torque limit, every key checked before any work."""

from __future__ import annotations

import math
import sys

import pytest

pq = pytest.importorskip("pyarrow.parquet")
pytest.importorskip("distributed")
pytest.importorskip("mujoco", reason="MuJoCo is not installed (pip install 'fpid[physics]')")

from fpid_core import Robot, simulate  # noqa: E402
from fpid_core.plant import MujocoRobot  # noqa: E402
from fpid_core import study  # noqa: E402
from fpid_core.study import report, tasks  # noqa: E402

PLANTS = """
name = "plants"
[axes]
paths = [{ path = "infinity", duration = 6.0 }]
controllers = ["kanayama"]
optimizers = [{ optimizer = "pso", n = 4, generations = 2 }]
seeds = [0]
plants = ["kinematic", "mujoco", { plant = "mujoco", friction = 0.3 }]
[monte_carlo]
n = 3
seed = 3
batch = 2
[monte_carlo.perturb]
start_lateral = { normal = [0.0, 0.05] }
delay_steps = { choice = [0, 1] }
body_mass = { uniform = [3.0, 6.0] }
friction = { uniform = [0.2, 1.0] }
motor_torque = { uniform = [0.3, 2.0] }
"""
DYNAMIC = ("body_mass", "friction", "motor_torque")


def _rows(folder):
    return sorted(pq.read_table(folder / "rows").to_pylist(), key=lambda r: (r["plant"], r["evaluation"]))


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("plants") / "out"
    spec = study.loads(PLANTS)
    summary = study.run(spec, out)
    # one tuning; per plant 2 batches of the 3 runs, and on each dynamic plant its unperturbed run
    assert summary["ran"] == summary["tasks"] == 1 + 3 * 2 + 2 and summary["failed_rows"] == 0
    return spec, out


def test_every_plant_has_its_rows_and_the_perturbations_it_has(run):
    spec, out = run
    rows = _rows(out)
    assert len(rows) == 1 + 3 + 2 * (1 + 3)
    assert {r["plant"] for r in rows} == {"kinematic", "mujoco", "mujoco(friction=0.3)"}
    for r in rows:
        kinematic = r["plant"] == "kinematic"
        if r["kind"] == "nominal":
            assert r["evaluation"] == -1 and all(r[k] is None for k in (*DYNAMIC, "delay_steps", "start_lateral"))
            continue
        assert all((r[k] is None) == kinematic for k in DYNAMIC), r
        assert (r["delay_steps"] is None) == (not kinematic)
    # Common random numbers: evaluation i starts at the same offset on every plant.
    starts = {}
    for r in rows:
        if r["kind"] == "monte_carlo":
            starts.setdefault(r["evaluation"], set()).add(r["start_lateral"])
    assert len(starts) == 3 and all(len(v) == 1 for v in starts.values())
    # A drawn value replaces the plant's own: the two dynamic plants differ only in the friction every run draws.
    cell = "mse_path_after_first_update"
    by_plant = {plant: [r[cell] for r in rows if r["plant"] == plant] for plant in ("kinematic", "mujoco",
                                                                                   "mujoco(friction=0.3)")}
    assert by_plant["mujoco"][0] != by_plant["mujoco(friction=0.3)"][0]  # the unperturbed runs
    assert by_plant["mujoco"][1:] == by_plant["mujoco(friction=0.3)"][1:]
    assert by_plant["kinematic"][0] != by_plant["mujoco"][0]


def test_a_dynamic_row_is_the_run_of_its_plant_bit_for_bit(run):
    spec, out = run
    rows = _rows(out)
    (t, _), = tasks.plan(spec)
    controller = tasks.tuned_controller(tasks.run_tuning(spec, t)["tuned"])
    ref = t.path.reference(0.1)
    nominal = next(r for r in rows if r["plant"] == "mujoco(friction=0.3)" and r["kind"] == "nominal")
    direct = simulate(ref, controller, MujocoRobot.matching(Robot(), friction=0.3))
    assert nominal["mse_path_all_samples"] == direct.metrics["all_samples"]["mse_path"]
    r = next(r for r in rows if r["plant"] == "mujoco" and r["evaluation"] == 2)
    x0, y0, th0 = ref.initial_pose  # the paper's start, as a kinematic study's runs use
    lat = r["start_lateral"]
    plant = MujocoRobot(**{k: r[k] for k in DYNAMIC})
    direct = simulate(ref, controller, plant, initial_pose=(x0 - math.sin(th0) * lat, y0 + math.cos(th0) * lat, th0))
    for c in ("mse_x", "mse_theta", "mse_path"):
        assert r[f"{c}_after_first_update"] == direct.metrics["after_first_update"][c]
    assert r["lost"] == direct.lost


def test_the_dynamic_plant_s_monte_carlo_runs_in_dask_workers_with_the_same_rows(run, tmp_path):
    import distributed

    spec, out = run
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as cluster, \
            distributed.Client(cluster) as client:
        study.run(study.loads(PLANTS), tmp_path / "out", client=client)
    drop = ("wall_time_s",)
    assert [{k: v for k, v in r.items() if k not in drop} for r in _rows(tmp_path / "out")] == \
        [{k: v for k, v in r.items() if k not in drop} for r in _rows(out)]


def test_the_report_shows_the_plant_and_a_resume_runs_nothing(run, tmp_path):
    spec, out = run
    summary = report.summarize(report.read_rows(out))
    assert [s["plant"] for s in summary] == ["kinematic", "mujoco", "mujoco(friction=0.3)"]
    assert all(s["seeds"] == 1 and s["mc_runs"] == 3 for s in summary)
    text = report.markdown(summary, spec.name)
    assert "| optimizer | plant |" in text and "| mujoco(friction=0.3) | 1 |" in text
    again = study.run(spec, out, resume=True)
    assert again["ran"] == 0 and again["skipped"] == again["tasks"] and again["damaged"] == []


def test_a_kinematic_study_keeps_its_task_keys():
    head, _ = PLANTS.split("[monte_carlo.perturb]")
    perturb = "[monte_carlo.perturb]\nstart_lateral = { normal = [0.0, 0.05] }\n"
    plain = study.loads(head.replace('plants = ["kinematic", "mujoco", { plant = "mujoco", friction = 0.3 }]\n', "")
                        + perturb)
    both = study.loads(head + perturb)
    keys = [m.key for _, batches in tasks.plan(plain) for m in batches]
    kinematic = [m.key for _, batches in tasks.plan(both) for m in batches if not m.plant.dynamic]
    assert keys == kinematic and len(keys) == 2
    assert [t.key for t, _ in tasks.plan(plain)] == [t.key for t, _ in tasks.plan(both)]


@pytest.mark.parametrize(
    "change, message",
    [
        (('"kinematic", "mujoco",', '"kinematic", "mujoko",'),
         r"\[axes\] plants\[1\].plant: unknown plant \"mujoko\" \(did you mean 'mujoco'\?\)"),
        (("friction = 0.3 }", "friction = -1.0 }"), r"\[axes\] plants\[2\]: mujoco\(friction=-1.0\): friction must be > 0"),
        (("friction = 0.3 }", "half_track = 0.2 }"),
         r"\[axes\] plants\[2\].half_track: the dynamic plant takes it from the robot it stands for: set it in \[robot\]"),
        (("friction = 0.3 }", "fricton = 0.3 }"), r"\[axes\] plants\[2\].fricton: unknown key \(did you mean 'friction'\?\)"),
        (('"kinematic", "mujoco",', '{ plant = "kinematic", friction = 1.0 }, "mujoco",'),
         r"\[axes\] plants\[0\].friction: the kinematic plant is the robot of \[robot\]"),
        (('"kinematic", "mujoco",', '"mujoco", "mujoco",'), r"\[axes\] plants: names the same value twice"),
        (('"kinematic", "mujoco",', '"mujoco", 3,'), r"\[axes\] plants\[1\]: must be a plant name"),
        (('plants = ["kinematic", "mujoco", { plant = "mujoco", friction = 0.3 }]', 'plants = ["kinematic"]'),
         r"\[monte_carlo.perturb\] body_mass: no plant of axes.plants \(kinematic\) has it: it perturbs the dynamic plant"),
        (('plants = ["kinematic", "mujoco", { plant = "mujoco", friction = 0.3 }]', 'plants = ["mujoco"]'),
         r"\[monte_carlo.perturb\] delay_steps: no plant of axes.plants \(mujoco\) has it: it perturbs the kinematic robot"),
        (('plants = ["kinematic", "mujoco", { plant = "mujoco", friction = 0.3 }]', "plants = []"),
         r"\[axes\] plants: must be a non-empty list"),
        (("motor_torque = { uniform = [0.3, 2.0] }", "motor_torque = { uniform = [-1.0, 2.0] }"),
         r"motor_torque.uniform: -1.0 cannot be run: motor_torque must be > 0, got -1.0"),
        (("body_mass = { uniform = [3.0, 6.0] }", "body_mass = { choice = [3.0, 0.0] }"),
         r"body_mass.choice: 0.0 cannot be run: body_mass must be > 0, got 0.0"),
        (("[monte_carlo]", "[robot]\ndelay_steps = 1\n[monte_carlo]"),
         r"\[axes\] plants\[1\]: mujoco: MujocoRobot does not model the kinematic robot's delay_steps"),
        (("friction = 0.3 }", "timestep = 0.003 }"),
         r"\[axes\] plants\[2\]: mujoco\(timestep=0.003\): timestep must divide dt = 0.1"),
        (("n = 3\n", "n = 100000\n"), r"the number of tasks of the study .* on 3 plant\(s\)\) is 150003, more than"),
    ],
)
def test_a_bad_plant_or_plant_perturbation_is_refused_before_any_work(change, message):
    old, new = change
    assert old in PLANTS
    with pytest.raises(study.SpecError, match=message):
        study.loads(PLANTS.replace(old, new, 1))


def test_a_mujoco_plant_without_mujoco_is_refused_before_any_work(monkeypatch):
    monkeypatch.setitem(sys.modules, "mujoco", None)
    with pytest.raises(study.SpecError, match=r"\[axes\] plants\[1\].plant: the mujoco plant needs MuJoCo: pip install"):
        study.loads(PLANTS)


def test_a_drawn_value_the_dynamic_plant_refuses_is_a_row_with_the_error(tmp_path):
    text = (PLANTS.replace('"kinematic", "mujoco", { plant = "mujoco", friction = 0.3 }', '"kinematic", "mujoco"')
            .replace("body_mass = { uniform = [3.0, 6.0] }", "body_mass = { normal = [-1.0, 0.1] }"))
    summary = study.run(study.loads(text), tmp_path / "out")
    rows = _rows(tmp_path / "out")
    refused = [r for r in rows if r["plant"] == "mujoco" and r["kind"] == "monte_carlo"]
    assert summary["failed_rows"] == len(refused) == 3
    assert all(r["error"].startswith("ValueError: body_mass must be > 0") and r["lost"] is None for r in refused)
    assert all(r["error"] is None for r in rows if r not in refused)
