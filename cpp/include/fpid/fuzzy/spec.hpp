// A fuzzy inference system as plain data (what a .fis file holds), and its validation.
//
// Mamdani and Sugeno systems with MATLAB Fuzzy Logic Toolbox semantics. A spec is compiled into an Engine
// (fpid/fuzzy/engine.hpp) for evaluation. All quantities are dimensionless: a variable's range [lo, hi] is in
// whatever units its numbers carry.
#pragma once

#include <cstddef>
#include <string>
#include <utility>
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

// One node of a rule antecedent written as an expression (Rule::expression), in postfix order: a proposition
// pushes its degree, and / or pop two degrees and push their T-norm / S-norm (the system's and_method /
// or_method, left operand first), not pops one and pushes 1 - it.
// A proposition on an input is the membership of the input in its set `term` (1-based); on an output (output
// = true) it is fuzzylite's chained-rule degree: the output's term as the rules before this one concluded it,
// the agg_method fold, from 0, of their heights on that output (after Rule::degree_hedge) over the rules that
// fired (height > 0) with consequent `term` there, in rule order. hedges: codes as Rule::degree_hedge's
// (exponents > 0, kHedgeExtremely .. kHedgeNot), applied first to last to the degree.
struct AntecedentNode {
    enum class Kind { proposition, and_, or_, not_ };
    Kind kind = Kind::proposition;
    bool output = false;
    int variable = 0;  // 0-based input (or output) index
    int term = 1;      // 1-based set index
    std::vector<double> hedges;
};
// Limits on one expression: its node count, and its postfix stack height (at most the tree's depth + 1),
// which bounds the evaluation's fixed stack.
inline constexpr std::size_t kMaxAntecedentNodes = 4096;
inline constexpr std::size_t kMaxAntecedentDepth = 64;

// One row of a .fis [Rules] section. Indices are 1-based MF numbers, 0 = variable not used,
// negative = NOT (1 - mu). consequent has one entry per output.
//
// Hedges (GNU Octave fuzzy-logic-toolkit semantics, which .fis rule codes such as 1.2 = "very MF 1" carry): an
// exponent p per entry, empty or 1 = no hedge, else finite and > 0 (0.5 somewhat, 2 very, 3 extremely, 4 very
// very). On an antecedent and on a Mamdani consequent the set is raised to p before NOT: mu^p, or 1 - mu^p.
// On a Sugeno consequent the rule's height is w^(1/p), then 1 - w^(1/p) under NOT; a rule that does not fire
// (w = 0) adds nothing either way.
// expression: empty for such a flat rule; else the antecedent as an expression (AntecedentNode), which makes
// antecedent all zeros (one per input), antecedent_hedge empty and connective irrelevant; rules are then fired
// in order, so that a chained proposition sees the rules before it.
// fuzzylite's hedges that are not powers have negative codes, on antecedents (kHedgeExtremely, kHedgeSeldom,
// kHedgeAny below); NOT still applies after them.
//
// degree_hedge: fuzzylite's hedges on a consequent, which apply to the rule's activation degree w (after the
// weight) rather than to the output set: empty, or one list of codes per output (empty where none), applied
// first to last, only when w > 0 (a rule that does not fire concludes nothing, as in fuzzylite). Codes are
// those of hedge(): p > 0 is w^p (fuzzylite's very 2, somewhat 0.5), the negative ones fuzzylite's other
// hedges, kHedgeNot 1 - w. The hedged degree is the rule's height on that output: the level at which a
// Mamdani set is implied, the weight of a Sugeno term. A list does not mix with consequent_hedge on one entry.
struct Rule {
    // A constructor rather than an aggregate, so that Rule{antecedent, consequent, weight, connective} leaves
    // the hedges empty without a missing-initializer warning.
    Rule(std::vector<int> antecedent_ = {}, std::vector<int> consequent_ = {}, double weight_ = 1.0,
         Connective connective_ = Connective::and_, std::vector<double> antecedent_hedge_ = {},
         std::vector<double> consequent_hedge_ = {}, std::vector<std::vector<double>> degree_hedge_ = {},
         std::vector<AntecedentNode> expression_ = {})
        : antecedent(std::move(antecedent_)), consequent(std::move(consequent_)), weight(weight_),
          connective(connective_), antecedent_hedge(std::move(antecedent_hedge_)),
          consequent_hedge(std::move(consequent_hedge_)), degree_hedge(std::move(degree_hedge_)),
          expression(std::move(expression_)) {}
    std::vector<int> antecedent;
    std::vector<int> consequent;
    double weight = 1.0;  // in [0, 1]; multiplies the firing strength
    Connective connective = Connective::and_;
    std::vector<double> antecedent_hedge;  // empty, or one exponent per input
    std::vector<double> consequent_hedge;  // empty, or one exponent per output
    std::vector<std::vector<double>> degree_hedge;  // empty, or one list of hedge codes per output
    std::vector<AntecedentNode> expression;         // empty: a flat rule
};

