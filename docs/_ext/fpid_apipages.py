"""The API reference's pages, written from each public module's ``__all__`` before Sphinx reads the sources.

One page per public module: its docstring, then its classes and functions in autosummary tables (one stub page
per object, written by autosummary) and its constants as ``py:data`` entries with their ``#:`` comment, or
their value where the source has none. Writing the lists from ``__all__`` keeps the reference complete by
construction; :func:`missing_entries` checks a page against ``__all__`` independently of how it was written
(tests/test_docs_site.py), and :func:`undocumented` names the public classes, functions and modules that have
no docstring, which the build reports as warnings (errors under ``-W``).
"""

from __future__ import annotations

import importlib
import inspect
import pprint
import re
import shutil
import sys
from pathlib import Path
from types import ModuleType

#: The package and its public subpackages, in the order the reference lists them (the data flow's order).
PUBLIC_MODULES = (
    "fpid_core",
    "fpid_core.fuzzy",
    "fpid_core.trajectories",
    "fpid_core.plant",
    "fpid_core.control",
    "fpid_core.rollout",
    "fpid_core.optimize",
    "fpid_core.tuning",
    "fpid_core.tuning.recipes",
    "fpid_core.paper",
    "fpid_core.study",
    "fpid_core.report",
    "fpid_core.plotting",
    "fpid_core.codegen",
)

_VALUE_LINES = 12


def _kind(obj: object) -> str:
    if inspect.ismodule(obj):
        return "module"
    if inspect.isclass(obj):
        return "class"
    if callable(obj):
        return "function"
    return "data"


def public_names(modname: str) -> list[str]:
    """``__all__`` of ``modname``, which every public module of fpid declares."""
    module = importlib.import_module(modname)
    names = getattr(module, "__all__", None)
    if names is None:
        raise ValueError(f"{modname} has no __all__: the API reference lists public names from it")
    return list(names)


def _attribute_doc(module: ModuleType, name: str, obj: object) -> str:
    """The ``#:`` comment above ``name`` in the module that defines it (a package re-exports it)."""
    from sphinx.pycode import ModuleAnalyzer
    from sphinx.errors import PycodeError

    base = module.__name__
    # Only modules the package already imported: importing more could run deprecated shims or optional engines.
    candidates = [base] + sorted(m for m in sys.modules if m.startswith(base + "."))
    for candidate in candidates:
        if getattr(sys.modules[candidate], name, None) is not obj:
            continue
        try:
            docs = ModuleAnalyzer.for_module(candidate).find_attr_docs()
        except PycodeError:
            continue
        lines = docs.get(("", name))
        if lines:
            return "\n".join(lines).strip()
    return ""


def _value(obj: object) -> str:
    if type(obj).__name__ == "mappingproxy":
        obj = dict(obj)  # type: ignore[call-overload]
    text = pprint.pformat(obj, width=100, compact=True, sort_dicts=False).splitlines()
    if len(text) > _VALUE_LINES:
        text = text[:_VALUE_LINES] + ["..."]
    return "\n".join(text)


def _indent(text: str, by: str = "   ") -> str:
    return "\n".join(by + line if line else "" for line in text.splitlines())


def _title(text: str, under: str) -> list[str]:
    return [text, under * len(text), ""]


def home_of(modname: str, name: str) -> str | None:
    """The public subpackage whose page documents ``modname.name`` when ``modname`` re-exports it, else None.

    Only ``fpid_core`` re-exports: its classes and functions from the subpackages are documented once, there
    (two full entries of one class would claim the same canonical name).
    """
    if modname != PUBLIC_MODULES[0]:
        return None
    obj = getattr(importlib.import_module(modname), name)
    if _kind(obj) not in ("class", "function"):
        return None
    for other in PUBLIC_MODULES[1:]:
        if name in public_names(other) and getattr(importlib.import_module(other), name) is obj:
            return other
    return None


def _summary(obj: object) -> str:
    """The docstring's first paragraph, on one line."""
    paragraph = (inspect.getdoc(obj) or "").split("\n\n", 1)[0]
    text = " ".join(line.strip() for line in paragraph.splitlines())
    return text[:-1] if text.endswith("::") else text


