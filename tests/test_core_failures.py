"""A core that cannot get threads or memory raises or falls back; it never kills the interpreter.

Each case runs in a child interpreter whose address space is capped (RLIMIT_AS) just above what it already
maps, so that a worker thread's stack (8 MiB by default) cannot be mapped and ``std::thread`` throws
``std::system_error``. Before the fix the pool's unwinding destroyed joinable threads: ``std::terminate``,
SIGABRT, exit code -6. The answers under the cap are compared bit for bit with the uncapped single-thread ones.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap

import pytest

resource = pytest.importorskip("resource")

CHILD = textwrap.dedent(
    """
    import resource, sys
    import numpy as np
    import fpid_core
    from fpid_core.fuzzy import paper_flc
    from fpid_core.trajectories import infinity

    margin = int(sys.argv[1])
    fis = paper_flc()
    X = np.random.default_rng(3).uniform(-1, 1, size=(4000, 2))
    cost = fpid_core.PopulationCost([fpid_core.Scenario(infinity(duration=3.0))], threads=4)
    rng = np.random.default_rng(5)
    G = rng.uniform(0, 1, size=(8, 24))
    want_fis, want_cost = fis.evaluate(X, threads=1).tobytes(), cost(G, threads=1).tobytes()

    def vm_bytes():
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmSize:"):
                    return int(line.split()[1]) * 1024

    resource.setrlimit(resource.RLIMIT_AS, (vm_bytes() + margin, resource.RLIM_INFINITY))
    outcomes = []
    for _ in range(3):
        for name, run, want in (("fis", lambda: fis.evaluate(X, threads=4), want_fis),
                                ("cost", lambda: cost(G, threads=4), want_cost)):
            try:
                got = run().tobytes()
            except MemoryError:
                outcomes.append(name + ":MemoryError")
                continue
            outcomes.append(name + (":same" if got == want else ":DIFFERENT"))
    print(" ".join(outcomes))
    """
)


def _child(margin: int) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", CHILD, str(margin)], capture_output=True, text=True, timeout=300)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc/self/status")
@pytest.mark.parametrize("margin", [2 << 20, 12 << 20], ids=["no-thread", "one-thread"])
def test_thread_creation_failure_falls_back(margin):
    r = _child(margin)
    assert r.returncode == 0, f"child died with {r.returncode}: {r.stderr[-2000:]}"
    outcomes = r.stdout.split()
    assert len(outcomes) == 6, r.stdout + r.stderr
    # Falling back to fewer threads changes nothing: same bytes as one thread without a cap. A MemoryError is
    # the other acceptable outcome (the cap can also hit an allocation); a different answer never is.
    assert not [o for o in outcomes if o.endswith("DIFFERENT")], outcomes
    assert any(o.endswith(":same") for o in outcomes), outcomes


BAD_ALLOC = textwrap.dedent(
    """
    import resource
    from fpid_core import override_limits
    from fpid_core.fuzzy import paper_flc

    fis = paper_flc()
    fis.evaluate([0.1, 0.2])
    with open("/proc/self/status") as f:
        vm = next(int(line.split()[1]) * 1024 for line in f if line.startswith("VmSize:"))
    resource.setrlimit(resource.RLIMIT_AS, (vm + (256 << 20), resource.RLIM_INFINITY))
    try:
        # 8 GB of output samples in the core: past the output_samples limit, which is what this test gets past
        with override_limits(output_samples=10**9):
            fis.evaluate([0.1, 0.2], samples=10**9)
    except MemoryError:
        print("MemoryError")
    """
)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc/self/status")
def test_bad_alloc_in_the_core_is_a_memory_error():
    r = subprocess.run([sys.executable, "-c", BAD_ALLOC], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, f"child died with {r.returncode}: {r.stderr[-2000:]}"
    assert r.stdout.split() == ["MemoryError"], r.stdout + r.stderr
