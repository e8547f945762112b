"""Figures from real (short) closed-loop runs: content, files, the FLC surface and the GIF animation."""

from __future__ import annotations

import math
import sys

import numpy as np
import pytest

matplotlib = pytest.importorskip("matplotlib")
PIL_Image = pytest.importorskip("PIL.Image")

from fpid_core import FuzzyPID, Kanayama, paper_flc, simulate
from fpid_core import plotting as P
from fpid_core.trajectories import ROBUST_START, infinity, star

# Gains that track the paper's paths with the paper's wheel sign (from the controller tests).
GAINS = np.array([[1.0, 0.2, -0.2, -0.5], [1.0, 0.2, -0.2, -0.5], [1.0, 0.2, -0.2, -0.5], [1.0, 0.2, 0.2, 0.5],
                  [1.0, 0.2, -0.2, -0.5], [1.0, 0.2, 0.2, 0.5]]).ravel()  # fmt: skip


@pytest.fixture(scope="module")
def runs():
    ref = infinity(duration=12.0)
    return {
        "fuzzy_pid_ff": simulate(ref, FuzzyPID(GAINS, feedforward=True)),
        "kanayama": simulate(ref, Kanayama(1.0, 4.0, 2.0)),
    }


@pytest.fixture(scope="module")
def robust_run():
    ref = star(duration=6.0)
    return simulate(ref, FuzzyPID(GAINS, feedforward=True), initial_pose=ROBUST_START["star"], disturbance="wheel_sine")


def _png_size(path):
    with PIL_Image.open(path) as im:
        assert im.format == "PNG"
        return im.size


def _lines(ax):
    return [
        (ln.get_label(), np.asarray(ln.get_xdata(), float), np.asarray(ln.get_ydata(), float)) for ln in ax.get_lines()
    ]


def _suptitle(fig):
    return fig.get_suptitle() if hasattr(fig, "get_suptitle") else fig._suptitle.get_text()


def test_path_figure_draws_every_run_and_the_reference(runs, tmp_path):
    out = tmp_path / "sub" / "path.png"
    fig = P.plot_path(runs, case="infinity", path=out, dpi=50)
    (ax,) = fig.axes
    lines = {lab: (x, y) for lab, x, y in _lines(ax)}
    for label, r in runs.items():
        x, y = lines[P.CONTROLLER_NAMES[label]]
        np.testing.assert_array_equal(x, r.pose[:, 0])
        np.testing.assert_array_equal(y, r.pose[:, 1])
    rx, ry = lines["reference"]
    np.testing.assert_array_equal(rx, runs["kanayama"].reference_pose[:, 0])
    np.testing.assert_array_equal(ry, runs["kanayama"].reference_pose[:, 1])
    # Both runs start at the paper's infinity start pose: one start marker, labelled with the pose.
    start = [lab for lab in lines if lab.startswith("start")]
    assert start == ["start (0.75 m, 0 m, 0 rad)"]
    title = ax.get_title()
    assert "Infinity path" in title and "linspace 101" in title and "Kanayama" in title
    assert ax.get_xlabel() == "x [m]" and ax.get_ylabel() == "y [m]"
    assert _png_size(out) == (round(5.0 * 50), round(4.6 * 50))


def test_path_marks_each_start_when_they_differ(runs, robust_run):
    fig = P.plot_path({"nominal": runs["kanayama"], "robust": robust_run}, sampling=None)
    (ax,) = fig.axes
    dots = [ln for ln in ax.get_lines() if ln.get_marker() == "o"]
    assert len(dots) == 2
    assert "centroid" not in ax.get_title()


def test_a_diverged_run_is_labelled_and_does_not_hide_the_reference(runs):
    ref = infinity(duration=12.0)
    bad = simulate(ref, FuzzyPID(np.tile([1.0, 0.1, 0.5, 0.5], 6)), runaway_bound=5.0)
    assert bad.diverged
    stop = ref.t[bad.diverged_at]
    both = {"fuzzy_pid": bad, "kanayama": runs["kanayama"]}
    fig = P.plot_path(both)
    (ax,) = fig.axes
    lines = {lab: x for lab, x, _ in _lines(ax)}
    assert f"fuzzy PID (diverged at t = {stop:.4g} s)" in lines
    assert lines["reference"].size == ref.t.size  # the longest run's reference, not the truncated one
    assert ax.get_xlim()[1] - ax.get_xlim()[0] < 10.0  # the view stays on the reference
    fig = P.plot_errors(both)
    assert f"fuzzy PID (diverged at t = {stop:.4g} s)" in [t.get_text() for t in fig.legends[0].get_texts()]


