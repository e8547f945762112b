#!/usr/bin/env python3
"""Scripted attacks on fpid's boundary: hostile Python arguments, extreme .fis files, misused configurations and
commands. Each attack states what a careful user is owed (a clear error naming the parameter, or a correct
result) and is judged from outside.

Outcomes, counted per attack:

``ok``           the promise held;
``crash``        the process died (a signal: a segfault or abort in the core);
``hang``         no answer within the time allowed (``--timeout``, default 20 s);
``memory``       MemoryError, or the address-space cap hit (unbounded allocation);
``silent``       no error where one was owed, or a non-finite number handed back as a result;
``unclear``      an error of another type (KeyError, OverflowError, RuntimeError, RecursionError ...), or a
                 message that does not name what was wrong, or a command that printed a traceback;
``refused``      an error where a result was owed.

The attacks run in a child interpreter (address space capped at ``--memory`` GiB), one after another; the parent
reads one line per finished attack, so a child that dies or stops answering costs only the attack it was on and
is restarted for the next one. Exit status 1 if any attack is not ``ok``.

    python fuzz/adversarial.py              # every attack (about a minute)
    python fuzz/adversarial.py --list       # their names
    python fuzz/adversarial.py -k fis       # those whose name contains "fis"

``tests/test_adversarial.py`` runs all of them in CI and requires zero of every outcome but ``ok``.
"""

from __future__ import annotations

import argparse
import json
import os
import selectors
import subprocess
import sys
import time
from dataclasses import dataclass

#: Exceptions a boundary may raise for bad input (FisParseError and the study's SpecError are ValueErrors).
CLEAR = ("ValueError", "TypeError", "FileNotFoundError", "IsADirectoryError", "NotADirectoryError",
         "PermissionError", "FileExistsError")
OUTCOMES = ("ok", "crash", "hang", "memory", "silent", "unclear", "refused")


@dataclass(frozen=True)
class Attack:
    """``code`` runs with ``tmp`` (a fresh folder) and the names of SETUP defined; a value it assigns to ``result``
    is checked for finiteness. ``expect`` is a regex the error message must match (the error is owed), or None
    (a result is owed). ``cli``: ``code`` is a command line for ``fpid``, owed exit status 1 or 2 with a one-line
    error matching ``expect`` and no traceback."""

    name: str
    code: str
    expect: str | None
    cli: bool = False


SETUP = """
import math, os, pathlib, numpy as np
import fpid_core
from fpid_core import FIS, FuzzyPID, Kanayama, PID, Robot, simulate, tune, trajectories, PopulationCost
from fpid_core.fuzzy import loads_fis, read_fis, paper_flc
from fpid_core.optimize import firefly, pso
REF = trajectories.circle(1.0, 0.2, duration=4.0)
FLC = paper_flc()
def fis_text(rules="1 1, 1 (1) : 1", mf='MF1=\\'a\\':\\'trimf\\',[-1 0 1]', extra="", out=None, kind="mamdani"):
    return ("[System]\\nName='t'\\nType='" + kind + "'\\nNumInputs=2\\nNumOutputs=1\\nNumRules=1\\n" + extra +
            "[Input1]\\nName='e'\\nRange=[-1 1]\\nNumMFs=1\\n" + mf + "\\n"
            "[Input2]\\nName='d'\\nRange=[-1 1]\\nNumMFs=1\\n" + mf + "\\n"
            "[Output1]\\nName='u'\\nRange=[-1 1]\\nNumMFs=1\\n" + (out or mf) + "\\n"
            "[Rules]\\n" + rules + "\\n")
"""

def _paper_fis() -> str:
    from fpid_core.fuzzy import paper_flc
    from fpid_core.fuzzy.fis_io import dumps_fis

    return dumps_fis(paper_flc())


PAPER_FIS = _paper_fis()


