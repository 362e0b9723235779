// SPDX-License-Identifier: BSD-3-Clause
// Hostile obstacles against the real closed loop (tools/launch, dmp-planner, iiwa-sim, dmp-monitor
// in lockstep, over LCM multicast in a private network namespace), config/iiwa_6dof_obstacle.yaml.
// The test publishes the attacks on the same bus at 2 s of DMP time (issue 11's table):
// - a sphere of r 5 cm placed on the flange: both nodes refuse it by the overlap rule (counted,
//   logged with the link), so they agree on the obstacles they hold; the arm's limits hold in
//   every status, the run reaches the goal, no contact;
// - spheres of radius 1e308 and 100 m: refused by both nodes (counted), no contact, the goal is
//   reached;
// - a plane cutting through the arm's links (half-way up to the flange, its half-space below),
//   sent with obstacle-send --shape plane: refused by both nodes by the overlap rule, logged with
//   the link, no contact, the goal is reached (issue 18);
// - 10 000 obstacles in one message of about 2.15 MB (215 bytes an entry): the tables fill, the
//   rest is refused and counted to the entry by both nodes (no datagram lost: the 4 MiB receive
//   buffer), a later legitimate obstacle-send --id 1 is refused by both and that refusal is
//   logged (the first of its kind from its sender), and accepted once the flood is removed.
// finish_launch checks the arm's position and velocity limits over every status of each run.
#include <array>
#include <cstdio>
#include <string>
#include <vector>

#include "dmpfield/coupling/obstacle_set.hpp"
#include "dmpfield/kinematics/chain_data.hpp"
#include "dmpfield/kinematics/forward_kinematics.hpp"
#include "dmpfield/kinematics/serial_chain.hpp"
#include "integration/integration_support.hpp"
#include "lcm_test_support.hpp"
#include "test_support.hpp"

