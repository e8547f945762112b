// The engine's exp against the C library, and its scalar/vector agreement that keeps results reproducible.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <random>
#include <string>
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

namespace {
using fpid::fuzzy::detail::KernelChoice;

// A random Mamdani system: 1-3 inputs of 2-5 sets (Gaussian, through the vector exp, or triangular), 1-2
// outputs of 2-5 sets, random rules with weights, NOT and don't-care, min or prod, an odd sample count.
fpid::fuzzy::FisSpec random_system(std::mt19937_64& g) {
    using namespace fpid::fuzzy;
    std::uniform_real_distribution<double> u(0.0, 1.0);
    auto count = [&](int lo, int hi) { return lo + static_cast<int>(g() % static_cast<unsigned>(hi - lo + 1)); };
    auto variable = [&](bool gauss) {
        Variable v;
        v.lo = -1.0 - u(g);
        v.hi = 1.0 + u(g);
        const int n = count(2, 5);
        for (int j = 0; j < n; ++j) {
            const double c = v.lo + (v.hi - v.lo) * (j + 0.3 * u(g)) / (n - 1);
            MembershipFunction mf;
            mf.name = "m" + std::to_string(j);
            if (gauss) mf.params = {0.1 + 0.5 * u(g), c};
            else {
                mf.type = MFType::trimf;
                const double w = 0.2 + u(g);
                mf.params = {c - w, c, c + w};
            }
            v.mfs.push_back(mf);
        }
        return v;
    };
    FisSpec s;
    const bool gauss = u(g) < 0.7;
    for (int i = count(1, 3); i > 0; --i) s.inputs.push_back(variable(gauss));
    for (int o = count(1, 2); o > 0; --o) s.outputs.push_back(variable(u(g) < 0.5));
    s.and_method = u(g) < 0.5 ? AndMethod::min : AndMethod::prod;
    s.imp_method = u(g) < 0.5 ? ImpMethod::min : ImpMethod::prod;
    for (int r = count(3, 30); r > 0; --r) {
        Rule rule;
        for (const Variable& v : s.inputs) {
            const int m = count(0, static_cast<int>(v.mfs.size()));
            rule.antecedent.push_back(m != 0 && u(g) < 0.15 ? -m : m);
        }
        if (rule.antecedent[0] == 0) rule.antecedent[0] = 1;  // a rule must use an input
        for (const Variable& v : s.outputs) rule.consequent.push_back(count(1, static_cast<int>(v.mfs.size())));
        rule.weight = u(g) < 0.7 ? 1.0 : u(g);
        s.rules.push_back(rule);
    }
    return s;
}

// The outputs of `engine` at the points x (n_inputs each) under kernel set `k`.
std::vector<double> outputs_with(KernelChoice k, const fpid::fuzzy::Engine& engine, const std::vector<double>& x) {
    REQUIRE(fpid::fuzzy::detail::use_kernels(k));
    const std::size_t ni = engine.n_inputs(), no = engine.n_outputs(), n = x.size() / ni;
    std::vector<double> y(n * no);
    for (std::size_t i = 0; i < n; ++i) engine.evaluate(&x[i * ni], &y[i * no]);
    fpid::fuzzy::detail::use_kernels(KernelChoice::best);
    return y;
}

// evaluate_many over the points in groups of 1 to 13 gives evaluate()'s bits, under kernel set `k`.
void many_equals_single(KernelChoice k, const fpid::fuzzy::Engine& engine, const std::vector<double>& x) {
    const std::vector<double> ref = outputs_with(k, engine, x);
    REQUIRE(fpid::fuzzy::detail::use_kernels(k));
    const std::size_t ni = engine.n_inputs(), no = engine.n_outputs(), n = x.size() / ni;
    std::vector<double> y(n * no);
    for (std::size_t i = 0, group = 1; i < n; i += group, group = group % 13 + 1) {
        const std::size_t m = std::min(group, n - i);
        engine.evaluate_many(&x[i * ni], m, &y[i * no]);
    }
    fpid::fuzzy::detail::use_kernels(KernelChoice::best);
    bool same = true;
    for (std::size_t i = 0; same && i < y.size(); ++i) same = bits(y[i]) == bits(ref[i]);
    CHECK(same);
}

// Every kernel set this CPU runs gives the plain loops' bits (compared as integers: NaN payloads and -0 too).
void same_bits_every_kernel(const fpid::fuzzy::Engine& engine, const std::vector<double>& x) {
    const std::vector<double> ref = outputs_with(KernelChoice::plain, engine, x);
    for (const KernelChoice k : {KernelChoice::sse2, KernelChoice::avx2, KernelChoice::avx512}) {
        if (!fpid::fuzzy::detail::kernels_available(k)) {
            MESSAGE("kernel " << static_cast<int>(k) << " is not available on this CPU or build: skipped");
            continue;
        }
        const std::vector<double> y = outputs_with(k, engine, x);
        bool same = y.size() == ref.size();
        for (std::size_t i = 0; same && i < y.size(); ++i) same = bits(y[i]) == bits(ref[i]);
        CHECK(same);
        many_equals_single(k, engine, x);
    }
}
}  // namespace

