// SPDX-License-Identifier: BSD-3-Clause
// dmp-rollout on bad configurations and command lines: exit code 2, nothing on stdout, no CSV,
// and one line on stderr, the documented message naming the file, the key path, the value and
// what was expected (config/README.md). A runtime failure exits with 1.
#include <filesystem>
#include <string>
#include <vector>

#include "rollout/rollout_support.hpp"

namespace {

using dmpfield::test::Run;
using dmpfield::test::ScratchDir;

const char* const kDemo =
    "demo: {type: min_accel, start: [-3, 2], goal: [3, -2], start_velocity: [-1, 0], "
    "duration: 5.0}\n";

// Fails unless the run failed with `code` before writing anything, with one line on stderr.
void expect_failure(const ScratchDir& scratch, const Run& run, int code) {
  if (run.code != code) std::fprintf(stderr, "exit %d, stderr: %s", run.code, run.err.c_str());
  assert_int_equal(run.code, code);
  assert_true(run.out.empty());
  assert_false(std::filesystem::exists(scratch.file("trace.csv")));
  assert_true(!run.err.empty() && run.err.back() == '\n');
  assert_true(run.err.find('\n') == run.err.size() - 1);
}

// Writes yaml as x.yaml in a scratch folder, runs it and checks the exact message
// "<path of x.yaml>: <message>" (also with --json: the summary is not printed).
void expect_config_error(const std::string& yaml, const std::string& message) {
  ScratchDir scratch;
  const std::string config = scratch.write("x.yaml", yaml);
  const Run run =
      dmpfield::test::run_rollout(scratch, {config, "--json", "--csv", scratch.file("trace.csv")});
  expect_failure(scratch, run, 2);
  assert_string_equal(run.err.c_str(), (config + ": " + message + "\n").c_str());
}

void unknown_top_level_key(void**) {
  expect_config_error(std::string(kDemo) + "colour: red\n",
                      "colour: unknown key (expected one of: dmp, demo, rollout, obstacles)");
}

void unknown_key_in_a_section(void**) {
  expect_config_error(std::string(kDemo) + "dmp: {alpha_z: 50, n_basi: 100}\n",
                      "dmp.n_basi: unknown key (expected one of: type, alpha_z, beta_z, alpha_x, "
                      "n_basis, time_scale, forcing_scaling, forcing_gate, gate_window, "
                      "regression, regularization, substeps, stall_speed, stall_time, "
                      "goal_tolerance, model)");
}

void unknown_key_in_an_obstacle(void**) {
  expect_config_error(
      std::string(kDemo) +
          "obstacles:\n  - {position: [0, 0]}\n  - {position: [1, 1], colour: red}\n",
      "obstacles[1].colour: unknown key (expected one of: position, velocity, "
      "radius, min_distance, field, lambda, beta, shape)");
}

// Keys of the other field type are rejected too: lambda means nothing to a static field.
void key_of_the_other_field(void**) {
  expect_config_error(
      std::string(kDemo) + "obstacles: [{position: [1, 1], field: static, lambda: 10}]\n",
      "obstacles[0].lambda: unknown key (expected one of: position, velocity, "
      "radius, min_distance, field, eta, influence, shape)");
}

// The coupling methods of issue 17: an unknown field names the four, bad values their range.
void unknown_field(void**) {
  expect_config_error(std::string(kDemo) + "obstacles: [{position: [1, 1], field: vortex}]\n",
                      "obstacles[0].field = vortex: expected one of: dynamic, static, steering, "
                      "volumetric, modulation");
}

void bad_steering_and_volumetric_values(void**) {
  expect_config_error(
      std::string(kDemo) + "obstacles: [{position: [1, 1], field: steering, gamma: -1}]\n",
      "obstacles[0].gamma = -1: expected a number >= 0");
  expect_config_error(std::string(kDemo) +
                          "obstacles: [{position: [1, 1], field: volumetric, semi_axes: [1, 0]}]\n",
                      "obstacles[0].semi_axes = [1, 0]: expected a list of 2 numbers, each > 0 "
                      "(as many as the position part of the demonstration)");
  expect_config_error(
      std::string(kDemo) + "obstacles: [{position: [1, 1], field: dynamic, semi_axes: [1, 1]}]\n",
      "obstacles[0].semi_axes: unknown key (expected one of: position, velocity, radius, "
      "min_distance, field, lambda, beta, shape)");
  expect_config_error(std::string(kDemo) + "dmp: {stall_time: 0}\n",
                      "dmp.stall_time = 0: expected a number > 0");
}

void key_given_twice(void**) {
  expect_config_error(std::string(kDemo) + "dmp: {alpha_z: 50, alpha_z: 25}\n",
                      "dmp.alpha_z: key given twice, expected it at most once");
}

void n_basis_below_two(void**) {
  expect_config_error(std::string(kDemo) + "dmp: {n_basis: 1}\n",
                      "dmp.n_basis = 1: expected an integer in [2, 1000]");
}

void n_basis_not_an_integer(void**) {
  expect_config_error(std::string(kDemo) + "dmp: {n_basis: 2.5}\n",
                      "dmp.n_basis = 2.5: expected an integer in [2, 1000]");
}

void alpha_z_not_positive(void**) {
  expect_config_error(std::string(kDemo) + "dmp: {alpha_z: 0}\n",
                      "dmp.alpha_z = 0: expected a number > 0");
  expect_config_error(std::string(kDemo) + "dmp: {alpha_z: -50}\n",
                      "dmp.alpha_z = -50: expected a number > 0");
}

void not_finite_number(void**) {
  expect_config_error(std::string(kDemo) + "dmp: {beta_z: .nan}\n",
                      "dmp.beta_z = .nan: expected a number > 0");
}

void dt_not_positive(void**) {
  expect_config_error(std::string(kDemo) + "rollout: {dt: 0}\n",
                      "rollout.dt = 0: expected a number > 0");
  expect_config_error(std::string(kDemo) + "rollout: {dt: -0.001}\n",
                      "rollout.dt = -0.001: expected a number > 0");
  expect_config_error("demo: {type: min_accel, start: [0], goal: [1], duration: 1, dt: 0}\n",
                      "demo.dt = 0: expected a number > 0");
}

void goal_size_differs_from_start(void**) {
  expect_config_error("demo: {type: min_accel, start: [-3, 2], goal: [3, -2, 1], duration: 5}\n",
                      "demo.goal = [3, -2, 1]: expected a list of 2 numbers (as many as "
                      "demo.start)");
}

void obstacle_dimension_differs_from_demo(void**) {
  expect_config_error(std::string(kDemo) + "obstacles: [{position: [0, 0, 0]}]\n",
                      "obstacles[0].position = [0, 0, 0]: expected a list of 2 numbers (as many "
                      "as the position part of the demonstration)");
}

void obstacles_without_a_position_part(void**) {
  expect_config_error(
      "demo: {type: slerp, start_orientation: [1, 0, 0, 0], goal_orientation: [0, 1, 0, 0], "
      "duration: 1}\nobstacles: [{position: [0, 0, 0]}]\n",
      "obstacles: obstacles act on the position part, but the demonstration has none");
}

// A NaN in a demonstration file: the message names the configuration, the key, the csv file and
// its line.
void nan_in_demonstration_csv(void**) {
  ScratchDir scratch;
  const std::string csv = scratch.write("demo.csv", "t,y1,y2\n0,0,0\n0.5,0.4,nan\n1,1,1\n");
  const std::string config = scratch.write("x.yaml", "demo: {type: csv, path: demo.csv}\n");
  const Run run =
      dmpfield::test::run_rollout(scratch, {config, "--csv", scratch.file("trace.csv")});
  expect_failure(scratch, run, 2);
  assert_string_equal(run.err.c_str(),
                      (config + ": demo.path: " + csv + ":3: value nan is not finite\n").c_str());
}

// Sizes are bounded (config/README.md): a huge n_basis was a std::bad_alloc with exit code 1.
void n_basis_above_its_bound(void**) {
  expect_config_error(std::string(kDemo) + "dmp: {n_basis: 100000000}\n",
                      "dmp.n_basis = 100000000: expected an integer in [2, 1000]");
}

void demonstration_with_too_many_samples(void**) {
  expect_config_error(
      "demo: {type: min_accel, start: [0], goal: [1], duration: 1, dt: 1.0e-9}\n",
      "demo.duration = 1: expected a number in [2 dt, 1000000 dt] = [2e-09, 0.001] (at least 3 "
      "and at most 1000001 samples)");
}

void demonstration_with_too_many_dimensions(void**) {
  expect_config_error(
      "demo: {type: sine, amplitude: [1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1], "
      "frequency: [1], duration: 1}\n",
      "demo.amplitude = [1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1]: expected a list of at "
      "most 16 numbers");
}

// A demonstration file that is not a regular file, or is larger than the stated bound, is refused
// before it is read (/dev/zero was read forever).
void demonstration_file_not_regular(void**) {
  expect_config_error("demo: {type: csv, path: /dev/zero}\n",
                      "demo.path = /dev/zero: expected a regular file of at most 67108864 bytes "
                      "(/dev/zero is not a regular file)");
}

void demonstration_file_too_large(void**) {
  ScratchDir scratch;
  const std::string csv = scratch.file("big.csv");
  std::filesystem::resize_file(scratch.write("big.csv", ""), (64u << 20) + 1);  // sparse
  const std::string config = scratch.write("x.yaml", "demo: {type: csv, path: big.csv}\n");
  const Run run =
      dmpfield::test::run_rollout(scratch, {config, "--csv", scratch.file("trace.csv")});
  expect_failure(scratch, run, 2);
  assert_string_equal(run.err.c_str(),
                      (config + ": demo.path = big.csv: expected a regular file of at most " +
                       "67108864 bytes (" + csv + " has 67108865 bytes)\n")
                          .c_str());
}

void configuration_file_not_regular(void**) {
  ScratchDir scratch;
  const Run run =
      dmpfield::test::run_rollout(scratch, {"/dev/zero", "--csv", scratch.file("trace.csv")});
  expect_failure(scratch, run, 2);
  assert_string_equal(run.err.c_str(),
                      "/dev/zero: is not a regular file, expected a YAML configuration file of "
                      "at most 1048576 bytes\n");
}

void non_unit_quaternion(void**) {
  expect_config_error(
      "demo: {type: slerp, start_orientation: [1, 0, 0, 0.1], goal_orientation: [0, 1, 0, 0], "
      "duration: 1}\n",
      "demo.start_orientation = [1, 0, 0, 0.1]: expected a unit quaternion [w, x, y, z] (norm "
      "within 1e-5 of 1), its norm is 1.004987562");
}

void unknown_demo_type(void**) {
  expect_config_error("demo: {type: spline, start: [0], goal: [1], duration: 1}\n",
                      "demo.type = spline: expected one of: min_accel, sine, slerp, csv");
}

void missing_required_key(void**) {
  expect_config_error("demo: {type: min_accel, start: [0], goal: [1]}\n",
                      "demo.duration: missing key (expected a number > 0)");
}

void yaml_syntax_error(void**) {
  ScratchDir scratch;
  const std::string config =
      scratch.write("x.yaml", "dmp: {alpha_z: 50}\ndemo: {type: min_accel, start: [0\n");
  const Run run =
      dmpfield::test::run_rollout(scratch, {config, "--csv", scratch.file("trace.csv")});
  expect_failure(scratch, run, 2);
  ASSERT_CONTAINS(run.err, config + ":3: YAML syntax error at column ");
}

void missing_file(void**) {
  ScratchDir scratch;
  const std::string config = scratch.file("absent.yaml");
  const Run run =
      dmpfield::test::run_rollout(scratch, {config, "--csv", scratch.file("trace.csv")});
  expect_failure(scratch, run, 2);
  assert_string_equal(
      run.err.c_str(),
      (config + ": cannot open the configuration file (No such file or directory)\n").c_str());
}

void bad_command_lines(void**) {
  const std::string config = dmpfield::test::repo_path("config/seed_2d.yaml");
  const std::vector<std::vector<std::string>> lines = {
      {}, {config, "--bogus"}, {config, config}, {config, "--csv"}, {config, "--json", "--json"}};
  for (const std::vector<std::string>& args : lines) {
    ScratchDir scratch;
    const Run run = dmpfield::test::run_rollout(scratch, args, scratch.file(""));
    expect_failure(scratch, run, 2);
    ASSERT_CONTAINS(run.err, "dmp-rollout: ");
  }
}

// A CSV that cannot be written is a runtime failure (exit 1), not a configuration error.
void unwritable_csv_is_a_runtime_failure(void**) {
  ScratchDir scratch;
  const std::string blocker = scratch.write("file", "not a folder\n");
  const Run run = dmpfield::test::run_rollout(
      scratch, {dmpfield::test::repo_path("config/seed_2d.yaml"), "--csv", blocker + "/x.csv"});
  expect_failure(scratch, run, 1);
  ASSERT_CONTAINS(run.err, blocker + "/x.csv");
}

void help(void**) {
  ScratchDir scratch;
  const Run run = dmpfield::test::run_rollout(scratch, {"--help"});
  assert_int_equal(run.code, 0);
  ASSERT_CONTAINS(run.out, "usage: dmp-rollout CONFIG.yaml [--csv FILE] [--json]");
}

}  // namespace

