#!/usr/bin/env python3
"""fuzzylite's own example systems, read by fpid and evaluated by both engines (docs/formats.md quotes it).

Usage: ``python tools/fuzzylite_examples.py FOLDER`` with FOLDER holding fuzzylite's ``.fll`` / ``.fcl``
examples, e.g. ``fuzzylite/examples`` of a checkout of fuzzylite 6.0 (they are not part of fpid). Needs a C++
compiler and fuzzylite 6 C++ (Debian ``libfuzzylite-dev``). Each file fpid reads is evaluated on a grid of 7
points per input (at most 3000 points) by fpid (integral defuzzifiers on the file's resolution, midpoint
sampling) and by fuzzylite (its importer, macheps 0), both in the same row order: fuzzylite on one engine from its
initial state, fpid's ``FIS.evaluate`` as the sequence it makes of a stateful system's batch (lock-previous
outputs, Functions reading outputs) from the same state; prints the files read, the reasons of the refusals with
the files refused for each, and the largest difference where fuzzylite's output is a number (it is NaN where
no rule fires: docs/formats.md quotes the result).
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import tempfile
from collections import Counter
from pathlib import Path

import numpy as np

from fpid_core.fuzzy import read_system
from fpid_core.report.formatting import md_table

HARNESS = Path(__file__).with_name("fuzzylite_harness.cpp")
_RESOLUTION = re.compile(r"(?:Centroid|Bisector|MeanOfMaximum|SmallestOfMaximum|LargestOfMaximum) (\d+)")


def main(folder: Path) -> None:
    files = sorted(p for p in folder.rglob("*") if p.suffix in (".fll", ".fcl"))
    with tempfile.TemporaryDirectory() as tmp:
        exe = Path(tmp) / "fl"
        subprocess.run(["c++", "-std=c++11", "-O1", str(HARNESS), "-lfuzzylite", "-o", str(exe)], check=True)
        refused: Counter[str] = Counter()
        refused_files: dict[str, list[str]] = {}
        rows, worst, nan_points = 0, 0.0, 0
        for path in files:
            try:
                fis = read_system(path)
            except ValueError as e:
                reason = re.sub(r"'[^' ]*'|\(line \d+\)|\(the inputs are .*\)", "...", str(e).split(": ", 2)[-1])
                refused[reason[:100]] += 1
                refused_files.setdefault(reason[:100], []).append(str(path.relative_to(folder)))
                continue
            m = _RESOLUTION.findall(path.read_text())
            samples = int(m[0]) if m else 100
            axes = [np.linspace(lo, hi, 7) for lo, hi in (v.range for v in fis.inputs)]
            X = np.array(np.meshgrid(*axes)).reshape(len(axes), -1).T
            if len(X) > 3000:
                X = X[np.random.default_rng(0).choice(len(X), 3000, replace=False)]
            stdin = "\n".join(" ".join(repr(float(v)) for v in row) for row in X) + "\n"
            out = subprocess.run([str(exe), path.suffix[1:], "eval", str(path)], input=stdin, capture_output=True,
                                 text=True, env=dict(os.environ, FL_MACHEPS="0"), check=True).stdout
            theirs = np.array([[float(t) for t in line.split()] for line in out.strip().split("\n")])
            ours = fis.evaluate(X, samples=samples, sampling="midpoint") if fis.type == "mamdani" else fis.evaluate(X)
            ours = np.asarray(ours).reshape(len(X), -1)
            nan = np.isnan(theirs)
            worst = max(worst, float(np.abs(np.where(nan, 0.0, theirs - ours)).max()))
            nan_points += int(nan.any(axis=1).sum())
            rows += 1
    print(f"{len(files)} files, {rows} read; largest |fpid - fuzzylite| {worst:.2g}; {nan_points} grid points "
          "where fuzzylite gives NaN (no rule fires)\n")
    print("\n".join(md_table(["refused because", "files", "which"],
                             [[k, str(v), ", ".join(refused_files[k])] for k, v in refused.most_common()])))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(Path(sys.argv[1]))
