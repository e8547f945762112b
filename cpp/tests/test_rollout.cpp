// Robot, controllers and rollouts against closed forms and self-consistency (determinism, divergence).
#include <cmath>
#include <limits>
#include <vector>

#include <doctest/doctest.h>

#include "fpid/control/controllers.hpp"
#include "fpid/rollout/batch.hpp"
#include "fpid/rollout/population.hpp"
#include "fpid/rollout/rollout.hpp"
#include "paths.hpp"
#include "throws_with.hpp"

using namespace fpid;

namespace {
constexpr double kPi = 3.14159265358979323846;

// Constant body speeds carried in the reference's v, omega columns; a zero-gain PID with feed-forward then
// commands exactly those speeds, which isolates the kinematics.
Reference constant_speed_reference(std::size_t n, double dt, double v, double omega) {
    Reference r;
    for (std::size_t k = 0; k < n; ++k) {
        r.t.push_back(dt * static_cast<double>(k));
        r.x.push_back(0);
        r.y.push_back(0);
        r.theta.push_back(0);
        r.v.push_back(v);
        r.omega.push_back(omega);
    }
    return r;
}

const double kZero18[18] = {};
}  // namespace

TEST_CASE("wrap_angle lands in (-pi, pi]") {
    CHECK(std::fabs(wrap_angle(kPi) - kPi) <= 1e-15);
    CHECK(std::fabs(wrap_angle(-kPi) - kPi) <= 1e-15);
    CHECK(std::fabs(wrap_angle(3 * kPi / 2) - (-kPi / 2)) <= 1e-15);
    CHECK(std::fabs(wrap_angle(-7.0) - (-7.0 + 2 * kPi)) <= 1e-15);
}

TEST_CASE("constant wheel speeds trace the discrete Euler circle in closed form") {
    RobotParams robot;
    robot.dt = 0.1;
    const double vL = 0.3, vR = 0.2, L = robot.half_track;
    const double v = 0.5 * (vL + vR), omega = (vL - vR) / (2 * L);  // paper sign
    const Reference ref = constant_speed_reference(201, robot.dt, v, omega);
    LinearPID ff(kZero18, ErrorFrame::robot, true);
    const Pose p0{0.5, -0.25, 0.3};
    const SimResult r = simulate(ref, ff, robot, p0);
    CHECK(!r.diverged);
    CHECK(r.n_samples == 201);
    const double D = omega * robot.dt;
    const double rho = v * robot.dt / (2 * std::sin(D / 2));
    const double th0 = p0.theta + D;  // Eq. 19-21 as printed: each step moves along the heading after it
    for (std::size_t k = 0; k < r.n_samples; ++k) {
        const double kk = static_cast<double>(k);
        const double x = p0.x + rho * (std::sin(th0 + (kk - 0.5) * D) - std::sin(th0 - 0.5 * D));
        const double y = p0.y - rho * (std::cos(th0 + (kk - 0.5) * D) - std::cos(th0 - 0.5 * D));
        CHECK(std::fabs(r.pose[3 * k] - x) <= 1e-12);
        CHECK(std::fabs(r.pose[3 * k + 1] - y) <= 1e-12);
        CHECK(std::fabs(r.pose[3 * k + 2] - (p0.theta + kk * D)) <= 1e-12);
        CHECK(std::fabs(r.commanded[2 * k] - vL) <= 1e-15);
        CHECK(std::fabs(r.commanded[2 * k + 1] - vR) <= 1e-15);
    }
}

TEST_CASE("Kanayama tracks the infinity path from the paper's start pose") {
    RobotParams robot;
    const Reference ref = infinity_reference(0.1, 100.0);
    Kanayama k(1.0, 16.0, 4.0);
    const SimResult r = simulate(ref, k, robot, {0.75, 0.0, 0.0});
    CHECK(!r.diverged);
    CHECK(r.metrics.after_first_update.mse_x < 1e-3);
    CHECK(r.metrics.after_first_update.mse_y < 1e-3);
    const std::size_t last = r.n_samples - 1;
    CHECK(std::fabs(r.error[3 * last]) < 1e-3);
    CHECK(std::fabs(r.error[3 * last + 1]) < 1e-3);
}

