// 01: the paper's fuzzy logic controller (Mohamed & Abbas, Table 1) as an fpid::fuzzy::Engine.
//
// A FisSpec is plain data: the variables, their membership functions and the 49 rules. An Engine compiles it
// once for a choice of output sampling; after that evaluate() is const and may run on many threads at once.
#include <cmath>
#include <cstdio>
#include <vector>

#include "fpid/fuzzy/presets.hpp"

int main() {
    using namespace fpid::fuzzy;

    const FisSpec spec = paper_flc();
    std::printf("%s: %zu inputs, %zu output, %zu rules\n", spec.name.c_str(), spec.inputs.size(), spec.outputs.size(),
                spec.rules.size());

    // MATLAB's evalfis samples the output on 101 points; the controllers also clip the inputs to [-1, 1].
    EngineOptions options;
    options.clamp_inputs = true;
    const Engine flc(spec, options);

    // One inference: error E and change of error CE, both scaled to [-1, 1].
    const double x[2] = {0.3, -0.2};
    const double u = flc.evaluate1(x);
    std::printf("u(E = %.1f, CE = %.1f) = %.6f\n", x[0], x[1], u);

    // trace() shows the inside of the same inference, e.g. which of the 49 rules fires hardest. Rule
    // antecedents and consequents are 1-based indices into the variables' membership functions.
    const Trace tr = flc.trace(x);
    std::size_t strongest = 0;
    for (std::size_t r = 1; r < tr.firing_strengths.size(); ++r)
        if (tr.firing_strengths[r] > tr.firing_strengths[strongest]) strongest = r;
    const Rule& rule = spec.rules[strongest];
    std::printf("strongest rule: if E is %s and CE is %s then u is %s (strength %.3f)\n",
                spec.inputs[0].mfs[rule.antecedent[0] - 1].name.c_str(),
                spec.inputs[1].mfs[rule.antecedent[1] - 1].name.c_str(),
                spec.outputs[0].mfs[rule.consequent[0] - 1].name.c_str(), tr.firing_strengths[strongest]);

    // A batch: row-major inputs [n][2] -> outputs [n], split over the hardware threads. Along the diagonal
    // E = CE the rule table is antisymmetric, so u(-E, -CE) = -u(E, CE) and u(0, 0) = 0.
    const std::vector<double> e = {-1.0, -0.5, 0.0, 0.5, 1.0};
    std::vector<double> X, Y(e.size());
    for (double v : e) X.insert(X.end(), {v, v});
    flc.evaluate_batch(X.data(), e.size(), Y.data());
    bool antisymmetric = std::fabs(Y[2]) < 1e-12;
    for (std::size_t i = 0; i < e.size(); ++i) {
        std::printf("u(%+.1f, %+.1f) = %+.6f\n", e[i], e[i], Y[i]);
        antisymmetric = antisymmetric && std::fabs(Y[i] + Y[e.size() - 1 - i]) < 1e-12;
    }
    // The batch and the single inference are the same computation.
    const bool batch_matches = Y[3] == flc.evaluate1(&X[6]);
    std::printf("antisymmetric: %s, batch == single: %s\n", antisymmetric ? "yes" : "no", batch_matches ? "yes" : "no");
    return antisymmetric && batch_matches ? 0 : 1;
}
