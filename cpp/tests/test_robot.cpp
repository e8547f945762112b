// The exact (zero-order-hold) integration against the closed form of a differential drive on constant wheel speeds.
#include <cmath>
#include <cstring>
#include <initializer_list>

#include <doctest/doctest.h>

#include "fpid/plant/robot.hpp"

using namespace fpid;

namespace {

RobotParams exact_robot() {
    RobotParams p;
    p.integration = Integration::exact;
    return p;
}

// Wheel speeds for body speeds (v, omega) under the robot's own sign convention.
WheelSpeeds wheels(const RobotParams& p, double v, double omega) {
    return wheels_from_body(v, omega, p.half_track, p.wheel_sign);
}

}  // namespace

TEST_CASE("the readings have their names") {
    CHECK(std::strcmp(to_string(Integration::heading_first), "heading_first") == 0);
    CHECK(std::strcmp(to_string(Integration::euler), "euler") == 0);
    CHECK(std::strcmp(to_string(Integration::exact), "exact") == 0);
}

TEST_CASE("exact: a constant-curvature command lands on its circle at every step") {
    for (const WheelSign sign : {WheelSign::left_minus_right, WheelSign::standard}) {
        for (const double omega : {0.1875, -0.9, 2.5, 31.0}) {  // 31 rad/s: more than a half turn per step
            RobotParams p = exact_robot();
            p.wheel_sign = sign;
            const double v = 0.15, r = v / omega;
            const Pose p0{0.3, -0.2, 2.0};
            // The circle the robot is on: centre a radius to its left (to its right when omega < 0).
            const double cx = p0.x - r * std::sin(p0.theta), cy = p0.y + r * std::cos(p0.theta);
            Pose pose = p0;
            for (int k = 1; k <= 400; ++k) {
                pose = integrate(pose, wheels(p, v, omega), p);
                const double th = p0.theta + omega * p.dt * k;
                // The heading is a running sum: its rounding grows with its size.
                CHECK(std::fabs(pose.theta - th) <= 1e-15 * (1 + std::fabs(th)) * k);
                CHECK(std::fabs(pose.x - (cx + r * std::sin(th))) <= 1e-12);
                CHECK(std::fabs(pose.y - (cy - r * std::cos(th))) <= 1e-12);
            }
        }
    }
}

TEST_CASE("exact: omega = 0 drives a straight line") {
    const RobotParams p = exact_robot();
    const Pose p0{1.0, 2.0, -0.7};
    Pose pose = p0;
    for (int k = 1; k <= 100; ++k) {
        pose = integrate(pose, {0.4, 0.4}, p);
        CHECK(pose.theta == p0.theta);
        CHECK(std::fabs(pose.x - (p0.x + 0.4 * p.dt * k * std::cos(p0.theta))) <= 1e-13);
        CHECK(std::fabs(pose.y - (p0.y + 0.4 * p.dt * k * std::sin(p0.theta))) <= 1e-13);
    }
}

TEST_CASE("exact: the step is continuous down to omega = 0 and matches the arc's closed form") {
    // The arc form x' - x = (sin(theta + d) - sin(theta)) v / omega (d = omega dt) cancels at small omega; in long
    // double, and by its Taylor series in d where it would cancel, it is the reference the chord form must meet.
    const RobotParams p = exact_robot();
    const Pose p0{0.0, 0.0, 0.4};
    const double v = 0.25;
    const Pose straight = integrate(p0, wheels(p, v, 0.0), p);
    for (int e = 0; e <= 300; e += 5) {
        for (const double s : {1.0, -1.0}) {
            const WheelSpeeds w = wheels(p, v, s * std::pow(10.0, -e));
            const Pose q = integrate(p0, w, p);
            // The turn the robot makes from the wheel speeds it was given (omega itself rounds away when tiny).
            const long double d = static_cast<long double>(w.left - w.right) / (2.0L * p.half_track) * p.dt;
            const long double th = p0.theta;
            long double dx = 0, dy = 0;
            if (std::fabs(static_cast<double>(d)) > 1e-2) {
                dx = (std::sin(th + d) - std::sin(th)) / d;
                dy = (std::cos(th) - std::cos(th + d)) / d;
            } else {
                // (f(th + d) - f(th)) / d = sum_n d^n / (n+1)! f^(n+1)(th); the derivatives of sin cycle by four.
                const long double ds[4] = {std::cos(th), -std::sin(th), -std::cos(th), std::sin(th)};
                long double term = 1;  // d^n / (n+1)!
                for (int n = 0; n < 12; ++n) {
                    dx += term * ds[n % 4];
                    dy -= term * ds[(n + 1) % 4];  // cos^(n+1) = sin^(n+2)
                    term *= d / (n + 2);
                }
            }
            dx *= v * p.dt;
            dy *= v * p.dt;
            CHECK(std::fabs(q.x - static_cast<double>(dx)) <= 1e-16);
            CHECK(std::fabs(q.y - static_cast<double>(dy)) <= 1e-16);
            // Continuity at 0: the chord turns by h = d / 2 from the straight step.
            const double gap = std::hypot(q.x - straight.x, q.y - straight.y);
            CHECK(gap <= v * p.dt * std::fabs(static_cast<double>(d)) / 2 * 1.01 + 1e-17);
        }
    }
}

