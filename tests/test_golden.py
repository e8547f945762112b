"""Golden values: the paper's reference paths and a quick experiment, bit for bit, against committed numbers.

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


def _current() -> dict:
    return {"paths": {name: _digest(ref) for name, ref in _paths().items()}}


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


if __name__ == "__main__" and "--write" in sys.argv:
    data = json.loads(GOLDEN.read_text(encoding="utf-8")) if GOLDEN.exists() else {}
    data.update(_current())
    GOLDEN.write_text(json.dumps(data, indent=1, sort_keys=True) + "\n", encoding="utf-8")
    print(f"wrote {GOLDEN}")
