// The firefly algorithm exactly as Xin-She Yang's reference MATLAB code fa_ndim.m / ffa_move
// (Yang, Nature-Inspired Metaheuristic Algorithms, 2008/2010), the version the paper's parameters come from.
//
// Per generation (1-based g = 1..generations):
//   1. alpha *= alpha_decay^(1/generations)  (Yang's alpha_new, before the move; 0.5 -> 5.6e-5 over a run)
//   2. evaluate all n fireflies (n evaluations per generation)
//   3. stable sort ascending by cost; keep frozen copies xo, fo of positions and costs
//   4. for i = 1..n, for j = 1..n with f_i > fo_j:
//        r    = ||x_i - x_j||                     (live positions: x_j may already have moved this generation)
//        beta = (beta0 - beta_min) exp(-gamma r^2) + beta_min
//        x_i  = x_i (1 - beta) + xo_j beta + alpha (u - 0.5) .* (hi - lo),  u ~ U[0,1)^d
//      so the best firefly never moves and ties do not attract
//   5. clamp every coordinate to [lo, hi]
// Initial positions are uniform in the box. The result is the best point ever evaluated (Yang returns the
// best of the last generation, which is the same point whenever the objective is deterministic, since the
// best firefly never moves).
//
// Differences from fa_ndim.m, none of which changes an evaluated point:
// - the move after the last evaluated generation is skipped (fa_ndim.m moves, then never evaluates);
// - with max_evals < n * generations the last generation evaluates only its first max_evals mod n
//   fireflies (in the order of the previous ranking, i.e. the best-ranked ones) and the run ends there;
//   alpha follows the schedule of `generations` regardless, so truncating a run does not change its start.
// Random draws, in order: n x d for the initial population (row-major), then d per move in loop order.
// State (OptimizerState, for checkpoints): the sorted population and costs of the last evaluated generation,
// alpha after its decay, the random stream's counter and the ledger; the move is a function of these alone.
// The run-and-resume bookkeeping is the shared driver's (fpid/optimize/driver.hpp). Units: positions in the
// units of the bounds, alpha a fraction of the bound width, beta dimensionless.
#pragma once

#include <cstdint>
#include <vector>

#include "fpid/optimize/objective.hpp"

namespace fpid::opt {

struct FireflyOptions {
    std::size_t n = 20;              // fireflies
    std::size_t generations = 1000;  // Yang's MaxGeneration
    double alpha = 0.5;              // initial randomness, a fraction of the bound width
    double beta_min = 0.2;           // attractiveness floor
    double beta0 = 1.0;              // attractiveness at r = 0 (Yang fixes it to 1)
    double gamma = 1.0;              // light absorption, in [1 / (units of x)^2] unless normalized_distance
    // alpha is multiplied by alpha_decay^(1/generations) once per generation; Yang: 1e-4 / 0.9. 1 = constant.
    double alpha_decay = 1e-4 / 0.9;
    // Measure r on coordinates scaled to the unit box, (x - lo) / (hi - lo), so gamma means the same for
    // every parameter whatever its units. Off in Yang's code (raw distances).
    bool normalized_distance = false;
    std::size_t max_evals = 0;  // 0: n * generations
    std::uint64_t seed = 0;
};

// Throws std::invalid_argument for bad options or bounds (before any evaluation).
void validate(const FireflyOptions& o);

// With `resume` (a state from Result::state or Progress::state of a run with the same options, bounds and
// objective), the run continues from that state and ends exactly as the uninterrupted run would have; the
// seed is then unused (the state holds the random stream's position). Throws std::invalid_argument if the
// state does not fit (see validate_state).
Result firefly(const BatchObjective& f, const std::vector<double>& lo, const std::vector<double>& hi,
               const FireflyOptions& o, const Callback& cb = {}, const OptimizerState* resume = nullptr);

}  // namespace fpid::opt