TEST_CASE("an unstable gain set diverges, is reported and costs +inf") {
    RobotParams robot;
    const Reference ref = infinity_reference(0.1, 100.0);
    double g[18] = {};
    g[0] = g[1] = -50.0;  // positive feedback on e1 through both wheels: v grows without bound
    LinearPID pid(g, ErrorFrame::robot, false);
    const SimResult r = simulate(ref, pid, robot, {0.75, 0.0, 0.0});
    CHECK(r.diverged);
    CHECK(r.diverged_at > 0);
    CHECK(r.diverged_at < ref.size());
    CHECK(r.n_samples == r.diverged_at);
    CHECK(std::isinf(r.metrics.after_first_update.mse_path));
    CHECK(r.metrics.after_first_update.mse_path > 0);
    for (double v : r.pose) CHECK(std::isfinite(v));
}

TEST_CASE("population costs equal single rollouts and do not depend on threads") {
    RobotParams robot;
    Scenario s{infinity_reference(0.1, 20.0), {0.75, 0.0, 0.0}, {}, 1.0, std::nullopt};
    std::vector<double> gains(5 * 24);
    for (std::size_t i = 0; i < gains.size(); ++i) gains[i] = std::sin(0.7 * static_cast<double>(i) + 1.0);
    const FuzzyPID proto(paper_flc_engine(), gains.data());
    CostOptions o;
    o.threads = 1;
    const std::vector<double> c1 = evaluate_population({s}, proto, gains.data(), 5, 24, robot, o);
    o.threads = 2;
    const std::vector<double> c2 = evaluate_population({s}, proto, gains.data(), 5, 24, robot, o);
    for (std::size_t i = 0; i < 5; ++i) {
        CHECK(c1[i] == c2[i]);
        FuzzyPID one(paper_flc_engine(), gains.data() + 24 * i);
        const SimResult r = simulate(s.reference, one, robot, s.initial_pose);
        CHECK(c1[i] == (r.diverged ? o.divergence_cost : r.metrics.after_first_update.mse_path));
    }
}

TEST_CASE("a batch of runs on perturbed robots equals simulate() run by run, for any thread count") {
    const Reference ref = infinity_reference(0.1, 20.0);
    const Kanayama proto(1.0, 16.0, 4.0);
    std::vector<Run> runs(6);
    for (std::size_t i = 0; i < runs.size(); ++i) {
        const double s = static_cast<double>(i);
        runs[i].robot.radius_scale_left = 1.0 + 0.01 * s;
        runs[i].robot.half_track_scale = 1.0 - 0.02 * s;
        runs[i].robot.delay_steps = static_cast<int>(i % 3);
        runs[i].robot.noise_std_theta = 0.001 * s;
        runs[i].robot.noise_seed = i;
        runs[i].initial_pose = {0.75 + 0.01 * s, -0.01 * s, 0.0};
        if (i % 2) runs[i].disturbance = {std::vector<double>(ref.size(), 0.05), std::vector<double>(ref.size(), -0.02)};
    }
    const std::vector<SimResult> one = simulate_runs(ref, proto, runs, 1e6, 1);
    const std::vector<SimResult> two = simulate_runs(ref, proto, runs, 1e6, 2);
    REQUIRE(one.size() == runs.size());
    for (std::size_t i = 0; i < runs.size(); ++i) {
        Kanayama k(1.0, 16.0, 4.0);
        const SimResult r = simulate(ref, k, runs[i].robot, runs[i].initial_pose, runs[i].disturbance);
        CHECK(one[i].metrics.after_first_update.mse_path == r.metrics.after_first_update.mse_path);
        CHECK(one[i].metrics.all_samples.mse_theta == r.metrics.all_samples.mse_theta);
        CHECK(two[i].metrics.after_first_update.mse_path == r.metrics.after_first_update.mse_path);
        CHECK(one[i].pose.empty());  // metrics only
    }
    runs[3].robot.dt = 0.2;
    CHECK_THROWS_WITH_AS(simulate_runs(ref, proto, runs), doctest::Contains("runs[3]: "), std::invalid_argument);
}

