// SPDX-License-Identifier: BSD-3-Clause
// The iiwa-kin process ($DMPFIELD_BIN/iiwa-kin): its JSON against the library, and exit code 2
// with one line on stderr naming the flag for bad command lines.
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "kinematics/fixtures.hpp"
#include "test_support.hpp"

namespace {

struct Run {
  int exit_code;
  std::string output;
};

// Runs iiwa-kin with `arguments`; output is stdout, or stderr when `capture_stderr`.
Run run_iiwa_kin(const std::string& arguments, bool capture_stderr) {
  const char* bin = std::getenv("DMPFIELD_BIN");
  assert_non_null(bin);
  const std::string redirect = capture_stderr ? " 2>&1 >/dev/null" : " 2>/dev/null";
  const std::string command = std::string(bin) + "/iiwa-kin " + arguments + redirect;
  FILE* pipe = popen(command.c_str(), "r");
  assert_non_null(pipe);
  Run run{-1, ""};
  char buffer[4096];
  std::size_t read = 0;
  while ((read = std::fread(buffer, 1, sizeof(buffer), pipe)) > 0) run.output.append(buffer, read);
  const int status = pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

// Every number after "key": up to the bracket that closes its value (arrays of arrays flattened).
std::vector<double> json_numbers(const std::string& json, const std::string& key) {
  std::size_t at = json.find("\"" + key + "\":");
  if (at == std::string::npos) {
    std::fprintf(stderr, "key '%s' not in %s\n", key.c_str(), json.c_str());
    fail();
  }
  at += key.size() + 3;
  std::vector<double> numbers;
  int depth = 0;
  while (at < json.size()) {
    const char c = json[at];
    if (c == '[') {
      ++depth;
    } else if (c == ']') {
      if (--depth == 0) break;
    } else if (c == '-' || (c >= '0' && c <= '9')) {
      char* end = nullptr;
      numbers.push_back(std::strtod(json.c_str() + at, &end));
      at = static_cast<std::size_t>(end - json.c_str());
      if (depth == 0) break;
      continue;
    }
    ++at;
  }
  return numbers;
}

void fk_json_matches_library(void**) {
  const Run run = run_iiwa_kin("fk --q 0.1,-0.4,0.3,-1.2,0.5,0.8,-0.2 --json", false);
  assert_int_equal(run.exit_code, 0);
  const dmpfield::SerialChain chain = dmpfield::test::iiwa_chain();
  dmpfield::ChainData data(chain);
  Eigen::VectorXd q(7);
  q << 0.1, -0.4, 0.3, -1.2, 0.5, 0.8, -0.2;
  dmpfield::forward_kinematics(chain, data, q);
  Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, 7);
  dmpfield::frame_jacobian(chain, data, chain.tip_frame(), Eigen::Vector3d::Zero(), J);
  const Eigen::Isometry3d& X_WE = dmpfield::frame_pose(data, chain.tip_frame());

  const std::vector<double> position = json_numbers(run.output, "position");
  const std::vector<double> wxyz = json_numbers(run.output, "orientation_wxyz");
  const std::vector<double> jacobian = json_numbers(run.output, "jacobian");
  assert_int_equal(position.size(), 3);
  assert_int_equal(wxyz.size(), 4);
  assert_int_equal(jacobian.size(), 42);
  for (int i = 0; i < 3; ++i) ASSERT_NEAR(position[i], X_WE.translation()[i], 1e-9);
  const Eigen::Quaterniond expected(X_WE.linear());
  const Eigen::Quaterniond printed(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
  ASSERT_NEAR(printed.norm(), 1.0, 1e-9);
  ASSERT_BELOW(-1e-12, printed.w());
  ASSERT_NEAR(std::abs(printed.dot(expected)), 1.0, 1e-9);
  for (int row = 0; row < 6; ++row) {
    for (int col = 0; col < 7; ++col) ASSERT_NEAR(jacobian[7 * row + col], J(row, col), 1e-9);
  }
}

void fk_frame_flag_selects_link(void**) {
  const Run run = run_iiwa_kin("fk --q 0,0,0,0,0,0,0 --frame iiwa_link_7 --json", false);
  assert_int_equal(run.exit_code, 0);
  const std::vector<double> position = json_numbers(run.output, "position");
  assert_int_equal(position.size(), 3);
  ASSERT_NEAR(position[2], 1.261, 1e-9);
  const std::vector<double> jacobian = json_numbers(run.output, "jacobian");
  ASSERT_NEAR(jacobian[1], 0.901, 1e-9);
  ASSERT_NEAR(jacobian[3], -0.481, 1e-9);
}

void ik_json_reaches_start_pose(void**) {
  const Run run = run_iiwa_kin(
      "ik --position 0.4,-0.2,0.8 --orientation 0.68512454,-0.17494102,0.68512454,-0.17494102 "
      "--seed -1.379,-0.184,0.618,-1.653,-1.535,-0.765,1.169 --json",
      false);
  assert_int_equal(run.exit_code, 0);
  assert_true(run.output.find("\"converged\": true") != std::string::npos);
  assert_true(run.output.find("\"within_limits\": true") != std::string::npos);
  const std::vector<double> q_values = json_numbers(run.output, "q");
  assert_int_equal(q_values.size(), 7);
  const dmpfield::SerialChain chain = dmpfield::test::iiwa_chain();
  dmpfield::ChainData data(chain);
  dmpfield::forward_kinematics(chain, data, Eigen::Map<const Eigen::VectorXd>(q_values.data(), 7));
  Eigen::Isometry3d X_W_start = Eigen::Isometry3d::Identity();
  X_W_start.translation() = Eigen::Vector3d(0.4, -0.2, 0.8);
  X_W_start.linear() = Eigen::Quaterniond(0.68512454, -0.17494102, 0.68512454, -0.17494102)
                           .normalized()
                           .toRotationMatrix();
  const Eigen::Matrix<double, 6, 1> e =
      dmpfield::pose_error(data, chain.tip_frame(), Eigen::Vector3d::Zero(), X_W_start);
  // IK stops below its 1e-6 tolerances; the printed q has 12 significant digits.
  ASSERT_BELOW(e.head<3>().norm(), 1e-6);
  ASSERT_BELOW(e.tail<3>().norm(), 1e-6);
  ASSERT_BELOW(json_numbers(run.output, "position_error")[0], 1e-6);
}

void assert_usage_error(const std::string& arguments, const std::string& named) {
  const Run run = run_iiwa_kin(arguments, true);
  assert_int_equal(run.exit_code, 2);
  if (run.output.find(named) == std::string::npos ||
      run.output.find('\n') + 1 != run.output.size()) {
    std::fprintf(stderr, "stderr of 'iiwa-kin %s' is '%s', expected one line naming '%s'\n",
                 arguments.c_str(), run.output.c_str(), named.c_str());
    fail();
  }
}

void bad_command_lines_exit_2(void**) {
  assert_usage_error("fk --bogus 1 --json", "--bogus");
  assert_usage_error("fk --q 1,2,3 --json", "--q");
  assert_usage_error("fk --q 0,0,0,0,0,0,x --json", "'x'");
  assert_usage_error("fk --json", "--q");
  assert_usage_error("fk --q 0,0,0,0,0,0,0 --frame nowhere", "nowhere");
  assert_usage_error("ik --position 0.4,-0.2 --orientation 1,0,0,0", "--position");
  assert_usage_error("ik --position 0.4,-0.2,0.8 --orientation 0,0,0,0", "--orientation");
  assert_usage_error("spin --q 0", "spin");
}

void missing_urdf_exit_1(void**) {
  const Run run = run_iiwa_kin("fk --q 0,0,0,0,0,0,0 --urdf /nonexistent.urdf", true);
  assert_int_equal(run.exit_code, 1);
  assert_true(run.output.find("/nonexistent.urdf") != std::string::npos);
}

}  // namespace

// clang-format off
DMPFIELD_TEST_MAIN(
    cmocka_unit_test(fk_json_matches_library),
    cmocka_unit_test(fk_frame_flag_selects_link),
    cmocka_unit_test(ik_json_reaches_start_pose),
    cmocka_unit_test(bad_command_lines_exit_2),
    cmocka_unit_test(missing_urdf_exit_1))
// clang-format on
