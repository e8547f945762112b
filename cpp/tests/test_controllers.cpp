// Anti-windup and lateral convergence of the six-loop controllers, against closed forms.
#include <cmath>
#include <limits>
#include <vector>

#include <doctest/doctest.h>

#include "fpid/control/controllers.hpp"
#include "fpid/rollout/rollout.hpp"
#include "throws_with.hpp"

using namespace fpid;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A PID whose only gain is ki = 1 on the x loop of both wheels: its command is the integral of e1.
LinearPID integrator(AntiWindup mode, double tracking_time = 1.0) {
    double g[LinearPID::kGains] = {};
    g[1] = 1.0;  // ki of (x, L)
    g[4] = 1.0;  // ki of (x, R)
    LoopOptions o;
    o.anti_windup = mode;
    o.tracking_time = tracking_time;
    LinearPID c(g, ErrorFrame::robot, false, o);
    ControlContext ctx;
    ctx.dt = 0.1;
    ctx.wheel_speed_limit = 0.5;
    c.setup(ctx);
    c.reset();
    return c;
}

// A constant along-track error e1 = e (the reference e metres ahead of a robot at the origin facing +x).
WheelSpeeds step_with_error(Controller& c, double e) {
    ControlInput in;
    in.reference = {e, 0.0, 0.0};
    return c.step(in);
}

// Steps after the error turns from +1 (held for 200 steps) to -1 until the command leaves the +0.5 limit.
int recovery_steps(AntiWindup mode) {
    LinearPID c = integrator(mode);
    for (int k = 0; k < 200; ++k) step_with_error(c, 1.0);
    for (int k = 1; k < 1000; ++k)
        if (step_with_error(c, -1.0).left < 0.5) return k;
    return 1000;
}

}  // namespace

TEST_CASE("clamping holds the integral at the speed limit; without anti-windup it winds up") {
    // ki = 1, e = 1, dt = 0.1: the integral term grows by 0.1 per step and reaches the 0.5 m/s limit at step 5.
    LinearPID none = integrator(AntiWindup::none), clamped = integrator(AntiWindup::clamping);
    for (int k = 1; k <= 20; ++k) {
        const WheelSpeeds a = step_with_error(none, 1.0), b = step_with_error(clamped, 1.0);
        CHECK(a.left == doctest::Approx(0.1 * k).epsilon(1e-12));     // unbounded, as the paper's controller
        CHECK(b.left == doctest::Approx(std::fmin(0.1 * k, 0.5)).epsilon(1e-12));  // sent clipped, integral held
    }
    // One step of the opposite error brings the clamped command back inside: 0.5 - 0.1.
    CHECK(step_with_error(clamped, -1.0).left == doctest::Approx(0.4).epsilon(1e-12));
    CHECK(step_with_error(none, -1.0).left == doctest::Approx(1.9).epsilon(1e-12));
}

TEST_CASE("recovery after saturation: clamping at once, back-calculation in a few steps, none after the windup") {
    CHECK(recovery_steps(AntiWindup::clamping) == 1);
    // Back-calculation with Tt = 1 s settles the integral at the fixed point I = I + e dt + (0.5 - (I + e dt)) dt / Tt,
    // I = 1.4: from there the error of -1 takes it below 0.5 within about ten steps.
    const int back = recovery_steps(AntiWindup::back_calculation);
    CHECK(back > 1);
    CHECK(back <= 12);
    CHECK(recovery_steps(AntiWindup::none) >= 195);  // 200 steps of windup to undo at 0.1 per step
}

TEST_CASE("on a robot without limits anti-windup changes no bit") {
    const double gains[FuzzyPID::kGains] = {1.2, 0.3, 2.0, 0.5, 1.2, 0.3, -2.0, -0.5, 3.0, 0.1, 1.0, 0.2,
                                            3.0, 0.1, -1.0, -0.2, 0.8, 0.05, 4.0, 0.3, 0.8, 0.05, -4.0, -0.3};
    for (AntiWindup mode : {AntiWindup::clamping, AntiWindup::back_calculation}) {
        LoopOptions o;
        o.anti_windup = mode;
        FuzzyPID a(paper_flc_engine(), gains, ErrorFrame::robot, true), b(paper_flc_engine(), gains, ErrorFrame::robot, true, o);
        a.setup({});
        b.setup({});
        a.reset();
        b.reset();
        for (int k = 0; k < 50; ++k) {
            ControlInput in;
            in.pose = {0.01 * k, -0.02 * std::sin(0.3 * k), 0.1 * std::cos(0.2 * k)};
            in.reference = {0.012 * k, 0.0, 0.05};
            in.v_r = 0.12;
            in.omega_r = 0.01;
            const WheelSpeeds wa = a.step(in), wb = b.step(in);
            CHECK(wa.left == wb.left);
            CHECK(wa.right == wb.right);
        }
    }
}

TEST_CASE("a fuzzy PID with anti-windup never sends more than the speed limit") {
    const double gains[FuzzyPID::kGains] = {5, 0, 50, 1, 5, 0, 50, 1, 5, 0, 50, 1, 5, 0, -50, -1, 5, 0, 50, 1, 5, 0, -50, -1};
    LoopOptions o;
    o.anti_windup = AntiWindup::clamping;
    FuzzyPID c(paper_flc_engine(), gains, ErrorFrame::robot, false, o);
    ControlContext ctx;
    ctx.wheel_speed_limit = 0.3;
    ctx.wheel_accel_limit = 1.0;
    c.setup(ctx);
    c.reset();
    double motor = 0.0;
    for (int k = 0; k < 100; ++k) {
        ControlInput in;
        in.reference = {1.0, 0.5, 0.3};
        const WheelSpeeds w = c.step(in);
        CHECK(std::fabs(w.left) <= 0.3);
        CHECK(std::fabs(w.right) <= 0.3);
        motor = w.left;
    }
    CHECK(std::fabs(motor) == doctest::Approx(0.3));  // pinned at the limit by the constant error, not beyond it
}

