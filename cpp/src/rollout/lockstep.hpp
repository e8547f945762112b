// Private: the population cost's rollouts stepped in lockstep, and what each rollout adds to its row's cost.
#pragma once

#include <cstddef>
#include <vector>

#include "fpid/rollout/population.hpp"

namespace fpid::detail {

// What a rollout of row i on scenario sc adds: its outcome, when outcomes are asked for, and weight x cost.
void account(const SimResult& r, const Scenario& sc, const CostOptions& o, RolloutOutcome* outcome, double& total);

// The prototype as a FuzzyPID when the population can step in lockstep: all six blocks on one type-1 FLC whose
// evaluate_many batches (Engine::batches_many), either the prototype's for every row or, with FlcTuning, the
// row's copy of tuning->flc; and lockstep not turned off (CostOptions::lockstep, the environment variable
// FPID_LOCKSTEP=off). Null otherwise.
const FuzzyPID* lockstep_prototype(const Controller& prototype, const FlcTuning* tuning, const CostOptions& o);

// costs[i] (and outcomes) for rows [begin, end), all their rollouts advancing one sample together and the
// 6 x (rollouts still running) inferences of a sample in one call: evaluate_many on the shared FLC, or with
// `tuning` evaluate_systems on the rows' systems. Inputs already validated.
void lockstep_rows(const std::vector<Scenario>& scenarios, const FuzzyPID& prototype, const FlcTuning* tuning,
                   const double* gains, std::size_t n_gains, std::size_t begin, std::size_t end,
                   const RobotParams& robot, const CostOptions& options, const SimOptions& sim, double* costs,
                   std::vector<RolloutOutcome>* outcomes);

}  // namespace fpid::detail
