// The `planner` section: every key config/README.md documents is accepted (and none that it does
// not), obstacle_defaults follows the same key rule as the obstacles[] entries, and configured
// obstacles are held to planner.obstacle_bounds.
#include <algorithm>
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

// The keys of the table under "## `planner`" in config/README.md, in their order.
std::vector<std::string> documented_planner_keys() {
  std::istringstream readme(
      dmpfield::test::read_text(dmpfield::test::repo_path("config/README.md")));
  std::vector<std::string> keys;
  std::string line;
  bool in_section = false;
  while (std::getline(readme, line)) {
    if (line.rfind("## ", 0) == 0) in_section = line.rfind("## `planner`", 0) == 0;
    if (in_section && line.rfind("| `", 0) == 0) {
      keys.push_back(line.substr(3, line.find('`', 3) - 3));
    }
  }
  return keys;
}

void every_documented_key_is_accepted(void**) {
  const std::vector<std::string> documented = documented_planner_keys();
  assert_true(documented.size() >= 20);
  // A valid value for every key the README documents (add one here with each new key).
  const std::map<std::string, std::string> valid = {
      {"mode", "pose"},
      {"start", "measured"},
      {"rate", "500"},
      {"urdf", dmpfield::test::repo_path("config/robots/iiwa14.urdf")},
      {"base_link", "iiwa_link_0"},
      {"frame", "iiwa_link_7"},
      {"tool_offset", "[0, 0, 0.1]"},
      {"kp", "[50, 50, 50, 40, 40, 40]"},
      {"kp_joint", "5"},
      {"damping", "0.05"},
      {"null_space_gain", "0.5"},
      {"velocity_limit_fraction", "0.9"},
      {"joint_limit_margin", "0.02"},
      {"start_configuration", "[0, 0.5, 0, -1.2, 0, 0.8, 0]"},
      {"approach_speed_fraction", "0.3"},
      {"approach_tolerance", "0.003"},
      {"goal_tolerance_position", "0.004"},
      {"goal_tolerance_orientation", "0.02"},
      {"rest_tolerance", "0.02"},
      {"settle_time", "0.25"},
      {"timeout", "30"},
      {"clearance_radius", "0.01"},
      {"obstacle_defaults", "{field: static, eta: 2, influence: 0.3, min_distance: 0.01}"},
      {"protocol", "drake"},
      {"arm_avoidance", "{enabled: false, safety_distance: 0.02, influence_distance: 0.1}"},
      {"status_timeout", "0.1"},
      {"reentry_distance", "0.2"},
      {"obstacle_bounds",
       "{max_radius: 0.5, workspace_min: [-1, -1, 0], workspace_max: [1, 1, 2], max_speed: 1}"},
      {"goal_workspace", "{min: [-1, -1, 0.2], max: [1, 1, 1.5]}"},
  };
  std::string planner = "\n";
  for (const std::string& key : documented) {
    const auto value = valid.find(key);
    if (value == valid.end()) {
      std::fprintf(stderr, "config/README.md documents planner.%s: give it a valid value here\n",
                   key.c_str());
      fail();
    }
    planner += "  " + key + ": " + value->second + "\n";
  }
  const PlannerConfig config = parse(planner);
  ASSERT_NEAR(config.planner.settle_time, 0.25, 0.0);
  ASSERT_NEAR(config.planner.rate, 500.0, 0.0);
  ASSERT_NEAR(config.planner.obstacle_defaults.eta, 2.0, 0.0);
  ASSERT_NEAR(config.planner.status_timeout, 0.1, 0.0);
  ASSERT_NEAR(config.planner.reentry_distance, 0.2, 0.0);
  assert_true(config.planner.start == dmpfield::StartMode::kMeasured);
  assert_string_equal(config.planner.frame.c_str(), "iiwa_link_7");
  assert_true(config.planner.protocol == dmpfield::RobotProtocol::kDrake);
  ASSERT_NEAR(config.planner.obstacle_bounds.max_radius, 0.5, 0.0);
  ASSERT_NEAR(config.planner.obstacle_bounds.workspace.max.z(), 2.0, 0.0);
  ASSERT_NEAR(config.planner.obstacle_bounds.max_speed, 1.0, 0.0);
  ASSERT_NEAR(config.planner.goal_workspace.min.z(), 0.2, 0.0);
  // And the section accepts no key that the README does not document.
  std::vector<std::string> accepted = dmpfield::planner_keys();
  std::vector<std::string> sorted_documented = documented;
  std::sort(accepted.begin(), accepted.end());
  std::sort(sorted_documented.begin(), sorted_documented.end());
  assert_true(accepted == sorted_documented);
}

void settle_time_is_read(void**) {
  ASSERT_NEAR(parse("{settle_time: 1.5}").planner.settle_time, 1.5, 0.0);
  expect_error([] { parse("{settle_time: -1}"); },
               "x.yaml: planner.settle_time = -1: expected a number >= 0");
}

void protocol_is_read(void**) {
  assert_true(parse("{}").planner.protocol == dmpfield::RobotProtocol::kDmpfield);
  assert_true(parse("{protocol: dmpfield}").planner.protocol == dmpfield::RobotProtocol::kDmpfield);
  assert_true(parse("{protocol: drake}").planner.protocol == dmpfield::RobotProtocol::kDrake);
  expect_error([] { parse("{protocol: ros}"); },
               "x.yaml: planner.protocol = ros: expected one of: dmpfield, drake");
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

}  // namespace

DMPFIELD_TEST_MAIN(cmocka_unit_test(every_documented_key_is_accepted),
                   cmocka_unit_test(settle_time_is_read), cmocka_unit_test(protocol_is_read),
                   cmocka_unit_test(obstacle_defaults_reject_the_other_fields_keys),
                   cmocka_unit_test(configured_obstacles_are_held_to_the_bounds),
                   cmocka_unit_test(planner_exits_2_for_a_bad_urdf))
