// What a controller needs of a fuzzy logic controller (FLC), whatever its kind: the type-1 Engine
// (fpid/fuzzy/engine.hpp) and the interval type-2 Type2Engine (fpid/fuzzy/type2.hpp) are both an Flc. A
// controller block holds one Flc and calls it through this interface, never asking which kind it is; only code
// that batches type-1 inferences across systems (the population's lockstep rollouts) asks as_type1(), once per
// system, and then calls the Engine itself. Inputs and outputs are numbers in the units of the system's
// variables.
#pragma once

#include <cstddef>
#include <vector>

#include "fpid/fuzzy/spec.hpp"

namespace fpid::fuzzy {

class Engine;

class Flc {
public:
    virtual ~Flc() = default;

    virtual std::size_t n_inputs() const = 0;
    virtual std::size_t n_outputs() const = 0;
    // The input variables, each with its range [lo, hi] (a type-2 system's are those of its upper sets).
    virtual const std::vector<Variable>& inputs() const = 0;
    // x: n_inputs values, y: n_outputs values. Thread-safe.
    virtual void evaluate(const double* x, double* y) const = 0;
    // A single-output system's output at x; throws std::invalid_argument for another output count.
    double evaluate1(const double* x) const;
    // Row-major X[n][n_inputs] -> Y[n][n_outputs], split over `threads` (<= 0: all hardware threads); the same
    // bits as n calls of evaluate().
    virtual void evaluate_batch(const double* X, std::size_t n, double* Y, int threads = 0) const = 0;
    // This system as a type-1 Engine, for a caller that runs Engine's own batched paths; null for another kind.
    virtual const Engine* as_type1() const { return nullptr; }

protected:
    Flc() = default;
    Flc(const Flc&) = default;
    Flc& operator=(const Flc&) = default;
};

}  // namespace fpid::fuzzy
