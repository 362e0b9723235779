// iiwa-sim as a real process over UDP multicast LCM (LCM's default URL). Run by ctest inside a
// private network namespace (tools/netns-run), so the multicast stays on that namespace's
// loopback. Most cases use --lockstep: each status is answered by one command and the sim steps
// once it arrives, which makes them deterministic in sim time.
#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "dmpfield/coupling/obstacle_field.hpp"
#include "iiwa_start.hpp"
#include "lcm_test_support.hpp"
#include "nodes/process.hpp"
#include "test_support.hpp"

namespace {

using dmpfield::iiwa_status_t;
using dmpfield::obstacle_t;
using dmpfield::test::ChildProcess;
using dmpfield::test::LcmTestBus;
using dmpfield::test::sim_config;
using dmpfield::test::sphere_obstacle;

constexpr int kJoints = 7;
constexpr double kDt = 1e-3;  // s, physics_rate 1000 Hz
// config/sim.yaml's initial_q (rad).
const std::vector<double> kInitialQ(dmpfield::test::kIiwaStartQ.begin(),
                                    dmpfield::test::kIiwaStartQ.end());
// iiwa 14 limits (docs/iiwa.md): joint 1 speed (rad/s), joint 7 upper position (rad).
constexpr double kJoint1Speed = 1.48353;
constexpr double kJoint7Upper = 3.05433;
// The origin of iiwa_link_4 at kInitialQ (m, world), a point on the arm.
const std::array<double, 3> kOnTheArm = {-0.014669, 0.075563, 0.772886};

// The test's side of the LCM link, plus driving the lockstep simulator.
class SimClient : public LcmTestBus {
 public:
  // Answers the current status with v, n times; log gets every status received.
  void drive(const std::vector<double>& v, int n, std::vector<iiwa_status_t>* log = nullptr) {
    for (int i = 0; i < n; ++i) {
      command(v, status().utime);
      assert_true(next_status());
      if (log != nullptr) log->push_back(status());
    }
  }
};

std::vector<double> zeros() { return std::vector<double>(kJoints, 0.0); }

// Starts iiwa-sim in lockstep with extra config lines; the client subscribed before, so the
// first status (sim time 0) is not missed.
ChildProcess start_sim(const std::string& extra_config, bool lockstep = true) {
  std::vector<std::string> args = {"--config", sim_config(extra_config)};
  if (lockstep) args.push_back("--lockstep");
  return ChildProcess("iiwa-sim", args, false);
}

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
  // LCM over loopback multicast may lose a datagram under load: at least 95 % counted.
  assert_true(client.status().commands_rejected >= 190);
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
  assert_true(held >= 50);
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

DMPFIELD_TEST_MAIN(
    cmocka_unit_test(status_reports_initial_q),
    cmocka_unit_test(realtime_mode_publishes_status),
    cmocka_unit_test(velocity_command_moves_joint_by_v_t),
    cmocka_unit_test(watchdog_stops_arm_after_last_command),
    cmocka_unit_test(invalid_commands_are_rejected),
    cmocka_unit_test(velocity_beyond_limit_is_clamped),
    cmocka_unit_test(joint_stays_within_its_limit),
    cmocka_unit_test(obstacle_inside_the_arm_is_refused),
    cmocka_unit_test(obstacle_on_the_arm_produces_contacts),
    cmocka_unit_test(physics_fault_holds_the_arm_and_is_reported),
    cmocka_unit_test(invalid_obstacles_are_rejected),
    cmocka_unit_test(full_stderr_does_not_block_the_loop),
    cmocka_unit_test(second_commander_is_rejected_and_counted))
// clang-format on
