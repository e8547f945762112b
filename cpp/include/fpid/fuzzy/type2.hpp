// Interval type-2 fuzzy inference systems, MATLAB's mamfistype2 / sugfistype2: every input set (and every
// Mamdani output set) is an interval between a lower and an upper membership function, rules fire over an
// interval [w_lower, w_upper], and type reduction turns the interval-valued result into an interval of outputs
// [y_l, y_r] whose mean is the crisp output. Units as in fpid/fuzzy/spec.hpp: those of the spec's variables.
//
// Lower MF (MATLAB's LowerScale and LowerLag, docs/type2.md): from the upper MF u(x), the type-1 set of the
// spec,
//   l(x) = scale * max(0, (u(x) - lag) / (1 - lag)),
// with lag = the left lag where x lies left of the set's peak and the right lag elsewhere. So the lower MF rises
// from zero where the upper one reaches `lag` and is at most `scale` high; scale 1 and lag 0 give l = u exactly,
// and the system is then its type-1 self (the same bits with Karnik-Mendel reduction).
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "fpid/fuzzy/engine.hpp"

namespace fpid::fuzzy {

struct LowerMF {
    double scale = 1.0;               // LowerScale, in (0, 1]: the lower MF's height
    std::vector<double> lag = {0.0};  // LowerLag: one value for both sides, or [left, right]; each in [0, 1)
};

// Type reduction of an interval weighted average: Karnik-Mendel (2001), enhanced KM (Wu & Mendel 2009),
// IASC (Duran, Bernal & Melgarejo 2008) and enhanced IASC (Wu & Nie 2011). All four find the same interval
// [y_l, y_r] (the extremes over the embedded type-1 sets); they differ in the number of passes they need.
enum class TypeReduction { karnik_mendel, ekm, iasc, eiasc };
const char* to_string(TypeReduction t);
std::optional<TypeReduction> type_reduction_from_string(const std::string& name);  // MATLAB's names

// A type-1 spec of upper MFs plus the lower MF of every set. Sugeno outputs (constant, linear) stay type-1, as
// in MATLAB. An empty input_lower / output_lower means scale 1 and lag 0 on every set of that kind.
// Mamdani: defuzz must be centroid (the type reduction is a centroid); Sugeno: wtaver (type-reduced) or wtsum
// (the mean of the interval's ends of the weighted sum). Not supported: NOT and hedges on Sugeno consequents.
struct Type2Spec {
    FisSpec upper;
    std::vector<std::vector<LowerMF>> input_lower;   // [input][mf]
    std::vector<std::vector<LowerMF>> output_lower;  // [output][mf], Mamdani only
    TypeReduction type_reduction = TypeReduction::karnik_mendel;
};

// The same lower MF on every set of `upper` (its inputs, and its outputs when Mamdani).
Type2Spec type2_from(FisSpec upper, const LowerMF& lower);

// Throws std::invalid_argument naming the parameter, e.g. "input_lower[0][2] 'NS': LowerScale must be in (0, 1]".
void validate(const Type2Spec& spec);

// Lower MF value at x of the set `upper` (validated as in validate()).
double lower_membership(const MembershipFunction& upper, const LowerMF& lower, double x);

// The interval of one inference, for users who want to see inside it.
struct Type2Trace {
    std::vector<double> firing_lower, firing_upper;  // [rule], after the rule weight
    std::vector<double> y_lower, y_upper;            // [output]: the type-reduced interval [y_l, y_r]
    std::vector<double> outputs;                     // [output]: (y_l + y_r) / 2
};

namespace detail {
struct Interval;  // a type-reduced interval [l, r] (private: src/fuzzy/type2_reduction.hpp)
}

// A compiled type-2 system, immutable, an Flc; evaluate() may be called from any number of threads at once and
// allocates nothing after the first call on a thread. Options as for Engine (samples: the Mamdani output grid).
class Type2Engine final : public Flc {
public:
    Type2Engine(Type2Spec spec, EngineOptions options = {});

