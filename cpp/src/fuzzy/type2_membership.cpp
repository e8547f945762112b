// The lower MFs of interval type-2 sets (fpid/fuzzy/type2.hpp): their constants and values, and a type-2 spec
// with the same lower MF on every set.
#include <limits>
#include <utility>

#include "type2_lower.hpp"

namespace fpid::fuzzy {

namespace detail {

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

LowerConst lower_const(const MembershipFunction& mf, const LowerMF& lower) {
    const double a = lower.lag.empty() ? 0.0 : lower.lag[0];
    const double b = lower.lag.size() > 1 ? lower.lag[1] : a;
    return {peak(mf), lower.scale, a, b, 1.0 / (1.0 - a), 1.0 / (1.0 - b)};
}

const LowerMF& lower_of(const std::vector<std::vector<LowerMF>>& table, std::size_t v, std::size_t m) {
    static const LowerMF no_footprint{};
    return table.empty() ? no_footprint : table[v][m];
}

}  // namespace detail

double lower_membership(const MembershipFunction& upper, const LowerMF& lower, double x) {
    return detail::lower_value(detail::lower_const(upper, lower), membership(upper, x), x);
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
