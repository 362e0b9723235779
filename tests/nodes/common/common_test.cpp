// SPDX-License-Identifier: BSD-3-Clause
// Node helpers without processes: command lines, the log rate limit and the simulator's YAML
// configuration (defaults, every key, errors naming file, key, value and expectation).
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/command_line.hpp"
#include "common/log_rate.hpp"
#include "common/sender.hpp"
#include "iiwa_sim/sim_config.hpp"
#include "test_support.hpp"

namespace {

using dmpfield::ConfigError;
using dmpfield::ConfigNode;
using dmpfield::nodes::CommandLine;
using dmpfield::sim::SimConfig;
using dmpfield::test::expect_throw;
using dmpfield::test::repo_root;

CommandLine parse(std::vector<const char*> args) {
  args.insert(args.begin(), "node");
  return CommandLine(static_cast<int>(args.size()), args.data(), {"--rate", "--at", "--lcm-url"},
                     {"--once"});
}

void command_line_values(void**) {
  const CommandLine line = parse({"--rate", "250", "--once", "--at", "1,-2.5,3e-1"});
  assert_true(line.has("--once"));
  assert_false(line.has("--lcm-url"));
  ASSERT_NEAR(line.number("--rate", 0.0, 1.0, 1000.0), 250.0, 0.0);
  ASSERT_NEAR(line.number("--missing", 7.5, 0.0, 1.0), 7.5, 0.0);
  const std::array<double, 3> at = line.vector3("--at", {0.0, 0.0, 0.0});
  ASSERT_NEAR(at[0], 1.0, 0.0);
  ASSERT_NEAR(at[1], -2.5, 0.0);
  ASSERT_NEAR(at[2], 0.3, 1e-15);
  assert_int_equal(line.integer("--rate", 0, 0, 1000), 250);
  unsetenv("LCM_DEFAULT_URL");
  assert_string_equal(dmpfield::nodes::lcm_url(line).c_str(),
                      "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304");
  setenv("LCM_DEFAULT_URL", "udpm://239.255.76.67:7667", 1);
  assert_string_equal(dmpfield::nodes::lcm_url(line).c_str(),
                      "udpm://239.255.76.67:7667?recv_buf_size=4194304");
  unsetenv("LCM_DEFAULT_URL");
}

void command_line_errors(void**) {
  expect_throw<std::invalid_argument>([] { parse({"--bogus", "1"}); }, {"--bogus"});
  expect_throw<std::invalid_argument>([] { parse({"--rate"}); }, {"--rate", "value"});
  expect_throw<std::invalid_argument>([] { parse({"--once", "--once"}); }, {"--once", "twice"});
  expect_throw<std::invalid_argument>([] { parse({"stray"}); }, {"stray"});
  expect_throw<std::invalid_argument>(
      [] {
        parse({"--rate", "2000"}).number("--rate", 0.0, 1.0, 1000.0);
      },
      {"--rate", "2000"});
  expect_throw<std::invalid_argument>(
      [] {
        parse({"--rate", "12abc"}).number("--rate", 0.0, 1.0, 1000.0);
      },
      {"--rate", "12abc"});
  expect_throw<std::invalid_argument>(
      [] {
        parse({"--rate", "nan"}).number("--rate", 0.0, -1e300, 1e300);
      },
      {"--rate", "nan"});
  expect_throw<std::invalid_argument>(
      [] {
        parse({"--rate", "2.5"}).integer("--rate", 0, 0, 10);
      },
      {"--rate", "integer"});
  expect_throw<std::invalid_argument>(
      [] {
        parse({"--at", "1,2"}).vector3("--at", {0.0, 0.0, 0.0});
      },
      {"--at", "1,2"});
  expect_throw<std::invalid_argument>(
      [] {
        parse({"--at", "1,,3"}).vector3("--at", {0.0, 0.0, 0.0});
      },
      {"--at", "1,,3"});
  expect_throw<std::invalid_argument>(
      [] {
        parse({"--at", "1,2,inf"}).vector3("--at", {0.0, 0.0, 0.0});
      },
      {"--at"});
}

void lcm_url_providers(void**) {
  assert_string_equal(dmpfield::nodes::lcm_url(parse({"--lcm-url", "memq://"})).c_str(), "memq://");
  assert_string_equal(
      dmpfield::nodes::lcm_url(parse({"--lcm-url", "udpm://239.255.76.67:7667?ttl=0"})).c_str(),
      "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304");
  const char* own = "udpm://239.255.76.67:7667?recv_buf_size=65536&ttl=0";  // the user's size
  assert_string_equal(dmpfield::nodes::lcm_url(parse({"--lcm-url", own})).c_str(), own);
  expect_throw<std::invalid_argument>(
      [] {
        dmpfield::nodes::lcm_url(parse({"--lcm-url", "http://x"}));
      },
      {"--lcm-url", "http"});
}

void log_rate_first_then_every_thousandth(void**) {
  int logged = 0;
  for (long long occurrence = 1; occurrence <= 5000; ++occurrence) {
    if (dmpfield::nodes::should_log(occurrence)) ++logged;
  }
  assert_int_equal(logged, 5 + 5);
  assert_true(dmpfield::nodes::should_log(1));
  assert_true(dmpfield::nodes::should_log(5));
  assert_false(dmpfield::nodes::should_log(6));
  assert_true(dmpfield::nodes::should_log(2000));
}

// The rejection limiter: the first rejection of each kind from each sender is logged whatever
// the counts, later ones only as should_log of the kind's count allows; the counts are exact and
// the summary is due once per period, only when something was rejected since the last one.
void rejection_log_keeps_the_first_of_each_kind_and_sender(void**) {
  using dmpfield::nodes::RejectionLog;
  static const char* const kNames[] = {"no free slot", "bad radius", "replayed"};
  RejectionLog log(kNames, 3, 10.0);
  // A flood from sender 7 of kind 0: the first five and every 1000th logged.
  int logged = 0;
  for (int k = 0; k < 9999; ++k) logged += log.count(0, 7) ? 1 : 0;
  assert_int_equal(logged, 5 + 9);
  // A legitimate sender's first rejection of the same kind, deep in the flood: logged; its
  // second (count 10001) is not.
  assert_true(log.count(0, 42));
  assert_false(log.count(0, 42));
  // Sender 0 (a message that did not decode) is a sender like any other.
  assert_true(log.count(0, 0));
  assert_false(log.count(0, 0));
  // The first of another kind from the flooding sender: logged.
  assert_true(log.count(1, 7));
  // More senders than remembered: each new one is logged, the oldest forgotten.
  for (int s = 1; s <= RejectionLog::kSenders; ++s) assert_true(log.count(2, 1000 + s));
  assert_false(log.count(2, 1000 + RejectionLog::kSenders));     // count 17: remembered, suppressed
  assert_false(log.count(2, 1001));                              // still remembered
  assert_true(log.count(2, 1000 + RejectionLog::kSenders + 1));  // a 17th sender replaces 1001
  assert_true(log.count(2, 1001));                               // forgotten: logged again
  assert_int_equal(log.total(0), 9999 + 2 + 2);
  assert_int_equal(log.total(1), 1);
  assert_int_equal(log.total(2), RejectionLog::kSenders + 4);
  assert_int_equal(log.total(), 10003 + 1 + 20);

  char text[128];
  assert_string_equal(log.summary(text, sizeof(text)),
                      "10003 no free slot, 1 bad radius, 20 replayed");
  // Cut at the buffer's size, NUL-terminated.
  char small[12];
  assert_string_equal(log.summary(small, sizeof(small)), "10003 no fr");

  // Due at 10 s (not before), not again in the same period, not when nothing new was rejected.
  assert_false(log.summary_due(9.9));
  assert_true(log.summary_due(10.0));
  assert_false(log.summary_due(15.0));
  log.count(1, 7);
  assert_false(log.summary_due(19.9));
  assert_true(log.summary_due(20.0));
  assert_false(log.summary_due(40.0));  // nothing rejected since
  log.count(1, 8);
  assert_true(log.summary_due(40.1));
  assert_int_equal(log.total(1), 3);

  RejectionLog none(kNames, 3);
  assert_string_equal(none.summary(text, sizeof(text)), "none");
  assert_false(none.summary_due(100.0));
  expect_throw<std::invalid_argument>([] { RejectionLog(kNames, 0); }, {"kinds = 0"});
}

// SourceLock::check gives accept's verdict and changes nothing; commit follows the message. A
// message refused after check (a status with a bad utime) leaves the followed sequence alone.
void source_lock_check_changes_nothing(void**) {
  using dmpfield::nodes::SourceLock;
  using dmpfield::nodes::SourceVerdict;
  SourceLock lock(0.05);
  assert_int_equal(lock.accept(9, 1, 0.0), SourceVerdict::kAccepted);
  assert_int_equal(lock.check(9, 1000000, 0.001), SourceVerdict::kAccepted);  // not committed
  assert_int_equal(lock.last_sequence(), 1);
  assert_int_equal(lock.accept(9, 2, 0.002), SourceVerdict::kAccepted);  // the real next one
  assert_int_equal(lock.check(5, 1, 0.003), SourceVerdict::kOtherSender);
  assert_int_equal(lock.check(9, 2, 0.003), SourceVerdict::kReplay);
  assert_int_equal(lock.check(0, 3, 0.003), SourceVerdict::kNoSender);
  // After release_after without an accepted message another sender is taken on, on commit.
  assert_int_equal(lock.check(5, 1, 0.1), SourceVerdict::kAccepted);
  assert_int_equal(lock.id(), 9);
  lock.commit(5, 1, 0.1);
  assert_int_equal(lock.id(), 5);
  assert_int_equal(lock.last_sequence(), 1);
  assert_int_equal(lock.accept(9, 3, 0.101), SourceVerdict::kOtherSender);
}

// YAML text as if read from config/test.yaml of the repository.
SimConfig parse_config(const std::string& yaml) {
  return dmpfield::sim::parse_sim_config(ConfigNode::parse(yaml, repo_root() + "/config/test.yaml"),
                                         repo_root());
}

void sim_config_defaults(void**) {
  const SimConfig config = parse_config("urdf: robots/iiwa14.urdf\n");
  assert_string_equal(config.urdf.c_str(), (repo_root() + "/config/robots/iiwa14.urdf").c_str());
  assert_string_equal(config.base_link.c_str(), "iiwa_link_0");
  assert_string_equal(config.tip_link.c_str(), "iiwa_link_ee");
  assert_int_equal(config.physics.initial_q.size(), 7);
  ASSERT_NEAR(config.physics.initial_q[0], -1.379052, 0.0);
  ASSERT_NEAR(config.physics.initial_q[6], 1.168875, 0.0);
  ASSERT_NEAR(config.physics_rate, 1000.0, 0.0);
  assert_int_equal(config.status_every_n_steps, 1);
  ASSERT_NEAR(config.physics.watchdog_timeout, 0.05, 0.0);
  assert_true(config.physics.collision_response);
  assert_true(config.physics.stepper == dmpfield::sim::Stepper::kStep);
  assert_true(config.physics.fixtures.empty());  // no table without `table`
}

void sim_config_every_key(void**) {
  const SimConfig config = parse_config(
      "urdf: config/robots/iiwa14.urdf\n"  // found relative to the repository root
      "base_link: iiwa_link_0\ntip_link: iiwa_link_7\n"
      "initial_q: [0, 0.1, 0, -0.2, 0, 0.3, 0]\n"
      "physics_rate: 500\nstatus_every_n_steps: 5\nwatchdog_timeout: 0.1\n"
      "lockstep_timeout: 0.01\ncollision_response: false\ncontact_friction: 0.8\n"
      "contact_stiffness: 2e4\ncontact_damping: 50\nstepper: quickstep\n"
      "key_file: keys/sim.key\n"
      "obstacle_bounds: {max_radius: 0.5, workspace_min: [-1, -2, 0], workspace_max: [1, 2, 2], "
      "max_speed: 1.5}\n"
      "table: {shape: plane, position: [0, 0, -0.1], normal: [0, 0, 2], radius: 0.01}\n"
      "fixtures:\n"
      "  - {shape: box, position: [0.6, 0, 0.3], rpy: [0, 0, 1.5707963267948966], "
      "half_extents: [0.2, 0.3, 0.01], radius: 0.005}\n"
      "  - {shape: capsule, position: [-0.6, 0, 0.5], rpy: [1.5707963267948966, 0, 0], "
      "half_length: 0.4, radius: 0.03}\n");
  assert_string_equal(config.urdf.c_str(), (repo_root() + "/config/robots/iiwa14.urdf").c_str());
  assert_string_equal(config.tip_link.c_str(), "iiwa_link_7");
  ASSERT_NEAR(config.physics.initial_q[5], 0.3, 0.0);
  ASSERT_NEAR(config.physics_rate, 500.0, 0.0);
  ASSERT_NEAR(config.physics.dt, 1.0 / 500.0, 0.0);
  assert_int_equal(config.status_every_n_steps, 5);
  ASSERT_NEAR(config.physics.watchdog_timeout, 0.1, 0.0);
  ASSERT_NEAR(config.lockstep_timeout, 0.01, 0.0);
  assert_false(config.physics.collision_response);
  ASSERT_NEAR(config.physics.contact_friction, 0.8, 0.0);
  ASSERT_NEAR(config.physics.contact_stiffness, 2e4, 0.0);
  ASSERT_NEAR(config.physics.contact_damping, 50.0, 0.0);
  assert_true(config.physics.stepper == dmpfield::sim::Stepper::kQuickStep);
  ASSERT_NEAR(config.obstacle_bounds.max_radius, 0.5, 0.0);
  ASSERT_NEAR(config.obstacle_bounds.workspace.min.y(), -2.0, 0.0);
  ASSERT_NEAR(config.obstacle_bounds.workspace.max.z(), 2.0, 0.0);
  ASSERT_NEAR(config.obstacle_bounds.max_speed, 1.5, 0.0);
  // The table first, then the fixtures, as shapes: the normal normalised, R = Rz Ry Rx of rpy.
  using dmpfield::ShapeKind;
  const std::vector<dmpfield::Shape>& fixtures = config.physics.fixtures;
  assert_int_equal(fixtures.size(), 3);
  assert_true(fixtures[0].kind == ShapeKind::kPlane);
  ASSERT_NEAR((fixtures[0].normal - Eigen::Vector3d::UnitZ()).norm(), 0.0, 1e-15);
  ASSERT_NEAR(fixtures[0].centre.z(), -0.1, 0.0);
  ASSERT_NEAR(fixtures[0].radius, 0.01, 0.0);
  assert_true(fixtures[1].kind == ShapeKind::kBox);
  ASSERT_NEAR((fixtures[1].rotation * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(),
              0.0, 1e-12);  // yaw 90 degrees
  ASSERT_NEAR(fixtures[1].half_extents.y(), 0.3, 0.0);
  ASSERT_NEAR(fixtures[1].radius, 0.005, 0.0);
  assert_true(fixtures[2].kind == ShapeKind::kCapsule);
  ASSERT_NEAR((fixtures[2].rotation * Eigen::Vector3d::UnitZ() + Eigen::Vector3d::UnitY()).norm(),
              0.0, 1e-12);  // roll 90 degrees: the axis along -y
  ASSERT_NEAR(fixtures[2].half_length, 0.4, 0.0);
  for (const dmpfield::Shape& shape : fixtures) assert_true(shape.is_valid());
  // A path (read by iiwa-sim at start), relative to the configuration's folder.
  const std::string suffix = "/keys/sim.key";
  assert_true(config.key_file.size() > suffix.size());
  assert_string_equal(config.key_file.c_str() + config.key_file.size() - suffix.size(),
                      suffix.c_str());
}

void sim_config_errors_name_key_and_value(void**) {
  const std::string urdf = "urdf: robots/iiwa14.urdf\n";
  expect_throw<ConfigError>([&] { parse_config(urdf + "physics_rate: -5\n"); },
                            {"test.yaml: physics_rate = -5: expected a number in [10, 100000]"});
  expect_throw<ConfigError>([&] { parse_config(urdf + "physics_rate: fast\n"); },
                            {"test.yaml: physics_rate = fast: expected a number in [10, 100000]"});
  expect_throw<ConfigError>(
      [&] { parse_config(urdf + "status_every_n_steps: 1.5\n"); },
      {"test.yaml: status_every_n_steps = 1.5: expected an integer in [1, 1000000]"});
  expect_throw<ConfigError>(
      [&] { parse_config(urdf + "watchdog_timeout: .nan\n"); },
      {"test.yaml: watchdog_timeout = .nan: expected a number in [0.0001, 60]"});
  expect_throw<ConfigError>([&] { parse_config(urdf + "collision_response: maybe\n"); },
                            {"test.yaml: collision_response = maybe: expected true or false"});
  expect_throw<ConfigError>([&] { parse_config(urdf + "initial_q: [0, x]\n"); },
                            {"test.yaml: initial_q = [0, x]: expected a list of numbers"});
  expect_throw<ConfigError>([&] { parse_config(urdf + "stepper: euler\n"); },
                            {"test.yaml: stepper = euler: expected one of: step, quickstep"});
  expect_throw<ConfigError>([&] { parse_config(urdf + "obstacle_bounds: {max_radius: 0}\n"); },
                            {"test.yaml: obstacle_bounds.max_radius = 0: expected a number > 0"});
  expect_throw<ConfigError>(
      [&] { parse_config(urdf + "obstacle_bounds: {workspace_max: [1, 1, -2]}\n"); },
      {"test.yaml: obstacle_bounds.workspace_max = [1, 1, -2]: expected each workspace_min entry "
       "below the workspace_max one (axis 2: -1 is not below -2)"});
  expect_throw<ConfigError>([&] { parse_config(urdf + "obstacle_bounds: {radius: 1}\n"); },
                            {"test.yaml: obstacle_bounds.radius: unknown key"});
  expect_throw<ConfigError>(
      [&] { parse_config(urdf + "physics_rat: 1000\n"); },
      {"test.yaml: physics_rat: unknown key (expected one of: urdf,", "physics_rate",
       "stepper, key_file, obstacle_bounds, table, fixtures)"});
  expect_throw<ConfigError>([&] { parse_config(urdf + "stepper: step\nstepper: quickstep\n"); },
                            {"test.yaml: stepper: key given twice"});
  expect_throw<ConfigError>(
      [&] { parse_config("urdf: robots/none.urdf\n"); },
      {"test.yaml: urdf = robots/none.urdf: expected an existing file (tried " + repo_root() +
       "/config/robots/none.urdf, " + repo_root() + "/robots/none.urdf)"});
  expect_throw<ConfigError>(
      [&] { parse_config("physics_rate: 1000\n"); },
      {"test.yaml: urdf: missing key (expected the path of the robot's URDF)"});
  expect_throw<ConfigError>([&] { parse_config("[1, 2]\n"); },
                            {"test.yaml: top level = [1, 2]: expected a map"});
  expect_throw<ConfigError>([&] { parse_config("urdf: [unclosed\n"); },
                            {"test.yaml:", "YAML syntax error"});
}

void sim_config_file_of_the_repository(void**) {
  const SimConfig config =
      dmpfield::sim::load_sim_config(repo_root() + "/config/sim.yaml", repo_root());
  assert_string_equal(config.urdf.c_str(), (repo_root() + "/config/robots/iiwa14.urdf").c_str());
  assert_int_equal(config.physics.initial_q.size(), 7);
  ASSERT_NEAR(config.physics.initial_q[3], -1.653402, 0.0);
  // The table the arm stands on: the plane z = 0.
  assert_int_equal(config.physics.fixtures.size(), 1);
  assert_true(config.physics.fixtures[0].kind == dmpfield::ShapeKind::kPlane);
  ASSERT_NEAR(config.physics.fixtures[0].centre.norm(), 0.0, 0.0);
  ASSERT_NEAR(config.physics.fixtures[0].normal.z(), 1.0, 0.0);
  expect_throw<ConfigError>([] { dmpfield::sim::load_sim_config("/nonexistent/sim.yaml", ""); },
                            {"/nonexistent/sim.yaml: cannot open the configuration file"});
}

}  // namespace

// clang-format off
DMPFIELD_TEST_MAIN(
    cmocka_unit_test(command_line_values),
    cmocka_unit_test(command_line_errors),
    cmocka_unit_test(lcm_url_providers),
    cmocka_unit_test(log_rate_first_then_every_thousandth),
    cmocka_unit_test(rejection_log_keeps_the_first_of_each_kind_and_sender),
    cmocka_unit_test(source_lock_check_changes_nothing),
    cmocka_unit_test(sim_config_defaults),
    cmocka_unit_test(sim_config_every_key),
    cmocka_unit_test(sim_config_errors_name_key_and_value),
    cmocka_unit_test(sim_config_file_of_the_repository))
// clang-format on
