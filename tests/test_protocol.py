"""The held-out protocol: seeds, validation, determinism across processes, re-simulation, Ctrl-C."""

from __future__ import annotations

import copy
import json

import pytest

from fpid_core.paper import experiments as _exp
from fpid_core.paper import protocol as P
from fpid_core import report
from fpid_core.report.formatting import num
from fpid_core._io import decode_nonfinite, jsonable
from fpid_core.cli import main

TEXT = P.load_protocol.__globals__["resources"].files("fpid_core.paper").joinpath("protocol.toml").read_text()


@pytest.fixture(scope="module")
def quick():
    return P.run(P.load_protocol(), [0], quick=True, threads=1)


@pytest.mark.parametrize(
    "text, want",
    [("100-103", [100, 101, 102, 103]), ("7", [7]), ("0,2,5-6", [0, 2, 5, 6]), (" 3 - 4 ", [3, 4])],
)
def test_parse_seeds(text, want):
    assert P.parse_seeds(text) == want


@pytest.mark.parametrize(
    "text, match",
    [("", "seeds must be like"), ("119-100", "is empty"), ("1-2-3", "is not a seed"), ("a", "is not a seed"),
     ("-4", "is not a seed"), ("1,1", "names a seed twice")],
)
def test_bad_seed_ranges_name_the_value(text, match):
    with pytest.raises(ValueError, match=match):
        P.parse_seeds(text)


@pytest.mark.parametrize(
    "old, new, match",
    [
        ("wheel_speed_limit = 1.5    #", "wheel_speed_limit = -1.0    #", r"\[robot\[0\]\] \(limited\): .*wheel_speed_limit"),
        ("wheel_accel_limit = 2.5    #", "wheel_accel_limit = 0.0    #", r"\[robot\[0\]\] \(limited\): .*wheel_accel_limit"),
        ("wheel_accel_limit = 2.5    #", "wheel_accel_limit = 0.15    #", "holding still"),
        ("wheel_speed_limit = 1.5    #", "wheel_speed_limit = 0.08    #", "holding still"),
        ("wheel_speed_limit = 1.5    #", "wheel_speed_limit = 0.5    #", "peak reference wheel"),
        ('infinity = "fuzzy_pid_kanayama"', 'infinity = "fuzzy"', r"\[controllers\] infinity: must name one of"),
        ('primary = "randomised"', 'primary = "both"', r"\[training\] primary: must be one of training.variants, got \"both\""),
        ("n = 4\nweight = 0.05", "n = 4\nweight = -0.5", r"\[conditions\] conditions.weight must be >= 0.0, got -0.5"),
        ("slip = [0.0, 0.05]", "slip = [0.05, 0.0]", r"\[conditions\] conditions.slip is empty"),
        ("disturbance_amplitude = [0.0, 0.1]", "disturbance_amplitude = [0.0, 2.0]",
         r"\[robot\[0\]\] \(limited\): conditions.disturbance_amplitude must stay below the robot's wheel_speed_limit"),
        ("[cost]", "[costs]", "unknown section"),
        ("heldout_start = 100", "heldout_start = 3", "overlaps the held-out seeds"),
        ('robust_on = ["limited"]', 'robust_on = ["fast"]', r"\[training\] robust_on: names no robot: \"fast\""),
        ('validated = ["nominal"]', 'validated = ["robust"]', r"\[training\] validated: must name trainings of training.variants, got \"robust\""),
        ('validated = ["nominal"]', 'validated = "nominal"', r"\[training\] validated: must be a list of trainings, got \"nominal\""),
        ("validation = 8", "validation = 0", r"\[training\] validated: \"nominal\" is judged on the family's fresh scenarios: \[conditions\] needs validation > 0"),
    ],
)
def test_bad_protocols_name_the_key(old, new, match):
    assert old in TEXT
    with pytest.raises(ValueError, match=match):
        P.load_protocol(TEXT.replace(old, new, 1))


def test_the_shipped_protocol_freezes_one_controller_per_path_and_limits_the_primary_robot():
    proto = P.load_protocol()
    primary = proto["robot"][0]
    assert primary["integration"] == "heading_first" and primary["wheel_speed_limit"] and primary["wheel_accel_limit"]
    assert {r["integration"] for r in proto["robot"]} == {"heading_first", "euler"}
    assert proto["training"]["primary"] == "randomised"
    assert proto["conditions"]["n"] > 0
    assert not set(proto["seeds"]["design"]) & set(range(proto["seeds"]["heldout_start"], 10_000))


