// SPDX-License-Identifier: BSD-3-Clause
// Who may command the arm, against the real closed loop (tools/launch: dmp-planner, iiwa-sim,
// dmp-monitor in lockstep, over LCM multicast in a private network namespace),
// config/iiwa_6dof_obstacle.yaml. The test's bus is another sender (its own sender_id):
// - a second IIWA_COMMAND publisher, joint 1 at +0.5 rad/s, about 1 kHz for 0.5 s of wall time from
//   2 s of DMP time, then about 10 kHz for 0.2 s: commands received rejected and counted by
//   iiwa-sim (at least one, at most as many as sent: loopback may lose some), none applied: 0
//   contacts, the goal reached with the undisturbed run's goal error (within 0.2 mm);
// - a fake IIWA_STATUS (the real one with joint 1 + 0.3 rad, its own sender_id) at about 1 kHz for
//   1 s: the planner holds with "two sources of IIWA_STATUS", counts the fakes, and no command
//   answers a fake status (the fakes' utimes are odd, the simulator's multiples of 1000 us); the
//   run then resumes and reaches the goal without contact.
// - another sender's update and REMOVE of obstacle id 1 (the test's): refused by both nodes.
// finish_launch checks the arm's position and velocity limits over every status of each run.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "common/sender.hpp"
#include "integration/integration_support.hpp"
#include "lcm_test_support.hpp"
#include "test_support.hpp"

