#pragma once
// Invariant checks that print the offending values and abort (pbrt-style).
// They guard programming errors only; input errors return Result/Status.
#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace obscura::detail {
[[noreturn]] inline void checkFailed(const char* file, int line, const char* expr,
                                     const std::string& values) {
    std::fprintf(stderr, "%s:%d: CHECK failed: %s %s\n", file, line, expr, values.c_str());
    std::abort();
}
template <typename A, typename B>
std::string describe(const A& a, const B& b) {
    std::ostringstream s;
    s << "(" << a << " vs " << b << ")";
    return s.str();
}
}  // namespace obscura::detail

#define OBSCURA_CHECK(cond)                                                         \
    do {                                                                            \
        if (!(cond)) ::obscura::detail::checkFailed(__FILE__, __LINE__, #cond, ""); \
    } while (0)

#define OBSCURA_CHECK_OP(a, op, b)                                                         \
    do {                                                                                   \
        const auto& checkA_ = (a);                                                         \
        const auto& checkB_ = (b);                                                         \
        if (!(checkA_ op checkB_))                                                         \
            ::obscura::detail::checkFailed(__FILE__, __LINE__, #a " " #op " " #b,          \
                                           ::obscura::detail::describe(checkA_, checkB_)); \
    } while (0)

#define OBSCURA_CHECK_EQ(a, b) OBSCURA_CHECK_OP(a, ==, b)
#define OBSCURA_CHECK_LT(a, b) OBSCURA_CHECK_OP(a, <, b)
#define OBSCURA_CHECK_LE(a, b) OBSCURA_CHECK_OP(a, <=, b)
#define OBSCURA_CHECK_GT(a, b) OBSCURA_CHECK_OP(a, >, b)
#define OBSCURA_CHECK_GE(a, b) OBSCURA_CHECK_OP(a, >=, b)