TEST_CASE("heading_first and euler are the two Euler steps the exact arc lies between") {
    // One step of each reading with the same wheel speeds: both move v dt, along the new and the old heading;
    // the exact chord is shorter by sin(h) / h and points between them.
    RobotParams p;
    const Pose p0{0.0, 0.0, 0.0};
    const WheelSpeeds w = wheels(p, 0.2, 1.0);
    p.integration = Integration::heading_first;
    const Pose a = integrate(p0, w, p);
    p.integration = Integration::euler;
    const Pose b = integrate(p0, w, p);
    p.integration = Integration::exact;
    const Pose c = integrate(p0, w, p);
    CHECK(a.theta == c.theta);
    CHECK(b.theta == c.theta);
    CHECK(std::fabs(std::atan2(a.y, a.x) - 0.1) <= 1e-15);
    CHECK(std::fabs(std::atan2(b.y, b.x)) <= 1e-15);
    CHECK(std::fabs(std::atan2(c.y, c.x) - 0.05) <= 1e-15);
    CHECK(std::fabs(std::hypot(c.x, c.y) - 0.02 * std::sin(0.05) / 0.05) <= 1e-16);
}

TEST_CASE("the sequence functions are the step-by-step chain and kinematics, to the bit") {
    RobotParams p;
    p.wheel_speed_limit = 0.5;
    p.wheel_accel_limit = 2.0;  // 0.2 m/s per step
    p.slip_left = 0.1;
    p.radius_scale_right = 0.97;
    p.half_track_scale = 1.2;
    const double u[] = {1.0, -1.0, 1.0, -1.0, 1.0, -1.0, 0.0, 0.0, 0.45, 0.0, 0.1, 0.3};
    constexpr std::size_t n = 6;
    double motor[2 * n];
    MotorLimit acted[2 * n];
    motor_sequence(p, u, n, motor, acted);
    const double dist[2 * n] = {0.01, -0.02, 0.0, 0.0, 0.03, 0.0, -0.01, 0.01, 0.0, 0.02, 0.005, 0.0};
    double poses[3 * (n + 1)];
    const Pose start{0.5, -0.2, 0.3};
    drive_sequence(p, start, motor, dist, n, poses);

    WheelSpeeds m{0.0, 0.0};
    Pose q = start;
    const MotorLimit want[2 * n] = {MotorLimit::rate,  MotorLimit::rate,  MotorLimit::rate, MotorLimit::rate,
                                    MotorLimit::speed, MotorLimit::speed, MotorLimit::rate, MotorLimit::rate,
                                    MotorLimit::none,  MotorLimit::rate,  MotorLimit::rate, MotorLimit::rate};
    for (std::size_t k = 0; k < n; ++k) {
        bool sat = false;
        WheelSpeeds applied = actuate({u[2 * k], u[2 * k + 1]}, p, m, sat);
        CHECK(motor[2 * k] == m.left);
        CHECK(motor[2 * k + 1] == m.right);
        CHECK(acted[2 * k] == want[2 * k]);
        CHECK(acted[2 * k + 1] == want[2 * k + 1]);
        CHECK(sat == (acted[2 * k] != MotorLimit::none || acted[2 * k + 1] != MotorLimit::none));
        applied.left += dist[2 * k];
        applied.right += dist[2 * k + 1];
        q = integrate(q, applied, p);
        CHECK(poses[3 * k + 3] == q.x);
        CHECK(poses[3 * k + 4] == q.y);
        CHECK(poses[3 * k + 5] == q.theta);
    }
    CHECK(poses[0] == start.x);
}
