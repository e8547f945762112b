"""Files fpid reads and writes: regular-file checks, corrupt JSON, one writer per `fpid tune` folder, stale
temporaries cleaned, checkpoints that hold a large reference by hash, strict JSON output."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import fpid_core
from fpid_core import load_result, tune
from fpid_core._io import dumps_json, folder_lock
from fpid_core.cli.main import main
from fpid_core.report.files import read_results
from fpid_core.trajectories import infinity

TIMEOUT = 120  # a child that blocks would hang CI; no timing is asserted

CONFIG = """\
seed = 3
threads = 1

[reference]
path = "infinity"
duration = 3.0

[optimizer]
name = "firefly"
n = 4
generations = 3
"""


def strict_json(text: str) -> object:
    def refuse(name: str) -> None:
        raise AssertionError(f"not strict JSON: {name}")

    return json.loads(text, parse_constant=refuse)


# -- regular files and corrupt JSON -------------------------------------------------------------------------


@pytest.mark.parametrize("reader", ["load_result", "read_results", "resume"])
def test_a_fifo_is_refused_without_blocking(tmp_path, reader):
    fifo = tmp_path / "checkpoint.json"
    os.mkfifo(fifo)
    call = {
        "load_result": "fpid_core.load_result(p)",
        "read_results": "read_results(p)",
        "resume": "fpid_core.tune(infinity(duration=3.0), recipe='literal', n=4, generations=2, resume=p, "
                  "progress=False)",
    }[reader]
    code = (
        "import sys, fpid_core\nfrom fpid_core.report.files import read_results\n"
        "from fpid_core.trajectories import infinity\np = sys.argv[1]\n"
        f"try:\n    {call}\nexcept ValueError as e:\n    print(e)\n"
    )
    out = subprocess.run([sys.executable, "-c", code, str(fifo)], capture_output=True, text=True, timeout=TIMEOUT)
    assert f"{str(fifo)!r} is a FIFO, not a regular file" in out.stdout, out.stderr
    with pytest.raises(ValueError, match="is a folder, not a regular file"):
        load_result(tmp_path)


@pytest.mark.parametrize("depth", [150, 100_000])
def test_deeply_nested_json_is_corrupt(tmp_path, depth):
    path = tmp_path / "result.json"
    path.write_text('{"format": "fpid.tune_result", "content": ' + "[" * depth + "]" * depth + "}")
    with pytest.raises(ValueError, match=r"result file '.*result\.json' is corrupt: nested deeper than 100 levels"):
        load_result(path)
    with pytest.raises(ValueError, match=r"results file '.*' is corrupt: nested deeper than 100 levels"):
        read_results(path)
    assert main(["verify", str(path)]) == 1


# -- one writer per folder ----------------------------------------------------------------------------------


def _config(tmp_path: Path) -> Path:
    cfg = tmp_path / "tune.toml"
    cfg.write_text(CONFIG)
    return cfg


HOLD = """\
import sys, time
from fpid_core._io import folder_lock
with folder_lock(sys.argv[1], "the holder"):
    print("locked", flush=True)
    time.sleep(600)