def _study(extra: str = "", *, name: str = "s", workers: int = 0) -> str:
    """An ``fpid study`` attack: a one-task spec (Kanayama on a short circle) with ``extra`` appended."""
    return (f"!file {{tmp}}/s.toml\nname = '{name}'\n[axes]\n"
            "paths = [{ path = 'circle', radius = 1.0, speed = 0.2, duration = 4.0 }]\n"
            f"controllers = ['kanayama']\noptimizers = ['default']\nseeds = [0]\n{extra};study {{tmp}}/s.toml "
            f"--workers {workers}")
A = Attack
ATTACKS: list[Attack] = [
    # -- the fuzzy engine from Python -----------------------------------------------------------------------
    A("fis evaluate strings", "FLC.evaluate(np.array([['0.1', '0.2']]))", r"(?i)input|\bx\b"),
    A("fis evaluate bools", "FLC.evaluate(np.array([[True, False]]))", r"bool|input|x"),
    A("fis evaluate complex", "FLC.evaluate(np.array([[0.1 + 1j, 0.2]]))", r"complex|real|input|x"),
    A("fis evaluate ragged", "FLC.evaluate([[0.1, 0.2], [0.3]])", r"(?i)input|\bx\b|shape"),
    A("fis evaluate wrong width", "FLC.evaluate(np.zeros((4, 3)))", r"3|2|input|column|shape"),
    A("fis evaluate nan", "result = FLC.evaluate(np.array([[math.nan, 0.0]]))", r"finite|nan|NaN"),
    A("fis evaluate huge inputs", "result = FLC.evaluate(np.array([[1e308, -1e308]]))", None),
    A("fis evaluate empty", "result = FLC.evaluate(np.zeros((0, 2)))", None),
    A("fis evaluate threads 0", "FLC.evaluate(np.zeros((4, 2)), threads=0)", r"threads"),
    A("fis evaluate threads bool", "FLC.evaluate(np.zeros((4, 2)), threads=True)", r"threads"),
    A("mf sigma zero", "fpid_core.MembershipFunction('x', 'gaussmf', (0.0, 0.0))", r"sigma"),
    A("mf trimf unordered", "fpid_core.MembershipFunction('x', 'trimf', (1.0, 0.0, -1.0))", r"a <= b <= c|trimf"),
    A("mf unknown type", "fpid_core.MembershipFunction('x', 'trimmf', (0.0, 0.5, 1.0))", r"trimmf"),
    A("mf nan parameter", "fpid_core.MembershipFunction('x', 'trimf', (0.0, math.nan, 1.0))", r"finite|nan|NaN"),
    A("sugeno linear overflow",
      "f = loads_fis(fis_text(out=\"MF1='a':'linear',[1e308 1e308 1e308]\", kind='sugeno')); "
      "result = f.evaluate(np.array([[0.9, 0.9]]))", r"linear|finite|overflow|range"),
    # -- .fis files --------------------------------------------------------------------------------------------
    A("fis 5000-digit MF key", "loads_fis(fis_text(mf='MF' + '9' * 5000 + \"='a':'trimf',[-1 0 1]\"))", r"line \d+"),
    A("fis arabic-indic digits", "loads_fis(fis_text(mf=\"MF1='a':'trimf',[-\\u0661 0 1]\"))", r"line \d+"),
    A("fis NUL byte", "loads_fis(fis_text().replace('Range', 'Ra\\x00nge', 1))", r"line \d+"),
    A("fis huge line", "loads_fis(fis_text(extra='Name=' + 'x' * 200_000 + '\\n'))", r"line \d+|limit"),
    A("fis rule index out of range", "loads_fis(fis_text(rules='3 1, 1 (1) : 1'))", r"line \d+"),
    A("fis rule weight 2", "loads_fis(fis_text(rules='1 1, 1 (2) : 1'))", r"line \d+"),
    A("fis rule connective 3", "loads_fis(fis_text(rules='1 1, 1 (1) : 3'))", r"line \d+"),
    A("fis NumRules lies", "loads_fis(fis_text().replace('NumRules=1', 'NumRules=5'))", r"line \d+|rules"),
    A("fis NumMFs huge", "loads_fis(fis_text().replace('NumMFs=1', 'NumMFs=10000000000', 1))", r"line \d+|limit"),
    A("fis range reversed", "loads_fis(fis_text().replace('Range=[-1 1]', 'Range=[1 -1]', 1))", r"line \d+"),
    A("fis range infinite", "loads_fis(fis_text().replace('Range=[-1 1]', 'Range=[-inf 1]', 1))", r"line \d+"),
    A("fis number 1e999", "loads_fis(fis_text(mf=\"MF1='a':'trimf',[-1e999 0 1]\"))", r"line \d+"),
    A("fis missing section", "loads_fis(fis_text().split('[Output1]')[0])", r"line \d+|Output"),
    A("fis empty", "loads_fis('')", r"System|empty|line"),
    A("fis binary garbage", "loads_fis(bytes(range(256)).decode('latin-1'))", r"line \d+|System"),
    A("fis read a folder", "read_fis(tmp)", r"folder|directory"),
    A("fis read a FIFO", "p = os.path.join(tmp, 'f.fis'); os.mkfifo(p); read_fis(p)", r"FIFO"),
    A("fis read sparse 1 GiB",
      "p = os.path.join(tmp, 'big.fis'); open(p, 'wb').truncate(2**30); read_fis(p)", r"limit"),
    A("fis many rules round trip",
      "f = loads_fis(fis_text(rules='\\n'.join(['1 1, 1 (1) : 1'] * 20000)).replace('NumRules=1', 'NumRules=20000')); "
      "result = f.evaluate(np.array([[0.1, 0.2]]))", None),
    A("fll unknown term", "from fpid_core.fuzzy.fll import loads_fll; loads_fll('Engine: e\\nInputVariable: x\\n"
      "  range: 0 1\\n  term: a Triangl 0 0.5 1\\n')", r"line 4.*Triangl"),
    A("fll rule on an unknown term", "from fpid_core.fuzzy.fll import loads_fll; loads_fll('Engine: e\\n"
      "InputVariable: x\\n  range: 0 1\\n  term: a Triangle 0 0.5 1\\nOutputVariable: y\\n  range: 0 1\\n"
      "  defuzzifier: Centroid 100\\n  term: b Triangle 0 0.5 1\\nRuleBlock: r\\n  rule: if x is q then y is b\\n')",
      r"line 10.*'q'"),
    A("fcl unterminated block", "from fpid_core.fuzzy.fcl import loads_fcl; loads_fcl('FUNCTION_BLOCK f\\nVAR_INPUT\\n"
      "  x : REAL;\\n')", r"line \d+"),
    A("fcl read a FIFO", "from fpid_core.fuzzy import read_system; p = os.path.join(tmp, 'f.fcl'); os.mkfifo(p); "
      "read_system(p)", r"FIFO"),
    A("system unknown extension", "from fpid_core.fuzzy import read_system; read_system(os.path.join(tmp, 'x.fiss'))",
      r"fiss|format"),
    # -- robot, paths, rollouts -----------------------------------------------------------------------------
    A("robot dt nan", "Robot(dt=math.nan)", r"dt"),
    A("robot dt string", "Robot(dt='0.1')", r"dt"),
    A("robot half track negative", "Robot(half_track=-0.1)", r"half_track"),
    A("robot delay bool", "Robot(delay_steps=True)", r"delay_steps"),
    A("robot slip 1", "Robot(slip=1.0)", r"slip"),
    A("path dt 1e-9", "trajectories.infinity(duration=60.0, dt=1e-9)", r"limit"),
    A("path infinite steps", "trajectories.circle(1.0, 0.5, duration=1e308, dt=1e-300)", r"limit"),
    A("path negative radius", "trajectories.circle(-1.0, 0.5)", r"radius"),
    A("path waypoints nan", "trajectories.from_waypoints([(0, 0), (math.nan, 1)], speed=1.0)", r"finite|points"),
    A("simulate strings reference", "simulate(np.array([['a'] * 6] * 3), Kanayama())", r"reference"),
    A("simulate dt mismatch", "simulate(REF, Kanayama(), Robot(dt=0.05))", r"dt|step"),
    A("simulate pose complex", "simulate(REF, Kanayama(), initial_pose=(0j, 0, 0))", r"initial_pose"),
    A("simulate diverging is flagged",
      "r = simulate(REF, PID(np.full(18, -50.0)), runaway_bound=10.0); assert r.diverged; "
      "result = [0.0 if r.metrics['all_samples']['mse_x'] == math.inf else math.nan]", None),
    A("simulate runaway bound negative", "simulate(REF, Kanayama(), runaway_bound=-1.0)", r"runaway_bound"),
    A("gains wrong count", "FuzzyPID(np.zeros(23))", r"24|gains"),
    A("gains nan", "FuzzyPID(np.full(24, math.nan))", r"finite|gains"),
    A("batch empty robots", "fpid_core.simulate_batch(REF, Kanayama(), [])", r"robots"),
    # -- tuning and optimizers ------------------------------------------------------------------------------
    A("optimizer bounds overflow width",
      "firefly('sphere', [(-1e308, 1e308)] * 2, n=4, generations=2)", r"bounds|width|overflow"),
    A("optimizer bounds reversed", "pso('sphere', [(1.0, -1.0)] * 2, n=4, generations=2)", r"bounds"),
    A("optimizer population huge", "firefly('sphere', [(-1, 1)] * 2, n=10**9, generations=1)", r"limit"),
    A("optimizer n bool", "firefly('sphere', [(-1, 1)] * 2, n=True, generations=1)", r"\bn\b"),
    A("optimizer fun returns nan",
      "r = firefly(lambda x: math.nan, [(-1, 1)] * 2, n=4, generations=2, seed=0); "
      "assert not r.success and 'NaN for every' in r.message, r.message", None),
    A("tune divergence cost negative",
      "tune(REF, 'kanayama', optimizer='pso', n=4, generations=1, divergence_cost=-1.0, progress=False)",
      r"divergence_cost"),
    A("tune unknown option", "tune(REF, 'kanayama', optimizer='pso', n=4, generatons=1, progress=False)",
      r"generatons"),
    A("tune unknown controller", "tune(REF, 'fuzzy', progress=False)", r"fuzzy"),
    A("tune weights negative",
      "tune(REF, 'kanayama', optimizer='pso', n=4, generations=1, weights=(1, -1, 1), progress=False)", r"weight"),
    A("population cost threads negative", "PopulationCost(REF)(np.zeros((2, 24)), threads=-5)", r"threads"),
    # -- the fuzzy system searched: tunable spaces, in-place candidates, joint tuning -------------------------
    A("tunable apply nan", "fpid_core.fuzzy.tunable(FLC).apply(np.full(42, math.nan))", r"finite"),
    A("tunable apply wrong length", "fpid_core.fuzzy.tunable(FLC).apply(np.zeros(5))", r"42|entries"),
    A("tunable apply huge sigma",
      "t = fpid_core.fuzzy.tunable(FLC); x = t.vector(); x[0] = 1e300; t.apply(x)", r"sigma|range"),
    A("tunable apply negative sigma",
      "t = fpid_core.fuzzy.tunable(FLC); x = t.vector(); x[0] = -1.0; t.apply(x)", r"sigma"),
    A("tunable bounds reversed",
      "t = fpid_core.fuzzy.tunable(FLC); t['input.E.NB.1'].lower = 5.0; t.bounds()", r"input.E.NB.1"),
    A("tunable bounds infinite",
      "t = fpid_core.fuzzy.tunable(FLC); t['input.E.NB.0'].upper = math.inf; t.bounds()", r"input.E.NB.0"),
    A("tunable share cycle",
      "t = fpid_core.fuzzy.tunable(FLC); t.share('input.E.NB.0', 'input.E.NM.0'); "
      "t.share('input.E.NM.0', 'input.E.NB.0'); t.apply(t.vector())", r"cycle|input.E"),
    A("population cost tunable rows short",
      "t = fpid_core.fuzzy.tunable(FLC); PopulationCost(REF, tunable=t)(np.zeros((2, 24)))", r"66|shape"),
    A("population cost tunable rows nan",
      "t = fpid_core.fuzzy.tunable(FLC); g = np.zeros((2, 66)); g[1, 30] = math.nan; "
      "PopulationCost(REF, tunable=t)(g)", r"finite"),
    A("population cost tunable rows invalid sets",
      "t = fpid_core.fuzzy.tunable(FLC); PopulationCost(REF, tunable=t)(np.zeros((2, 66)))", r"sigma"),
    A("tune what unknown", "tune(REF, tune=('gains', 'membership'), progress=False)", r"membership"),
    A("tune what without gains", "tune(REF, tune=('mf',), progress=False)", r"gains"),
    A("tune mf on kanayama", "tune(REF, 'kanayama', tune=('gains', 'mf'), progress=False)", r"fuzzy_pid"),
    # -- configurations and commands ------------------------------------------------------------------------
    A("cli no such config", "tune /nonexistent/x.toml", r"x.toml", cli=True),
    A("cli config is a FIFO", "!fifo tune {tmp}/c.toml", r"FIFO", cli=True),
    A("cli config unknown section", "!config [outputt]\nx = 1\n;tune {tmp}/c.toml", r"outputt", cli=True),
    A("cli config output section keys", "!config [output]\nfolder = 'x'\n;tune {tmp}/c.toml", r"output", cli=True),
    A("cli config bad toml", "!config [reference\n;tune {tmp}/c.toml", r"line \d+", cli=True),
    A("cli config deep nesting", "!config x = " + "[" * 600 + "]" * 600 + "\n;tune {tmp}/c.toml", r".", cli=True),
    A("cli resume corrupt checkpoint", "!checkpoint [[[[\n;tune --resume {tmp}/c.toml --out {tmp}/out",
      r"checkpoint|corrupt|resume", cli=True),
    A("cli surface out is a folder", "!file {tmp}/a.fis\n" + PAPER_FIS + ";surface {tmp}/a.fis --out {tmp}",
      r"folder|directory", cli=True),
    A("cli plot missing result", "plot {tmp}/nothing.json", r"nothing.json", cli=True),
    A("cli verify not json", "!file {tmp}/r.json\nnot json\n;verify {tmp}/r.json", r"r.json", cli=True),
    A("cli unknown command", "tunee", r"tunee", cli=True),
    A("cli convert onto an existing file", "!file {tmp}/a.fis\n" + PAPER_FIS + ";convert {tmp}/a.fis {tmp}/a.fis",
      r"exists|force", cli=True),
    A("cli plot result with a field missing",
      "!python r = tune(REF, 'kanayama', optimizer='pso', n=4, generations=1, progress=False, compare_baseline=False)\n"
      "p = r.save(os.path.join(tmp, 'r.json'))\n"
      "from fpid_core.tuning.container import RESULT_FORMAT, read_container, write_container\n"
      "doc = read_container(p, RESULT_FORMAT, 'r'); del doc['settings']['controller']\n"
      "write_container(p, RESULT_FORMAT, doc)\n;plot {tmp}/r.json --out {tmp}/plots", r"controller", cli=True),
    A("simulate diverging writes strict JSON",
      "cfg = os.path.join(tmp, 'c.toml'); open(cfg, 'w').write(\"[reference]\\npath = 'circle'\\nradius = 1.0\\n"
      "speed = 0.2\\nduration = 4.0\\n[controller]\\nkind = 'pid'\\ngains = [\" + ', '.join(['-50.0'] * 18) + \"]\\n\"); "
      "from fpid_core.cli.main import main; main(['simulate', cfg, '--out', os.path.join(tmp, 'o'), '--no-plots']); "
      "import json; text = open(os.path.join(tmp, 'o', 'simulation.json')).read(); "
      "json.loads(text, parse_constant=lambda c: (_ for _ in ()).throw(ValueError('non-strict JSON: ' + c)))", None),

    A("cli study empty axis", "!file {tmp}/s.toml\nname = 's'\n[axes]\npaths = []\ncontrollers = ['kanayama']\n"
      "optimizers = ['default']\nseeds = [0]\n;study {tmp}/s.toml --workers 0", r"paths", cli=True),
    # -- the third pass's surfaces: outputs that are not regular files, hostile names, huge or escaping specs,
    # -- result files that are not what they say, sizes and nesting (each refused before any work) ------------
    A("cli bound out onto a device", "bound --case infinity --starts 1 --max-nfev 3 --out /dev/null",
      r"/dev/null", cli=True),
    A("cli convert onto a FIFO", "!python os.mkfifo(os.path.join(tmp, 'x.fll')); "
      "fpid_core.write_fis(FLC, os.path.join(tmp, 'a.fis'))\n;convert {tmp}/a.fis {tmp}/x.fll --force",
      r"FIFO|x.fll", cli=True),
    A("cli convert onto a symlink", "!python fpid_core.write_fis(FLC, os.path.join(tmp, 'a.fis')); "
      "os.symlink(os.path.join(tmp, 'elsewhere'), os.path.join(tmp, 'x.fll'))\n;convert {tmp}/a.fis {tmp}/x.fll --force",
      r"link|x.fll", cli=True),
    A("export-c hostile names stay in their comments",
      "import dataclasses; from fpid_core import codegen; f = paper_flc(); "
      "f = FIS('t', 'mamdani', inputs=[dataclasses.replace(f.inputs[0], name='*/ int x; /*'), f.inputs[1]], "
      "outputs=list(f.outputs), rules=f.rules, and_method=f.and_method, or_method=f.or_method, defuzz=f.defuzz, "
      "imp_method=f.imp_method, agg_method=f.agg_method); text = codegen.export_fis(f, 'flc').files['flc.c']; "
      "assert '*/ int x; /*' not in text, 'the name reached the C unescaped'", None),
    A("cli study monte carlo 1e12 runs", _study("[monte_carlo]\nn = 1000000000000\n"), r"n|monte_carlo|limit",
      cli=True),
    A("cli study a huge delay", _study("[monte_carlo]\nn = 2\n[monte_carlo.perturb]\n"
                                       "delay_steps = { choice = [1000000000] }\n"), r"delay", cli=True),
    A("cli study 100000 workers", _study(workers=100000), r"workers", cli=True),
    A("cli study name leaves the folder", _study(name="../escape"), r"name", cli=True),
    A("gains_from a FIFO", "!python open(os.path.join(tmp, 'c.toml'), 'w').write(\"[reference]\\npath = 'circle'\\n"
      "radius = 1.0\\nspeed = 0.2\\n[controller]\\nkind = 'kanayama'\\ngains_from = 'g.json'\\n\"); "
      "os.mkfifo(os.path.join(tmp, 'g.json'))\n;simulate {tmp}/c.toml --out {tmp}/o --no-plots", r"FIFO|g.json",
      cli=True),
    A("load_result deeply nested JSON", "p = os.path.join(tmp, 'r.json'); open(p, 'w').write('[' * 100000 + ']' * 100000); "
      "fpid_core.load_result(p)", r"r.json|JSON|deep|nest"),
    A("load_result of another schema", "import json; p = os.path.join(tmp, 'r.json'); "
      "json.dump({'schema': 'fpid-other/9', 'content': {}}, open(p, 'w')); fpid_core.load_result(p)",
      r"schema|not an fpid"),
    A("evaluate 1e9 output samples", "FLC.evaluate(np.zeros((1, 2)), samples=10**9)", r"samples"),
    A("simulate a 1e9-sample delay", "simulate(REF, Kanayama(), Robot(delay_steps=10**9))", r"delay_steps"),
    A("fll rule nested 5000 deep", "from fpid_core.fuzzy.fll import loads_fll; loads_fll('Engine: e\\nInputVariable: x\\n"
      "  range: 0 1\\n  term: a Triangle 0 0.5 1\\nOutputVariable: y\\n  range: 0 1\\n  defuzzifier: Centroid 100\\n"
      "  term: b Triangle 0 0.5 1\\nRuleBlock: r\\n  rule: if ' + '(' * 5000 + 'x is a' + ')' * 5000 + ' then y is b\\n')",
      r"line 10"),
    A("limits negative samples", "fpid_core.Limits(samples=-1)", r"samples"),
]