TEST_CASE("the Eigen population overload equals the pointer one, also on a strided block") {
    RobotParams robot;
    Scenario s{infinity_reference(0.1, 10.0), {0.75, 0.0, 0.0}, {}, 1.0, std::nullopt};
    // Rows of 26 columns: 24 gains framed by a padding column on each side, so the block has outer stride 26.
    GainRows wide(4, 26);
    for (Eigen::Index i = 0; i < wide.size(); ++i) wide.data()[i] = std::cos(0.3 * static_cast<double>(i));
    const GainRows packed = wide.middleCols(1, 24);
    const FuzzyPID proto(paper_flc_engine(), packed.data());
    const std::vector<double> ref = evaluate_population({s}, proto, packed.data(), 4, 24, robot);
    const Eigen::VectorXd a = evaluate_population({s}, proto, packed, robot);
    const Eigen::VectorXd b = evaluate_population({s}, proto, wide.middleCols(1, 24), robot);
    REQUIRE(a.size() == 4);
    for (Eigen::Index i = 0; i < 4; ++i) {
        CHECK(a[i] == ref[static_cast<std::size_t>(i)]);
        CHECK(b[i] == ref[static_cast<std::size_t>(i)]);
    }
    CHECK_THROWS_AS(evaluate_population({s}, proto, wide, robot), std::invalid_argument);
}

TEST_CASE("bad inputs throw") {
    RobotParams robot;
    Reference ref = infinity_reference(0.1, 1.0);
    Kanayama k;
    robot.half_track = 0;
    CHECK_THROWS(simulate(ref, k, robot, {}));
    robot.half_track = 0.1;
    robot.dt = 0.05;
    CHECK_THROWS(simulate(ref, k, robot, {}));
    robot.dt = 0.1;
    ref.t[3] = ref.t[2];
    CHECK_THROWS(simulate(ref, k, robot, {}));
    double g[3] = {1, NAN, 1};
    CHECK_THROWS(k.set_gains(g, 3));
    CHECK_THROWS(k.set_gains(g, 2));
}

TEST_CASE("normal generator: seeded, zero mean, unit variance") {
    NormalRng a(42), b(42), c(43);
    double s = 0, s2 = 0;
    bool differs = false;
    const int n = 200000;
    for (int i = 0; i < n; ++i) {
        const double x = a.normal();
        CHECK(x == b.normal());
        differs = differs || x != c.normal();
        s += x;
        s2 += x * x;
    }
    CHECK(differs);
    CHECK(std::fabs(s / n) <= 5.0 / std::sqrt(n));
    CHECK(std::fabs(s2 / n - 1.0) <= 0.02);
}

TEST_CASE("actuation chain: delay, saturation, slip and radius scale, disturbance") {
    RobotParams robot;
    robot.delay_steps = 2;
    robot.wheel_speed_limit = 0.15;
    robot.slip_left = 0.2;
    robot.radius_scale_right = 1.5;
    Reference ref = constant_speed_reference(6, robot.dt, 0.0, 0.0);
    for (std::size_t k = 0; k < 6; ++k) ref.v[k] = 0.1 * static_cast<double>(k);  // vL = vR = 0.1 k
    Disturbance d{std::vector<double>(6, 0.01), {}};
    LinearPID ff(kZero18, ErrorFrame::robot, true);
    const SimResult r = simulate(ref, ff, robot, {}, d);
    for (std::size_t k = 0; k < 6; ++k) {
        const double delayed = k < 2 ? 0.0 : 0.1 * static_cast<double>(k - 2);
        const double clipped = std::fmin(delayed, 0.15);
        CHECK(std::fabs(r.commanded[2 * k] - (0.1 * static_cast<double>(k))) <= 1e-15);
        CHECK(std::fabs(r.applied[2 * k] - (clipped * 0.8 + 0.01)) <= 1e-15);
        CHECK(std::fabs(r.applied[2 * k + 1] - (clipped * 1.5)) <= 1e-15);
        CHECK(r.saturated[k] == (delayed > 0.15 ? 1 : 0));
    }
    CHECK(std::fabs(r.metrics.all_samples.saturated_fraction - (2.0 / 6.0)) <= 1e-15);
}

