// Unit tests of the interval type-2 engine: the lower MF against values worked by hand, the reduction to the
// type-1 engine when upper = lower (to the bit), Karnik-Mendel against an exhaustive search over switch points,
// the four type-reduction methods against each other, validation messages, batch == single; the fuzzy PID on
// either kind through the one FLC interface (fpid/fuzzy/flc.hpp).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "throws_with.hpp"

#include "fpid/control/controllers.hpp"
#include "fpid/fuzzy/presets.hpp"
#include "fpid/fuzzy/type2.hpp"

using namespace fpid::fuzzy;

namespace {

FisSpec small_sugeno() {
    FisSpec s;
    s.type = FisType::sugeno;
    s.defuzz = Defuzz::wtaver;
    s.inputs = {{"x", 0.0, 4.0, {{"A", MFType::trimf, {0.0, 1.0, 3.0}}, {"B", MFType::trimf, {1.0, 3.0, 4.0}}}}};
    s.outputs = {{"z", -10.0, 10.0, {{"k", MFType::constant, {2.0}}, {"l", MFType::linear, {3.0, -1.0}}}}};
    s.rules = {{{1}, {1}, 1.0, Connective::and_}, {{2}, {2}, 0.5, Connective::and_}};
    return s;
}

// min over the switch point k of the weighted average with the first k points at `first`, the rest at `second`
// (max when maximise): the definition of the interval's ends, searched exhaustively.
double exhaustive(const std::vector<double>& z, const std::vector<double>& first, const std::vector<double>& second,
                  bool maximise) {
    double best = maximise ? -INFINITY : INFINITY;
    for (std::size_t k = 0; k <= z.size(); ++k) {
        double a = 0, b = 0;
        for (std::size_t i = 0; i < z.size(); ++i) {
            const double w = i < k ? first[i] : second[i];
            a += z[i] * w;
            b += w;
        }
        if (b > 0) best = maximise ? std::max(best, a / b) : std::min(best, a / b);
    }
    return best;
}

}  // namespace

TEST_CASE("lower MF: a triangle whose feet sit where the upper MF reaches the lag, scaled") {
    const MembershipFunction tri{"t", MFType::trimf, {5.0, 7.0, 9.0}};
    const LowerMF lower{0.8, {0.3}};
    // Left of the peak u = (x - 5) / 2; the lower set is 0.8 (u - 0.3) / 0.7 where u > 0.3, else 0.
    CHECK(lower_membership(tri, lower, 5.5) == 0.0);  // u = 0.25
    CHECK(lower_membership(tri, lower, 6.0) == doctest::Approx(0.8 * (0.5 - 0.3) / 0.7).epsilon(1e-15));
    CHECK(lower_membership(tri, lower, 7.0) == doctest::Approx(0.8).epsilon(1e-15));
    // Two lags: the right side uses the second.
    const LowerMF two{1.0, {0.0, 0.5}};
    CHECK(lower_membership(tri, two, 6.0) == 0.5);                                   // left: lag 0, l = u
    CHECK(lower_membership(tri, two, 8.0) == doctest::Approx(0.0).epsilon(1e-15));  // right: u = 0.5 = lag
    CHECK(lower_membership(tri, two, 7.5) == doctest::Approx((0.75 - 0.5) / 0.5).epsilon(1e-15));
}

TEST_CASE("upper = lower: the paper FLC type-2 gives the type-1 output to the bit") {
    EngineOptions opt;
    opt.clamp_inputs = true;
    const Engine t1(paper_flc(), opt);
    const Type2Engine t2(type2_from(paper_flc(), LowerMF{}), opt);
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> u(-1.2, 1.2);
    for (int k = 0; k < 2000; ++k) {
        const double x[2] = {u(rng), u(rng)};
        CHECK(t2.evaluate1(x) == t1.evaluate1(x));
    }
}

TEST_CASE("upper = lower: a Sugeno system gives the type-1 output to the bit") {
    for (Defuzz d : {Defuzz::wtaver, Defuzz::wtsum}) {
        FisSpec s = small_sugeno();
        s.defuzz = d;
        const Engine t1(s);
        Type2Spec t;
        t.upper = s;
        const Type2Engine t2(t);
        for (double x = -0.5; x <= 4.5; x += 0.01) CHECK(t2.evaluate1(&x) == t1.evaluate1(&x));
    }
}

