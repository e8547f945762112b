// Batches of rollouts: validated up front, then handed out one run at a time to worker threads.
#include "fpid/rollout/batch.hpp"

#include <atomic>
#include <memory>
#include <stdexcept>
#include <string>

#include "../util/errors.hpp"
#include "fpid/util/parallel.hpp"
#include "loop.hpp"

namespace fpid {

using detail::fail;

std::vector<SimResult> simulate_runs(const Reference& reference, const Controller& prototype,
                                     const std::vector<Run>& runs, double runaway_bound, int threads) {
    SimOptions options;
    options.runaway_bound = runaway_bound;
    return simulate_runs(reference, prototype, runs, options, threads);
}

std::vector<SimResult> simulate_runs(const Reference& reference, const Controller& prototype,
                                     const std::vector<Run>& runs, const SimOptions& options, int threads) {
    validate(options);
    for (std::size_t i = 0; i < runs.size(); ++i) {
        // Each run names itself: a batch of hundreds must say which one is wrong.
        try {
            validate(runs[i].robot);
            validate(reference, runs[i].robot.dt);
            validate(runs[i].disturbance, reference.size());
            validate_pose(runs[i].initial_pose, "initial_pose");
        } catch (const std::invalid_argument& e) {
            fail("runs[" + std::to_string(i) + "]: " + e.what());
        }
    }
    std::vector<SimResult> results(runs.size());
    SimOptions sim = options;
    sim.record = false;
    const int workers = resolve_threads(threads, runs.size());
    std::atomic<std::size_t> next{0};
    parallel_for(static_cast<std::size_t>(workers), workers, [&](std::size_t, std::size_t) {
        std::unique_ptr<Controller> ctrl = prototype.clone();
        for (std::size_t i = next++; i < runs.size(); i = next++)
            results[i] = detail::run_rollout(reference, *ctrl, runs[i].robot, runs[i].initial_pose,
                                             runs[i].disturbance, sim);
    });
    return results;
}

}  // namespace fpid
