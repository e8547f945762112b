// Lockstep population rollouts: the rollouts of a block of rows advance one sample together, so that the six FLC
// inferences of every rollout at that sample are one evaluate_many call (for the grid controller, inferences in
// the vector lanes: fuzzy/lanes.hpp) instead of six calls per rollout. The plant, the controllers' linear parts
// and the metrics stay per rollout, in the same step loop, and every rollout does exactly the arithmetic of
// run_rollout: the same bits as the rows rolled out one by one.
#include "lockstep.hpp"

#include <cstdlib>
#include <cstring>
#include <numeric>

#include "loop.hpp"

namespace fpid::detail {

void account(const SimResult& r, const Scenario& sc, const CostOptions& o, RolloutOutcome* outcome, double& total) {
    if (outcome) {
        const WindowMetrics& m = r.metrics.all_samples;
        *outcome = {r.diverged, r.lost, m.max_position_error, m.over_limit_commands};
    }
    // A weight-0 scenario adds nothing, not even 0 x an infinite divergence cost (NaN).
    if (sc.weight != 0) total += sc.weight * scenario_cost(r, o);
}

namespace {
// FPID_LOCKSTEP=off (or 0) forces the one-by-one path in a process whose options a test cannot reach (Python).
bool lockstep_allowed() {
    const char* env = std::getenv("FPID_LOCKSTEP");
    return env == nullptr || (std::strcmp(env, "off") != 0 && std::strcmp(env, "0") != 0);
}
}  // namespace

const FuzzyPID* lockstep_prototype(const Controller& prototype, const FlcTuning* tuning, const CostOptions& o) {
    // With FlcTuning every row runs a fuzzy system of its own: there is no common inference to batch.
    if (!o.lockstep || tuning || !lockstep_allowed()) return nullptr;
    const auto* pid = dynamic_cast<const FuzzyPID*>(&prototype);
    if (!pid) return nullptr;
    const fuzzy::Engine* flc = pid->shared_flc();
    return flc && flc->batches_many() ? pid : nullptr;
}

void lockstep_rows(const std::vector<Scenario>& scenarios, const FuzzyPID& prototype, const double* gains,
                   std::size_t n_gains, std::size_t begin, std::size_t end, const RobotParams& robot,
                   const CostOptions& options, const SimOptions& sim, double* costs,
                   std::vector<RolloutOutcome>* outcomes) {
    constexpr std::size_t B = FuzzyPID::kBlocks;
    const std::size_t n_sc = scenarios.size();
    // One controller per rollout (a row's scenarios run at the same time, not one after the other on one
    // controller); reset() clears all a rollout leaves behind, so this changes nothing.
    std::vector<FuzzyPID> ctrl;
    std::vector<Rollout> runs;
    std::vector<std::size_t> row_of, scenario_of;
    for (std::size_t i = begin; i < end; ++i)
        for (std::size_t s = 0; s < n_sc; ++s) {
            const Scenario& sc = scenarios[s];
            if (sc.weight == 0 && !outcomes) continue;
            const RobotParams& rb = sc.robot ? *sc.robot : robot;
            ctrl.push_back(prototype);
            ctrl.back().set_gains(gains + i * n_gains, n_gains);
            prepare(ctrl.back(), rb);
            runs.emplace_back(sc.reference, rb, sc.initial_pose, sc.disturbance, sim);
            row_of.push_back(i);
            scenario_of.push_back(s);
        }
    const fuzzy::Engine& flc = *prototype.shared_flc();
    const std::size_t m = runs.size();
    std::vector<std::size_t> active(m);
    std::iota(active.begin(), active.end(), std::size_t{0});
    std::vector<double> x(2 * B * m), uf(B * m);
    std::size_t kept = 0;
    for (std::size_t r = 0; r < m; ++r)  // a start beyond the runaway bound never steps
        if (!runs[r].done()) active[kept++] = r;
    active.resize(kept);
    while (!active.empty()) {
        const std::size_t a = active.size();
        for (std::size_t j = 0; j < a; ++j) ctrl[active[j]].flc_inputs(runs[active[j]].measure(), x.data() + 2 * B * j);
        flc.evaluate_many(x.data(), B * a, uf.data());
        // A rollout that diverged, or passed its last sample, drops out; the others keep their order.
        kept = 0;
        for (std::size_t j = 0; j < a; ++j) {
            const std::size_t r = active[j];
            runs[r].apply(ctrl[r].finish_step(runs[r].input(), uf.data() + B * j));
            if (!runs[r].done()) active[kept++] = r;
        }
        active.resize(kept);
    }
    // Summed per row in scenario order, as the one-by-one path sums them.
    for (std::size_t i = begin; i < end; ++i) costs[i] = 0.0;
    for (std::size_t r = 0; r < m; ++r) {
        const std::size_t i = row_of[r], s = scenario_of[r];
        account(runs[r].finish(), scenarios[s], options, outcomes ? &(*outcomes)[i * n_sc + s] : nullptr, costs[i]);
    }
}

}  // namespace fpid::detail
