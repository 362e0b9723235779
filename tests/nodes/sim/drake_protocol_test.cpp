// SPDX-License-Identifier: BSD-3-Clause
// Drake's iiwa protocol in the nodes: the checks of drake.lcmt_iiwa_status / lcmt_iiwa_command
// (message_checks.hpp), the type of a message by its fingerprint and the log text naming the
// other protocol, and iiwa-sim's DrakeDriver (hold before the first command, one status period
// to a new command, the limits minus 1 degree).
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "common/drake_iiwa.hpp"
#include "common/message_checks.hpp"
#include "iiwa_sim/drake_driver.hpp"
#include "sim/sim_fixtures.hpp"
#include "test_support.hpp"

namespace {

using dmpfield::nodes::MessageCheck;
using dmpfield::nodes::MessageFault;
using DrakeCommand = ::drake::lcmt_iiwa_command;
using DrakeStatus = ::drake::lcmt_iiwa_status;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

template <class Message>
std::vector<std::uint8_t> encode(const Message& msg) {
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(msg.getEncodedSize()));
  assert_true(msg.encode(bytes.data(), 0, static_cast<int>(bytes.size())) > 0);
  return bytes;
}

DrakeCommand valid_command() {
  DrakeCommand msg{};
  msg.utime = 5000;
  msg.num_joints = 7;
  msg.joint_position.assign(7, 0.1);
  msg.num_torques = 0;
  return msg;
}

DrakeStatus valid_status() {
  DrakeStatus msg{};
  msg.utime = 5000;
  msg.num_joints = 7;
  for (std::vector<double>* array :
       {&msg.joint_position_measured, &msg.joint_velocity_estimated, &msg.joint_position_commanded,
        &msg.joint_position_ipo, &msg.joint_torque_measured, &msg.joint_torque_commanded,
        &msg.joint_torque_external}) {
    array->assign(7, 0.2);
  }
  return msg;
}

void expect(const MessageCheck& check, MessageFault fault, const std::string& field) {
  if (check.fault != fault || field != check.field) {
    std::fprintf(stderr, "unexpected: %s\n", dmpfield::nodes::describe(check).c_str());
    fail();
  }
}

void drake_command_checks(void**) {
  assert_true(dmpfield::nodes::check_drake_iiwa_command(valid_command(), 7).ok());
  DrakeCommand msg = valid_command();
  msg.num_joints = 6;
  msg.joint_position.resize(6);
  expect(dmpfield::nodes::check_drake_iiwa_command(msg, 7), MessageFault::kCountMismatch,
         "num_joints");
  msg = valid_command();
  msg.joint_position[3] = kNaN;
  expect(dmpfield::nodes::check_drake_iiwa_command(msg, 7), MessageFault::kNonFinite,
         "joint_position");
  msg = valid_command();
  msg.num_torques = 3;
  msg.joint_torque.assign(3, 0.0);
  expect(dmpfield::nodes::check_drake_iiwa_command(msg, 7), MessageFault::kCountMismatch,
         "num_torques");
  msg.num_torques = 7;
  msg.joint_torque.assign(7, 0.0);
  assert_true(dmpfield::nodes::check_drake_iiwa_command(msg, 7).ok());
  msg.joint_torque[6] = INFINITY;
  expect(dmpfield::nodes::check_drake_iiwa_command(msg, 7), MessageFault::kNonFinite,
         "joint_torque");
}

void drake_status_checks(void**) {
  assert_true(dmpfield::nodes::check_drake_iiwa_status(valid_status(), 7).ok());
  DrakeStatus msg = valid_status();
  msg.joint_velocity_estimated[2] = kNaN;
  expect(dmpfield::nodes::check_drake_iiwa_status(msg, 7), MessageFault::kNonFinite,
         "joint_velocity_estimated");
  msg = valid_status();
  msg.joint_position_measured[0] = -INFINITY;
  expect(dmpfield::nodes::check_drake_iiwa_status(msg, 7), MessageFault::kNonFinite,
         "joint_position_measured");
  msg = valid_status();
  msg.joint_position_ipo[0] = kNaN;  // not used by the planner
  assert_true(dmpfield::nodes::check_drake_iiwa_status(msg, 7).ok());
  expect(dmpfield::nodes::check_drake_iiwa_status(valid_status(), 6), MessageFault::kCountMismatch,
         "num_joints");
}

