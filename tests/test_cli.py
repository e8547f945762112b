"""The fpid command line: every subcommand, exit codes, and the files it writes."""

import json
import re
import subprocess
import sys

import pytest

from fpid_core import cli, report
from fpid_core.cli import main


def test_config_prints_a_loadable_configuration(capsys):
    assert main(["config"]) == 0
    text = capsys.readouterr().out
    assert text == cli.default_config_text() and "[reference]" in text


def test_config_default_is_deprecated_but_accepted(capsys):
    assert main(["config", "--default"]) == 0
    out = capsys.readouterr()
    assert out.out == cli.default_config_text() and "--default is deprecated" in out.err


def test_config_keys_lists_every_section(capsys):
    assert main(["config", "--keys"]) == 0
    text = capsys.readouterr().out
    from fpid_core.cli.config import SECTIONS
    from fpid_core.tuning.recipes import RECIPES

    # Every section the reader accepts is listed (the [tune] section was missing).
    for section in SECTIONS:
        assert (f"[{section}]" if section != "scenario" else "[[scenario]]") in text, section
    assert "circle: start, radius, speed" in text and "kanayama: none" in text
    # ... and the optimizer's recipe key, with every recipe.
    assert "recipe = one of " + ", ".join(RECIPES) in text and "[tune] what = a list of gains" in text


def test_simulate_from_a_configuration(tmp_path, capsys):
    gains = [1.0, 0.1, 0.0, 0.5] * 6
    cfg = tmp_path / "c.toml"
    cfg.write_text(f"[reference]\npath = 'infinity'\n[controller]\nkind = 'fuzzy_pid'\ngains = {gains}\n")
    assert main(["simulate", str(cfg), "--out", str(tmp_path / "o")]) == 0
    assert "MSE x" in capsys.readouterr().out
    data = json.loads((tmp_path / "o" / "simulation.json").read_text())
    assert set(data["runs"]["infinity"]["metrics"]) == {"after_first_update", "all_samples"}
    assert isinstance(data["runs"]["infinity"]["lost"], bool)
    assert (tmp_path / "o" / "infinity_path.png").stat().st_size > 0


def test_surface_of_a_fis_file(tmp_path):
    from fpid_core import paper_flc, write_fis

    write_fis(paper_flc(), tmp_path / "flc.fis")
    assert main(["surface", str(tmp_path / "flc.fis")]) == 0
    assert (tmp_path / "flc.png").stat().st_size > 0


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["simulate", "missing.toml"], "cannot read"),
        (["surface", "missing.fis"], "missing.fis"),
    ],
)
def test_errors_exit_1_with_one_line(argv, message, capsys):
    assert main(argv) == cli.EXIT_ERROR
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_bad_config_key_exits_1_naming_it(tmp_path, capsys):
    cfg = tmp_path / "c.toml"
    cfg.write_text("[robot]\nhalf_trak = 0.1\n")
    assert main(["simulate", str(cfg)]) == cli.EXIT_ERROR
    assert "half_trak: unknown key (did you mean 'half_track'?)" in capsys.readouterr().err


def test_usage_errors_exit_2():
    with pytest.raises(SystemExit) as e:
        main(["no-such-command"])
    assert e.value.code == cli.EXIT_USAGE


def test_module_entry_point_runs():
    out = subprocess.run([sys.executable, "-m", "fpid_core", "--version"], capture_output=True, text=True, check=True)
    assert out.stdout.startswith("fpid ")


def test_tune_then_plot_then_resume(tmp_path, capsys):
    cfg = tmp_path / "t.toml"
    cfg.write_text(
        "seed = 1\n[reference]\npath = 'star'\n[controller]\nkind = 'fuzzy_pid'\nfeedforward = true\n"
        "[optimizer]\nname = 'firefly'\nn = 6\ngenerations = 4\n"
        "[[scenario]]\nstart = 'robust'\ndisturbance = 'wheel_sine'\nweight = 0.5\n"
    )
    out = tmp_path / "run"
    # 24 evaluations tune a poor controller: the quality check after tuning says so, on the terminal and in
    # the result file.
    assert main(["tune", str(cfg), "--out", str(out)]) == 0
    assert re.search(r"warning: .*(chatters|clearly worse)", capsys.readouterr().err)
    from fpid_core import load_result

    first = load_result(out / "result.json")
    assert first.nfev == 24 and len(first.scenarios()) == 2 and first.warnings
    assert main(["plot", str(out / "result.json"), "--out", str(tmp_path / "fig")]) == 0
    assert (tmp_path / "fig" / "star_path.png").stat().st_size > 0
    # The checkpoint of a finished run resumes to the identical result.
    assert main(["tune", str(cfg), "--out", str(out), "--resume"]) == 0
    again = load_result(out / "result.json")
    assert list(again.x) == list(first.x) and again.fun == first.fun


