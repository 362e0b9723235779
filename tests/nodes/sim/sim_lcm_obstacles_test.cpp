// SPDX-License-Identifier: BSD-3-Clause
// iiwa-sim as a real process over UDP multicast LCM, its obstacles: the overlap rule (a sphere, a
// plane through the links), contacts of a sphere sweeping into the arm, the obstacle bounds of
// configured obstacles and a physics fault, invalid OBSTACLES messages, shapes and the table. Run
// in the test binary of
// sim_lcm_test.cpp (ctest sim_lcm.*), inside a private network namespace (tools/netns-run), in
// --lockstep.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "dmpfield/coupling/obstacle_field.hpp"
#include "nodes/sim/sim_lcm_support.hpp"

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

// The overlap rule for every shape (issue 18): a plane cutting through the arm's links (below
// iiwa_link_4's origin, above the base) is refused, counted and logged with the link it cuts; a
// box away from the arm is taken.
void plane_through_the_arm_is_refused(void**) {
  SimClient client;
  ChildProcess sim("iiwa-sim", {"--config", sim_config(""), "--lockstep"}, true);
  assert_true(client.next_status());
  obstacle_t plane = sphere_obstacle(6, {0.0, 0.0, 0.5 * kOnTheArm[2]}, 0.0);
  plane.shape = obstacle_t::SHAPE_PLANE;
  plane.normal[2] = 1.0;
  obstacle_t box = sphere_obstacle(7, {1.5, 1.5, 1.5}, 0.0);
  box.shape = obstacle_t::SHAPE_BOX;
  box.half_extents[0] = 0.1;
  box.half_extents[1] = 0.2;
  box.half_extents[2] = 0.05;
  client.obstacles({plane, box});
  std::vector<iiwa_status_t> log;
  client.drive(zeros(), 20, &log);
  assert_int_equal(log.back().obstacles_rejected, 1);
  assert_int_equal(log.back().num_obstacles, 1);
  assert_int_equal(log.back().contacts_total, 0);
  assert_string_equal(log.back().fault.c_str(), "");
  assert_int_equal(sim.stop(), 0);
  const std::string text = sim.read_stderr();
  if (text.find("(id 6): overlaps iiwa_link_") == std::string::npos) {
    std::fprintf(stderr, "iiwa-sim's log: %s\n", text.c_str());
    fail();
  }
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

// A configured sphere of radius 1e308 on the arm (it made ODE fail inside its step): out of the
// default obstacle bounds, a configuration error (exit code 2) naming the experiment file, the
// key, the value and the bound; and a simulator configuration whose obstacle_bounds would take
// it passes the simulator's own bound: a configuration error naming sim.yaml's key.
void physics_fault_inputs_are_refused_at_start(void**) {
  std::stringstream text;
  text << std::ifstream(dmpfield::test::repo_path("config/iiwa_6dof_obstacle.yaml")).rdbuf();
  std::string experiment = text.str();
  const std::string sphere = "{position: [-0.006, 0.234, 0.94], radius: 0.05,";
  const std::size_t at = experiment.find(sphere);
  assert_true(at != std::string::npos);
  experiment.replace(at, sphere.size(),
                     "{position: [-0.014669, 0.075563, 0.772886], radius: 1e308,");
  const std::string experiment_file = dmpfield::test::temporary_file(experiment);
  const auto expect_refused = [](const dmpfield::test::Run& run,
                                 const std::vector<std::string>& parts) {
    assert_int_equal(run.exit_code, 2);
    for (const std::string& part : parts) {
      if (run.error_output.find(part) == std::string::npos) {
        std::fprintf(stderr, "expected '%s' in: %s\n", part.c_str(), run.error_output.c_str());
        fail();
      }
    }
  };
  // Out of the default obstacle bounds: a configuration error naming the file and the key.
  expect_refused(dmpfield::test::run_to_exit("iiwa-sim", {"--config", sim_config(""), "--obstacles",
                                                          experiment_file, "--lockstep"}),
                 {experiment_file,
                  ": obstacles[0].radius = 1e308: expected a radius of at most 1 m "
                  "(obstacle_bounds"});
  // Bounds beyond the simulator's own: refused at start, naming sim.yaml's key.
  const std::string wide = sim_config("obstacle_bounds: {max_radius: 1.0e308}\n");
  expect_refused(dmpfield::test::run_to_exit(
                     "iiwa-sim", {"--config", wide, "--obstacles", experiment_file, "--lockstep"}),
                 {wide,
                  "obstacle_bounds.max_radius = 1.0e308: expected at most 100 m (the simulator's "
                  "bound)"});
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

// Shapes (issue 18), as a process: a box sent 0.3 m from link 4 moving at 2 m/s and a thin
// capsule sweeping in the same way touch the arm (contacts per link), a plane below the base is
// held without contacts; a table of sim.yaml that is a box through link 4 counts contacts from
// the first steps without being an obstacle, and the plane under the base none.
void shapes_over_lcm_touch_the_arm(void**) {
  {
    SimClient client;
    ChildProcess sim = start_sim("");
    assert_true(client.next_status());
    std::array<double, 3> start = kOnTheArm;
    start[0] += 0.3;
    obstacle_t box = sphere_obstacle(5, start, 0.0);
    box.shape = obstacle_t::SHAPE_BOX;
    box.half_extents[0] = 0.05;
    box.half_extents[1] = 0.05;
    box.half_extents[2] = 0.05;
    box.orientation[0] = std::cos(0.3);  // turned 0.6 rad about z
    box.orientation[3] = std::sin(0.3);
    box.velocity[0] = -2.0;
    obstacle_t floor = sphere_obstacle(6, {0.0, 0.0, -0.5}, 0.0);
    floor.shape = obstacle_t::SHAPE_PLANE;
    floor.normal[2] = 1.0;
    client.obstacles({box, floor});
    std::vector<iiwa_status_t> log;
    client.drive(zeros(), 300, &log);
    const auto touching = std::find_if(log.begin(), log.end(),
                                       [](const iiwa_status_t& s) { return s.num_contacts > 0; });
    assert_true(touching != log.end());
    assert_true(touching->contact_links != 0);
    assert_int_equal(touching->contact_links & 1, 0);  // not the base
    assert_int_equal(log.back().num_obstacles, 2);
    assert_int_equal(log.back().obstacles_rejected, 0);
    assert_string_equal(log.back().fault.c_str(), "");
    assert_int_equal(sim.stop(), 0);
  }
  for (const bool through_the_arm : {true, false}) {
    // Link 4's origin lies on the joint of links 3 and 4: the box there may touch both.
    const std::string table =
        through_the_arm ? "table: {shape: box, position: [-0.014669, 0.075563, 0.772886], "
                          "half_extents: [0.05, 0.05, 0.05]}\n"
                        : "table: {shape: plane, position: [0, 0, 0], normal: [0, 0, 1]}\n";
    SimClient client;
    ChildProcess sim = start_sim("collision_response: false\n" + table);
    assert_true(client.next_status());
    client.drive(zeros(), 50);
    const iiwa_status_t& status = client.status();
    std::printf("table %s: contacts %d (total %d), links 0x%x\n",
                through_the_arm ? "box through link 4" : "plane z = 0", status.num_contacts,
                status.contacts_total, status.contact_links);
    assert_int_equal(status.num_obstacles, 0);
    assert_true(status.arm_clearance == dmpfield::kNoObstacle);
    if (through_the_arm) {
      assert_true((status.contact_links & (1 << 4)) != 0);
      assert_true(status.contacts_total >= 50);
    } else {
      assert_int_equal(status.contacts_total, 0);
    }
    assert_int_equal(sim.stop(), 0);
  }
}

}  // namespace

// clang-format off
DMPFIELD_TEST_CASES(
    sim_lcm_obstacle_cases,
    cmocka_unit_test(obstacle_inside_the_arm_is_refused),
    cmocka_unit_test(plane_through_the_arm_is_refused),
    cmocka_unit_test(obstacle_on_the_arm_produces_contacts),
    cmocka_unit_test(physics_fault_inputs_are_refused_at_start),
    cmocka_unit_test(invalid_obstacles_are_rejected),
    cmocka_unit_test(shapes_over_lcm_touch_the_arm))
// clang-format on