def test_every_variant_is_tuned_and_judged_on_both_cases_of_its_path(quick):
    proto = quick["protocol"]
    run = quick["runs"]["0"]
    assert set(run) == {r["name"] for r in proto["robot"]}
    for robot, per_path in run.items():
        for path, per_variant in per_path.items():
            want = {"fuzzy_pid_kanayama/randomised", "kanayama/randomised", "pid_coupled/randomised"}
            if robot in proto["training"]["robust_on"]:
                want.add("fuzzy_pid_kanayama/nominal")
            assert set(per_variant) == want
            assert next(iter(per_variant)) == "fuzzy_pid_kanayama/randomised"  # the primary variant leads every table
            for rec in per_variant.values():
                assert set(rec["cases"]) == {path, f"{path}_robust"}
    h = quick["summary"]["headline"]["limited"]
    assert h["cells"] == 12  # the paper's own cells: 4 cases x (x, y, theta); sums and ref [3] not counted
    assert quick["seeds"] == {"0": "design"}


def test_limited_robot_commands_stay_within_what_the_motors_can_do(quick):
    proto = quick["protocol"]
    # The commanded speeds may exceed the limits (the motor clips them), but the reference's own wheel
    # speeds are below them by construction of the limits.
    for r in proto["robot"]:
        if r.get("wheel_speed_limit"):
            for case, ref in quick["reference_commands"][r["name"]].items():
                assert ref["max_wheel_speed"] < r["wheel_speed_limit"]
                assert ref["max_wheel_accel"] < r["wheel_accel_limit"]


def test_results_resimulate_with_the_controllers_they_were_run_with(quick, monkeypatch):
    # The protocol's controllers may change after a run (experiments.toml); the file keeps the structure each
    # controller ran with, and verify re-simulates with that one.
    loaded = decode_nonfinite(json.loads(json.dumps(jsonable(quick))))
    assert loaded["controllers"]["pid_coupled"] == _exp.DEFAULT["controllers"]["pid_coupled"]
    monkeypatch.setitem(_exp.DEFAULT["controllers"], "pid_coupled",
                        {**_exp.DEFAULT["controllers"]["pid_coupled"], "lateral_gain": 0.5})
    P.verify(loaded)
    older = copy.deepcopy(loaded)
    del older["controllers"]  # a file of fpid 0.2: today's structure, which is no longer the one it ran with
    with pytest.raises(ValueError, match="pid_coupled/randomised"):
        P.verify(older)


def test_stored_gains_resimulate_to_the_stored_cells_bit_for_bit(quick):
    # Through JSON and back, as a results file is read.
    loaded = decode_nonfinite(json.loads(json.dumps(jsonable(quick))))
    P.verify(loaded)
    edited = copy.deepcopy(loaded)
    # The base the run tuned, which verify re-simulates with (the quick run may have dropped the correction).
    edited["runs"]["0"]["limited"]["star"]["fuzzy_pid_kanayama/randomised"]["kanayama_base"][0] *= 1.0 + 1e-9
    with pytest.raises(ValueError, match="seed 0, robot limited, star fuzzy_pid_kanayama/randomised, case star"):
        P.verify(edited)
    other = copy.deepcopy(loaded)
    other["schema"] = "fpid-results/1"
    with pytest.raises(ValueError, match="schema"):
        P.verify(other)
    # Each case records whether it lost the path; verify checks that too, and a file without it still verifies.
    case = loaded["runs"]["0"]["limited"]["star"]["fuzzy_pid_kanayama/randomised"]["cases"]["star"]
    assert isinstance(case["lost"], bool)
    flipped = copy.deepcopy(loaded)
    flipped["runs"]["0"]["limited"]["star"]["fuzzy_pid_kanayama/randomised"]["cases"]["star"]["lost"] = not case["lost"]
    with pytest.raises(ValueError, match=f"case star: stored lost = {not case['lost']}"):
        P.verify(flipped)
    unrecorded = copy.deepcopy(loaded)
    for per_path in unrecorded["runs"]["0"].values():
        for per_variant in per_path.values():
            for rec in per_variant.values():
                for c in rec["cases"].values():
                    del c["lost"]
    P.verify(unrecorded)
    assert P.summarize(unrecorded)["headline"]["limited"]["lost"] is None
    recorded = P.record_lost(unrecorded)
    assert recorded["runs"] == loaded["runs"] and recorded["summary"] == P.summarize(loaded)


def _untimed(obj):
    """Everything but the wall times."""
    if isinstance(obj, dict):
        return {k: _untimed(v) for k, v in obj.items() if k != "time_s"}
    if isinstance(obj, list):
        return [_untimed(v) for v in obj]
    return obj


