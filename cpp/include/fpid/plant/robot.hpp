// Differential-drive kinematics (Mohamed & Abbas, Eq. 19-21) and the actuation/sensing options around it.
// Units: positions [m], headings [rad], wheel linear speeds [m/s], dt [s].
//
// One step of integrate() on the wheel speeds vL, vR actually applied, v = 0.5 (vL + vR):
//   theta' = theta + s (vL - vR) dt / (2 L),  x' = x + v c cos(phi) dt,  y' = y + v c sin(phi) dt
// with s = +1 for WheelSign::left_minus_right (the paper's sign: the robot turns with vL - vR) and s = -1 for the standard one. The
// heading phi the robot moves along, and the factor c, are set by RobotParams::integration:
//   Integration::heading_first  phi = theta', c = 1  heading first, Eq. 19-21 in the order printed (the default);
//   Integration::euler  phi = theta, c = 1   explicit forward Euler, the heading at the start of the step;
//   Integration::exact  phi = (theta + theta') / 2, c = sin(h) / h with h = (theta' - theta) / 2: the chord of the
//                       arc a robot drives holding vL, vR constant over dt (zero-order hold), exact for the model.
// Before integration the commanded speeds pass the actuation chain of RobotParams (delay, wheel acceleration
// and speed limits, slip, radius mismatch, additive disturbance); the controller may see a noisy pose.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>

namespace fpid {

// left_minus_right: omega = (vL - vR) / 2L, the paper's sign as printed; standard: omega = (vR - vL) / 2L.
enum class WheelSign { left_minus_right, standard };

// Order of the updates within one step of Eq. 19-21.
// heading_first: as printed, theta(k) = theta(k-1) + omega dt first, then x(k), y(k) move along that new theta(k)
//        (semi-implicit Euler). Only under this reading can a robot follow the chord headings of Eq. 36/39 and
//        the positions at once, which Table 2's 1e-6 MSEs need.
// euler: explicit forward Euler, position along theta(k-1), the heading at the start of the step.
// exact: not the paper's; the continuous-time model integrated exactly under a zero-order hold of the wheel
//        speeds, so a constant command drives the circle of radius v / omega it stands for.
enum class Integration { heading_first, euler, exact };

const char* to_string(WheelSign s);
const char* to_string(Integration i);

struct Pose {
    double x = 0.0;      // [m]
    double y = 0.0;      // [m]
    double theta = 0.0;  // [rad], not wrapped
};

struct WheelSpeeds {
    double left = 0.0;   // vL [m/s], linear speed of the wheel's contact point
    double right = 0.0;  // vR [m/s]
};

// Body speeds (v [m/s], omega [rad/s]) -> wheel speeds, through the same sign convention as the model, so a
// controller that thinks in (v, omega) drives the robot identically under either convention.
WheelSpeeds wheels_from_body(double v, double omega, double half_track, WheelSign sign);
// The inverse map: omega = s (vL - vR) / (2 L), v = (vL + vR) / 2.
void body_from_wheels(const WheelSpeeds& w, double half_track, WheelSign sign, double& v, double& omega);

// Heading difference wrapped to (-pi, pi].
double wrap_angle(double a);

struct RobotParams {
    double dt = 0.1;            // sampling interval [s], > 0
    double half_track = 0.1;    // L [m]: half the distance between the wheels (platform width 0.2 m), > 0
    double wheel_radius = 0.1;  // R [m]: only used to report wheel angular speeds [rad/s], > 0
    WheelSign wheel_sign = WheelSign::left_minus_right;
    Integration integration = Integration::heading_first;

    // Options, all off by default. The actuation chain per step is:
    //   commanded u -> delayed by delay_steps -> motor speed m (rate- then speed-limited, below) -> scaled by
    //   (1 - slip) * radius_scale per wheel -> plus the additive disturbance -> integrated (with the true half
    //   track L * half_track_scale).
    // A motor holds its speed between steps and starts at rest (m = 0):
    //   m_k = clip(m_{k-1} + clip(u_k - m_{k-1}, +-wheel_accel_limit dt), +-wheel_speed_limit).
    double wheel_speed_limit = std::numeric_limits<double>::infinity();  // [m/s], > 0; inf = no saturation
    double wheel_accel_limit = std::numeric_limits<double>::infinity();  // [m/s^2], > 0; inf = no rate limit
    int delay_steps = 0;           // actuation delay in samples, >= 0; commands before the first are zero
    double slip_left = 0.0;        // fraction of wheel speed lost to slip, in [0, 1)
    double slip_right = 0.0;
    double radius_scale_left = 1.0;   // true radius / nominal radius, > 0 (radius mismatch)
    double radius_scale_right = 1.0;
    // True / nominal half track, > 0 (track-width mismatch): the plant turns with L * half_track_scale while the
    // controllers map (v, omega) to wheels with the nominal L they were set up with.
    double half_track_scale = 1.0;
    // Gaussian pose-measurement noise: the controller sees pose + N(0, std^2) per coordinate, drawn each step
    // from a generator seeded with noise_seed at the start of every rollout; the true pose is integrated.
    double noise_std_x = 0.0;      // [m], >= 0
    double noise_std_y = 0.0;      // [m], >= 0
    double noise_std_theta = 0.0;  // [rad], >= 0
    std::uint64_t noise_seed = 0;

