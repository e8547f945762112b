"""The paper's numbers, the verdicts, results.md / results.json and their atomic writing."""

from __future__ import annotations

import json
import math
import os
import re
from pathlib import Path

import numpy as np
import pytest

from fpid_core._io import atomic_write_text
from fpid_core import paper, report, trajectories

# The project's shared folder sits beside the repository (in development and in CI).
PAPER_TEXT = Path(
    os.environ.get("FPID_PAPER", Path(__file__).resolve().parents[2] / "shared/paper/000_9f6f3202610fbd8f.txt")
)


def _number(text: str) -> float:
    """A number as the paper prints it: ``$6.7944*10^{-7}$``, ``0.000214``, ``n=20``, ``pi/2``."""
    m = re.search(r"(\d+(?:\.\d+)?)\s*\*\s*10\^\{(-?\d+)\}", text)
    if m:
        return float(m.group(1)) * 10.0 ** int(m.group(2))
    m = re.search(r"-?\d+(?:\.\d+)?", text)
    assert m, text
    return float(m.group(0))


def _pose(text: str) -> tuple[float, ...]:
    return tuple(math.pi / 2 if p.strip() == "pi/2" else float(p) for p in text.strip("[]").split(","))


# -- the paper's numbers ---------------------------------------------------------------------------------
def test_every_number_is_what_its_quoted_text_says():
    values = {
        **{(c, m): v for c, d in paper.PUBLISHED.items() for m, v in d.items()},
        **{("ref3", m): v for m, v in paper.REF3["star_robust"].items()},
        **{("firefly", k): v for k, v in paper.FIREFLY.items()},
    }
    for key, value in values.items():
        _, quote = paper.SOURCES[key]
        assert _number(quote) == pytest.approx(value, rel=1e-12), key
    for case, pose in {**paper.START, **paper.ROBUST_START}.items():
        assert _pose(paper.SOURCES[("start", case)][1]) == pytest.approx(pose, abs=1e-15), case
    assert set(values) | {("start", c) for c in (*paper.START, *paper.ROBUST_START)} | {
        ("disturbance", "wheels")
    } == set(paper.SOURCES)


@pytest.mark.skipif(not PAPER_TEXT.exists(), reason="the paper's text is not available (set FPID_PAPER)")
def test_quotes_stand_in_the_paper():
    text = PAPER_TEXT.read_text(encoding="utf-8")
    for key, (_, quote) in paper.SOURCES.items():
        assert quote in text, key
    # Table 2 rows, read straight from the file.
    for row, case in (("Path 1", "infinity"), ("Path 2", "star")):
        line = next(ln for ln in text.splitlines() if ln.startswith(row + "\t"))
        cells = [_number(c) for c in line.split("\t")[1:]]
        assert cells == pytest.approx([paper.TABLE2[case][m] for m in paper.METRICS], rel=1e-12)
    # Table 3: one row of six numbers, the fuzzy PID then ref [3].
    line = next(ln for ln in text.splitlines() if ln.startswith("0.000214\t"))
    cells = [float(c) for c in line.split("\t") if c.strip()]
    want = [paper.ROBUST["star_robust"][m] for m in ("mse_x", "mse_y", "mse_theta")]
    want += [paper.REF3["star_robust"][m] for m in ("mse_x", "mse_y", "mse_theta")]
    assert cells == want


def test_table2_path_is_the_rounded_sum():
    for case in paper.NOMINAL_CASES:
        d = paper.TABLE2[case]
        assert float(f"{d['mse_x'] + d['mse_y'] + d['mse_theta']:.3g}") == d["mse_path"]


def test_start_poses_agree_with_the_trajectories_module():
    assert paper.START == dict(trajectories.NOMINAL_START)
    assert paper.ROBUST_START == {f"{k}_robust": v for k, v in trajectories.ROBUST_START.items()}


