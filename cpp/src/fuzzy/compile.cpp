// Compilation of a validated spec into an Engine: flat membership and rule tables, consequent terms tabulated
// on the output sample grid, and the choice of the fused grid-controller path; and the in-place refresh of
// the parts new parameters change.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <map>
#include <set>
#include <string>
#include <tuple>

#include "../util/errors.hpp"
#include "fpid/fuzzy/engine.hpp"
#include "kernels.hpp"
#include "norms.hpp"
#include "validate.hpp"

namespace fpid::fuzzy {

using fpid::detail::fail;

namespace {
std::uint64_t new_id() {
    static std::atomic<std::uint64_t> next{1};
    return next.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

void sample_points(double lo, double hi, std::size_t n, Sampling sampling, double* z) {
    const double span = hi - lo;
    if (sampling == Sampling::stepped) {
        // jFuzzyLogic's running sum; its step overflows with the span (ranges near 1e308), hi/N - lo/N does not.
        const double nd = static_cast<double>(n);
        const double step = std::isfinite(span) ? span / nd : hi / nd - lo / nd;
        double x = lo;
        for (std::size_t k = 0; k < n; ++k, x += step) z[k] = x;
        return;
    }
    const bool lin = sampling == Sampling::linspace;
    const double den = static_cast<double>(lin ? n - 1 : n);
    // MATLAB's lo + span k / den overflows when span k does (ranges near 1e308); a convex mix does not.
    const bool wide = !std::isfinite(span * den);
    for (std::size_t k = 0; k < n; ++k) {
        const double num = static_cast<double>(k) + (lin ? 0.0 : 0.5);
        if (lin && k + 1 == n) z[k] = hi;
        else if (wide) z[k] = lo * (1.0 - num / den) + hi * (num / den);
        else z[k] = lo + span * num / den;
    }
}

Engine::Engine(FisSpec spec, EngineOptions options) : spec_(std::move(spec)), options_(options) {
    validate(spec_);
    if (options_.samples < 2) fail("samples must be >= 2, got " + std::to_string(options_.samples));
    if (options_.no_fire_value && !std::isfinite(*options_.no_fire_value)) fail("no_fire_value must be finite");
    plan_outputs();
    const bool any_sets = std::find(weighted_.begin(), weighted_.end(), 0) != weighted_.end();
    compile_inputs();
    compile_rules();
    reserve_terms(any_sets);
    ops_ = operators_of(spec_);
    compile_functions();
    const std::size_t n_out = spec_.outputs.size();
    degree_hedged_.assign(n_out, 0);
    for (const Rule& rule : spec_.rules)
        for (std::size_t o = 0; o < rule.degree_hedge.size(); ++o)
            if (!rule.degree_hedge[o].empty()) degree_hedged_[o] = 1;
    const bool any_degree_hedge = std::any_of(degree_hedged_.begin(), degree_hedged_.end(), [](char c) { return c; });
    grid_path_ = expression_rules_.empty() && spec_.type == FisType::mamdani && ops_.clip_terms && min_or_prod(spec_.and_method) &&
                 defuzz_[0] == Defuzz::centroid && n_out == 1 && all_and_ && arity_ == 2 && !any_degree_hedge &&
                 !any_function_;
    build_terms();
    refresh_weights();
    rules_id_ = sets_id_ = new_id();
}

// Each output's defuzzification and its samples (none for a weighted one), and the stride of the widest.
void Engine::plan_outputs() {
    samples_ = static_cast<std::size_t>(options_.samples);
    stride_ = (samples_ + 7) / 8 * 8;
    for (std::size_t o = 0; o < spec_.outputs.size(); ++o) {
        const Defuzz d = spec_.defuzz_of(o);
        const int own = spec_.output_samples.empty() ? 0 : spec_.output_samples[o];
        const std::size_t n = weighted(d) ? 0 : own != 0 ? static_cast<std::size_t>(own) : samples_;
        defuzz_.push_back(d);
        weighted_.push_back(weighted(d));
        tsukamoto_.push_back(weighted(d) && tsukamoto_term(spec_.outputs[o].mfs[0]));  // validated: all its terms
        out_samples_.push_back(n);
        out_stride_.push_back((n + 7) / 8 * 8);
        stride_ = std::max(stride_, out_stride_.back());
    }
}

// The flat membership table's layout and the inputs' Gaussian tables.
void Engine::compile_inputs() {
    for (const auto& v : spec_.inputs) {
        mf_offset_.push_back(n_memberships_);
        n_memberships_ += v.mfs.size();
    }
    gauss_c_.assign(n_memberships_, 0.0);
    gauss_den_.assign(n_memberships_, 0.0);
    for (std::size_t i = 0; i < spec_.inputs.size(); ++i) refresh_memberships(i);
    all_gauss_ = std::all_of(gauss_den_.begin(), gauss_den_.end(), [](double d) { return d > 0; });
}

// The rules' flat antecedents: each entry's slot in the membership row (NOT and hedged sets after the plain
// ones, then the neutral 1 and 0 that pad a rule to the widest), and expression rules compiled apart.
void Engine::compile_rules() {
    for (const auto& rule : spec_.rules) {
        std::size_t used = 0;
        for (int a : rule.antecedent) {
            used += a != 0;
            any_not_ = any_not_ || a < 0;
        }
        arity_ = std::max(arity_, used);
    }
    const int n_base = static_cast<int>(n_memberships_);
    hedged_begin_ = any_not_ ? 2 * n_memberships_ : n_memberships_;
    // Hedged sets first, so that the neutral entries follow them: the slot of each rule entry.
    std::map<std::tuple<int, double, bool>, int> hedged_slot;
    std::vector<int> slot;
    for (const Rule& rule : spec_.rules)
        for (std::size_t i = 0; i < rule.antecedent.size(); ++i) {
            const int a = rule.antecedent[i];
            if (a == 0) continue;
            const int flat = static_cast<int>(mf_offset_[i]) + std::abs(a) - 1;
            const double p = rule.antecedent_hedge.empty() ? 1.0 : rule.antecedent_hedge[i];
            if (p == 1.0) {
                slot.push_back(a > 0 ? flat : flat + n_base);
                continue;
            }
            auto [it, fresh] = hedged_slot.try_emplace({flat, p, a < 0}, static_cast<int>(hedged_begin_ + hedged_.size()));
            if (fresh) hedged_.push_back({flat, p, a < 0});
            slot.push_back(it->second);
        }
    const int one = static_cast<int>(hedged_begin_ + hedged_.size()), zero = one + 1;
    n_mu_ = static_cast<std::size_t>(zero) + 1;
    std::size_t next = 0;
    for (std::size_t r = 0; r < spec_.rules.size(); ++r) {
        const Rule& rule = spec_.rules[r];
        std::size_t used = 0;
        for (int a : rule.antecedent) {
            if (a == 0) continue;
            rule_idx_.push_back(slot[next++]);
            ++used;
        }
        const bool is_or = rule.connective == Connective::or_;
        rule_used_.push_back(used);
        for (; used < arity_; ++used) rule_idx_.push_back(is_or ? zero : one);
        if (!rule.expression.empty()) {
            compile_expression(r);
            continue;
        }
        (is_or ? or_rules_ : and_rules_).push_back(r);
    }
    expression_begin_.push_back(expression_steps_.size());
    rule_weight_.resize(spec_.rules.size());
    all_and_ = or_rules_.empty();
}

// The output sample grids, and room for every consequent term new parameters can make: each set of an output,
// once per (NOT, hedge) its rules use.
void Engine::reserve_terms(bool any_sets) {
    const std::size_t n_out = spec_.outputs.size();
    for (std::size_t o = 0; o < spec_.outputs.size(); ++o) {
        std::vector<double> g(weighted_[o] ? 0 : stride_, 0.0);
        sample_points(spec_.outputs[o].lo, spec_.outputs[o].hi, out_samples_[o], options_.sampling, g.data());
        grid_.push_back(std::move(g));
    }
    output_rules_.resize(n_out);
    output_terms_.resize(n_out);
    for (std::size_t o = 0; o < n_out; ++o) {
        std::set<std::pair<bool, double>> forms;
        std::size_t concluding = 0;
        for (const Rule& rule : spec_.rules)
            if (rule.consequent[o] != 0) {
                forms.emplace(rule.consequent[o] < 0, rule.consequent_hedge.empty() ? 1.0 : rule.consequent_hedge[o]);
                ++concluding;
            }
        const std::size_t most = std::min(concluding, forms.size() * spec_.outputs[o].mfs.size());
        output_terms_[o].reserve(most);
        output_rules_[o].reserve(concluding);
        max_terms_ += most;
    }
    term_output_.reserve(max_terms_);
    term_code_.reserve(max_terms_);
    term_power_.reserve(max_terms_);
    term_fill_.reserve(max_terms_);
    term_rule_begin_.reserve(max_terms_ + 1);
    if (any_sets) term_table_.reserve(max_terms_ * stride_);
}

// fuzzylite's Function terms compiled against the variables they may read; whether a formula reads an output
// or an output is locked, which makes the system stateful.
void Engine::compile_functions() {
    const std::size_t n_out = spec_.outputs.size();
    in_program_.resize(n_memberships_);
    for (std::size_t i = 0; i < spec_.inputs.size(); ++i)
        for (std::size_t j = 0; j < spec_.inputs[i].mfs.size(); ++j)
            if (spec_.inputs[i].mfs[j].type == MFType::functionmf) {
                in_program_[mf_offset_[i] + j] = compile_function(spec_, spec_.inputs[i].mfs[j], "", FunctionReads::inputs);
                any_function_ = true;
            }
    out_program_.resize(n_out);
    for (std::size_t o = 0; o < n_out; ++o) {
        out_program_[o].resize(spec_.outputs[o].mfs.size());
        for (std::size_t m = 0; m < spec_.outputs[o].mfs.size(); ++m)
            if (spec_.outputs[o].mfs[m].type == MFType::functionmf) {
                const Expression& f = out_program_[o][m] = compile_function(
                    spec_, spec_.outputs[o].mfs[m], "", weighted_[o] ? FunctionReads::outputs : FunctionReads::x_only);
                any_function_ = true;
                for (std::size_t k = 0; k < n_out; ++k) reads_outputs_ = reads_outputs_ || f.uses(spec_.inputs.size() + 1 + k);
            }
    }
    for (std::size_t o = 0; o < n_out; ++o) any_locked_ = any_locked_ || spec_.locked(o);
}

// A rule's postfix expression as steps; an input proposition reads its set's plain membership, and applies its
// hedges itself (NOT included, as a code), so the flat rules' complement and hedged tables are not needed.
void Engine::compile_expression(std::size_t r) {
    expression_rules_.push_back(r);
    expression_begin_.push_back(expression_steps_.size());
    for (const AntecedentNode& node : spec_.rules[r].expression) {
        ExpressionStep step{node.kind, node.output, 0, 0, expression_hedges_.size(), expression_hedges_.size()};
        if (node.kind == AntecedentNode::Kind::proposition) {
            const auto v = static_cast<std::size_t>(node.variable);
            step.output_index = v;
            step.source = node.output ? node.term : static_cast<int>(mf_offset_[v]) + node.term - 1;
            expression_hedges_.insert(expression_hedges_.end(), node.hedges.begin(), node.hedges.end());
            step.hedge_end = expression_hedges_.size();
        }
        expression_steps_.push_back(step);
    }
}

void Engine::refresh_memberships(std::size_t i) {
    const auto& mfs = spec_.inputs[i].mfs;
    for (std::size_t j = 0; j < mfs.size(); ++j) {
        const MembershipFunction& mf = mfs[j];
        if (mf.type != MFType::gaussmf) continue;
        gauss_c_[mf_offset_[i] + j] = mf.params[1];
        gauss_den_[mf_offset_[i] + j] = 2.0 * mf.params[0] * mf.params[0];
    }
}

// Consequent terms are the distinct (output, signed MF index, hedge) of the rules, numbered in order of first
// use, each tabulated on its output's sample grid; then the rules grouped by term. Linear searches and
// reserved vectors instead of maps: set_parameters calls this per candidate, and it must not allocate.
void Engine::build_terms() {
    const std::size_t n_out = spec_.outputs.size();
    term_output_.clear();
    term_code_.clear();
    term_power_.clear();
    for (std::size_t o = 0; o < n_out; ++o) {
        output_rules_[o].clear();
        output_terms_[o].clear();
    }
    for (std::size_t r = 0; r < spec_.rules.size(); ++r) {
        const Rule& rule = spec_.rules[r];
        for (std::size_t o = 0; o < n_out; ++o) {
            const int c = rule.consequent[o];
            if (c == 0) continue;
            const double p = rule.consequent_hedge.empty() ? 1.0 : rule.consequent_hedge[o];
            const auto& terms = output_terms_[o];
            const auto it = std::find_if(terms.begin(), terms.end(), [&](int t) {
                return term_code_[static_cast<std::size_t>(t)] == c && term_power_[static_cast<std::size_t>(t)] == p;
            });
            int id;
            if (it != terms.end()) {
                id = *it;
            } else {
                id = static_cast<int>(term_output_.size());
                term_output_.push_back(o);
                term_code_.push_back(c);
                term_power_.push_back(p);
                output_terms_[o].push_back(id);
            }
            output_rules_[o].emplace_back(static_cast<int>(r), id);
        }
    }
    const std::size_t n_terms = term_output_.size();
    if (std::find(weighted_.begin(), weighted_.end(), 0) != weighted_.end()) {  // some output has sets
        term_table_.resize(n_terms * stride_);
        for (std::size_t t = 0; t < n_terms; ++t)
            if (!weighted_[term_output_[t]]) tabulate(t);
    }
    // Rules by term, each term's in rule order (a counting sort).
    term_rule_begin_.assign(n_terms + 1, 0);
    for (const auto& rules : output_rules_)
        for (const auto& rt : rules) ++term_rule_begin_[static_cast<std::size_t>(rt.second) + 1];
    for (std::size_t t = 0; t < n_terms; ++t) term_rule_begin_[t + 1] += term_rule_begin_[t];
    term_rules_.resize(term_rule_begin_[n_terms]);
    term_fill_.assign(term_rule_begin_.begin(), term_rule_begin_.end() - 1);
    for (const auto& rules : output_rules_)
        for (const auto& [r, t] : rules) term_rules_[term_fill_[static_cast<std::size_t>(t)]++] = r;
}

// The toolkit's order: the hedge first, then NOT (1 - mu^p). Gaussian sets go through the vector exp, which
// gives the bits membership() gives.
void Engine::tabulate(std::size_t t) {
    const std::size_t o = term_output_[t];
    const int c = term_code_[t];
    const double p = term_power_[t];
    const MembershipFunction& mf = spec_.outputs[o].mfs[static_cast<std::size_t>(std::abs(c) - 1)];
    double* row = term_table_.data() + t * stride_;
    const double* z = grid_[o].data();
    const std::size_t ns = out_samples_[o];
    if (mf.type == MFType::gaussmf) {
        const double sigma = mf.params[0], centre = mf.params[1];
        for (std::size_t k = 0; k < ns; ++k) {
            const double d = z[k] - centre;
            row[k] = -(d * d) / (2.0 * sigma * sigma);
        }
        std::fill(row + ns, row + stride_, 0.0);
        detail::kernels().exp_array(row, row, stride_);
    } else if (mf.type == MFType::functionmf) {
        const Expression& f = out_program_[o][static_cast<std::size_t>(std::abs(c) - 1)];
        for (std::size_t k = 0; k < ns; ++k) row[k] = f.evaluate(z + k);  // x only (validated)
    } else {
        for (std::size_t k = 0; k < ns; ++k) row[k] = membership(mf, z[k]);
    }
    if (p != 1.0)
        for (std::size_t k = 0; k < ns; ++k) row[k] = std::pow(row[k], p);
    if (c < 0)
        for (std::size_t k = 0; k < ns; ++k) row[k] = 1.0 - row[k];
    std::fill(row + ns, row + stride_, 0.0);
}

void Engine::refresh_weights() {
    for (std::size_t r = 0; r < spec_.rules.size(); ++r) rule_weight_[r] = spec_.rules[r].weight;
    if (!grid_path_) return;
    pair_idx_.clear();
    pair_weight_.clear();
    for (int r : term_rules_) {
        const std::size_t q = static_cast<std::size_t>(r);
        pair_idx_.push_back(rule_idx_[2 * q]);
        pair_idx_.push_back(rule_idx_[2 * q + 1]);
        pair_weight_.push_back(rule_weight_[q]);
    }
}

void Engine::set_parameters(const ParameterMap& map, const double* x) {
    map.apply(x, spec_, scratch_);
    for (std::size_t i = 0; i < spec_.inputs.size(); ++i)
        if (map.changes_input(i)) refresh_memberships(i);
    if (map.changes_consequents()) {
        build_terms();
    } else {
        for (std::size_t t = 0; t < term_output_.size(); ++t)
            if (!weighted_[term_output_[t]] && map.changes_output(term_output_[t])) tabulate(t);
    }
    sets_id_ = new_id();
    if (map.changes_consequents() || map.changes_weights()) {
        refresh_weights();
        rules_id_ = sets_id_;
    }
}

double Engine::no_fire(std::size_t o) const {
    // 0.5 lo + 0.5 hi equals 0.5 (lo + hi) unless a bound is subnormal, and cannot overflow for [1e308, 1.7e308].
    return options_.no_fire_value ? *options_.no_fire_value : 0.5 * spec_.outputs[o].lo + 0.5 * spec_.outputs[o].hi;
}

}  // namespace fpid::fuzzy
