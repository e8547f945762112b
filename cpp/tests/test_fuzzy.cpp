// Unit tests of the fuzzy engine: MF formulas against values computed by hand from MATLAB's definitions
// (trimf.m, trapmf.m, ..., pimf.m), validation messages, closed-form defuzzification, batch == single.
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "throws_with.hpp"

#include "fpid/fuzzy/engine.hpp"
#include "fpid/fuzzy/presets.hpp"

using namespace fpid::fuzzy;

namespace {

constexpr double kExact = 1e-15;

double mu(MFType t, std::vector<double> p, double x) { return membership({"m", t, std::move(p)}, x); }

// One input x on [0, 1] with a set that is 1 everywhere, one output y with the given set: the only rule
// fires at `weight`, so the aggregated set is the output set clipped at `weight`.
FisSpec one_rule(MembershipFunction out, double lo, double hi, Defuzz defuzz, double weight = 1.0) {
    FisSpec s;
    s.defuzz = defuzz;
    s.inputs = {{"x", 0.0, 1.0, {{"all", MFType::trapmf, {-1.0, 0.0, 1.0, 2.0}}}}};
    s.outputs = {{"y", lo, hi, {std::move(out)}}};
    s.rules = {{{1}, {1}, weight, Connective::and_}};
    return s;
}

FisSpec small_sugeno(Defuzz defuzz) {
    FisSpec s;
    s.type = FisType::sugeno;
    s.defuzz = defuzz;
    s.inputs = {{"x", 0.0, 4.0, {{"A", MFType::trimf, {0.0, 1.0, 3.0}}, {"B", MFType::trimf, {1.0, 3.0, 4.0}}}}};
    s.outputs = {{"z", -10.0, 10.0, {{"k", MFType::constant, {2.0}}, {"l", MFType::linear, {3.0, -1.0}}}}};
    s.rules = {{{1}, {1}, 1.0, Connective::and_}, {{2}, {2}, 0.5, Connective::and_}};
    return s;
}

}  // namespace

// -- membership functions -------------------------------------------------------------------------------

TEST_CASE("gaussmf: exp(-(x - c)^2 / (2 sigma^2))") {
    CHECK(mu(MFType::gaussmf, {2.0, 1.0}, 1.0) == 1.0);
    CHECK(std::fabs(mu(MFType::gaussmf, {2.0, 1.0}, 3.0) - std::exp(-0.5)) <= kExact);
    CHECK(std::fabs(mu(MFType::gaussmf, {2.0, 1.0}, -1.0) - std::exp(-0.5)) <= kExact);
    CHECK(std::fabs(mu(MFType::gaussmf, {0.5, 0.0}, 1.0) - std::exp(-2.0)) <= kExact);
    CHECK(mu(MFType::gaussmf, {0.1, 0.0}, 1e200) == 0.0);  // underflows cleanly, no NaN
}

TEST_CASE("trimf: peak, slopes, shoulders, a == b and b == c") {
    const std::vector<double> p{0.0, 1.0, 3.0};
    CHECK(mu(MFType::trimf, p, 1.0) == 1.0);
    CHECK(mu(MFType::trimf, p, 0.5) == 0.5);
    CHECK(mu(MFType::trimf, p, 2.0) == 0.5);
    CHECK(mu(MFType::trimf, p, 2.5) == 0.25);
    CHECK(mu(MFType::trimf, p, 0.0) == 0.0);
    CHECK(mu(MFType::trimf, p, 3.0) == 0.0);
    CHECK(mu(MFType::trimf, p, -7.0) == 0.0);
    CHECK(mu(MFType::trimf, p, 7.0) == 0.0);
    // a == b: a right triangle, 1 at b and 0 left of it (MATLAB: x <= a gives 0, then x == b gives 1)
    CHECK(mu(MFType::trimf, {1.0, 1.0, 3.0}, 1.0) == 1.0);
    CHECK(mu(MFType::trimf, {1.0, 1.0, 3.0}, 0.999) == 0.0);
    CHECK(mu(MFType::trimf, {1.0, 1.0, 3.0}, 2.0) == 0.5);
    CHECK(mu(MFType::trimf, {0.0, 2.0, 2.0}, 2.0) == 1.0);
    CHECK(mu(MFType::trimf, {0.0, 2.0, 2.0}, 1.0) == 0.5);
    CHECK(mu(MFType::trimf, {0.0, 2.0, 2.0}, 2.001) == 0.0);
    // a == b == c: a singleton
    CHECK(mu(MFType::trimf, {1.0, 1.0, 1.0}, 1.0) == 1.0);
    CHECK(mu(MFType::trimf, {1.0, 1.0, 1.0}, 1.0 + 1e-12) == 0.0);
}

TEST_CASE("trapmf: plateau, slopes, vertical sides") {
    const std::vector<double> p{0.0, 1.0, 2.0, 4.0};
    CHECK(mu(MFType::trapmf, p, 0.5) == 0.5);
    CHECK(mu(MFType::trapmf, p, 1.0) == 1.0);
    CHECK(mu(MFType::trapmf, p, 1.5) == 1.0);
    CHECK(mu(MFType::trapmf, p, 2.0) == 1.0);
    CHECK(mu(MFType::trapmf, p, 3.0) == 0.5);
    CHECK(mu(MFType::trapmf, p, 3.5) == 0.25);
    CHECK(mu(MFType::trapmf, p, 0.0) == 0.0);
    CHECK(mu(MFType::trapmf, p, 4.0) == 0.0);
    CHECK(mu(MFType::trapmf, p, -1.0) == 0.0);
    CHECK(mu(MFType::trapmf, {1.0, 1.0, 2.0, 3.0}, 1.0) == 1.0);
    CHECK(mu(MFType::trapmf, {1.0, 1.0, 2.0, 3.0}, 0.99) == 0.0);
    CHECK(mu(MFType::trapmf, {0.0, 1.0, 2.0, 2.0}, 2.0) == 1.0);
    CHECK(mu(MFType::trapmf, {0.0, 1.0, 2.0, 2.0}, 2.01) == 0.0);
    CHECK(mu(MFType::trapmf, {0.0, 1.0, 1.0, 2.0}, 1.0) == 1.0);  // b == c: a triangle
    CHECK(mu(MFType::trapmf, {0.0, 1.0, 1.0, 2.0}, 1.5) == 0.5);
}

TEST_CASE("gbellmf: 1 / (1 + |(x - c)/a|^(2b))") {
    const std::vector<double> p{2.0, 3.0, 1.0};
    CHECK(mu(MFType::gbellmf, p, 1.0) == 1.0);
    CHECK(mu(MFType::gbellmf, p, 3.0) == 0.5);
    CHECK(mu(MFType::gbellmf, p, -1.0) == 0.5);
    CHECK(std::fabs(mu(MFType::gbellmf, p, 5.0) - 1.0 / 65.0) <= kExact);
    CHECK(std::fabs(mu(MFType::gbellmf, {-2.0, 3.0, 1.0}, 5.0) - 1.0 / 65.0) <= kExact);  // the sign of a is irrelevant
    CHECK(mu(MFType::gbellmf, {1.0, -1.0, 0.0}, 0.0) == 0.0);                    // 0^(negative) = inf, as MATLAB
}

TEST_CASE("sigmf, dsigmf, psigmf") {
    CHECK(mu(MFType::sigmf, {2.0, 1.0}, 1.0) == 0.5);
    CHECK(std::fabs(mu(MFType::sigmf, {2.0, 1.0}, 1.0 + std::log(3.0) / 2.0) - 0.75) <= kExact);
    CHECK(std::fabs(mu(MFType::sigmf, {-2.0, 1.0}, 1.0 + std::log(3.0) / 2.0) - 0.25) <= kExact);
    CHECK(mu(MFType::sigmf, {1e3, 0.0}, -10.0) == 0.0);  // exp overflow gives 0, not NaN
    const double s1 = 1.0 / (1.0 + std::exp(-5.0 * (3.0 - 2.0))), s2 = 1.0 / (1.0 + std::exp(-5.0 * (3.0 - 7.0)));
    CHECK(std::fabs(mu(MFType::dsigmf, {5.0, 2.0, 5.0, 7.0}, 3.0) - std::fabs(s1 - s2)) <= kExact);
    CHECK(std::fabs(mu(MFType::dsigmf, {5.0, 7.0, 5.0, 2.0}, 3.0) - std::fabs(s1 - s2)) <= kExact);  // |.|: order-free
    CHECK(mu(MFType::psigmf, {2.0, 3.0, -2.0, 3.0}, 3.0) == 0.25);
    const double p1 = 1.0 / (1.0 + std::exp(-2.0 * (4.0 - 3.0))), p2 = 1.0 / (1.0 + std::exp(5.0 * (4.0 - 8.0)));
    CHECK(std::fabs(mu(MFType::psigmf, {2.0, 3.0, -5.0, 8.0}, 4.0) - (p1 * p2)) <= kExact);
}

TEST_CASE("gauss2mf: 1 between the centres, each side its own Gaussian; c1 > c2 multiplies both") {
    const std::vector<double> p{1.0, 2.0, 0.5, 4.0};
    CHECK(mu(MFType::gauss2mf, p, 2.0) == 1.0);
    CHECK(mu(MFType::gauss2mf, p, 3.0) == 1.0);
    CHECK(mu(MFType::gauss2mf, p, 4.0) == 1.0);
    CHECK(std::fabs(mu(MFType::gauss2mf, p, 1.0) - std::exp(-0.5)) <= kExact);
    CHECK(std::fabs(mu(MFType::gauss2mf, p, 4.5) - std::exp(-0.5)) <= kExact);
    CHECK(std::fabs(mu(MFType::gauss2mf, {1.0, 4.0, 1.0, 2.0}, 3.0) - std::exp(-1.0)) <= kExact);
    // left side is 1 here
    CHECK(std::fabs(mu(MFType::gauss2mf, {1.0, 4.0, 1.0, 2.0}, 5.0) - std::exp(-4.5)) <= kExact);
}