TEST_CASE("the lateral coupling makes a robot beside a straight path converge to it") {
    // A line along +x at 0.2 m/s; the robot starts 10 cm to its right, heading along it. The PID steers the
    // heading only (omega = 2 e3 through the theta blocks, L = 0.1 m) and feeds the speeds forward: without
    // the coupling nothing turns the lateral error into a heading error, and it stays.
    const double dt = 0.1, v = 0.2;
    Reference ref;
    for (int k = 0; k <= 300; ++k) {
        ref.t.push_back(dt * k);
        ref.x.push_back(v * dt * k);
        ref.y.push_back(0.0);
        ref.theta.push_back(0.0);
        ref.v.push_back(v);
        ref.omega.push_back(0.0);
    }
    double g[LinearPID::kGains] = {};
    g[12] = 0.2;   // kp of (theta, L): vL = K L e3
    g[15] = -0.2;  // kp of (theta, R): vR = -K L e3, so omega = (vL - vR) / 2L = K e3 under the paper's sign
    RobotParams robot;
    const auto final_lateral = [&](double k) {
        LoopOptions o;
        o.lateral_gain = k;
        LinearPID c(g, ErrorFrame::robot, true, o);
        const SimResult r = simulate(ref, c, robot, Pose{0.0, -0.1, 0.0});
        return std::fabs(r.error[3 * (r.n_samples - 1) + 1]);
    };
    CHECK(final_lateral(0.0) == doctest::Approx(0.1).epsilon(1e-9));
    // k = 5 1/m: e2' = -v sin(atan(k e2)) ~ -k v e2 once the heading has followed, a time constant of about
    // 1 / (k v) = 1 s; after 30 s nothing of the 10 cm is left.
    CHECK(final_lateral(5.0) < 1e-6);
}

TEST_CASE("bad loop options and limits are refused, naming the field") {
    LoopOptions o;
    o.lateral_gain = -1.0;
    CHECK(throws_with([&] { validate(o); }, "lateral_gain must be finite and >= 0, got -1"));
    o.lateral_gain = 0.0;
    o.tracking_time = 0.0;
    CHECK(throws_with([&] { validate(o); }, "tracking_time must be finite and > 0"));
    const double g[3] = {1, 1, 1};
    Kanayama k(g[0], g[1], g[2]);
    ControlContext ctx;
    ctx.wheel_speed_limit = 0.0;
    CHECK(throws_with([&] { k.setup(ctx); }, "wheel_speed_limit must be > 0"));
    ctx.wheel_speed_limit = kInf;
    ctx.wheel_accel_limit = -1.0;
    CHECK(throws_with([&] { k.setup(ctx); }, "wheel_accel_limit must be > 0"));
}

TEST_CASE("a Kanayama base with every block at zero is Kanayama's law, bit for bit; blocks add on top") {
    // An arc at 0.2 m/s and 0.1 rad/s, started 5 cm off to the side and 0.3 rad off in heading.
    Reference ref;
    const double dt = 0.1;
    for (int k = 0; k <= 300; ++k) {
        const double t = k * dt;
        ref.t.push_back(t);
        ref.x.push_back(2.0 * std::sin(0.1 * t));
        ref.y.push_back(2.0 * (1.0 - std::cos(0.1 * t)));
        ref.theta.push_back(0.1 * t);
        ref.v.push_back(0.2);
        ref.omega.push_back(0.1);
    }
    RobotParams robot;
    robot.wheel_speed_limit = 0.5;
    robot.wheel_accel_limit = 1.0;
    const Pose start{0.0, -0.05, 0.3};
    LoopOptions o;
    o.kanayama_base = true;
    o.base_gains = {1.5, 30.0, 4.0};
    o.anti_windup = AntiWindup::clamping;
    double zero[FuzzyPID::kGains] = {};
    FuzzyPID fuzzy(paper_flc_engine(), zero, ErrorFrame::robot, true, o);
    Kanayama law(1.5, 30.0, 4.0);
    const SimResult a = simulate(ref, fuzzy, robot, start), b = simulate(ref, law, robot, start);
    REQUIRE(a.n_samples == b.n_samples);
    bool same = true;
    for (std::size_t i = 0; i < a.pose.size(); ++i) same = same && a.pose[i] == b.pose[i];
    CHECK(same);
    // A block that acts moves the trajectory away from the law's.
    double g[FuzzyPID::kGains] = {};
    g[0] = 1.0;   // Ke of (x, L)
    g[3] = -0.5;  // beta of (x, L)
    FuzzyPID corrected(paper_flc_engine(), g, ErrorFrame::robot, true, o);
    const SimResult c = simulate(ref, corrected, robot, start);
    double moved = 0.0;
    for (std::size_t i = 0; i < c.pose.size(); ++i) moved = std::fmax(moved, std::fabs(c.pose[i] - b.pose[i]));
    CHECK(moved > 1e-3);
    // Without feed-forward there is nothing to replace: refused.
    CHECK(throws_with([&] { FuzzyPID(paper_flc_engine(), zero, ErrorFrame::robot, false, o); },
                      "kanayama_base needs feedforward on"));
    o.base_gains[1] = -1.0;
    CHECK(throws_with([&] { validate(o); }, "kanayama_base ky must be finite and >= 0, got -1"));
}
