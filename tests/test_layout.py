"""The package layout: each data-flow stage is a sub-package, and the 0.1 module paths still import (with a
DeprecationWarning naming the new path) for one release."""

import importlib
import subprocess
import sys

import pytest

import fpid_core
from fpid_core import _compat


@pytest.mark.parametrize("old, new", sorted(_compat.MOVED.items()))
def test_old_module_path_warns_and_is_the_new_module(old, new):
    # A fresh interpreter: the old name must not be cached by an earlier import in this session.
    code = (
        "import importlib, warnings\n"
        "warnings.simplefilter('error')\n"
        f"try:\n    importlib.import_module({old!r})\nexcept DeprecationWarning as w:\n    print(w)\n"
        "warnings.simplefilter('ignore')\n"
        f"import sys; print(importlib.import_module({old!r}) is importlib.import_module({new!r}))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.splitlines()
    assert out == [f"{old} moved to {new}; the old path will be removed in fpid 0.3", "True"]


def test_recipes_is_public_at_the_top_without_a_warning():
    import fpid_core.recipes as r

    assert r is fpid_core.tuning.recipes
    assert r.RECIPES is fpid_core.RECIPES


@pytest.mark.parametrize("stage", ["fuzzy", "trajectories", "plant", "control", "rollout", "optimize", "tuning",
                                   "paper", "report", "plotting", "cli"])
def test_every_stage_is_a_package(stage):
    mod = importlib.import_module(f"fpid_core.{stage}")
    assert mod.__file__.endswith("__init__.py")


def test_an_unknown_module_is_still_an_import_error():
    with pytest.raises(ModuleNotFoundError):
        importlib.import_module("fpid_core.no_such_module")


def test_the_core_types_are_private_and_their_old_public_spellings_warn():
    flc = fpid_core.paper_flc()
    with pytest.warns(DeprecationWarning, match=r"FIS\.engine\(\) exposes the compiled core"):
        eng = flc.engine()
    assert eng is flc._engine()
    with pytest.warns(DeprecationWarning, match=r"FIS\.to_spec\(\)"):
        spec = flc.to_spec()
    with pytest.warns(DeprecationWarning, match=r"FIS\.from_spec\(\)"):
        assert fpid_core.FIS.from_spec(spec, clamp_inputs=True) == flc


def test_simulate_with_a_core_controller_warns_and_gives_the_same_run():
    import numpy as np

    ref = fpid_core.trajectories.circle(1.0, 0.5, duration=2.0)
    ctl = fpid_core.Kanayama()
    with pytest.warns(DeprecationWarning, match="compiled core controller is deprecated"):
        old = fpid_core.simulate(ref, ctl._core)
    np.testing.assert_array_equal(old.pose, fpid_core.simulate(ref, ctl).pose)
