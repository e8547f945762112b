// The engine's exp against the C library, and its scalar/vector agreement that keeps results reproducible.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <random>
#include <vector>

#include <doctest/doctest.h>

#include "../src/fuzzy/kernels.hpp"
#include "../src/fuzzy/simd.hpp"
#include "fpid/fuzzy/engine.hpp"
#include "fpid/fuzzy/presets.hpp"

using namespace fpid::simd;

namespace {
long ulp_distance(double a, double b) { return std::labs(static_cast<long>(bits(a) - bits(b))); }
}  // namespace

TEST_CASE("exp_nonpositive is within 1 ulp of std::exp on [-708, 0]") {
    std::mt19937_64 g(7);
    std::uniform_real_distribution<double> wide(-708.0, 0.0), narrow(-1.0, 0.0);
    long worst = 0;
    for (int i = 0; i < 200000; ++i) {
        const double x = i % 2 ? wide(g) : narrow(g);
        worst = std::max(worst, ulp_distance(exp_nonpositive(x), std::exp(x)));
    }
    CHECK(worst <= 1);
}

TEST_CASE("exp_nonpositive exact points and the subnormal range") {
    CHECK(exp_nonpositive(0.0) == 1.0);
    CHECK(exp_nonpositive(-0.0) == 1.0);
    CHECK(exp_nonpositive(-720.0) == std::exp(-720.0));
    CHECK(exp_nonpositive(-1e300) == 0.0);
    CHECK(std::isnan(exp_nonpositive(std::nan(""))));
}

TEST_CASE("vector lanes equal the scalar exp bit for bit") {
    std::mt19937_64 g(11);
    std::uniform_real_distribution<double> u(-750.0, 0.0);
    bool same = true;
    for (int i = 0; i < 10000; ++i) {
        double x[4] = {u(g), u(g) / 700.0, -u(g) * 0.0, u(g)};
        const v2d a = exp_nonpositive<v2d, v2i>(load<v2d>(x)), b = exp_nonpositive<v2d, v2i>(load<v2d>(x + 2));
        const double y[4] = {a[0], a[1], b[0], b[1]};
        for (int j = 0; j < 4; ++j) same = same && bits(y[j]) == bits(exp_nonpositive(x[j]));
    }
    CHECK(same);
}

TEST_CASE("the plain, SSE2 and AVX2 kernels give the same inference bits") {
    using fpid::fuzzy::detail::KernelChoice;
    using fpid::fuzzy::detail::use_kernels;
    for (const auto imp : {fpid::fuzzy::ImpMethod::min, fpid::fuzzy::ImpMethod::prod}) {
        fpid::fuzzy::FisSpec spec = fpid::fuzzy::paper_flc();
        spec.imp_method = imp;
        fpid::fuzzy::EngineOptions o;
        o.clamp_inputs = true;
        const fpid::fuzzy::Engine engine(spec, o);
        std::mt19937_64 rng(7);
        std::uniform_real_distribution<double> u(-1.2, 1.2);
        std::vector<double> x(2 * 500);
        for (double& v : x) v = u(rng);
        std::vector<double> ref(500), y(500);
        REQUIRE(use_kernels(KernelChoice::plain));
        for (std::size_t i = 0; i < 500; ++i) ref[i] = engine.evaluate1(&x[2 * i]);
        for (const KernelChoice k : {KernelChoice::sse2, KernelChoice::avx2}) {
            if (!use_kernels(k)) continue;
            for (std::size_t i = 0; i < 500; ++i) y[i] = engine.evaluate1(&x[2 * i]);
            CHECK(y == ref);
        }
        use_kernels(KernelChoice::best);
    }
}
