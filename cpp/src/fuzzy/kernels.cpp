// The sample loops of a Mamdani inference (aggregation, centroid sums) and the vector exp of Gaussian
// fuzzification, compiled from one template for SSE2 (2 lanes, any x86-64), AVX2 (4 lanes) and AVX-512F
// (8 lanes), picked once at run time (or by FPID_KERNEL). See simd.hpp for the vector types and the exp.
//
// Contraction of a * b + c into one FMA is off for this file: AVX-512F implies FMA, and a fused multiply-add
// rounds once where the SSE2 and AVX2 kernels (which have no FMA) round twice, so the 8-lane kernels would give
// other bits. Before the includes, so that the inlined helpers of simd.hpp are compiled the same way.
#if defined(__clang__)
#pragma clang fp contract(off)
#elif defined(__GNUC__)
#pragma GCC optimize("fp-contract=off")
#endif

#include "kernels.hpp"

#include <cstdlib>
#include <cstring>
#include <initializer_list>

#include "fpid/fuzzy/engine.hpp"
#include "lanes.hpp"
#include "simd.hpp"

namespace fpid::fuzzy::detail {

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"  // 4- and 8-lane kernels run only inside AVX2 / AVX-512 functions
namespace {
// The sample loops below are the hot spot of a Mamdani inference; see simd.hpp for how they are compiled.
using simd::lanes;
using simd::load;
using simd::splat;
using simd::v2d;
using simd::v2i;
using simd::v4d;
using simd::v4i;
using simd::v8d;
using simd::v8i;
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

// Samples k .. k + 8M of a[k] = max_t imp(level_t, table_t[k]) over the active terms; they stay in registers
// across all terms, so each is stored once. The centroid's sums ride along, in the lane order of
// centroid_sums_impl (lane j of the eight sums every sample k = j mod 8, k ascending), so they are the same bits.
template <class V, bool ImpMin, std::size_t M>
__attribute__((always_inline)) inline void aggregate_blocks(double* __restrict a, const double* const* tables,
                                                           const double* levels, std::size_t n_terms, std::size_t k,
                                                           const double* z, V* t_sum, V* s_sum) {
    constexpr std::size_t L = lanes<V>::value, B = 8 / L;
    V acc[M * B];
    for (std::size_t j = 0; j < M * B; ++j) acc[j] = splat<V>(0.0);
    for (std::size_t t = 0; t < n_terms; ++t) {
        const V lv = splat<V>(levels[t]);
        for (std::size_t j = 0; j < M * B; ++j) {
            const V x = load<V>(tables[t] + k + j * L);
            acc[j] = vmax(acc[j], ImpMin ? (x < lv ? x : lv) : x * lv);
        }
    }
    // One vector store each: GCC copies a memcpy of the whole array through the stack in 16-byte pieces, whose
    // loads wait on the 32- or 64-byte stores they overlap (a store-forwarding stall per block, about a third of
    // the aggregation's time on the paper FLC), and it then keeps the sums in memory too.
    for (std::size_t j = 0; j < M * B; ++j) simd::store(a + k + j * L, acc[j]);
    for (std::size_t m = 0; m < M; ++m)
        for (std::size_t b = 0; b < B; ++b) {
            t_sum[b] += acc[m * B + b];
            s_sum[b] += acc[m * B + b] * load<V>(z + k + 8 * m + b * L);
        }
}

// a[k] for k < n (a multiple of 8), and the centroid's sums of it. With 8 lanes one block of 8 samples is a single
// chain of max operations through the terms: two blocks at a time give the CPU two chains to overlap.
template <class V, bool ImpMin>
__attribute__((always_inline)) inline void aggregate_max_impl(double* __restrict a, const double* const* tables,
                                                             const double* levels, std::size_t n_terms, std::size_t n,
                                                             const double* z, double& total, double& moment) {
    constexpr std::size_t B = 8 / lanes<V>::value, U = B == 1 ? 2 : 1;
    V t_sum[B], s_sum[B];
    for (std::size_t b = 0; b < B; ++b) t_sum[b] = s_sum[b] = splat<V>(0.0);
    std::size_t k = 0;
    for (; k + 8 * U <= n; k += 8 * U) aggregate_blocks<V, ImpMin, U>(a, tables, levels, n_terms, k, z, t_sum, s_sum);
    for (; k < n; k += 8) aggregate_blocks<V, ImpMin, 1>(a, tables, levels, n_terms, k, z, t_sum, s_sum);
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
// One kernel set of V-lane vectors, its functions compiled with ATTR (a target attribute, or nothing for the
// baseline): the helpers above are inlined into them and so use that instruction set. Only pointers cross
// into these functions, so no vector is passed between code of two instruction sets.
#define FPID_KERNEL_SET(NAME, ATTR, V, I)                                                              \
    struct NAME {                                                                                      \
        ATTR static void agg_min(FPID_AGG_ARGS) { aggregate_max_impl<V, true>(FPID_AGG_PASS); }        \
        ATTR static void agg_prod(FPID_AGG_ARGS) { aggregate_max_impl<V, false>(FPID_AGG_PASS); }      \
        ATTR static void sums(const double* a, const double* z, std::size_t n, double& total,          \
                              double& moment) {                                                        \
            centroid_sums_impl<V>(a, z, n, total, moment);                                             \
        }                                                                                              \
        ATTR static void exps(const double* in, double* out, std::size_t n) {                          \
            exp_array_impl<V, I>(in, out, n);                                                          \
        }                                                                                              \
        ATTR static void grid(const GridLanes& g) { grid_lanes_dispatch<V>(g); }                       \
        ATTR static void levels(const GridLanes& g, double* lv) { levels_lanes_dispatch<V>(g, lv); }    \
        ATTR static void gauss(const double* x, std::size_t n, const double* c, const double* den,     \
                               std::size_t m, double* out, std::size_t stride) {                       \
            gauss_lanes_impl<V, I, false>(x, n, c, den, m, out, stride);                               \
        }                                                                                              \
        ATTR static void gauss_columns(const double* x, std::size_t n, const double* c,                \
                                       const double* den, std::size_t m, double* out,                  \
                                       std::size_t stride) {                                           \
            gauss_lanes_impl<V, I, true>(x, n, c, den, m, out, stride);                                \
        }                                                                                              \
    };
FPID_KERNEL_SET(Sse2, , v2d, v2i)

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__)) && !defined(FPID_NO_AVX2)
#define FPID_AVX2 __attribute__((target("avx2")))
FPID_KERNEL_SET(Avx2, FPID_AVX2, v4d, v4i)
#endif

// AVX-512F only (no BW/DQ/VL): the 64-bit integer shifts and adds of the exp and the compares and blends of the
// aggregation all exist in the foundation set, which every AVX-512 CPU has.
#if defined(FPID_AVX2) && !defined(FPID_NO_AVX512)
#define FPID_AVX512 __attribute__((target("avx512f")))
FPID_KERNEL_SET(Avx512, FPID_AVX512, v8d, v8i)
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

void grid_plain(const GridLanes& g) { grid_lanes_dispatch<double>(g); }
void levels_plain(const GridLanes& g, double* lv) { levels_lanes_dispatch<double>(g, lv); }
template <bool Column>
void gauss_plain(const double* x, std::size_t n, const double* c, const double* den, std::size_t m, double* out,
                 std::size_t stride) {
    gauss_lanes_impl<double, std::int64_t, Column>(x, n, c, den, m, out, stride);
}

const Kernels kPlain{agg_plain<true>, agg_plain<false>, sums_plain,        exps_plain,
                     grid_plain,      levels_plain,     gauss_plain<false>, gauss_plain<true>};
#define FPID_KERNELS_OF(NAME)                                                                                   \
    Kernels {                                                                                                   \
        NAME::agg_min, NAME::agg_prod, NAME::sums, NAME::exps, NAME::grid, NAME::levels, NAME::gauss,           \
            NAME::gauss_columns                                                                                 \
    }
const Kernels kSse2 = FPID_KERNELS_OF(Sse2);
#ifdef FPID_AVX2
const Kernels kAvx2 = FPID_KERNELS_OF(Avx2);
#endif
#ifdef FPID_AVX512
const Kernels kAvx512 = FPID_KERNELS_OF(Avx512);
#endif

// The set of a choice, or nullptr when this build or CPU has none (best: the widest there is).
const Kernels* kernels_of(KernelChoice choice) {
    switch (choice) {
        case KernelChoice::plain: return &kPlain;
        case KernelChoice::sse2: return &kSse2;
        case KernelChoice::avx2:
#ifdef FPID_AVX2
            if (__builtin_cpu_supports("avx2")) return &kAvx2;
#endif
            return nullptr;
        case KernelChoice::avx512:
#ifdef FPID_AVX512
            if (__builtin_cpu_supports("avx512f")) return &kAvx512;
#endif
            return nullptr;
        case KernelChoice::best:
            for (const KernelChoice c : {KernelChoice::avx512, KernelChoice::avx2})
                if (const Kernels* k = kernels_of(c)) return k;
            return &kSse2;
    }
    return nullptr;
}

constexpr const char* kNames[] = {"plain", "sse2", "avx2", "avx512", "best"};
constexpr KernelChoice kChoices[] = {KernelChoice::plain, KernelChoice::sse2, KernelChoice::avx2,
                                     KernelChoice::avx512, KernelChoice::best};

// FPID_KERNEL names the set for the whole process (tests and benchmarks of one width); a name this build or CPU
// cannot run, or none, means the widest one: kernel_name() tells which runs.
const Kernels* initial_kernels() {
    const char* env = std::getenv("FPID_KERNEL");
    KernelChoice c = KernelChoice::best;
    if (env != nullptr) parse_kernel(env, c);
    const Kernels* k = kernels_of(c);
    return k ? k : kernels_of(KernelChoice::best);
}

const Kernels* active = nullptr;

const Kernels*& chosen() {
    static const Kernels* k = initial_kernels();
    return k;
}

}  // namespace

const Kernels& kernels() { return active ? *active : *chosen(); }

bool use_kernels(KernelChoice choice) {
    if (choice == KernelChoice::best) {
        active = nullptr;  // back to what FPID_KERNEL or the CPU chose
        return true;
    }
    const Kernels* k = kernels_of(choice);
    if (k) active = k;
    return k != nullptr;
}

bool kernels_available(KernelChoice choice) { return kernels_of(choice) != nullptr; }

bool parse_kernel(const char* name, KernelChoice& choice) {
    for (std::size_t i = 0; i < sizeof kChoices / sizeof kChoices[0]; ++i)
        if (std::strcmp(name, kNames[i]) == 0) {
            choice = kChoices[i];
            return true;
        }
    return false;
}

const char* kernel_name() {
    const Kernels* k = &kernels();
    for (std::size_t i = 0; i + 1 < sizeof kChoices / sizeof kChoices[0]; ++i)
        if (k == kernels_of(kChoices[i])) return kNames[i];
    return "?";
}

#pragma GCC diagnostic pop

}  // namespace fpid::fuzzy::detail

const char* fpid::fuzzy::simd_kernel() { return detail::kernel_name(); }