CHILD = r"""
import contextlib, io, json, os, re, resource, sys, tempfile, traceback
resource.setrlimit(resource.RLIMIT_AS, (int(float(sys.argv[1]) * 2**30), resource.RLIM_INFINITY))
attacks = json.loads(sys.stdin.readline())
# The answers go to a private copy of stdout; whatever an attack prints (Python or C) goes nowhere.
proto = os.fdopen(os.dup(1), "w")
os.dup2(os.open(os.devnull, os.O_WRONLY), 1)
sys.stdout = open(os.devnull, "w")
ns = {}
exec(SETUP, ns)
from fpid_core.cli.main import main as fpid_main

def prepare(spec, tmp):
    # "!kind content;command": a file the command reads, then (after the last ";") the command line.
    if not spec.startswith("!"):
        return spec
    head, command = spec[1:].rsplit(";", 1) if ";" in spec else (spec[1:], "")
    kind, _, body = head.partition(" ")
    if kind == "python":  # code that prepares the files, with tmp and SETUP's names
        exec(body, dict(ns, tmp=tmp))
        return command.format(tmp=tmp)
    if kind == "fifo":
        os.mkfifo(os.path.join(tmp, "c.toml"))
        return body.strip().format(tmp=tmp)
    if kind == "config":
        with open(os.path.join(tmp, "c.toml"), "w") as f:
            f.write(body.replace("\\n", "\n"))
    elif kind == "checkpoint":
        with open(os.path.join(tmp, "c.toml"), "w") as f:
            f.write("[reference]\npath = 'circle'\nradius = 1.0\nspeed = 0.2\nduration = 4.0\n")
        os.makedirs(os.path.join(tmp, "out"), exist_ok=True)
        with open(os.path.join(tmp, "out", "checkpoint.json"), "w") as f:
            f.write(body)
    elif kind == "file":
        path, _, content = body.partition("\n")
        with open(path.format(tmp=tmp), "w") as f:
            f.write(content)
    return command.format(tmp=tmp)

def judge(name, code, expect, cli):
    tmp = tempfile.mkdtemp(prefix="fpid-attack-")
    if cli:
        argv = prepare(code, tmp).split()
        err, out = io.StringIO(), io.StringIO()
        try:
            with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
                status = fpid_main(argv)
        except SystemExit as e:
            status = e.code
        except MemoryError:
            return "memory", "MemoryError"
        except BaseException as e:
            return "unclear", "raised out of main: " + "".join(traceback.format_exception_only(type(e), e)).strip()
        text = err.getvalue()
        if "Traceback" in text:
            return "unclear", "printed a traceback: " + text.strip().splitlines()[-1]
        if status in (0, None):
            return "silent", "exit status 0"
        if not re.search(expect, text):
            return "unclear", f"exit {status}, stderr {text.strip()[:300]!r} does not match {expect!r}"
        return "ok", f"exit {status}: {text.strip().splitlines()[-1][:200] if text.strip() else ''}"
    env = dict(ns, tmp=tmp)
    try:
        exec(code, env)
    except MemoryError:
        return "memory", "MemoryError"
    except BaseException as e:
        kind = type(e).__name__
        msg = str(e)
        if expect is None:
            return "refused", f"{kind}: {msg[:300]}"
        if not any(c.__name__ in CLEAR for c in type(e).__mro__):
            return "unclear", f"{kind}: {msg[:300]}"
        if not re.search(expect, msg):
            return "unclear", f"{kind}: {msg[:300]!r} does not match {expect!r}"
        return "ok", f"{kind}: {msg[:200]}"
    if expect is not None:
        return "silent", "no error"
    import numpy as np
    result = env.get("result")
    if result is not None:
        arr = np.asarray(result, dtype=float)
        if not np.all(np.isfinite(arr)):
            return "silent", f"non-finite result {arr.ravel()[:4].tolist()}"
    return "ok", "result"

for i, (name, code, expect, cli) in enumerate(attacks):
    print(json.dumps({"start": i}), file=proto, flush=True)
    outcome, detail = judge(name, code, expect, cli)
    print(json.dumps({"done": i, "outcome": outcome, "detail": detail}), file=proto, flush=True)
"""


