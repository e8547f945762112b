"""Speed of the generated C controller against the core's own, per closed-loop step, in the same run.

The paper fuzzy PID with the benchmarks' fixed gains (tuned_gains.inc) on the infinity path (1001 steps),
run by fpid's C++ rollout four ways: the core's FuzzyPID, and the exported C code (exact double, exact
single, and the 65 x 65 single-precision table form) called through function pointers. Each is the median of
``--repeats`` rollouts after a warm-up; ratios are to the core in the same run. Writes bench/raw/codegen.json
and prints a markdown table. Needs a C compiler (cc, gcc, clang or $CC).

Run from the repository root: ``python bench/compare_codegen.py [--repeats 30] [--out bench/raw]``
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np

import fpid_core
from fpid_core import codegen
from fpid_core.trajectories import infinity

sys.path.insert(0, str(Path(__file__).resolve().parent))
from compare_tuning import tuned_gains  # noqa: E402  (the one reader of tuned_gains.inc)
from report import md_table  # noqa: E402  (the benchmarks' one markdown table)


def per_step(ref, controller, repeats: int) -> float:
    fpid_core.simulate(ref, controller)  # warm-up: first-touch allocations, the engine's caches
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fpid_core.simulate(ref, controller)
        times.append(time.perf_counter() - t0)
    return statistics.median(times) / (len(ref.t) - 1)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=30)
    ap.add_argument("--out", default="bench/raw")
    args = ap.parse_args()
    if codegen.find_compiler() is None:
        print("no C compiler: nothing to measure", file=sys.stderr)
        return 1
    ref = infinity()
    core = fpid_core.FuzzyPID(tuned_gains())
    forms = {
        "core FuzzyPID (C++)": core,
        "generated C, exact double": codegen.compile_and_load(codegen.export_controller(core, "bench_d")),
        "generated C, exact single": codegen.compile_and_load(codegen.export_controller(core, "bench_s", "single")),
        "generated C, table 65 x 65 single": codegen.compile_and_load(
            codegen.export_controller(core, "bench_t", "single", form="table", grid=65)),
    }
    load = os.getloadavg()
    results = {name: per_step(ref, c, args.repeats) for name, c in forms.items()}
    base = results["core FuzzyPID (C++)"]
    record = {
        "machine": {"processor": platform.processor() or platform.machine(), "cores": os.cpu_count(),
                    "python": platform.python_version(), "numpy": np.__version__, "fpid": fpid_core.__version__,
                    "compiler": codegen.find_compiler(), "flags": list(codegen.DEFAULT_FLAGS),
                    "load_average_before": load},
        "path": "infinity (1001 steps)", "repeats": args.repeats,
        "per_step_s": results, "ratio_to_core": {k: v / base for k, v in results.items()},
    }
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "codegen.json").write_text(json.dumps(record, indent=1) + "\n")
    print(f"load average before: {load[0]:.2f}, {load[1]:.2f}, {load[2]:.2f}; compiler {record['machine']['compiler']} "
          f"{' '.join(codegen.DEFAULT_FLAGS)}")
    print(md_table(["controller in fpid's C++ rollout", "per step", "vs the core"],
                   [[name, f"{v * 1e6:.2f} us", f"{v / base:.2f}x"] for name, v in results.items()]))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