def test_paper_mse_and_derived_path():
    assert paper.paper_mse("star") == dict(paper.TABLE2["star"])
    d = paper.paper_mse("infinity_robust")
    assert d["mse_path"] == pytest.approx(1.7e-5 + 1.1e-5 + 5.5e-4, rel=1e-15)
    assert paper.is_derived("infinity_robust", "mse_path") and not paper.is_derived("infinity", "mse_path")
    assert paper.paper_mse("star_robust", derive_path=False)["mse_path"] is None
    assert paper.paper_mse("ref3")["mse_theta"] == 1.18
    with pytest.raises(ValueError, match="case must be one of"):
        paper.paper_mse("circle")
    json.dumps(paper.as_dict(), allow_nan=False)  # JSON-ready


# -- verdicts --------------------------------------------------------------------------------------------
def m(x, y, t):
    return {"mse_x": x, "mse_y": y, "mse_theta": t}


def both(x, y, t, strict_theta=None):
    return {"after_first_update": m(x, y, t), "all_samples": m(x, y, t if strict_theta is None else strict_theta)}


@pytest.fixture
def cases():
    return {
        # Path MSE: fuzzy_pid 7e-6, fuzzy_pid_ff 4.2e-6 (best). Kanayama is better still but a baseline.
        "infinity": {
            "fuzzy_pid": both(1e-6, 5e-6, 1e-6, strict_theta=1.5e-3),
            "fuzzy_pid_ff": both(2e-6, 2e-6, 2e-7, strict_theta=1.5e-3),
            "kanayama": both(1e-7, 1e-7, 1e-7),
            "pid": both(math.inf, math.inf, math.inf),
        },
        "star": {"fuzzy_pid": both(1e-5, 1e-6, 1e-6), "fuzzy_pid_ff": both(math.inf, math.inf, math.inf)},
        "infinity_robust": {"fuzzy_pid": both(1e-5, 1e-5, 1e-3)},
        "star_robust": {"fuzzy_pid": both(2e-4, 1e-3, 5e-4), "kanayama": both(8e-4, 1e-3, 2e-3)},
    }


def test_summarize_picks_one_fuzzy_controller_per_case_and_judges_each_cell(cases):
    s = report.summarize(report.make_results(cases))
    inf = s["cases"]["infinity"]
    assert inf["controller"] == "fuzzy_pid_ff"  # lowest path among the fuzzy PIDs; Kanayama not a contender
    c = inf["cells"]
    assert c["mse_x"]["ratio"] == pytest.approx(2e-6 / 1.6529e-6) and not c["mse_x"]["beats"]
    assert c["mse_y"]["ratio"] == pytest.approx(2e-6 / 6.22e-6) and c["mse_y"]["beats"]
    assert c["mse_theta"]["beats"] and c["mse_path"]["beats"]
    # The path MSE is the sum of the other three: shown, not counted (the paper's 12 cells are x, y, theta).
    assert c["mse_path"]["derived"]
    assert (inf["beaten"], inf["published"], inf["beats_all"]) == (2, 3, False)
    # A diverged contender is never the best and never beats anything.
    assert s["cases"]["star"]["controller"] == "fuzzy_pid" and s["cases"]["star"]["beats_all"]
    # Robustness: the path is derived (sum of the paper's three), shown, not counted.
    rob = s["cases"]["infinity_robust"]
    assert rob["cells"]["mse_path"]["derived"] and rob["cells"]["mse_path"]["paper"] == pytest.approx(5.78e-4)
    assert (rob["beaten"], rob["published"]) == (2, 3)
    assert not rob["cells"]["mse_theta"]["beats"]
    ref3 = s["ref3"]
    assert ref3["against"] == "ref3" and ref3["beats_all"] and ref3["published"] == 3
    assert ref3["cells"]["mse_theta"]["ratio"] == pytest.approx(5e-4 / 1.18)
    # ref [3] is reported apart: the totals are the paper's own 12 cells.
    assert (s["beaten"], s["published"], s["beats_all"]) == (2 + 3 + 2 + 2, 3 + 3 + 3 + 3, False)


