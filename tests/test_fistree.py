"""FIS trees (MATLAB's fistree, fpid_core.fuzzy.FISTree): the tree against its members evaluated stage by stage
(the same bits), against a closed form, the refusals, the .fistree file round trip and its errors, a fit that
recovers known parameters, and the C export against the core."""

from __future__ import annotations

import numpy as np
import pytest

import fpid_core
from fpid_core import codegen
from fpid_core.fuzzy import (FIS, FISTree, FisTreeParseError, MembershipFunction as MF, Rule, Variable,
                             dumps_fistree, loads_fistree, read_fistree, tunable, write_fistree)
from fpid_core.fuzzy.tree import renamed


def paper(name: str) -> FIS:
    return renamed(fpid_core.paper_flc(), name)


def ramp(name: str, c1: float, c2: float) -> FIS:
    """Sugeno, one input x on [0, 1] with triangles summing to 1: the output is c1 + (c2 - c1) x on [0, 1]."""
    x = Variable("x", (0.0, 1.0), (MF("L", "trimf", (-1.0, 0.0, 1.0)), MF("H", "trimf", (0.0, 1.0, 2.0))))
    u = Variable("u", (-10.0, 10.0), (MF("c1", "constant", (c1,)), MF("c2", "constant", (c2,))))
    return FIS(name, "sugeno", inputs=[x], outputs=[u], rules=[Rule((1,), (1,)), Rule((2,), (2,))])


def plane(name: str, p: tuple[float, float, float]) -> FIS:
    """Sugeno, inputs u and z on [-10, 10] with one set that is 1 there: the output is p0 u + p1 z + p2."""
    one = (MF("all", "trapmf", (-20.0, -10.0, 10.0, 20.0)),)
    return FIS(name, "sugeno", inputs=[Variable("u", (-10.0, 10.0), one), Variable("z", (-10.0, 10.0), one)],
               outputs=[Variable("y", (-100.0, 100.0), (MF("l", "linear", p),))], rules=[Rule((1, 1), (1,))])


def tipper(name: str) -> FIS:
    """A small Mamdani system with triangles, which a .fis holds exactly."""
    q = Variable("q", (0.0, 10.0), (MF("poor", "trimf", (-5.0, 0.0, 5.0)), MF("good", "trimf", (0.0, 5.0, 10.0)),
                                    MF("great", "trimf", (5.0, 10.0, 15.0))))
    w = Variable("w", (0.0, 1.0), (MF("low", "trapmf", (-1.0, 0.0, 0.3, 0.7)), MF("high", "trapmf", (0.3, 0.7, 1.0, 2.0))))
    t = Variable("t", (0.0, 30.0), (MF("cheap", "trimf", (0.0, 5.0, 10.0)), MF("avg", "trimf", (10.0, 15.0, 20.0)),
                                    MF("generous", "trimf", (20.0, 25.0, 30.0))))
    rules = [Rule((1, 0), (1,)), Rule((2, 1), (2,)), Rule((3, 0), (3,)), Rule((2, 2), (3,), 0.5),
             Rule((3, 2), (2,), 1.0, "or")]
    return FIS(name, inputs=[q, w], outputs=[t], rules=rules)


def aggregated() -> FISTree:
    """Two paper FLCs feed a third (MATLAB's aggregated structure)."""
    return FISTree([paper("a"), paper("b"), paper("c")], [("a/u", "c/E"), ("b/u", "c/CE")], name="agg")


def points(n: int, d: int, seed: int, lo: float = -1.2, hi: float = 1.2) -> np.ndarray:
    return np.random.default_rng(seed).uniform(lo, hi, (n, d))


# ------------------------------------------------------------------------------------------- evaluation
def test_the_tree_is_its_members_evaluated_stage_by_stage_to_the_bit():
    tree = aggregated()
    assert tree.inputs == ("a/E", "a/CE", "b/E", "b/CE") and tree.outputs == ("c/u",)
    X = points(3000, 4, 0)
    a, b, c = tree.members
    by_hand = c.evaluate(np.c_[a.evaluate(X[:, :2]), b.evaluate(X[:, 2:])])
    np.testing.assert_array_equal(tree.evaluate(X), by_hand)
    np.testing.assert_array_equal(tree.evaluate(X, threads=1), by_hand)
    assert tree.evaluate(X[7]) == by_hand[7]
    # Another output sampling reaches every member.
    by_hand = c.evaluate(np.c_[a.evaluate(X[:, :2], samples=51), b.evaluate(X[:, 2:], samples=51)], samples=51)
    np.testing.assert_array_equal(tree.evaluate(X, samples=51), by_hand)


