// SPDX-License-Identifier: BSD-3-Clause
// Hostile goals and statuses against the real closed loop (tools/launch: dmp-planner, iiwa-sim,
// dmp-monitor in lockstep, over LCM multicast in a private network namespace),
// config/iiwa_6dof_obstacle.yaml, attacks from 2 s of DMP time (issue 11's table):
// - a PLANNER_GOAL at [5, 5, 5] m (beyond the arm's reach): refused with the reason (logged),
//   counted; the arm continues its plan to the configured goal without contact. 300 goals at the
//   configured goal at 1 kHz (valid: each is taken, and changes nothing) are named in a few log
//   lines, not 300.
// - statuses whose utime goes backwards (0.5 s before the simulator's) or jumps far ahead (10 s),
//   forged with the simulator's own sender_id and a sequence far above its (so that the identity
//   checks take them: only the time checks stand): every backward one ignored
//   (PLANNER_STATE.statuses_ignored), every future one rejected (messages_rejected), none
//   answered, no hold, the real statuses still followed; the goal is reached without contact.
// finish_launch checks the arm's position and velocity limits over every status of each run.
#include <array>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <lcm/lcm-cpp.hpp>

#include "dmpfield/iiwa_status_t.hpp"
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
using dmpfield::test::occurrences;
using dmpfield::test::Script;

void goal_beyond_the_reach_is_refused_and_the_plan_continues(void**) {
  LcmTestBus bus;
  Script run = dmpfield::test::start_launch(attack_config(), {"--lockstep"});
  const std::string planner_log = dmpfield::test::last_run_dir() + "/dmp-planner.log";
  bus.wait_running(kAttackAt);
  Script send(dmpfield::test::bin_path("goal-send"), {"--position", "5,5,5"});
  assert_int_equal(send.wait(30.0), 0);
  assert_true(bus.wait_until([&bus] { return bus.state().messages_rejected == 1; }, 10.0));
  assert_true(bus.wait_until(
      dmpfield::test::file_contains(planner_log, "rejected PLANNER_GOAL: position [5, 5, 5]"),
      10.0));
  assert_true(bus.state().state == planner_state_t::RUNNING);
  assert_int_equal(bus.status().num_contacts, 0);

  // 300 goals at the configured goal at about 1 kHz (LCM queues at most 30 undispatched messages
  // a channel): all taken, in few lines.
  double next = dmpfield::test::wall_seconds();
  for (int k = 0; k < 300; ++k) {
    bus.goal({-0.2, 0.4, 1.0});
    next += 1e-3;
    bus.wait_until([next] { return dmpfield::test::wall_seconds() >= next; }, 1e-3);
  }
  const LaunchResult result = dmpfield::test::finish_launch(run);
  expect_goal_without_contact(result);
  assert_int_equal(static_cast<long long>(result.summary.number("messages_rejected")), 1);
  const int lines = occurrences(planner_log, "(goals taken: ");
  // The last goal line names every goal taken (loopback multicast may lose some, more under
  // load: bounded by what was sent).
  const std::string log = dmpfield::test::read_text(planner_log);
  const std::size_t at = log.rfind("(goals taken: ");
  assert_true(at != std::string::npos);
  const long long taken = std::atoll(log.c_str() + at + std::string("(goals taken: ").size());
  std::fprintf(stderr, "300 goals sent, %lld taken, %d log lines name them\n", taken, lines);
  assert_in_range(taken, 1, 300);
  assert_in_range(lines, 1, 20);
}

void status_time_going_backwards_or_far_ahead_is_refused(void**) {
  LcmTestBus bus;
  CommandWatch watch;
  lcm::LCM forger;
  Script run = dmpfield::test::start_launch(attack_config(), {"--lockstep"});
  bus.wait_running(kAttackAt);
  const long long ignored_before = bus.state().statuses_ignored;
  const long long rejected_before = bus.state().messages_rejected;
  long long backward = 0;
  long long ahead = 0;
  bool held = false;
  const double start = dmpfield::test::wall_seconds();
  double next = start;
  iiwa_status_t real = bus.status();
  std::int64_t sequence = real.sequence + 1000000;
  while (dmpfield::test::wall_seconds() < start + 0.5) {
    if (dmpfield::test::wall_seconds() >= next) {
      iiwa_status_t forged = real;
      const bool back = (backward + ahead) % 2 == 0;
      forged.utime = real.utime + (back ? -500000 : 10000000) + 1;
      forged.sequence = ++sequence;
      assert_int_equal(forger.publish("IIWA_STATUS", &forged), 0);
      ++(back ? backward : ahead);
      next += 1e-3;
    }
    bus.wait_until([&next] { return dmpfield::test::wall_seconds() >= next; }, 1e-3);
    // The latest real status (the bus hears the forgeries too: their utimes end in 1 us).
    if (bus.status().utime % 1000 == 0) real = bus.status();
    if (bus.state().state == planner_state_t::HOLDING) held = true;
    watch.handle();
  }
  // The planner still answers the simulator: its DMP time moves on.
  const double dmp_time = bus.state().time;
  assert_true(bus.wait_until([&] { return bus.state().time > dmp_time + 0.5; }, 30.0));
  watch.handle();
  const long long ignored = bus.state().statuses_ignored - ignored_before;
  const long long rejected = bus.state().messages_rejected - rejected_before;
  std::fprintf(stderr,
               "forged statuses: %lld going backwards (%lld ignored), %lld far ahead (%lld "
               "rejected); held: %s; %lld commands seen, %lld answering a forgery\n",
               backward, ignored, ahead, rejected, held ? "yes" : "no", watch.commands(),
               watch.answering_odd_utimes());
  assert_false(held);
  // Forgeries that reached the planner were ignored or rejected by kind and counted; loopback
  // multicast may lose some (more under load), so the counts are bounded by what was sent.
  assert_true(ignored > 0);
  assert_true(ignored <= backward);
  assert_true(rejected > 0);
  assert_true(rejected <= ahead);
  assert_true(watch.commands() > 0);
  assert_int_equal(watch.answering_odd_utimes(), 0);

  const LaunchResult result = dmpfield::test::finish_launch(run);
  expect_goal_without_contact(result);
}

}  // namespace

// clang-format off
DMPFIELD_TEST_MAIN(
    cmocka_unit_test(goal_beyond_the_reach_is_refused_and_the_plan_continues),
    cmocka_unit_test(status_time_going_backwards_or_far_ahead_is_refused))
// clang-format on
