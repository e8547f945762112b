"""A FIS tree as C: one static evaluation function per member (codegen/fis.py's exact form) and the wiring, a public
``NAME_eval`` that runs the members in the tree's evaluation order and copies each output to the inputs it feeds,
as the core's tree does (cpp/src/fuzzy/tree.cpp)."""

from __future__ import annotations

from ..fuzzy import FIS
from ..fuzzy.tree import FISTree
from . import _c
from .fis import FisSettings, chunk, describe, support


def _member_prefix(name: str, k: int) -> str:
    return f"{name}_m{k}"


def export_tree_sources(tree: FISTree, name: str, precision: str = "double", samples: int = 101,
                        sampling: str = "linspace") -> dict[str, str]:
    """``{NAME.h: text, NAME.c: text}`` for ``tree`` (see :func:`fpid_core.codegen.export_fis`).

    Raises
    ------
    ValueError
        Naming the member and the feature, if a member has one the exact C form does not generate.
    """
    if not isinstance(tree, FISTree):
        raise TypeError(f"tree must be a FISTree, got {type(tree).__name__}")
    name = _c.checked_name(name)
    real = _c.Real(_c.checked_precision(precision))
    settings = FisSettings(samples, sampling)
    R = real.type
    about = [f"FIS tree '{tree.name}': members {', '.join(tree.order)} (evaluation order); inputs "
             f"{', '.join(tree.inputs)}; outputs {', '.join(tree.outputs)}; connections "
             + (", ".join(f"{a} -> {b}" for a, b in tree.connections) or "none") + "."]
    code, used = [], set()
    for k, m in enumerate(tree.members):
        if not isinstance(m, FIS):
            raise ValueError(f"FIS tree '{tree.name}', member {m.name!r}: C code generation does not support "
                             f"interval type-2 systems ({type(m).__name__})")
        try:
            text, u = chunk(m, _member_prefix(name, k), real, settings, public=False)
        except ValueError as e:
            raise ValueError(f"FIS tree '{tree.name}', member {m.name!r}: {e}") from None
        code.append(f"/* member {k}: {_c.comment_text(m.name)} */\n{text}")
        used |= u
        about += [f"Member {k} ({m.name}): " + line for line in describe(m, settings)]

    # Each member's inputs come from the tree's inputs or from an output of a member evaluated before it.
    source: dict[tuple[int, int], str] = {}
    for j, (pm, pv) in enumerate(tree.input_ports):
        source[(pm, pv)] = f"in[{j}]"
    for fm, fv, tm, tv in tree.wires:
        source[(tm, tv)] = f"y{fm}[{fv}]"
    body = [f"{R} x{k}[{m.n_inputs}], y{k}[{m.n_outputs}];" for k, m in enumerate(tree.members)]
    body.append("int no_fire = 0;")
    index = {m.name: k for k, m in enumerate(tree.members)}
    for k in (index[n] for n in tree.order):
        for v in range(tree.members[k].n_inputs):
            body.append(f"x{k}[{v}] = {source[(k, v)]};")
        body.append(f"no_fire += {_member_prefix(name, k)}_eval(x{k}, y{k});")
    for j, (pm, pv) in enumerate(tree.output_ports):
        body.append(f"out[{j}] = y{pm}[{pv}];")
    body.append("return no_fire;")
    n_in, n_out = tree.n_inputs, tree.n_outputs
    fn = (f"int {name}_eval(const {R} in[{n_in}], {R} out[{n_out}])\n{{\n"
          + "\n".join("    " + ln for ln in body) + "\n}\n")
    decls = f"""#define {name.upper()}_N_IN {n_in}
#define {name.upper()}_N_OUT {n_out}

/* One evaluation of the tree: in[{n_in}] in the units of its inputs ({_c.comment_text(", ".join(tree.inputs))}), out[{n_out}] of
 * its outputs ({_c.comment_text(", ".join(tree.outputs))}). Returns the number of member outputs for which no rule
 * fired (they hold their no-fire values), 0 otherwise. Reentrant: no state. */
int {name}_eval(const {R} in[{name.upper()}_N_IN], {R} out[{name.upper()}_N_OUT]);"""
    return _c.files(name, about, real, decls, support(used, real) + "\n" + "\n".join(code) + "\n" + fn)