def test_states_figure_has_x_y_theta_against_the_reference(runs):
    fig = P.plot_states(runs, case="infinity", sampling="midpoint 101")
    axes = fig.axes
    assert [a.get_ylabel() for a in axes] == ["x [m]", "y [m]", r"$\theta$ [rad]"]
    assert axes[-1].get_xlabel() == "time [s]"
    for j, ax in enumerate(axes):
        lines = {lab: y for lab, _, y in _lines(ax)}
        np.testing.assert_array_equal(lines["fuzzy PID + feed-forward"], runs["fuzzy_pid_ff"].pose[:, j])
        np.testing.assert_array_equal(lines["reference"], runs["fuzzy_pid_ff"].reference_pose[:, j])
    assert "midpoint 101" in _suptitle(fig)
    assert len(fig.legends) == 1


def test_wheel_figure_shows_right_then_left(runs, robust_run):
    fig = P.plot_wheels(runs)
    right, left = fig.axes
    assert right.get_ylabel() == "$v_R$ [m/s]" and left.get_ylabel() == "$v_L$ [m/s]"
    r = runs["kanayama"]
    np.testing.assert_array_equal(_lines(right)[1][2], r.commanded[:, 1])
    np.testing.assert_array_equal(_lines(left)[1][2], r.commanded[:, 0])
    # "applied" includes the disturbance 0.1 sin(2t) on both wheels.
    fig = P.plot_wheels(robust_run, which="applied", case="star_robust")
    y = _lines(fig.axes[0])[0][2]
    np.testing.assert_allclose(y - robust_run.commanded[:, 1], 0.1 * np.sin(2 * robust_run.t), atol=1e-12)
    assert "Star path, robustness test" in _suptitle(fig)
    with pytest.raises(ValueError, match="which must be"):
        P.plot_wheels(runs, which="measured")


def test_error_figure_names_the_window_and_the_mse(runs):
    fig = P.plot_errors(runs, case="infinity", window="all_samples", detail=None)
    assert [a.get_ylabel() for a in fig.axes] == ["$e_x$ [m]", "$e_y$ [m]", r"$e_\theta$ [rad]"]
    np.testing.assert_array_equal(_lines(fig.axes[2])[0][2], runs["fuzzy_pid_ff"].error[:, 2])
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    m = runs["kanayama"].metrics["all_samples"]
    assert f"Kanayama: MSE x {m['mse_x']:.3g} m², y {m['mse_y']:.3g} m², θ {m['mse_theta']:.3g} rad²" in labels
    assert "window 'all_samples'" in _suptitle(fig)
    fig = P.plot_errors(runs, window=None, detail=None)
    assert [t.get_text() for t in fig.legends[0].get_texts()] == ["fuzzy PID + feed-forward", "Kanayama"]


def test_error_figure_shows_the_steady_state_beside_the_start(runs):
    # Default: a second column with |e| on a log axis, so that errors 1e4 times smaller than the start
    # transient stay readable.
    fig = P.plot_errors(runs, case="infinity", window=None)
    left, right = fig.axes[0::2], fig.axes[1::2]
    assert [a.get_ylabel() for a in left] == ["$e_x$ [m]", "$e_y$ [m]", r"$e_\theta$ [rad]"]
    assert [a.get_ylabel() for a in right] == ["|$e_x$| [m]", "|$e_y$| [m]", r"|$e_\theta$| [rad]"]
    assert all(a.get_yscale() == "log" for a in right) and all(a.get_yscale() == "linear" for a in left)
    assert [a.get_xlabel() for a in fig.axes[-2:]] == ["time [s]", "time [s]"]
    for j, ax in enumerate(right):
        lines = {lab: y for lab, _, y in _lines(ax)}
        np.testing.assert_array_equal(lines["Kanayama"], np.abs(runs["kanayama"].error[:, j]))
        lo, hi = ax.get_ylim()
        assert hi / lo < 1e7  # six decades under the largest error, not down to a zero crossing
    assert right[0].get_title(loc="left").startswith("(d) as (a)")
    # A time instead: the same errors from then on, the y axis fitted to that part.
    fig = P.plot_errors(runs, detail=4.0)
    zoom = fig.axes[5]
    assert zoom.get_xlim() == (4.0, 12.0) and zoom.get_yscale() == "linear"
    late = np.concatenate([np.abs(r.error[r.t >= 4.0, 2]) for r in runs.values()])
    assert max(abs(v) for v in zoom.get_ylim()) < 1.2 * late.max()
    assert max(abs(v) for v in fig.axes[4].get_ylim()) > 3 * late.max()  # the whole run: dominated by t = 0
    with pytest.raises(ValueError, match="detail must lie inside"):
        P.plot_errors(runs, detail=50.0)
    with pytest.raises(ValueError, match="detail must be 'log'"):
        P.plot_errors(runs, detail="zoom")


