// A fuzzy inference system as plain data (what a .fis file holds), and its validation.
//
// Mamdani and Sugeno systems with MATLAB Fuzzy Logic Toolbox semantics. A spec is compiled into an Engine
// (fpid/fuzzy/engine.hpp) for evaluation. All quantities are dimensionless: a variable's range [lo, hi] is in
// whatever units its numbers carry.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "fpid/fuzzy/membership.hpp"

namespace fpid::fuzzy {

struct Variable {
    std::string name;
    double lo = -1.0;  // range of the universe of discourse
    double hi = 1.0;
    std::vector<MembershipFunction> mfs;
};

enum class Connective { and_, or_ };

// One row of a .fis [Rules] section. Indices are 1-based MF numbers, 0 = variable not used,
// negative = NOT (1 - mu). consequent has one entry per output.
struct Rule {
    std::vector<int> antecedent;
    std::vector<int> consequent;
    double weight = 1.0;  // in [0, 1]; multiplies the firing strength
    Connective connective = Connective::and_;
};

enum class FisType { mamdani, sugeno };
enum class AndMethod { min, prod };
enum class OrMethod { max, probor };
enum class ImpMethod { min, prod };
enum class AggMethod { max, sum, probor };
enum class Defuzz { centroid, bisector, mom, som, lom, wtaver, wtsum };

struct FisSpec {
    std::string name = "fis";
    FisType type = FisType::mamdani;
    AndMethod and_method = AndMethod::min;
    OrMethod or_method = OrMethod::max;
    ImpMethod imp_method = ImpMethod::min;
    AggMethod agg_method = AggMethod::max;
    Defuzz defuzz = Defuzz::centroid;
    std::vector<Variable> inputs;
    std::vector<Variable> outputs;
    std::vector<Rule> rules;
};

// Checks parameter count, finiteness and shape constraints (sigma > 0, a <= b <= c, ...); `at` prefixes the
// message. Throws std::invalid_argument.
void validate_mf(const MembershipFunction& mf, const std::string& at, std::size_t n_inputs);

// Throws std::invalid_argument naming the offending part (e.g. "inputs[1].mfs[2] 'PS': sigma must be > 0").
void validate(const FisSpec& spec);

}  // namespace fpid::fuzzy
