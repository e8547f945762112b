// Shared by the unit tests: the infinity path (x = 0.75 + 0.75 sin(w t), y = sin(2 w t), w = 2 pi / 100) sampled
// every dt [s] over T [s], with the analytic heading (unwrapped), speed [m/s] and turn rate [rad/s].
#pragma once

#include <cmath>
#include <cstddef>

#include "fpid/plant/robot.hpp"
#include "fpid/rollout/rollout.hpp"

inline fpid::Reference infinity_reference(double dt, double T) {
    constexpr double kPi = 3.14159265358979323846;
    fpid::Reference r;
    const std::size_t n = static_cast<std::size_t>(std::llround(T / dt)) + 1;
    const double w = 2 * kPi / 100;
    for (std::size_t k = 0; k < n; ++k) {
        const double t = dt * static_cast<double>(k);
        const double xd = 0.75 * w * std::cos(w * t), yd = 2 * w * std::cos(2 * w * t);
        const double xdd = -0.75 * w * w * std::sin(w * t), ydd = -4 * w * w * std::sin(2 * w * t);
        r.t.push_back(t);
        r.x.push_back(0.75 + 0.75 * std::sin(w * t));
        r.y.push_back(std::sin(2 * w * t));
        r.theta.push_back(std::atan2(yd, xd));
        r.v.push_back(std::hypot(xd, yd));
        r.omega.push_back((xd * ydd - yd * xdd) / (xd * xd + yd * yd));
    }
    // unwrap
    for (std::size_t k = 1; k < n; ++k) r.theta[k] = r.theta[k - 1] + fpid::wrap_angle(r.theta[k] - r.theta[k - 1]);
    return r;
}
