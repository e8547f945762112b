"""A fuzzy inference system as C: tables of the system and one evaluation function, as fpid's engine evaluates it.

The generated code follows the engine's arithmetic step by step (cpp/src/fuzzy/compile.cpp and inference.cpp):
memberships in the order of the inputs' sets, NOT as ``1 - mu``, rules folded left to right with padding by a
neutral 1 (AND) or 0 (OR), max aggregation term by term at the strongest rule that concludes the term, sum and
probor aggregation rule by rule, the centroid's sums in eight interleaved lanes reduced in the engine's fixed
order, and the same fall-backs (no rule fired, an overflowing moment). The consequent sets are tabulated on the
output samples at export time by the core itself, so the tables are the engine's bits.
"""

from __future__ import annotations

import string
from dataclasses import dataclass

import numpy as np

from .. import _core
from ..fuzzy import FIS
from ..fuzzy.fis import FUZZYLITE_DEFUZZ, SAMPLINGS, own_output_settings
from ..fuzzy.membership import MF_KINDS
from ..fuzzy.type2 import refuse_type2
from .._checks import choice, integer
from . import _c

@dataclass(frozen=True)
class FisSettings:
    """How the engine samples the output (the engine's options that are not part of the system)."""

    samples: int = 101
    sampling: str = "linspace"

    def __post_init__(self) -> None:
        object.__setattr__(self, "samples", integer("samples", self.samples, 2))
        choice("sampling", self.sampling, SAMPLINGS)


_SAMPLING_WORDS = {"linspace": " (MATLAB: endpoints included).", "midpoint": " (cell midpoints, fuzzylite).",
                   "stepped": " (cell starts by a running sum of the step, jFuzzyLogic)."}


def describe(fis: FIS, settings: FisSettings) -> list[str]:
    """Header lines naming the system and every setting the generated code was built with."""
    ins = ", ".join(f"{v.name} [{v.range[0]:g}, {v.range[1]:g}] ({len(v.mfs)} sets)" for v in fis.inputs)
    outs = ", ".join(f"{v.name} [{v.range[0]:g}, {v.range[1]:g}] ({len(v.mfs)} sets)" for v in fis.outputs)
    lines = [f"FIS '{fis.name}': {fis.type}, {len(fis.rules)} rules; inputs {ins}; outputs {outs}.",
             f"and {fis.and_method}, or {fis.or_method}, "
             + (f"implication {fis.imp_method}, aggregation {fis.agg_method}, " if fis.type == "mamdani" else "")
             + f"defuzzification {', '.join(dict.fromkeys(fis.output_defuzz)) or fis.defuzz}; inputs {'clamped to their ranges' if fis.clamp_inputs else 'not clamped'}; "
             + ("no rule fired: the middle of the output range (MATLAB)" if fis.no_fire_value is None
                else f"no rule fired: {fis.no_fire_value!r}") + "."]
    if fis.type == "mamdani":
        own = ", ".join(f"'{v.name}' {v.samples}" for v in fis.outputs if v.samples is not None)
        lines.append(f"Output sampling: {settings.samples} {settings.sampling} samples"
                     + (f" (outputs of their own: {own})" if own else "") + _SAMPLING_WORDS[settings.sampling])
    return lines


def _decl(ctype: str, name: str, dims: str, body: str, n: int) -> str:
    # C has no empty arrays: an empty table gets one unused element.
    if n == 0:
        rest = dims[dims.index("]") + 1 :]
        body, dims = ("{0}" if rest else "0"), "[1]" + rest
    return f"static const {ctype} {name}{dims} = {{\n    {body}\n}};\n"