TEST_CASE("smf and zmf: the two quadratic halves, and MATLAB's step when a >= b") {
    const std::vector<double> p{1.0, 3.0};
    CHECK(mu(MFType::smf, p, 0.0) == 0.0);
    CHECK(mu(MFType::smf, p, 1.0) == 0.0);
    CHECK(mu(MFType::smf, p, 1.5) == 0.125);
    CHECK(mu(MFType::smf, p, 2.0) == 0.5);
    CHECK(mu(MFType::smf, p, 2.5) == 0.875);
    CHECK(mu(MFType::smf, p, 3.0) == 1.0);
    CHECK(mu(MFType::smf, p, 9.0) == 1.0);
    CHECK(mu(MFType::zmf, p, 0.0) == 1.0);
    CHECK(mu(MFType::zmf, p, 1.0) == 1.0);
    CHECK(mu(MFType::zmf, p, 1.5) == 0.875);
    CHECK(mu(MFType::zmf, p, 2.0) == 0.5);
    CHECK(mu(MFType::zmf, p, 2.5) == 0.125);
    CHECK(mu(MFType::zmf, p, 3.0) == 0.0);
    CHECK(mu(MFType::zmf, p, 9.0) == 0.0);
    // smf.m: if a >= b, y = x >= (a + b)/2;  zmf.m: y = x <= (a + b)/2
    CHECK(mu(MFType::smf, {2.0, 2.0}, 2.0) == 1.0);
    CHECK(mu(MFType::smf, {2.0, 2.0}, 1.99) == 0.0);
    CHECK(mu(MFType::smf, {3.0, 1.0}, 2.0) == 1.0);
    CHECK(mu(MFType::smf, {3.0, 1.0}, 1.5) == 0.0);
    CHECK(mu(MFType::smf, {3.0, 1.0}, 2.5) == 1.0);
    CHECK(mu(MFType::zmf, {2.0, 2.0}, 2.0) == 1.0);
    CHECK(mu(MFType::zmf, {2.0, 2.0}, 2.01) == 0.0);
    CHECK(mu(MFType::zmf, {3.0, 1.0}, 2.0) == 1.0);
    CHECK(mu(MFType::zmf, {3.0, 1.0}, 2.5) == 0.0);
    CHECK(mu(MFType::zmf, {3.0, 1.0}, 1.5) == 1.0);
}

TEST_CASE("pimf = smf(a, b) * zmf(c, d)") {
    const std::vector<double> p{0.0, 1.0, 2.0, 4.0};
    CHECK(mu(MFType::pimf, p, 0.0) == 0.0);
    CHECK(mu(MFType::pimf, p, 0.5) == 0.5);
    CHECK(mu(MFType::pimf, p, 0.25) == 0.125);
    CHECK(mu(MFType::pimf, p, 1.5) == 1.0);
    CHECK(mu(MFType::pimf, p, 3.0) == 0.5);
    CHECK(mu(MFType::pimf, p, 3.5) == 0.125);
    CHECK(mu(MFType::pimf, p, 4.0) == 0.0);
    CHECK(mu(MFType::pimf, {1.0, 1.0, 1.0, 1.0}, 1.0) == 1.0);
    CHECK(mu(MFType::pimf, {1.0, 1.0, 1.0, 1.0}, 1.1) == 0.0);
}

TEST_CASE("pwlmf interpolates its points and holds the end values") {
    const std::vector<double> p{0.0, 0.25, 2.0, 1.0, 2.0, 0.5, 4.0, 0.0};  // a step at x = 2
    CHECK(mu(MFType::pwlmf, p, -1.0) == 0.25);
    CHECK(mu(MFType::pwlmf, p, 0.0) == 0.25);
    CHECK(mu(MFType::pwlmf, p, 1.0) == 0.625);
    CHECK(mu(MFType::pwlmf, p, 2.0) == 1.0);  // the first point at a shared x
    CHECK(mu(MFType::pwlmf, p, 3.0) == 0.25);
    CHECK(mu(MFType::pwlmf, p, 4.0) == 0.0);
    CHECK(mu(MFType::pwlmf, p, 9.0) == 0.0);
    CHECK(mf_param_count(MFType::pwlmf, 3) == 0);
}

TEST_CASE("fuzzylite's shapes and hedges") {
    CHECK(mu(MFType::concavemf, {2.0, 6.0}, 2.0) == 0.5);
    CHECK(mu(MFType::concavemf, {8.0, 4.0}, 8.0) == 0.5);  // (i - e) / (i - 2e + x), mirrored
    CHECK(mu(MFType::cosinemf, {5.0, 4.0}, 5.0) == 1.0);
    CHECK(mu(MFType::cosinemf, {5.0, 4.0}, 7.5) == 0.0);
    CHECK(mu(MFType::spikemf, {3.0, 2.0}, 3.0) == 1.0);
    CHECK(mu(MFType::binarymf, {7.0, 10.0}, 7.0) == 1.0);
    CHECK(mu(MFType::binarymf, {7.0, 10.0}, 6.0) == 0.0);
    CHECK(hedge(0.25, kHedgeExtremely) == 0.125);
    CHECK(hedge(0.75, kHedgeExtremely) == 0.875);
    CHECK(hedge(0.5, kHedgeSeldom) == 0.5);
    CHECK(hedge(0.3, kHedgeAny) == 1.0);
    CHECK(hedge(0.25, 2.0) == 0.0625);
}

TEST_CASE("fuzzylite's consequent hedges weigh the rule by the hedged activation degree") {
    // x = 2: A fires 0.5, B 0.5 (weight 0.5: 0.25); "very very" on rule 1 weighs it 0.5^4, "not" on rule 2 0.75.
    FisSpec s = small_sugeno(Defuzz::wtaver);
    s.rules[0].degree_hedge = {{2.0, 2.0}};
    s.rules[1].degree_hedge = {{kHedgeNot}};
    const double x = 2.0, w1 = 0.0625, w2 = 0.75, z2 = 3.0 * x - 1.0;
    CHECK(std::fabs(Engine(s).evaluate1(&x) - (w1 * 2.0 + w2 * z2) / (w1 + w2)) < kExact);
    // A rule that does not fire concludes nothing, whatever its hedges: at x = 0.5 only A fires.
    const double x0 = 0.5;
    CHECK(Engine(s).evaluate1(&x0) == 2.0);
    s.rules[1].degree_hedge = {{-5.0}};
    CHECK(throws_with([&] { Engine{s}; }, "rules[1]: output 1 degree hedges: code -5"));
    s.rules[1].degree_hedge = {{}, {}};
    CHECK(throws_with([&] { Engine{s}; }, "degree hedges have 2 lists, expected 1"));
}

TEST_CASE("constant and linear have no membership") {
    CHECK(throws_with([] { mu(MFType::constant, {1.0}, 0.0); }, "Sugeno output term"));
    CHECK(throws_with([] { mu(MFType::linear, {1.0, 2.0}, 0.0); }, "Sugeno output term"));
}

TEST_CASE("MF names and parameter counts") {
    for (const MFTypeInfo& info : kMFTypes) {
        const MFType t = info.type;
        CHECK(&mf_info(t) == &info);  // the table is in the enum's order
        auto back = mf_type_from_string(to_string(t));
        REQUIRE(back);
        CHECK(*back == t);
    }
    CHECK(!mf_type_from_string("gauss"));
    CHECK(!mf_type_from_string("Gaussmf"));
    CHECK(mf_param_count(MFType::gaussmf, 5) == 2);
    CHECK(mf_param_count(MFType::gbellmf, 5) == 3);
    CHECK(mf_param_count(MFType::pimf, 5) == 4);
    CHECK(mf_param_count(MFType::constant, 5) == 1);
    CHECK(mf_param_count(MFType::linear, 5) == 6);
}

// -- validation -----------------------------------------------------------------------------------------

