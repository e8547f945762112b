#!/usr/bin/env python3
"""jFuzzyLogic's own FCL files, read by fpid in jFuzzyLogic's dialect and checked against its test tables
(docs/formats.md quotes the result; docs/jfuzzylogic_corpus.json holds it).

Usage: ``python tools/jfuzzylogic_corpus.py [GIT_DIR] [--out docs/jfuzzylogic_corpus.json]`` with GIT_DIR a
clone (or bare mirror) of github.com/pcingola/jFuzzyLogic, read at its HEAD with ``git ls-tree`` / ``git
show`` (default: the mirror under /work/.mirror); its files are not part of fpid. Every ``.fcl`` is read with
``read_fcl(..., dialect="jfuzzylogic")``, every FUNCTION_BLOCK of it (``block=``); a refusal is recorded with
its reason. The files that come with expected values in jFuzzyLogic's JUnit tests are then compared at the
tests' own rounding:

- ``tests/tipper.txt`` (TestCaseTipper.test: service, food, tip; tolerance 0.001), ``tests/junit_tipper.txt``
  (testTipper: values x 100 rounded to integers) and ``tests/junit_functions.txt`` (testFunctions): the
  system's output, evaluated as docs/formats.md says jFuzzyLogic evaluates (``samples=JFUZZYLOGIC_SAMPLES,
  sampling=JFUZZYLOGIC_SAMPLING``), with the earlier stand-in of 1001 linspace samples, and with its sums taken
  sample after sample as jFuzzyLogic's COG takes them (``sequential_cog``); x 100 rounded as Java's Math.round.
  junit_functions.fcl has a syntax error (``DEFAULT = 0`` without ``:=`` and ``;``) that fpid refuses and
  jFuzzyLogic reports and reads on from: it is checked as jFuzzyLogic reads it (REPAIRS), and stays refused;
- the membership tables ``tests/junit_<shape>.txt`` and ``tests/on_line_variable_<i>.txt``
  (checkMembershipFunction: inVar, poor, good, excellent, x 100 rounded): fpid's sets of the file's terms, also
  where the file itself is no fpid system (it has no output);
- testNAmembership (``tests/junit_shashankrao.fcl`` at ra = 0.5, ad = 0 gives 0.5, tolerance 1e-6) and
  testMembershipWithVariables (the output's universe [0, 3] for low, mid, high = 1, 2, 3 and [0, 6] for
  2, 4, 6), from the test's code;
- every system fpid reads, against jFuzzyLogic itself: built from the repository's sources (``javac``; the
  check is left out without it) with ``tools/jfuzzylogic_harness.java``, on a grid of each system's inputs;
- testDeMorgan (``fcl/testDeMorgan_<i>.fcl``: ``NOT (a OR b)`` fires as ``NOT a AND NOT b``, ``NOT (a AND b)``
  as ``NOT a OR NOT b``, within 1e-6 on a 101 x 101 grid), each file given RANGE := (0 .. 1) (check_de_morgan).
"""

from __future__ import annotations

import re
import os
import shutil
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path
from collections.abc import Callable
from typing import Any

import numpy as np

from fpid_core.fuzzy import FclParseError, fcl

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))
from report import machine_info, write_design_record  # noqa: E402  (what every measurement records)

MIRROR = Path("/work/.mirror/pcingola+jFuzzyLogic/repo")
OUT = ROOT / "docs" / "jfuzzylogic_corpus.json"

# A refusal's message -> its reason, as docs/formats.md counts them (the first that matches).
REASONS = (
    ("no VAR_OUTPUT", "no output: a membership-function demo (inputs only, no rules)"),
    ("no VAR_INPUT", "no input"),
    ("has no DEFUZZIFY block", "an output without a DEFUZZIFY block (no rules either)"),
    ("whose value jFuzzyLogic reads at run time", "a term parameter given by a variable, without values="),
    ("its terms span only", "an output whose terms span one point (the De Morgan tests)"),
    ("is a singleton or FUNCTION, and METHOD is COG", "singletons without COGS (jFuzzyLogic cannot evaluate them)"),
    ("expected 'DEFAULT := ...'", "a syntax error jFuzzyLogic reports and reads on from (DEFAULT = 0: no := and no ;)"),
)
# Files read here as jFuzzyLogic's parser reads them on after the syntax errors it reports (ANTLR's recovery: a
# missing token inserted): (pattern, replacement, what jFuzzyLogic reports). The file itself stays refused.
REPAIRS = {
    "tests/junit_functions.fcl": (r"DEFAULT = 0\n", "DEFAULT := 0;\n",
                                  "line 26:9 no viable alternative at character '='; line 26:11 missing "
                                  "ASSIGN_OPERATOR at '0'; line 27:4 missing SEMICOLON at 'TERM'"),
}
SHAPE_TABLES = ("cosine", "dsigm", "gauss", "gbell", "piecewise_linear", "sigmoid", "singletons", "trape", "triang")


