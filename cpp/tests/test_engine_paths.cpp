// The engine's specialised grid-controller path and its general path give the same bits.
#include <random>

#include <doctest/doctest.h>

#include "fpid/fuzzy/presets.hpp"

using namespace fpid::fuzzy;

namespace {
void same_bits_on_random_inputs(const FisSpec& spec, EngineOptions opt) {
    const Engine e(spec, opt);
    std::mt19937_64 g(5);
    std::uniform_real_distribution<double> u(-1.3, 1.3);
    bool same = true;
    for (int i = 0; i < 20000; ++i) {
        const double x[2] = {u(g), u(g)};
        double fast = 0.0;
        e.evaluate(x, &fast);                       // the fused path
        const double general = e.trace(x).outputs[0];  // trace always takes the general path
        same = same && fast == general;
    }
    CHECK(same);
}
}  // namespace

TEST_CASE("grid path equals the general path: paper FLC, min and prod, both samplings") {
    EngineOptions opt;
    opt.clamp_inputs = true;
    same_bits_on_random_inputs(paper_flc(), opt);
    FisSpec prod = paper_flc();
    prod.and_method = AndMethod::prod;
    prod.imp_method = ImpMethod::prod;
    for (std::size_t r = 0; r < prod.rules.size(); r += 3) prod.rules[r].weight = 0.5;
    opt.sampling = Sampling::midpoint;
    opt.samples = 97;
    same_bits_on_random_inputs(prod, opt);
}