TEST_CASE("Karnik-Mendel ends are the exhaustive extremes, and EKM, IASC, EIASC find the same") {
    FisSpec base = paper_flc();
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0), lag(0.0, 0.6), scale(0.3, 1.0);
    for (int trial = 0; trial < 30; ++trial) {
        Type2Spec t = type2_from(base, LowerMF{scale(rng), {lag(rng), lag(rng)}});
        const double x[2] = {u(rng), u(rng)};
        double y[4];
        for (int m = 0; m < 4; ++m) {
            t.type_reduction = static_cast<TypeReduction>(m);
            const Type2Engine e(t);
            const Type2Trace tr = e.trace(x);
            y[m] = tr.outputs[0];
            CHECK(tr.y_lower[0] <= tr.y_upper[0]);
        }
        for (int m = 1; m < 4; ++m) CHECK(y[m] == doctest::Approx(y[0]).epsilon(1e-12));
    }
    // The reduction alone, on random weights, against the definition.
    for (int trial = 0; trial < 200; ++trial) {
        const std::size_t n = 1 + trial % 13;
        std::vector<double> z(n), lo(n), up(n);
        for (std::size_t i = 0; i < n; ++i) {
            z[i] = u(rng);
            up[i] = (u(rng) + 1) / 2;
            lo[i] = up[i] * (u(rng) + 1) / 2;
        }
        std::sort(z.begin(), z.end());
        // A Sugeno system of n constant rules on one always-firing input reproduces exactly these weights.
        FisSpec s;
        s.type = FisType::sugeno;
        s.defuzz = Defuzz::wtaver;
        s.inputs = {{"x", 0.0, 1.0, {{"all", MFType::trapmf, {-1.0, 0.0, 1.0, 2.0}}}}};
        s.outputs = {{"y", -1.0, 1.0, {}}};
        for (std::size_t i = 0; i < n; ++i) {
            s.outputs[0].mfs.push_back({"c" + std::to_string(i), MFType::constant, {z[i]}});
            // Weight up_i, and a lower MF of height lo_i / up_i on the shared set: firing [lo_i, up_i].
            s.rules.push_back({{1}, {static_cast<int>(i) + 1}, up[i], Connective::and_});
        }
        // One set per rule, so each rule has its own lower height.
        s.inputs[0].mfs.clear();
        for (std::size_t i = 0; i < n; ++i) {
            s.inputs[0].mfs.push_back({"s" + std::to_string(i), MFType::trapmf, {-1.0, 0.0, 1.0, 2.0}});
            s.rules[i].antecedent = {static_cast<int>(i) + 1};
        }
        Type2Spec t;
        t.upper = s;
        t.input_lower = {{}};
        for (std::size_t i = 0; i < n; ++i) t.input_lower[0].push_back(LowerMF{std::max(lo[i] / up[i], 1e-9), {0.0}});
        for (std::size_t i = 0; i < n; ++i) lo[i] = up[i] * t.input_lower[0][i].scale;
        const double want_l = exhaustive(z, up, lo, false), want_r = exhaustive(z, lo, up, true);
        for (int m = 0; m < 4; ++m) {
            t.type_reduction = static_cast<TypeReduction>(m);
            const double x = 0.5;
            const Type2Trace tr = Type2Engine(t).trace(&x);
            CHECK(tr.y_lower[0] == doctest::Approx(want_l).epsilon(1e-12));
            CHECK(tr.y_upper[0] == doctest::Approx(want_r).epsilon(1e-12));
        }
    }
}

TEST_CASE("validation names the parameter and the value") {
    const FisSpec base = paper_flc();
    CHECK(throws_with([&] { Type2Engine(type2_from(base, LowerMF{1.5, {0.0}})); }, "LowerScale must be in (0, 1], got 1.5"));
    CHECK(throws_with([&] { Type2Engine(type2_from(base, LowerMF{0.0, {0.0}})); }, "LowerScale must be in (0, 1], got 0"));
    CHECK(throws_with([&] { Type2Engine(type2_from(base, LowerMF{1.0, {1.0}})); }, "LowerLag[0] must be in [0, 1), got 1"));
    CHECK(throws_with([&] { Type2Engine(type2_from(base, LowerMF{1.0, {0.1, -0.2}})); }, "LowerLag[1] must be in [0, 1), got -0.2"));
    CHECK(throws_with([&] { Type2Engine(type2_from(base, LowerMF{1.0, {0.1, 0.2, 0.3}})); }, "LowerLag must hold one or two values, got 3"));
    CHECK(throws_with([&] { Type2Engine(type2_from(base, LowerMF{1.0, {}})); }, "input_lower[0][0] 'NB' (gaussmf)"));
    Type2Spec t = type2_from(base, LowerMF{});
    t.input_lower[1].pop_back();
    CHECK(throws_with([&] { Type2Engine{t}; }, "input_lower[1]: expected 7 lower MFs"));
    t = type2_from(base, LowerMF{});
    t.upper.defuzz = Defuzz::bisector;
    CHECK(throws_with([&] { Type2Engine{t}; }, "a type-2 Mamdani system takes centroid"));
    Type2Spec sug;
    sug.upper = small_sugeno();
    sug.output_lower = {{LowerMF{}, LowerMF{}}};
    CHECK(throws_with([&] { Type2Engine{sug}; }, "output_lower: the outputs of a type-2 Sugeno system are type-1"));
    sug.output_lower.clear();
    sug.upper.rules[0].consequent = {-1};
    CHECK(throws_with([&] { Type2Engine{sug}; }, "NOT on a Sugeno consequent is not supported"));
    FisSpec sig = small_sugeno();
    sig.inputs[0].mfs[0] = {"S", MFType::sigmf, {2.0, 1.0}};
    Type2Spec ts;
    ts.upper = sig;
    ts.input_lower = {{LowerMF{1.0, {0.1, 0.2}}, LowerMF{}}};
    CHECK(throws_with([&] { Type2Engine{ts}; }, "LowerLag takes one value for sigmf"));
}

