// Validation of interval type-2 specs (fpid/fuzzy/type2.hpp): the lower MF tables against the upper system, and
// what a type-2 system does not support; the type-reduction methods' names.
#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>
#include <string>

#include "../util/errors.hpp"
#include "type2_lower.hpp"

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

void validate_lower(const LowerMF& l, const MembershipFunction& mf, const std::string& at) {
    if (!(l.scale > 0.0 && l.scale <= 1.0)) fail(at + ": LowerScale must be in (0, 1], got " + num(l.scale));
    if (l.lag.empty() || l.lag.size() > 2)
        fail(at + ": LowerLag must hold one or two values, got " + std::to_string(l.lag.size()));
    if (l.lag.size() == 2 && !detail::two_sided(mf.type))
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

// What the type-1 validation accepts and a type-2 system does not support: Function terms, fuzzylite's hedges,
// and on a Sugeno system NOT or a hedge on a consequent.
void validate_unsupported(const FisSpec& s) {
    for (const auto* vars : {&s.inputs, &s.outputs})
        for (const auto& v : *vars)
            for (const auto& mf : v.mfs)
                if (mf.type == MFType::functionmf)
                    fail("'" + v.name + "': the Function term '" + mf.name + "' is not supported in a type-2 system");
    for (std::size_t o = 0; o < s.outputs.size(); ++o)
        if (s.locked(o)) fail("'" + s.outputs[o].name + "': lock-previous is not supported in a type-2 system");
    if (s.type == FisType::sugeno)
        for (const auto& v : s.outputs)
            for (const auto& mf : v.mfs)
                if (!is_output_term(mf.type))
                    fail("'" + v.name + "': the Tsukamoto term '" + mf.name + "' (" + to_string(mf.type) +
                         ") is not supported in a type-2 system (its Sugeno outputs take constant or linear)");
    for (std::size_t r = 0; r < s.rules.size(); ++r) {
        if (!s.rules[r].expression.empty())
            fail("rules[" + std::to_string(r) + "]: an antecedent expression (a mix of and / or, parentheses, not, a "
                 "variable named twice, or an output) is not supported in a type-2 system");
        for (double h : s.rules[r].antecedent_hedge)
            if (h < 0)
                fail("rules[" + std::to_string(r) + "]: fuzzylite's hedges (extremely, seldom, any) are not supported in "
                     "a type-2 system");
        for (const auto& codes : s.rules[r].degree_hedge)
            if (!codes.empty())
                fail("rules[" + std::to_string(r) + "]: fuzzylite's hedges on a consequent (on the activation degree) "
                     "are not supported in a type-2 system");
    }
    if (s.type == FisType::sugeno)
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
    if (s.defuzz == Defuzz::jfl_cogs)
        fail("defuzz: jfl_cogs (jFuzzyLogic's COGS, each term accumulated) is not supported in a type-2 system");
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
    validate_unsupported(s);
}

}  // namespace fpid::fuzzy