def _one_child(attacks: list[Attack], todo: list[int], child_src: str, timeout: float, memory_gib: float,
               results: list[dict]) -> int | None:
    """Run ``todo`` in one child, appending to ``results``; the position in ``todo`` of the attack it died or hung
    on, with its outcome appended, or None when it finished them all."""
    payload = json.dumps([[attacks[i].name, attacks[i].code, attacks[i].expect, attacks[i].cli] for i in todo])
    with subprocess.Popen([sys.executable, "-c", child_src, str(memory_gib)], stdin=subprocess.PIPE,
                          stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                          env={**os.environ, "PYTHONWARNINGS": "ignore"}) as proc, \
            selectors.DefaultSelector() as sel:
        assert proc.stdin is not None and proc.stdout is not None
        proc.stdin.write(payload.encode() + b"\n")
        proc.stdin.flush()
        sel.register(proc.stdout, selectors.EVENT_READ)
        current, finished, pending = 0, 0, b""
        deadline = time.monotonic() + timeout + 30  # the first attack also pays for the imports
        outcome = detail = ""
        while not outcome:
            # Raw reads: a buffered reader may hold lines that select() no longer sees on the pipe.
            if not sel.select(max(0.0, deadline - time.monotonic())):
                proc.kill()
                outcome, detail = "hang", f"no answer within {timeout:g} s"
                break
            chunk = os.read(proc.stdout.fileno(), 1 << 16)
            if not chunk:
                code = proc.wait()
                outcome = "memory" if code == -9 else "crash"
                detail = f"the interpreter died (exit {code})"
                break
            *lines, pending = (pending + chunk).split(b"\n")
            for line in lines:
                msg = json.loads(line)
                if "start" in msg:
                    current = msg["start"]
                    deadline = time.monotonic() + timeout
                    continue
                results.append({"name": attacks[todo[msg["done"]]].name, "outcome": msg["outcome"],
                                "detail": msg["detail"]})
                finished += 1
                if finished == len(todo):
                    return None
    results.append({"name": attacks[todo[current]].name, "outcome": outcome, "detail": detail})
    return current


