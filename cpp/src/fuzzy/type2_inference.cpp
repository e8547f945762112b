// One interval type-2 inference (fpid/fuzzy/type2.hpp): fuzzification into [lower, upper] memberships, rule
// firing twice, and per output the type reduction of the firing intervals (Sugeno) or of the aggregated upper and
// lower sets on the sample grid (Mamdani); single points, traces and batches.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <vector>

#include "../util/errors.hpp"
#include "fpid/util/parallel.hpp"
#include "kernels.hpp"
#include "type2_lower.hpp"
#include "type2_reduction.hpp"
#include "workspace.hpp"

namespace fpid::fuzzy {

using fpid::detail::fail;

struct Type2Engine::Workspace {
    std::vector<double> mu_lo, mu_up, w_lo, w_up, agg_lo, agg_up, buf, lv_lo, lv_up, z, zl, zu, sz, sl, su;
    std::vector<const double*> tab_lo, tab_up;
    std::vector<std::size_t> perm;
};

double Type2Engine::no_fire(std::size_t o) const {
    const Variable& v = spec_.upper.outputs[o];
    return options_.no_fire_value ? *options_.no_fire_value : 0.5 * v.lo + 0.5 * v.hi;
}

double Type2Engine::input(const double* x, std::size_t i) const {
    const Variable& v = spec_.upper.inputs[i];
    return options_.clamp_inputs ? std::min(std::max(x[i], v.lo), v.hi) : x[i];
}

void Type2Engine::fuzzify(const double* x, double* lo, double* up) const {
    const auto& inputs = spec_.upper.inputs;
    for (std::size_t i = 0; i < inputs.size(); ++i) {
        const double xi = input(x, i);
        const std::size_t b = mf_offset_[i], n = inputs[i].mfs.size();
        for (std::size_t j = 0; j < n; ++j) {
            if (all_gauss_) {
                const double d = xi - gauss_c_[b + j];
                up[b + j] = -(d * d) / gauss_den_[b + j];  // exponentiated below, all inputs at once
            } else {
                up[b + j] = membership(inputs[i].mfs[j], xi);
            }
            lo[b + j] = xi;  // remembered for the side of the peak
        }
    }
    if (all_gauss_) {
        // The engine's vector exp gives membership()'s bits; whole vectors, the padding overwritten below.
        const std::size_t padded = (n_memberships_ + 3) / 4 * 4;
        std::fill(up + n_memberships_, up + padded, 0.0);
        detail::kernels().exp_array(up, up, padded);
    }
    for (std::size_t j = 0; j < n_memberships_; ++j)
        lo[j] = detail::lower_value(up[j], lo[j], peak_[j], scale_[j], lag_lo_[j], lag_hi_[j], inv_lo_[j], inv_hi_[j]);
    for (std::size_t d = 0; d < derived_.size(); ++d) {
        const Derived& e = derived_[d];
        double l = lo[e.source], u = up[e.source];
        if (e.power != 1.0) {
            l = std::pow(l, e.power);
            u = std::pow(u, e.power);
        }
        lo[derived_begin_ + d] = e.negate ? 1.0 - u : l;
        up[derived_begin_ + d] = e.negate ? 1.0 - l : u;
    }
    lo[n_mu_ - 2] = up[n_mu_ - 2] = 1.0;
    lo[n_mu_ - 1] = up[n_mu_ - 1] = 0.0;
}

void Type2Engine::fire(const double* mu, double* w) const {
    const std::size_t A = arity_, n = rule_weight_.size();
    const int* idx = rule_idx_.data();
    const bool and_min = spec_.upper.and_method == TNorm::min, or_max = spec_.upper.or_method == SNorm::max;
    for (std::size_t r = 0; r < n; ++r) {
        const int* p = idx + r * A;
        double s = mu[p[0]];
        if (ops_.fast_fire) {
            // min / prod / max / probor: the neutral padding is exact, so fold over the full arity.
            if (!rule_or_[r]) {
                for (std::size_t q = 1; q < A; ++q) s = and_min ? std::min(s, mu[p[q]]) : s * mu[p[q]];
            } else {
                for (std::size_t q = 1; q < A; ++q) s = or_max ? std::max(s, mu[p[q]]) : s + mu[p[q]] - s * mu[p[q]];
            }
        } else {
            const auto op = rule_or_[r] ? ops_.or_fn : ops_.and_fn;
            for (std::size_t q = 1; q < rule_used_[r]; ++q) s = op(s, mu[p[q]]);
        }
        w[r] = s * rule_weight_[r];
    }
}

detail::Interval Type2Engine::sugeno_interval(std::size_t o, const double* x, const double* wl, const double* wu,
                                              Workspace& ws, bool& fired) const {
    const FisSpec& s = spec_.upper;
    const std::size_t n_in = s.inputs.size();
    const TypeReduction method = spec_.type_reduction;
    ws.z.clear();
    ws.zl.clear();
    ws.zu.clear();
    for (const auto& [r, t] : output_rules_[o]) {
        (void)t;
        const std::size_t ri = static_cast<std::size_t>(r);
        const MembershipFunction& mf = s.outputs[o].mfs[static_cast<std::size_t>(s.rules[ri].consequent[o] - 1)];
        double z = mf.params.back();
        if (mf.type == MFType::linear)
            for (std::size_t i = 0; i < n_in; ++i) z += mf.params[i] * input(x, i);
        ws.z.push_back(z);
        ws.zl.push_back(wl[ri]);
        ws.zu.push_back(wu[ri]);
        fired = fired || wu[ri] > 0.0;
    }
    const std::size_t n = ws.z.size();
    if (!fired) return {0.0, 0.0};
    if (s.defuzz == Defuzz::wtsum) {
        // The weighted sum's extremes: lower weights on positive outputs for the minimum, upper ones for the
        // maximum, and the reverse on negative outputs.
        double lo_sum = 0.0, hi_sum = 0.0;
        for (std::size_t k = 0; k < n; ++k) {
            const double a = ws.z[k] >= 0.0 ? ws.zl[k] : ws.zu[k], b = ws.z[k] >= 0.0 ? ws.zu[k] : ws.zl[k];
            if (a > 0.0) lo_sum += a * ws.z[k];
            if (b > 0.0) hi_sum += b * ws.z[k];
        }
        return {lo_sum, hi_sum};
    }
    if (method == TypeReduction::karnik_mendel) return detail::km_points(ws.z.data(), ws.zl.data(), ws.zu.data(), n);
    ws.perm.resize(n);
    std::iota(ws.perm.begin(), ws.perm.end(), std::size_t{0});
    std::sort(ws.perm.begin(), ws.perm.end(), [&](std::size_t a, std::size_t b) { return ws.z[a] < ws.z[b]; });
    ws.sz.resize(n);
    ws.sl.resize(n);
    ws.su.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
        ws.sz[k] = ws.z[ws.perm[k]];
        ws.sl[k] = ws.zl[ws.perm[k]];
        ws.su[k] = ws.zu[ws.perm[k]];
    }
    return detail::reduce_sorted(method, ws.sz.data(), ws.sl.data(), ws.su.data(), n);
}