def test_tune_rejects_unknown_scenario_keys(tmp_path, capsys):
    cfg = tmp_path / "t.toml"
    cfg.write_text("[optimizer]\nn = 4\ngenerations = 1\n[[scenario]]\nstrat = 'robust'\n")
    assert main(["tune", str(cfg), "--out", str(tmp_path / "o")]) == cli.EXIT_ERROR
    assert "[scenario[0]] strat: unknown key (did you mean 'start'?)" in capsys.readouterr().err


# ------------------------------------------------------------------------------------------------ convert
def test_convert_between_the_three_formats(tmp_path, capsys):
    import fpid_core
    from fpid_core.fuzzy import read_fcl, read_fll

    fis = fpid_core.paper_flc(clamp_inputs=False)
    fpid_core.write_fis(fis, tmp_path / "flc.fis")
    assert main(["convert", str(tmp_path / "flc.fis"), str(tmp_path / "flc.fll")]) == 0
    assert "wrote" in capsys.readouterr().out and read_fll(tmp_path / "flc.fll") == fis
    assert main(["convert", str(tmp_path / "flc.fll"), str(tmp_path / "flc.fcl")]) == 0
    assert read_fcl(tmp_path / "flc.fcl") == fis
    assert main(["convert", str(tmp_path / "flc.fcl"), str(tmp_path / "out.txt"), "--to", "fis"]) == 0
    assert fpid_core.read_fis(tmp_path / "out.txt") == fis
    assert main(["convert", str(tmp_path / "out.txt"), str(tmp_path / "back.fll"), "--from", "fis"]) == 0
    assert (tmp_path / "back.fll").read_text() == (tmp_path / "flc.fll").read_text()


def test_convert_says_what_the_output_format_cannot_hold(tmp_path, capsys):
    import fpid_core
    from fpid_core.fuzzy import read_fcl, write_fll

    write_fll(fpid_core.paper_flc(), tmp_path / "flc.fll")  # FLL holds the clamp (lock-range)
    assert main(["convert", str(tmp_path / "flc.fll"), str(tmp_path / "flc.fcl")]) == 0
    err = capsys.readouterr().err
    assert "a .fcl file cannot hold the input clamp (clamp_inputs=True" in err and "no-fire" not in err
    back = read_fcl(tmp_path / "flc.fcl")
    assert not back.clamp_inputs and abs(back.evaluate([2.0, 0.0])) < 1e-12  # unclamped, as it says
    assert main(["convert", str(tmp_path / "flc.fll"), str(tmp_path / "flc.fis")]) == 0
    assert "a .fis file cannot hold the input clamp" in capsys.readouterr().err
    assert main(["convert", str(tmp_path / "flc.fll"), str(tmp_path / "again.fll")]) == 0
    assert capsys.readouterr().err == ""  # FLL to FLL loses nothing


def test_convert_refusals(tmp_path, capsys):
    import fpid_core

    fpid_core.write_fis(fpid_core.paper_flc(), tmp_path / "flc.fis")
    (tmp_path / "taken.fll").write_text("mine")
    assert main(["convert", str(tmp_path / "flc.fis"), str(tmp_path / "taken.fll")]) == 1
    assert "taken.fll already exists; pass --force to overwrite" in capsys.readouterr().err
    assert (tmp_path / "taken.fll").read_text() == "mine"
    assert main(["convert", str(tmp_path / "flc.fis"), str(tmp_path / "taken.fll"), "--force"]) == 0
    assert (tmp_path / "taken.fll").read_text().startswith("Engine: paper_flc")
    assert main(["convert", str(tmp_path / "flc.fis"), str(tmp_path / "flc.xml")]) == 1
    assert "cannot tell the format of" in capsys.readouterr().err
    assert not (tmp_path / "flc.xml").exists()
    (tmp_path / "bad.fll").write_text("Engine: x\nInputVariable: e\n  range: 1 0\n")
    assert main(["convert", str(tmp_path / "bad.fll"), str(tmp_path / "x.fis")]) == 1
    err = capsys.readouterr().err
    assert "bad.fll, line 3: range must be increasing" in err and "Traceback" not in err
    assert main(["convert", str(tmp_path / "missing.fis"), str(tmp_path / "x.fll")]) == 1
    assert "does not exist" in capsys.readouterr().err
    with pytest.raises(SystemExit) as e:
        main(["convert", str(tmp_path / "flc.fis"), str(tmp_path / "x.fll"), "--to", "xml"])
    assert e.value.code == 2


