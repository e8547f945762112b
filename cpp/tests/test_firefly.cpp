// Firefly and PSO: Yang's fa_ndim.m semantics, exact budgets, determinism, NaN handling, early stops.
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include <cstdint>
#include <cstring>

#include "fpid/optimize/firefly.hpp"
#include "fpid/optimize/pso.hpp"
#include "fpid/optimize/testfunctions.hpp"
#include "fpid/util/parallel.hpp"

using namespace fpid::opt;

namespace {

std::vector<double> filled(std::size_t d, double v) { return std::vector<double>(d, v); }

// Records every evaluated row, to check invariants on what the optimizer actually asked for.
struct Recorder {
    std::vector<std::vector<double>> rows;
    std::vector<double> costs;
    BatchObjective objective(testfn::Name name) {
        return [this, name](const double* X, std::size_t n, std::size_t d, double* f) {
            for (std::size_t i = 0; i < n; ++i) {
                f[i] = testfn::evaluate(name, X + i * d, d);
                rows.emplace_back(X + i * d, X + (i + 1) * d);
                costs.push_back(f[i]);
            }
        };
    }
};

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

}  // namespace

TEST_CASE("test functions have their known minima") {
    const std::vector<double> zero(5, 0.0), one(5, 1.0);
    CHECK(testfn::sphere(zero.data(), 5) == 0.0);
    CHECK(testfn::rosenbrock(one.data(), 5) == 0.0);
    CHECK(std::fabs(testfn::rastrigin(zero.data(), 5)) <= 1e-12);
    CHECK(std::fabs(testfn::ackley(zero.data(), 5)) <= 1e-12);
    const double x[2] = {1.0, 2.0};
    CHECK(std::fabs(testfn::rosenbrock(x, 2) - (100.0 * 1.0 + 0.0)) <= 1e-12);  // 100 (2 - 1)^2 + (1 - 1)^2
    CHECK(std::fabs(testfn::rastrigin(x, 2) - (20.0 + 1.0 + 4.0 - 20.0)) <= 1e-9);
}

TEST_CASE("firefly: nfev = n * generations, bounds respected, history non-increasing") {
    Recorder rec;
    FireflyOptions o;
    o.n = 7;
    o.generations = 13;
    o.seed = 3;
    const auto lo = filled(4, -2.0), hi = filled(4, 3.0);
    Result r = firefly(rec.objective(testfn::Name::rastrigin), lo, hi, o);
    CHECK(r.nfev == 91);
    CHECK(rec.rows.size() == 91);
    CHECK(r.nit == 13);
    CHECK(r.history.size() == 13);
    CHECK(r.reason == StopReason::generations);
    for (const auto& row : rec.rows)
        for (std::size_t k = 0; k < 4; ++k) {
            CHECK(row[k] >= lo[k]);
            CHECK(row[k] <= hi[k]);
        }
    for (std::size_t g = 1; g < r.history.size(); ++g) CHECK(r.history[g] <= r.history[g - 1]);
    // The result is the best evaluated point, and its cost is the one the objective returned for it.
    const auto best = std::min_element(rec.costs.begin(), rec.costs.end()) - rec.costs.begin();
    CHECK(r.fun == rec.costs[static_cast<std::size_t>(best)]);
    CHECK(r.x == rec.rows[static_cast<std::size_t>(best)]);
    CHECK(r.population.size() == 7 * 4);
    CHECK(r.population_costs.size() == 7);
    CHECK(std::is_sorted(r.population_costs.begin(), r.population_costs.end()));
    // The final population is the last generation's evaluated rows.
    for (std::size_t i = 0; i < 7; ++i)
        CHECK(testfn::rastrigin(&r.population[i * 4], 4) == r.population_costs[i]);
}

