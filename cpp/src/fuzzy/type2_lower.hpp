// Private: the lower MF of a type-2 set (fpid/fuzzy/type2.hpp), its per-set constants and the one formula that
// the lower_membership function, the compiled output tables and the inference's fuzzification all evaluate.
#pragma once

#include <cstddef>
#include <vector>

#include "fpid/fuzzy/type2.hpp"

namespace fpid::fuzzy::detail {

// Sets with a rising and a falling side, split at their peak (the middle of the core where it is flat), take a
// left and a right lag; the others take one.
bool two_sided(MFType t);
// Where a set's left lag gives way to its right one; +inf for a one-sided set (every x takes the first lag).
double peak(const MembershipFunction& mf);

struct LowerConst {
    double peak, scale, lag_lo, lag_hi, inv_lo, inv_hi;  // inv = 1 / (1 - lag)
};
LowerConst lower_const(const MembershipFunction& mf, const LowerMF& lower);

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

// Entry [v][m] of a spec's input_lower or output_lower; an empty table is scale 1 and lag 0 on every set.
const LowerMF& lower_of(const std::vector<std::vector<LowerMF>>& table, std::size_t v, std::size_t m);

}  // namespace fpid::fuzzy::detail