class _Compiled:
    """The engine's flat tables (compile.cpp), rebuilt in Python from the FIS."""

    def __init__(self, fis: FIS, settings: FisSettings) -> None:
        fis.validate()
        self.fis, self.settings = fis, settings
        self.n_in, self.n_out = fis.n_inputs, fis.n_outputs
        self.mf_offset = np.cumsum([0] + [len(v.mfs) for v in fis.inputs])[:-1].tolist()
        self.n_base = sum(len(v.mfs) for v in fis.inputs)
        self.any_not = any(a < 0 for r in fis.rules for a in r.antecedent)
        self.arity = max([1] + [sum(a != 0 for a in r.antecedent) for r in fis.rules])
        self.one = 2 * self.n_base if self.any_not else self.n_base
        self.zero = self.one + 1
        self.n_mu = self.zero + 1
        self.rule_idx: list[int] = []
        for rule in fis.rules:
            used = 0
            for i, a in enumerate(rule.antecedent):
                if a == 0:
                    continue
                flat = self.mf_offset[i] + abs(a) - 1
                self.rule_idx.append(flat if a > 0 else flat + self.n_base)
                used += 1
            self.rule_idx += [self.zero if rule.connective == "or" else self.one] * (self.arity - used)
        self.rule_or = [r.connective == "or" for r in fis.rules]
        self.rule_w = [r.weight for r in fis.rules]
        # Consequent terms: one per distinct (output, signed set), numbered here output by output (the engine
        # numbers them in order of appearance; max aggregation is order-free and sums go rule by rule).
        self.terms: list[tuple[int, int]] = []
        self.out_term_begin = [0]
        self.term_rules: list[list[int]] = []
        self.pairs: list[list[tuple[int, int]]] = []  # [output]: (rule, term) in rule order
        for o in range(self.n_out):
            ids: dict[int, int] = {}
            pairs: list[tuple[int, int]] = []
            for r, rule in enumerate(fis.rules):
                c = int(rule.consequent[o])  # a plain index: chunk() refuses hedged codes first
                if c == 0:
                    continue
                if c not in ids:
                    ids[c] = len(self.terms)
                    self.terms.append((o, c))
                    self.term_rules.append([])
                self.term_rules[ids[c]].append(r)
                pairs.append((r, ids[c]))
            self.pairs.append(pairs)
            self.out_term_begin.append(len(self.terms))
        self.no_fire = [fis.no_fire_value if fis.no_fire_value is not None else 0.5 * v.range[0] + 0.5 * v.range[1]
                        for v in fis.outputs]
        if fis.type == "mamdani":
            # The engine's own sample points and set values, so the tables are its bits.
            tr = fis.trace([0.5 * (v.range[0] + v.range[1]) for v in fis.inputs], settings.samples, settings.sampling)
            self.grid = [np.asarray(p, dtype=float) for p in tr.sample_points]
            table = []
            for o, c in self.terms:
                mf = fis.outputs[o].mfs[abs(c) - 1]
                m = np.asarray(_core.membership(mf._to_core(), self.grid[o]), dtype=float)
                table.append(1.0 - m if c < 0 else m)
            self.table = np.array(table).reshape(len(self.terms), settings.samples)


def unsupported(fis: FIS) -> str | None:
    """The first feature of ``fis`` the exact C form does not generate, named, or None."""
    if "jfl_cogs" in fis.output_defuzz:
        return "jfl_cogs (jFuzzyLogic's COGS, each term accumulated before the average)"
    locked = [v.name for v in fis.outputs if v.lock_previous]
    if locked:
        return (f"lock-previous on output {', '.join(repr(n) for n in locked)} (a stateful output: the generated "
                "function evaluates each call on its own)")
    own = own_output_settings(fis)
    if own:
        return f"outputs with their own defuzzification or samples ({', '.join(own)})"
    if fis.type == "sugeno":
        for v in fis.outputs:
            if v.mfs[0].type not in ("constant", "linear", "functionmf"):
                return f"the Tsukamoto output '{v.name}' (its sets '{v.mfs[0].name}' {v.mfs[0].type}, ...)"
    for what, name, known in (("AND", fis.and_method, ("min", "prod")), ("OR", fis.or_method, ("max", "probor")),
                              ("implication", fis.imp_method, ("min", "prod")),
                              ("aggregation", fis.agg_method, ("max", "sum", "probor"))):
        if name not in known and (what in ("AND", "OR") or fis.type == "mamdani"):
            return f"the {what} operator '{name}' (the exact C form has {', '.join(known)})"
    for v in fis.inputs + fis.outputs:
        for mf in v.mfs:
            if mf.type == "functionmf":
                return f"fuzzylite's Function term '{mf.name}' of '{v.name}' ({mf.expression!r})"
    for r, rule in enumerate(fis.rules):
        if rule.expression is not None:
            return (f"rule {r + 1}'s antecedent expression (and / or mixed, not (...), a variable named twice or "
                    "an output: the exact form fires flat rules only)")
        if rule.hedged:
            return f"the hedge in rule {r + 1} ({rule.antecedent}, {rule.consequent})"
        if fis.type == "sugeno" and any(c < 0 for c in rule.consequent):
            return f"NOT on a Sugeno consequent (rule {r + 1})"
    return None