detail::Interval Type2Engine::mamdani_interval(std::size_t o, const double* wl, const double* wu, Workspace& ws,
                                               bool& fired) const {
    const FisSpec& s = spec_.upper;
    const TypeReduction method = spec_.type_reduction;
    ws.agg_lo.resize(stride_);
    ws.agg_up.resize(stride_);
    ws.buf.resize(stride_);
    double *al = ws.agg_lo.data(), *au = ws.agg_up.data();
    const double* z = grid_[o].data();
    double total_up = 0.0;
    if (ops_.clip_terms) {
        // max aggregation of a monotone implication: each term clipped once per bound, at its strongest rule.
        const std::size_t nt = output_terms_[o].size();
        ws.lv_lo.resize(nt);
        ws.lv_up.resize(nt);
        ws.tab_lo.resize(nt);
        ws.tab_up.resize(nt);
        std::size_t n_lo = 0, n_up = 0;
        for (int t : output_terms_[o]) {
            double l = 0.0, u = 0.0;
            for (std::size_t q = term_rule_begin_[t]; q < term_rule_begin_[t + 1]; ++q) {
                const int r = term_rules_[q];
                l = std::max(l, wl[r]);
                u = std::max(u, wu[r]);
            }
            const std::size_t off = static_cast<std::size_t>(t) * stride_;
            if (l > 0.0) {
                ws.lv_lo[n_lo] = l;
                ws.tab_lo[n_lo++] = table_lo_.data() + off;
            }
            if (u > 0.0) {
                ws.lv_up[n_up] = u;
                ws.tab_up[n_up++] = table_up_.data() + off;
            }
        }
        const auto agg = s.imp_method == TNorm::min ? detail::kernels().aggregate_min : detail::kernels().aggregate_prod;
        double total_lo, moment;
        agg(al, ws.tab_lo.data(), ws.lv_lo.data(), n_lo, stride_, z, total_lo, moment);
        agg(au, ws.tab_up.data(), ws.lv_up.data(), n_up, stride_, z, total_up, moment);
    } else {
        std::fill(al, al + stride_, 0.0);
        std::fill(au, au + stride_, 0.0);
        for (const auto& [r, t] : output_rules_[o]) {
            const double *tl = table_lo_.data() + static_cast<std::size_t>(t) * stride_,
                         *tu = table_up_.data() + static_cast<std::size_t>(t) * stride_;
            if (wl[r] > 0.0)
                for (std::size_t k = 0; k < samples_; ++k) al[k] = ops_.agg_fn(al[k], ops_.imp_fn(wl[r], tl[k]));
            if (wu[r] > 0.0)
                for (std::size_t k = 0; k < samples_; ++k) au[k] = ops_.agg_fn(au[k], ops_.imp_fn(wu[r], tu[k]));
        }
        for (std::size_t k = 0; k < samples_; ++k) total_up += au[k];
    }
    fired = total_up > 0.0;
    if (!fired) return {0.0, 0.0};
    return method == TypeReduction::karnik_mendel ? detail::km_grid(z, al, au, stride_, ws.buf.data())
                                                  : detail::reduce_sorted(method, z, al, au, samples_);
}