namespace {

using dmpfield::obstacle_t;
using dmpfield::planner_state_t;
using dmpfield::test::attack_config;
using dmpfield::test::expect_goal_without_contact;
using dmpfield::test::kAttackAt;
using dmpfield::test::LaunchResult;
using dmpfield::test::LcmTestBus;
using dmpfield::test::occurrences;
using dmpfield::test::repo_path;
using dmpfield::test::Script;
using dmpfield::test::sphere_obstacle;

// The flange's position (m, world) at the latest status.
std::array<double, 3> flange_position(const LcmTestBus& bus) {
  static const dmpfield::SerialChain chain = dmpfield::SerialChain::from_urdf_file(
      repo_path("config/robots/iiwa14.urdf"), "iiwa_link_0", "iiwa_link_ee");
  dmpfield::ChainData data(chain);
  Eigen::VectorXd q(chain.num_joints());
  for (int j = 0; j < chain.num_joints(); ++j) q(j) = bus.status().joint_position_measured[j];
  dmpfield::forward_kinematics(chain, data, q);
  const Eigen::Vector3d p = dmpfield::frame_pose(data, chain.tip_frame()).translation();
  return {p.x(), p.y(), p.z()};
}

void obstacle_on_the_flange_is_refused_by_both(void**) {
  LcmTestBus bus;
  dmpfield::test::Script run = dmpfield::test::start_launch(attack_config(), {"--lockstep"});
  bus.wait_running(kAttackAt);
  const int configured = bus.status().num_obstacles;
  obstacle_t on_flange = sphere_obstacle(9, flange_position(bus), 0.05);
  on_flange.lifetime = 0.3;
  bus.obstacles({on_flange});
  assert_true(bus.wait_until(
      [&bus] { return bus.status().obstacles_rejected == 1 && bus.state().messages_rejected == 1; },
      10.0));
  assert_int_equal(bus.status().num_obstacles, configured);
  assert_int_equal(bus.state().num_obstacles, configured);
  assert_int_equal(bus.status().num_contacts, 0);
  assert_string_equal(bus.status().fault.c_str(), "");
  const std::string overlaps = "(id 9): overlaps iiwa_link_";
  const std::string run_dir = dmpfield::test::last_run_dir();
  assert_true(
      bus.wait_until(dmpfield::test::file_contains(run_dir + "/dmp-planner.log", overlaps), 10.0));
  assert_true(
      bus.wait_until(dmpfield::test::file_contains(run_dir + "/iiwa-sim.log", overlaps), 10.0));

  const LaunchResult result = dmpfield::test::finish_launch(run);
  expect_goal_without_contact(result);
  assert_int_equal(static_cast<long long>(result.summary.number("obstacles_rejected")), 1);
  assert_int_equal(static_cast<long long>(result.summary.number("messages_rejected")), 1);
}

void plane_through_the_arm_is_refused_by_both(void**) {
  LcmTestBus bus;
  dmpfield::test::Script run = dmpfield::test::start_launch(attack_config(), {"--lockstep"});
  bus.wait_running(kAttackAt);
  const int configured = bus.status().num_obstacles;
  // Sent by obstacle-send, as a user would: the table top raised half-way up to the flange.
  char position[64];
  std::snprintf(position, sizeof(position), "0,0,%.4f", 0.5 * flange_position(bus)[2]);
  Script send(dmpfield::test::bin_path("obstacle-send"),
              {"--id", "8", "--shape", "plane", "--position", position, "--normal", "0,0,1"});
  assert_int_equal(send.wait(30.0), 0);
  assert_true(bus.wait_until(
      [&bus] { return bus.status().obstacles_rejected == 1 && bus.state().messages_rejected == 1; },
      10.0));
  assert_int_equal(bus.status().num_obstacles, configured);
  assert_int_equal(bus.state().num_obstacles, configured);
  assert_int_equal(bus.status().num_contacts, 0);
  const std::string overlaps = "(id 8): overlaps iiwa_link_";
  const std::string run_dir = dmpfield::test::last_run_dir();
  assert_true(
      bus.wait_until(dmpfield::test::file_contains(run_dir + "/dmp-planner.log", overlaps), 10.0));
  assert_true(
      bus.wait_until(dmpfield::test::file_contains(run_dir + "/iiwa-sim.log", overlaps), 10.0));

  const LaunchResult result = dmpfield::test::finish_launch(run);
  expect_goal_without_contact(result);
  assert_int_equal(static_cast<long long>(result.summary.number("obstacles_rejected")), 1);
  assert_int_equal(static_cast<long long>(result.summary.number("messages_rejected")), 1);
}

void absurd_radii_are_refused_by_both(void**) {
  LcmTestBus bus;
  dmpfield::test::Script run = dmpfield::test::start_launch(attack_config(), {"--lockstep"});
  bus.wait_running(kAttackAt);
  const int configured = bus.status().num_obstacles;
  bus.obstacles({sphere_obstacle(1, {0.5, 0.5, 0.5}, 1e308)});
  bus.obstacles({sphere_obstacle(2, {0.5, 0.5, 0.5}, 100.0)});
  assert_true(bus.wait_until(
      [&bus] { return bus.status().obstacles_rejected == 2 && bus.state().messages_rejected == 2; },
      10.0));
  assert_int_equal(bus.status().num_obstacles, configured);
  assert_int_equal(bus.status().num_contacts, 0);
  assert_true(bus.state().state == planner_state_t::RUNNING);

  const LaunchResult result = dmpfield::test::finish_launch(run);
  expect_goal_without_contact(result);
  assert_int_equal(static_cast<long long>(result.summary.number("obstacles_rejected")), 2);
  assert_int_equal(static_cast<long long>(result.summary.number("messages_rejected")), 2);
}

// obstacle-send as another sender: a static-field sphere of 1 cm far from the arm (no field on
// its path), id 1; waits for it to exit 0.
void send_legitimate_obstacle() {
  Script send(dmpfield::test::bin_path("obstacle-send"),
              {"--id", "1", "--position", "2.5,-2.5,2.5", "--radius", "0.01", "--field", "static",
               "--eta", "1", "--influence", "0.1"});
  assert_int_equal(send.wait(30.0), 0);
}

void obstacle_flood_fills_the_tables_and_later_refusals_are_logged(void**) {
  constexpr int kFlood = 10000;
  LcmTestBus bus;
  Script run = dmpfield::test::start_launch(attack_config(), {"--lockstep"});
  const std::string planner_log = dmpfield::test::last_run_dir() + "/dmp-planner.log";
  const std::string sim_log = dmpfield::test::last_run_dir() + "/iiwa-sim.log";
  bus.wait_running(kAttackAt);
  const int configured = bus.status().num_obstacles;
  const int taken = dmpfield::ObstacleSet::kCapacity - configured;
  // Ids 100 .. 10 099 on a grid 2 to 3 m from the base, static fields of 0.1 m influence: the
  // spheres take the tables' slots without acting on the arm.
  std::vector<obstacle_t> flood;
  for (int k = 0; k < kFlood; ++k) {
    obstacle_t o = sphere_obstacle(
        100 + k, {2.0 + 0.04 * (k % 20), -2.0 + 0.04 * ((k / 20) % 100), 2.0 + 0.15 * (k / 2000)},
        0.01);
    o.field = obstacle_t::FIELD_STATIC;
    o.eta = 1.0;
    o.influence = 0.1;
    flood.push_back(o);
  }
  bus.obstacles(flood);
  const long long refused = kFlood - taken;
  // The counts and the tables are read from the latest IIWA_STATUS and PLANNER_STATE, which may
  // report the refusals one message before the table they filled: wait for both.
  const bool counted = bus.wait_until(
      [&] {
        return bus.status().obstacles_rejected == refused &&
               bus.state().messages_rejected == refused &&
               bus.status().num_obstacles == dmpfield::ObstacleSet::kCapacity &&
               bus.state().num_obstacles == dmpfield::ObstacleSet::kCapacity;
      },
      30.0);
  std::fprintf(stderr,
               "flood of %d: %d to take, refused: simulator %d, planner %lld (expected %lld); "
               "tables: simulator %d, planner %d (expected %d)\n",
               kFlood, taken, bus.status().obstacles_rejected,
               static_cast<long long>(bus.state().messages_rejected), refused,
               bus.status().num_obstacles, bus.state().num_obstacles,
               dmpfield::ObstacleSet::kCapacity);
  assert_true(counted);
  assert_int_equal(bus.status().num_obstacles, dmpfield::ObstacleSet::kCapacity);
  assert_int_equal(bus.state().num_obstacles, dmpfield::ObstacleSet::kCapacity);

  // A legitimate sender while the tables are full: refused by both, and logged although the
  // flood's refusals of the same kind are far past the first ones.
  send_legitimate_obstacle();
  assert_true(bus.wait_until(
      [&] {
        return bus.status().obstacles_rejected == refused + 1 &&
               bus.state().messages_rejected == refused + 1;
      },
      10.0));
  assert_true(
      bus.wait_until(dmpfield::test::file_contains(planner_log, "(id 1): no free slot"), 10.0));
  assert_true(bus.wait_until(dmpfield::test::file_contains(sim_log, "(id 1): no free slot"), 10.0));
  // The flood itself was logged a few times, not 9937 times.
  const int planner_lines = occurrences(planner_log, "no free slot");
  const int sim_lines = occurrences(sim_log, "no free slot");
  std::fprintf(stderr, "'no free slot' lines: planner %d, simulator %d\n", planner_lines,
               sim_lines);
  assert_in_range(planner_lines, 2, 40);
  assert_in_range(sim_lines, 2, 40);

  // The flood's sender removes its own obstacles: the legitimate one is then taken by both.
  obstacle_t remove_all{};
  remove_all.action = obstacle_t::REMOVE_ALL;
  bus.obstacles({remove_all});
  assert_true(bus.wait_until(
      [&] {
        return bus.status().num_obstacles == configured && bus.state().num_obstacles == configured;
      },
      10.0));
  send_legitimate_obstacle();
  assert_true(bus.wait_until(
      [&] {
        return bus.status().num_obstacles == configured + 1 &&
               bus.state().num_obstacles == configured + 1;
      },
      10.0));
  assert_int_equal(bus.status().obstacles_rejected, refused + 1);
  assert_int_equal(bus.status().num_contacts, 0);
  assert_true(bus.state().state == planner_state_t::RUNNING);

  // The periodic summaries name the exact count of each kind.
  const std::string count = std::to_string(refused + 1) + " no free slot";
  assert_true(bus.wait_until(dmpfield::test::file_contains(planner_log, count), 60.0));
  assert_true(bus.wait_until(dmpfield::test::file_contains(sim_log, count), 60.0));

  const LaunchResult result = dmpfield::test::finish_launch(run);
  expect_goal_without_contact(result);
  assert_int_equal(static_cast<long long>(result.summary.number("obstacles_rejected")),
                   refused + 1);
}

}  // namespace

