// fuzzylite 6's Function terms: an arithmetic expression of x and the system's inputs, parsed once into a
// postfix program and evaluated without allocating. Dimensionless: the values are in whatever units the
// variables carry.
//
// The grammar is fuzzylite's (its FunctionFactory and its shunting-yard parser), so a formula means here what
// it means there: numbers (digits, a point, an exponent without sign: "1e-3" is "1e" minus 3, as fuzzylite
// splits it), "nan", "inf", variable names, parentheses, commas between a function's arguments, and
//   ! ~      logical not (1 - [a == 1]) and negation, precedence 100, right-associative (there is no unary
//            minus: "-x" is refused, as fuzzylite refuses it; write "~x")
//   ^        power, 90, right-associative
//   * / %    80 (% is fmod), + - 70, and 60, or 50 (words), all left-associative; and / or are 1 when both /
//            either operand is 1, else 0
//   functions gt ge eq neq le lt (1 or 0, exact comparisons: fuzzylite's with macheps 0, NaN equal to NaN),
//            min max (a NaN operand gives the other), pow atan2 fmod (two arguments), and acos asin atan ceil
//            cos cosh exp abs fabs floor log log10 round (half away from zero) sin sinh sqrt tan tanh log1p
//            acosh asinh atanh (one argument).
// A function takes the operand that follows it even without parentheses ("sin x + 1" is sin(x + 1), as in
// fuzzylite). Variables are indexed as the caller names them; "x" is always index 0 (fuzzylite sets x last).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace fpid::fuzzy {

// Bounds on a formula: its characters, and the depth of its expression tree (also the evaluation stack).
inline constexpr std::size_t kMaxExpressionChars = 4096;
inline constexpr std::size_t kMaxExpressionDepth = 64;

class Expression {
public:
    Expression() = default;
    // Parses `text`; `names` are the variables it may use (names[0] is "x"). Throws std::invalid_argument
    // saying what is wrong: empty, longer than kMaxExpressionChars, deeper than kMaxExpressionDepth, an
    // unknown variable (fuzzylite's function names are not variables), mismatched parentheses, an operator or
    // function without its operands, or operands left over.
    // max_depth (<= kMaxExpressionDepth) lowers the depth bound; any_name takes every name as a variable
    // (index 0), to check the syntax before the variables are known.
    static Expression parse(const std::string& text, const std::vector<std::string>& names,
                            std::size_t max_depth = kMaxExpressionDepth, bool any_name = false);
    // The value with variable k at values[k]; values holds at least max_variable() + 1 numbers.
    double evaluate(const double* values) const;
    bool empty() const { return code_.empty(); }
    // Whether the formula reads variable k (x is 0).
    bool uses(std::size_t k) const;
    // The largest variable index it reads, or 0.
    std::size_t max_variable() const;

private:
    enum class Op : unsigned char { number, variable, unary, binary };
    struct Step {
        Op op;
        unsigned char fn;  // index into the unary or binary table
        std::size_t index;  // variable index
        double value;       // number
    };
    std::vector<Step> code_;
};

}  // namespace fpid::fuzzy