TEST_CASE("validate_mf names the set and the broken constraint") {
    auto v = [](MFType t, std::vector<double> p, std::size_t n_in = 1) {
        return [=] { validate_mf({"PS", t, p}, "at", n_in); };
    };
    CHECK(throws_with(v(MFType::gaussmf, {0.0, 1.0}), "at: sigma must be > 0"));
    CHECK(throws_with(v(MFType::gaussmf, {-0.5, 1.0}), "sigma must be > 0, got -0.5"));
    CHECK(throws_with(v(MFType::gaussmf, {1e-300 * -1.0, 1.0}), "got -1e-300"));
    CHECK(throws_with(v(MFType::gaussmf, {1.0}), "at: expected 2 parameters, got 1"));
    CHECK(throws_with(v(MFType::trimf, {1.0, 2.0, 3.0, 4.0}), "expected 3 parameters, got 4"));
    CHECK(throws_with(v(MFType::linear, {1.0, 2.0}, 2), "expected 3 parameters, got 2"));
    CHECK(throws_with(v(MFType::gaussmf, {std::nan(""), 1.0}), "parameter 1 is not finite, got nan"));
    CHECK(throws_with(v(MFType::sigmf, {1.0, std::numeric_limits<double>::infinity()}), "parameter 2 is not finite"));
    CHECK(throws_with(v(MFType::gauss2mf, {1.0, 0.0, 0.0, 1.0}), "sigma1 and sigma2 must be > 0"));
    CHECK(throws_with(v(MFType::trimf, {1.0, 0.0, 3.0}), "a <= b <= c, got [1, 0, 3]"));
    CHECK(throws_with(v(MFType::trimf, {0.0, 4.0, 3.0}), "a <= b <= c"));
    CHECK(throws_with(v(MFType::trapmf, {0.0, 1.0, 0.5, 3.0}), "a <= b <= c <= d, got [0, 1, 0.5, 3]"));
    CHECK(throws_with(v(MFType::pimf, {0.0, 1.0, 2.0, 1.5}), "a <= b <= c <= d"));
    CHECK(throws_with(v(MFType::gbellmf, {0.0, 1.0, 0.5}), "width a must be non-zero"));
    CHECK(throws_with(v(MFType::pwlmf, {0.0, 1.0, 2.0}), "an even number >= 4 of parameters, got 3"));
    CHECK(throws_with(v(MFType::pwlmf, {0.0, 1.0}), "got 2"));
    CHECK(throws_with(v(MFType::pwlmf, {1.0, 0.0, 0.5, 1.0}), "point 2: x must not decrease, got 0.5 after 1"));
    CHECK(throws_with(v(MFType::pwlmf, {0.0, 0.0, 1.0, -0.1}), "point 2: membership must be in [0, 1], got -0.1"));
    // allowed: degenerate smf/zmf, any sigmoid slope, a == b == c
    validate_mf({"s", MFType::smf, {3.0, 1.0}}, "at", 1);
    validate_mf({"z", MFType::zmf, {1.0, 1.0}}, "at", 1);
    validate_mf({"g", MFType::sigmf, {0.0, 1.0}}, "at", 1);
    validate_mf({"t", MFType::trimf, {1.0, 1.0, 1.0}}, "at", 1);
}

TEST_CASE("a sigma whose 2 sigma^2 is not a normal finite double is refused (it gave NaN memberships)") {
    auto v = [](MFType t, std::vector<double> p) { return [=] { validate_mf({"G", t, p}, "at", 1); }; };
    // The limits: 2 sigma^2 >= DBL_MIN and finite, i.e. sigma in [sqrt(DBL_MIN / 2), sqrt(DBL_MAX / 2)].
    const double lo = std::sqrt(std::numeric_limits<double>::min() / 2.0) * (1.0 + 1e-15);
    const double hi = std::sqrt(std::numeric_limits<double>::max() / 2.0) * (1.0 - 1e-15);
    for (double bad : {5e-324, 1e-160, 1.05e-154, 9.49e153, 1e200, std::numeric_limits<double>::max()}) {
        CHECK(throws_with(v(MFType::gaussmf, {bad, 0.0}), "at: sigma = "));
        CHECK(throws_with(v(MFType::gaussmf, {bad, 0.0}), "2 sigma^2 must be a normal finite double"));
        CHECK(throws_with(v(MFType::gauss2mf, {1.0, 0.0, bad, 1.0}), "at: sigma2 = "));
        CHECK(throws_with(v(MFType::gauss2mf, {bad, 0.0, 1.0, 1.0}), "at: sigma1 = "));
    }
    for (double ok : {lo, 1e-150, 1.0, 1e150, hi}) {
        validate_mf({"G", MFType::gaussmf, {ok, 0.0}}, "at", 1);
        validate_mf({"G", MFType::gauss2mf, {ok, 0.0, ok, 1.0}}, "at", 1);
        // Accepted sigmas give a membership in [0, 1] everywhere: 1 at the centre, never NaN.
        CHECK(mu(MFType::gaussmf, {ok, 0.0}, 0.0) == 1.0);
        for (double x : {-1.7e308, -1.0, 1e-300, 1e300}) {
            CHECK(mu(MFType::gaussmf, {ok, 0.0}, x) >= 0.0);
            CHECK(mu(MFType::gaussmf, {ok, 0.0}, x) <= 1.0);
        }
    }
}

TEST_CASE("sigmf with a = 0 is the constant 0.5 even where x - c overflows (was 0 * inf = NaN)") {
    const double big = std::numeric_limits<double>::max();
    CHECK(mu(MFType::sigmf, {0.0, -big}, big) == 0.5);
    CHECK(mu(MFType::sigmf, {-0.0, big}, -big) == 0.5);
    CHECK(mu(MFType::psigmf, {0.0, -big, 0.0, big}, big) == 0.25);
    CHECK(mu(MFType::dsigmf, {0.0, -big, 0.0, big}, big) == 0.0);
    CHECK(mu(MFType::sigmf, {0.0, 1.0}, 1.0) == 0.5);
    // a != 0 where x - c overflows: exp(-inf) = 0 or exp(inf) = inf, both finite memberships.
    CHECK(mu(MFType::sigmf, {1.0, -big}, big) == 1.0);
    CHECK(mu(MFType::sigmf, {-1.0, -big}, big) == 0.0);
}

TEST_CASE("validate names the part of the FIS at fault") {
    const FisSpec good = paper_flc();
    validate(good);
    auto broken = [&](auto edit) {
        return [=] {
            FisSpec s = good;
            edit(s);
            validate(s);
        };
    };
    CHECK(throws_with(broken([](FisSpec& s) { s.inputs.clear(); }), "inputs: a FIS needs at least one input"));
    CHECK(throws_with(broken([](FisSpec& s) { s.outputs.clear(); }), "outputs: a FIS needs at least one output"));
    CHECK(throws_with(broken([](FisSpec& s) { s.defuzz = Defuzz::wtaver; }), "defuzz: a Mamdani FIS takes"));
    CHECK(throws_with(broken([](FisSpec& s) { s.type = FisType::sugeno; }),
                      "defuzz: a Sugeno FIS takes wtaver or wtsum"));
    CHECK(throws_with(broken([](FisSpec& s) { s.inputs[1].hi = -1.0; }),
                      "inputs[1] 'CE': range must be finite and increasing, got [-1, -1]"));
    CHECK(throws_with(broken([](FisSpec& s) { s.outputs[0].lo = std::nan(""); }),
                      "outputs[0] 'u': range must be finite"));
    CHECK(throws_with(broken([](FisSpec& s) { s.inputs[0].hi = std::numeric_limits<double>::infinity(); }),
                      "range must be finite"));
    CHECK(throws_with(broken([](FisSpec& s) { s.outputs[0].mfs.clear(); }),
                      "needs at least one membership function"));  // an input may have none (a linear term's)
    CHECK(throws_with(broken([](FisSpec& s) { s.inputs[1].mfs[4].params[0] = 0.0; }),
                      "inputs[1].mfs[4] 'PS' (gaussmf): sigma must be > 0"));
    CHECK(throws_with(broken([](FisSpec& s) { s.outputs[0].mfs[2].params.pop_back(); }),
                      "outputs[0].mfs[2] 'NS' (gaussmf): expected 2 parameters, got 1"));
    CHECK(throws_with(broken([](FisSpec& s) { s.inputs[0].mfs[0] = {"k", MFType::constant, {1.0}}; }),
                      "constant and linear are output terms"));
    CHECK(throws_with(broken([](FisSpec& s) { s.outputs[0].mfs[0] = {"k", MFType::constant, {1.0}}; }),
                      "constant and linear need a Sugeno FIS"));
    CHECK(throws_with(broken([](FisSpec& s) { s.rules[3].antecedent = {1}; }),
                      "rules[3]: antecedent has 1 entries, expected 2"));
    CHECK(throws_with(broken([](FisSpec& s) { s.rules[0].consequent = {1, 1}; }),
                      "rules[0]: consequent has 2 entries, expected 1"));
    CHECK(throws_with(broken([](FisSpec& s) { s.rules[5].antecedent[1] = 8; }),
                      "rules[5]: input 2 index 8 out of range (7 MFs)"));
    CHECK(throws_with(broken([](FisSpec& s) { s.rules[5].antecedent[0] = -8; }),
                      "rules[5]: input 1 index -8 out of range"));
    CHECK(throws_with(broken([](FisSpec& s) { s.rules[2].consequent[0] = 8; }),
                      "rules[2]: output 1 index 8 out of range"));
    CHECK(throws_with(broken([](FisSpec& s) { s.rules[2].antecedent = {0, 0}; }), "rules[2]: uses no input"));
    CHECK(throws_with(broken([](FisSpec& s) { s.rules[1].weight = 1.5; }),
                      "rules[1]: weight must be in [0, 1], got 1.5"));
    CHECK(throws_with(broken([](FisSpec& s) { s.rules[1].weight = -1e-9; }), "got -1e-09"));
    CHECK(throws_with(broken([](FisSpec& s) { s.rules[1].weight = std::nan(""); }),
                      "rules[1]: weight must be in [0, 1]"));
    // allowed: negated antecedents and consequents (Mamdani), unused inputs, unused outputs, zero weight
    FisSpec ok = good;
    ok.rules[0].antecedent = {-7, 0};
    ok.rules[1].consequent = {-2};
    ok.rules[2].consequent = {0};
    ok.rules[3].weight = 0.0;
    validate(ok);

    FisSpec sug = small_sugeno(Defuzz::wtaver);
    validate(sug);
    sug.rules[0].consequent = {-1};
    validate(sug);  // NOT on a Sugeno consequent: the toolkit's 1 - w
    sug.rules[0].antecedent_hedge = {0.0};
    CHECK(throws_with([&] { validate(sug); }, "rules[0]: input 1 hedge exponent must be finite and > 0, got 0"));
    sug.rules[0].antecedent_hedge = {2.0, 2.0};
    CHECK(throws_with([&] { validate(sug); }, "rules[0]: input hedges have 2 entries, expected 1"));
    sug.rules[0].antecedent_hedge = {};
    sug.rules[0].consequent_hedge = {std::numeric_limits<double>::infinity()};
    CHECK(throws_with([&] { validate(sug); }, "rules[0]: output 1 hedge exponent must be finite and > 0"));
    sug.rules[0].consequent = {0};
    sug.rules[0].consequent_hedge = {2.0};
    CHECK(throws_with([&] { validate(sug); }, "rules[0]: output 1 has a hedge (exponent 2) but no membership function"));
    sug = small_sugeno(Defuzz::wtaver);
    sug.outputs[0].mfs[1].params.push_back(1.0);
    CHECK(throws_with([&] { validate(sug); }, "outputs[0].mfs[1] 'l' (linear): expected 2 parameters, got 3"));
    sug = small_sugeno(Defuzz::wtaver);
    sug.outputs[0].mfs[0] = {"g", MFType::gaussmf, {1.0, 0.0}};
    CHECK(throws_with([&] { validate(sug); }, "a Sugeno output takes constant or linear"));
}

