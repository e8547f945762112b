// A compiled fuzzy inference system: the spec tabulated for one choice of output sampling. evaluate() may be
// called from any number of threads at once; set_parameters() changes the system in place, and must not run
// while another thread evaluates. Inputs and outputs are numbers in the units
// of the spec's variables (dimensionless for the paper's controller).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "fpid/fuzzy/expression.hpp"
#include "fpid/fuzzy/flc.hpp"
#include "fpid/fuzzy/parameters.hpp"
#include "fpid/fuzzy/spec.hpp"

namespace fpid::fuzzy {

namespace detail {
struct GridLanes;  // the lane kernels' arguments (private: src/fuzzy/kernels.hpp)

// A system's operator families as an engine (type-1 or type-2) calls them, chosen once when it is compiled
// (src/fuzzy/norms.cpp, operators_of), never per sample. MATLAB's min/prod AND with max/probor OR fire through
// a fold over each rule's padded slots (fast_fire), and min/prod implication with max aggregation clips each
// term once (clip_terms); any other family goes through the functions.
struct Operators {
    double (*and_fn)(double, double) = nullptr;
    double (*or_fn)(double, double) = nullptr;
    double (*imp_fn)(double, double) = nullptr;
    double (*agg_fn)(double, double) = nullptr;
    bool fast_fire = true;
    bool clip_terms = true;
};
}  // namespace detail

// linspace: N points from lo to hi, endpoints included (MATLAB evalfis, N = 101 by default).
// midpoint: N cell midpoints lo + (k + 1/2)(hi - lo)/N (fuzzylite).
// stepped: N cell starts, x_0 = lo and x_k = x_(k-1) + s with the step s = (hi - lo)/N, summed sample by sample
//          as jFuzzyLogic's continuous defuzzifiers step (their points differ from lo + k s in the last bits).
enum class Sampling { linspace, midpoint, stepped };
// The n samples z[0 .. n) of an output range [lo, hi] under a sampling (n >= 2).
void sample_points(double lo, double hi, std::size_t n, Sampling sampling, double* z);

struct EngineOptions {
    int samples = 101;  // output sample count for Mamdani defuzzification, >= 2 (FisSpec::output_samples: per output)
    Sampling sampling = Sampling::linspace;
    bool clamp_inputs = false;  // clip each input to its range first (memberships and Sugeno linear terms)
    // Output when no rule fires (all strengths 0). Empty: the middle of the output range, as MATLAB.
    std::optional<double> no_fire_value;
};

// Per-evaluation intermediate values, for users who want to see inside one inference.
struct Trace {
    std::vector<std::vector<double>> input_memberships;  // [input][mf]
    std::vector<double> firing_strengths;               // [rule], after the rule weight
    std::vector<std::vector<double>> aggregated;         // [output][sample], Mamdani only (empty: weighted output)
    std::vector<std::vector<double>> sample_points;      // [output][sample], Mamdani only (empty: weighted output)
    std::vector<double> outputs;
};

// The vector kernels inference runs on: "avx512" (8 doubles per instruction), "avx2" (4), "sse2" (2) or "plain"
// (scalar loops): the widest this build and CPU run, unless the environment variable FPID_KERNEL names another
// (plain, sse2, avx2, avx512 or best; read once, at the first inference; a set the CPU cannot run is ignored).
// Every choice gives the same bits.
const char* simd_kernel();

// A type-1 Flc; final, so that a call on an Engine itself (the hot paths hold one) is direct, not virtual.
class Engine final : public Flc {
public:
    Engine(FisSpec spec, EngineOptions options = {});

    const FisSpec& spec() const { return spec_; }
    const EngineOptions& options() const { return options_; }
    std::size_t n_inputs() const override { return spec_.inputs.size(); }
    std::size_t n_outputs() const override { return spec_.outputs.size(); }
    const std::vector<Variable>& inputs() const override { return spec_.inputs; }
    const Engine* as_type1() const override { return this; }

