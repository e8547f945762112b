// Ready-made fuzzy systems from the literature. Dimensionless: inputs and output are numbers on [-1, 1].
#pragma once

#include "fpid/fuzzy/engine.hpp"

namespace fpid::fuzzy {

// Mohamed & Abbas, Table 1 and Fig. 5: inputs E (error) and CE (change of error), output u, each on [-1, 1]
// with 7 Gaussian sets NB..PB centred at -1, -2/3, ..., 1; sigma = 0.1416 puts neighbours' crossing at 0.5.
// 49 rules, min/max/min/max/centroid. Input 1 is E, input 2 is CE.
FisSpec paper_flc(double sigma = 0.1416);

}  // namespace fpid::fuzzy