TEST_CASE("Engine options are checked") {
    EngineOptions o;
    o.samples = 1;
    CHECK(throws_with([&] { Engine e(paper_flc(), o); }, "samples must be >= 2, got 1"));
    o.samples = 2;
    Engine two(paper_flc(), o);  // the smallest grid: both ends of the range
    const double x[2] = {0.3, -0.2};
    const double y = two.evaluate1(x);
    CHECK(y >= -1.0);
    CHECK(y <= 1.0);
    o = {};
    o.no_fire_value = std::numeric_limits<double>::quiet_NaN();
    CHECK(throws_with([&] { Engine e(paper_flc(), o); }, "no_fire_value must be finite"));
    FisSpec bad = paper_flc();
    bad.rules[0].weight = 2.0;
    CHECK(throws_with([&] { Engine e(bad); }, "rules[0]: weight"));
    FisSpec two_out = paper_flc();
    two_out.outputs.push_back(two_out.outputs[0]);
    for (auto& r : two_out.rules) r.consequent.push_back(1);
    Engine e2(two_out);
    CHECK(throws_with([&] { e2.evaluate1(x); }, "evaluate1: the FIS has 2 outputs"));
}

// -- defuzzification in closed form ---------------------------------------------------------------------

TEST_CASE("centroid: a triangle with vertices on the 101-point grid gives (a + b + c)/3") {
    // [-1, 2] on 101 points has step 0.03; -0.4, 0.2, 1.4 are grid points, where the discrete sums are exact
    // trapezoid rules of a piecewise-linear set and of z times it.
    Engine e(one_rule({"T", MFType::trimf, {-0.4, 0.2, 1.4}}, -1.0, 2.0, Defuzz::centroid));
    const double x = 0.5;
    CHECK(std::fabs(e.evaluate1(&x) - 0.4) <= 1e-15);
    // prod implication scales the set by the weight, which cancels
    FisSpec s = one_rule({"T", MFType::trimf, {-0.4, 0.2, 1.4}}, -1.0, 2.0, Defuzz::centroid, 0.3);
    s.imp_method = ImpMethod::prod;
    CHECK(std::fabs(Engine(s).evaluate1(&x) - 0.4) <= 1e-15);
    // a set symmetric about the middle of the range
    Engine sym(one_rule({"G", MFType::gaussmf, {0.3, 0.0}}, -1.0, 1.0, Defuzz::centroid));
    CHECK(std::fabs(sym.evaluate1(&x)) <= 1e-15);
}

TEST_CASE("bisector: the first sample where the running area reaches half") {
    EngineOptions o;
    o.samples = 11;
    // mu_k = k/10 on z_k = k/10: total 5.5, running sums ..., 2.1 (k = 6), 2.8 (k = 7): first >= 2.75 at z = 0.7
    Engine e(one_rule({"T", MFType::trimf, {0.0, 1.0, 1.0}}, 0.0, 1.0, Defuzz::bisector), o);
    const double x = 0.5;
    CHECK(std::fabs(e.evaluate1(&x) - 0.7) <= kExact);
    // 5 samples, clipped at 0.25: mu = 0, .25, .25, .25, .25 (exact), total 1, the running sum is exactly half
    // at z = 0.5: MATLAB's ">=" stops there (">" would give 0.75)
    o.samples = 5;
    Engine c(one_rule({"T", MFType::trimf, {0.0, 1.0, 1.0}}, 0.0, 1.0, Defuzz::bisector, 0.25), o);
    CHECK(c.evaluate1(&x) == 0.5);
    Engine u(one_rule({"T", MFType::trimf, {0.0, 1.0, 1.0}}, 0.0, 1.0, Defuzz::bisector), o);
    CHECK(u.evaluate1(&x) == 0.75);  // 0, .25, .5, .75, 1: half of 2.5 is first reached at .75 (sum 1.5)
}

TEST_CASE("mom, som, lom: som and lom choose by absolute value, as MATLAB's defuzz") {
    // plateau of a trapezoid on [-0.6, 0.2], sampled every 0.02 on [-1, 1]
    const MembershipFunction t{"T", MFType::trapmf, {-0.8, -0.6, 0.2, 0.4}};
    const double x = 0.5;
    CHECK(std::fabs(Engine(one_rule(t, -1.0, 1.0, Defuzz::mom)).evaluate1(&x) - (-0.2)) <= 1e-15);
    CHECK(std::fabs(Engine(one_rule(t, -1.0, 1.0, Defuzz::som)).evaluate1(&x)) <= 1e-15);
    CHECK(std::fabs(Engine(one_rule(t, -1.0, 1.0, Defuzz::lom)).evaluate1(&x) - (-0.6)) <= 1e-15);
    // on a positive range value and |value| agree
    const MembershipFunction p{"P", MFType::trapmf, {1.0, 2.0, 3.0, 4.0}};
    CHECK(std::fabs(Engine(one_rule(p, 0.0, 5.0, Defuzz::som)).evaluate1(&x) - 2.0) <= 1e-15);
    CHECK(std::fabs(Engine(one_rule(p, 0.0, 5.0, Defuzz::lom)).evaluate1(&x) - 3.0) <= 1e-15);
    CHECK(std::fabs(Engine(one_rule(p, 0.0, 5.0, Defuzz::mom)).evaluate1(&x) - 2.5) <= 1e-15);
    // a tie in |value| (plateau [-0.5, 0.5]): the first one found wins, as MATLAB's min/max
    const MembershipFunction s{"S", MFType::trapmf, {-0.7, -0.5, 0.5, 0.7}};
    CHECK(std::fabs(Engine(one_rule(s, -1.0, 1.0, Defuzz::lom)).evaluate1(&x) - (-0.5)) <= 1e-15);
    CHECK(std::fabs(Engine(one_rule(s, -1.0, 1.0, Defuzz::som)).evaluate1(&x)) <= 1e-15);
}

TEST_CASE("fuzzylite's fl_bisector, fl_mom, fl_som, fl_lom, by hand") {
    EngineOptions o;
    o.samples = 10;
    o.sampling = Sampling::midpoint;  // z_k = (k + 1/2)/10 on [0, 1], as fuzzylite samples
    const double x = 0.5;
    // 1 on [0, 0.5], 0 after: a = 1 at z = .05 ... .45 and 0 at .55 ... .95. Left takes .05 (A_l = 1); right
    // takes .95 ... .45 while A_l > A_r (A_r = 1 at .45); on the tie left takes .15, right .35, left .25: the last
    // two are x_l = .25 (A_l = 3) and x_r = .35 (A_r = 2), so (3 * .35 + 2 * .25) / 5 = 0.31.
    const MembershipFunction half{"H", MFType::trapmf, {-1.0, -0.5, 0.5, 0.5}};
    CHECK(std::fabs(Engine(one_rule(half, 0.0, 1.0, Defuzz::fl_bisector), o).evaluate1(&x) - 0.31) <= 1e-15);
    CHECK(std::fabs(Engine(one_rule(half, 0.0, 1.0, Defuzz::bisector), o).evaluate1(&x) - 0.25) <= 1e-15);
    // Two plateaus at the same height on a negative range, [-0.9, -0.7] and [-0.4, -0.2], sampled every 0.1 on
    // [-1, 0]: fuzzylite's smallest and largest are by value (-0.85, -0.25), MATLAB's by |value| the other way;
    // fl_mom is the middle of the first plateau (-0.8), MATLAB's mom the mean of all four maxima (-0.55).
    FisSpec two = one_rule({"A", MFType::trapmf, {-1.2, -0.9, -0.7, -0.65}}, -1.0, 0.0, Defuzz::fl_som);
    two.outputs[0].mfs.push_back({"B", MFType::trapmf, {-0.45, -0.4, -0.2, 0.1}});
    two.rules.push_back({{1}, {2}, 1.0, Connective::and_});
    const std::pair<Defuzz, double> expected[] = {{Defuzz::fl_som, -0.85}, {Defuzz::fl_lom, -0.25},
                                                  {Defuzz::fl_mom, -0.8},  {Defuzz::som, -0.25},
                                                  {Defuzz::lom, -0.85},    {Defuzz::mom, -0.55}};
    for (const auto& [d, want] : expected) {
        two.defuzz = d;
        CHECK(std::fabs(Engine(two, o).evaluate1(&x) - want) <= 1e-15);
    }
    // Rules fire but the set is 0 at every sample (its term lies outside the range): fuzzylite's loops give
    // NaN (0/0), the middle of the first and last samples, the first, the last; MATLAB's methods the no-fire value.
    FisSpec out = one_rule({"T", MFType::trimf, {2.0, 3.0, 4.0}}, 0.0, 1.0, Defuzz::fl_bisector);
    CHECK(std::isnan(Engine(out, o).evaluate1(&x)));
    const std::pair<Defuzz, double> empty[] = {{Defuzz::fl_mom, 0.5}, {Defuzz::fl_som, 0.05}, {Defuzz::fl_lom, 0.95},
                                               {Defuzz::mom, 0.5},    {Defuzz::som, 0.5},     {Defuzz::bisector, 0.5}};
    for (const auto& [d, want] : empty) {
        out.defuzz = d;
        CHECK(std::fabs(Engine(out, o).evaluate1(&x) - want) <= 1e-15);
    }
    out.defuzz = Defuzz::fl_som;
    o.no_fire_value = -3.0;
    CHECK(std::fabs(Engine(out, o).evaluate1(&x) - 0.05) <= 1e-15);  // rules fired: not the no-fire value
    out.inputs[0].mfs[0] = {"A", MFType::trimf, {0.0, 0.1, 0.2}};    // now none fires at x = 0.5
    CHECK(Engine(out, o).evaluate1(&x) == -3.0);
    CHECK(std::string(to_string(Defuzz::fl_mom)) == "fl_mom");
}

