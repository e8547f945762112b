"""Lost paths: a run whose position error grows past lost_distance above the start's, or whose commands run away,
is flagged in simulate, simulate_batch and the population cost, and counted wherever runs are reported."""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path

import numpy as np
import pytest

from fpid_core import PID, Kanayama, PopulationCost, Robot, Scenario, evaluate_population, simulate, simulate_batch
from fpid_core.trajectories import circle

# The analytic columns (integration=None) drift a few mm from the path under feed-forward: enough error for
# wrong-signed gains to amplify into a lost path (the consistent circle would keep them exactly on it).
CIRCLE = circle(1.0, 0.2, duration=20.0, integration=None)
IDLE = PID(np.zeros(18))  # no feedback, no feed-forward: the robot stays where it starts while the reference moves
LIMITED = Robot(wheel_speed_limit=1.5)


def test_a_controller_that_stays_put_is_lost_and_kanayama_is_not():
    idle, good = simulate(CIRCLE, IDLE), simulate(CIRCLE, Kanayama())
    assert idle.lost and not idle.diverged
    assert idle.metrics["all_samples"]["max_position_error"] == pytest.approx(
        np.max(np.hypot(idle.error[:, 0], idle.error[:, 1])), rel=1e-15)
    assert not good.lost and good.metrics["all_samples"]["max_position_error"] < 0.01
    batch = simulate_batch(CIRCLE, IDLE, [Robot(), LIMITED])
    assert batch.lost.tolist() == [True, True] and batch.lost.dtype == bool
    np.testing.assert_array_equal(batch.metrics["all_samples"]["max_position_error"],
                                  [idle.metrics["all_samples"]["max_position_error"]] * 2)
    assert not simulate_batch(CIRCLE, Kanayama(), [Robot(), LIMITED]).lost.any()


def test_the_error_counts_from_the_start_s_own():
    # 1 m off the path and converging: not lost for starting there; the same start with an idle controller is.
    x0, y0, th0 = CIRCLE.x[0], CIRCLE.y[0] + 1.0, CIRCLE.theta[0]
    good = simulate(CIRCLE, Kanayama(), initial_pose=(x0, y0, th0))
    assert good.metrics["all_samples"]["max_position_error"] >= 1.0 and not good.lost
    assert simulate(CIRCLE, IDLE, initial_pose=(x0, y0, th0)).lost
    # A wider lost_distance than the idle run's drift (2 m on this circle) keeps it tracked.
    assert not simulate(CIRCLE, IDLE, lost_distance=2.5).lost


def test_runaway_commands_alone_make_a_run_lost():
    wrong = PID(-np.full((6, 3), 3.0))  # wrong-signed gains: the commands wind up against the limit
    r = simulate(CIRCLE, wrong, LIMITED, lost_distance=1e3)  # the position test cannot fire
    m = r.metrics["all_samples"]
    assert not r.diverged and m["over_limit_commands"] > 0.05 * m["samples"] and r.lost
    assert m["over_limit_commands"] == int(np.sum(np.max(np.abs(r.commanded), axis=1) > 5.0 * 1.5))
    assert not simulate(CIRCLE, wrong, LIMITED, lost_distance=1e3, lost_command_share=1.0).lost
    # Without a speed limit nothing counts as runaway.
    assert simulate(CIRCLE, wrong, lost_distance=1e3).metrics["all_samples"]["over_limit_commands"] == 0


def test_the_population_reports_lost_rows_and_lost_cost_is_opt_in():
    # Feed-forward alone tracks from an on-path start; wrong-signed proportional gains lose the path.
    ff = PID(np.zeros(18), feedforward=True)
    gains = np.stack([np.zeros(18), np.tile([-1.0, 0.0, 0.0], 6)])
    scenarios = [Scenario(CIRCLE), Scenario(CIRCLE, weight=0.0)]
    cost = PopulationCost(scenarios, controller=ff)
    out = cost.outcomes(gains)
    np.testing.assert_array_equal(out.cost, cost(gains))  # the costs of today: lost_cost is unset
    rows = [simulate(CIRCLE, ff.with_gains(g)) for g in gains]
    assert out.lost.shape == out.diverged.shape == out.max_position_error.shape == (2, 2)
    assert out.lost.tolist() == [[r.lost] * 2 for r in rows]
    assert out.max_position_error[:, 0].tolist() == [r.metrics["all_samples"]["max_position_error"] for r in rows]
    assert out.over_limit_commands.dtype == np.int64
    assert [r.lost for r in rows] == [False, True] and not out.diverged.any()
    priced = evaluate_population(scenarios, gains, controller=ff, lost_cost=1e3)
    assert priced[0] == out.cost[0] and priced[1] == out.cost[1] + 1e3  # added: lost rows stay ranked
    report = evaluate_population(scenarios, gains, controller=ff, outcomes=True)
    np.testing.assert_array_equal(report.lost, out.lost)


@pytest.mark.parametrize("key, value, match", [
    ("lost_distance", 0.0, "lost_distance must be finite and > 0, got 0"),
    ("lost_distance", math.inf, "lost_distance must be finite and > 0, got inf"),
    ("lost_command_factor", -2.0, "lost_command_factor must be finite and > 0, got -2"),
    ("lost_command_share", 1.5, "lost_command_share must be at most 1 .*, got 1.5"),
    ("lost_command_share", math.nan, "lost_command_share must be finite and > 0, got nan"),
])
def test_bad_thresholds_are_refused_naming_the_key_and_the_value(key, value, match):
    for call in (lambda: simulate(CIRCLE, Kanayama(), **{key: value}),
                 lambda: simulate_batch(CIRCLE, Kanayama(), [Robot()], **{key: value}),
                 lambda: PopulationCost(CIRCLE, controller=IDLE, **{key: value})):
        with pytest.raises(ValueError, match=match):
            call()
    with pytest.raises(TypeError, match=f"{key} must be a number, got True"):
        simulate(CIRCLE, Kanayama(), **{key: True})
    with pytest.raises(ValueError, match="lost_cost must be >= 0"):
        PopulationCost(CIRCLE, controller=IDLE, lost_cost=-1.0)


