#include "fpid/optimize/objective.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace fpid::opt {

const char* to_string(StopReason r) {
    switch (r) {
        case StopReason::generations: return "maximum number of generations reached";
        case StopReason::max_evals: return "maximum number of evaluations reached";
        case StopReason::callback: return "stopped by callback";
        case StopReason::objective: return "stopped by the objective";
    }
    return "?";
}

void validate_bounds(const std::vector<double>& lo, const std::vector<double>& hi) {
    if (lo.empty()) throw std::invalid_argument("bounds must have at least one dimension");
    if (lo.size() != hi.size())
        throw std::invalid_argument("bounds: lower has " + std::to_string(lo.size()) + " entries, upper has " +
                                    std::to_string(hi.size()));
    for (std::size_t k = 0; k < lo.size(); ++k) {
        if (!std::isfinite(lo[k]) || !std::isfinite(hi[k]) || !(lo[k] < hi[k]))
            throw std::invalid_argument("bounds[" + std::to_string(k) + "] = (" + std::to_string(lo[k]) + ", " +
                                        std::to_string(hi[k]) + ") must be finite with lower < upper");
        // The moves scale by hi - lo: a width beyond the double range would send every point to +-inf.
        if (!std::isfinite(hi[k] - lo[k]))
            throw std::invalid_argument("bounds[" + std::to_string(k) + "]: the width upper - lower overflows the "
                                        "double range; scale the parameter");
    }
}

namespace {

[[noreturn]] void bad_state(const std::string& what) { throw std::invalid_argument("resume state: " + what); }

void check_size(const std::vector<double>& v, std::size_t want, const char* name) {
    if (v.size() != want)
        bad_state(std::string(name) + " has " + std::to_string(v.size()) + " values, expected " + std::to_string(want));
}

void check_box(const std::vector<double>& x, std::size_t d, const std::vector<double>& lo,
               const std::vector<double>& hi, const char* name) {
    for (std::size_t i = 0; i < x.size(); ++i) {
        const std::size_t k = i % d;
        // The initial draws lo + (hi - lo) u may round an ulp past a bound; anything further is foreign.
        const double slack = 4 * std::numeric_limits<double>::epsilon() * std::max(std::abs(lo[k]), std::abs(hi[k]));
        if (!std::isfinite(x[i]) || x[i] < lo[k] - slack || x[i] > hi[k] + slack)
            bad_state(std::string(name) + "[" + std::to_string(i / d) + "][" + std::to_string(k) + "] = " +
                      std::to_string(x[i]) + " is outside the bounds [" + std::to_string(lo[k]) + ", " +
                      std::to_string(hi[k]) + "]");
    }
}

void check_costs(const std::vector<double>& f, const char* name) {
    for (std::size_t i = 0; i < f.size(); ++i)
        if (std::isnan(f[i])) bad_state(std::string(name) + "[" + std::to_string(i) + "] is NaN");
}

}  // namespace

