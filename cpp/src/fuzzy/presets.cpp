#include "fpid/fuzzy/presets.hpp"

namespace fpid::fuzzy {

namespace {
// kTable1[ce][e]: 1 = NB ... 7 = PB, rows CE = NB..PB, columns E = NB..PB, as printed in the paper.
constexpr int kTable1[7][7] = {
    {7, 7, 7, 7, 6, 5, 4}, {7, 7, 7, 6, 5, 4, 3}, {7, 6, 6, 5, 4, 3, 3}, {6, 6, 5, 4, 3, 2, 2},
    {5, 5, 4, 3, 2, 2, 1}, {5, 4, 3, 2, 1, 1, 1}, {4, 3, 2, 1, 1, 1, 1},
};
constexpr const char* kLabels[7] = {"NB", "NM", "NS", "Z", "PS", "PM", "PB"};

Variable seven_gaussians(const char* name, double sigma) {
    Variable v{name, -1.0, 1.0, {}};
    for (int k = 0; k < 7; ++k) v.mfs.push_back({kLabels[k], MFType::gaussmf, {sigma, -1.0 + k / 3.0}});
    return v;
}
}  // namespace

FisSpec paper_flc(double sigma) {
    FisSpec spec;
    spec.name = "paper_flc";
    spec.inputs = {seven_gaussians("E", sigma), seven_gaussians("CE", sigma)};
    spec.outputs = {seven_gaussians("u", sigma)};
    for (int e = 0; e < 7; ++e)
        for (int ce = 0; ce < 7; ++ce) spec.rules.push_back({{e + 1, ce + 1}, {kTable1[ce][e]}, 1.0, Connective::and_});
    validate(spec);
    return spec;
}

}  // namespace fpid::fuzzy