TEST_CASE("firefly: the best firefly never moves") {
    Recorder rec;
    FireflyOptions o;
    o.n = 5;
    o.generations = 20;
    o.alpha = 0.5;
    o.seed = 11;
    Result r = firefly(rec.objective(testfn::Name::sphere), filled(3, -5), filled(3, 5), o);
    // Generation g's best row (after sorting) is evaluated again, unchanged, as row 0 of generation g + 1.
    for (std::size_t g = 0; g + 1 < 20; ++g) {
        std::size_t b = g * 5;
        for (std::size_t i = g * 5; i < g * 5 + 5; ++i)
            if (rec.costs[i] < rec.costs[b]) b = i;
        CHECK(rec.rows[(g + 1) * 5] == rec.rows[b]);
    }
    CHECK(r.nfev == 100);
}

TEST_CASE("firefly: max_evals is exact, including a partial last generation") {
    for (std::size_t budget : {1u, 19u, 20u, 21u, 55u, 100u}) {
        Recorder rec;
        FireflyOptions o;
        o.n = 20;
        o.generations = 1000;
        o.max_evals = budget;
        Result r = firefly(rec.objective(testfn::Name::sphere), filled(2, -1), filled(2, 1), o);
        CHECK(r.nfev == budget);
        CHECK(rec.rows.size() == budget);
        CHECK(r.nit == (budget + 19) / 20);
        CHECK(r.reason == StopReason::max_evals);
        CHECK(r.population_costs.size() == std::min<std::size_t>(budget, 20));
        CHECK(std::is_sorted(r.population_costs.begin(), r.population_costs.end()));
    }
}

TEST_CASE("firefly: same seed, same result, whatever the objective's thread count") {
    FireflyOptions o;
    o.n = 16;
    o.generations = 50;
    o.seed = 0;
    std::vector<Result> runs;
    for (int threads : {1, 2, 3, 4}) {
        BatchObjective f = [threads](const double* X, std::size_t n, std::size_t d, double* out) {
            fpid::parallel_for(n, threads, [&](std::size_t b, std::size_t e) {
                for (std::size_t i = b; i < e; ++i) out[i] = testfn::ackley(X + i * d, d);
            });
        };
        runs.push_back(firefly(f, filled(6, -32), filled(6, 32), o));
    }
    for (const auto& r : runs) {
        CHECK(r.x == runs[0].x);
        CHECK(r.history == runs[0].history);
        CHECK(r.population == runs[0].population);
    }
    o.seed = 1;
    Result other = firefly(testfn::batch(testfn::Name::ackley), filled(6, -32), filled(6, 32), o);
    CHECK(other.x != runs[0].x);
}

TEST_CASE("firefly: NaN costs become +inf, are counted and never win") {
    std::size_t calls = 0;
    BatchObjective f = [&](const double* X, std::size_t n, std::size_t d, double* out) {
        for (std::size_t i = 0; i < n; ++i, ++calls)
            out[i] = (calls % 3 == 0) ? std::numeric_limits<double>::quiet_NaN() : testfn::sphere(X + i * d, d);
    };
    FireflyOptions o;
    o.n = 6;
    o.generations = 30;
    Result r = firefly(f, filled(2, -1), filled(2, 1), o);
    CHECK(r.nan_count == 60);
    CHECK(std::isfinite(r.fun));
    for (double c : r.population_costs) CHECK(!std::isnan(c));
    CHECK(std::isfinite(r.population_costs[0]));
}

TEST_CASE("firefly: callback sees every generation and can stop") {
    FireflyOptions o;
    o.n = 4;
    o.generations = 100;
    std::vector<std::size_t> seen;
    Result r = firefly(testfn::batch(testfn::Name::sphere), filled(2, -1), filled(2, 1), o,
                       [&](const Progress& p) {
                           seen.push_back(p.generation);
                           CHECK(p.nfev == 4 * p.generation);
                           CHECK(p.best_f == testfn::sphere(p.best_x, p.d));
                           return p.generation == 7;
                       });
    CHECK(seen.size() == 7);
    CHECK(seen.back() == 7);
    CHECK(r.nit == 7);
    CHECK(r.nfev == 28);
    CHECK(r.reason == StopReason::callback);
}

