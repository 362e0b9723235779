// SPDX-License-Identifier: BSD-3-Clause
// iiwa-sim as a real process over UDP multicast LCM, its obstacles: the overlap rule, contacts
// of a sphere sweeping into the arm, the obstacle bounds of configured obstacles and a physics
// fault, invalid OBSTACLES messages. Run in the test binary of sim_lcm_test.cpp (ctest
// sim_lcm.*), inside a private network namespace (tools/netns-run), in --lockstep.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "nodes/sim_lcm_support.hpp"

namespace {

using dmpfield::iiwa_status_t;
using dmpfield::obstacle_t;
using dmpfield::test::ChildProcess;
using dmpfield::test::kJoints;
using dmpfield::test::kOnTheArm;
using dmpfield::test::sim_config;
using dmpfield::test::SimClient;
using dmpfield::test::sphere_obstacle;
using dmpfield::test::start_sim;
using dmpfield::test::zeros;

// The overlap rule: an obstacle that would start inside the arm is refused and counted.
void obstacle_inside_the_arm_is_refused(void**) {
  SimClient client;
  ChildProcess sim = start_sim("");
  assert_true(client.next_status());
  client.obstacles({sphere_obstacle(5, kOnTheArm, 0.1)});
  std::vector<iiwa_status_t> log;
  client.drive(zeros(), 20, &log);
  assert_int_equal(log.back().obstacles_rejected, 1);
  assert_int_equal(log.back().num_obstacles, 0);
  assert_int_equal(log.back().contacts_total, 0);
  assert_string_equal(log.back().fault.c_str(), "");
  assert_int_equal(sim.stop(), 0);
}

// A sphere sent 0.3 m from the arm moving at 2 m/s sweeps into it: contacts, reported per link.
void obstacle_on_the_arm_produces_contacts(void**) {
  SimClient client;  // every status is checked against the limits: the push is bounded
  ChildProcess sim = start_sim("");
  assert_true(client.next_status());
  std::array<double, 3> start = kOnTheArm;
  start[0] += 0.3;
  obstacle_t moving = sphere_obstacle(5, start, 0.1);
  moving.velocity[0] = -2.0;
  client.obstacles({moving});
  std::vector<iiwa_status_t> log;
  client.drive(zeros(), 300, &log);
  const auto touching = std::find_if(log.begin(), log.end(),
                                     [](const iiwa_status_t& s) { return s.num_contacts > 0; });
  assert_true(touching != log.end());
  assert_true(touching->contact_links != 0);
  assert_int_equal(log.back().num_obstacles, 1);
  assert_true(log.back().contacts_total >= 20);
  obstacle_t removal{};
  removal.id = 5;
  removal.action = obstacle_t::REMOVE;
  client.obstacles({removal});
  client.drive(zeros(), 2);
  assert_int_equal(client.status().num_obstacles, 0);
  assert_int_equal(client.status().num_contacts, 0);
  assert_int_equal(client.status().contact_links, 0);
  assert_int_equal(client.status().obstacles_rejected, 0);
  assert_int_equal(sim.stop(), 0);
}

// A configured sphere of radius 1e308 on the arm: out of the default obstacle bounds, a
// configuration error (exit code 2) naming the experiment file, the key, the value and the bound.
// With a simulator configured to take it (obstacle_bounds.max_radius 1e308) ODE fails inside the
// process: iiwa-sim does not abort, it holds the arm at its last good pose, reports the fault in
// every later status, and stops cleanly.
void physics_fault_holds_the_arm_and_is_reported(void**) {
  std::stringstream text;
  text << std::ifstream(dmpfield::test::repo_path("config/iiwa_6dof_obstacle.yaml")).rdbuf();
  std::string experiment = text.str();
  const std::string sphere = "{position: [-0.006, 0.234, 0.94], radius: 0.05,";
  const std::size_t at = experiment.find(sphere);
  assert_true(at != std::string::npos);
  experiment.replace(at, sphere.size(),
                     "{position: [-0.014669, 0.075563, 0.772886], radius: 1e308,");
  const std::string experiment_file = dmpfield::test::temporary_file(experiment);
  // Out of the default obstacle bounds: a configuration error naming the file and the key.
  const dmpfield::test::Run refused = dmpfield::test::run_to_exit(
      "iiwa-sim", {"--config", sim_config(""), "--obstacles", experiment_file, "--lockstep"});
  assert_int_equal(refused.exit_code, 2);
  for (const char* part : {experiment_file.c_str(),
                           ": obstacles[0].radius = 1e308: expected a "
                           "radius of at most 1 m (obstacle_bounds"}) {
    if (refused.error_output.find(part) == std::string::npos) {
      std::fprintf(stderr, "expected '%s' in: %s\n", part, refused.error_output.c_str());
      fail();
    }
  }
  // A simulator configured to take it: ODE fails inside its step, the process does not abort.
  SimClient client;
  ChildProcess sim("iiwa-sim",
                   {"--config", sim_config("obstacle_bounds: {max_radius: 1.0e308}\n"),
                    "--obstacles", experiment_file, "--lockstep"},
                   false);
  assert_true(client.next_status());
  std::vector<iiwa_status_t> log;
  client.drive(zeros(), 50, &log);
  assert_non_null(std::strstr(log.back().fault.c_str(), "ODE"));
  std::vector<double> v = zeros();
  v[0] = 0.5;
  client.drive(v, 50, &log);  // ignored: the arm is held
  const iiwa_status_t& last = log.back();
  assert_non_null(std::strstr(last.fault.c_str(), "arm held"));
  for (int j = 0; j < kJoints; ++j) {
    ASSERT_NEAR(last.joint_position_measured[j], log.front().joint_position_measured[j], 1e-3);
    ASSERT_NEAR(last.joint_velocity_estimated[j], 0.0, 1e-9);
  }
  assert_int_equal(sim.stop(), 0);
}

void invalid_obstacles_are_rejected(void**) {
  SimClient client;
  ChildProcess sim = start_sim("");
  assert_true(client.next_status());
  const std::array<double, 3> far = {2.0, 2.0, 2.0};
  const std::array<double, 3> nan_position = {std::nan(""), 0.0, 1.0};
  obstacle_t negative = sphere_obstacle(2, far, -0.1);
  obstacle_t bad_action = sphere_obstacle(3, far, 0.1);
  bad_action.action = 9;
  client.obstacles(
      {sphere_obstacle(1, nan_position, 0.1), negative, bad_action, sphere_obstacle(4, far, 0.1)});
  client.drive(zeros(), 2);
  assert_int_equal(client.status().obstacles_rejected, 3);
  assert_int_equal(client.status().num_obstacles, 1);
  assert_int_equal(client.status().num_contacts, 0);
  assert_int_equal(sim.stop(), 0);
}

}  // namespace

// clang-format off
DMPFIELD_TEST_CASES(
    sim_lcm_obstacle_cases,
    cmocka_unit_test(obstacle_inside_the_arm_is_refused),
    cmocka_unit_test(obstacle_on_the_arm_produces_contacts),
    cmocka_unit_test(physics_fault_holds_the_arm_and_is_reported),
    cmocka_unit_test(invalid_obstacles_are_rejected))
// clang-format on
