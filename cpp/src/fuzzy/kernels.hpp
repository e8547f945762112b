// Private: the engine's vector kernels, behind function pointers chosen once for the running CPU.
#pragma once

#include <cstddef>

namespace fpid::fuzzy::detail {

// aggregate_*: a[k] = max_t imp(levels[t], tables[t][k]) over n_terms terms, k < n (a multiple of 8), with
// imp = min or prod; also returns the centroid's sums total = sum a[k] and moment = sum a[k] z[k].
using AggregateFn = void (*)(double* a, const double* const* tables, const double* levels, std::size_t n_terms,
                             std::size_t n, const double* z, double& total, double& moment);
// The grid controller's rule firing, aggregation and centroid sums of n inferences at once (lanes.hpp).
constexpr std::size_t kMaxLaneTerms = 16;  // consequent terms the lane kernels hold; more go one at a time
struct GridLanes {
    const double* mu;  // mu[m * n + i]: membership m of inference i (memberships, NOT, hedges, neutral 1 and 0)
    std::size_t n;     // inferences, a multiple of 8
    const int* pair;        // rule q reads memberships pair[2 q], pair[2 q + 1] ...
    const double* weight;   // ... and has weight[q]; rules grouped by term
    const int* terms;       // the output's terms, n_terms <= kMaxLaneTerms
    std::size_t n_terms;
    const std::size_t* term_begin;  // term t's rules: [term_begin[t], term_begin[t + 1])
    const double* tables;           // term t's table: tables + t * stride, samples values
    std::size_t stride, samples;
    const double* z;  // the output's samples
    bool and_min, imp_min;
    double* total;   // per inference: sum of the aggregate ...
    double* moment;  // ... and of aggregate x z
};

struct Kernels {
    AggregateFn aggregate_min;
    AggregateFn aggregate_prod;
    // total = sum a[k], moment = sum a[k] z[k] for k < n (a multiple of 8), in a fixed lane order.
    void (*centroid_sums)(const double* a, const double* z, std::size_t n, double& total, double& moment);
    // out[k] = exp(in[k]) for in[k] <= 0.
    void (*exp_array)(const double* in, double* out, std::size_t n);
    void (*grid_lanes)(const GridLanes& g);
    // Only the rule firing of grid_lanes: levels[t n + i] = the level of the output's term t (g.terms[t]) for
    // inference i; g.tables, g.z, g.total and g.moment are not read.
    void (*levels_lanes)(const GridLanes& g, double* levels);
    // out[j stride + p] = exp(-(x[p] - c[j])^2 / den[j]) for j < m, p < n: Gaussian memberships, a row per set ...
    void (*gauss_lanes)(const double* x, std::size_t n, const double* c, const double* den, std::size_t m,
                        double* out, std::size_t stride);
    // ... and the same with a centre and width per point: c[j stride + p], den[j stride + p].
    void (*gauss_columns)(const double* x, std::size_t n, const double* c, const double* den, std::size_t m,
                          double* out, std::size_t stride);
};

// The kernels inference uses: the widest set this build and CPU run (AVX-512F, AVX2, else SSE2; FPID_NO_AVX2 and
// FPID_NO_AVX512 leave sets out of the build), or the one the environment variable FPID_KERNEL names (plain,
// sse2, avx2, avx512; best or a set this CPU cannot run: the widest), read at the first inference. Every set
// gives the same bits.
const Kernels& kernels();

// For tests and benchmarks of each set in one process: plain = scalar C++ loops with the same arithmetic and
// summation order, left to the compiler; sse2 / avx2 / avx512 = 2 / 4 / 8-lane vectors (false, and nothing
// changed, if this CPU or build has none); best = back to the start-up choice. Not thread-safe: call before any
// evaluation.
enum class KernelChoice { plain, sse2, avx2, avx512, best };
bool use_kernels(KernelChoice choice);
bool kernels_available(KernelChoice choice);
// name -> choice ("plain", "sse2", "avx2", "avx512", "best"); false for any other name.
bool parse_kernel(const char* name, KernelChoice& choice);
// The set kernels() returns now: "plain", "sse2", "avx2" or "avx512".
const char* kernel_name();

}  // namespace fpid::fuzzy::detail
