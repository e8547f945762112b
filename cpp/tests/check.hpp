// A tiny test harness: CHECK records failures and main() returns non-zero if any failed.
#pragma once

#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

namespace fpid_test {

struct Case {
    const char* name;
    std::function<void()> fn;
};
inline std::vector<Case>& registry() {
    static std::vector<Case> r;
    return r;
}
inline int& failures() {
    static int f = 0;
    return f;
}
struct Register {
    Register(const char* name, std::function<void()> fn) { registry().push_back({name, std::move(fn)}); }
};

inline void report(bool ok, const char* expr, const char* file, int line, const std::string& extra = "") {
    if (ok) return;
    ++failures();
    std::fprintf(stderr, "%s:%d: CHECK failed: %s %s\n", file, line, expr, extra.c_str());
}

}  // namespace fpid_test

#define FPID_CAT2(a, b) a##b
#define FPID_CAT(a, b) FPID_CAT2(a, b)
#define TEST_CASE(name)                                                                 \
    static void FPID_CAT(test_fn_, __LINE__)();                                         \
    static fpid_test::Register FPID_CAT(test_reg_, __LINE__)(name, FPID_CAT(test_fn_, __LINE__)); \
    static void FPID_CAT(test_fn_, __LINE__)()
#define CHECK(expr) fpid_test::report(static_cast<bool>(expr), #expr, __FILE__, __LINE__)
#define CHECK_NEAR(a, b, tol)                                                                      \
    do {                                                                                           \
        const double fpid_a_ = (a), fpid_b_ = (b);                                                 \
        fpid_test::report(std::fabs(fpid_a_ - fpid_b_) <= (tol), #a " ~ " #b, __FILE__, __LINE__,  \
                          "(" + std::to_string(fpid_a_) + " vs " + std::to_string(fpid_b_) + ")"); \
    } while (0)
#define CHECK_THROWS(expr)                                         \
    do {                                                           \
        bool fpid_thrown_ = false;                                 \
        try {                                                      \
            expr;                                                  \
        } catch (...) {                                            \
            fpid_thrown_ = true;                                   \
        }                                                          \
        fpid_test::report(fpid_thrown_, "throws: " #expr, __FILE__, __LINE__); \
    } while (0)

#define TEST_MAIN()                                                             \
    int main() {                                                                \
        for (auto& c : fpid_test::registry()) {                                 \
            const int before = fpid_test::failures();                           \
            c.fn();                                                             \
            std::printf("%s %s\n", fpid_test::failures() == before ? "ok  " : "FAIL", c.name); \
        }                                                                       \
        std::printf("%d failure(s)\n", fpid_test::failures());                  \
        return fpid_test::failures() == 0 ? 0 : 1;                              \
    }
