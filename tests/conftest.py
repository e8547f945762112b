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