// fuzzylite 6's Extremely (2 mu^2 up to mu = 0.5, 1 - 2 (1 - mu)^2 above), Seldom (sqrt(mu / 2) up to 0.5,
// 1 - sqrt((1 - mu) / 2) above) and Any (1 whatever mu), as hedge codes; Not (1 - mu) for degree_hedge only
// (an antecedent negates by its index's sign).
inline constexpr double kHedgeExtremely = -1.0;
inline constexpr double kHedgeSeldom = -2.0;
inline constexpr double kHedgeAny = -3.0;
inline constexpr double kHedgeNot = -4.0;
// The most codes one degree_hedge list holds (fuzzylite's longest chains in its examples have 2).
inline constexpr std::size_t kMaxDegreeHedges = 16;
// mu hedged by a code: mu^p for p > 0, else the fuzzylite hedge the code names.
double hedge(double mu, double code);

enum class FisType { mamdani, sugeno };

// T-norms (AND, implication) on memberships a, b in [0, 1], as fuzzylite and the toolkit define them:
//   min                 min(a, b)
//   prod                a b                         (algebraic product)
//   bounded_difference  max(0, a + b - 1)           (Lukasiewicz)
//   drastic_product     min(a, b) if max(a, b) = 1, else 0
//   einstein_product    a b / (2 - (a + b - a b))
//   hamacher_product    a b / (a + b - a b), 0 if a + b = 0
//   nilpotent_minimum   min(a, b) if a + b > 1, else 0
enum class TNorm { min, prod, bounded_difference, drastic_product, einstein_product, hamacher_product, nilpotent_minimum };
// S-norms (OR, aggregation):
//   max                 max(a, b)
//   probor              a + b - a b                 (algebraic sum)
//   sum, unbounded_sum  a + b                       (MATLAB's aggregation "sum"; not bounded by 1)
//   bounded_sum         min(1, a + b)
//   drastic_sum         max(a, b) if min(a, b) = 0, else 1
//   einstein_sum        (a + b) / (1 + a b)
//   hamacher_sum        (a + b - 2 a b) / (1 - a b), 1 if a b = 1; evaluated as
//                       (a q + b p) / (p + q - p q) with p = 1 - a, q = 1 - b: no cancellation near a b = 1
//   nilpotent_maximum   max(a, b) if a + b < 1, else 1
//   normalized_sum      (a + b) / max(1, a + b)
// Comparisons are exact (fuzzylite compares within 1e-6 in drastic, Hamacher and nilpotent).
enum class SNorm {
    max, probor, sum, bounded_sum, drastic_sum, einstein_sum, hamacher_sum, nilpotent_maximum, normalized_sum,
    unbounded_sum
};
using AndMethod = TNorm;
using ImpMethod = TNorm;
using OrMethod = SNorm;
using AggMethod = SNorm;

