// The tuning cost: a whole optimizer population of gain vectors rolled out on a set of scenarios, one cost
// per row, on worker threads. Units: gains in the controller's units (control/controllers.hpp); costs as
// CostOptions says (weighted MSEs in [m^2] and [rad^2] by default).
#pragma once

#include <cstddef>
#include <limits>
#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "fpid/control/controllers.hpp"
#include "fpid/rollout/metrics.hpp"
#include "fpid/rollout/rollout.hpp"

namespace fpid {

// One case of a tuning cost: a reference, where the robot starts and what disturbs it, and optionally a robot
// of its own (e.g. one with a delay or a radius mismatch the tuning should survive); the controller is set up
// on that robot too, so it sees the limits the robot has.
struct Scenario {
    Reference reference;
    Pose initial_pose;
    Disturbance disturbance;
    double weight = 1.0;  // >= 0
    std::optional<RobotParams> robot;  // none: the population's robot; same dt
};

struct CostOptions {
    Window window = Window::after_first_update;
    double weight_x = 1.0, weight_y = 1.0, weight_theta = 1.0;  // on mse_x, mse_y, mse_theta
    // log_cells: each cell enters as log(weight * mse) instead of weight * mse (a weight of 0 drops the
    // cell), so halving any cell gains the same, however small it already is; with weight = 1 / a
    // reference value the cell counts as the log of its ratio to that value.
    bool log_cells = false;
    double smoothness = 0.0;  // weight on the total variation of the wheel commands [1/(m/s)]
    double effort = 0.0;      // weight on the control effort
    // Cost of a scenario whose rollout diverged (times its weight). +inf by default; a large finite value
    // suits optimizers that average costs.
    double divergence_cost = std::numeric_limits<double>::infinity();
    // Added to the ordinary cost of a scenario whose rollout lost the path but did not diverge (times its
    // weight), by `lost`; unset: nothing added, as before lost paths were detected.
    std::optional<double> lost_cost;
    double runaway_bound = 1e6;
    LostPath lost;
    int threads = 0;  // <= 0: all hardware threads
    // A fuzzy PID whose six blocks share one grid FLC (the paper's controller), or any fuzzy PID with FlcTuning of
    // a grid FLC, is rolled out in lockstep: the rollouts of a block of rows advance one sample together, their
    // inferences batched (with FlcTuning across the rows' systems: Engine::evaluate_systems). The same bits as
    // one by one; false (or the environment variable FPID_LOCKSTEP=off) forces one by one, the reference the
    // tests compare it with. Other controllers always run one by one.
    bool lockstep = true;
};

// Throws std::invalid_argument on non-finite or negative weights, a NaN divergence or lost cost, or a LostPath
// threshold out of range.
void validate(const CostOptions& o);

// weight_x mse_x + weight_y mse_y + weight_theta mse_theta (or the sum of log(weight mse) with log_cells)
// + smoothness TV + effort * effort, on o.window, plus lost_cost (when set) if it lost the path; divergence_cost
// if it diverged.
double scenario_cost(const SimResult& r, const CostOptions& o);

// What one row's rollout on one scenario did, for a report of the population beside its costs.
struct RolloutOutcome {
    bool diverged = false, lost = false;
    double max_position_error = 0;         // [m], window all_samples
    std::size_t over_limit_commands = 0;   // window all_samples
};

// A fuzzy system tuned with the gains: each row of a population is [gains (n_gains), x (map.size())], and
// the row's controller runs `flc` with x set by `map` (Engine::set_parameters), in every block.
struct FlcTuning {
    std::shared_ptr<const fuzzy::Engine> flc;
    fuzzy::ParameterMap map;
};

// costs[i] = sum_s scenario.weight * cost(rollout of `prototype` with gains row i on scenario s).
// gains: n x prototype.n_gains() row-major. Rows go to worker threads one at a time, each worker with its own
// clone; a row's cost depends on that row alone, so the result is bit-identical for any thread count and
// equal to simulate() run row by row. With `tuning`, rows carry the fuzzy system's parameters too (n_gains is
// then the row length, prototype.n_gains() + tuning->map.size()), and each worker changes its own copy of the
// system in place per row, so a row's cost is the same as that of a controller built on the changed system.
// With `outcomes`, it is resized to n x scenarios.size() and (*outcomes)[i * scenarios.size() + s] says what row i
// did on scenario s; a scenario of weight 0 is then rolled out too (its outcome reported, nothing added to the cost).
std::vector<double> evaluate_population(const std::vector<Scenario>& scenarios, const Controller& prototype,
                                        const double* gains, std::size_t n, std::size_t n_gains,
                                        const RobotParams& robot, const CostOptions& options = {},
                                        const FlcTuning* tuning = nullptr,
                                        std::vector<RolloutOutcome>* outcomes = nullptr);

// The same on an Eigen matrix (one row per candidate, any outer stride), without a copy: e.g. a numpy array
// mapped by pybind11, or a block of a larger population.
using GainRows = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
Eigen::VectorXd evaluate_population(const std::vector<Scenario>& scenarios, const Controller& prototype,
                                    const Eigen::Ref<const GainRows>& gains, const RobotParams& robot,
                                    const CostOptions& options = {}, const FlcTuning* tuning = nullptr);

}  // namespace fpid
