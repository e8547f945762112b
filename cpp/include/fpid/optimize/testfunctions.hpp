// Standard benchmark functions for checking optimizers without a simulator (all minimum 0):
//   sphere      sum x_k^2                                              minimum at 0
//   rosenbrock  sum_{k<d-1} 100 (x_{k+1} - x_k^2)^2 + (1 - x_k)^2         minimum at (1, ..., 1)
//   rastrigin   10 d + sum (x_k^2 - 10 cos(2 pi x_k))                   minimum at 0
//   ackley      -20 exp(-0.2 sqrt(mean x_k^2)) - exp(mean cos(2 pi x_k)) + 20 + e    minimum at 0
// Dimensionless: x and the value are plain numbers (cos takes x_k in radians).
#pragma once

#include <cstddef>
#include <optional>
#include <string>

#include "fpid/optimize/objective.hpp"

namespace fpid::opt::testfn {

enum class Name { sphere, rosenbrock, rastrigin, ackley };

std::optional<Name> from_string(const std::string& s);
const char* to_string(Name n);

double sphere(const double* x, std::size_t d);
double rosenbrock(const double* x, std::size_t d);
double rastrigin(const double* x, std::size_t d);
double ackley(const double* x, std::size_t d);
double evaluate(Name name, const double* x, std::size_t d);

// The function as a batch objective (rows evaluated serially: these are far too cheap to thread).
BatchObjective batch(Name name);

}  // namespace fpid::opt::testfn
