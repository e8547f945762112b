#include "fpid/optimize/testfunctions.hpp"

#include <cmath>

namespace fpid::opt::testfn {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kE = 2.71828182845904523536;
}  // namespace

std::optional<Name> from_string(const std::string& s) {
    if (s == "sphere") return Name::sphere;
    if (s == "rosenbrock") return Name::rosenbrock;
    if (s == "rastrigin") return Name::rastrigin;
    if (s == "ackley") return Name::ackley;
    return std::nullopt;
}

const char* to_string(Name n) {
    switch (n) {
        case Name::sphere: return "sphere";
        case Name::rosenbrock: return "rosenbrock";
        case Name::rastrigin: return "rastrigin";
        case Name::ackley: return "ackley";
    }
    return "?";
}

double sphere(const double* x, std::size_t d) {
    double s = 0.0;
    for (std::size_t k = 0; k < d; ++k) s += x[k] * x[k];
    return s;
}

double rosenbrock(const double* x, std::size_t d) {
    double s = 0.0;
    for (std::size_t k = 0; k + 1 < d; ++k) {
        const double a = x[k + 1] - x[k] * x[k], b = 1.0 - x[k];
        s += 100.0 * a * a + b * b;
    }
    return s;
}

double rastrigin(const double* x, std::size_t d) {
    double s = 10.0 * static_cast<double>(d);
    for (std::size_t k = 0; k < d; ++k) s += x[k] * x[k] - 10.0 * std::cos(2.0 * kPi * x[k]);
    return s;
}

double ackley(const double* x, std::size_t d) {
    double sq = 0.0, cs = 0.0;
    for (std::size_t k = 0; k < d; ++k) {
        sq += x[k] * x[k];
        cs += std::cos(2.0 * kPi * x[k]);
    }
    const double dd = static_cast<double>(d);
    return -20.0 * std::exp(-0.2 * std::sqrt(sq / dd)) - std::exp(cs / dd) + 20.0 + kE;
}

double evaluate(Name name, const double* x, std::size_t d) {
    switch (name) {
        case Name::sphere: return sphere(x, d);
        case Name::rosenbrock: return rosenbrock(x, d);
        case Name::rastrigin: return rastrigin(x, d);
        case Name::ackley: return ackley(x, d);
    }
    return 0.0;
}

BatchObjective batch(Name name) {
    using Fn = double (*)(const double*, std::size_t);
    Fn fn = name == Name::sphere       ? &sphere
            : name == Name::rosenbrock ? &rosenbrock
            : name == Name::rastrigin  ? &rastrigin
                                       : &ackley;
    return [fn](const double* X, std::size_t n, std::size_t d, double* f) {
        for (std::size_t i = 0; i < n; ++i) f[i] = fn(X + i * d, d);
    };
}

}  // namespace fpid::opt::testfn