def test_summarize_windows_and_contenders(cases):
    res = report.make_results(cases)
    strict = report.summarize(res, window="all_samples")["cases"]["infinity"]
    assert strict["cells"]["mse_theta"]["ratio"] == pytest.approx(1.5e-3 / 6.7944e-7)
    assert strict["beaten"] == 1  # only y: the start sample dominates theta
    with_baselines = report.summarize(res, contenders=("fuzzy_pid", "fuzzy_pid_ff", "kanayama"))
    assert with_baselines["cases"]["infinity"]["controller"] == "kanayama"
    assert with_baselines["cases"]["infinity"]["beats_all"]
    # Any fuzzy variant competes by default; baselines never do.
    extra = dict(cases, star={**cases["star"], "fuzzy_pid_faithful": both(1e-9, 1e-9, 1e-9)})
    s = report.summarize(report.make_results(extra))
    assert s["cases"]["star"]["controller"] == "fuzzy_pid_faithful"
    assert s["contenders"] == ["fuzzy_pid", "fuzzy_pid_ff", "fuzzy_pid_faithful"]
    with pytest.raises(TypeError, match="sequence of controller names"):
        report.summarize(res, contenders="kanayama")
    none = report.summarize(report.make_results({"star": {"pid": both(1e-9, 1e-9, 1e-9)}}))
    assert none["cases"]["star"]["controller"] is None and none["beaten"] == 0 and not none["beats_all"]
    with pytest.raises(ValueError, match="window must be one of"):
        report.summarize(res, window="all")


def test_ratio_exactly_one_is_not_a_win():
    res = report.make_results({"star": {"fuzzy_pid": {"after_first_update": dict(paper.TABLE2["star"])}}})
    v = report.summarize(res)["cases"]["star"]
    assert all(c["ratio"] == 1.0 and not c["beats"] for c in v["cells"].values())


def test_make_results_checks_and_fills(cases):
    res = report.make_results({"star": {"pid": {"after_first_update": {"mse_x": np.float64(1.0), "mse_y": 2, "mse_theta": 3.0}}}})
    assert res["cases"]["star"]["pid"]["after_first_update"]["mse_path"] == 6.0
    assert res["paper"]["infinity"]["mse_x"] == 1.6529e-6 and res["paper"]["ref3"]["mse_theta"] == 1.18
    with pytest.raises(ValueError, match=r"cases\['star'\]\['pid'\]\['after_first_update'\] is missing 'mse_theta'"):
        report.make_results({"star": {"pid": {"after_first_update": {"mse_x": 1.0, "mse_y": 1.0}}}})
    with pytest.raises(ValueError, match="window must be one of after_first_update, all_samples"):
        report.make_results({"star": {"pid": {"k=0": m(1, 1, 1)}}})
    with pytest.raises(TypeError, match=r"\['mse_x'\] must be a number"):
        report.make_results({"star": {"pid": {"after_first_update": m("small", 1, 1)}}})
    with pytest.raises(TypeError, match="cases must be a mapping"):
        report.make_results([1, 2])


def test_cases_from_real_runs():
    from fpid_core import Kanayama, simulate

    ref = trajectories.infinity(duration=5.0)
    r = simulate(ref, Kanayama(1.0, 4.0, 2.0))
    cases = report.cases_from_runs({"infinity": {"kanayama": r}}, extra=("rmse_x",))
    got = cases["infinity"]["kanayama"]
    for w in report.WINDOWS:
        assert got[w]["mse_theta"] == r.metrics[w]["mse_theta"] and got[w]["rmse_x"] == r.metrics[w]["rmse_x"]
        assert got[w]["diverged"] is False
    # The strict window holds the start sample (heading error 1.21 rad) on top of the paper window's samples.
    n = r.t.size
    assert got["all_samples"]["mse_theta"] * n == pytest.approx(got["after_first_update"]["mse_theta"] * (n - 1) + r.error[0, 2] ** 2)
    assert report.make_results(cases)["cases"] == cases
    with pytest.raises(TypeError, match="must be a SimulationResult"):
        report.cases_from_runs({"infinity": {"kanayama": 1.0}})