// clang-format off
// dmp.type rhythmic (issue 19): its own keys only, each in range, an anchor of the demonstration's
// D, no rollout goal, a period the demonstration holds, a position demonstration, and the
// discrete keys refused.
void rhythmic_keys(void**) {
  const std::string demo =
      "demo: {type: sine, amplitude: [0.1, 0.05, 0], frequency: [0.5, 1, 0], duration: 6.0}\n";
  expect_config_error(demo + "dmp: {type: circular}\n",
                      "dmp.type = circular: expected one of: discrete, rhythmic");
  expect_config_error(demo + "dmp: {type: rhythmic, alpha_x: 1}\n",
                      "dmp.alpha_x: unknown key (expected one of: type, alpha_z, beta_z, n_basis, "
                      "time_scale, regression, regularization, substeps, period, basis_width, "
                      "amplitude, anchor, cycles, retarget_gain, model)");
  expect_config_error(demo + "dmp: {period: 2}\n",
                      "dmp.period: unknown key (expected one of: type, alpha_z, beta_z, alpha_x, "
                      "n_basis, time_scale, forcing_scaling, forcing_gate, gate_window, "
                      "regression, regularization, substeps, stall_speed, stall_time, "
                      "goal_tolerance, model)");
  expect_config_error(demo + "dmp: {type: rhythmic, period: -1}\n",
                      "dmp.period = -1: expected a number > 0");
  expect_config_error(demo + "dmp: {type: rhythmic, period: 10}\n",
                      "dmp.period = 10: expected a number > 0 and at most the demonstration's "
                      "duration 6 s (it must hold a whole period)");
  expect_config_error(demo + "dmp: {type: rhythmic, amplitude: -0.5}\n",
                      "dmp.amplitude = -0.5: expected a number >= 0");
  expect_config_error(demo + "dmp: {type: rhythmic, anchor: [0, 0]}\n",
                      "dmp.anchor = [0, 0]: expected a list of 3 numbers (as many as the position "
                      "part of the demonstration)");
  expect_config_error(demo + "dmp: {type: rhythmic, cycles: 0}\n",
                      "dmp.cycles = 0: expected a number > 0");
  expect_config_error(demo + "dmp: {type: rhythmic, cycles: 1e9}\n",
                      "dmp.cycles = 1e9: expected a number > 0 giving at most 1e+07 steps of "
                      "rollout.dt = 0.001 s (period 2 s)");
  expect_config_error(demo + "dmp: {type: rhythmic, basis_width: 0}\n",
                      "dmp.basis_width = 0: expected a number > 0");
  expect_config_error(demo + "dmp: {type: rhythmic, retarget_gain: .inf}\n",
                      "dmp.retarget_gain = .inf: expected a number > 0");
  expect_config_error(demo + "dmp: {type: rhythmic}\nrollout: {goal: [0, 0, 0]}\n",
                      "rollout.goal: a rhythmic DMP has no goal, expected dmp.anchor instead");
  expect_config_error("dmp: {type: rhythmic}\n"
                      "demo: {type: min_accel, start: [0, 0], goal: [1, 1], duration: 2}\n",
                      "demo: rhythmic DMP period: the demonstration's autocorrelation never "
                      "crosses zero within 3/4 of its length, expected a periodic demonstration "
                      "of at least two periods");
  expect_config_error("dmp: {type: rhythmic, period: 1}\n"
                      "demo: {type: slerp, start_orientation: [1, 0, 0, 0], "
                      "goal_orientation: [0, 0, 0, 1], duration: 2}\n",
                      "demo: a rhythmic DMP (dmp.type: rhythmic) learns a position, expected a "
                      "demonstration with a position part and no orientation");
}

