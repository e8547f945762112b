// Private: the checks validate() makes of one set, for callers that change sets in place (parameters.cpp).
#pragma once

#include <cstddef>
#include <string>

#include "../util/errors.hpp"
#include "fpid/fuzzy/expression.hpp"
#include "fpid/fuzzy/spec.hpp"

namespace fpid::fuzzy {

// "inputs[i].mfs[m] 'NAME' (type)": how messages name a set.
std::string set_where(const char* kind, std::size_t i, std::size_t m, const MembershipFunction& mf);
// validate_mf on n parameters p of a set of this type; `at` is built only on failure.
void check_mf(MFType type, const double* p, std::size_t n, fpid::detail::LazyText at, std::size_t n_inputs);
// The type's own shape constraints (membership.cpp's table), after check_mf has checked count and finiteness.
void check_mf_shape(MFType type, const double* p, std::size_t n, fpid::detail::LazyText at);
// A Sugeno linear term [p1 .. pm k] whose value over the input ranges, summed over every rule, overflows.
void check_linear_bound(const FisSpec& spec, const double* p, fpid::detail::LazyText at);
// What a functionmf's formula may read: x alone (a Mamdani output's set, tabulated once), x and the inputs (an
// input's set), or x, the inputs and the outputs (a Takagi-Sugeno output term, membership.hpp).
enum class FunctionReads { x_only, inputs, outputs };
// A functionmf's formula compiled against the spec: variable 0 is x, variable i + 1 input i, then (reads ==
// outputs) variable n_inputs + 1 + k output k. Throws std::invalid_argument prefixed with `at`.
Expression compile_function(const FisSpec& spec, const MembershipFunction& mf, const std::string& at, FunctionReads reads);

}  // namespace fpid::fuzzy
