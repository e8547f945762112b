// Interval type-2 systems (fpid/fuzzy/type2.hpp): the lower MF, validation, compilation and one inference.
#include "fpid/fuzzy/type2.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <map>
#include <numeric>
#include <sstream>
#include <tuple>

#include "../util/errors.hpp"
#include "fpid/util/parallel.hpp"
#include "kernels.hpp"
#include "norms.hpp"
#include "type2_reduction.hpp"

namespace fpid::fuzzy {

using fpid::detail::fail;
using fpid::detail::num;

namespace {

struct TRName {
    TypeReduction method;
    const char* name;
};
constexpr TRName kTRNames[] = {{TypeReduction::karnik_mendel, "karnikmendel"},
                               {TypeReduction::ekm, "ekm"},
                               {TypeReduction::iasc, "iasc"},
                               {TypeReduction::eiasc, "eiasc"}};

// Sets with a rising and a falling side, split at their peak (the middle of the core where it is flat), take a
// left and a right lag; the others take one.
bool two_sided(MFType t) {
    switch (t) {
        case MFType::trimf:
        case MFType::trapmf:
        case MFType::pimf:
        case MFType::gaussmf:
        case MFType::gauss2mf:
        case MFType::gbellmf:
            return true;
        default:
            return false;
    }
}

double peak(const MembershipFunction& mf) {
    const auto& p = mf.params;
    switch (mf.type) {
        case MFType::trimf: return p[1];
        case MFType::trapmf:
        case MFType::pimf: return 0.5 * p[1] + 0.5 * p[2];
        case MFType::gaussmf: return p[1];
        case MFType::gauss2mf: return 0.5 * p[1] + 0.5 * p[3];
        case MFType::gbellmf: return p[2];
        default: return std::numeric_limits<double>::infinity();  // one side: every x takes the first lag
    }
}

struct LowerConst {
    double peak, scale, lag_lo, lag_hi, inv_lo, inv_hi;
};

LowerConst lower_const(const MembershipFunction& mf, const LowerMF& lower) {
    const double a = lower.lag.empty() ? 0.0 : lower.lag[0];
    const double b = lower.lag.size() > 1 ? lower.lag[1] : a;
    return {peak(mf), lower.scale, a, b, 1.0 / (1.0 - a), 1.0 / (1.0 - b)};
}

// The one formula of the lower MF: scale * max(0, (u - lag) / (1 - lag)), the lag of x's side of the peak.
inline double lower_value(double u, double x, double pk, double scale, double lag_lo, double lag_hi, double inv_lo,
                          double inv_hi) {
    const bool left = x < pk;
    const double v = (u - (left ? lag_lo : lag_hi)) * (left ? inv_lo : inv_hi);
    return scale * (v > 0.0 ? v : 0.0);
}

inline double lower_value(const LowerConst& c, double u, double x) {
    return lower_value(u, x, c.peak, c.scale, c.lag_lo, c.lag_hi, c.inv_lo, c.inv_hi);
}

const LowerMF kNoFootprint{};

const LowerMF& lower_of(const std::vector<std::vector<LowerMF>>& table, std::size_t v, std::size_t m) {
    return table.empty() ? kNoFootprint : table[v][m];
}

void validate_lower(const LowerMF& l, const MembershipFunction& mf, const std::string& at) {
    if (!(l.scale > 0.0 && l.scale <= 1.0)) fail(at + ": LowerScale must be in (0, 1], got " + num(l.scale));
    if (l.lag.empty() || l.lag.size() > 2)
        fail(at + ": LowerLag must hold one or two values, got " + std::to_string(l.lag.size()));
    if (l.lag.size() == 2 && !two_sided(mf.type))
        fail(at + ": LowerLag takes one value for " + to_string(mf.type) +
             " (a left and a right lag only for trimf, trapmf, pimf, gaussmf, gauss2mf, gbellmf), got 2");
    for (std::size_t k = 0; k < l.lag.size(); ++k)
        if (!(l.lag[k] >= 0.0 && l.lag[k] < 1.0))
            fail(at + ": LowerLag[" + std::to_string(k) + "] must be in [0, 1), got " + num(l.lag[k]));
}

void validate_table(const std::vector<std::vector<LowerMF>>& table, const std::vector<Variable>& vars,
                    const char* kind) {
    if (table.empty()) return;
    if (table.size() != vars.size())
        fail(std::string(kind) + "_lower: expected " + std::to_string(vars.size()) + " entries (one per " + kind +
             "), got " + std::to_string(table.size()));
    for (std::size_t v = 0; v < vars.size(); ++v) {
        if (table[v].size() != vars[v].mfs.size())
            fail(std::string(kind) + "_lower[" + std::to_string(v) + "]: expected " +
                 std::to_string(vars[v].mfs.size()) + " lower MFs (one per set of '" + vars[v].name + "'), got " +
                 std::to_string(table[v].size()));
        for (std::size_t m = 0; m < vars[v].mfs.size(); ++m) {
            const auto& mf = vars[v].mfs[m];
            std::ostringstream at;
            at << kind << "_lower[" << v << "][" << m << "] '" << mf.name << "' (" << to_string(mf.type) << ")";
            validate_lower(table[v][m], mf, at.str());
        }
    }
}

template <class W>
W& local_workspace() {
    thread_local W ws;
    return ws;
}

}  // namespace

const char* to_string(TypeReduction t) {
    for (const auto& e : kTRNames)
        if (e.method == t) return e.name;
    return "?";
}

std::optional<TypeReduction> type_reduction_from_string(const std::string& name) {
    for (const auto& e : kTRNames)
        if (name == e.name) return e.method;
    return std::nullopt;
}

void validate(const Type2Spec& spec) {
    const FisSpec& s = spec.upper;
    validate(s);
    const bool sugeno = s.type == FisType::sugeno;
    if (!sugeno && s.defuzz != Defuzz::centroid)
        fail(std::string("defuzz: a type-2 Mamdani system takes centroid (its type reduction), got ") +
             to_string(s.defuzz));
    if (!s.output_defuzz.empty() || !s.output_samples.empty())
        fail("output_defuzz, output_samples: a type-2 system has one defuzzification and one sampling for all outputs");
    if (!type_reduction_from_string(to_string(spec.type_reduction)))
        fail("type_reduction: unknown method " + std::to_string(static_cast<int>(spec.type_reduction)));
    validate_table(spec.input_lower, s.inputs, "input");
    if (sugeno && !spec.output_lower.empty())
        fail("output_lower: the outputs of a type-2 Sugeno system are type-1 (constant or linear, as in MATLAB); "
             "leave output_lower empty");
    validate_table(spec.output_lower, s.outputs, "output");
    if (!sugeno)
        for (std::size_t o = 0; o < s.outputs.size(); ++o) {
            const auto& v = s.outputs[o];
            if (std::max(std::fabs(v.lo), std::fabs(v.hi)) > 1e300)
                fail("outputs[" + std::to_string(o) + "] '" + v.name + "': a type-2 Mamdani output range must stay "
                     "within [-1e300, 1e300] (type reduction sums the moment unscaled), got [" + num(v.lo) + ", " +
                     num(v.hi) + "]");
        }
    for (const auto* vars : {&s.inputs, &s.outputs})
        for (const auto& v : *vars)
            for (const auto& mf : v.mfs)
                if (mf.type == MFType::functionmf)
                    fail("'" + v.name + "': the Function term '" + mf.name + "' is not supported in a type-2 system");
    if (sugeno)
        for (const auto& v : s.outputs)
            for (const auto& mf : v.mfs)
                if (!is_output_term(mf.type))
                    fail("'" + v.name + "': the Tsukamoto term '" + mf.name + "' (" + to_string(mf.type) +
                         ") is not supported in a type-2 system (its Sugeno outputs take constant or linear)");
    for (std::size_t r = 0; r < s.rules.size(); ++r) {
        for (double h : s.rules[r].antecedent_hedge)
            if (h < 0)
                fail("rules[" + std::to_string(r) + "]: fuzzylite's hedges (extremely, seldom, any) are not supported in "
                     "a type-2 system");
        for (const auto& codes : s.rules[r].degree_hedge)
            if (!codes.empty())
                fail("rules[" + std::to_string(r) + "]: fuzzylite's hedges on a consequent (on the activation degree) "
                     "are not supported in a type-2 system");
    }
    if (sugeno)
        for (std::size_t r = 0; r < s.rules.size(); ++r) {
            const Rule& rule = s.rules[r];
            for (std::size_t o = 0; o < rule.consequent.size(); ++o) {
                const std::string at = "rules[" + std::to_string(r) + "]: output " + std::to_string(o + 1);
                if (rule.consequent[o] < 0) fail(at + ": NOT on a Sugeno consequent is not supported in a type-2 system");
                if (!rule.consequent_hedge.empty() && rule.consequent_hedge[o] != 1.0)
                    fail(at + ": a hedge on a Sugeno consequent is not supported in a type-2 system");
            }
        }
}

double lower_membership(const MembershipFunction& upper, const LowerMF& lower, double x) {
    return lower_value(lower_const(upper, lower), membership(upper, x), x);
}

struct Type2Engine::Workspace {
    std::vector<double> mu_lo, mu_up, w_lo, w_up, agg_lo, agg_up, buf, lv_lo, lv_up, z, zl, zu, sz, sl, su;
    std::vector<const double*> tab_lo, tab_up;
    std::vector<std::size_t> perm;
};

Type2Engine::Type2Engine(Type2Spec spec, EngineOptions options) : spec_(std::move(spec)), options_(options) {
    validate(spec_);
    if (options_.samples < 2) fail("samples must be >= 2, got " + std::to_string(options_.samples));
    if (options_.no_fire_value && !std::isfinite(*options_.no_fire_value)) fail("no_fire_value must be finite");
    const FisSpec& s = spec_.upper;
    for (std::size_t i = 0; i < s.inputs.size(); ++i) {
        mf_offset_.push_back(n_memberships_);
        n_memberships_ += s.inputs[i].mfs.size();
        for (std::size_t m = 0; m < s.inputs[i].mfs.size(); ++m) {
            const auto& mf = s.inputs[i].mfs[m];
            const bool g = mf.type == MFType::gaussmf;
            gauss_c_.push_back(g ? mf.params[1] : 0.0);
            gauss_den_.push_back(g ? 2.0 * mf.params[0] * mf.params[0] : 0.0);
            const LowerConst c = lower_const(mf, lower_of(spec_.input_lower, i, m));
            peak_.push_back(c.peak);
            scale_.push_back(c.scale);
            lag_lo_.push_back(c.lag_lo);
            lag_hi_.push_back(c.lag_hi);
            inv_lo_.push_back(c.inv_lo);
            inv_hi_.push_back(c.inv_hi);
        }
    }
    all_gauss_ = std::all_of(gauss_den_.begin(), gauss_den_.end(), [](double d) { return d > 0; });

    // Rule entries: a set as it is, or a derived slot for NOT and hedges; then the neutral 1 (AND) and 0 (OR).
    derived_begin_ = n_memberships_;
    std::map<std::tuple<int, double, bool>, int> derived_slot;
    std::vector<std::vector<int>> slots(s.rules.size());
    for (std::size_t r = 0; r < s.rules.size(); ++r) {
        const Rule& rule = s.rules[r];
        for (std::size_t i = 0; i < rule.antecedent.size(); ++i) {
            const int a = rule.antecedent[i];
            if (a == 0) continue;
            const int flat = static_cast<int>(mf_offset_[i]) + std::abs(a) - 1;
            const double p = rule.antecedent_hedge.empty() ? 1.0 : rule.antecedent_hedge[i];
            if (p == 1.0 && a > 0) {
                slots[r].push_back(flat);
                continue;
            }
            auto [it, fresh] = derived_slot.try_emplace({flat, p, a < 0}, static_cast<int>(derived_.size()));
            if (fresh) derived_.push_back({flat, p, a < 0});
            slots[r].push_back(static_cast<int>(derived_begin_) + it->second);
        }
        arity_ = std::max(arity_, slots[r].size());
    }
    const int one = static_cast<int>(derived_begin_ + derived_.size()), zero = one + 1;
    n_mu_ = static_cast<std::size_t>(zero) + 1;
    for (std::size_t r = 0; r < s.rules.size(); ++r) {
        const bool is_or = s.rules[r].connective == Connective::or_;
        rule_used_.push_back(slots[r].size());
        for (std::size_t q = 0; q < arity_; ++q) rule_idx_.push_back(q < slots[r].size() ? slots[r][q] : is_or ? zero : one);
        rule_or_.push_back(is_or);
        rule_weight_.push_back(s.rules[r].weight);
    }
    const auto mp = [](TNorm t) { return t == TNorm::min || t == TNorm::prod; };
    fast_fire_ = mp(s.and_method) && (s.or_method == SNorm::max || s.or_method == SNorm::probor);
    clip_terms_ = mp(s.imp_method) && s.agg_method == SNorm::max;
    and_fn_ = tnorm_fn(s.and_method);
    or_fn_ = snorm_fn(s.or_method);
    imp_fn_ = tnorm_fn(s.imp_method);
    agg_fn_ = snorm_fn(s.agg_method);

    const std::size_t n_out = s.outputs.size();
    output_rules_.resize(n_out);
    output_terms_.resize(n_out);
    const bool mamdani = s.type == FisType::mamdani;
    samples_ = static_cast<std::size_t>(options_.samples);
    stride_ = (samples_ + 7) / 8 * 8;
    if (mamdani)
        for (const auto& v : s.outputs) {
            std::vector<double> g(stride_, 0.0);  // the type-1 engine's grid
            sample_points(v.lo, v.hi, samples_, options_.sampling, g.data());
            grid_.push_back(std::move(g));
        }
    std::map<std::tuple<std::size_t, int, double>, int> term_of;
    std::vector<std::vector<int>> by_term;
    for (std::size_t r = 0; r < s.rules.size(); ++r)
        for (std::size_t o = 0; o < n_out; ++o) {
            const int c = s.rules[r].consequent[o];
            if (c == 0) continue;
            const double p = s.rules[r].consequent_hedge.empty() ? 1.0 : s.rules[r].consequent_hedge[o];
            auto [it, fresh] = term_of.try_emplace({o, c, p}, static_cast<int>(by_term.size()));
            if (fresh) {
                by_term.emplace_back();
                output_terms_[o].push_back(it->second);
                if (mamdani) {
                    const std::size_t m = static_cast<std::size_t>(std::abs(c) - 1);
                    const auto& mf = s.outputs[o].mfs[m];
                    const LowerConst lc = lower_const(mf, lower_of(spec_.output_lower, o, m));
                    for (std::size_t k = 0; k < stride_; ++k) {
                        double u = 0.0, l = 0.0;
                        if (k < samples_) {
                            u = membership(mf, grid_[o][k]);
                            l = lower_value(lc, u, grid_[o][k]);
                            if (p != 1.0) {
                                u = std::pow(u, p);
                                l = std::pow(l, p);
                            }
                            // NOT swaps the bounds: [1 - u, 1 - l].
                            if (c < 0) std::tie(u, l) = std::make_pair(1.0 - l, 1.0 - u);
                        }
                        table_up_.push_back(u);
                        table_lo_.push_back(l);
                    }
                }
            }
            by_term[static_cast<std::size_t>(it->second)].push_back(static_cast<int>(r));
            output_rules_[o].emplace_back(static_cast<int>(r), it->second);
        }
    for (const auto& rules : by_term) {
        term_rule_begin_.push_back(term_rules_.size());
        term_rules_.insert(term_rules_.end(), rules.begin(), rules.end());
    }
    term_rule_begin_.push_back(term_rules_.size());
}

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
        lo[j] = lower_value(up[j], lo[j], peak_[j], scale_[j], lag_lo_[j], lag_hi_[j], inv_lo_[j], inv_hi_[j]);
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
        if (fast_fire_) {
            // min / prod / max / probor: the neutral padding is exact, so fold over the full arity.
            if (!rule_or_[r]) {
                for (std::size_t q = 1; q < A; ++q) s = and_min ? std::min(s, mu[p[q]]) : s * mu[p[q]];
            } else {
                for (std::size_t q = 1; q < A; ++q) s = or_max ? std::max(s, mu[p[q]]) : s + mu[p[q]] - s * mu[p[q]];
            }
        } else {
            const auto op = rule_or_[r] ? or_fn_ : and_fn_;
            for (std::size_t q = 1; q < rule_used_[r]; ++q) s = op(s, mu[p[q]]);
        }
        w[r] = s * rule_weight_[r];
    }
}

