#include "fpid/rollout/rollout.hpp"

#include <atomic>
#include <cmath>
#include <initializer_list>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <utility>

#include "fpid/util/parallel.hpp"

#include "../util/errors.hpp"
#include "loop.hpp"

namespace fpid {

namespace {

using detail::num;
using detail::fail;

void require_finite(const std::vector<double>& v, const char* name) {
    for (std::size_t i = 0; i < v.size(); ++i)
        if (!std::isfinite(v[i]))
            fail(std::string(name) + " must be finite; element " + std::to_string(i) + " is " + num(v[i]));
}

inline bool runaway(const Pose& p, double bound) {
    // Written so NaN also counts: !(|x| <= bound) is true for NaN.
    return !(std::fabs(p.x) <= bound && std::fabs(p.y) <= bound && std::fabs(p.theta) <= bound);
}

}  // namespace

Reference Reference::from_rows(const double* rows, std::size_t n) {
    Reference r;
    for (auto* v : {&r.t, &r.x, &r.y, &r.theta, &r.v, &r.omega}) v->resize(n);
    for (std::size_t k = 0; k < n; ++k) {
        const double* row = rows + 6 * k;
        r.t[k] = row[0];
        r.x[k] = row[1];
        r.y[k] = row[2];
        r.theta[k] = row[3];
        r.v[k] = row[4];
        r.omega[k] = row[5];
    }
    return r;
}

void validate(const Reference& r, double dt) {
    const std::size_t n = r.t.size();
    if (r.x.size() != n || r.y.size() != n || r.theta.size() != n || r.v.size() != n || r.omega.size() != n)
        fail("reference arrays t, x, y, theta, v, omega must have equal lengths, got " + std::to_string(n) + ", " +
            std::to_string(r.x.size()) + ", " + std::to_string(r.y.size()) + ", " + std::to_string(r.theta.size()) +
            ", " + std::to_string(r.v.size()) + ", " + std::to_string(r.omega.size()));
    if (n < 2) fail("reference must have at least 2 samples, got " + std::to_string(n));
    require_finite(r.t, "reference.t");
    require_finite(r.x, "reference.x");
    require_finite(r.y, "reference.y");
    require_finite(r.theta, "reference.theta");
    require_finite(r.v, "reference.v");
    require_finite(r.omega, "reference.omega");
    if (!(std::isfinite(dt) && dt > 0)) fail("dt must be finite and > 0, got " + num(dt));
    for (std::size_t k = 1; k < n; ++k) {
        const double step = r.t[k] - r.t[k - 1];
        if (!(step > 0))
            fail("reference.t must be strictly increasing; t[" + std::to_string(k) + "] = " + num(r.t[k]) +
                " after t[" + std::to_string(k - 1) + "] = " + num(r.t[k - 1]));
        if (std::fabs(step - dt) > 1e-6 * dt)
            fail("reference.t step must equal the robot dt = " + num(dt) + "; t[" + std::to_string(k) + "] - t[" +
                std::to_string(k - 1) + "] = " + num(step));
    }
}

void validate(const Disturbance& d, std::size_t n_samples) {
    for (auto [v, name] : {std::pair{&d.left, "disturbance.left"}, std::pair{&d.right, "disturbance.right"}}) {
        if (!v->empty() && v->size() != n_samples)
            fail(std::string(name) + " must have one value per reference sample (" + std::to_string(n_samples) +
                "), got " + std::to_string(v->size()));
        require_finite(*v, name);
    }
}

void validate_pose(const Pose& p, const char* name) {
    if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.theta)))
        fail(std::string(name) + " must be finite, got (" + num(p.x) + ", " + num(p.y) + ", " + num(p.theta) + ")");
}

void validate(const SimOptions& o) {
    if (!(o.runaway_bound > 0) || std::isnan(o.runaway_bound))
        fail("runaway_bound must be > 0, got " + num(o.runaway_bound));
    validate(o.lost);
}

