// SPDX-License-Identifier: BSD-3-Clause
// The `planner` section: values read and refused, obstacle_defaults follows the same key rule
// as the obstacles[] entries, and configured obstacles are held to planner.obstacle_bounds.
// (Every documented key is loaded by config_documented_keys.)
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

// planner.phase_stopping: off by default, gains read, a negative or non-numeric gain refused.
void phase_stopping_is_read_and_validated(void**) {
  const dmpfield::PhaseStoppingSettings off = parse("{}").planner.phase_stopping;
  assert_true(off.position_gain == 0.0 && off.orientation_gain == 0.0 && off.joint_gain == 0.0);
  const dmpfield::PhaseStoppingSettings on =
      parse("{phase_stopping: {position_gain: 1e5, orientation_gain: 300, joint_gain: 40}}")
          .planner.phase_stopping;
  ASSERT_NEAR(on.position_gain, 1e5, 0.0);
  ASSERT_NEAR(on.orientation_gain, 300.0, 0.0);
  ASSERT_NEAR(on.joint_gain, 40.0, 0.0);
  expect_error([] { parse("{phase_stopping: {position_gain: -1}}"); },
               "x.yaml: planner.phase_stopping.position_gain = -1: expected a number >= 0");
  expect_error([] { parse("{phase_stopping: {orientation_gain: .nan}}"); },
               "x.yaml: planner.phase_stopping.orientation_gain = .nan: expected a number >= 0");
  expect_error([] { parse("{phase_stopping: {joint_gain: .inf}}"); },
               "x.yaml: planner.phase_stopping.joint_gain = .inf: expected a number >= 0");
  expect_error([] { parse("{phase_stopping: {gain: 1}}"); },
               "x.yaml: planner.phase_stopping.gain: unknown key (expected one of: position_gain, "
               "orientation_gain, joint_gain)");
}

// planner.arm_detour: off by default, every key read, a value out of range refused by name.
void arm_detour_is_read_and_validated(void**) {
  const dmpfield::ArmDetourSettings off = parse("{}").planner.arm_detour;
  assert_false(off.enabled);
  const dmpfield::ArmDetourSettings on =
      parse(
          "{arm_detour: {enabled: true, clearance: 0.004, max_samples: 500, step: 0.2, "
          "shortcuts: 10, speed_fraction: 0.5, attempts: 2}}")
          .planner.arm_detour;
  assert_true(on.enabled);
  ASSERT_NEAR(on.clearance, 0.004, 0.0);
  assert_int_equal(on.max_samples, 500);
  ASSERT_NEAR(on.step, 0.2, 0.0);
  assert_int_equal(on.shortcuts, 10);
  ASSERT_NEAR(on.speed_fraction, 0.5, 0.0);
  assert_int_equal(on.attempts, 2);
  on.validate();
  expect_error([] { parse("{arm_detour: {clearance: -0.01}}"); },
               "x.yaml: planner.arm_detour.clearance = -0.01: expected a number in [0, 0.5]");
  expect_error([] { parse("{arm_detour: {max_samples: 0}}"); },
               "x.yaml: planner.arm_detour.max_samples = 0: expected an integer in [1, 10000000]");
  expect_error([] { parse("{arm_detour: {speed_fraction: 1.5}}"); },
               "x.yaml: planner.arm_detour.speed_fraction = 1.5: expected a number in [0.01, 1]");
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
      "min_distance, field, eta, influence, shape)");
}