TEST_CASE("firefly: a stop asked at the last generation is reported as a stop, with the complete result") {
    FireflyOptions o;
    o.n = 4;
    o.generations = 5;
    const Result full = firefly(testfn::batch(testfn::Name::sphere), filled(2, -1), filled(2, 1), o);
    const Result r = firefly(testfn::batch(testfn::Name::sphere), filled(2, -1), filled(2, 1), o,
                             [](const Progress& p) { return p.generation == 5; });
    CHECK(full.reason == StopReason::generations);
    CHECK(r.reason == StopReason::callback);
    CHECK(r.nit == 5);
    CHECK(r.x == full.x);
    CHECK(r.fun == full.fun);
}

TEST_CASE("firefly: StopRequest from the objective keeps the completed evaluations") {
    std::size_t calls = 0;
    BatchObjective f = [&](const double* X, std::size_t n, std::size_t d, double* out) {
        for (std::size_t i = 0; i < n; ++i) {
            if (calls == 23) throw StopRequest(i);
            out[i] = testfn::sphere(X + i * d, d);
            ++calls;
        }
    };
    FireflyOptions o;
    o.n = 10;
    o.generations = 100;
    Result r = firefly(f, filled(2, -1), filled(2, 1), o);
    CHECK(r.nfev == 23);
    CHECK(r.nit == 3);
    CHECK(r.reason == StopReason::objective);
    CHECK(r.population_costs.size() == 10);
    for (std::size_t i = 0; i < 10; ++i)
        CHECK(testfn::sphere(&r.population[i * 2], 2) == r.population_costs[i]);
}

TEST_CASE("firefly: invalid options and bounds throw") {
    auto f = testfn::batch(testfn::Name::sphere);
    FireflyOptions o;
    o.n = 1;
    CHECK_THROWS(firefly(f, filled(2, -1), filled(2, 1), o));
    o.n = 5;
    o.generations = 0;
    CHECK_THROWS(firefly(f, filled(2, -1), filled(2, 1), o));
    o.generations = 5;
    CHECK_THROWS(firefly(f, filled(2, 1), filled(2, 1), o));
    CHECK_THROWS(firefly(f, {0.0, -std::numeric_limits<double>::infinity()}, filled(2, 1), o));
    CHECK_THROWS(firefly(f, filled(2, -1), filled(3, 1), o));
}

TEST_CASE("firefly: quality at equal budget matches the faithful reference (24-D, 20,000 evaluations)") {
    // docs/conventions.md, firefly: medians of 10 seeds, alpha0 = 0.25, betamin = 0.2, gamma = 1:
    // sphere ~1e-6, Rosenbrock ~22, Rastrigin ~23, Ackley ~5e-3.
    struct Case {
        testfn::Name name;
        double bound, expected;
    };
    for (const Case c : {Case{testfn::Name::sphere, 5, 1e-6}, Case{testfn::Name::rosenbrock, 5, 22},
                         Case{testfn::Name::rastrigin, 5, 23}, Case{testfn::Name::ackley, 32, 5e-3}}) {
        std::vector<double> best;
        for (std::uint64_t seed = 0; seed < 10; ++seed) {
            FireflyOptions o;
            o.n = 20;
            o.generations = 1000;
            o.alpha = 0.25;
            o.seed = seed;
            best.push_back(firefly(testfn::batch(c.name), filled(24, -c.bound), filled(24, c.bound), o).fun);
        }
        const double m = median(best);
        std::printf("  %-10s median %.3g (reference %.3g)\n", testfn::to_string(c.name), m, c.expected);
        CHECK(m < 3 * c.expected);
        CHECK(m > c.expected / 3);
    }
}

TEST_CASE("pso: budget, bounds, determinism") {
    for (std::size_t budget : {7u, 40u, 41u}) {
        Recorder rec;
        PsoOptions o;
        o.n = 10;
        o.generations = 100;
        o.max_evals = budget;
        o.velocity_clamp = 0.5;
        Result r = pso(rec.objective(testfn::Name::rastrigin), filled(3, -5), filled(3, 5), o);
        CHECK(r.nfev == budget);
        CHECK(rec.rows.size() == budget);
        for (const auto& row : rec.rows)
            for (double v : row) {
                CHECK(v >= -5);
                CHECK(v <= 5);
            }
        const auto best = std::min_element(rec.costs.begin(), rec.costs.end()) - rec.costs.begin();
        CHECK(r.fun == rec.costs[static_cast<std::size_t>(best)]);
    }
    PsoOptions o;
    o.seed = 0;
    Result a = pso(testfn::batch(testfn::Name::sphere), filled(5, -5), filled(5, 5), o);
    Result b = pso(testfn::batch(testfn::Name::sphere), filled(5, -5), filled(5, 5), o);
    CHECK(a.x == b.x);
    CHECK(a.history == b.history);
    CHECK(a.fun < 1e-20);  // 20 x 1000 evaluations on a 5-D sphere
}