// Overwrites the big-endian int32 at byte offset of an encoded message.
void set_int32(std::vector<std::uint8_t>& bytes, std::size_t offset, std::int32_t count) {
  const auto value = static_cast<std::uint32_t>(count);
  for (int i = 0; i < 4; ++i) bytes[offset + i] = static_cast<std::uint8_t>(value >> (24 - 8 * i));
}

void drake_command_counts_are_bounded(void**) {
  std::vector<std::uint8_t> bytes = encode(valid_command());
  DrakeCommand received{};
  const int size = static_cast<int>(bytes.size());
  assert_true(dmpfield::nodes::receive_drake_iiwa_command(bytes.data(), size, 7, received).ok());
  const std::size_t torques_at = 16 + 4 + 7 * 8;
  for (const std::int32_t count : {-1, -2147483647, 1, 1 << 30}) {
    std::vector<std::uint8_t> bad = bytes;
    set_int32(bad, torques_at, count);
    expect(dmpfield::nodes::receive_drake_iiwa_command(bad.data(), size, 7, received),
           MessageFault::kUndecodable, "drake.lcmt_iiwa_command");
    bad = bytes;
    set_int32(bad, 16, count);
    expect(dmpfield::nodes::receive_drake_iiwa_command(bad.data(), size, 7, received),
           MessageFault::kUndecodable, "drake.lcmt_iiwa_command");
  }
  std::vector<std::uint8_t> status = encode(valid_status());
  DrakeStatus status_received{};
  assert_true(dmpfield::nodes::receive_drake_iiwa_status(
                  status.data(), static_cast<int>(status.size()), 7, status_received)
                  .ok());
  set_int32(status, 16, 1 << 30);
  expect(dmpfield::nodes::receive_drake_iiwa_status(status.data(), static_cast<int>(status.size()),
                                                    7, status_received),
         MessageFault::kUndecodable, "drake.lcmt_iiwa_status");
}

void types_by_fingerprint(void**) {
  dmpfield::iiwa_status_t status{};
  dmpfield::iiwa_command_t command{};
  const std::vector<std::uint8_t> drake_status = encode(valid_status());
  const std::vector<std::uint8_t> drake_command = encode(valid_command());
  const std::vector<std::uint8_t> own_status = encode(status);
  const std::vector<std::uint8_t> own_command = encode(command);
  const auto name = [](const std::vector<std::uint8_t>& bytes) {
    const char* type =
        dmpfield::nodes::lcm_type_by_fingerprint(bytes.data(), static_cast<int>(bytes.size()));
    return std::string(type == nullptr ? "(none)" : type);
  };
  assert_string_equal(name(drake_status).c_str(), "drake.lcmt_iiwa_status");
  assert_string_equal(name(drake_command).c_str(), "drake.lcmt_iiwa_command");
  assert_string_equal(name(own_status).c_str(), "dmpfield.iiwa_status_t");
  assert_string_equal(name(own_command).c_str(), "dmpfield.iiwa_command_t");
  assert_string_equal(name(std::vector<std::uint8_t>(32, 0x5a)).c_str(), "(none)");
  assert_string_equal(name(std::vector<std::uint8_t>(4, 0)).c_str(), "(none)");
}

void other_protocol_is_named(void**) {
  const std::vector<std::uint8_t> drake_status = encode(valid_status());
  dmpfield::iiwa_status_t own{};
  const MessageCheck check = dmpfield::nodes::receive_iiwa_status(
      drake_status.data(), static_cast<int>(drake_status.size()), 7, own);
  assert_int_equal(static_cast<int>(check.fault), static_cast<int>(MessageFault::kUndecodable));
  const std::string text = dmpfield::nodes::describe_received(
      check, drake_status.data(), static_cast<int>(drake_status.size()));
  std::fprintf(stderr, "%s\n", text.c_str());
  assert_true(text.find("it is a drake.lcmt_iiwa_status message") != std::string::npos);
  assert_true(text.find("other protocol (drake)") != std::string::npos);

  dmpfield::iiwa_command_t command{};
  const std::vector<std::uint8_t> own_command = encode(command);
  DrakeCommand received{};
  const MessageCheck drake_check = dmpfield::nodes::receive_drake_iiwa_command(
      own_command.data(), static_cast<int>(own_command.size()), 7, received);
  const std::string drake_text = dmpfield::nodes::describe_received(
      drake_check, own_command.data(), static_cast<int>(own_command.size()));
  std::fprintf(stderr, "%s\n", drake_text.c_str());
  assert_true(drake_text.find("it is a dmpfield.iiwa_command_t message") != std::string::npos);
  assert_true(drake_text.find("other protocol (dmpfield)") != std::string::npos);

  std::vector<std::uint8_t> truncated = encode(valid_status());
  truncated.resize(40);
  DrakeStatus status{};
  const MessageCheck malformed = dmpfield::nodes::receive_drake_iiwa_status(
      truncated.data(), static_cast<int>(truncated.size()), 7, status);
  const std::string malformed_text = dmpfield::nodes::describe_received(
      malformed, truncated.data(), static_cast<int>(truncated.size()));
  std::fprintf(stderr, "%s\n", malformed_text.c_str());
  assert_true(malformed_text.find("a malformed drake.lcmt_iiwa_status") != std::string::npos);
}

