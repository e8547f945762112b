"""Shared fixtures for the test suite (keep this file small)."""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from hypothesis import settings

import fpid_core

# The property tests draw the same examples on every run (derived from each test's own source), so CI repeats
# what the last run checked and a red CI is a change, not a draw; HYPOTHESIS_PROFILE=explore draws anew
# (to look for more edges, locally).
settings.register_profile("deterministic", derandomize=True)
settings.register_profile("explore", derandomize=False)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "deterministic"))


@pytest.fixture
def paper_raw() -> fpid_core.FIS:
    """The paper FLC without input clamping: the sets are evaluated at the raw input, as MATLAB does."""
    return fpid_core.paper_flc(clamp_inputs=False)


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20260101)


def build_fuzzylite_program(tmp_path_factory, name: str, source: str) -> Path:
    """A C++ program linked against fuzzylite 6 (Debian's libfuzzylite-dev), built once per session; skips the
    test when there is no compiler or no fuzzylite."""
    cxx = shutil.which("c++") or shutil.which("g++")
    if cxx is None:
        pytest.skip(f"no C++ compiler to build {name}")
    folder = tmp_path_factory.mktemp(name)
    (folder / f"{name}.cpp").write_text(source)
    exe = folder / name
    build = subprocess.run([cxx, "-std=c++11", "-O1", str(folder / f"{name}.cpp"), "-lfuzzylite", "-o", str(exe)],
                           capture_output=True, text=True)
    if build.returncode != 0:
        pytest.skip("fuzzylite C++ (libfuzzylite-dev) is not installed: " + build.stderr[-200:])
    return exe


#: Gains of the six-loop controllers that exercise every block (x, y, theta loops, both wheels) without losing
#: the path, for bit comparisons of the generated C with the core.
LOOP_TEST_GAINS = {
    "fuzzy_pid": np.tile([1.5, 0.1, 2.0, 0.5, 1.5, 0.1, 2.0, 0.5], 3) * np.repeat([1, 1, -1], 8),
    "pid": np.array([1.0, 0.5, 0.0, 1.0, 0.5, 0.0, 2, 1, 0, -2, -1, 0, 1, 0.2, 0, -1, -0.2, 0]),
}


def assert_generated_c_same_bits(ctrl, robot, path, name: str, off: dict) -> None:
    """The generated C of ``ctrl`` gives the core's poses and commands bit for bit on ``path`` from an offset
    start under a wheel disturbance, and the options ``off`` switches off do act (the same controller with them
    gives other commands)."""
    from fpid_core import codegen

    gen = codegen.compile_and_load(codegen.export_controller(ctrl, name, robot=robot))
    start = (path.x[0], path.y[0] + 0.1, path.theta[0] + 0.3)
    dist = 0.05 * np.sin(np.column_stack([path.t, 1.3 * path.t]))
    a = fpid_core.simulate(path, ctrl, robot, initial_pose=start, disturbance=dist)
    b = fpid_core.simulate(path, gen, robot, initial_pose=start, disturbance=dist)
    assert np.array_equal(a.pose, b.pose) and np.array_equal(a.commanded, b.commanded)
    plain = fpid_core.simulate(path, type(ctrl)(ctrl.gains, **{**ctrl.structure, **off}), robot, initial_pose=start,
                               disturbance=dist)
    assert not np.array_equal(a.commanded, plain.commanded)  # the options acted
