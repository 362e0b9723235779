// SPDX-License-Identifier: BSD-3-Clause
// The closed loop under faults of the channel and of the network, with real processes over LCM
// multicast in a private network namespace (ctest runs the binary under tools/netns-run). Every
// status the test's bus or dmp-monitor sees is checked against the arm's limits (the shared
// plumbing does it):
// - a lossy channel: iiwa-sim drops 20 % of its IIWA_STATUS messages at random (--drop-status);
//   the arm still reaches the goal around the obstacle without contact;
// - two hosts: the simulator in a network namespace of its own, joined to the planner's by a veth
//   pair, LCM at ttl=1 (one hop); the closed loop reaches its goal as on one host;
// - the simulator killed (SIGKILL) mid-motion and a new one started: the planner holds (state
//   HOLDING, no command) while no status comes, then runs again from the pose the new simulator
//   measures (its initial configuration), around the obstacle to the goal, without contact;
// - the planner killed next to the obstacle and a new one started: it takes over from the
//   measured pose (no approach back to the start, through the obstacle) and reaches the goal
//   without contact.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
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
using dmpfield::test::FlatJson;
using dmpfield::test::LaunchResult;
using dmpfield::test::LcmTestBus;
using dmpfield::test::repo_path;
using dmpfield::test::Script;

constexpr double kGoalPosition = 5e-3;  // m

// The planner's state sequence as text, e.g. "waiting approaching running holding running done".
std::string sequence_text(const std::vector<std::int8_t>& states) {
  static const char* const kNames[] = {"waiting", "approaching", "running",
                                       "done",    "fault",       "holding"};
  std::string text;
  for (const std::int8_t state : states) {
    if (!text.empty()) text += ' ';
    text += state >= 0 && state <= 5 ? kNames[state] : "?";
  }
  return text;
}

// The sequence without its leading WAITING (which the bus may miss: the planner publishes it only
// until the first status).
std::vector<std::int8_t> after_waiting(const std::vector<std::int8_t>& states) {
  std::vector<std::int8_t> rest = states;
  if (!rest.empty() && rest.front() == planner_state_t::WAITING) rest.erase(rest.begin());
  return rest;
}

// Waits until the planner reports done (or fault); fails unless it is done within timeout_s.
void wait_done(LcmTestBus& bus, double timeout_s) {
  const bool ended = bus.wait_until(
      [&bus] {
        return bus.has_state() && (bus.state().state == planner_state_t::DONE ||
                                   bus.state().state == planner_state_t::FAULT);
      },
      timeout_s);
  std::fprintf(stderr, "planner states: %s\n", sequence_text(bus.state_sequence()).c_str());
  assert_true(ended);
  assert_int_equal(bus.state().state, planner_state_t::DONE);
}

// No contact in any status of the log, and the arm clear of the obstacle.
void expect_no_contact(const std::vector<iiwa_status_t>& log) {
  double min_arm_clearance = INFINITY;
  for (const iiwa_status_t& s : log) {
    assert_int_equal(s.num_contacts, 0);
    min_arm_clearance = std::min(min_arm_clearance, s.arm_clearance);
  }
  std::fprintf(stderr, "%zu statuses, min arm clearance %.4f m\n", log.size(), min_arm_clearance);
  ASSERT_BELOW(0.0, min_arm_clearance);
}

const std::string kObstacleConfig = "config/iiwa_6dof_obstacle.yaml";

// iiwa-sim's arguments: the obstacle experiment's sphere, extra simulator config lines.
std::vector<std::string> sim_args(bool lockstep, const std::string& extra_config = "") {
  std::vector<std::string> args = {"--config", dmpfield::test::sim_config(extra_config),
                                   "--obstacles", repo_path(kObstacleConfig)};
  if (lockstep) args.push_back("--lockstep");
  return args;
}

