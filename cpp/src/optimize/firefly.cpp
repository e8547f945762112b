#include "fpid/optimize/firefly.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

namespace fpid::opt {

namespace {

void require(bool ok, const char* name, double value, const char* what) {
    if (!ok) throw std::invalid_argument(std::string(name) + " must be " + what + ", got " + std::to_string(value));
}

std::size_t saturating_product(std::size_t a, std::size_t b) {
    if (a != 0 && b > std::numeric_limits<std::size_t>::max() / a) return std::numeric_limits<std::size_t>::max();
    return a * b;
}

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
    require(o.n >= 2, "n", static_cast<double>(o.n), "at least 2");
    require(o.generations >= 1, "generations", static_cast<double>(o.generations), "at least 1");
    require(std::isfinite(o.alpha) && o.alpha >= 0, "alpha", o.alpha, "finite and >= 0");
    require(std::isfinite(o.beta_min) && o.beta_min >= 0, "beta_min", o.beta_min, "finite and >= 0");
    require(std::isfinite(o.beta0), "beta0", o.beta0, "finite");
    require(std::isfinite(o.gamma) && o.gamma >= 0, "gamma", o.gamma, "finite and >= 0");
    require(std::isfinite(o.alpha_decay) && o.alpha_decay > 0, "alpha_decay", o.alpha_decay, "finite and > 0");
}

Result firefly(const BatchObjective& objective, const std::vector<double>& lo, const std::vector<double>& hi,
               const FireflyOptions& o, const Callback& cb, const OptimizerState* resume) {
    validate_bounds(lo, hi);
    validate(o);
    if (!objective) throw std::invalid_argument("objective must be callable");
    const std::size_t d = lo.size(), n = o.n;
    const std::size_t full = saturating_product(n, o.generations);
    const std::size_t budget = o.max_evals > 0 ? std::min(o.max_evals, full) : full;
    if (resume) validate_state(*resume, "firefly", n, lo, hi, o.generations, budget);

    std::vector<double> width(d), step(d);
    for (std::size_t k = 0; k < d; ++k) width[k] = hi[k] - lo[k];

    Uniform rand(o.seed);
    std::vector<double> x(n * d), f(n, 0.0), xo, fo, xs, fs;
    std::vector<std::size_t> order;
    detail::Ledger ledger(objective, d, budget);
    Result r;
    const double decay = std::pow(o.alpha_decay, 1.0 / static_cast<double>(o.generations));
    double alpha = o.alpha;

    // The end of the last complete generation, kept up to date without its history (copied only on export).
    OptimizerState last;
    last.algorithm = "firefly";
    last.n = n;
    last.d = d;
    const auto snapshot = [&last, &ledger] {
        OptimizerState s = last;
        ledger.save_history(s);
        return s;
    };
    const auto finish = [&](StopReason reason, std::size_t rows) {
        detail::store_population(x, f, rows, d, r);
        r.reason = reason;
        ledger.finish(r);
        r.state = snapshot();
        return r;
    };

    std::size_t g0 = 0;
    if (resume) {
        last = *resume;
        last.history.clear();
        x = resume->x;
        f = resume->f;
        alpha = resume->alpha;
        rand.set_state(resume->rng_state);
        ledger.load(*resume);
        g0 = resume->generation;
        // A state saved at the very end: the uninterrupted run stopped right there.
        if (g0 == o.generations) return finish(StopReason::generations, n);
        if (ledger.remaining() == 0) return finish(StopReason::max_evals, n);
    } else {
        for (std::size_t i = 0; i < n; ++i)
            for (std::size_t k = 0; k < d; ++k) x[i * d + k] = lo[k] + width[k] * rand();
    }

    for (std::size_t g = g0 + 1; g <= o.generations; ++g) {
        if (g > 1) {
            // Move the population evaluated (and sorted) in generation g - 1, with that generation's alpha.
            xo = x;
            fo = f;
            // Sorted ascending, so f_i > fo_j can only hold for j < i.
            for (std::size_t i = 1; i < n; ++i) {
                double* xi = &x[i * d];
                for (std::size_t j = 0; j < i; ++j) {
                    if (!(f[i] > fo[j])) continue;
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
        alpha *= decay;
        const std::size_t m = std::min(n, ledger.remaining());
        std::size_t done = 0;
        const bool complete = ledger.evaluate(x.data(), m, f.data(), &done);
        if (done < n) {
            // Budget or StopRequest inside this generation: the rows not evaluated now keep the position and
            // cost they had when last evaluated (the frozen copies, same row order).
            if (done > 0) {
                ledger.end_generation();
                if (complete) ledger.ask_callback(cb, snapshot);  // progress report only: the run ends here
            }
            const std::size_t rows = g > 1 ? n : done;
            for (std::size_t i = done; i < rows; ++i) {
                std::copy_n(xo.begin() + static_cast<std::ptrdiff_t>(i * d), d,
                            x.begin() + static_cast<std::ptrdiff_t>(i * d));
                f[i] = fo[i];
            }
            return finish(complete ? StopReason::max_evals : StopReason::objective, rows);
        }

        sort_population(x, f, d, order, xs, fs);
        ledger.end_generation();
        last.generation = g;
        last.rng_state = rand.state();
        last.alpha = alpha;
        last.x = x;
        last.f = f;
        ledger.save(last);
        const bool stop = ledger.ask_callback(cb, snapshot);
        if (g == o.generations) return finish(StopReason::generations, n);
        if (ledger.remaining() == 0) return finish(StopReason::max_evals, n);
        if (stop) return finish(StopReason::callback, n);
    }
    // Not reached: the loop returns at g == generations.
    return finish(StopReason::generations, n);
}

}  // namespace fpid::opt