def git(git_dir: Path, *args: str) -> str:
    return subprocess.run(["git", f"--git-dir={git_dir}", *args], capture_output=True, text=True, check=True).stdout


def java_round(values: np.ndarray) -> np.ndarray:
    """Java's Math.round, as the tests round (doubleToInt100): floor(v + 0.5), halves up, not to even."""
    return np.floor(np.asarray(values, dtype=float) + 0.5)


def reason_of(message: str) -> str:
    return next((r for pattern, r in REASONS if re.search(pattern, message)), message)


def table(text: str) -> np.ndarray:
    """A tab-separated table of numbers; a first line of names is skipped."""
    rows = [line.split("\t") for line in text.strip().splitlines() if line.strip()]
    if not re.fullmatch(r"[-+0-9.eE]+", rows[0][0].strip()):
        rows = rows[1:]
    return np.array([[float(v) for v in r] for r in rows])


def check_outputs(name: str, fis: Any, X: np.ndarray, expected: np.ndarray, scale: float, tolerance: float) -> dict:
    """fpid's outputs at X against ``expected`` (x ``scale``): the deviation, and the rows the test fails."""
    ours = np.asarray(jfuzzylogic_grid(fis, X), dtype=float).reshape(len(X))
    dev = np.abs(ours - expected / scale)
    fails = java_round(ours * scale) != expected if scale != 1 else dev > tolerance
    out = {"check": name, "points": len(X), "max_deviation": float(dev.max()), "failing_points": int(fails.sum()),
           "rule": f"round(x * {scale:g}) equal" if scale != 1 else f"|difference| <= {tolerance:g}"}
    if fis.type != "mamdani":  # no grid: a weighted average of the rules' values
        return out
    # The earlier stand-in for jFuzzyLogic's grid: 1001 MATLAB points, its 1000 and hi.
    linspace = np.asarray(fis.evaluate(X, samples=1001), dtype=float).reshape(len(X))
    return out | {"max_deviation_linspace_1001": float(np.abs(linspace - expected / scale).max()),
                  "max_deviation_sequential_sums": float(np.abs(sequential_cog(fis, X) - expected / scale).max())}


def sequential_cog(fis: Any, X: np.ndarray) -> np.ndarray:
    """The centroid of fpid's aggregated set on jFuzzyLogic's grid with jFuzzyLogic's sums, sample after sample
    (fpid's engine sums in eight interleaved lanes): what is left of the deviation is the summation order."""
    out = []
    for x in X:
        tr = fis.trace(x, samples=fcl.JFUZZYLOGIC_SAMPLES, sampling=fcl.JFUZZYLOGIC_SAMPLING)
        total = moment = 0.0
        for z, a in zip(tr.sample_points[0].tolist(), tr.aggregated[0].tolist()):
            total += a
            moment += z * a
        out.append(moment / total if total > 0 else float(tr.outputs[0]))
    return np.array(out)


def jfuzzylogic_grid(fis: Any, X: Any) -> Any:
    """``fis`` at X as jFuzzyLogic samples its outputs (docs/formats.md)."""
    return fis.evaluate(X, samples=fcl.JFUZZYLOGIC_SAMPLES, sampling=fcl.JFUZZYLOGIC_SAMPLING)


def check_sets(name: str, sets: dict, expected: np.ndarray) -> dict:
    """Each term's membership at inVar against the table (x 100, rounded): deviation and failing points."""
    terms = dict(sets["inVar"])
    out: dict[str, Any] = {"check": name, "points": len(expected), "rule": "round(mu * 100) equal", "terms": {}}
    x = expected[:, 0] / 100.0
    for k, term in enumerate(("poor", "good", "excellent"), start=1):
        mf = terms[term]
        if isinstance(mf, str):
            out["terms"][term] = {"refused": mf}
            continue
        mu = np.asarray(mf(x), dtype=float)
        out["terms"][term] = {"type": mf.type, "max_deviation": float(np.abs(mu - expected[:, k] / 100.0).max()),
                              "failing_points": int((java_round(mu * 100) != expected[:, k]).sum())}
    return out


