// Common include of the fpid microbenchmarks (Google Benchmark). Benchmarks register with FPID_BENCHMARK so the
// aggregates over the repetitions include min and max besides mean, median and stddev.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "../cpp/src/fuzzy/kernels.hpp"  // private: the kernel switch, to time each vector width in one run

namespace fpid_bench {

inline double stat_min(const std::vector<double>& v) { return v.empty() ? 0.0 : *std::min_element(v.begin(), v.end()); }
inline double stat_max(const std::vector<double>& v) { return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()); }

// Row-major n x dims points, uniform on [lo, hi]. Fixed seed: every run times the same inputs.
inline std::vector<double> uniform_points(std::size_t n, std::size_t dims, double lo, double hi,
                                          std::uint64_t seed = 20240601) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(lo, hi);
    std::vector<double> x(n * dims);
    for (double& v : x) v = u(rng);
    return x;
}

// Holds the kernel set of a benchmark argument (0 plain, 1 SSE2, 2 AVX2, 3 AVX-512; every set gives the same bits)
// while alive, and names it in the benchmark's label; `ok` is false, and the benchmark is skipped, where this CPU
// or build has none.
class KernelScope {
public:
    KernelScope(benchmark::State& state, std::int64_t arg) {
        using fpid::fuzzy::detail::KernelChoice;
        const KernelChoice choice[] = {KernelChoice::plain, KernelChoice::sse2, KernelChoice::avx2, KernelChoice::avx512};
        const char* const names[] = {"plain", "sse2", "avx2", "avx512"};
        ok = arg >= 0 && arg < 4 && fpid::fuzzy::detail::use_kernels(choice[arg]);
        if (ok) state.SetLabel(names[arg]);
        else state.SkipWithError("this kernel set is not available on this CPU or build");
    }
    ~KernelScope() { fpid::fuzzy::detail::use_kernels(fpid::fuzzy::detail::KernelChoice::best); }
    KernelScope(const KernelScope&) = delete;
    KernelScope& operator=(const KernelScope&) = delete;
    bool ok = false;
};

// Each iteration runs a() and then b(), timed apart, so a change of load falls on both; sets the counters
// <a_name> and <b_name> (mean wall times per iteration [ms]) and <ratio> = time of a / time of b.
template <class A, class B>
void time_pair(benchmark::State& state, A&& a, B&& b, const char* a_name, const char* b_name, const char* ratio) {
    using clock = std::chrono::steady_clock;
    double ta = 0, tb = 0;  // [s]
    for (auto _ : state) {
        const auto t0 = clock::now();
        a();
        const auto t1 = clock::now();
        b();
        const auto t2 = clock::now();
        ta += std::chrono::duration<double>(t1 - t0).count();
        tb += std::chrono::duration<double>(t2 - t1).count();
    }
    const double n = static_cast<double>(std::max<std::int64_t>(1, static_cast<std::int64_t>(state.iterations())));
    state.counters[a_name] = 1e3 * ta / n;
    state.counters[b_name] = 1e3 * tb / n;
    state.counters[ratio] = tb > 0 ? ta / tb : 0.0;
}

// time_pair of work(1) and work(threads): counters t1_ms, tT_ms and scaling = t1 / tT.
template <class Work>
void time_scaling(benchmark::State& state, Work&& work, int threads) {
    time_pair(state, [&] { work(1); }, [&] { work(threads); }, "t1_ms", "tT_ms", "scaling");
}

}  // namespace fpid_bench

// Registers fn like BENCHMARK and adds min and max to the aggregates; chain ->Arg(...) etc. as usual.
#define FPID_BENCHMARK(fn) \
    BENCHMARK(fn)->ComputeStatistics("min", ::fpid_bench::stat_min)->ComputeStatistics("max", ::fpid_bench::stat_max)
