// Private: the grid controller's inference with one inference per vector lane, for Engine::evaluate_many of many
// points (a lockstep population's six inferences per rollout and sample). Compiled into each kernel set of
// kernels.cpp, with contraction off as the rest of it.
//
// Per sample k the aggregate of inference i is max_t imp(level[t][i], table_t[k]), so the lanes of one vector
// share the table value (one broadcast) and differ in the levels; the centroid's sums are kept, for each
// inference, in the eight partial sums of the sample-lane kernels (sample k into sum k mod 8, k ascending) and
// reduced in their order, so each inference gets the bits of the one-at-a-time path. The per-sample layout of
// aggregate_max_impl would instead run the rule firing, the level bookkeeping and a kernel call per inference.
#pragma once

#include <cstddef>

#include "kernels.hpp"
#include "simd.hpp"

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"  // 4- and 8-lane helpers are only ever inlined into AVX2 / AVX-512 functions

namespace fpid::fuzzy::detail {

// out[j stride + p] = exp(-(x[p] - c_j)^2 / den_j): fuzzify()'s Gaussian memberships, element by element the same
// arithmetic and the same exp (a lane and the scalar tail round alike), for m sets and n points. c_j, den_j are
// c[j], den[j], or with Column (points of several systems, each with its own sets) c[j stride + p], den[j stride + p].
template <class V, class I, bool Column>
__attribute__((always_inline)) inline void gauss_lanes_impl(const double* x, std::size_t n, const double* c,
                                                           const double* den, std::size_t m, double* out,
                                                           std::size_t stride) {
    using simd::load;
    using simd::splat;
    constexpr std::size_t L = simd::lanes<V>::value;
    for (std::size_t j = 0; j < m; ++j) {
        const std::size_t row = j * stride;
        std::size_t p = 0;
        for (; p + L <= n; p += L) {
            const V d = load<V>(x + p) - (Column ? load<V>(c + row + p) : splat<V>(c[j]));
            const V a = -(d * d) / (Column ? load<V>(den + row + p) : splat<V>(den[j]));
            if constexpr (L == 1) simd::store(out + row + p, simd::exp_nonpositive(a));
            else simd::store(out + row + p, simd::exp_nonpositive<V, I>(a));
        }
        for (; p < n; ++p) {
            const double d = x[p] - (Column ? c[row + p] : c[j]);
            out[row + p] = simd::exp_nonpositive(-(d * d) / (Column ? den[row + p] : den[j]));
        }
    }
}

// Term `term`'s level in lanes i .. i + L: its strongest rule, min (or prod) then the weight, as
// grid_from_memberships. max is exact and order-free, so one accumulator gives the bits of its four.
template <class V, bool AndMin>
__attribute__((always_inline)) inline V term_level(const GridLanes& g, int term, std::size_t i) {
    using simd::load;
    using simd::splat;
    const std::size_t n = g.n;
    V l = splat<V>(0.0);
    for (std::size_t q = g.term_begin[term]; q < g.term_begin[term + 1]; ++q) {
        const V a = load<V>(g.mu + static_cast<std::size_t>(g.pair[2 * q]) * n + i);
        const V b = load<V>(g.mu + static_cast<std::size_t>(g.pair[2 * q + 1]) * n + i);
        const V v = (AndMin ? (b < a ? b : a) : a * b) * splat<V>(g.weight[q]);
        l = l < v ? v : l;
    }
    return l;
}

// levels[t n + i] = term_level of the output's term t for inference i: the rules fired in lanes, for systems that
// share them but not their consequent sets (each inference then aggregates on its own system's tables).
template <class V, bool AndMin>
__attribute__((always_inline)) inline void levels_lanes_impl(const GridLanes& g, double* levels) {
    constexpr std::size_t L = simd::lanes<V>::value;
    for (std::size_t i = 0; i < g.n; i += L)
        for (std::size_t t = 0; t < g.n_terms; ++t)
            simd::store(levels + t * g.n + i, term_level<V, AndMin>(g, g.terms[t], i));
}

template <class V>
__attribute__((always_inline)) inline void levels_lanes_dispatch(const GridLanes& g, double* levels) {
    if (g.and_min) levels_lanes_impl<V, true>(g, levels);
    else levels_lanes_impl<V, false>(g, levels);
}

// NT: the number of terms when known at compile time (its loops unrolled, the levels in registers), else 0.
template <class V, bool AndMin, bool ImpMin, std::size_t NT>
__attribute__((always_inline)) inline void grid_lanes_impl(const GridLanes& g) {
    using simd::splat;
    constexpr std::size_t L = simd::lanes<V>::value;
    const std::size_t n = g.n, nt = NT ? NT : g.n_terms, ns = g.samples;
    const double* tab[kMaxLaneTerms];
    for (std::size_t t = 0; t < nt; ++t) tab[t] = g.tables + static_cast<std::size_t>(g.terms[t]) * g.stride;
    for (std::size_t i = 0; i < n; i += L) {
        V lv[kMaxLaneTerms];
        for (std::size_t t = 0; t < nt; ++t) lv[t] = term_level<V, AndMin>(g, g.terms[t], i);
        // A term that no rule fires has level 0 and adds imp(0, table) = 0 to a max over values >= 0: nothing, as
        // if left out like the one-at-a-time path leaves it out. lv < x ? lv : x is x < lv ? x : lv but for the
        // sign of a zero, which a max starting from +0 never takes.
        V T[8], S[8];
        for (std::size_t j = 0; j < 8; ++j) T[j] = S[j] = splat<V>(0.0);
        const auto sample = [&](std::size_t j, std::size_t k) __attribute__((always_inline)) {
            V acc = splat<V>(0.0);
            for (std::size_t t = 0; t < nt; ++t) {
                const V x = splat<V>(tab[t][k]);
                const V c = ImpMin ? (lv[t] < x ? lv[t] : x) : x * lv[t];
                acc = acc < c ? c : acc;
            }
            T[j] += acc;
            S[j] += acc * splat<V>(g.z[k]);
        };
        // The padding samples of the one-at-a-time path add +0 to these sums, which changes none.
        // Unrolled, so that the sums stay in registers (GCC 12 otherwise keeps them in memory, each sample's add
        // waiting on the store of the one eight samples before).
        std::size_t k = 0;
        for (; k + 8 <= ns; k += 8) {
#pragma GCC unroll 8
            for (std::size_t j = 0; j < 8; ++j) sample(j, k + j);
        }
#pragma GCC unroll 8
        for (std::size_t j = 0; j < 8; ++j)
            if (k + j < ns) sample(j, k + j);
        const V total = ((T[0] + T[1]) + (T[2] + T[3])) + ((T[4] + T[5]) + (T[6] + T[7]));
        const V moment = ((S[0] + S[1]) + (S[2] + S[3])) + ((S[4] + S[5]) + (S[6] + S[7]));
        simd::store(g.total + i, total);
        simd::store(g.moment + i, moment);
    }
}

template <class V, bool AndMin, bool ImpMin>
__attribute__((always_inline)) inline void grid_lanes_terms(const GridLanes& g) {
    switch (g.n_terms) {  // the paper FLC's 7 and the other usual odd counts
        case 5: return grid_lanes_impl<V, AndMin, ImpMin, 5>(g);
        case 7: return grid_lanes_impl<V, AndMin, ImpMin, 7>(g);
        case 9: return grid_lanes_impl<V, AndMin, ImpMin, 9>(g);
        default: return grid_lanes_impl<V, AndMin, ImpMin, 0>(g);
    }
}

template <class V>
__attribute__((always_inline)) inline void grid_lanes_dispatch(const GridLanes& g) {
    if (g.and_min) {
        if (g.imp_min) grid_lanes_terms<V, true, true>(g);
        else grid_lanes_terms<V, true, false>(g);
    } else {
        if (g.imp_min) grid_lanes_terms<V, false, true>(g);
        else grid_lanes_terms<V, false, false>(g);
    }
}

}  // namespace fpid::fuzzy::detail

#pragma GCC diagnostic pop
