"""Generated C (fpid_core.codegen) against the core it was generated from: the fuzzy systems point by point, the
tracking controllers in the closed loop, compiled warning-free by gcc and clang; and what export refuses."""

from __future__ import annotations

import shutil
import subprocess

import numpy as np
import pytest

import fpid_core
from fpid_core import codegen
from fpid_core.fuzzy import FIS, MembershipFunction as MF, Rule, Variable
from fpid_core.trajectories import infinity, star

CC = codegen.find_compiler()
pytestmark = pytest.mark.skipif(CC is None, reason="no C compiler (cc, gcc, clang or $CC)")
COMPILERS = [pytest.param(c, marks=pytest.mark.skipif(shutil.which(c) is None, reason=f"{c} is not installed"))
             for c in ("gcc", "clang")]
# The strict warning set, optimised, and without contraction (what DEFAULT_FLAGS also says).
STRICT = codegen.STRICT_FLAGS + ("-O2", "-ffp-contract=off")

# Single precision: every number is a float (unit roundoff 6e-8). A centroid is a ratio of two sums of ~100
# products of values in [0, 1] with sample points of the output range, each rounded a few times, so its error is
# a few hundred units of roundoff of the range's scale: 1e-5 of the output range's magnitude bounds it with margin
# (2.9e-7 measured on the paper FLC, whose range is [-1, 1]).
SINGLE_REL = 1e-5


def _scale(fis: FIS) -> float:
    return max(max(abs(v.range[0]), abs(v.range[1])) for v in fis.outputs)


