"""A reference page of the C++ library, read from its headers (cpp/include/fpid/**.hpp) without Doxygen.

The headers document themselves in ``//`` comments: a block at the top of each file says what it holds, and a
block above each declaration what that one does. This module keeps exactly that: per header, the file's
comment, then every declaration at namespace scope (types, functions, constants; bodies left out) with the
comment above it. Members inside a class are not listed: the header has them.
"""

from __future__ import annotations

import re
from pathlib import Path

_NAMESPACE = re.compile(r"^\s*(inline\s+)?namespace\b[\w:\s]*\{")
# Implementation namespaces are not the library's interface: their declarations are left out.
_PRIVATE = re.compile(r"namespace\s+(detail|internal|impl)\b")
_MD_SPECIAL = re.compile(r"([\\*_<>\[\]#|$])")


def _code(line: str) -> str:
    """``line`` without its ``//`` comment (a ``//`` inside a string literal is not expected in these headers)."""
    return line.split("//", 1)[0]


def _prose(lines: list[str]) -> str:
    """A comment block as Markdown: prose lines joined into paragraphs, indented tables kept as they are."""
    text = [line.strip()[2:] if line.strip().startswith("//") else line for line in lines]
    text = [t[1:] if t.startswith(" ") else t for t in text]
    if any(t.startswith("  ") for t in text):
        return "```text\n" + "\n".join(text).rstrip() + "\n```"
    paragraphs, current = [], []
    for t in text:
        if t.strip():
            current.append(t.strip())
        elif current:
            paragraphs.append(" ".join(current))
            current = []
    if current:
        paragraphs.append(" ".join(current))
    # Backticks stay code spans; the rest of Markdown's punctuation is literal in these comments.
    parts = [re.split(r"(`[^`]*`)", p) for p in paragraphs]
    return "\n\n".join("".join(s if s.startswith("`") else _MD_SPECIAL.sub(r"\\\1", s) for s in p) for p in parts)


def _end_of_signature(code: str, before: list[str]) -> int | None:
    """Where the declaration ends on this line: the first ``{`` or ``;`` outside parentheses, else None."""
    depth = sum(s.count("(") - s.count(")") for s in before)
    for at, ch in enumerate(code):
        if ch == "(":
            depth += 1
        elif ch == ")":
            depth -= 1
        elif ch in "{;" and depth == 0:
            return at
    return None


def parse_header(text: str) -> tuple[list[str], list[tuple[list[str], str]]]:
    """The file's leading comment and its namespace-scope declarations as ``(comment lines, signature)``."""
    lines = text.splitlines()
    head: list[str] = []
    i = 0
    while i < len(lines) and (lines[i].strip().startswith("//") or not lines[i].strip()):
        head.append(lines[i])
        i += 1
    stack: list[str] = []
    comment: list[str] = []
    decls: list[tuple[list[str], str]] = []
    signature: list[str] | None = None
    for line in lines[i:]:
        stripped = line.strip()
        at_namespace_scope = all(s == "ns" for s in stack) and bool(stack)
        if at_namespace_scope and signature is None:
            if stripped.startswith("//"):
                comment.append(stripped)
                continue
            if not stripped or stripped.startswith("#"):
                comment = []
                continue
            if not _NAMESPACE.match(line) and not stripped.startswith("}"):
                signature = []
        code = _code(line)
        if signature is not None:
            cut = _end_of_signature(code, signature)
            if cut is None:
                signature.append(code.rstrip())
            else:
                signature.append(code[:cut].rstrip() + (";" if code[cut] == ";" else ""))
                decls.append((comment, "\n".join(s for s in signature if s.strip())))
                signature, comment = None, []
        for ch in code:
            if ch == "{":
                stack.append("ns" if _NAMESPACE.match(line) and not _PRIVATE.search(line) else "block")
            elif ch == "}" and stack:
                stack.pop()
    return head, decls


def render_page(include_dir: Path) -> str:
    """The Markdown page for every header under ``include_dir`` (``cpp/include``)."""
    out = [
        "# C++ library: the headers",
        "",
        "The C++17 library under `cpp/include/fpid/` is the core `fpid_core` binds, and installs on its own as a "
        "CMake package (`find_package(fpid)`; `cpp/README.md` and `cpp/examples/` in the repository). This page "
        "is generated from the headers' own comments by `docs/_ext/fpid_cpppage.py` at every build: for each "
        "header, what the file says it holds, then its declarations at namespace scope with the comment above "
        "each. Class members are in the headers.",
        "",
    ]
    for path in sorted(include_dir.rglob("*.hpp")):
        rel = path.relative_to(include_dir).as_posix()
        head, decls = parse_header(path.read_text(encoding="utf-8"))
        out += [f"## `{rel}`", ""]
        if any(line.strip() for line in head):
            out += [_prose([line for line in head if line.strip()]), ""]
        for comment, signature in decls:
            out += ["```cpp", signature, "```", ""]
            if comment:
                out += [_prose(comment), ""]
    return "\n".join(out).rstrip() + "\n"
