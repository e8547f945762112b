// Private: the per-thread scratch memory of an inference, shared by the inference and batch sources.
#pragma once

#include <vector>

#include "fpid/fuzzy/engine.hpp"

namespace fpid::fuzzy {

struct Engine::Workspace {
    std::vector<double> mu, w, agg, active_level;
    std::vector<double> wh;  // the rules' heights on one output under degree hedges
    std::vector<double> many;  // evaluate_many's memberships, mu_stride() per point
    std::vector<double> lanes;  // grid_lanes: memberships by row, one lane per point, then the centroid sums
    std::vector<const double*> active_table;
};

}  // namespace fpid::fuzzy
