#include "fpid/objective.hpp"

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

bool Ledger::ask_callback(const Callback& cb) const {
    if (!cb) return false;
    return cb(Progress{best_x_.data(), d_, best_f_, history_.size(), nfev_});
}

void Ledger::finish(Result& r) const {
    r.x = best_x_;
    r.fun = nfev_ > 0 ? best_f_ : std::numeric_limits<double>::infinity();
    r.nfev = nfev_;
    r.nit = history_.size();
    r.history = history_;
    r.nan_count = nan_count_;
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
