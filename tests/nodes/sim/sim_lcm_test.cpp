// SPDX-License-Identifier: BSD-3-Clause
// iiwa-sim as a real process over UDP multicast LCM (LCM's default URL). Run by ctest inside a
// private network namespace (tools/netns-run), so the multicast stays on that namespace's
// loopback. Most cases use --lockstep: each status is answered by one command and the sim steps
// once it arrives, which makes them deterministic in sim time.
// The commands and the loop here; the obstacles in sim_lcm_obstacles_test.cpp (the same ctest
// target sim_lcm).
#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "dmpfield/coupling/obstacle_field.hpp"
#include "nodes/sim/sim_lcm_support.hpp"

namespace {

using dmpfield::iiwa_status_t;
using dmpfield::test::ChildProcess;
using dmpfield::test::kDt;
using dmpfield::test::kInitialQ;
using dmpfield::test::kJoint1Speed;
using dmpfield::test::kJoint7Upper;
using dmpfield::test::kJoints;
using dmpfield::test::LcmTestBus;
using dmpfield::test::sim_config;
using dmpfield::test::SimClient;
using dmpfield::test::start_sim;
using dmpfield::test::zeros;

void status_reports_initial_q(void**) {
  SimClient client;
  ChildProcess sim = start_sim("");
  assert_true(client.next_status());
  const iiwa_status_t& s = client.status();
  assert_int_equal(s.num_joints, kJoints);
  assert_int_equal(s.utime, 0);
  ASSERT_NEAR(s.sim_time, 0.0, 0.0);
  for (int j = 0; j < kJoints; ++j) {
    ASSERT_NEAR(s.joint_position_measured[j], kInitialQ[j], 1e-9);
    ASSERT_NEAR(s.joint_velocity_estimated[j], 0.0, 1e-9);
  }
  assert_true(s.watchdog_engaged);
  assert_int_equal(s.command_utime, 0);
  assert_int_equal(s.commands_rejected, 0);
  // No obstacle: the clearances are the one "no obstacle" value, +inf.
  assert_true(s.flange_clearance == dmpfield::kNoObstacle);
  assert_true(s.arm_clearance == dmpfield::kNoObstacle);
  client.drive(zeros(), 10);
  assert_int_equal(client.status().utime, 10000);
  ASSERT_NEAR(client.status().sim_time, 10 * kDt, 1e-12);
  assert_int_equal(client.status().command_utime, 9000);
  assert_false(client.status().watchdog_engaged);
  assert_int_equal(sim.stop(), 0);
}

// The first sender of a valid command is the commander; another sender's commands (joint 1 at
// 0.5 rad/s, each sent before the commander's answer) are rejected, counted and never applied; a
// replayed command of the commander too. Statuses carry the simulator's id and a rising sequence.
void second_commander_is_rejected_and_counted(void**) {
  SimClient client;
  ChildProcess sim = start_sim("");
  assert_true(client.next_status());
  client.drive(zeros(), 1);  // the client is the commander now
  LcmTestBus intruder;
  std::vector<double> push = zeros();
  push[0] = 0.5;
  const std::int64_t sender = client.status().sender_id;
  std::int64_t sequence = client.status().sequence;
  assert_true(sender != 0);
  for (int i = 0; i < 200; ++i) {
    intruder.command(push, client.status().utime);
    client.drive(zeros(), 1);
    assert_true(client.status().sender_id == sender);
    assert_true(client.status().sequence > sequence);
    sequence = client.status().sequence;
  }
  // Those that reached the simulator were rejected and counted (loopback multicast may lose some,
  // more under load: bounded by what was sent); none applied (joint 1 did not move).
  assert_true(client.status().commands_rejected > 0);
  assert_true(client.status().commands_rejected <= 200);
  ASSERT_NEAR(client.status().joint_position_measured[0], kInitialQ[0], 1e-4);
  assert_int_equal(sim.stop(), 0);
}

void realtime_mode_publishes_status(void**) {
  SimClient client;
  ChildProcess sim = start_sim("", false);
  std::int64_t last_utime = -1;
  for (int i = 0; i < 100; ++i) {
    assert_true(client.next_status());
    const iiwa_status_t& s = client.status();
    assert_true(s.utime > last_utime);
    assert_int_equal(s.utime, std::llround(s.sim_time * 1e6));
    last_utime = s.utime;
    for (int j = 0; j < kJoints; ++j) ASSERT_NEAR(s.joint_position_measured[j], kInitialQ[j], 1e-6);
  }
  assert_int_equal(sim.stop(), 0);
}

void velocity_command_moves_joint_by_v_t(void**) {
  SimClient client;
  ChildProcess sim = start_sim("");
  assert_true(client.next_status());
  std::vector<double> v = zeros();
  v[3] = 0.5;
  v[5] = -0.3;
  client.drive(v, 300);
  const iiwa_status_t& s = client.status();
  const double t = s.sim_time;
  ASSERT_NEAR(t, 0.3, 1e-12);
  for (int j = 0; j < kJoints; ++j) {
    // The torque-limited motors need a few steps to reach v: allow 5 steps of lag.
    ASSERT_NEAR(s.joint_position_measured[j] - kInitialQ[j], v[j] * t,
                5.0 * kDt * std::fabs(v[j]) + 1e-9);
    ASSERT_NEAR(s.joint_velocity_estimated[j], v[j], 1e-6);
  }
  assert_int_equal(sim.stop(), 0);
}

// The last command is the one answering status command_utime; 50 ms of sim time later the
// watchdog holds the arm. lockstep_timeout is short so that the sim steps on without commands.
void watchdog_stops_arm_after_last_command(void**) {
  SimClient client;
  ChildProcess sim = start_sim("lockstep_timeout: 0.002\n");
  assert_true(client.next_status());
  std::vector<double> v = zeros();
  v[3] = 0.5;
  client.drive(v, 100);
  std::vector<iiwa_status_t> after;
  while (after.empty() || after.back().sim_time < after.front().sim_time + 0.15) {
    assert_true(client.next_status());
    after.push_back(client.status());
  }
  const double last_command = static_cast<double>(after.back().command_utime) * 1e-6;
  assert_true(last_command > 0.09);
  int held = 0;
  for (const iiwa_status_t& s : after) {
    assert_int_equal(s.command_utime, after.back().command_utime);
    if (s.sim_time <= last_command + 0.049) {
      ASSERT_NEAR(s.joint_velocity_estimated[3], 0.5, 1e-4);
      assert_false(s.watchdog_engaged);
    } else if (s.sim_time >= last_command + 0.060) {
      assert_true(s.watchdog_engaged);
      for (int j = 0; j < kJoints; ++j) ASSERT_NEAR(s.joint_velocity_estimated[j], 0.0, 1e-6);
      ++held;
    }
  }
  // The statuses received end in the held window (whatever the bus lost on the way): held.
  assert_true(after.back().sim_time >= last_command + 0.060);
  assert_true(held > 0);
  assert_int_equal(sim.stop(), 0);
}

void invalid_commands_are_rejected(void**) {
  SimClient client;
  ChildProcess sim = start_sim("lockstep_timeout: 0.05\n");
  assert_true(client.next_status());
  const std::int64_t utime = client.status().utime;
  std::vector<double> nan_command(kJoints, 0.5);
  nan_command[1] = std::nan("");
  std::vector<double> inf_command(kJoints, 0.5);
  inf_command[6] = INFINITY;
  client.command(nan_command, utime);
  client.command(std::vector<double>(kJoints - 1, 1.0), utime);
  client.command(inf_command, utime);
  client.command(std::vector<double>(kJoints + 1, 1.0), utime);
  client.command(zeros(), utime);
  assert_true(client.next_status());
  assert_int_equal(client.status().commands_rejected, 4);
  assert_int_equal(client.status().command_utime, utime);
  for (int i = 0; i < 5; ++i) {  // nothing valid: the sim steps on after lockstep_timeout
    client.command(nan_command, client.status().utime);
    assert_true(client.next_status());
  }
  const iiwa_status_t& s = client.status();
  assert_int_equal(s.commands_rejected, 9);
  for (int j = 0; j < kJoints; ++j) {
    ASSERT_NEAR(s.joint_position_measured[j], kInitialQ[j], 1e-6);
    ASSERT_NEAR(s.joint_velocity_commanded[j], 0.0, 0.0);
  }
  assert_int_equal(sim.stop(), 0);
}

void velocity_beyond_limit_is_clamped(void**) {
  SimClient client;
  ChildProcess sim = start_sim("");
  assert_true(client.next_status());
  std::vector<double> v = zeros();
  v[0] = 10.0;
  std::vector<iiwa_status_t> log;
  client.drive(v, 100, &log);
  for (const iiwa_status_t& s : log) {
    ASSERT_BELOW(std::fabs(s.joint_velocity_estimated[0]), kJoint1Speed + 1e-6);
    ASSERT_NEAR(s.joint_velocity_commanded[0], kJoint1Speed, 1e-12);
  }
  ASSERT_NEAR(log.back().joint_position_measured[0] - kInitialQ[0], kJoint1Speed * 0.1, 1e-4);
  assert_int_equal(log.back().commands_rejected, 0);
  assert_int_equal(sim.stop(), 0);
}

void joint_stays_within_its_limit(void**) {
  SimClient client;
  ChildProcess sim = start_sim("");
  assert_true(client.next_status());
  std::vector<double> v = zeros();
  v[6] = 2.3;  // reaches the limit after about 0.82 s
  std::vector<iiwa_status_t> log;
  client.drive(v, 1200, &log);
  double max_q = -10.0;
  for (const iiwa_status_t& s : log) max_q = std::max(max_q, s.joint_position_measured[6]);
  ASSERT_BELOW(max_q, kJoint7Upper + 1e-6);
  ASSERT_NEAR(log.back().joint_position_measured[6], kJoint7Upper, 1e-4);
  assert_int_equal(log.back().joints_at_limit, 1 << 6);
  assert_int_equal(log[100].joints_at_limit, 0);
  assert_int_equal(sim.stop(), 0);
}

}  // namespace