def test_two_processes_give_the_serial_results_bit_for_bit(quick):
    both = P.run(P.load_protocol(), [0, 1], quick=True, workers=2)
    assert _untimed(both["runs"]["0"]) == _untimed(quick["runs"]["0"])
    serial = P.run(P.load_protocol(), [1], quick=True, threads=2)
    assert _untimed(both["runs"]["1"]) == _untimed(serial["runs"]["1"])
    assert both["runs"]["0"] != both["runs"]["1"]  # seeds matter


def test_summary_statistics_over_seeds(quick):
    # Three seeds made from one by scaling a cell: median, share beating the paper and worst seed.
    res = copy.deepcopy(quick)
    paper = res["paper"]["star"]["mse_x"]
    for seed, factor in (("0", 0.5), ("1", 2.0), ("2", 0.25)):
        run = copy.deepcopy(quick["runs"]["0"])
        case = run["limited"]["star"]["fuzzy_pid_kanayama/randomised"]["cases"]["star"]
        case["after_first_update"]["mse_x"] = factor * paper
        case["lost"] = False  # a quick run's controller may lose the path; a lost seed never beats the paper
        res["runs"][seed] = run
    cell = P.summarize(res)["cells"]["limited"]["star"]["fuzzy_pid_kanayama/randomised"]["mse_x"]
    assert cell["seeds"] == 3
    assert cell["median_ratio"] == pytest.approx(0.5, rel=1e-15)
    assert cell["share_beat"] == pytest.approx(2 / 3)
    assert cell["worst_ratio"] == pytest.approx(2.0, rel=1e-15)


def test_ctrl_c_stops_the_whole_run_and_marks_it_partial(tmp_path, monkeypatch, capsys):
    calls = []
    real = P.run_seed

    def interrupted_second_seed(proto, seed, **kw):
        calls.append(seed)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(proto, seed, **kw)

    monkeypatch.setattr(P, "run_seed", interrupted_second_seed)
    out = tmp_path / "r"
    code = main(["reproduce", "--quick", "--no-plots", "--seeds", "0-2", "--workers", "1", "--out", str(out)])
    assert code == 130
    assert calls == [0, 1]  # seed 2 never started
    res = json.loads((out / "results.json").read_text())
    assert res["partial"] is True and res["missing_seeds"] == [1, 2] and list(res["runs"]) == ["0"]
    assert "PARTIAL" in (out / "results.md").read_text()


def test_reproduce_quick_writes_results_markdown_and_figures(tmp_path, capsys):
    out = tmp_path / "res"
    assert main(["reproduce", "--quick", "--seed", "0", "--out", str(out)]) == 0
    res = decode_nonfinite(json.loads((out / "results.json").read_text()))
    assert res["schema"] == P.SCHEMA and res["quick"] is True and not res["partial"]
    assert res["metadata"]["numpy"] and res["metadata"]["command"].startswith("fpid reproduce")
    P.verify(res)
    md = (out / "results.md").read_text()
    assert "QUICK" in md and "How fpid's tuned controller differs" in md and "open-loop bound" in md
    figures = {p.name for p in (out / "figures").iterdir()}
    for case in ("infinity", "star", "infinity_robust", "star_robust"):
        assert {f"{case}_path.png", f"{case}_wheels.png", f"{case}_errors.png"} <= figures
    # One convergence figure per tuned path, not per case (the robust case has no tuning of its own).
    assert {"infinity_convergence.png", "star_convergence.png"} <= figures
    assert "infinity_robust_convergence.png" not in figures
    assert "of the paper's 12 cells" in capsys.readouterr().out
    assert report.readme_results(res).count("\n") > 10
    # Results written again without figures do not sit beside the old ones; a file of the user's stays.
    (out / "figures" / "notes.png").write_bytes(b"mine")
    assert main(["reproduce", "--quick", "--seed", "1", "--no-plots", "--out", str(out)]) == 0
    assert {p.name for p in (out / "figures").iterdir()} == {"notes.png"} | ({"flc_surface.png"} & figures)
    assert "figure(s) of an earlier run" in capsys.readouterr().err


@pytest.mark.parametrize(
    "argv, match",
    [(["--seeds", "9-3"], "is empty"), (["--seeds", "x"], "is not a seed"), (["--seed", "-1"], "--seed must be"),
     (["--seeds", "1", "--seed", "2"], "not both"), (["--workers", "0"], "--workers must be")],
)
def test_reproduce_refuses_bad_seed_arguments(tmp_path, capsys, argv, match):
    assert main(["reproduce", "--quick", "--no-plots", "--out", str(tmp_path), *argv]) == 1
    assert match in capsys.readouterr().err


