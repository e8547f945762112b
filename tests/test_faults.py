"""Fault injection on the tuning pipeline: a real `fpid tune` process killed (SIGKILL) or interrupted (SIGINT)
mid-run, and checkpoint writes that fail (read-only folder, full disk). A kill must lose at most the generations
after the last checkpoint, a resume must end bit for bit as the uninterrupted run, and a failed write must name
the file and leave the previous checkpoint loadable."""

from __future__ import annotations

import errno
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import fpid_core
from fpid_core import Scenario, load_result, tune
from fpid_core.trajectories import infinity

# About 11 ms per generation with a checkpoint (fsync) every generation: 300 generations run ~3.5 s, long
# enough to be killed in the middle.
CONFIG = """\
seed = 3
threads = 1

[reference]
path = "infinity"
duration = 10.0

[optimizer]
name = "firefly"
n = 6
generations = {generations}
checkpoint_every = 1
"""
GENERATIONS = 300
TIMEOUT = 120.0  # a wait that never ends would hang CI; no timing is asserted


def start_tune(tmp_path: Path, out: Path, generations: int, resume: bool = False) -> subprocess.Popen:
    cfg = tmp_path / f"tune-{generations}.toml"
    cfg.write_text(CONFIG.format(generations=generations))
    args = [sys.executable, "-m", "fpid_core", "tune", str(cfg), "--out", str(out)]
    return subprocess.Popen(
        args + (["--resume"] if resume else []), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )


def checkpoint_generation(path: Path) -> int | None:
    """The generation of the checkpoint at ``path``, None while there is none (writes are atomic)."""
    try:
        state = json.loads(path.read_text())["content"]["state"]
    except FileNotFoundError:
        return None
    # The literal run is one stage: running, or ended (the ledger then holds its record, every generation in it).
    if state["running"] is not None:
        return int(state["running"]["generation"])
    return sum(len(stage["history"]) for stage in state["finished"])


def wait_for_checkpoint(proc: subprocess.Popen, path: Path, generation: int) -> int:
    deadline = time.monotonic() + TIMEOUT
    while time.monotonic() < deadline:
        g = checkpoint_generation(path)
        if g is not None and g >= generation:
            return g
        assert proc.poll() is None, f"tuning ended before generation {generation}: {proc.communicate()}"
        time.sleep(0.01)
    proc.kill()
    pytest.fail(f"no checkpoint at generation {generation} within {TIMEOUT} s")


def reference_run(generations: int) -> fpid_core.TuneResult:
    """The uninterrupted run, in this process, with what the configuration above asks for."""
    return tune([Scenario(infinity(duration=10.0))], "fuzzy_pid", "firefly", seed=3, recipe="literal", threads=1, n=6,
                generations=generations, progress=False, compare_baseline=False)


def test_sigkill_then_resume_is_bit_identical(tmp_path):
    out = tmp_path / "run"
    ckpt = out / "checkpoint.json"
    proc = start_tune(tmp_path, out, GENERATIONS)
    try:
        wait_for_checkpoint(proc, ckpt, 20)
        proc.send_signal(signal.SIGKILL)
        proc.communicate(timeout=TIMEOUT)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == -signal.SIGKILL
    killed_at = checkpoint_generation(ckpt)  # the checkpoint survived the kill and parses
    assert 20 <= killed_at < GENERATIONS, killed_at
    assert not (out / "result.json").exists()
    # No temporary file is left where a reader would mistake it for the checkpoint.
    assert [p.name for p in out.iterdir() if not p.name.startswith(".")] == ["checkpoint.json"]

    resumed = start_tune(tmp_path, out, GENERATIONS, resume=True)
    stdout, stderr = resumed.communicate(timeout=TIMEOUT)
    assert resumed.returncode == 0, stderr
    got = load_result(out / "result.json")

    want = reference_run(GENERATIONS)
    assert got.nit == GENERATIONS and got.message == want.message
    assert np.array_equal(got.x, want.x)
    assert got.fun == want.fun
    assert np.array_equal(got.history, want.history)
    assert got.nfev == want.nfev
    assert got.settings == want.settings  # the resumed run is the same run, not just the same numbers
    assert checkpoint_generation(ckpt) == GENERATIONS


