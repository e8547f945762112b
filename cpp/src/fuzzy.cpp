#include "fpid/fuzzy.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "fpid/parallel.hpp"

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

inline double gauss(double x, double sigma, double c) {
    const double d = (x - c) / sigma;
    return std::exp(-0.5 * d * d);
}
inline double sigmoid(double x, double a, double c) { return 1.0 / (1.0 + std::exp(-a * (x - c))); }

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

[[noreturn]] void fail(const std::string& msg) { throw std::invalid_argument(msg); }

// Shortest text that reads back as v: std::to_string's fixed 6 decimals would print -1e-9 as "-0.000000".
std::string num(double v) {
    char buf[32];
    const auto res = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, res.ptr);
}

std::string nums(const std::vector<double>& p) {
    std::string s = "[";
    for (std::size_t k = 0; k < p.size(); ++k) s += (k ? ", " : "") + num(p[k]);
    return s + "]";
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
            if (!(p[0] > 0)) fail(at + ": sigma must be > 0, got " + num(p[0]));
            break;
        case MFType::gauss2mf:
            if (!(p[0] > 0) || !(p[2] > 0)) fail(at + ": sigma1 and sigma2 must be > 0, got " + nums(p));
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
    std::vector<double> mu, w, level, agg;
};

Engine::Engine(FisSpec spec, EngineOptions options) : spec_(std::move(spec)), options_(options) {
    validate(spec_);
    if (options_.samples < 2) fail("samples must be >= 2, got " + std::to_string(options_.samples));
    if (options_.no_fire_value && !std::isfinite(*options_.no_fire_value)) fail("no_fire_value must be finite");

    for (const auto& v : spec_.inputs) {
        mf_offset_.push_back(n_memberships_);
        n_memberships_ += v.mfs.size();
    }
    for (const auto& rule : spec_.rules) {
        std::vector<int> in;
        for (std::size_t i = 0; i < rule.antecedent.size(); ++i) {
            const int a = rule.antecedent[i];
            if (a == 0) continue;
            const int flat = static_cast<int>(mf_offset_[i]) + std::abs(a) - 1;
            in.push_back(a > 0 ? flat : ~flat);
        }
        rule_in_.push_back(std::move(in));
    }

    const std::size_t n_out = spec_.outputs.size();
    const std::size_t ns = static_cast<std::size_t>(options_.samples);
    if (spec_.type == FisType::mamdani) {
        for (const auto& v : spec_.outputs) {
            std::vector<double> g(ns);
            const double span = v.hi - v.lo;
            for (std::size_t k = 0; k < ns; ++k)
                g[k] = options_.sampling == Sampling::linspace
                           ? (k + 1 == ns ? v.hi : v.lo + span * static_cast<double>(k) / static_cast<double>(ns - 1))
                           : v.lo + span * (static_cast<double>(k) + 0.5) / static_cast<double>(ns);
            grid_.push_back(std::move(g));
        }
    }
    // One tabulated term per distinct (output, signed MF index) that a rule uses.
    std::vector<std::vector<int>> term_of(n_out);
    for (std::size_t o = 0; o < n_out; ++o) term_of[o].assign(2 * spec_.outputs[o].mfs.size() + 1, -1);
    for (const auto& rule : spec_.rules) {
        std::vector<int> t(n_out, -1);
        for (std::size_t o = 0; o < n_out; ++o) {
            const int c = rule.consequent[o];
            if (c == 0) continue;
            const int n = static_cast<int>(spec_.outputs[o].mfs.size());
            int& id = term_of[o][static_cast<std::size_t>(c + n)];
            if (id < 0) {
                id = static_cast<int>(terms_.size());
                Term term{o, {}};
                if (spec_.type == FisType::mamdani) {
                    const auto& mf = spec_.outputs[o].mfs[static_cast<std::size_t>(std::abs(c) - 1)];
                    term.table.resize(ns);
                    for (std::size_t k = 0; k < ns; ++k) {
                        const double m = membership(mf, grid_[o][k]);
                        term.table[k] = c > 0 ? m : 1.0 - m;
                    }
                }
                terms_.push_back(std::move(term));
            }
            t[o] = id;
        }
        rule_term_.push_back(std::move(t));
    }
    fast_max_ = spec_.agg_method == AggMethod::max;
}

double Engine::no_fire(std::size_t o) const {
    return options_.no_fire_value ? *options_.no_fire_value : 0.5 * (spec_.outputs[o].lo + spec_.outputs[o].hi);
}

double Engine::defuzzify(std::size_t o, const double* a) const {
    const std::vector<double>& z = grid_[o];
    const std::size_t ns = z.size();
    double total = 0.0;
    for (std::size_t k = 0; k < ns; ++k) total += a[k];
    if (!(total > 0.0)) return no_fire(o);
    switch (spec_.defuzz) {
        case Defuzz::centroid: {
            double s = 0.0;
            for (std::size_t k = 0; k < ns; ++k) s += a[k] * z[k];
            return s / total;
        }
        case Defuzz::bisector: {
            double run = 0.0;
            for (std::size_t k = 0; k < ns; ++k) {
                run += a[k];
                if (run >= 0.5 * total) return z[k];
            }
            return z[ns - 1];
        }
        default: {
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
            return sum / static_cast<double>(count);
        }
    }
}