def _points(fis: FIS, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    lo = np.array([v.range[0] for v in fis.inputs])
    hi = np.array([v.range[1] for v in fis.inputs])
    span = hi - lo
    return rng.uniform(lo - 0.2 * span, hi + 0.2 * span, (n, fis.n_inputs))  # also outside the ranges


# ------------------------------------------------------------------------------------------------- the paper FLC
@pytest.mark.parametrize("cc", COMPILERS)
def test_paper_flc_is_bit_identical_on_1e5_points(cc):
    flc = fpid_core.paper_flc()
    gen = codegen.compile_and_load(codegen.export_fis(flc, "flc"), compiler=cc, flags=STRICT)
    X = _points(flc, 100_000, 0)
    np.testing.assert_array_equal(gen(X), flc.evaluate(X))
    assert gen([0.3, -0.2]) == flc.evaluate([0.3, -0.2])


@pytest.mark.parametrize("cc", COMPILERS)
def test_paper_flc_single_precision_within_its_bound(cc):
    flc = fpid_core.paper_flc()
    gen = codegen.compile_and_load(codegen.export_fis(flc, "flc", "single"), compiler=cc, flags=STRICT)
    X = _points(flc, 100_000, 1)
    err = np.max(np.abs(gen(X) - flc.evaluate(X)))
    assert 0 < err <= SINGLE_REL * _scale(flc)  # > 0: it really is float arithmetic


@pytest.mark.parametrize("samples, sampling", [(101, "linspace"), (100, "midpoint"), (2, "linspace"), (33, "midpoint")])
def test_output_sampling_follows_the_engine(samples, sampling):
    flc = fpid_core.paper_flc(clamp_inputs=False)
    gen = codegen.compile_and_load(codegen.export_fis(flc, "flc", samples=samples, sampling=sampling), flags=STRICT)
    X = _points(flc, 20_000, 2)
    np.testing.assert_array_equal(gen(X), flc.evaluate(X, samples=samples, sampling=sampling))


# ------------------------------------------------------------------------------------- systems covering the engine
_KINDS = ("gaussmf", "gauss2mf", "trimf", "trapmf", "gbellmf", "sigmf", "dsigmf", "psigmf", "smf", "zmf", "pimf")


def _mf(rng, kind: str, lo: float, hi: float, n_in: int, tag: str) -> MF:
    span = hi - lo

    def loc():
        return float(rng.uniform(lo - 0.2 * span, hi + 0.2 * span))

    def width():
        return float(rng.uniform(0.05 * span, 0.6 * span))

    def slope():
        return float(rng.uniform(-15, 15) / span)

    p = {
        "gaussmf": lambda: (width(), loc()),
        "gauss2mf": lambda: (width(), loc(), width(), loc()),
        "trimf": lambda: tuple(sorted(loc() for _ in range(3))),
        "trapmf": lambda: tuple(sorted(loc() for _ in range(4))),
        "pimf": lambda: tuple(sorted(loc() for _ in range(4))),
        "gbellmf": lambda: (width(), float(rng.uniform(0.3, 4)), loc()),
        "sigmf": lambda: (slope(), loc()),
        "dsigmf": lambda: (slope(), loc(), slope(), loc()),
        "psigmf": lambda: (slope(), loc(), slope(), loc()),
        "smf": lambda: (loc(), loc()),
        "zmf": lambda: (loc(), loc()),
        "constant": lambda: (float(rng.uniform(-10, 10)),),
        "linear": lambda: tuple(float(v) for v in rng.uniform(-3, 3, n_in + 1)),
    }[kind]()
    return MF(tag, kind, p)


def _system(seed: int, type: str, agg: str, defuzz: str, and_method: str, or_method: str, imp: str) -> FIS:
    """A system with 2-3 inputs and 1-2 outputs whose sets cycle through every membership function type."""
    rng = np.random.default_rng(seed)
    n_in, n_out = 2 + seed % 2, 1 + (seed // 2) % 2
    kinds = iter(np.roll(_KINDS, seed).tolist() * 4)

    def var(name, n, out_kinds=None):
        lo = float(rng.uniform(-5, 5))
        hi = lo + float(rng.uniform(0.5, 10))
        ks = [next(kinds) if out_kinds is None else out_kinds[j % len(out_kinds)] for j in range(n)]
        return Variable(name, (lo, hi), tuple(_mf(rng, k, lo, hi, n_in, f"{name}{j}") for j, k in enumerate(ks)))

    inputs = [var(f"x{i}", 4) for i in range(n_in)]
    outputs = [var(f"y{o}", 3, ("constant", "linear") if type == "sugeno" else None) for o in range(n_out)]
    rules = []
    for r in range(10):
        ant = [int(rng.integers(-4, 5)) for _ in inputs]  # negative = NOT, 0 = not used
        if not any(ant):
            ant[0] = 1
        cons = [int(rng.integers(0 if type == "sugeno" else -3, 4)) for _ in outputs]
        rules.append(Rule(tuple(ant), tuple(cons), float(rng.choice([1.0, 0.5, rng.uniform(0, 1)])),
                          "or" if r % 3 == 0 else "and"))
    kw = dict(and_method=and_method, or_method=or_method, defuzz=defuzz, inputs=inputs, outputs=outputs, rules=rules,
              clamp_inputs=bool(seed % 2), no_fire_value=None if seed % 3 else 0.25)
    if type == "mamdani":
        kw.update(imp_method=imp, agg_method=agg)
    return FIS(f"random{seed}", type, **kw)


SYSTEMS = [
    ("mamdani", "max", "centroid", "min", "max", "min"),
    ("mamdani", "max", "bisector", "prod", "probor", "prod"),
    ("mamdani", "max", "mom", "min", "probor", "min"),
    ("mamdani", "max", "som", "prod", "max", "prod"),
    ("mamdani", "max", "lom", "min", "max", "prod"),
    ("mamdani", "sum", "centroid", "prod", "probor", "min"),
    ("mamdani", "sum", "bisector", "min", "max", "prod"),
    ("mamdani", "probor", "centroid", "min", "probor", "prod"),
    ("mamdani", "probor", "bisector", "prod", "max", "min"),
    ("mamdani", "max", "fl_bisector", "min", "max", "min"),
    ("mamdani", "max", "fl_mom", "prod", "max", "min"),
    ("mamdani", "max", "fl_som", "min", "probor", "prod"),
    ("mamdani", "probor", "fl_lom", "prod", "max", "prod"),
    ("sugeno", "max", "wtaver", "min", "max", "min"),
    ("sugeno", "max", "wtsum", "prod", "probor", "min"),
]


def test_the_systems_cover_every_feature():
    systems = [_system(s, *m) for s, m in enumerate(SYSTEMS)]
    mfs = {mf.type for f in systems for v in f.inputs + f.outputs for mf in v.mfs}
    # the types the exact C form has (pwlmf and fuzzylite's shapes it refuses: tests/test_formats.py)
    from fpid_core.fuzzy.membership import MF_KINDS

    assert mfs == {t for t, k in MF_KINDS.items() if k.c_helpers is not None}
    # jfl_cogs (jFuzzyLogic's COGS under MAX) is refused by the exact form: tests/test_fcl_jfuzzylogic.py
    assert {f.defuzz for f in systems} == set(fpid_core.fuzzy.fis.DEFUZZ_METHODS) - {"jfl_cogs"}
    assert {f.agg_method for f in systems if f.type == "mamdani"} == {"max", "sum", "probor"}
    for attr in ("and_method", "or_method", "imp_method", "clamp_inputs"):
        assert len({getattr(f, attr) for f in systems if f.type == "mamdani"}) == 2
    rules = [r for f in systems for r in f.rules]
    assert any(a < 0 for r in rules for a in r.antecedent) and any(a == 0 for r in rules for a in r.antecedent)
    assert {r.connective for r in rules} == {"and", "or"} and any(r.weight < 1 for r in rules)
    assert any(c < 0 for f in systems if f.type == "mamdani" for r in f.rules for c in r.consequent)


@pytest.mark.parametrize("seed, methods", list(enumerate(SYSTEMS)), ids=["-".join(m) for m in SYSTEMS])
def test_random_system_double_is_the_engine_and_single_within_its_bound(seed, methods):
    fis = _system(seed, *methods)
    X = _points(fis, 100_000, seed)
    ref = np.asarray(fis.evaluate(X))
    assert np.all(np.isfinite(ref))
    gen = codegen.compile_and_load(codegen.export_fis(fis, f"sys{seed}"), flags=STRICT)
    np.testing.assert_array_equal(np.asarray(gen(X)), ref)  # within 1e-12 is the requirement; it is the same bits
    single = codegen.compile_and_load(codegen.export_fis(fis, f"sys{seed}", "single"), flags=STRICT)
    Xs = X[:10_000]
    err = np.abs(np.asarray(single(Xs)) - ref[:10_000])
    if fis.defuzz in ("centroid", "wtaver", "wtsum"):
        # Continuous in the memberships: rounding moves the output by rounding.
        scale = _scale(fis) if fis.defuzz != "wtsum" else _scale(fis) + np.max(np.abs(ref))
        assert np.max(err) <= SINGLE_REL * scale * (10 if fis.type == "sugeno" else 1)
    else:
        # bisector, mom, som, lom (and fuzzylite's) pick a sample point: float rounding can move the pick to a
        # neighbouring sample (ties at the maximum), which is a jump, not an error of the arithmetic. Most points
        # agree to rounding.
        close = err <= SINGLE_REL * _scale(fis)
        assert np.mean(close) >= 0.98


# ------------------------------------------------------------------------------------------------ closed loop
# Stable hand gains (robot frame, feed-forward): the paper FLC's output has the opposite sign of its inputs.
FPID_GAINS = np.array([[2, 0.1, -0.2, -0.5], [2, 0.1, -0.2, -0.5], [4, 0.1, 0, -0.4], [4, 0.1, 0, 0.4],
                       [2, 0.05, 0, -0.3], [2, 0.05, 0, 0.3]], float)
PID_GAINS = np.array([[1, 0.1, 0.05]] * 2 + [[3, 0, 0.05], [-3, 0, -0.05], [0.5, 0, 0], [-0.5, 0, 0]], float)


def _controllers():
    return {
        "fuzzy_pid": fpid_core.FuzzyPID(FPID_GAINS, feedforward=True),
        "fuzzy_pid_midpoint": fpid_core.FuzzyPID(FPID_GAINS, feedforward=True, samples=60, sampling="midpoint"),
        "pid": fpid_core.PID(PID_GAINS, feedforward=True),
        "kanayama": fpid_core.Kanayama(2, 20, 5),
    }


CELLS = ("mse_x", "mse_y", "mse_theta")


@pytest.mark.parametrize("kind", list(_controllers()))
@pytest.mark.parametrize("path", ["infinity", "star"])
def test_generated_controller_in_the_closed_loop_is_the_core_controller(kind, path):
    ref = {"infinity": infinity, "star": star}[path]()
    ctl = _controllers()[kind]
    gen = codegen.compile_and_load(codegen.export_controller(ctl, "ctl"), flags=STRICT)
    for start, dist in ((None, None), (fpid_core.trajectories.ROBUST_START[path], "wheel_sine")):
        a = fpid_core.simulate(ref, ctl, initial_pose=start, disturbance=dist)
        b = fpid_core.simulate(ref, gen, initial_pose=start, disturbance=dist)
        assert not a.diverged
        np.testing.assert_array_equal(b.pose, a.pose)  # 1e-9 is the requirement; it is the same bits
        np.testing.assert_array_equal(b.commanded, a.commanded)
        assert b.metrics == a.metrics
        if start is None:
            assert a.metrics["after_first_update"]["mse_x"] < 1e-3  # a run worth comparing


def test_the_published_tuned_controllers_run_the_same_as_c():
    # The gains fpid reproduce published (docs/results.json), on the robot each was tuned on (the limited
    # robot: wheel speed and acceleration limits), in the paper's four cases: the generated C gives the
    # core's poses and cells bit for bit.
    import json
    from pathlib import Path

    from fpid_core.paper import experiments, protocol

    results = protocol.upgrade(json.loads((Path(__file__).parents[1] / "docs" / "results.json").read_text()))
    proto = results["protocol"]
    config = protocol.tuner_config(proto)
    seed = next(iter(results["runs"]))
    robot_spec = proto["robot"][0]
    robot = protocol.robot_of(robot_spec, config["dt"])
    checked = 0
    for path, per_variant in results["runs"][seed][robot_spec["name"]].items():
        rec = per_variant[next(k for k in per_variant if k.startswith("fuzzy_pid"))]
        core = experiments.build_controller(protocol.variant_spec(config, rec), rec["gains"])
        # The coupled controller's anti-windup holds against the limits of the robot it was tuned on.
        gen = codegen.compile_and_load(codegen.export_controller(core, f"published_{path}", robot=robot))
        for role in ("nominal", "robust"):
            case = config["cases"][config["paths"][path][role]]
            kw = {"initial_pose": case["initial_pose"], "disturbance": experiments.case_disturbance(case["disturbance"])}
            ref = experiments.path_reference(config, path)
            a, b = fpid_core.simulate(ref, core, robot, **kw), fpid_core.simulate(ref, gen, robot, **kw)
            assert np.array_equal(a.pose, b.pose) and np.array_equal(a.commanded, b.commanded)
            assert a.metrics["after_first_update"] == b.metrics["after_first_update"]
            checked += 1
    assert checked == 4


@pytest.mark.parametrize("kind", ["fuzzy_pid", "pid", "kanayama"])
@pytest.mark.parametrize("path", ["infinity", "star"])
def test_single_precision_controller_mse_cells_within_tolerance(kind, path):
    # float poses (x, y up to ~2 m: spacing 1.2e-7 m) and float arithmetic perturb every step by ~1e-7
    # relative; the loop is stable and does not amplify them, so the MSE cells move by ~1e-6 relative (3e-6
    # measured by tools/codegen_tolerances.py). 1e-4 is the stated tolerance.
    ref = {"infinity": infinity, "star": star}[path]()
    ctl = _controllers()[kind]
    gen = codegen.compile_and_load(codegen.export_controller(ctl, "ctl", "single"), flags=STRICT)
    a, b = fpid_core.simulate(ref, ctl), fpid_core.simulate(ref, gen)
    assert not b.diverged
    for cell in CELLS:
        x, y = a.metrics["after_first_update"][cell], b.metrics["after_first_update"][cell]
        assert abs(y - x) <= 1e-4 * x, (cell, x, y)


def test_global_frame_and_per_block_systems():
    flc = fpid_core.paper_flc()
    other = fpid_core.paper_flc(sigma=0.2)
    ctl = fpid_core.FuzzyPID(FPID_GAINS, fis=[flc, other, flc, other, other, flc], error_frame="global")
    gen = codegen.compile_and_load(codegen.export_controller(ctl, "ctl"), flags=STRICT)
    ref = fpid_core.trajectories.circle(1.0, 0.3, duration=5.0)
    a, b = fpid_core.simulate(ref, ctl), fpid_core.simulate(ref, gen)
    np.testing.assert_array_equal(b.pose, a.pose)
    assert gen.source.source.count("static int ctl_flc") == 2  # one function per distinct system


@pytest.mark.parametrize("sign", ["left_minus_right", "standard"])
def test_robot_binding_and_reuse(sign):
    robot = fpid_core.Robot(dt=0.05, half_track=0.15, wheel_sign=sign, wheel_speed_limit=1.0)
    ref = fpid_core.trajectories.circle(1.0, 0.3, dt=0.05, duration=5.0)
    gains = FPID_GAINS if sign == "left_minus_right" else FPID_GAINS.reshape(3, 2, 4)[:, ::-1].reshape(6, 4)
    ctl = fpid_core.FuzzyPID(gains, feedforward=True)
    gen = codegen.compile_and_load(codegen.export_controller(ctl, "ctl"), flags=STRICT)
    a = fpid_core.simulate(ref, ctl, robot)
    for _ in range(2):  # a second rollout starts from a clean state
        np.testing.assert_array_equal(fpid_core.simulate(ref, gen, robot).pose, a.pose)
    cost = fpid_core.PopulationCost(ref, controller=gen, robot=robot)
    assert gen.n_gains == 0 and cost(np.zeros((3, 0)), threads=2).shape == (3,)  # copies of the C state per thread


def test_step_from_python_matches_the_core():
    ctl = fpid_core.FuzzyPID(FPID_GAINS, feedforward=True)
    gen = codegen.compile_and_load(codegen.export_controller(ctl, "ctl"), flags=STRICT)
    ctl.reset(fpid_core.Robot())
    gen.reset(fpid_core.Robot())
    for k in range(5):
        args = ([0.1 * k, -0.05, 0.2], [0.12 * k, 0.0, 0.25], 0.3, 0.1)
        assert gen.step(*args) == ctl.step(*args)


def test_export_from_a_tuning_result(tmp_path):
    ref = fpid_core.trajectories.circle(1.0, 0.5, duration=3.0)
    res = fpid_core.tune(ref, "kanayama", seed=0, n=4, generations=2, threads=1, progress=False,
                         compare_baseline=False)
    path = res.save(tmp_path / "result.json")
    src = codegen.export_result(path, "tuned")
    assert "Tuned by fpid" in src.header and "dt = 0.1 s" in src.header
    gen = codegen.compile_and_load(src, flags=STRICT)
    np.testing.assert_array_equal(fpid_core.simulate(ref, gen).pose, fpid_core.simulate(ref, res.controller()).pose)


# ------------------------------------------------------------------------------------- what the files promise
def test_the_files_are_self_contained_c99():
    src = codegen.export_controller(fpid_core.FuzzyPID(FPID_GAINS), "robot_ctl")
    assert set(src.files) == {"robot_ctl.h", "robot_ctl.c"}
    c, h = src.source, src.header
    includes = {ln.split()[1] for ln in (c + h).splitlines() if ln.startswith("#include")}
    assert includes == {"<math.h>", '"robot_ctl.h"'}
    for banned in ("malloc", "calloc", "free(", "printf"):
        assert banned not in c
    # every file-scope variable is a static const table
    for ln in c.splitlines():
        if ln.startswith("static ") and "=" in ln and "(" not in ln.split("=")[0]:
            assert ln.startswith("static const "), ln
    assert f"fpid {fpid_core.__version__}" in h and "paper_flc" in h and "101 linspace samples" in h
    assert "bundled exp" in h


@pytest.mark.parametrize("cc", COMPILERS)
@pytest.mark.parametrize("precision", ["double", "single"])
def test_compiles_warning_free_with_every_compiler(cc, precision, tmp_path):
    fis = _system(1, *SYSTEMS[1])
    for src in (codegen.export_fis(fis, "sys", precision),
                codegen.export_controller(fpid_core.FuzzyPID(FPID_GAINS, feedforward=True), "ctl", precision),
                codegen.export_controller(fpid_core.PID(PID_GAINS), "pid", precision),
                codegen.export_controller(fpid_core.Kanayama(), "kan", precision),
                codegen.export_fis(fpid_core.paper_flc(), "tab", precision, form="table", grid=(9, 5)),
                codegen.export_controller(fpid_core.FuzzyPID(FPID_GAINS), "ctab", precision, form="table")):
        src.write(tmp_path)
        cmd = [cc, *codegen.STRICT_FLAGS, "-c", str(tmp_path / f"{src.name}.c"), "-o", str(tmp_path / "x.o")]
        proc = subprocess.run(cmd, capture_output=True, text=True)
        assert proc.returncode == 0 and proc.stderr == "", proc.stderr


def test_templates_ship_in_the_package():
    from importlib import resources

    names = {p.name for p in resources.files("fpid_core.codegen").joinpath("templates").iterdir()}
    assert {"header.h.in", "source.c.in", "membership.c.in", "exp_double.c.in"} <= names


def test_init_refuses_a_bad_context():
    import ctypes

    gen = codegen.compile_and_load(codegen.export_controller(fpid_core.Kanayama(), "k"), flags=STRICT)
    init = gen._lib.k_init
    init.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int]
    state = ctypes.create_string_buffer(256)
    assert init(state, 0.1, 0.1, 1) == 0 and init(state, 0.1, 0.1, -1) == 0
    assert [init(state, -0.1, 0.1, 1), init(state, float("nan"), 0.1, 1), init(state, 0.1, 0.0, 1),
            init(state, 0.1, float("inf"), 1), init(state, 0.1, 0.1, 0)] == [1, 1, 2, 2, 3]
    with pytest.raises(TypeError, match="compiled in"):
        gen.with_gains([1, 2, 3])


# ------------------------------------------------------------------------------------------------- another ISA
# The closed loop on 32-bit ARM: the generated controller and the robot (Eq. 19-21, heading first, no limits,
# as robot.cpp integrates it) in a small C program, cross-compiled with Debian's gcc-arm-linux-gnueabihf and run
# under qemu-arm (.ci/run installs both). Numbers cross as C99 hex floats, so nothing is lost on the way.
_ARM_DRIVER = r"""
#include <math.h>
#include <stdio.h>
#include "ctl.h"
int main(void)
{
    ctl_state s;
    double dt, L, pose[3], ref[5], w[2];
    int n, k, j;
    if (scanf("%d %la %la %la %la %la", &n, &dt, &L, &pose[0], &pose[1], &pose[2]) != 6) return 2;
    if (ctl_init(&s, dt, L, 1) != 0) return 3;
    for (k = 0; k < n; ++k) {
        double v, theta;
        for (j = 0; j < 5; ++j)
            if (scanf("%la", &ref[j]) != 1) return 4;
        ctl_step(&s, pose, ref, w);
        printf("%a %a %a %a %a\n", pose[0], pose[1], pose[2], w[0], w[1]);
        v = 0.5 * (w[0] + w[1]);
        theta = pose[2] + 1.0 * (w[0] - w[1]) * dt / (2.0 * L);
        pose[0] = pose[0] + v * cos(theta) * dt;
        pose[1] = pose[1] + v * sin(theta) * dt;
        pose[2] = theta;
    }
    return 0;
}
"""
ARM_CC, QEMU = shutil.which("arm-linux-gnueabihf-gcc"), shutil.which("qemu-arm")


@pytest.mark.skipif(ARM_CC is None or QEMU is None, reason="needs gcc-arm-linux-gnueabihf and qemu-user (qemu-arm)")
@pytest.mark.parametrize("path", ["infinity", "star"])
def test_closed_loop_on_arm_under_qemu(path, tmp_path):
    ref = {"infinity": infinity, "star": star}[path]()
    ctl = fpid_core.FuzzyPID(FPID_GAINS, feedforward=True)
    core = fpid_core.simulate(ref, ctl)
    codegen.export_controller(ctl, "ctl").write(tmp_path)
    (tmp_path / "driver.c").write_text(_ARM_DRIVER)
    exe = tmp_path / "driver"
    build = subprocess.run([ARM_CC, *codegen.STRICT_FLAGS, "-O2", "-static", str(tmp_path / "driver.c"),
                            str(tmp_path / "ctl.c"), "-lm", "-o", str(exe)], capture_output=True, text=True)
    assert build.returncode == 0, build.stderr
    n = len(ref.t)
    lines = [f"{n} {(0.1).hex()} {(0.1).hex()} " + " ".join(float(v).hex() for v in core.pose[0])]
    lines += [" ".join(float(v).hex() for v in (ref.x[k], ref.y[k], ref.theta[k], ref.v[k], ref.omega[k]))
              for k in range(n)]
    run = subprocess.run([QEMU, str(exe)], input="\n".join(lines) + "\n", capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    out = np.array([[float.fromhex(v) for v in ln.split()] for ln in run.stdout.splitlines()])
    assert out.shape == (n, 5)
    np.testing.assert_allclose(out[:, :3], core.pose, rtol=0, atol=1e-9)  # the requirement
    np.testing.assert_allclose(out[:, 3:], core.commanded, rtol=0, atol=1e-9)


M4_CC = shutil.which("arm-none-eabi-gcc")


@pytest.mark.skipif(M4_CC is None, reason="needs gcc-arm-none-eabi and libnewlib-dev")
@pytest.mark.parametrize("form, precision", [("exact", "double"), ("exact", "single"), ("table", "single")])
def test_cortex_m4_build_is_warning_free_with_bounded_stack(form, precision, tmp_path):
    src = codegen.export_controller(fpid_core.FuzzyPID(FPID_GAINS, feedforward=True), "ctl", precision, form=form)
    src.write(tmp_path)
    flags = ["-mcpu=cortex-m4", "-mthumb", "-mfloat-abi=hard", "-mfpu=fpv4-sp-d16", "-Os", "-fstack-usage"]
    proc = subprocess.run([M4_CC, *flags, *codegen.STRICT_FLAGS, "-c", "ctl.c", "-o", "ctl.o"], cwd=tmp_path,
                          capture_output=True, text=True)
    assert proc.returncode == 0 and proc.stderr == "", proc.stderr
    usage = [ln.split("\t") for ln in (tmp_path / "ctl.su").read_text().splitlines()]
    assert usage and all(kind == "static" for _, _, kind in usage)  # no VLAs, no alloca: a fixed worst case
    assert max(int(n) for _, n, _ in usage) < 4096


# ------------------------------------------------------------------------------------------------- table form
def test_table_form_is_what_the_exporter_measured():
    flc = fpid_core.paper_flc()
    src = codegen.export_fis(flc, "tab", form="table", grid=(41, 23))
    gen = codegen.compile_and_load(src, flags=STRICT)
    table = codegen.table.Table.of(flc, codegen.fis.FisSettings(), (41, 23))
    X = _points(flc, 100_000, 5)  # also outside the ranges: clipped
    X[:3] = [[np.nan, 0.0], [0.0, np.nan], [1.0, 1.0]]
    y = gen(X)
    np.testing.assert_allclose(y, table.interpolate(X), rtol=0, atol=1e-12, equal_nan=True)
    assert np.isnan(y[:2]).all() and y[2] == flc.evaluate([1.0, 1.0])  # a node is the engine's value
    inside = np.clip(X[3:], -1, 1)
    worst = np.max(np.abs(gen(inside) - flc.evaluate(inside)))
    # The deviation is measured on a grid 8x finer than the table's: the true maximum lies within a few percent.
    assert src.deviation == table.deviation and 0.9 * src.deviation <= worst <= 1.05 * src.deviation
    assert f"{src.deviation:.3g}" in src.header and "41 x 23 nodes" in src.header


def test_table_deviation_shrinks_with_the_grid():
    flc = fpid_core.paper_flc()
    devs = [codegen.export_fis(flc, "t", form="table", grid=n).deviation for n in (17, 33, 65)]
    assert devs[0] > devs[1] > devs[2] > 0
    assert devs[2] < 0.01  # the default grid (65): under 1 % of the output range [-1, 1] (0.0096 measured)


@pytest.mark.parametrize("path, tolerance", [("infinity", 0.02), ("star", 0.15)])
def test_table_form_in_the_closed_loop(path, tolerance):
    # Measured with the default 65 x 65 grid: infinity MSE cells within 0.5 %, star within 9.5 % (its corners
    # excite the FLC where the narrow sets bend most). Stated tolerances: 2 % and 15 %.
    ref = {"infinity": infinity, "star": star}[path]()
    ctl = fpid_core.FuzzyPID(FPID_GAINS, feedforward=True)
    for precision in ("double", "single"):
        gen = codegen.compile_and_load(codegen.export_controller(ctl, "ctl", precision, form="table"), flags=STRICT)
        a, b = fpid_core.simulate(ref, ctl), fpid_core.simulate(ref, gen)
        for cell in CELLS:
            x, y = a.metrics["after_first_update"][cell], b.metrics["after_first_update"][cell]
            assert abs(y - x) <= tolerance * x, (precision, cell, x, y)


def test_closed_loop_check_on_a_result(tmp_path):
    ref = fpid_core.trajectories.circle(1.0, 0.5, duration=3.0)
    res = fpid_core.tune(ref, "fuzzy_pid", seed=0, recipe="literal", n=4, generations=1, threads=1, progress=False,
                         compare_baseline=False)  # one scenario: the nominal start
    exact = codegen.closed_loop_check(res, codegen.export_result(res, "c"))
    assert len(exact) == 1 and exact[0]["max_pose_difference"] == 0.0
    assert all(exact[0][c] == exact[0][f"generated_{c}"] for c in CELLS)
    table = codegen.closed_loop_check(res, codegen.export_result(res, "c", form="table", grid=9))
    assert table[0]["max_pose_difference"] > 0


def test_table_form_refusals():
    fis3 = _system(1, *SYSTEMS[0])
    with pytest.raises(ValueError, match="form 'table' needs a FIS with 2 inputs and 1 output; 'random1' has 3"):
        codegen.export_fis(fis3, "t", form="table")
    with pytest.raises(ValueError, match="a PID has none"):
        codegen.export_controller(fpid_core.PID(PID_GAINS), "t", form="table")
    with pytest.raises(ValueError, match="grid is an option of form 'table'"):
        codegen.export_fis(fpid_core.paper_flc(), "t", grid=9)
    with pytest.raises(ValueError, match="form"):
        codegen.export_fis(fpid_core.paper_flc(), "t", form="lut")
    for bad, match in ((1, "grid must be"), ((9,), "pair"), ((9, 1), r"grid\[1\]"), (2.5, "grid")):
        with pytest.raises((ValueError, TypeError), match=match):
            codegen.export_fis(fpid_core.paper_flc(), "t", form="table", grid=bad)


# -------------------------------------------------------------------------------------------- hostile names
# Names a system may carry (any string) that would end a comment, start a nested one, splice lines or form a
# trigraph if they reached the C text as they are.
HOSTILE = ("*/ int x; /*", "a\nb */ int y = 1;\n/* c", "??/", "tail\\", "// line", "???/ ??=", "é → \u202e", "*/*")


def _hostile(fis: FIS) -> FIS:
    import dataclasses

    names = iter(HOSTILE * 20)

    def rename(v):
        return dataclasses.replace(v, name=next(names), mfs=tuple(dataclasses.replace(m, name=next(names))
                                                                for m in v.mfs))

    kw = dict(inputs=[rename(v) for v in fis.inputs], outputs=[rename(v) for v in fis.outputs], rules=fis.rules,
              and_method=fis.and_method, or_method=fis.or_method, defuzz=fis.defuzz, clamp_inputs=fis.clamp_inputs,
              no_fire_value=fis.no_fire_value)
    if fis.type == "mamdani":
        kw.update(imp_method=fis.imp_method, agg_method=fis.agg_method)
    return FIS(HOSTILE[1], fis.type, **kw)


def _comments_hold(src) -> None:
    import re

    for text in src.files.values():
        assert text.isascii()
        code = re.sub(r"/\*.*?\*/", " ", text, flags=re.S)  # what a compiler reads once comments are gone
        code = re.sub(r"//[^\n]*", " ", code)
        assert "int x" not in code and "int y" not in code and "/*" not in code and "*/" not in code
        assert "??" not in text


@pytest.mark.parametrize("system", [0, 9])
def test_hostile_names_stay_in_their_comments(system):
    fis = _hostile(_system(system, *SYSTEMS[system]))
    src = codegen.export_fis(fis, "hostile")
    _comments_hold(src)
    gen = codegen.compile_and_load(src, flags=STRICT + ("-Wtrigraphs", "-Wcomment"))
    X = _points(fis, 5000, 7)
    np.testing.assert_array_equal(gen(X), fis.evaluate(X))


def test_a_controller_with_hostile_names_compiles_to_the_same_loop():
    ctl = fpid_core.FuzzyPID(FPID_GAINS, fis=_hostile(fpid_core.paper_flc()))
    src = codegen.export_controller(ctl, "ctl")
    _comments_hold(src)
    gen = codegen.compile_and_load(src, flags=STRICT)
    ref = fpid_core.trajectories.circle(1.0, 0.3, duration=5.0)
    np.testing.assert_array_equal(fpid_core.simulate(ref, gen).pose, fpid_core.simulate(ref, ctl).pose)


# ---------------------------------------------------------------------------------------------------- bad input
@pytest.mark.parametrize("name", ["1abc", "a-b", "", "int", "exp", "__x", "_Foo", "a b", "é"])
def test_invalid_names_are_refused(name):
    with pytest.raises(ValueError, match="name"):
        codegen.export_fis(fpid_core.paper_flc(), name)


def test_fpid_prefixed_names_do_not_collide_with_the_helpers():
    fis = _system(3, *SYSTEMS[3])  # gaussmf and friends: fpid_* helpers in the file
    gen = codegen.compile_and_load(codegen.export_fis(fis, "fpid_gauss"), flags=STRICT)
    X = _points(fis, 1000, 3)
    np.testing.assert_array_equal(gen(X), fis.evaluate(X))


def test_bad_arguments_name_the_parameter():
    with pytest.raises(TypeError, match="name must be a string"):
        codegen.export_fis(fpid_core.paper_flc(), 3)
    with pytest.raises(ValueError, match="precision"):
        codegen.export_fis(fpid_core.paper_flc(), "f", "half")
    with pytest.raises(ValueError, match="samples"):
        codegen.export_fis(fpid_core.paper_flc(), "f", samples=1)
    with pytest.raises(ValueError, match="sampling"):
        codegen.export_fis(fpid_core.paper_flc(), "f", sampling="random")
    with pytest.raises(TypeError, match="fis must be a fpid_core.FIS"):
        codegen.export_fis("paper.fis", "f")
    with pytest.raises(TypeError, match="controller must be a FuzzyPID, PID or Kanayama"):
        codegen.export_controller(fpid_core.paper_flc(), "c")
    with pytest.raises(TypeError, match="src must be a CSource"):
        codegen.compile_and_load("flc.c")


def test_single_precision_refuses_values_beyond_float():
    fis = FIS("wide", inputs=[Variable("x", (-1e300, 1e300), (MF("a", "trimf", (-1e300, 0, 1e300)),))],
              outputs=[Variable("y", (0, 1), (MF("b", "trimf", (0, 0.5, 1)),))], rules=[Rule((1,), (1,))])
    with pytest.raises(ValueError, match="no finite float representation"):
        codegen.export_fis(fis, "wide", "single")
    codegen.export_fis(fis, "wide", "double")


def test_write_refuses_existing_files_without_force(tmp_path):
    src = codegen.export_fis(fpid_core.paper_flc(), "flc")
    written = src.write(tmp_path / "out")
    assert sorted(p.name for p in written) == ["flc.c", "flc.h"]
    with pytest.raises(FileExistsError, match="already exist.*force"):
        src.write(tmp_path / "out")
    (tmp_path / "out" / "flc.c").write_text("old")
    src.write(tmp_path / "out", force=True)
    assert (tmp_path / "out" / "flc.c").read_text() == src.source
    (tmp_path / "file").write_text("x")
    with pytest.raises(NotADirectoryError, match="not a folder"):
        src.write(tmp_path / "file")


def test_a_failing_compiler_is_reported():
    with pytest.raises(RuntimeError, match="failed"):
        codegen.compile_and_load(codegen.export_fis(fpid_core.paper_flc(), "flc"), flags=("-std=c99", "-Wbogus-flag-x", "-Werror"))


@pytest.mark.parametrize(
    ("change", "named"),
    [
        (dict(and_method="einstein_product"), "the AND operator 'einstein_product'"),
        (dict(or_method="hamacher_sum"), "the OR operator 'hamacher_sum'"),
        (dict(imp_method="bounded_difference"), "the implication operator 'bounded_difference'"),
        (dict(agg_method="normalized_sum"), "the aggregation operator 'normalized_sum'"),
        (dict(rules=[Rule((1.2, 1), (1,))]), r"the hedge in rule 1 \(\(1.2, 1\), \(1,\)\)"),
        (dict(rules=[Rule((1, 1), (-2.05,))]), r"the hedge in rule 1"),
    ],
)
def test_exact_form_refuses_operator_families_and_hedges_by_name(change, named):
    """The exact C form generates MATLAB's operators without hedges; anything else is named, and the table form,
    which tabulates the engine, still exports it."""
    flc = fpid_core.paper_flc()
    kw = dict(and_method=flc.and_method, or_method=flc.or_method, imp_method=flc.imp_method,
              agg_method=flc.agg_method, inputs=flc.inputs, outputs=flc.outputs, rules=flc.rules)
    kw.update(change)
    fis = FIS("ext", **kw)
    with pytest.raises(ValueError, match=f"FIS 'ext': the C export does not generate {named}"):
        codegen.export_fis(fis, "ext")
    assert codegen.export_fis(fis, "ext", form="table", grid=(9, 9)).deviation is not None


def test_exact_form_refuses_not_on_a_sugeno_consequent():
    x = Variable("x", (0.0, 1.0), (MF("up", "trimf", (0.0, 1.0, 2.0)),))
    z = Variable("z", (0.0, 1.0), (MF("one", "constant", (1.0,)),))
    fis = FIS("s", "sugeno", inputs=[x], outputs=[z], rules=[Rule((1,), (-1,))])
    with pytest.raises(ValueError, match=r"does not generate NOT on a Sugeno consequent \(rule 1\)"):
        codegen.export_fis(fis, "s")
