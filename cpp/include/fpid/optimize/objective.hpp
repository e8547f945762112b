// What every population optimizer in fpid shares: the batch objective, bounds, the random stream, the
// per-generation callback and the result.
//
// Units: positions x are in the units of the problem (the bounds lo, hi share them; for the tuning cost they
// are the controller gains); costs f are in the objective's units (for the tuning cost: the weighted MSE sum).
//
// The objective sees a whole population at once so that an expensive one (a closed-loop rollout per row)
// can spread the rows over threads. Costs are minimised. A NaN cost is replaced by +inf and counted, so a
// diverging candidate ranks last and never corrupts the sort.
#pragma once

#include <cstddef>
#include <cstdint>
#include <exception>
#include <functional>
#include <string>
#include <vector>

namespace fpid::opt {

// f[i] = cost of row i of the row-major n x d matrix X. Called from the optimizer's thread; it may use any
// number of threads internally, as long as f[i] depends on row i alone.
using BatchObjective = std::function<void(const double* X, std::size_t n, std::size_t d, double* f)>;

// An objective (or anything it calls) may throw this to end the run cleanly, e.g. on Ctrl-C: the first
// `completed` entries of f are valid and are kept, the rest of the batch is discarded.
struct StopRequest : std::exception {
    explicit StopRequest(std::size_t completed_) : completed(completed_) {}
    const char* what() const noexcept override { return "optimization stopped by the objective"; }
    std::size_t completed;
};

// The complete state of a population optimizer at the end of a generation: after the generation was evaluated
// and reported to the callback, before the population moves. Loading it into the same optimizer with the same
// options, bounds and objective continues the run exactly (bit for bit) as if it had never stopped, because
// the move that follows depends on nothing else (the random stream is counter-based and its counter is here).
struct OptimizerState {
    std::string algorithm;          // "firefly" or "pso"
    std::size_t n = 0, d = 0;       // population size, dimension
    std::size_t generation = 0;     // generations evaluated, >= 1 (0 = no complete generation: nothing to resume)
    std::uint64_t rng_state = 0;    // Uniform::state() at that point
    double alpha = 0.0;             // firefly: randomness after this generation's decay; pso: unused (0)
    std::vector<double> x, f;       // n x d positions as evaluated (row-major) and their costs; firefly: sorted
    std::vector<double> v, p, pf;   // pso: velocities (n x d), personal bests (n x d) and their costs (n)
    std::size_t best = 0;           // pso: index of the global best personal best (ties keep the older index)
    // The evaluation ledger.
    std::size_t nfev = 0, nan_count = 0;
    std::vector<double> best_x;     // best evaluated point so far, d values
    double best_f = 0.0;
    std::vector<double> history;    // best cost after each generation, `generation` values
};

// Checks that `s` is a state `algorithm` can continue with population n, bounds lo/hi (so dimension
// lo.size()), `generations` and evaluation budget `budget`: sizes, counts, finite positions inside the box,
// a history that ends at best_f. Throws std::invalid_argument("resume state: ...") naming the first problem.
void validate_state(const OptimizerState& s, const char* algorithm, std::size_t n, const std::vector<double>& lo,
                    const std::vector<double>& hi, std::size_t generations, std::size_t budget);

// Passed to the callback after every generation has been evaluated (before the population moves).
struct Progress {
    const double* best_x;  // best evaluated point so far, d values
    std::size_t d;
    double best_f;
    std::size_t generation;  // generations evaluated so far, 1-based
    std::size_t nfev;        // objective evaluations so far
    // The optimizer's state at this point (for checkpoints). Valid only during the callback; building it
    // copies the population and the history, so call it only when needed.
    std::function<OptimizerState()> state;
};
// Return true to stop the run.
using Callback = std::function<bool(const Progress&)>;

enum class StopReason { generations, max_evals, callback, objective };
const char* to_string(StopReason r);

struct Result {
    std::vector<double> x;  // best evaluated point
    double fun = 0.0;       // its cost
    std::size_t nfev = 0;
    std::size_t nit = 0;           // generations evaluated, a partial last one included
    std::vector<double> history;   // best cost so far after each generation (non-increasing), nit values
    // Each member's most recently evaluated position and its cost, sorted by cost (row-major, rows x d).
    // Members never evaluated (run stopped inside the first generation) are left out, so rows <= n.
    std::vector<double> population;
    std::vector<double> population_costs;
    std::size_t nan_count = 0;  // NaN costs replaced by +inf
    StopReason reason = StopReason::generations;
    // The state at the end of the last complete generation (state.generation == 0 if there was none): a run
    // stopped by the callback, by the objective or by a partial last generation resumes from here.
    OptimizerState state;
};

// Box constraints lo[k] < hi[k], both finite. Throws std::invalid_argument naming the offending entry.
void validate_bounds(const std::vector<double>& lo, const std::vector<double>& hi);

// Uniform doubles in [0, 1) from a counter-based generator (SplitMix64, Steele, Lea & Flood, OOPSLA 2014):
// draw k = 1, 2, ... of a seed is the top 53 bits of mix(mix(seed) + k * 0x9e3779b97f4a7c15), times 2^-53,
// where mix is SplitMix64's bijective finaliser. Written out, not std::uniform_real_distribution (whose
// output is implementation-defined), so a seed gives the same stream on every platform and standard library;
// chosen over std::mt19937_64, which costs ~6 ns a draw in libstdc++ on generic x86-64 against ~1 ns here,
// and the firefly move draws n(n-1)/2 * d numbers per generation.
class Uniform {
public:
    explicit Uniform(std::uint64_t seed) : state_(mix(seed)) {}
    // The generator's whole state: after k draws it is mix(seed) + k * 0x9e3779b97f4a7c15 (mod 2^64).
    std::uint64_t state() const { return state_; }
    void set_state(std::uint64_t s) { state_ = s; }
    double operator()() {
        state_ += 0x9e3779b97f4a7c15ULL;
        // Through int64: the value fits in 53 bits and the signed conversion is a single instruction.
        return static_cast<double>(static_cast<std::int64_t>(mix(state_) >> 11)) * 0x1.0p-53;
    }
    // n draws at once, the same values as n calls: every draw depends only on its counter, so the loop has no
    // dependency chain.
    void fill(double* out, std::size_t n) {
        const std::uint64_t base = state_;
        for (std::size_t k = 0; k < n; ++k) {
            const std::uint64_t z = base + (k + 1) * 0x9e3779b97f4a7c15ULL;
            out[k] = static_cast<double>(static_cast<std::int64_t>(mix(z) >> 11)) * 0x1.0p-53;
        }
        state_ = base + n * 0x9e3779b97f4a7c15ULL;
    }
    static std::uint64_t mix(std::uint64_t z) {
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
        return z ^ (z >> 31);
    }

private:
    std::uint64_t state_;
};

namespace detail {

// Evaluation bookkeeping shared by the optimizers: budget, NaN replacement, best-so-far, history.
class Ledger {
public:
    Ledger(const BatchObjective& f, std::size_t d, std::size_t budget) : f_(f), d_(d), budget_(budget) {}