void validate_state(const OptimizerState& s, const char* algorithm, std::size_t n, const std::vector<double>& lo,
                    const std::vector<double>& hi, std::size_t generations, std::size_t budget) {
    const std::size_t d = lo.size();
    if (s.algorithm != algorithm)
        bad_state("it belongs to the " + (s.algorithm.empty() ? std::string("(unnamed)") : s.algorithm) +
                  " optimizer, not " + algorithm);
    if (s.n != n) bad_state("population size " + std::to_string(s.n) + ", expected n = " + std::to_string(n));
    if (s.d != d) bad_state("dimension " + std::to_string(s.d) + ", the bounds have " + std::to_string(d));
    if (s.generation < 1 || s.generation > generations)
        bad_state("generation " + std::to_string(s.generation) + " is not in [1, " + std::to_string(generations) + "]");
    // A state is taken only after a complete generation, so every generation so far evaluated n points.
    if (s.nfev != n * s.generation)
        bad_state("nfev " + std::to_string(s.nfev) + " != n * generation = " + std::to_string(n * s.generation));
    if (s.nfev > budget)
        bad_state("nfev " + std::to_string(s.nfev) + " exceeds the budget of " + std::to_string(budget));
    if (s.nan_count > s.nfev) bad_state("nan_count exceeds nfev");
    check_size(s.x, n * d, "x");
    check_size(s.f, n, "f");
    check_size(s.best_x, d, "best_x");
    check_size(s.history, s.generation, "history");
    check_box(s.x, d, lo, hi, "x");
    check_box(s.best_x, d, lo, hi, "best_x");
    check_costs(s.f, "f");
    check_costs(s.history, "history");
    if (std::isnan(s.best_f)) bad_state("best_f is NaN");
    for (std::size_t g = 1; g < s.history.size(); ++g)
        if (s.history[g] > s.history[g - 1]) bad_state("history increases at generation " + std::to_string(g + 1));
    if (s.history.back() != s.best_f) bad_state("best_f differs from the last history value");
    for (double fi : s.f)
        if (fi < s.best_f) bad_state("a population cost is below best_f");
    if (std::string(algorithm) == "firefly") {
        if (!std::isfinite(s.alpha) || s.alpha < 0) bad_state("alpha must be finite and >= 0");
        if (!std::is_sorted(s.f.begin(), s.f.end())) bad_state("firefly costs f must be sorted ascending");
    } else {
        check_size(s.v, n * d, "v");
        check_size(s.p, n * d, "p");
        check_size(s.pf, n, "pf");
        check_box(s.p, d, lo, hi, "p");
        check_costs(s.pf, "pf");
        for (double vi : s.v)
            if (!std::isfinite(vi)) bad_state("velocities v must be finite");
        if (s.best >= n) bad_state("best index " + std::to_string(s.best) + " is not below n");
        for (std::size_t i = 0; i < n; ++i)
            if (s.pf[i] < s.pf[s.best]) bad_state("pf[best] is not the smallest personal best cost");
        if (s.pf[s.best] != s.best_f) bad_state("pf[best] differs from best_f");
    }
}

namespace detail {

bool Ledger::evaluate(const double* X, std::size_t m, double* cost, std::size_t* evaluated) {
    std::size_t done = m;
    bool complete = true;
    try {
        f_(X, m, d_, cost);
    } catch (const StopRequest& s) {
        done = std::min(s.completed, m);
        complete = false;
    }
    for (std::size_t i = 0; i < done; ++i) {
        if (std::isnan(cost[i])) {
            cost[i] = std::numeric_limits<double>::infinity();
            ++nan_count_;
        }
        // The first evaluated point is the best until beaten, so x is always a point that was evaluated,
        // even if every cost is +inf.
        if (nfev_ + i == 0 || cost[i] < best_f_) {
            best_f_ = cost[i];
            best_x_.assign(X + i * d_, X + (i + 1) * d_);
        }
    }
    nfev_ += done;
    *evaluated = done;
    return complete;
}

bool Ledger::ask_callback(const Callback& cb, const std::function<OptimizerState()>& state) const {
    if (!cb) return false;
    return cb(Progress{best_x_.data(), d_, best_f_, history_.size(), nfev_, state});
}

void Ledger::finish(Result& r) const {
    r.x = best_x_;
    r.fun = nfev_ > 0 ? best_f_ : std::numeric_limits<double>::infinity();
    r.nfev = nfev_;
    r.nit = history_.size();
    r.history = history_;
    r.nan_count = nan_count_;
}

void Ledger::save(OptimizerState& s) const {
    s.nfev = nfev_;
    s.nan_count = nan_count_;
    s.best_x = best_x_;
    s.best_f = best_f_;
}

void Ledger::save_history(OptimizerState& s) const {
    const std::size_t g = std::min(s.generation, history_.size());
    s.history.assign(history_.begin(), history_.begin() + static_cast<std::ptrdiff_t>(g));
}

void Ledger::load(const OptimizerState& s) {
    nfev_ = s.nfev;
    nan_count_ = s.nan_count;
    best_x_ = s.best_x;
    best_f_ = s.best_f;
    history_ = s.history;
}

void store_population(const std::vector<double>& x, const std::vector<double>& f, std::size_t rows,
                      std::size_t d, Result& r) {
    std::vector<std::size_t> order(rows);
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return f[a] < f[b]; });
    r.population.resize(rows * d);
    r.population_costs.resize(rows);
    for (std::size_t i = 0; i < rows; ++i) {
        std::copy_n(x.begin() + static_cast<std::ptrdiff_t>(order[i] * d), d,
                    r.population.begin() + static_cast<std::ptrdiff_t>(i * d));
        r.population_costs[i] = f[order[i]];
    }
}

}  // namespace detail
}  // namespace fpid::opt
