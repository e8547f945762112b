"""Every vector width of the core's kernels gives the same bits (FPID_KERNEL forces one per process).

The plain scalar loops, SSE2 (2 doubles), AVX2 (4) and AVX-512 (8) each run in a fresh interpreter with
``FPID_KERNEL`` set, on the paper FLC, on random Mamdani systems and in a population rollout; their digests
must all equal the plain loops'. A width this CPU cannot run is skipped: the child then reports another one.
"""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import fpid_core
from fpid_core import FIS, MembershipFunction, Rule, Variable, _core
from fpid_core.trajectories import infinity

WIDTHS = ("sse2", "avx2", "avx512")


def random_system(rng: np.random.Generator) -> FIS:
    """1-3 inputs of 2-5 Gaussian or triangular sets, 1-2 outputs, 3-30 rules with NOT and weights."""
    gauss = rng.random() < 0.7

    def variable(name: str, gaussian: bool) -> Variable:
        lo, hi = -1.0 - rng.random(), 1.0 + rng.random()
        n = int(rng.integers(2, 6))
        mfs = []
        for j in range(n):
            c = lo + (hi - lo) * (j + 0.3 * rng.random()) / (n - 1)
            if gaussian:
                mfs.append(MembershipFunction(f"m{j}", "gaussmf", (0.1 + 0.5 * rng.random(), c)))
            else:
                w = 0.2 + rng.random()
                mfs.append(MembershipFunction(f"m{j}", "trimf", (c - w, c, c + w)))
        return Variable(name, (lo, hi), tuple(mfs))

    inputs = [variable(f"x{i}", gauss) for i in range(int(rng.integers(1, 4)))]
    outputs = [variable(f"y{o}", rng.random() < 0.5) for o in range(int(rng.integers(1, 3)))]
    rules = []
    for _ in range(int(rng.integers(3, 31))):
        ant = [int(rng.integers(0, len(v.mfs) + 1)) for v in inputs]
        ant = [-a if a and rng.random() < 0.15 else a for a in ant]
        if not any(ant):
            ant[0] = 1
        cons = [int(rng.integers(1, len(v.mfs) + 1)) for v in outputs]
        rules.append(Rule(tuple(ant), tuple(cons), 1.0 if rng.random() < 0.7 else float(rng.random())))
    return FIS(
        and_method=str(rng.choice(["min", "prod"])),
        imp_method=str(rng.choice(["min", "prod"])),
        inputs=inputs,
        outputs=outputs,
        rules=rules,
    )


def digests() -> dict[str, str]:
    """The kernel set in use and the SHA-256 of what the kernels compute."""
    rng = np.random.default_rng(25)
    flc = fpid_core.paper_flc()
    paper = hashlib.sha256(flc.evaluate(rng.uniform(-1.3, 1.3, (20000, 2)), threads=2).tobytes())
    random = hashlib.sha256()
    for _ in range(40):
        fis = random_system(rng)
        x = rng.uniform(-2.5, 2.5, (300, len(fis.inputs)))
        random.update(fis.evaluate(x, samples=int(rng.integers(17, 217)), sampling=str(rng.choice(["linspace", "midpoint"]))).tobytes())
    gains = np.tile([2.0, 0.5, -1.0, -1.0], 6) * rng.uniform(0.9, 1.1, (4, 24))
    rollout = fpid_core.evaluate_population(infinity(duration=10.0), gains, threads=2)
    return {
        "kernel": _core.simd_kernel(),
        "paper": paper.hexdigest(),
        "random": random.hexdigest(),
        "rollout": hashlib.sha256(np.asarray(rollout).tobytes()).hexdigest(),
    }


CHILD = """
import json, sys
sys.path.insert(0, sys.argv[1])
import test_kernels
print(json.dumps(test_kernels.digests()))
"""


def child_digests(kernel: str) -> dict[str, str]:
    here = str(Path(__file__).resolve().parent)
    env = dict(os.environ, FPID_KERNEL=kernel)
    proc = subprocess.run([sys.executable, "-c", CHILD, here], capture_output=True, text=True, timeout=300, env=env)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout)


@pytest.fixture(scope="module")
def plain() -> dict[str, str]:
    d = child_digests("plain")
    assert d["kernel"] == "plain"
    return d


@pytest.mark.parametrize("width", WIDTHS)
def test_every_vector_width_gives_the_plain_loops_bits(width: str, plain: dict[str, str]) -> None:
    d = child_digests(width)
    if d["kernel"] != width:
        pytest.skip(f"this CPU or build has no {width} kernels (FPID_KERNEL={width} ran {d['kernel']})")
    assert d == dict(plain, kernel=width)


def test_the_default_is_the_widest_and_gives_the_same_bits(plain: dict[str, str]) -> None:
    d = digests()
    if "FPID_KERNEL" not in os.environ:
        assert d["kernel"] in ("avx512", "avx2", "sse2")
        avx512 = "avx512f" in Path("/proc/cpuinfo").read_text() if Path("/proc/cpuinfo").is_file() else None
        if avx512 is not None and d["kernel"] != "avx512":
            assert not avx512, "the CPU has AVX-512F, but the core did not pick it"
    assert d == dict(plain, kernel=d["kernel"])


def test_an_unknown_kernel_name_runs_the_default() -> None:
    assert child_digests("avx1024")["kernel"] == child_digests("best")["kernel"]