def chunk(fis: FIS, prefix: str, real: _c.Real, settings: FisSettings, public: bool) -> tuple[str, set[str]]:
    """C source of the tables and of ``int PREFIX_eval(const R in[], R out[])`` (static unless ``public``).

    Returns the source and the names of the membership sections it uses.
    """
    missing = unsupported(fis)
    if missing is not None:
        raise ValueError(f"FIS '{fis.name}': the C export does not generate {missing}; form='table' tabulates any "
                         "system the engine evaluates")
    k = _Compiled(fis, settings)
    fuzzify, used = _fuzzify(k, real)
    body = fuzzify + [_fire_rules(k, real, prefix)]
    body.append(_sugeno_outputs(k, real, prefix) if fis.type == "sugeno" else _mamdani_outputs(k, real, prefix))
    body.append("return no_fire;")
    sig = f"{'' if public else 'static '}int {prefix}_eval(const {real.type} in[{k.n_in}], {real.type} out[{k.n_out}])"
    fn = sig + "\n{\n" + _indent("\n".join(_locals(k, real) + body)) + "\n}\n"
    for mf_type in list(used):
        used.update(MF_KINDS[mf_type].c_helpers or ())
    return "\n".join(_tables(k, real, prefix)) + "\n" + fn, used


def _tables(k: _Compiled, real: _c.Real, P: str) -> list[str]:
    """The static tables the evaluation function reads: sample grids and tabulated sets, the rules' terms and
    pairs, Sugeno coefficients, the rules' flat antecedents and weights, the no-fire values."""
    fis, R = k.fis, real.type
    src: list[str] = []
    if fis.type == "mamdani":
        ns = k.settings.samples
        src.append(_decl(R, f"{P}_grid", f"[{k.n_out}][{ns}]",
                         ",\n    ".join("{" + real.array(g) + "}" for g in k.grid), k.n_out))
        src.append(_decl(R, f"{P}_term", f"[{len(k.terms)}][{ns}]",
                         ",\n    ".join("{" + real.array(t) + "}" for t in k.table), len(k.terms)))
        if fis.defuzz in FUZZYLITE_DEFUZZ:
            src.append(_decl(R, f"{P}_range", f"[{k.n_out}][2]",
                             ",\n    ".join("{" + real.array(v.range) + "}" for v in fis.outputs), k.n_out))
    if fis.type == "mamdani" and fis.agg_method == "max":
        src.append(_decl("int", f"{P}_term_rule_begin", f"[{len(k.terms) + 1}]",
                         _c.int_array(np.cumsum([0] + [len(r) for r in k.term_rules])), len(k.terms) + 1))
        flat_rules = [r for rs in k.term_rules for r in rs]
        src.append(_decl("int", f"{P}_term_rule", f"[{len(flat_rules)}]", _c.int_array(flat_rules), len(flat_rules)))
        src.append(_decl("int", f"{P}_out_term_begin", f"[{k.n_out + 1}]", _c.int_array(k.out_term_begin), k.n_out + 1))
    pairs = [p for ps in k.pairs for p in ps]
    if fis.type == "sugeno" or fis.agg_method != "max":
        src.append(_decl("int", f"{P}_out_pair_begin", f"[{k.n_out + 1}]",
                         _c.int_array(np.cumsum([0] + [len(p) for p in k.pairs])), k.n_out + 1))
        src.append(_decl("int", f"{P}_pair_rule", f"[{len(pairs)}]", _c.int_array([r for r, _ in pairs]), len(pairs)))
        src.append(_decl("int", f"{P}_pair_term", f"[{len(pairs)}]", _c.int_array([t for _, t in pairs]), len(pairs)))
    if fis.type == "sugeno":
        n_coef = k.n_in + 1
        coef = np.zeros((len(k.terms), n_coef))
        linear = []
        for t, (o, c) in enumerate(k.terms):
            mf = fis.outputs[o].mfs[c - 1]
            linear.append(1 if mf.type == "linear" else 0)
            coef[t, -1] = mf.params[-1]
            if mf.type == "linear":
                coef[t, :-1] = mf.params[:-1]
        src.append(_decl(R, f"{P}_coef", f"[{len(k.terms)}][{n_coef}]",
                         ",\n    ".join("{" + real.array(c) + "}" for c in coef), len(k.terms)))
        src.append(_decl("int", f"{P}_linear", f"[{len(k.terms)}]", _c.int_array(linear), len(k.terms)))
    n_rules = len(fis.rules)
    src.append(_decl("int", f"{P}_rule_mu", f"[{n_rules * k.arity}]", _c.int_array(k.rule_idx), n_rules * k.arity))
    src.append(_decl(R, f"{P}_rule_w", f"[{n_rules}]", real.array(k.rule_w), n_rules))
    if any(k.rule_or) and not all(k.rule_or):
        src.append(_decl("int", f"{P}_rule_or", f"[{n_rules}]", _c.int_array(k.rule_or), n_rules))
    src.append(_decl(R, f"{P}_no_fire", f"[{k.n_out}]", real.array(k.no_fire), k.n_out))
    return src


