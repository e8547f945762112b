// What every FLC kind shares (fpid/fuzzy/flc.hpp).
#include "fpid/fuzzy/flc.hpp"

#include <string>

#include "../util/errors.hpp"

namespace fpid::fuzzy {

double Flc::evaluate1(const double* x) const {
    if (n_outputs() != 1) fpid::detail::fail("evaluate1: the FIS has " + std::to_string(n_outputs()) + " outputs");
    double y;
    evaluate(x, &y);
    return y;
}

}  // namespace fpid::fuzzy
