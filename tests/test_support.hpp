// SPDX-License-Identifier: BSD-3-Clause
// Test support: cmocka from C++, double-precision near-equality, expected exceptions, and a main()
// that runs one named case (as registered with ctest by dmpfield_add_test) or all of them, and
// fails for a name it does not hold.
#pragma once

#include <cmath>
#include <csetjmp>
#include <cstdarg>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

extern "C" {
#include <cmocka.h>
}

namespace dmpfield::test {

// The repository's folder, $DMPFIELD_ROOT (ctest sets it); fails the test when it is not set.
inline std::string repo_root() {
  const char* root = std::getenv("DMPFIELD_ROOT");
  if (root == nullptr || *root == '\0') {
    std::fprintf(stderr, "DMPFIELD_ROOT is not set (run the test through ctest)\n");
    fail();
    return "";
  }
  return root;
}

// The factor every test timeout and wait on the wall clock is multiplied by:
// $DMPFIELD_TEST_TIME_SCALE (a number in [1, 100]), 1 when it is not set. tools/test sets it for
// the sanitizer stages, so that a slow or loaded machine gets more time, never a weaker assertion.
// A value that is not such a number fails the test (naming the variable, the value and what was
// expected).
inline double time_scale() {
  static const double scale = [] {
    const char* text = std::getenv("DMPFIELD_TEST_TIME_SCALE");
    if (text == nullptr || *text == '\0') return 1.0;
    char* end = nullptr;
    const double value = std::strtod(text, &end);
    if (*end != '\0' || !(value >= 1.0 && value <= 100.0)) {
      std::fprintf(stderr, "DMPFIELD_TEST_TIME_SCALE = %s: expected a number in [1, 100]\n", text);
      std::exit(2);
    }
    return value;
  }();
  return scale;
}

// timeout_s (a wall-clock timeout or wait of a test) times time_scale().
inline double scaled(double timeout_s) { return timeout_s * time_scale(); }

// A path in the repository: repo_root()/relative.
inline std::string repo_path(const std::string& relative) { return repo_root() + "/" + relative; }

// Fails the current test (with both values and the tolerance) unless |actual - expected| <= tol.
inline void near(double actual, double expected, double tol, const char* what, const char* file,
                 int line) {
  if (!(std::fabs(actual - expected) <= tol)) {
    std::fprintf(stderr, "%s:%d: %s = %.17g, expected %.17g within %.3g (off by %.3g)\n", file,
                 line, what, actual, expected, tol, std::fabs(actual - expected));
    _fail(file, line);
  }
}

// Fails unless value < bound (or <= when inclusive), printing both.
inline void below(double value, double bound, const char* what, const char* file, int line) {
  if (!(value < bound)) {
    std::fprintf(stderr, "%s:%d: %s = %.17g, expected below %.17g\n", file, line, what, value,
                 bound);
    _fail(file, line);
  }
}

// Runs f, which must throw Error whose message contains every one of `parts`.
template <class Error, class F>
void expect_throw(F&& f, const std::vector<std::string>& parts) {
  try {
    f();
  } catch (const Error& e) {
    const std::string message = e.what();
    for (const std::string& part : parts) {
      if (message.find(part) == std::string::npos) {
        std::fprintf(stderr, "message '%s' lacks '%s'\n", message.c_str(), part.c_str());
        fail();
      }
    }
    return;
  }
  std::fprintf(stderr, "expected an exception naming %s\n", parts.front().c_str());
  fail();
}

// What to print when a case failed (cmocka's fail() jumps out of the test, so the reports run in
// run() after the group returned): e.g. the integration tests' run folders and the last lines of
// each process's log. Register with on_failure().push_back(...).
inline std::vector<void (*)()>& on_failure() {
  static std::vector<void (*)()> reports;
  return reports;
}

// result; runs every on_failure() report first when it is not 0.
inline int report_failure(int result) {
  if (result != 0) {
    for (void (*report)() : on_failure()) report();
  }
  return result;
}

// The main() of a test binary. No argument: runs every case. `--list`: prints the name of every
// case, one a line. A case name: runs that case only. Anything else, and a name that is not one of
// the cases (e.g. a case registered with ctest but taken out of the binary), fails with exit code
// 1 and a message on stderr: a test that ran nothing never passes.
inline int run(const CMUnitTest* tests, std::size_t count, const char* group, int argc,
               char** argv) {
  if (argc == 1) {
    return report_failure(_cmocka_run_group_tests(group, tests, count, nullptr, nullptr));
  }
  const std::string name = argv[1];
  if (argc == 2 && name == "--list") {
    for (std::size_t i = 0; i < count; ++i) std::printf("%s\n", tests[i].name);
    return 0;
  }
  for (std::size_t i = 0; argc == 2 && i < count; ++i) {
    if (name == tests[i].name)
      return report_failure(_cmocka_run_group_tests(group, &tests[i], 1, nullptr, nullptr));
  }
  std::string names;
  for (std::size_t i = 0; i < count; ++i) names += std::string(i == 0 ? "" : ", ") + tests[i].name;
  std::fprintf(stderr, "%s: unknown case '%s' (expected no argument, --list or one of: %s)\n",
               argv[0], name.c_str(), names.c_str());
  return 1;
}

}  // namespace dmpfield::test

#define ASSERT_NEAR(actual, expected, tol) \
  ::dmpfield::test::near((actual), (expected), (tol), #actual, __FILE__, __LINE__)
#define ASSERT_BELOW(value, bound) \
  ::dmpfield::test::below((value), (bound), #value, __FILE__, __LINE__)

// Defines main() for a test file: DMPFIELD_TEST_MAIN(cmocka_unit_test(a), cmocka_unit_test(b))
#define DMPFIELD_TEST_MAIN(...)                                                                  \
  int main(int argc, char** argv) {                                                              \
    const CMUnitTest tests[] = {__VA_ARGS__};                                                    \
    return ::dmpfield::test::run(tests, sizeof(tests) / sizeof(tests[0]), __FILE__, argc, argv); \
  }

// A test binary compiled from two files (dmpfield_add_test's SOURCES): the second one lists its
// cases at file scope with DMPFIELD_TEST_CASES(name, cmocka_unit_test(c), ...), which defines
// dmpfield::test::name(), and the first one's main() runs them too:
// DMPFIELD_TEST_MAIN_WITH(name, cmocka_unit_test(a), ...).
#define DMPFIELD_TEST_CASES(name, ...)                     \
  namespace dmpfield::test {                               \
  std::vector<CMUnitTest> name();                          \
  std::vector<CMUnitTest> name() { return {__VA_ARGS__}; } \
  }
#define DMPFIELD_TEST_MAIN_WITH(name, ...)                                          \
  namespace dmpfield::test {                                                        \
  std::vector<CMUnitTest> name();                                                   \
  }                                                                                 \
  int main(int argc, char** argv) {                                                 \
    std::vector<CMUnitTest> tests = {__VA_ARGS__};                                  \
    const std::vector<CMUnitTest> more = ::dmpfield::test::name();                  \
    tests.insert(tests.end(), more.begin(), more.end());                            \
    return ::dmpfield::test::run(tests.data(), tests.size(), __FILE__, argc, argv); \
  }