TEST_CASE("batch equals single, and a footprint widens the interval") {
    const Type2Engine e(type2_from(paper_flc(), LowerMF{0.7, {0.2}}));
    std::vector<double> X, Y(50);
    for (int k = 0; k < 50; ++k) {
        X.push_back(-1.0 + k * 0.04);
        X.push_back(0.9 - k * 0.03);
    }
    e.evaluate_batch(X.data(), 50, Y.data(), 2);
    for (int k = 0; k < 50; ++k) {
        CHECK(Y[static_cast<std::size_t>(k)] == e.evaluate1(&X[2 * static_cast<std::size_t>(k)]));
        const Type2Trace tr = e.trace(&X[2 * static_cast<std::size_t>(k)]);
        CHECK(tr.y_lower[0] < tr.y_upper[0]);
    }
}

TEST_CASE("the fuzzy PID runs either kind through Flc; only a shared type-1 FLC takes the batched path") {
    EngineOptions opt;
    opt.clamp_inputs = true;
    const auto t1 = std::make_shared<const Engine>(paper_flc(), opt);
    const auto same = std::make_shared<const Type2Engine>(type2_from(paper_flc(), LowerMF{}), opt);
    const auto wide = std::make_shared<const Type2Engine>(type2_from(paper_flc(), LowerMF{0.6, {0.2}}), opt);
    CHECK(t1->as_type1() == t1.get());
    CHECK(same->as_type1() == nullptr);
    double gains[fpid::FuzzyPID::kGains];
    for (std::size_t k = 0; k < fpid::FuzzyPID::kGains; ++k) gains[k] = 0.3 + 0.1 * static_cast<double>(k % 4);
    fpid::FuzzyPID a(t1, gains, fpid::ErrorFrame::robot, true), b(same, gains, fpid::ErrorFrame::robot, true);
    fpid::FuzzyPID mixed({t1, t1, wide, t1, t1, t1}, gains, fpid::ErrorFrame::robot, true);
    CHECK(a.shared_flc() == t1.get());
    CHECK(b.shared_flc() == nullptr);
    CHECK(mixed.shared_flc() == nullptr);
    for (fpid::FuzzyPID* c : {&a, &b, &mixed}) {
        c->setup({});
        c->reset();
    }
    // upper = lower: the type-2 controller is the type-1 one to the bit, one inference per block against the
    // type-1 controller's six in one evaluate_many call.
    bool differs = false;
    for (int k = 0; k < 50; ++k) {
        fpid::ControlInput in;
        in.t = 0.1 * k;
        in.reference = {0.4 * std::cos(0.1 * k), 0.3 * std::sin(0.2 * k), 0.1 * k};
        in.v_r = 0.2;
        const fpid::WheelSpeeds wa = a.step(in), wb = b.step(in), wm = mixed.step(in);
        CHECK(wa.left == wb.left);
        CHECK(wa.right == wb.right);
        differs = differs || wm.left != wa.left;
    }
    CHECK(differs);  // block (y, L) runs the wider type-2 FLC
    // use_flc swaps every block's FLC, whatever kind it held, and the batched path follows.
    b.use_flc(t1);
    CHECK(b.shared_flc() == t1.get());
    a.use_flc(same);
    CHECK(a.shared_flc() == nullptr);
    CHECK(throws_with([&] { fpid::FuzzyPIPD(nullptr, {}); }, "fis must not be null"));
    const auto sugeno = std::make_shared<const Type2Engine>(type2_from(small_sugeno(), LowerMF{}));
    CHECK(throws_with([&] { fpid::FuzzyPID(sugeno, gains); }, "fis must have 2 inputs (E, CE) and 1 output, got 1"));
}