def test_a_cascade_of_linear_members_is_their_composition():
    # a(x) = 1 + 2 x feeds u of b(u, z) = 0.5 u - 3 z + 2; b is listed first, so the order is by dependency.
    tree = FISTree([plane("b", (0.5, -3.0, 2.0)), ramp("a", 1.0, 3.0)], [("a/u", "b/u")])
    assert tree.order == ("a", "b") and tree.inputs == ("b/z", "a/x")
    X = points(500, 2, 1, 0.0, 1.0)
    np.testing.assert_allclose(tree.evaluate(X), 0.5 * (1.0 + 2.0 * X[:, 1]) - 3.0 * X[:, 0] + 2.0, rtol=0,
                               atol=1e-13)


def test_listed_outputs_hold_an_intermediate_one_that_also_feeds():
    tree = FISTree([ramp("a", 1.0, 3.0), plane("b", (1.0, 1.0, 0.0))], [("a/u", "b/u")], outputs=["b/y", "a/u"])
    assert tree.outputs == ("b/y", "a/u") and tree.inputs == ("a/x", "b/z")
    y = tree.evaluate([0.25, 2.0])
    np.testing.assert_allclose(y, [1.5 + 2.0, 1.5], atol=1e-14)
    assert FISTree([ramp("a", 1.0, 3.0), plane("b", (1.0, 1.0, 0.0))], [("a/u", "b/u")]).outputs == ("b/y",)


@pytest.mark.parametrize("connections, outputs, message", [
    ([("a/u", "c/E"), ("b/u", "c/E")], None, "connection 2: input c/E is already fed by connection 1"),
    ([("a/u", "x/E")], None, "connection 1 (to): no member named 'x' (members: a, b, c)"),
    ([("a/u", "c/Q")], None, "connection 1 (to): member 'c' has no input 'Q' (its inputs: E, CE)"),
    ([("a/E", "c/E")], None, "'a/E' is an input of 'a'; a connection goes from an output"),
    ([("a/u", "c/u")], None, "'c/u' is an output of 'c'; a connection goes to an input"),
    ([("a/u", "b/E"), ("b/u", "a/E")], None, "cycle: 'a' -> 'b' (connection 1) -> 'a' (connection 2)"),
    ([("a/u", "a/E")], None, "cycle: 'a' -> 'a' (connection 1)"),
    (["a/u"], None, "connection 1: 'a/u' must be a pair"),
    ([("au", "c/E")], None, "connection 1 (from): 'au' is not of the form 'member/variable'"),
    ([], ["c/u", "c/u"], "tree outputs 0 and 1 are both c/u"),
    ([], ["c/E"], "outputs[0]: 'c/E' is an input of 'c'"),
])
def test_bad_wiring_is_refused_naming_the_member_the_variable_and_the_value(connections, outputs, message):
    with pytest.raises(ValueError) as e:
        FISTree([paper("a"), paper("b"), paper("c")], connections, outputs)
    assert message in str(e.value)


def test_bad_members_are_refused():
    with pytest.raises(ValueError, match="at least one member"):
        FISTree([], [])
    with pytest.raises(ValueError, match=r"members\[0\] and members\[1\] are both named 'a'"):
        FISTree([paper("a"), paper("a")], [])
    with pytest.raises(ValueError, match="hold no '/'"):
        FISTree([paper("a/b")], [])
    with pytest.raises(TypeError, match=r"members\[0\] must be a fpid_core.FIS"):
        FISTree(["a"], [])  # type: ignore[list-item]
    with pytest.raises(KeyError, match="no member named 'q'"):
        aggregated().member("q")


# ------------------------------------------------------------------------------------------- the file form
def test_the_file_round_trip_gives_an_equal_tree(tmp_path):
    tree = FISTree([tipper("food"), tipper("service"), paper("tip")], [("food/t", "tip/E"), ("service/t", "tip/CE")],
                   outputs=["tip/u", "food/t"], name="weighted")
    path = write_fistree(tree, tmp_path / "weighted.fistree")
    back = read_fistree(path)
    assert back == tree
    X = np.c_[points(400, 1, 2, 0, 10), points(400, 1, 3, 0, 1), points(400, 1, 4, 0, 10), points(400, 1, 5, 0, 1)]
    np.testing.assert_array_equal(back.evaluate(X), tree.evaluate(X))
    text = path.read_text()
    assert "Format=fis" in text and "Format=fll" in text  # the clamped paper FLC needs .fll's lock-range
    assert loads_fistree(dumps_fistree(tree)) == tree