void Type2Engine::run(const double* x, double* y, Workspace& ws, Type2Trace* trace) const {
    const FisSpec& s = spec_.upper;
    const std::size_t n_in = s.inputs.size(), n_out = s.outputs.size(), n_rules = rule_weight_.size();
    const std::size_t mu_len = std::max(n_mu_, (n_memberships_ + 3) / 4 * 4);
    ws.mu_lo.resize(mu_len);
    ws.mu_up.resize(mu_len);
    ws.w_lo.resize(n_rules);
    ws.w_up.resize(n_rules);
    fuzzify(x, ws.mu_lo.data(), ws.mu_up.data());
    fire(ws.mu_lo.data(), ws.w_lo.data());
    fire(ws.mu_up.data(), ws.w_up.data());
    const double *wl = ws.w_lo.data(), *wu = ws.w_up.data();
    const TypeReduction method = spec_.type_reduction;
    if (trace) {
        trace->firing_lower = ws.w_lo;
        trace->firing_upper = ws.w_up;
    }
    for (std::size_t o = 0; o < n_out; ++o) {
        detail::Interval iv{0.0, 0.0};
        bool fired = false;
        if (s.type == FisType::sugeno) {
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
            if (fired && s.defuzz == Defuzz::wtsum) {
                // The weighted sum's extremes: lower weights on positive outputs for the minimum, upper ones for
                // the maximum, and the reverse on negative outputs.
                double lo_sum = 0.0, hi_sum = 0.0;
                for (std::size_t k = 0; k < n; ++k) {
                    const double a = ws.z[k] >= 0.0 ? ws.zl[k] : ws.zu[k], b = ws.z[k] >= 0.0 ? ws.zu[k] : ws.zl[k];
                    if (a > 0.0) lo_sum += a * ws.z[k];
                    if (b > 0.0) hi_sum += b * ws.z[k];
                }
                iv = {lo_sum, hi_sum};
            } else if (fired && method == TypeReduction::karnik_mendel) {
                iv = detail::km_points(ws.z.data(), ws.zl.data(), ws.zu.data(), n);
            } else if (fired) {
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
                iv = detail::reduce_sorted(method, ws.sz.data(), ws.sl.data(), ws.su.data(), n);
            }
        } else {
            ws.agg_lo.resize(stride_);
            ws.agg_up.resize(stride_);
            ws.buf.resize(stride_);
            double *al = ws.agg_lo.data(), *au = ws.agg_up.data();
            const double* z = grid_[o].data();
            double total_up = 0.0;
            if (clip_terms_) {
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
                        for (std::size_t k = 0; k < samples_; ++k) al[k] = agg_fn_(al[k], imp_fn_(wl[r], tl[k]));
                    if (wu[r] > 0.0)
                        for (std::size_t k = 0; k < samples_; ++k) au[k] = agg_fn_(au[k], imp_fn_(wu[r], tu[k]));
                }
                for (std::size_t k = 0; k < samples_; ++k) total_up += au[k];
            }
            fired = total_up > 0.0;
            if (fired)
                iv = method == TypeReduction::karnik_mendel ? detail::km_grid(z, al, au, stride_, ws.buf.data())
                                                            : detail::reduce_sorted(method, z, al, au, samples_);
        }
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

double Type2Engine::evaluate1(const double* x) const {
    if (n_outputs() != 1) fail("evaluate1: the FIS has " + std::to_string(n_outputs()) + " outputs");
    double y;
    run(x, &y, local_workspace<Workspace>(), nullptr);
    return y;
}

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

Type2Spec type2_from(FisSpec upper, const LowerMF& lower) {
    Type2Spec t;
    const auto fill = [&](const std::vector<Variable>& vars) {
        std::vector<std::vector<LowerMF>> table;
        for (const auto& v : vars) table.emplace_back(v.mfs.size(), lower);
        return table;
    };
    t.input_lower = fill(upper.inputs);
    if (upper.type == FisType::mamdani) t.output_lower = fill(upper.outputs);
    t.upper = std::move(upper);
    return t;
}

}  // namespace fpid::fuzzy
