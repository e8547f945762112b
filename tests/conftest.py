"""Shared fixtures for the test suite (keep this file small)."""

from __future__ import annotations

import numpy as np
import pytest

import fpid_core


@pytest.fixture
def paper_raw() -> fpid_core.FIS:
    """The paper FLC without input clamping: the sets are evaluated at the raw input, as MATLAB does."""
    return fpid_core.paper_flc(clamp_inputs=False)


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20260101)