dmpfield::sim::DrakeDriver make_driver() {
  const dmpfield::sim::ArmModel& model = dmpfield::test::iiwa_model();
  return dmpfield::sim::DrakeDriver(model.chain.lower_limits(), model.chain.upper_limits(),
                                    dmpfield::test::start_q(), 1e-3,
                                    dmpfield::nodes::kDrakeStatusPeriod);
}

void driver_holds_then_reaches_a_command_in_one_period(void**) {
  dmpfield::sim::DrakeDriver driver = make_driver();
  Eigen::VectorXd q = dmpfield::test::start_q();
  assert_false(driver.commanded());
  ASSERT_NEAR(driver.velocity_targets(q).norm(), 0.0, 0.0);  // holds the start pose
  Eigen::VectorXd command = q;
  command[3] += 0.005;
  assert_int_equal(driver.accept(command.data()), 0);
  assert_true(driver.commanded());
  // An ideal velocity-following joint: one status period (5 steps) to the command.
  for (int step = 0; step < 5; ++step) {
    const Eigen::VectorXd& v = driver.velocity_targets(q);
    ASSERT_NEAR(v[3], 1.0, 1e-9);  // 0.005 rad in 5 ms
    q += v * 1e-3;
  }
  ASSERT_NEAR((q - command).norm(), 0.0, 1e-12);
  for (int step = 0; step < 100; ++step) {  // then it holds it
    q += driver.velocity_targets(q) * 1e-3;
  }
  ASSERT_NEAR((q - command).norm(), 0.0, 1e-12);
  // A disturbance is servoed back to the held command.
  q[0] += 0.01;
  for (int step = 0; step < 200; ++step) q += driver.velocity_targets(q) * 1e-3;
  assert_true((q - command).norm() < 1e-9);
}

void driver_clamps_to_limits_minus_one_degree(void**) {
  dmpfield::sim::DrakeDriver driver = make_driver();
  const dmpfield::sim::ArmModel& model = dmpfield::test::iiwa_model();
  Eigen::VectorXd command = dmpfield::test::start_q();
  command[1] = 3.0;   // past 2.0944
  command[6] = -4.0;  // past -3.05433
  assert_int_equal(driver.accept(command.data()), 2);
  dmpfield::sim::SimState state;
  state.q = dmpfield::test::start_q();
  state.qd = Eigen::VectorXd::Zero(7);
  state.tau = Eigen::VectorXd::Constant(7, 2.0);
  DrakeStatus status = valid_status();
  driver.fill_status(state, status);
  const double margin = M_PI / 180.0;
  ASSERT_NEAR(status.joint_position_commanded[1], model.chain.upper_limits()[1] - margin, 1e-12);
  ASSERT_NEAR(status.joint_position_commanded[6], model.chain.lower_limits()[6] + margin, 1e-12);
  ASSERT_NEAR(status.joint_position_commanded[0], command[0], 0.0);
  ASSERT_NEAR(status.joint_torque_measured[2], -2.0, 0.0);  // Drake's sign in the status
}

}  // namespace

// clang-format off
DMPFIELD_TEST_MAIN(
    cmocka_unit_test(drake_command_checks),
    cmocka_unit_test(drake_status_checks),
    cmocka_unit_test(drake_command_counts_are_bounded),
    cmocka_unit_test(types_by_fingerprint),
    cmocka_unit_test(other_protocol_is_named),
    cmocka_unit_test(driver_holds_then_reaches_a_command_in_one_period),
    cmocka_unit_test(driver_clamps_to_limits_minus_one_degree))
// clang-format on
