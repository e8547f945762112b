// fuzzylite's Function grammar (fpid/fuzzy/expression.hpp): tokens, the shunting-yard order of its parser, and
// a postfix program checked for arity and depth before it is kept.
#include "fpid/fuzzy/expression.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "../util/errors.hpp"

namespace fpid::fuzzy {

using fpid::detail::fail;

namespace {

double eq(double a, double b) { return a == b || (a != a && b != b) ? 1.0 : 0.0; }
double one(double a) { return eq(a, 1.0); }
double round_away(double x) { return x > 0.0 ? std::floor(x + 0.5) : std::ceil(x - 0.5); }
double nan_min(double a, double b) { return std::isnan(a) ? b : std::isnan(b) ? a : a < b ? a : b; }
double nan_max(double a, double b) { return std::isnan(a) ? b : std::isnan(b) ? a : a > b ? a : b; }

using Unary = double (*)(double);
using Binary = double (*)(double, double);

struct UnaryFn {
    const char* name;
    Unary fn;
};
struct BinaryFn {
    const char* name;
    Binary fn;
};

// Functions (called name(...)) and, after them, the unary operators.
const UnaryFn kUnary[] = {
    {"acos", [](double a) { return std::acos(a); }},   {"asin", [](double a) { return std::asin(a); }},
    {"atan", [](double a) { return std::atan(a); }},   {"ceil", [](double a) { return std::ceil(a); }},
    {"cos", [](double a) { return std::cos(a); }},     {"cosh", [](double a) { return std::cosh(a); }},
    {"exp", [](double a) { return std::exp(a); }},     {"abs", [](double a) { return std::fabs(a); }},
    {"fabs", [](double a) { return std::fabs(a); }},   {"floor", [](double a) { return std::floor(a); }},
    {"log", [](double a) { return std::log(a); }},     {"log10", [](double a) { return std::log10(a); }},
    {"round", round_away},                             {"sin", [](double a) { return std::sin(a); }},
    {"sinh", [](double a) { return std::sinh(a); }},   {"sqrt", [](double a) { return std::sqrt(a); }},
    {"tan", [](double a) { return std::tan(a); }},     {"tanh", [](double a) { return std::tanh(a); }},
    {"log1p", [](double a) { return std::log1p(a); }}, {"acosh", [](double a) { return std::acosh(a); }},
    {"asinh", [](double a) { return std::asinh(a); }}, {"atanh", [](double a) { return std::atanh(a); }},
    {"!", [](double a) { return 1.0 - one(a); }},      {"~", [](double a) { return -a; }},
};
const BinaryFn kBinary[] = {
    {"gt", [](double a, double b) { return eq(a, b) == 0.0 && a > b ? 1.0 : 0.0; }},
    {"ge", [](double a, double b) { return eq(a, b) == 1.0 || a > b ? 1.0 : 0.0; }},
    {"eq", eq},
    {"neq", [](double a, double b) { return 1.0 - eq(a, b); }},
    {"le", [](double a, double b) { return eq(a, b) == 1.0 || a < b ? 1.0 : 0.0; }},
    {"lt", [](double a, double b) { return eq(a, b) == 0.0 && a < b ? 1.0 : 0.0; }},
    {"min", nan_min},
    {"max", nan_max},
    {"pow", [](double a, double b) { return std::pow(a, b); }},
    {"atan2", [](double a, double b) { return std::atan2(a, b); }},
    {"fmod", [](double a, double b) { return std::fmod(a, b); }},
    {"^", [](double a, double b) { return std::pow(a, b); }},
    {"*", [](double a, double b) { return a * b; }},
    {"/", [](double a, double b) { return a / b; }},
    {"%", [](double a, double b) { return std::fmod(a, b); }},
    {"+", [](double a, double b) { return a + b; }},
    {"-", [](double a, double b) { return a - b; }},
    {"and", [](double a, double b) { return one(a) == 1.0 && one(b) == 1.0 ? 1.0 : 0.0; }},
    {"or", [](double a, double b) { return one(a) == 1.0 || one(b) == 1.0 ? 1.0 : 0.0; }},
};
constexpr std::size_t kFirstUnaryOperator = 22, kFirstBinaryOperator = 11;

// What a token is to the parser: an operand, "(", ")", ",", a function, or an operator with its precedence and
// associativity (fuzzylite's FunctionFactory).
struct Token {
    enum Kind { operand, open, close, comma, function, op } kind;
    std::string text;
    bool unary = false;
    unsigned char fn = 0;
    int precedence = 0;
    bool right = false;
};

Token classify(const std::string& t) {
    Token k{Token::operand, t};
    if (t == "(") k.kind = Token::open;
    else if (t == ")") k.kind = Token::close;
    else if (t == ",") k.kind = Token::comma;
    for (std::size_t i = 0; i < std::size(kUnary); ++i)
        if (t == kUnary[i].name) {
            k.kind = i >= kFirstUnaryOperator ? Token::op : Token::function;
            k.unary = true;
            k.fn = static_cast<unsigned char>(i);
            k.precedence = i >= kFirstUnaryOperator ? 100 : 0;
            k.right = i >= kFirstUnaryOperator;
        }
    for (std::size_t i = 0; i < std::size(kBinary); ++i)
        if (t == kBinary[i].name) {
            k.kind = i >= kFirstBinaryOperator ? Token::op : Token::function;
            k.fn = static_cast<unsigned char>(i);
            static const int prec[] = {90, 80, 80, 80, 70, 70, 60, 50};
            k.precedence = i >= kFirstBinaryOperator ? prec[i - kFirstBinaryOperator] : 0;
            k.right = t == "^";
        }
    return k;
}

// fuzzylite spaces out parentheses, commas and its one-character operators, then splits at white space.
std::vector<std::string> tokens(const std::string& text) {
    std::vector<std::string> out;
    std::string word;
    const auto flush = [&] {
        if (!word.empty()) out.push_back(word);
        word.clear();
    };
    for (char c : text) {
        if (std::string("(),!~^*/%+-").find(c) != std::string::npos) {
            flush();
            out.emplace_back(1, c);
        } else if (std::isspace(static_cast<unsigned char>(c))) {
            flush();
        } else {
            word += c;
        }
    }
    flush();
    return out;
}

// A decimal number as fuzzylite's parser reads one (istream >> double, the whole token), or nan / inf.
bool number(const std::string& t, double& value) {
    if (t == "nan") return value = std::numeric_limits<double>::quiet_NaN(), true;
    if (t == "inf") return value = std::numeric_limits<double>::infinity(), true;
    if (t.empty() || !(std::isdigit(static_cast<unsigned char>(t[0])) || t[0] == '.')) return false;
    char* end = nullptr;
    value = std::strtod(t.c_str(), &end);
    return end == t.c_str() + t.size() && t.find_first_of("xXpP") == std::string::npos;
}

}  // namespace

Expression Expression::parse(const std::string& text, const std::vector<std::string>& names, std::size_t max_depth,
                             bool any_name) {
    max_depth = std::min(max_depth, kMaxExpressionDepth);
    const std::string at = "Function '" + (text.size() > 60 ? text.substr(0, 60) + "..." : text) + "'";
    if (text.size() > kMaxExpressionChars)
        fail(at + ": " + std::to_string(text.size()) + " characters, more than " + std::to_string(kMaxExpressionChars));
    const std::vector<std::string> toks = tokens(text);
    if (toks.empty()) fail(at + ": the formula is empty");
    // Shunting-yard, in fuzzylite's order: a function or "(" on the stack stops the popping of operators.
    std::vector<Token> queue, stack;
    for (const std::string& t : toks) {
        Token k = classify(t);
        switch (k.kind) {
        case Token::operand: queue.push_back(k); break;
        case Token::function:
        case Token::open: stack.push_back(k); break;
        case Token::comma:
        case Token::close:
            while (!stack.empty() && stack.back().kind != Token::open) {
                queue.push_back(stack.back());
                stack.pop_back();
            }
            if (stack.empty() || stack.back().kind != Token::open) fail(at + ": mismatched parentheses");
            if (k.kind == Token::close) {
                stack.pop_back();
                if (!stack.empty() && stack.back().kind == Token::function) {
                    queue.push_back(stack.back());
                    stack.pop_back();
                }
            }
            break;
        case Token::op:
            while (!stack.empty() && stack.back().kind == Token::op &&
                   ((!k.right && k.precedence == stack.back().precedence) || k.precedence < stack.back().precedence)) {
                queue.push_back(stack.back());
                stack.pop_back();
            }
            stack.push_back(k);
            break;
        }
    }
    for (; !stack.empty(); stack.pop_back()) {
        if (stack.back().kind == Token::open) fail(at + ": mismatched parentheses");
        queue.push_back(stack.back());
    }
    // The program, with the depth of each operand on the evaluation stack.
    Expression e;
    std::vector<std::size_t> depth;
    for (const Token& k : queue) {
        Step s{Op::number, 0, 0, 0.0};
        std::size_t d = 1;
        if (k.kind == Token::operand) {
            if (!number(k.text, s.value)) {
                const auto it = std::find(names.begin(), names.end(), k.text);
                if (it == names.end() && !any_name) {
                    std::string known;
                    for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
                    fail(at + ": unknown variable '" + k.text + "' (it may use " + known + ")");
                }
                s.op = Op::variable;
                s.index = it == names.end() ? 0 : static_cast<std::size_t>(it - names.begin());
            }
        } else {
            const std::size_t arity = k.unary ? 1 : 2;
            if (depth.size() < arity) {
                const std::string hint = k.text == "-" ? " (fuzzylite has no unary minus: write ~ to negate)" : "";
                fail(at + ": " + (k.kind == Token::op ? "operator '" : "function '") + k.text + "' takes " +
                     std::to_string(arity) + " operand" + (arity == 1 ? "" : "s") + ", found " +
                     std::to_string(depth.size()) + hint);
            }
            s.op = k.unary ? Op::unary : Op::binary;
            s.fn = k.fn;
            d = 1 + *std::max_element(depth.end() - static_cast<std::ptrdiff_t>(arity), depth.end());
            depth.resize(depth.size() - arity);
        }
        if (d > max_depth || depth.size() >= max_depth)
            fail(at + ": nested deeper than " + std::to_string(max_depth));
        depth.push_back(d);
        e.code_.push_back(s);
    }
    if (depth.size() != 1)
        fail(at + ": ill-formed, " + std::to_string(depth.size()) + " values left where one was expected (a missing "
             "operator?)");
    return e;
}

double Expression::evaluate(const double* values) const {
    // parse() bounds the stack by kMaxExpressionDepth.
    double stack[kMaxExpressionDepth + 1];
    std::size_t n = 0;
    for (const Step& s : code_) {
        switch (s.op) {
        case Op::number: stack[n++] = s.value; break;
        case Op::variable: stack[n++] = values[s.index]; break;
        case Op::unary: stack[n - 1] = kUnary[s.fn].fn(stack[n - 1]); break;
        case Op::binary:
            stack[n - 2] = kBinary[s.fn].fn(stack[n - 2], stack[n - 1]);
            --n;
            break;
        }
    }
    return stack[0];
}

bool Expression::uses(std::size_t k) const {
    return std::any_of(code_.begin(), code_.end(), [k](const Step& s) { return s.op == Op::variable && s.index == k; });
}

std::size_t Expression::max_variable() const {
    std::size_t m = 0;
    for (const Step& s : code_)
        if (s.op == Op::variable) m = std::max(m, s.index);
    return m;
}

}  // namespace fpid::fuzzy