def _locals(k: _Compiled, real: _c.Real) -> list[str]:
    """The evaluation function's local declarations (C89: before the first statement)."""
    fis, R = k.fis, real.type
    decl = [f"{R} x[{k.n_in}], mu[{k.n_mu}], w[{max(len(fis.rules), 1)}];", "int r, q, o, no_fire = 0;"]
    if fis.type == "mamdani":
        decl.insert(1, f"{R} a[{k.settings.samples}];")
        decl[-1] = (f"int r, q, o, {'t, ' if fis.agg_method == 'max' else ''}s, no_fire = 0"
                    + (", fired;" if fis.defuzz in FUZZYLITE_DEFUZZ else ";"))
    return decl


def _fuzzify(k: _Compiled, real: _c.Real) -> tuple[list[str], set[str]]:
    """Statements that (clamp and) fuzzify the inputs into ``mu``, with the membership sections they use."""
    fis, one, zero = k.fis, real.lit(1.0), real.lit(0.0)
    used: set[str] = set()
    body: list[str] = []
    for i, v in enumerate(fis.inputs):
        if fis.clamp_inputs:
            lo, hi = real.lit(v.range[0]), real.lit(v.range[1])
            # std::min(std::max(x, lo), hi) with its comparisons, so a NaN input stays NaN as in the engine.
            body.append(f"x[{i}] = in[{i}] < {lo} ? {lo} : in[{i}];")
            body.append(f"x[{i}] = {hi} < x[{i}] ? {hi} : x[{i}];")
        else:
            body.append(f"x[{i}] = in[{i}];")
    for i, v in enumerate(fis.inputs):
        for j, mf in enumerate(v.mfs):
            if MF_KINDS[mf.type].c_helpers is None:
                raise ValueError(f"input '{v.name}' set '{mf.name}': the exact C form has no {mf.type} yet; export "
                                 "it with form='table'")
            used.add(mf.type)
            args = ", ".join(real.lit(p) for p in mf.params)  # MATLAB's order, as the helpers take them
            body.append(f"mu[{k.mf_offset[i] + j}] = fpid_{mf.type}(x[{i}], {args}); "
                        f"/* {_c.comment_text(f'{v.name}: {mf.name}')} */")
    if k.any_not:
        body.append(f"for (q = 0; q < {k.n_base}; ++q) mu[{k.n_base} + q] = {one} - mu[q];")
    body.append(f"mu[{k.one}] = {one}; /* neutral for AND */")
    body.append(f"mu[{k.zero}] = {zero}; /* neutral for OR */")
    return body, used


