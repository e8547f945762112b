"""The ``.fistree`` file: a :class:`~fpid_core.fuzzy.FISTree` as text (docs/fis_trees.md).

A line-oriented file in the manner of MATLAB's ``.fis``; ``#`` and ``%`` start comment lines::

    [Tree]
    Name='tipper_tree'

    [Connections]
    food/rating -> tip/food

    [Inputs]
    food/quality

    [Outputs]
    tip/tip

    [Member 'food']
    Format=fis
    Begin
    ... the text of a .fis (or .fll, .fcl) file ...
    End

    [Member 'tip']
    File='tip.fis'

``[Inputs]`` and ``[Outputs]`` are optional. ``[Inputs]``, when present, must list exactly the member inputs no
connection feeds, in MATLAB's order (member by member, each member's in its own order): a member input fed by
nothing and not listed is refused (an unconnected input), as is a listed one a connection feeds. Without
``[Outputs]`` the tree's outputs are the member outputs no connection reads. A member's system is embedded between
``Begin`` and ``End`` in the format ``Format`` names (fis, fll or fcl), or read from ``File``, a path relative to
the tree file, by its extension (:func:`~fpid_core.fuzzy.read_system`); it takes the member's name. Every error
names the file, the line and the member, connection or variable at fault.
"""

from __future__ import annotations

import os
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .. import _io
from .fcl import loads_fcl
from .fis import FIS
from .fis_io import FisParseError, dumps_fis, loads_fis
from .fll import dumps_fll, loads_fll
from .formats import dropped_settings, matlab_refusal, read_system
from .tree import FISTree, renamed, split_port
from .type2 import Type2FIS

__all__ = ["FisTreeParseError", "dumps_fistree", "loads_fistree", "read_fistree", "write_fistree"]

_LOADS: dict[str, Callable[[str], Any]] = {"fis": loads_fis, "fll": loads_fll, "fcl": loads_fcl}
_SECTIONS = ("Tree", "Connections", "Inputs", "Outputs", "Member")
_MEMBER = re.compile(r"\[Member\s+'([^']*)'\]$")
_KEY = re.compile(r"(\w+)\s*=\s*(.*)$")


class FisTreeParseError(FisParseError):
    """A malformed ``.fistree`` file, or a tree it describes that cannot be built; the message names the line.

    Attributes are those of :class:`~fpid_core.fuzzy.FisParseError` (``message``, ``line``, ``source``).
    """


@dataclass
class _Member:
    name: str
    line: int
    format: str | None = None
    file: str | None = None
    text: list[str] = field(default_factory=list)
    text_line: int = 0  # the line of Begin: the embedded text starts on the next


@dataclass
class _Parsed:
    name: str = "fistree"
    connections: list[tuple[str, str, int]] = field(default_factory=list)
    inputs: list[tuple[str, int]] | None = None
    outputs: list[tuple[str, int]] | None = None
    members: list[_Member] = field(default_factory=list)


def _quoted(value: str, line: int, source: str | None) -> str:
    v = value.strip()
    if len(v) >= 2 and v[0] == v[-1] == "'":
        return v[1:-1]
    raise FisTreeParseError(f"expected a quoted value ('...'), got {value.strip()!r}", line, source)


def _parse(text: str, source: str | None) -> _Parsed:
    r = _Reader(text.splitlines(), source)
    while r.k < len(r.lines):
        n, s = r.k + 1, r.lines[r.k].strip()
        r.k += 1
        if not s or s[0] in "#%":
            continue
        if s.startswith("["):
            r.header(s, n)
        elif r.section is None:
            raise FisTreeParseError(f"{s!r} is outside any section (the file starts with [Tree])", n, source)
        else:
            _SECTION_LINE[r.section](r, s, n)
    return r.out


@dataclass
class _Reader:
    """The file's lines, the next one to read (``k``), and the section and member being read."""

    lines: list[str]
    source: str | None
    out: _Parsed = field(default_factory=_Parsed)
    k: int = 0
    section: str | None = None
    member: _Member | None = None
    seen: set[str] = field(default_factory=set)

    def error(self, message: str, line: int) -> FisTreeParseError:
        return FisTreeParseError(message, line, self.source)

    def header(self, s: str, n: int) -> None:
        m = _MEMBER.match(s)
        if m:
            name = m.group(1)
            if not name or "/" in name:
                raise self.error(f"member name {name!r}: must be non-empty and hold no '/'", n)
            first = next((x.line for x in self.out.members if x.name == name), None)
            if first is not None:
                raise self.error(f"member {name!r} is defined twice (first on line {first})", n)
            self.section, self.member = "Member", _Member(name, n)
            self.out.members.append(self.member)
            return
        name = s[1:-1] if s.endswith("]") else s
        if name not in _SECTIONS or name == "Member":
            raise self.error(f"unknown section {s!r}; expected [Tree], [Connections], [Inputs], [Outputs] or "
                             "[Member 'name']", n)
        if name in self.seen:
            raise self.error(f"section [{name}] appears twice", n)
        self.seen.add(name)
        self.section, self.member = name, None
        if name == "Inputs":
            self.out.inputs = []
        elif name == "Outputs":
            self.out.outputs = []