def test_wheel_figure_draws_the_robots_limit_and_given_limits():
    from fpid_core import Robot

    ref = infinity(duration=6.0)
    run = simulate(ref, Kanayama(1.0, 4.0, 2.0), Robot(wheel_speed_limit=0.3))
    fig = P.plot_wheels({"kanayama": run})
    for ax in fig.axes:
        bounds = [ln for ln in ax.get_lines() if len(set(np.asarray(ln.get_ydata(), float))) == 1
                  and ln.get_linestyle() == "--"]  # fmt: skip
        assert sorted(float(ln.get_ydata()[0]) for ln in bounds) == [-0.3, 0.3]
    assert "wheel speed limit ±0.3 m/s" in [t.get_text() for t in fig.legends[0].get_texts()]
    # Given limits win over the robot's; an acceleration limit adds a row per wheel with dv/dt.
    fig = P.plot_wheels({"kanayama": run}, limits=(0.25, 1.5))
    assert [a.get_ylabel() for a in fig.axes] == [r"$v_R$ [m/s]", r"$v_L$ [m/s]", r"$\Delta v_R / \Delta t$ [m/s²]",
                                                  r"$\Delta v_L / \Delta t$ [m/s²]"]  # fmt: skip
    for ax, want in zip(fig.axes, (0.25, 0.25, 1.5, 1.5)):
        ys = sorted(float(ln.get_ydata()[0]) for ln in ax.get_lines()[1:])
        assert ys == [-want, want]
    _, t, a = _lines(fig.axes[2])[0]
    np.testing.assert_array_equal(t, run.t[1:])
    np.testing.assert_allclose(a, np.diff(run.commanded[:, 1]) / 0.1)
    # No limit anywhere: no lines.
    fig = P.plot_wheels(simulate(ref, Kanayama()))
    assert [len(ax.get_lines()) for ax in fig.axes] == [1, 1]
    with pytest.raises(ValueError, match="speed limit must be a number > 0"):
        P.plot_wheels(run, limits=(-1.0, None))


def test_path_marks_the_waypoints_of_a_waypoint_reference():
    from fpid_core.trajectories import from_waypoints

    pts = [[0.0, 0.0], [1.0, 0.6], [2.0, 0.0], [3.0, 0.5]]
    ref = from_waypoints(pts, 0.3)
    run = simulate(ref, Kanayama())
    (ax,) = P.plot_path(run, reference=ref).axes
    marks = {lab: (x, y) for lab, x, y in _lines(ax)}
    x, y = marks["waypoints (4)"]
    np.testing.assert_array_equal(np.column_stack([x, y]), pts)
    (ax,) = P.plot_path(run).axes  # no reference object: nothing to mark
    assert not [lab for lab, _, _ in _lines(ax) if lab.startswith("waypoints")]


def _vlines(ax):
    return [ln for ln in ax.get_lines() if ln.get_linestyle() == ":"]


