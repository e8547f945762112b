// Closed-loop rollouts: one simulation of a controller on the robot along a reference, with full records.
//
// Timing: at sample k the controller sees the (possibly noisy) pose and the reference at t_k; its command,
// after the actuation chain of RobotParams, is integrated over [t_k, t_k+1]. Samples k = 0..N are recorded;
// the command at k = N is computed and recorded but never integrated.
//
// Divergence: a non-finite command, a non-finite pose or |x|, |y| or |theta| beyond SimOptions::runaway_bound
// (default 1e6, in m and rad) stops the rollout at that sample. The records then hold the samples before it,
// `diverged` is true, `diverged_at` is the first bad sample, and every metric is +inf (never NaN).
//
// Lost: `lost` says whether the run lost the path by SimOptions::lost (metrics.hpp: a diverged run, a position
// error grown more than lost_distance above the start's, or commands many times the wheel-speed limit).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "fpid/control/controllers.hpp"
#include "fpid/rollout/metrics.hpp"
#include "fpid/plant/robot.hpp"

namespace fpid {

// A sampled reference trajectory: N + 1 samples on a uniform grid whose step is the robot's dt.
struct Reference {
    std::vector<double> t;      // [s], strictly increasing
    std::vector<double> x, y;   // [m]
    std::vector<double> theta;  // [rad], unwrapped
    std::vector<double> v;      // [m/s]
    std::vector<double> omega;  // [rad/s]

    std::size_t size() const { return t.size(); }
    // rows: n x 6 row-major [t x y theta v omega].
    static Reference from_rows(const double* rows, std::size_t n);
};

// Throws std::invalid_argument: fewer than 2 samples, unequal lengths, non-finite values, t not strictly
// increasing, or a step that differs from dt by more than 1e-6 dt.
void validate(const Reference& r, double dt);

// Additive wheel-speed disturbance [m/s], one value per sample k = 0..N per wheel; empty = none.
struct Disturbance {
    std::vector<double> left, right;
    bool empty() const { return left.empty() && right.empty(); }
};

// Throws std::invalid_argument unless each wheel's array is empty or has n_samples finite values.
void validate(const Disturbance& d, std::size_t n_samples);
void validate_pose(const Pose& p, const char* name);

struct SimOptions {
    bool record = true;           // false: metrics only (what the population evaluator uses)
    double runaway_bound = 1e6;   // [m] and [rad]
    LostPath lost;                // when the run counts as lost (metrics.hpp, with why the defaults)
};

// Throws std::invalid_argument: runaway_bound not > 0, or a LostPath threshold out of range (naming it).
void validate(const SimOptions& o);

struct SimResult {
    std::size_t n_samples = 0;      // recorded samples: N + 1, or diverged_at
    bool diverged = false;
    std::size_t diverged_at = 0;    // first bad sample when diverged
    bool lost = false;              // the run lost the path (SimOptions::lost); a diverged run is lost
    // Row-major records, n_samples rows each (empty when SimOptions::record is false).
    std::vector<double> t;
    std::vector<double> pose;            // [x y theta], true pose
    std::vector<double> measured_pose;   // [x y theta], what the controller saw
    std::vector<double> reference_pose;  // [x_r y_r theta_r]
    std::vector<double> error;           // [x_r - x, y_r - y, wrap(theta_r - theta)]
    std::vector<double> commanded;       // [vL vR] controller output
    std::vector<double> applied;         // [vL vR] after delay, saturation, slip/radius and disturbance
    std::vector<std::uint8_t> saturated;
    Metrics metrics;
};

// Runs one rollout. Calls controller.setup() with the robot's dt and geometry, then reset(). Validates all
// inputs (std::invalid_argument).
SimResult simulate(const Reference& reference, Controller& controller, const RobotParams& robot,
                   const Pose& initial_pose, const Disturbance& disturbance = {}, const SimOptions& options = {});

}  // namespace fpid