# -- results.md and the summary -----------------------------------------------------------------------------
def _table(md: str, heading_start: str) -> list[str]:
    lines = md.splitlines()
    k = next(i for i, ln in enumerate(lines) if ln.startswith(heading_start))
    rows = []
    for ln in lines[k + 2 :]:
        if ln.startswith("|"):
            rows.append(ln)
        elif rows:
            break
    return rows


def test_markdown_tables(cases):
    md = report.results_markdown(report.make_results(cases, metadata={"seed": 7, "version": "0.1.0"}))
    headings = [ln for ln in md.splitlines() if ln.startswith(("## Table", "## Against"))]
    assert len(headings) == 6 and all("MSE window `after_first_update`" in h or "MSE window `all_samples`" in h for h in headings)
    rows = _table(md, "## Table 2: nominal tracking — MSE window `after_first_update`")
    assert rows[2].split("|")[2].strip() == "**paper** (Table 2)"
    assert "1.6529e-06" in rows[2] and "6.7944e-07" in rows[2]  # the paper's digits
    best = next(r for r in rows if "(best fpid)" in r)
    cells = [c.strip() for c in best.split("|")[3:7]]
    assert cells == ["2e-06 (1.2×) ✗", "2e-06 (0.32×) ✓", "2e-07 (0.29×) ✓", "4.2e-06 (0.49×) ✓"]
    kan = next(r for r in rows if "| Kanayama |" in r)
    assert "✓" not in kan and "✗" not in kan  # baselines carry ratios, not verdicts
    assert "diverged" in next(r for r in rows if "| PID |" in r)
    rob = _table(md, "## Table 3: robustness")
    assert "0.000578 Σ" in rob[2]
    rob_best = next(r for r in rob if "(best fpid)" in r)
    assert rob_best.rstrip(" |").endswith("(1.8×)")  # derived path: ratio shown, no mark
    ref3 = _table(md, "## Against ref [3]")
    assert "**ref [3]** (Table 3)" in ref3[2] and "| 1.18 |" in ref3[2]
    assert "- Infinity path: **fuzzy PID + feed-forward** beats the paper in 2 of 3 cells; not in MSE x 1.2×" in md
    assert "- seed: 7" in md and "- version: 0.1.0" in md


def test_markdown_gains_and_timings():
    meta = {
        "gains": {"fuzzy_pid": np.arange(24.0), "pid": [0.5] * 18, "kanayama": {"kx": 1.0}},
        "timings": {"tune": 12.5},
        "settings": {"dt": 0.1},
    }
    md = report.results_markdown(report.make_results({"star": {"pid": both(1, 1, 1)}}, metadata=meta))
    rows = _table(md, "**fuzzy PID**")
    assert rows[0] == "| block (error, wheel) | Ke | Kd | α | β |"
    assert rows[2] == "| x, L | 0 | 1 | 2 | 3 |" and rows[-1] == "| θ, R | 20 | 21 | 22 | 23 |"
    assert "| Kp | Ki | Kd |" in _table(md, "**PID**")[0]
    assert "- Kanayama: kx = 1" in md and "| tune | 12.5 |" in md and "- dt: 0.1" in md


def test_summary_text_fits_one_screen(cases):
    text = report.summary_text(report.make_results(cases))
    lines = text.splitlines()
    assert len(lines) <= 24 and max(map(len, lines)) <= 100
    text.encode("ascii")
    row = next(ln for ln in lines if ln.startswith("  infinity ") and "fuzzy_pid_ff" in ln)
    assert row.split()[-8:] == ["2e-06", "1.2x-", "2e-06", "0.32x+", "2e-07", "0.29x+", "4.2e-06", "0.49x."]
    assert "9 of 12 published cells beaten" in text
    assert "MSE window 'after_first_update'" in text and "MSE window 'all_samples'" in text