void Engine::run(const double* x, double* y, Workspace& ws, Trace* trace) const {
    const std::size_t n_in = spec_.inputs.size(), n_out = spec_.outputs.size(), n_rules = spec_.rules.size();
    ws.mu.resize(n_memberships_);
    ws.w.resize(n_rules);
    for (std::size_t i = 0; i < n_in; ++i) {
        const Variable& v = spec_.inputs[i];
        double xi = x[i];
        if (options_.clamp_inputs) xi = std::min(std::max(xi, v.lo), v.hi);
        double* mu = ws.mu.data() + mf_offset_[i];
        for (std::size_t m = 0; m < v.mfs.size(); ++m) mu[m] = membership(v.mfs[m], xi);
    }
    const bool use_and_min = spec_.and_method == AndMethod::min, use_or_max = spec_.or_method == OrMethod::max;
    for (std::size_t r = 0; r < n_rules; ++r) {
        const Rule& rule = spec_.rules[r];
        const bool is_and = rule.connective == Connective::and_;
        double s = 0.0;
        bool first = true;
        for (int idx : rule_in_[r]) {
            const double m = idx >= 0 ? ws.mu[static_cast<std::size_t>(idx)] : 1.0 - ws.mu[static_cast<std::size_t>(~idx)];
            if (first) {
                s = m;
                first = false;
            } else if (is_and) {
                s = use_and_min ? std::min(s, m) : s * m;
            } else {
                s = use_or_max ? std::max(s, m) : s + m - s * m;
            }
        }
        ws.w[r] = s * rule.weight;
    }

    if (spec_.type == FisType::sugeno) {
        for (std::size_t o = 0; o < n_out; ++o) {
            double num = 0.0, den = 0.0;
            for (std::size_t r = 0; r < n_rules; ++r) {
                const int c = spec_.rules[r].consequent[o];
                if (c == 0) continue;
                const MembershipFunction& mf = spec_.outputs[o].mfs[static_cast<std::size_t>(c - 1)];
                double z = mf.params.back();
                if (mf.type == MFType::linear)
                    for (std::size_t i = 0; i < n_in; ++i) z += mf.params[i] * x[i];
                num += ws.w[r] * z;
                den += ws.w[r];
            }
            if (!(den > 0.0)) y[o] = no_fire(o);
            else y[o] = spec_.defuzz == Defuzz::wtaver ? num / den : num;
        }
        if (trace) trace->outputs.assign(y, y + n_out);
        return;
    }

    const std::size_t ns = static_cast<std::size_t>(options_.samples);
    const bool imp_min = spec_.imp_method == ImpMethod::min;
    ws.agg.resize(ns);
    if (fast_max_) ws.level.assign(terms_.size(), 0.0);
    for (std::size_t o = 0; o < n_out; ++o) {
        double* a = ws.agg.data();
        std::fill(a, a + ns, 0.0);
        if (fast_max_) {
            // max aggregation and a monotone implication: max_r imp(w_r, mu_t) = imp(max_r w_r, mu_t), exactly.
            for (std::size_t r = 0; r < n_rules; ++r) {
                const int t = rule_term_[r][o];
                if (t >= 0) ws.level[static_cast<std::size_t>(t)] = std::max(ws.level[static_cast<std::size_t>(t)], ws.w[r]);
            }
            for (std::size_t t = 0; t < terms_.size(); ++t) {
                const double lv = ws.level[t];
                if (terms_[t].output != o || !(lv > 0.0)) continue;
                const double* tab = terms_[t].table.data();
                if (imp_min)
                    for (std::size_t k = 0; k < ns; ++k) a[k] = std::max(a[k], std::min(lv, tab[k]));
                else
                    for (std::size_t k = 0; k < ns; ++k) a[k] = std::max(a[k], lv * tab[k]);
            }
        } else {
            const bool sum = spec_.agg_method == AggMethod::sum;
            for (std::size_t r = 0; r < n_rules; ++r) {
                const int t = rule_term_[r][o];
                const double lv = ws.w[r];
                if (t < 0 || !(lv > 0.0)) continue;
                const double* tab = terms_[static_cast<std::size_t>(t)].table.data();
                for (std::size_t k = 0; k < ns; ++k) {
                    const double v = imp_min ? std::min(lv, tab[k]) : lv * tab[k];
                    a[k] = sum ? a[k] + v : a[k] + v - a[k] * v;
                }
            }
        }
        y[o] = defuzzify(o, a);
        if (trace) {
            trace->aggregated.emplace_back(a, a + ns);
            trace->sample_points.push_back(grid_[o]);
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
