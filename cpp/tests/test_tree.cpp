// Unit tests of FIS trees (fpid/fuzzy/tree.hpp): the wiring's checks, the evaluation order, a tree against its
// members run stage by stage, against a closed form (linear Sugeno members with one always-firing rule), and the
// batch against single rows.
#include <cmath>
#include <memory>
#include <vector>

#include <doctest/doctest.h>

#include "throws_with.hpp"

#include "fpid/fuzzy/engine.hpp"
#include "fpid/fuzzy/presets.hpp"
#include "fpid/fuzzy/tree.hpp"

using namespace fpid::fuzzy;

namespace {

// n inputs on [-10, 10], each with one set that is 1 over the whole range, and one Sugeno output: the only rule
// always fires at 1, so the output is the linear term p . x + k exactly.
std::shared_ptr<const Engine> linear(std::vector<double> p_then_k) {
    FisSpec s;
    s.type = FisType::sugeno;
    s.defuzz = Defuzz::wtaver;
    const std::size_t n = p_then_k.size() - 1;
    for (std::size_t i = 0; i < n; ++i)
        s.inputs.push_back({"x" + std::to_string(i + 1), -10.0, 10.0, {{"all", MFType::trapmf, {-20.0, -10.0, 10.0, 20.0}}}});
    s.outputs = {{"y", -100.0, 100.0, {{"l", MFType::linear, std::move(p_then_k)}}}};
    s.rules = {{std::vector<int>(n, 1), {1}, 1.0, Connective::and_}};
    return std::make_shared<Engine>(std::move(s));
}

std::shared_ptr<const Engine> paper() { return std::make_shared<Engine>(paper_flc()); }

}  // namespace

TEST_CASE("tree: a cascade of linear members is their composition") {
    // a(x1, x2) = 2 x1 - x2 + 1 feeds input 2 of b(u, v) = 0.5 u + 3 v - 2.
    Tree t({{"a", linear({2.0, -1.0, 1.0})}, {"b", linear({0.5, 3.0, -2.0})}}, {{{0, 0}, {1, 1}}});
    REQUIRE(t.n_inputs() == 3);  // a/x1, a/x2, b/x1
    REQUIRE(t.n_outputs() == 1);  // b/y; a/y feeds b
    CHECK(t.inputs()[2].name == "b/x1");
    CHECK(t.order() == std::vector<std::size_t>{0, 1});
    const double x[3] = {1.5, -2.0, 4.0};
    double y = 0;
    t.evaluate(x, &y);
    const double a = 2.0 * 1.5 + 2.0 + 1.0;
    CHECK(y == doctest::Approx(0.5 * 4.0 + 3.0 * a - 2.0).epsilon(1e-14));
}

TEST_CASE("tree: members are ordered by dependency, not by index") {
    // b is listed first but reads a's output.
    Tree t({{"b", linear({1.0, 1.0, 0.0})}, {"a", linear({1.0, 0.0})}}, {{{1, 0}, {0, 0}}});
    CHECK(t.order() == std::vector<std::size_t>{1, 0});
    CHECK(t.inputs()[0].name == "b/x2");
    CHECK(t.inputs()[1].name == "a/x1");
    const double x[2] = {3.0, 5.0};
    double y = 0;
    t.evaluate(x, &y);
    CHECK(y == 8.0);
}

TEST_CASE("tree: the batch gives the bits of members evaluated stage by stage") {
    // Two paper FLCs feed a third (the grid path, so each stage evaluates its block with evaluate_many).
    auto p1 = paper(), p2 = paper(), p3 = paper();
    Tree t({{"p1", p1}, {"p2", p2}, {"p3", p3}}, {{{0, 0}, {2, 0}}, {{1, 0}, {2, 1}}});
    REQUIRE(t.n_inputs() == 4);
    const std::size_t n = 700;  // over two blocks
    std::vector<double> X(n * 4), Y(n), Y1(n);
    for (std::size_t r = 0; r < n; ++r)
        for (std::size_t c = 0; c < 4; ++c) X[r * 4 + c] = std::sin(0.37 * double(r) + 1.3 * double(c));
    t.evaluate_batch(X.data(), n, Y.data(), 2);
    for (std::size_t r = 0; r < n; ++r) {
        double u[2] = {X[r * 4], X[r * 4 + 1]}, v[2] = {X[r * 4 + 2], X[r * 4 + 3]}, w[2];
        p1->evaluate(u, &w[0]);
        p2->evaluate(v, &w[1]);
        double z;
        p3->evaluate(w, &z);
        t.evaluate(X.data() + r * 4, &Y1[r]);
        REQUIRE(Y[r] == z);
        REQUIRE(Y1[r] == z);
    }
}

TEST_CASE("tree: listed outputs, an intermediate one among them") {
    Tree t({{"a", linear({2.0, 0.0})}, {"b", linear({1.0, 1.0})}}, {{{0, 0}, {1, 0}}}, {{1, 0}, {0, 0}});
    const double x = 3.0;
    double y[2];
    t.evaluate(&x, y);
    CHECK(y[0] == 7.0);
    CHECK(y[1] == 6.0);
}

TEST_CASE("tree: bad wiring is refused naming the part at fault") {
    auto one = linear({1.0, 0.0});
    auto two = linear({1.0, 1.0, 0.0});
    CHECK(throws_with([&] { Tree({}, {}); }, "at least one member"));
    CHECK(throws_with([&] { Tree({{"a", one}, {"a", one}}, {}); }, "both named 'a'"));
    CHECK(throws_with([&] { Tree({{"a/b", one}}, {}); }, "cannot hold '/'"));
    CHECK(throws_with([&] { Tree({{"a", one}, {"b", two}}, {{{2, 0}, {1, 0}}}); }, "member 2 does not exist"));
    CHECK(throws_with([&] { Tree({{"a", one}, {"b", two}}, {{{0, 1}, {1, 0}}}); }, "member 'a' has no output 1"));
    CHECK(throws_with([&] { Tree({{"a", one}, {"b", two}}, {{{0, 0}, {1, 2}}}); }, "member 'b' has no input 2"));
    CHECK(throws_with([&] { Tree({{"a", one}, {"c", one}, {"b", two}}, {{{0, 0}, {2, 0}}, {{1, 0}, {2, 0}}}); },
                      "input b/x1 is already fed by connection 1"));
    CHECK(throws_with([&] { Tree({{"a", two}, {"b", two}}, {{{0, 0}, {1, 0}}, {{1, 0}, {0, 0}}}); },
                      "cycle: 'a' -> 'b' (connection 1) -> 'a' (connection 2)"));
    CHECK(throws_with([&] { Tree({{"a", two}}, {{{0, 0}, {0, 1}}}); }, "cycle: 'a' -> 'a' (connection 1)"));
    CHECK(throws_with([&] { Tree({{"a", one}, {"b", one}}, {{{0, 0}, {1, 0}}}, {{0, 0}, {0, 0}}); },
                      "both a/y"));
    auto tree = std::make_shared<Tree>(std::vector<TreeMember>{{"a", one}}, std::vector<TreeConnection>{});
    CHECK(throws_with([&] { Tree({{"t", tree}}, {}); }, "cannot itself be a FIS tree"));
}