def test_a_member_read_from_a_file_beside_the_tree(tmp_path):
    fpid_core.fuzzy.write_fis(tipper("anything"), tmp_path / "tip.fis")
    (tmp_path / "t.fistree").write_text("[Tree]\nName='t'\n[Connections]\nfood/t -> tip/w\n"
                                        "[Member 'food']\nFile='tip.fis'\n[Member 'tip']\nFile='tip.fis'\n")
    tree = read_fistree(tmp_path / "t.fistree")
    assert tree.inputs == ("food/q", "food/w", "tip/q") and tree.order == ("food", "tip")
    assert tree.member("tip") == renamed(tipper("anything"), "tip")


def _file(tree: FISTree) -> list[str]:
    return dumps_fistree(tree).splitlines()


def _line(lines: list[str], text: str) -> int:
    return lines.index(text) + 1


def test_file_errors_name_the_file_the_line_and_the_term(tmp_path):
    tree = FISTree([tipper("food"), tipper("tip")], [("food/t", "tip/w")])
    lines = _file(tree)

    def err(text: str) -> FisTreeParseError:
        path = tmp_path / "bad.fistree"
        path.write_text(text)
        with pytest.raises(FisTreeParseError) as e:
            read_fistree(path)
        assert str(e.value).startswith(f"{path}, line {e.value.line}: "), str(e.value)
        return e.value

    # A cycle: the line of the connection that closes it.
    cyc = lines[:]
    cyc.insert(_line(lines, "food/t -> tip/w"), "tip/t -> food/w")
    cyc.remove("food/w")
    e = err("\n".join(cyc))
    assert "cycle: 'food' -> 'tip' (connection 1) -> 'food' (connection 2)" in e.message
    assert e.line == _line(cyc, "food/t -> tip/w")
    # An unconnected input the [Inputs] section does not list: the line of its member.
    unlisted = [ln for ln in lines if ln != "tip/q"]
    e = err("\n".join(unlisted))
    assert "unconnected input: 'tip/q' (of member 'tip')" in e.message and e.line == _line(unlisted, "[Member 'tip']")
    # An input listed that a connection feeds.
    fed = lines[:]
    fed.insert(_line(lines, "tip/q"), "tip/w")
    e = err("\n".join(fed))
    assert "'tip/w' is fed by the connection on line" in e.message and e.line == _line(lines, "tip/q") + 1
    # An unknown member in a connection, and an unknown term.
    e = err("\n".join(ln.replace("food/t -> tip/w", "food/t -> tap/w") for ln in lines))
    assert "no member named 'tap'" in e.message and e.line == _line(lines, "food/t -> tip/w")
    e = err("\n".join(ln.replace("food/t -> tip/w", "food/tt -> tip/w") for ln in lines))
    assert "member 'food' has no output 'tt'" in e.message
    # A member's own error, at its line in the tree file.
    k = next(i for i, ln in enumerate(lines) if ln.startswith("MF1='poor'"))
    broken = lines[:k] + ["MF1='poor':'trimf',[-5 0]"] + lines[k + 1:]
    e = err("\n".join(broken))
    assert e.message.startswith("member 'food': ") and e.line == k + 1
    e = err("\n".join(lines + ["[Member 'food']"]))
    assert "member 'food' is defined twice" in e.message
    e = err("[Tree]\nName='x'\n[Sideways]\n")
    assert "unknown section '[Sideways]'" in e.message and e.line == 3
    e = err("[Tree]\n[Connections]\na/u - b/x\n")
    assert "a connection is 'member/output -> member/input'" in e.message and e.line == 3
    e = err("[Tree]\n[Member 'a']\nFile='nowhere.fis'\n")
    assert "no such file" in e.message and e.line == 2


