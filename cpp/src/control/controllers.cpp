#include "fpid/control/controllers.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "fpid/fuzzy/presets.hpp"

#include "../util/errors.hpp"

namespace fpid {

namespace {

using detail::num;
using detail::fail;

void check_gains(const char* who, const double* g, std::size_t n, std::size_t expected) {
    if (n != expected)
        fail(std::string(who) + ": gains must have " + std::to_string(expected) + " values, got " + std::to_string(n));
    if (n > 0 && g == nullptr) fail(std::string(who) + ": gains is null");
    for (std::size_t i = 0; i < n; ++i)
        if (!std::isfinite(g[i]))
            fail(std::string(who) + ": gains must be finite; gains[" + std::to_string(i) + "] is " + num(g[i]));
}

inline double clip(double v, double lo, double hi) { return std::fmin(std::fmax(v, lo), hi); }

}  // namespace

const char* to_string(ErrorFrame f) { return f == ErrorFrame::robot ? "robot" : "global"; }

void tracking_errors(const ControlInput& in, ErrorFrame frame, double e[3]) {
    const double dx = in.reference.x - in.pose.x, dy = in.reference.y - in.pose.y;
    e[2] = wrap_angle(in.reference.theta - in.pose.theta);
    if (frame == ErrorFrame::global) {
        e[0] = dx;
        e[1] = dy;
        return;
    }
    const double c = std::cos(in.pose.theta), s = std::sin(in.pose.theta);
    e[0] = c * dx + s * dy;
    e[1] = -s * dx + c * dy;
}

void Controller::setup(const ControlContext& ctx) {
    if (!(std::isfinite(ctx.dt) && ctx.dt > 0)) fail("dt must be finite and > 0, got " + num(ctx.dt));
    if (!(std::isfinite(ctx.half_track) && ctx.half_track > 0))
        fail("half_track must be finite and > 0, got " + num(ctx.half_track));
    if (!(ctx.wheel_speed_limit > 0)) fail("wheel_speed_limit must be > 0 (inf: none), got " + num(ctx.wheel_speed_limit));
    if (!(ctx.wheel_accel_limit > 0)) fail("wheel_accel_limit must be > 0 (inf: none), got " + num(ctx.wheel_accel_limit));
    if (ctx.delay_steps < 0) fail("delay_steps must be >= 0, got " + std::to_string(ctx.delay_steps));
    ctx_ = ctx;
}

const char* to_string(AntiWindup a) {
    switch (a) {
        case AntiWindup::clamping: return "clamping";
        case AntiWindup::back_calculation: return "back_calculation";
        default: return "none";
    }
}

void validate(const LoopOptions& o) {
    if (o.anti_windup != AntiWindup::none && o.anti_windup != AntiWindup::clamping &&
        o.anti_windup != AntiWindup::back_calculation)
        fail("anti_windup must be none, clamping or back_calculation");
    if (!(std::isfinite(o.tracking_time) && o.tracking_time > 0))
        fail("tracking_time must be finite and > 0, got " + num(o.tracking_time));
    if (!(std::isfinite(o.lateral_gain) && o.lateral_gain >= 0))
        fail("lateral_gain must be finite and >= 0, got " + num(o.lateral_gain));
    static const char* const base_names[3] = {"kx", "ky", "ktheta"};
    for (int i = 0; i < 3; ++i)
        if (!(std::isfinite(o.base_gains[i]) && o.base_gains[i] >= 0))
            fail(std::string("kanayama_base ") + base_names[i] + " must be finite and >= 0, got " + num(o.base_gains[i]));
    if (!(o.observer_gain >= 0 && o.observer_gain <= 1))
        fail("observer_gain must lie in [0, 1], got " + num(o.observer_gain));
    if (!(std::isfinite(o.integral_leak) && o.integral_leak >= 0))
        fail("integral_leak must be finite and >= 0, got " + num(o.integral_leak));
    if (!(std::isfinite(o.integral_band) && o.integral_band >= 0))
        fail("integral_band must be finite and >= 0, got " + num(o.integral_band));
}

namespace {
// What the integrators do this step (LoopOptions::integral_leak, integral_band): the factor the committed
// integrals are multiplied by, and whether they hold. Squared distances, so the generated C can give the same bits.
void forgetting(const ControlInput& in, const LoopOptions& o, double dt, double& keep, bool& hold) {
    keep = o.integral_leak > 0.0 ? 1.0 / (1.0 + o.integral_leak * dt) : 1.0;
    hold = false;
    if (o.integral_band > 0.0) {
        const double dx = in.reference.x - in.pose.x, dy = in.reference.y - in.pose.y;
        hold = dx * dx + dy * dy > o.integral_band * o.integral_band;
    }
}
}  // namespace

WheelSpeeds kanayama_law(const ControlInput& in, const ControlContext& ctx, double kx, double ky, double ktheta) {
    double e[3];
    tracking_errors(in, ErrorFrame::robot, e);
    const double v = in.v_r * std::cos(e[2]) + kx * e[0];
    const double omega = in.omega_r + in.v_r * (ky * e[1] + ktheta * std::sin(e[2]));
    return wheels_from_body(v, omega, ctx.half_track, ctx.wheel_sign);
}

namespace {
// The options a six-loop controller is built with, checked against its feed-forward switch.
void validate_structure(const LoopOptions& o, bool feedforward) {
    validate(o);
    if (o.kanayama_base && !feedforward) fail("kanayama_base needs feedforward on: it replaces the fed-forward reference speeds");
}
}  // namespace

namespace detail {

void WheelGuard::reachable(const ControlContext& c, int w, double& lo, double& hi) const {
    const double step = c.wheel_accel_limit * c.dt;
    lo = std::fmax(-c.wheel_speed_limit, motor[w] - step);
    hi = std::fmin(c.wheel_speed_limit, motor[w] + step);
}

double WheelGuard::send(const ControlContext& c, int w, double u) {
    const double v = c.wheel_speed_limit;
    const double sent = clip(u, -v, v);
    bool saturated = false;
    motor_step(sent, motor[w], c.wheel_accel_limit * c.dt, v, saturated);  // the plant's own motor model
    return sent;
}

void WheelObserver::reset(const ControlContext& c) {
    has_last_ = false;
    motor_[0] = motor_[1] = est_[0] = est_[1] = prev_[0] = prev_[1] = 0.0;
    line_.assign(2 * static_cast<std::size_t>(c.delay_steps), 0.0);  // commands before the first are zero
    head_ = 0;
}

void WheelObserver::observe(const ControlContext& c, const Pose& p, double gain) {
    if (has_last_) {
        // The body speeds that move last_ to p in one step of the context's reading: every reading turns by
        // omega dt and moves along a chord at the mid-step heading, of length v dt cos(h) (heading first, Euler)
        // or v dt sin(h) / h (the exact arc), h = omega dt / 2.
        const double turn = wrap_angle(p.theta - last_.theta), h = 0.5 * turn, mid = last_.theta + h;
        const double chord = (p.x - last_.x) * std::cos(mid) + (p.y - last_.y) * std::sin(mid);
        const double shape = c.integration != Integration::exact ? std::cos(h) : h == 0.0 ? 1.0 : std::sin(h) / h;
        const WheelSpeeds w = wheels_from_body(chord / (c.dt * shape), turn / c.dt, c.half_track, c.wheel_sign);
        const double seen[2] = {w.left, w.right};
        for (int i = 0; i < 2; ++i) {
            prev_[i] = est_[i];
            est_[i] += gain * ((seen[i] - motor_[i]) - est_[i]);
        }
    }
    last_ = p;
    has_last_ = true;
}

void WheelObserver::sent(const ControlContext& c, const double u[2]) {
    double applied[2] = {u[0], u[1]};
    if (!line_.empty()) {  // the oldest command leaves the delay line, this one takes its place
        for (int i = 0; i < 2; ++i) {
            applied[i] = line_[head_ + i];
            line_[head_ + i] = u[i];
        }
        head_ = (head_ + 2) % line_.size();
    }
    bool saturated = false;
    for (int i = 0; i < 2; ++i)
        motor_step(applied[i], motor_[i], c.wheel_accel_limit * c.dt, c.wheel_speed_limit, saturated);
}

}  // namespace detail

namespace {

// The heading error the heading loops track: wrap(theta_r + atan(k e2) - theta), e2 the robot-frame lateral
// error, so a robot beside the path turns towards it (LoopOptions::lateral_gain).
void couple_lateral(const ControlInput& in, ErrorFrame frame, double k, double e[3]) {
    if (k == 0.0) return;
    double e2 = e[1];
    if (frame != ErrorFrame::robot) {
        const double c = std::cos(in.pose.theta), s = std::sin(in.pose.theta);
        e2 = -s * (in.reference.x - in.pose.x) + c * (in.reference.y - in.pose.y);
    }
    e[2] = wrap_angle(e[2] + std::atan(k * e2));
}

// The feed-forward as wheel speeds (L, R): the reference body speeds, or Kanayama's law with a Kanayama base;
// zeros when feed-forward is off.
void feedforward_wheels(const ControlInput& in, const ControlContext& ctx, bool on, const LoopOptions& o,
                        double ff[2]) {
    ff[0] = ff[1] = 0.0;
    if (!on) return;
    const WheelSpeeds f = o.kanayama_base
                              ? kanayama_law(in, ctx, o.base_gains[0], o.base_gains[1], o.base_gains[2])
                              : wheels_from_body(in.v_r, in.omega_r, ctx.half_track, ctx.wheel_sign);
    ff[0] = f.left;
    ff[1] = f.right;
}

// The observer's update from the measured pose, and what each wheel's command gives up to it.
void observe(detail::WheelObserver& obs, const ControlContext& ctx, const Pose& measured, const LoopOptions& o,
             double comp[2]) {
    obs.observe(ctx, measured, o.observer_gain);
    for (int w = 0; w < 2; ++w) comp[w] = obs.compensation(w, o.observer_lead);
}

// Back-calculation: the integral terms acting on a wheel move by (sat(u) - u) dt / Tt in all, shared equally.
template <class Correct>
void back_calculate(double excess, double dt, double tt, int n_active, Correct correct) {
    if (excess == 0.0 || n_active == 0) return;
    correct(excess * dt / (tt * n_active));
}

}  // namespace

void Controller::use_flc(std::shared_ptr<const fuzzy::Flc>) {
    fail(std::string(name()) + " has no fuzzy system to replace");
}

std::shared_ptr<const fuzzy::Engine> paper_flc_engine() {
    static const std::shared_ptr<const fuzzy::Engine> engine = [] {
        fuzzy::EngineOptions o;
        o.clamp_inputs = true;
        return std::make_shared<const fuzzy::Engine>(fuzzy::paper_flc(), o);
    }();
    return engine;
}

// ---------------------------------------------------------------------------------------------------------
// 2 inputs, 1 output; the input ranges are what E and CE are clipped to.
FuzzyPIPD::FuzzyPIPD(std::shared_ptr<const fuzzy::Flc> flc, PIPDGains gains) : flc_(std::move(flc)), g_(gains) {
    if (!flc_) fail("fis must not be null");
    if (flc_->n_inputs() != 2 || flc_->n_outputs() != 1)
        fail("fis must have 2 inputs (E, CE) and 1 output, got " + std::to_string(flc_->n_inputs()) + " inputs and " +
             std::to_string(flc_->n_outputs()) + " outputs");
    for (std::size_t i = 0; i < 2; ++i) {
        lo_[i] = flc_->inputs()[i].lo;
        hi_[i] = flc_->inputs()[i].hi;
    }
}

void FuzzyPIPD::flc_input(double e, double dt, double x[2]) {
    const double de = first_ ? 0.0 : (e - e_prev_) / dt;
    first_ = false;
    e_prev_ = e;
    x[0] = clip(g_.Ke * e, lo_[0], hi_[0]);
    x[1] = clip(g_.Kd * de, lo_[1], hi_[1]);
}

double FuzzyPIPD::propose_output(double uf, double dt, double keep, bool hold) {
    uf_ = uf;
    pending_ = hold ? integral_ : integral_ * keep + uf_ * dt;
    return g_.alpha * pending_ + g_.beta * uf_;
}

double FuzzyPIPD::evaluate_flc(const double x[2]) const {
    double uf;
    flc_->evaluate(x, &uf);
    return uf;
}

double FuzzyPIPD::propose(double e, double dt) {
    double x[2];
    flc_input(e, dt, x);
    return propose_output(evaluate_flc(x), dt);
}

// ---------------------------------------------------------------------------------------------------------
namespace {
std::array<FuzzyPIPD, FuzzyPID::kBlocks> pid_blocks(
    const std::array<std::shared_ptr<const fuzzy::Flc>, FuzzyPID::kBlocks>& flc, const double* gains) {
    check_gains("FuzzyPID", gains, FuzzyPID::kGains, FuzzyPID::kGains);
    std::array<FuzzyPIPD, FuzzyPID::kBlocks> blocks;
    for (std::size_t b = 0; b < FuzzyPID::kBlocks; ++b)
        blocks[b] = FuzzyPIPD(flc[b], {gains[4 * b], gains[4 * b + 1], gains[4 * b + 2], gains[4 * b + 3]});
    return blocks;
}
}  // namespace

FuzzyPID::FuzzyPID(std::array<std::shared_ptr<const fuzzy::Flc>, kBlocks> flc, const double* gains, ErrorFrame frame,
                   bool feedforward, const LoopOptions& options)
    : blocks_(pid_blocks(flc, gains)), frame_(frame), feedforward_(feedforward), opt_(options) {
    validate_structure(opt_, feedforward_);
    find_shared();
}

FuzzyPID::FuzzyPID(std::shared_ptr<const fuzzy::Flc> flc, const double* gains, ErrorFrame frame, bool feedforward,
                   const LoopOptions& options)
    : FuzzyPID(std::array<std::shared_ptr<const fuzzy::Flc>, kBlocks>{flc, flc, flc, flc, flc, flc}, gains, frame,
               feedforward, options) {}

void FuzzyPID::use_flc(std::shared_ptr<const fuzzy::Flc> flc) {
    for (FuzzyPIPD& b : blocks_) b = FuzzyPIPD(flc, b.gains());
    find_shared();
}

void FuzzyPID::find_shared() {
    const fuzzy::Flc* first = &blocks_[0].flc();
    shared_ = first->as_type1();
    for (std::size_t b = 1; b < kBlocks && shared_; ++b)
        if (&blocks_[b].flc() != first) shared_ = nullptr;
}

void FuzzyPID::set_gains(const double* gains, std::size_t n) {
    check_gains("FuzzyPID", gains, n, kGains);
    for (std::size_t b = 0; b < kBlocks; ++b)
        blocks_[b].set_gains({gains[4 * b], gains[4 * b + 1], gains[4 * b + 2], gains[4 * b + 3]});
}

void FuzzyPID::get_gains(double* out) const {
    for (std::size_t b = 0; b < kBlocks; ++b) {
        const PIPDGains& g = blocks_[b].gains();
        out[4 * b] = g.Ke;
        out[4 * b + 1] = g.Kd;
        out[4 * b + 2] = g.alpha;
        out[4 * b + 3] = g.beta;
    }
}

void FuzzyPID::reset() {
    for (auto& b : blocks_) b.reset();
    guard_.reset();
    if (opt_.observer_gain > 0.0) observer_.reset(ctx_);
}

void FuzzyPID::flc_inputs(const ControlInput& in, double x[2 * kBlocks]) {
    double e[3];
    tracking_errors(in, frame_, e);
    couple_lateral(in, frame_, opt_.lateral_gain, e);
    for (std::size_t b = 0; b < kBlocks; ++b) blocks_[b].flc_input(e[b / 2], ctx_.dt, x + 2 * b);
}

WheelSpeeds FuzzyPID::step(const ControlInput& in) {
    double x[2 * kBlocks], uf[kBlocks];
    flc_inputs(in, x);
    // One FLC for all six blocks (the paper's controller): its six inferences in one call.
    if (shared_) shared_->evaluate_many(x, kBlocks, uf);
    else
        for (std::size_t b = 0; b < kBlocks; ++b) uf[b] = blocks_[b].evaluate_flc(x + 2 * b);
    return finish_step(in, uf);
}

WheelSpeeds FuzzyPID::finish_step(const ControlInput& in, const double uf[kBlocks]) {
    double u[kBlocks];
    double keep;
    bool hold;
    forgetting(in, opt_, ctx_.dt, keep, hold);
    for (std::size_t b = 0; b < kBlocks; ++b) u[b] = blocks_[b].propose_output(uf[b], ctx_.dt, keep, hold);
    double ff[2];
    feedforward_wheels(in, ctx_, feedforward_, opt_, ff);
    const bool observed = opt_.observer_gain > 0.0;
    double comp[2] = {0.0, 0.0};
    if (observed) observe(observer_, ctx_, in.pose, opt_, comp);
    double out[2];
    for (int w = 0; w < 2; ++w) {
        // Summed in block order, then the feed-forward: the bits of the paper's controller when nothing holds.
        double sum = 0.0;
        for (std::size_t j = 0; j < 3; ++j) sum += u[2 * j + w];
        if (feedforward_) sum += ff[w];
        if (observed) sum -= comp[w];
        if (opt_.anti_windup == AntiWindup::none) {
            for (std::size_t j = 0; j < 3; ++j) blocks_[2 * j + w].commit();
            out[w] = sum;
            continue;
        }
        double lo, hi;
        guard_.reachable(ctx_, w, lo, hi);
        const double dir = sum > hi ? 1.0 : sum < lo ? -1.0 : 0.0;
        if (opt_.anti_windup == AntiWindup::clamping && dir != 0.0) {
            sum = 0.0;
            for (std::size_t j = 0; j < 3; ++j) {
                FuzzyPIPD& blk = blocks_[2 * j + w];
                if (blk.increment() * dir > 0.0) {
                    sum += blk.integral_term() + blk.proportional_term();
                } else {
                    blk.commit();
                    sum += u[2 * j + w];
                }
            }
            if (feedforward_) sum += ff[w];
            if (observed) sum -= comp[w];
        } else {
            for (std::size_t j = 0; j < 3; ++j) blocks_[2 * j + w].commit();
            if (opt_.anti_windup == AntiWindup::back_calculation && dir != 0.0) {
                int n = 0;
                for (std::size_t j = 0; j < 3; ++j) n += blocks_[2 * j + w].gains().alpha != 0.0;
                back_calculate(clip(sum, lo, hi) - sum, ctx_.dt, opt_.tracking_time, n, [&](double du) {
                    for (std::size_t j = 0; j < 3; ++j) blocks_[2 * j + w].correct_integral_term(du);
                });
            }
        }
        out[w] = guard_.send(ctx_, w, sum);
    }
    if (observed) observer_.sent(ctx_, out);
    return {out[0], out[1]};
}

// ---------------------------------------------------------------------------------------------------------
LinearPID::LinearPID(const double* gains, ErrorFrame frame, bool feedforward, const LoopOptions& options)
    : frame_(frame), feedforward_(feedforward), opt_(options) {
    validate_structure(opt_, feedforward_);
    set_gains(gains, kGains);
}

void LinearPID::set_gains(const double* gains, std::size_t n) {
    check_gains("LinearPID", gains, n, kGains);
    for (std::size_t i = 0; i < kGains; ++i) k_[i] = gains[i];
}

void LinearPID::get_gains(double* out) const {
    for (std::size_t i = 0; i < kGains; ++i) out[i] = k_[i];
}

void LinearPID::reset() {
    for (int j = 0; j < 3; ++j) e_prev_[j] = integral_[j] = 0.0;
    first_ = true;
    guard_.reset();
    if (opt_.observer_gain > 0.0) observer_.reset(ctx_);
}

WheelSpeeds LinearPID::step(const ControlInput& in) {
    double e[3];
    tracking_errors(in, frame_, e);
    couple_lateral(in, frame_, opt_.lateral_gain, e);
    const double dt = ctx_.dt;
    double de[3], pending[3], keep;
    bool hold;
    forgetting(in, opt_, dt, keep, hold);
    for (std::size_t j = 0; j < 3; ++j) {
        de[j] = first_ ? 0.0 : (e[j] - e_prev_[j]) / dt;
        pending[j] = hold ? integral_[j] : integral_[j] * keep + e[j] * dt;
        e_prev_[j] = e[j];
    }
    first_ = false;
    double ff[2];
    feedforward_wheels(in, ctx_, feedforward_, opt_, ff);
    const bool observed = opt_.observer_gain > 0.0;
    double comp[2] = {0.0, 0.0};
    if (observed) observe(observer_, ctx_, in.pose, opt_, comp);
    // The wheel sums with each loop's integral either advanced (pending) or held (integral_).
    const auto wheel_sums = [&](const bool held[3], double sum[2]) {
        for (int w = 0; w < 2; ++w) {
            sum[w] = 0.0;
            for (std::size_t j = 0; j < 3; ++j) {
                const double* k = k_ + 3 * (2 * j + w);
                sum[w] += k[0] * e[j] + k[1] * (held[j] ? integral_[j] : pending[j]) + k[2] * de[j];
            }
            if (feedforward_) sum[w] += ff[w];
            if (observed) sum[w] -= comp[w];
        }
    };
    bool held[3] = {false, false, false};
    double sum[2];
    wheel_sums(held, sum);
    if (opt_.anti_windup != AntiWindup::none) {
        double lo[2], hi[2], dir[2];
        for (int w = 0; w < 2; ++w) {
            guard_.reachable(ctx_, w, lo[w], hi[w]);
            dir[w] = sum[w] > hi[w] ? 1.0 : sum[w] < lo[w] ? -1.0 : 0.0;
        }
        if (opt_.anti_windup == AntiWindup::clamping && (dir[0] != 0.0 || dir[1] != 0.0)) {
            // One integral per loop feeds both wheels: it holds when its increment pushes either saturated wheel out.
            for (std::size_t j = 0; j < 3; ++j)
                for (int w = 0; w < 2; ++w) held[j] = held[j] || k_[3 * (2 * j + w) + 1] * e[j] * dir[w] > 0.0;
            wheel_sums(held, sum);
        }
        for (std::size_t j = 0; j < 3; ++j)
            if (!held[j]) integral_[j] = pending[j];
        if (opt_.anti_windup == AntiWindup::back_calculation) {
            for (int w = 0; w < 2; ++w) {
                if (dir[w] == 0.0) continue;
                int n = 0;
                for (std::size_t j = 0; j < 3; ++j) n += k_[3 * (2 * j + w) + 1] != 0.0;
                back_calculate(clip(sum[w], lo[w], hi[w]) - sum[w], dt, opt_.tracking_time, n, [&](double du) {
                    for (std::size_t j = 0; j < 3; ++j) {
                        const double ki = k_[3 * (2 * j + w) + 1];
                        if (ki != 0.0) integral_[j] += du / ki;
                    }
                });
            }
        }
        for (int w = 0; w < 2; ++w) sum[w] = guard_.send(ctx_, w, sum[w]);
    } else {
        for (std::size_t j = 0; j < 3; ++j) integral_[j] = pending[j];
    }
    if (observed) observer_.sent(ctx_, sum);
    return {sum[0], sum[1]};
}

// ---------------------------------------------------------------------------------------------------------
Kanayama::Kanayama(double kx, double ky, double ktheta) {
    const double g[3] = {kx, ky, ktheta};
    set_gains(g, 3);
}

void Kanayama::set_gains(const double* gains, std::size_t n) {
    check_gains("Kanayama", gains, n, kGains);
    kx_ = gains[0];
    ky_ = gains[1];
    ktheta_ = gains[2];
}

void Kanayama::get_gains(double* out) const {
    out[0] = kx_;
    out[1] = ky_;
    out[2] = ktheta_;
}

WheelSpeeds Kanayama::step(const ControlInput& in) { return kanayama_law(in, ctx_, kx_, ky_, ktheta_); }

// ---------------------------------------------------------------------------------------------------------
namespace {
template <class Real>
using InitFn = int (*)(void*, Real, Real, int);
template <class Real>
using StepFn = void (*)(void*, const Real*, const Real*, Real*);

template <class Real>
WheelSpeeds c_step(std::uintptr_t fn, void* state, const ControlInput& in) {
    const Real pose[3] = {static_cast<Real>(in.pose.x), static_cast<Real>(in.pose.y), static_cast<Real>(in.pose.theta)};
    const Real ref[5] = {static_cast<Real>(in.reference.x), static_cast<Real>(in.reference.y),
                         static_cast<Real>(in.reference.theta), static_cast<Real>(in.v_r), static_cast<Real>(in.omega_r)};
    Real w[2] = {0, 0};
    reinterpret_cast<StepFn<Real>>(fn)(state, pose, ref, w);
    return {static_cast<double>(w[0]), static_cast<double>(w[1])};
}
}  // namespace

CController::CController(const CControllerFunctions& functions) : f_(functions) {
    if (f_.init == 0 || f_.step == 0) fail("CController: init and step must not be null");
    if (f_.state_size == 0) fail("CController: state_size must be > 0");
    state_.assign((f_.state_size + sizeof(double) - 1) / sizeof(double), 0.0);
}

void CController::set_gains(const double*, std::size_t n) {
    if (n != 0) fail("CController: the gains are compiled into the C code; got " + std::to_string(n) + " gains");
}

void CController::reset() {
    const int sign = ctx_.wheel_sign == WheelSign::left_minus_right ? 1 : -1;
    const int rc = f_.single_precision
                       ? reinterpret_cast<InitFn<float>>(f_.init)(state_.data(), static_cast<float>(ctx_.dt),
                                                                  static_cast<float>(ctx_.half_track), sign)
                       : reinterpret_cast<InitFn<double>>(f_.init)(state_.data(), ctx_.dt, ctx_.half_track, sign);
    if (rc != 0)
        fail("CController: the C init refused dt = " + num(ctx_.dt) + ", half_track = " + num(ctx_.half_track) +
             ", wheel_sign = " + std::to_string(sign) + " (returned " + std::to_string(rc) + ")");
}

WheelSpeeds CController::step(const ControlInput& in) {
    return f_.single_precision ? c_step<float>(f_.step, state_.data(), in) : c_step<double>(f_.step, state_.data(), in);
}

}  // namespace fpid
