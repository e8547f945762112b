#include "fpid/util/libm.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace fpid::libm {

namespace {
template <class F>
Array map1(const In& x, F f) {
    Array out(x.size());
    for (Eigen::Index i = 0; i < x.size(); ++i) out[i] = f(x[i]);
    return out;
}

template <class F>
Array map2(const In& a, const In& b, F f, const char* name) {
    if (a.size() != b.size())
        throw std::invalid_argument(std::string(name) + ": arguments differ in size (" + std::to_string(a.size()) +
                                    " and " + std::to_string(b.size()) + ")");
    Array out(a.size());
    for (Eigen::Index i = 0; i < a.size(); ++i) out[i] = f(a[i], b[i]);
    return out;
}
}  // namespace

// Lambdas, not function pointers: std::sin has overloads, and a lambda keeps each call a plain libm call
// that the compiler cannot swap for a vectorised variant of different rounding (no -ffast-math here).
Array sin(const In& x) { return map1(x, [](double v) { return std::sin(v); }); }
Array cos(const In& x) { return map1(x, [](double v) { return std::cos(v); }); }
Array exp10(const In& x) { return map1(x, [](double v) { return std::pow(10.0, v); }); }
Array log10(const In& x) { return map1(x, [](double v) { return std::log10(v); }); }
Array atan2(const In& y, const In& x) { return map2(y, x, [](double a, double b) { return std::atan2(a, b); }, "atan2"); }
Array hypot(const In& x, const In& y) { return map2(x, y, [](double a, double b) { return std::hypot(a, b); }, "hypot"); }

}  // namespace fpid::libm