def test_fpid_verify_accepts_a_true_file_and_names_an_edited_cell(tmp_path, quick, capsys):
    good = tmp_path / "good.json"
    good.write_text(json.dumps(jsonable(quick)))
    assert main(["verify", str(good)]) == 0
    assert "re-simulates bit for bit" in capsys.readouterr().out
    edited = decode_nonfinite(json.loads(good.read_text()))
    edited["runs"]["0"]["ideal"]["infinity"]["kanayama/randomised"]["cases"]["infinity"]["after_first_update"]["mse_y"] *= 0.5
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(jsonable(edited)))
    assert main(["verify", str(bad)]) == 1
    err = capsys.readouterr().err
    assert "seed 0, robot ideal, infinity kanayama/randomised, case infinity, after_first_update mse_y" in err
    (tmp_path / "junk.json").write_text("{")
    assert main(["verify", str(tmp_path / "junk.json")]) == 1


def test_cells_the_bound_puts_out_of_reach_are_judged_against_the_bound(quick):
    res = copy.deepcopy(quick)
    rec = res["runs"]["0"]["limited"]["infinity"]["fuzzy_pid_kanayama/randomised"]["cases"]["infinity"]["after_first_update"]
    paper = res["paper"]["infinity"]
    res["bounds"] = {"limited": {"infinity": {
        "mse_theta": max(paper["mse_theta"], rec["mse_theta"] / 1.5),  # not below the paper: out of reach
        "mse_x": 0.0,                                                    # reachable: judged against the paper
    }}}
    # A file of fpid before lower ends: judged on the search's result.
    old = {k: v for k, v in res.items() if k != "lower_bounds"}
    s = P.summarize(old)
    head = s["headline"]["limited"]
    assert head["out_of_reach"] == 1
    cell = s["cells"]["limited"]["infinity"]["fuzzy_pid_kanayama/randomised"]["mse_theta"]
    assert cell["bound_ratio"] == pytest.approx(rec["mse_theta"] / res["bounds"]["limited"]["infinity"]["mse_theta"])
    assert head["within_2x_bound"] == int(cell["bound_ratio"] <= 2.0)
    md = report.protocol_markdown({**old, "summary": s, "metadata": {}})
    assert "(out of reach)" in md and "out of reach of any command sequence" in md
    # With lower ends, only a lower end at or above the paper's value puts a cell out of reach.
    upper = res["bounds"]["limited"]["infinity"]["mse_theta"]
    for lower, out in ((paper["mse_theta"] * 0.5, 0), (upper / 1.2, 1)):
        res["lower_bounds"] = {"limited": {"infinity": {"mse_theta": lower, "mse_x": 0.0}}}
        s = P.summarize(res)
        assert s["headline"]["limited"]["out_of_reach"] == out
        cell = s["cells"]["limited"]["infinity"]["fuzzy_pid_kanayama/randomised"]["mse_theta"]
        assert cell["bound_ratio"] == pytest.approx(rec["mse_theta"] / lower)
        md = report.protocol_markdown({**res, "summary": s, "metadata": {}})
        assert (f"{num(lower)} – {num(upper)}" + " (out of reach)" * out) in md
        assert ("(certified lower end of the open-loop bound above" in md) == bool(out)


def test_shipped_bounds_cover_every_robot_of_the_protocol_and_match_by_settings():
    proto = P.load_protocol()
    bounds = P.shipped_bounds(proto)
    assert set(bounds) == {r["name"] for r in proto["robot"]}
    for per_case in bounds.values():
        assert set(per_case) == set(P.PAPER_CASES)
    # A robot the file does not hold gets no bound rather than another robot's.
    other = copy.deepcopy(proto)
    other["robot"][0]["wheel_accel_limit"] = 3.0
    assert "limited" not in P.shipped_bounds(other)


def test_the_committed_held_out_results_resimulate_bit_for_bit():
    """docs/results.json, the numbers the README and docs/results.md are rendered from."""
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "docs" / "results.json"
    results = decode_nonfinite(json.loads(path.read_text()))
    assert set(results["seeds"].values()) == {"heldout"} and len(results["seeds"]) == 20
    assert not results["partial"] and not results["quick"]
    P.verify(results)


def test_ctrl_c_before_the_only_seed_ends_exits_130_with_a_partial_report(tmp_path, monkeypatch, capsys):
    def interrupted(proto, seed, **kw):  # the default run: one seed, stopped before it finishes
        raise KeyboardInterrupt

    monkeypatch.setattr(P, "run_seed", interrupted)
    out = tmp_path / "r"
    assert main(["reproduce", "--quick", "--no-plots", "--out", str(out)]) == 130
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err and "nothing to report yet" in captured.out
    res = json.loads((out / "results.json").read_text())
    assert res["partial"] is True and res["runs"] == {} and res["missing_seeds"] == [100]
    md = (out / "results.md").read_text()
    assert "From no finished seed" in md and "**PARTIAL**" in md and "nothing to report yet" in md
