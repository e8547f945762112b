// The sample loops of a Mamdani inference (aggregation, centroid sums) and the vector exp of Gaussian
// fuzzification, compiled twice from one template: SSE2 (2 lanes, any x86-64) and AVX2 (4 lanes), picked once
// at run time. See simd.hpp for the vector types and the exp.
#include "kernels.hpp"

#include <cstring>

#include "simd.hpp"

namespace fpid::fuzzy::detail {

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"  // 4-lane kernels run only inside AVX2 functions
namespace {
// The sample loops below are the hot spot of a Mamdani inference; see simd.hpp for how they are compiled.
using simd::lanes;
using simd::load;
using simd::splat;
using simd::v2d;
using simd::v2i;
using simd::v4d;
using simd::v4i;
using simd::vmax;

// Eight lanes of sums reduced in a fixed order.
template <class V>
__attribute__((always_inline)) inline void reduce8(const V* t, const V* s, double& total, double& moment) {
    double tl[8], sl[8];
    std::memcpy(tl, t, sizeof tl);
    std::memcpy(sl, s, sizeof sl);
    total = ((tl[0] + tl[1]) + (tl[2] + tl[3])) + ((tl[4] + tl[5]) + (tl[6] + tl[7]));
    moment = ((sl[0] + sl[1]) + (sl[2] + sl[3])) + ((sl[4] + sl[5]) + (sl[6] + sl[7]));
}

// Sums of a and a * z in eight interleaved lanes, reduced in a fixed order. n is a multiple of 8; padded samples
// hold a = 0 and add nothing.
template <class V>
__attribute__((always_inline)) inline void centroid_sums_impl(const double* a, const double* z, std::size_t n,
                                                             double& total, double& moment) {
    constexpr std::size_t L = lanes<V>::value, B = 8 / L;
    V t[B], s[B];
    for (std::size_t b = 0; b < B; ++b) t[b] = s[b] = splat<V>(0.0);
    for (std::size_t k = 0; k < n; k += 8)
        for (std::size_t b = 0; b < B; ++b) {
            const V x = load<V>(a + k + b * L);
            t[b] += x;
            s[b] += x * load<V>(z + k + b * L);
        }
    reduce8(t, s, total, moment);
}

// a[k] = max_t imp(level_t, table_t[k]) over the active terms, for k < n (a multiple of 8). Eight samples stay in
// registers across all terms, so each is stored once.
template <class V, bool ImpMin>
__attribute__((always_inline)) inline void aggregate_max_impl(double* __restrict a, const double* const* tables,
                                                             const double* levels, std::size_t n_terms, std::size_t n,
                                                             const double* z, double& total, double& moment) {
    constexpr std::size_t L = lanes<V>::value, B = 8 / L;
    V t_sum[B], s_sum[B];
    for (std::size_t b = 0; b < B; ++b) t_sum[b] = s_sum[b] = splat<V>(0.0);
    for (std::size_t k = 0; k < n; k += 8) {
        V acc[B];
        for (std::size_t b = 0; b < B; ++b) acc[b] = splat<V>(0.0);
        for (std::size_t t = 0; t < n_terms; ++t) {
            const V lv = splat<V>(levels[t]);
            for (std::size_t b = 0; b < B; ++b) {
                const V x = load<V>(tables[t] + k + b * L);
                acc[b] = vmax(acc[b], ImpMin ? (x < lv ? x : lv) : x * lv);
            }
        }
        std::memcpy(a + k, acc, sizeof acc);
        // The centroid's sums ride along, in the lane order of centroid_sums_impl, so they are the same bits.
        for (std::size_t b = 0; b < B; ++b) {
            t_sum[b] += acc[b];
            s_sum[b] += acc[b] * load<V>(z + k + b * L);
        }
    }
    reduce8(t_sum, s_sum, total, moment);
}

// out[k] = exp(in[k]) for in[k] <= 0; lanes and the scalar tail round identically.
template <class V, class I>
__attribute__((always_inline)) inline void exp_array_impl(const double* in, double* out, std::size_t n) {
    constexpr std::size_t L = lanes<V>::value;
    std::size_t k = 0;
    for (; k + L <= n; k += L) simd::store(out + k, simd::exp_nonpositive<V, I>(load<V>(in + k)));
    for (; k < n; ++k) out[k] = simd::exp_nonpositive(in[k]);
}

// Aggregation also returns the centroid's two sums of the set it wrote to `a`.
#define FPID_AGG_ARGS                                                                                 \
    double *a, const double *const *tables, const double *levels, std::size_t n_terms, std::size_t n, \
        const double *z, double &total, double &moment
#define FPID_AGG_PASS a, tables, levels, n_terms, n, z, total, moment
template <class V>
struct KernelSet {
    static void agg_min(FPID_AGG_ARGS) { aggregate_max_impl<V, true>(FPID_AGG_PASS); }
    static void agg_prod(FPID_AGG_ARGS) { aggregate_max_impl<V, false>(FPID_AGG_PASS); }
    static void sums(const double* a, const double* z, std::size_t n, double& total, double& moment) {
        centroid_sums_impl<V>(a, z, n, total, moment);
    }
    static void exps(const double* in, double* out, std::size_t n) { exp_array_impl<V, v2i>(in, out, n); }
};

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__)) && !defined(FPID_NO_AVX2)
#define FPID_AVX2 __attribute__((target("avx2")))
FPID_AVX2 void agg_min_avx2(FPID_AGG_ARGS) { aggregate_max_impl<v4d, true>(FPID_AGG_PASS); }
FPID_AVX2 void agg_prod_avx2(FPID_AGG_ARGS) { aggregate_max_impl<v4d, false>(FPID_AGG_PASS); }
FPID_AVX2 void sums_avx2(const double* a, const double* z, std::size_t n, double& total, double& moment) {
    centroid_sums_impl<v4d>(a, z, n, total, moment);
}
FPID_AVX2 void exps_avx2(const double* in, double* out, std::size_t n) { exp_array_impl<v4d, v4i>(in, out, n); }
#endif