// clang-format off
// The loop never writes to stderr itself (AsyncLog's thread does): with stderr a full pipe that
// nobody reads, the realtime simulator keeps stepping and publishing. One command, then none: its
// watchdog engages 0.05 s later and logs a line; the loop's own fprintf used to block there for
// good.
void full_stderr_does_not_block_the_loop(void**) {
  int fds[2];
  assert_int_equal(pipe2(fds, O_NONBLOCK), 0);
  const char chunk[4096] = {};
  while (write(fds[1], chunk, sizeof(chunk)) > 0) {
  }
  assert_int_equal(fcntl(fds[1], F_SETFL, 0), 0);  // the simulator's writes block
  SimClient client;
  std::string config = sim_config("");
  std::string program = dmpfield::test::bin_path("iiwa-sim");
  std::string flag = "--config";
  char* argv[] = {program.data(), flag.data(), config.data(), nullptr};
  const pid_t pid = fork();
  assert_true(pid >= 0);
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    dup2(fds[1], STDERR_FILENO);
    close(fds[0]);
    close(fds[1]);
    execv(argv[0], argv);
    _exit(127);
  }
  close(fds[1]);
  assert_true(client.next_status());
  client.command(zeros(), client.status().utime);
  const bool ran = client.wait_until(
      [&client] { return client.has_status() && client.status().sim_time >= 0.5; }, 30.0);
  kill(pid, SIGTERM);
  // Drain the pipe so that the simulator can write what it holds and exit.
  assert_int_equal(fcntl(fds[0], F_SETFL, 0), 0);
  std::string output;
  char buffer[4096];
  ssize_t count = 0;
  while ((count = read(fds[0], buffer, sizeof(buffer))) > 0) output.append(buffer, count);
  close(fds[0]);
  const std::optional<int> code = dmpfield::test::wait_exit(pid, 10.0, 2000000);
  assert_true(ran);
  assert_true(client.status().watchdog_engaged);
  assert_true(code.has_value() && *code == 0);
  assert_true(output.find("iiwa-sim: watchdog: no valid command") != std::string::npos);
}

DMPFIELD_TEST_MAIN_WITH(
    sim_lcm_obstacle_cases,
    cmocka_unit_test(status_reports_initial_q),
    cmocka_unit_test(realtime_mode_publishes_status),
    cmocka_unit_test(velocity_command_moves_joint_by_v_t),
    cmocka_unit_test(watchdog_stops_arm_after_last_command),
    cmocka_unit_test(invalid_commands_are_rejected),
    cmocka_unit_test(velocity_beyond_limit_is_clamped),
    cmocka_unit_test(joint_stays_within_its_limit),
    cmocka_unit_test(full_stderr_does_not_block_the_loop),
    cmocka_unit_test(second_commander_is_rejected_and_counted))
// clang-format on
