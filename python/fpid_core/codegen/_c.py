"""What every generated C file shares: the precision, literals, identifiers, the templates and the two files."""

from __future__ import annotations

import re
import string
import textwrap
from dataclasses import dataclass
from importlib import resources
from typing import Any

import numpy as np

from .. import _checks
from .._version import __version__

PRECISIONS = ("double", "single")

# C99's keywords and the names <math.h> may define as macros or functions a generated name could shadow.
_C_RESERVED = frozenset(
    "auto break case char const continue default do double else enum extern float for goto if inline int long "
    "register restrict return short signed sizeof static struct switch typedef union unsigned void volatile while "
    "_Bool _Complex _Imaginary exp expf pow powf fabs fabsf ldexp ldexpf remainder remainderf sin sinf cos cosf "
    "fmin fminf fmax fmaxf isfinite main".split()
)
_IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


def checked_name(name: object) -> str:
    """``name`` if it can prefix every generated symbol (a C identifier, not reserved), else ValueError."""
    if not isinstance(name, str):
        raise TypeError(f"name must be a string, got {_checks.shown(name)}")
    if not _IDENTIFIER.match(name):
        raise ValueError(f"name must be a C identifier (letters, digits, _; not starting with a digit), got {name!r}")
    # Every generated symbol is NAME_<fixed suffix>, which cannot meet the static fpid_* helpers' names.
    if name in _C_RESERVED or name.startswith("__") or re.match(r"_[A-Z]", name):
        raise ValueError(f"name {name!r} is reserved in C (a keyword, a <math.h> name, or starting with __ or _X)")
    return name


def checked_precision(precision: object) -> str:
    return _checks.choice("precision", precision, PRECISIONS)


@dataclass(frozen=True)
class Real:
    """The floating-point type of one generated file: its C name, literal suffix and <math.h> suffix."""

    precision: str

    @property
    def type(self) -> str:
        return "double" if self.precision == "double" else "float"

    @property
    def fn(self) -> str:
        """Suffix of the <math.h> functions of this type (exp -> expf)."""
        return "" if self.precision == "double" else "f"

    @property
    def exp(self) -> str:
        """The exp gaussmf uses: the core's own (bundled) in double, <math.h> expf in single."""
        return "fpid_exp_nonpositive" if self.precision == "double" else "expf"

    def lit(self, value: float) -> str:
        """An exact C literal of ``value`` rounded to this type (shortest round-trip decimal)."""
        v = float(value)
        with np.errstate(over="ignore"):  # overflow to inf is refused just below
            r = v if self.precision == "double" else float(np.float32(v))
        if not np.isfinite(r):
            raise ValueError(f"the value {v} has no finite {self.type} representation (a C {self.type} constant)")
        # The float's value written as a double is exact, and a decimal that close to a float parses back to it.
        s = repr(r)
        if not any(ch in s for ch in ".e"):
            s += ".0"
        return s + ("" if self.precision == "double" else "f")

    def array(self, values: Any, per_line: int = 4) -> str:
        """The body of an array initializer, ``per_line`` values a line."""
        items = [self.lit(v) for v in np.asarray(values, dtype=float).reshape(-1)]
        lines = [", ".join(items[i : i + per_line]) for i in range(0, len(items), per_line)]
        return ",\n    ".join(lines)

    def exp_note(self) -> str:
        if self.precision == "double":
            return ("gaussmf uses a bundled exp, the core's own, so memberships are the same bits as fpid's; "
                    "sigmf, dsigmf, psigmf and gbellmf use <math.h> exp and pow, the same bits as fpid only with "
                    "the same libm. Bit-identity with fpid also needs IEEE double arithmetic without fused "
                    "multiply-add (gcc: -std=c99 or -ffp-contract=off; x86-64 and most ARM targets).")
        return ("Single precision: every number is a float and exp, pow are <math.h> expf, powf, so results differ "
                "from fpid's double-precision core by rounding (the bound is stated in docs/codegen.md).")


def int_array(values: Any, per_line: int = 16) -> str:
    items = [str(int(v)) for v in np.asarray(values).reshape(-1)]
    lines = [", ".join(items[i : i + per_line]) for i in range(0, len(items), per_line)]
    return ",\n    ".join(lines)


def template_text(name: str) -> str:
    """The text of ``templates/name``, found through the package's resources (so a zipped install works).

    One name per ``joinpath``: Python < 3.11's ``Traversable.joinpath`` (a zip's included) takes one.
    """
    return resources.files(__package__).joinpath("templates").joinpath(name).read_text(encoding="utf-8")


def template(name: str) -> string.Template:
    return string.Template(template_text(name))


def sections(name: str) -> dict[str, str]:
    """The ``/*@@ key */`` sections of a template file (text before the first is its preamble, dropped)."""
    text = template_text(name)
    parts = re.split(r"^/\*@@ (\w+) \*/\n", text, flags=re.M)
    return {parts[i]: parts[i + 1] for i in range(1, len(parts), 2)}


# Names are the user's text. In a comment, "*/" ends it (what follows is compiled), "/*" is a -Wcomment error
# under -Werror, "??" may start a trigraph (-std=c99 reads "??/" as a backslash), and a backslash at a line's end
# splices the next line into a // comment. Each is broken by a space; a backslash, a control character (a newline
# would end a // comment) and anything beyond ASCII are spelled out, so the files stay plain ASCII.
_COMMENT_BREAKS = re.compile(r"\*(?=/)|/(?=\*)|\?(?=\?)")


def comment_text(text: object) -> str:
    """``text`` as it may stand inside any C comment, block or line: see :data:`_COMMENT_BREAKS`."""
    plain = "".join(ch if " " <= ch <= "~" and ch != "\\" else f"<U+{ord(ch):04X}>" for ch in str(text))
    return _COMMENT_BREAKS.sub(lambda m: m.group() + " ", plain)


def comment(lines: list[str]) -> str:
    """Lines of a block comment's body (` * ` prefixed), each made safe by :func:`comment_text`."""
    return "\n".join(f" * {comment_text(ln)}".rstrip() for ln in lines)


def files(name: str, about: list[str], real: Real, declarations: str, body: str) -> dict[str, str]:
    """``{NAME.h: text, NAME.c: text}``."""
    guard = f"{name.upper()}_H"
    h = template("header.h.in").substitute(
        file=f"{name}.h", version=__version__, about=comment(about), exp_note=real.exp_note(), guard=guard,
        declarations=declarations.strip(),
    )
    c = template("source.c.in").substitute(file=f"{name}.c", version=__version__, header=f"{name}.h", body=body.strip() + "\n")
    return {f"{name}.h": _wrap_comment(h), f"{name}.c": c}


def _wrap_comment(text: str) -> str:
    """Wrap the header's long comment lines at 110 columns."""
    out = []
    for ln in text.splitlines():
        if ln.startswith(" * ") and len(ln) > 110:
            out.extend(textwrap.wrap(ln[3:], 107, initial_indent=" * ", subsequent_indent=" * "))
        else:
            out.append(ln)
    return "\n".join(out) + "\n"
