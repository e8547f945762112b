// 02: one closed-loop rollout: a fuzzy PID drives the paper's robot around the infinity path.
//
// fpid::simulate() runs the loop sample by sample: the controller sees the pose and the reference at t_k, its
// wheel speeds are integrated over [t_k, t_k+1] (Eq. 19-21). It returns the records and the tracking metrics.
#include <cmath>
#include <cstdio>

#include "fpid/control/controllers.hpp"
#include "fpid/rollout/rollout.hpp"
#include "reference_paths.hpp"

int main() {
    const fpid::Reference ref = examples::infinity();
    fpid::RobotParams robot;  // the paper's: dt = 0.1 s, half track 0.1 m, wheel radius 0.1 m, ideal actuators

    // Six fuzzy PI+PD blocks share one compiled paper FLC. The gains are hand-picked magnitudes (Ke, Kd, alpha,
    // beta for the x, y and theta loops), not tuned: 03_tune.cpp searches them. With feed-forward on, the
    // reference's own speeds drive the wheels and the fuzzy blocks only correct the error.
    const double magnitudes[12] = {2.0, 0.01, 0.01, 3.0,   // x
                                   5.0, 0.01, 0.01, 3.0,   // y
                                   0.5, 0.01, 0.01, 1.0};  // theta
    double gains[fpid::FuzzyPID::kGains];
    examples::mirrored_gains(magnitudes, gains);
    fpid::FuzzyPID controller(fpid::paper_flc_engine(), gains, fpid::ErrorFrame::robot, /*feedforward=*/true);

    const fpid::SimResult r = fpid::simulate(ref, controller, robot, examples::kInfinityStart);
    // The paper's window (k = 1..N) leaves out the start sample, where the 1.21 rad heading offset sits.
    const fpid::WindowMetrics& m = r.metrics.after_first_update;
    std::printf("samples: %zu, diverged: %s\n", r.n_samples, r.diverged ? "yes" : "no");
    std::printf("mse_x = %.3e m^2, mse_y = %.3e m^2, mse_theta = %.3e rad^2\n", m.mse_x, m.mse_y, m.mse_theta);
    std::printf("max |e_x| = %.3e m, max |e_y| = %.3e m, max wheel speed = %.3f m/s\n", m.max_abs_x, m.max_abs_y,
                m.max_wheel_speed);
    const std::size_t last = r.n_samples - 1;
    std::printf("final pose: x = %.4f m, y = %.4f m (reference %.4f, %.4f)\n", r.pose[3 * last],
                r.pose[3 * last + 1], ref.x[last], ref.y[last]);
    return !r.diverged && std::isfinite(m.mse_path) ? 0 : 1;
}