void Type2Engine::run(const double* x, double* y, Workspace& ws, Type2Trace* trace) const {
    const FisSpec& s = spec_.upper;
    const std::size_t n_out = s.outputs.size(), n_rules = rule_weight_.size();
    const std::size_t mu_len = std::max(n_mu_, (n_memberships_ + 3) / 4 * 4);
    ws.mu_lo.resize(mu_len);
    ws.mu_up.resize(mu_len);
    ws.w_lo.resize(n_rules);
    ws.w_up.resize(n_rules);
    fuzzify(x, ws.mu_lo.data(), ws.mu_up.data());
    fire(ws.mu_lo.data(), ws.w_lo.data());
    fire(ws.mu_up.data(), ws.w_up.data());
    const double *wl = ws.w_lo.data(), *wu = ws.w_up.data();
    if (trace) {
        trace->firing_lower = ws.w_lo;
        trace->firing_upper = ws.w_up;
    }
    for (std::size_t o = 0; o < n_out; ++o) {
        bool fired = false;
        detail::Interval iv = s.type == FisType::sugeno ? sugeno_interval(o, x, wl, wu, ws, fired)
                                                        : mamdani_interval(o, wl, wu, ws, fired);
        if (!fired) iv = {no_fire(o), no_fire(o)};
        y[o] = 0.5 * iv.l + 0.5 * iv.r;
        if (trace) {
            trace->y_lower.push_back(iv.l);
            trace->y_upper.push_back(iv.r);
        }
    }
    if (trace) trace->outputs.assign(y, y + n_out);
}

void Type2Engine::evaluate(const double* x, double* y) const { run(x, y, local_workspace<Workspace>(), nullptr); }

Type2Trace Type2Engine::trace(const double* x) const {
    Type2Trace tr;
    Workspace ws;
    std::vector<double> y(n_outputs());
    run(x, y.data(), ws, &tr);
    return tr;
}

void Type2Engine::evaluate_batch(const double* X, std::size_t n, double* Y, int threads) const {
    parallel_for(n, threads, [&](std::size_t b, std::size_t e) {
        Workspace ws;
        for (std::size_t k = b; k < e; ++k) run(X + k * n_inputs(), Y + k * n_outputs(), ws, nullptr);
    });
}

void Type2Engine::evaluate_batch(const Eigen::Ref<const RowMatrix>& X, Eigen::Ref<RowMatrix> Y, int threads) const {
    const auto cols = [](Eigen::Index c) { return std::to_string(c); };
    if (static_cast<std::size_t>(X.cols()) != n_inputs())
        fail("X must have " + std::to_string(n_inputs()) + " columns (one per input), got " + cols(X.cols()));
    if (Y.rows() != X.rows() || static_cast<std::size_t>(Y.cols()) != n_outputs())
        fail("Y must be " + cols(X.rows()) + " x " + std::to_string(n_outputs()) + ", got " + cols(Y.rows()) + " x " +
             cols(Y.cols()));
    const std::size_t xs = static_cast<std::size_t>(X.outerStride()), ys = static_cast<std::size_t>(Y.outerStride());
    parallel_for(static_cast<std::size_t>(X.rows()), threads, [&](std::size_t b, std::size_t e) {
        Workspace ws;
        for (std::size_t k = b; k < e; ++k) run(X.data() + k * xs, Y.data() + k * ys, ws, nullptr);
    });
}

}  // namespace fpid::fuzzy