    // x: n_inputs values, y: n_outputs values. Thread-safe; allocates nothing after the first call on a thread.
    // A stateful system is evaluated here (and by evaluate_many) as the first row of a sequence: no output has a
    // previous value (NaN); evaluate_sequence carries the state.
    void evaluate(const double* x, double* y) const override;
    // Whether a row depends on the rows before it: some output is lock-previous (FisSpec::output_lock_previous)
    // or some Function term reads an output (membership.hpp). Such a system evaluates a sequence in row order.
    bool stateful() const { return reads_outputs_ || any_locked_; }
    // n rows in order, X row-major n x n_inputs -> Y n x n_outputs, on this thread, as fuzzylite's
    // Engine::process() row after row. state (2 n_outputs numbers, read and updated): [0, n_outputs) each output's
    // value of the last row (what a Function reading it sees before it is defuzzified again; NaN: none), then
    // [n_outputs, 2 n_outputs) each output's last finite value (what a lock-previous output keeps; NaN: none, and
    // never +-inf). All NaN starts a sequence; the state after a call continues it. A stateless system gives the
    // bits of evaluate_batch (and updates the state all the same).
    void evaluate_sequence(const double* X, std::size_t n, double* Y, double* state) const;
    // n independent inferences on this thread, X row-major n x n_inputs -> Y n x n_outputs: the same bits as n
    // calls of evaluate(). The grid controller fuzzifies all n points first, their Gaussian exps in one vector
    // call (a first step toward stepping a population's inferences in lockstep). Allocates nothing after the
    // first call of a size on a thread.
    void evaluate_many(const double* X, std::size_t n, double* Y) const;
    // Whether evaluate_many evaluates its points together (the grid controller) rather than one by one.
    bool batches_many() const { return grid_path_; }
    // The inferences of several systems in one call: systems[s] evaluates the next counts[s] points of X (row-major,
    // n_inputs values each) into Y, with the bits systems[s]->evaluate_many gives them. Systems that share their
    // rules (shares_rules: e.g. copies of one Engine whose sets set_parameters moved differently, the rows of a
    // population that tunes the sets) fuzzify their points and fire their rules in vector lanes together, and each
    // point is then aggregated on its own system's output sets; other systems evaluate their points one system
    // after the other. Allocates nothing after the first call of a size on a thread.
    static void evaluate_systems(const Engine* const* systems, const std::size_t* counts, std::size_t n_systems,
                                 const double* X, double* Y);
    // Whether evaluate_systems fires this system's rules and other's in the same lanes: both on the grid path and
    // copies of one Engine (the same variables, options and rules), neither of whose consequents or rule weights
    // set_parameters has changed since; their sets may differ.
    bool shares_rules(const Engine& other) const;
    Trace trace(const double* x) const;

    // Row-major X[n][n_inputs] -> Y[n][n_outputs], split over `threads` (<= 0: all hardware threads). Throws
    // std::invalid_argument on a stateful system (its rows go in order: evaluate_sequence).
    void evaluate_batch(const double* X, std::size_t n, double* Y, int threads = 0) const override;
    // The same on Eigen matrices, without a copy: X is n x n_inputs, Y n x n_outputs, both row-major with any
    // row stride (e.g. a block of a larger matrix). Throws std::invalid_argument on mismatched shapes.
    using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    void evaluate_batch(const Eigen::Ref<const RowMatrix>& X, Eigen::Ref<RowMatrix> Y, int threads = 0) const;