# -- JSON and atomic writing ---------------------------------------------------------------------------------
def test_json_round_trip(cases, tmp_path):
    meta = {"gains": {"fuzzy_pid": np.linspace(0, 1, 24)}, "seed": np.uint64(2**63), "ok": np.bool_(True),
            "where": tmp_path, "timings": {"tune": np.float32(1.5)}}  # fmt: skip
    res = report.make_results(cases, metadata=meta)
    files = report.write_results(res, tmp_path / "out")
    text = Path(files["json"]).read_text()
    assert "Infinity" not in text and "NaN" not in text
    json.loads(text)  # strict JSON
    back = report.read_results(files["json"])
    assert back["schema"] == report.SCHEMA
    assert back["cases"] == res["cases"]  # inf restored
    assert back["cases"]["infinity"]["pid"]["after_first_update"]["mse_x"] == math.inf
    assert back["paper"] == res["paper"]
    assert back["metadata"]["gains"]["fuzzy_pid"] == pytest.approx(np.linspace(0, 1, 24).tolist(), abs=0)
    assert back["metadata"]["seed"] == 2**63 and back["metadata"]["ok"] is True
    assert back["metadata"]["where"] == str(tmp_path) and back["metadata"]["timings"]["tune"] == 1.5
    assert Path(files["markdown"]).read_text() == report.results_markdown(res)
    # What was read back renders the same tables.
    assert report.results_markdown(back) == report.results_markdown(res)
    nan = report.read_results(
        report.write_results(report.make_results({"star": {"pid": both(math.nan, 1, 1)}}), tmp_path)["json"]
    )
    assert math.isnan(nan["cases"]["star"]["pid"]["after_first_update"]["mse_x"])


def _listing(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir())


def test_atomic_write_leaves_no_temporary_file(tmp_path):
    target = tmp_path / "results.json"
    atomic_write_text(target, "first\n")
    atomic_write_text(target, "second\n")
    assert target.read_text() == "second\n"
    assert _listing(tmp_path) == ["results.json"]
    # Permissions of any new file (a temporary-file helper would leave 0o600).
    plain = tmp_path / "plain.txt"
    plain.write_text("x")
    assert target.stat().st_mode == plain.stat().st_mode


def test_failed_write_keeps_the_old_file_whole(tmp_path, monkeypatch):
    target = tmp_path / "results.json"
    atomic_write_text(target, "old\n")

    def broken_fsync(fd):
        raise OSError("disk full")

    monkeypatch.setattr(os, "fsync", broken_fsync)
    with pytest.raises(OSError, match="disk full"):
        atomic_write_text(target, "new\n" * 1000)
    assert target.read_text() == "old\n"
    assert _listing(tmp_path) == ["results.json"]
    monkeypatch.undo()

    def interrupted_fsync(fd):
        raise KeyboardInterrupt

    monkeypatch.setattr(os, "fsync", interrupted_fsync)
    with pytest.raises(KeyboardInterrupt):
        atomic_write_text(target, "new\n")
    assert target.read_text() == "old\n"
    assert _listing(tmp_path) == ["results.json"]
    monkeypatch.undo()

    def broken_replace(src, dst):
        raise OSError("cross-device")

    monkeypatch.setattr(os, "replace", broken_replace)
    with pytest.raises(OSError, match="cross-device"):
        atomic_write_text(target, "new\n")
    assert target.read_text() == "old\n"
    assert _listing(tmp_path) == ["results.json"]


def test_unserializable_results_write_nothing(cases, tmp_path):
    res = report.make_results(cases)
    report.write_results(res, tmp_path)
    before = {p: (tmp_path / p).read_bytes() for p in _listing(tmp_path)}
    bad = report.make_results(cases, metadata={"controller": object()})
    with pytest.raises(TypeError, match=r"results\['metadata'\]\['controller'\] is not JSON-ready"):
        report.write_results(bad, tmp_path)
    assert {p: (tmp_path / p).read_bytes() for p in _listing(tmp_path)} == before
