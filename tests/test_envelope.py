"""fpid's envelope: every JSON file fpid writes names its kind, its writer and a checksum; `fpid verify` reads
them all."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from fpid_core import _io, tune
from fpid_core._version import __version__
from fpid_core.cli import main
from fpid_core.trajectories import infinity
from fpid_core.tuning import container

SHORT = infinity(duration=4.0)
FAST = dict(recipe="literal", n=6, generations=4, progress=False, compare_baseline=False)


def _edited(path, edit):
    doc = json.loads(path.read_text())
    edit(doc)
    out = path.with_name("edited_" + path.name)
    out.write_text(json.dumps(doc))
    return out


def test_the_envelope_round_trips_and_finds_an_edit(tmp_path):
    path = tmp_path / "f.json"
    payload = {"x": np.float64(0.1), "worst": math.inf, "rows": np.arange(3), "sha256": "stale", "schema": "old"}
    path.write_text(_io.dumps_envelope("fpid-test/1", payload, indent=1))
    doc = _io.read_json(path, "test file")
    # The checksum is checked and not passed on; the payload's own envelope keys were replaced.
    assert doc == {"schema": "fpid-test/1", "fpid_version": __version__, "x": 0.1, "worst": "inf", "rows": [0, 1, 2]}
    for edit in (lambda d: d.update(x=0.1000000000000001), lambda d: d.update(fpid_version="9"),
                 lambda d: d.pop("rows")):
        with pytest.raises(ValueError, match="corrupt: its content does not match its checksum"):
            _io.read_json(_edited(path, edit), "test file")
    nan = path.with_name("nan.json")
    nan.write_text(path.read_text().replace('"x": 0.1', '"x": NaN'))  # not strict JSON: never fpid's
    with pytest.raises(ValueError, match="corrupt: its content does not match its checksum"):
        _io.read_json(nan, "test file")
    unsealed = _edited(path, lambda d: d.pop("sha256"))
    assert _io.read_json(unsealed, "test file")["x"] == 0.1  # a file without one (fpid 0.2's results) reads
    with pytest.raises(ValueError, match="corrupt: it has no checksum"):
        _io.read_json(unsealed, "test file", require_checksum=("fpid-test/1",))


def test_every_file_fpid_writes_is_in_the_envelope_and_fpid_verify_reads_it(tmp_path, capsys):
    res = tune(SHORT, "kanayama", seed=3, checkpoint=tmp_path / "checkpoint.json", **FAST)
    saved = res.save(tmp_path / "result.json")
    cfg = tmp_path / "c.toml"
    cfg.write_text("[reference]\npath = 'circle'\nradius = 0.8\nspeed = 0.15\nduration = 3.0\n"
                   "[controller]\nkind = 'kanayama'\ngains = [10.0, 64.0, 16.0]\n")
    assert main(["simulate", str(cfg), "--no-plots", "--out", str(tmp_path / "sim")]) == 0
    assert main(["bound", "--case", "star", "--starts", "1", "--max-nfev", "2", "--out",
                 str(tmp_path / "bound.json")]) == 0
    files = {
        "fpid-tune-result/2": saved,
        "fpid-tune-checkpoint/2": tmp_path / "checkpoint.json",
        "fpid-simulation/1": tmp_path / "sim" / "simulation.json",
        "fpid-bound/1": tmp_path / "bound.json",
    }
    capsys.readouterr()
    for schema, path in files.items():
        doc = json.loads(path.read_text())
        assert (doc["schema"], doc["fpid_version"], len(doc["sha256"])) == (schema, __version__, 64), path
        assert main(["verify", str(path)]) == 0
        out = capsys.readouterr().out
        if schema == "fpid-tune-result/2":
            assert f"re-evaluate to the saved cost bit for bit ({res.fun!r})" in out
        else:
            assert f"a {schema} file, intact (its checksum)" in out
        edited = _edited(path, lambda d: d.update(fpid_version="0.0.1"))
        assert main(["verify", str(edited)]) == 1
        assert "does not match its checksum" in capsys.readouterr().err
    # A tune result whose gains were edited and sealed again is found by re-evaluating its cost.
    doc = container.read_container(saved, container.RESULT_FORMAT, "result file")
    doc["x"][0] *= 1.5
    container.write_container(tmp_path / "resealed.json", container.RESULT_FORMAT, doc)
    assert main(["verify", str(tmp_path / "resealed.json")]) == 1
    assert "the saved gains do not re-evaluate: stored cost" in capsys.readouterr().err
    (tmp_path / "plain.json").write_text('{"x": 1}')
    assert main(["verify", str(tmp_path / "plain.json")]) == 1
    assert "not a file fpid writes (it names no schema)" in capsys.readouterr().err


def test_a_tuning_file_of_fpid_0_2_still_reads(tmp_path):
    # fpid 0.2's container: {"format", "format_version", "sha256" of the content alone, "content"}.
    res = tune(SHORT, "kanayama", seed=3, **FAST)
    content = container.read_container(res.save(tmp_path / "new.json"), container.RESULT_FORMAT, "result file")
    old = {"format": "fpid.tune_result", "format_version": 1,
           "sha256": __import__("hashlib").sha256(container.canonical(content).encode()).hexdigest(),
           "content": content}
    (tmp_path / "old.json").write_text(json.dumps(old))
    from fpid_core import load_result

    assert np.array_equal(load_result(tmp_path / "old.json").x, res.x)
    old["content"]["fun"] = 1.0
    (tmp_path / "old_edited.json").write_text(json.dumps(old))
    with pytest.raises(ValueError, match="corrupt"):
        load_result(tmp_path / "old_edited.json")
