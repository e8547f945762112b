// One inference: fuzzification, rule firing, implication and aggregation, defuzzification (Mamdani), or the
// weighted average of the rule outputs (Sugeno).
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "../util/errors.hpp"
#include "kernels.hpp"
#include "workspace.hpp"

namespace fpid::fuzzy {

using fpid::detail::fail;
using detail::kernels;

namespace {
// fuzzylite 6's integral defuzzifiers (spec.hpp) on the samples z[0 .. n) of [lo, hi], with exact comparisons
// (fuzzylite's macheps 0): each loop runs as fuzzylite's does, so an all-zero set gives fuzzylite's answer.
double fuzzylite_defuzz(Defuzz d, const double* a, const double* z, std::size_t n, double lo, double hi) {
    if (d == Defuzz::fl_bisector) {
        std::size_t left = 0, right = 0;
        double area_left = 0.0, area_right = 0.0, x_left = lo, x_right = hi;
        for (std::size_t taken = 0; taken < n; ++taken) {
            if (area_left <= area_right) {
                x_left = z[left];
                area_left += a[left++];
            } else {
                x_right = z[n - 1 - right];
                area_right += a[n - 1 - right++];
            }
        }
        const double area = area_left + area_right, mix = (area_left * x_right + area_right * x_left) / area;
        // The products overflowed (ranges near 1e308): the same mix with the weights divided first.
        return std::isfinite(mix) || !(area > 0.0) ? mix : x_right * (area_left / area) + x_left * (area_right / area);
    }
    // a[k] >= 0, so the first sample always beats the starting height -1.
    double top = -1.0, first = lo, last = hi;
    bool on_first_run = false;
    for (std::size_t k = 0; k < n; ++k) {
        const double y = a[k];
        if (y > top) {
            top = y;
            first = last = z[k];
            on_first_run = true;
        } else if (y == top) {
            if (d == Defuzz::fl_lom || on_first_run) last = z[k];
        } else {
            on_first_run = false;
        }
    }
    if (d == Defuzz::fl_som) return first;
    if (d == Defuzz::fl_lom) return last;
    const double middle = 0.5 * (last + first);
    return std::isfinite(middle) ? middle : 0.5 * last + 0.5 * first;  // last + first overflows near 1e308
}
}  // namespace

double Engine::defuzzify(std::size_t o, const double* a, bool fired) const {
    const double* z = grid_[o].data();
    const std::size_t ns = out_samples_[o];
    const Defuzz method = defuzz_[o];
    if (method == Defuzz::centroid) {
        double total, moment;
        kernels().centroid_sums(a, z, out_stride_[o], total, moment);
        if (!(total > 0.0)) return no_fire(o);
        if (std::isfinite(moment)) return moment / total;
        // The moment overflowed (range magnitudes near 1e308): redo it on z scaled by 2^-64, which is exact, and
        // scale the mean back; the mean lies inside the range, so it is finite.
        moment = 0.0;
        for (std::size_t k = 0; k < ns; ++k) moment += std::ldexp(z[k], -64) * a[k];
        return std::ldexp(moment / total, 64);
    }
    if (method >= Defuzz::fl_bisector) {
        const Variable& v = spec_.outputs[o];
        return fired ? fuzzylite_defuzz(method, a, z, ns, v.lo, v.hi) : no_fire(o);
    }
    double total = 0.0;
    for (std::size_t k = 0; k < ns; ++k) total += a[k];
    if (!(total > 0.0)) return no_fire(o);
    if (method == Defuzz::bisector) {
        double run = 0.0;
        for (std::size_t k = 0; k < ns; ++k) {
            run += a[k];
            if (run >= 0.5 * total) return z[k];
        }
        return z[ns - 1];
    }
    const double peak = *std::max_element(a, a + ns);
    double sum = 0.0, small = 0.0, large = 0.0;
    std::size_t count = 0;
    for (std::size_t k = 0; k < ns; ++k) {
        if (a[k] != peak) continue;
        // som / lom pick by absolute value, as MATLAB's defuzz does.
        if (count == 0 || std::fabs(z[k]) < std::fabs(small)) small = z[k];
        if (count == 0 || std::fabs(z[k]) > std::fabs(large)) large = z[k];
        sum += z[k];
        ++count;
    }
    if (method == Defuzz::som) return small;
    if (method == Defuzz::lom) return large;
    if (!std::isfinite(sum)) {  // as for the centroid: the sum overflowed, the mean does not
        sum = 0.0;
        for (std::size_t k = 0; k < ns; ++k)
            if (a[k] == peak) sum += std::ldexp(z[k], -64);
        return std::ldexp(sum / static_cast<double>(count), 64);
    }
    return sum / static_cast<double>(count);
}

namespace {
template <bool AndMin>
inline double and_op(double s, double m) {
    return AndMin ? (m < s ? m : s) : s * m;
}
template <bool OrMax>
inline double or_op(double s, double m) {
    return OrMax ? (s < m ? m : s) : s + m - s * m;
}
// max of strength(q) over q in [q, end): four accumulators, since max is exact and order-free and the four
// chains overlap (one read-modify-write per rule would chain through store forwarding).
template <class Strength>
inline double strongest(std::size_t q, std::size_t end, Strength strength) {
    double l[4] = {0.0, 0.0, 0.0, 0.0};
    for (; q + 4 <= end; q += 4)
        for (std::size_t j = 0; j < 4; ++j) {
            const double v = strength(q + j);
            l[j] = l[j] < v ? v : l[j];
        }
    for (; q < end; ++q) {
        const double v = strength(q);
        l[0] = l[0] < v ? v : l[0];
    }
    const double a01 = l[0] < l[1] ? l[1] : l[0], a23 = l[2] < l[3] ? l[3] : l[2];
    return a01 < a23 ? a23 : a01;
}
template <class Op>
inline double fold(const double* mu, const int* p, std::size_t arity, Op op) {
    double s = mu[p[0]];
    for (std::size_t q = 1; q < arity; ++q) s = op(s, mu[p[q]]);
    return s;
}
}  // namespace

template <bool AndMin, bool OrMax>
void Engine::fire(const double* mu, double* w) const {
    const int* idx = rule_idx_.data();
    const std::size_t A = arity_, n = rule_weight_.size();
    auto and_fold = [](double s, double m) { return and_op<AndMin>(s, m); };
    if (all_and_ && A == 2) {  // the common two-input grid controller, fully unrolled
        for (std::size_t r = 0; r < n; ++r) w[r] = and_op<AndMin>(mu[idx[2 * r]], mu[idx[2 * r + 1]]) * rule_weight_[r];
        return;
    }
    for (std::size_t r : and_rules_) w[r] = fold(mu, idx + r * A, A, and_fold) * rule_weight_[r];
    for (std::size_t r : or_rules_)
        w[r] = fold(mu, idx + r * A, A, [](double s, double m) { return or_op<OrMax>(s, m); }) * rule_weight_[r];
}

void Engine::fire_general(const double* mu, double* w) const {
    const int* idx = rule_idx_.data();
    const std::size_t A = arity_;
    // Over the entries a rule uses, not the padding: x + 1 - 1 is not x in floating point, so 1 is not an exact
    // identity of the bounded, Einstein, Hamacher and nilpotent formulas.
    for (std::size_t r : and_rules_) w[r] = fold(mu, idx + r * A, rule_used_[r], ops_.and_fn) * rule_weight_[r];
    for (std::size_t r : or_rules_) w[r] = fold(mu, idx + r * A, rule_used_[r], ops_.or_fn) * rule_weight_[r];
}

// fuzzylite's chained degree (spec.hpp, AntecedentNode): over the rules before `rule`, as fuzzylite's output
// accumulates its activated terms rule after rule.
double Engine::chained_degree(std::size_t o, int term, std::size_t rule, const double* w) const {
    double degree = 0.0;
    for (std::size_t q = 0; q < rule; ++q) {
        const Rule& earlier = spec_.rules[q];
        if (earlier.consequent[o] != term || !(w[q] > 0.0)) continue;
        double h = w[q];
        if (!earlier.degree_hedge.empty())
            for (double code : earlier.degree_hedge[o]) h = hedge(h, code);
        degree = ops_.agg_fn(degree, h);
    }
    return degree;
}

// The expression rules, in rule order after the flat ones (which read no output), on a stack of fixed size.
void Engine::fire_expressions(const double* mu, double* w) const {
    double stack[kMaxAntecedentDepth];
    for (std::size_t k = 0; k < expression_rules_.size(); ++k) {
        const std::size_t r = expression_rules_[k];
        std::size_t top = 0;
        for (std::size_t s = expression_begin_[k]; s < expression_begin_[k + 1]; ++s) {
            const ExpressionStep& step = expression_steps_[s];
            switch (step.kind) {
            case AntecedentNode::Kind::proposition: {
                double v = step.output ? chained_degree(step.output_index, step.source, r, w)
                                       : mu[static_cast<std::size_t>(step.source)];
                for (std::size_t h = step.hedge_begin; h < step.hedge_end; ++h) v = hedge(v, expression_hedges_[h]);
                stack[top++] = v;
                break;
            }
            case AntecedentNode::Kind::not_:
                stack[top - 1] = 1.0 - stack[top - 1];
                break;
            case AntecedentNode::Kind::and_:
                --top;
                stack[top - 1] = ops_.and_fn(stack[top - 1], stack[top]);
                break;
            case AntecedentNode::Kind::or_:
                --top;
                stack[top - 1] = ops_.or_fn(stack[top - 1], stack[top]);
                break;
            }
        }
        w[r] = stack[0] * rule_weight_[r];
    }
}

// With clamp_inputs the system sees the clipped value everywhere: memberships and Sugeno linear terms alike.
double Engine::input(const double* x, std::size_t i) const {
    const Variable& v = spec_.inputs[i];
    return options_.clamp_inputs ? std::min(std::max(x[i], v.lo), v.hi) : x[i];
}

double* Engine::function_values(const double* x, const double* y, std::size_t o, const double* prior) const {
    thread_local std::vector<double> values;
    const std::size_t n_in = spec_.inputs.size();
    values.resize(n_in + 1 + (reads_outputs_ ? spec_.outputs.size() : 0));
    for (std::size_t i = 0; i < n_in; ++i) values[i + 1] = input(x, i);
    if (reads_outputs_)  // fuzzylite's current values: this row's before o, the previous row's from o on
        for (std::size_t k = 0; k < spec_.outputs.size(); ++k)
            values[n_in + 1 + k] = k < o ? y[k] : prior ? prior[k] : std::numeric_limits<double>::quiet_NaN();
    return values.data();
}

void Engine::fuzzify_arguments(const double* x, double* mu) const {
    const std::size_t n_in = spec_.inputs.size();
    double* values = any_function_ ? function_values(x, nullptr, 0, nullptr) : nullptr;
    for (std::size_t i = 0; i < n_in; ++i) {
        const Variable& v = spec_.inputs[i];
        const double xi = input(x, i);
        const std::size_t b = mf_offset_[i], n = v.mfs.size();
        if (all_gauss_) {
            for (std::size_t j = 0; j < n; ++j) {
                const double d = xi - gauss_c_[b + j];
                mu[b + j] = -(d * d) / gauss_den_[b + j];  // exponentiated by the caller, all inputs at once
            }
        } else {
            for (std::size_t j = 0; j < n; ++j) {
                if (v.mfs[j].type == MFType::functionmf) {
                    values[0] = xi;  // on an input, x is the input's value
                    mu[b + j] = in_program_[b + j].evaluate(values);
                } else {
                    mu[b + j] = membership(v.mfs[j], xi);
                }
            }
        }
    }
    // Whole vectors only: a scalar tail would cost as much as a vector. The padding is overwritten by
    // fuzzify_finish.
    if (all_gauss_) std::fill(mu + n_memberships_, mu + mu_stride(), 0.0);
}

void Engine::fuzzify_finish(double* mu) const {
    if (any_not_)
        for (std::size_t j = 0; j < n_memberships_; ++j) mu[n_memberships_ + j] = 1.0 - mu[j];
    for (std::size_t h = 0; h < hedged_.size(); ++h) {
        const double v = hedge(mu[hedged_[h].source], hedged_[h].power);
        mu[hedged_begin_ + h] = hedged_[h].negate ? 1.0 - v : v;
    }
    mu[n_mu_ - 2] = 1.0;
    mu[n_mu_ - 1] = 0.0;
}

void Engine::fuzzify(const double* x, double* mu) const {
    fuzzify_arguments(x, mu);
    if (all_gauss_) kernels().exp_array(mu, mu, (n_memberships_ + 3) / 4 * 4);
    fuzzify_finish(mu);
}

// The same arithmetic as run() for the grid controller, with rule firing and the strongest-rule levels fused:
// min (or prod) then the weight per rule, max per term, so the result is the same to the bit.
template <bool AndMin>
void Engine::run_grid(const double* x, double* y, Workspace& ws) const {
    ws.mu.resize(mu_stride());
    fuzzify(x, ws.mu.data());
    grid_from_memberships<AndMin>(ws.mu.data(), y, ws);
}

// Inlined into its callers: a call between the rule firing and the aggregation cost the single inference 7 %
// (measured: BM_paper_flc_single, 160 -> 171 ns).
template <class Level>
__attribute__((always_inline)) inline void Engine::grid_aggregate(Level level, double* y, Workspace& ws) const {
    ws.agg.resize(out_stride_[0]);
    const std::vector<int>& terms = output_terms_[0];
    ws.active_level.resize(terms.size());
    ws.active_table.resize(terms.size());
    std::size_t n_active = 0;
    for (std::size_t j = 0; j < terms.size(); ++j) {
        const double lv = level(j);
        if (lv > 0.0) {
            ws.active_level[n_active] = lv;
            ws.active_table[n_active++] = term_table_.data() + static_cast<std::size_t>(terms[j]) * stride_;
        }
    }
    double total, moment;
    double* a = ws.agg.data();
    (spec_.imp_method == ImpMethod::min ? kernels().aggregate_min : kernels().aggregate_prod)(
        a, ws.active_table.data(), ws.active_level.data(), n_active, out_stride_[0], grid_[0].data(), total, moment);
    y[0] = !(total > 0.0) ? no_fire(0) : std::isfinite(moment) ? moment / total : defuzzify(0, a);
}

template <bool AndMin>
void Engine::grid_from_memberships(const double* mu, double* y, Workspace& ws) const {
    const std::vector<int>& terms = output_terms_[0];
    const int* pi = pair_idx_.data();
    const double* pw = pair_weight_.data();
    grid_aggregate(
        [&](std::size_t j) {
            const int t = terms[j];
            return strongest(term_rule_begin_[t], term_rule_begin_[t + 1], [&](std::size_t q) {
                return and_op<AndMin>(mu[pi[2 * q]], mu[pi[2 * q + 1]]) * pw[q];
            });
        },
        y, ws);
}

const double* Engine::heights(std::size_t o, const double* w, Workspace& ws) const {
    if (!degree_hedged_[o]) return w;
    const std::size_t n_rules = rule_weight_.size();
    ws.wh.resize(n_rules);
    for (std::size_t r = 0; r < n_rules; ++r) {
        double h = w[r];
        const auto& dh = spec_.rules[r].degree_hedge;
        // fuzzylite triggers a rule only above 0, so its hedges (Not, Any) never lift a rule that did not fire.
        if (h > 0.0 && !dh.empty())
            for (double code : dh[o]) h = hedge(h, code);
        ws.wh[r] = w[r] > 0.0 ? h : 0.0;
    }
    return ws.wh.data();
}

// A constant or linear term's value at x.
double Engine::term_value(const MembershipFunction& mf, const double* x) const {
    double z = mf.params.back();
    if (mf.type == MFType::linear)
        for (std::size_t i = 0; i < spec_.inputs.size(); ++i) z += mf.params[i] * input(x, i);
    return z;
}

// A Takagi-Sugeno (or Tsukamoto) output: the weighted average (or sum) of its rules' terms at their heights.
double Engine::weighted_output(std::size_t o, const double* x, const double* w, const double* y,
                               Workspace& ws) const {
    const std::size_t n_rules = rule_weight_.size();
    double num = 0.0, den = 0.0;
    const double* wo = heights(o, w, ws);
    const bool accumulate = defuzz_[o] == Defuzz::jfl_cogs;
    if (accumulate) ws.term_degree.assign(spec_.outputs[o].mfs.size(), 0.0);
    for (std::size_t r = 0; r < n_rules; ++r) {
        const Rule& rule = spec_.rules[r];
        const int c = rule.consequent[o];
        // A rule that does not fire adds nothing, even when its linear term overflows (0 * inf is NaN),
        // and even under NOT (the toolkit's Sugeno rules skip a zero strength before the hedge and NOT).
        if (c == 0 || !(w[r] > 0.0)) continue;
        double h = wo[r];
        if (!rule.consequent_hedge.empty() && rule.consequent_hedge[o] != 1.0)
            h = std::pow(h, 1.0 / rule.consequent_hedge[o]);
        if (c < 0) h = 1.0 - h;
        const MembershipFunction& mf = spec_.outputs[o].mfs[static_cast<std::size_t>(std::abs(c) - 1)];
        if (mf.type == MFType::functionmf) {
            // fuzzylite's Takagi-Sugeno term: the formula at x = the rule's height.
            double* values = function_values(x, y, o, ws.prior);
            values[0] = h;
            const double z = out_program_[o][static_cast<std::size_t>(std::abs(c) - 1)].evaluate(values);
            num += h * z;
            den += h;
            continue;
        }
        if (tsukamoto_[o]) {
            const double z = tsukamoto(mf, h, spec_.outputs[o].lo, spec_.outputs[o].hi);
            num += h * z;
            den += h;
            continue;
        }
        if (accumulate) {  // the term's value comes once, at its accumulated degree (below)
            double& degree = ws.term_degree[static_cast<std::size_t>(std::abs(c) - 1)];
            degree = ops_.agg_fn(degree, h);
            continue;
        }
        const double z = term_value(mf, x);
        num += h * z;
        den += h;
    }
    if (accumulate)
        for (std::size_t m = 0; m < ws.term_degree.size(); ++m) {
            const double degree = ws.term_degree[m];
            if (!(degree > 0.0)) continue;
            num += degree * term_value(spec_.outputs[o].mfs[m], x);
            den += degree;
        }
    if (!(den > 0.0)) return no_fire(o);
    return defuzz_[o] == Defuzz::wtsum ? num : num / den;
}

void Engine::fire_rules(const double* x, Workspace& ws) const {
    ws.mu.resize(mu_stride());
    ws.w.resize(rule_weight_.size());
    double* mu = ws.mu.data();
    fuzzify(x, mu);
    const bool and_min = spec_.and_method == AndMethod::min, or_max = spec_.or_method == OrMethod::max;
    if (!ops_.fast_fire) fire_general(mu, ws.w.data());
    else if (and_min && or_max) fire<true, true>(mu, ws.w.data());
    else if (and_min) fire<true, false>(mu, ws.w.data());
    else if (or_max) fire<false, true>(mu, ws.w.data());
    else fire<false, false>(mu, ws.w.data());
    if (!expression_rules_.empty()) fire_expressions(mu, ws.w.data());
}

// One output of a row whose rules fired with strengths w (y: the outputs before o), in ws.agg (stride_ long, its
// caller sizes it once per row). Inlined into run(), whose loop it was.
__attribute__((always_inline)) inline double Engine::output_value(std::size_t o, const double* x, const double* w,
                                                                     const double* y, Workspace& ws, Trace* trace) const {
    if (weighted_[o]) {  // a Takagi-Sugeno output of a hybrid system
        if (trace) {
            trace->aggregated.emplace_back();
            trace->sample_points.emplace_back();
        }
        return weighted_output(o, x, w, y, ws);
    }
    const bool imp_min = spec_.imp_method == ImpMethod::min;  // on the ops_.clip_terms path: min, else prod
    double* a = ws.agg.data();
    const std::size_t ns = out_samples_[o], stride = out_stride_[o];
    bool fired = false;  // some rule concluding o fired: the fuzzylite methods tell this from a zero set
    const double* wo = heights(o, w, ws);
    double value;
    if (ops_.clip_terms) {
        // max aggregation with a monotone implication: max_r imp(w_r, mu_t) = imp(max_r w_r, mu_t), exactly,
        // so each consequent term is clipped once, at the strongest rule that concludes it.
        // Accumulated in a register per term: a read-modify-write of level[t] per rule would chain through
        // store forwarding.
        std::size_t n_active = 0;
        ws.active_level.resize(output_terms_[o].size());
        ws.active_table.resize(output_terms_[o].size());
        for (int t : output_terms_[o]) {
            const double lv = strongest(term_rule_begin_[t], term_rule_begin_[t + 1],
                                        [&](std::size_t q) { return wo[term_rules_[q]]; });
            if (lv > 0.0) {
                ws.active_level[n_active] = lv;
                ws.active_table[n_active++] = term_table_.data() + static_cast<std::size_t>(t) * stride_;
            }
        }
        fired = n_active > 0;
        double total, moment;
        (imp_min ? kernels().aggregate_min : kernels().aggregate_prod)(
            a, ws.active_table.data(), ws.active_level.data(), n_active, stride, grid_[o].data(), total, moment);
        // An overflowing moment (ranges near 1e308) is redone by defuzzify's scaled fallback.
        value = defuzz_[o] != Defuzz::centroid ? defuzzify(o, a, fired)
                : !(total > 0.0)              ? no_fire(o)
                : std::isfinite(moment)       ? moment / total
                                              : defuzzify(o, a);
    } else {
        // Rule by rule, in rule order, from 0 (the identity of every S-norm): a rule that does not fire
        // implies the empty set (0 annihilates every T-norm) and leaves the aggregate as it is.
        std::fill(a, a + stride, 0.0);
        for (const auto& [r, t] : output_rules_[o]) {
            const double lv = wo[r];
            if (!(lv > 0.0)) continue;
            fired = true;
            const double* tab = term_table_.data() + static_cast<std::size_t>(t) * stride_;
            for (std::size_t k = 0; k < ns; ++k) a[k] = ops_.agg_fn(a[k], ops_.imp_fn(lv, tab[k]));
        }
        value = defuzzify(o, a, fired);
    }
    if (trace) {
        trace->aggregated.emplace_back(a, a + ns);
        trace->sample_points.emplace_back(grid_[o].begin(), grid_[o].begin() + static_cast<std::ptrdiff_t>(ns));
    }
    return value;
}

void Engine::run(const double* x, double* y, Workspace& ws, Trace* trace) const {
    if (grid_path_ && trace == nullptr) {
        if (spec_.and_method == AndMethod::min) run_grid<true>(x, y, ws);
        else run_grid<false>(x, y, ws);
        return;
    }
    const std::size_t n_out = spec_.outputs.size();
    fire_rules(x, ws);
    const double* w = ws.w.data();
    if (spec_.type == FisType::sugeno) {
        for (std::size_t o = 0; o < n_out; ++o) y[o] = weighted_output(o, x, w, y, ws);
        if (trace) trace->outputs.assign(y, y + n_out);
        return;
    }
    ws.agg.resize(stride_);
    for (std::size_t o = 0; o < n_out; ++o) y[o] = output_value(o, x, w, y, ws, trace);
    if (trace) trace->outputs.assign(y, y + n_out);
}

void Engine::evaluate(const double* x, double* y) const { run(x, y, local_workspace<Workspace>(), nullptr); }

bool Engine::concluded(std::size_t o, const double* w) const {
    for (std::size_t r = 0; r < spec_.rules.size(); ++r)
        if (spec_.rules[r].consequent[o] != 0 && w[r] > 0.0) return true;
    return false;
}

// fuzzylite's Engine::process() row after row: each output, in order, first takes its current value as its
// previous one when that is finite (OutputVariable::defuzzify), then is defuzzified; a locked output that no
// rule concluded takes its previous value, or the no-fire value when it has none. The previous values are
// taken at the end of each row instead, which gives each row the same ones and leaves the state holding the
// last row's.
void Engine::evaluate_sequence(const double* X, std::size_t n, double* Y, double* state) const {
    Workspace ws;
    const std::size_t ni = n_inputs(), no = n_outputs();
    double* value = state;
    double* previous = state + no;
    ws.prior = value;
    ws.agg.resize(stride_);
    for (std::size_t k = 0; k < n; ++k) {
        const double* x = X + k * ni;
        double* y = Y + k * no;
        fire_rules(x, ws);
        const double* w = ws.w.data();
        for (std::size_t o = 0; o < no; ++o) {
            if (spec_.locked(o) && !concluded(o, w)) y[o] = std::isnan(previous[o]) ? no_fire(o) : previous[o];
            else y[o] = output_value(o, x, w, y, ws, nullptr);  // a Sugeno system's outputs are all weighted
        }
        for (std::size_t o = 0; o < no; ++o) {
            value[o] = y[o];
            if (std::isfinite(y[o])) previous[o] = y[o];
        }
    }
}

// Below this many points the lanes are mostly padding, and the per-point path is as fast (measured: bench_fuzzy's
// BM_paper_flc_many).
constexpr std::size_t kLanesFrom = 8;

bool Engine::lanes_fit(std::size_t n) const {
    return n >= kLanesFrom && output_terms_[0].size() <= detail::kMaxLaneTerms;
}

void Engine::lane_inputs(const double* X, std::size_t n, std::size_t columns, std::size_t i, double* xi) const {
    const std::size_t ni = n_inputs();
    const Variable& v = spec_.inputs[i];
    const bool clamp = options_.clamp_inputs;
    for (std::size_t p = 0; p < n; ++p) {
        const double x = X[p * ni + i];
        xi[p] = clamp ? std::min(std::max(x, v.lo), v.hi) : x;  // input(), inlined
    }
    std::fill(xi + n, xi + columns, 0.0);
}

void Engine::lane_memberships(const double* X, std::size_t n, std::size_t columns, double* mu, std::size_t np,
                              double* xi) const {
    for (std::size_t i = 0; i < n_inputs(); ++i) {
        lane_inputs(X, n, columns, i, xi);
        const std::size_t b = mf_offset_[i], m = spec_.inputs[i].mfs.size();
        if (all_gauss_) {
            kernels().gauss_lanes(xi, columns, gauss_c_.data() + b, gauss_den_.data() + b, m, mu + b * np, np);
            continue;
        }
        for (std::size_t j = 0; j < m; ++j)
            for (std::size_t p = 0; p < columns; ++p) mu[(b + j) * np + p] = membership(spec_.inputs[i].mfs[j], xi[p]);
    }
}

void Engine::lane_finish(double* mu, std::size_t np) const {
    const std::size_t nm = n_memberships_;
    if (any_not_)
        for (std::size_t k = 0; k < nm * np; ++k) mu[nm * np + k] = 1.0 - mu[k];
    for (std::size_t h = 0; h < hedged_.size(); ++h) {
        const double* src = mu + static_cast<std::size_t>(hedged_[h].source) * np;
        double* row = mu + (hedged_begin_ + h) * np;
        for (std::size_t p = 0; p < np; ++p) {
            const double v = hedge(src[p], hedged_[h].power);
            row[p] = hedged_[h].negate ? 1.0 - v : v;
        }
    }
    std::fill(mu + (n_mu_ - 2) * np, mu + (n_mu_ - 1) * np, 1.0);
    std::fill(mu + (n_mu_ - 1) * np, mu + n_mu_ * np, 0.0);
}

detail::GridLanes Engine::lanes_view(const double* mu, std::size_t np, double* total, double* moment) const {
    const std::vector<int>& terms = output_terms_[0];
    return {mu,
            np,
            pair_idx_.data(),
            pair_weight_.data(),
            terms.data(),
            terms.size(),
            term_rule_begin_.data(),
            term_table_.data(),
            stride_,
            out_samples_[0],
            grid_[0].data(),
            spec_.and_method == AndMethod::min,
            spec_.imp_method == ImpMethod::min,
            total,
            moment};
}

// The memberships of all n points row by row (row m: membership m of each point, padded to a multiple of 8 with
// the memberships of x = 0), with the arithmetic of fuzzify(), element by element; then the lane kernel, and the
// centroid of each point as grid_from_memberships takes it. A point whose moment overflowed is evaluated again
// on its own, whose scaled fallback needs the aggregate this path never stores.
void Engine::grid_lanes(const double* X, std::size_t n, double* Y, Workspace& ws) const {
    const std::size_t ni = n_inputs(), np = (n + 7) / 8 * 8;
    ws.lanes.resize(n_mu_ * np + 3 * np);
    double* mu = ws.lanes.data();
    double* total = mu + n_mu_ * np;
    double* moment = total + np;
    double* xi = moment + np;
    lane_memberships(X, n, np, mu, np, xi);
    lane_finish(mu, np);
    kernels().grid_lanes(lanes_view(mu, np, total, moment));
    for (std::size_t p = 0; p < n; ++p) {
        if (!(total[p] > 0.0)) Y[p] = no_fire(0);
        else if (std::isfinite(moment[p])) Y[p] = moment[p] / total[p];
        else run(X + p * ni, Y + p, ws, nullptr);
    }
}

void Engine::evaluate_many(const double* X, std::size_t n, double* Y) const {
    Workspace& ws = local_workspace<Workspace>();
    const std::size_t ni = n_inputs(), no = n_outputs();
    if (!grid_path_) {
        for (std::size_t i = 0; i < n; ++i) run(X + i * ni, Y + i * no, ws, nullptr);
        return;
    }
    if (lanes_fit(n)) {
        grid_lanes(X, n, Y, ws);
        return;
    }
    // Element by element the exp rounds the same in any lane and in the scalar tail, so one call over all points
    // gives each membership the bits fuzzify() gives it.
    const std::size_t s = mu_stride();
    ws.many.resize(n * s);
    double* mu = ws.many.data();
    for (std::size_t i = 0; i < n; ++i) fuzzify_arguments(X + i * ni, mu + i * s);
    if (all_gauss_) kernels().exp_array(mu, mu, n * s);
    const bool and_min = spec_.and_method == AndMethod::min;
    for (std::size_t i = 0; i < n; ++i) {
        fuzzify_finish(mu + i * s);
        if (and_min) grid_from_memberships<true>(mu + i * s, Y + i, ws);
        else grid_from_memberships<false>(mu + i * s, Y + i, ws);
    }
}

bool Engine::shares_rules(const Engine& o) const { return grid_path_ && rules_id_ == o.rules_id_; }

// The memberships and rule firing of every point in lanes, as grid_lanes, each point's memberships from its own
// system's sets; then each point's aggregation on its own system's tables, as grid_from_memberships does it (the
// consequent sets differ from system to system, so the lanes of one vector cannot share a table value). The lane
// levels are those grid_from_memberships computes (max is exact), so every point gets the one-at-a-time bits.
// Gaussian sets are read per point, from a layout made again only when the systems, their numbers or their point
// counts change (in a lockstep population: when a rollout drops out): with a vector per system instead, a row
// of one scenario (six points) would fill six lanes of eight (measured: a quarter more time in the exp).
void Engine::evaluate_systems(const Engine* const* systems, const std::size_t* counts, std::size_t n_systems,
                              const double* X, double* Y) {
    if (n_systems == 0) return;
    const Engine& e = *systems[0];
    const std::size_t ni = e.n_inputs(), no = e.n_outputs();
    std::size_t n = 0;
    bool one = true, shared = true;
    for (std::size_t s = 0; s < n_systems; ++s) {
        n += counts[s];
        one = one && systems[s] == &e;
        shared = shared && systems[s]->shares_rules(e);
    }
    if (one) return e.evaluate_many(X, n, Y);
    if (!shared || !e.lanes_fit(n)) {
        for (std::size_t s = 0, p = 0; s < n_systems; p += counts[s++])
            systems[s]->evaluate_many(X + p * ni, counts[s], Y + p * no);
        return;
    }
    Workspace& ws = local_workspace<Workspace>();
    const std::size_t np = (n + 7) / 8 * 8, nt = e.output_terms_[0].size(), nm = e.n_memberships_;
    ws.lanes.resize(e.n_mu_ * np + nt * np + np);
    double* mu = ws.lanes.data();
    double* levels = mu + e.n_mu_ * np;
    double* xi = levels + nt * np;
    if (e.all_gauss_) {
        bool same = ws.lane_systems.size() == n_systems && ws.lane_c.size() == nm * np;
        for (std::size_t s = 0; same && s < n_systems; ++s)
            same = ws.lane_systems[s] == systems[s] && ws.lane_ids[s] == systems[s]->sets_id_ &&
                   ws.lane_counts[s] == counts[s];
        if (!same) {
            ws.lane_systems.assign(systems, systems + n_systems);
            ws.lane_counts.assign(counts, counts + n_systems);
            ws.lane_ids.resize(n_systems);
            ws.lane_c.resize(nm * np);
            ws.lane_den.resize(nm * np);
            for (std::size_t j = 0; j < nm; ++j) {
                double* c = ws.lane_c.data() + j * np;
                double* den = ws.lane_den.data() + j * np;
                std::size_t p = 0;
                for (std::size_t s = 0; s < n_systems; p += counts[s++]) {
                    std::fill(c + p, c + p + counts[s], systems[s]->gauss_c_[j]);
                    std::fill(den + p, den + p + counts[s], systems[s]->gauss_den_[j]);
                }
                std::fill(c + p, c + np, e.gauss_c_[j]);  // the padding: x = 0 on the first system's sets
                std::fill(den + p, den + np, e.gauss_den_[j]);
            }
            for (std::size_t s = 0; s < n_systems; ++s) ws.lane_ids[s] = systems[s]->sets_id_;
        }
        for (std::size_t i = 0; i < ni; ++i) {
            e.lane_inputs(X, n, np, i, xi);
            const std::size_t b = e.mf_offset_[i], m = e.spec_.inputs[i].mfs.size();
            kernels().gauss_columns(xi, np, ws.lane_c.data() + b * np, ws.lane_den.data() + b * np, m, mu + b * np, np);
        }
    } else {
        for (std::size_t s = 0, p = 0; s < n_systems; p += counts[s++])
            systems[s]->lane_memberships(X + p * ni, counts[s], counts[s], mu + p, np, xi + p);
        e.lane_memberships(X, 0, np - n, mu + n, np, xi + n);
    }
    e.lane_finish(mu, np);
    kernels().levels_lanes(e.lanes_view(mu, np, nullptr, nullptr), levels);
    for (std::size_t s = 0, p = 0; s < n_systems; ++s)
        for (const std::size_t end = p + counts[s]; p < end; ++p)
            systems[s]->grid_aggregate([&](std::size_t j) { return levels[j * np + p]; }, Y + p, ws);
}

Trace Engine::trace(const double* x) const {
    Trace tr;
    Workspace ws;
    std::vector<double> y(n_outputs());
    run(x, y.data(), ws, &tr);
    for (std::size_t i = 0; i < n_inputs(); ++i) {
        const auto b = ws.mu.begin() + static_cast<std::ptrdiff_t>(mf_offset_[i]);
        tr.input_memberships.emplace_back(b, b + static_cast<std::ptrdiff_t>(spec_.inputs[i].mfs.size()));
    }
    tr.firing_strengths = ws.w;
    return tr;
}

}  // namespace fpid::fuzzy