def test_convergence_draws_one_line_per_controller_and_the_stage_switch(tmp_path):
    hist = {c: np.geomspace(10.0 * (k + 1), 0.1 * (k + 1), 40) for k, c in enumerate(("fuzzy_pid", "pid", "kanayama"))}
    out = tmp_path / "conv.png"
    fig = P.plot_convergence(hist, case="infinity", stages=(30, "firefly → PSO"), path=out, dpi=40)
    (ax,) = fig.axes
    assert ax.get_yscale() == "log" and ax.get_xlabel() == "generation"
    assert ax.get_ylabel() == "tuning cost (as configured)"
    runs = [ln for ln in ax.get_lines() if ln.get_linestyle() == "-"]
    assert [ln.get_label() for ln in runs] == ["fuzzy PID", "PID", "Kanayama"]  # no median across controllers
    np.testing.assert_array_equal(runs[1].get_ydata(), hist["pid"])
    np.testing.assert_array_equal(runs[1].get_xdata(), np.arange(1, 41))
    (switch,) = _vlines(ax)
    assert list(switch.get_xdata()) == [30, 30] and switch.get_label() == "firefly → PSO, after generation 30"
    assert "firefly → PSO" in [t.get_text().strip() for t in ax.texts]
    assert out.stat().st_size > 0
    # Per controller, in evaluations, with the cost's name.
    fig = P.plot_convergence(hist, stages={"pid": [12, (25, "PSO → polish")]}, xaxis="evaluations",
                             cost="MSE of path (Table 2)")  # fmt: skip
    (ax,) = fig.axes
    assert ax.get_xlabel() == "evaluations" and ax.get_ylabel() == "MSE of path (Table 2)"
    assert sorted((ln.get_xdata()[0], ln.get_label()) for ln in _vlines(ax)) == [
        (12, "stage switch (PID), after 12 evaluations"), (25, "PSO → polish (PID), after 25 evaluations")]
    assert {ln.get_color() for ln in _vlines(ax)} == {P.COLORS[1]}  # the PID's colour
    with pytest.raises(ValueError, match="stages names runs that have no history: star"):
        P.plot_convergence(hist, stages={"star": 3})
    with pytest.raises(ValueError, match="xaxis must be"):
        P.plot_convergence(hist, xaxis="time")


def test_convergence_median_of_seeds_on_request(tmp_path):
    rng = np.random.default_rng(5)
    hist = np.minimum.accumulate(np.exp(-np.linspace(0, 6, 50))[None, :] * (1 + rng.random((4, 50))), axis=1)
    fig = P.plot_convergence(hist, case="star", controller="fuzzy_pid", median=True)
    (ax,) = fig.axes
    lines = {lab: y for lab, _, y in _lines(ax)}
    np.testing.assert_array_equal(lines["run 2"], hist[1])
    np.testing.assert_array_equal(lines["median of 4 runs"], np.median(hist, axis=0))
    assert "Star path" in ax.get_title() and "fuzzy PID" in ax.get_title()
    assert "median of 4 runs" not in {lab for lab, _, _ in _lines(P.plot_convergence(hist).axes[0])}
    # Infinite costs (a diverged start) are left out; a cost that reaches zero or goes negative (a sum of log
    # ratios) turns the axis linear instead of vanishing from a log one.
    fig = P.plot_convergence({"seed 1": [math.inf, 1.0, 0.5, 0.25]})
    y = _lines(fig.axes[0])[0][2]
    assert fig.axes[0].get_yscale() == "log" and np.isnan(y[0]) and list(y[1:]) == [1.0, 0.5, 0.25]
    fig = P.plot_convergence({"seed 1": [math.inf, 1.0, 0.0, -0.5]})
    y = _lines(fig.axes[0])[0][2]
    assert fig.axes[0].get_yscale() == "linear" and np.isnan(y[0]) and list(y[1:]) == [1.0, 0.0, -0.5]
    # An OptimizeResult-like mapping with a history works as one run.
    fig = P.plot_convergence({"history": np.array([3.0, 2.0, 1.0])})
    assert len(_lines(fig.axes[0])) == 1
    with pytest.raises(ValueError, match="non-empty 1-d"):
        P.plot_convergence([[]])


def _mamdani_reference(x, centres, sigma, table, lo=-1.0, hi=1.0, samples=101):
    """Min / min / max / centroid on linspace samples, straight from the definitions (numpy only)."""
    mu_e = np.exp(-0.5 * ((x[0] - centres) / sigma) ** 2)
    mu_ce = np.exp(-0.5 * ((x[1] - centres) / sigma) ** 2)
    u = np.linspace(lo, hi, samples)
    mu_out = np.exp(-0.5 * ((u[None, :] - centres[:, None]) / sigma) ** 2)
    agg = np.zeros(samples)
    for i_ce in range(7):
        for i_e in range(7):
            w = min(mu_e[i_e], mu_ce[i_ce])
            agg = np.maximum(agg, np.minimum(w, mu_out[table[i_ce][i_e]]))
    return float(np.sum(u * agg) / np.sum(agg))


