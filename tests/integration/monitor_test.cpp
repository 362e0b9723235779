// SPDX-License-Identifier: BSD-3-Clause
// dmp-monitor's statistics in-process (no LCM): the fixed-storage histogram's percentiles, what
// RunMonitor makes of a stream of statuses and planner states, and its JSON.
#include <cmath>
#include <string>
#include <vector>

#include "dmp_monitor/histogram.hpp"
#include "dmp_monitor/run_monitor.hpp"
#include "dmpfield/kinematics/serial_chain.hpp"
#include "integration/json.hpp"
#include "test_support.hpp"

namespace {

using dmpfield::iiwa_status_t;
using dmpfield::planner_state_t;
using dmpfield::SerialChain;
using dmpfield::monitor::Histogram;
using dmpfield::monitor::RunEnd;
using dmpfield::monitor::RunMonitor;
using dmpfield::monitor::RunSummary;
using dmpfield::test::FlatJson;

SerialChain iiwa() {
  return SerialChain::from_urdf_file(dmpfield::test::repo_path("config/robots/iiwa14.urdf"));
}

// A status at sim time t with all joints at q (rad) moving at v (rad/s).
iiwa_status_t status_at(double t, double q, double v) {
  iiwa_status_t s{};
  s.num_joints = 7;
  s.utime = std::llround(t * 1e6);
  s.sim_time = t;
  s.joint_position_measured.assign(7, q);
  s.joint_velocity_estimated.assign(7, v);
  s.joint_velocity_commanded.assign(7, v);
  s.joint_torque_measured.assign(7, 0.0);
  s.flange_clearance = dmpfield::kNoObstacle;
  s.arm_clearance = dmpfield::kNoObstacle;
  return s;
}

planner_state_t state_of(std::int8_t code, double period_error_us, double compute_us) {
  planner_state_t s{};
  s.state = code;
  s.period_error_us = period_error_us;
  s.tick_compute_us = compute_us;
  s.goal_position_error = 0.25;
  s.goal_orientation_error = 0.5;
  return s;
}

void histogram_percentiles_bound_the_samples(void**) {
  Histogram h(1000);
  ASSERT_NEAR(h.percentile(0.99), 0.0, 0.0);
  for (int i = 1; i <= 1000; ++i) h.add(0.5 * i);  // 0.5 .. 500
  assert_int_equal(h.count(), 1000);
  // The 990th smallest sample is 495, in bin [495, 496): the bound is its upper edge.
  ASSERT_NEAR(h.percentile(0.99), 496.0, 0.0);
  ASSERT_NEAR(h.percentile(0.5), 251.0, 0.0);
  ASSERT_NEAR(h.percentile(1.0), 500.0, 0.0);  // capped at the maximum
  ASSERT_NEAR(h.max(), 500.0, 0.0);
}

void histogram_zeros_and_overflow(void**) {
  Histogram zeros(10);
  for (int i = 0; i < 100; ++i) zeros.add(0.0);
  ASSERT_NEAR(zeros.percentile(0.99), 0.0, 0.0);  // exactly 0, e.g. lockstep period errors
  Histogram h(10);
  for (int i = 0; i < 98; ++i) h.add(1.0);
  h.add(250.0);
  h.add(1234.5);
  ASSERT_NEAR(h.percentile(0.98), 2.0, 0.0);
  ASSERT_NEAR(h.percentile(0.99), 1234.5, 0.0);  // in the overflow bin: the maximum
  h.add(-3.0);
  h.add(NAN);
  assert_int_equal(h.count(), 102);
  ASSERT_NEAR(h.max(), 1234.5, 0.0);
}

void monitor_measures_velocity_ratio_and_limit_margin(void**) {
  const SerialChain chain = iiwa();
  RunMonitor monitor(chain);
  monitor.on_status(status_at(0.5, 0.0, 0.0));
  iiwa_status_t s = status_at(0.75, 0.0, 0.0);
  s.joint_velocity_estimated[1] = -0.5 * chain.limits(1).velocity;
  s.joint_position_measured[3] = chain.limits(3).upper - 0.125;
  monitor.on_status(s);
  s = status_at(1.5, 0.0, 0.1);
  s.joint_position_measured[5] = chain.limits(5).lower - 0.01;  // past its limit
  monitor.on_status(s);
  const RunSummary summary = monitor.summary();
  ASSERT_NEAR(summary.max_velocity_ratio, 0.5, 1e-12);
  ASSERT_NEAR(summary.min_limit_margin_rad, -0.01, 1e-12);
  ASSERT_NEAR(summary.duration_s, 1.0, 1e-12);
  assert_true(summary.min_clearance_m == dmpfield::kNoObstacle);  // no obstacle: +inf
  assert_true(summary.min_arm_clearance_m == dmpfield::kNoObstacle);
  assert_int_equal(summary.statuses, 3);
}

void monitor_tracks_clearances_contacts_and_watchdog(void**) {
  RunMonitor monitor(iiwa());
  iiwa_status_t s = status_at(0.0, 0.0, 0.0);
  s.watchdog_engaged = true;  // the simulator holds until the first command
  monitor.on_status(s);
  s.watchdog_engaged = false;
  s.flange_clearance = 0.3;
  s.arm_clearance = 0.2;
  monitor.on_status(s);
  s.flange_clearance = 0.1;
  s.arm_clearance = -0.02;
  s.contacts_total = 4;
  s.watchdog_engaged = true;
  monitor.on_status(s);
  monitor.on_status(s);
  s.watchdog_engaged = false;
  s.flange_clearance = 0.4;
  s.arm_clearance = dmpfield::kNoObstacle;
  s.contacts_total = 9;
  s.commands_rejected = 2;
  monitor.on_status(s);
  const RunSummary summary = monitor.summary();
  ASSERT_NEAR(summary.min_clearance_m, 0.1, 0.0);
  ASSERT_NEAR(summary.min_arm_clearance_m, -0.02, 0.0);
  assert_int_equal(summary.contacts, 9);
  assert_int_equal(summary.commands_rejected, 2);
  assert_int_equal(summary.watchdog_engaged_count, 1);
}

void monitor_ends_on_done_and_keeps_the_last_state(void**) {
  RunMonitor monitor(iiwa());
  monitor.on_planner_state(state_of(planner_state_t::WAITING, 0.0, 0.0));
  monitor.on_planner_state(state_of(planner_state_t::APPROACHING, 500.0, 40.0));
  for (int i = 0; i < 99; ++i)
    monitor.on_planner_state(state_of(planner_state_t::RUNNING, -3.5, 7));
  monitor.on_planner_state(state_of(planner_state_t::RUNNING, 80.0, 9.0));
  for (int i = 0; i < 3; ++i) monitor.on_command();
  assert_false(monitor.finished());
  planner_state_t done = state_of(planner_state_t::DONE, 0.0, 5.0);
  done.goal_position_error = 1e-4;
  done.commands_sent = 3;
  monitor.on_planner_state(done);
  assert_true(monitor.finished());
  monitor.on_planner_state(state_of(planner_state_t::FAULT, 0.0, 5.0));  // after the end
  monitor.finish(RunEnd::kTimeout);
  const RunSummary summary = monitor.summary();
  assert_true(summary.state == RunEnd::kDone);
  ASSERT_NEAR(summary.goal_position_error_m, 1e-4, 0.0);
  // 100 RUNNING ticks: 99 of |-3.5| (bin [3, 4)) and one of 80.
  ASSERT_NEAR(summary.period_error_p99_us, 4.0, 0.0);
  ASSERT_NEAR(summary.tick_compute_max_us, 40.0, 0.0);  // APPROACHING counts, WAITING does not
  assert_int_equal(summary.commands_received, 3);
  assert_int_equal(summary.commands_sent, 3);
  assert_int_equal(dmpfield::monitor::exit_code(summary), 0);
}

// STALLED and GOAL_BLOCKED spans are counted, their reason kept and shown in the progress line.
void monitor_counts_stalls_and_shows_their_reason(void**) {
  RunMonitor monitor(iiwa());
  monitor.on_planner_state(state_of(planner_state_t::RUNNING, 1.0, 5.0));
  planner_state_t stalled = state_of(planner_state_t::STALLED, 1.0, 5.0);
  stalled.fault = "stalled 0.82 m from the goal, obstacle 2 at 0.19 m";
  for (int i = 0; i < 3; ++i) monitor.on_planner_state(stalled);
  assert_true(monitor.progress_line().find("planner stalled (stalled 0.82 m from the goal, "
                                           "obstacle 2 at 0.19 m)") != std::string::npos);
  monitor.on_planner_state(state_of(planner_state_t::RUNNING, 1.0, 5.0));
  assert_true(monitor.progress_line().find("(stalled") == std::string::npos);
  planner_state_t blocked = state_of(planner_state_t::GOAL_BLOCKED, 1.0, 5.0);
  blocked.fault = "goal inside obstacle 3, 0.050 m deep";
  monitor.on_planner_state(blocked);
  monitor.on_planner_state(stalled);
  monitor.on_planner_state(blocked);
  const RunSummary summary = monitor.summary();
  assert_int_equal(summary.stalls, 2);
  assert_int_equal(summary.goals_blocked, 2);
  assert_string_equal(summary.stall_reason.c_str(), "goal inside obstacle 3, 0.050 m deep");
  assert_true(dmpfield::monitor::to_json(summary).find(
                  "\"stall_reason\": \"goal inside obstacle 3, 0.050 m deep\"") !=
              std::string::npos);
}

void monitor_exit_code_needs_done_without_contacts(void**) {
  RunSummary summary;
  summary.state = RunEnd::kDone;
  assert_int_equal(dmpfield::monitor::exit_code(summary), 0);
  summary.contacts = 1;
  assert_int_equal(dmpfield::monitor::exit_code(summary), 1);
  summary.contacts = 0;
  for (RunEnd end : {RunEnd::kFault, RunEnd::kTimeout, RunEnd::kInterrupted, RunEnd::kRunning}) {
    summary.state = end;
    assert_int_equal(dmpfield::monitor::exit_code(summary), 1);
  }
}

void monitor_json_round_trips(void**) {
  RunMonitor monitor(iiwa());
  planner_state_t fault = state_of(planner_state_t::FAULT, 0.0, 12.0);
  fault.fault = "timeout: \"goal\" not\treached";
  fault.messages_rejected = 5;
  monitor.on_planner_state(fault);
  const RunSummary summary = monitor.summary();
  const std::string json = dmpfield::monitor::to_json(summary);
  assert_int_equal(json.find('\n'), std::string::npos);
  const FlatJson parsed(json);
  assert_string_equal(parsed.text("state").c_str(), "fault");
  assert_string_equal(parsed.text("fault").c_str(), fault.fault.c_str());
  ASSERT_NEAR(parsed.number("goal_position_error_m"), 0.25, 0.0);
  ASSERT_NEAR(parsed.number("goal_orientation_error_rad"), 0.5, 0.0);
  ASSERT_NEAR(parsed.number("messages_rejected"), 5.0, 0.0);
  ASSERT_NEAR(parsed.number("tick_compute_max_us"), 12.0, 0.0);
  for (const char* key :
       {"min_clearance_m", "min_arm_clearance_m", "max_velocity_ratio", "min_limit_margin_rad"}) {
    assert_true(parsed.is_null(key));
  }
  for (const char* key : {"contacts", "commands_sent", "commands_received", "period_error_p99_us",
                          "tick_compute_p99_us", "duration_s", "commands_rejected", "overruns",
                          "watchdog_engaged_count"}) {
    assert_true(parsed.has(key) && !parsed.is_null(key));
  }
}

}  // namespace

// clang-format off
DMPFIELD_TEST_MAIN(
    cmocka_unit_test(histogram_percentiles_bound_the_samples),
    cmocka_unit_test(histogram_zeros_and_overflow),
    cmocka_unit_test(monitor_measures_velocity_ratio_and_limit_margin),
    cmocka_unit_test(monitor_tracks_clearances_contacts_and_watchdog),
    cmocka_unit_test(monitor_ends_on_done_and_keeps_the_last_state),
    cmocka_unit_test(monitor_counts_stalls_and_shows_their_reason),
    cmocka_unit_test(monitor_exit_code_needs_done_without_contacts),
    cmocka_unit_test(monitor_json_round_trips))
// clang-format on
