"""fpid study: the spec's checks, identical rows serially / on a LocalCluster / on an external scheduler,
resume after an interruption, failed tasks as rows, and a zero perturbation that reproduces the nominal cells."""

from __future__ import annotations

import os
import json
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

pq = pytest.importorskip("pyarrow.parquet")
distributed = pytest.importorskip("distributed")

from fpid_core import study  # noqa: E402
from fpid_core.cli.main import main  # noqa: E402
from fpid_core.study import tasks  # noqa: E402
from fpid_core.study.report import read_rows  # noqa: E402

SMALL = """
name = "small"
[axes]
paths = [{ path = "circle", radius = 1.0, speed = 0.2, duration = 8.0 }, { path = "infinity", duration = 10.0 }]
controllers = ["kanayama"]
optimizers = [{ optimizer = "pso", n = 4, generations = 2 }]
seeds = [0, 1]
[monte_carlo]
n = 5
seed = 3
batch = 2
[monte_carlo.perturb]
start_lateral = { normal = [0.0, 0.05] }
disturbance_amplitude = { uniform = [0.0, 0.2] }
radius_scale = { normal = [1.0, 0.02] }
delay_steps = { choice = [0, 1] }
"""


def _rows(folder: Path) -> list[dict]:
    rows = pq.read_table(folder / "rows").drop(["wall_time_s"]).to_pylist()
    return sorted(rows, key=lambda r: (r["task"], r["evaluation"]))


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    out = tmp_path_factory.mktemp("serial") / "out"
    summary = study.run(study.loads(SMALL), out)
    assert summary["ran"] == summary["tasks"] == 2 * 2 * (1 + 3) and summary["failed_rows"] == 0
    return out


def test_rows_are_one_per_task_and_evaluation(serial):
    rows = _rows(serial)
    assert len(rows) == 4 * (1 + 5)
    assert set(rows[0]) == set(study.COLUMNS) - {"wall_time_s"}
    keys = [(r["path"], r["seed"], r["evaluation"]) for r in rows]
    assert len(set(keys)) == len(keys)
    # Common random numbers: evaluation i draws the same perturbation for every path and seed.
    draws = {}
    for r in rows:
        if r["kind"] == "monte_carlo":
            draws.setdefault(r["evaluation"], set()).add((r["start_lateral"], r["radius_scale_left"], r["delay_steps"]))
    assert all(len(v) == 1 for v in draws.values()) and len(draws) == 5
    nominal = [r for r in rows if r["kind"] == "nominal"]
    assert all(r["start_lateral"] is None and r["mc_seed"] is None for r in nominal)


