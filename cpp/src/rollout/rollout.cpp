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

Rollout::Rollout(const Reference& ref, const RobotParams& robot, const Pose& initial, const Disturbance& dist,
                 const SimOptions& opt)
    : ref_(&ref), robot_(&robot), dist_(&dist), opt_(&opt), N_(ref.size() - 1),
      delay_(static_cast<std::size_t>(robot.delay_steps)), pending_(delay_), rng_(robot.noise_seed),
      acc_(robot.dt, ref.t[0], lost_command_limit(opt.lost, robot.wheel_speed_limit)), pose_(initial),
      diverged_(runaway(initial, opt.runaway_bound)), done_(diverged_) {
    if (opt.record) {
        const std::size_t n = ref.size();
        res_.t.reserve(n);
        for (auto* v : {&res_.pose, &res_.measured_pose, &res_.reference_pose, &res_.error}) v->reserve(3 * n);
        res_.commanded.reserve(2 * n);
        res_.applied.reserve(2 * n);
        res_.saturated.reserve(n);
    }
}

const ControlInput& Rollout::measure() {
    const Reference& ref = *ref_;
    const RobotParams& robot = *robot_;
    const std::size_t k = k_;
    in_.t = ref.t[k];
    in_.pose = pose_;
    if (robot.has_noise()) {
        // Fixed draw order x, y, theta each step, so a seed gives the same noise for any controller.
        in_.pose.x += robot.noise_std_x * rng_.normal();
        in_.pose.y += robot.noise_std_y * rng_.normal();
        in_.pose.theta += robot.noise_std_theta * rng_.normal();
    }
    in_.reference = {ref.x[k], ref.y[k], ref.theta[k]};
    in_.v_r = ref.v[k];
    in_.omega_r = ref.omega[k];
    return in_;
}

void Rollout::apply(const WheelSpeeds& cmd) {
    const Reference& ref = *ref_;
    const RobotParams& robot = *robot_;
    const std::size_t k = k_;
    if (!(std::isfinite(cmd.left) && std::isfinite(cmd.right))) {
        diverged_ = done_ = true;
        return;
    }
    WheelSpeeds delayed = cmd;
    if (delay_ > 0) {
        WheelSpeeds& slot = pending_[k % delay_];
        delayed = slot;
        slot = cmd;
    }
    bool sat = false;
    WheelSpeeds applied = actuate(delayed, robot, motor_, sat);
    if (!dist_->left.empty()) applied.left += dist_->left[k];
    if (!dist_->right.empty()) applied.right += dist_->right[k];

    const Pose& pose = pose_;
    const double e[3] = {in_.reference.x - pose.x, in_.reference.y - pose.y, wrap_angle(in_.reference.theta - pose.theta)};
    const double u[2] = {cmd.left, cmd.right};
    acc_.add(k, ref.t[k], e, u, sat);
    if (opt_->record) {
        res_.t.push_back(ref.t[k]);
        for (double v : {pose.x, pose.y, pose.theta}) res_.pose.push_back(v);
        for (double v : {in_.pose.x, in_.pose.y, in_.pose.theta}) res_.measured_pose.push_back(v);
        for (double v : {in_.reference.x, in_.reference.y, in_.reference.theta}) res_.reference_pose.push_back(v);
        for (double v : e) res_.error.push_back(v);
        res_.commanded.push_back(cmd.left);
        res_.commanded.push_back(cmd.right);
        res_.applied.push_back(applied.left);
        res_.applied.push_back(applied.right);
        res_.saturated.push_back(sat ? 1 : 0);
    }
    if (k == N_) {
        done_ = true;
        return;
    }
    pose_ = integrate(pose_, applied, robot);
    ++k_;
    diverged_ = done_ = runaway(pose_, opt_->runaway_bound);
}

SimResult Rollout::finish() {
    res_.diverged = diverged_;
    res_.n_samples = diverged_ ? k_ : N_ + 1;
    res_.diverged_at = diverged_ ? k_ : 0;
    res_.metrics = acc_.finish(diverged_);
    res_.lost = lost(res_.metrics, diverged_, opt_->lost);
    return std::move(res_);
}

void prepare(Controller& ctrl, const RobotParams& robot) {
    ctrl.setup({robot.dt, robot.half_track, robot.wheel_sign, robot.wheel_speed_limit, robot.wheel_accel_limit,
                robot.delay_steps, robot.integration});
    ctrl.reset();
}

// The loop shared by simulate() and the population evaluator; inputs already validated.
SimResult run_rollout(const Reference& ref, Controller& ctrl, const RobotParams& robot, const Pose& initial,
                      const Disturbance& dist, const SimOptions& opt) {
    prepare(ctrl, robot);
    Rollout r(ref, robot, initial, dist, opt);
    while (!r.done()) r.apply(ctrl.step(r.measure()));
    return r.finish();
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
