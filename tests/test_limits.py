"""The resource policy (docs/reliability.md): sizes refused where they enter, before anything of that size is
allocated or parsed, with a ValueError naming the value and the limit; overridable; linear parsing."""

from __future__ import annotations

import math
import os
import subprocess
import sys
import time

import numpy as np
import pytest

import fpid_core
from fpid_core import FIS, FuzzyPID, Rule, Variable, MembershipFunction, simulate
from fpid_core.plant.compiled import core_params
from fpid_core import Limits, current_limits, override_limits
from fpid_core.fuzzy import FisParseError, loads_fis, read_fis
from fpid_core.fuzzy.fis_io import dumps_fis
from fpid_core.optimize import firefly, pso
from fpid_core.trajectories import Reference, circle, from_waypoints, infinity


# -- samples per path ---------------------------------------------------------------------------------------


def test_tiny_dt_is_refused_before_allocating():
    # 60 s at 1e-9 s would be 6e10 samples, ~450 GiB per column: numpy's MemoryError before the limit.
    with pytest.raises(ValueError, match=r"samples of duration=60\.0 at dt=1e-09 is 6e\+10, more than the limit of "
                                         r"10000000 \(samples\)"):
        infinity(duration=60.0, dt=1e-9)


@pytest.mark.parametrize("duration, dt", [(1e308, 1e-300), (1e308, 5e-324)])
def test_infinite_step_count_is_a_value_error(duration, dt):
    # duration / dt overflows to inf: math.floor(inf) was an OverflowError naming nothing.
    with pytest.raises(ValueError, match=r"is inf, more than the limit .* \(samples\)"):
        circle(1.0, 0.5, duration=duration, dt=dt)


def test_resample_and_waypoints_respect_the_limit():
    ref = infinity(duration=10.0)
    with pytest.raises(ValueError, match=r"samples of the resampled reference .* more than the limit"):
        ref.resample(1e-12)
    with pytest.raises(ValueError, match=r"along the .* m path .* more than the limit"):
        from_waypoints([(0, 0), (1e6, 0)], speed=1.0, dt=1e-6)


def test_the_limit_is_overridable_and_applies_to_every_path():
    with override_limits(samples=50) as lim:
        assert lim.samples == 50 and current_limits().samples == 50
        with pytest.raises(ValueError, match="limit of 50"):
            infinity(duration=10.0, dt=0.1)  # 101 samples
        t = np.linspace(0, 1, 51)
        with pytest.raises(ValueError, match=r"Reference: the number of samples is 51, more than the limit of 50"):
            Reference(t, t, t, t, t, t)
        with pytest.raises(ValueError, match="reference samples is 60"):
            simulate(np.zeros((60, 6)), FuzzyPID(np.zeros(24)))
        assert len(infinity(duration=4.0, dt=0.1)) == 41
    assert current_limits() == Limits()  # restored
    with override_limits(samples=2 * 10**7):
        assert len(circle(1.0, 0.5, duration=1.5e3, dt=1e-4)) == 15_000_001


def test_a_samples_file_is_checked_by_size_and_line_count_before_it_is_parsed(tmp_path, monkeypatch):
    from fpid_core.trajectories import read_sample_columns

    good = tmp_path / "path.csv"
    good.write_text("t,x,y\n" + "".join(f"{0.1 * k!r},{k},{0}\n" for k in range(100)))
    assert len(read_sample_columns(good)[0]) == 100
    with override_limits(samples_file_bytes=500):
        with pytest.raises(ValueError, match=r"size of samples file .*path.csv' in bytes is \d+, more than the limit of "
                                             r"500 \(samples_file_bytes\)"):
            read_sample_columns(good)
    parsed = []
    monkeypatch.setattr(np, "asarray", lambda *a, **k: parsed.append(1))  # parsing must not start
    with override_limits(samples=50):
        with pytest.raises(ValueError, match=r"number of lines of samples file .* is 101, more than the limit of 50"):
            read_sample_columns(good)
    monkeypatch.undo()
    assert not parsed
    # A sparse file far over the limit is refused from its size (the default limit, 1 GiB).
    big = tmp_path / "big.csv"
    with open(big, "wb") as f:
        f.truncate(2 * 2**30)
    with pytest.raises(ValueError, match=r"is 2147483648, more than the limit of 1073741824 \(samples_file_bytes\)"):
        read_sample_columns(big)
    fifo = tmp_path / "fifo.csv"
    os.mkfifo(fifo)
    with pytest.raises(ValueError, match=r"is a FIFO, not a regular file"):
        read_sample_columns(fifo)


def test_override_arguments_are_checked():
    for bad in ({"sample": 3}, {"samples": 0}, {"samples": 1.5}, {"samples": True}, {"samples": math.inf}):
        with pytest.raises(ValueError, match="override_limits"):
            with override_limits(**bad):
                pass


