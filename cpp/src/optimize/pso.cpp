#include "fpid/optimize/pso.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace fpid::opt {

namespace {

void require(bool ok, const char* name, double value, const char* what) {
    if (!ok) throw std::invalid_argument(std::string(name) + " must be " + what + ", got " + std::to_string(value));
}

}  // namespace

void validate(const PsoOptions& o) {
    require(o.n >= 2, "n", static_cast<double>(o.n), "at least 2");
    require(o.generations >= 1, "generations", static_cast<double>(o.generations), "at least 1");
    require(std::isfinite(o.chi) && o.chi > 0, "chi", o.chi, "finite and > 0");
    require(std::isfinite(o.c1) && o.c1 >= 0, "c1", o.c1, "finite and >= 0");
    require(std::isfinite(o.c2) && o.c2 >= 0, "c2", o.c2, "finite and >= 0");
    require(std::isfinite(o.velocity_clamp) && o.velocity_clamp >= 0, "velocity_clamp", o.velocity_clamp,
            "finite and >= 0");
}

Result pso(const BatchObjective& objective, const std::vector<double>& lo, const std::vector<double>& hi,
           const PsoOptions& o, const Callback& cb, const OptimizerState* resume) {
    validate_bounds(lo, hi);
    validate(o);
    if (!objective) throw std::invalid_argument("objective must be callable");
    const std::size_t d = lo.size(), n = o.n;
    const std::size_t full =
        o.generations > std::numeric_limits<std::size_t>::max() / n ? std::numeric_limits<std::size_t>::max()
                                                                     : n * o.generations;
    const std::size_t budget = o.max_evals > 0 ? std::min(o.max_evals, full) : full;
    if (resume) validate_state(*resume, "pso", n, lo, hi, o.generations, budget);

    std::vector<double> width(d), vmax(d, std::numeric_limits<double>::infinity());
    for (std::size_t k = 0; k < d; ++k) {
        width[k] = hi[k] - lo[k];
        if (o.velocity_clamp > 0) vmax[k] = o.velocity_clamp * width[k];
    }

    Uniform rand(o.seed);
    std::vector<double> x(n * d), v(n * d), f(n, 0.0);
    std::vector<double> p, pf(n, std::numeric_limits<double>::infinity());
    std::vector<double> xo, fo;  // last evaluated swarm
    std::size_t best = 0;        // index of the global best personal best
    detail::Ledger ledger(objective, d, budget);
    Result r;

    // The end of the last complete generation, without its history (copied only on export).
    OptimizerState last;
    last.algorithm = "pso";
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
        v = resume->v;
        f = resume->f;
        p = resume->p;
        pf = resume->pf;
        best = resume->best;
        rand.set_state(resume->rng_state);
        ledger.load(*resume);
        g0 = resume->generation;
        if (g0 == o.generations) return finish(StopReason::generations, n);
        if (ledger.remaining() == 0) return finish(StopReason::max_evals, n);
    } else {
        for (std::size_t i = 0; i < n * d; ++i) x[i] = lo[i % d] + width[i % d] * rand();
        for (std::size_t i = 0; i < n * d; ++i) {
            const double target = lo[i % d] + width[i % d] * rand();
            v[i] = std::clamp(0.5 * (target - x[i]), -vmax[i % d], vmax[i % d]);
        }
        p = x;
    }

    for (std::size_t g = g0 + 1; g <= o.generations; ++g) {
        if (g > 1) {
            xo = x;
            fo = f;
            const double* gb = &p[best * d];
            for (std::size_t i = 0; i < n; ++i) {
                for (std::size_t k = 0; k < d; ++k) {
                    const std::size_t ik = i * d + k;
                    const double r1 = rand(), r2 = rand();
                    double vk = o.chi * (v[ik] + o.c1 * r1 * (p[ik] - x[ik]) + o.c2 * r2 * (gb[k] - x[ik]));
                    vk = std::clamp(vk, -vmax[k], vmax[k]);
                    double xk = x[ik] + vk;
                    if (xk < lo[k] || xk > hi[k]) {
                        xk = std::clamp(xk, lo[k], hi[k]);
                        vk = 0.0;
                    }
                    x[ik] = xk;
                    v[ik] = vk;
                }
            }
        }
        const std::size_t m = std::min(n, ledger.remaining());
        std::size_t done = 0;
        const bool complete = ledger.evaluate(x.data(), m, f.data(), &done);
        for (std::size_t i = 0; i < done; ++i) {
            if (f[i] < pf[i]) {
                pf[i] = f[i];
                std::copy_n(x.begin() + static_cast<std::ptrdiff_t>(i * d), d,
                            p.begin() + static_cast<std::ptrdiff_t>(i * d));
            }
        }
        for (std::size_t i = 0; i < n; ++i)
            if (pf[i] < pf[best]) best = i;

        if (done < n) {
            if (done > 0) {
                ledger.end_generation();
                if (complete) ledger.ask_callback(cb, snapshot);
            }
            const std::size_t rows = g > 1 ? n : done;
            for (std::size_t i = done; i < rows; ++i) {
                std::copy_n(xo.begin() + static_cast<std::ptrdiff_t>(i * d), d,
                            x.begin() + static_cast<std::ptrdiff_t>(i * d));
                f[i] = fo[i];
            }
            return finish(complete ? StopReason::max_evals : StopReason::objective, rows);
        }

        ledger.end_generation();
        last.generation = g;
        last.rng_state = rand.state();
        last.x = x;
        last.f = f;
        last.v = v;
        last.p = p;
        last.pf = pf;
        last.best = best;
        ledger.save(last);
        const bool stop = ledger.ask_callback(cb, snapshot);
        if (g == o.generations) return finish(StopReason::generations, n);
        if (ledger.remaining() == 0) return finish(StopReason::max_evals, n);
        if (stop) return finish(StopReason::callback, n);
    }
    return finish(StopReason::generations, n);
}

}  // namespace fpid::opt
