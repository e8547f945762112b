// Private: the engine's vector kernels, behind function pointers chosen once for the running CPU.
#pragma once

#include <cstddef>

namespace fpid::fuzzy::detail {

// aggregate_*: a[k] = max_t imp(levels[t], tables[t][k]) over n_terms terms, k < n (a multiple of 8), with
// imp = min or prod; also returns the centroid's sums total = sum a[k] and moment = sum a[k] z[k].
using AggregateFn = void (*)(double* a, const double* const* tables, const double* levels, std::size_t n_terms,
                             std::size_t n, const double* z, double& total, double& moment);
struct Kernels {
    AggregateFn aggregate_min;
    AggregateFn aggregate_prod;
    // total = sum a[k], moment = sum a[k] z[k] for k < n (a multiple of 8), in a fixed lane order.
    void (*centroid_sums)(const double* a, const double* z, std::size_t n, double& total, double& moment);
    // out[k] = exp(in[k]) for in[k] <= 0.
    void (*exp_array)(const double* in, double* out, std::size_t n);
};

// The kernels inference uses: AVX2 when the CPU has it (and FPID_NO_AVX2 is not defined), else SSE2.
const Kernels& kernels();

// For measuring the vector kernels against plain loops (bench/bench_fuzzy.cpp): plain = scalar C++ loops with
// the same arithmetic and summation order (the same bits), left to the compiler; sse2 = 2-lane vectors;
// avx2 = 4-lane vectors (false if this CPU or build has none). Not thread-safe: call before any evaluation.
enum class KernelChoice { plain, sse2, avx2, best };
bool use_kernels(KernelChoice choice);

}  // namespace fpid::fuzzy::detail
