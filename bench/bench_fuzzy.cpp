// Fuzzy engine microbenchmarks: the paper controller (Mohamed & Abbas, Table 1) as the closed loop uses it, the
// same controller with other operator families and hedges (the engine's general path), changing its sets and
// rules in place (what tuning the fuzzy system does per candidate), and made interval type-2.
//
// Inputs are drawn once from a fixed seed and cycled, so neither the compiler nor the branch predictor sees a
// constant input; the sets overlap everywhere on [-1, 1], so every point fires a realistic mix of rules.
#include <cstddef>
#include <vector>

#include "bench.hpp"
#include "fpid/fuzzy/engine.hpp"
#include "fpid/fuzzy/presets.hpp"
#include "fpid/fuzzy/type2.hpp"

namespace {

using fpid::fuzzy::Engine;
using fpid::fuzzy::EngineOptions;
using fpid::fuzzy::Sampling;

constexpr std::size_t kSinglePoints = 4096;  // power of two, so the cycling index wraps with a mask
constexpr std::size_t kBatchPoints = 100000;

Engine paper_engine(int samples, Sampling sampling) {
    EngineOptions o;
    o.samples = samples;
    o.sampling = sampling;
    o.clamp_inputs = true;  // as fpid_core.paper_flc() and the closed loop
    return Engine(fpid::fuzzy::paper_flc(), o);
}

// One inference per iteration of the timing loop, cycling through kSinglePoints inputs on [-1, 1]^2.
template <class E>
void time_single(benchmark::State& state, const E& engine) {
    const std::vector<double> x = fpid_bench::uniform_points(kSinglePoints, 2, -1.0, 1.0);
    double y = 0.0;
    std::size_t i = 0;
    for (auto _ : state) {
        engine.evaluate(&x[2 * i], &y);
        benchmark::DoNotOptimize(y);
        i = (i + 1) & (kSinglePoints - 1);
    }
}

// One inference per iteration. Args: output samples, sampling (0 = linspace as MATLAB, 1 = midpoint as
// fuzzylite). Inputs on [-1, 1], the domain bench/compare_peers.py times the peer libraries on.
void BM_paper_flc_single(benchmark::State& state) {
    const Engine engine = paper_engine(static_cast<int>(state.range(0)),
                                       state.range(1) ? Sampling::midpoint : Sampling::linspace);
    time_single(state, engine);
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
FPID_BENCHMARK(BM_paper_flc_single)->ArgNames({"samples", "midpoint"})->Args({101, 0})->Args({100, 1});

// Engine::evaluate_batch over 100,000 points. Arg: threads. Wall time, since the work is split over threads;
// items_per_second is points per second.
void BM_paper_flc_batch(benchmark::State& state) {
    const int threads = static_cast<int>(state.range(0));
    const Engine engine = paper_engine(101, Sampling::linspace);
    const std::vector<double> x = fpid_bench::uniform_points(kBatchPoints, 2, -1.0, 1.0);
    std::vector<double> y(kBatchPoints);
    for (auto _ : state) {
        engine.evaluate_batch(x.data(), kBatchPoints, y.data(), threads);
        benchmark::DoNotOptimize(y.data());
        benchmark::ClobberMemory();
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(kBatchPoints));
}
FPID_BENCHMARK(BM_paper_flc_batch)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

// BM_paper_flc_batch on 1 thread and on T in each iteration (fpid_bench::time_scaling): counters t1_ms, tT_ms and
// scaling = t1 / tT measured in one run. Arg: T.
void BM_paper_flc_batch_scaling(benchmark::State& state) {
    const Engine engine = paper_engine(101, Sampling::linspace);
    const std::vector<double> x = fpid_bench::uniform_points(kBatchPoints, 2, -1.0, 1.0);
    std::vector<double> y(kBatchPoints);
    fpid_bench::time_scaling(state, [&](int t) {
        engine.evaluate_batch(x.data(), kBatchPoints, y.data(), t);
        benchmark::DoNotOptimize(y.data());
        benchmark::ClobberMemory();
    }, static_cast<int>(state.range(0)));
}
FPID_BENCHMARK(BM_paper_flc_batch_scaling)->ArgName("threads")->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

// The vector kernels against plain loops in one run: the single inference of BM_paper_flc_single
// (101 samples, linspace) with kernel 0 = plain scalar loops, 1 = SSE2 (2 lanes), 2 = AVX2 (4 lanes), 3 = AVX-512
// (8 lanes; skipped where the CPU has none). All give the same bits; only the ratios between them mean anything
// (cpp/README.md records them).
void BM_paper_flc_kernels(benchmark::State& state) {
    const fpid_bench::KernelScope kernel(state, state.range(0));
    if (!kernel.ok) return;
    const Engine engine = paper_engine(101, Sampling::linspace);
    time_single(state, engine);
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
FPID_BENCHMARK(BM_paper_flc_kernels)->ArgName("kernel")->DenseRange(0, 3);

// Engine::evaluate_many of m points per call, cycling through kSinglePoints inputs: m = 6 is one fuzzy PID step
// (the per-point path), m >= 8 the lane path a lockstep population takes (6 x the rollouts stepping together,
// 120 for a population of 20). Args: m, kernel set (as BM_paper_flc_kernels). items_per_second: inferences.
void BM_paper_flc_many(benchmark::State& state) {
    const fpid_bench::KernelScope kernel(state, state.range(1));
    if (!kernel.ok) return;
    const Engine engine = paper_engine(101, Sampling::linspace);
    const std::size_t m = static_cast<std::size_t>(state.range(0));
    const std::vector<double> x = fpid_bench::uniform_points(kSinglePoints + m, 2, -1.0, 1.0);
    std::vector<double> y(m);
    std::size_t i = 0;
    for (auto _ : state) {
        engine.evaluate_many(&x[2 * i], m, y.data());
        benchmark::DoNotOptimize(y.data());
        i = (i + m) & (kSinglePoints - 1);
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * state.range(0));
}
FPID_BENCHMARK(BM_paper_flc_many)->ArgNames({"m", "kernel"})->ArgsProduct({{6, 8, 24, 60, 120}, {2, 3}});

// The paper controller with other operator families and hedges, in one run with the paper's own: variant 0 =
// the paper FLC (min/max, the fused grid path), 1 = the same sets and rules with Einstein AND and implication
// and Hamacher aggregation (the general, rule-by-rule path), 2 = 1 plus "very" on every first antecedent and
// "somewhat" on every consequent (hedged memberships and tabulated hedged sets). 101 samples, linspace.
void BM_families_single(benchmark::State& state) {
    using fpid::fuzzy::SNorm;
    using fpid::fuzzy::TNorm;
    fpid::fuzzy::FisSpec spec = fpid::fuzzy::paper_flc();
    if (state.range(0) >= 1) {
        spec.and_method = TNorm::einstein_product;
        spec.imp_method = TNorm::einstein_product;
        spec.agg_method = SNorm::hamacher_sum;
    }
    if (state.range(0) == 2)
        for (auto& rule : spec.rules) {
            rule.antecedent_hedge = {2.0, 1.0};
            rule.consequent_hedge = {0.5};
        }
    EngineOptions o;
    o.clamp_inputs = true;
    time_single(state, Engine(spec, o));
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
FPID_BENCHMARK(BM_families_single)->ArgName("variant")->Arg(0)->Arg(1)->Arg(2);

// Candidate vectors for the paper FLC's search space (fpid::fuzzy::paper_flc_parameters): sigmas in
// [0.08, 0.3], lower-half centres in [-1, 0], consequents in [1, 7]; fixed seed, cycled.
std::vector<double> paper_candidates(std::size_t n, bool with_rules) {
    const std::size_t d = with_rules ? 61 : 12;
    std::vector<double> x = fpid_bench::uniform_points(n, d, 0.0, 1.0, 3);
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t k = 0; k < d; ++k) {
            double& v = x[i * d + k];
            v = k >= 12 ? 1.0 + 6.0 * v : k % 4 == 0 ? 0.08 + 0.22 * v : -v;
        }
    return x;
}

// Engine::set_parameters on the paper FLC, one candidate per iteration. Arg: 0 = the input sets only (E and
// CE: 8 of the 12 entries), 1 = every set (the inputs' and the output's, whose 7 terms are tabulated anew on
// 101 samples), 2 = every set and the 49 consequents (the terms regrouped). The bound: 1 us for the
// paper FLC.
void BM_set_parameters(benchmark::State& state) {
    using fpid::fuzzy::ParameterKind;
    const bool rules = state.range(0) == 2;
    fpid::fuzzy::ParameterMap map = fpid::fuzzy::paper_flc_parameters(rules);
    if (state.range(0) == 0) {
        std::vector<fpid::fuzzy::ParameterLink> inputs;
        for (const auto& l : map.links())
            if (l.slot.kind == ParameterKind::input_mf) inputs.push_back(l);
        map = fpid::fuzzy::ParameterMap(inputs, 12, fpid::fuzzy::paper_flc());
    }
    Engine engine = paper_engine(101, Sampling::linspace);
    constexpr std::size_t kCandidates = 256;
    const std::vector<double> x = paper_candidates(kCandidates, rules);
    std::size_t i = 0;
    for (auto _ : state) {
        engine.set_parameters(map, &x[i * map.size()]);
        benchmark::ClobberMemory();
        i = (i + 1) & (kCandidates - 1);
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
FPID_BENCHMARK(BM_set_parameters)->ArgName("what")->Arg(0)->Arg(1)->Arg(2);

}  // namespace

namespace {

// The paper FLC as an interval type-2 system, next to its type-1 self on the same inputs (issue 15 asks a type-2
// inference at most 10x the type-1 one; bench/compare_engine.py reads these by name). Arg type: 1 the type-1
// engine; 2 type-2 with lower = upper (LowerScale 1, LowerLag 0: the same output, the full type-2 work); 3-6 a
// footprint of LowerScale 0.9, LowerLag 0.2 under every set, reduced by Karnik-Mendel, EKM, IASC, EIASC. 101
// linspace samples, inputs clamped, as the closed loop.
void BM_type2_paper_flc(benchmark::State& state) {
    EngineOptions o;
    o.clamp_inputs = true;
    const int type = static_cast<int>(state.range(0));
    if (type == 1) {
        time_single(state, Engine(fpid::fuzzy::paper_flc(), o));
    } else {
        fpid::fuzzy::LowerMF lower;
        if (type >= 3) lower = {0.9, {0.2}};
        fpid::fuzzy::Type2Spec spec = fpid::fuzzy::type2_from(fpid::fuzzy::paper_flc(), lower);
        if (type >= 3) spec.type_reduction = static_cast<fpid::fuzzy::TypeReduction>(type - 3);
        time_single(state, fpid::fuzzy::Type2Engine(spec, o));
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
FPID_BENCHMARK(BM_type2_paper_flc)->ArgName("type")->DenseRange(1, 6);

}  // namespace