    // The system with the numbers `map` addresses set from x (map.size() values, as ParameterMap::apply), in
    // place: the tables that depend on them are refreshed, nothing is compiled anew, and after the first call
    // nothing is allocated. Evaluates to the same bits as an Engine built from the changed spec. Throws
    // std::invalid_argument, leaving the engine unchanged, as apply() does, or when the map was made for another
    // structure.
    void set_parameters(const ParameterMap& map, const double* x);

private:
    struct Workspace;
    // The constructor's steps, in its order.
    void plan_outputs();
    void compile_inputs();
    void compile_rules();
    void reserve_terms(bool any_sets);
    void compile_functions();
    void build_terms();         // consequent terms, their tables and rule groups, from spec_'s rules
    void tabulate(std::size_t term);
    void refresh_weights();     // rule_weight_ and the grid path's pair rules, from spec_'s rules
    void refresh_memberships(std::size_t input);  // the Gaussian tables of one input's sets
    template <bool AndMin, bool OrMax>
    void fire(const double* mu, double* w) const;
    void fire_general(const double* mu, double* w) const;  // any T-norm / S-norm, through ops_
    void fuzzify(const double* x, double* mu) const;
    // fuzzify() in two halves around the exp of the Gaussian sets (memberships [0, n_memberships_), padded with
    // zeros to mu_stride()): the exp arguments, or the memberships themselves when a set is not Gaussian; then
    // the complements, hedges and the neutral 1 and 0.
    void fuzzify_arguments(const double* x, double* mu) const;
    void fuzzify_finish(double* mu) const;
    std::size_t mu_stride() const { return std::max(n_mu_, (n_memberships_ + 3) / 4 * 4); }
    template <bool AndMin>
    void grid_from_memberships(const double* mu, double* y, Workspace& ws) const;
    // evaluate_many's path for many points: one inference per vector lane (fuzzy/lanes.hpp).
    bool lanes_fit(std::size_t n) const;
    void grid_lanes(const double* X, std::size_t n, double* Y, Workspace& ws) const;
    // Input i of n points (X row-major) as the memberships see it, then 0 up to `columns`: xi[0 .. columns).
    void lane_inputs(const double* X, std::size_t n, std::size_t columns, std::size_t i, double* xi) const;
    // The lanes' memberships [0, n_memberships_) of n points (X row-major), then of x = 0 up to `columns`, into
    // the first columns of mu's rows of np entries, with xi as scratch (`columns` entries); then, over all np
    // columns, the complements, hedges and the neutral 1 and 0.
    void lane_memberships(const double* X, std::size_t n, std::size_t columns, double* mu, std::size_t np,
                          double* xi) const;
    void lane_finish(double* mu, std::size_t np) const;
    // The lane kernels' view of this system's rules on the memberships mu of np points.
    detail::GridLanes lanes_view(const double* mu, std::size_t np, double* total, double* moment) const;
    // grid_from_memberships after the rule firing: the aggregate of the output's terms at level(j) for term j of
    // output_terms_[0], and its centroid.
    template <class Level>
    void grid_aggregate(Level level, double* y, Workspace& ws) const;
    double input(const double* x, std::size_t i) const;
    void run(const double* x, double* y, Workspace& ws, Trace* trace) const;
    void fire_rules(const double* x, Workspace& ws) const;  // fuzzification and rule firing: ws.mu, ws.w
    // Output o of a row from its rules' strengths w; y holds the row's outputs before o (a Function reads them).
    double output_value(std::size_t o, const double* x, const double* w, const double* y, Workspace& ws,
                        Trace* trace) const;
    // Some rule concluding output o fired (w > 0): fuzzylite's output is not empty.
    bool concluded(std::size_t o, const double* w) const;
    template <bool AndMin>
    void run_grid(const double* x, double* y, Workspace& ws) const;
    // A weighted (Takagi-Sugeno) output from the rules' strengths w.
    double weighted_output(std::size_t output, const double* x, const double* w, const double* y, Workspace& ws) const;
    double term_value(const MembershipFunction& term, const double* x) const;
    // fired: some rule concluding the output fired (the fuzzylite methods need it where agg is 0 everywhere).
    double defuzzify(std::size_t output, const double* agg, bool fired = true) const;
    // Rows k < n at X + k * x_stride -> Y + k * y_stride, over threads.
    void evaluate_rows(const double* X, std::size_t x_stride, std::size_t n, double* Y, std::size_t y_stride,
                       int threads) const;
    double no_fire(std::size_t output) const;

