// Mamdani and Sugeno fuzzy inference with MATLAB Fuzzy Logic Toolbox semantics.
//
// A FisSpec is plain data (what a .fis file holds). An Engine compiles a validated spec for one choice of
// output sampling and is then immutable: evaluate() may be called from any number of threads at once.
// All quantities are dimensionless: the engine maps numbers in the variables' ranges to numbers.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace fpid::fuzzy {

// Parameter order is MATLAB's (gaussmf [sigma c], trimf [a b c], ...). constant and linear are Sugeno
// output terms: constant [k], linear [p1 .. pm k] for m inputs.
enum class MFType { gaussmf, gauss2mf, trimf, trapmf, gbellmf, sigmf, dsigmf, psigmf, smf, zmf, pimf, constant, linear };

const char* to_string(MFType t);
std::optional<MFType> mf_type_from_string(const std::string& name);
// Number of parameters an MF of this type takes; n_inputs matters only for linear.
std::size_t mf_param_count(MFType t, std::size_t n_inputs);

struct MembershipFunction {
    std::string name;
    MFType type = MFType::gaussmf;
    std::vector<double> params;
};

// Membership degree of x. For constant/linear terms this is not defined; see sugeno_term_value.
double membership(const MembershipFunction& mf, double x);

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
// linspace: N points from lo to hi, endpoints included (MATLAB evalfis, N = 101 by default).
// midpoint: N cell midpoints lo + (k + 1/2)(hi - lo)/N (fuzzylite).
enum class Sampling { linspace, midpoint };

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

struct EngineOptions {
    int samples = 101;  // output sample count for Mamdani defuzzification, >= 2
    Sampling sampling = Sampling::linspace;
    bool clamp_inputs = false;  // clip each input to its range first (memberships and Sugeno linear terms)
    // Output when no rule fires (all strengths 0). Empty: the middle of the output range, as MATLAB.
    std::optional<double> no_fire_value;
};

// Per-evaluation intermediate values, for users who want to see inside one inference.
struct Trace {
    std::vector<std::vector<double>> input_memberships;  // [input][mf]
    std::vector<double> firing_strengths;               // [rule], after the rule weight
    std::vector<std::vector<double>> aggregated;         // [output][sample], Mamdani only
    std::vector<std::vector<double>> sample_points;      // [output][sample], Mamdani only
    std::vector<double> outputs;
};

class Engine {
public:
    Engine(FisSpec spec, EngineOptions options = {});

    const FisSpec& spec() const { return spec_; }
    const EngineOptions& options() const { return options_; }
    std::size_t n_inputs() const { return spec_.inputs.size(); }
    std::size_t n_outputs() const { return spec_.outputs.size(); }

    // x: n_inputs values, y: n_outputs values. Thread-safe; allocates nothing after the first call on a thread.
    void evaluate(const double* x, double* y) const;
    double evaluate1(const double* x) const;  // single-output shortcut
    Trace trace(const double* x) const;

    // Row-major X[n][n_inputs] -> Y[n][n_outputs], split over `threads` (<= 0: all hardware threads).
    void evaluate_batch(const double* X, std::size_t n, double* Y, int threads = 0) const;

private:
    struct Workspace;
    template <bool AndMin, bool OrMax>
    void fire(const double* mu, double* w) const;
    void fuzzify(const double* x, double* mu) const;
    double input(const double* x, std::size_t i) const;
    void run(const double* x, double* y, Workspace& ws, Trace* trace) const;
    template <bool AndMin>
    void run_grid(const double* x, double* y, Workspace& ws) const;
    double defuzzify(std::size_t output, const double* agg) const;
    double no_fire(std::size_t output) const;

    FisSpec spec_;
    EngineOptions options_;
    std::size_t samples_ = 0;
    std::size_t stride_ = 0;  // samples_ rounded up to a multiple of 8; the padding holds zeros
    // Fuzzification, flattened over all input MFs; Gaussians get a branch-free path.
    std::vector<std::size_t> mf_offset_;   // first flat membership index of each input
    std::size_t n_memberships_ = 0;
    std::vector<double> gauss_c_, gauss_den_;  // per flat membership: centre and 2 sigma^2 (den 0: not gaussmf)
    bool all_gauss_ = false;
    bool all_and_ = false;  // no OR rule: rules are read in order, without the and_rules_ indirection
    bool any_not_ = false;  // memberships [n, 2n) hold 1 - mu when some rule uses NOT
    // Rules, flattened to a fixed arity: rule r reads membership indices rule_idx_[r * arity_ ..], padded with an
    // index whose value is neutral for the rule's connective (1 for AND, 0 for OR), which leaves min/prod/max/probor
    // exact. and_rules_ / or_rules_ list the rules of each connective.
    std::size_t arity_ = 1;
    std::size_t n_mu_ = 0;  // workspace length: memberships, complements, then the neutral 1 and 0
    std::vector<int> rule_idx_;
    std::vector<std::size_t> and_rules_, or_rules_;
    std::vector<double> rule_weight_;
    std::vector<std::vector<std::pair<int, int>>> output_rules_;  // [output]: (rule, term) pairs that conclude it
    // Consequent terms: one per distinct (output, signed MF index), tabulated on that output's sample grid.
    std::vector<std::size_t> term_output_;
    std::vector<std::vector<int>> output_terms_;  // [output]: its terms
    std::vector<int> term_rules_;                  // rules grouped by consequent term ...
    std::vector<std::size_t> term_rule_begin_;     // ... term t's are term_rules_[begin[t] .. begin[t + 1])
    // The common grid controller (one output, two-input AND rules, max aggregation, centroid) fires its rules
    // straight into the term levels: the two membership indices and the weight of each rule, in term_rules_ order.
    struct PairRule {
        int a, b;
        double weight;
    };
    std::vector<PairRule> pair_rules_;
    bool grid_path_ = false;
    std::vector<double> term_table_;       // [term * stride_ + k]
    std::vector<std::vector<double>> grid_;  // [output][k < stride_]
};

}  // namespace fpid::fuzzy
