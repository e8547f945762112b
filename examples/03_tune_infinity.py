"""Example 3: tune the fuzzy PID on the infinity path and compare with the paper's Table 2
=======================================================================================

The paper's setting: 24 gains, firefly algorithm with 20 fireflies x 1000 generations (20,000 closed-loop
runs), alpha 0.5, beta_min 0.2, gamma 1, dt = 0.1 s, cost MSE_x + MSE_y + MSE_theta. Everything runs in C++
(the rollouts on all cores); a progress bar shows on a terminal, Ctrl-C stops early with the best gains so far,
and ``--checkpoint run.json`` lets a crashed run continue with ``--resume run.json`` to the same result.

Run: ``python examples/03_tune_infinity.py`` (the paper's budget; ~15 s to a few minutes depending on the
machine), ``--generations 100`` for a quick look, ``--normalized`` for distances on the bound-normalised box
(a throwaway prototype found it better; compare over several ``--seed``), ``--feedforward`` for the reference
speeds fed forward.
"""

import argparse

import fpid_core
from fpid_core.paper.published import TABLE2
from fpid_core.trajectories import infinity

parser = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
parser.add_argument("--generations", type=int, default=1000)
parser.add_argument("--fireflies", type=int, default=20)
parser.add_argument("--seed", type=int, default=0)
parser.add_argument("--threads", type=int, default=None)
parser.add_argument("--normalized", action="store_true", help="normalized_distance=True")
parser.add_argument("--feedforward", action="store_true")
parser.add_argument("--checkpoint", default=None)
parser.add_argument("--resume", default=None)
parser.add_argument("--save", default=None, help="write the TuneResult as JSON")
parser.add_argument("--plot", default="tune_infinity.png")
args = parser.parse_args()

ref = infinity(dt=0.1)
result = fpid_core.tune(
    ref,
    controller="fuzzy_pid",
    recipe="literal",  # the paper's run: 24 free gains, one firefly search, the paper's cost
    feedforward=args.feedforward,
    optimizer="firefly",
    seed=args.seed,
    n=args.fireflies,
    generations=args.generations,
    normalized_distance=args.normalized,
    threads=args.threads,
    checkpoint=args.checkpoint,
    resume=args.resume,
)
print(result)
print(
    f"wall time {result.elapsed:.1f} s for {result.nfev} closed-loop runs "
    f"({1e3 * result.elapsed / max(result.nfev, 1):.2f} ms each)"
)
if args.save:
    result.save(args.save)

sim = fpid_core.simulate(ref, result.controller())
paper = TABLE2["infinity"]
print(f"{'':10s} {'paper Table 2':>14s} {'k = 1..N':>14s} {'k = 0..N':>14s}")
for key, value in paper.items():
    print(f"{key:10s} {value:14.4g} {sim.metrics['after_first_update'][key]:14.4g} "
          f"{sim.metrics['all_samples'][key]:14.4g}")
print("(windows after_first_update = samples k = 1..N, the reading under which Table 2 is consistent, and "
      "all_samples = k = 0..N)")
print("gains:", ", ".join(f"{k}={v:.4g}" for k, v in result.gains.items()))

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib not installed: skipping the plots")
else:
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.5))
    ax1.plot(ref.x, ref.y, "b-", label="reference")
    ax1.plot(sim.x, sim.y, "r--", label="robot")
    ax1.set_aspect("equal")
    ax1.set_xlabel("x [m]")
    ax1.set_ylabel("y [m]")
    ax1.legend()
    ax1.set_title("infinity path, tuned fuzzy PID")
    ax2.semilogy(range(1, result.nit + 1), result.history)
    ax2.set_xlabel("generation")
    ax2.set_ylabel("best cost (MSE_x + MSE_y + MSE_theta)")
    ax2.set_title("convergence")
    fig.tight_layout()
    fig.savefig(args.plot, dpi=120)
    print("saved", args.plot)
