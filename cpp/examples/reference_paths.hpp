// Reference trajectories for the examples, sampled by hand: the C++ library takes a sampled fpid::Reference
// and leaves path generation to its user (the Python package has the full set in fpid_core.trajectories).
//
// A Lissajous path x = cx + ax sin(wx t + phase), y = cy + ay sin(wy t) on t = k dt, k = 0..N, with the
// paper's chord heading (Eq. 36): theta[k] = atan2(y[k] - y[k-1], x[k] - x[k-1]), theta[0] = theta[1], unwrapped
// and put on the branch nearest `near`; v and omega come from the analytic derivatives.
#pragma once

#include <cmath>
#include <cstddef>

#include "fpid/plant/robot.hpp"
#include "fpid/rollout/rollout.hpp"

namespace examples {

constexpr double kPi = 3.14159265358979323846;

struct Lissajous {
    double ax, ay;      // amplitudes [m]
    double fx, fy;      // frequencies [1/s]
    double phase;       // of x [rad]
    double cx, cy;      // centre [m]
};

inline fpid::Reference sample(const Lissajous& p, double dt, double duration, double near = 0.0) {
    const std::size_t n = static_cast<std::size_t>(std::floor(duration / dt + 1e-9)) + 1;
    const double wx = 2 * kPi * p.fx, wy = 2 * kPi * p.fy;
    fpid::Reference r;
    for (auto* column : {&r.t, &r.x, &r.y, &r.theta, &r.v, &r.omega}) column->resize(n);
    for (std::size_t k = 0; k < n; ++k) {
        const double t = static_cast<double>(k) * dt;
        const double sx = std::sin(wx * t + p.phase), cxs = std::cos(wx * t + p.phase);
        const double sy = std::sin(wy * t), cys = std::cos(wy * t);
        const double dx = p.ax * wx * cxs, dy = p.ay * wy * cys;
        const double ddx = -p.ax * wx * wx * sx, ddy = -p.ay * wy * wy * sy;
        r.t[k] = t;
        r.x[k] = p.cx + p.ax * sx;
        r.y[k] = p.cy + p.ay * sy;
        r.v[k] = std::hypot(dx, dy);
        r.omega[k] = (dx * ddy - dy * ddx) / (r.v[k] * r.v[k]);
    }
    for (std::size_t k = 1; k < n; ++k) r.theta[k] = std::atan2(r.y[k] - r.y[k - 1], r.x[k] - r.x[k - 1]);
    r.theta[0] = r.theta[1];
    for (std::size_t k = 1; k < n; ++k) r.theta[k] = r.theta[k - 1] + fpid::wrap_angle(r.theta[k] - r.theta[k - 1]);
    const double shift = 2 * kPi * std::round((near - r.theta[0]) / (2 * kPi));
    for (double& th : r.theta) th += shift;
    return r;
}

// The paper's infinity path (Eq. 34-36): one lap in 100 s, 1001 samples at dt = 0.1 s.
inline fpid::Reference infinity(double dt = 0.1, double duration = 100.0) {
    return sample({0.75, 1.0, 1.0 / 100, 2.0 / 100, 0.0, 0.75, 0.0}, dt, duration);
}
// Where the paper starts the robot on it: on the path, heading 0 (1.21 rad off the reference's).
inline const fpid::Pose kInfinityStart{0.75, 0.0, 0.0};

// The 24 gains of a FuzzyPID from 12 magnitudes (Ke, Kd, alpha, beta per loop x, y, theta), mirrored between
// the wheels with the sign each loop needs under the paper's wheel sign: x pushes both wheels forward, y and
// theta turn left with vL > vR. The paper FLC's output falls as its inputs rise, so alpha and beta carry a
// further minus sign; Ke and Kd stay positive.
inline void mirrored_gains(const double* magnitudes, double* gains) {
    constexpr double kWheelSign[6] = {1, 1, 1, -1, 1, -1};
    for (std::size_t b = 0; b < 6; ++b) {
        const double* m = magnitudes + 4 * (b / 2);
        double* g = gains + 4 * b;
        g[0] = m[0];
        g[1] = m[1];
        g[2] = -kWheelSign[b] * m[2];
        g[3] = -kWheelSign[b] * m[3];
    }
}

}  // namespace examples
