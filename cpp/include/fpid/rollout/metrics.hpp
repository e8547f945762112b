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
#pragma once

#include <cstddef>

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

    // Every error and command metric set to +inf: the value reported for a diverged rollout, so a diverged
    // run never looks better than a finished one and never produces NaN.
    void set_diverged();
};

struct Metrics {
    WindowMetrics after_first_update, all_samples;
    const WindowMetrics& window(Window w) const { return w == Window::after_first_update ? after_first_update : all_samples; }
};

class MetricsAccumulator {
public:
    // dt [s]: the sampling interval; t0 [s]: the time of sample 0 (ITAE weighs by t_k - t0).
    explicit MetricsAccumulator(double dt = 0.1, double t0 = 0.0) : dt_(dt), t0_(t0) {}
    // Sample k with time t [s], global errors e[3] ([m], [m], [rad]), commanded wheel speeds u[2] [m/s], saturation flag.
    void add(std::size_t k, double t, const double e[3], const double u[2], bool saturated);
    // diverged: every metric of both windows +inf (saturated_fraction stays the share over the samples seen).
    Metrics finish(bool diverged) const;

private:
    struct Sums {
        std::size_t n = 0, n_sat = 0;
        double se2[3] = {0, 0, 0}, sabs[3] = {0, 0, 0}, stabs[3] = {0, 0, 0}, max_abs[3] = {0, 0, 0};
        double effort = 0, tv = 0, max_u = 0, max_du = 0;
        void add(double tt, const double e[3], const double u[2], const double du[2], bool saturated);
        WindowMetrics finish(double dt) const;
    };
    double dt_, t0_;
    double u_prev_[2] = {0, 0};
    Sums after_first_update_, all_samples_;
};

}  // namespace fpid