TEST_CASE("no rule fired: the middle of the range, or no_fire_value") {
    FisSpec s = one_rule({"T", MFType::trimf, {0.0, 1.0, 2.0}}, -1.0, 4.0, Defuzz::centroid);
    s.inputs[0].mfs[0] = {"A", MFType::trimf, {0.0, 0.1, 0.2}};
    const double x = 0.5;
    for (Defuzz d : {Defuzz::centroid, Defuzz::bisector, Defuzz::mom, Defuzz::som, Defuzz::lom}) {
        s.defuzz = d;
        CHECK(Engine(s).evaluate1(&x) == 1.5);
        EngineOptions o;
        o.no_fire_value = -3.0;
        CHECK(Engine(s, o).evaluate1(&x) == -3.0);
    }
    FisSpec sug = small_sugeno(Defuzz::wtsum);
    const double far = 3.5;  // B only: B = 0.5, times the weight 0.5
    CHECK(std::fabs(Engine(sug).evaluate1(&far) - (0.25 * (3.0 * 3.5 - 1.0))) <= kExact);
    const double zero = 0.0;  // neither A nor B
    CHECK(Engine(sug).evaluate1(&zero) == 0.0);  // (-10 + 10)/2
    sug.outputs[0].lo = 2.0;
    CHECK(Engine(sug).evaluate1(&zero) == 6.0);
}

TEST_CASE("Sugeno wtaver and wtsum by hand") {
    // x = 2: A = 0.5, B = 0.5; rule 2 weight 0.5 -> w = (0.5, 0.25), z = (2, 3*2 - 1 = 5)
    const double x = 2.0;
    CHECK(std::fabs(Engine(small_sugeno(Defuzz::wtaver)).evaluate1(&x) - (0.5 * 2.0 + 0.25 * 5.0) / 0.75) <= kExact);
    CHECK(std::fabs(Engine(small_sugeno(Defuzz::wtsum)).evaluate1(&x) - (0.5 * 2.0 + 0.25 * 5.0)) <= kExact);
    const double x1 = 1.0;  // A only
    CHECK(Engine(small_sugeno(Defuzz::wtaver)).evaluate1(&x1) == 2.0);
}

TEST_CASE("operators: prod, probor, NOT, rules that skip an input") {
    FisSpec s;
    s.type = FisType::sugeno;
    s.defuzz = Defuzz::wtsum;
    s.inputs = {{"a", 0.0, 1.0, {{"A", MFType::trimf, {0.0, 1.0, 1.0}}}},  // mu = a
                {"b", 0.0, 1.0, {{"B", MFType::trimf, {0.0, 1.0, 1.0}}}}};
    s.outputs = {{"z", 0.0, 1.0, {{"one", MFType::constant, {1.0}}}}};
    const double x[2] = {0.25, 0.5};
    auto strength = [&](Rule r, AndMethod am, OrMethod om) {
        FisSpec t = s;
        t.and_method = am;
        t.or_method = om;
        t.rules = {r};
        return Engine(t).evaluate1(x);  // wtsum of a unit constant: the firing strength
    };
    const Rule both{{1, 1}, {1}, 1.0, Connective::and_}, either{{1, 1}, {1}, 1.0, Connective::or_};
    CHECK(strength(both, AndMethod::min, OrMethod::max) == 0.25);
    CHECK(strength(both, AndMethod::prod, OrMethod::max) == 0.125);
    CHECK(strength(either, AndMethod::min, OrMethod::max) == 0.5);
    CHECK(strength(either, AndMethod::min, OrMethod::probor) == 0.625);
    CHECK(strength({{-1, 1}, {1}, 1.0, Connective::and_}, AndMethod::min, OrMethod::max) == 0.5);     // min(.75, .5)
    CHECK(strength({{-1, -1}, {1}, 1.0, Connective::and_}, AndMethod::prod, OrMethod::max) == 0.375);  // .75 * .5
    CHECK(strength({{0, 1}, {1}, 0.5, Connective::and_}, AndMethod::min, OrMethod::max) == 0.25);      // b only, weight
    CHECK(strength({{1, 0}, {1}, 1.0, Connective::or_}, AndMethod::min, OrMethod::probor) == 0.25);
}

TEST_CASE("Mamdani aggregation sum and probor on two overlapping clipped sets") {
    FisSpec s;
    s.inputs = {{"a", 0.0, 1.0, {{"A", MFType::trimf, {0.0, 1.0, 1.0}}}}};
    s.outputs = {{"y", 0.0, 1.0,
                  {{"L", MFType::trapmf, {-1.0, 0.0, 0.5, 0.5}}, {"R", MFType::trapmf, {0.5, 0.5, 1.0, 2.0}}}}};
    s.rules = {{{1}, {1}, 1.0, Connective::and_},
               {{-1}, {2}, 1.0, Connective::and_},
               {{1}, {2}, 0.5, Connective::and_}};
    const double x = 0.25;  // strengths 0.25, 0.75, 0.125; L on [0, 0.5], R on [0.5, 1], both at z = 0.5
    EngineOptions o;
    o.samples = 3;  // z = 0, 0.5, 1
    Trace tr;
    s.agg_method = AggMethod::sum;
    tr = Engine(s, o).trace(&x);
    CHECK(tr.aggregated[0] == (std::vector<double>{0.25, 0.25 + 0.75 + 0.125, 0.875}));
    s.agg_method = AggMethod::probor;
    tr = Engine(s, o).trace(&x);
    const double pr = 0.75 + 0.125 - 0.75 * 0.125;
    CHECK(std::fabs(tr.aggregated[0][1] - (0.25 + pr - 0.25 * pr)) <= kExact);
    CHECK(std::fabs(tr.aggregated[0][2] - pr) <= kExact);
    s.agg_method = AggMethod::max;
    s.imp_method = ImpMethod::prod;
    tr = Engine(s, o).trace(&x);
    CHECK(tr.aggregated[0] == (std::vector<double>{0.25, 0.75, 0.75}));
    // a negated consequent is 1 - mu of the output set: NOT L is 0, 0, 1 on the grid; clipped at 0.25
    s.rules = {{{1}, {-1}, 1.0, Connective::and_}};
    s.imp_method = ImpMethod::min;
    tr = Engine(s, o).trace(&x);
    CHECK(tr.aggregated[0] == (std::vector<double>{0.0, 0.0, 0.25}));
    CHECK(tr.outputs[0] == 1.0);
}

// -- grids, trace, presets, batch -----------------------------------------------------------------------

TEST_CASE("sample grids: MATLAB linspace and fuzzylite midpoints") {
    const double x = 0.5;
    EngineOptions o;
    o.samples = 7;
    Trace lin = Engine(one_rule({"T", MFType::trimf, {0.0, 1.0, 2.0}}, -1.0, 2.0, Defuzz::centroid), o).trace(&x);
    CHECK(lin.sample_points[0].size() == 7);
    CHECK(lin.sample_points[0].front() == -1.0);
    CHECK(lin.sample_points[0].back() == 2.0);
    for (int k = 0; k < 7; ++k) CHECK(lin.sample_points[0][k] == -1.0 + 3.0 * k / 6.0);
    o.sampling = Sampling::midpoint;
    Trace mid = Engine(one_rule({"T", MFType::trimf, {0.0, 1.0, 2.0}}, -1.0, 2.0, Defuzz::centroid), o).trace(&x);
    for (int k = 0; k < 7; ++k) CHECK(std::fabs(mid.sample_points[0][k] - (-1.0 + 3.0 * (k + 0.5) / 7.0)) <= 1e-15);
    // jFuzzyLogic's: from lo, each the last plus (hi - lo)/N, summed as it sums them (the bits of the running sum).
    o.sampling = Sampling::stepped;
    o.samples = 1000;
    Trace step = Engine(one_rule({"T", MFType::trimf, {0.0, 1.0, 2.0}}, -1.0, 2.3, Defuzz::centroid), o).trace(&x);
    REQUIRE(step.sample_points[0].size() == 1000);
    double z = -1.0;
    for (int k = 0; k < 1000; ++k, z += 3.3 / 1000) CHECK(step.sample_points[0][k] == z);
}