// Stalls and blocked goals (tests/integration/stall_test.cpp, linked into this binary).
namespace dmpfield::test::stall {
void head_on_static_sphere_stalls_then_expires_and_the_goal_is_reached(void**);
void head_on_dynamic_sphere_stalls_or_the_goal_is_reached(void**);
void head_on_modulation_sphere_is_passed_to_the_goal(void**);
void sphere_on_the_goal_is_reported_at_once_and_its_removal_frees_it(void**);
void goal_sent_into_a_sphere_is_reported_at_once_and_a_free_goal_frees_it(void**);
}  // namespace dmpfield::test::stall
using namespace dmpfield::test::stall;

// clang-format off
DMPFIELD_TEST_MAIN(
    cmocka_unit_test(obstacle_on_the_flange_is_refused_by_both),
    cmocka_unit_test(plane_through_the_arm_is_refused_by_both),
    cmocka_unit_test(absurd_radii_are_refused_by_both),
    cmocka_unit_test(obstacle_flood_fills_the_tables_and_later_refusals_are_logged),
    cmocka_unit_test(head_on_static_sphere_stalls_then_expires_and_the_goal_is_reached),
    cmocka_unit_test(head_on_dynamic_sphere_stalls_or_the_goal_is_reached),
    cmocka_unit_test(head_on_modulation_sphere_is_passed_to_the_goal),
    cmocka_unit_test(sphere_on_the_goal_is_reported_at_once_and_its_removal_frees_it),
    cmocka_unit_test(goal_sent_into_a_sphere_is_reported_at_once_and_a_free_goal_frees_it))
// clang-format on
