#include "fpid/fuzzy.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "errors.hpp"
#include "fpid/parallel.hpp"
#include "simd.hpp"

namespace fpid::fuzzy {

namespace {



struct MFName {
    MFType type;
    const char* name;
};
constexpr MFName kMFNames[] = {
    {MFType::gaussmf, "gaussmf"}, {MFType::gauss2mf, "gauss2mf"}, {MFType::trimf, "trimf"},
    {MFType::trapmf, "trapmf"},   {MFType::gbellmf, "gbellmf"},   {MFType::sigmf, "sigmf"},
    {MFType::dsigmf, "dsigmf"},   {MFType::psigmf, "psigmf"},     {MFType::smf, "smf"},
    {MFType::zmf, "zmf"},         {MFType::pimf, "pimf"},         {MFType::constant, "constant"},
    {MFType::linear, "linear"},
};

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

std::string where(const char* kind, std::size_t i, std::size_t m, const MembershipFunction& mf) {
    std::ostringstream os;
    os << kind << "[" << i << "].mfs[" << m << "] '" << mf.name << "' (" << to_string(mf.type) << ")";
    return os.str();
}

using detail::fail;
using detail::num;

std::string nums(const std::vector<double>& p) {
    std::string s = "[";
    for (std::size_t k = 0; k < p.size(); ++k) s += (k ? ", " : "") + num(p[k]);
    return s + "]";
}

}  // namespace

namespace {

// gauss() divides by 2 sigma^2: if that underflows to 0 (sigma < ~1.05e-154) the centre is 0/0 = NaN, if it
// overflows (sigma > ~9.48e153) far points are inf/inf = NaN. Both are refused, naming the parameter.
void check_sigma(const std::string& at, const char* name, double sigma) {
    if (!(sigma > 0)) fail(at + ": " + name + " must be > 0, got " + num(sigma));
    const double den = 2.0 * sigma * sigma;
    if (!(den >= std::numeric_limits<double>::min()) || !std::isfinite(den))
        fail(at + ": " + name + " = " + num(sigma) + " is out of range: 2 " + name +
             "^2 must be a normal finite double (" + name + " in [1.06e-154, 9.48e153])");
}

}  // namespace

void validate_mf(const MembershipFunction& mf, const std::string& at, std::size_t n_inputs) {
    const auto& p = mf.params;
    const std::size_t want = mf_param_count(mf.type, n_inputs);
    if (p.size() != want) {
        std::ostringstream os;
        os << at << ": expected " << want << " parameters, got " << p.size();
        fail(os.str());
    }
    for (std::size_t k = 0; k < p.size(); ++k)
        if (!std::isfinite(p[k])) fail(at + ": parameter " + std::to_string(k + 1) + " is not finite, got " + num(p[k]));
    switch (mf.type) {
        case MFType::gaussmf:
            check_sigma(at, "sigma", p[0]);
            break;
        case MFType::gauss2mf:
            if (!(p[0] > 0) || !(p[2] > 0)) fail(at + ": sigma1 and sigma2 must be > 0, got " + nums(p));
            check_sigma(at, "sigma1", p[0]);
            check_sigma(at, "sigma2", p[2]);
            break;
        case MFType::trimf:
            if (!(p[0] <= p[1] && p[1] <= p[2])) fail(at + ": parameters must satisfy a <= b <= c, got " + nums(p));
            break;
        case MFType::trapmf:
        case MFType::pimf:
            if (!(p[0] <= p[1] && p[1] <= p[2] && p[2] <= p[3]))
                fail(at + ": parameters must satisfy a <= b <= c <= d, got " + nums(p));
            break;
        case MFType::gbellmf:
            if (p[0] == 0) fail(at + ": width a must be non-zero");
            break;
        default:
            break;
    }
}

namespace {

void validate_variable(const Variable& v, const char* kind, std::size_t i) {
    std::ostringstream os;
    os << kind << "[" << i << "] '" << v.name << "'";
    if (!std::isfinite(v.lo) || !std::isfinite(v.hi) || !(v.lo < v.hi)) {
        std::ostringstream e;
        e << os.str() << ": range must be finite and increasing, got [" << v.lo << ", " << v.hi << "]";
        fail(e.str());
    }
    if (v.mfs.empty()) fail(os.str() + ": needs at least one membership function");
}

}  // namespace

const char* to_string(MFType t) {
    for (const auto& e : kMFNames)
        if (e.type == t) return e.name;
    return "?";
}

std::optional<MFType> mf_type_from_string(const std::string& name) {
    for (const auto& e : kMFNames)
        if (name == e.name) return e.type;
    return std::nullopt;
}

std::size_t mf_param_count(MFType t, std::size_t n_inputs) {
    switch (t) {
        case MFType::gaussmf:
        case MFType::sigmf:
        case MFType::smf:
        case MFType::zmf:
            return 2;
        case MFType::trimf:
        case MFType::gbellmf:
            return 3;
        case MFType::gauss2mf:
        case MFType::trapmf:
        case MFType::dsigmf:
        case MFType::psigmf:
        case MFType::pimf:
            return 4;
        case MFType::constant:
            return 1;
        case MFType::linear:
            return n_inputs + 1;
    }
    return 0;
}

double membership(const MembershipFunction& mf, double x) {
    const auto& p = mf.params;
    switch (mf.type) {
        case MFType::gaussmf:
            return gauss(x, p[0], p[1]);
        case MFType::gauss2mf: {
            const double left = x <= p[1] ? gauss(x, p[0], p[1]) : 1.0;
            const double right = x >= p[3] ? gauss(x, p[2], p[3]) : 1.0;
            return left * right;
        }
        case MFType::trimf: {
            const double a = p[0], b = p[1], c = p[2];
            if (x == b) return 1.0;  // checked first: MATLAB's centre assignment wins over the shoulders
            if (x <= a || x >= c) return 0.0;
            if (x < b) return (x - a) / (b - a);
            return (c - x) / (c - b);
        }
        case MFType::trapmf: {
            const double a = p[0], b = p[1], c = p[2], d = p[3];
            double y1 = 1.0, y2 = 1.0;
            if (x < a) y1 = 0.0;
            else if (x < b) y1 = (x - a) / (b - a);
            if (x > d) y2 = 0.0;
            else if (x > c) y2 = (d - x) / (d - c);
            return std::min(y1, y2);
        }
        case MFType::gbellmf:
            return 1.0 / (1.0 + std::pow(std::fabs((x - p[2]) / p[0]), 2.0 * p[1]));
        case MFType::sigmf:
            return sigmoid(x, p[0], p[1]);
        case MFType::dsigmf:
            return std::fabs(sigmoid(x, p[0], p[1]) - sigmoid(x, p[2], p[3]));
        case MFType::psigmf:
            return sigmoid(x, p[0], p[1]) * sigmoid(x, p[2], p[3]);
        case MFType::smf:
            return smf(x, p[0], p[1]);
        case MFType::zmf:
            return zmf(x, p[0], p[1]);
        case MFType::pimf:
            return smf(x, p[0], p[1]) * zmf(x, p[2], p[3]);
        case MFType::constant:
        case MFType::linear:
            break;
    }
    throw std::invalid_argument(std::string("membership: ") + to_string(mf.type) + " is a Sugeno output term");
}

void validate(const FisSpec& spec) {
    const bool sugeno = spec.type == FisType::sugeno;
    if (spec.inputs.empty()) fail("inputs: a FIS needs at least one input");
    if (spec.outputs.empty()) fail("outputs: a FIS needs at least one output");
    const bool sugeno_defuzz = spec.defuzz == Defuzz::wtaver || spec.defuzz == Defuzz::wtsum;
    if (sugeno != sugeno_defuzz)
        fail(sugeno ? "defuzz: a Sugeno FIS takes wtaver or wtsum"
                    : "defuzz: a Mamdani FIS takes centroid, bisector, mom, som or lom");
    const std::size_t n_in = spec.inputs.size();
    for (std::size_t i = 0; i < n_in; ++i) {
        const auto& v = spec.inputs[i];
        validate_variable(v, "inputs", i);
        for (std::size_t m = 0; m < v.mfs.size(); ++m) {
            const auto& mf = v.mfs[m];
            if (mf.type == MFType::constant || mf.type == MFType::linear)
                fail(where("inputs", i, m, mf) + ": constant and linear are output terms of a Sugeno FIS");
            validate_mf(mf, where("inputs", i, m, mf), n_in);
        }
    }
    for (std::size_t o = 0; o < spec.outputs.size(); ++o) {
        const auto& v = spec.outputs[o];
        validate_variable(v, "outputs", o);
        for (std::size_t m = 0; m < v.mfs.size(); ++m) {
            const auto& mf = v.mfs[m];
            const bool term = mf.type == MFType::constant || mf.type == MFType::linear;
            if (sugeno && !term) fail(where("outputs", o, m, mf) + ": a Sugeno output takes constant or linear");
            if (!sugeno && term) fail(where("outputs", o, m, mf) + ": constant and linear need a Sugeno FIS");
            validate_mf(mf, where("outputs", o, m, mf), n_in);
        }
    }
    for (std::size_t r = 0; r < spec.rules.size(); ++r) {
        const auto& rule = spec.rules[r];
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
        if (!any) fail(at + ": uses no input");
        for (std::size_t o = 0; o < spec.outputs.size(); ++o) {
            const int c = rule.consequent[o];
            const int n = static_cast<int>(spec.outputs[o].mfs.size());
            if (c > n || c < -n)
                fail(at + ": output " + std::to_string(o + 1) + " index " + std::to_string(c) + " out of range (" +
                     std::to_string(n) + " MFs)");
            if (sugeno && c < 0) fail(at + ": a Sugeno rule cannot negate its consequent");
        }
        if (!std::isfinite(rule.weight) || rule.weight < 0 || rule.weight > 1)
            fail(at + ": weight must be in [0, 1], got " + num(rule.weight));
    }
}

struct Engine::Workspace {
    std::vector<double> mu, w, agg, active_level;
    std::vector<const double*> active_table;
};

Engine::Engine(FisSpec spec, EngineOptions options) : spec_(std::move(spec)), options_(options) {
    validate(spec_);
    if (options_.samples < 2) fail("samples must be >= 2, got " + std::to_string(options_.samples));
    if (options_.no_fire_value && !std::isfinite(*options_.no_fire_value)) fail("no_fire_value must be finite");
    samples_ = static_cast<std::size_t>(options_.samples);
    stride_ = (samples_ + 7) / 8 * 8;

    for (const auto& v : spec_.inputs) {
        mf_offset_.push_back(n_memberships_);
        n_memberships_ += v.mfs.size();
    }
    const std::size_t n_out = spec_.outputs.size();
    for (const auto& v : spec_.inputs)
        for (const auto& mf : v.mfs) {
            const bool g = mf.type == MFType::gaussmf;
            gauss_c_.push_back(g ? mf.params[1] : 0.0);
            gauss_den_.push_back(g ? 2.0 * mf.params[0] * mf.params[0] : 0.0);
        }
    all_gauss_ = std::all_of(gauss_den_.begin(), gauss_den_.end(), [](double d) { return d > 0; });
    for (const auto& rule : spec_.rules) {
        std::size_t used = 0;
        for (int a : rule.antecedent) {
            used += a != 0;
            any_not_ = any_not_ || a < 0;
        }
        arity_ = std::max(arity_, used);
    }
    const int n_base = static_cast<int>(n_memberships_);
    const int one = any_not_ ? 2 * n_base : n_base, zero = one + 1;
    n_mu_ = static_cast<std::size_t>(zero) + 1;
    for (std::size_t r = 0; r < spec_.rules.size(); ++r) {
        const Rule& rule = spec_.rules[r];
        std::size_t used = 0;
        for (std::size_t i = 0; i < rule.antecedent.size(); ++i) {
            const int a = rule.antecedent[i];
            if (a == 0) continue;
            const int flat = static_cast<int>(mf_offset_[i]) + std::abs(a) - 1;
            rule_idx_.push_back(a > 0 ? flat : flat + n_base);
            ++used;
        }
        const bool is_or = rule.connective == Connective::or_;
        for (; used < arity_; ++used) rule_idx_.push_back(is_or ? zero : one);
        (is_or ? or_rules_ : and_rules_).push_back(r);
        rule_weight_.push_back(rule.weight);
    }
    all_and_ = or_rules_.empty();

    if (spec_.type == FisType::mamdani) {
        for (const auto& v : spec_.outputs) {
            std::vector<double> g(stride_, 0.0);
            const double span = v.hi - v.lo;
            const bool lin = options_.sampling == Sampling::linspace;
            const double den = static_cast<double>(lin ? samples_ - 1 : samples_);
            // MATLAB's lo + span k / den overflows when span k does (ranges near 1e308); a convex mix does not.
            const bool wide = !std::isfinite(span * den);
            for (std::size_t k = 0; k < samples_; ++k) {
                const double num = static_cast<double>(k) + (lin ? 0.0 : 0.5);
                if (lin && k + 1 == samples_) g[k] = v.hi;
                else if (wide) g[k] = v.lo * (1.0 - num / den) + v.hi * (num / den);
                else g[k] = v.lo + span * num / den;
            }
            grid_.push_back(std::move(g));
        }
    }
    std::vector<std::vector<int>> term_of(n_out);
    output_rules_.resize(n_out);
    output_terms_.resize(n_out);
    for (std::size_t o = 0; o < n_out; ++o) term_of[o].assign(2 * spec_.outputs[o].mfs.size() + 1, -1);
    for (std::size_t r = 0; r < spec_.rules.size(); ++r) {
        for (std::size_t o = 0; o < n_out; ++o) {
            const int c = spec_.rules[r].consequent[o];
            if (c == 0) continue;
            const int n = static_cast<int>(spec_.outputs[o].mfs.size());
            int& id = term_of[o][static_cast<std::size_t>(c + n)];
            if (id < 0) {
                id = static_cast<int>(term_output_.size());
                term_output_.push_back(o);
                output_terms_[o].push_back(id);
                if (spec_.type == FisType::mamdani) {
                    const auto& mf = spec_.outputs[o].mfs[static_cast<std::size_t>(std::abs(c) - 1)];
                    for (std::size_t k = 0; k < stride_; ++k) {
                        const double m = k < samples_ ? membership(mf, grid_[o][k]) : 0.0;
                        term_table_.push_back(k < samples_ && c < 0 ? 1.0 - m : m);
                    }
                }
            }
            output_rules_[o].emplace_back(static_cast<int>(r), id);
        }
    }
    std::vector<std::vector<int>> by_term(term_output_.size());
    for (const auto& rules : output_rules_)
        for (const auto& [r, t] : rules) by_term[static_cast<std::size_t>(t)].push_back(r);
    for (const auto& rules : by_term) {
        term_rule_begin_.push_back(term_rules_.size());
        term_rules_.insert(term_rules_.end(), rules.begin(), rules.end());
    }
    term_rule_begin_.push_back(term_rules_.size());
    grid_path_ = spec_.type == FisType::mamdani && spec_.agg_method == AggMethod::max &&
                 spec_.defuzz == Defuzz::centroid && n_out == 1 && all_and_ && arity_ == 2;
    if (grid_path_)
        for (int r : term_rules_)
            pair_rules_.push_back({rule_idx_[2 * static_cast<std::size_t>(r)],
                                   rule_idx_[2 * static_cast<std::size_t>(r) + 1], rule_weight_[static_cast<std::size_t>(r)]});
}

double Engine::no_fire(std::size_t o) const {
    // 0.5 lo + 0.5 hi equals 0.5 (lo + hi) unless a bound is subnormal, and cannot overflow for [1e308, 1.7e308].
    return options_.no_fire_value ? *options_.no_fire_value : 0.5 * spec_.outputs[o].lo + 0.5 * spec_.outputs[o].hi;
}

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"  // 4-lane kernels run only inside AVX2 functions
namespace {
// The sample loops below are the hot spot of a Mamdani inference; see simd.hpp for how they are compiled.
using simd::lanes;
using simd::load;
using simd::splat;
using simd::v2d;
using simd::v2i;
using simd::v4d;
using simd::v4i;
using simd::vmax;

// Eight lanes of sums reduced in a fixed order.
template <class V>
__attribute__((always_inline)) inline void reduce8(const V* t, const V* s, double& total, double& moment) {
    double tl[8], sl[8];
    std::memcpy(tl, t, sizeof tl);
    std::memcpy(sl, s, sizeof sl);
    total = ((tl[0] + tl[1]) + (tl[2] + tl[3])) + ((tl[4] + tl[5]) + (tl[6] + tl[7]));
    moment = ((sl[0] + sl[1]) + (sl[2] + sl[3])) + ((sl[4] + sl[5]) + (sl[6] + sl[7]));
}

// Sums of a and a * z in eight interleaved lanes, reduced in a fixed order. n is a multiple of 8; padded samples
// hold a = 0 and add nothing.
template <class V>
__attribute__((always_inline)) inline void centroid_sums_impl(const double* a, const double* z, std::size_t n,
                                                             double& total, double& moment) {
    constexpr std::size_t L = lanes<V>::value, B = 8 / L;
    V t[B], s[B];
    for (std::size_t b = 0; b < B; ++b) t[b] = s[b] = splat<V>(0.0);
    for (std::size_t k = 0; k < n; k += 8)
        for (std::size_t b = 0; b < B; ++b) {
            const V x = load<V>(a + k + b * L);
            t[b] += x;
            s[b] += x * load<V>(z + k + b * L);
        }
    reduce8(t, s, total, moment);
}

// a[k] = max_t imp(level_t, table_t[k]) over the active terms, for k < n (a multiple of 8). Eight samples stay in
// registers across all terms, so each is stored once.
template <class V, bool ImpMin>
__attribute__((always_inline)) inline void aggregate_max_impl(double* __restrict a, const double* const* tables,
                                                             const double* levels, std::size_t n_terms, std::size_t n,
                                                             const double* z, double& total, double& moment) {
    constexpr std::size_t L = lanes<V>::value, B = 8 / L;
    V t_sum[B], s_sum[B];
    for (std::size_t b = 0; b < B; ++b) t_sum[b] = s_sum[b] = splat<V>(0.0);
    for (std::size_t k = 0; k < n; k += 8) {
        V acc[B];
        for (std::size_t b = 0; b < B; ++b) acc[b] = splat<V>(0.0);
        for (std::size_t t = 0; t < n_terms; ++t) {
            const V lv = splat<V>(levels[t]);
            for (std::size_t b = 0; b < B; ++b) {
                const V x = load<V>(tables[t] + k + b * L);
                acc[b] = vmax(acc[b], ImpMin ? (x < lv ? x : lv) : x * lv);
            }
        }
        std::memcpy(a + k, acc, sizeof acc);
        // The centroid's sums ride along, in the lane order of centroid_sums_impl, so they are the same bits.
        for (std::size_t b = 0; b < B; ++b) {
            t_sum[b] += acc[b];
            s_sum[b] += acc[b] * load<V>(z + k + b * L);
        }
    }
    reduce8(t_sum, s_sum, total, moment);
}

// out[k] = exp(in[k]) for in[k] <= 0; lanes and the scalar tail round identically.
template <class V, class I>
__attribute__((always_inline)) inline void exp_array_impl(const double* in, double* out, std::size_t n) {
    constexpr std::size_t L = lanes<V>::value;
    std::size_t k = 0;
    for (; k + L <= n; k += L) simd::store(out + k, simd::exp_nonpositive<V, I>(load<V>(in + k)));
    for (; k < n; ++k) out[k] = simd::exp_nonpositive(in[k]);
}

// Aggregation also returns the centroid's two sums of the set it wrote to `a`.
#define FPID_AGG_ARGS                                                                                 \
    double *a, const double *const *tables, const double *levels, std::size_t n_terms, std::size_t n, \
        const double *z, double &total, double &moment
#define FPID_AGG_PASS a, tables, levels, n_terms, n, z, total, moment
struct Kernels {
    void (*aggregate_min)(FPID_AGG_ARGS);
    void (*aggregate_prod)(FPID_AGG_ARGS);
    void (*centroid_sums)(const double*, const double*, std::size_t, double&, double&);
    void (*exp_array)(const double*, double*, std::size_t);
};

template <class V>
struct KernelSet {
    static void agg_min(FPID_AGG_ARGS) { aggregate_max_impl<V, true>(FPID_AGG_PASS); }
    static void agg_prod(FPID_AGG_ARGS) { aggregate_max_impl<V, false>(FPID_AGG_PASS); }
    static void sums(const double* a, const double* z, std::size_t n, double& total, double& moment) {
        centroid_sums_impl<V>(a, z, n, total, moment);
    }
    static void exps(const double* in, double* out, std::size_t n) { exp_array_impl<V, v2i>(in, out, n); }
};

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__)) && !defined(FPID_NO_AVX2)
#define FPID_AVX2 __attribute__((target("avx2")))
FPID_AVX2 void agg_min_avx2(FPID_AGG_ARGS) { aggregate_max_impl<v4d, true>(FPID_AGG_PASS); }
FPID_AVX2 void agg_prod_avx2(FPID_AGG_ARGS) { aggregate_max_impl<v4d, false>(FPID_AGG_PASS); }
FPID_AVX2 void sums_avx2(const double* a, const double* z, std::size_t n, double& total, double& moment) {
    centroid_sums_impl<v4d>(a, z, n, total, moment);
}
FPID_AVX2 void exps_avx2(const double* in, double* out, std::size_t n) { exp_array_impl<v4d, v4i>(in, out, n); }
#endif