// -- checkpoint state: resume is bit-identical to the uninterrupted run -------------------------------------

namespace {

bool same(const Result& a, const Result& b) {
    return a.x == b.x && a.fun == b.fun && a.history == b.history && a.nfev == b.nfev && a.nit == b.nit &&
           a.population == b.population && a.population_costs == b.population_costs && a.reason == b.reason &&
           a.nan_count == b.nan_count;
}

// Runs `optimize(cb, resume)` once uninterrupted, then for each k: stops at generation k through the callback
// (taking Progress::state there), resumes from Progress::state and from Result::state; all must match.
template <class Optimize>
void check_resume_identical(Optimize optimize, std::size_t generations) {
    const Result full = optimize(Callback{}, nullptr);
    for (std::size_t k = 1; k <= generations; ++k) {
        OptimizerState seen;
        const Result head = optimize(
            [&](const Progress& p) {
                if (p.generation != k) return false;
                seen = p.state();
                return true;
            },
            nullptr);
        if (head.nit < k) continue;
        // A partial last generation (max_evals) is not a resumable point: its state is the one before.
        const std::size_t at = std::min(k, full.state.generation);
        CHECK(seen.generation == at);
        CHECK(head.state.generation == at);
        CHECK(head.state.history.size() == at);
        CHECK(head.state.x == seen.x);
        CHECK(head.state.rng_state == seen.rng_state);
        for (const OptimizerState* s : {static_cast<const OptimizerState*>(&seen), &head.state}) {
            const Result tail = optimize(Callback{}, s);
            CHECK(same(tail, full));
        }
    }
    // The final state resumes to the final result at once.
    CHECK((full.state.generation == full.nit || full.state.generation + 1 == full.nit));
    CHECK(same(optimize(Callback{}, &full.state), full));
}

}  // namespace

TEST_CASE("uniform: state() after k draws is mix(seed) + k * golden ratio, and set_state replays") {
    Uniform u(77);
    for (int i = 0; i < 5; ++i) u();
    CHECK(u.state() == Uniform::mix(77) + 5 * 0x9e3779b97f4a7c15ULL);
    Uniform w(0);
    w.set_state(u.state());
    for (int i = 0; i < 10; ++i) CHECK(u() == w());
}

TEST_CASE("firefly: resume from any generation's state ends bit for bit as the uninterrupted run") {
    for (bool normalized : {false, true}) {
        for (std::size_t max_evals : {0u, 47u}) {  // 47: a partial last generation of 7 out of 10
            FireflyOptions o;
            o.n = 10;
            o.generations = 6;
            o.seed = 99;
            o.normalized_distance = normalized;
            o.max_evals = max_evals;
            const auto lo = filled(5, -5.12), hi = filled(5, 5.12);
            check_resume_identical(
                [&](const Callback& cb, const OptimizerState* s) {
                    return firefly(testfn::batch(testfn::Name::rastrigin), lo, hi, o, cb, s);
                },
                o.generations);
        }
    }
}

