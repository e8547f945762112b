// Validation of a FisSpec: every message names the offending part of the spec.
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "../util/errors.hpp"
#include "fpid/fuzzy/spec.hpp"
#include "validate.hpp"

namespace fpid::fuzzy {

namespace {

using fpid::detail::fail;
using fpid::detail::LazyText;
using fpid::detail::num;

// An input may have no sets (a Sugeno linear term still reads it, as in MATLAB and fuzzylite), and a Sugeno
// output a single-point range lo = hi (its value is the rules' average; the range gives only the no-fire value).
void validate_variable(const Variable& v, const char* kind, std::size_t i, bool point_range) {
    std::ostringstream os;
    os << kind << "[" << i << "] '" << v.name << "'";
    if (!std::isfinite(v.lo) || !std::isfinite(v.hi) || !(v.lo < v.hi || (point_range && v.lo == v.hi))) {
        std::ostringstream e;
        e << os.str() << ": range must be finite and increasing, got [" << v.lo << ", " << v.hi << "]";
        fail(e.str());
    }
    if (v.mfs.empty() && std::string(kind) == "outputs") fail(os.str() + ": needs at least one membership function");
}


// A hedge is an exponent of an entry that names a set: finite and > 0.
void check_hedges(const std::vector<double>& hedge, const std::vector<int>& index, const std::string& at,
                  const char* kind, bool named) {
    if (hedge.empty()) return;
    if (hedge.size() != index.size())
        fail(at + ": " + kind + " hedges have " + std::to_string(hedge.size()) + " entries, expected " +
             std::to_string(index.size()));
    for (std::size_t k = 0; k < hedge.size(); ++k) {
        const bool fuzzylite = named && (hedge[k] == kHedgeExtremely || hedge[k] == kHedgeSeldom || hedge[k] == kHedgeAny);
        if (!fuzzylite && (!std::isfinite(hedge[k]) || !(hedge[k] > 0)))
            fail(at + ": " + kind + " " + std::to_string(k + 1) + " hedge exponent must be finite and > 0, got " +
                 num(hedge[k]));
        if (hedge[k] != 1.0 && index[k] == 0)
            fail(at + ": " + kind + " " + std::to_string(k + 1) + " has a hedge (exponent " + num(hedge[k]) +
                 ") but no membership function (index 0)");
    }
}

bool hedge_code(double c) {
    return c == kHedgeExtremely || c == kHedgeSeldom || c == kHedgeAny || c == kHedgeNot || (std::isfinite(c) && c > 0);
}

// fuzzylite's consequent hedges: lists of codes on entries that name a set plainly (no NOT, no exponent).
void check_degree_hedges(const Rule& rule, const std::string& at) {
    if (rule.degree_hedge.empty()) return;
    if (rule.degree_hedge.size() != rule.consequent.size())
        fail(at + ": degree hedges have " + std::to_string(rule.degree_hedge.size()) + " lists, expected " +
             std::to_string(rule.consequent.size()) + " (one per output)");
    for (std::size_t o = 0; o < rule.degree_hedge.size(); ++o) {
        const auto& codes = rule.degree_hedge[o];
        if (codes.empty()) continue;
        const std::string where = at + ": output " + std::to_string(o + 1) + " degree hedges";
        if (codes.size() > kMaxDegreeHedges)
            fail(where + ": " + std::to_string(codes.size()) + " codes, more than " + std::to_string(kMaxDegreeHedges));
        if (rule.consequent[o] <= 0)
            fail(where + " need a (non-negated) membership function, got index " + std::to_string(rule.consequent[o]));
        if (!rule.consequent_hedge.empty() && rule.consequent_hedge[o] != 1.0)
            fail(where + " do not combine with a hedge exponent on the same entry (" + num(rule.consequent_hedge[o]) + ")");
        for (double c : codes)
            if (!hedge_code(c))
                fail(where + ": code " + num(c) + " is neither an exponent > 0 nor a fuzzylite hedge code (-1 .. -4)");
    }
}

// An antecedent expression: postfix and well formed, within the size and depth limits, every proposition's
// variable and set in range, its hedges known codes.
void check_expression(const FisSpec& spec, const Rule& rule, const std::string& at) {
    const auto& e = rule.expression;
    if (e.size() > kMaxAntecedentNodes)
        fail(at + ": the antecedent expression has " + std::to_string(e.size()) + " nodes, more than " +
             std::to_string(kMaxAntecedentNodes));
    for (int a : rule.antecedent)
        if (a != 0) fail(at + ": a rule with an antecedent expression has all antecedent indices 0");
    if (!rule.antecedent_hedge.empty()) fail(at + ": a rule with an antecedent expression has no antecedent_hedge");
    std::size_t height = 0;
    for (std::size_t k = 0; k < e.size(); ++k) {
        const AntecedentNode& node = e[k];
        const std::string where = at + ": expression[" + std::to_string(k) + "]";
        switch (node.kind) {
        case AntecedentNode::Kind::proposition: {
            const auto& vars = node.output ? spec.outputs : spec.inputs;
            const char* kind = node.output ? "output" : "input";
            if (node.variable < 0 || static_cast<std::size_t>(node.variable) >= vars.size())
                fail(where + ": " + kind + " index " + std::to_string(node.variable) + " out of range (" +
                     std::to_string(vars.size()) + " " + kind + "s)");
            const auto n = static_cast<int>(vars[static_cast<std::size_t>(node.variable)].mfs.size());
            if (node.term < 1 || node.term > n)
                fail(where + ": " + kind + " " + std::to_string(node.variable + 1) + " set index " +
                     std::to_string(node.term) + " out of range (" + std::to_string(n) + " MFs)");
            if (node.hedges.size() > kMaxDegreeHedges)
                fail(where + ": " + std::to_string(node.hedges.size()) + " hedges, more than " +
                     std::to_string(kMaxDegreeHedges));
            for (double c : node.hedges)
                if (!hedge_code(c))
                    fail(where + ": hedge code " + num(c) + " is neither an exponent > 0 nor a fuzzylite hedge code "
                                 "(-1 .. -4)");
            if (++height > kMaxAntecedentDepth)
                fail(where + ": the expression nests deeper than " + std::to_string(kMaxAntecedentDepth));
            break;
        }
        case AntecedentNode::Kind::not_:
            if (height < 1) fail(where + ": not without an operand");
            break;
        case AntecedentNode::Kind::and_:
        case AntecedentNode::Kind::or_:
            if (height < 2) fail(where + ": and / or without two operands");
            --height;
            break;
        }
        if (!node.hedges.empty() && node.kind != AntecedentNode::Kind::proposition)
            fail(where + ": hedges on an operator (they apply to propositions)");
    }
    if (height != 1)
        fail(at + ": the antecedent expression leaves " + std::to_string(height) + " values, expected 1 (not postfix?)");
    // An unbounded OR can exceed 1, where 1 - x is no longer a degree.
    const auto has = [&](AntecedentNode::Kind k) {
        return std::any_of(e.begin(), e.end(), [k](const AntecedentNode& n) { return n.kind == k; });
    };
    if ((spec.or_method == SNorm::sum || spec.or_method == SNorm::unbounded_sum) && has(AntecedentNode::Kind::or_) &&
        (has(AntecedentNode::Kind::not_) ||
         std::any_of(e.begin(), e.end(), [](const AntecedentNode& n) { return !n.hedges.empty(); })))
        fail(at + ": not and hedges in an expression apply to degrees in [0, 1], which an unbounded or_method ('sum', "
                  "'unbounded_sum') can exceed");
}

}  // namespace

std::string set_where(const char* kind, std::size_t i, std::size_t m, const MembershipFunction& mf) {
    std::ostringstream os;
    os << kind << "[" << i << "].mfs[" << m << "] '" << mf.name << "' (" << to_string(mf.type) << ")";
    return os.str();
}

void check_mf(MFType type, const double* p, std::size_t n, LazyText at, std::size_t n_inputs) {
    // The common case of a search over Gaussian sets, accepted without the general walk below; anything this
    // does not accept goes through it, which names the problem.
    if (type == MFType::gaussmf && n == 2 && std::isfinite(p[1]) && p[0] > 0) {
        const double den = 2.0 * p[0] * p[0];
        if (den >= std::numeric_limits<double>::min() && std::isfinite(den)) return;
    }
    const std::size_t want = mf_param_count(type, n_inputs);
    if (mf_info(type).params == kAnyEven) {
        if (n < 4 || n % 2 != 0)
            fail(at() + ": expected points [x1 mu1 x2 mu2 ...]: an even number >= 4 of parameters, got " +
                 std::to_string(n));
    } else if (n != want) {
        std::ostringstream os;
        os << at() << ": expected " << want << " parameters, got " << n;
        fail(os.str());
    }
    for (std::size_t k = 0; k < n; ++k)
        if (!std::isfinite(p[k])) fail(at() + ": parameter " + std::to_string(k + 1) + " is not finite, got " + num(p[k]));
    check_mf_shape(type, p, n, at);
}

void validate_mf(const MembershipFunction& mf, const std::string& at, std::size_t n_inputs) {
    check_mf(mf.type, mf.params.data(), mf.params.size(), [&] { return at; }, n_inputs);
}

void check_linear_bound(const FisSpec& spec, const double* p, LazyText at) {
    // |c . x + c0| over the input ranges, times the rules a weighted sum may add up: past the double range the
    // output is inf or NaN at inputs the system claims to handle.
    const std::size_t n_in = spec.inputs.size();
    double bound = std::fabs(p[n_in]);
    for (std::size_t i = 0; i < n_in; ++i)
        bound += std::fabs(p[i]) * std::max(std::fabs(spec.inputs[i].lo), std::fabs(spec.inputs[i].hi));
    const double rules = static_cast<double>(std::max<std::size_t>(1, spec.rules.size()));
    if (!(bound <= std::numeric_limits<double>::max() / rules))
        fail(at() + ": the linear term reaches " + num(bound) + " over the input ranges, beyond what " +
             std::to_string(spec.rules.size()) + " rules can add up in double precision (coefficients too large)");
}

double hedge(double mu, double code) {
    if (code > 0) return std::pow(mu, code);
    if (code == kHedgeAny) return 1.0;
    if (code == kHedgeExtremely) return mu <= 0.5 ? 2.0 * mu * mu : 1.0 - 2.0 * (1.0 - mu) * (1.0 - mu);
    if (code == kHedgeNot) return 1.0 - mu;
    return mu <= 0.5 ? std::sqrt(0.5 * mu) : 1.0 - std::sqrt(0.5 * (1.0 - mu));  // kHedgeSeldom
}

const char* to_string(Defuzz d) {
    for (const auto& [name, value] : kDefuzzNames)
        if (value == d) return name;
    return "?";
}

Expression compile_function(const FisSpec& spec, const MembershipFunction& mf, const std::string& at, FunctionReads reads) {
    std::vector<std::string> names{"x"};
    for (const auto& v : spec.inputs) names.push_back(v.name);
    std::vector<std::string> all = names;
    for (const auto& v : spec.outputs) all.push_back(v.name);
    const bool x_only = reads == FunctionReads::x_only;
    Expression e;
    try {
        e = Expression::parse(mf.expression, x_only ? std::vector<std::string>{"x"}
                                             : reads == FunctionReads::outputs ? all : names);
    } catch (const std::invalid_argument& err) {
        std::string msg = err.what();
        // Name the cause when the formula reads a variable this set cannot follow.
        const auto parses = [&](const std::vector<std::string>& with) {
            try {
                Expression::parse(mf.expression, with);
                return true;
            } catch (const std::invalid_argument&) {
                return false;
            }
        };
        if (x_only && parses(all))
            msg += "; a Mamdani output's Function may read x only (fpid tabulates output sets once)";
        else if (reads == FunctionReads::inputs && parses(all))
            msg += "; an input's Function may not read outputs (a Takagi-Sugeno output term's may)";
        fail(at + ": " + msg);
    }
    return e;
}

namespace {

// The system's defuzzification against its type, and the per-output lists (methods, samples, lock-previous).
void validate_output_settings(const FisSpec& spec) {
    const bool sugeno = spec.type == FisType::sugeno;
    const bool sugeno_defuzz = weighted(spec.defuzz);
    if (sugeno != sugeno_defuzz)
        fail(sugeno ? "defuzz: a Sugeno FIS takes wtaver or wtsum (or jfl_cogs)"
                    : "defuzz: a Mamdani FIS takes centroid, bisector, mom, som, lom, fl_bisector, fl_mom, "
                      "fl_som or fl_lom");
    const std::size_t n_out = spec.outputs.size();
    if (!spec.output_defuzz.empty() && spec.output_defuzz.size() != n_out)
        fail("output_defuzz: " + std::to_string(spec.output_defuzz.size()) + " methods for " + std::to_string(n_out) +
             " outputs (give one per output, or none)");
    if (!spec.output_samples.empty() && spec.output_samples.size() != n_out)
        fail("output_samples: " + std::to_string(spec.output_samples.size()) + " counts for " + std::to_string(n_out) +
             " outputs (give one per output, or none)");
    if (!spec.output_lock_previous.empty() && spec.output_lock_previous.size() != n_out)
        fail("output_lock_previous: " + std::to_string(spec.output_lock_previous.size()) + " flags for " +
             std::to_string(n_out) + " outputs (give one per output, or none)");
    for (std::size_t o = 0; o < n_out; ++o) {
        const std::string at = "outputs[" + std::to_string(o) + "] '" + spec.outputs[o].name + "'";
        const Defuzz d = spec.defuzz_of(o);
        if (sugeno && !weighted(d))
            fail(at + ": defuzz " + to_string(d) + " in a Sugeno FIS, whose outputs take wtaver or wtsum (or jfl_cogs)");
        const int n = spec.output_samples.empty() ? 0 : spec.output_samples[o];
        if (n != 0 && weighted(d))
            fail(at + ": samples " + std::to_string(n) + " on a " + to_string(d) + " output, which samples nothing");
        if (n != 0 && n < 2) fail(at + ": samples must be >= 2 (or 0: the engine's), got " + std::to_string(n));
    }
}

// Each input and its sets (no Sugeno output terms; a Function reads inputs only).
void validate_inputs(const FisSpec& spec) {
    const std::size_t n_in = spec.inputs.size();
    for (std::size_t i = 0; i < n_in; ++i) {
        const auto& v = spec.inputs[i];
        validate_variable(v, "inputs", i, false);
        for (std::size_t m = 0; m < v.mfs.size(); ++m) {
            const auto& mf = v.mfs[m];
            if (is_output_term(mf.type))
                fail(set_where("inputs", i, m, mf) + ": constant and linear are output terms of a Sugeno FIS");
            validate_mf(mf, set_where("inputs", i, m, mf), n_in);
            if (mf.type == MFType::functionmf)
                compile_function(spec, mf, set_where("inputs", i, m, mf), FunctionReads::inputs);
        }
    }
}

// Each output and its sets: Mamdani sets, Takagi-Sugeno terms or Tsukamoto sets, never mixed in one output.
void validate_output_sets(const FisSpec& spec) {
    const bool sugeno = spec.type == FisType::sugeno;
    const std::size_t n_in = spec.inputs.size();
    for (std::size_t o = 0; o < spec.outputs.size(); ++o) {
        const auto& v = spec.outputs[o];
        const bool ts = weighted(spec.defuzz_of(o));  // a Takagi-Sugeno output (all of a Sugeno system's)
        validate_variable(v, "outputs", o, ts);
        for (std::size_t m = 0; m < v.mfs.size(); ++m) {
            const auto& mf = v.mfs[m];
            const bool term = is_output_term(mf.type) || (ts && mf.type == MFType::functionmf);
            const bool tsukamoto = ts && !term && tsukamoto_term(mf);
            if (ts && !term && !tsukamoto)
                fail(set_where("outputs", o, m, mf) + ": a Sugeno output takes constant or linear (or a functionmf), "
                     "or fuzzylite's Tsukamoto sets (smf, zmf, sigmf, concavemf, a two-point pwlmf ramp from 0 to 1)");
            // fuzzylite infers Takagi-Sugeno or Tsukamoto from an output's first term and evaluates all its terms so
            // (validate_variable: an output has terms).
            const MembershipFunction& first = v.mfs[0];
            if (ts && tsukamoto != (!is_output_term(first.type) && first.type != MFType::functionmf))
                fail(set_where("outputs", o, m, mf) + (tsukamoto ? ": a Tsukamoto set" : ": a Takagi-Sugeno term") +
                     " beside " + set_where("outputs", o, 0, first) + "; an output's terms are all "
                     "Takagi-Sugeno terms (constant, linear, functionmf) or all Tsukamoto sets");
            if (mf.type == MFType::functionmf)
                compile_function(spec, mf, set_where("outputs", o, m, mf),
                                 ts ? FunctionReads::outputs : FunctionReads::x_only);
            if (spec.defuzz_of(o) == Defuzz::jfl_cogs && !is_output_term(mf.type))
                fail(set_where("outputs", o, m, mf) + ": jfl_cogs (jFuzzyLogic's COGS) takes constant and linear terms");
            if (!ts && term)
                fail(set_where("outputs", o, m, mf) + (sugeno ? ": constant and linear need a Sugeno FIS"
                                                              : ": constant and linear need a Sugeno FIS, or an output "
                                                                "of defuzz wtaver or wtsum"));
            validate_mf(mf, set_where("outputs", o, m, mf), n_in);
            if (mf.type == MFType::linear)
                check_linear_bound(spec, mf.params.data(), [&] { return set_where("outputs", o, m, mf); });
        }
    }
}

// Rule r's indices, weight, hedges and expression; returns whether it ORs two or more propositions.
bool validate_rule(const FisSpec& spec, std::size_t r) {
    const auto& rule = spec.rules[r];
    const std::size_t n_in = spec.inputs.size();
    const bool unbounded_or = spec.or_method == SNorm::sum || spec.or_method == SNorm::unbounded_sum;
    const std::string at = "rules[" + std::to_string(r) + "]";
    if (rule.antecedent.size() != n_in)
        fail(at + ": antecedent has " + std::to_string(rule.antecedent.size()) + " entries, expected " +
             std::to_string(n_in));
    if (rule.consequent.size() != spec.outputs.size())
        fail(at + ": consequent has " + std::to_string(rule.consequent.size()) + " entries, expected " +
             std::to_string(spec.outputs.size()));
    bool any = false;
    for (std::size_t i = 0; i < n_in; ++i) {
        const int a = rule.antecedent[i];
        const int n = static_cast<int>(spec.inputs[i].mfs.size());
        if (a > n || a < -n)
            fail(at + ": input " + std::to_string(i + 1) + " index " + std::to_string(a) + " out of range (" +
                 std::to_string(n) + " MFs)");
        any = any || a != 0;
    }
    if (!rule.expression.empty()) check_expression(spec, rule, at);
    else if (!any) fail(at + ": uses no input");
    for (std::size_t o = 0; o < spec.outputs.size(); ++o) {
        const int c = rule.consequent[o];
        const int n = static_cast<int>(spec.outputs[o].mfs.size());
        if (c > n || c < -n)
            fail(at + ": output " + std::to_string(o + 1) + " index " + std::to_string(c) + " out of range (" +
                 std::to_string(n) + " MFs)");
    }
    if (!std::isfinite(rule.weight) || rule.weight < 0 || rule.weight > 1)
        fail(at + ": weight must be in [0, 1], got " + num(rule.weight));
    check_hedges(rule.antecedent_hedge, rule.antecedent, at, "input", true);
    check_hedges(rule.consequent_hedge, rule.consequent, at, "output", false);
    check_degree_hedges(rule, at);
    const bool wide_or =
        rule.expression.empty()
            ? rule.connective == Connective::or_ &&
                  std::count_if(rule.antecedent.begin(), rule.antecedent.end(), [](int a) { return a != 0; }) > 1
            : std::any_of(rule.expression.begin(), rule.expression.end(),
                          [](const AntecedentNode& n) { return n.kind == AntecedentNode::Kind::or_; });
    // NOT on a Sugeno consequent weighs the rule 1 - w, which is negative above w = 1.
    bool negated_ts = false;
    for (std::size_t o = 0; o < rule.consequent.size(); ++o)
        negated_ts = negated_ts || (rule.consequent[o] < 0 && weighted(spec.defuzz_of(o)));
    if (unbounded_or && wide_or && negated_ts)
        fail(at + ": NOT on a Sugeno consequent weighs the rule 1 - w, defined for w <= 1; this OR rule can fire "
                  "above 1 under an unbounded or_method ('sum', 'unbounded_sum')");
    return wide_or;
}

}  // namespace

void validate(const FisSpec& spec) {
    const bool sugeno = spec.type == FisType::sugeno;
    if (spec.inputs.empty()) fail("inputs: a FIS needs at least one input");
    if (spec.outputs.empty()) fail("outputs: a FIS needs at least one output");
    validate_output_settings(spec);
    validate_inputs(spec);
    validate_output_sets(spec);
    bool used_or = false;
    const bool unbounded_or = spec.or_method == SNorm::sum || spec.or_method == SNorm::unbounded_sum;
    for (std::size_t r = 0; r < spec.rules.size(); ++r) used_or = validate_rule(spec, r) || used_or;
    // An unbounded OR fires a rule up to the number of its inputs; Einstein's and Hamacher's formulas, and the
    // bounded ones, are defined on [0, 1] only (Einstein's denominator reaches 0 at a = 2, b = 0), so such a
    // strength may only be clipped, by min, before it meets the output sets.
    if (!sugeno && unbounded_or && used_or && spec.imp_method != TNorm::min)
        fail("imp_method: a Mamdani FIS whose OR rules use an unbounded or_method ('sum', 'unbounded_sum') takes "
             "imp_method 'min', so that implicated sets stay in [0, 1]");
}

}  // namespace fpid::fuzzy
