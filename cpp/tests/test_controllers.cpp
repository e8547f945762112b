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

// A PID whose only gain is ki = 1 on the x loop of both wheels: its command is the integral of e1. dt = 0.1 s.
LinearPID integrator_with(const LoopOptions& o, double wheel_speed_limit) {
    double g[LinearPID::kGains] = {};
    g[1] = 1.0;  // ki of (x, L)
    g[4] = 1.0;  // ki of (x, R)
    LinearPID c(g, ErrorFrame::robot, false, o);
    ControlContext ctx;
    ctx.dt = 0.1;
    ctx.wheel_speed_limit = wheel_speed_limit;
    c.setup(ctx);
    c.reset();
    return c;
}

// integrator_with() against a 0.5 m/s limit.
LinearPID integrator(AntiWindup mode, double tracking_time = 1.0) {
    LoopOptions o;
    o.anti_windup = mode;
    o.tracking_time = tracking_time;
    return integrator_with(o, 0.5);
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

namespace {

// A straight line at 0.2 m/s along +x for 20 s.
Reference straight_line(double dt = 0.1) {
    Reference ref;
    for (int k = 0; k <= 200; ++k) {
        ref.t.push_back(k * dt);
        ref.x.push_back(0.2 * dt * k);
        ref.y.push_back(0.0);
        ref.theta.push_back(0.0);
        ref.v.push_back(0.2);
        ref.omega.push_back(0.0);
    }
    return ref;
}

// How far ahead of the reference the robot ends [m]: the feed-forward alone (a PID with every gain zero), with
// the observer (lambda = 1), under a constant wheel disturbance d [m/s] on both wheels and the given actuation
// delay, of which the controller is told known_delay. The loop is written out (rollouts tell the controller
// the robot's own delay) so that the two can differ.
double final_lead(double d, int delay_steps, int known_delay, bool lead) {
    const Reference ref = straight_line();
    const double g[LinearPID::kGains] = {};
    LoopOptions o;
    o.observer_gain = 1.0;
    o.observer_lead = lead;
    LinearPID c(g, ErrorFrame::robot, true, o);
    RobotParams robot;
    c.setup({robot.dt, robot.half_track, robot.wheel_sign, kInf, kInf, known_delay, robot.integration});
    c.reset();
    std::vector<WheelSpeeds> in_flight(static_cast<std::size_t>(delay_steps));  // zeros before the first
    Pose p;
    for (std::size_t k = 0; k + 1 < ref.size(); ++k) {
        ControlInput in;
        in.pose = p;
        in.reference = {ref.x[k], ref.y[k], ref.theta[k]};
        in.v_r = ref.v[k];
        WheelSpeeds u = c.step(in);
        if (delay_steps > 0) {
            in_flight.push_back(u);
            u = in_flight.front();
            in_flight.erase(in_flight.begin());
        }
        p = integrate(p, {u.left + d, u.right + d}, robot);
    }
    return p.x - ref.x.back();
}

}  // namespace

TEST_CASE("the disturbance observer cancels a constant wheel disturbance after (delay + 1) steps") {
    // lambda = 1: the first change of pose measured gives the disturbance exactly, and from then on every
    // command gives it back; what was driven before the first compensated command reached the wheels stays:
    // (delay + 1) d dt, or one step less with the lead (its first estimate is extrapolated to 2 d).
    const double d = 0.05, dt = 0.1;
    for (int delay = 0; delay <= 3; ++delay) {
        const double undisturbed = final_lead(0.0, delay, delay, false);
        CHECK(final_lead(d, delay, delay, false) - undisturbed == doctest::Approx((delay + 1) * d * dt).epsilon(1e-9));
        CHECK(final_lead(d, delay, delay, true) - undisturbed == doctest::Approx(delay * d * dt).epsilon(1e-9));
    }
    // Without the observer the disturbance drives the robot ahead all the way: 20 s x 0.05 m/s.
    const Reference ref = straight_line();
    const double g[LinearPID::kGains] = {};
    LinearPID plain(g, ErrorFrame::robot, true);
    Disturbance dist;
    dist.left.assign(ref.size(), d);
    dist.right.assign(ref.size(), d);
    SimResult r = simulate(ref, plain, RobotParams{}, Pose{}, dist);
    CHECK(r.pose[3 * (r.n_samples - 1)] - ref.x.back() == doctest::Approx(20.0 * d).epsilon(1e-9));
    // simulate() tells the controller the robot's delay: the same as the loop above with the delay known.
    LoopOptions o;
    o.observer_gain = 1.0;
    LinearPID observed(g, ErrorFrame::robot, true, o);
    RobotParams delayed;
    delayed.delay_steps = 2;
    r = simulate(ref, observed, delayed, Pose{}, dist);
    CHECK(r.pose[3 * (r.n_samples - 1)] - ref.x.back() ==
          doctest::Approx(final_lead(d, 2, 2, false)).epsilon(1e-9));
}

TEST_CASE("the observer inverts every integration reading exactly while the robot turns") {
    // One wheel disturbed by d on a robot turning at 0.5 rad/s: the observer's estimate (what it subtracts) is d
    // on that wheel and 0 on the other, to rounding, in each reading, once it has seen one step.
    for (Integration reading : {Integration::heading_first, Integration::euler, Integration::exact}) {
        RobotParams robot;
        robot.integration = reading;
        ControlContext ctx{robot.dt, robot.half_track, robot.wheel_sign, kInf, kInf, 0, reading};
        detail::WheelObserver obs;
        obs.reset(ctx);
        const WheelSpeeds cmd = wheels_from_body(0.2, 0.5, robot.half_track, robot.wheel_sign);
        const double u[2] = {cmd.left, cmd.right};
        Pose p{0.3, -0.1, 0.7};
        for (int k = 0; k < 5; ++k) {
            obs.observe(ctx, p, 1.0);
            if (k > 0) {
                CHECK(obs.compensation(0, false) == doctest::Approx(0.03).epsilon(1e-12));
                CHECK(std::fabs(obs.compensation(1, false)) < 1e-13);
            }
            obs.sent(ctx, u);
            p = integrate(p, {cmd.left + 0.03, cmd.right}, robot);
        }
    }
}

TEST_CASE("an observer whose motor model misses the delay feeds it back; knowing it, it holds") {
    // The delay is the robot's to declare (ControlContext::delay_steps): declared, the disturbance is cancelled
    // as above; undeclared, the observer reads the commands still in flight as a disturbance. With two samples
    // missed the estimate obeys d_k = d + d_(k-1) - d_(k-3), whose roots z^3 - z^2 + 1 = 0 include a pair of
    // modulus 1.15: it grows without bound.
    const double d = 0.05, dt = 0.1;
    CHECK(final_lead(d, 2, 2, false) - final_lead(0.0, 2, 2, false) == doctest::Approx(3 * d * dt).epsilon(1e-9));
    CHECK(std::fabs(final_lead(d, 2, 0, false) - final_lead(0.0, 2, 2, false)) > 10 * d * dt);
}

TEST_CASE("bad observer options and a negative delay are refused, naming the field") {
    LoopOptions o;
    o.observer_gain = 1.5;
    CHECK(throws_with([&] { validate(o); }, "observer_gain must lie in [0, 1], got 1.5"));
    o.observer_gain = std::nan("");
    CHECK(throws_with([&] { validate(o); }, "observer_gain must lie in [0, 1]"));
    Kanayama k;
    ControlContext ctx;
    ctx.delay_steps = -1;
    CHECK(throws_with([&] { k.setup(ctx); }, "delay_steps must be >= 0, got -1"));
}

namespace {
// The integrator with forgetting integrators and no limits.
LinearPID forgetting_integrator(double leak, double band) {
    LoopOptions o;
    o.integral_leak = leak;
    o.integral_band = band;
    return integrator_with(o, kInf);
}
}  // namespace

TEST_CASE("a leaking integral is the backward-Euler geometric sum and levels off at e / leak") {
    // I_k = q I_(k-1) + e dt, q = 1 / (1 + leak dt): I_k = e dt (1 - q^k) / (1 - q) -> e (1 + leak dt) / leak.
    const double leak = 0.5, e = 0.3, q = 1.0 / (1.0 + leak * 0.1);
    LinearPID c = forgetting_integrator(leak, 0.0);
    double u = 0.0;
    for (int k = 1; k <= 400; ++k) {
        u = step_with_error(c, e).left;
        CHECK(u == doctest::Approx(e * 0.1 * (1.0 - std::pow(q, k)) / (1.0 - q)).epsilon(1e-12));
    }
    CHECK(u == doctest::Approx(e * (1.0 + leak * 0.1) / leak).epsilon(1e-8));
}

TEST_CASE("a band holds every integrator while the robot is farther than it from the reference point") {
    LinearPID held = forgetting_integrator(0.0, 0.2), free = forgetting_integrator(0.0, 0.5);
    for (int k = 1; k <= 10; ++k) {
        CHECK(step_with_error(held, 0.3).left == 0.0);  // 0.3 m away, outside 0.2: nothing integrated
        CHECK(step_with_error(free, 0.3).left == doctest::Approx(0.03 * k).epsilon(1e-12));
    }
    // Back inside the band, the held integrator starts from where it stopped (zero), not from a lost transient.
    CHECK(step_with_error(held, 0.1).left == doctest::Approx(0.01).epsilon(1e-12));
}

TEST_CASE("bad forgetting options are refused, naming the field") {
    LoopOptions o;
    o.integral_leak = -1.0;
    CHECK(throws_with([&] { validate(o); }, "integral_leak must be finite and >= 0, got -1"));
    o.integral_leak = kInf;
    CHECK(throws_with([&] { validate(o); }, "integral_leak must be finite and >= 0"));
    o.integral_leak = 0.0;
    o.integral_band = std::nan("");
    CHECK(throws_with([&] { validate(o); }, "integral_band must be finite and >= 0"));
}