TEST_CASE("the plain, SSE2, AVX2 and AVX-512 kernels give the same inference bits: paper FLC") {
    for (const auto imp : {fpid::fuzzy::ImpMethod::min, fpid::fuzzy::ImpMethod::prod}) {
        fpid::fuzzy::FisSpec spec = fpid::fuzzy::paper_flc();
        spec.imp_method = imp;
        fpid::fuzzy::EngineOptions o;
        o.clamp_inputs = true;
        const fpid::fuzzy::Engine engine(spec, o);
        std::mt19937_64 rng(7);
        std::uniform_real_distribution<double> u(-1.2, 1.2);
        std::vector<double> x(2 * 2000);
        for (double& v : x) v = u(rng);
        same_bits_every_kernel(engine, x);
    }
}

TEST_CASE("the kernels give the same inference bits: random systems") {
    std::mt19937_64 g(2024);
    for (int sys = 0; sys < 60; ++sys) {
        const fpid::fuzzy::FisSpec spec = random_system(g);
        fpid::fuzzy::EngineOptions o;
        o.samples = 17 + static_cast<int>(g() % 200);
        o.sampling = g() % 2 ? fpid::fuzzy::Sampling::midpoint : fpid::fuzzy::Sampling::linspace;
        const fpid::fuzzy::Engine engine(spec, o);
        std::uniform_real_distribution<double> u(-2.5, 2.5);
        std::vector<double> x(spec.inputs.size() * 300);
        for (double& v : x) v = u(g);
        same_bits_every_kernel(engine, x);
    }
}

TEST_CASE("the kernels give the same inference bits: stepped sampling, outputs of their own samples and methods") {
    using namespace fpid::fuzzy;
    std::mt19937_64 g(2027);
    const Defuzz methods[] = {Defuzz::centroid, Defuzz::fl_bisector, Defuzz::fl_mom, Defuzz::bisector, Defuzz::lom};
    for (int sys = 0; sys < 40; ++sys) {
        FisSpec spec = random_system(g);
        for (std::size_t o = 0; o < spec.outputs.size(); ++o) {
            spec.output_samples.push_back(g() % 3 == 0 ? 0 : 9 + static_cast<int>(g() % 150));
            spec.output_defuzz.push_back(methods[g() % 5]);
        }
        EngineOptions opt;
        opt.samples = 17 + static_cast<int>(g() % 100);
        opt.sampling = sys % 2 ? Sampling::stepped : Sampling::midpoint;
        const Engine engine(spec, opt);
        std::uniform_real_distribution<double> u(-2.5, 2.5);
        std::vector<double> x(spec.inputs.size() * 300);
        for (double& v : x) v = u(g);
        same_bits_every_kernel(engine, x);
    }
}

TEST_CASE("FPID_KERNEL names a kernel set; use_kernels switches and comes back") {
    using fpid::fuzzy::detail::kernel_name;
    using fpid::fuzzy::detail::parse_kernel;
    KernelChoice c = KernelChoice::best;
    CHECK(parse_kernel("avx512", c));
    CHECK(c == KernelChoice::avx512);
    CHECK(parse_kernel("plain", c));
    CHECK(c == KernelChoice::plain);
    CHECK_FALSE(parse_kernel("avx1024", c));
    CHECK(c == KernelChoice::plain);
    const std::string start = kernel_name();
    REQUIRE(fpid::fuzzy::detail::use_kernels(KernelChoice::plain));
    CHECK(std::string(kernel_name()) == "plain");
    REQUIRE(fpid::fuzzy::detail::use_kernels(KernelChoice::sse2));
    CHECK(std::string(kernel_name()) == "sse2");
    fpid::fuzzy::detail::use_kernels(KernelChoice::best);
    CHECK(kernel_name() == start);
    // Without FPID_KERNEL the widest set runs.
    if (std::getenv("FPID_KERNEL") == nullptr) {
        const char* widest = fpid::fuzzy::detail::kernels_available(KernelChoice::avx512) ? "avx512"
                             : fpid::fuzzy::detail::kernels_available(KernelChoice::avx2) ? "avx2" : "sse2";
        CHECK(start == widest);
    }
}