def test_environment_variable_sets_the_process_limits():
    code = "import fpid_core._limits as l; print(l.current_limits().samples, l.current_limits().rules)"
    env = {**os.environ, "FPID_LIMITS": "samples=2e7, rules=5"}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)
    assert out.stdout.split() == ["20000000", "5"], out.stderr
    env["FPID_LIMITS"] = "samples=many"
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)
    assert "FPID_LIMITS: limit samples must be a positive integer, got 'many'" in out.stderr


# -- fuzzy systems ------------------------------------------------------------------------------------------


def _one_input_system() -> FIS:
    mf = MembershipFunction("a", "trimf", (0.0, 0.5, 1.0))
    return FIS(inputs=[Variable("x", (0.0, 1.0), (mf,))], outputs=[Variable("y", (0.0, 1.0), (mf,))])


def test_add_rule_is_amortised_constant():
    # Appending to a tuple copied every earlier rule: 10^5 rules took minutes. The bound below is a hang
    # guard, ~20x what the list append takes on a loaded machine.
    fis = _one_input_system()
    rule = Rule((1,), (1,))
    start = time.perf_counter()
    for _ in range(100_000):
        fis.add_rule(rule)
    assert time.perf_counter() - start < 30.0
    assert len(fis.rules) == 100_000 and fis.rules is fis.rules  # the tuple is built once
    assert fis.evaluate([0.25]) == pytest.approx(0.5)
    fis.add_rule(Rule((-1,), (1,)))
    assert len(fis.rules) == 100_001 and fis.rules[-1] == Rule((-1,), (1,))


def test_rule_and_mf_limits():
    paper = fpid_core.paper_flc()
    text = dumps_fis(paper)
    n_mfs = sum(len(v.mfs) for v in paper.inputs + paper.outputs)
    with override_limits(rules=2, mfs=3):
        fis = _one_input_system().add_rule([1], [1]).add_rule([1], [1])
        with pytest.raises(ValueError, match=r"FIS 'fis': the number of rules is 3, more than the limit of 2 \(rules\)"):
            fis.add_rule([1], [1])
        fis.add_mf("input", 0, MembershipFunction("b", "trimf", (0.0, 0.5, 1.0)))
        with pytest.raises(ValueError, match=r"membership functions is 4, more than the limit of 3 \(mfs\)"):
            fis.add_mf("input", 0, MembershipFunction("c", "trimf", (0.0, 0.5, 1.0)))
        with pytest.raises(FisParseError, match=rf"line \d+: the number of membership functions is {n_mfs}"):
            loads_fis(text)
    with override_limits(rules=len(paper.rules) - 1):
        with pytest.raises(FisParseError, match=rf"line \d+: the number of rules is {len(paper.rules)}, more than the "
                                                rf"limit of {len(paper.rules) - 1}"):
            loads_fis(text)


# -- .fis files ---------------------------------------------------------------------------------------------


def test_huge_sparse_fis_file_fails_from_its_size(tmp_path):
    # A 1 GiB sparse file costs no disk; reading it took minutes at ~2.5 GB RSS.
    path = tmp_path / "huge.fis"
    with open(path, "wb") as f:
        f.truncate(2**30)
    start = time.perf_counter()
    with pytest.raises(ValueError, match=r"the size of \.fis file '.*huge\.fis' in bytes is 1073741824, more than the "
                                         r"limit of 67108864 \(fis_bytes\)"):
        read_fis(path)
    assert time.perf_counter() - start < 5.0


def test_long_line_is_refused_with_its_line(tmp_path):
    text = dumps_fis(fpid_core.paper_flc()).replace("[Rules]", "% " + "x" * 200_000 + "\n[Rules]")
    line = text.splitlines().index("% " + "x" * 200_000) + 1
    with pytest.raises(FisParseError, match=rf"line {line}: the length of this line in characters is 200002"):
        loads_fis(text)
    path = tmp_path / "long.fis"
    path.write_text(text)
    with pytest.raises(FisParseError, match=rf"long\.fis, line {line}: .* \(fis_line\)"):
        read_fis(path)
    with override_limits(fis_line=300_000):
        assert loads_fis(text) == fpid_core.paper_flc()._from_spec(fpid_core.paper_flc()._to_spec())


def test_parsing_is_linear_in_the_input():
    # 4x the comment lines must not cost much more than 4x: a quadratic parser would take 16x.
    base = dumps_fis(fpid_core.paper_flc())

    def cost(k: int) -> float:
        text = base.replace("[Rules]", "% a comment, 'quoted' # too\n" * k + "[Rules]")
        start = time.perf_counter()
        loads_fis(text)
        return time.perf_counter() - start

    small, large = min(cost(20_000) for _ in range(2)), min(cost(80_000) for _ in range(2))
    assert large < 10 * small, (small, large)