def run(attacks: list[Attack], timeout: float, memory_gib: float) -> list[dict]:
    """Every attack's outcome, in order; the child is restarted after a crash or a hang."""
    results: list[dict] = []
    todo = list(range(len(attacks)))
    child_src = f"SETUP = {SETUP!r}\nCLEAR = {CLEAR!r}\n" + CHILD
    while todo:
        stopped = _one_child(attacks, todo, child_src, timeout, memory_gib, results)
        if stopped is None:
            break
        todo = todo[stopped + 1:]
    return results


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("-k", default="", help="only the attacks whose name contains this")
    ap.add_argument("--list", action="store_true", help="print the attacks' names and exit")
    ap.add_argument("--timeout", type=float, default=20.0, help="seconds per attack before it counts as a hang")
    ap.add_argument("--memory", type=float, default=4.0, help="the child's address-space cap [GiB]")
    ap.add_argument("--json", help="also write every outcome to this file")
    a = ap.parse_args(argv)
    chosen = [x for x in ATTACKS if a.k in x.name]
    if a.list:
        print("\n".join(x.name for x in chosen))
        return 0
    results = run(chosen, a.timeout, a.memory)
    counts = {o: sum(r["outcome"] == o for r in results) for o in OUTCOMES}
    for r in results:
        if r["outcome"] != "ok":
            print(f"{r['outcome']:8s} {r['name']}: {r['detail']}")
    print(f"{len(results)} attacks: " + ", ".join(f"{n} {o}" for o, n in counts.items()))
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"counts": counts, "results": results}, f, indent=1)
    return 0 if counts["ok"] == len(results) else 1


if __name__ == "__main__":
    sys.exit(main())