    bool has_noise() const { return noise_std_x > 0 || noise_std_y > 0 || noise_std_theta > 0; }
};

// Throws std::invalid_argument naming the field ("half_track must be > 0, got -1").
void validate(const RobotParams& p);

// One step of Eq. 19-21 over params.dt [s] with the wheel speeds actually applied [m/s] (after the actuation
// chain), in params.integration's reading: heading first (paper), explicit Euler or the exact arc; see the top of
// this file.
Pose integrate(const Pose& p, const WheelSpeeds& applied, const RobotParams& params);

// Which limit set a motor's speed in one step: none (the motor reached its command), the rate limit alone (it
// ramped by max_step towards the command) or the speed limit (it is pinned at +-wheel_speed_limit).
enum class MotorLimit : std::uint8_t { none = 0, rate = 1, speed = 2 };

// One motor of the actuation chain: from `motor` [m/s] (the previous step's speed, updated in place) towards
// `command` [m/s] by at most max_step = wheel_accel_limit dt [m/s], then clipped to +-lim = wheel_speed_limit.
// Returns the new speed and says which limit acted. The controllers' anti-windup runs the same function as its
// model of the motors, so its model and the plant agree to the bit.
double motor_step(double command, double& motor, double max_step, double lim, MotorLimit& acted);
// As above; sets `saturated` when either limit acted (and leaves it as it was otherwise).
double motor_step(double command, double& motor, double max_step, double lim, bool& saturated);

// The wheel speeds [m/s] the motors' speeds `motor` [m/s] give after slip and radius mismatch, before the
// disturbance: m (1 - slip) radius_scale per wheel.
WheelSpeeds wheel_speeds_of(const WheelSpeeds& motor, const RobotParams& params);

// The actuation chain before the disturbance: delay is handled by the caller, this does the rate limit
// (|m_k - m_{k-1}| <= wheel_accel_limit dt), then the speed limit (|m_k| <= wheel_speed_limit) on the motor
// speeds `motor` [m/s] (in: the previous step's, out: this step's), then the slip/radius scaling.
// `saturated` is set when either wheel hit either limit.
WheelSpeeds actuate(const WheelSpeeds& delayed, const RobotParams& params, WheelSpeeds& motor, bool& saturated);

// The actuation chain and Eq. 19-21 over whole sequences, exactly as a rollout runs them step by step, for a
// caller that chooses every command itself (the open-loop bound). Arrays are row-major, one row per step.
// motor_sequence: the motor speeds `motor` (n x 2: left, right) [m/s] from rest under the already-delayed
// commands `delayed` (n x 2) [m/s], and the limit that acted on each (n x 2). params is validated by the caller.
void motor_sequence(const RobotParams& params, const double* delayed, std::size_t n, double* motor, MotorLimit* acted);
// drive_sequence: the poses (n + 1 x 3: x [m], y [m], theta [rad]) from `start` when the motors run at `motor`
// (n x 2) [m/s]: each step wheel_speeds_of(motor), plus `disturbance` (n x 2 [m/s], or nullptr for none), then
// integrate().
void drive_sequence(const RobotParams& params, const Pose& start, const double* motor, const double* disturbance,
                    std::size_t n, double* poses);

// Deterministic standard normal draws (xoshiro256** + Box-Muller), identical on every platform.
class NormalRng {
public:
    explicit NormalRng(std::uint64_t seed = 0) { reseed(seed); }
    void reseed(std::uint64_t seed);
    double uniform();  // in (0, 1)
    double normal();

private:
    std::uint64_t s_[4];
    double spare_ = 0.0;
    bool has_spare_ = false;
};

}  // namespace fpid
