"""Example 5: tune the fuzzy system itself, fitted to input-output data
====================================================================

A "measured" system: the paper's FLC with other set widths and centres (still symmetric). We sample it on a
grid, then fit the paper FLC to those samples: `fuzzy.tunable` says what may change (here each variable's
seven Gaussian sets, kept symmetric about 0 with one shared sigma: 4 numbers per variable, 12 in all) and
`fpid_core.fit` searches them (bounded least squares from the paper's sets). Held-out points check the fit.

Run: ``python examples/05_fit_fis.py``
"""

import numpy as np

import fpid_core
from fpid_core.fuzzy import paper_flc, tunable

t = tunable(paper_flc())
for kind, variable in (("input", "E"), ("input", "CE"), ("output", "u")):
    t.symmetric(kind, variable)
print("searched:", ", ".join(t.names))

measured = t.apply([0.12, -0.95, -0.6, -0.3, 0.16, -0.9, -0.7, -0.35, 0.13, -0.97, -0.62, -0.28])
grid = np.linspace(-1.0, 1.0, 15)
X = np.array([(e, ce) for e in grid for ce in grid])
X_held_out = np.random.default_rng(0).uniform(-1.0, 1.0, (500, 2))

result = fpid_core.fit(paper_flc(), X, measured.evaluate(X), tunable=t,
                       X_validation=X_held_out, y_validation=measured.evaluate(X_held_out))
print(f"RMSE on the grid {result.rmse:.2e}, on held-out points {result.rmse_validation:.2e}, "
      f"{result.nfev} evaluations, {result.elapsed:.1f} s")
for name, found, true in zip(t.names, result.x, t.vector(measured)):
    print(f"  {name:16s} {found:+.6f}  (measured system: {true:+.6f})")

# The fitted system is an ordinary FIS: save it for MATLAB, or use it as the FLC of a FuzzyPID.
controller = fpid_core.FuzzyPID(np.ones(24), result.fis)