def render_module_page(modname: str) -> str:
    """The reST page of one public module (autosummary tables, constants, links to modules)."""
    module = importlib.import_module(modname)
    groups: dict[str, list[str]] = {"class": [], "function": [], "data": [], "module": [], "alias": []}
    for name in public_names(modname):
        groups["alias" if home_of(modname, name) else _kind(getattr(module, name))].append(name)
    lines = [f".. _api-{modname}:", ""] + _title(f"``{modname}``", "=")
    lines += [f".. automodule:: {modname}", "", f".. currentmodule:: {modname}", ""]
    for kind, heading in (("class", "Classes"), ("function", "Functions")):
        if groups[kind]:
            lines += _title(heading, "-")
            lines += [".. autosummary::", "   :toctree: stubs", "   :nosignatures:", ""]
            lines += [f"   {name}" for name in groups[kind]] + [""]
    if groups["alias"]:
        lines += _title("From the subpackages", "-")
        lines += ["Documented on their subpackage's page; ``fpid_core.NAME`` is the same object.", ""]
        for name in groups["alias"]:
            obj = getattr(module, name)
            home = home_of(modname, name)
            directive = "py:class" if inspect.isclass(obj) else "py:function"
            lines += [f".. {directive}:: {name}", "", _indent(_summary(obj)), "",
                      f"   Documented as :py:obj:`{home}.{name}`.", ""]
    if groups["module"]:
        lines += _title("Modules", "-")
        for name in groups["module"]:
            target = getattr(module, name).__name__
            lines += [f"- ``{name}``: :mod:`{target}` (:ref:`its page <api-{target}>`)"]
        lines += [""]
    if groups["data"]:
        lines += _title("Constants", "-")
        for name in groups["data"]:
            obj = getattr(module, name)
            lines += [f".. py:data:: {name}", f"   :type: {type(obj).__name__}", ""]
            doc = _attribute_doc(module, name, obj)
            if doc:
                lines += [_indent(doc), ""]
            lines += ["   Value::", "", _indent(_value(obj), "      "), ""]
    return "\n".join(lines).rstrip() + "\n"


_AUTOSUMMARY = re.compile(r"^\.\. autosummary::\n((?:   .*\n|\n)*)", re.M)
_DIRECTIVE = re.compile(r"^\.\. py:(?:data|class|function):: (\w+)", re.M)
_MODULE_ITEM = re.compile(r"^- ``(\w+)``: :mod:`", re.M)


def page_entries(page: str) -> set[str]:
    """Every name a module page gives an entry: autosummary rows, ``py:`` directives and module links."""
    names: set[str] = set()
    for block in _AUTOSUMMARY.finditer(page):
        for line in block.group(1).splitlines():
            line = line.strip()
            if line and not line.startswith(":"):
                names.add(line)
    names.update(_DIRECTIVE.findall(page))
    names.update(_MODULE_ITEM.findall(page))
    return names


def missing_entries(modname: str, page: str) -> list[str]:
    """Names in ``modname.__all__`` that ``page`` gives no entry (an empty list when it is complete)."""
    have = page_entries(page)
    return [name for name in public_names(modname) if name not in have]


def undocumented(modname: str) -> list[str]:
    """Public classes, functions and modules of ``modname`` without a docstring."""
    module = importlib.import_module(modname)
    return [
        f"{modname}.{name}"
        for name in public_names(modname)
        if _kind(getattr(module, name)) != "data" and not inspect.getdoc(getattr(module, name))
    ]


def render_index() -> str:
    """The table of contents of the generated pages."""
    lines = _title("Python API", "=")
    lines += [
        "Every public name: ``fpid_core``'s own (what ``import fpid_core`` gives) and each public subpackage's"
        " ``__all__``. A name ``fpid_core`` re-exports is listed on both pages.",
        "",
        ".. toctree::",
        "   :maxdepth: 1",
        "",
    ]
    lines += [f"   {modname}" for modname in PUBLIC_MODULES] + [""]
    return "\n".join(lines)


def _write(path: Path, text: str) -> None:
    # An unchanged page keeps its mtime, so an incremental build does not reread it.
    if not path.exists() or path.read_text(encoding="utf-8") != text:
        path.write_text(text, encoding="utf-8")


def write_pages(outdir: Path) -> list[str]:
    """Write the index and every module page into ``outdir``; returns the problems found (undocumented, missing)."""
    outdir.mkdir(parents=True, exist_ok=True)
    # autosummary writes the stubs afresh; one left from a name no longer public would stay a page.
    shutil.rmtree(outdir / "stubs", ignore_errors=True)
    problems: list[str] = []
    _write(outdir / "index.rst", render_index())
    for modname in PUBLIC_MODULES:
        page = render_module_page(modname)
        problems += [f"{name}: public but has no docstring" for name in undocumented(modname)]
        problems += [f"{modname}.{name}: in __all__ but not on its API page" for name in missing_entries(modname, page)]
        _write(outdir / f"{modname}.rst", page)
    return problems


def class_aliases() -> dict[str, str]:
    """Short class names to their reference entries, for numpydoc's type cross-links (``FIS`` -> fuzzy's)."""
    aliases: dict[str, str] = {}
    # Subpackages first: a class's entry there is its home; fpid_core's re-export is the alias.
    for modname in PUBLIC_MODULES[1:] + PUBLIC_MODULES[:1]:
        module = importlib.import_module(modname)
        for name in public_names(modname):
            if inspect.isclass(getattr(module, name)):
                aliases.setdefault(name, f"{modname}.{name}")
    return aliases
