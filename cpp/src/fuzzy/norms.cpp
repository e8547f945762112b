// The T-norm and S-norm families of fpid/fuzzy/spec.hpp, each written as the formula stated there, and the
// function an engine calls for each (chosen once, when it is compiled).
#include "norms.hpp"

namespace fpid::fuzzy {

namespace {
inline double lower(double a, double b) { return b < a ? b : a; }
inline double upper(double a, double b) { return a < b ? b : a; }

double t_min(double a, double b) { return lower(a, b); }
double t_prod(double a, double b) { return a * b; }
double t_bounded_difference(double a, double b) { return upper(0.0, a + b - 1.0); }
double t_drastic_product(double a, double b) { return upper(a, b) == 1.0 ? lower(a, b) : 0.0; }
double t_einstein_product(double a, double b) { return (a * b) / (2.0 - (a + b - a * b)); }
double t_hamacher_product(double a, double b) { return a + b == 0.0 ? 0.0 : (a * b) / (a + b - a * b); }
double t_nilpotent_minimum(double a, double b) { return a + b > 1.0 ? lower(a, b) : 0.0; }

double s_max(double a, double b) { return upper(a, b); }
double s_probor(double a, double b) { return a + b - a * b; }
double s_sum(double a, double b) { return a + b; }
double s_bounded_sum(double a, double b) { return lower(1.0, a + b); }
double s_drastic_sum(double a, double b) { return lower(a, b) == 0.0 ? upper(a, b) : 1.0; }
double s_einstein_sum(double a, double b) { return (a + b) / (1.0 + a * b); }
// (a + b - 2ab) / (1 - ab) in the complements p = 1 - a, q = 1 - b: a q + b p over p + q - p q. Written as it
// reads, both differences cancel as ab nears 1 (an aggregate building up to 1 gets there), to S(1 - 2^-53, 1) = 2
// and five digits lost at a = b = 1 - 1e-10. Symmetric in a and b to the bit.
double s_hamacher_sum(double a, double b) {
    if (a == 0.0 || b == 0.0) return a + b;  // the identity, exactly ((p + 1) - p need not be 1)
    const double p = 1.0 - a, q = 1.0 - b;
    const double den = p + q - p * q;
    return den == 0.0 ? 1.0 : (a * q + b * p) / den;
}
double s_nilpotent_maximum(double a, double b) { return a + b < 1.0 ? upper(a, b) : 1.0; }
double s_normalized_sum(double a, double b) { return (a + b) / upper(1.0, a + b); }
}  // namespace

NormFn tnorm_fn(TNorm op) {
    switch (op) {
        case TNorm::min: return t_min;
        case TNorm::prod: return t_prod;
        case TNorm::bounded_difference: return t_bounded_difference;
        case TNorm::drastic_product: return t_drastic_product;
        case TNorm::einstein_product: return t_einstein_product;
        case TNorm::hamacher_product: return t_hamacher_product;
        case TNorm::nilpotent_minimum: return t_nilpotent_minimum;
    }
    return t_min;
}

NormFn snorm_fn(SNorm op) {
    switch (op) {
        case SNorm::max: return s_max;
        case SNorm::probor: return s_probor;
        case SNorm::sum:
        case SNorm::unbounded_sum: return s_sum;
        case SNorm::bounded_sum: return s_bounded_sum;
        case SNorm::drastic_sum: return s_drastic_sum;
        case SNorm::einstein_sum: return s_einstein_sum;
        case SNorm::hamacher_sum: return s_hamacher_sum;
        case SNorm::nilpotent_maximum: return s_nilpotent_maximum;
        case SNorm::normalized_sum: return s_normalized_sum;
    }
    return s_max;
}

double tnorm(TNorm op, double a, double b) { return tnorm_fn(op)(a, b); }
double snorm(SNorm op, double a, double b) { return snorm_fn(op)(a, b); }

detail::Operators operators_of(const FisSpec& spec) {
    detail::Operators ops;
    ops.fast_fire = min_or_prod(spec.and_method) && (spec.or_method == SNorm::max || spec.or_method == SNorm::probor);
    ops.clip_terms = min_or_prod(spec.imp_method) && spec.agg_method == SNorm::max;
    ops.and_fn = tnorm_fn(spec.and_method);
    ops.or_fn = snorm_fn(spec.or_method);
    ops.imp_fn = tnorm_fn(spec.imp_method);
    ops.agg_fn = snorm_fn(spec.agg_method);
    return ops;
}

}  // namespace fpid::fuzzy
