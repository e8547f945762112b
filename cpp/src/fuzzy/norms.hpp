// Private: the function of each T-norm / S-norm family (fpid/fuzzy/spec.hpp), for an engine to call through.
#pragma once

#include "fpid/fuzzy/engine.hpp"
#include "fpid/fuzzy/spec.hpp"

namespace fpid::fuzzy {

using NormFn = double (*)(double, double);
NormFn tnorm_fn(TNorm op);
NormFn snorm_fn(SNorm op);

// min or prod: the T-norms the templated and clipped paths are exact for.
inline bool min_or_prod(TNorm t) { return t == TNorm::min || t == TNorm::prod; }
// The operator families of `spec`, as both engines hold them (engine.hpp, detail::Operators).
detail::Operators operators_of(const FisSpec& spec);

}  // namespace fpid::fuzzy