std::vector<std::string> planner_args(bool lockstep) {
  std::vector<std::string> args = {"--config", repo_path(kObstacleConfig)};
  if (lockstep) args.push_back("--lockstep");
  return args;
}

// Runs a shell command line; fails the test unless it exits 0.
void shell(const std::string& command) {
  const int code = std::system(command.c_str());
  if (code != 0) {
    std::fprintf(stderr, "'%s' failed (%d)\n", command.c_str(), code);
    fail();
  }
}

void lossy_status_channel(void**) {
  const LaunchResult run =
      dmpfield::test::launch(repo_path("config/iiwa_6dof_obstacle.yaml"),
                             {"--lockstep", "--sim-arg", "--drop-status", "--sim-arg", "0.2"});
  const FlatJson& s = run.summary;
  assert_int_equal(run.exit_code, 0);
  assert_string_equal(s.text("state").c_str(), "done");
  assert_int_equal(static_cast<long long>(s.number("contacts")), 0);
  assert_true(s.number("min_arm_clearance_m") > 0.0);
  ASSERT_BELOW(s.number("goal_position_error_m"), kGoalPosition);
  assert_int_equal(static_cast<long long>(s.number("watchdog_engaged_count")), 0);
  // About 80 % of the 1 kHz statuses arrived, and the lockstep planner answered each one it got
  // (the monitor, on a loaded machine, may miss a few more itself: not counted here).
  const double steps = 1000.0 * s.number("duration_s");
  const double answered = s.number("commands_sent");
  std::fprintf(stderr, "%.0f statuses answered of %.0f steps (%.1f %%)\n", answered, steps,
               100.0 * answered / steps);
  ASSERT_BELOW(0.75 * steps, answered);
  ASSERT_BELOW(answered, 0.85 * steps);
  const std::string sim_log = dmpfield::test::read_text(s.text("run_dir") + "/iiwa-sim.log");
  assert_true(sim_log.find("statuses dropped)") != std::string::npos);
}

// Two hosts: this namespace (the planner's, and the test's bus) and a new one for the simulator,
// joined by a veth pair with addresses 10.231.0.1 and .2; multicast routed over the veth.
void two_hosts_over_veth(void**) {
  const std::string url = "udpm://239.255.76.67:7667?ttl=1";
  // The simulator's host: a new network namespace that sets up its end of the veth pair once
  // this namespace has moved it in, then becomes iiwa-sim.
  const std::string sim_host =
      "until ip link show veth-sim >/dev/null 2>&1; do sleep 0.02; done; "
      "ip link set lo up && ip addr add 10.231.0.2/24 dev veth-sim && "
      "ip link set veth-sim up multicast on && ip route add 224.0.0.0/4 dev veth-sim && "
      "exec \"$0\" \"$@\"";
  Script sim("/usr/bin/unshare",
             {"-n", "sh", "-c", sim_host, dmpfield::test::bin_path("iiwa-sim"), "--config",
              repo_path("config/sim.yaml"), "--lockstep", "--lcm-url", url});
  // Wait until unshare exec'd sh in the new namespace, then move the simulator's end there.
  const std::string pid = std::to_string(sim.pid());
  shell("for i in $(seq 200); do [ \"$(readlink /proc/" + pid +
        "/ns/net)\" != \"$(readlink /proc/self/ns/net)\" ] && exit 0; sleep 0.02; done; exit 1");
  shell("ip link add veth-planner type veth peer name veth-sim && ip link set veth-sim netns " +
        pid + " && ip addr add 10.231.0.1/24 dev veth-planner && " +
        "ip link set veth-planner up multicast on && " +
        "ip route replace 224.0.0.0/4 dev veth-planner");
  // Created once multicast goes over the veth (LCM joins the group on the route's interface).
  LcmTestBus bus;  // LCM's default URL: it only listens
  ChildProcess planner(
      "dmp-planner",
      {"--config", repo_path("config/iiwa_6dof.yaml"), "--lockstep", "--lcm-url", url}, false);
  const bool done = bus.wait_until(
      [&bus] {
        return bus.has_state() && (bus.state().state == planner_state_t::DONE ||
                                   bus.state().state == planner_state_t::FAULT);
      },
      120.0);
  assert_true(done);
  assert_int_equal(bus.state().state, planner_state_t::DONE);
  ASSERT_BELOW(bus.state().goal_position_error, kGoalPosition);
  assert_int_equal(bus.status().contacts_total, 0);
  assert_int_equal(bus.status().commands_rejected, 0);
  // The statuses came over the veth from the other namespace: the simulator ran there.
  assert_true(bus.status().sim_time > 5.0);
  std::fprintf(stderr,
               "two hosts: done at sim time %.3f s, goal error %.2e m, max |qd|/limit %.3f\n",
               bus.status().sim_time, bus.state().goal_position_error, bus.limits().max_ratio());
  assert_int_equal(planner.stop(), 0);
}