def _fire_rules(k: _Compiled, real: _c.Real, P: str) -> str:
    """The loop that folds each rule's antecedent and weighs it into ``w``."""
    fis, R = k.fis, real.type
    and_op = "(m < v ? m : v)" if fis.and_method == "min" else "v * m"
    or_op = "(v < m ? m : v)" if fis.or_method == "max" else "v + m - v * m"
    fold = and_op if not any(k.rule_or) else or_op if all(k.rule_or) else f"{P}_rule_or[r] ? {or_op} : {and_op}"
    return f"""for (r = 0; r < {len(fis.rules)}; ++r) {{
    const int *p = {P}_rule_mu + r * {k.arity};
    {R} v = mu[p[0]];
    for (q = 1; q < {k.arity}; ++q) {{
        const {R} m = mu[p[q]];
        v = {fold};
    }}
    w[r] = v * {P}_rule_w[r];
}}"""


def _sugeno_outputs(k: _Compiled, real: _c.Real, P: str) -> str:
    """The weighted average (or sum) of each Sugeno output over the rules that conclude it."""
    R, zero = real.type, real.lit(0.0)
    ret = "num / den" if k.fis.defuzz == "wtaver" else "num"
    return f"""for (o = 0; o < {k.n_out}; ++o) {{
    {R} num = {zero}, den = {zero};
    for (q = {P}_out_pair_begin[o]; q < {P}_out_pair_begin[o + 1]; ++q) {{
        const int rr = {P}_pair_rule[q], tt = {P}_pair_term[q];
        {R} z = {P}_coef[tt][{k.n_in}];
        if (!(w[rr] > {zero})) continue; /* adds nothing, even when its linear term overflows */
        if ({P}_linear[tt])
            for (r = 0; r < {k.n_in}; ++r) z += {P}_coef[tt][r] * x[r];
        num += w[rr] * z;
        den += w[rr];
    }}
    if (!(den > {zero})) {{
        out[o] = {P}_no_fire[o];
        ++no_fire;
    }} else {{
        out[o] = {ret};
    }}
}}"""


def _mamdani_outputs(k: _Compiled, real: _c.Real, P: str) -> str:
    """Implication and aggregation of each Mamdani output on its samples, then its defuzzification."""
    fis, R, zero = k.fis, real.type, real.lit(0.0)
    L = "" if real.precision == "double" else "f"
    ns = k.settings.samples
    imp = "(tab[s] < lv ? tab[s] : lv)" if fis.imp_method == "min" else "tab[s] * lv"
    # fuzzylite's methods tell a rule firing onto an all-zero set from no rule firing
    mark = "\n        fired = 1;" if fis.defuzz in FUZZYLITE_DEFUZZ else ""
    reset = "\n    fired = 0;" if mark else ""
    if fis.agg_method == "max":
        agg = f"""    for (t = {P}_out_term_begin[o]; t < {P}_out_term_begin[o + 1]; ++t) {{
        /* max aggregation with a monotone implication: each set is cut once, at its strongest rule */
        const {R} *tab = {P}_term[t];
        {R} lv = {zero};
        for (q = {P}_term_rule_begin[t]; q < {P}_term_rule_begin[t + 1]; ++q)
            lv = lv < w[{P}_term_rule[q]] ? w[{P}_term_rule[q]] : lv;
        if (!(lv > {zero})) continue;{mark}
        for (s = 0; s < {ns}; ++s) {{
            const {R} v = {imp};
            a[s] = a[s] < v ? v : a[s];
        }}
    }}"""
    else:
        acc = "a[s] + v" if fis.agg_method == "sum" else "a[s] + v - a[s] * v"
        agg = f"""    for (q = {P}_out_pair_begin[o]; q < {P}_out_pair_begin[o + 1]; ++q) {{
        const {R} lv = w[{P}_pair_rule[q]];
        const {R} *tab = {P}_term[{P}_pair_term[q]];
        if (!(lv > {zero})) continue;{mark}
        for (s = 0; s < {ns}; ++s) {{
            const {R} v = {imp};
            a[s] = {acc};
        }}
    }}"""
    return f"""for (o = 0; o < {k.n_out}; ++o) {{
    const {R} *z = {P}_grid[o];
    for (s = 0; s < {ns}; ++s) a[s] = {zero};{reset}
{agg}
{_defuzz(fis.defuzz, R, L, real.fn, ns, P, zero, real.lit(0.5))}
}}"""


