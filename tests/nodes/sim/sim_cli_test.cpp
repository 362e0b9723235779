// SPDX-License-Identifier: BSD-3-Clause
// iiwa-sim's command line and configuration errors as a process: exit code 2 with one line on
// stderr naming the file, key and value. These runs fail before LCM starts (no network); the
// clean-exit case uses the in-process memq:// provider.
#include <sys/stat.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "process.hpp"
#include "test_support.hpp"

namespace {

using dmpfield::test::run_to_exit;
using dmpfield::test::sim_config;

void expect_exit_2(const std::vector<std::string>& args, const std::vector<std::string>& parts) {
  const dmpfield::test::Run run = run_to_exit("iiwa-sim", args);
  assert_int_equal(run.exit_code, 2);
  for (const std::string& part : parts) {
    if (run.error_output.find(part) == std::string::npos) {
      std::fprintf(stderr, "stderr '%s' lacks '%s'\n", run.error_output.c_str(), part.c_str());
      fail();
    }
  }
  int lines = 0;
  for (const char c : run.error_output) lines += c == '\n' ? 1 : 0;
  assert_int_equal(lines, 1);
}

void bad_flags_exit_2(void**) {
  expect_exit_2({"--bogus"}, {"--bogus"});
  expect_exit_2({"--config"}, {"--config", "value"});
  expect_exit_2({"--lcm-url", "nowhere"}, {"--lcm-url", "nowhere"});
}

void config_errors_exit_2(void**) {
  const std::string unknown = sim_config("physics_rat: 1000\n");
  expect_exit_2({"--config", unknown}, {unknown + ": physics_rat: unknown key (expected one of:"});
  const std::string bad_value = sim_config("watchdog_timeout: -1\n");
  expect_exit_2({"--config", bad_value},
                {bad_value + ": watchdog_timeout = -1: expected a number in [0.0001, 60]"});
  expect_exit_2({"--config", "/nonexistent.yaml"},
                {"/nonexistent.yaml: cannot open the configuration file"});
  const std::string bad_tip = sim_config("tip_link: iiwa_link_99\n");
  expect_exit_2({"--config", bad_tip},
                {bad_tip + ": urdf = ",
                 "iiwa14.urdf: expected a robot model the simulator can use (", "iiwa_link_99"});
}

// key_file: a key file iiwa-sim cannot use (mode 0644, 8 bytes) exits 2 naming the key and file.
void bad_key_file_exits_2(void**) {
  const std::string open = dmpfield::test::temporary_file(std::string(32, 'k'));
  chmod(open.c_str(), 0644);
  const std::string with_open = sim_config("key_file: " + open + "\n");
  expect_exit_2({"--config", with_open},
                {with_open + ": key_file = " + open + ": key file '" + open + "': mode 0644"});
  const std::string shorter = dmpfield::test::temporary_file("12345678");
  chmod(shorter.c_str(), 0600);
  expect_exit_2({"--config", sim_config("key_file: " + shorter + "\n")},
                {"key_file = " + shorter, "8 bytes (expected 32 to 4096"});
}

// obstacle_bounds: bounds iiwa-sim cannot use, and --obstacles with config/iiwa_6dof_obstacle.yaml
// (a copy with its sphere moved out of the default box; the file itself under a narrower box)
// exit 2 naming the file, the key, the value and the bound.
void bad_obstacle_bounds_exit_2(void**) {
  const std::string negative = sim_config("obstacle_bounds: {max_radius: -1}\n");
  expect_exit_2({"--config", negative, "--lcm-url", "memq://"},
                {negative + ": obstacle_bounds.max_radius = -1: expected a number > 0"});
  const std::string inverted =
      sim_config("obstacle_bounds: {workspace_min: [0, 0, 2], workspace_max: [1, 1, 1]}\n");
  expect_exit_2({"--config", inverted, "--lcm-url", "memq://"},
                {inverted + ": obstacle_bounds.workspace_max = [1, 1, 1]: expected each "
                            "workspace_min entry below the workspace_max one (axis 2: 2 is not "
                            "below 1)"});
  const std::string original = dmpfield::test::repo_path("config/iiwa_6dof_obstacle.yaml");
  std::stringstream text;
  text << std::ifstream(original).rdbuf();
  std::string experiment = text.str();
  const std::string centre = "{position: [-0.006, 0.234, 0.94]";
  const std::size_t at = experiment.find(centre);
  assert_true(at != std::string::npos);
  const std::string outside = dmpfield::test::temporary_file(
      experiment.replace(at, centre.size(), "{position: [-0.006, 3.234, 0.94]"));
  // memq://: should a run not fail, it must not reach the host's network.
  expect_exit_2({"--config", sim_config(""), "--obstacles", outside, "--lcm-url", "memq://"},
                {outside + ": obstacles[0].position = [-0.006, 3.234, 0.94]: expected a centre "
                           "inside the workspace box [-3, 3] x [-3, 3] x [-1, 3] m "
                           "(obstacle_bounds.workspace_min, workspace_max)"});
  expect_exit_2({"--config", sim_config("obstacle_bounds: {workspace_max: [3, 3, 0.9]}\n"),
                 "--obstacles", original, "--lcm-url", "memq://"},
                {original + ": obstacles[0].position = [-0.006, 0.234, 0.94]: expected a centre "
                            "inside the workspace box [-3, 3] x [-3, 3] x [-1, 0.9] m"});
}

void initial_q_outside_limits_exit_2(void**) {
  const std::string config = sim_config("initial_q: [0, 0, 0, 2.5, 0, 0, 0]\n");
  expect_exit_2({"--config", config}, {config, "initial_q[3] = 2.5", "limits"});
  const std::string short_q = sim_config("initial_q: [0, 0, 0]\n");
  expect_exit_2({"--config", short_q}, {short_q, "initial_q has 3 entries"});
}

// table and fixtures (issue 18): a bad key exits 2 naming the file, the key, the value and the
// expectation; the default sim.yaml's table and a valid one run (memq://, SIGTERM: exit 0).
void bad_table_exits_2(void**) {
  const std::string shape = sim_config("table: {shape: cube}\n");
  expect_exit_2({"--config", shape, "--lcm-url", "memq://"},
                {shape + ": table.shape = cube: expected one of"});
  const std::string normal = sim_config("table: {shape: plane, normal: [0, 0, 0]}\n");
  expect_exit_2({"--config", normal, "--lcm-url", "memq://"},
                {normal + ": table.normal = [0, 0, 0]: expected a non-zero vector"});
  const std::string unknown = sim_config("table: {shape: plane, half_extents: [1, 1, 1]}\n");
  expect_exit_2({"--config", unknown, "--lcm-url", "memq://"},
                {unknown + ": table.half_extents: unknown key (expected one of:"});
  const std::string missing = sim_config("table: {shape: box, position: [0, 0, -0.1]}\n");
  expect_exit_2({"--config", missing, "--lcm-url", "memq://"},
                {missing + ": table.half_extents", "expected a list of 3 numbers"});
  const std::string huge =
      sim_config("table: {shape: box, half_extents: [1000, 1, 0.1], position: [0, 0, -0.1]}\n");
  expect_exit_2({"--config", huge, "--lcm-url", "memq://"},
                {huge + ": table.half_extents = [1000, 1, 0.1]: expected each at most 100 m"});
  const std::string far = sim_config("table: {position: [0, 0, -2e4]}\n");
  expect_exit_2({"--config", far, "--lcm-url", "memq://"},
                {far + ": table.position = [0, 0, -2e4]: expected a point within 10000 m"});
  const std::string turned = sim_config("table: {shape: plane, rpy: [0, 0.1, 0]}\n");
  expect_exit_2({"--config", turned, "--lcm-url", "memq://"},
                {turned + ": table.rpy = [0, 0.1, 0]: expected no rpy for a plane"});
  const std::string thin = sim_config("fixtures:\n  - {shape: capsule, half_length: 0.2}\n");
  expect_exit_2({"--config", thin, "--lcm-url", "memq://"},
                {thin + ": fixtures[0]", "a capsule needs radius > 0"});
  const std::string negative =
      sim_config("fixtures:\n  - {shape: sphere, radius: 0.1}\n  - {shape: sphere, radius: -1}\n");
  expect_exit_2({"--config", negative, "--lcm-url", "memq://"},
                {negative + ": fixtures[1].radius = -1: expected a number in [0, 100]"});
}

void tables_run(void**) {
  const std::string shelf = sim_config(
      "table: {shape: box, position: [0, 0, -0.05], half_extents: [0.6, 0.6, 0.05]}\n"
      "fixtures:\n"
      "  - {shape: box, position: [0.6, 0, 0.3], rpy: [0, 0, 0.5], half_extents: [0.1, 0.2, "
      "0.01]}\n"
      "  - {shape: capsule, position: [-0.6, 0, 0.5], half_length: 0.5, radius: 0.03}\n");
  for (const std::string& config : {dmpfield::test::repo_path("config/sim.yaml"), shelf}) {
    dmpfield::test::ChildProcess sim("iiwa-sim", {"--config", config, "--lcm-url", "memq://"},
                                     false);
    assert_true(sim.catches(SIGTERM, 20.0));
    assert_int_equal(sim.stop(), 0);
  }
}

void help_exits_0(void**) {
  const dmpfield::test::Run run = run_to_exit("iiwa-sim", {"--help"});
  assert_int_equal(run.exit_code, 0);
}

void sigterm_exits_0(void**) {
  dmpfield::test::ChildProcess sim("iiwa-sim", {"--config", sim_config(""), "--lcm-url", "memq://"},
                                   false);
  assert_true(sim.catches(SIGTERM, 20.0));
  assert_true(sim.catches(SIGINT, 1.0));
  assert_int_equal(sim.stop(), 0);
}

}  // namespace

// clang-format off
DMPFIELD_TEST_MAIN(
    cmocka_unit_test(bad_flags_exit_2),
    cmocka_unit_test(config_errors_exit_2),
    cmocka_unit_test(bad_key_file_exits_2),
    cmocka_unit_test(bad_obstacle_bounds_exit_2),
    cmocka_unit_test(initial_q_outside_limits_exit_2),
    cmocka_unit_test(bad_table_exits_2),
    cmocka_unit_test(tables_run),
    cmocka_unit_test(help_exits_0),
    cmocka_unit_test(sigterm_exits_0))
// clang-format on