def test_sigint_saves_the_best_so_far(tmp_path):
    out = tmp_path / "run"
    ckpt = out / "checkpoint.json"
    proc = start_tune(tmp_path, out, 100_000)
    try:
        seen = wait_for_checkpoint(proc, ckpt, 5)
        proc.send_signal(signal.SIGINT)
        stdout, stderr = proc.communicate(timeout=TIMEOUT)
    finally:
        if proc.poll() is None:
            proc.kill()
    from fpid_core.cli import EXIT_INTERRUPTED

    assert proc.returncode == EXIT_INTERRUPTED, stderr
    assert "Traceback" not in stderr
    assert stdout.startswith("interrupted: cost")
    res = load_result(out / "result.json")
    assert res.message == "interrupted" and not res.success
    assert seen <= res.nit < 100_000
    assert res.history.shape == (res.nit,)
    assert res.fun == res.history[-1] == res.history.min()
    # The best so far really costs what the result says.
    assert res.cost(threads=1)(res.x[None])[0] == res.fun
    # The last checkpoint is the state at the interruption, and it resumes.
    assert checkpoint_generation(ckpt) == res.nit


# -- failing checkpoint writes ----------------------------------------------------------------------------------

SHORT = infinity(duration=4.0)
FAST = dict(recipe="literal", n=6, generations=8, progress=False, seed=5, compare_baseline=False)


@pytest.fixture()
def good_checkpoint(tmp_path):
    path = tmp_path / "out" / "ck.json"
    tune(SHORT, checkpoint=path, callback=lambda r: r.nit == 4, **FAST)
    return path, path.read_bytes()


def assert_intact(path: Path, before: bytes) -> None:
    assert path.read_bytes() == before
    assert checkpoint_generation(path) == 4
    assert [p.name for p in path.parent.iterdir()] == [path.name]  # no temporary file left behind
    # Still a valid checkpoint: the run resumes from it to the uninterrupted result.
    resumed = tune(SHORT, resume=path, **FAST)
    full = tune(SHORT, **FAST)
    assert np.array_equal(resumed.x, full.x) and np.array_equal(resumed.history, full.history)


@pytest.mark.skipif(hasattr(os, "geteuid") and os.geteuid() == 0, reason="root ignores folder permissions")
def test_read_only_output_folder(good_checkpoint):
    path, before = good_checkpoint
    path.parent.chmod(0o555)
    try:
        with pytest.raises(PermissionError, match=str(path.parent)):
            tune(SHORT, checkpoint=path, resume=path, checkpoint_every=1, **FAST)
    finally:
        path.parent.chmod(0o755)
    assert_intact(path, before)


def test_permission_error_creating_the_temporary_file(good_checkpoint, monkeypatch):
    # What a read-only folder does, simulated for root (CI): the kernel refuses to create the file.
    path, before = good_checkpoint
    real_open = os.open

    def refuse(file, flags, *args, **kwargs):
        if Path(file).parent == path.parent and flags & os.O_CREAT:
            raise PermissionError(errno.EACCES, os.strerror(errno.EACCES), os.fspath(file))
        return real_open(file, flags, *args, **kwargs)

    monkeypatch.setattr(os, "open", refuse)
    with pytest.raises(PermissionError, match=str(path.parent)):
        tune(SHORT, checkpoint=path, resume=path, checkpoint_every=1, **FAST)
    monkeypatch.undo()
    assert_intact(path, before)


def test_disk_full_at_the_rename(good_checkpoint, monkeypatch):
    path, before = good_checkpoint

    def full(src, dst, *args, **kwargs):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), os.fspath(src), None, os.fspath(dst))

    monkeypatch.setattr(os, "replace", full)
    with pytest.raises(OSError, match="No space left on device") as err:
        tune(SHORT, checkpoint=path, resume=path, checkpoint_every=1, **FAST)
    assert err.value.errno == errno.ENOSPC and str(path) in str(err.value)
    monkeypatch.undo()
    assert_intact(path, before)


def test_disk_full_at_fsync(good_checkpoint, monkeypatch):
    # ENOSPC usually comes from write() or fsync(), whose OSError carries no file name.
    path, before = good_checkpoint

    def full(fd):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(os, "fsync", full)
    with pytest.raises(OSError, match="No space left on device") as err:
        tune(SHORT, checkpoint=path, resume=path, checkpoint_every=1, **FAST)
    monkeypatch.undo()
    assert_intact(path, before)
    assert str(path) in str(err.value)