double tnorm(TNorm op, double a, double b);
double snorm(SNorm op, double a, double b);
// Defuzzification. Mamdani, on the output's samples z_k with the aggregated set a_k (k = 0 .. N-1):
//   centroid     sum a_k z_k / sum a_k
//   bisector     the first z_k where the running sum of a reaches half its total          (MATLAB's defuzz)
//   mom          the mean of all z_k where a_k is largest                                 (MATLAB's defuzz)
//   som, lom     the z_k of smallest, largest |z_k| where a_k is largest                  (MATLAB's defuzz)
//   fl_bisector  fuzzylite 6's Bisector: samples are added from both ends, each time to the side whose area is
//                not larger (left on a tie), until all are taken; the result interpolates the last two samples
//                taken, x_l and x_r, as (A_l x_r + A_r x_l) / (A_l + A_r)
//   fl_mom       fuzzylite 6's MeanOfMaximum: the middle of the first run of samples at the largest a_k
//   fl_som       fuzzylite 6's SmallestOfMaximum: the smallest z_k (first sample) where a_k is largest
//   fl_lom       fuzzylite 6's LargestOfMaximum: the largest z_k (last sample) where a_k is largest
// When no rule fires every method gives the no-fire value. When rules fire but a_k = 0 at every sample, the
// MATLAB methods give the no-fire value too, the fuzzylite ones what fuzzylite computes: fl_bisector NaN (0/0),
// fl_mom the middle of the first and last sample, fl_som the first sample, fl_lom the last.
// Sugeno: wtaver (weighted average of the rule outputs), wtsum (weighted sum); jfl_cogs, jFuzzyLogic's COGS
// under an accumulation other than SUM: each term's degree is the agg_method fold, from 0 in rule order, of the
// heights of the rules concluding it, and the output the average of the terms' values weighted by those
// degrees (constant and linear terms only).
// The fuzzylite methods come last: inference tells them apart by d >= fl_bisector.
enum class Defuzz { centroid, bisector, mom, som, lom, wtaver, wtsum, jfl_cogs, fl_bisector, fl_mom, fl_som, fl_lom };
// The names of the methods, as FisSpec.defuzz reads and writes them in Python and in files.
inline constexpr std::pair<const char*, Defuzz> kDefuzzNames[] = {
    {"centroid", Defuzz::centroid}, {"bisector", Defuzz::bisector},       {"mom", Defuzz::mom},
    {"som", Defuzz::som},           {"lom", Defuzz::lom},                 {"wtaver", Defuzz::wtaver},
    {"wtsum", Defuzz::wtsum},       {"jfl_cogs", Defuzz::jfl_cogs},       {"fl_bisector", Defuzz::fl_bisector},
    {"fl_mom", Defuzz::fl_mom},     {"fl_som", Defuzz::fl_som},           {"fl_lom", Defuzz::fl_lom}};
const char* to_string(Defuzz d);
// The weighted methods, whose output is a Takagi-Sugeno one: no sets, no samples.
inline bool weighted(Defuzz d) { return d == Defuzz::wtaver || d == Defuzz::wtsum || d == Defuzz::jfl_cogs; }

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
    // Per output, as fuzzylite's outputs each have a defuzzifier and a resolution. output_defuzz: empty (every
    // output takes `defuzz`) or one method per output. A Sugeno system's outputs all take wtaver or wtsum; a
    // Mamdani system's may mix them with the others (fuzzylite's hybrid systems): an output taking wtaver or
    // wtsum is then a Takagi-Sugeno output (constant, linear or functionmf terms; implication and aggregation do
    // not apply to it). output_samples: empty, or per output its sample count (>= 2; 0: the engine's
    // EngineOptions::samples; 0 on a weighted output, which samples nothing).
    std::vector<Defuzz> output_defuzz;
    std::vector<int> output_samples;
    // fuzzylite's lock-previous, per output: empty (none) or one flag per output. A locked output that no rule
    // concludes with a degree > 0 in a row keeps its previous value: the last finite value it took in an earlier
    // row of the sequence (Engine::evaluate_sequence), or, when it has none (NaN), the no-fire value as an
    // unlocked output (fuzzylite's default; its default NaN is fpid's no-fire value, EngineOptions).
    std::vector<bool> output_lock_previous;
    Defuzz defuzz_of(std::size_t output) const { return output_defuzz.empty() ? defuzz : output_defuzz[output]; }
    bool locked(std::size_t output) const { return !output_lock_previous.empty() && output_lock_previous[output]; }
};

// Checks parameter count, finiteness and shape constraints (sigma > 0, a <= b <= c, ...); `at` prefixes the
// message. Throws std::invalid_argument.
void validate_mf(const MembershipFunction& mf, const std::string& at, std::size_t n_inputs);

// Throws std::invalid_argument naming the offending part (e.g. "inputs[1].mfs[2] 'PS': sigma must be > 0").
void validate(const FisSpec& spec);

}  // namespace fpid::fuzzy