    std::size_t remaining() const { return budget_ - nfev_; }
    // Evaluates rows [0, m) of X into cost. Returns false if the objective threw StopRequest, in which
    // case only rows [0, *evaluated) hold costs.
    bool evaluate(const double* X, std::size_t m, double* cost, std::size_t* evaluated);
    void end_generation() { history_.push_back(best_f_); }
    bool ask_callback(const Callback& cb, const std::function<OptimizerState()>& state = {}) const;

    std::size_t nfev() const { return nfev_; }
    std::size_t generations() const { return history_.size(); }
    // Fills x, fun, nfev, nit, history, nan_count; the optimizer fills the population and the reason.
    void finish(Result& r) const;
    // Copies nfev, nan_count, best_x and best_f into s (cheap: done every generation), and separately the
    // first s.generation history values (only when a state leaves the optimizer).
    void save(OptimizerState& s) const;
    void save_history(OptimizerState& s) const;
    // Restores everything save and save_history wrote.
    void load(const OptimizerState& s);

private:
    const BatchObjective& f_;
    std::size_t d_, budget_;
    std::size_t nfev_ = 0, nan_count_ = 0;
    std::vector<double> best_x_;
    double best_f_ = 0.0;
    std::vector<double> history_;
};

// Sorts the (x, f) pairs of `rows` members by cost, stable, into the result's population.
void store_population(const std::vector<double>& x, const std::vector<double>& f, std::size_t rows,
                      std::size_t d, Result& r);

}  // namespace detail
}  // namespace fpid::opt
