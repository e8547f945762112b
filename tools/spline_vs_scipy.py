"""Why fpid keeps its own cubic spline: it against scipy.interpolate.CubicSpline on random knots.

Prints, per boundary condition, the largest difference of values and derivatives relative to the data's
scale, and how many of the evaluated points are bit-identical. scipy solves the spline's system with LAPACK
(banded LU), whose last bits depend on the BLAS/LAPACK build a wheel links; fpid's Thomas elimination is
plain float arithmetic, the same bits on every install. Run: python tools/spline_vs_scipy.py
"""

from __future__ import annotations

import platform

import numpy as np
import scipy
from scipy import interpolate

from fpid_core.trajectories import CubicSpline


def main() -> None:
    rng = np.random.default_rng(0)
    print(f"numpy {np.__version__}, scipy {scipy.__version__}, {platform.machine()}")
    for bc in ("not-a-knot", "natural"):
        worst, same, total = 0.0, 0, 0
        for _ in range(200):
            n = int(rng.integers(4, 400))
            knots = np.cumsum(rng.uniform(0.01, 1.0, n))
            values = rng.normal(size=(n, 2))
            t = np.linspace(knots[0], knots[-1], 1000)
            ours = CubicSpline(knots, values, bc=bc)
            theirs = interpolate.CubicSpline(knots, values, bc_type=bc)
            scale = np.max(np.abs(values))
            for d in (0, 1, 2):
                a, b = ours(t, d), theirs(t, d)
                worst = max(worst, float(np.max(np.abs(a - b)) / scale))
                same += int(np.sum(a == b))
                total += a.size
        print(f"{bc:11s}: max |ours - scipy| / max|data| = {worst:.2e}; bit-identical {same}/{total} "
              f"({100 * same / total:.1f} %)")


if __name__ == "__main__":
    main()