def test_a_local_cluster_gives_the_same_rows_bit_for_bit(serial, tmp_path):
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as cluster, \
            distributed.Client(cluster) as client:
        study.run(study.loads(SMALL), tmp_path / "out", client=client)
    assert _rows(tmp_path / "out") == _rows(serial)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def external_cluster():
    dask = shutil.which("dask", path=os.path.dirname(sys.executable)) or shutil.which("dask")
    if dask is None:
        pytest.skip("the dask command is not installed")
    address = f"tcp://127.0.0.1:{_free_port()}"
    procs = [subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", address.rsplit(":", 1)[1],
                               "--dashboard-address", ":0"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    for _ in range(2):
        procs.append(subprocess.Popen([dask, "worker", address, "--nthreads", "1", "--dashboard-address", ":0"],
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
    try:
        with distributed.Client(address, timeout="30s") as client:
            client.wait_for_workers(2, timeout=60)
        yield address, procs
    finally:
        for p in procs:
            p.kill()
            p.wait()


def test_an_external_scheduler_gives_the_same_rows_and_survives_a_killed_worker(serial, tmp_path, external_cluster):
    address, procs = external_cluster
    killed = []

    def progress(done, total, key):
        if done == 2 and not killed:  # SIGKILL one worker while tasks are still queued or running
            procs[1].send_signal(signal.SIGKILL)
            killed.append(key)

    with distributed.Client(address, timeout="30s") as client:
        study.run(study.loads(SMALL), tmp_path / "out", client=client, progress=progress)
    assert killed and procs[1].wait(timeout=10) == -signal.SIGKILL
    assert _rows(tmp_path / "out") == _rows(serial)


def test_an_interrupted_study_resumes_without_losing_or_duplicating_a_row(serial, tmp_path):
    out = tmp_path / "out"

    def stop(done, total, key):
        if done == 5:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        study.run(study.loads(SMALL), out, progress=stop)
    assert len(list((out / "rows").glob("*.parquet"))) == 5
    with pytest.raises(ValueError, match="pass --resume"):
        study.run(study.loads(SMALL), out)
    summary = study.run(study.loads(SMALL), out, resume=True)
    assert summary["skipped"] == 5 and summary["ran"] == summary["tasks"] - 5
    assert _rows(out) == _rows(serial)


def test_resume_checks_every_rows_file_and_runs_a_damaged_task_again(serial, tmp_path, capsys):
    out = tmp_path / "out"
    shutil.copytree(serial, out)
    files = sorted((out / "rows").glob("*.parquet"))
    tuning = next(f for f in files if f.name.startswith("t-"))
    batches = [f for f in files if f.name.startswith("m-")]
    tuning.write_bytes(tuning.read_bytes()[: tuning.stat().st_size // 2])  # truncated
    batches[0].write_bytes(b"")  # emptied
    batches[1].write_bytes(batches[2].read_bytes())  # overwritten by another task's rows
    damaged = {tuning, batches[0], batches[1]}
    spec = tmp_path / "small.toml"
    spec.write_text(SMALL)
    assert main(["study", str(spec), "--out", str(out), "--workers", "0", "--resume"]) == 0
    captured = capsys.readouterr()
    assert "3 task(s) run, 13 already done" in captured.out
    for f in damaged:
        assert f"{f} " in captured.err and "its task runs again" in captured.err
    assert "is not a readable Parquet file" in captured.err and "holds the rows of another task" in captured.err
    assert len(list((out / "damaged").iterdir())) == 3
    assert _rows(out) == _rows(serial)
    # A tuning whose gains record is gone is redone too (its batches need the gains).
    (out / "tuned" / f"{tuning.stem}.json").unlink()
    summary = study.run(study.loads(SMALL), out, resume=True)
    assert summary["ran"] == 1 and "no readable gains record" in summary["damaged"][0]
    assert _rows(out) == _rows(serial)


def test_a_copied_rows_file_is_refused_not_counted(serial, tmp_path):
    out = tmp_path / "out"
    shutil.copytree(serial, out)
    first = sorted((out / "rows").glob("m-*.parquet"))[0]
    copy = out / "rows" / "backup.parquet"
    shutil.copy(first, copy)
    with pytest.raises(ValueError, match=f"{copy} is not the rows file of any task of this study"):
        study.run(study.loads(SMALL), out, resume=True)
    with pytest.raises(ValueError, match=f"{copy} holds rows of another task"):
        read_rows(out)
    copy.unlink()
    assert study.run(study.loads(SMALL), out, resume=True)["ran"] == 0


def _row_files(out: Path) -> int:
    return len(list((out / "rows").glob("*.parquet"))) if (out / "rows").is_dir() else 0


@pytest.mark.parametrize("where", ["serial", "external"])
def test_a_killed_client_resumes_without_losing_or_duplicating_a_row(tmp_path, where, request):
    # The fpid study process itself SIGKILLed mid-study (a lost login node, an OOM kill): no cleanup of any kind
    # runs. --resume must finish it with exactly the rows of an undisturbed run.
    text = SMALL.replace("n = 5\nseed = 3\nbatch = 2", "n = 30\nseed = 3\nbatch = 1")
    (tmp_path / "s.toml").write_text(text)
    undisturbed = study.run(study.loads(text), tmp_path / "ref")
    extra = ["--workers", "0"]
    if where == "external":
        address, _ = request.getfixturevalue("external_cluster")
        extra = ["--scheduler", address]
    cmd = [sys.executable, "-m", "fpid_core", "study", str(tmp_path / "s.toml"), "--out", str(tmp_path / "out"), *extra]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    while _row_files(tmp_path / "out") < 6 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.01)
    proc.send_signal(signal.SIGKILL)
    assert proc.wait(timeout=30) == -signal.SIGKILL, "the study finished before it could be killed"
    left = _row_files(tmp_path / "out")
    assert 6 <= left < undisturbed["tasks"]
    resumed = subprocess.run(cmd + ["--resume"], capture_output=True, text=True, timeout=300)
    assert resumed.returncode == 0, resumed.stderr
    assert f"{undisturbed['tasks'] - left} task(s) run, {left} already done" in resumed.stdout
    assert _rows(tmp_path / "out") == _rows(tmp_path / "ref")
    assert not [p for p in (tmp_path / "out").rglob("*.tmp")]


def test_a_second_client_on_the_same_folder_is_refused_naming_the_first(serial, tmp_path):
    from fpid_core import _io

    out = tmp_path / "out"
    shutil.copytree(serial, out)
    with _io.folder_lock(out, "fpid study"):
        with pytest.raises(_io.FolderInUse, match=r"in use by fpid study \(pid \d+"):
            study.run(study.loads(SMALL), out, resume=True)
    assert study.run(study.loads(SMALL), out, resume=True)["skipped"] == 16


def test_the_study_files_are_in_the_envelope_and_an_edited_one_is_refused(serial, tmp_path, capsys):
    from fpid_core.cli import main

    manifest = json.loads((serial / "manifest.json").read_text())
    assert manifest["schema"] == "fpid-study/1" and len(manifest["sha256"]) == 64
    records = sorted((serial / "tuned").glob("*.json"))
    assert records and all(json.loads(p.read_text())["schema"] == "fpid-study-tuning/1" for p in records)
    assert main(["verify", str(records[0])]) == 0
    assert "a fpid-study-tuning/1 file, intact (its checksum)" in capsys.readouterr().out
    out = tmp_path / "out"
    shutil.copytree(serial, out)
    doc = json.loads((out / "manifest.json").read_text())
    doc["tasks"] += 1
    (out / "manifest.json").write_text(json.dumps(doc))
    with pytest.raises(ValueError, match="study manifest .* is corrupt: its content does not match its checksum"):
        study.run(study.loads(SMALL), out, resume=True)


def test_a_folder_of_another_study_is_refused(serial, tmp_path):
    other = study.loads(SMALL.replace("seeds = [0, 1]", "seeds = [0, 2]"))
    with pytest.raises(ValueError, match="holds the results of another study"):
        study.run(other, serial, resume=True)
    (tmp_path / "junk.txt").write_text("x")
    with pytest.raises(ValueError, match="not empty and holds no study manifest"):
        study.run(other, tmp_path)


def test_a_failing_task_is_a_row_with_its_error_and_the_study_goes_on(tmp_path, monkeypatch):
    real = tasks.tune

    def flaky(reference, controller, **kw):
        if kw["seed"] == 1:
            raise RuntimeError("boom")
        return real(reference, controller, **kw)

    monkeypatch.setattr(tasks, "tune", flaky)
    text = SMALL.replace("radius_scale = { normal = [1.0, 0.02] }", "radius_scale = { normal = [0.0, 1.0] }")
    summary = study.run(study.loads(text), tmp_path / "out")
    rows = _rows(tmp_path / "out")
    assert summary["ran"] == summary["tasks"] and len(rows) == 24
    failed = [r for r in rows if r["seed"] == 1]
    assert all(r["error"] is not None for r in failed) and all(r["diverged"] is None for r in failed)
    assert any("RuntimeError: boom" in r["error"] for r in failed if r["kind"] == "nominal")
    # Radius scales drawn around 0: the robot refuses the negative ones by name, the others run.
    mc = [r for r in rows if r["seed"] == 0 and r["kind"] == "monte_carlo"]
    refused = [r for r in mc if r["error"] is not None]
    assert refused and all("radius_scale" in r["error"] for r in refused)
    assert all((r["radius_scale_left"] <= 0 or r["radius_scale_right"] <= 0) == (r["error"] is not None) for r in mc)


@pytest.mark.parametrize("perturb", ["", "start_lateral = { fixed = 0.0 }\nradius_scale = { fixed = 1.0 }\n"
                                         "pose_noise_std = { fixed = 0.0 }\ndelay_steps = { fixed = 0 }\n"
                                         "half_track_scale = { fixed = 1.0 }"])
def test_a_zero_perturbation_reproduces_the_nominal_cells_exactly(tmp_path, perturb):
    head, _ = SMALL.split("[monte_carlo.perturb]")
    study.run(study.loads(head + "[monte_carlo.perturb]\n" + perturb), tmp_path / "out")
    rows = _rows(tmp_path / "out")
    cells = [c for c in study.COLUMNS if c.startswith("mse_")] + ["diverged", "lost", "max_wheel_speed",
                                                                   "max_position_error"]
    for r in rows:
        nominal = next(n for n in rows if n["kind"] == "nominal" and (n["path"], n["seed"]) == (r["path"], r["seed"]))
        assert [r[c] for c in cells] == [nominal[c] for c in cells]


def test_a_half_track_mismatch_reaches_the_plant_and_not_the_controller(tmp_path):
    from fpid_core import Robot, simulate
    from fpid_core.study import tasks

    head, _ = SMALL.split("[monte_carlo.perturb]")
    spec = study.loads(head + "[monte_carlo.perturb]\nhalf_track_scale = { fixed = 1.3 }\n")
    study.run(spec, tmp_path / "out")
    rows = _rows(tmp_path / "out")
    for t, _batches in tasks.plan(spec):
        # The same tuned controller run here directly on a robot whose true track is 1.3 x the nominal one.
        ref = t.path.reference(spec.make_robot().dt)
        direct = simulate(ref, tasks.tuned_controller(tasks.run_tuning(spec, t)["tuned"]), Robot(half_track_scale=1.3))
        mine = [r for r in rows if (r["path"], r["seed"]) == (t.path.label, t.seed)]
        nominal = next(r for r in mine if r["kind"] == "nominal")
        mc = [r for r in mine if r["kind"] == "monte_carlo"]
        assert len(mc) == 5 and all(r["half_track_scale"] == 1.3 for r in mc) and nominal["half_track_scale"] is None
        for r in mc:
            assert r["mse_theta_after_first_update"] == direct.metrics["after_first_update"]["mse_theta"]
            assert r["mse_path_all_samples"] == direct.metrics["all_samples"]["mse_path"]
            assert r["mse_theta_after_first_update"] != nominal["mse_theta_after_first_update"]


@pytest.mark.parametrize(
    "change, message",
    [
        (("[axes]", "[axis]"), r"<study>: axis: unknown key \(did you mean 'axes'\?\)"),
        (("controllers = [\"kanayama\"]", "controllers = []"), r"<study>: \[axes\] controllers: must be a non-empty list"),
        (("controllers = [\"kanayama\"]", "controllers = [\"fuzzy\"]"), r"\[axes\] controllers\[0\]: unknown controller \"fuzzy\" \(did you mean 'fuzzy_pid'\?\)"),
        (("path = \"circle\"", "path = \"cirle\""), r"\[axes\] paths\[0\].path: unknown path \"cirle\" \(did you mean 'circle'\?\)"),
        (("radius = 1.0", "radius = -1.0"), r"\[axes\] paths\[0\]: circle\(.*\): radius must be > 0"),
        (("n = 5", "n = -5"), r"\[monte_carlo\] n: must be >= 0, got -5"),
        (("n = 4, generations = 2", "n = 1, generations = 2"), r"\[axes\] optimizers\[0\]\.n must be >= 2, got 1"),
        (("seeds = [0, 1]", "seeds = [0, 0]"), r"\[axes\] seeds: names the same value twice"),
        (("{ uniform = [0.0, 0.2] }", "{ uniform = [0.2, 0.0] }"), r"disturbance_amplitude.uniform: needs lo <= hi"),
        (("{ choice = [0, 1] }", "{ uniform = [0, 1] }"), r"delay_steps is a whole number of samples"),
        (("start_lateral", "start_lateal"), r"\[monte_carlo.perturb\] start_lateal: unknown key \(did you mean 'start_lateral'\?\)"),
        (("n = 5", "n = 1000000000000"), r"the number of tasks of the study .* is 2000000000004, more than the limit "
                                         r"of 100000 \(study_tasks\)"),
        (("n = 5\nseed = 3\nbatch = 2", "n = 1000000\nseed = 3\nbatch = 1000000"), r"monte_carlo.batch \(the runs of one batch\) is 1000000, more than the limit"),
        (("{ choice = [0, 1] }", "{ choice = [0, 1000000000] }"),
         r"delay_steps.choice: 1000000000 cannot be run \(delay_steps is 1000000000, more than the limit"),
        (("{ choice = [0, 1] }", "{ choice = [1, 80] }"),
         r"delay_steps.choice: 80 cannot be run \(robot.delay_steps = 80 is not shorter than the run's 80 steps"),
        (("n = 4, generations = 2", "n = 1000000000, generations = 2"),
         r"\[axes\] optimizers\[0\].n \(the pso population per generation\) is 1000000000, more than the limit"),
        (("delay_steps = { choice = [0, 1] }", "pose_noise_std = { fixed = -1.0 }"),
         r"pose_noise_std.fixed: -1.0 cannot be run: pose_noise_std must be finite and >= 0"),
        (("delay_steps = { choice = [0, 1] }", "slip = { uniform = [0.0, 1.5] }"), r"slip.uniform: 1.5 cannot be run"),
        (("radius_scale = { normal = [1.0, 0.02] }", "radius_scale = { uniform = [-1.0, 1.0] }"),
         r"radius_scale.uniform: -1.0 cannot be run: radius_scale must be finite and > 0"),
        (('name = "small"', 'name = "../escape"'), r"<study>: name: must be a folder name .*, got \"../escape\""),
        (('name = "small"', 'name = "/tmp/abs"'), r"<study>: name: must be a folder name .*, got \"/tmp/abs\""),
        (('name = "small"', 'name = ".."'), r"<study>: name: must be a folder name"),
    ],
)
def test_a_bad_spec_is_refused_before_any_work_naming_the_key(change, message):
    old, new = change
    assert old in SMALL
    with pytest.raises(study.SpecError, match=message):
        study.loads(SMALL.replace(old, new, 1))


def test_the_cli_runs_resumes_reports_and_refuses_an_unreachable_scheduler(tmp_path, capsys):
    spec = tmp_path / "small.toml"
    spec.write_text(SMALL)
    out = tmp_path / "out"
    assert main(["study", str(spec), "--out", str(out), "--workers", "0"]) == 0
    assert "16 task(s) run, 0 already done" in capsys.readouterr().out
    assert main(["study", str(spec), "--out", str(out), "--workers", "0", "--resume"]) == 0
    assert "0 task(s) run, 16 already done" in capsys.readouterr().out
    assert main(["study-report", str(out), "--no-plot"]) == 0
    text = capsys.readouterr().out
    assert "| infinity(duration=10.0) | kanayama | pso(n=4, generations=2) | kinematic | 2 | 0 |" in text
    assert (out / "report.md").read_text() == text
    t0 = time.perf_counter()
    assert main(["study", str(spec), "--out", str(tmp_path / "x"), "--scheduler", f"tcp://127.0.0.1:{_free_port()}"]) == 1
    assert "cannot reach it" in capsys.readouterr().err and time.perf_counter() - t0 < 60
    assert not (tmp_path / "x").exists()
    bad = tmp_path / "bad.toml"
    bad.write_text(SMALL.replace("[axes]", "[axis]"))
    assert main(["study", str(bad), "--workers", "0"]) == 1
    assert "axis: unknown key (did you mean 'axes'?)" in capsys.readouterr().err


def test_too_many_workers_are_refused_before_any_starts(tmp_path, capsys, monkeypatch):
    def no_cluster(*args, **kwargs):  # a regression must fail here, not fork 100000 processes
        raise AssertionError(f"a LocalCluster was started with {kwargs}")

    monkeypatch.setattr(distributed, "LocalCluster", no_cluster)
    spec = tmp_path / "small.toml"
    spec.write_text(SMALL)
    assert main(["study", str(spec), "--out", str(tmp_path / "y"), "--workers", "100000"]) == 1
    assert "--workers 100000 is more than 4 per core" in capsys.readouterr().err
    assert not (tmp_path / "y").exists()


@pytest.mark.parametrize("scheme", ["ucx", "tls", "inproc"])
def test_a_scheduler_scheme_fpid_does_not_configure_is_refused_in_a_line(tmp_path, capsys, scheme):
    spec = tmp_path / "small.toml"
    spec.write_text(SMALL)
    assert main(["study", str(spec), "--out", str(tmp_path / "y"), "--scheduler", f"{scheme}://127.0.0.1:1"]) == 1
    err = capsys.readouterr().err
    assert f"fpid study connects over tcp:// only (not {scheme}://); give tcp://HOST:PORT" in err
    assert not (tmp_path / "y").exists()


def test_a_user_path_from_a_samples_file_is_carried_by_content(tmp_path):
    from fpid_core import trajectories

    ref = trajectories.circle(1.0, 0.2, duration=6.0)
    csv = tmp_path / "my_path.csv"
    csv.write_text("t,x,y\n" + "".join(f"{t!r},{x!r},{y!r}\n" for t, x, y in zip(ref.t.tolist(), ref.x.tolist(), ref.y.tolist())))
    text = SMALL.replace('{ path = "infinity", duration = 10.0 }', '{ path = "samples", file = "my_path.csv" }')
    (tmp_path / "s.toml").write_text(text)
    spec = study.load(tmp_path / "s.toml")
    label = spec.paths[1].label
    assert label.startswith("samples(file=my_path.csv, sha256=")
    study.run(spec, tmp_path / "out")
    rows = [r for r in _rows(tmp_path / "out") if r["path"] == label]
    assert len(rows) == 2 * 6 and all(r["error"] is None for r in rows)
    # Another file content is another study: its results folder is not reused.
    csv.write_text(csv.read_text().replace("0.0,1.0,0.0", "0.0,1.0,0.001", 1))
    with pytest.raises(ValueError, match="holds the results of another study"):
        study.run(study.load(tmp_path / "s.toml"), tmp_path / "out", resume=True)
    (tmp_path / "s.toml").write_text(text.replace("[axes]", "[robot]\ndt = 0.2\n[axes]"))
    with pytest.raises(study.SpecError, match=r"\[axes\] paths\[1\].file: my_path.csv is sampled every 0.1 s, not at the robot's dt = 0.2 s"):
        study.load(tmp_path / "s.toml")


def test_the_report_gives_every_cell_s_distribution_and_a_figure_per_cell(serial, tmp_path):
    from fpid_core.study import report

    rows = report.read_rows(serial)
    summary = report.summarize(rows)
    assert len(summary) == 2
    for s in summary:
        mine = [r for r in rows if r["path"] == s["path"] and r["kind"] == "monte_carlo"]
        ok = [r for r in mine if r["error"] is None and not r["diverged"] and not r["lost"]]
        assert s["mc_runs"] == len(mine) == 10 and s["mc_success"] == len(ok) / len(mine)
        for cell in ("mse_x", "mse_y", "mse_theta", "mse_path"):
            values = np.sort([r[f"{cell}_after_first_update"] for r in ok])
            # numpy's default quantile is linear between order statistics: index q (n - 1).
            for q in (10, 50, 90):
                i = q / 100 * (len(values) - 1)
                lo, hi = values[int(np.floor(i))], values[int(np.ceil(i))]
                assert s[f"mc_{cell}_p{q}"] == pytest.approx(lo + (hi - lo) * (i - np.floor(i)), rel=1e-12)
        nominal = [r["mse_path_after_first_update"] for r in rows if r["path"] == s["path"] and r["kind"] == "nominal"]
        assert (s["nominal_min"], s["nominal_max"]) == (min(nominal), max(nominal))
    text = report.markdown(summary, "small")
    assert "| path | controller | optimizer | plant | mse_x | mse_y | mse_theta | mse_path |" in text
    pytest.importorskip("matplotlib")
    from fpid_core.plotting.study import study_figure

    fig = study_figure(rows, title="small", path=tmp_path / "r.png")
    visible = [ax for ax in fig.axes if ax.axison]
    assert [ax.get_title() for ax in visible] == ["mse_x", "mse_y", "mse_theta", "mse_path", "Monte Carlo success"]
    assert summary[1]["path"] in fig.axes[5].texts[0].get_text()
    # Each cell panel: a box per group and the two seeds' nominal runs as dots.
    assert all(len([ln for ln in ax.lines if ln.get_marker() == "o"]) == 2 for ax in visible[:4])
    assert [round(b.get_height(), 9) for b in visible[4].patches] == [round(100 * s["mc_success"], 9) for s in summary]
    assert (tmp_path / "r.png").stat().st_size > 10_000


def test_ctrl_c_of_a_study_on_a_local_cluster_says_one_thing(tmp_path):
    # A terminal's Ctrl-C reaches the whole process group: the command and every worker. It printed about 70
    # lines of Dask tracebacks around its message; now the workers ignore it and the command closes the cluster.
    spec = tmp_path / "slow.toml"
    spec.write_text('name = "slow"\n[axes]\npaths = [{ path = "infinity" }]\ncontrollers = ["fuzzy_pid"]\n'
                    'optimizers = ["default"]\nseeds = [0, 1, 2, 3, 4, 5]\n[monte_carlo]\nn = 10\nseed = 1\n')
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "fpid_core", "study", str(spec), "--out", str(out), "--workers", "2"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while not list((out / "rows").glob("*.parquet")) and time.monotonic() < deadline and proc.poll() is None:
            time.sleep(0.2)
        assert proc.poll() is None, "the study ended before it could be interrupted"
        os.killpg(proc.pid, signal.SIGINT)
        stdout, stderr = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.communicate()
    assert proc.returncode == 130, stderr
    assert "interrupted: finished tasks are kept in" in stdout
    # Only the progress bar may write to stderr.
    others = [line for line in stderr.splitlines() if line.strip() and not line.lstrip("\r").startswith("slow:")]
    assert not others, stderr


def test_every_path_kind_a_configuration_names_a_study_names_too(tmp_path):
    # One registry (trajectories.PATH_BUILDERS): a waypoint path, which the study's own list once lacked, loads
    # and builds the reference the CLI builds from the same keys.
    from fpid_core import trajectories
    from fpid_core.cli import config

    assert config.PATHS == study.spec.PATHS == trajectories.PATH_KINDS
    text = SMALL.replace('{ path = "infinity", duration = 10.0 }',
                         '{ path = "waypoints", points = [[0.0, 0.0], [1.0, 0.5], [2.0, 0.0]], speed = 0.2 }')
    (tmp_path / "s.toml").write_text(text)
    spec = study.load(tmp_path / "s.toml")
    ref = spec.paths[1].reference(0.1)
    (tmp_path / "c.toml").write_text('[reference]\npath = "waypoints"\npoints = [[0.0, 0.0], [1.0, 0.5], [2.0, 0.0]]\n'
                                     'speed = 0.2\n')
    same = config.load(tmp_path / "c.toml").reference()
    assert np.array_equal(ref.x, same.x) and np.array_equal(ref.theta, same.theta)
