#include "fpid/rollout/metrics.hpp"

#include <cmath>
#include <initializer_list>
#include <limits>
#include <string>
#include <utility>

#include "../util/errors.hpp"

namespace fpid {

void WindowMetrics::set_diverged() {
    const double inf = std::numeric_limits<double>::infinity();
    for (double* p : {&mse_x, &mse_y, &mse_theta, &mse_path, &rmse_x, &rmse_y, &rmse_theta, &max_abs_x, &max_abs_y,
                      &max_abs_theta, &iae_x, &iae_y, &iae_theta, &ise_x, &ise_y, &ise_theta, &itae_x, &itae_y,
                      &itae_theta, &effort, &total_variation, &max_wheel_speed, &max_wheel_accel, &max_position_error})
        *p = inf;
}

void validate(const LostPath& l) {
    for (const auto& [name, v] : {std::pair{"lost_distance", l.distance}, {"lost_command_factor", l.command_factor},
                                  {"lost_command_share", l.command_share}})
        if (!(std::isfinite(v) && v > 0)) detail::fail(std::string(name) + " must be finite and > 0, got " + detail::num(v));
    if (l.command_share > 1)
        detail::fail("lost_command_share must be at most 1 (a share of the samples), got " + detail::num(l.command_share));
}

bool lost(const Metrics& m, bool diverged, const LostPath& l) {
    const WindowMetrics& w = m.all_samples;
    // Written so a NaN error counts as lost.
    return diverged || !(w.max_position_error <= m.initial_position_error + l.distance) ||
           static_cast<double>(w.over_limit_commands) > l.command_share * static_cast<double>(w.samples);
}

void MetricsAccumulator::Sums::add(double tt, const double e[3], double pos, const double u[2], const double du[2],
                                   bool sat, bool over) {
    ++n;
    n_sat += sat ? 1 : 0;
    n_over += over ? 1 : 0;
    max_pos = std::fmax(max_pos, pos);
    for (int i = 0; i < 3; ++i) {
        const double a = std::fabs(e[i]);
        se2[i] += e[i] * e[i];
        sabs[i] += a;
        stabs[i] += tt * a;
        if (a > max_abs[i]) max_abs[i] = a;
    }
    effort += u[0] * u[0] + u[1] * u[1];
    tv += std::fabs(du[0]) + std::fabs(du[1]);
    max_u = std::fmax(max_u, std::fmax(std::fabs(u[0]), std::fabs(u[1])));
    max_du = std::fmax(max_du, std::fmax(std::fabs(du[0]), std::fabs(du[1])));
}

WindowMetrics MetricsAccumulator::Sums::finish(double dt) const {
    WindowMetrics m;
    m.samples = n;
    if (n == 0) return m;
    const double inv = 1.0 / static_cast<double>(n);
    m.mse_x = se2[0] * inv;
    m.mse_y = se2[1] * inv;
    m.mse_theta = se2[2] * inv;
    m.mse_path = m.mse_x + m.mse_y + m.mse_theta;
    m.rmse_x = std::sqrt(m.mse_x);
    m.rmse_y = std::sqrt(m.mse_y);
    m.rmse_theta = std::sqrt(m.mse_theta);
    m.max_abs_x = max_abs[0];
    m.max_abs_y = max_abs[1];
    m.max_abs_theta = max_abs[2];
    m.iae_x = sabs[0] * dt;
    m.iae_y = sabs[1] * dt;
    m.iae_theta = sabs[2] * dt;
    m.ise_x = se2[0] * dt;
    m.ise_y = se2[1] * dt;
    m.ise_theta = se2[2] * dt;
    m.itae_x = stabs[0] * dt;
    m.itae_y = stabs[1] * dt;
    m.itae_theta = stabs[2] * dt;
    m.effort = effort * dt;
    m.total_variation = tv;
    m.max_wheel_speed = max_u;
    m.max_wheel_accel = max_du / dt;
    m.saturated_fraction = static_cast<double>(n_sat) * inv;
    m.max_position_error = max_pos;
    m.over_limit_commands = n_over;
    return m;
}

void MetricsAccumulator::add(std::size_t k, double t, const double e[3], const double u[2], bool saturated) {
    const double du[2] = {u[0] - u_prev_[0], u[1] - u_prev_[1]};
    u_prev_[0] = u[0];
    u_prev_[1] = u[1];
    const double tt = t - t0_;
    const double pos = std::sqrt(e[0] * e[0] + e[1] * e[1]);
    if (all_samples_.n == 0) initial_position_error_ = pos;
    // Written so a NaN command counts as over the limit.
    const bool over = !(std::fabs(u[0]) <= command_limit_ && std::fabs(u[1]) <= command_limit_);
    all_samples_.add(tt, e, pos, u, du, saturated, over);
    if (k >= 1) after_first_update_.add(tt, e, pos, u, du, saturated, over);
}

Metrics MetricsAccumulator::finish(bool diverged) const {
    Metrics m{after_first_update_.finish(dt_), all_samples_.finish(dt_), initial_position_error_};
    if (diverged) {
        m.after_first_update.set_diverged();
        m.all_samples.set_diverged();
    }
    return m;
}

}  // namespace fpid