// Plain loops: the same per-sample arithmetic and the same eight-lane summation order, no vector types.
template <bool ImpMin>
void agg_plain(FPID_AGG_ARGS) {
    double t8[8] = {0, 0, 0, 0, 0, 0, 0, 0}, s8[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    for (std::size_t k = 0; k < n; ++k) {
        double acc = 0.0;
        for (std::size_t t = 0; t < n_terms; ++t) {
            const double x = tables[t][k], lv = levels[t];
            const double v = ImpMin ? (x < lv ? x : lv) : x * lv;
            acc = acc < v ? v : acc;
        }
        a[k] = acc;
        t8[k % 8] += acc;
        s8[k % 8] += acc * z[k];
    }
    reduce8(t8, s8, total, moment);
}
void sums_plain(const double* a, const double* z, std::size_t n, double& total, double& moment) {
    double t8[8] = {0, 0, 0, 0, 0, 0, 0, 0}, s8[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    for (std::size_t k = 0; k < n; ++k) {
        t8[k % 8] += a[k];
        s8[k % 8] += a[k] * z[k];
    }
    reduce8(t8, s8, total, moment);
}
void exps_plain(const double* in, double* out, std::size_t n) {
    for (std::size_t k = 0; k < n; ++k) out[k] = simd::exp_nonpositive(in[k]);
}

const Kernels kPlain{agg_plain<true>, agg_plain<false>, sums_plain, exps_plain};
const Kernels kSse2{KernelSet<v2d>::agg_min, KernelSet<v2d>::agg_prod, KernelSet<v2d>::sums, KernelSet<v2d>::exps};
#ifdef FPID_AVX2
const Kernels kAvx2{agg_min_avx2, agg_prod_avx2, sums_avx2, exps_avx2};
#endif

const Kernels* best_kernels() {
#ifdef FPID_AVX2
    if (__builtin_cpu_supports("avx2")) return &kAvx2;
#endif
    return &kSse2;
}

const Kernels* active = nullptr;

}  // namespace

const Kernels& kernels() {
    static const Kernels* best = best_kernels();
    return active ? *active : *best;
}

bool use_kernels(KernelChoice choice) {
    switch (choice) {
        case KernelChoice::plain: active = &kPlain; return true;
        case KernelChoice::sse2: active = &kSse2; return true;
        case KernelChoice::avx2:
#ifdef FPID_AVX2
            if (!__builtin_cpu_supports("avx2")) return false;
            active = &kAvx2;
            return true;
#else
            return false;
#endif
        case KernelChoice::best: active = nullptr; return true;
    }
    return false;
}

#pragma GCC diagnostic pop

}  // namespace fpid::fuzzy::detail