// The simulator SIGKILLed 4 s into the DMP, a new one started 0.5 s after the planner held.
void simulator_killed_and_restarted(bool lockstep) {
  LcmTestBus bus;
  std::vector<iiwa_status_t> log;
  bus.record(&log);
  std::optional<ChildProcess> sim;
  sim.emplace("iiwa-sim", sim_args(lockstep), false);
  ChildProcess planner("dmp-planner", planner_args(lockstep), false);
  bus.wait_running(4.0);
  sim.reset();  // SIGKILL
  assert_true(
      bus.wait_until([&bus] { return bus.state().state == planner_state_t::HOLDING; }, 30.0));
  // Realtime: planner.status_timeout; lockstep: at least 1 s of wall time.
  assert_string_equal(bus.state().fault.c_str(),
                      lockstep ? "no IIWA_STATUS for 1 s" : "no IIWA_STATUS for 0.05 s");
  const long long sent = bus.state().commands_sent;
  const double held_at = bus.state().time;
  bus.wait_until([] { return false; }, 0.5);
  assert_int_equal(bus.state().state, planner_state_t::HOLDING);  // still published
  assert_int_equal(bus.state().commands_sent, sent);              // and no command
  sim.emplace("iiwa-sim", sim_args(lockstep), false);
  assert_true(
      bus.wait_until([&bus] { return bus.state().state == planner_state_t::RUNNING; }, 30.0));
  // Resumed from the new simulator's pose, its initial configuration at the DMP's start: the
  // DMP restarted there, not at the old plan's point.
  std::fprintf(stderr, "held at DMP time %.3f s, resumed at %.3f s, desired - measured %.2e m\n",
               held_at, bus.state().time,
               std::hypot(bus.state().desired_position[0] - bus.state().measured_position[0],
                          bus.state().desired_position[1] - bus.state().measured_position[1],
                          bus.state().desired_position[2] - bus.state().measured_position[2]));
  ASSERT_BELOW(bus.state().time, 0.1);
  ASSERT_BELOW(3.0, held_at);
  wait_done(bus, lockstep ? 120.0 : 150.0);
  ASSERT_BELOW(bus.state().goal_position_error, kGoalPosition);
  const std::vector<std::int8_t> expected = {planner_state_t::APPROACHING, planner_state_t::RUNNING,
                                             planner_state_t::HOLDING, planner_state_t::RUNNING,
                                             planner_state_t::DONE};
  const std::vector<std::int8_t> states = after_waiting(bus.state_sequence());
  if (lockstep) {
    assert_true(states == expected);
  } else {
    // In real time a loaded machine may stall the simulator past the 50 ms: more holds and
    // resumes, each from the measured pose; never an approach or a fault.
    assert_true(std::equal(expected.begin(), expected.begin() + 3, states.begin()));
    assert_int_equal(states.back(), planner_state_t::DONE);
    for (std::size_t i = 3; i < states.size(); ++i) {
      assert_true(states[i] == planner_state_t::RUNNING || states[i] == planner_state_t::HOLDING ||
                  states[i] == planner_state_t::DONE);
    }
  }
  bus.record(nullptr);
  expect_no_contact(log);
}

