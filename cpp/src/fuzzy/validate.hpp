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
// A functionmf's formula compiled against the spec: variable 0 is x, variable i + 1 input i. x_only: a
// Mamdani output's set, which may read x alone. Throws std::invalid_argument prefixed with `at`.
Expression compile_function(const FisSpec& spec, const MembershipFunction& mf, const std::string& at, bool x_only);

}  // namespace fpid::fuzzy
