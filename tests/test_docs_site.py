"""The documentation site's API reference has an entry for every public name (docs/building.md).

The pages are written from each public module's ``__all__`` by docs/_ext/fpid_apipages.py; these tests check
the written pages against ``__all__`` with a parser of their own, that every public subpackage has a page, that
every public class, function and module has a docstring, and, when a built site is present
(``docs/_build/html`` or ``$FPID_DOCS_HTML``; CI builds one and reruns this file), that its inventory holds
every name. They skip where Sphinx is not installed (``pip install ".[docs]"``).
"""

from __future__ import annotations

import importlib
import importlib.util
import os
import pkgutil
import zlib
from pathlib import Path

import pytest

pytest.importorskip("sphinx", reason="the documentation site needs Sphinx: pip install '.[docs]'")

import fpid_core  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
# The command line is documented by `fpid --help` and the README, not as an API.
NOT_AN_API = {"fpid_core.cli"}


@pytest.fixture(scope="module")
def apipages():
    spec = importlib.util.spec_from_file_location("fpid_apipages", ROOT / "docs" / "_ext" / "fpid_apipages.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def pages(apipages):
    return {modname: apipages.render_module_page(modname) for modname in apipages.PUBLIC_MODULES}


def test_every_name_in_fpid_core_all_has_an_entry(apipages, pages):
    entries = apipages.page_entries(pages["fpid_core"])
    assert set(fpid_core.__all__) <= entries, sorted(set(fpid_core.__all__) - entries)


def test_every_public_module_page_is_complete(apipages, pages):
    missing = {m: apipages.missing_entries(m, page) for m, page in pages.items()}
    assert not any(missing.values()), {m: names for m, names in missing.items() if names}


def test_a_page_without_a_name_fails_the_check(apipages, pages):
    # The check must be able to fail: drop one entry of each kind the pages hold and it names them.
    page = pages["fpid_core"]
    assert "   Limits\n" in page and ".. py:function:: tune\n" in page and "- ``fuzzy``: :mod:" in page
    damaged = page.replace("   Limits\n", "\n").replace(".. py:function:: tune\n", "\n")
    damaged = damaged.replace("- ``fuzzy``: :mod:", "- :mod:")
    assert apipages.missing_entries("fpid_core", damaged) == sorted(
        ["Limits", "tune", "fuzzy"], key=fpid_core.__all__.index
    )
    plant = pages["fpid_core.plant"].replace(".. py:data:: WHEEL_SIGNS\n", "\n")
    assert apipages.missing_entries("fpid_core.plant", plant) == ["WHEEL_SIGNS"]


def test_every_public_subpackage_has_a_page(apipages):
    root = Path(fpid_core.__file__).parent
    subpackages = {
        f"fpid_core.{info.name}"
        for info in pkgutil.iter_modules([str(root)])
        if info.ispkg and not info.name.startswith("_")
    }
    assert subpackages - NOT_AN_API <= set(apipages.PUBLIC_MODULES), sorted(subpackages - set(apipages.PUBLIC_MODULES))
    # ... and so does every module a public __all__ names (fpid_core.recipes is fpid_core.tuning.recipes).
    for modname in apipages.PUBLIC_MODULES:
        module = importlib.import_module(modname)
        for name in module.__all__:
            obj = getattr(module, name)
            if type(obj).__name__ == "module":
                assert obj.__name__ in apipages.PUBLIC_MODULES, f"{modname}.{name} ({obj.__name__}) has no page"


def test_every_public_class_function_and_module_has_a_docstring(apipages):
    undocumented = [name for modname in apipages.PUBLIC_MODULES for name in apipages.undocumented(modname)]
    assert undocumented == []


def _inventory_names(path: Path) -> set[str]:
    """The Python object names of a Sphinx objects.inv (version 2: four header lines, then zlib)."""
    data = path.read_bytes()
    body = zlib.decompress(data.split(b"\n", 4)[4]).decode()
    return {line.split(" ", 2)[0] for line in body.splitlines() if " py:" in line}


def test_the_built_site_has_every_public_name(apipages):
    html = Path(os.environ.get("FPID_DOCS_HTML", ROOT / "docs" / "_build" / "html"))
    inventory = html / "objects.inv"
    if not inventory.is_file():
        pytest.skip(f"no built site at {html} (python -m sphinx -W --keep-going docs docs/_build/html)")
    names = _inventory_names(inventory)
    missing = [
        f"{modname}.{name}"
        for modname in apipages.PUBLIC_MODULES
        for name in importlib.import_module(modname).__all__
        if type(getattr(importlib.import_module(modname), name)).__name__ != "module"
        and f"{modname}.{name}" not in names
    ]
    assert missing == [], f"{len(missing)} public names missing from {inventory}: {missing[:10]}"