DMPFIELD_TEST_MAIN(cmocka_unit_test(unknown_top_level_key),
                   cmocka_unit_test(rhythmic_keys),
                   cmocka_unit_test(unknown_key_in_a_section),
                   cmocka_unit_test(unknown_key_in_an_obstacle),
                   cmocka_unit_test(key_of_the_other_field),
                   cmocka_unit_test(key_given_twice),
                   cmocka_unit_test(unknown_field),
                   cmocka_unit_test(bad_steering_and_volumetric_values),
                   cmocka_unit_test(n_basis_below_two),
                   cmocka_unit_test(n_basis_not_an_integer),
                   cmocka_unit_test(alpha_z_not_positive),
                   cmocka_unit_test(not_finite_number),
                   cmocka_unit_test(dt_not_positive),
                   cmocka_unit_test(goal_size_differs_from_start),
                   cmocka_unit_test(obstacle_dimension_differs_from_demo),
                   cmocka_unit_test(obstacles_without_a_position_part),
                   cmocka_unit_test(nan_in_demonstration_csv),
                   cmocka_unit_test(n_basis_above_its_bound),
                   cmocka_unit_test(demonstration_with_too_many_samples),
                   cmocka_unit_test(demonstration_with_too_many_dimensions),
                   cmocka_unit_test(demonstration_file_not_regular),
                   cmocka_unit_test(demonstration_file_too_large),
                   cmocka_unit_test(configuration_file_not_regular),
                   cmocka_unit_test(non_unit_quaternion),
                   cmocka_unit_test(unknown_demo_type),
                   cmocka_unit_test(missing_required_key),
                   cmocka_unit_test(yaml_syntax_error),
                   cmocka_unit_test(missing_file),
                   cmocka_unit_test(bad_command_lines),
                   cmocka_unit_test(unwritable_csv_is_a_runtime_failure),
                   cmocka_unit_test(help))
// clang-format on
