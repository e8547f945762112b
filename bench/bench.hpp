// Common include of the fpid microbenchmarks (Google Benchmark). Benchmarks register with FPID_BENCHMARK so the
// aggregates over the repetitions include min and max besides mean, median and stddev.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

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

}  // namespace fpid_bench

// Registers fn like BENCHMARK and adds min and max to the aggregates; chain ->Arg(...) etc. as usual.
#define FPID_BENCHMARK(fn) \
    BENCHMARK(fn)->ComputeStatistics("min", ::fpid_bench::stat_min)->ComputeStatistics("max", ::fpid_bench::stat_max)
