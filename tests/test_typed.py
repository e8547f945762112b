"""Bugs that `mypy -p fpid_core` found (issue 26): each test fails without its fix; and dir() of the public
packages."""

from __future__ import annotations

import importlib
import pkgutil
from pathlib import Path

import numpy as np
import pytest

import fpid_core
from fpid_core import codegen
from fpid_core.codegen import _c
from fpid_core.fuzzy import Type2FIS


class _OneStepTraversable:
    """A Traversable as Python 3.9 and 3.10 define it (a zip import's among them): joinpath takes one name."""

    def __init__(self, path: Path) -> None:
        self._path = path

    def joinpath(self, child: str) -> _OneStepTraversable:
        return _OneStepTraversable(self._path / child)

    def read_text(self, encoding: str | None = None) -> str:
        return self._path.read_text(encoding=encoding)


def test_code_templates_are_read_one_name_at_a_time(monkeypatch):
    # codegen/_c.py called joinpath("templates", name), which Traversable takes from Python 3.11 on only.
    package = Path(_c.__file__).parent
    monkeypatch.setattr(_c.resources, "files", lambda _: _OneStepTraversable(package))
    assert "$" in _c.template("source.c.in").template
    assert _c.sections("membership.c.in")


def test_a_type2_fuzzy_pid_is_refused_by_the_c_export_by_name():
    # codegen/controller.py read the FISs of a FuzzyPID as type-1 ones: a type-2 one failed with AttributeError.
    controller = fpid_core.FuzzyPID(np.ones(24), Type2FIS(fpid_core.paper_flc()))
    with pytest.raises(TypeError, match="C code generation does not support interval type-2"):
        codegen.export_controller(controller, "t2")


def test_convert_with_defuzz_refuses_a_type2_system_by_name(tmp_path, capsys):
    # cli/convert.py read .defuzz of what read_system returned: a type-2 .fis ended in an AttributeError.
    from fpid_core.cli import main
    from fpid_core.fuzzy import write_fis

    write_fis(Type2FIS(fpid_core.paper_flc()), tmp_path / "t2.fis")
    assert main(["convert", str(tmp_path / "t2.fis"), str(tmp_path / "out.fis"), "--defuzz", "mom"]) == 1
    assert "interval type-2 system (type reduction karnikmendel)" in capsys.readouterr().err
    assert not (tmp_path / "out.fis").exists()


PUBLIC = ["fpid_core"] + sorted(f"fpid_core.{m.name}" for m in pkgutil.iter_modules(fpid_core.__path__)
                                if m.ispkg and not m.name.startswith("_"))


@pytest.mark.parametrize("name", PUBLIC)
def test_dir_of_a_public_package_is_its_public_names(name):
    package = importlib.import_module(name)
    assert dir(package) == sorted(package.__all__)
    assert all(hasattr(package, n) for n in dir(package))
    assert "np" not in dir(package) and "annotations" not in dir(package)