def _tree_line(r: _Reader, s: str, n: int) -> None:
    m = _KEY.match(s)
    if not m or m.group(1) not in ("Name", "Version"):
        raise r.error(f"[Tree] holds Name= and Version=; got {s!r}", n)
    if m.group(1) == "Name":
        r.out.name = _quoted(m.group(2), n, r.source)
    elif m.group(2).strip() != "1":
        raise r.error(f"Version {m.group(2).strip()!r} is not one this reader knows (1)", n)


def _connection_line(r: _Reader, s: str, n: int) -> None:
    parts = s.split("->")
    if len(parts) != 2:
        raise r.error(f"a connection is 'member/output -> member/input'; got {s!r}", n)
    a, b = (p.strip() for p in parts)
    for port in (a, b):
        try:
            split_port(port, "connection")
        except ValueError:
            raise r.error(f"{port!r} is not of the form member/variable", n) from None
    r.out.connections.append((a, b, n))


def _port_line(r: _Reader, s: str, n: int) -> None:
    section = str(r.section)
    try:
        split_port(s, section)
    except ValueError:
        raise r.error(f"[{section}]: {s!r} is not of the form member/variable", n) from None
    target = r.out.inputs if section == "Inputs" else r.out.outputs
    assert target is not None
    target.append((s, n))


def _member_line(r: _Reader, s: str, n: int) -> None:
    member = r.member
    assert member is not None
    if s == "Begin":
        if member.format is None:
            raise r.error(f"member {member.name!r}: Format= (fis, fll or fcl) comes before Begin", n)
        if member.file is not None or member.text_line:
            raise r.error(f"member {member.name!r}: a member is embedded once, or read from File", n)
        member.text_line = n
        while r.k < len(r.lines) and r.lines[r.k].strip() != "End":
            member.text.append(r.lines[r.k])
            r.k += 1
        if r.k == len(r.lines):
            raise r.error(f"member {member.name!r}: Begin without End", n)
        r.k += 1
        return
    m = _KEY.match(s)
    if not m or m.group(1) not in ("Format", "File"):
        raise r.error(f"member {member.name!r}: expected Format=, File= or Begin; got {s!r}", n)
    if m.group(1) == "Format":
        fmt = m.group(2).strip().lower()
        if fmt not in _LOADS:
            raise r.error(f"member {member.name!r}: Format must be fis, fll or fcl; got {fmt!r}", n)
        member.format = fmt
    else:
        if member.text_line:
            raise r.error(f"member {member.name!r}: a member is embedded once, or read from File", n)
        member.file = _quoted(m.group(2), n, r.source)


_SECTION_LINE: dict[str, Callable[[_Reader, str, int], None]] = {
    "Tree": _tree_line, "Connections": _connection_line, "Inputs": _port_line, "Outputs": _port_line,
    "Member": _member_line}


def _system(m: _Member, base: Path | None, source: str | None) -> FIS | Type2FIS:
    if m.file is not None:
        if base is None:
            raise FisTreeParseError(f"member {m.name!r}: File= needs the tree read from a file (a path relative to it)",
                                    m.line, source)
        path = base / m.file
        if not path.is_file():
            raise FisTreeParseError(f"member {m.name!r}: no such file {os.fspath(path)!r}", m.line, source)
        system = read_system(path)  # its errors name that file and line
    elif m.text_line:
        assert m.format is not None
        try:
            system = _LOADS[m.format]("\n".join(m.text) + "\n")
        except FisParseError as e:
            line = None if e.line is None else m.text_line + e.line
            raise FisTreeParseError(f"member {m.name!r}: {e.message}", line, source) from None
    else:
        raise FisTreeParseError(f"member {m.name!r}: neither embedded (Format=, Begin ... End) nor File=",
                                m.line, source)
    return system if system.name == m.name else renamed(system, m.name)