namespace detail {

// The loop shared by simulate() and the population evaluator; inputs already validated.
SimResult run_rollout(const Reference& ref, Controller& ctrl, const RobotParams& robot, const Pose& initial,
              const Disturbance& dist, const SimOptions& opt) {
    ctrl.setup({robot.dt, robot.half_track, robot.wheel_sign, robot.wheel_speed_limit, robot.wheel_accel_limit});
    ctrl.reset();

    const std::size_t n = ref.size(), N = n - 1;
    SimResult res;
    if (opt.record) {
        res.t.reserve(n);
        for (auto* v : {&res.pose, &res.measured_pose, &res.reference_pose, &res.error}) v->reserve(3 * n);
        res.commanded.reserve(2 * n);
        res.applied.reserve(2 * n);
        res.saturated.reserve(n);
    }

    const std::size_t delay = static_cast<std::size_t>(robot.delay_steps);
    std::vector<WheelSpeeds> pending(delay);  // ring buffer of commands not yet applied; zeros = at rest
    WheelSpeeds motor;                        // the speeds the motors hold; the robot starts at rest
    const bool noisy = robot.has_noise();
    NormalRng rng(robot.noise_seed);
    const bool dl = !dist.left.empty(), dr = !dist.right.empty();
    MetricsAccumulator acc(robot.dt, ref.t[0], lost_command_limit(opt.lost, robot.wheel_speed_limit));

    Pose pose = initial;
    bool diverged = runaway(pose, opt.runaway_bound);
    std::size_t k = 0;
    while (!diverged) {
        ControlInput in;
        in.t = ref.t[k];
        in.pose = pose;
        if (noisy) {
            // Fixed draw order x, y, theta each step, so a seed gives the same noise for any controller.
            in.pose.x += robot.noise_std_x * rng.normal();
            in.pose.y += robot.noise_std_y * rng.normal();
            in.pose.theta += robot.noise_std_theta * rng.normal();
        }
        in.reference = {ref.x[k], ref.y[k], ref.theta[k]};
        in.v_r = ref.v[k];
        in.omega_r = ref.omega[k];

        const WheelSpeeds cmd = ctrl.step(in);
        if (!(std::isfinite(cmd.left) && std::isfinite(cmd.right))) {
            diverged = true;
            break;
        }
        WheelSpeeds delayed = cmd;
        if (delay > 0) {
            WheelSpeeds& slot = pending[k % delay];
            delayed = slot;
            slot = cmd;
        }
        bool sat = false;
        WheelSpeeds applied = actuate(delayed, robot, motor, sat);
        if (dl) applied.left += dist.left[k];
        if (dr) applied.right += dist.right[k];

        const double e[3] = {in.reference.x - pose.x, in.reference.y - pose.y, wrap_angle(in.reference.theta - pose.theta)};
        const double u[2] = {cmd.left, cmd.right};
        acc.add(k, ref.t[k], e, u, sat);
        if (opt.record) {
            res.t.push_back(ref.t[k]);
            for (double v : {pose.x, pose.y, pose.theta}) res.pose.push_back(v);
            for (double v : {in.pose.x, in.pose.y, in.pose.theta}) res.measured_pose.push_back(v);
            for (double v : {in.reference.x, in.reference.y, in.reference.theta}) res.reference_pose.push_back(v);
            for (double v : e) res.error.push_back(v);
            res.commanded.push_back(cmd.left);
            res.commanded.push_back(cmd.right);
            res.applied.push_back(applied.left);
            res.applied.push_back(applied.right);
            res.saturated.push_back(sat ? 1 : 0);
        }
        if (k == N) break;
        pose = integrate(pose, applied, robot);
        ++k;
        diverged = runaway(pose, opt.runaway_bound);
    }
    res.diverged = diverged;
    res.n_samples = diverged ? k : n;
    res.diverged_at = diverged ? k : 0;
    res.metrics = acc.finish(diverged);
    res.lost = lost(res.metrics, diverged, opt.lost);
    return res;
}

}  // namespace detail

SimResult simulate(const Reference& reference, Controller& controller, const RobotParams& robot,
                   const Pose& initial_pose, const Disturbance& disturbance, const SimOptions& options) {
    validate(robot);
    validate(reference, robot.dt);
    validate(disturbance, reference.size());
    validate_pose(initial_pose, "initial_pose");
    validate(options);
    return detail::run_rollout(reference, controller, robot, initial_pose, disturbance, options);
}

}  // namespace fpid
