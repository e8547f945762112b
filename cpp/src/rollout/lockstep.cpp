// Lockstep population rollouts: the rollouts of a block of rows advance one sample together, so that the six FLC
// inferences of every rollout at that sample are one evaluate_many call (for the grid controller, inferences in
// the vector lanes: fuzzy/lanes.hpp) instead of six calls per rollout. With FlcTuning each row runs a system of
// its own, and the call is one evaluate_systems over the rows' systems: the rules are the same in every row, so
// they still fire in the lanes together. The plant, the controllers' linear parts and the metrics stay per
// rollout, in the same step loop, and every rollout does exactly the arithmetic of run_rollout: the same bits as
// the rows rolled out one by one.
#include "lockstep.hpp"

#include <cstdlib>
#include <cstring>
#include <memory>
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
    if (!o.lockstep || !lockstep_allowed()) return nullptr;
    const auto* pid = dynamic_cast<const FuzzyPID*>(&prototype);
    if (!pid) return nullptr;
    // With FlcTuning all six blocks of every row run that row's copy of tuning->flc, whatever the prototype's are.
    const fuzzy::Engine* flc = tuning ? tuning->flc.get() : pid->shared_flc();
    return flc && flc->batches_many() ? pid : nullptr;
}

void lockstep_rows(const std::vector<Scenario>& scenarios, const FuzzyPID& prototype, const FlcTuning* tuning,
                   const double* gains, std::size_t n_gains, std::size_t begin, std::size_t end,
                   const RobotParams& robot, const CostOptions& options, const SimOptions& sim, double* costs,
                   std::vector<RolloutOutcome>* outcomes) {
    constexpr std::size_t B = FuzzyPID::kBlocks;
    const std::size_t n_sc = scenarios.size(), n_ctrl = n_gains - (tuning ? tuning->map.size() : 0);
    // A copy of the system per row, its numbers set from the row once: what the one-by-one path's worker sets its
    // own copy to before the row's rollouts (set_parameters gives the bits of the changed system, whatever the
    // copy held before).
    std::vector<std::shared_ptr<fuzzy::Engine>> flc;
    if (tuning)
        for (std::size_t i = begin; i < end; ++i) {
            flc.push_back(std::make_shared<fuzzy::Engine>(*tuning->flc));
            flc.back()->set_parameters(tuning->map, gains + i * n_gains + n_ctrl);
        }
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
            if (tuning) ctrl.back().use_flc(flc[i - begin]);
            ctrl.back().set_gains(gains + i * n_gains, n_ctrl);
            prepare(ctrl.back(), rb);
            runs.emplace_back(sc.reference, rb, sc.initial_pose, sc.disturbance, sim);
            row_of.push_back(i);
            scenario_of.push_back(s);
        }
    const std::size_t m = runs.size();
    std::vector<std::size_t> active(m);
    std::iota(active.begin(), active.end(), std::size_t{0});
    std::vector<double> x(2 * B * m), uf(B * m);
    // With FlcTuning, the systems of the rows that still run, each with its rollouts' inferences, in row order.
    std::vector<const fuzzy::Engine*> systems;
    std::vector<std::size_t> counts;
    std::size_t kept = 0;
    for (std::size_t r = 0; r < m; ++r)  // a start beyond the runaway bound never steps
        if (!runs[r].done()) active[kept++] = r;
    active.resize(kept);
    while (!active.empty()) {
        const std::size_t a = active.size();
        for (std::size_t j = 0; j < a; ++j) ctrl[active[j]].flc_inputs(runs[active[j]].measure(), x.data() + 2 * B * j);
        if (tuning) {
            // Rollouts are in row order, and a row's are contiguous among them.
            systems.clear();
            counts.clear();
            for (std::size_t j = 0; j < a; ++j) {
                const fuzzy::Engine* e = flc[row_of[active[j]] - begin].get();
                if (systems.empty() || systems.back() != e) {
                    systems.push_back(e);
                    counts.push_back(0);
                }
                counts.back() += B;
            }
            fuzzy::Engine::evaluate_systems(systems.data(), counts.data(), systems.size(), x.data(), uf.data());
        } else {
            prototype.shared_flc()->evaluate_many(x.data(), B * a, uf.data());
        }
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