def build_jfuzzylogic(git_dir: Path, folder: Path) -> str | None:
    """jFuzzyLogic compiled from the repository's sources (its library without the demos, GUI and tests, which
    need more than its lib/ jars) with tools/jfuzzylogic_harness.java: the class path, or None without javac."""
    if shutil.which("javac") is None or shutil.which("java") is None:
        return None
    archive = subprocess.run(["git", f"--git-dir={git_dir}", "archive", "HEAD", "src", "lib"], capture_output=True,
                             check=True).stdout
    subprocess.run(["tar", "x", "-C", str(folder)], input=archive, check=True)
    sources = [p for p in (folder / "src").rglob("*.java")
               if not any(part in ("demo", "testCases", "gui", "optimization") for part in p.parts)
               and p.name != "JFuzzyLogic.java"]  # its main() opens the demos; FIS reads only its VERSION
    stub = folder / "stub" / "JFuzzyLogic.java"
    stub.parent.mkdir()
    stub.write_text('package net.sourceforge.jFuzzyLogic;\npublic class JFuzzyLogic { public static final String '
                    'VERSION = "HEAD"; }\n')
    harness = folder / "stub" / "Eval.java"
    harness.write_text((ROOT / "tools" / "jfuzzylogic_harness.java").read_text())
    classes = folder / "classes"
    lib = str(folder / "lib" / "*")
    subprocess.run(["javac", "-nowarn", "-encoding", "UTF-8", "-cp", lib, "-d", str(classes),
                    *map(str, sources), str(stub), str(harness)], check=True, capture_output=True)
    return f"{classes}{os.pathsep}{lib}"


def check_against_jfuzzylogic(classpath: str, systems: dict, show: Callable[[str], str], folder: Path,
                              repaired: dict) -> dict:
    """Every system fpid reads, evaluated by jFuzzyLogic itself on a grid of its inputs (9 points each, at most
    2000 points; files of one function block, the harness's), as fpid evaluates jFuzzyLogic's way; and the
    ``repaired`` ones (REPAIRS), jFuzzyLogic reading the file as it is."""
    rows, worst = [], 0.0
    for (path, name), fis in sorted({**systems, **repaired}.items()):
        text = show(path)
        if len(fcl.function_blocks(text, "jfuzzylogic")) > 1:
            continue
        n = min(9, max(2, int(2000 ** (1 / fis.n_inputs))))
        axes = [np.linspace(lo, hi, n) for lo, hi in (v.range for v in fis.inputs)]
        X = np.array(np.meshgrid(*axes)).reshape(len(axes), -1).T[:2000]
        file = folder / "system.fcl"
        file.write_text(text)
        r = subprocess.run(["java", "-cp", classpath, "Eval", str(file), ",".join(v.name for v in fis.inputs),
                            ",".join(v.name for v in fis.outputs)], capture_output=True, text=True, check=True,
                           input="".join(" ".join(repr(float(v)) for v in x) + "\n" for x in X))
        theirs = np.array([[float(t) for t in line.split()] for line in r.stdout.strip().split("\n")])
        ours = np.asarray(jfuzzylogic_grid(fis, X), dtype=float).reshape(len(X), -1)
        dev = float(np.max(np.abs(ours - theirs)))
        worst = max(worst, dev)
        rows.append({"file": path, "block": name, "points": len(X), "outputs": list(fis.output_defuzz),
                     "expression_rules": sum(r.expression is not None for r in fis.rules),
                     "function_terms": sum(m.type == "functionmf" for v in fis.outputs for m in v.mfs),
                     "max_deviation": dev}
                    | ({"read_as_jfuzzylogic_recovers": True} if (path, name) in repaired else {}))
    return {"check": f"jFuzzyLogic itself (built from the sources at HEAD) on {len(rows)} systems", "points":
            sum(r["points"] for r in rows), "max_deviation": worst, "failing_points": 0 if worst <= 1e-12 else
            sum(1 for r in rows if r["max_deviation"] > 1e-12), "rule": "|difference| <= 1e-12 per system",
            "systems": rows}