TEST_CASE("Tsukamoto terms: fuzzylite's monotonic sets and their values at a rule's height") {
    const MembershipFunction up{"u", MFType::pwlmf, {0.2, 0.0, 0.7, 1.0}}, down{"d", MFType::pwlmf, {0.1, 1.0, 0.9, 0.0}};
    const MembershipFunction sig{"s", MFType::sigmf, {-30.0, 0.5}}, s{"S", MFType::smf, {0.0, 0.25}};
    const MembershipFunction z{"Z", MFType::zmf, {0.3, 0.6}}, cave{"c", MFType::concavemf, {0.24, 0.25}};
    for (const auto* mf : {&up, &down, &sig, &s, &z, &cave}) CHECK(tsukamoto_term(*mf));
    CHECK_FALSE(tsukamoto_term({"t", MFType::trimf, {0.0, 0.5, 1.0}}));
    CHECK_FALSE(tsukamoto_term({"p", MFType::pwlmf, {0.0, 0.0, 0.5, 1.0, 1.0, 0.0}}));  // no ramp
    CHECK_FALSE(tsukamoto_term({"h", MFType::pwlmf, {0.0, 0.0, 0.5, 0.5}}));            // not up to 1
    for (double w : {0.0, 0.1, 0.5, 0.93, 1.0}) {
        CHECK(tsukamoto(up, w, 0.0, 1.0) == (0.7 - 0.2) * w + 0.2);
        CHECK(tsukamoto(down, w, 0.0, 1.0) == (0.1 - 0.9) * w + 0.9);
        // Between the ends a sigmoid's value is the inverse of its set, up to rounding; fuzzylite's SShape is that
        // only up to w = 1/2 (above, both of its roots miss: the second lies beyond the set's end).
        if (w > 0.0 && w < 1.0) CHECK(std::fabs(membership(sig, tsukamoto(sig, w, 0.02, 1.0)) - w) <= 1e-12);
        if (w > 0.0 && w <= 0.5) CHECK(std::fabs(membership(s, tsukamoto(s, w, 0.0, 1.0)) - w) <= 1e-12);
    }
    CHECK(tsukamoto(sig, 1.0, 0.02, 1.0) == 0.02);  // falling: height 1 at the range's start
    CHECK(tsukamoto(sig, 0.0, 0.02, 1.0) == 1.0);
    CHECK(tsukamoto(cave, 0.5, 0.0, 1.0) == (0.24 - 0.25) / membership(cave, 0.5) + 2.0 * 0.25 - 0.24);
}

TEST_CASE("outputs of their own method and samples: each as a system of that output alone") {
    // Two Mamdani outputs and a Takagi-Sugeno one, in one system (fuzzylite's hybrid systems).
    FisSpec s;
    s.inputs.push_back({"x", 0.0, 1.0, {{"lo", MFType::trimf, {-1.0, 0.0, 1.0}}, {"hi", MFType::trimf, {0.0, 1.0, 2.0}}}});
    s.outputs.push_back({"a", 0.0, 1.0, {{"s", MFType::trimf, {0.0, 0.2, 0.6}}, {"b", MFType::trimf, {0.4, 0.8, 1.0}}}});
    s.outputs.push_back({"b", -1.0, 1.0, {{"n", MFType::gaussmf, {0.3, -0.5}}, {"p", MFType::gaussmf, {0.4, 0.6}}}});
    s.outputs.push_back({"c", 0.0, 0.0, {{"k", MFType::constant, {2.0}}, {"l", MFType::linear, {3.0, 1.0}}}});
    s.rules = {Rule{{1}, {1, 2, 1}}, Rule{{2}, {2, 1, 2}, 0.7}};
    s.output_defuzz = {Defuzz::centroid, Defuzz::fl_bisector, Defuzz::wtaver};
    s.output_samples = {0, 37, 0};
    EngineOptions o;
    o.samples = 64;
    o.sampling = Sampling::midpoint;
    const Engine e(s, o);
    auto alone = [&](std::size_t k, Defuzz d, int samples) {
        FisSpec one = s;
        one.outputs = {s.outputs[k]};
        one.output_defuzz.clear();
        one.output_samples.clear();
        one.defuzz = d;
        one.type = weighted(d) ? FisType::sugeno : FisType::mamdani;
        for (Rule& r : one.rules) r.consequent = {r.consequent[k]};
        EngineOptions ok = o;
        ok.samples = samples;
        return Engine(one, ok);
    };
    const Engine a = alone(0, Defuzz::centroid, 64), b = alone(1, Defuzz::fl_bisector, 37), c = alone(2, Defuzz::wtaver, 64);
    for (double x = 0.0; x <= 1.0; x += 0.0625) {
        double y[3];
        e.evaluate(&x, y);
        CHECK(y[0] == a.evaluate1(&x));
        CHECK(y[1] == b.evaluate1(&x));
        CHECK(y[2] == c.evaluate1(&x));
    }
    const double x = 0.3;
    const Trace tr = e.trace(&x);
    CHECK(tr.sample_points[0].size() == 64);
    CHECK(tr.sample_points[1].size() == 37);
    CHECK(tr.sample_points[2].empty());
    // Named errors: a method or a count for each output, a count on an output that samples nothing, and a
    // Sugeno system's outputs all weighted.
    FisSpec bad = s;
    bad.output_samples = {0, 1, 0};
    CHECK(throws_with([&] { Engine{bad}; }, "outputs[1] 'b': samples must be >= 2 (or 0: the engine's), got 1"));
    bad.output_samples = {0, 0, 50};
    CHECK(throws_with([&] { Engine{bad}; }, "outputs[2] 'c': samples 50 on a wtaver output, which samples nothing"));
    bad.output_samples = {0, 0};
    CHECK(throws_with([&] { Engine{bad}; }, "output_samples: 2 counts for 3 outputs (give one per output, or none)"));
    bad = s;
    bad.output_samples.clear();
    bad.output_defuzz = {Defuzz::centroid, Defuzz::wtaver, Defuzz::wtaver};
    CHECK(throws_with([&] { Engine{bad}; },
                      "outputs[1].mfs[0] 'n' (gaussmf): a Sugeno output takes constant or linear (or a functionmf)"));
    bad.type = FisType::sugeno;
    bad.defuzz = Defuzz::wtaver;
    bad.output_defuzz = {Defuzz::centroid, Defuzz::wtaver, Defuzz::wtaver};
    CHECK(throws_with([&] { Engine{bad}; }, "outputs[0] 'a': defuzz centroid in a Sugeno FIS, whose outputs take wtaver or wtsum"));
}

TEST_CASE("paper FLC: Table 1 rules, trace, symmetry") {
    const FisSpec s = paper_flc();
    CHECK(s.inputs.size() == 2);
    CHECK(s.outputs.size() == 1);
    CHECK(s.rules.size() == 49);
    CHECK(s.inputs[0].mfs[3].name == "Z");
    CHECK(s.inputs[0].mfs[3].params == (std::vector<double>{0.1416, 0.0}));
    // E = NB, CE = NB -> PB; E = PB, CE = PB -> NB; E = Z, CE = Z -> Z (rule index 7 e + ce)
    CHECK(s.rules[0].consequent[0] == 7);
    CHECK(s.rules[48].consequent[0] == 1);
    CHECK(s.rules[24].consequent[0] == 4);
    const Engine e(s);
    const double zero[2] = {0.0, 0.0};
    CHECK(std::fabs(e.evaluate1(zero)) <= 1e-15);
    const double x[2] = {0.37, -0.81};
    const Trace tr = e.trace(x);
    for (int i = 0; i < 2; ++i)
        for (int m = 0; m < 7; ++m) {
            const double d = x[i] - (-1.0 + m / 3.0);
            CHECK(std::fabs(tr.input_memberships[i][m] - std::exp(-d * d / (2 * 0.1416 * 0.1416))) <= kExact);
        }
    for (std::size_t r = 0; r < 49; ++r) {
        const auto& a = s.rules[r].antecedent;
        CHECK(tr.firing_strengths[r] == std::min(tr.input_memberships[0][a[0] - 1], tr.input_memberships[1][a[1] - 1]));
    }
    CHECK(tr.outputs[0] == e.evaluate1(x));
    const double mx[2] = {-0.37, 0.81};
    CHECK(std::fabs(e.evaluate1(mx) - (-e.evaluate1(x))) <= 1e-15);
}

TEST_CASE("evaluate_batch == evaluate, for any thread count") {
    FisSpec two = paper_flc();
    two.outputs.push_back(
        {"v", 0.0, 2.0, {{"lo", MFType::trimf, {0.0, 0.5, 1.0}}, {"hi", MFType::gbellmf, {0.4, 2.0, 1.5}}}});
    for (std::size_t r = 0; r < two.rules.size(); ++r) two.rules[r].consequent.push_back(static_cast<int>(r % 3));
    two.agg_method = AggMethod::sum;  // the rule-by-rule path, and a zero consequent
    for (const FisSpec& s : {paper_flc(), two}) {
        const Engine e(s);
        const std::size_t n = 203, ni = 2, no = e.n_outputs();
        std::vector<double> X(n * ni), single(n * no);
        for (std::size_t k = 0; k < n; ++k) {
            X[k * ni] = -1.3 + 2.6 * static_cast<double>(k) / (n - 1);
            X[k * ni + 1] = std::sin(0.7 * static_cast<double>(k));
            e.evaluate(&X[k * ni], &single[k * no]);
        }
        for (int threads : {1, 2, 3, 8, 0}) {
            std::vector<double> Y(n * no, -99.0);
            e.evaluate_batch(X.data(), n, Y.data(), threads);
            CHECK(Y == single);
        }
        std::vector<double> none;
        e.evaluate_batch(X.data(), 0, none.data(), 2);  // an empty batch is fine
    }
}

