"""The type stubs of the private core cover exactly what the compiled module exports."""

import ast
from pathlib import Path

import fpid_core
from fpid_core import _core

STUB = Path(fpid_core.__file__).with_name("_core.pyi")


def _stub_names(tree: ast.Module) -> dict[str, set[str]]:
    names: dict[str, set[str]] = {}
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            names[node.name] = {
                n.name for n in node.body if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef))
            } | {t.id for n in node.body if isinstance(n, ast.AnnAssign) for t in [n.target] if isinstance(t, ast.Name)}
        elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            names[node.name] = set()
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names[node.target.id] = set()
    return names


def test_stub_is_shipped_with_the_package():
    assert STUB.is_file()
    assert STUB.with_name("py.typed").is_file()


def test_every_public_core_name_has_a_stub_and_no_stub_is_stale():
    stub = _stub_names(ast.parse(STUB.read_text()))
    exported = {n for n in dir(_core) if not n.startswith("__")}
    stub = {n: m for n, m in stub.items() if not n.startswith("__")}
    assert exported - set(stub) == set(), "names missing from _core.pyi"
    assert set(stub) - exported == set(), "names in _core.pyi that _core does not export"
    for cls in (n for n in exported if isinstance(getattr(_core, n), type)):
        members = {m for m in vars(getattr(_core, cls)) if not m.startswith("__") and m != "_pybind11_conduit_v1_"}
        missing = members - stub[cls]
        assert missing == set(), f"{cls}: members missing from the stub: {sorted(missing)}"