def _defuzz(method: str, R: str, L: str, F: str, ns: int, P: str, zero: str, half: str) -> str:
    nofire = f"out[o] = {P}_no_fire[o];\n            ++no_fire;"
    if method in FUZZYLITE_DEFUZZ:
        return _defuzz_fuzzylite(method, R, F, ns, P, zero, half)
    if method == "centroid":
        return f"""    {{
        /* the engine's eight interleaved sums, reduced in its fixed order */
        {R} t8[8] = {{{", ".join([zero] * 8)}}}, s8[8] = {{{", ".join([zero] * 8)}}}, total, moment;
        for (s = 0; s < {ns}; ++s) {{
            t8[s % 8] += a[s];
            s8[s % 8] += a[s] * z[s];
        }}
        total = ((t8[0] + t8[1]) + (t8[2] + t8[3])) + ((t8[4] + t8[5]) + (t8[6] + t8[7]));
        moment = ((s8[0] + s8[1]) + (s8[2] + s8[3])) + ((s8[4] + s8[5]) + (s8[6] + s8[7]));
        if (!(total > {zero})) {{
            {nofire}
        }} else if (isfinite(moment)) {{
            out[o] = moment / total;
        }} else {{
            /* the moment overflowed (ranges near the largest number): redo it on z scaled by 2^-64 (exact) */
            moment = {zero};
            for (s = 0; s < {ns}; ++s) moment += ldexp{F}(z[s], -64) * a[s];
            out[o] = ldexp{F}(moment / total, 64);
        }}
    }}"""
    head = f"""    {{
        {R} total = {zero};
        for (s = 0; s < {ns}; ++s) total += a[s];
        if (!(total > {zero})) {{
            {nofire}
            continue;
        }}"""
    if method == "bisector":
        return head + f"""
        {{
            {R} run = {zero};
            out[o] = z[{ns - 1}];
            for (s = 0; s < {ns}; ++s) {{
                run += a[s];
                if (run >= {half} * total) {{
                    out[o] = z[s];
                    break;
                }}
            }}
        }}
    }}"""
    pick = {"som": "out[o] = small;", "lom": "out[o] = large;",
            "mom": f"""if (isfinite(sum)) {{
                out[o] = sum / ({R})count;
            }} else {{ /* the sum overflowed, the mean does not */
                sum = {zero};
                for (s = 0; s < {ns}; ++s)
                    if (a[s] == peak) sum += ldexp{F}(z[s], -64);
                out[o] = ldexp{F}(sum / ({R})count, 64);
            }}"""}[method]
    return head + f"""
        {{
            {R} peak = a[0], sum = {zero}, small = {zero}, large = {zero};
            int count = 0;
            for (s = 1; s < {ns}; ++s)
                if (peak < a[s]) peak = a[s];
            for (s = 0; s < {ns}; ++s) {{
                if (a[s] != peak) continue;
                /* som and lom pick by absolute value, as MATLAB's defuzz does */
                if (count == 0 || fabs{F}(z[s]) < fabs{F}(small)) small = z[s];
                if (count == 0 || fabs{F}(z[s]) > fabs{F}(large)) large = z[s];
                sum += z[s];
                ++count;
            }}
            {pick}
        }}
    }}"""


