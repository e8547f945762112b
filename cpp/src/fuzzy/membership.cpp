// Membership functions: the degree of membership and the shape checks of each type in FPID_MF_TYPES
// (fpid/fuzzy/membership.hpp), dispatched through one table generated from that list.
#include "fpid/fuzzy/membership.hpp"

#include "fpid/fuzzy/expression.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <stdexcept>

#include "../util/errors.hpp"
#include "simd.hpp"
#include "validate.hpp"

namespace fpid::fuzzy {

namespace {

using fpid::detail::fail;
using fpid::detail::LazyText;
using fpid::detail::num;

// MATLAB's expression exp(-(x - c)^2 / (2 sigma^2)). The engine's vectorised fuzzification computes the same
// argument and the same exp lane by lane, so both agree to the last bit.
inline double gauss(double x, double sigma, double c) {
    const double d = x - c;
    return simd::exp_nonpositive(-(d * d) / (2.0 * sigma * sigma));
}
// a = 0 is MATLAB's constant 0.5; testing it first keeps 0 * inf = NaN out when x - c overflows.
inline double sigmoid(double x, double a, double c) {
    return a == 0 ? 0.5 : 1.0 / (1.0 + std::exp(-a * (x - c)));
}

double smf(double x, double a, double b) {
    if (a >= b) return x >= 0.5 * (a + b) ? 1.0 : 0.0;
    if (x <= a) return 0.0;
    if (x >= b) return 1.0;
    const double m = 0.5 * (a + b);
    if (x <= m) {
        const double t = (x - a) / (b - a);
        return 2.0 * t * t;
    }
    const double t = (b - x) / (b - a);
    return 1.0 - 2.0 * t * t;
}

double zmf(double x, double a, double b) {
    if (a >= b) return x <= 0.5 * (a + b) ? 1.0 : 0.0;
    if (x <= a) return 1.0;
    if (x >= b) return 0.0;
    const double m = 0.5 * (a + b);
    if (x <= m) {
        const double t = (x - a) / (b - a);
        return 1.0 - 2.0 * t * t;
    }
    const double t = (b - x) / (b - a);
    return 2.0 * t * t;
}

// Points are (p[2k], p[2k+1]), validated: x non-decreasing. The slope form is fuzzylite's Op::scale, so both
// engines give the same bits between points.
double pwl(const double* p, std::size_t size, double x) {
    const std::size_t n = size / 2;
    if (x <= p[0]) return p[1];
    if (x >= p[2 * (n - 1)]) return p[2 * n - 1];
    std::size_t k = 1;  // the first point with x_k >= x; exists, since x < x_{n-1}
    while (p[2 * k] < x) ++k;
    if (p[2 * k] == x) return p[2 * k + 1];
    const double x0 = p[2 * k - 2], y0 = p[2 * k - 1], x1 = p[2 * k], y1 = p[2 * k + 1];
    return (y1 - y0) / (x1 - x0) * (x - x0) + y0;
}

// -- each type's degree and its checks (beyond count and finiteness), named after it ---------------------------
// p holds n validated parameters.

double eval_gaussmf(const double* p, std::size_t, double x) { return gauss(x, p[0], p[1]); }
double eval_gauss2mf(const double* p, std::size_t, double x) {
    const double left = x <= p[1] ? gauss(x, p[0], p[1]) : 1.0;
    const double right = x >= p[3] ? gauss(x, p[2], p[3]) : 1.0;
    return left * right;
}
double eval_trimf(const double* p, std::size_t, double x) {
    const double a = p[0], b = p[1], c = p[2];
    if (x == b) return 1.0;  // checked first: MATLAB's centre assignment wins over the shoulders
    if (x <= a || x >= c) return 0.0;
    if (x < b) return (x - a) / (b - a);
    return (c - x) / (c - b);
}
double eval_trapmf(const double* p, std::size_t, double x) {
    const double a = p[0], b = p[1], c = p[2], d = p[3];
    double y1 = 1.0, y2 = 1.0;
    if (x < a) y1 = 0.0;
    else if (x < b) y1 = (x - a) / (b - a);
    if (x > d) y2 = 0.0;
    else if (x > c) y2 = (d - x) / (d - c);
    return std::min(y1, y2);
}
double eval_gbellmf(const double* p, std::size_t, double x) {
    return 1.0 / (1.0 + std::pow(std::fabs((x - p[2]) / p[0]), 2.0 * p[1]));
}
double eval_sigmf(const double* p, std::size_t, double x) { return sigmoid(x, p[0], p[1]); }
double eval_dsigmf(const double* p, std::size_t, double x) {
    return std::fabs(sigmoid(x, p[0], p[1]) - sigmoid(x, p[2], p[3]));
}
double eval_psigmf(const double* p, std::size_t, double x) { return sigmoid(x, p[0], p[1]) * sigmoid(x, p[2], p[3]); }
double eval_smf(const double* p, std::size_t, double x) { return smf(x, p[0], p[1]); }
double eval_zmf(const double* p, std::size_t, double x) { return zmf(x, p[0], p[1]); }
double eval_pimf(const double* p, std::size_t, double x) { return smf(x, p[0], p[1]) * zmf(x, p[2], p[3]); }
double eval_pwlmf(const double* p, std::size_t n, double x) { return pwl(p, n, x); }
// fuzzylite 6's Concave and Cosine, term for term (its comparisons with macheps 0), so both give the same bits.
double eval_concavemf(const double* p, std::size_t, double x) {
    const double i = p[0], e = p[1];
    if (i <= e) return x < e ? (e - i) / (2.0 * e - i - x) : 1.0;
    return x > e ? (i - e) / (i - 2.0 * e + x) : 1.0;
}
double eval_cosinemf(const double* p, std::size_t, double x) {
    const double c = p[0], w = p[1];
    if (x < c - 0.5 * w || x > c + 0.5 * w) return 0.0;
    const double pi = 4.0 * std::atan(1.0);
    return 0.5 * (1.0 + std::cos(2.0 / w * pi * (x - c)));
}
double eval_spikemf(const double* p, std::size_t, double x) { return std::exp(-std::fabs(10.0 / p[1] * (x - p[0]))); }
double eval_binarymf(const double* p, std::size_t, double x) {
    const double s = p[0], d = p[1];
    return (d > s && x >= s) || (d < s && x <= s) ? 1.0 : 0.0;
}
[[noreturn]] double output_term(const char* name) {
    throw std::invalid_argument(std::string("membership: ") + name + " is a Sugeno output term");
}
double eval_constant(const double*, std::size_t, double) { output_term("constant"); }
// membership() evaluates functionmf itself: its formula is not among the parameters.
double eval_functionmf(const double*, std::size_t, double) { return std::numeric_limits<double>::quiet_NaN(); }
double eval_linear(const double*, std::size_t, double) { output_term("linear"); }

std::string nums(const double* p, std::size_t n) {
    std::string s = "[";
    for (std::size_t k = 0; k < n; ++k) s += (k ? ", " : "") + num(p[k]);
    return s + "]";
}

// gauss() divides by 2 sigma^2: if that underflows to 0 (sigma < ~1.05e-154) the centre is 0/0 = NaN, if it
// overflows (sigma > ~9.48e153) far points are inf/inf = NaN. Both are refused, naming the parameter.
void check_sigma(LazyText at, const char* name, double sigma) {
    if (!(sigma > 0)) fail(at() + ": " + name + " must be > 0, got " + num(sigma));
    const double den = 2.0 * sigma * sigma;
    if (!(den >= std::numeric_limits<double>::min()) || !std::isfinite(den))
        fail(at() + ": " + name + " = " + num(sigma) + " is out of range: 2 " + name +
             "^2 must be a normal finite double (" + name + " in [1.06e-154, 9.48e153])");
}
void no_check(const double*, std::size_t, LazyText) {}
void check_gaussmf(const double* p, std::size_t, LazyText at) { check_sigma(at, "sigma", p[0]); }
void check_gauss2mf(const double* p, std::size_t n, LazyText at) {
    if (!(p[0] > 0) || !(p[2] > 0)) fail(at() + ": sigma1 and sigma2 must be > 0, got " + nums(p, n));
    check_sigma(at, "sigma1", p[0]);
    check_sigma(at, "sigma2", p[2]);
}
void check_trimf(const double* p, std::size_t n, LazyText at) {
    if (!(p[0] <= p[1] && p[1] <= p[2])) fail(at() + ": parameters must satisfy a <= b <= c, got " + nums(p, n));
}
void check_trapmf(const double* p, std::size_t n, LazyText at) {
    if (!(p[0] <= p[1] && p[1] <= p[2] && p[2] <= p[3]))
        fail(at() + ": parameters must satisfy a <= b <= c <= d, got " + nums(p, n));
}
void check_gbellmf(const double* p, std::size_t, LazyText at) {
    if (p[0] == 0) fail(at() + ": width a must be non-zero");
}
constexpr auto check_sigmf = no_check, check_dsigmf = no_check, check_psigmf = no_check, check_smf = no_check,
               check_zmf = no_check, check_pimf = check_trapmf, check_constant = no_check, check_linear = no_check;
constexpr auto check_concavemf = no_check;
void check_cosinemf(const double* p, std::size_t, LazyText at) {
    if (!(p[1] > 0)) fail(at() + ": width w must be > 0, got " + num(p[1]));
}
constexpr auto check_binarymf = no_check;
constexpr auto check_functionmf = no_check;  // validate() parses the formula against the inputs' names
void check_spikemf(const double* p, std::size_t, LazyText at) {
    if (p[1] == 0) fail(at() + ": width w must be non-zero");
}
void check_pwlmf(const double* p, std::size_t n, LazyText at) {
    for (std::size_t k = 0; k < n; k += 2) {
        const std::string point = "point " + std::to_string(k / 2 + 1);
        if (k > 0 && !(p[k - 2] <= p[k]))
            fail(at() + ": " + point + ": x must not decrease, got " + num(p[k]) + " after " + num(p[k - 2]));
        if (!(p[k + 1] >= 0 && p[k + 1] <= 1))
            fail(at() + ": " + point + ": membership must be in [0, 1], got " + num(p[k + 1]));
    }
}

struct Kernel {
    double (*eval)(const double*, std::size_t, double);
    void (*check)(const double*, std::size_t, LazyText);
};
constexpr Kernel kKernels[] = {
#define FPID_MF_KERNEL(name, count, term) {eval_##name, check_##name},
    FPID_MF_TYPES(FPID_MF_KERNEL)
#undef FPID_MF_KERNEL
};
static_assert(std::size(kKernels) == std::size(kMFTypes), "one kernel per membership-function type");

}  // namespace

const char* to_string(MFType t) {
    const auto k = static_cast<std::size_t>(t);
    return k < std::size(kMFTypes) ? kMFTypes[k].name : "?";
}

std::optional<MFType> mf_type_from_string(const std::string& name) {
    for (const auto& e : kMFTypes)
        if (name == e.name) return e.type;
    return std::nullopt;
}

std::string mf_type_names() {
    std::string s;
    const std::size_t n = std::size(kMFTypes);
    for (std::size_t k = 0; k < n; ++k) s += (k == 0 ? "" : k + 1 == n ? " or " : ", ") + std::string(kMFTypes[k].name);
    return s;
}

std::size_t mf_param_count(MFType t, std::size_t n_inputs) {
    const int count = mf_info(t).params;
    if (count == kPerInput) return n_inputs + 1;
    return count == kAnyEven ? 0 : static_cast<std::size_t>(count);
}

void check_mf_shape(MFType t, const double* p, std::size_t n, LazyText at) {
    kKernels[static_cast<std::size_t>(t)].check(p, n, at);
}

double membership(const MembershipFunction& mf, double x) {
    if (mf.type == MFType::functionmf) return Expression::parse(mf.expression, {"x"}).evaluate(&x);
    return kKernels[static_cast<std::size_t>(mf.type)].eval(mf.params.data(), mf.params.size(), x);
}

bool tsukamoto_term(const MembershipFunction& mf) {
    switch (mf.type) {
        case MFType::smf:
        case MFType::zmf:
        case MFType::sigmf:
        case MFType::concavemf: return true;
        case MFType::pwlmf: {
            const auto& p = mf.params;
            return p.size() == 4 && p[0] < p[2] && ((p[1] == 0.0 && p[3] == 1.0) || (p[1] == 1.0 && p[3] == 0.0));
        }
        default: return false;
    }
}

double tsukamoto(const MembershipFunction& mf, double w, double lo, double hi) {
    const auto& p = mf.params;
    switch (mf.type) {
        case MFType::pwlmf: {
            const bool up = p[1] == 0.0;  // fuzzylite's Ramp start is where mu = 0
            const double start = up ? p[0] : p[2], end = up ? p[2] : p[0];
            return (end - start) / (1.0 - 0.0) * (w - 0.0) + start;  // Op::scale(w, 0, 1, start, end)
        }
        case MFType::sigmf: {
            const double a = p[0], c = p[1];
            if (w == 1.0) return a >= 0.0 ? hi : lo;
            if (w == 0.0) return a >= 0.0 ? lo : hi;
            return c + (std::log(1.0 / w - 1.0) / -a);
        }
        case MFType::smf:
        case MFType::zmf: {
            const double s = p[0], e = p[1], d = e - s;
            const bool rising = mf.type == MFType::smf;
            const double z1 = s + std::sqrt((rising ? 0.5 * w : -0.5 * (w - 1.0)) * d * d);
            const double z2 = e + std::sqrt((rising ? -0.5 * (w - 1.0) : 0.5 * w) * d * d);
            const double m1 = rising ? smf(z1, s, e) : zmf(z1, s, e), m2 = rising ? smf(z2, s, e) : zmf(z2, s, e);
            return std::fabs(w - m1) < std::fabs(w - m2) ? z1 : z2;
        }
        case MFType::concavemf: return (p[0] - p[1]) / eval_concavemf(p.data(), p.size(), w) + 2.0 * p[1] - p[0];
        default: fail(std::string("tsukamoto: ") + to_string(mf.type) + " '" + mf.name + "' is no Tsukamoto term");
    }
}

}  // namespace fpid::fuzzy
