// Global-best particle swarm with Clerc-Kennedy constriction (Clerc & Kennedy 2002, IEEE TEC 6(1)):
//   v <- chi (v + c1 r1 .* (p_i - x) + c2 r2 .* (g - x)),  x <- x + v,   r1, r2 ~ U[0,1)^d
// with chi = 0.7298, c1 = c2 = 2.05 (phi = 4.1). Same interface, budget and result as the firefly.
//
// Per generation: evaluate all n particles (n evaluations), update personal and global bests, call the
// callback, then move. Initial positions uniform in the box, initial velocities (u - x0) / 2 with u uniform
// in the box (SPSO 2007). Optional velocity clamping |v_k| <= velocity_clamp * (hi_k - lo_k). A particle
// leaving the box is put back on the violated bound and that velocity component is zeroed.
// With max_evals < n * generations the last generation evaluates only its first particles.
// Random draws, in order: n x d positions, n x d velocity targets, then (r1, r2) per particle and coordinate.
// Units: positions and velocities (per generation) in the units of the bounds; chi, c1, c2 are dimensionless.
// The run-and-resume bookkeeping is the shared driver's (fpid/optimize/driver.hpp).
#pragma once

#include <cstdint>
#include <vector>

#include "fpid/optimize/objective.hpp"

namespace fpid::opt {

struct PsoOptions {
    std::size_t n = 20;
    std::size_t generations = 1000;
    double chi = 0.7298;  // constriction factor
    double c1 = 2.05;     // cognitive (personal best) weight
    double c2 = 2.05;     // social (global best) weight
    double velocity_clamp = 0.0;  // fraction of the bound width; 0 = no clamping
    std::size_t max_evals = 0;    // 0: n * generations
    std::uint64_t seed = 0;
};

void validate(const PsoOptions& o);

// `resume` as for firefly(); the state holds positions, velocities, personal bests, the index of the global
// best, the random stream's counter and the ledger.
Result pso(const BatchObjective& f, const std::vector<double>& lo, const std::vector<double>& hi,
           const PsoOptions& o, const Callback& cb = {}, const OptimizerState* resume = nullptr);

}  // namespace fpid::opt
