// Unit tests of stateful systems (Engine::evaluate_sequence): fuzzylite's lock-previous outputs and Function
// terms that read outputs, on closed-form sequences; a stateless system's sequence is its batch, bit for bit.
#include <cmath>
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

const double kNaN = std::numeric_limits<double>::quiet_NaN();

// x on [0, 10]; "near" (0 < x < 4) and "all" (1 everywhere). Output a = x where x is near, else no rule fires
// (no-fire value 5, the middle of [0, 10]); the outputs after it each take one Function term, concluded by the
// rule on "all" (height 1).
FisSpec reading(const std::vector<std::string>& formulas) {
    FisSpec s;
    s.type = FisType::sugeno;
    s.defuzz = Defuzz::wtaver;
    s.inputs = {{"x", 0.0, 10.0, {{"near", MFType::trimf, {0.0, 2.0, 4.0}}, {"all", MFType::pwlmf, {0.0, 1.0, 10.0, 1.0}}}}};
    s.outputs = {{"a", 0.0, 10.0, {{"line", MFType::linear, {1.0, 0.0}}}}};
    std::vector<int> first{1}, second{0};
    for (std::size_t k = 0; k < formulas.size(); ++k) {
        const std::string name = std::string(1, static_cast<char>('b' + k));
        s.outputs.push_back({name, -100.0, 100.0, {{"f", MFType::functionmf, {}, formulas[k]}}});
        first.push_back(0);
        second.push_back(1);
    }
    s.rules = {Rule{{1}, first}, Rule{{2}, second}};
    return s;
}

std::vector<double> sequence(const Engine& e, const std::vector<double>& x, std::vector<double>& state) {
    std::vector<double> y(x.size() * e.n_outputs());
    e.evaluate_sequence(x.data(), x.size(), y.data(), state.data());
    return y;
}

}  // namespace

TEST_CASE("a locked output keeps its last finite value where no rule concludes it") {
    FisSpec s = reading({});
    const std::vector<double> x{5.0, 1.0, 2.0, 6.0, 9.0, 3.0, 7.0};
    std::vector<double> state(2, kNaN);
    CHECK(!Engine(s).stateful());
    CHECK(sequence(Engine(s), x, state) == std::vector<double>{5.0, 1.0, 2.0, 5.0, 5.0, 3.0, 5.0});
    s.output_lock_previous = {true};
    const Engine e(s);
    CHECK(e.stateful());
    state.assign(2, kNaN);
    // The first row has no previous value: the no-fire value, which then is the last finite value.
    CHECK(sequence(e, x, state) == std::vector<double>{5.0, 1.0, 2.0, 2.0, 2.0, 3.0, 3.0});
    CHECK(state == std::vector<double>{3.0, 3.0});
    // The state continues the sequence; a caller's last finite value is kept until a rule fires.
    state = {kNaN, 8.0};
    CHECK(sequence(e, {9.0, 1.0, 9.0}, state) == std::vector<double>{8.0, 1.0, 1.0});
    // One row through evaluate(): a sequence of one, from no previous value.
    double y = 0.0;
    const double x9 = 9.0;
    e.evaluate(&x9, &y);
    CHECK(y == 5.0);
}

TEST_CASE("a Function reads the outputs before it in this row, itself and the later ones in the previous row") {
    // b = 2 a + 1 (a: this row), c = e + 1 (e: the previous row), d = max(d, 0) + 1 (a row count), e = x where
    // x is near, else 0 (its no-fire value over [-100, 100]).
    FisSpec s = reading({"a * 2 + 1", "e + 1", "max(d, 0) + 1"});
    s.outputs.push_back({"e", -100.0, 100.0, {{"line", MFType::linear, {1.0, 0.0}}}});
    s.rules[0].consequent.push_back(1);
    s.rules[1].consequent.push_back(0);
    const Engine e(s);
    CHECK(e.stateful());
    const std::vector<double> x{1.0, 3.0, 6.0, 2.0};
    std::vector<double> state(10, kNaN);
    const std::vector<double> y = sequence(e, x, state);
    const double a[] = {1.0, 3.0, 5.0, 2.0}, ee[] = {1.0, 3.0, 0.0, 2.0};
    for (std::size_t k = 0; k < x.size(); ++k) {
        CHECK(y[k * 5] == a[k]);
        CHECK(y[k * 5 + 1] == 2.0 * a[k] + 1.0);
        if (k == 0) CHECK(std::isnan(y[2]));  // e has no previous value yet
        else CHECK(y[k * 5 + 2] == ee[k - 1] + 1.0);
        CHECK(y[k * 5 + 3] == static_cast<double>(k + 1));
        CHECK(y[k * 5 + 4] == ee[k]);
    }
    // The state: the last row's values, and each output's last finite value (c's is its last row's).
    CHECK(std::vector<double>(state.begin(), state.begin() + 5) == std::vector<double>(y.end() - 5, y.end()));
    CHECK(state[5 + 2] == ee[2] + 1.0);
    std::vector<double> first(10, kNaN);
    sequence(e, {1.0}, first);
    CHECK(std::isnan(first[2]));
    CHECK(std::isnan(first[5 + 2]));  // c was NaN: no finite value yet
}

TEST_CASE("a stateless system's sequence gives its batch's bits; a stateful one refuses the batch") {
    const Engine paper(paper_flc());
    CHECK(!paper.stateful());
    std::vector<double> X;
    for (int k = 0; k < 50; ++k) X.insert(X.end(), {-1.0 + 0.04 * k, 0.7 - 0.03 * k});
    std::vector<double> batch(50), seq(50), state(2, kNaN);
    paper.evaluate_batch(X.data(), 50, batch.data(), 1);
    paper.evaluate_sequence(X.data(), 50, seq.data(), state.data());
    CHECK(batch == seq);
    FisSpec s = reading({});
    s.output_lock_previous = {true};
    const Engine locked(s);
    CHECK(throws_with([&] { locked.evaluate_batch(X.data(), 1, batch.data(), 1); }, "evaluates its rows in order"));
}

TEST_CASE("validation names the set that reads what it cannot, and the lock flags' count") {
    FisSpec s = reading({"z + 1"});
    CHECK(throws_with([&] { Engine e(s); }, "outputs[1].mfs[0] 'f' (functionmf): Function 'z + 1': unknown variable 'z' (it may use x, x, a, b)"));
    s = reading({});
    s.inputs[0].mfs.push_back({"g", MFType::functionmf, {}, "a"});
    CHECK(throws_with([&] { Engine e(s); }, "inputs[0].mfs[2] 'g' (functionmf): Function 'a': unknown variable 'a'"));
    CHECK(throws_with([&] { Engine e(s); }, "an input's Function may not read outputs"));
    s = reading({});
    s.output_lock_previous = {true, false};
    CHECK(throws_with([&] { Engine e(s); }, "output_lock_previous: 2 flags for 1 outputs"));
    // A Mamdani output's Function may read x only, outputs included.
    FisSpec m;
    m.inputs = {{"x", 0.0, 1.0, {{"all", MFType::trapmf, {-1.0, 0.0, 1.0, 2.0}}}}};
    m.outputs = {{"y", 0.0, 1.0, {{"f", MFType::functionmf, {}, "y"}}}};
    m.rules = {Rule{{1}, {1}}};
    CHECK(throws_with([&] { Engine e(m); }, "a Mamdani output's Function may read x only"));
}