void simulator_killed_and_restarted_lockstep(void**) { simulator_killed_and_restarted(true); }

void simulator_killed_and_restarted_realtime(void**) { simulator_killed_and_restarted(false); }

// The planner SIGKILLed 7.5 s into the DMP, next to the obstacle (where a restart used to
// approach the start in joint space, through the obstacle), a new one started 0.1 s of sim time
// later: it re-enters the DMP at the arm's pose, part-way, and finishes the motion from there.
void planner_killed_near_the_obstacle_and_restarted(void**) {
  LcmTestBus bus;
  std::vector<iiwa_status_t> log;
  bus.record(&log);
  // Without commands the lockstep simulator steps every 5 ms of wall time (its watchdog holds).
  ChildProcess sim("iiwa-sim", sim_args(true, "lockstep_timeout: 0.005\n"), false);
  std::optional<ChildProcess> planner;
  planner.emplace("dmp-planner", planner_args(true), false);
  bus.wait_running(7.5);
  planner.reset();  // SIGKILL
  const double killed_at = bus.status().sim_time;
  assert_true(
      bus.wait_until([&bus, killed_at] { return bus.status().sim_time > killed_at + 0.1; }, 30.0));
  const std::size_t before_restart = bus.state_sequence().size();
  planner.emplace("dmp-planner", planner_args(true), false);
  // The new planner's first RUNNING state: it answers a status after the kill.
  const auto killed_utime = static_cast<std::int64_t>(killed_at * 1e6);
  assert_true(bus.wait_until(
      [&bus, killed_utime] {
        return bus.state().state == planner_state_t::RUNNING && bus.state().utime > killed_utime;
      },
      30.0));
  const double resumed_at = bus.state().time;
  std::fprintf(stderr, "killed at sim time %.3f s, the new planner's DMP resumed at %.3f s\n",
               killed_at, resumed_at);
  ASSERT_BELOW(5.0, resumed_at);  // part-way, not from the start
  wait_done(bus, 120.0);
  ASSERT_BELOW(bus.state().goal_position_error, kGoalPosition);
  // The new planner: waiting, then running at once (no approach), then done.
  // The first planner approached and ran; the new one only ran (no approach), then was done
  // (its RUNNING may merge with the first one's in the sequence).
  const std::vector<std::int8_t> first(bus.state_sequence().begin(),
                                       bus.state_sequence().begin() + before_restart);
  const std::vector<std::int8_t> after(bus.state_sequence().begin() + before_restart,
                                       bus.state_sequence().end());
  std::fprintf(stderr, "the new planner's states: %s\n", sequence_text(after).c_str());
  assert_true(after_waiting(first) ==
              std::vector<std::int8_t>({planner_state_t::APPROACHING, planner_state_t::RUNNING}));
  const std::int8_t approaching = planner_state_t::APPROACHING;  // std::find takes a reference
  assert_true(std::find(after.begin(), after.end(), approaching) == after.end());
  assert_int_equal(after.back(), planner_state_t::DONE);
  // The rest of the motion only: done within 10 s of sim time of the restart.
  ASSERT_BELOW(bus.status().sim_time - killed_at, 10.0);
  bus.record(nullptr);
  expect_no_contact(log);
}

}  // namespace

// clang-format off
DMPFIELD_TEST_MAIN(
    cmocka_unit_test(lossy_status_channel),
    cmocka_unit_test(two_hosts_over_veth),
    cmocka_unit_test(simulator_killed_and_restarted_lockstep),
    cmocka_unit_test(simulator_killed_and_restarted_realtime),
    cmocka_unit_test(planner_killed_near_the_obstacle_and_restarted))
// clang-format on
