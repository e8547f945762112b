#include "fpid/optimize/pso.hpp"

#include "fpid/optimize/driver.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace fpid::opt {

using detail::require_option;

void validate(const PsoOptions& o) {
    validate(driver_options(o));
    require_option(std::isfinite(o.chi) && o.chi > 0, "chi", o.chi, "finite and > 0");
    require_option(std::isfinite(o.c1) && o.c1 >= 0, "c1", o.c1, "finite and >= 0");
    require_option(std::isfinite(o.c2) && o.c2 >= 0, "c2", o.c2, "finite and >= 0");
    require_option(std::isfinite(o.velocity_clamp) && o.velocity_clamp >= 0, "velocity_clamp", o.velocity_clamp,
            "finite and >= 0");
}

namespace {

// Clerc-Kennedy constriction: velocities, personal bests and the global best; the driver does the rest.
struct PsoStrategy {
    static constexpr const char* name = "pso";
    const PsoOptions& o;
    const std::vector<double>& lo;
    const std::vector<double>& hi;
    std::vector<double> width, vmax;
    std::vector<double> v, p, pf;  // velocities, personal bests and their costs
    std::size_t best = 0;          // index of the global best personal best

    PsoStrategy(const PsoOptions& options, const std::vector<double>& lo_, const std::vector<double>& hi_)
        : o(options), lo(lo_), hi(hi_), width(lo_.size()), vmax(lo_.size(), std::numeric_limits<double>::infinity()),
          v(o.n * lo_.size()), pf(o.n, std::numeric_limits<double>::infinity()) {
        for (std::size_t k = 0; k < lo.size(); ++k) {
            width[k] = hi[k] - lo[k];
            if (o.velocity_clamp > 0) vmax[k] = o.velocity_clamp * width[k];
        }
    }
    // Initial velocities (u - x0) / 2 with u uniform in the box (SPSO 2007); personal bests start at x0.
    void init(Uniform& rand, const std::vector<double>& x) {
        const std::size_t d = lo.size();
        for (std::size_t i = 0; i < x.size(); ++i) {
            const double target = lo[i % d] + width[i % d] * rand();
            v[i] = std::clamp(0.5 * (target - x[i]), -vmax[i % d], vmax[i % d]);
        }
        p = x;
    }
    void load(const OptimizerState& s) {
        v = s.v;
        p = s.p;
        pf = s.pf;
        best = s.best;
    }
    void before_evaluate() {}
    void move(Uniform& rand, std::vector<double>& x, const std::vector<double>&, const std::vector<double>&) {
        const std::size_t d = lo.size(), n = o.n;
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
    // Personal bests of the members evaluated now, then the global best (ties keep the older index).
    void evaluated(const std::vector<double>& x, const std::vector<double>& f, std::size_t done) {
        const std::size_t d = lo.size();
        for (std::size_t i = 0; i < done; ++i) {
            if (f[i] < pf[i]) {
                pf[i] = f[i];
                std::copy_n(x.begin() + static_cast<std::ptrdiff_t>(i * d), d,
                            p.begin() + static_cast<std::ptrdiff_t>(i * d));
            }
        }
        for (std::size_t i = 0; i < o.n; ++i)
            if (pf[i] < pf[best]) best = i;
    }
    void rank(std::vector<double>&, std::vector<double>&) {}
    void save(OptimizerState& s) const {
        s.v = v;
        s.p = p;
        s.pf = pf;
        s.best = best;
    }
};

}  // namespace

Result pso(const BatchObjective& objective, const std::vector<double>& lo, const std::vector<double>& hi,
           const PsoOptions& o, const Callback& cb, const OptimizerState* resume) {
    validate_bounds(lo, hi);
    validate(o);
    PsoStrategy strategy(o, lo, hi);
    return drive(strategy, objective, lo, hi, driver_options(o), cb, resume);
}

}  // namespace fpid::opt