TEST_CASE("firefly: a run stopped inside a generation resumes from the last complete one") {
    FireflyOptions o;
    o.n = 8;
    o.generations = 9;
    o.seed = 5;
    const auto lo = filled(3, -2), hi = filled(3, 2);
    const Result full = firefly(testfn::batch(testfn::Name::rosenbrock), lo, hi, o);
    std::size_t calls = 0;
    BatchObjective stopping = [&](const double* X, std::size_t n, std::size_t d, double* out) {
        for (std::size_t i = 0; i < n; ++i, ++calls) {
            if (calls == 35) throw StopRequest(i);  // 3 in generation 5
            out[i] = testfn::rosenbrock(X + i * d, d);
        }
    };
    const Result head = firefly(stopping, lo, hi, o);
    CHECK(head.reason == StopReason::objective);
    CHECK(head.nfev == 35);
    CHECK(head.state.generation == 4);
    CHECK(head.state.nfev == 32);
    CHECK(head.state.history.size() == 4);
    CHECK(same(firefly(testfn::batch(testfn::Name::rosenbrock), lo, hi, o, {}, &head.state), full));
    // Stopped in the first generation: nothing to resume from.
    calls = 30;
    const Result early = firefly(stopping, lo, hi, o);
    CHECK(early.nfev == 5);
    CHECK(early.state.generation == 0);
}

TEST_CASE("firefly: NaN costs survive a resume (counted once, ranked +inf)") {
    std::size_t calls = 0;
    auto make = [&calls]() {
        calls = 0;
        return BatchObjective([&calls](const double* X, std::size_t n, std::size_t d, double* out) {
            for (std::size_t i = 0; i < n; ++i, ++calls)
                out[i] = X[i * d] > 0.5 ? std::numeric_limits<double>::quiet_NaN() : testfn::sphere(X + i * d, d);
        });
    };
    FireflyOptions o;
    o.n = 6;
    o.generations = 8;
    o.seed = 2;
    const auto lo = filled(2, -1), hi = filled(2, 1);
    const Result full = firefly(make(), lo, hi, o);
    CHECK(full.nan_count > 0);
    OptimizerState mid;
    firefly(make(), lo, hi, o, [&](const Progress& p) {
        if (p.generation == 3) mid = p.state();
        return p.generation == 3;
    });
    CHECK(same(firefly(make(), lo, hi, o, {}, &mid), full));
}

TEST_CASE("pso: resume from any generation's state ends bit for bit as the uninterrupted run") {
    for (double clamp : {0.0, 0.2}) {
        for (std::size_t max_evals : {0u, 53u}) {
            PsoOptions o;
            o.n = 10;
            o.generations = 6;
            o.seed = 4;
            o.velocity_clamp = clamp;
            o.max_evals = max_evals;
            const auto lo = filled(4, -3), hi = filled(4, 3);
            check_resume_identical(
                [&](const Callback& cb, const OptimizerState* s) {
                    return pso(testfn::batch(testfn::Name::ackley), lo, hi, o, cb, s);
                },
                o.generations);
        }
    }
}

TEST_CASE("resume: a state that does not fit the run throws before any evaluation") {
    FireflyOptions o;
    o.n = 6;
    o.generations = 10;
    const auto lo = filled(3, -1), hi = filled(3, 1);
    Result r = firefly(testfn::batch(testfn::Name::sphere), lo, hi, o, [](const Progress& p) {
        return p.generation == 4;
    });
    const OptimizerState good = r.state;
    std::size_t evaluations = 0;
    BatchObjective counting = [&](const double* X, std::size_t n, std::size_t d, double* out) {
        evaluations += n;
        testfn::batch(testfn::Name::sphere)(X, n, d, out);
    };
    auto throws = [&](OptimizerState s, FireflyOptions oo, std::vector<double> l, std::vector<double> h) {
        try {
            firefly(counting, l, h, oo, {}, &s);
        } catch (const std::invalid_argument& e) {
            return std::string(e.what()).rfind("resume state: ", 0) == 0;
        }
        return false;
    };
    CHECK(!throws(good, o, lo, hi));
    evaluations = 0;
    FireflyOptions other = o;
    other.n = 7;
    CHECK(throws(good, other, lo, hi));
    other = o;
    other.generations = 3;  // the state is at generation 4
    CHECK(throws(good, other, lo, hi));
    other = o;
    other.max_evals = 20;  // the state has 24 evaluations
    CHECK(throws(good, other, lo, hi));
    CHECK(throws(good, o, filled(4, -1), filled(4, 1)));            // other dimension
    CHECK(throws(good, o, filled(3, -0.1), filled(3, 0.1)));        // positions outside the box
    OptimizerState bad = good;
    bad.algorithm = "pso";
    CHECK(throws(bad, o, lo, hi));
    bad = good;
    bad.history.pop_back();
    CHECK(throws(bad, o, lo, hi));
    bad = good;
    bad.history[0] = bad.history.back() / 2;  // increasing history
    CHECK(throws(bad, o, lo, hi));
    bad = good;
    std::swap(bad.f[0], bad.f[5]);  // unsorted firefly costs
    CHECK(throws(bad, o, lo, hi));
    bad = good;
    bad.x[4] = std::numeric_limits<double>::quiet_NaN();
    CHECK(throws(bad, o, lo, hi));
    bad = good;
    bad.nfev += 1;
    CHECK(throws(bad, o, lo, hi));
    CHECK(evaluations == 0);
    // A firefly state is not a PSO state.
    PsoOptions po;
    po.n = 6;
    po.generations = 10;
    CHECK_THROWS_AS(pso(counting, lo, hi, po, {}, &good), std::invalid_argument);
    CHECK(evaluations == 0);
}