@pytest.mark.parametrize(
    "old, new, match",
    [
        ("Range=[-1 1]", "Range=[-\u0661 1]", r"cannot read Range value '-\u0661' as a number"),  # Arabic-Indic 1
        ("Range=[-1 1]", "Range=[-\uff11 1]", r"cannot read Range value"),  # fullwidth 1
        ("[Input1]", "[Input\u0661]", r"malformed section header"),
        ("MF1=", "MF" + "1" * 5000 + "=", r"MF1{20}\.\.\. \(5000 digits\): the MF number is too large"),
        ("[Input1]", "[Input" + "0" * 5000 + "1]", r"section number 0{20}\.\.\. \(5001 digits\) is too large"),
    ],
)
def test_fis_numbers_are_ascii(tmp_path, old, new, match):
    text = dumps_fis(fpid_core.paper_flc()).replace(old, new, 1)
    path = tmp_path / "bad.fis"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(FisParseError, match=r"bad\.fis, line \d+: " + match):
        read_fis(path)


def test_fifo_as_a_fis_file_does_not_block(tmp_path):
    fifo = tmp_path / "system.fis"
    os.mkfifo(fifo)
    code = (
        "import sys\nfrom fpid_core import read_fis\n"
        "try:\n    read_fis(sys.argv[1])\nexcept ValueError as e:\n    print(e)\n"
    )
    out = subprocess.run([sys.executable, "-c", code, str(fifo)], capture_output=True, text=True, timeout=120)
    assert out.stdout.strip() == f".fis file {str(fifo)!r} is a FIFO, not a regular file", out.stderr
    with pytest.raises(ValueError, match="is a folder, not a regular file"):
        read_fis(tmp_path)


# -- population ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("optimizer", [firefly, pso])
def test_population_limit(optimizer):
    with pytest.raises(ValueError, match=r"n \(the \w+ population per generation\) is 1000000, more than the limit "
                                         r"of 100000 \(population\)"):
        optimizer("sphere", [(-1, 1)] * 2, n=10**6, generations=1, seed=0)
    with override_limits(population=3):
        with pytest.raises(ValueError, match="limit of 3"):
            optimizer("sphere", [(-1, 1)] * 2, n=4, generations=1, seed=0)
        assert optimizer("sphere", [(-1, 1)] * 2, n=3, generations=1, seed=0).nfev > 0


def test_a_tuning_refuses_a_huge_population_before_any_work():
    t0 = time.perf_counter()
    with pytest.raises(ValueError, match=r"n \(the pso population per generation\) is 1000000000, more than the limit"):
        fpid_core.tune(infinity(duration=3.0), "kanayama", optimizer="pso", n=10**9, generations=1, progress=False)
    assert time.perf_counter() - t0 < 5


# -- delays -------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("delay", [10**9, 10**12, np.int64(10**9)])
def test_a_huge_delay_is_refused_by_the_robot(delay):
    with pytest.raises(ValueError, match=f"delay_steps is {int(delay)}, more than the limit of 1000000 \\(delay_steps\\)"):
        fpid_core.Robot(delay_steps=delay)
    with override_limits(delay_steps=10**13), pytest.raises(ValueError, match="delay_steps must be < 2\\*\\*31"):
        fpid_core.Robot(delay_steps=10**12)  # beyond the core's int, whatever the limit


def test_a_delay_as_long_as_the_run_is_refused_by_every_rollout():
    from fpid_core import _core
    from fpid_core.rollout import PopulationCost, Scenario, simulate_batch
    from fpid_core.rollout.simulate import reference_array

    ref = infinity(duration=3.0)  # 31 samples, 30 steps
    long, ok = fpid_core.Robot(delay_steps=30), fpid_core.Robot(delay_steps=29)
    ctl = fpid_core.Kanayama()
    message = "delay_steps = 30 is not shorter than the run's 30 steps: no command would reach the wheels"
    with pytest.raises(ValueError, match=f"robot.{message}"):
        simulate(ref, ctl, long)
    with pytest.raises(ValueError, match=f"robots\\[1\\].{message}"):
        simulate_batch(ref, ctl, [ok, long])
    with pytest.raises(ValueError, match=f"scenario 1's robot.{message}"):
        PopulationCost([Scenario(ref), Scenario(ref, robot=long)], controller=ctl)
    assert not simulate(ref, ctl, ok).diverged
    # The core's own boundary, for callers of the private module.
    params = core_params(ok)
    params.delay_steps = 10**9
    with pytest.raises(ValueError, match="robot.delay_steps = 1000000000 is not shorter than the run's 30 steps"):
        _core.simulate(reference_array(ref), ctl._core, params, [0.0, 0.0, 0.0])


