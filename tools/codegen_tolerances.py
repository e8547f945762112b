"""The numbers docs/codegen.md quotes for the approximate forms of generated C: single precision and the lookup
table, against the core (the exact double form is the core's bits, which tests/test_codegen.py asserts).

Run: ``python tools/codegen_tolerances.py`` (needs a C compiler; takes about a minute).
"""

import numpy as np

import fpid_core
from fpid_core import codegen
from fpid_core.trajectories import infinity, star

flc = fpid_core.paper_flc()
X = np.random.default_rng(0).uniform(-1.2, 1.2, (100_000, 2))
single = codegen.compile_and_load(codegen.export_fis(flc, "flc", "single"))
print(f"paper FLC, float, 1e5 points in [-1.2, 1.2]^2: max |error| = {np.max(np.abs(single(X) - flc.evaluate(X))):.2g}")
for n in (17, 33, 65, 129):
    src = codegen.export_fis(flc, "flc", form="table", grid=n)
    print(f"paper FLC, table {n} x {n}: max deviation over the dense grid = {src.deviation:.2g}, "
          f"{n * n * 8 / 1024:.1f} kB in double, {n * n * 4 / 1024:.1f} kB in float")

# A stable hand-set fuzzy PID (robot-frame errors, feed-forward), the one tests/test_codegen.py uses.
gains = np.array([[2, 0.1, -0.2, -0.5], [2, 0.1, -0.2, -0.5], [4, 0.1, 0, -0.4], [4, 0.1, 0, 0.4],
                  [2, 0.05, 0, -0.3], [2, 0.05, 0, 0.3]], float)
ctl = fpid_core.FuzzyPID(gains, feedforward=True)
for form, precision in (("exact", "single"), ("table", "double"), ("table", "single")):
    gen = codegen.compile_and_load(codegen.export_controller(ctl, "ctl", precision, form=form))
    for name, ref in (("infinity", infinity()), ("star", star())):
        a, b = fpid_core.simulate(ref, ctl), fpid_core.simulate(ref, gen)
        rel = [abs(b.metrics["after_first_update"][c] / a.metrics["after_first_update"][c] - 1)
               for c in ("mse_x", "mse_y", "mse_theta")]
        print(f"closed loop, {form} {precision}, {name}: MSE x, y, theta relative change "
              + ", ".join(f"{r:.2g}" for r in rel))