"""


def test_second_writer_is_refused_and_a_dead_holders_lock_taken_over(tmp_path, capsys):
    out = tmp_path / "run"
    out.mkdir()
    holder = subprocess.Popen([sys.executable, "-c", HOLD, str(out)], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "locked"
        assert main(["tune", str(_config(tmp_path)), "--out", str(out)]) == 1
        err = capsys.readouterr().err
        assert f"is in use by the holder (pid {holder.pid} on " in err and ".fpid.lock" in err
        assert not (out / "result.json").exists()
    finally:
        holder.send_signal(signal.SIGKILL)
        holder.wait(TIMEOUT)
        holder.stdout.close()
    # The holder is dead: its lock went with it, the next run takes the folder.
    (out / ".checkpoint.json.0123456789ab.tmp").write_text("half a checkpoint")
    (out / ".result.json.ba9876543210.tmp").write_text("half a result")
    (out / "notes.tmp").write_text("not ours")
    assert main(["tune", str(_config(tmp_path)), "--out", str(out)]) == 0
    assert load_result(out / "result.json").nit == 3
    assert sorted(p.name for p in out.iterdir()) == [".fpid.lock", "checkpoint.json", "notes.tmp", "result.json"]
    assert (out / ".fpid.lock").read_text().startswith(f"fpid tune (pid {os.getpid()} on ")


def test_the_lock_is_exclusive_in_one_process_too(tmp_path):
    with folder_lock(tmp_path, "first"):
        with pytest.raises(OSError, match=r"is in use by first \(pid \d+"):
            with folder_lock(tmp_path, "second"):
                pass
    with folder_lock(tmp_path, "third"):  # released
        pass


# -- checkpoints hold a large reference by its hash ---------------------------------------------------------


def test_checkpoint_stores_a_large_reference_by_hash(tmp_path):
    from fpid_core.trajectories import from_samples

    t = np.arange(20_001) * 0.01
    ref = from_samples(t, 0.05 * t, 0.2 * np.sin(0.05 * t))
    fast = dict(recipe="literal", n=2, generations=2, progress=False, compare_baseline=False, seed=5, threads=1)
    ck = tmp_path / "checkpoint.json"
    full = tune(ref, checkpoint=ck, **fast)
    full.save(tmp_path / "result.json")
    # Embedded, the 20,001 x 6 reference is ~2.5 MB in every checkpoint; by hash the whole file is small.
    assert ck.stat().st_size < 50_000 < (tmp_path / "result.json").stat().st_size
    stored = json.loads(ck.read_text())["content"]["settings"]["scenarios"][0]
    assert stored["reference"]["samples"] == 20_001 and len(stored["reference"]["sha256"]) == 64
    again = tune(ref, resume=ck, **fast)
    assert np.array_equal(again.x, full.x) and again.fun == full.fun
    y = 0.2 * np.sin(0.05 * t)
    y[-1] += 1e-9
    with pytest.raises(ValueError, match="belongs to a run with other settings: scenarios differs"):
        tune(from_samples(t, 0.05 * t, y), resume=ck, **fast)


def test_small_references_stay_inline(tmp_path):
    ck = tmp_path / "checkpoint.json"
    tune(infinity(duration=3.0), recipe="literal", checkpoint=ck, n=2, generations=1, progress=False,
         compare_baseline=False, seed=1)
    stored = json.loads(ck.read_text())["content"]["settings"]["scenarios"][0]
    assert len(stored["reference"]["t"]) == 31


# -- strict JSON out ----------------------------------------------------------------------------------------


def test_every_json_written_is_strict(tmp_path):
    text = dumps_json({"a": float("inf"), "b": [np.float64("nan"), -np.inf], "c": np.arange(2)}, indent=1)
    assert strict_json(text) == {"a": "inf", "b": ["nan", "-inf"], "c": [0, 1]} and text.endswith("}\n")
    cfg = tmp_path / "sim.toml"
    cfg.write_text('[reference]\npath = "infinity"\nduration = 3.0\n\n[controller]\nkind = "kanayama"\n'
                   "gains = [1e9, 1e9, 1e9]\n")
    assert main(["simulate", str(cfg), "--out", str(tmp_path / "sim"), "--no-plots"]) == 0
    doc = strict_json((tmp_path / "sim" / "simulation.json").read_text())
    run = next(iter(doc["runs"].values()))
    assert run["diverged"] is True and run["metrics"]["all_samples"]["mse_x"] == "inf"


# -- what an output may replace -----------------------------------------------------------------------------


def _special_outputs(tmp_path: Path) -> dict[str, Path]:
    """A FIFO, a symbolic link to a file and a dangling one: each must survive a write that names it."""
    fifo = tmp_path / "fifo.json"
    os.mkfifo(fifo)
    target = tmp_path / "target.json"
    target.write_text("keep\n")
    link = tmp_path / "link.json"
    link.symlink_to(target)
    dangling = tmp_path / "dangling.json"
    dangling.symlink_to(tmp_path / "nowhere.json")
    return {"FIFO": fifo, "symbolic link": link, "dangling link": dangling}


def _unchanged(tmp_path: Path, paths: dict[str, Path]) -> None:
    import stat

    assert stat.S_ISFIFO(os.lstat(paths["FIFO"]).st_mode)
    assert paths["symbolic link"].is_symlink() and (tmp_path / "target.json").read_text() == "keep\n"
    assert paths["dangling link"].is_symlink() and not (tmp_path / "nowhere.json").exists()
    assert not list(tmp_path.glob(".*.tmp"))


def test_atomic_write_replaces_only_regular_files(tmp_path):
    from fpid_core._io import atomic_write_text

    paths = _special_outputs(tmp_path)
    for kind, path in paths.items():
        expected = "is a FIFO, not a regular file" if kind == "FIFO" else "is a symbolic link"
        with pytest.raises(ValueError, match=expected) as err:
            atomic_write_text(path, "new\n")
        assert repr(str(path)) in str(err.value)
    _unchanged(tmp_path, paths)
    with pytest.raises(ValueError, match="is a folder"):
        atomic_write_text(tmp_path, "new\n")


@pytest.mark.skipif(not os.access("/dev/null", os.W_OK), reason="/dev/null is not writable here")
def test_a_device_is_refused_and_stays_a_device(monkeypatch):
    import stat

    from fpid_core._io import atomic_write_text

    real_replace = os.replace

    def guarded(src, dst):  # a regression must fail the test, not turn the machine's /dev/null into a file
        if os.path.realpath(dst).startswith("/dev/"):
            raise AssertionError(f"about to rename over {dst}")
        return real_replace(src, dst)

    monkeypatch.setattr(os, "replace", guarded)
    with pytest.raises(ValueError, match=r"'/dev/null' is a character device, not a regular file"):
        atomic_write_text("/dev/null", "new\n")
    assert stat.S_ISCHR(os.lstat("/dev/null").st_mode)
    assert main(["convert", str(Path(__file__).parent / "data" / "paper_flc.fis"), "/dev/null", "--to", "fll",
                 "--force"]) == 1
    assert stat.S_ISCHR(os.lstat("/dev/null").st_mode)


def test_commands_refuse_special_outputs_before_any_work(tmp_path, capsys):
    paths = _special_outputs(tmp_path)
    fis = Path(__file__).parent / "data" / "paper_flc.fis"
    for path in paths.values():
        assert main(["convert", str(fis), str(path), "--to", "fll", "--force"]) == 1
        assert str(path) in capsys.readouterr().err
        # Refused from the arguments: no bound is computed first.
        assert main(["bound", "--case", "infinity", "--starts", "1", "--max-nfev", "3", "--out", str(path)]) == 1
        err = capsys.readouterr().err
        assert str(path) in err and ("not a regular file" in err or "symbolic link" in err)
    _unchanged(tmp_path, paths)


def test_figures_are_written_whole_and_refuse_special_paths(tmp_path):
    from fpid_core.plotting import plot_surface

    flc = fpid_core.paper_flc()
    paths = _special_outputs(tmp_path)
    for path in paths.values():
        with pytest.raises(ValueError, match=str(path)):
            plot_surface(flc, path=path)
    _unchanged(tmp_path, paths)
    plot_surface(flc, path=tmp_path / "surface")  # no extension: matplotlib's default format, appended
    assert (tmp_path / "surface.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