# -- non-real inputs ----------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "value, shown",
    [
        (["0.1", "0.2"], "dtype <U3"),
        (np.array([True, False]), "dtype bool"),
        (np.array([0.1 + 1j, 0.2]), "complex"),
        ([[0.1, 0.2], [0.3]], "list"),
    ],
)
def test_fis_evaluate_refuses_non_real_inputs(value, shown):
    with pytest.raises(TypeError, match=rf"X must be .*real.*{shown}"):
        fpid_core.paper_flc().evaluate(value)


def test_controllers_and_simulate_refuse_non_real_inputs():
    with pytest.raises(TypeError, match="FuzzyPID: gains must be real, got a complex array"):
        FuzzyPID(np.ones(24) * (1 + 1j))
    with pytest.raises(TypeError, match="FuzzyPID: gains must be an array of real numbers, got dtype bool"):
        FuzzyPID(np.ones(24, dtype=bool))
    ref = infinity(duration=2.0)
    with pytest.raises(TypeError, match="initial_pose must be an array of real numbers, got dtype <U1"):
        simulate(ref, FuzzyPID(np.zeros(24)), initial_pose=["0", "0", "0"])
    with pytest.raises(TypeError, match="disturbance must be real, got a complex array"):
        simulate(ref, FuzzyPID(np.zeros(24)), disturbance=np.zeros(len(ref)) * 1j)
    with pytest.raises(TypeError, match="reference must be an array of real numbers, got dtype bool"):
        simulate(np.ones((5, 6), dtype=bool), FuzzyPID(np.zeros(24)))


# -- output samples, rule nesting, the limits themselves ----------------------------------------------------


def test_output_samples_are_bounded_everywhere_an_engine_is_made():
    from fpid_core.fuzzy import Type2FIS
    from fpid_core.tuning.fit import fit

    flc = fpid_core.paper_flc()
    message = r"samples \(the output's sample points\) is 1000000000, more than the limit of 100000 \(output_samples\)"
    with pytest.raises(ValueError, match=message):
        flc.evaluate([0.1, 0.2], samples=10**9)
    with pytest.raises(ValueError, match=message):
        Type2FIS.from_type1(flc, lag=0.1).evaluate([0.1, 0.2], samples=10**9)
    X = np.random.default_rng(0).uniform(-1, 1, (100, 2))
    with pytest.raises(ValueError, match=message):
        fit(flc, X, flc.evaluate(X), samples=10**9)
    with override_limits(output_samples=50):
        with pytest.raises(ValueError, match="limit of 50"):
            flc.evaluate([0.1, 0.2])  # the default 101
        assert np.isfinite(flc.evaluate([0.1, 0.2], samples=50))


@pytest.mark.parametrize("language", ["fll", "fcl"])
def test_deeply_nested_rule_parentheses_name_the_file_and_line(tmp_path, language):
    from fpid_core.fuzzy import formats

    path = tmp_path / f"flc.{language}"
    formats.write_system(fpid_core.paper_flc(), path)
    text = path.read_text()
    rule = "if E is NB and CE is NB then u is PB"
    nested = "if " + "(" * 5000 + "E is NB" + ")" * 5000 + " and CE is NB then u is PB"
    assert rule in text
    lines = text.splitlines()
    lineno = next(i for i, ln in enumerate(lines, 1) if rule in ln)
    path.write_text(text.replace(rule, nested, 1))
    with pytest.raises(FisParseError, match=r"the nesting of parentheses is 101, more than the limit of 100 "
                                            r"\(nesting\)") as err:
        formats.read_system(path)
    assert err.value.line == lineno and str(path) in str(err.value)
    path.write_text(text.replace(rule, "if " + "(" * 3 + "E is NB" + ")" * 3 + " and CE is NB then u is PB", 1))
    assert formats.read_system(path).rules == fpid_core.paper_flc().rules


def test_every_limit_is_checked_when_made_and_numpy_integers_count():
    with pytest.raises(ValueError, match=r"Limits: limit samples must be a positive integer, got int -1"):
        Limits(samples=-1)
    with pytest.raises(ValueError, match=r"limit rules must be a positive integer, got float 2.5"):
        Limits(rules=2.5)
    with pytest.raises(ValueError, match=r"limit mfs must be a positive integer, got '10'"):
        Limits(mfs="10")
    with override_limits(samples=np.int64(20_000_000)) as limits:
        assert limits.samples == 20_000_000 and type(limits.samples) is int
    assert Limits(samples=np.int32(5)).samples == 5