def _defuzz_fuzzylite(method: str, R: str, F: str, ns: int, P: str, zero: str, half: str) -> str:
    """fuzzylite 6's loops, as the engine runs them (cpp/src/fuzzy/inference.cpp, fuzzylite_defuzz)."""
    if method == "fl_bisector":
        pick = f"""int left = 0, right = 0;
            {R} area_left = {zero}, area_right = {zero}, x_left = {P}_range[o][0], x_right = {P}_range[o][1], area, mix;
            for (s = 0; s < {ns}; ++s) {{
                if (area_left <= area_right) {{
                    x_left = z[left];
                    area_left += a[left++];
                }} else {{
                    x_right = z[{ns - 1} - right];
                    area_right += a[{ns - 1} - right++];
                }}
            }}
            area = area_left + area_right;
            mix = (area_left * x_right + area_right * x_left) / area;
            /* the products overflowed (ranges near the largest number): the weights divided first */
            out[o] = isfinite(mix) || !(area > {zero}) ? mix : x_right * (area_left / area) + x_left * (area_right / area);"""
    elif method == "fl_mom":
        pick = f"""{R} top = -1, first = {P}_range[o][0], last = {P}_range[o][1];
            int first_run = 0;
            for (s = 0; s < {ns}; ++s) {{
                if (a[s] > top) {{
                    top = a[s];
                    first = last = z[s];
                    first_run = 1;
                }} else if (a[s] == top) {{
                    if (first_run) last = z[s];
                }} else {{
                    first_run = 0;
                }}
            }}
            out[o] = {half} * (last + first);
            if (!isfinite(out[o])) out[o] = {half} * last + {half} * first; /* last + first overflowed */"""
    else:  # the first sample above all before it (som), the last at least as high as all before it (lom)
        som = method == "fl_som"
        pick = f"""{R} top = -1, x = {P}_range[o][{0 if som else 1}];
            for (s = 0; s < {ns}; ++s) {{
                if (a[s] {'>' if som else '>='} top) {{
                    top = a[s];
                    x = z[s];
                }}
            }}
            out[o] = x;"""
    return f"""    if (!fired) {{
        out[o] = {P}_no_fire[o];
        ++no_fire;
    }} else {{
        {{
            {pick}
        }}
    }}"""


def _indent(text: str, n: int = 4) -> str:
    return "\n".join((" " * n + ln) if ln else ln for ln in text.splitlines())


def support(used: set[str], real: _c.Real) -> str:
    """The bundled exp and the membership helpers a file uses, in dependency order."""
    secs = _c.sections("membership.c.in")
    lit = "" if real.precision == "double" else "f"
    out = []
    if real.precision == "double" and "gauss" in used:
        out.append(_c.template("exp_double.c.in").template)
    for key in secs:  # the template's order: each helper before the sets that call it
        if key in used:
            out.append(string.Template(secs[key]).substitute(R=real.type, L=lit, F=real.fn, exp=real.exp))
    return "\n".join(out)


def export_fis_sources(fis: FIS, name: str, precision: str = "double", samples: int = 101,
                       sampling: str = "linspace", form: str = "exact",
                       grid: object = None) -> tuple[dict[str, str], float | None]:
    """``{NAME.h: text, NAME.c: text}`` for ``fis`` and, for the table form, its measured deviation from the
    exact FLC (see :func:`fpid_core.codegen.export_fis`)."""
    from .table import DEFAULT_GRID, Table, checked_form, checked_grid, table_chunk  # table.py imports this module

    refuse_type2(fis, "C code generation")
    if not isinstance(fis, FIS):
        raise TypeError(f"fis must be a fpid_core.FIS, got {type(fis).__name__}")
    name = _c.checked_name(name)
    real = _c.Real(_c.checked_precision(precision))
    settings = FisSettings(samples, sampling)
    about = describe(fis, settings)
    deviation = None
    if checked_form(form) == "table":
        table = Table.of(fis, settings, checked_grid(DEFAULT_GRID if grid is None else grid))
        used: set[str] = set()
        code, deviation = table_chunk(table, name, real, public=True), table.deviation
        about.append(table.describe())
    else:
        if grid is not None:
            raise ValueError("grid is an option of form 'table'")
        code, used = chunk(fis, name, real, settings, public=True)
    R = real.type
    n_in, n_out = fis.n_inputs, fis.n_outputs
    decls = f"""#define {name.upper()}_N_IN {n_in}
#define {name.upper()}_N_OUT {n_out}

/* One inference: in[{n_in}] in the units of the inputs ({_c.comment_text(", ".join(v.name for v in fis.inputs))}), out[{n_out}] of the
 * outputs ({_c.comment_text(", ".join(v.name for v in fis.outputs))}). Returns the number of outputs for which no rule fired
 * (they hold the no-fire value), 0 otherwise. Reentrant: no state. */
int {name}_eval(const {R} in[{name.upper()}_N_IN], {R} out[{name.upper()}_N_OUT]);"""
    return _c.files(name, about, real, decls, support(used, real) + "\n" + code), deviation
