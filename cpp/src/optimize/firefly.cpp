#include "fpid/optimize/firefly.hpp"

#include "fpid/optimize/driver.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

namespace fpid::opt {

namespace {

using detail::require_option;

// Reorders the n rows of x and f by ascending f, stable (MATLAB's sort is stable, so ties keep their order).
void sort_population(std::vector<double>& x, std::vector<double>& f, std::size_t d, std::vector<std::size_t>& order,
                     std::vector<double>& xs, std::vector<double>& fs) {
    const std::size_t n = f.size();
    order.resize(n);
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return f[a] < f[b]; });
    xs.resize(x.size());
    fs.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        std::copy_n(x.begin() + static_cast<std::ptrdiff_t>(order[i] * d), d,
                    xs.begin() + static_cast<std::ptrdiff_t>(i * d));
        fs[i] = f[order[i]];
    }
    x.swap(xs);
    f.swap(fs);
}

}  // namespace

void validate(const FireflyOptions& o) {
    validate(driver_options(o));
    require_option(std::isfinite(o.alpha) && o.alpha >= 0, "alpha", o.alpha, "finite and >= 0");
    require_option(std::isfinite(o.beta_min) && o.beta_min >= 0, "beta_min", o.beta_min, "finite and >= 0");
    require_option(std::isfinite(o.beta0), "beta0", o.beta0, "finite");
    require_option(std::isfinite(o.gamma) && o.gamma >= 0, "gamma", o.gamma, "finite and >= 0");
    require_option(std::isfinite(o.alpha_decay) && o.alpha_decay > 0, "alpha_decay", o.alpha_decay, "finite and > 0");
}

namespace {

// Yang's move, step 1 (alpha decay) and step 3 (sort) of the firefly header; the driver does the rest.
struct FireflyStrategy {
    static constexpr const char* name = "firefly";
    const FireflyOptions& o;
    const std::vector<double>& lo;
    const std::vector<double>& hi;
    std::vector<double> width, step, xs, fs;
    std::vector<std::size_t> order;
    double decay, alpha;

    FireflyStrategy(const FireflyOptions& options, const std::vector<double>& lo_, const std::vector<double>& hi_)
        : o(options), lo(lo_), hi(hi_), width(lo_.size()), step(lo_.size()),
          decay(std::pow(o.alpha_decay, 1.0 / static_cast<double>(o.generations))), alpha(o.alpha) {
        for (std::size_t k = 0; k < lo.size(); ++k) width[k] = hi[k] - lo[k];
    }
    void init(Uniform&, const std::vector<double>&) {}
    void load(const OptimizerState& s) { alpha = s.alpha; }
    void before_evaluate() { alpha *= decay; }
    void evaluated(const std::vector<double>&, const std::vector<double>&, std::size_t) {}
    void rank(std::vector<double>& x, std::vector<double>& f) { sort_population(x, f, width.size(), order, xs, fs); }
    void save(OptimizerState& s) const { s.alpha = alpha; }

    // Moves the population evaluated (and sorted) in the previous generation, with that generation's alpha.
    void move(Uniform& rand, std::vector<double>& x, const std::vector<double>& f, const std::vector<double>& xo) {
        const std::size_t d = width.size(), n = f.size();
        // Sorted ascending, so f_i > f_j can only hold for j < i. f is the frozen cost of the generation.
        for (std::size_t i = 1; i < n; ++i) {
            double* xi = &x[i * d];
            for (std::size_t j = 0; j < i; ++j) {
                if (!(f[i] > f[j])) continue;
                const double* xj = &x[j * d];
                double r2 = 0.0;
                if (o.normalized_distance) {
                    for (std::size_t k = 0; k < d; ++k) {
                        const double t = (xi[k] - xj[k]) / width[k];
                        r2 += t * t;
                    }
                } else {
                    for (std::size_t k = 0; k < d; ++k) r2 += (xi[k] - xj[k]) * (xi[k] - xj[k]);
                }
                const double rr = std::sqrt(r2);  // Yang: r = sqrt(sum(...)), then exp(-gamma r.^2)
                const double beta = (o.beta0 - o.beta_min) * std::exp(-o.gamma * rr * rr) + o.beta_min;
                const double* xoj = &xo[j * d];
                rand.fill(step.data(), d);
                for (std::size_t k = 0; k < d; ++k)
                    xi[k] = xi[k] * (1.0 - beta) + xoj[k] * beta + alpha * (step[k] - 0.5) * width[k];
            }
        }
        for (std::size_t i = 0; i < n; ++i)
            for (std::size_t k = 0; k < d; ++k) x[i * d + k] = std::clamp(x[i * d + k], lo[k], hi[k]);
    }
};

}  // namespace

Result firefly(const BatchObjective& objective, const std::vector<double>& lo, const std::vector<double>& hi,
               const FireflyOptions& o, const Callback& cb, const OptimizerState* resume) {
    validate_bounds(lo, hi);
    validate(o);
    FireflyStrategy strategy(o, lo, hi);
    return drive(strategy, objective, lo, hi, driver_options(o), cb, resume);
}

}  // namespace fpid::opt
