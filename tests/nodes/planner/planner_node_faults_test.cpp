// SPDX-License-Identifier: BSD-3-Clause
// dmp-planner's node through faults of the status stream, in process (memq://, no network), with
// the receipt times given to it: no status for planner.status_timeout puts it in HOLDING (one
// zero command, then none, PLANNER_STATE still published) until statuses come again; a status
// whose utime is not after the last one's is ignored and counted, except after a hold (a
// restarted simulator counts from 0 again).
#include <cstdint>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "dmp_planner/planner_node.hpp"
#include "nodes/planner/resting_status.hpp"
#include "planner/planner_support.hpp"
#include "test_support.hpp"

namespace dmpfield::test {
namespace {

using planner_node::PlannerNode;

constexpr double kDt = 0.001;

// The simulator the tests' statuses come from: one sender id, sequence 1, 2, ...
nodes::SenderStamp& simulator() {
  static nodes::SenderStamp stamp;
  return stamp;
}

// The encoded IIWA_STATUS of an arm at rest at config/sim.yaml's initial_q (plus joint1_offset on
// joint 1, rad), stamped by sender.
std::vector<std::uint8_t> status_bytes(std::int64_t utime, nodes::SenderStamp& sender = simulator(),
                                       double joint1_offset = 0.0) {
  iiwa_status_t status = test::resting_status(utime);
  status.joint_position_measured[0] += joint1_offset;
  sender.stamp(status);
  std::vector<std::uint8_t> bytes(status.getEncodedSize());
  status.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  return bytes;
}

// The node fed one status per tick at 1 kHz from t = 0 to `seconds`; returns the last time.
double feed(PlannerNode& node, double seconds, std::int64_t first_utime = 0) {
  double now = 0.0;
  for (int k = 0; k * kDt < seconds; ++k) {
    now = k * kDt;
    const std::vector<std::uint8_t> bytes = status_bytes(first_utime + k * 1000);
    node.handle_status(bytes.data(), static_cast<int>(bytes.size()), now);
    node.tick(now, 0.0);
  }
  return now;
}

void no_status_for_the_timeout_holds_and_a_new_status_resumes(void**) {
  lcm::LCM lcm("memq://");
  nodes::AsyncLog log;
  PlannerNode node(load_planner_config(repo_path("config/iiwa_6dof.yaml")), lcm, log);
  ASSERT_NEAR(node.status_timeout(), 0.05, 0.0);  // planner.status_timeout's default
  double now = feed(node, 1.0);
  assert_int_equal(node.state().state, planner_state_t::RUNNING);
  const long long sent = node.commands_sent();
  // Ticks without a status: within the timeout the planner goes on with the last one...
  node.tick(now + 0.049, 0.0);
  assert_int_equal(node.state().state, planner_state_t::RUNNING);
  assert_int_equal(node.commands_sent(), sent + 1);
  // ...past it, it holds: a zero command once, then no command, states still published.
  for (int k = 1; k <= 100; ++k) {
    node.tick(now + 0.05 + k * kDt, 0.0);
    assert_int_equal(node.state().state, planner_state_t::HOLDING);
    assert_string_equal(node.state().fault.c_str(), "no IIWA_STATUS for 0.05 s");
  }
  assert_int_equal(node.commands_sent(), sent + 1);
  for (const double v : node.command().joint_velocity) ASSERT_NEAR(v, 0.0, 0.0);
  // The loops' idle path (no status to answer) holds too.
  node.idle(now + 0.2);
  assert_int_equal(node.state().state, planner_state_t::HOLDING);
  // A restarted simulator: utime from 0 again, accepted after the hold; the planner runs again.
  now += 1.0;
  const std::vector<std::uint8_t> bytes = status_bytes(0);
  node.handle_status(bytes.data(), static_cast<int>(bytes.size()), now);
  assert_true(node.status_pending());
  node.tick(now, 0.0);
  assert_int_equal(node.state().state, planner_state_t::RUNNING);
  assert_string_equal(node.state().fault.c_str(), "");
  assert_int_equal(node.commands_sent(), sent + 2);
  assert_int_equal(node.statuses_ignored(), 0);
}

void stale_or_duplicated_status_is_ignored_and_counted(void**) {
  lcm::LCM lcm("memq://");
  nodes::AsyncLog log;
  PlannerNode node(load_planner_config(repo_path("config/iiwa_6dof.yaml")), lcm, log);
  const double now = feed(node, 0.1, 1000000);  // utimes 1.000 .. 1.099 s
  assert_false(node.status_pending());
  for (const std::int64_t utime : {1099000, 1050000, 0}) {  // duplicated, reordered, old
    const std::vector<std::uint8_t> bytes = status_bytes(utime);
    node.handle_status(bytes.data(), static_cast<int>(bytes.size()), now + kDt);
    assert_false(node.status_pending());  // not used
  }
  assert_int_equal(node.statuses_ignored(), 3);
  assert_int_equal(node.rejected(), 0);  // valid messages, only out of order
  node.tick(now + kDt, 0.0);
  assert_int_equal(node.state().statuses_ignored, 3);
  assert_int_equal(node.state().utime, 1099000);  // still answering the last status in order
  // The ignored ones did not refresh the status: the hold comes on time.
  node.tick(now + 0.051, 0.0);
  assert_int_equal(node.state().state, planner_state_t::HOLDING);
}

// A fake simulator (another sender id, joint 1 + 0.3 rad) publishing besides the real one: the
// planner holds, reporting both ids, counts every fake status, never takes its pose; when only
// the followed simulator is heard for status_timeout, it runs again from the measured pose.
void second_status_source_holds_and_is_never_used(void**) {
  lcm::LCM lcm("memq://");
  nodes::AsyncLog log;
  PlannerNode node(load_planner_config(repo_path("config/iiwa_6dof.yaml")), lcm, log);
  double now = feed(node, 1.0);
  assert_int_equal(node.state().state, planner_state_t::RUNNING);
  const double measured_x = node.state().measured_position[0];
  nodes::SenderStamp fake;
  std::int64_t utime = 1000000;
  for (int k = 1; k <= 100; ++k) {
    now += kDt;
    utime += 1000;
    const std::vector<std::uint8_t> forged = status_bytes(utime, fake, 0.3);
    node.handle_status(forged.data(), static_cast<int>(forged.size()), now);
    assert_false(node.status_pending());  // the fake pose is never taken
    const std::vector<std::uint8_t> real = status_bytes(utime);
    node.handle_status(real.data(), static_cast<int>(real.size()), now);
    node.tick(now, 0.0);
    assert_int_equal(node.state().state, planner_state_t::HOLDING);
    for (const double v : node.command().joint_velocity) ASSERT_NEAR(v, 0.0, 0.0);
    ASSERT_NEAR(node.state().measured_position[0], measured_x, 1e-3);
  }
  const std::string reason = node.state().fault;
  assert_true(reason.rfind("two sources of IIWA_STATUS (ids ", 0) == 0);
  assert_true(reason.find(std::to_string(fake.id())) != std::string::npos);
  assert_true(reason.find(std::to_string(simulator().id())) != std::string::npos);
  assert_int_equal(node.rejected(), 100);
  assert_int_equal(node.state().messages_rejected, 100);
  // The fake stops: after status_timeout with the real simulator only, the planner runs again.
  for (int k = 1; k <= 60; ++k) {
    now += kDt;
    utime += 1000;
    const std::vector<std::uint8_t> real = status_bytes(utime);
    node.handle_status(real.data(), static_cast<int>(real.size()), now);
    node.tick(now, 0.0);
  }
  assert_int_equal(node.state().state, planner_state_t::RUNNING);
  assert_int_equal(node.rejected(), 100);
}

// A replayed status (the same sequence again) and one whose utime jumps more than 1 s ahead are
// rejected and counted, never used.
void replayed_or_far_future_status_is_rejected(void**) {
  lcm::LCM lcm("memq://");
  nodes::AsyncLog log;
  PlannerNode node(load_planner_config(repo_path("config/iiwa_6dof.yaml")), lcm, log);
  const double now = feed(node, 0.1);
  const std::vector<std::uint8_t> last = status_bytes(100000);
  node.handle_status(last.data(), static_cast<int>(last.size()), now + kDt);
  node.tick(now + kDt, 0.0);
  node.handle_status(last.data(), static_cast<int>(last.size()), now + 2 * kDt);  // replayed
  assert_false(node.status_pending());
  const std::vector<std::uint8_t> future = status_bytes(100000 + 1000001);
  node.handle_status(future.data(), static_cast<int>(future.size()), now + 2 * kDt);
  assert_false(node.status_pending());
  assert_int_equal(node.rejected(), 2);
  const std::vector<std::uint8_t> next = status_bytes(101000);
  node.handle_status(next.data(), static_cast<int>(next.size()), now + 2 * kDt);
  assert_true(node.status_pending());
  node.tick(now + 2 * kDt, 0.0);
  assert_int_equal(node.state().messages_rejected, 2);
  assert_int_equal(node.state().utime, 101000);
}

}  // namespace
}  // namespace dmpfield::test

using namespace dmpfield::test;
DMPFIELD_TEST_MAIN(cmocka_unit_test(no_status_for_the_timeout_holds_and_a_new_status_resumes),
                   cmocka_unit_test(stale_or_duplicated_status_is_ignored_and_counted),
                   cmocka_unit_test(second_status_source_holds_and_is_never_used),
                   cmocka_unit_test(replayed_or_far_future_status_is_rejected))
