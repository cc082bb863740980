#pragma once
// A minimal test harness: TEST(name) { CHECK(...); } and a main() that runs every test (or those
// whose names contain argv[1]) and prints "N passed, M failed".
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

namespace check {

struct Case {
  const char* name;
  std::function<void()> body;
};
inline std::vector<Case>& registry() {
  static std::vector<Case> cases;
  return cases;
}
inline int& failures() {
  static int n = 0;
  return n;
}
struct Register {
  Register(const char* name, std::function<void()> body) { registry().push_back({name, body}); }
};
inline void fail(const char* file, int line, const std::string& what) {
  ++failures();
  std::fprintf(stderr, "  FAIL %s:%d: %s\n", file, line, what.c_str());
}

}  // namespace check

#define CHECK_CAT2(a, b) a##b
#define CHECK_CAT(a, b) CHECK_CAT2(a, b)
#define TEST(name)                                                 \
  static void name();                                              \
  static check::Register CHECK_CAT(check_reg_, name)(#name, name); \
  static void name()

#define CHECK(cond)                                                   \
  do {                                                                \
    if (!(cond)) check::fail(__FILE__, __LINE__, "CHECK(" #cond ")"); \
  } while (0)

#define CHECK_NEAR(a, b, tol)                                                           \
  do {                                                                                  \
    const double check_a_ = (a), check_b_ = (b), check_t_ = (tol);                      \
    if (!(std::fabs(check_a_ - check_b_) <= check_t_)) {                                \
      std::ostringstream check_s_;                                                      \
      check_s_.precision(10);                                                           \
      check_s_ << #a " = " << check_a_ << ", " #b " = " << check_b_                     \
               << ", |diff| = " << std::fabs(check_a_ - check_b_) << " > " << check_t_; \
      check::fail(__FILE__, __LINE__, check_s_.str());                                  \
    }                                                                                   \
  } while (0)

// Exact equality of two printable values; a failure prints both.
#define CHECK_EQ(a, b)                                                \
  do {                                                                \
    const auto& check_a_ = (a);                                       \
    const auto& check_b_ = (b);                                       \
    if (!(check_a_ == check_b_)) {                                    \
      std::ostringstream check_s_;                                    \
      check_s_.precision(17);                                         \
      check_s_ << #a " = " << check_a_ << ", " #b " = " << check_b_;  \
      check::fail(__FILE__, __LINE__, "CHECK_EQ: " + check_s_.str()); \
    }                                                                 \
  } while (0)

#define CHECK_REL(a, b, rel) CHECK_NEAR(a, b, (rel)*std::fabs(static_cast<double>(b)))

#define CHECK_THROWS(expr, type)                                                        \
  do {                                                                                  \
    bool check_thrown_ = false;                                                         \
    try {                                                                               \
      (void)(expr);                                                                     \
    } catch (const type&) {                                                             \
      check_thrown_ = true;                                                             \
    }                                                                                   \
    if (!check_thrown_) check::fail(__FILE__, __LINE__, #expr " did not throw " #type); \
  } while (0)

#ifndef CHECK_NO_MAIN
int main(int argc, char** argv) {
  int passed = 0, failed = 0;
  for (auto& c : check::registry()) {
    if (argc > 1 && !std::strstr(c.name, argv[1])) continue;
    const int before = check::failures();
    try {
      c.body();
    } catch (const std::exception& e) {
      check::fail(__FILE__, __LINE__, std::string("exception: ") + e.what());
    }
    const bool ok = check::failures() == before;
    std::printf("%s %s\n", ok ? "ok  " : "FAIL", c.name);
    ok ? ++passed : ++failed;
  }
  std::printf("%d passed, %d failed\n", passed, failed);
  return failed ? 1 : 0;
}
#endif
