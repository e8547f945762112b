// Private helpers for the engine's hot loops: short double vectors (GCC/Clang vector extensions) and an exp for
// non-positive arguments that gives bit-identical results as a scalar and lane by lane.
//
// Every kernel is written once over a type T (double, v2d, v4d or v8d) and compiled for 2-lane vectors on any
// machine and, on x86-64, for 4-lane vectors inside target("avx2") functions and 8-lane vectors inside
// target("avx512f") ones, picked at run time. No FMA contraction (AVX-512F brings FMA with it: kernels.cpp turns
// contraction off) and no reassociation, so every variant rounds the same way.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"  // 4- and 8-lane helpers are only ever inlined into AVX2 / AVX-512 functions

namespace fpid::simd {

typedef double v2d __attribute__((vector_size(16)));
typedef double v4d __attribute__((vector_size(32)));
typedef std::int64_t v2i __attribute__((vector_size(16)));
typedef std::int64_t v4i __attribute__((vector_size(32)));
typedef double v8d __attribute__((vector_size(64)));
typedef std::int64_t v8i __attribute__((vector_size(64)));

template <class V>
struct lanes {
    static constexpr std::size_t value = sizeof(V) / sizeof(double);
};

template <class V>
__attribute__((always_inline)) inline V load(const double* p) {
    V v;
    std::memcpy(&v, p, sizeof v);
    return v;
}
template <class V>
__attribute__((always_inline)) inline void store(double* p, V v) {
    std::memcpy(p, &v, sizeof v);
}
// As a shuffle of lane 0 for GCC, which compiles a lane-by-lane fill (or {x, x, ...}) of 8 lanes into 8 masked
// broadcasts instead of one broadcast (GCC 12); Clang makes one broadcast of either.
template <class V>
__attribute__((always_inline)) inline V splat(double x) {
#if defined(__clang__)
    V v;
    for (std::size_t j = 0; j < lanes<V>::value; ++j) v[j] = x;
    return v;
#else
    typedef std::int64_t Lane0 __attribute__((vector_size(sizeof(V))));
    return __builtin_shuffle(V{x}, Lane0{});
#endif
}
template <>
__attribute__((always_inline)) inline double splat<double>(double x) {
    return x;
}
template <class V>
__attribute__((always_inline)) inline V vmax(V a, V b) {
    return a < b ? b : a;
}
template <class V>
__attribute__((always_inline)) inline V vmin(V a, V b) {
    return b < a ? b : a;
}

// Bit patterns as 64-bit integers, for building 2^n.
__attribute__((always_inline)) inline std::int64_t bits(double x) {
    std::int64_t b;
    std::memcpy(&b, &x, sizeof b);
    return b;
}
__attribute__((always_inline)) inline double from_bits(std::int64_t b) {
    double x;
    std::memcpy(&x, &b, sizeof x);
    return x;
}
template <class V, class I>
__attribute__((always_inline)) inline I bits(V x) {
    I b;
    std::memcpy(&b, &x, sizeof b);
    return b;
}
template <class V, class I>
__attribute__((always_inline)) inline V from_bits(I b) {
    V x;
    std::memcpy(&x, &b, sizeof x);
    return x;
}

// Below this exp(x) is subnormal or zero; such lanes take std::exp.
constexpr double kExpLow = -708.0;

// exp(x) for x in [kExpLow, 0]: x = n ln2 + r with |r| <= ln2/2 (Cody-Waite split of ln2), a degree-13 Taylor
// polynomial for e^r (truncation error < 1e-17), and 2^n from the exponent bits. Within 1 ulp of the exact value.
template <class T, class I>
__attribute__((always_inline)) inline T exp_core(T x, T& t_out) {
    const T magic = splat<T>(6755399441055744.0);  // 1.5 * 2^52: adding it rounds to an integer
    const T t = x * splat<T>(1.4426950408889634074) + magic;
    const T n = t - magic;
    const T r = (x - n * splat<T>(6.93145751953125e-1)) - n * splat<T>(1.42860682030941723212e-6);
    // e^r = 1 + r (1 + r (1/2 + r h(r))): Horner for the three leading terms keeps the rounding of a plain Horner
    // scheme; h, the small tail 1/3! + ... + r^10/13!, by Estrin's scheme shortens the dependency chain.
    const T r2 = r * r, r4 = r2 * r2, r8 = r4 * r4;
    // splat<T> written out: through a lambda, GCC 12 builds each 8-lane constant with 8 masked broadcasts.
    const T p34 = splat<T>(1.0 / 6.0) + splat<T>(1.0 / 24.0) * r,
            p56 = splat<T>(1.0 / 120.0) + splat<T>(1.0 / 720.0) * r,
            p78 = splat<T>(1.0 / 5040.0) + splat<T>(1.0 / 40320.0) * r,
            p910 = splat<T>(1.0 / 362880.0) + splat<T>(1.0 / 3628800.0) * r,
            p1112 = splat<T>(1.0 / 39916800.0) + splat<T>(1.0 / 479001600.0) * r;
    const T q0 = p34 + p56 * r2, q1 = p78 + p910 * r2, q2 = p1112 + splat<T>(1.0 / 6227020800.0) * r2;
    const T h = (q0 + q1 * r4) + q2 * r8;
    const T p = splat<T>(1.0) + r * (splat<T>(1.0) + r * (splat<T>(0.5) + r * h));
    t_out = t;
    return p;
}

inline double exp_nonpositive(double x) {
    if (!(x >= kExpLow)) return std::exp(x);
    double t;
    const double p = exp_core<double, std::int64_t>(x, t);
    return p * from_bits((bits(t) - bits(6755399441055744.0) + 1023) << 52);
}

template <class V, class I>
__attribute__((always_inline)) inline V exp_nonpositive(V x) {
    V lo = x < splat<V>(kExpLow) ? splat<V>(kExpLow) : x;
    V t;
    const V p = exp_core<V, I>(lo, t);
    const I e = (bits<V, I>(t) - bits<V, I>(splat<V>(6755399441055744.0)) + 1023) << 52;
    V y = p * from_bits<V, I>(e);
    // One test for the whole vector (NaN counts as low): the per-lane fallback is rare.
    const I low = !(x >= splat<V>(kExpLow));
    // OR of the lanes through memory: GCC turns a loop over low[j] into one compare and branch per lane.
    std::int64_t l[lanes<V>::value];
    std::memcpy(l, &low, sizeof l);
    std::int64_t any = 0;
    for (std::size_t j = 0; j < lanes<V>::value; ++j) any |= l[j];
    if (any)
        for (std::size_t j = 0; j < lanes<V>::value; ++j)
            if (!(x[j] >= kExpLow)) y[j] = std::exp(x[j]);
    return y;
}

}  // namespace fpid::simd

#pragma GCC diagnostic pop