# Table 1 of the paper: rows CE (NB..PB), columns E (NB..PB), entries as indices 0 = NB .. 6 = PB.
_N = {"NB": 0, "NM": 1, "NS": 2, "Z": 3, "PS": 4, "PM": 5, "PB": 6}
TABLE1 = [[_N[w] for w in row.split()] for row in (
    "PB PB PB PB PM PS Z", "PB PB PB PM PS Z NS", "PB PM PM PS Z NS NS", "PM PM PS Z NS NM NM",
    "PS PS Z NS NM NM NB", "PS Z NS NM NB NB NB", "Z NS NM NB NB NB NB")]  # fmt: skip


def test_surface_of_the_paper_flc():
    fis = paper_flc()
    X, Y, Z = P.surface_grid(fis, resolution=9)
    assert X.shape == Y.shape == Z.shape == (9, 9)
    np.testing.assert_array_equal(X[0], np.linspace(-1, 1, 9))
    np.testing.assert_array_equal(Y[:, 0], np.linspace(-1, 1, 9))
    # Every grid value is what FIS.evaluate gives at that point.
    for i, j in [(0, 0), (4, 4), (2, 7), (8, 1), (8, 8)]:
        assert Z[i, j] == fis.evaluate([X[i, j], Y[i, j]])
    # ... and what the definitions give (independent numpy Mamdani).
    centres = np.linspace(-1, 1, 7)
    for i, j in [(0, 0), (4, 4), (2, 7), (8, 1), (3, 5)]:
        want = _mamdani_reference((X[i, j], Y[i, j]), centres, 0.1416, TABLE1)
        assert Z[i, j] == pytest.approx(want, abs=1e-12)
    # Shape: zero at the origin, odd symmetry of Table 1, large positive output for (NB, NB), decreasing along
    # the diagonal.
    assert Z[4, 4] == pytest.approx(0.0, abs=1e-12)
    np.testing.assert_allclose(Z, -Z[::-1, ::-1], atol=1e-12)
    assert Z[0, 0] > 0.7
    assert np.all(np.diff(np.diag(Z)) < 0)
    # The sampling option reaches the engine.
    _, _, Zm = P.surface_grid(fis, resolution=9, sampling="midpoint")
    assert not np.array_equal(Zm, Z)


def test_surface_grid_checks_its_arguments():
    fis = paper_flc()
    with pytest.raises(ValueError, match="two different indices"):
        P.surface_grid(fis, inputs=(0, 0))
    with pytest.raises(ValueError, match="resolution must be an integer >= 2"):
        P.surface_grid(fis, resolution=1)
    with pytest.raises(ValueError, match="output must be an index"):
        P.surface_grid(fis, output=1)
    with pytest.raises(TypeError, match="fis must be a fpid_core.FIS"):
        P.surface_grid("paper.fis")


def test_surface_of_a_fis_file_with_other_ranges_and_a_sugeno():
    from pathlib import Path

    from fpid_core import read_fis

    data = Path(__file__).parent / "data"
    tipper = read_fis(data / "tipper.fis")
    X, Y, Z = P.surface_grid(tipper, resolution=5)
    np.testing.assert_array_equal(X[0], np.linspace(0, 10, 5))  # service [0, 10]
    for i, j in [(0, 0), (2, 3), (4, 4)]:
        assert Z[i, j] == tipper.evaluate([X[i, j], Y[i, j]])
    fig = P.plot_surface(read_fis(data / "sugeno.fis"), resolution=7)
    assert "centroid" not in _suptitle(fig)  # no output sampling in a Sugeno system


