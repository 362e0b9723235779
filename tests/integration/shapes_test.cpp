// SPDX-License-Identifier: BSD-3-Clause
// Obstacles of real shape with the real processes (issue 18): dmp-planner, iiwa-sim and
// dmp-monitor through tools/launch --lockstep over LCM multicast in a private network namespace
// (ctest runs the binary under tools/netns-run). Lockstep: every run is the same, tick for tick,
// whatever the machine's load.
// - iiwa_elbow_box.yaml: a 10 cm cube moving at 0.1 m/s straight at the elbow. Off (the whole-arm
//   avoidance disabled): contacts; on: none, every link at least the safety distance minus 5 mm
//   from the cube, the goal reached;
// - iiwa_crossing_capsule.yaml: a capsule (a forearm, 40 cm long, reaching along its axis) crossing
//   the arm's workspace at 0.2 m/s; off: contacts; on: none, every link at least the safety
//   distance minus 5 mm from it, and the goal reached after it has passed;
// - iiwa_workcell.yaml: the iiwa on its table, a shelf of four boxes and a box on the table in the
//   straight line's way; the gripper goes from above the table into the shelf, between its
//   boards. On (arm avoidance and the flange's fields): the goal with no contact, every link at
//   least the safety distance minus 5 mm from every shape; off (both disabled:
//   arm_avoidance.enabled false, every obstacle's field a static one of gain 0): contacts.
// - a plane sent with `obstacle-send --shape plane` whose half-space holds the arm's lower links
//   (z < 0.6 m): refused by both nodes by the overlap rule (counted once each, the link named in
//   both logs), no contact, the goal reached (integration_hostile's
//   plane_through_the_arm_is_refused_by_both sends its plane over LCM from the test itself).
#include <sstream>
#include <string>
#include <vector>

#include "integration/integration_support.hpp"
#include "lcm_test_support.hpp"
#include "process.hpp"
#include "test_support.hpp"

namespace {

using dmpfield::test::ChildProcess;
using dmpfield::test::LaunchResult;
using dmpfield::test::LcmTestBus;
using dmpfield::test::repo_path;

constexpr double kSafetyDistance = 0.03;  // m, planner.arm_avoidance's default
constexpr double kTau = 10.0;             // s, the DMP's duration in every file here

using dmpfield::test::avoidance_off;

// config/<name> with the whole-arm avoidance and the flange's fields off: in every obstacle entry
// ("  - {...}" lines) the text from `field:` to the entry's closing brace replaced by a static
// potential of gain 0 (tools/demo's sed does the same). No std::regex: GCC 12 warns inside it
// under the sanitizers' -O1 (-Werror).
std::string avoidance_and_field_off(const std::string& name) {
  std::istringstream lines(dmpfield::test::read_text(avoidance_off(name)));
  std::string off;
  int replaced = 0;
  for (std::string line; std::getline(lines, line);) {
    const std::size_t field = line.find("field: ");
    const std::size_t brace = line.rfind('}');
    if (line.rfind("  - {", 0) == 0 && field != std::string::npos && brace != std::string::npos &&
        field < brace) {
      line.replace(field, brace - field, "field: static, eta: 0, influence: 0.05");
      ++replaced;
    }
    off += line + "\n";
  }
  assert_true(replaced > 0);
  return dmpfield::test::write_temp("field_off_" + name, off);
}

LaunchResult lockstep(const std::string& config) {
  return dmpfield::test::launch(config, {"--lockstep"});
}

void expect_avoided(const LaunchResult& run, double min_clearance) {
  dmpfield::test::expect_arm_avoided(run, min_clearance, kTau);
}

void expect_hit(const LaunchResult& run) { dmpfield::test::expect_arm_hit(run); }

void elbow_box_is_avoided(void**) {
  expect_avoided(lockstep(repo_path("config/iiwa_elbow_box.yaml")), kSafetyDistance - 5e-3);
}

void elbow_box_hits_without_arm_avoidance(void**) {
  expect_hit(lockstep(avoidance_off("iiwa_elbow_box.yaml")));
}

void crossing_capsule_is_avoided(void**) {
  expect_avoided(lockstep(repo_path("config/iiwa_crossing_capsule.yaml")), kSafetyDistance - 5e-3);
}

void crossing_capsule_hits_without_arm_avoidance(void**) {
  expect_hit(lockstep(avoidance_off("iiwa_crossing_capsule.yaml")));
}

void workcell_reaches_its_goal_without_contact(void**) {
  expect_avoided(lockstep(repo_path("config/iiwa_workcell.yaml")), kSafetyDistance - 5e-3);
}

void workcell_hits_without_avoidance(void**) {
  expect_hit(lockstep(avoidance_and_field_off("iiwa_workcell.yaml")));
}

// The plane z = 0.6 m, its half-space below (links 1-3 are in it at every pose of the motion),
// sent once by obstacle-send 2 s into iiwa_6dof_obstacle.yaml's DMP.
void plane_sent_through_the_arm_is_refused_by_both(void**) {
  LcmTestBus bus;
  dmpfield::test::Script run =
      dmpfield::test::start_launch(dmpfield::test::attack_config(), {"--lockstep"});
  bus.wait_running(dmpfield::test::kAttackAt);
  const int configured = bus.status().num_obstacles;
  ChildProcess send("obstacle-send",
                    {"--id", "8", "--shape", "plane", "--position", "0,0,0.6", "--normal", "0,0,1",
                     "--lifetime", "0.3"},
                    false);
  assert_int_equal(send.wait(20.0), 0);
  assert_true(bus.wait_until(
      [&bus] { return bus.status().obstacles_rejected == 1 && bus.state().messages_rejected == 1; },
      10.0));
  assert_int_equal(bus.status().num_obstacles, configured);
  assert_int_equal(bus.state().num_obstacles, configured);
  const std::string overlaps = "(id 8): overlaps iiwa_link_";
  const std::string run_dir = dmpfield::test::last_run_dir();
  assert_true(
      bus.wait_until(dmpfield::test::file_contains(run_dir + "/dmp-planner.log", overlaps), 10.0));
  assert_true(
      bus.wait_until(dmpfield::test::file_contains(run_dir + "/iiwa-sim.log", overlaps), 10.0));
  const LaunchResult result = dmpfield::test::finish_launch(run);
  dmpfield::test::expect_goal_without_contact(result);
  assert_int_equal(static_cast<long long>(result.summary.number("obstacles_rejected")), 1);
  assert_int_equal(static_cast<long long>(result.summary.number("messages_rejected")), 1);
}

}  // namespace

// clang-format off
DMPFIELD_TEST_MAIN(
    cmocka_unit_test(elbow_box_is_avoided),
    cmocka_unit_test(elbow_box_hits_without_arm_avoidance),
    cmocka_unit_test(crossing_capsule_is_avoided),
    cmocka_unit_test(crossing_capsule_hits_without_arm_avoidance),
    cmocka_unit_test(workcell_reaches_its_goal_without_contact),
    cmocka_unit_test(workcell_hits_without_avoidance),
    cmocka_unit_test(plane_sent_through_the_arm_is_refused_by_both))
// clang-format on