const Kernels& kernels() {
    static const Kernels k = [] {
#ifdef FPID_AVX2
        if (__builtin_cpu_supports("avx2")) return Kernels{agg_min_avx2, agg_prod_avx2, sums_avx2, exps_avx2};
#endif
        return Kernels{KernelSet<v2d>::agg_min, KernelSet<v2d>::agg_prod, KernelSet<v2d>::sums, KernelSet<v2d>::exps};
    }();
    return k;
}

}  // namespace
#pragma GCC diagnostic pop

double Engine::defuzzify(std::size_t o, const double* a) const {
    const double* z = grid_[o].data();
    const std::size_t ns = samples_;
    if (spec_.defuzz == Defuzz::centroid) {
        double total, moment;
        kernels().centroid_sums(a, z, stride_, total, moment);
        if (!(total > 0.0)) return no_fire(o);
        if (std::isfinite(moment)) return moment / total;
        // The moment overflowed (range magnitudes near 1e308): redo it on z scaled by 2^-64, which is exact, and
        // scale the mean back; the mean lies inside the range, so it is finite.
        moment = 0.0;
        for (std::size_t k = 0; k < ns; ++k) moment += std::ldexp(z[k], -64) * a[k];
        return std::ldexp(moment / total, 64);
    }
    double total = 0.0;
    for (std::size_t k = 0; k < ns; ++k) total += a[k];
    if (!(total > 0.0)) return no_fire(o);
    if (spec_.defuzz == Defuzz::bisector) {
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
    if (spec_.defuzz == Defuzz::som) return small;
    if (spec_.defuzz == Defuzz::lom) return large;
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

// With clamp_inputs the system sees the clipped value everywhere: memberships and Sugeno linear terms alike.
double Engine::input(const double* x, std::size_t i) const {
    const Variable& v = spec_.inputs[i];
    return options_.clamp_inputs ? std::min(std::max(x[i], v.lo), v.hi) : x[i];
}

void Engine::fuzzify(const double* x, double* mu) const {
    const std::size_t n_in = spec_.inputs.size();
    for (std::size_t i = 0; i < n_in; ++i) {
        const Variable& v = spec_.inputs[i];
        const double xi = input(x, i);
        const std::size_t b = mf_offset_[i], n = v.mfs.size();
        if (all_gauss_) {
            for (std::size_t j = 0; j < n; ++j) {
                const double d = xi - gauss_c_[b + j];
                mu[b + j] = -(d * d) / gauss_den_[b + j];  // exponentiated below, all inputs at once
            }
        } else {
            for (std::size_t j = 0; j < n; ++j) mu[b + j] = membership(v.mfs[j], xi);
        }
    }
    if (all_gauss_) {
        // Whole vectors only: a scalar tail would cost as much as a vector. The padding is overwritten below.
        const std::size_t padded = (n_memberships_ + 3) / 4 * 4;
        std::fill(mu + n_memberships_, mu + padded, 0.0);
        kernels().exp_array(mu, mu, padded);
    }
    if (any_not_)
        for (std::size_t j = 0; j < n_memberships_; ++j) mu[n_memberships_ + j] = 1.0 - mu[j];
    mu[n_mu_ - 2] = 1.0;
    mu[n_mu_ - 1] = 0.0;
}

// The same arithmetic as run() for the grid controller, with rule firing and the strongest-rule levels fused:
// min (or prod) then the weight per rule, max per term, so the result is the same to the bit.
template <bool AndMin>
void Engine::run_grid(const double* x, double* y, Workspace& ws) const {
    ws.mu.resize(std::max(n_mu_, (n_memberships_ + 3) / 4 * 4));
    ws.agg.resize(stride_);
    double* mu = ws.mu.data();
    fuzzify(x, mu);
    const std::vector<int>& terms = output_terms_[0];
    ws.active_level.resize(terms.size());
    ws.active_table.resize(terms.size());
    std::size_t n_active = 0;
    const PairRule* pr = pair_rules_.data();
    for (int t : terms) {
        double l[4] = {0.0, 0.0, 0.0, 0.0};
        std::size_t q = term_rule_begin_[t];
        const std::size_t end = term_rule_begin_[t + 1];
        for (; q + 4 <= end; q += 4)
            for (std::size_t j = 0; j < 4; ++j) {
                const PairRule& p = pr[q + j];
                const double v = and_op<AndMin>(mu[p.a], mu[p.b]) * p.weight;
                l[j] = l[j] < v ? v : l[j];
            }
        for (; q < end; ++q) {
            const double v = and_op<AndMin>(mu[pr[q].a], mu[pr[q].b]) * pr[q].weight;
            l[0] = l[0] < v ? v : l[0];
        }
        const double a01 = l[0] < l[1] ? l[1] : l[0], a23 = l[2] < l[3] ? l[3] : l[2];
        const double lv = a01 < a23 ? a23 : a01;
        if (lv > 0.0) {
            ws.active_level[n_active] = lv;
            ws.active_table[n_active++] = term_table_.data() + static_cast<std::size_t>(t) * stride_;
        }
    }
    double total, moment;
    double* a = ws.agg.data();
    (spec_.imp_method == ImpMethod::min ? kernels().aggregate_min : kernels().aggregate_prod)(
        a, ws.active_table.data(), ws.active_level.data(), n_active, stride_, grid_[0].data(), total, moment);
    y[0] = !(total > 0.0) ? no_fire(0) : std::isfinite(moment) ? moment / total : defuzzify(0, a);
}

void Engine::run(const double* x, double* y, Workspace& ws, Trace* trace) const {
    if (grid_path_ && trace == nullptr) {
        if (spec_.and_method == AndMethod::min) run_grid<true>(x, y, ws);
        else run_grid<false>(x, y, ws);
        return;
    }
    const std::size_t n_in = spec_.inputs.size(), n_out = spec_.outputs.size(), n_rules = rule_weight_.size();
    ws.mu.resize(std::max(n_mu_, (n_memberships_ + 3) / 4 * 4));
    ws.w.resize(n_rules);
    double* mu = ws.mu.data();
    fuzzify(x, mu);
    const bool and_min = spec_.and_method == AndMethod::min, or_max = spec_.or_method == OrMethod::max;
    if (and_min && or_max) fire<true, true>(mu, ws.w.data());
    else if (and_min) fire<true, false>(mu, ws.w.data());
    else if (or_max) fire<false, true>(mu, ws.w.data());
    else fire<false, false>(mu, ws.w.data());
    const double* w = ws.w.data();

    if (spec_.type == FisType::sugeno) {
        for (std::size_t o = 0; o < n_out; ++o) {
            double num = 0.0, den = 0.0;
            for (std::size_t r = 0; r < n_rules; ++r) {
                const int c = spec_.rules[r].consequent[o];
                // A rule that does not fire adds nothing, even when its linear term overflows (0 * inf is NaN).
                if (c == 0 || !(w[r] > 0.0)) continue;
                const MembershipFunction& mf = spec_.outputs[o].mfs[static_cast<std::size_t>(c - 1)];
                double z = mf.params.back();
                if (mf.type == MFType::linear)
                    for (std::size_t i = 0; i < n_in; ++i) z += mf.params[i] * input(x, i);
                num += w[r] * z;
                den += w[r];
            }
            if (!(den > 0.0)) y[o] = no_fire(o);
            else y[o] = spec_.defuzz == Defuzz::wtaver ? num / den : num;
        }
        if (trace) trace->outputs.assign(y, y + n_out);
        return;
    }

    const std::size_t ns = samples_;
    const bool imp_min = spec_.imp_method == ImpMethod::min;
    ws.agg.resize(stride_);
    double* a = ws.agg.data();
    for (std::size_t o = 0; o < n_out; ++o) {
        if (spec_.agg_method == AggMethod::max) {
            // max aggregation with a monotone implication: max_r imp(w_r, mu_t) = imp(max_r w_r, mu_t), exactly,
            // so each consequent term is clipped once, at the strongest rule that concludes it.
            // Accumulated in a register per term: a read-modify-write of level[t] per rule would chain through
            // store forwarding.
            std::size_t n_active = 0;
            ws.active_level.resize(output_terms_[o].size());
            ws.active_table.resize(output_terms_[o].size());
            for (int t : output_terms_[o]) {
                // Four accumulators: max is exact and order-free, and the chains overlap.
                double l[4] = {0.0, 0.0, 0.0, 0.0};
                std::size_t q = term_rule_begin_[t];
                const std::size_t end = term_rule_begin_[t + 1];
                for (; q + 4 <= end; q += 4)
                    for (std::size_t j = 0; j < 4; ++j) {
                        const double v = w[term_rules_[q + j]];
                        l[j] = l[j] < v ? v : l[j];
                    }
                for (; q < end; ++q) l[0] = l[0] < w[term_rules_[q]] ? w[term_rules_[q]] : l[0];
                const double a01 = l[0] < l[1] ? l[1] : l[0], a23 = l[2] < l[3] ? l[3] : l[2];
                const double lv = a01 < a23 ? a23 : a01;
                if (lv > 0.0) {
                    ws.active_level[n_active] = lv;
                    ws.active_table[n_active++] = term_table_.data() + static_cast<std::size_t>(t) * stride_;
                }
            }
            double total, moment;
            (imp_min ? kernels().aggregate_min : kernels().aggregate_prod)(
                a, ws.active_table.data(), ws.active_level.data(), n_active, stride_, grid_[o].data(), total, moment);
            if (spec_.defuzz == Defuzz::centroid) {
                // An overflowing moment (ranges near 1e308) is redone by defuzzify's scaled fallback.
                y[o] = !(total > 0.0) ? no_fire(o) : std::isfinite(moment) ? moment / total : defuzzify(o, a);
                if (trace) {
                    trace->aggregated.emplace_back(a, a + ns);
                    trace->sample_points.emplace_back(grid_[o].begin(), grid_[o].begin() + static_cast<std::ptrdiff_t>(ns));
                }
                continue;
            }
        } else {
            const bool sum = spec_.agg_method == AggMethod::sum;
            std::fill(a, a + stride_, 0.0);
            for (const auto& [r, t] : output_rules_[o]) {
                const double lv = w[r];
                if (!(lv > 0.0)) continue;
                const double* tab = term_table_.data() + static_cast<std::size_t>(t) * stride_;
                for (std::size_t k = 0; k < ns; ++k) {
                    const double v = imp_min ? std::min(lv, tab[k]) : lv * tab[k];
                    a[k] = sum ? a[k] + v : a[k] + v - a[k] * v;
                }
            }
        }
        y[o] = defuzzify(o, a);
        if (trace) {
            trace->aggregated.emplace_back(a, a + ns);
            trace->sample_points.emplace_back(grid_[o].begin(), grid_[o].begin() + static_cast<std::ptrdiff_t>(ns));
        }
    }
    if (trace) trace->outputs.assign(y, y + n_out);
}

namespace {
template <class W>
W& local_workspace() {
    thread_local W ws;
    return ws;
}
}  // namespace

void Engine::evaluate(const double* x, double* y) const { run(x, y, local_workspace<Workspace>(), nullptr); }

double Engine::evaluate1(const double* x) const {
    if (n_outputs() != 1) fail("evaluate1: the FIS has " + std::to_string(n_outputs()) + " outputs");
    double y;
    run(x, &y, local_workspace<Workspace>(), nullptr);
    return y;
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

void Engine::evaluate_batch(const double* X, std::size_t n, double* Y, int threads) const {
    const std::size_t ni = n_inputs(), no = n_outputs();
    parallel_for(n, threads, [&](std::size_t b, std::size_t e) {
        Workspace ws;
        for (std::size_t k = b; k < e; ++k) run(X + k * ni, Y + k * no, ws, nullptr);
    });
}

}  // namespace fpid::fuzzy