@pytest.mark.parametrize("kind, n_axes", [("surface", 1), ("contour", 2), ("both", 3)])
def test_surface_figure_kinds(kind, n_axes, tmp_path):
    out = tmp_path / f"{kind}.png"
    fig = P.plot_surface(paper_flc(), kind=kind, resolution=11, path=out, dpi=30)
    assert len(fig.axes) == n_axes  # the contour map brings its colour bar
    assert any(getattr(a, "name", "") == "3d" for a in fig.axes) == (kind != "contour")
    assert "linspace 101" in _suptitle(fig)
    # A human title for the built-in system, not its identifier.
    assert _suptitle(fig).startswith("Paper FLC (Table 1): output u vs E, CE")
    flat = [a for a in fig.axes if getattr(a, "name", "") != "3d" and a.get_xlabel()]
    assert all(a.get_xlabel() == "E (scaled error)" for a in flat)
    assert out.stat().st_size > 0
    with pytest.raises(ValueError, match="kind must be"):
        P.plot_surface(paper_flc(), kind="mesh")


def test_animation_writes_a_gif_with_the_requested_frames(runs, tmp_path):
    out = tmp_path / "robot.gif"
    fig = P.animate(runs, out, frames=4, fps=5, dpi=25, case="infinity")
    with PIL_Image.open(out) as im:
        assert im.format == "GIF"
        assert im.n_frames == 4
        assert im.size == (round(4.8 * 25), round(4.6 * 25))
    # The last frame shows the whole trail of each run.
    trails = {lab: x for lab, x, _ in _lines(fig.axes[0])}
    np.testing.assert_array_equal(trails["Kanayama"], runs["kanayama"].pose[:, 0])
    # More frames than samples: one frame per sample.
    short = simulate(infinity(duration=0.3), Kanayama())
    P.animate(short, tmp_path / "short.gif", frames=6, dpi=20)
    with PIL_Image.open(tmp_path / "short.gif") as im:
        assert im.n_frames == short.t.size == 4
    with pytest.raises(ValueError, match="frames must be an integer >= 1"):
        P.animate(runs, out, frames=0)


def test_figure_set_writes_every_figure(runs, tmp_path):
    files = P.figure_set(runs, tmp_path / "figs", case="infinity", histories=[[1.0, 0.5]], dpi=30)
    assert set(files) == {"path", "states", "wheels", "errors", "convergence"}
    for f in files.values():
        assert f.endswith(".png") and _png_size(f)[0] > 0
    # Stages, names and limits reach the figures.
    files = P.figure_set(runs, tmp_path / "named", case="infinity", histories={"kanayama": [3.0, 2.0, 1.0]},
                         stages={"kanayama": (2, "firefly → PSO")}, labels={"kanayama": "Kanayama (tuned)"},
                         limits=(0.5, None), dpi=20)  # fmt: skip
    assert set(files) == {"path", "states", "wheels", "errors", "convergence"}
    files = P.figure_set(runs["kanayama"], tmp_path / "more", case="infinity", gif_frames=2, dpi=20)
    assert set(files) == {"path", "states", "wheels", "errors", "robot"}
    with PIL_Image.open(files["robot"]) as im:
        assert im.n_frames == 2


def test_figure_set_options_reach_the_figures(runs, monkeypatch, tmp_path):
    calls = {}
    for name in ("plot_path", "plot_wheels", "plot_convergence"):
        real = getattr(P, name)
        monkeypatch.setattr(P.figures, name, lambda *a, _real=real, _name=name, **k: calls.setdefault(_name, (a, k)) and
                            _real(*a, **k))  # fmt: skip
    P.figure_set(runs, tmp_path, case="star", histories={"kanayama": [2.0, 1.0]}, stages={"kanayama": 1},
                 labels={"kanayama": "K"}, limits=0.4, cost="weighted MSE", dpi=20)  # fmt: skip
    (wheel_runs,), kw = calls["plot_wheels"]
    assert list(wheel_runs) == ["fuzzy_pid_ff", "K"] and kw["limits"] == 0.4
    (hist,), kw = calls["plot_convergence"]
    assert list(hist) == ["K"] and kw["stages"] == {"K": 1} and kw["cost"] == "weighted MSE"


def test_distinct_histories_drop_the_copies_of_a_tuning_run():
    nominal = {"pid": [3.0, 1.0], "kanayama": [2.0, 2.0]}
    same = {"pid": np.array([3.0, 1.0]), "kanayama": [2.0, 2.0]}
    other = {"pid": [4.0, 1.0], "kanayama": [2.0, 2.0]}
    out = P.distinct_histories({"infinity": nominal, "infinity_robust": same, "star": other, "star_robust": None})
    assert out == {"infinity": nominal, "infinity_robust": None, "star": other, "star_robust": None}


