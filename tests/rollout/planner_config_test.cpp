// The `planner` section: values read and refused, and obstacle_defaults follows the same key rule
// as the obstacles[] entries. (Every documented key is loaded by rollout_documented_keys.)
#include <algorithm>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include "dmpfield/config/planner_config.hpp"
#include "rollout/rollout_support.hpp"

namespace {

using dmpfield::ConfigNode;
using dmpfield::PlannerConfig;
using dmpfield::test::expect_error;

const char kDemo[] =
    "demo: {type: min_accel, start: [0.5, 0, 0.5], goal: [0.4, 0.1, 0.5], duration: 2,\n"
    "       start_orientation: [1, 0, 0, 0], goal_orientation: [1, 0, 0, 0]}\n";

PlannerConfig parse(const std::string& planner) {
  return dmpfield::parse_planner_config(
      ConfigNode::parse(std::string(kDemo) + "planner: " + planner + "\n", "x.yaml"));
}

void settle_time_is_read(void**) {
  ASSERT_NEAR(parse("{settle_time: 1.5}").planner.settle_time, 1.5, 0.0);
  expect_error([] { parse("{settle_time: -1}"); },
               "x.yaml: planner.settle_time = -1: expected a number >= 0");
}

// key_file is a path, resolved like urdf against the configuration's folder (dmp-planner reads
// the key, not the configuration).
void key_file_is_a_path(void**) {
  assert_true(parse("{}").planner.key_file.empty());
  const dmpfield::PlannerConfig config = dmpfield::parse_planner_config(ConfigNode::parse(
      std::string(kDemo) + "planner: {key_file: keys/planner.key}\n", "/base/x.yaml"));
  assert_string_equal(config.planner.key_file.c_str(), "/base/keys/planner.key");
}

void protocol_is_read(void**) {
  assert_true(parse("{}").planner.protocol == dmpfield::RobotProtocol::kDmpfield);
  assert_true(parse("{protocol: dmpfield}").planner.protocol == dmpfield::RobotProtocol::kDmpfield);
  assert_true(parse("{protocol: drake}").planner.protocol == dmpfield::RobotProtocol::kDrake);
  expect_error([] { parse("{protocol: ros}"); },
               "x.yaml: planner.protocol = ros: expected one of: dmpfield, drake");
}

// A range that depends on a key read before it, and the top level's keys in reading order.
void ranges_after_other_keys_and_top_level(void**) {
  expect_error([] { parse("{arm_avoidance: {safety_distance: 0.05, influence_distance: 0.04}}"); },
               "x.yaml: planner.arm_avoidance.influence_distance = 0.04: expected a number > 0.05");
  expect_error([] { parse("{arm_avoidance: {gain: 10, escalation_gain: 5}}"); },
               "x.yaml: planner.arm_avoidance.escalation_gain = 5: expected a number >= 10");
  expect_error(
      [] {
        dmpfield::parse_planner_config(
            ConfigNode::parse(std::string(kDemo) + "rollout: {dt: 0.001}\n", "x.yaml"));
      },
      "x.yaml: rollout: unknown key (expected one of: dmp, demo, planner, obstacles)");
}

void obstacle_defaults_reject_the_other_fields_keys(void**) {
  // The same rule as obstacles[] entries: only the keys of the chosen field.
  expect_error([] { parse("{obstacle_defaults: {field: dynamic, eta: 1}}"); },
               "x.yaml: planner.obstacle_defaults.eta: unknown key (expected one of: "
               "min_distance, field, lambda, beta)");
  expect_error([] { parse("{obstacle_defaults: {field: static, lambda: 1}}"); },
               "x.yaml: planner.obstacle_defaults.lambda: unknown key (expected one of: "
               "min_distance, field, eta, influence)");
  expect_error(
      [] {
        dmpfield::parse_planner_config(ConfigNode::parse(
            std::string(kDemo) + "obstacles: [{position: [0, 0, 0], field: static, lambda: 1}]\n",
            "x.yaml"));
      },
      "x.yaml: obstacles[0].lambda: unknown key (expected one of: position, velocity, radius, "
      "min_distance, field, eta, influence)");
}

// dmp-planner exits with code 2 and one line naming planner.urdf, its value and what was expected
// for a URDF it cannot use (it exited with 1).
void planner_exits_2_for_a_bad_urdf(void**) {
  const dmpfield::test::ScratchDir scratch;
  const std::string broken = scratch.write("broken.urdf", "<robot name=\"x\"><link name=\"a\"/>");
  const std::string no_chain =
      scratch.write("one_link.urdf", "<robot name=\"x\"><link name=\"a\"/></robot>");
  for (const std::string& urdf :
       {scratch.file("absent.urdf"), broken, no_chain, std::string("/dev/zero")}) {
    const std::string config =
        scratch.write("p.yaml", std::string(kDemo) + "planner: {urdf: " + urdf + "}\n");
    const dmpfield::test::Run run = dmpfield::test::run_program(
        scratch, dmpfield::test::environment("DMPFIELD_BIN") + "/dmp-planner",
        {"--config", config, "--lcm-url", "memq://"});
    if (run.code != 2) std::fprintf(stderr, "exit %d, stderr: %s", run.code, run.err.c_str());
    assert_int_equal(run.code, 2);
    // The last line (urdfdom prints its own parse errors before it).
    const std::string line = dmpfield::test::last_line(run.err);
    ASSERT_CONTAINS(line, "dmp-planner: " + config + ": planner.urdf = " + urdf + ": expected ");
  }
}

// dmp-planner exits with code 2 and one line naming planner.key_file, its value (relative to the
// configuration's folder) and the reason for a key file it cannot use.
void planner_exits_2_for_a_bad_key_file(void**) {
  const dmpfield::test::ScratchDir scratch;
  const std::string open = scratch.write("open.key", std::string(32, 'k'));
  std::filesystem::permissions(open, std::filesystem::perms(0644));
  const std::string config =
      scratch.write("p.yaml", std::string(kDemo) + "planner: {key_file: open.key}\n");
  const dmpfield::test::Run run = dmpfield::test::run_program(
      scratch, dmpfield::test::environment("DMPFIELD_BIN") + "/dmp-planner",
      {"--config", config, "--lcm-url", "memq://"});
  assert_int_equal(run.code, 2);
  ASSERT_CONTAINS(run.err, "dmp-planner: " + config + ": planner.key_file = " + open +
                               ": key file '" + open + "': mode 0644");
  assert_true(run.err.find('\n') == run.err.size() - 1);  // one line
}

}  // namespace

DMPFIELD_TEST_MAIN(cmocka_unit_test(settle_time_is_read), cmocka_unit_test(key_file_is_a_path),
                   cmocka_unit_test(protocol_is_read),
                   cmocka_unit_test(ranges_after_other_keys_and_top_level),
                   cmocka_unit_test(obstacle_defaults_reject_the_other_fields_keys),
                   cmocka_unit_test(planner_exits_2_for_a_bad_urdf),
                   cmocka_unit_test(planner_exits_2_for_a_bad_key_file))