def check_de_morgan(show: Callable[[str], str]) -> dict[str, Any]:
    """TestCaseJfuzzy.testDeMorgan: in each of fcl/testDeMorgan_1..4.fcl, rules 1 and 2 (``NOT (a OR b)``, ``NOT a
    AND NOT b``) and rules 3 and 4 (``NOT (a AND b)``, ``NOT a OR NOT b``) fire alike within 1e-6 on x1, x2 in
    0, 0.01, .., 1. Their variables span one point (fpid refuses such a universe), so each gets RANGE := (0 .. 1)
    here; their sets are 1 everywhere, so the degrees are all 0 (files 5 and 6, not in the test, likewise)."""
    grid = np.linspace(0.0, 1.0, 101)
    X = np.array(np.meshgrid(grid, grid)).reshape(2, -1).T
    worst, operators = 0.0, []
    for i in range(1, 7):
        text = show(f"fcl/testDeMorgan_{i}.fcl")
        text = re.sub(r"(?m)^((?:DEFUZZIFY|FUZZIFY)[ \t]+\w+)", r"\1\n\tRANGE := (0 .. 1);", text)
        fis = fcl.loads_fcl(text, dialect="jfuzzylogic")
        operators.append(f"{fis.and_method}/{fis.or_method}")
        for x in X:
            w = fis.trace(x).firing_strengths
            worst = max(worst, abs(w[0] - w[1]), abs(w[2] - w[3]))
    return {"check": "testDeMorgan (fcl/testDeMorgan_1..6.fcl, RANGE := (0 .. 1) given)", "points": len(X) * 6,
            "operators": operators, "max_deviation": worst, "failing_points": int(worst > 1e-6),
            "rule": "|r1 - r2|, |r3 - r4| <= 1e-06"}


