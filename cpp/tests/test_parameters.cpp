// Parameter maps and the in-place engine: the same bits as a system compiled anew, nothing allocated per
// candidate, the engine unchanged by a refused vector, and population costs with per-row fuzzy systems equal
// to rollouts of controllers built on those systems.
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <new>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <doctest/doctest.h>

#include "../src/fuzzy/kernels.hpp"
#include "fpid/control/controllers.hpp"
#include "fpid/fuzzy/parameters.hpp"
#include "fpid/fuzzy/presets.hpp"
#include "fpid/rollout/population.hpp"

// Every allocation of this test executable is counted, so a test can assert that a call made none.
namespace {
std::atomic<long> g_allocations{0};
}
// Every form of new and delete is replaced, so that each pair meets (a sanitizer checks they do).
void* operator new(std::size_t n) {
    ++g_allocations;
    if (void* p = std::malloc(n ? n : 1)) return p;
    throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
    ++g_allocations;
    return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
// GCC sees free() on memory from an operator new and warns, although this file replaces both together (the
// new above takes it from malloc); the pair is consistent, the warning a false positive.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

using namespace fpid;
using namespace fpid::fuzzy;

namespace {

ParameterLink link(ParameterKind kind, std::size_t a, std::size_t b, std::size_t k, long source, double scale = 1.0,
                   double offset = 0.0) {
    ParameterLink l;
    l.slot.kind = kind;
    if (kind == ParameterKind::input_mf || kind == ParameterKind::output_mf) {
        l.slot.variable = a;
        l.slot.set = b;
        l.slot.k = k;
    } else {
        l.slot.rule = a;
        l.slot.output = b;
    }
    l.source = source;
    l.scale = scale;
    l.offset = offset;
    return l;
}

// The preset's space (sets, and with `rules` every consequent), plus every rule's weight (x[61 + r]) with rules.
ParameterMap paper_map(const FisSpec& spec, bool rules) {
    std::vector<ParameterLink> links = paper_flc_parameters(rules).links();
    if (!rules) return ParameterMap(links, 12, spec);
    for (std::size_t r = 0; r < 49; ++r) links.push_back(link(ParameterKind::weight, r, 0, 0, static_cast<long>(61 + r)));
    return ParameterMap(links, 110, spec);
}

std::vector<double> random_x(std::mt19937_64& g, bool rules) {
    std::uniform_real_distribution<double> sigma(0.05, 0.5), centre(-1.2, 0.0), term(0.5, 7.5), weight(-0.2, 1.2);
    std::vector<double> x;
    for (int v = 0; v < 3; ++v) {
        x.push_back(sigma(g));
        for (int m = 0; m < 3; ++m) x.push_back(centre(g));
    }
    if (rules) {
        for (int r = 0; r < 49; ++r) x.push_back(term(g));
        for (int r = 0; r < 49; ++r) x.push_back(weight(g));
    }
    return x;
}

// Same bits on inputs over and beyond the range (clamped), grid path and trace (general path) both.
bool same_outputs(const Engine& a, const Engine& b) {
    bool same = true;
    for (int i = -12; i <= 12; ++i)
        for (int j = -12; j <= 12; ++j) {
            const double x[2] = {i / 10.0 + 0.013, j / 10.0 - 0.007};
            same = same && a.evaluate1(x) == b.evaluate1(x) && a.trace(x).outputs[0] == b.trace(x).outputs[0];
        }
    return same;
}

EngineOptions clamped() {
    EngineOptions o;
    o.clamp_inputs = true;
    return o;
}

}  // namespace

TEST_CASE("an engine changed in place evaluates to the bits of one compiled from the changed spec") {
    std::mt19937_64 g(11);
    for (const bool rules : {false, true}) {
        const FisSpec spec = paper_flc();
        const ParameterMap map = paper_map(spec, rules);
        Engine inplace(spec, clamped());
        for (int trial = 0; trial < 20; ++trial) {
            const std::vector<double> x = random_x(g, rules);
            inplace.set_parameters(map, x.data());
            FisSpec changed = spec;
            map.apply(x.data(), changed);
            const Engine fresh(changed, clamped());
            CHECK(same_outputs(inplace, fresh));
        }
    }
}

namespace {
std::uint64_t bits(double x) {
    std::uint64_t b;
    std::memcpy(&b, &x, sizeof b);
    return b;
}

// evaluate_systems on the points x (2 per point) split by counts over `systems`, against each system's
// evaluate_many on its own points, bit for bit.
bool systems_match(const std::vector<const Engine*>& systems, const std::vector<std::size_t>& counts,
                   const std::vector<double>& x) {
    std::size_t n = 0;
    for (std::size_t c : counts) n += c;
    REQUIRE(x.size() >= 2 * n);
    std::vector<double> y(n), ref(n);
    Engine::evaluate_systems(systems.data(), counts.data(), systems.size(), x.data(), y.data());
    for (std::size_t s = 0, p = 0; s < systems.size(); p += counts[s++])
        systems[s]->evaluate_many(x.data() + 2 * p, counts[s], ref.data() + p);
    bool same = true;
    for (std::size_t p = 0; p < n; ++p) same = same && bits(y[p]) == bits(ref[p]);
    return same;
}

// The paper FLC with triangles for the input sets, and a map that moves some of their corners.
std::pair<FisSpec, ParameterMap> triangle_flc() {
    FisSpec spec = paper_flc();
    for (Variable& v : spec.inputs)
        for (MembershipFunction& mf : v.mfs) {
            const double c = mf.params[1];
            mf.type = MFType::trimf;
            mf.params = {c - 0.4, c, c + 0.4};
        }
    std::vector<ParameterLink> links;
    for (std::size_t v = 0; v < 2; ++v)
        for (std::size_t m = 0; m < 7; m += 2) links.push_back(link(ParameterKind::input_mf, v, m, 1, static_cast<long>(4 * v + m / 2)));
    return {spec, ParameterMap(links, 8, spec)};
}
}  // namespace

TEST_CASE("evaluate_systems gives each system's evaluate_many bits, on every kernel set") {
    using fpid::fuzzy::detail::KernelChoice;
    std::mt19937_64 g(17);
    std::uniform_real_distribution<double> u(-1.3, 1.3);
    std::vector<double> x(2 * 400);
    for (double& v : x) v = u(g);
    const FisSpec spec = paper_flc();
    const auto [tri_spec, tri_map] = triangle_flc();
    for (const KernelChoice k : {KernelChoice::plain, KernelChoice::sse2, KernelChoice::avx2, KernelChoice::avx512}) {
        if (!fpid::fuzzy::detail::use_kernels(k)) continue;
        CAPTURE(static_cast<int>(k));
        for (const bool rules : {false, true}) {
            // Copies of one engine, their sets (and with `rules` their consequents and weights) set apart.
            const ParameterMap map = paper_map(spec, rules);
            const Engine base(spec, clamped());
            std::vector<Engine> e(5, base);
            for (Engine& s : e) s.set_parameters(map, random_x(g, rules).data());
            CHECK(e[1].shares_rules(e[2]) == !rules);
            CHECK(e[0].shares_rules(base) == !rules);
            const std::vector<const Engine*> sys = {&e[0], &e[1], &e[2], &e[3], &e[4]};
            for (const std::vector<std::size_t>& counts : std::vector<std::vector<std::size_t>>{
                     {6, 6, 6, 6, 6}, {6, 0, 13, 1, 7}, {1, 1, 1, 1, 1}, {0, 0, 0, 0, 0}, {48, 30, 6, 12, 64}})
                CHECK(systems_match(sys, counts, x));
            // One system repeated, and the same systems again after one of them changed (the lanes keep the
            // sets laid out per point between calls: the change must reach them).
            CHECK(systems_match({&e[2], &e[2], &e[0]}, {12, 6, 18}, x));
            CHECK(systems_match(sys, {6, 6, 6, 6, 6}, x));
            e[3].set_parameters(map, random_x(g, rules).data());
            CHECK(systems_match(sys, {6, 6, 6, 6, 6}, x));
            CHECK(systems_match(sys, {6, 6, 6, 12, 6}, x));
        }
        // Sets of another type than Gaussian: memberships point by point, each from its own system.
        const Engine tri(tri_spec, clamped());
        REQUIRE(tri.batches_many());
        std::vector<Engine> t(3, tri);
        for (Engine& s : t) {
            std::vector<double> c;
            for (int j = 0; j < 8; ++j) c.push_back(-1.0 + (j % 4) * 2.0 / 3.0 + 0.1 * u(g));
            s.set_parameters(tri_map, c.data());
        }
        CHECK(t[0].shares_rules(t[1]));
        CHECK(systems_match({&t[0], &t[1], &t[2]}, {6, 13, 6}, x));
        // Systems of different structures do not share their rules: each runs its points.
        const Engine paper(spec, clamped());
        CHECK(!t[0].shares_rules(paper));
        CHECK(systems_match({&t[0], &paper, &t[1]}, {6, 10, 7}, x));
    }
    fpid::fuzzy::detail::use_kernels(KernelChoice::best);
}

TEST_CASE("apply keeps centres ordered, rounds consequents half to even, clips weights, keeps NOT") {
    FisSpec spec = paper_flc();
    spec.rules[0].consequent[0] = -2;
    const ParameterMap map({link(ParameterKind::input_mf, 0, 0, 1, 0), link(ParameterKind::consequent, 0, 0, 0, 1),
                            link(ParameterKind::consequent, 1, 0, 0, 2), link(ParameterKind::weight, 2, 0, 0, 3)},
                           4, spec);
    const double x[4] = {0.5, 4.5, 99.0, 1.7};  // NB's centre moves past NS's, ZE's and PS's
    std::vector<double> expected;
    for (std::size_t m = 1; m < 7; ++m) expected.push_back(spec.inputs[0].mfs[m].params[1]);
    expected.insert(expected.begin() + 4, 0.5);
    map.apply(x, spec);
    std::vector<double> centres;
    for (const auto& mf : spec.inputs[0].mfs) centres.push_back(mf.params[1]);
    CHECK(centres == expected);
    CHECK(spec.rules[0].consequent[0] == -4);  // 4.5 rounds to 4, the NOT stays
    CHECK(spec.rules[1].consequent[0] == 7);   // clipped to the 7 terms
    CHECK(spec.rules[2].weight == 1.0);
}

TEST_CASE("apply sorts the points of an ordered set") {
    FisSpec spec = paper_flc();
    spec.inputs[0].mfs[0] = {"T", MFType::trimf, {-1.0, -0.5, 0.0}};
    const ParameterMap map({link(ParameterKind::input_mf, 0, 0, 0, 0)}, 1, spec);
    const double x[1] = {0.25};
    map.apply(x, spec);
    CHECK(spec.inputs[0].mfs[0].params == std::vector<double>{-0.5, 0.0, 0.25});
}

TEST_CASE("a refused vector leaves the engine as it was, and the message names the set") {
    const FisSpec spec = paper_flc();
    const ParameterMap map = paper_map(spec, false);
    Engine e(spec, clamped());
    const Engine before(spec, clamped());
    std::mt19937_64 g(3);
    std::vector<double> x = random_x(g, false);
    x[4] = -0.1;  // CE's sigma
    try {
        e.set_parameters(map, x.data());
        FAIL("a negative sigma was accepted");
    } catch (const std::invalid_argument& err) {
        CHECK(std::string(err.what()).find("inputs[1].mfs[0] 'NB' (gaussmf): sigma must be > 0") != std::string::npos);
    }
    x[4] = NAN;
    CHECK_THROWS_WITH_AS(e.set_parameters(map, x.data()), "x[4] must be finite, got nan", std::invalid_argument);
    CHECK(same_outputs(e, before));
    FisSpec other = spec;
    other.rules.pop_back();
    CHECK_FALSE(map.fits(other));
    CHECK_THROWS_AS(map.apply(x.data(), other), std::invalid_argument);
    FisSpec short_rule = spec;
    short_rule.rules[3].consequent.clear();  // not a valid system: apply must refuse it, not write past the end
    CHECK_FALSE(paper_map(spec, true).fits(short_rule));
}

TEST_CASE("a parameter map refuses slots that do not exist, repeats and bad sources") {
    const FisSpec spec = paper_flc();
    const auto refused = [&](std::vector<ParameterLink> links, std::size_t size, const char* says) {
        CHECK_THROWS_WITH_AS(ParameterMap(links, size, spec), doctest::Contains(says), std::invalid_argument);
    };
    refused({link(ParameterKind::input_mf, 2, 0, 0, 0)}, 1, "the system has 2 inputs");
    refused({link(ParameterKind::output_mf, 0, 7, 0, 0)}, 1, "the variable has 7 sets");
    refused({link(ParameterKind::input_mf, 0, 0, 2, 0)}, 1, "the set has 2 parameters");
    refused({link(ParameterKind::consequent, 49, 0, 0, 0)}, 1, "the system has 49 rules");
    refused({link(ParameterKind::consequent, 0, 1, 0, 0)}, 1, "the system has 1 outputs");
    refused({link(ParameterKind::weight, 0, 0, 0, 1)}, 1, "source must be -1 (a constant) or in [0, 1), got 1");
    refused({link(ParameterKind::weight, 0, 0, 0, 0, INFINITY)}, 1, "scale and offset must be finite");
    refused({link(ParameterKind::weight, 3, 0, 0, 0), link(ParameterKind::weight, 3, 0, 0, -1, 1.0, 0.5)}, 1,
            "weight(rule 3) is set twice");
}

TEST_CASE("set_parameters allocates nothing after its first call") {
    const FisSpec spec = paper_flc();
    for (const bool rules : {false, true}) {
        const ParameterMap map = paper_map(spec, rules);
        Engine e(spec, clamped());
        std::mt19937_64 g(5);
        std::vector<std::vector<double>> xs;
        for (int i = 0; i < 50; ++i) xs.push_back(random_x(g, rules));
        e.set_parameters(map, xs[0].data());
        const long before = g_allocations.load();
        for (const auto& x : xs) e.set_parameters(map, x.data());
        CHECK(g_allocations.load() == before);
    }
}

TEST_CASE("population costs with per-row fuzzy systems equal rollouts of controllers built on them") {
    RobotParams robot;
    Reference ref;
    for (int k = 0; k <= 150; ++k) {
        const double t = 0.1 * k;
        ref.t.push_back(t);
        ref.x.push_back(0.1 * t);
        ref.y.push_back(0.2 * std::sin(0.3 * t));
        ref.theta.push_back(std::atan2(0.06 * std::cos(0.3 * t), 0.1));
        ref.v.push_back(std::hypot(0.1, 0.06 * std::cos(0.3 * t)));
        ref.omega.push_back(0.0);
    }
    const Scenario s{ref, {0.0, -0.05, 0.0}, {}, 1.0, std::nullopt};
    const FisSpec spec = paper_flc();
    const ParameterMap map = paper_map(spec, true);
    const auto base = std::make_shared<const Engine>(spec, clamped());
    std::mt19937_64 g(21);
    const std::size_t n = 6, d = 24 + map.size();
    std::vector<double> rows;
    for (std::size_t i = 0; i < n; ++i) {
        for (int k = 0; k < 24; ++k) rows.push_back(k % 4 == 0 ? 1.0 : k % 4 == 1 ? 0.05 : k % 4 == 2 ? -0.1 : -0.3);
        const std::vector<double> x = random_x(g, true);
        rows.insert(rows.end(), x.begin(), x.end());
    }
    const FuzzyPID proto(base, rows.data());
    const FlcTuning tuning{base, map};
    CostOptions o;
    o.threads = 2;
    const std::vector<double> c2 = evaluate_population({s}, proto, rows.data(), n, d, robot, o, &tuning);
    o.threads = 1;
    const std::vector<double> c1 = evaluate_population({s}, proto, rows.data(), n, d, robot, o, &tuning);
    for (std::size_t i = 0; i < n; ++i) {
        CHECK(c1[i] == c2[i]);
        FisSpec changed = spec;
        map.apply(rows.data() + i * d + 24, changed);
        FuzzyPID one(std::make_shared<const Engine>(changed, clamped()), rows.data() + i * d);
        const SimResult r = simulate(s.reference, one, robot, s.initial_pose);
        CHECK(c1[i] == (r.diverged ? o.divergence_cost : r.metrics.after_first_update.mse_path));
    }
    CHECK_THROWS_WITH_AS(evaluate_population({s}, proto, rows.data(), n, 24, robot, o, &tuning),
                         doctest::Contains("gains must have 134 columns for FuzzyPID and its fuzzy system"),
                         std::invalid_argument);
    const double pid_gains[18] = {};
    CHECK_THROWS_WITH_AS(evaluate_population({s}, LinearPID(pid_gains), rows.data(), n, 18 + map.size(), robot, o,
                                             &tuning),
                         "LinearPID has no fuzzy system to replace", std::invalid_argument);
}