# ------------------------------------------------------------------------------------------------ export-c
def test_export_c_of_a_fis_file_and_of_a_result(tmp_path, capsys):
    import numpy as np

    import fpid_core
    from fpid_core import codegen

    fis_path = tmp_path / "my flc.fis"
    fpid_core.write_fis(fpid_core.paper_flc(), fis_path)
    assert main(["export-c", str(fis_path), "--out", str(tmp_path / "c")]) == 0
    assert sorted(p.name for p in (tmp_path / "c").iterdir()) == ["my_flc.c", "my_flc.h"]  # name from the file
    assert "int my_flc_eval(const double in[MY_FLC_N_IN]" in (tmp_path / "c" / "my_flc.h").read_text()
    assert main(["export-c", str(fis_path), "--out", str(tmp_path / "c"), "--name", "flc", "--precision", "single"]) == 0
    assert "int flc_eval(const float in[FLC_N_IN]" in (tmp_path / "c" / "flc.h").read_text()

    ref = fpid_core.trajectories.circle(1.0, 0.5, duration=2.0)
    res = fpid_core.tune(ref, "kanayama", seed=0, n=4, generations=2, threads=1, progress=False, compare_baseline=False)
    result = res.save(tmp_path / "result.json")
    assert main(["export-c", str(result), "--out", str(tmp_path / "c"), "--name", "ctl"]) == 0
    text = (tmp_path / "c" / "ctl.c").read_text()
    expected = codegen.export_result(result, "ctl").source
    assert text == expected
    if codegen.find_compiler():
        gen = codegen.compile_and_load(codegen.export_result(result, "ctl"))
        np.testing.assert_array_equal(fpid_core.simulate(ref, gen).pose, fpid_core.simulate(ref, res.controller()).pose)
    assert "wrote" in capsys.readouterr().out


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--name", "9lives"], "name must be a C identifier"),
        (["--name", "int"], "reserved in C"),
        (["--precision", "half"], None),  # argparse's usage error (exit 2)
    ],
)
def test_export_c_bad_options(tmp_path, capsys, extra, message):
    import fpid_core

    fis_path = tmp_path / "flc.fis"
    fpid_core.write_fis(fpid_core.paper_flc(), fis_path)
    if message is None:
        with pytest.raises(SystemExit) as e:
            main(["export-c", str(fis_path), "--out", str(tmp_path / "c"), *extra])
        assert e.value.code == 2
        return
    assert main(["export-c", str(fis_path), "--out", str(tmp_path / "c"), *extra]) == 1
    assert message in capsys.readouterr().err
    assert not (tmp_path / "c").exists()  # nothing written


def test_export_c_refuses_to_overwrite_and_unwritable_folders(tmp_path, capsys):
    import os

    import fpid_core

    fis_path = tmp_path / "flc.fis"
    fpid_core.write_fis(fpid_core.paper_flc(), fis_path)
    out = tmp_path / "c"
    assert main(["export-c", str(fis_path), "--out", str(out)]) == 0
    (out / "flc.c").write_text("mine")
    assert main(["export-c", str(fis_path), "--out", str(out)]) == 1
    assert "already exist; pass --force to overwrite" in capsys.readouterr().err
    assert (out / "flc.c").read_text() == "mine"
    assert main(["export-c", str(fis_path), "--out", str(out), "--force"]) == 0
    assert (out / "flc.c").read_text() != "mine"
    (tmp_path / "plain").write_text("x")
    assert main(["export-c", str(fis_path), "--out", str(tmp_path / "plain")]) == 1
    assert "is not a folder" in capsys.readouterr().err
    if os.geteuid() != 0:  # root writes anywhere
        locked = tmp_path / "locked"
        locked.mkdir(mode=0o500)
        assert main(["export-c", str(fis_path), "--out", str(locked)]) == 1
        assert "not writable" in capsys.readouterr().err
    assert main(["export-c", str(tmp_path / "missing.json"), "--out", str(out)]) == 1
    assert "no such file" in capsys.readouterr().err
    (tmp_path / "bad.json").write_text("{}")
    assert main(["export-c", str(tmp_path / "bad.json"), "--out", str(out)]) == 1
    assert "bad.json" in capsys.readouterr().err


def test_export_c_table_form_reports_its_deviation(tmp_path, capsys):
    import fpid_core
    from fpid_core import codegen

    fis_path = tmp_path / "flc.fis"
    fpid_core.write_fis(fpid_core.paper_flc(), fis_path)
    assert main(["export-c", str(fis_path), "--out", str(tmp_path / "c"), "--form", "table", "--grid", "17"]) == 0
    dev = codegen.export_fis(fpid_core.read_fis(fis_path), "flc", form="table", grid=17).deviation
    assert f"max deviation from the exact FLC over a dense grid of its input ranges: {dev:.3g}" in capsys.readouterr().out
    ref = fpid_core.trajectories.circle(1.0, 0.5, duration=2.0)
    res = fpid_core.tune(ref, "fuzzy_pid", seed=0, n=4, generations=1, threads=1, progress=False, compare_baseline=False)
    result = res.save(tmp_path / "result.json")
    assert main(["export-c", str(result), "--out", str(tmp_path / "d"), "--form", "table"]) == 0
    out = capsys.readouterr().out
    assert "lookup table: max deviation" in out
    assert ("closed loop, scenario 0: mse_x" in out) == (codegen.find_compiler() is not None)
    assert main(["export-c", str(fis_path), "--out", str(tmp_path / "e"), "--grid", "17"]) == 1
    assert "grid is an option of form 'table'" in capsys.readouterr().err