    const Type2Spec& spec() const { return spec_; }
    const EngineOptions& options() const { return options_; }
    std::size_t n_inputs() const override { return spec_.upper.inputs.size(); }
    std::size_t n_outputs() const override { return spec_.upper.outputs.size(); }
    const std::vector<Variable>& inputs() const override { return spec_.upper.inputs; }

    void evaluate(const double* x, double* y) const override;
    Type2Trace trace(const double* x) const;
    // Row-major X[n][n_inputs] -> Y[n][n_outputs], split over `threads` (<= 0: all hardware threads).
    void evaluate_batch(const double* X, std::size_t n, double* Y, int threads = 0) const override;
    using RowMatrix = Engine::RowMatrix;
    void evaluate_batch(const Eigen::Ref<const RowMatrix>& X, Eigen::Ref<RowMatrix> Y, int threads = 0) const;

    struct Workspace;  // per-thread scratch memory (private)

private:
    // Construction (type2_compile.cpp), in this order.
    void compile_inputs();   // the flat membership tables and the lower MFs' constants
    void compile_rules();    // rule entries (derived slots for NOT and hedges), operators
    void compile_outputs();  // Mamdani grids and the consequent terms tabulated on them
    // One inference (type2_inference.cpp).
    void run(const double* x, double* y, Workspace& ws, Type2Trace* trace) const;
    void fuzzify(const double* x, double* lo, double* up) const;
    void fire(const double* mu, double* w) const;
    // Output o's type-reduced interval from the rules' firing intervals [wl, wu]. fired: whether the output has
    // support (a rule concluding it fires; for Mamdani, its upper aggregate is not 0 everywhere); the interval
    // is then the caller's no-fire value instead.
    detail::Interval sugeno_interval(std::size_t o, const double* x, const double* wl, const double* wu,
                                     Workspace& ws, bool& fired) const;
    detail::Interval mamdani_interval(std::size_t o, const double* wl, const double* wu, Workspace& ws,
                                      bool& fired) const;
    double input(const double* x, std::size_t i) const;
    double no_fire(std::size_t o) const;

    Type2Spec spec_;
    EngineOptions options_;
    // Memberships, flattened over all input sets: upper then lower from the upper with per-set constants.
    std::vector<std::size_t> mf_offset_;
    std::size_t n_memberships_ = 0;
    std::vector<double> gauss_c_, gauss_den_;  // gaussmf centre and 2 sigma^2 (all_gauss_: every input set)
    bool all_gauss_ = false;
    std::vector<double> peak_, scale_, lag_lo_, lag_hi_, inv_lo_, inv_hi_;  // inv = 1 / (1 - lag)
    // Rule entries that need a transformed membership (NOT, hedge): slot derived_begin_ + d.
    struct Derived {
        int source;
        double power;
        bool negate;
    };
    std::vector<Derived> derived_;
    std::size_t derived_begin_ = 0, n_mu_ = 0;  // n_mu_: memberships, derived, then the neutral 1 and 0
    std::size_t arity_ = 1;
    std::vector<int> rule_idx_;           // [rule * arity_ + q], padded with the connective's neutral slot
    std::vector<std::size_t> rule_used_;  // entries of each rule before the padding
    std::vector<unsigned char> rule_or_;
    std::vector<double> rule_weight_;
    detail::Operators ops_;  // fast_fire: padding is exact, fold over arity_; clip_terms: each term clipped once per bound
    // Mamdani: output grids and consequent terms tabulated twice (upper, lower) on them.
    std::size_t samples_ = 0, stride_ = 0;
    std::vector<std::vector<double>> grid_;
    std::vector<std::vector<int>> output_terms_;                  // [output]: its terms
    std::vector<std::vector<std::pair<int, int>>> output_rules_;  // [output]: (rule, term)
    std::vector<int> term_rules_;
    std::vector<std::size_t> term_rule_begin_;
    std::vector<double> table_up_, table_lo_;  // [term * stride_ + k]
};

}  // namespace fpid::fuzzy