namespace {

using dmpfield::iiwa_status_t;
using dmpfield::planner_state_t;
using dmpfield::test::attack_config;
using dmpfield::test::CommandWatch;
using dmpfield::test::expect_goal_without_contact;
using dmpfield::test::kAttackAt;
using dmpfield::test::LaunchResult;
using dmpfield::test::LcmTestBus;

// Attacked vs undisturbed run at one status utime: the applied joint velocities (rad/s) and the
// joints (rad).
constexpr double kVelocityTolerance = 1e-2;
constexpr double kPositionTolerance = 1e-3;

// The statuses a bus received, by utime.
using StatusLog = std::map<std::int64_t, iiwa_status_t>;

void second_commander_is_rejected_and_changes_nothing(void**) {
  StatusLog undisturbed_path;
  double reference = 0.0;  // the undisturbed run's goal error, m
  std::string reference_done;
  {
    LcmTestBus bus;
    std::vector<iiwa_status_t> statuses;
    bus.record(&statuses);
    dmpfield::test::Script run = dmpfield::test::start_launch(attack_config(), {"--lockstep"});
    bus.wait_until([&] { return bus.has_state() && bus.state().state == planner_state_t::DONE; },
                   90.0);
    const LaunchResult undisturbed = dmpfield::test::finish_launch(run);
    expect_goal_without_contact(undisturbed);
    reference = undisturbed.summary.number("goal_position_error_m");
    reference_done = dmpfield::test::done_line(undisturbed);
    for (const iiwa_status_t& s : statuses) undisturbed_path[s.utime] = s;
  }

  LcmTestBus bus;
  std::vector<iiwa_status_t> statuses;
  bus.record(&statuses);
  dmpfield::test::Script run = dmpfield::test::start_launch(attack_config(), {"--lockstep"});
  bus.wait_running(kAttackAt);
  std::vector<double> push(7, 0.0);
  push[0] = 0.5;
  // Sends the pushing command every `period` (s of wall time) for `seconds`; returns how many
  // were sent and (rate) at what mean rate (Hz).
  const auto attack = [&](double period, double seconds, double& rate) {
    long long sent = 0;
    const double start = dmpfield::test::wall_seconds();
    double next = start;
    while (dmpfield::test::wall_seconds() < start + seconds) {
      if (dmpfield::test::wall_seconds() >= next) {
        bus.command(push, bus.status().utime);  // answers the awaited status, as the planner does
        ++sent;
        next += period;
      }
      bus.wait_until([&next] { return dmpfield::test::wall_seconds() >= next; }, period);
    }
    rate = static_cast<double>(sent) / (dmpfield::test::wall_seconds() - start);
    return sent;
  };
  double rate = 0.0;
  double fast_rate = 0.0;
  const long long sent = attack(1e-3, 0.5, rate);       // 1 kHz for 0.5 s
  const long long fast = attack(1e-4, 0.2, fast_rate);  // then 10 kHz for 0.2 s
  const std::int64_t attack_end_utime = bus.status().utime;
  assert_int_equal(bus.status().num_contacts, 0);
  bus.wait_until([&] { return bus.state().state == planner_state_t::DONE; }, 90.0);

  const LaunchResult result = dmpfield::test::finish_launch(run);
  expect_goal_without_contact(result);
  // The simulator's count in its last status (dmp-monitor's summary).
  const auto rejected = static_cast<long long>(result.summary.number("commands_rejected"));
  const double error = result.summary.number("goal_position_error_m");
  std::fprintf(stderr,
               "second commander: %lld commands sent at %.0f Hz, then %lld at %.0f Hz; %lld "
               "rejected; goal error %.3e m (undisturbed %.3e m)\n",
               sent, rate, fast, fast_rate, rejected, error, reference);
  // Every foreign command that reached the simulator was rejected and counted, and none was
  // applied: the run repeats the undisturbed one (lockstep; the goal error below). How many of
  // the datagrams loopback multicast delivered depends on the machine's load, so the count is
  // bounded by what was sent, not by a share of it: some arrived (> 0), none counted twice.
  assert_true(rejected > 0);
  assert_true(rejected <= sent + fast);
  // Done at the same tick with the same goal errors and commands as the undisturbed run.
  assert_string_equal(dmpfield::test::done_line(result).c_str(), reference_done.c_str());

  // No foreign command applied at any status the bus received: the velocities the simulator
  // applied (joint_velocity_commanded) and the joints equal the undisturbed run's at the same
  // utime (the pushing command is +0.5 rad/s on joint 1).
  double worst_velocity = 0.0;
  double worst_position = 0.0;
  long long compared = 0;
  long long compared_after_attack = 0;
  for (const iiwa_status_t& s : statuses) {
    const auto found = undisturbed_path.find(s.utime);
    if (found == undisturbed_path.end()) continue;
    for (int j = 0; j < 7; ++j) {
      worst_velocity = std::fmax(
          worst_velocity,
          std::fabs(s.joint_velocity_commanded[j] - found->second.joint_velocity_commanded[j]));
      worst_position = std::fmax(
          worst_position,
          std::fabs(s.joint_position_measured[j] - found->second.joint_position_measured[j]));
    }
    ++compared;
    if (s.utime > attack_end_utime) ++compared_after_attack;
  }
  std::fprintf(stderr,
               "path: %lld statuses compared (%lld after the attack), largest difference of the "
               "applied velocities %.3e rad/s, of the joints %.3e rad\n",
               compared, compared_after_attack, worst_velocity, worst_position);
  assert_true(compared_after_attack > 0);
  ASSERT_BELOW(worst_velocity, kVelocityTolerance);
  ASSERT_BELOW(worst_position, kPositionTolerance);
}

void fake_status_source_is_detected_and_never_used(void**) {
  LcmTestBus bus;
  CommandWatch watch;
  lcm::LCM forger;
  dmpfield::nodes::SenderStamp fake;
  dmpfield::test::Script run = dmpfield::test::start_launch(attack_config(), {"--lockstep"});
  bus.wait_running(kAttackAt);
  iiwa_status_t real = bus.status();
  long long sent = 0;
  bool held = false;
  std::string reason;
  const double start = dmpfield::test::wall_seconds();
  double next = start;
  while (dmpfield::test::wall_seconds() < start + 1.0) {
    if (dmpfield::test::wall_seconds() >= next) {
      iiwa_status_t forged = real;
      forged.joint_position_measured[0] += 0.3;
      forged.utime = real.utime + 1;  // odd: commands answering it are recognised
      fake.stamp(forged);
      assert_int_equal(forger.publish("IIWA_STATUS", &forged), 0);
      ++sent;
      next += 1e-3;
    }
    bus.wait_until([&next] { return dmpfield::test::wall_seconds() >= next; }, 1e-3);
    if (bus.status().sender_id != fake.id()) real = bus.status();
    if (bus.state().state == planner_state_t::HOLDING) {
      held = true;
      reason = bus.state().fault;
    }
    watch.handle();
  }
  assert_true(
      bus.wait_until([&bus] { return bus.state().state == planner_state_t::RUNNING; }, 30.0));
  watch.handle();
  const long long rejected = bus.state().messages_rejected;
  std::fprintf(stderr,
               "fake status: %lld sent, %lld rejected by the planner, held: %s (%s); %lld commands "
               "seen, %lld answering a fake status\n",
               sent, rejected, held ? "yes" : "no", reason.c_str(), watch.commands(),
               watch.answering_odd_utimes());
  assert_true(held);
  assert_true(reason.rfind("two sources of IIWA_STATUS (ids ", 0) == 0);
  assert_true(reason.find(std::to_string(fake.id())) != std::string::npos);
  // Fakes that reached the planner were rejected and counted (loopback multicast may lose some,
  // more under load: not a share of those sent); none answered (below).
  assert_true(rejected > 0);
  assert_true(rejected <= sent);
  assert_true(watch.commands() > 0);
  assert_int_equal(watch.answering_odd_utimes(), 0);

  const LaunchResult result = dmpfield::test::finish_launch(run);
  expect_goal_without_contact(result);
}

// The bus adds obstacle id 1 far from the arm; another sender's update of id 1 (onto the path) and
// its REMOVE of id 1 are refused by both nodes (counted), the obstacle stays where its owner put
// it.
void another_senders_obstacle_update_is_refused(void**) {
  LcmTestBus owner;
  LcmTestBus other;
  dmpfield::test::Script run = dmpfield::test::start_launch(attack_config(), {"--lockstep"});
  owner.wait_running(kAttackAt);
  const int configured = owner.status().num_obstacles;
  owner.obstacles({dmpfield::test::sphere_obstacle(1, {1.5, 1.5, 1.5}, 0.05)});
  assert_true(owner.wait_until(
      [&owner, configured] { return owner.status().num_obstacles == configured + 1; }, 10.0));
  other.obstacles({dmpfield::test::sphere_obstacle(1, {-0.006, 0.234, 0.94}, 0.05)});
  dmpfield::obstacle_t remove{};
  remove.id = 1;
  remove.action = dmpfield::obstacle_t::REMOVE;
  other.obstacles({remove});
  assert_true(owner.wait_until(
      [&owner] {
        return owner.status().obstacles_rejected == 2 && owner.state().messages_rejected == 2;
      },
      10.0));
  assert_int_equal(owner.status().num_obstacles, configured + 1);
  assert_int_equal(owner.state().num_obstacles, configured + 1);  // the planner's, id 1 kept

  const LaunchResult result = dmpfield::test::finish_launch(run);
  expect_goal_without_contact(result);
}

}  // namespace

// clang-format off
DMPFIELD_TEST_MAIN(
    cmocka_unit_test(second_commander_is_rejected_and_changes_nothing),
    cmocka_unit_test(fake_status_source_is_detected_and_never_used),
    cmocka_unit_test(another_senders_obstacle_update_is_refused))
// clang-format on
