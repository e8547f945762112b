"""Example 6: a tuned controller as C code, and the proof that it is the same controller
=====================================================================================

Tunes the paper's fuzzy PID on the infinity path (a small budget; raise --generations for a good controller),
writes it as C99 (tracker.h, tracker.c: tracker_init / tracker_reset / tracker_step, only <math.h>) into
./fpid-export, compiles it with the system's C compiler, runs the compiled code in fpid's own closed loop and
compares; then the lookup-table form for small targets, with its measured deviation.

Run: ``python examples/06_export_c.py [--generations 20]``
"""

import argparse

import numpy as np

import fpid_core
from fpid_core import codegen
from fpid_core.trajectories import infinity

parser = argparse.ArgumentParser()
parser.add_argument("--generations", type=int, default=5)
args = parser.parse_args()

ref = infinity()
result = fpid_core.tune(ref, "fuzzy_pid", seed=0, recipe="literal", generations=args.generations, threads=1,
                        progress=False, compare_baseline=False)
src = codegen.export_result(result, "tracker")  # or codegen.export_controller(controller, "tracker")
for path in src.write("fpid-export", force=True):
    print("wrote", path)
print(src.header.split("*/")[0])  # the header comment: version, FLC, settings, gains, the robot tuned on

if codegen.find_compiler() is None:
    raise SystemExit("no C compiler found (cc, gcc, clang or $CC): the files are written, nothing compiled")
generated = codegen.compile_and_load(src)  # a controller fpid's C++ rollout steps through function pointers
tuned = fpid_core.simulate(ref, result.controller())
in_c = fpid_core.simulate(ref, generated)
print("same poses to the bit:", np.array_equal(tuned.pose, in_c.pose),
      " MSE x", tuned.metrics["after_first_update"]["mse_x"], in_c.metrics["after_first_update"]["mse_x"])

table = codegen.export_result(result, "tracker_table", "single", form="table", grid=65)
print(f"table form (float, 65 x 65): max deviation from the exact FLC {table.deviation:.3g}")
for row in codegen.closed_loop_check(result, table):
    print("  closed loop MSE x, y, theta:", [f"{row[c]:.3g} -> {row['generated_' + c]:.3g}" for c in ("mse_x", "mse_y", "mse_theta")])
