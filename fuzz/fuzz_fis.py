"""Coverage-guided fuzzing of the .fis reader and the engine behind it (atheris, libFuzzer for Python).

Each input is decoded as text and given to ``loads_fis``. The target fails (and libFuzzer saves the input) when:

- ``loads_fis`` raises anything but ``FisParseError``, or a ``FisParseError`` without a valid line number;
- an accepted system evaluates to a non-finite value at in-range inputs (outside the one IEEE limit: a Sugeno
  ``linear`` term whose value exceeds the double range), or a Mamdani output leaves its output range;
- writing the system and reading it back does not give the same system;
- the interpreter crashes (a segfault or abort in the C++ core is reported by libFuzzer as a deadly signal).

Usage (see fuzz/README.md)::

    python fuzz/fuzz_fis.py -max_total_time=20          # seeds: tests/data and tests/fuzz_corpus
    python fuzz/fuzz_fis.py WORK_DIR SEED_DIR ... [libFuzzer flags]

Without a corpus directory on the command line, new inputs go to a temporary directory (the committed corpus is
only read).
"""

from __future__ import annotations

import os
import sys
import tempfile
from pathlib import Path

import atheris

with atheris.instrument_imports(include=["fpid_core"]):
    from fpid_core.fuzzy import FisParseError, dumps_fis, loads_fis

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
SEEDS = [ROOT / "tests" / "data", ROOT / "tests" / "fuzz_corpus"]
U = np.array([0.0, 1e-9, 0.25, 0.5, 0.75, 1.0 - 1e-9, 1.0])


def _inputs(fis) -> np.ndarray:
    cols = []
    for k, v in enumerate(fis.inputs):
        lo, hi = v.range
        with np.errstate(over="ignore"):
            cols.append(np.roll(lo * (1.0 - U) + hi * U, k))
    return np.column_stack(cols)


def _term_overflows(fis, X: np.ndarray) -> np.ndarray:
    bad = np.zeros(len(X), dtype=bool)
    with np.errstate(over="ignore", invalid="ignore"):
        for v in fis.outputs:
            for mf in v.mfs:
                if mf.type == "linear":
                    p = np.array(mf.params)
                    bad |= ~np.isfinite(np.abs(X) @ np.abs(p[:-1]) + abs(p[-1]))
    return bad


def TestOneInput(data: bytes) -> None:  # noqa: N802 - atheris' name
    text = data.decode("utf-8", errors="replace")
    try:
        fis = loads_fis(text)
    except FisParseError as e:
        n_lines = text.replace("\r\n", "\n").replace("\r", "\n").count("\n") + 1
        if e.line is None or not 1 <= e.line <= n_lines or not e.message:
            raise AssertionError(f"FisParseError without a valid line ({e.line} of {n_lines}): {e}") from e
        return
    X = _inputs(fis)
    ok = ~_term_overflows(fis, X)
    for sampling in ("linspace", "midpoint"):
        Y = np.asarray(fis.evaluate(X, sampling=sampling, threads=1)).reshape(len(X), -1)
        if not np.all(np.isfinite(Y[ok])):
            raise AssertionError(f"non-finite output ({sampling}): {Y.tolist()}")
        if fis.type == "mamdani":
            for o, v in enumerate(fis.outputs):
                if not (np.all(Y[:, o] >= v.range[0]) and np.all(Y[:, o] <= v.range[1])):
                    raise AssertionError(f"output {o} leaves its range {v.range}: {Y[:, o].tolist()}")
    try:
        again = loads_fis(dumps_fis(fis))
    except ValueError as e:  # a name the writer cannot store (a quote or line break) is refused, by design
        if "cannot be written" in str(e):
            return
        raise
    if again != fis:
        raise AssertionError("write + read changed the system")


def main(argv: list[str]) -> None:
    has_corpus = any(not a.startswith("-") for a in argv[1:])
    if not has_corpus:
        work = tempfile.mkdtemp(prefix="fpid-fuzz-")
        argv = [argv[0], work, *(str(s) for s in SEEDS if s.is_dir()), *argv[1:]]
        print(f"fuzz_fis: new inputs go to {work}", file=sys.stderr)
    if not any(a.startswith("-timeout=") for a in argv):
        argv.append("-timeout=20")  # one input taking this long [s] is a hang
    if not any(a.startswith("-dict=") for a in argv):
        argv.append(f"-dict={Path(__file__).resolve().parent / 'fis.dict'}")
    atheris.Setup(argv, TestOneInput)
    atheris.Fuzz()


if __name__ == "__main__":
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    main(sys.argv)