# ------------------------------------------------------------------------------------------- fit
def test_fit_recovers_known_member_parameters_from_the_tree_alone():
    # y = p0 (c1 + (c2 - c1) x) + p1 z + p2 with p0 and p2 fixed: c1, c2 and p1 are identifiable from y.
    truth = FISTree([ramp("a", 1.5, -2.0), plane("b", (2.0, 0.75, 1.0))], [("a/u", "b/u")])
    start = FISTree([ramp("a", 0.0, 0.0), plane("b", (2.0, 0.0, 1.0))], [("a/u", "b/u")])
    X = np.c_[points(200, 1, 6, 0, 1), points(200, 1, 7, -5, 5)]
    tun_a = tunable(start.member("a")).fix("input.")
    tun_b = tunable(start.member("b")).fix("input.", "output.y.l.0", "output.y.l.2")
    res = fpid_core.fit(start, X, truth.evaluate(X), tunable={"a": tun_a, "b": tun_b})
    assert isinstance(res.fis, FISTree) and res.rmse < 1e-10
    np.testing.assert_allclose(res.x, [1.5, -2.0, 0.75], atol=1e-9)
    assert res.fis.member("a").outputs[0].mfs[1].params == pytest.approx((-2.0,), abs=1e-9)
    with pytest.raises(ValueError, match="tunable names no member 'q'"):
        fpid_core.fit(start, X, truth.evaluate(X), tunable={"q": tun_a})


def test_fit_of_a_tree_by_default_frees_every_member():
    tree = aggregated()
    X = points(200, 4, 8)
    res = fpid_core.fit(tree, X, tree.evaluate(X), max_polish_evals=3)
    per_member = [len(tunable(m).names) for m in tree.members]
    assert res.x.shape == (sum(per_member),) and res.rmse < 1e-9  # it starts at the answer


# ------------------------------------------------------------------------------------------- C export
CC = codegen.find_compiler()
needs_cc = pytest.mark.skipif(CC is None, reason="no C compiler (cc, gcc, clang or $CC)")
STRICT = codegen.STRICT_FLAGS + ("-O2", "-ffp-contract=off")


@needs_cc
def test_export_c_is_the_core_tree_to_the_bit():
    tree = FISTree([tipper("food"), paper("tip"), tipper("service")], [("food/t", "service/q"), ("service/t", "tip/E")],
                   outputs=["tip/u", "food/t"], name="chain")
    gen = codegen.compile_and_load(codegen.export_fis(tree, "chain"), flags=STRICT)
    X = np.c_[points(20000, 1, 9, -2, 12), points(20000, 1, 10, -0.2, 1.2), points(20000, 1, 11, -0.2, 1.2),
              points(20000, 1, 12, -1.2, 1.2)]
    assert tree.inputs == ("food/q", "food/w", "tip/CE", "service/w")
    np.testing.assert_array_equal(gen(X), tree.evaluate(X))
    single = codegen.compile_and_load(codegen.export_fis(tree, "chain1", "single"), flags=STRICT)
    # Single precision: each member's bound (tests/test_codegen.py, 1e-5 of its output range's magnitude) passed
    # through the next; the paper FLC's slopes are below 10 per unit, so 1e-3 of the largest range bounds it.
    assert np.max(np.abs(single(X) - tree.evaluate(X))) <= 1e-3 * 30


def test_export_c_refuses_a_member_it_cannot_generate_naming_it():
    odd = FIS("odd", inputs=tipper("x").inputs, outputs=tipper("x").outputs, rules=tipper("x").rules,
              and_method="einstein_product")
    tree = FISTree([tipper("food"), odd], [("food/t", "odd/q")])
    with pytest.raises(ValueError, match="FIS tree 'fistree', member 'odd': .*einstein_product"):
        codegen.export_fis(tree, "t")
    with pytest.raises(ValueError, match="form 'exact' only"):
        codegen.export_fis(tree, "t", form="table")


def test_fpid_export_c_writes_a_tree_file_as_c(tmp_path, capsys):
    from fpid_core.cli import main

    tree = FISTree([tipper("food"), tipper("tip")], [("food/t", "tip/w")], name="two")
    path = write_fistree(tree, tmp_path / "two stage.fistree")
    assert main(["export-c", str(path), "--out", str(tmp_path / "c")]) == 0
    header = (tmp_path / "c" / "two_stage.h").read_text()
    assert "int two_stage_eval(const double in[TWO_STAGE_N_IN]" in header and "FIS tree 'two'" in header
    assert (tmp_path / "c" / "two_stage.c").read_text() == codegen.export_fis(tree, "two_stage").source
    assert main(["export-c", str(path), "--out", str(tmp_path / "d"), "--form", "table"]) == 1
    assert "form 'exact' only" in capsys.readouterr().err


def two_out(name: str) -> FIS:
    """A Mamdani system with two outputs (tipper's sets), so one member feeds two others and keeps a tree output."""
    base = tipper(name)
    t2 = Variable("t2", (0.0, 10.0), (MF("lo", "trimf", (0.0, 2.0, 5.0)), MF("hi", "trimf", (5.0, 8.0, 10.0))))
    rules = [Rule(r.antecedent, r.consequent + (1 + k % 2,), r.weight, r.connective) for k, r in enumerate(base.rules)]
    return FIS(name, inputs=base.inputs, outputs=[*base.outputs, t2], rules=rules)