TEST_CASE("clamp_inputs clips before fuzzification") {
    EngineOptions o;
    o.clamp_inputs = true;
    const Engine clamped(paper_flc(), o), raw(paper_flc());
    const double out[2] = {3.0, -2.0}, edge[2] = {1.0, -1.0};
    CHECK(clamped.evaluate1(out) == raw.evaluate1(edge));
    CHECK(raw.evaluate1(out) != raw.evaluate1(edge));
    const double far[2] = {40.0, -40.0};
    CHECK(raw.evaluate1(far) == 0.0);  // every set underflows: no rule fires, the middle of [-1, 1]
}

TEST_CASE("clamp_inputs clips the input seen by Sugeno linear terms too") {
    FisSpec s;
    s.type = FisType::sugeno;
    s.defuzz = Defuzz::wtaver;
    s.inputs = {{"x", -1.0, 1.0, {{"all", MFType::trapmf, {-9.0, -8.0, 8.0, 9.0}}}}};
    s.outputs = {{"y", -5.0, 5.0, {{"same", MFType::linear, {1.0, 0.0}}}}};
    s.rules = {{{1}, {1}, 1.0, Connective::and_}};
    const double x = 1.5;
    EngineOptions raw, clamped;
    clamped.clamp_inputs = true;
    CHECK(Engine(s, raw).evaluate1(&x) == 1.5);
    CHECK(Engine(s, clamped).evaluate1(&x) == 1.0);
}

TEST_CASE("evaluate_batch on Eigen matrices: no copy, any row stride, the same bits as the pointer version") {
    fpid::fuzzy::EngineOptions o;
    o.clamp_inputs = true;
    const fpid::fuzzy::Engine engine(fpid::fuzzy::paper_flc(), o);
    using RowMatrix = fpid::fuzzy::Engine::RowMatrix;
    RowMatrix big = RowMatrix::Random(64, 5);  // inputs are columns 1..2: a strided block
    const RowMatrix X = big.middleCols(1, 2);  // a contiguous copy, for the pointer version
    RowMatrix Y(64, 1);
    std::vector<double> ref(64);
    engine.evaluate_batch(X.data(), 64, ref.data(), 1);
    engine.evaluate_batch(big.middleCols(1, 2), Y, 2);
    for (int i = 0; i < 64; ++i) CHECK(Y(i, 0) == ref[static_cast<std::size_t>(i)]);
    RowMatrix wrong(64, 2);
    CHECK_THROWS_AS(engine.evaluate_batch(big, Y), std::invalid_argument);
    CHECK_THROWS_AS(engine.evaluate_batch(X, wrong), std::invalid_argument);
}

TEST_CASE("operator families: the formulas of spec.hpp at chosen points") {
    const double a = 0.25, b = 0.5;
    CHECK(tnorm(TNorm::bounded_difference, 0.75, 0.5) == 0.25);
    CHECK(tnorm(TNorm::bounded_difference, a, b) == 0.0);
    CHECK(tnorm(TNorm::drastic_product, 1.0, b) == b);
    CHECK(tnorm(TNorm::drastic_product, 0.999, b) == 0.0);
    CHECK(tnorm(TNorm::einstein_product, a, b) == 0.125 / (2.0 - 0.625));
    CHECK(tnorm(TNorm::hamacher_product, a, b) == 0.125 / 0.625);
    CHECK(tnorm(TNorm::hamacher_product, 0.0, 0.0) == 0.0);  // 0/0 defined as 0
    CHECK(tnorm(TNorm::nilpotent_minimum, 0.75, b) == b);
    CHECK(tnorm(TNorm::nilpotent_minimum, a, b) == 0.0);
    CHECK(snorm(SNorm::bounded_sum, 0.75, b) == 1.0);
    CHECK(snorm(SNorm::drastic_sum, 0.0, b) == b);
    CHECK(snorm(SNorm::drastic_sum, a, b) == 1.0);
    CHECK(snorm(SNorm::einstein_sum, a, b) == 0.75 / 1.125);
    CHECK(snorm(SNorm::hamacher_sum, a, b) == (0.75 - 0.25) / 0.875);
    CHECK(snorm(SNorm::hamacher_sum, 1.0, 1.0) == 1.0);  // 0/0 defined as 1
    CHECK(snorm(SNorm::nilpotent_maximum, a, b) == b);
    CHECK(snorm(SNorm::nilpotent_maximum, 0.75, b) == 1.0);
    CHECK(snorm(SNorm::normalized_sum, 0.75, b) == 1.25 / 1.25);
    CHECK(snorm(SNorm::sum, 0.75, b) == 1.25);
    CHECK(snorm(SNorm::unbounded_sum, 0.75, b) == 1.25);
}

TEST_CASE("operator families in rules, implication and aggregation; the general path") {
    FisSpec s;
    s.type = FisType::sugeno;
    s.defuzz = Defuzz::wtsum;
    s.inputs = {{"a", 0.0, 1.0, {{"A", MFType::trimf, {0.0, 1.0, 1.0}}}},  // mu = a
                {"b", 0.0, 1.0, {{"B", MFType::trimf, {0.0, 1.0, 1.0}}}},
                {"c", 0.0, 1.0, {{"C", MFType::trimf, {0.0, 1.0, 1.0}}}}};
    s.outputs = {{"z", 0.0, 1.0, {{"one", MFType::constant, {1.0}}}}};
    const double x[3] = {0.25, 0.5, 0.75};
    auto strength = [&](Rule r, TNorm t, SNorm o) {
        FisSpec u = s;
        u.and_method = t;
        u.or_method = o;
        u.rules = {r};
        return Engine(u).evaluate1(x);
    };
    const Rule two{{1, 1, 0}, {1}, 1.0, Connective::and_}, three{{1, 1, 1}, {1}, 0.5, Connective::or_};
    const double e = tnorm(TNorm::einstein_product, 0.25, 0.5);
    CHECK(strength(two, TNorm::einstein_product, SNorm::max) == e);
    const double h = snorm(SNorm::hamacher_sum, snorm(SNorm::hamacher_sum, 0.25, 0.5), 0.75);
    CHECK(strength(three, TNorm::min, SNorm::hamacher_sum) == h * 0.5);  // left to right, then the weight
    // a one-input rule among wider ones is not folded with the padding (0.25 + 1 - 1 need not be 0.25)
    FisSpec u = s;
    u.and_method = TNorm::bounded_difference;
    u.rules = {{{1, 0, 0}, {1}, 1.0, Connective::and_}, three};
    CHECK(Engine(u).trace(x).firing_strengths[0] == 0.25);

    // Mamdani: einstein implication, einstein aggregation, rule by rule (two rules on the same set)
    FisSpec m;
    m.inputs = {{"a", 0.0, 1.0, {{"A", MFType::trimf, {0.0, 1.0, 1.0}}}}};
    m.outputs = {{"y", 0.0, 1.0, {{"up", MFType::trimf, {0.0, 1.0, 1.0}}}}};
    m.rules = {{{1}, {1}, 1.0, Connective::and_}, {{-1}, {1}, 1.0, Connective::and_}};
    m.imp_method = TNorm::einstein_product;
    m.agg_method = SNorm::einstein_sum;
    EngineOptions o;
    o.samples = 3;  // z = 0, 0.5, 1: up = z
    const Trace tr = Engine(m, o).trace(x);
    for (std::size_t k = 0; k < 3; ++k) {
        const double z = 0.5 * static_cast<double>(k);
        const double want = snorm(SNorm::einstein_sum, snorm(SNorm::einstein_sum, 0.0, tnorm(TNorm::einstein_product, 0.25, z)),
                                  tnorm(TNorm::einstein_product, 0.75, z));
        CHECK(tr.aggregated[0][k] == want);
    }
    // max aggregation with a non-min/prod implication goes rule by rule too: the same as max of the two sets
    m.agg_method = SNorm::max;
    const Trace mx = Engine(m, o).trace(x);
    CHECK(mx.aggregated[0][2] == tnorm(TNorm::einstein_product, 0.75, 1.0));
}

TEST_CASE("unbounded OR in a Mamdani system needs min implication") {
    FisSpec m;
    m.inputs = {{"a", 0.0, 1.0, {{"A", MFType::trimf, {0.0, 1.0, 1.0}}}}, {"b", 0.0, 1.0, {{"B", MFType::trimf, {0.0, 1.0, 1.0}}}}};
    m.outputs = {{"y", 0.0, 1.0, {{"up", MFType::trimf, {0.0, 1.0, 1.0}}}}};
    m.rules = {{{1, 1}, {1}, 1.0, Connective::or_}};
    m.or_method = SNorm::sum;
    m.imp_method = TNorm::einstein_product;
    CHECK(throws_with([&] { validate(m); }, "imp_method: a Mamdani FIS whose OR rules use an unbounded or_method"));
    m.imp_method = TNorm::min;
    validate(m);
    const double x[2] = {0.75, 0.75};  // strength 1.5, clipped by min to the set
    CHECK(Engine(m).trace(x).firing_strengths[0] == 1.5);
    // a Sugeno NOT consequent (height 1 - w) under such an OR rule: w > 1 would weigh it negatively
    FisSpec s = m;
    s.type = FisType::sugeno;
    s.defuzz = Defuzz::wtsum;
    s.outputs = {{"z", 0.0, 1.0, {{"one", MFType::constant, {1.0}}}}};
    s.rules = {{{1, 1}, {-1}, 1.0, Connective::or_}};
    CHECK(throws_with([&] { validate(s); }, "rules[0]: NOT on a Sugeno consequent weighs the rule 1 - w"));
    s.rules = {{{1, 1}, {-1}, 1.0, Connective::and_}};
    validate(s);
}

