// Compilation of a validated interval type-2 spec into a Type2Engine (fpid/fuzzy/type2.hpp): the flat input
// memberships with their lower MFs' constants, the rule tables, and the Mamdani consequent terms tabulated on
// the output sample grid, once for the upper and once for the lower MF.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "../util/errors.hpp"
#include "norms.hpp"
#include "type2_lower.hpp"

namespace fpid::fuzzy {

using fpid::detail::fail;

Type2Engine::Type2Engine(Type2Spec spec, EngineOptions options) : spec_(std::move(spec)), options_(options) {
    validate(spec_);
    if (options_.samples < 2) fail("samples must be >= 2, got " + std::to_string(options_.samples));
    if (options_.no_fire_value && !std::isfinite(*options_.no_fire_value)) fail("no_fire_value must be finite");
    compile_inputs();
    compile_rules();
    compile_outputs();
}

void Type2Engine::compile_inputs() {
    const FisSpec& s = spec_.upper;
    for (std::size_t i = 0; i < s.inputs.size(); ++i) {
        mf_offset_.push_back(n_memberships_);
        n_memberships_ += s.inputs[i].mfs.size();
        for (std::size_t m = 0; m < s.inputs[i].mfs.size(); ++m) {
            const auto& mf = s.inputs[i].mfs[m];
            const bool g = mf.type == MFType::gaussmf;
            gauss_c_.push_back(g ? mf.params[1] : 0.0);
            gauss_den_.push_back(g ? 2.0 * mf.params[0] * mf.params[0] : 0.0);
            const detail::LowerConst c = detail::lower_const(mf, detail::lower_of(spec_.input_lower, i, m));
            peak_.push_back(c.peak);
            scale_.push_back(c.scale);
            lag_lo_.push_back(c.lag_lo);
            lag_hi_.push_back(c.lag_hi);
            inv_lo_.push_back(c.inv_lo);
            inv_hi_.push_back(c.inv_hi);
        }
    }
    all_gauss_ = std::all_of(gauss_den_.begin(), gauss_den_.end(), [](double d) { return d > 0; });
}

void Type2Engine::compile_rules() {
    const FisSpec& s = spec_.upper;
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
    ops_ = operators_of(s);
}

namespace {
// Consequent term (set m of an output, hedge exponent p, NOT when c < 0) on a grid of `samples` points padded
// with zeros to stride: the upper and the lower MF's values appended to up and lo.
void tabulate_term(const MembershipFunction& mf, const LowerMF& lower, int c, double p, const std::vector<double>& grid,
                   std::size_t samples, std::size_t stride, std::vector<double>& up, std::vector<double>& lo) {
    const detail::LowerConst lc = detail::lower_const(mf, lower);
    for (std::size_t k = 0; k < stride; ++k) {
        double u = 0.0, l = 0.0;
        if (k < samples) {
            u = membership(mf, grid[k]);
            l = detail::lower_value(lc, u, grid[k]);
            if (p != 1.0) {
                u = std::pow(u, p);
                l = std::pow(l, p);
            }
            // NOT swaps the bounds: [1 - u, 1 - l].
            if (c < 0) std::tie(u, l) = std::make_pair(1.0 - l, 1.0 - u);
        }
        up.push_back(u);
        lo.push_back(l);
    }
}
}  // namespace

void Type2Engine::compile_outputs() {
    const FisSpec& s = spec_.upper;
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
    // One term per distinct (output, signed set, hedge), its rules grouped.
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
                    tabulate_term(s.outputs[o].mfs[m], detail::lower_of(spec_.output_lower, o, m), c, p, grid_[o],
                                  samples_, stride_, table_up_, table_lo_);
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

}  // namespace fpid::fuzzy
