// The run-and-resume driver every population optimizer in fpid shares (firefly, PSO): initial positions,
// budget, evaluation ledger, partial last generation, callback, stop requests, state export and resume. An
// algorithm supplies only what differs, as a Strategy:
//
//   struct Strategy {
//       static constexpr const char* name;  // OptimizerState::algorithm
//       // A fresh run, after the driver drew the initial positions x (n x d, row-major, uniform in the box).
//       void init(Uniform& rand, const std::vector<double>& x);
//       // A resumed run: the algorithm's own fields of the state (the driver restores x, f, the stream, the
//       // ledger and the generation).
//       void load(const OptimizerState& s);
//       // Moves the population x evaluated in the previous generation, with costs f; xo is a frozen copy of x.
//       void move(Uniform& rand, std::vector<double>& x, const std::vector<double>& f, const std::vector<double>& xo);
//       // Just before a generation is evaluated (after its move).
//       void before_evaluate();
//       // After a generation: rows [0, done) of x hold costs f (done < n for a partial or stopped generation).
//       void evaluated(const std::vector<double>& x, const std::vector<double>& f, std::size_t done);
//       // A complete generation may reorder its members (x and f together) before its state is taken.
//       void rank(std::vector<double>& x, std::vector<double>& f);
//       // The algorithm's own fields into the state of a complete generation.
//       void save(OptimizerState& s) const;
//   };
//
// Per generation g = 1, 2, ...: (g > 1) move; before_evaluate; evaluate min(n, remaining budget) members;
// evaluated. A generation cut short (budget or StopRequest) ends the run: members not evaluated keep their
// previous position and cost, the callback hears of it only if it was the budget. A complete generation is
// ranked, recorded and reported to the callback; its state is what a resume continues from.
// Random draws: n x d for the initial positions (row-major), then whatever init and move draw.
// Units: x in the problem's units (those of lo and hi), f in the objective's; the driver only compares costs.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "fpid/optimize/objective.hpp"

namespace fpid::opt {

// What the driver needs to know about a run besides the strategy.
struct DriverOptions {
    std::size_t n = 20;            // population size
    std::size_t generations = 1000;
    std::size_t max_evals = 0;     // 0: n * generations
    std::uint64_t seed = 0;
};

// The driver's part of any optimizer's options (their members n, generations, max_evals, seed).
template <class Options>
DriverOptions driver_options(const Options& o) {
    return {o.n, o.generations, o.max_evals, o.seed};
}

namespace detail {
// Throws std::invalid_argument("<name> must be <what>, got <value>") unless ok: how every optimizer option
// check is worded.
inline void require_option(bool ok, const char* name, double value, const char* what) {
    if (!ok) throw std::invalid_argument(std::string(name) + " must be " + what + ", got " + std::to_string(value));
}
}  // namespace detail

// n >= 2 and generations >= 1; throws std::invalid_argument naming the option.
inline void validate(const DriverOptions& o) {
    detail::require_option(o.n >= 2, "n", static_cast<double>(o.n), "at least 2");
    detail::require_option(o.generations >= 1, "generations", static_cast<double>(o.generations), "at least 1");
}

// n * generations, or max_evals when that is smaller and non-zero (saturating instead of overflowing).
inline std::size_t evaluation_budget(const DriverOptions& o) {
    const std::size_t full = o.n != 0 && o.generations > std::numeric_limits<std::size_t>::max() / o.n
                                 ? std::numeric_limits<std::size_t>::max()
                                 : o.n * o.generations;
    return o.max_evals > 0 ? std::min(o.max_evals, full) : full;
}

// Runs `strategy` on `objective` over the box [lo, hi] (already validated by the caller, with the options).
// Throws std::invalid_argument if the objective is empty or `resume` does not fit (validate_state).
template <class Strategy>
Result drive(Strategy& strategy, const BatchObjective& objective, const std::vector<double>& lo,
             const std::vector<double>& hi, const DriverOptions& o, const Callback& cb,
             const OptimizerState* resume) {
    if (!objective) throw std::invalid_argument("objective must be callable");
    const std::size_t d = lo.size(), n = o.n;
    const std::size_t budget = evaluation_budget(o);
    if (resume) validate_state(*resume, Strategy::name, n, lo, hi, o.generations, budget);

    Uniform rand(o.seed);
    std::vector<double> x(n * d), f(n, 0.0), xo, fo;
    detail::Ledger ledger(objective, d, budget);
    Result r;

    // The end of the last complete generation, kept up to date without its history (copied only on export).
    OptimizerState last;
    last.algorithm = Strategy::name;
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
        rand.set_state(resume->rng_state);
        ledger.load(*resume);
        strategy.load(*resume);
        g0 = resume->generation;
        // A state saved at the very end: the uninterrupted run stopped right there.
        if (g0 == o.generations) return finish(StopReason::generations, n);
        if (ledger.remaining() == 0) return finish(StopReason::max_evals, n);
    } else {
        for (std::size_t i = 0; i < n; ++i)
            for (std::size_t k = 0; k < d; ++k) x[i * d + k] = lo[k] + (hi[k] - lo[k]) * rand();
        strategy.init(rand, x);
    }

    for (std::size_t g = g0 + 1; g <= o.generations; ++g) {
        if (g > 1) {
            xo = x;
            fo = f;
            strategy.move(rand, x, f, xo);
        }
        strategy.before_evaluate();
        const std::size_t m = std::min(n, ledger.remaining());
        std::size_t done = 0;
        const bool complete = ledger.evaluate(x.data(), m, f.data(), &done);
        strategy.evaluated(x, f, done);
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

        strategy.rank(x, f);
        ledger.end_generation();
        last.generation = g;
        last.rng_state = rand.state();
        last.x = x;
        last.f = f;
        strategy.save(last);
        ledger.save(last);
        const bool stop = ledger.ask_callback(cb, snapshot);
        // A stop asked at the last generation is still a stop: the caller's run must end with this optimizer (a
        // staged recipe would otherwise start its next stage after a Ctrl-C). The result is the same either way.
        if (stop) return finish(StopReason::callback, n);
        if (g == o.generations) return finish(StopReason::generations, n);
        if (ledger.remaining() == 0) return finish(StopReason::max_evals, n);
    }
    // Not reached: the loop returns at g == generations.
    return finish(StopReason::generations, n);
}

}  // namespace fpid::opt
