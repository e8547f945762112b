// Private: how the core words the std::invalid_argument it throws at its boundary (the bindings turn it into a
// Python ValueError carrying the same message).
#pragma once

#include <charconv>
#include <stdexcept>
#include <string>

namespace fpid::detail {

[[noreturn]] inline void fail(const std::string& msg) { throw std::invalid_argument(msg); }

// Shortest text that reads back as v: std::to_string's fixed 6 decimals would print -1e-9 as "-0.000000".
inline std::string num(double v) {
    char buf[32];
    const auto res = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, res.ptr);
}

}  // namespace fpid::detail
