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
                                   "paper", "codegen", "report", "plotting", "cli"])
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
    robot = fpid_core.Robot(wheel_speed_limit=0.4, delay_steps=2)
    with pytest.warns(DeprecationWarning, match=r"Robot\.to_core\(\) is deprecated and will be removed in fpid 0\.4"):
        params = robot.to_core()
    assert (params.wheel_speed_limit, params.delay_steps) == (0.4, 2)


def test_simulate_with_a_core_controller_warns_and_gives_the_same_run():
    import numpy as np

    ref = fpid_core.trajectories.circle(1.0, 0.5, duration=2.0)
    ctl = fpid_core.Kanayama()
    with pytest.warns(DeprecationWarning, match="compiled core controller is deprecated"):
        old = fpid_core.simulate(ref, ctl._core)
    np.testing.assert_array_equal(old.pose, fpid_core.simulate(ref, ctl).pose)


# The data flow's order (docs/architecture.md): a module may import its own stage, the private helpers, and
# stages of a lower rank only.
RANK = {"trajectories": 1, "fuzzy": 1, "plant": 2, "control": 3, "rollout": 4, "optimize": 4, "tuning": 5,
        "paper": 6, "codegen": 6, "study": 6, "report": 7, "plotting": 8, "cli": 9}


def _stage_imports():
    import ast
    from pathlib import Path

    root = Path(fpid_core.__file__).parent
    for f in sorted(root.rglob("*.py")):
        rel = f.relative_to(root)
        if len(rel.parts) < 2:
            continue  # the top-level package and its private helpers
        pkg = list(rel.parent.parts)
        for node in ast.walk(ast.parse(f.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and node.level:
                full = pkg[: len(pkg) - node.level + 1] + (node.module.split(".") if node.module else [])
                if full:  # from <stage>.<module> import names
                    yield str(rel), rel.parts[0], full[0], [a.name for a in node.names]
                else:  # from .. import <stage or helper>, ...
                    for a in node.names:
                        yield str(rel), rel.parts[0], a.name, []


def test_no_stage_imports_a_later_stage():
    seen = set()
    for where, stage, target, _ in _stage_imports():
        seen.add(stage)
        if target in RANK and target != stage:
            assert RANK[target] < RANK[stage], f"{where} imports {target}, a later stage than {stage}"
    assert seen == set(RANK)


def test_no_stage_imports_a_private_name_of_another():
    # What one stage needs of another has a public name in the module that owns it.
    for where, stage, target, names in _stage_imports():
        if target in RANK and target != stage:
            private = [n for n in names if n.startswith("_")]
            assert not private, f"{where} imports {private} from {target}"


# The private attributes a stage keeps of its objects, by the stage that owns them: another stage reaches them
# only through the stage's named crossings (fuzzy/compiled.py, control/compiled.py, plant/compiled.py;
# docs/architecture.md).
PRIVATE = {"_engine": "fuzzy", "_new_engine": "fuzzy", "_parameter_map": "fuzzy", "_core": "control",
           "_fis": "control", "_core_params": "plant"}


def test_no_stage_reaches_into_another_stages_private_attributes():
    import ast
    from pathlib import Path

    root = Path(fpid_core.__file__).parent
    found = []
    for f in sorted(root.rglob("*.py")):
        stage = f.relative_to(root).parts[0] if len(f.relative_to(root).parts) > 1 else ""
        for node in ast.walk(ast.parse(f.read_text(encoding="utf-8"))):
            if (isinstance(node, ast.Attribute) and node.attr in PRIVATE and stage != PRIVATE[node.attr]
                    and not (isinstance(node.value, ast.Name) and node.value.id in ("self", "cls"))):
                found.append(f"{f.relative_to(root)}:{node.lineno}: .{node.attr}")
    assert found == []


def test_importing_the_package_loads_no_later_stage_than_it_needs():
    # The tuning stage's recipes are its own; the protocol's is registered by fpid_core.paper.protocol, which a
    # lookup of its name loads: `import fpid_core` loads none of the paper's experiments, report or CLI code.
    later = "{'paper', 'report', 'plotting', 'cli', 'study'}"
    code = ("import sys, fpid_core; fpid_core.RECIPES['default']; fpid_core.tune; list(fpid_core.RECIPES); "
            f"print(sorted({{m.split('.')[1] for m in sys.modules if m.startswith('fpid_core.')}} & {later}))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
    assert out == "[]"
    code = "import sys, fpid_core; r = fpid_core.RECIPES['protocol']; print(r.name, 'fpid_core.paper.protocol' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
    assert out == "protocol True"


def test_no_stage_reads_another_stages_files():
    # A stage reads only its own package data (resources.files of its own package); what another stage needs of
    # it goes through a Python name, as imports do.
    import re
    from pathlib import Path

    root = Path(fpid_core.__file__).parent
    found = []
    for f in sorted(root.rglob("*.py")):
        rel = f.relative_to(root)
        stage = rel.parts[0] if len(rel.parts) > 1 else ""
        text = f.read_text(encoding="utf-8")
        for m in re.finditer(r"resources\.files\(([^)]*)\)((?:\.joinpath\([^)]*\))*)", text):
            arg, joins = m.group(1).strip(), re.findall(r'joinpath\("([^"]+)"\)', m.group(2))
            owner = stage if arg == "__package__" else arg.strip("\"'").removeprefix("fpid_core").lstrip(".")
            owner = owner.split(".")[0] if owner else (joins[0] if joins else "")
            if owner in RANK and owner != stage:
                found.append(f"{rel}:{text[:m.start()].count(chr(10)) + 1}: {m.group(0)}")
    assert found == []


def test_no_function_body_is_longer_than_80_lines():
    # A longer function does several jobs: split it by job (the parsers are split per section, tune() per step).
    # The signature and the docstring do not count; a numpydoc docstring is as long as the parameters are many.
    import ast
    from pathlib import Path

    root = Path(fpid_core.__file__).parent
    long = []
    for f in sorted(root.rglob("*.py")):
        for node in ast.walk(ast.parse(f.read_text(encoding="utf-8"))):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                body = node.body
                if isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant) and len(body) > 1:
                    body = body[1:]
                lines = (node.end_lineno or 0) - body[0].lineno + 1
                if lines > 80:
                    long.append(f"{f.relative_to(root)}:{node.lineno} {node.name}: {lines} lines")
    assert long == []