// Configured obstacles go through the live ones' bounds (planner.obstacle_bounds): out of them,
// an error naming the entry's key, its value and the bound; the box and the goal workspace need
// min below max.
void configured_obstacles_are_held_to_the_bounds(void**) {
  const auto with_obstacle = [](const std::string& obstacle, const std::string& planner) {
    return dmpfield::parse_planner_config(ConfigNode::parse(
        std::string(kDemo) + "obstacles: [" + obstacle + "]\nplanner: " + planner + "\n",
        "x.yaml"));
  };
  expect_error([&] { with_obstacle("{position: [0.5, 0, 0.5], radius: 2}", "{}"); },
               "x.yaml: obstacles[0].radius = 2: expected a radius of at most 1 m "
               "(planner.obstacle_bounds.max_radius)");
  expect_error(
      [&] { with_obstacle("{position: [5, 0, 0.5], radius: 0.1}", "{}"); },
      "x.yaml: obstacles[0].position = [5, 0, 0.5]: expected a centre inside the "
      "workspace box [-3, 3] x [-3, 3] x [-1, 3] m (planner.obstacle_bounds.workspace_min, "
      "workspace_max)");
  expect_error([&] { with_obstacle("{position: [0.5, 0, 0.5], velocity: [6, 8, 0]}", "{}"); },
               "x.yaml: obstacles[0].velocity = [6, 8, 0]: expected a speed of at most 5 m/s "
               "(|velocity| 10; planner.obstacle_bounds.max_speed)");
  // Wider bounds take them.
  const PlannerConfig wide =
      with_obstacle("{position: [0.5, 0, 0.5], radius: 2}", "{obstacle_bounds: {max_radius: 3}}");
  ASSERT_NEAR(wide.obstacles[0].radius, 2.0, 0.0);
  expect_error([] { parse("{goal_workspace: {min: [0, 0, 1], max: [1, 1, 1]}}"); },
               "x.yaml: planner.goal_workspace.max = [1, 1, 1]: expected each min entry below "
               "the max one (axis 2: 1 is not below 1)");
  expect_error([] { parse("{obstacle_bounds: {max_speed: -1}}"); },
               "x.yaml: planner.obstacle_bounds.max_speed = -1: expected a number > 0");
  expect_error([] { parse("{goal_workspace: {min: [0, 0]}}"); },
               "x.yaml: planner.goal_workspace.min = [0, 0]: expected a list of 3 numbers");
}

// dmp-planner exits with code 2 and one line naming planner.urdf, its value and what was expected
// for a URDF it cannot use (it exited with 1).
// A rhythmic DMP (issue 19) runs on the control point (pose or position mode): joint mode names
// dmp.type, an anchor of another size than 3 names dmp.anchor; planner.cycles is read.
void planner_takes_a_rhythmic_dmp_on_the_control_point(void**) {
  const auto rhythmic = [](const std::string& dmp, const std::string& planner) {
    return dmpfield::parse_planner_config(ConfigNode::parse(
        std::string(kDemo) + "dmp: " + dmp + "\nplanner: " + planner + "\n", "x.yaml"));
  };
  const PlannerConfig config = rhythmic("{type: rhythmic, period: 1}", "{cycles: 7}");
  assert_true(config.dmp.type == dmpfield::DmpType::kRhythmic);
  assert_int_equal(config.planner.cycles, 7);
  assert_int_equal(rhythmic("{type: rhythmic, period: 1}", "{}").planner.cycles, 0);
  expect_error([&] { rhythmic("{type: rhythmic, period: 1}", "{mode: joint}"); },
               "x.yaml: dmp.type = rhythmic: expected discrete in planner.mode joint (a rhythmic "
               "DMP runs in pose or position mode, on the control point)");
  expect_error([&] { rhythmic("{type: rhythmic, period: 1, anchor: [0.5, 0]}", "{}"); },
               "x.yaml: dmp.anchor = [0.5, 0]: expected 3 numbers (m, world frame: the control "
               "point's anchor)");
  expect_error([&] { rhythmic("{type: rhythmic, period: 1}", "{cycles: -1}"); },
               "x.yaml: planner.cycles = -1: expected an integer in [0, 1000000000]");
}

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
  // And for a configured obstacle out of the bounds.
  const std::string config = scratch.write(
      "o.yaml", std::string(kDemo) + "obstacles: [{position: [0.5, 0, 0.5], radius: 1.0e308}]\n");
  const dmpfield::test::Run run = dmpfield::test::run_program(
      scratch, dmpfield::test::environment("DMPFIELD_BIN") + "/dmp-planner",
      {"--config", config, "--lcm-url", "memq://"});
  assert_int_equal(run.code, 2);
  ASSERT_CONTAINS(dmpfield::test::last_line(run.err),
                  "dmp-planner: " + config +
                      ": obstacles[0].radius = 1.0e308: expected a radius of at most 1 m");
}

