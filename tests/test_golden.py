"""Golden values: the paper's reference paths and a quick protocol run, bit for bit, against committed numbers.

The committed numbers were produced by ``python tests/test_golden.py --write`` on the CI platform (x86_64,
glibc, GCC). They hold whatever numpy is installed: the paths are computed with the C library's math
(``fpid_core._libm``), never numpy's SIMD kernels. A failure here means the results of ``fpid reproduce``
changed: if that was intended, regenerate and say why in the commit.
"""

from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path

import numpy as np
import pytest

from fpid_core import trajectories
from fpid_core.paper import protocol

GOLDEN = Path(__file__).parent / "data" / "golden.json"
FIELDS = ("t", "x", "y", "theta", "v", "omega")


def _paths():
    return {
        "infinity": trajectories.infinity(),
        "star": trajectories.star(),
        "infinity_tangent": trajectories.infinity(heading="tangent"),
        "circle": trajectories.circle(1.0, 0.2),
    }


def _digest(ref) -> dict:
    out = {}
    for f in FIELDS:
        a = np.ascontiguousarray(getattr(ref, f), dtype="<f8")
        out[f] = {"sha256": hashlib.sha256(a.tobytes()).hexdigest(), "samples": [float(a[k]) for k in (1, a.size // 2)]}
    return out


def _quick_cells() -> dict:
    """The paper-window cells of every robot, path and variant of a quick protocol run with seed 0."""
    res = protocol.run(protocol.load_protocol(), [0], quick=True)
    return {
        f"{robot}/{path}/{variant}/{case}": [rec["cases"][case]["after_first_update"][c] for c in protocol.CELLS]
        for robot, per_path in res["runs"]["0"].items()
        for path, per_variant in per_path.items()
        for variant, rec in per_variant.items()
        for case in rec["cases"]
    }


def _current() -> dict:
    return {"paths": {name: _digest(ref) for name, ref in _paths().items()}, "protocol_quick_seed0": _quick_cells()}


@pytest.fixture(scope="module")
def golden():
    return json.loads(GOLDEN.read_text(encoding="utf-8"))


@pytest.mark.parametrize("name", list(_paths()))
def test_reference_paths_are_bit_identical_to_the_committed_ones(golden, name):
    got, want = _digest(_paths()[name]), golden["paths"][name]
    for f in FIELDS:
        # The samples make a failure readable; the hash makes the check exact over every sample.
        assert got[f]["samples"] == want[f]["samples"], (name, f)
        assert got[f]["sha256"] == want[f]["sha256"], (name, f)


def test_quick_protocol_cells_of_seed_0_are_bit_identical_to_the_committed_ones(golden):
    got, want = _quick_cells(), golden["protocol_quick_seed0"]
    assert sorted(got) == sorted(want)
    for key, cells in want.items():
        assert got[key] == cells, key


if __name__ == "__main__" and "--write" in sys.argv:
    data = json.loads(GOLDEN.read_text(encoding="utf-8")) if GOLDEN.exists() else {}
    data.update(_current())
    GOLDEN.write_text(json.dumps(data, indent=1, sort_keys=True) + "\n", encoding="utf-8")
    print(f"wrote {GOLDEN}")
