#include "fpid/plant/robot.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "../util/errors.hpp"

namespace fpid {

namespace {
constexpr double kPi = 3.14159265358979323846;

using detail::num;
using detail::fail;

void require_positive(double v, const char* name) {
    if (!(std::isfinite(v) && v > 0)) fail(std::string(name) + " must be finite and > 0, got " + num(v));
}
void require_nonneg(double v, const char* name) {
    if (!(std::isfinite(v) && v >= 0)) fail(std::string(name) + " must be finite and >= 0, got " + num(v));
}
void require_slip(double v, const char* name) {
    if (!(std::isfinite(v) && v >= 0 && v < 1)) fail(std::string(name) + " must be in [0, 1), got " + num(v));
}
double sign_of(WheelSign s) { return s == WheelSign::left_minus_right ? 1.0 : -1.0; }
}  // namespace

const char* to_string(WheelSign s) { return s == WheelSign::left_minus_right ? "left_minus_right" : "standard"; }
const char* to_string(Integration i) {
    switch (i) {
        case Integration::heading_first: return "heading_first";
        case Integration::euler: return "euler";
        case Integration::exact: return "exact";
    }
    return "?";
}

WheelSpeeds wheels_from_body(double v, double omega, double half_track, WheelSign sign) {
    const double d = sign_of(sign) * half_track * omega;
    return {v + d, v - d};
}

void body_from_wheels(const WheelSpeeds& w, double half_track, WheelSign sign, double& v, double& omega) {
    v = 0.5 * (w.left + w.right);
    omega = sign_of(sign) * (w.left - w.right) / (2.0 * half_track);
}

double wrap_angle(double a) {
    // remainder is exact and lands in [-pi, pi]; move the -pi end to +pi so the range is (-pi, pi].
    const double r = std::remainder(a, 2.0 * kPi);
    return r <= -kPi ? r + 2.0 * kPi : r;
}

void validate(const RobotParams& p) {
    require_positive(p.dt, "dt");
    require_positive(p.half_track, "half_track");
    require_positive(p.wheel_radius, "wheel_radius");
    if (!(p.wheel_speed_limit > 0) || std::isnan(p.wheel_speed_limit))
        fail("wheel_speed_limit must be > 0 (inf = no limit), got " + num(p.wheel_speed_limit));
    if (!(p.wheel_accel_limit > 0) || std::isnan(p.wheel_accel_limit))
        fail("wheel_accel_limit must be > 0 (inf = no limit), got " + num(p.wheel_accel_limit));
    if (p.delay_steps < 0) fail("delay_steps must be >= 0, got " + std::to_string(p.delay_steps));
    require_slip(p.slip_left, "slip_left");
    require_slip(p.slip_right, "slip_right");
    require_positive(p.radius_scale_left, "radius_scale_left");
    require_positive(p.radius_scale_right, "radius_scale_right");
    require_positive(p.half_track_scale, "half_track_scale");
    require_nonneg(p.noise_std_x, "noise_std_x");
    require_nonneg(p.noise_std_y, "noise_std_y");
    require_nonneg(p.noise_std_theta, "noise_std_theta");
}

Pose integrate(const Pose& p, const WheelSpeeds& w, const RobotParams& params) {
    const double v = 0.5 * (w.left + w.right);
    const double dtheta = sign_of(params.wheel_sign) * (w.left - w.right) * params.dt /
                          (2.0 * params.half_track * params.half_track_scale);
    const double theta = p.theta + dtheta;
    // `speed` is the speed along the chord; heading_first and euler keep the operations of 0.2 bit for bit.
    double along = p.theta, speed = v;
    switch (params.integration) {
        case Integration::heading_first: along = theta; break;
        case Integration::euler: break;
        case Integration::exact: {
            // The chord of the arc points half the turn ahead and is sin(h) / h of the arc's length. sin(h) / h
            // has no cancellation at small h (sin(h) rounds to h below 1e-8), so only h = 0 needs its own value.
            const double h = 0.5 * dtheta;
            along = p.theta + h;
            if (h != 0.0) speed *= std::sin(h) / h;
            break;
        }
    }
    return {p.x + speed * std::cos(along) * params.dt, p.y + speed * std::sin(along) * params.dt, theta};
}

double motor_step(double command, double& motor, double max_step, double lim, MotorLimit& acted) {
    double m = command;
    acted = MotorLimit::none;
    const double dv = command - motor;
    if (std::fabs(dv) > max_step) {
        m = motor + (dv > 0 ? max_step : -max_step);
        acted = MotorLimit::rate;
    }
    if (std::fabs(m) > lim) {
        m = m > 0 ? lim : -lim;
        acted = MotorLimit::speed;
    }
    motor = m;
    return m;
}

double motor_step(double command, double& motor, double max_step, double lim, bool& saturated) {
    MotorLimit acted;
    const double m = motor_step(command, motor, max_step, lim, acted);
    if (acted != MotorLimit::none) saturated = true;
    return m;
}

WheelSpeeds wheel_speeds_of(const WheelSpeeds& motor, const RobotParams& params) {
    return {motor.left * (1.0 - params.slip_left) * params.radius_scale_left,
            motor.right * (1.0 - params.slip_right) * params.radius_scale_right};
}

WheelSpeeds actuate(const WheelSpeeds& delayed, const RobotParams& params, WheelSpeeds& motor, bool& saturated) {
    // inf * dt stays inf, so an unlimited rate never clips.
    const double max_step = params.wheel_accel_limit * params.dt, lim = params.wheel_speed_limit;
    saturated = false;
    motor_step(delayed.left, motor.left, max_step, lim, saturated);
    motor_step(delayed.right, motor.right, max_step, lim, saturated);
    return wheel_speeds_of(motor, params);
}

void motor_sequence(const RobotParams& params, const double* delayed, std::size_t n, double* motor, MotorLimit* acted) {
    const double max_step = params.wheel_accel_limit * params.dt, lim = params.wheel_speed_limit;
    double m[2] = {0.0, 0.0};  // a robot starts at rest
    for (std::size_t k = 0; k < 2 * n; ++k) motor[k] = motor_step(delayed[k], m[k % 2], max_step, lim, acted[k]);
}

void drive_sequence(const RobotParams& params, const Pose& start, const double* motor, const double* disturbance,
                    std::size_t n, double* poses) {
    Pose p = start;
    poses[0] = p.x, poses[1] = p.y, poses[2] = p.theta;
    for (std::size_t k = 0; k < n; ++k) {
        WheelSpeeds applied = wheel_speeds_of({motor[2 * k], motor[2 * k + 1]}, params);
        if (disturbance != nullptr) applied.left += disturbance[2 * k], applied.right += disturbance[2 * k + 1];
        p = integrate(p, applied, params);
        poses[3 * k + 3] = p.x, poses[3 * k + 4] = p.y, poses[3 * k + 5] = p.theta;
    }
}

namespace {
inline std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
inline std::uint64_t splitmix(std::uint64_t& z) {
    std::uint64_t r = (z += 0x9E3779B97F4A7C15ull);
    r = (r ^ (r >> 30)) * 0xBF58476D1CE4E5B9ull;
    r = (r ^ (r >> 27)) * 0x94D049BB133111EBull;
    return r ^ (r >> 31);
}
}  // namespace

void NormalRng::reseed(std::uint64_t seed) {
    std::uint64_t z = seed;
    for (auto& s : s_) s = splitmix(z);
    has_spare_ = false;
}

double NormalRng::uniform() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    // 53 random bits shifted by half a unit: never exactly 0 or 1, so log() below is finite.
    return (static_cast<double>(result >> 11) + 0.5) * 0x1.0p-53;
}

double NormalRng::normal() {
    if (has_spare_) {
        has_spare_ = false;
        return spare_;
    }
    const double u1 = uniform(), u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1)), a = 2.0 * kPi * u2;
    spare_ = r * std::sin(a);
    has_spare_ = true;
    return r * std::cos(a);
}

}  // namespace fpid
