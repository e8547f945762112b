// 03: tuning the fuzzy PID of 02_rollout.cpp with Yang's firefly algorithm, through the C++ API alone.
//
// The optimizer minimises a batch objective: it hands over a whole population (rows of a matrix) and gets one
// cost per row back, so the objective can spread the rollouts over threads. fpid::evaluate_population() does
// exactly that for a controller prototype and a list of scenarios.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "fpid/control/controllers.hpp"
#include "fpid/optimize/firefly.hpp"
#include "fpid/rollout/population.hpp"
#include "fpid/rollout/rollout.hpp"
#include "reference_paths.hpp"

namespace {

constexpr std::size_t kLoops = 3, kPerLoop = 4, kDim = kLoops * kPerLoop;

// The searched coordinates are log10 of the 12 gain magnitudes: the gains span decades, and a box in log
// space gives every decade the same share of the search.
void gains_from(const double* log_magnitudes, double* gains) {
    double m[kDim];
    for (std::size_t k = 0; k < kDim; ++k) m[k] = std::pow(10.0, log_magnitudes[k]);
    examples::mirrored_gains(m, gains);
}

}  // namespace

int main() {
    const fpid::RobotParams robot;
    // One scenario: the infinity path from the paper's start pose. A tuning cost may sum several (other paths,
    // start poses, disturbances), each with a weight.
    const std::vector<fpid::Scenario> scenarios = {{examples::infinity(), examples::kInfinityStart, {}, 1.0}};
    const double zero[fpid::FuzzyPID::kGains] = {};
    const fpid::FuzzyPID prototype(fpid::paper_flc_engine(), zero, fpid::ErrorFrame::robot, /*feedforward=*/true);

    fpid::CostOptions cost;  // mse_x + mse_y + mse_theta on the paper's window
    // A diverging candidate gets a large finite cost, and its rollout is cut off once the pose passes 1e3 (m or
    // rad) rather than the default 1e6, so a bad corner of the box costs little time.
    cost.divergence_cost = 1e3;
    cost.runaway_bound = 1e3;

    // One row of 24 gains per candidate; evaluate_population takes the whole matrix (any Eigen expression
    // with contiguous rows, e.g. a numpy array mapped without a copy).
    fpid::GainRows gains;
    const fpid::opt::BatchObjective objective = [&](const double* X, std::size_t n, std::size_t d, double* f) {
        gains.resize(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(fpid::FuzzyPID::kGains));
        for (std::size_t i = 0; i < n; ++i) gains_from(X + i * d, gains.row(static_cast<Eigen::Index>(i)).data());
        const Eigen::VectorXd c = fpid::evaluate_population(scenarios, prototype, gains, robot, cost);
        std::copy(c.data(), c.data() + c.size(), f);
    };

    // log10 boxes per loop, in the order Ke, Kd, alpha, beta.
    const double lo_loop[kPerLoop] = {-1.0, -3.0, -3.0, -1.0}, hi_loop[kPerLoop] = {1.0, -1.0, 0.0, 1.0};
    std::vector<double> lo, hi;
    for (std::size_t j = 0; j < kLoops; ++j) {
        lo.insert(lo.end(), lo_loop, lo_loop + kPerLoop);
        hi.insert(hi.end(), hi_loop, hi_loop + kPerLoop);
    }

    // A short run, enough to see the cost fall; the paper's is n = 20 fireflies over 1000 generations.
    fpid::opt::FireflyOptions options;
    options.n = 10;
    options.generations = 12;
    options.normalized_distance = true;  // gamma then means the same along every coordinate of the box
    options.seed = 1;
    const fpid::opt::Result result = fpid::opt::firefly(objective, lo, hi, options, [](const fpid::opt::Progress& p) {
        std::printf("generation %2zu: best cost %.4e after %zu rollouts\n", p.generation, p.best_f, p.nfev);
        return false;  // true would stop the run here
    });

    bool monotone = true;
    for (std::size_t g = 1; g < result.history.size(); ++g)
        monotone = monotone && result.history[g] <= result.history[g - 1];
    std::printf("best cost: %.4e (first generation %.4e), %zu evaluations, stopped by: %s\n", result.fun,
                result.history.front(), result.nfev, fpid::opt::to_string(result.reason));

    // The tuned gains once more, with the full records this time.
    double tuned[fpid::FuzzyPID::kGains];
    gains_from(result.x.data(), tuned);
    fpid::FuzzyPID controller(fpid::paper_flc_engine(), tuned, fpid::ErrorFrame::robot, true);
    const fpid::SimResult r = fpid::simulate(scenarios[0].reference, controller, robot, scenarios[0].initial_pose);
    const fpid::WindowMetrics& m = r.metrics.after_first_update;
    std::printf("tuned: mse_x = %.3e m^2, mse_y = %.3e m^2, mse_theta = %.3e rad^2\n", m.mse_x, m.mse_y, m.mse_theta);
    // The rollout repeats the cost of the best row exactly (a row's cost depends on that row alone).
    return monotone && result.fun < cost.divergence_cost && m.mse_path == result.fun ? 0 : 1;
}