def _build(p: _Parsed, base: Path | None, source: str | None) -> FISTree:
    if not p.members:
        raise FisTreeParseError("the file defines no [Member 'name']", None, source)
    members = [_system(m, base, source) for m in p.members]
    by_name = {m.name: m.line for m in p.members}
    # Which line a message of FISTree means: the connection, output or member it names.
    def line_of(message: str) -> int | None:
        m = re.match(r"connection (\d+)", message) or re.search(r"\(connection (\d+)\)", message)
        if m and int(m.group(1)) <= len(p.connections):
            return p.connections[int(m.group(1)) - 1][2]
        m = re.match(r"outputs\[(\d+)\]", message)
        if m and p.outputs is not None:
            return p.outputs[int(m.group(1))][1]
        m = re.match(r"members\[(\d+)\]", message)
        if m:
            return p.members[int(m.group(1))].line
        m = re.match(r"member '([^']*)'", message)
        return by_name.get(m.group(1)) if m else None

    outputs = None if p.outputs is None else [o for o, _ in p.outputs]
    try:
        tree = FISTree(members, [(a, b) for a, b, _ in p.connections], outputs, p.name)
    except ValueError as e:
        raise FisTreeParseError(str(e), line_of(str(e)), source) from None
    if p.inputs is not None:
        listed = [i for i, _ in p.inputs]
        fed = {b: n for _, b, n in p.connections}
        for text, n in p.inputs:
            member, variable = split_port(text, "input")
            if member not in by_name:
                raise FisTreeParseError(f"[Inputs]: no member named {member!r}", n, source)
            if text in fed:
                raise FisTreeParseError(f"[Inputs]: {text!r} is fed by the connection on line {fed[text]}, so it is "
                                        "not an input of the tree", n, source)
            if text not in tree.inputs:
                raise FisTreeParseError(f"[Inputs]: member {member!r} has no input {variable!r}", n, source)
        for text in tree.inputs:
            if text not in listed:
                member = text.split("/", 1)[0]
                raise FisTreeParseError(f"unconnected input: {text!r} (of member {member!r}) is fed by no connection "
                                        "and not listed in [Inputs]", by_name[member], source)
        if listed != list(tree.inputs):
            first = p.inputs[0][1]
            raise FisTreeParseError(f"[Inputs] lists the tree's inputs as {', '.join(listed)}; their order is "
                                    f"{', '.join(tree.inputs)} (member by member, MATLAB's)", first, source)
    return tree


def loads_fistree(text: str) -> FISTree:
    """A :class:`FISTree` from the text of a ``.fistree`` file (every member embedded: ``File=`` needs
    :func:`read_fistree`).

    Raises
    ------
    FisTreeParseError
        Naming the line and the member, connection or variable at fault.
    """
    return _build(_parse(text, None), None, None)


def read_fistree(path: str | os.PathLike) -> FISTree:
    """Read a ``.fistree`` file; ``File=`` members are read relative to it.

    Raises
    ------
    FisTreeParseError
        Naming the file, the line and the member, connection or variable at fault (a member's own file's errors
        name that file).
    """
    p = Path(os.fspath(path))
    text = _io.read_regular(p, "FIS tree file", "fis_bytes").decode("utf-8")
    return _build(_parse(text, os.fspath(p)), p.parent, os.fspath(p))


def _member_text(m: FIS | Type2FIS) -> tuple[str, str]:
    """The format and text a member is embedded in: .fis when it holds the system, else .fll if that does."""
    if matlab_refusal(m) is None and not dropped_settings(m, "fis"):
        return "fis", dumps_fis(m)
    if isinstance(m, Type2FIS):  # only a .fis holds a type-2 system
        raise ValueError(f"member {m.name!r}: a .fis cannot hold it exactly "
                         f"({matlab_refusal(m) or '; '.join(dropped_settings(m, 'fis'))})")
    text = dumps_fll(m)
    if not dropped_settings(m, "fll") and loads_fll(text) == m:
        return "fll", text
    raise ValueError(f"member {m.name!r}: neither a .fis nor a .fll holds it exactly "
                     f"({matlab_refusal(m) or '; '.join(dropped_settings(m, 'fis'))})")


def dumps_fistree(tree: FISTree) -> str:
    """The text of a ``.fistree`` file describing ``tree``, every member embedded (as ``.fis``, or ``.fll`` where
    a ``.fis`` cannot hold the member); reading it back gives an equal tree.

    Raises
    ------
    ValueError
        If a member cannot be written exactly in either format, naming it.
    """
    if not isinstance(tree, FISTree):
        raise TypeError(f"tree must be a FISTree, got {type(tree).__name__}")
    if "'" in tree.name or "\n" in tree.name:
        raise ValueError(f"tree name {tree.name!r}: a quote or a line break cannot be written")
    lines = ["# A FIS tree (fpid; the format: docs/fis_trees.md)", "[Tree]", "Version=1", f"Name='{tree.name}'", "",
             "[Connections]"]
    lines += [f"{a} -> {b}" for a, b in tree.connections]
    lines += ["", "[Inputs]", *tree.inputs, ""]
    if tree.outputs_listed:
        lines += ["[Outputs]", *tree.outputs, ""]
    for m in tree.members:
        fmt, text = _member_text(m)
        if any(ln.strip() == "End" for ln in text.splitlines()):
            raise ValueError(f"member {m.name!r}: its text holds a line 'End', which would end the embedding")
        lines += [f"[Member '{m.name}']", f"Format={fmt}", "Begin", text.rstrip("\n"), "End", ""]
    return "\n".join(lines)


def write_fistree(tree: FISTree, path: str | os.PathLike) -> Path:
    """Write ``tree`` to a ``.fistree`` file atomically (:func:`dumps_fistree`); returns the path."""
    return _io.atomic_write_text(path, dumps_fistree(tree))