def test_random_wirings_are_their_members_stage_by_stage():
    # Members in a random order, each input fed by an earlier member's output or left a tree input.
    rng = np.random.default_rng(13)
    for trial in range(6):
        kinds = [two_out, tipper, two_out, tipper, tipper]
        members = [kinds[k](f"m{k}") for k in range(5)]
        conns, fed_by = [], {}
        for k in range(1, 5):
            for v, var in enumerate(members[k].inputs):
                if rng.random() < 0.6:
                    src = int(rng.integers(0, k))
                    o = int(rng.integers(0, members[src].n_outputs))
                    conns.append((f"m{src}/{members[src].outputs[o].name}", f"m{k}/{var.name}"))
                    fed_by[(k, v)] = (src, o)
        perm = rng.permutation(5)
        tree = FISTree([members[p] for p in perm], conns)
        X = np.c_[[rng.uniform(-1, 11, 300) if name.endswith("/q") else rng.uniform(-0.2, 1.2, 300)
                   for name in tree.inputs]].T
        col = {name: X[:, j] for j, name in enumerate(tree.inputs)}
        out: dict[tuple[int, int], np.ndarray] = {}
        for k in range(5):  # members[k] is fed only by members with a smaller k: this order is a valid one
            cols = [out[fed_by[(k, v)]] if (k, v) in fed_by else col[f"m{k}/{var.name}"]
                    for v, var in enumerate(members[k].inputs)]
            y = np.asarray(members[k].evaluate(np.c_[cols].T if len(cols) > 1 else np.c_[cols[0]]))
            for o in range(members[k].n_outputs):
                out[(k, o)] = y if y.ndim == 1 else y[:, o]
        Y = np.asarray(tree.evaluate(X)).reshape(300, -1)
        for j, name in enumerate(tree.outputs):
            m, v = name.split("/")
            k = int(m[1:])
            np.testing.assert_array_equal(Y[:, j], out[(k, [o.name for o in members[k].outputs].index(v))],
                                          err_msg=f"trial {trial}, output {name}")


@needs_cc
def test_export_c_of_sugeno_and_two_output_members_is_the_core():
    tree = FISTree([two_out("w"), ramp("a", 1.0, 3.0), plane("b", (0.5, -3.0, 2.0)), tipper("t")],
                   [("w/t2", "t/q"), ("a/u", "b/u"), ("w/t", "b/z")], outputs=["b/y", "t/t", "w/t"], name="mixed")
    gen = codegen.compile_and_load(codegen.export_fis(tree, "mixed"), flags=STRICT)
    X = np.random.default_rng(14).uniform(-0.5, 10.5, (5000, tree.n_inputs))
    np.testing.assert_array_equal(gen(X), tree.evaluate(X))


def test_a_tree_file_given_where_one_system_is_read_says_what_it_is(tmp_path):
    path = write_fistree(aggregated(), tmp_path / "agg.fistree")
    with pytest.raises(ValueError, match="is a FIS tree, not one system: read it with fpid_core.fuzzy.read_fistree"):
        fpid_core.read_system(path)


def test_a_type2_member_is_evaluated_written_and_read_and_refused_by_fit_and_c(tmp_path):
    from fpid_core.fuzzy import Type2FIS

    t2 = Type2FIS.from_type1(tipper("t2"), 0.8, 0.1)
    tree = FISTree([tipper("food"), t2], [("food/t", "t2/w")])
    X = np.c_[points(300, 1, 15, 0, 10), points(300, 1, 16, 0, 1), points(300, 1, 17, 0, 10)]
    food = tree.member("food").evaluate(X[:, :2])
    np.testing.assert_array_equal(tree.evaluate(X), t2.evaluate(np.c_[X[:, 2], food]))
    back = read_fistree(write_fistree(tree, tmp_path / "t2.fistree"))
    assert back == tree
    assert isinstance(renamed(t2, "other"), Type2FIS) and renamed(t2, "other").name == "other"
    with pytest.raises(TypeError, match="fitting FIS tree 'fistree' \\(member 't2'\\) does not support interval type-2"):
        fpid_core.fit(tree, X, tree.evaluate(X))
    with pytest.raises(ValueError, match="member 't2': C code generation does not support interval type-2"):
        codegen.export_fis(tree, "t")
