// Membership functions of fuzzy sets, MATLAB Fuzzy Logic Toolbox definitions (the first stage of an inference:
// fuzzification). Memberships are dimensionless degrees in [0, 1]; x and the parameters are in the units of
// the variable the set belongs to.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace fpid::fuzzy {

// Every membership-function type, once: X(name, parameter count, Sugeno output term). The enum, the names,
// the counts and (membership.cpp) the evaluation and validation tables are generated from this list, so a new
// type is one line here and its two functions there (docs/architecture.md). Counts: kAnyEven for any even
// number >= 4, kPerInput for one per input plus one.
//
// Parameter order is MATLAB's (gaussmf [sigma c], trimf [a b c], ...). constant and linear are Sugeno
// output terms: constant [k], linear [p1 .. pm k] for m inputs.
// pwlmf is fpid's own (MATLAB has no such type): a piecewise-linear set through points
// [x1 mu1 x2 mu2 .. xn mun], n >= 2, x non-decreasing, constant mu1 left of x1 and mun right of xn; IEC 61131-7
// FCL point lists and fuzzylite's Discrete term. Where points share an x (a step), the first point's mu holds
// at that x, as fuzzylite evaluates it.
// concavemf [i e] and cosinemf [c w] are fuzzylite's Concave (inflection i, end e) and Cosine (centre c, width
// w > 0), with fuzzylite's expressions: concave e - i over 2e - i - x while x < e (i <= e; mirrored for i > e),
// 1 beyond; cosine (1 + cos(2 pi (x - c) / w)) / 2 on [c - w/2, c + w/2], 0 outside. spikemf [c w] is
// fuzzylite's Spike, exp(-|10 (x - c) / w|), w != 0; binarymf [s d] its Binary: 1 at x >= s when d > s, at
// x <= s when d < s, else 0. MATLAB has none of the four.
// functionmf is fuzzylite's Function: no parameters, its `expression` (fpid/fuzzy/expression.hpp) of x and the
// system's inputs by name, not clipped to [0, 1] (fuzzylite does not clip it). On an input x is the input's
// value; on a Mamdani output the sample point, and there it may read x only (the engine tabulates output sets
// once); as a Sugeno output term x is the rule's activation degree, as in fuzzylite, and the value is the
// term's output. A Takagi-Sugeno output term may also name outputs, as fuzzylite's Function reads an output's
// current value: an output defuzzified before this one in the same row (outputs go in spec order) gives its
// value of this row; this output and the later ones give theirs of the previous row (NaN before the first row),
// which makes the system stateful (Engine::stateful). The Engine compiles it against the spec's inputs and
// outputs; membership() evaluates one of x alone.
#define FPID_MF_TYPES(X)                                                                                        \
    X(gaussmf, 2, false) X(gauss2mf, 4, false) X(trimf, 3, false) X(trapmf, 4, false) X(gbellmf, 3, false)     \
    X(sigmf, 2, false) X(dsigmf, 4, false) X(psigmf, 4, false) X(smf, 2, false) X(zmf, 2, false)               \
    X(pimf, 4, false) X(pwlmf, kAnyEven, false) X(constant, 1, true) X(linear, kPerInput, true)               \
    X(concavemf, 2, false) X(cosinemf, 2, false) X(spikemf, 2, false) X(binarymf, 2, false)                   \
    X(functionmf, 0, false)

inline constexpr int kAnyEven = -1;
inline constexpr int kPerInput = -2;

enum class MFType {
#define FPID_MF_ENUM(name, count, term) name,
    FPID_MF_TYPES(FPID_MF_ENUM)
#undef FPID_MF_ENUM
};

// One row of the list: the type's name (as files and Python spell it), its parameter count (or kAnyEven,
// kPerInput) and whether it is a Sugeno output term rather than a fuzzy set.
struct MFTypeInfo {
    MFType type;
    const char* name;
    int params;
    bool output_term;
};
inline constexpr MFTypeInfo kMFTypes[] = {
#define FPID_MF_INFO(name, count, term) {MFType::name, #name, count, term},
    FPID_MF_TYPES(FPID_MF_INFO)
#undef FPID_MF_INFO
};
inline constexpr const MFTypeInfo& mf_info(MFType t) { return kMFTypes[static_cast<std::size_t>(t)]; }
inline constexpr bool is_output_term(MFType t) { return mf_info(t).output_term; }

const char* to_string(MFType t);
std::optional<MFType> mf_type_from_string(const std::string& name);
// "gaussmf, gauss2mf, ..., constant or linear": every name, for messages.
std::string mf_type_names();
// Number of parameters an MF of this type takes; n_inputs matters only for linear; 0 for pwlmf, whose count
// is any even number >= 4.
std::size_t mf_param_count(MFType t, std::size_t n_inputs);

struct MembershipFunction {
    // A constructor rather than an aggregate, so that {name, type, params} leaves the expression empty
    // without a missing-initializer warning.
    MembershipFunction(std::string name_ = {}, MFType type_ = MFType::gaussmf, std::vector<double> params_ = {},
                       std::string expression_ = {})
        : name(std::move(name_)), type(type_), params(std::move(params_)), expression(std::move(expression_)) {}
    std::string name;
    MFType type = MFType::gaussmf;
    std::vector<double> params;
    std::string expression;  // functionmf only: fuzzylite's formula
};

// Membership degree of x. Not defined for the Sugeno output terms constant and linear (std::invalid_argument):
// the Engine evaluates those as the rule's output value.
double membership(const MembershipFunction& mf, double x);

// fuzzylite 6's Tsukamoto terms, the monotonic sets a weighted (wtaver, wtsum) output may take instead of
// constant or linear terms: smf (SShape), zmf (ZShape), sigmf (Sigmoid), concavemf (Concave) and a two-point
// pwlmf from mu 0 to mu 1 (Ramp).
bool tsukamoto_term(const MembershipFunction& mf);
// A rule's output value on a Tsukamoto term at its height w in [0, 1], as fuzzylite 6 computes it (each class's
// tsukamoto(), with exact comparisons), on an output of range [lo, hi]:
//   Ramp (start s at mu 0, end e at mu 1)  (e - s) w + s
//   Sigmoid [slope a, inflection c]          c + log(1/w - 1) / -a; w = 1: hi for a >= 0, else lo; w = 0: the other
//   SShape [s e]                           of z1 = s + sqrt(w d^2 / 2) and z2 = e + sqrt((1 - w) d^2 / 2), d = e - s,
//                                          the one whose membership is nearer w (z2 on a tie)
//   ZShape [s e]                           the same of z1 = s + sqrt((1 - w) d^2 / 2), z2 = e + sqrt(w d^2 / 2)
//   Concave [i e]                          (i - e) / mu(w) + 2 e - i, mu the set's own membership at x = w
// fuzzylite's SShape, ZShape and Concave formulas are kept as fuzzylite writes them, though they are no exact
// inverse of the set (z2 lies beyond e; Concave reads its membership at w).
double tsukamoto(const MembershipFunction& mf, double w, double lo, double hi);

}  // namespace fpid::fuzzy