namespace {
// A controller written the way generated C is: plain-data state, init binds the context and clears the state.
// It is Kanayama's law with a step counter, so a shared (not copied) state would show in the rollouts.
struct CKanayamaState {
    double dt, half_track, sign;
    int steps;
};
extern "C" int c_kanayama_init(void* s, double dt, double half_track, int wheel_sign) {
    if (!(dt > 0) || wheel_sign * wheel_sign != 1) return 1;
    auto* st = static_cast<CKanayamaState*>(s);
    *st = {dt, half_track, static_cast<double>(wheel_sign), 0};
    return 0;
}
extern "C" void c_kanayama_step(void* s, const double* pose, const double* ref, double* wheels) {
    auto* st = static_cast<CKanayamaState*>(s);
    ControlInput in;
    in.pose = {pose[0], pose[1], pose[2]};
    in.reference = {ref[0], ref[1], ref[2]};
    in.v_r = ref[3];
    in.omega_r = ref[4];
    double e[3];
    tracking_errors(in, ErrorFrame::robot, e);
    const double v = ref[3] * std::cos(e[2]) + 1.0 * e[0];
    const double omega = ref[4] + ref[3] * (16.0 * e[1] + 4.0 * std::sin(e[2]));
    const WheelSpeeds w = wheels_from_body(v, omega, st->half_track, st->sign > 0 ? WheelSign::left_minus_right : WheelSign::standard);
    wheels[0] = st->steps < 0 ? 0.0 : w.left;  // steps only counts: a state that outlives a rollout breaks nothing
    wheels[1] = w.right;
    ++st->steps;
}
}  // namespace

TEST_CASE("a controller in C through function pointers is stepped like a core controller") {
    RobotParams robot;
    const Reference ref = infinity_reference(0.1, 20.0);
    CControllerFunctions f;
    f.init = reinterpret_cast<std::uintptr_t>(&c_kanayama_init);
    f.step = reinterpret_cast<std::uintptr_t>(&c_kanayama_step);
    f.state_size = sizeof(CKanayamaState);
    CController c(f);
    Kanayama k(1.0, 16.0, 4.0);
    for (WheelSign sign : {WheelSign::left_minus_right, WheelSign::standard}) {
        robot.wheel_sign = sign;
        const SimResult a = simulate(ref, k, robot, {0.75, 0.0, 0.0});
        const SimResult b = simulate(ref, c, robot, {0.75, 0.0, 0.0});
        CHECK(a.pose == b.pose);
        CHECK(a.commanded == b.commanded);
    }
    std::unique_ptr<Controller> copy = c.clone();
    CHECK(copy->n_gains() == 0);
    CHECK_THROWS_AS(c.set_gains(nullptr, 1), std::invalid_argument);
    robot.dt = 0.1;
    CControllerFunctions missing = f;
    missing.step = 0;
    CHECK_THROWS_AS(CController{missing}, std::invalid_argument);
    missing = f;
    missing.state_size = 0;
    CHECK_THROWS_AS(CController{missing}, std::invalid_argument);
}

