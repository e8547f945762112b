"""Writes measured.csv beside this file: the "measured" input-output data of examples/fit/fit.toml.

The plant being identified is the paper's FLC with narrower input sets (sigma 0.8 of the paper's) and its output
sets moved out by 10 %, sampled on 300 random points of [-1, 1]^2 with a little measurement noise (0.005
standard deviation) on the output: what a user would measure on an existing controller. Run it again to
regenerate the file (seeded: the same bytes).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fpid_core.fuzzy import paper_flc, tunable


def main() -> None:
    t = tunable(paper_flc())
    x = t.vector()
    for i, name in enumerate(t.names):  # gaussmf parameters: .0 the sigma, .1 the centre
        if name.startswith("input.") and name.endswith(".0"):
            x[i] *= 0.8
        elif name.startswith("output.") and name.endswith(".1"):
            x[i] *= 1.1
    plant = t.apply(x)
    rng = np.random.default_rng(2026)
    points = rng.uniform(-1.0, 1.0, size=(300, 2))
    u = plant.evaluate(points) + 0.005 * rng.standard_normal(300)
    rows = "\n".join(f"{a:.6f},{b:.6f},{c:.6f}" for (a, b), c in zip(points, u))
    Path(__file__).with_name("measured.csv").write_text("E,CE,u\n" + rows + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
