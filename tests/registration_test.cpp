// SPDX-License-Identifier: BSD-3-Clause
// The main() of every test binary (test_support.hpp): a case name the binary does not hold fails,
// so a case registered with ctest but missing from the binary cannot pass by running nothing.
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "test_support.hpp"

namespace {

struct Output {
  int code;
  std::string text;  // stdout and stderr
};

// Runs this test binary with args (shell words) to completion.
Output run_self(const std::string& args) {
  const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
  std::FILE* pipe = popen(("'" + self + "' " + args + " 2>&1").c_str(), "r");
  assert_non_null(pipe);
  Output output{-1, ""};
  char buffer[4096];
  std::size_t count = 0;
  while ((count = std::fread(buffer, 1, sizeof(buffer), pipe)) > 0)
    output.text.append(buffer, count);
  const int status = pclose(pipe);
  if (WIFEXITED(status)) output.code = WEXITSTATUS(status);
  return output;
}

void expect_contains(const std::string& text, const std::string& part) {
  if (text.find(part) == std::string::npos) {
    std::fprintf(stderr, "output lacks '%s':\n%s\n", part.c_str(), text.c_str());
    fail();
  }
}

void an_unknown_case_name_fails(void**) {
  const Output output = run_self("no_such_case");
  assert_int_equal(output.code, 1);
  expect_contains(output.text, "unknown case 'no_such_case'");
  expect_contains(output.text, "an_unknown_case_name_fails, a_second_argument_fails");
}

void a_second_argument_fails(void**) {
  const Output output = run_self("list_names_every_case extra");
  assert_int_equal(output.code, 1);
  expect_contains(output.text, "unknown case");
}

void list_names_every_case(void**) {
  const Output output = run_self("--list");
  assert_int_equal(output.code, 0);
  assert_string_equal(output.text.c_str(),
                      "an_unknown_case_name_fails\na_second_argument_fails\n"
                      "list_names_every_case\na_known_case_runs_alone\n");
}

void a_known_case_runs_alone(void**) {
  const Output output = run_self("list_names_every_case");
  assert_int_equal(output.code, 0);
  expect_contains(output.text, "Running 1 test(s)");
  expect_contains(output.text, "list_names_every_case");
}

}  // namespace

DMPFIELD_TEST_MAIN(cmocka_unit_test(an_unknown_case_name_fails),
                   cmocka_unit_test(a_second_argument_fails),
                   cmocka_unit_test(list_names_every_case),
                   cmocka_unit_test(a_known_case_runs_alone))
