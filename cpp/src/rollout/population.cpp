// The population cost: scenario costs from the metrics, rows of gains rolled out on worker threads.
#include "fpid/rollout/population.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <initializer_list>
#include <memory>
#include <string>
#include <utility>

#include "../util/errors.hpp"
#include "fpid/util/parallel.hpp"
#include "lockstep.hpp"
#include "loop.hpp"

namespace fpid {

using detail::fail;
using detail::num;

void validate(const CostOptions& o) {
    const std::pair<const char*, double> w[] = {{"weight_x", o.weight_x},
                                                {"weight_y", o.weight_y},
                                                {"weight_theta", o.weight_theta},
                                                {"smoothness", o.smoothness},
                                                {"effort", o.effort}};
    for (const auto& [name, v] : w)
        if (!(std::isfinite(v) && v >= 0)) fail(std::string(name) + " must be finite and >= 0, got " + num(v));
    if (std::isnan(o.divergence_cost)) fail("divergence_cost must not be NaN");
    if (o.lost_cost && std::isnan(*o.lost_cost)) fail("lost_cost must not be NaN");
    if (!(o.runaway_bound > 0) || std::isnan(o.runaway_bound))
        fail("runaway_bound must be > 0, got " + num(o.runaway_bound));
    validate(o.lost);
}

double scenario_cost(const SimResult& r, const CostOptions& o) {
    if (r.diverged) return o.divergence_cost;
    const WindowMetrics& m = r.metrics.window(o.window);
    double c = 0.0;
    if (o.log_cells) {
        // The floor keeps an exactly zero cell finite (log(0) = -inf would rank every such row alike).
        const double floor = 1e-300;
        for (const auto& [w, mse] : {std::pair{o.weight_x, m.mse_x}, {o.weight_y, m.mse_y}, {o.weight_theta, m.mse_theta}})
            if (w != 0) c += std::log(w * mse + floor);
    } else {
        c = o.weight_x * m.mse_x + o.weight_y * m.mse_y + o.weight_theta * m.mse_theta;
    }
    if (o.smoothness != 0) c += o.smoothness * m.total_variation;
    if (o.effort != 0) c += o.effort * m.effort;
    // A penalty on top of the ordinary cost, not in its place: when every candidate of a population loses the
    // path somewhere (a hard drawn condition, an early generation), a constant would leave the optimizer blind,
    // while the ordinary cost still ranks them (measured: the protocol's star on the Euler robot stayed at one
    // cost for all 2,000 evaluations with lost_cost replacing it).
    if (r.lost && o.lost_cost) c += *o.lost_cost;
    return c;
}

std::vector<double> evaluate_population(const std::vector<Scenario>& scenarios, const Controller& prototype,
                                        const double* gains, std::size_t n, std::size_t n_gains,
                                        const RobotParams& robot, const CostOptions& options,
                                        const FlcTuning* tuning, std::vector<RolloutOutcome>* outcomes) {
    validate(robot);
    validate(options);
    if (scenarios.empty()) fail("scenarios must not be empty");
    for (std::size_t s = 0; s < scenarios.size(); ++s) {
        const Scenario& sc = scenarios[s];
        validate(sc.reference, robot.dt);
        if (sc.robot) {
            validate(*sc.robot);
            if (sc.robot->dt != robot.dt)
                fail("a scenario's robot must have the population robot's dt = " + num(robot.dt) + ", got " +
                     num(sc.robot->dt));
        }
        validate(sc.disturbance, sc.reference.size());
        validate_pose(sc.initial_pose, "initial_pose");
        if (!(std::isfinite(sc.weight) && sc.weight >= 0))
            fail("scenario weight must be finite and >= 0, got " + num(sc.weight));
    }
    const std::size_t n_flc = tuning ? tuning->map.size() : 0;
    if (tuning && !tuning->flc) fail("tuning: flc must not be null");
    if (tuning && !tuning->map.fits(tuning->flc->spec()))
        fail("tuning: the parameter map was made for a system of another structure than flc");
    if (tuning) prototype.clone()->use_flc(tuning->flc);  // refuses a controller without a fuzzy system, up front
    if (n_gains != prototype.n_gains() + n_flc)
        fail(std::string("gains must have ") + std::to_string(prototype.n_gains() + n_flc) + " columns for " +
             prototype.name() + (tuning ? " and its fuzzy system's parameters" : "") + ", got " +
             std::to_string(n_gains));
    for (std::size_t i = 0; i < n * n_gains; ++i)
        if (!std::isfinite(gains[i]))
            fail("gains must be finite; gains[" + std::to_string(i / n_gains) + ", " + std::to_string(i % n_gains) +
                "] is " + num(gains[i]));

    std::vector<double> costs(n, 0.0);
    const std::size_t n_sc = scenarios.size();
    if (outcomes) outcomes->assign(n * n_sc, RolloutOutcome{});
    SimOptions sim;
    sim.record = false;
    sim.runaway_bound = options.runaway_bound;
    sim.lost = options.lost;
    if (const FuzzyPID* pid = detail::lockstep_prototype(prototype, tuning, options)) {
        // Lockstep blocks of rows, handed to whichever worker is free: a row's cost does not depend on the rows
        // it steps with (each rollout is its own arithmetic), so neither the block size nor the thread count
        // changes a bit. About two blocks per worker: enough inferences per sample to fill the vector lanes, and
        // a worker that finishes early (a shared core, rows that diverge) takes over a block. At most 16 rows
        // a block: their memberships by row (16 x 96 points) stay in the L1 cache.
        constexpr std::size_t kMaxLockstepRows = 16;
        // One worker has no one to share with and takes every row in one block: for 20 rows that measured 2-3 %
        // faster than the cap's 16 + 4 or two blocks of 10, so at that size the cache is not what limits it.
        const int workers = resolve_threads(options.threads, n);
        const std::size_t per_block =
            workers == 1 ? n : std::clamp<std::size_t>((n + 2 * workers - 1) / (2 * workers), 1, kMaxLockstepRows);
        parallel_blocks(n, per_block, workers, [&](std::size_t b, std::size_t e) {
            detail::lockstep_rows(scenarios, *pid, tuning, gains, n_gains, b, e, robot, options, sim, costs.data(),
                                  outcomes);
        });
        return costs;
    }
    // One block per worker, each with its own clone, taking rows one at a time (a row is thousands of
    // inferences: the counter costs nothing) from whichever is free: on a shared machine, or when some rows
    // diverge early, a static split of rows waits for the slowest worker. Each row's cost depends on that row
    // alone (own clone, reset per rollout), so the result does not depend on which worker ran it, nor on the
    // thread count. The workers are the process's pool (util/parallel.hpp): no thread is created per call.
    const int workers = resolve_threads(options.threads, n);
    std::atomic<std::size_t> next{0};
    parallel_for(static_cast<std::size_t>(workers), workers, [&](std::size_t, std::size_t) {
        std::unique_ptr<Controller> ctrl = prototype.clone();
        std::shared_ptr<fuzzy::Engine> flc;
        if (tuning) {
            flc = std::make_shared<fuzzy::Engine>(*tuning->flc);
            ctrl->use_flc(flc);
        }
        const std::size_t n_ctrl = n_gains - n_flc;
        for (std::size_t i = next++; i < n; i = next++) {
            if (flc) flc->set_parameters(tuning->map, gains + i * n_gains + n_ctrl);
            ctrl->set_gains(gains + i * n_gains, n_ctrl);
            double total = 0.0;
            for (std::size_t s = 0; s < n_sc; ++s) {
                const Scenario& sc = scenarios[s];
                if (sc.weight == 0 && !outcomes) continue;
                const SimResult r = detail::run_rollout(sc.reference, *ctrl, sc.robot ? *sc.robot : robot, sc.initial_pose,
                                                        sc.disturbance, sim);
                detail::account(r, sc, options, outcomes ? &(*outcomes)[i * n_sc + s] : nullptr, total);
            }
            costs[i] = total;
        }
    });
    return costs;
}

Eigen::VectorXd evaluate_population(const std::vector<Scenario>& scenarios, const Controller& prototype,
                                    const Eigen::Ref<const GainRows>& gains, const RobotParams& robot,
                                    const CostOptions& options, const FlcTuning* tuning) {
    const std::size_t n = static_cast<std::size_t>(gains.rows()), d = static_cast<std::size_t>(gains.cols());
    // Rows with padding between them are packed first: the rollout reads each row as d contiguous doubles.
    const bool packed = gains.outerStride() == gains.cols();
    const GainRows copy = packed ? GainRows() : GainRows(gains);
    const std::vector<double> c =
        evaluate_population(scenarios, prototype, packed ? gains.data() : copy.data(), n, d, robot, options, tuning);
    return Eigen::Map<const Eigen::VectorXd>(c.data(), static_cast<Eigen::Index>(c.size()));
}

}  // namespace fpid
