// Private: the per-thread scratch memory of an inference, shared by the inference and batch sources.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "fpid/fuzzy/engine.hpp"

namespace fpid::fuzzy {

// One workspace of type W per thread (an engine's Workspace): after the first call on a thread, an inference
// allocates nothing.
template <class W>
W& local_workspace() {
    thread_local W ws;
    return ws;
}

struct Engine::Workspace {
    std::vector<double> mu, w, agg, active_level;
    std::vector<double> wh;  // the rules' heights on one output under degree hedges
    std::vector<double> term_degree;  // jfl_cogs: each term's accumulated degree on one output
    std::vector<double> many;  // evaluate_many's memberships, mu_stride() per point
    std::vector<double> lanes;  // grid_lanes: memberships by row, one lane per point, then the centroid sums
    std::vector<const double*> active_table;
    // evaluate_systems: the Gaussian centres and widths of each point's system, laid out as the memberships, and
    // what they were made for (each system, the id of its numbers and its point count).
    std::vector<double> lane_c, lane_den;
    std::vector<const Engine*> lane_systems;
    std::vector<std::uint64_t> lane_ids;
    std::vector<std::size_t> lane_counts;
    // evaluate_sequence: each output's value of the previous row, which a Function reading an output sees from
    // that output on (nullptr: none, NaN).
    const double* prior = nullptr;
};

}  // namespace fpid::fuzzy
