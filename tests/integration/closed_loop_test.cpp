// SPDX-License-Identifier: BSD-3-Clause
// The closed loop under disturbances, with real processes over LCM multicast in a private network
// namespace (ctest runs the binary under tools/netns-run). The test listens on the same bus to
// act at the right moment of a run:
// - an obstacle sent live with obstacle-send deflects the arm (positive clearance, no contact),
//   while the same run with the planner's coupling gain lambda = 0 runs the arm into it;
// - the planner killed mid-motion: the simulator's watchdog stops the arm within 60 ms of sim
//   time after the last command;
// - invalid commands and obstacles sent during a run are rejected (counted) and change nothing:
//   the lockstep run ends with exactly the goal error of an undisturbed run.
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "integration/integration_support.hpp"
#include "lcm_test_support.hpp"
#include "process.hpp"
#include "test_support.hpp"

namespace {

using dmpfield::iiwa_status_t;
using dmpfield::planner_state_t;
using dmpfield::test::ChildProcess;
using dmpfield::test::done_line;
using dmpfield::test::FlatJson;
using dmpfield::test::LaunchResult;
using dmpfield::test::LcmTestBus;
using dmpfield::test::repo_path;
using dmpfield::test::sphere_obstacle;

constexpr int kJoints = 7;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The sphere of config/iiwa_6dof_obstacle.yaml (m, world): iiwa_6dof.yaml's path passes 3 cm
// inside it at 70 % of its length, reached about 6 s into the DMP.
const char kSpherePosition[] = "-0.006,0.234,0.94";
const char kSphereRadius[] = "0.05";
// Sent 1 s into the DMP, when the flange has covered 3 % of the path, 0.4 m from the sphere.
constexpr double kSendAt = 1.0;  // s of DMP time

// iiwa_6dof.yaml with iiwa_6dof_obstacle.yaml's field for obstacles received live, with the
// coupling gain lambda; the whole-arm avoidance off, so that the flange coupling alone acts.
std::string live_obstacle_config(const std::string& file, double lambda) {
  return dmpfield::test::planner_variant(
      "iiwa_6dof.yaml", file,
      "  clearance_radius: 0.08\n  arm_avoidance: {enabled: false}\n"
      "  obstacle_defaults: {field: dynamic, lambda: " +
          std::to_string(lambda) + ", beta: 2}\n");
}

// A lockstep run of config in which the sphere is sent with obstacle-send at kSendAt.
LaunchResult run_with_live_sphere(const std::string& config) {
  LcmTestBus bus;
  dmpfield::test::Script run = dmpfield::test::start_launch(config, {"--lockstep"});
  bus.wait_running(kSendAt);
  assert_true(bus.state().num_obstacles == 0);
  ChildProcess send("obstacle-send",
                    {"--id", "7", "--position", kSpherePosition, "--radius", kSphereRadius}, false);
  assert_int_equal(send.wait(10.0), 0);
  // Both the planner and the simulator took it.
  assert_true(bus.wait_until(
      [&bus] { return bus.state().num_obstacles == 1 && bus.status().num_obstacles == 1; }, 10.0));
  assert_true(bus.state().state == planner_state_t::RUNNING);
  return dmpfield::test::finish_launch(run);
}

void live_obstacle_deflects_arm(void**) {
  const LaunchResult run = run_with_live_sphere(live_obstacle_config("coupled.yaml", 20.0));
  const FlatJson& s = run.summary;
  assert_int_equal(run.exit_code, 0);
  assert_string_equal(s.text("state").c_str(), "done");
  assert_int_equal(static_cast<long long>(s.number("contacts")), 0);
  assert_true(s.number("min_clearance_m") > 0.0);
  assert_true(s.number("min_arm_clearance_m") > 0.0);
  ASSERT_BELOW(s.number("goal_position_error_m"), 5e-3);
  ASSERT_BELOW(s.number("max_velocity_ratio"), 1.0 + 1e-9);
}

void uncoupled_live_obstacle_is_hit(void**) {
  const LaunchResult run = run_with_live_sphere(live_obstacle_config("uncoupled.yaml", 0.0));
  const FlatJson& s = run.summary;
  assert_int_equal(run.exit_code, 1);
  assert_true(s.number("contacts") > 0.0 || s.number("min_arm_clearance_m") <= 0.0);
}

void watchdog_stops_arm_when_planner_killed(void**) {
  LcmTestBus bus;
  // A short lockstep timeout: without commands the simulator steps every 5 ms of wall time.
  ChildProcess sim(
      "iiwa-sim",
      {"--config", dmpfield::test::sim_config("lockstep_timeout: 0.005\n"), "--lockstep"}, false);
  std::optional<ChildProcess> planner;
  planner.emplace(
      "dmp-planner",
      std::vector<std::string>{"--config", repo_path("config/iiwa_6dof.yaml"), "--lockstep"},
      false);
  bus.wait_running(3.0);
  planner.reset();  // SIGKILL: no last zero command
  std::vector<iiwa_status_t> after;
  bus.record(&after);
  const double killed_at = bus.status().sim_time;
  assert_true(bus.wait_until(
      [&after, killed_at] { return !after.empty() && after.back().sim_time > killed_at + 0.2; },
      30.0));
  bus.record(nullptr);

  const std::int64_t last_command = after.back().command_utime;  // status it answered, us
  const double last_command_time = 1e-6 * static_cast<double>(last_command);
  // After the last command: the fastest joint of each status; the commanded speed in the first
  // 40 ms (the last command, still applied) and when the arm came to rest.
  std::vector<const iiwa_status_t*> later;
  double commanded_at_kill = 0.0;
  double stopped_after = -1.0;  // s from the last command until every joint is below 1e-3 rad/s
  for (const iiwa_status_t& s : after) {
    if (s.utime <= last_command) continue;  // utimes: exact, unlike the summed sim_time
    later.push_back(&s);
    const double since = 1e-6 * static_cast<double>(s.utime - last_command);
    double fastest = 0.0;
    for (int j = 0; j < kJoints; ++j) {
      fastest = std::max(fastest, std::fabs(s.joint_velocity_estimated[j]));
      if (since < 0.04) {
        commanded_at_kill = std::max(commanded_at_kill, std::fabs(s.joint_velocity_commanded[j]));
      }
    }
    if (fastest >= 1e-3) stopped_after = -1.0;
    if (fastest < 1e-3 && stopped_after < 0.0) stopped_after = since;
  }
  std::fprintf(stderr,
               "killed at %.3f s, last command at %.3f s, max |commanded| %.4f rad/s, at rest "
               "%.3f s later, %zu statuses after it\n",
               killed_at, last_command_time, commanded_at_kill, stopped_after, later.size());
  assert_true(last_command_time > killed_at - 0.1);
  assert_true(commanded_at_kill > 0.02);  // killed mid-motion
  assert_true(stopped_after >= 0.0);
  ASSERT_BELOW(stopped_after, 0.06);
  int held = 0;
  for (const iiwa_status_t* s : later) {
    assert_int_equal(s->command_utime, last_command);
    if (s->utime - last_command < 60000) continue;
    assert_true(s->watchdog_engaged);
    for (int j = 0; j < kJoints; ++j) {
      ASSERT_NEAR(s->joint_velocity_commanded[j], 0.0, 1e-12);
      ASSERT_NEAR(s->joint_velocity_estimated[j], 0.0, 1e-3);
    }
    ++held;
  }
  // The statuses the bus received end in the held window (how many arrived depends on loopback
  // multicast and the load; each one there is checked above).
  assert_false(later.empty());
  assert_true(later.back()->utime - last_command >= 60000);
  assert_true(held > 0);
  assert_int_equal(sim.stop(), 0);
}

// An undisturbed lockstep run of iiwa_6dof.yaml (the reference).
LaunchResult reference_run() {
  return dmpfield::test::launch(repo_path("config/iiwa_6dof.yaml"), {"--lockstep"});
}

// The disturbed run ends exactly like the reference: done at the same tick with the same goal
// errors and the same commands sent.
void expect_same_end(const LaunchResult& run, const LaunchResult& reference) {
  assert_int_equal(run.exit_code, 0);
  assert_string_equal(run.summary.text("state").c_str(), "done");
  assert_int_equal(static_cast<long long>(run.summary.number("contacts")), 0);
  const std::string line = done_line(run);
  std::fprintf(stderr, "%s\n", line.c_str());
  assert_string_equal(line.c_str(), done_line(reference).c_str());
}

void invalid_commands_are_rejected(void**) {
  const LaunchResult reference = reference_run();
  LcmTestBus bus;
  dmpfield::test::Script run =
      dmpfield::test::start_launch(repo_path("config/iiwa_6dof.yaml"), {"--lockstep"});
  bus.wait_running(2.0);
  std::vector<double> nan_velocity(kJoints, 0.5);
  nan_velocity[3] = kNaN;
  bus.command(nan_velocity, bus.status().utime);
  assert_true(bus.wait_until([&bus] { return bus.status().commands_rejected == 1; }, 10.0));
  bus.command(std::vector<double>(kJoints - 1, 0.5), bus.status().utime);
  assert_true(bus.wait_until([&bus] { return bus.status().commands_rejected == 2; }, 10.0));
  assert_true(bus.state().state == planner_state_t::RUNNING);

  const LaunchResult disturbed = dmpfield::test::finish_launch(run);
  expect_same_end(disturbed, reference);
  assert_int_equal(static_cast<long long>(disturbed.summary.number("commands_rejected")), 2);
  // The monitor saw commands on the bus (how many arrived is UDP's under load, not asserted).
  assert_true(disturbed.summary.number("commands_received") > 0.0);
}

void invalid_obstacles_are_rejected(void**) {
  const LaunchResult reference = reference_run();
  LcmTestBus bus;
  dmpfield::test::Script run =
      dmpfield::test::start_launch(repo_path("config/iiwa_6dof.yaml"), {"--lockstep"});
  bus.wait_running(2.0);
  // On the path: either, if taken, would deflect the arm or collide with it.
  bus.obstacles({sphere_obstacle(1, {kNaN, 0.234, 0.94}, 0.05)});
  assert_true(bus.wait_until(
      [&bus] { return bus.status().obstacles_rejected == 1 && bus.state().messages_rejected == 1; },
      10.0));
  bus.obstacles({sphere_obstacle(2, {-0.006, 0.234, 0.94}, -0.05)});
  assert_true(bus.wait_until(
      [&bus] { return bus.status().obstacles_rejected == 2 && bus.state().messages_rejected == 2; },
      10.0));
  assert_int_equal(bus.status().num_obstacles, 0);
  assert_int_equal(bus.state().num_obstacles, 0);
  assert_true(bus.state().state == planner_state_t::RUNNING);

  const LaunchResult disturbed = dmpfield::test::finish_launch(run);
  expect_same_end(disturbed, reference);
  assert_int_equal(static_cast<long long>(disturbed.summary.number("obstacles_rejected")), 2);
  assert_int_equal(static_cast<long long>(disturbed.summary.number("messages_rejected")), 2);
  assert_true(disturbed.summary.is_null("min_clearance_m"));
}

}  // namespace

// clang-format off
DMPFIELD_TEST_MAIN(
    cmocka_unit_test(live_obstacle_deflects_arm),
    cmocka_unit_test(uncoupled_live_obstacle_is_hit),
    cmocka_unit_test(watchdog_stops_arm_when_planner_killed),
    cmocka_unit_test(invalid_commands_are_rejected),
    cmocka_unit_test(invalid_obstacles_are_rejected))
// clang-format on
