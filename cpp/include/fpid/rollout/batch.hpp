// A batch of rollouts of one controller on one reference, each run on its own robot, from its own start and
// under its own disturbance: the Monte Carlo evaluation of a tuned controller, on worker threads.
// Units as in rollout.hpp: poses [m] and [rad], disturbances [m/s], dt [s].
#pragma once

#include <cstddef>
#include <vector>

#include "fpid/control/controllers.hpp"
#include "fpid/rollout/rollout.hpp"

namespace fpid {

// One run of a batch.
struct Run {
    RobotParams robot;  // every run's dt must be the reference's step
    Pose initial_pose;
    Disturbance disturbance;  // empty = none
};

// results[i] = simulate(reference, a copy of prototype (its gains as set), runs[i].robot, runs[i].initial_pose,
// runs[i].disturbance, options with record = false) : metrics and the lost verdict only, bit for bit what
// simulate() gives, for any thread count (runs go to whichever worker is free, each worker with its own clone; a
// run's result depends on that run alone). Validates the options and every run first (std::invalid_argument
// naming "runs[i]").
std::vector<SimResult> simulate_runs(const Reference& reference, const Controller& prototype,
                                     const std::vector<Run>& runs, const SimOptions& options, int threads = 0);

// The same with the default SimOptions but runaway_bound.
std::vector<SimResult> simulate_runs(const Reference& reference, const Controller& prototype,
                                     const std::vector<Run>& runs, double runaway_bound = 1e6, int threads = 0);

}  // namespace fpid