def test_runs_are_checked(runs):
    with pytest.raises(TypeError, match="runs must be a SimulationResult"):
        P.plot_path(42)
    with pytest.raises(TypeError, match=r"runs\['bad'\] must be a SimulationResult"):
        P.plot_states({"bad": object()})
    with pytest.raises(ValueError, match="at least one"):
        P.plot_errors({})
    # A sequence gets numbered labels.
    fig = P.plot_path(list(runs.values()))
    assert {"run 1", "run 2"} <= {lab for lab, _, _ in _lines(fig.axes[0])}


def test_missing_matplotlib_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    with pytest.raises(ImportError, match=r"pip install fpid\[plot\]"):
        P.plot_convergence([1.0, 0.5])


def test_agg_is_chosen_only_without_a_display(monkeypatch):
    # (With pyplot already imported the backend is the user's choice and is left alone.)
    monkeypatch.delitem(sys.modules, "matplotlib.pyplot", raising=False)
    chosen = []
    monkeypatch.setattr(matplotlib, "use", lambda backend, *a, **k: chosen.append(backend))
    monkeypatch.setattr(P.theme, "_backend_checked", False)
    monkeypatch.setattr(sys, "platform", "linux")
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    P.plot_convergence([1.0, 0.5])
    assert chosen == ["Agg"]
    P.plot_convergence([1.0, 0.5])
    assert chosen == ["Agg"]  # once
    monkeypatch.setattr(P.theme, "_backend_checked", False)
    monkeypatch.setenv("DISPLAY", ":0")
    P.plot_convergence([1.0, 0.5])
    assert chosen == ["Agg"]  # a display: matplotlib's own choice


def test_labels_are_the_reports():
    # One place for the display names: the figures show what the tables show.
    from fpid_core.report import labels

    assert P.CONTROLLER_NAMES is labels.CONTROLLER_NAMES and P.CASE_NAMES is labels.CASE_NAMES


def test_the_main_controller_is_drawn_on_top_of_a_baseline_that_tracks_the_same_path():
    # The first run (the main controller) above the others, all below the reference: a baseline that follows
    # the same path (e.g. the fuzzy PID whose correction was dropped, and the Kanayama law) cannot hide it.
    from fpid_core.trajectories import circle

    ref = circle(1.0, 0.2, duration=5.0)
    run = simulate(ref, Kanayama())
    fig = P.plot_path({"fuzzy_pid": run, "kanayama": run}, dpi=40)
    lines = {ln.get_label(): ln.get_zorder() for ln in fig.axes[0].get_lines()}
    assert lines["fuzzy PID"] > lines["Kanayama"] and lines["reference"] > lines["fuzzy PID"]


def test_every_figure_of_a_set_names_the_robot_and_its_legend_fits(runs, tmp_path, monkeypatch):
    titles = {}
    for name in ("plot_path", "plot_states", "plot_wheels", "plot_errors", "plot_convergence"):
        real = getattr(P, name)

        def spy(*a, _real=real, _name=name, **k):
            fig = _real(*a, **k)
            titles[_name] = (fig.axes[0].get_title() + _suptitle(fig), fig)
            return fig

        monkeypatch.setattr(P.figures, name, spy)
    robot = "limited robot (1.5 m/s, 2.5 m/s²)"
    # The protocol's long names: two columns of them are wider than the figure.
    labels = {k: f"{k} on Kanayama (randomised-trained)" for k in runs}
    P.figure_set(runs, tmp_path, case="star_robust", histories={"kanayama": [2.0, 1.0]}, dpi=20, robot_name=robot,
                 labels=labels)
    assert set(titles) == {"plot_path", "plot_states", "plot_wheels", "plot_errors", "plot_convergence"}
    for name, (title, _) in titles.items():
        assert f"Star path, robustness test, {robot}: " in title.replace("\n", " "), name
    # The path figure's legend (long controller names, two columns at most) stays inside the figure.
    fig = titles["plot_path"][1]
    fig.canvas.draw()
    box = (fig.legends or [fig.axes[0].get_legend()])[0].get_window_extent()
    width = fig.get_figwidth() * fig.dpi
    assert box.x0 >= -1 and box.x1 <= width + 1