TEST_CASE("the accumulator's lost-path quantities: peak position error, runaway commands, the verdict") {
    MetricsAccumulator acc(0.1, 0.0, 3.0);  // a command above 3 m/s on either wheel counts
    const double e0[3] = {0.3, 0.4, 1.0}, e1[3] = {0.6, 0.8, 0.0}, e2[3] = {0.0, -0.1, 0.0};
    const double calm[2] = {1.0, -1.0}, wild[2] = {0.5, -3.5};
    acc.add(0, 0.0, e0, wild, false);  // k = 0: in all_samples only
    acc.add(1, 0.1, e1, calm, false);
    acc.add(2, 0.2, e2, wild, false);
    const Metrics m = acc.finish(false);
    CHECK(m.initial_position_error == doctest::Approx(0.5).epsilon(1e-15));
    CHECK(m.all_samples.max_position_error == doctest::Approx(1.0).epsilon(1e-15));
    CHECK(m.after_first_update.max_position_error == doctest::Approx(1.0).epsilon(1e-15));
    CHECK(m.all_samples.over_limit_commands == 2);
    CHECK(m.after_first_update.over_limit_commands == 1);

    LostPath l;  // grown by 0.5 m: not more than lost_distance
    l.distance = 0.5;
    l.command_share = 1.0;
    CHECK_FALSE(lost(m, false, l));
    CHECK(lost(m, true, l));  // diverged is lost
    l.distance = 0.49;
    CHECK(lost(m, false, l));
    l.distance = 0.5;
    l.command_share = 0.5;  // 2 of 3 samples over the limit: more than half
    CHECK(lost(m, false, l));
    l.command_share = 0.7;
    CHECK_FALSE(lost(m, false, l));

    // No speed limit, nothing counts; a diverged run's peak error is +inf, its counts stay counts.
    MetricsAccumulator free_robot(0.1, 0.0, lost_command_limit(LostPath{}, std::numeric_limits<double>::infinity()));
    const double huge[2] = {1e300, -1e300};
    free_robot.add(0, 0.0, e0, huge, false);
    const Metrics f = free_robot.finish(true);
    CHECK(f.all_samples.over_limit_commands == 0);
    CHECK(std::isinf(f.all_samples.max_position_error));
    CHECK(f.all_samples.samples == 1);
}

TEST_CASE("a rollout that loses the path is flagged, a tracking one is not, and lost_cost applies") {
    RobotParams robot;
    robot.wheel_speed_limit = 1.5;
    const Reference ref = infinity_reference(0.1, 30.0);
    Kanayama good;
    const SimResult ok = simulate(ref, good, robot, {0.75, 0.0, 0.0});
    CHECK_FALSE(ok.lost);
    CHECK(ok.metrics.all_samples.max_position_error < 0.1);
    LinearPID idle(kZero18, ErrorFrame::robot, false);  // no feedback, no feed-forward: stays at the start
    const SimResult r = simulate(ref, idle, robot, {0.75, 0.0, 0.0});
    CHECK_FALSE(r.diverged);
    CHECK(r.lost);
    CHECK(r.metrics.all_samples.max_position_error > 1.0);

    Scenario s{ref, {0.75, 0.0, 0.0}, {}, 2.0, std::nullopt};
    CostOptions o;
    std::vector<RolloutOutcome> out;
    const std::vector<double> plain = evaluate_population({s}, idle, kZero18, 1, 18, robot, o, nullptr, &out);
    CHECK(plain[0] == 2.0 * r.metrics.after_first_update.mse_path);  // unset lost_cost: today's cost
    REQUIRE(out.size() == 1);
    CHECK(out[0].lost);
    CHECK_FALSE(out[0].diverged);
    CHECK(out[0].max_position_error == r.metrics.all_samples.max_position_error);
    o.lost_cost = 1e3;
    // A penalty on top of the ordinary cost, which still ranks rows that all lose the path.
    CHECK(evaluate_population({s}, idle, kZero18, 1, 18, robot, o)[0] == 2.0 * (r.metrics.after_first_update.mse_path + 1e3));

    SimOptions bad;
    bad.lost.distance = -1;
    CHECK(throws_with([&] { simulate(ref, good, robot, {}, {}, bad); }, "lost_distance must be finite and > 0, got -1"));
    bad = {};
    bad.lost.command_share = 1.5;
    CHECK(throws_with([&] { simulate_runs(ref, good, {Run{robot, {}, {}}}, bad); }, "lost_command_share must be at most 1"));
    o.lost.command_factor = std::numeric_limits<double>::infinity();
    CHECK(throws_with([&] { evaluate_population({s}, idle, kZero18, 1, 18, robot, o); }, "lost_command_factor"));
}