TEST_CASE("hedges: mu^p before NOT on antecedents and Mamdani consequents, w^(1/p) on Sugeno heights") {
    FisSpec s;
    s.type = FisType::sugeno;
    s.defuzz = Defuzz::wtsum;
    s.inputs = {{"a", 0.0, 1.0, {{"A", MFType::trimf, {0.0, 1.0, 1.0}}}}};
    s.outputs = {{"z", 0.0, 1.0, {{"one", MFType::constant, {1.0}}}}};
    const double x = 0.25;
    auto out = [&](Rule r) {
        FisSpec u = s;
        u.rules = {r};
        return Engine(u).evaluate1(&x);
    };
    CHECK(out({{1}, {1}, 1.0, Connective::and_, {2.0}, {}}) == 0.0625);          // very
    CHECK(out({{-1}, {1}, 1.0, Connective::and_, {2.0}, {}}) == 1.0 - 0.0625);    // not very
    CHECK(out({{1}, {1}, 1.0, Connective::and_, {0.5}, {}}) == 0.5);             // somewhat
    CHECK(out({{1}, {1}, 1.0, Connective::and_, {}, {2.0}}) == 0.5);              // Sugeno "very": 0.25^(1/2)
    CHECK(out({{1}, {-1}, 1.0, Connective::and_, {}, {}}) == 0.75);               // Sugeno NOT: 1 - w
    CHECK(out({{1}, {-1}, 1.0, Connective::and_, {}, {0.5}}) == 1.0 - 0.0625);    // 1 - w^(1/0.5)
    const double zero = 0.0;
    FisSpec u = s;
    u.rules = {{{1}, {-1}, 1.0, Connective::and_}};
    CHECK(Engine(u).evaluate1(&zero) == 0.5);  // w = 0 adds nothing, even under NOT: no rule fired, mid-range

    FisSpec m;
    m.inputs = s.inputs;
    m.outputs = {{"y", 0.0, 1.0, {{"up", MFType::trimf, {0.0, 1.0, 1.0}}}}};
    m.rules = {{{1}, {-1}, 1.0, Connective::and_, {}, {2.0}}};  // not very up: 1 - z^2, clipped at 0.25
    EngineOptions o;
    o.samples = 3;
    const Trace tr = Engine(m, o).trace(&x);
    CHECK(tr.aggregated[0] == (std::vector<double>{0.25, 0.25, 0.0}));
    m.rules = {{{1}, {1}, 1.0, Connective::and_, {}, {2.0}}, {{1}, {1}, 1.0, Connective::and_}};  // two distinct terms
    m.imp_method = TNorm::prod;
    const Trace two = Engine(m, o).trace(&x);
    CHECK(two.aggregated[0] == (std::vector<double>{0.0, 0.125, 0.25}));  // max(0.25 z^2, 0.25 z)
}

// -- antecedent expressions ------------------------------------------------------------------------------

namespace {
using Kind = AntecedentNode::Kind;
AntecedentNode is(int input, int term, std::vector<double> hedges = {}) {
    return {Kind::proposition, false, input, term, std::move(hedges)};
}
AntecedentNode is_output(int output, int term) { return {Kind::proposition, true, output, term, {}}; }
AntecedentNode op(Kind k) { return {k, false, 0, 1, {}}; }

// Two inputs of two triangles, two outputs; rule 0 is given, rule 1 concludes output 1 from output 0.
FisSpec two_by_two(Rule first) {
    FisSpec s;
    s.inputs = {{"x", 0.0, 1.0, {{"lo", MFType::trimf, {-1.0, 0.0, 1.0}}, {"hi", MFType::trimf, {0.0, 1.0, 2.0}}}},
                {"y", 0.0, 1.0, {{"lo", MFType::trimf, {-1.0, 0.0, 1.0}}, {"hi", MFType::trimf, {0.0, 1.0, 2.0}}}}};
    for (const char* name : {"a", "b"})
        s.outputs.push_back({name, 0.0, 1.0, {{"s", MFType::trimf, {-1.0, 0.0, 1.0}}, {"l", MFType::trimf, {0.0, 1.0, 2.0}}}});
    s.rules = {std::move(first)};
    return s;
}
Rule expression_rule(std::vector<AntecedentNode> e, std::vector<int> consequent = {1, 0}, double weight = 1.0) {
    return Rule{{0, 0}, std::move(consequent), weight, Connective::and_, {}, {}, {}, std::move(e)};
}
}  // namespace

TEST_CASE("an expression of one connective gives the flat rule's bits") {
    for (Connective c : {Connective::and_, Connective::or_}) {
        const Kind k = c == Connective::and_ ? Kind::and_ : Kind::or_;
        const Engine flat(two_by_two(Rule{{1, -2}, {1, 0}, 0.5, c}));
        const Engine expr(two_by_two(expression_rule({is(0, 1), is(1, 2, {kHedgeNot}), op(k)}, {1, 0}, 0.5)));
        for (double x : {0.1, 0.35, 0.8})
            for (double y : {0.2, 0.6, 0.9}) {
                const double in[2] = {x, y};
                CHECK(flat.trace(in).firing_strengths == expr.trace(in).firing_strengths);
                double a[2], b[2];
                flat.evaluate(in, a);
                expr.evaluate(in, b);
                CHECK(a[0] == b[0]);
            }
    }
}

TEST_CASE("mixed and / or, not of a sub-expression, a variable twice") {
    // (x is lo or x is hi) and not (y is hi): under min / max, max(mu_lo, mu_hi) then min with 1 - mu_hi(y).
    const Engine e(two_by_two(expression_rule({is(0, 1), is(0, 2), op(Kind::or_), is(1, 2), op(Kind::not_),
                                               op(Kind::and_)})));
    const double in[2] = {0.3, 0.6};
    CHECK(e.trace(in).firing_strengths[0] == std::min(std::max(0.7, 0.3), 1.0 - 0.6));
}

TEST_CASE("a chained proposition reads the output's term as the rules before it concluded it") {
    FisSpec s = two_by_two(Rule{{1, 0}, {2, 0}, 0.5, Connective::and_});  // a is l at 0.5 mu_lo(x)
    s.rules.push_back(Rule{{0, 2}, {2, 0}, 1.0, Connective::and_});         // a is l at mu_hi(y)
    s.rules.push_back(expression_rule({is_output(0, 2)}, {0, 1}));          // b is s at a's l so far
    s.rules.insert(s.rules.begin(), expression_rule({is_output(0, 2)}, {0, 2}));  // first: nothing concluded yet
    s.agg_method = SNorm::probor;
    const Engine e(s);
    const double in[2] = {0.4, 0.3};
    const auto w = e.trace(in).firing_strengths;
    CHECK(w[0] == 0.0);
    CHECK(w[3] == snorm(SNorm::probor, snorm(SNorm::probor, 0.0, 0.5 * 0.6), 0.3));
}

TEST_CASE("expression validation names the rule and the node") {
    const auto bad = [](std::vector<AntecedentNode> e) { return Engine(two_by_two(expression_rule(std::move(e)))); };
    CHECK(throws_with([&] { bad({is(2, 1)}); }, "rules[0]: expression[0]: input index 2 out of range"));
    CHECK(throws_with([&] { bad({is(0, 3)}); }, "rules[0]: expression[0]: input 1 set index 3 out of range"));
    CHECK(throws_with([&] { bad({is_output(0, 0)}); }, "output 1 set index 0 out of range"));
    CHECK(throws_with([&] { bad({is(0, 1), op(Kind::and_)}); }, "and / or without two operands"));
    CHECK(throws_with([&] { bad({is(0, 1), is(0, 2)}); }, "leaves 2 values, expected 1"));
    CHECK(throws_with([&] { bad({is(0, 1, {0.0})}); }, "hedge code 0 is neither"));
    std::vector<AntecedentNode> deep(kMaxAntecedentDepth + 1, is(0, 1));
    CHECK(throws_with([&] { bad(deep); }, "nests deeper than 64"));
    std::vector<AntecedentNode> big{is(0, 1)};
    while (big.size() <= kMaxAntecedentNodes) {
        big.push_back(is(0, 1));
        big.push_back(op(Kind::or_));
    }
    CHECK(throws_with([&] { bad(big); }, "nodes, more than 4096"));
    Rule mixed = expression_rule({is(0, 1)});
    mixed.antecedent = {1, 0};
    CHECK(throws_with([&] { Engine(two_by_two(mixed)); }, "has all antecedent indices 0"));
}

TEST_CASE("jfl_cogs: each term's degree is the agg_method fold of its rules' heights") {
    FisSpec s = small_sugeno(Defuzz::jfl_cogs);
    s.rules.push_back(Rule{{2}, {1}, 1.0, Connective::and_});  // B concludes k too
    s.agg_method = SNorm::max;
    const Engine e(s);
    const double x = 2.0;  // mu_A = 0.5, mu_B = 0.5
    double y;
    e.evaluate(&x, &y);
    const double k = std::max(0.5, 0.5), l = 0.5 * 0.5;  // k: MAX of rules 1 and 3, l: rule 2 at weight 0.5
    CHECK(std::fabs(y - (k * 2.0 + l * (3.0 * x - 1.0)) / (k + l)) <= kExact);
    s.defuzz = Defuzz::wtaver;  // rule by rule: k counted twice
    const Engine avg(s);
    avg.evaluate(&x, &y);
    CHECK(std::fabs(y - (0.5 * 2.0 + l * (3.0 * x - 1.0) + 0.5 * 2.0) / (1.0 + l)) <= kExact);
}
