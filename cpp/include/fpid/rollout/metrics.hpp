// Tracking metrics of one rollout (docs/conventions.md, MSE window), accumulated online over two sample windows:
//   after_first_update: k = 1..N  (the samples after the first control update; Table 2's MSE can only be this mean)
//   all_samples:        k = 0..N
// Errors are global-frame x_r - x, y_r - y and wrap(theta_r - theta). Sums are rectangle rules over the
// window's samples: IAE = sum |e| dt, ISE = sum e^2 dt, ITAE = sum (t_k - t_0) |e| dt.
// Wheel-command metrics use the controller's commanded speeds u_k = (vL, vR):
//   effort = sum (vL^2 + vR^2) dt,  total_variation = sum |u_k - u_{k-1}|_1 with u_{-1} = 0 (the robot
//   starts at rest, so the all_samples window counts the initial jump), max_wheel_speed = max |u_k| over both
//   wheels, max_wheel_accel = max |u_k - u_{k-1}| / dt, saturated_fraction = share of samples where either
//   wheel hit the speed or the acceleration limit. Commands, not applied speeds: chatter shows there.
// Whether the run kept the path: max_position_error = max |(x_r - x, y_r - y)| [m] and over_limit_commands = the
// samples where either wheel's command exceeds the accumulator's command_limit (LostPath below).
#pragma once

#include <cstddef>
#include <limits>

namespace fpid {

enum class Window { after_first_update, all_samples };

struct WindowMetrics {
    std::size_t samples = 0;
    // x, y in [m], theta in [rad]: mse [m^2] / [rad^2]; mse_path = mse_x + mse_y + mse_theta (mixed units)
    double mse_x = 0, mse_y = 0, mse_theta = 0, mse_path = 0;
    double rmse_x = 0, rmse_y = 0, rmse_theta = 0;           // [m], [rad]
    double max_abs_x = 0, max_abs_y = 0, max_abs_theta = 0;  // [m], [rad]
    double iae_x = 0, iae_y = 0, iae_theta = 0;              // [m s], [rad s]
    double ise_x = 0, ise_y = 0, ise_theta = 0;              // [m^2 s], [rad^2 s]
    double itae_x = 0, itae_y = 0, itae_theta = 0;           // [m s^2], [rad s^2]
    double effort = 0;               // [m^2/s]
    double total_variation = 0;      // [m/s]
    double max_wheel_speed = 0;      // [m/s]
    double max_wheel_accel = 0;      // [m/s^2]
    double saturated_fraction = 0;   // in [0, 1]
    double max_position_error = 0;   // [m]: the distance to the reference point, max over the window
    std::size_t over_limit_commands = 0;  // samples whose command exceeds the command limit (a count, as samples)

    // Every error and command metric set to +inf: the value reported for a diverged rollout, so a diverged
    // run never looks better than a finished one and never produces NaN. (Counts stay counts.)
    void set_diverged();
};

struct Metrics {
    WindowMetrics after_first_update, all_samples;
    double initial_position_error = 0;  // [m] at k = 0: the start's own offset, which lost_distance counts from
    const WindowMetrics& window(Window w) const { return w == Window::after_first_update ? after_first_update : all_samples; }
};

// When a run has lost the path (docs/protocol.md, "Lost runs"). A run is lost when it diverged, or when its
// position error at any sample exceeds its error at k = 0 by more than `distance`, or when more than
// `command_share` of its samples command a wheel speed above `command_factor` times the robot's wheel-speed limit
// (only for a robot with a finite limit). The Python keywords are lost_distance, lost_command_factor and
// lost_command_share; so are the names in the messages of validate().
//
// Why these defaults, measured on the 560 rollouts of docs/results.json (20 held-out seeds, 3 robots, both paths
// and cases; docs/protocol.md has the table): the runs that track grow their position error by at most 0.29 m
// above the start's (one that spun in place for 40 s and came back: 0.47 m), those that lose the path by 1.4 m
// or more; on the limited robots a tracking run commands more than 5x the limit in at most 1 sample, and each
// of the 36 lost ones in 5.5 % of its samples or more. The error is counted from the start's own and no transient is
// skipped: a start 1 m off the path is not lost for starting there, and a run that swings 1.6 m away in its
// first 3 s and comes back has lost the path. The command test catches a run winding up before its position
// has drifted (a short run); the share lets a start's few-sample spike pass.
struct LostPath {
    double distance = 0.5;        // [m], finite, > 0
    double command_factor = 5.0;  // times RobotParams::wheel_speed_limit, finite, > 0
    double command_share = 0.05;  // of the samples (k = 0..N), in (0, 1]
};

// Throws std::invalid_argument naming the key (lost_distance, ...) and the value: non-finite, <= 0, a share > 1.
void validate(const LostPath& l);

// The command above which a sample counts in over_limit_commands: command_factor x wheel_speed_limit [m/s]
// (+inf for a robot without a speed limit: nothing counts).
inline double lost_command_limit(const LostPath& l, double wheel_speed_limit) {
    return l.command_factor * wheel_speed_limit;
}

// The verdict of LostPath on a finished rollout's metrics (window all_samples: the whole run from its start).
bool lost(const Metrics& m, bool diverged, const LostPath& l);

class MetricsAccumulator {
public:
    // dt [s]: the sampling interval; t0 [s]: the time of sample 0 (ITAE weighs by t_k - t0); command_limit [m/s]:
    // a sample whose command exceeds it on either wheel counts in over_limit_commands (lost_command_limit()).
    explicit MetricsAccumulator(double dt = 0.1, double t0 = 0.0,
                                double command_limit = std::numeric_limits<double>::infinity())
        : dt_(dt), t0_(t0), command_limit_(command_limit) {}
    // Sample k with time t [s], global errors e[3] ([m], [m], [rad]), commanded wheel speeds u[2] [m/s], saturation flag.
    void add(std::size_t k, double t, const double e[3], const double u[2], bool saturated);
    // diverged: every metric of both windows +inf (saturated_fraction stays the share over the samples seen).
    Metrics finish(bool diverged) const;

private:
    struct Sums {
        std::size_t n = 0, n_sat = 0, n_over = 0;
        double se2[3] = {0, 0, 0}, sabs[3] = {0, 0, 0}, stabs[3] = {0, 0, 0}, max_abs[3] = {0, 0, 0};
        double effort = 0, tv = 0, max_u = 0, max_du = 0, max_pos = 0;
        void add(double tt, const double e[3], double pos, const double u[2], const double du[2], bool saturated,
                 bool over);
        WindowMetrics finish(double dt) const;
    };
    double dt_, t0_, command_limit_;
    double u_prev_[2] = {0, 0};
    double initial_position_error_ = 0;
    Sums after_first_update_, all_samples_;
};

}  // namespace fpid