// -- every evaluated point, bit for bit -----------------------------------------------------------------------

namespace {

// FNV-1a over the bits of every evaluated row and its cost, in evaluation order.
std::uint64_t fingerprint(const Recorder& rec) {
    std::uint64_t h = 0xcbf29ce484222325ULL;
    const auto mix = [&h](double v) {
        std::uint64_t b;
        std::memcpy(&b, &v, sizeof b);
        for (int k = 0; k < 8; ++k) h = (h ^ ((b >> (8 * k)) & 0xff)) * 0x100000001b3ULL;
    };
    for (std::size_t i = 0; i < rec.rows.size(); ++i) {
        for (double v : rec.rows[i]) mix(v);
        mix(rec.costs[i]);
    }
    return h;
}

// The optimizers' four configurations of these tests: firefly with raw and normalized distances, PSO with and
// without velocity clamping, each with a partial last generation (max_evals = 53 of 60).
Result run_config(int config, Recorder& rec, const Callback& cb = {}, const OptimizerState* resume = nullptr) {
    const auto lo = filled(5, -4), hi = filled(5, 3);
    if (config < 2) {
        FireflyOptions o;
        o.n = 10;
        o.generations = 6;
        o.seed = 11;
        o.normalized_distance = config == 1;
        o.max_evals = 53;
        return firefly(rec.objective(testfn::Name::rastrigin), lo, hi, o, cb, resume);
    }
    PsoOptions o;
    o.n = 10;
    o.generations = 6;
    o.seed = 11;
    o.velocity_clamp = config == 3 ? 0.2 : 0.0;
    o.max_evals = 53;
    return pso(rec.objective(testfn::Name::rastrigin), lo, hi, o, cb, resume);
}

}  // namespace

TEST_CASE("optimizers: every evaluated point and cost keeps its bits") {
    // Recorded before firefly and PSO moved onto the shared driver; any change to a draw, a move or the order
    // of evaluations changes these.
    const std::uint64_t expected[4] = {12006257143180568822ULL, 266914556864125994ULL, 17542573758573054307ULL,
                                       2640763477121991938ULL};
    for (int config = 0; config < 4; ++config) {
        Recorder rec;
        run_config(config, rec);
        CHECK(rec.rows.size() == 53);
        INFO("config " << config << ": fingerprint " << fingerprint(rec));
        CHECK(fingerprint(rec) == expected[config]);
    }
}

TEST_CASE("optimizers: interrupted at any generation and resumed, the same points are evaluated") {
    for (int config = 0; config < 4; ++config) {
        Recorder full;
        run_config(config, full);
        for (std::size_t k = 1; k <= 5; ++k) {
            Recorder rec;
            OptimizerState seen;
            run_config(config, rec, [&](const Progress& p) {
                if (p.generation != k) return false;
                seen = p.state();
                return true;
            });
            REQUIRE(seen.generation == k);
            CHECK(rec.rows.size() == 10 * k);
            const Result tail = run_config(config, rec, {}, &seen);
            CHECK(rec.rows == full.rows);
            CHECK(rec.costs == full.costs);
            CHECK(tail.nfev == 53);
        }
    }
}
