"""Example 1: the paper's fuzzy logic controller (Table 1, Fig. 5).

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

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib not installed: skipping the surface plot")
else:
    fig = plt.figure(figsize=(6, 4.5))
    ax = fig.add_subplot(projection="3d")
    ax.plot_surface(E, CE, U, cmap="viridis", linewidth=0)
    ax.set_xlabel("E (scaled error)")
    ax.set_ylabel("CE (scaled change of error)")
    ax.set_zlabel("u (FLC output)")
    ax.set_title("Paper FLC control surface (centroid, 101 samples)")
    fig.tight_layout()
    fig.savefig("paper_flc_surface.png", dpi=120)
    print("saved paper_flc_surface.png")