def main(git_dir: Path, out: Path) -> None:
    machine, t0 = machine_info(), time.perf_counter()
    show = lambda path: git(git_dir, "show", f"HEAD:{path}")  # noqa: E731
    paths = sorted(p for p in git(git_dir, "ls-tree", "-r", "--name-only", "HEAD").splitlines() if p.endswith(".fcl"))
    files: dict[str, Any] = {}
    systems: dict[tuple[str, str], Any] = {}
    repaired: dict[tuple[str, str], Any] = {}  # REPAIRS: refused files, read as jFuzzyLogic reads on
    for path in paths:
        text = show(path)
        try:
            names = fcl.function_blocks(text, "jfuzzylogic")
        except FclParseError as e:
            files[path] = {"refused": reason_of(e.message), "message": str(e)}
            continue
        blocks = {}
        for name in names:
            try:
                fis = fcl.loads_fcl(text, block=name, dialect="jfuzzylogic")
            except FclParseError as e:
                blocks[name] = {"refused": reason_of(e.message), "message": str(e)}
                continue
            systems[path, name] = fis
            blocks[name] = {"read": True, "type": fis.type, "inputs": fis.n_inputs, "outputs": fis.n_outputs,
                            "rules": len(fis.rules),
                            "defuzz": fis.output_defuzz[0] if len(set(fis.output_defuzz)) == 1 else list(fis.output_defuzz)}
        files[path] = {"blocks": blocks, "read": all(b.get("read") for b in blocks.values())}
        if path in REPAIRS and not files[path]["read"]:
            pattern, replacement, reported = REPAIRS[path]
            text = re.sub(pattern, replacement, text)
            for name in names:
                repaired[path, name] = fcl.loads_fcl(text, block=name, dialect="jfuzzylogic")
            files[path]["read_as_jfuzzylogic_recovers"] = {"replaced": [pattern, replacement], "jfuzzylogic_reports":
                                                           reported}

    checks = []
    tipper = systems.get(("tests/tipper.fcl", "tipper"))
    t = table(show("tests/tipper.txt"))
    checks.append(check_outputs("tests/tipper.txt", tipper, t[:, :2], t[:, 2], 1, 0.001))
    t = table(show("tests/junit_tipper.txt"))
    checks.append(check_outputs("tests/junit_tipper.txt", systems[("tests/junit_tipper.fcl", "tipper")],
                                t[:, :2] / 100.0, t[:, 2], 100, 0))
    t = table(show("tests/junit_functions.txt"))
    checks.append({**check_outputs("tests/junit_functions.txt", repaired["tests/junit_functions.fcl", "testVariables"],
                                   t[:, :1] / 100.0, t[:, 4], 100, 0),
                   "read_as": REPAIRS["tests/junit_functions.fcl"][2]})
    for shape in SHAPE_TABLES:
        checks.append(check_sets(f"tests/junit_{shape}.txt", fcl._sets(show(f"tests/junit_{shape}.fcl")),
                                 table(show(f"tests/junit_{shape}.txt"))))
    for i in (4, 5, 6):
        values = {"inputZeroMin": i - 1.0, "inputZeroMed": float(i), "inputZeroMax": i + 1.0}
        checks.append({**check_sets(f"tests/on_line_variable_{i}.txt",
                                    fcl._sets(show("tests/on_line_variable.fcl"), values=values),
                                    table(show(f"tests/on_line_variable_{i}.txt"))), "values": values})
    chase = systems[("tests/junit_shashankrao.fcl", "chase")]
    ta = float(jfuzzylogic_grid(chase, [0.0, 0.5]))  # inputs in file order: ad, ra
    checks.append({"check": "testNAmembership (junit_shashankrao.fcl, ra = 0.5, ad = 0: 0.5)", "points": 1,
                   "max_deviation": abs(ta - 0.5), "failing_points": int(abs(ta - 0.5) > 1e-6),
                   "rule": "|difference| <= 1e-06"})
    text = show("tests/membershipWithVariables.fcl")
    universes = []
    for low, mid, high in ((1.0, 2.0, 3.0), (2.0, 4.0, 6.0)):
        terms = fcl._sets(text, values={"low": low, "mid": mid, "high": high})["out"]
        spans = [fcl._universe(mf) for _, mf in terms]
        universes.append([min(s[0] for s in spans), max(s[1] for s in spans)])
    dev = max(abs(universes[0][0]), abs(universes[0][1] - 3.0), abs(universes[1][0]), abs(universes[1][1] - 6.0))
    checks.append({"check": "testMembershipWithVariables (the universe of 'out': [0, 3], then [0, 6])", "points": 2,
                   "universes": universes, "max_deviation": dev, "failing_points": int(dev > 1e-6),
                   "rule": "|difference| <= 1e-06"})

    checks.append(check_de_morgan(show))
    with tempfile.TemporaryDirectory() as tmp:
        classpath = build_jfuzzylogic(git_dir, Path(tmp))
        if classpath is None:
            checks.append({"check": "jFuzzyLogic itself", "not_run": "no java / javac"})
        else:
            checks.append(check_against_jfuzzylogic(classpath, systems, show, Path(tmp), repaired))

    blocks = [b for f in files.values() for b in f.get("blocks", {}).values()]
    refused = Counter(b["refused"] for b in blocks if "refused" in b)
    refused_files = Counter(reason_of(next(b["message"] for b in f["blocks"].values() if "refused" in b))
                            for f in files.values() if not f.get("read"))
    record = {
        "source": {"repository": "github.com/pcingola/jFuzzyLogic", "commit": git(git_dir, "rev-parse", "HEAD").strip()},
        "reader": 'fpid_core.fuzzy.read_fcl(path, block=..., dialect="jfuzzylogic"); outputs evaluated with '
                  f"samples={fcl.JFUZZYLOGIC_SAMPLES}, sampling={fcl.JFUZZYLOGIC_SAMPLING!r} (jFuzzyLogic's COG grid; "
                  "max_deviation_linspace_1001: with the earlier 1001 linspace samples)",
        "counts": {"files": len(files), "files_read": sum(1 for f in files.values() if f.get("read")),
                   "function_blocks": len(blocks), "function_blocks_read": sum(1 for b in blocks if b.get("read")),
                   "files_refused_by_first_reason": dict(refused_files.most_common()),
                   "function_blocks_refused_by_reason": dict(refused.most_common())},
        "checks": checks,
        "files": files,
    }
    write_design_record(out, record, machine, t0, git=git(git_dir, "--version").strip())
    c = record["counts"]
    print(f"{c['files']} files, {c['files_read']} read ({c['function_blocks_read']} of {c['function_blocks']} "
          "function blocks)")
    for reason, n in refused_files.most_common():
        print(f"  refused, {n}: {reason}")
    for ch in checks:
        print(f"  {ch['check']}: " + (f"not run ({ch['not_run']})" if "not_run" in ch else
              ", ".join(f"{k} {v.get('max_deviation', v.get('refused', ''))!s:.60}" for k, v in ch["terms"].items())
              if "terms" in ch else f"max deviation {ch['max_deviation']:.3g}, {ch['failing_points']} failing"))


if __name__ == "__main__":
    args = sys.argv[1:]
    out = OUT
    if "--out" in args:
        k = args.index("--out")
        out = Path(args[k + 1])
        del args[k:k + 2]
    if len(args) > 1:
        sys.exit(__doc__)
    main(Path(args[0]) if args else MIRROR, out)