def test_tune_warns_naming_the_scenario_it_loses():
    from fpid_core import tune

    short = circle(1.0, 0.2, duration=10.0)
    with pytest.warns(UserWarning) as caught:
        r = tune(short, "pid", bounds=[(0.0, 1e-12)] * 18, feedforward=False, n=2, generations=1, threads=1,
                 progress=False)
    lost = [w for w in r.warnings if "loses the path" in w]
    assert lost and repr(short.name) in lost[0] and "above the start's (> 0.5 m)" in lost[0]
    assert any("loses the path" in str(w.message) for w in caught)


def test_a_lost_run_in_a_study_is_not_a_success():
    from fpid_core import study
    from fpid_core.study import report, tasks

    spec = study.loads("""
name = "lost"
[axes]
paths = [{ path = "circle", radius = 1.0, speed = 0.2, duration = 8.0 }]
controllers = ["pid"]
optimizers = [{ optimizer = "pso", n = 4, generations = 2 }]
seeds = [0]
[monte_carlo]
n = 3
seed = 1
[monte_carlo.perturb]
start_lateral = { normal = [0.0, 0.01] }
""")
    (tune_task, (batch,)), = tasks.plan(spec)
    idle = {"controller": {"name": "pid", "feedforward": False}, "x": [0.0] * 18}
    rows = tasks.run_monte_carlo(spec, batch, idle)["rows"]
    assert [(r["lost"], r["diverged"], r["error"]) for r in rows] == [(True, False, None)] * 3
    assert all(r["max_position_error"] > 0.5 for r in rows)
    nominal = dict(rows[0], kind="nominal", evaluation=-1, lost=False)
    (s,) = report.summarize(rows + [nominal])
    assert s["mc_success"] == 0.0 and s["mc_lost"] == 3 and s["nominal_lost"] == 0
    assert math.isnan(s["mc_median"])  # percentiles are over the successful runs only: none
    text = report.markdown([s], "lost")
    assert "| 0/1 |" in text and "| 3/3 | 0 % |" in text
    # Rows of an older fpid, without the column: not recorded, never counted as 0.
    old = [{k: v for k, v in r.items() if k != "lost"} for r in rows + [nominal]]
    (s_old,) = report.summarize(old)
    assert s_old["mc_success"] is None and s_old["mc_lost"] is None
    assert s_old["mc_median"] == pytest.approx(float(np.median([r["mse_path_after_first_update"] for r in rows])))
    assert report.markdown([s_old], "old").count("not recorded") == 3


def _committed_results():
    from fpid_core._io import decode_nonfinite
    from fpid_core.paper import protocol as P

    # fpid 0.2's held-out run (the nominal-trained fuzzy PID of issue 24), kept as it was written.
    path = Path(__file__).resolve().parents[1] / "docs" / "archive" / "results-0.2.json"
    return P.upgrade(decode_nonfinite(json.loads(path.read_text())))


def test_the_protocol_report_counts_lost_seeds_next_to_the_median():
    from fpid_core.paper import protocol as P
    from fpid_core.report import protocol_markdown

    results = _committed_results()
    recorded = "lost" in next(iter(results["runs"]["100"]["limited"]["infinity"].values()))["cases"]["infinity"]
    if recorded:  # once docs/results.json is rerun with the lost flags: drop them to read it as an old file
        for per_robot in results["runs"].values():
            for per_path in per_robot.values():
                for per_variant in per_path.values():
                    for rec in per_variant.values():
                        for case in rec["cases"].values():
                            case.pop("lost")
    old = P.summarize(results)
    assert old["cells"]["limited"]["infinity_robust"]["fuzzy_pid_ff/nominal"]["mse_x"]["lost"] is None
    assert old["headline"]["limited"]["lost"] is None
    results["summary"] = old
    assert "lost runs not recorded" in protocol_markdown(results)
    # The eight seeds of issue 24 that lose the path in the infinity robustness case, marked as a new run marks them.
    lost_seeds = {"101", "105", "108", "109", "110", "111", "112", "119"}
    new = copy.deepcopy(results)
    for seed, per_robot in new["runs"].items():
        for rname, per_path in per_robot.items():
            for per_variant in per_path.values():
                for key, rec in per_variant.items():
                    for cname, case in rec["cases"].items():
                        case["lost"] = (rname, key, cname, seed in lost_seeds) == (
                            "limited", "fuzzy_pid_ff/nominal", "infinity_robust", True)
    new["summary"] = P.summarize(new)
    cell = new["summary"]["cells"]["limited"]["infinity_robust"]["fuzzy_pid_ff/nominal"]["mse_x"]
    assert cell["lost"] == 8 and cell["share_beat"] == 0.0
    assert new["summary"]["headline"]["limited"]["lost"] == {"infinity_robust": 8}
    assert new["summary"]["headline"]["ideal"]["lost"] == {}
    text = protocol_markdown(new)
    assert "(65×), 8/20 lost, 0% beat" in text
    assert "fpid's controller lost the path in 8 of 20 seeds (Infinity path, robustness test)." in text
    assert "no run of fpid's controller lost the path" in text
