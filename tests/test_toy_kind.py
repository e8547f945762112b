"""A controller kind added in one module (this one): registered once, it goes through tune, a saved result, a
TOML configuration, a study, the labels and the C export, and the registry refuses a kind that disagrees."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from fpid_core import load_result, tune
from fpid_core.cli import config
from fpid_core.cli.main import main
from fpid_core.codegen import export_controller
from fpid_core.control import KIND_NAMES, KINDS, PID, PID_GAIN_NAMES, ControllerKind, Kanayama, register_kind
from fpid_core.report.labels import controller_name
from fpid_core.trajectories import infinity
from fpid_core.tuning import CONTROLLERS, default_bounds

SHORT = infinity(duration=4.0)
FAST = dict(recipe="literal", n=6, generations=4, progress=False, compare_baseline=False)


class CautiousPID(PID):
    """The PID of six blocks with a narrow default box: a kind of its own."""


CAUTIOUS = ControllerKind(
    "cautious_pid", CautiousPID, PID_GAIN_NAMES, ("kp", "ki", "kd"), KINDS["pid"].structure, (1.0, 1.0, 1.0),
    box=lambda dt: [(-3.0, 3.0), (-2.0, 2.0), (-0.5, 0.5)] * 6,
    mirrored=copy.deepcopy(dict(KINDS["pid"].mirrored)), label="cautious PID")


@pytest.fixture
def cautious():
    register_kind(CAUTIOUS)
    try:
        yield CAUTIOUS
    finally:
        del KINDS["cautious_pid"]
    assert "cautious_pid" not in CONTROLLERS


def test_a_registered_kind_is_tuned_saved_configured_labelled_and_exported(cautious, tmp_path, capsys):
    assert "cautious_pid" in CONTROLLERS and "cautious_pid" in KIND_NAMES and list(CONTROLLERS)[-1] == "cautious_pid"
    assert np.array_equal(default_bounds("cautious_pid"), np.array([(-3.0, 3.0), (-2.0, 2.0), (-0.5, 0.5)] * 6))
    res = tune(SHORT, "cautious_pid", seed=3, **FAST)
    ctrl = res.controller()
    assert type(ctrl) is CautiousPID and res.settings["controller"]["kind"] == "cautious_pid"
    assert np.all(np.abs(res.x) <= np.tile([3.0, 2.0, 0.5], 6))  # its own box, not the PID's
    again = load_result(res.save(tmp_path / "result.json"))
    assert type(again.controller()) is CautiousPID and np.array_equal(again.x, res.x)
    # The mirrored recipes know its registered box without naming it.
    best = tune(SHORT, "cautious_pid", seed=3, recipe="default", n=4, generations=2, progress=False,
                compare_baseline=False)
    assert type(best.controller()) is CautiousPID
    # A configuration file names it as type, with gains or with the result it was tuned into.
    cfg = tmp_path / "c.toml"
    cfg.write_text("[reference]\npath = 'infinity'\nduration = 4.0\n[controller]\nkind = 'cautious_pid'\n"
                   "gains_from = 'result.json'\n")
    loaded = config.load(cfg).controller()
    assert type(loaded) is CautiousPID and np.array_equal(loaded.gains, res.x)
    assert main(["simulate", str(cfg), "--no-plots", "--out", str(tmp_path / "sim")]) == 0
    assert "CautiousPID" in capsys.readouterr().out
    assert main(["config", "--keys"]) == 0
    assert "  cautious_pid: error_frame, feedforward" in capsys.readouterr().out
    # Its label; the C export writes it as the PID it is built on (the same C but the name in the header).
    assert controller_name("cautious_pid") == "cautious PID"
    c_toy = export_controller(ctrl, "ctl").files["ctl.c"]
    c_pid = export_controller(PID(ctrl.gains), "ctl").files["ctl.c"]
    assert c_toy.replace("CautiousPID", "PID") == c_pid


def test_a_registered_kind_runs_in_a_study(cautious, tmp_path):
    pytest.importorskip("pyarrow.parquet")
    from fpid_core import study
    from fpid_core.study.report import read_rows

    spec = study.loads('name = "toy"\n[axes]\npaths = [{ path = "infinity", duration = 4.0 }]\n'
                       'controllers = ["cautious_pid", "kanayama"]\noptimizers = [{ optimizer = "pso", n = 4, '
                       'generations = 2 }]\nseeds = [0]\n')
    summary = study.run(spec, tmp_path / "out")
    assert summary["ran"] == summary["tasks"] == 2 and summary["failed_rows"] == 0
    rows = read_rows(tmp_path / "out")
    assert {r["controller"] for r in rows} == {"cautious_pid", "kanayama"}


def test_the_registry_refuses_a_kind_that_disagrees(cautious):
    with pytest.raises(ValueError, match="'cautious_pid' is already registered"):
        register_kind(CAUTIOUS)
    with pytest.raises(TypeError, match="cls must be a Controller subclass"):
        register_kind(ControllerKind("plain", dict, (), (), ()))
    with pytest.raises(ValueError, match="box\\(dt\\) gives 3 bounds for 18 gains"):
        register_kind(ControllerKind("short_box", CautiousPID, PID_GAIN_NAMES, ("kp", "ki", "kd"), (),
                                     box=lambda dt: [(0.0, 1.0)] * 3))
    with pytest.raises(ValueError, match="must be an identifier"):
        register_kind(ControllerKind("two words", Kanayama, ("kx", "ky", "ktheta"), (), ()))
    with pytest.raises(ValueError, match="controller must be one of 'fuzzy_pid', 'pid', 'kanayama', 'cautious_pid', got 'pd'"):
        tune(SHORT, "pd", seed=0, **FAST)