// dmp-planner exits with code 2 and one line naming the file, the key, the value and what was
// expected for bounds it cannot use (a negative max_radius, a box whose min is not below its max)
// and for a copy of config/iiwa_6dof_obstacle.yaml whose obstacle lies outside the bounds.
void planner_exits_2_for_bad_bounds(void**) {
  const dmpfield::test::ScratchDir scratch;
  const std::string experiment =
      dmpfield::test::read_text(dmpfield::test::repo_path("config/iiwa_6dof_obstacle.yaml"));
  const auto with = [&experiment](const std::string& from, const std::string& to) {
    std::string text = experiment;
    const std::size_t at = text.find(from);
    assert_true(at != std::string::npos);
    return text.replace(at, from.size(), to);
  };
  const std::string sphere = "{position: [-0.006, 0.234, 0.94], radius: 0.05,";
  const struct {
    std::string yaml;
    std::string message;
  } cases[] = {
      {with("planner:\n", "planner:\n  obstacle_bounds: {max_radius: -1}\n"),
       "planner.obstacle_bounds.max_radius = -1: expected a number > 0"},
      {with("planner:\n",
            "planner:\n  obstacle_bounds: {workspace_min: [0, 0, 2], workspace_max: [1, 1, 1]}\n"),
       "planner.obstacle_bounds.workspace_max = [1, 1, 1]: expected each workspace_min entry "
       "below the workspace_max one (axis 2: 2 is not below 1)"},
      {with("planner:\n", "planner:\n  goal_workspace: {min: [1, -1, 0], max: [0, 1, 1]}\n"),
       "planner.goal_workspace.max = [0, 1, 1]: expected each min entry below the max one (axis "
       "0: 1 is not below 0)"},
      {with(sphere, "{position: [-0.006, 0.234, 3.5], radius: 0.05,"),
       "obstacles[0].position = [-0.006, 0.234, 3.5]: expected a centre inside the workspace box "
       "[-3, 3] x [-3, 3] x [-1, 3] m (planner.obstacle_bounds.workspace_min, workspace_max)"},
      {with("planner:\n", "planner:\n  obstacle_bounds: {max_radius: 0.04}\n"),
       "obstacles[0].radius = 0.05: expected a radius of at most 0.04 m "
       "(planner.obstacle_bounds.max_radius)"},
  };
  for (const auto& c : cases) {
    const std::string config = scratch.write("b.yaml", c.yaml);
    const dmpfield::test::Run run = dmpfield::test::run_program(
        scratch, dmpfield::test::environment("DMPFIELD_BIN") + "/dmp-planner",
        {"--config", config, "--lcm-url", "memq://"});
    if (run.code != 2) std::fprintf(stderr, "exit %d, stderr: %s", run.code, run.err.c_str());
    assert_int_equal(run.code, 2);
    ASSERT_CONTAINS(run.err, "dmp-planner: " + config + ": " + c.message);
    assert_true(run.err.find('\n') == run.err.size() - 1);  // one line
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

DMPFIELD_TEST_MAIN(cmocka_unit_test(settle_time_is_read),
                   cmocka_unit_test(phase_stopping_is_read_and_validated),
                   cmocka_unit_test(arm_detour_is_read_and_validated),
                   cmocka_unit_test(key_file_is_a_path), cmocka_unit_test(protocol_is_read),
                   cmocka_unit_test(ranges_after_other_keys_and_top_level),
                   cmocka_unit_test(obstacle_defaults_reject_the_other_fields_keys),
                   cmocka_unit_test(configured_obstacles_are_held_to_the_bounds),
                   cmocka_unit_test(planner_takes_a_rhythmic_dmp_on_the_control_point),
                   cmocka_unit_test(planner_exits_2_for_a_bad_urdf),
                   cmocka_unit_test(planner_exits_2_for_bad_bounds),
                   cmocka_unit_test(planner_exits_2_for_a_bad_key_file))
