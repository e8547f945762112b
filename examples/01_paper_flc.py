"""Example 1: the paper's fuzzy logic controller (Table 1, Fig. 5)
===============================================================

Builds the 49-rule Mamdani controller, evaluates one point and a whole grid in one batch call, looks inside one
inference, and saves its control surface (with matplotlib, installed with fpid).

Run: ``python examples/01_paper_flc.py``
"""

import numpy as np

import fpid_core

flc = fpid_core.paper_flc()
print(flc)

# One inference: E = 0.3, CE = -0.2 (both already scaled to [-1, 1]).
print("u(0.3, -0.2) =", flc.evaluate([0.3, -0.2]))

# A batch: the whole 101 x 101 surface in one call, GIL released, all cores.
e = np.linspace(-1, 1, 101)
E, CE = np.meshgrid(e, e)
U = flc.evaluate(np.column_stack([E.ravel(), CE.ravel()])).reshape(E.shape)
print(f"surface: min {U.min():+.4f}, max {U.max():+.4f}, u(0, 0) = {U[50, 50]:+.1e}")

# Inside one inference: which rules fired and how strongly.
tr = flc.trace([0.3, -0.2])
strongest = np.argsort(tr.firing_strengths)[::-1][:3]
for r in strongest:
    rule = flc.rules[r]
    names = [flc.inputs[i].mfs[k - 1].name for i, k in enumerate(rule.antecedent)]
    print(f"rule {r + 1:2d}: E is {names[0]:2s} and CE is {names[1]:2s} -> strength {tr.firing_strengths[r]:.3f}")

from fpid_core import plotting

try:
    # The package's surface figure on the same 101 x 101 grid: labelled axes, ticks that do not collide.
    plotting.plot_surface(flc, kind="both", resolution=101, path="paper_flc_surface.png", dpi=120)
except ImportError:  # plotting needs matplotlib (installed with fpid)
    print("matplotlib not installed: skipping the surface plot")
else:
    print("saved paper_flc_surface.png")
