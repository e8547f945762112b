"""Example 7: tune the FLC's sets with the gains, in closed loop, on the paper's robustness case
=============================================================================================

The same search as example 3 on the nominal infinity path plus its robustness case (start pose off the path,
wheel-sine disturbance), run twice at the same budget: on the 24 gains alone, and on the gains with the FLC's
sets (``tune=("gains", "mf")``: each variable's seven Gaussian sets kept symmetric about 0 with one sigma, 12
more numbers). Every candidate's FLC is changed in place in C++, so the second run costs about what the first
does. It prints both costs, how the sets moved, and each run's cells on the robustness case; docs/fis_tuning.md
has the comparison over several seeds.

Run: ``python examples/07_tune_fis.py`` (the default recipe's budget; a few minutes), ``--generations 20`` for a
quick look.

On the documentation site this example runs with ``--generations 20`` (the default recipe's by hand; the site's budget is set in
docs/_ext/fpid_sphinx.py), so the numbers printed there come from that smaller search.
"""

import argparse

import numpy as np

import fpid_core
from fpid_core import Scenario
from fpid_core.trajectories import infinity

parser = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
parser.add_argument("--generations", type=int, default=None, help="per optimizer stage (default: the recipe's)")
parser.add_argument("--seed", type=int, default=0)
args = parser.parse_args()

ref = infinity()
robust = Scenario(ref, (0.69, -0.02, np.pi / 2), "wheel_sine")
cases = [Scenario(ref), robust]
budget = {} if args.generations is None else {"generations": args.generations}

results = {}
for what in (("gains",), ("gains", "mf")):
    results[what] = fpid_core.tune(cases, tune=what, seed=args.seed, compare_baseline=False, **budget)
    r = results[what]
    print(f"tune={what}: cost {r.fun:.4g} after {r.nfev} candidates, {r.elapsed:.1f} s")

tuned = results[("gains", "mf")].fis
print("\ntuned sets (sigma, centre) of input E, against the paper's:")
for mf, paper in zip(tuned.inputs[0].mfs, fpid_core.paper_flc().inputs[0].mfs):
    print(f"  {mf.name:>3}: ({mf.params[0]:.3f}, {mf.params[1]:+.3f})   paper ({paper.params[0]:.3f}, {paper.params[1]:+.3f})")

print("\nrobustness case, MSE after the first update:")
for what, r in results.items():
    m = fpid_core.simulate(ref, r.controller(), initial_pose=robust.initial_pose,
                           disturbance=robust.disturbance).metrics["after_first_update"]
    print(f"  {'+'.join(what):>8}: x {m['mse_x']:.3g}  y {m['mse_y']:.3g}  theta {m['mse_theta']:.3g}")