    FisSpec spec_;
    EngineOptions options_;
    std::size_t samples_ = 0;  // options_.samples
    // [output]: its method (FisSpec::defuzz_of), whether it is a weighted (Takagi-Sugeno) output, its sample count
    // and that rounded up to a multiple of 8 (the padding holds zeros); 0 samples on a weighted output.
    std::vector<Defuzz> defuzz_;
    std::vector<char> weighted_;
    std::vector<char> tsukamoto_;  // [output]: a weighted output of Tsukamoto terms (membership.hpp)
    std::vector<std::size_t> out_samples_, out_stride_;
    std::size_t stride_ = 0;  // the term tables' row length: the largest out_stride_ (at least samples_ rounded up)
    // Fuzzification, flattened over all input MFs; Gaussians get a branch-free path.
    std::vector<std::size_t> mf_offset_;   // first flat membership index of each input
    std::size_t n_memberships_ = 0;
    std::vector<double> gauss_c_, gauss_den_;  // per flat membership: centre and 2 sigma^2 (den 0: not gaussmf)
    bool all_gauss_ = false;
    bool all_and_ = false;  // no OR rule: rules are read in order, without the and_rules_ indirection
    bool any_not_ = false;  // memberships [n, 2n) hold 1 - mu when some rule uses NOT
    // Hedged antecedents: membership hedged_begin_ + h holds mu[source]^power (1 - that when negate), after the
    // complements; one entry per distinct (set, exponent, NOT) that rules use.
    struct HedgedMembership {
        int source;
        double power;
        bool negate;
    };
    std::vector<HedgedMembership> hedged_;
    std::size_t hedged_begin_ = 0;
    // [output]: some rule hedges its activation degree there (Rule::degree_hedge); that output then reads
    // per-rule heights the hedges make, and the system never takes the grid path.
    std::vector<char> degree_hedged_;
    // fuzzylite's Function terms, compiled (empty where a set is of another type): per flat input membership
    // and per output set. Their variables are x, the inputs (as input() sees them), then on a Takagi-Sugeno
    // output term the outputs, in function_values.
    std::vector<Expression> in_program_;
    std::vector<std::vector<Expression>> out_program_;
    bool any_function_ = false;
    bool reads_outputs_ = false;  // some Function term reads an output
    bool any_locked_ = false;     // some output is lock-previous
    // [x, the inputs, the outputs when reads_outputs_]: the values a Function reads, in a per-thread buffer
    // (allocated on a thread's first call); output k is y[k] for k < o (this row's), else prior[k] (the previous
    // row's; prior nullptr: NaN).
    double* function_values(const double* x, const double* y, std::size_t o, const double* prior) const;
    // The heights of the rules on output o: w itself, or their hedged copy in ws.wh.
    const double* heights(std::size_t o, const double* w, Workspace& ws) const;
    // Operator families (fast_fire: the fire<> templates).
    detail::Operators ops_;
    // Rules, flattened to a fixed arity: rule r reads membership indices rule_idx_[r * arity_ ..], padded with an
    // index whose value is neutral for the rule's connective (1 for AND, 0 for OR), which leaves min/prod/max/probor
    // exact. and_rules_ / or_rules_ list the rules of each connective.
    std::size_t arity_ = 1;
    std::size_t n_mu_ = 0;  // workspace length: memberships, complements, then the neutral 1 and 0
    std::vector<int> rule_idx_;
    std::vector<std::size_t> rule_used_;  // entries of rule r before its padding
    std::vector<std::size_t> and_rules_, or_rules_;  // the flat rules of each connective
    // Rules whose antecedent is an expression (Rule::expression), fired after the flat rules, in rule order: rule
    // expression_rules_[k] runs expression_steps_[expression_begin_[k] .. expression_begin_[k + 1]) on a fixed
    // stack. A proposition step reads membership `source` (an input's; hedged by its codes
    // expression_hedges_[hedge_begin .. hedge_end)) or, on an output, the chained degree of set `source` of
    // output `output_index` from the rules before it.
    struct ExpressionStep {
        AntecedentNode::Kind kind;
        bool output;
        int source;
        std::size_t output_index;
        std::size_t hedge_begin, hedge_end;
    };
    std::vector<std::size_t> expression_rules_;
    std::vector<std::size_t> expression_begin_;
    std::vector<ExpressionStep> expression_steps_;
    std::vector<double> expression_hedges_;
    void compile_expression(std::size_t rule);
    void fire_expressions(const double* mu, double* w) const;
    double chained_degree(std::size_t output, int term, std::size_t rule, const double* w) const;
    std::vector<double> rule_weight_;
    std::vector<std::vector<std::pair<int, int>>> output_rules_;  // [output]: (rule, term) pairs that conclude it
    // Consequent terms: one per distinct (output, signed MF index, hedge), tabulated on that output's sample grid.
    std::vector<std::size_t> term_output_;
    std::vector<std::vector<int>> output_terms_;  // [output]: its terms
    std::vector<int> term_rules_;                  // rules grouped by consequent term ...
    std::vector<std::size_t> term_rule_begin_;     // ... term t's are term_rules_[begin[t] .. begin[t + 1])
    // The common grid controller (one output, two-input AND rules, max aggregation, centroid) fires its rules
    // straight into the term levels: the two membership indices (pair_idx_[2 q], pair_idx_[2 q + 1]) and the
    // weight of each rule q, in term_rules_ order.
    std::vector<int> pair_idx_;
    std::vector<double> pair_weight_;
    bool grid_path_ = false;
    std::vector<double> term_table_;       // [term * stride_ + k]
    std::vector<std::vector<double>> grid_;  // [output][k < stride_]
    // What each term is: its signed MF index and hedge exponent (output: term_output_). Capacity for
    // max_terms_ terms is reserved, so that rebuilding the terms for new consequents never allocates.
    std::vector<int> term_code_;
    std::vector<double> term_power_;
    std::vector<std::size_t> term_fill_;  // build_terms' cursor per term
    std::size_t max_terms_ = 0;
    std::vector<double> scratch_;  // set_parameters' working memory
    // Who made the rules (shares_rules): a number drawn at construction and again whenever set_parameters changes
    // consequents or weights; a copy keeps it. Unequal for two systems does not say their rules differ.
    std::uint64_t rules_id_ = 0;
    // The same for all of the system's numbers, drawn again by every set_parameters: evaluate_systems keeps the
    // systems' Gaussian centres and widths laid out per point while the systems keep theirs.
    std::uint64_t sets_id_ = 0;
};

}  // namespace fpid::fuzzy
