// SPDX-License-Identifier: BSD-3-Clause
// The nodes' translators and their one receiving path, without a bus: the simulator's status
// (dmpfield and Drake) decodes to the same planner measurement as the state it came from; a
// planner velocity command arrives as it was sent; NaN and a wrong joint count are rejected with
// a reason that names the field; a keyed Receiver counts each rejection reason once, logs it with
// its reason, and hands over only what passes.
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "common/async_log.hpp"
#include "common/drake_iiwa.hpp"
#include "common/publisher.hpp"
#include "common/receiver.hpp"
#include "dmp_planner/planner_rejections.hpp"
#include "dmp_planner/translators.hpp"
#include "iiwa_sim/drake_driver.hpp"
#include "iiwa_sim/sim_translators.hpp"
#include "test_support.hpp"

namespace dmpfield::test {
namespace {

using planner_node::kAuthFirst;
using planner_node::kRejectionKinds;
using planner_node::kRejectionNames;
using planner_node::kStatusInvalid;

constexpr int kJoints = 7;

// A simulator state with distinct, non-round values on every joint.
sim::SimState some_state() {
  sim::SimState state;
  state.sim_time = 1.234567;
  state.q = Eigen::VectorXd::LinSpaced(kJoints, -1.1, 0.9);
  state.qd = Eigen::VectorXd::LinSpaced(kJoints, 0.31, -0.27);
  state.qd_target = 0.5 * state.qd;
  state.tau = Eigen::VectorXd::LinSpaced(kJoints, 3.0, -7.0);
  return state;
}

iiwa_status_t sized_status() {
  iiwa_status_t status{};  // zeros: the mac of an unsigned message among them
  status.num_joints = kJoints;
  status.joint_position_measured.assign(kJoints, 0.0);
  status.joint_velocity_estimated.assign(kJoints, 0.0);
  status.joint_velocity_commanded.assign(kJoints, 0.0);
  status.joint_torque_measured.assign(kJoints, 0.0);
  return status;
}

template <class Message>
std::vector<std::uint8_t> encode(const Message& message, const nodes::MessageKey* key = nullptr,
                                 const char* channel = "IIWA_STATUS") {
  std::vector<std::uint8_t> bytes(message.getEncodedSize());
  const int size = nodes::encode_signed(message, bytes.data(), static_cast<int>(bytes.size()),
                                        channel, key, key ? nodes::unix_utime_now() : 0);
  assert_int_equal(size, static_cast<int>(bytes.size()));
  return bytes;
}

// The planner side of a node: its rejection kinds, counted in `count`.
struct PlannerSide {
  nodes::AsyncLog log;
  nodes::RefusalCount count;
  nodes::Rejections rejections{log, "test", kRejectionNames, kRejectionKinds, kAuthFirst};
};

template <class Message>
const Message* receive(nodes::Receiver<Message>& in, const std::vector<std::uint8_t>& bytes) {
  return in.receive(bytes.data(), static_cast<int>(bytes.size()), nodes::unix_utime_now());
}

void sim_status_decodes_to_the_state_it_came_from(void**) {
  const sim::SimState state = some_state();
  iiwa_status_t status = sized_status();
  sim::to_iiwa_status(state, sim::StatusCounts{3, 4}, status);
  status.sender_id = 17;
  status.sequence = 1;
  PlannerSide side;
  nodes::Receiver<iiwa_status_t> in(side.rejections, "IIWA_STATUS", side.count, kStatusInvalid,
                                    nullptr, false, kJoints);
  const iiwa_status_t* got = receive(in, encode(status));
  assert_non_null(got);
  Eigen::VectorXd q(kJoints), dq(kJoints);
  planner_node::read_measurement(*got, q, dq);
  for (int j = 0; j < kJoints; ++j) {
    assert_true(q[j] == state.q[j]);  // doubles cross the wire exactly
    assert_true(dq[j] == state.qd[j]);
  }
  assert_true(got->utime == sim::status_utime(state));
  assert_int_equal(got->commands_rejected, 3);
  assert_int_equal(got->obstacles_rejected, 4);
  assert_int_equal(side.count.value, 0);
}

void drake_and_dmpfield_status_give_the_same_measurement(void**) {
  const sim::SimState state = some_state();
  iiwa_status_t status = sized_status();
  sim::to_iiwa_status(state, {}, status);
  ::drake::lcmt_iiwa_status drake_status{};
  drake_status.num_joints = kJoints;
  for (std::vector<double>* array : nodes::drake_status_arrays(drake_status)) {
    array->assign(kJoints, 0.0);
  }
  const sim::DrakeDriver driver(Eigen::VectorXd::Constant(kJoints, -2.9),
                                Eigen::VectorXd::Constant(kJoints, 2.9), state.q, 1e-3,
                                nodes::kDrakeStatusPeriod);
  drake_status.utime = sim::status_utime(state);
  driver.fill_status(state, drake_status);

  PlannerSide side;
  nodes::Receiver<iiwa_status_t> in(side.rejections, "IIWA_STATUS", side.count, kStatusInvalid,
                                    nullptr, false, kJoints);
  nodes::Receiver<::drake::lcmt_iiwa_status> drake_in(side.rejections, "IIWA_STATUS", side.count,
                                                      kStatusInvalid, nullptr, false, kJoints);
  const iiwa_status_t* got = receive(in, encode(status));
  const ::drake::lcmt_iiwa_status* drake_got = receive(drake_in, encode(drake_status));
  assert_non_null(got);
  assert_non_null(drake_got);
  Eigen::VectorXd q(kJoints), dq(kJoints), drake_q(kJoints), drake_dq(kJoints);
  planner_node::read_measurement(*got, q, dq);
  planner_node::read_measurement(*drake_got, drake_q, drake_dq);
  assert_true(q == drake_q);
  assert_true(dq == drake_dq);
  assert_true(got->utime == drake_got->utime);
}

void velocity_command_arrives_as_sent(void**) {
  iiwa_command_t command{};
  command.num_joints = kJoints;
  command.joint_velocity.assign(kJoints, 0.0);
  const Eigen::VectorXd v = Eigen::VectorXd::LinSpaced(kJoints, -0.7, 0.45);
  planner_node::to_velocity_command(v, 123456, 120000, command);
  command.sender_id = 5;
  command.sequence = 9;
  PlannerSide side;
  nodes::Receiver<iiwa_command_t> in(side.rejections, "IIWA_COMMAND", side.count, kStatusInvalid,
                                     nullptr, false, kJoints);
  const iiwa_command_t* got = receive(in, encode(command, nullptr, "IIWA_COMMAND"));
  assert_non_null(got);
  for (int j = 0; j < kJoints; ++j) assert_true(got->joint_velocity[j] == v[j]);
  assert_true(got->utime == 123456);
  assert_true(got->status_utime == 120000);
}

void nan_and_wrong_joint_count_are_rejected_with_the_field(void**) {
  iiwa_status_t status = sized_status();
  sim::to_iiwa_status(some_state(), {}, status);
  status.joint_position_measured[3] = std::numeric_limits<double>::quiet_NaN();
  const std::vector<std::uint8_t> nan_bytes = encode(status);
  iiwa_status_t decoded{};
  const nodes::MessageCheck nan_check =
      nodes::decode_message(nan_bytes.data(), static_cast<int>(nan_bytes.size()), kJoints, decoded);
  assert_false(nan_check.ok());
  assert_non_null(std::strstr(nodes::describe(nan_check).c_str(), "joint_position_measured"));

  iiwa_command_t command{};
  command.num_joints = kJoints - 1;
  command.joint_velocity.assign(kJoints - 1, 0.1);
  const std::vector<std::uint8_t> short_bytes = encode(command, nullptr, "IIWA_COMMAND");
  iiwa_command_t short_decoded{};
  const nodes::MessageCheck short_check = nodes::decode_message(
      short_bytes.data(), static_cast<int>(short_bytes.size()), kJoints, short_decoded);
  assert_false(short_check.ok());
  assert_non_null(std::strstr(nodes::describe(short_check).c_str(), "num_joints"));

  // Through a receiver: neither is handed over; each counts once as the invalid kind.
  PlannerSide side;
  nodes::Receiver<iiwa_status_t> in(side.rejections, "IIWA_STATUS", side.count, kStatusInvalid,
                                    nullptr, false, kJoints);
  nodes::Receiver<iiwa_command_t> command_in(side.rejections, "IIWA_COMMAND", side.count,
                                             kStatusInvalid, nullptr, false, kJoints);
  assert_null(receive(in, nan_bytes));
  assert_null(receive(command_in, short_bytes));
  assert_int_equal(side.count.value, 2);
  assert_int_equal(side.rejections.kinds().total(kStatusInvalid), 2);
}

// Runs `body` with stderr going to a file; returns what was written to it.
template <class Body>
std::string captured_stderr(Body body) {
  std::fflush(stderr);
  FILE* file = std::tmpfile();
  assert_non_null(file);
  const int saved = dup(fileno(stderr));
  dup2(fileno(file), fileno(stderr));
  body();
  std::fflush(stderr);
  dup2(saved, fileno(stderr));
  close(saved);
  std::string text;
  std::rewind(file);
  char chunk[512];
  for (std::size_t n; (n = std::fread(chunk, 1, sizeof(chunk), file)) > 0;) text.append(chunk, n);
  std::fclose(file);
  return text;
}

void keyed_receiver_counts_each_reason_once(void**) {
  const unsigned char secret[32] = {1,  2,  3,  4,  5,  6,  7,  8,  9,  10, 11, 12, 13, 14, 15, 16,
                                    17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30, 31, 32};
  const unsigned char other_secret[32] = {9};
  auto key = std::make_shared<const nodes::MessageKey>(secret, sizeof(secret));
  const nodes::MessageKey other(other_secret, sizeof(other_secret));
  iiwa_status_t status = sized_status();
  sim::to_iiwa_status(some_state(), {}, status);
  status.sender_id = 77;
  status.sequence = 1;
  const std::vector<std::uint8_t> good = encode(status, key.get());
  const std::vector<std::uint8_t> unsigned_bytes = encode(status);
  const std::vector<std::uint8_t> other_key = encode(status, &other);
  status.joint_velocity_estimated[0] = std::numeric_limits<double>::infinity();
  status.sequence = 2;
  const std::vector<std::uint8_t> invalid = encode(status, key.get());

  long long accepted = 0;
  nodes::RefusalCount count;
  long long kind_totals[kRejectionKinds] = {};
  const std::string log = captured_stderr([&] {
    nodes::AsyncLog async_log;
    nodes::Rejections rejections(async_log, "test", kRejectionNames, kRejectionKinds, kAuthFirst);
    nodes::Receiver<iiwa_status_t> in(rejections, "IIWA_STATUS", count, kStatusInvalid, key, false,
                                      kJoints);
    for (const auto* bytes : {&good, &unsigned_bytes, &other_key, &good, &invalid}) {
      if (receive(in, *bytes) != nullptr) ++accepted;
    }
    for (int kind = 0; kind < kRejectionKinds; ++kind) {
      kind_totals[kind] = rejections.kinds().total(kind);
    }
  });  // the log's writer has written everything when it is gone
  assert_int_equal(accepted, 1);
  assert_int_equal(count.value, 4);
  const int unsigned_kind = kAuthFirst + nodes::auth_kind(nodes::AuthFault::kUnsigned);
  const int bad_mac_kind = kAuthFirst + nodes::auth_kind(nodes::AuthFault::kBadMac);
  const int replay_kind = kAuthFirst + nodes::auth_kind(nodes::AuthFault::kReplay);
  for (int kind = 0; kind < kRejectionKinds; ++kind) {
    const bool expected = kind == unsigned_kind || kind == bad_mac_kind || kind == replay_kind ||
                          kind == kStatusInvalid;
    assert_int_equal(kind_totals[kind], expected ? 1 : 0);
  }
  // One line per refusal, each naming the channel and its reason.
  assert_non_null(std::strstr(log.c_str(), "test: rejected IIWA_STATUS: not signed"));
  assert_non_null(std::strstr(log.c_str(), "test: rejected IIWA_STATUS: mac does not verify"));
  assert_non_null(std::strstr(log.c_str(), "test: rejected IIWA_STATUS: replayed or reordered"));
  assert_non_null(std::strstr(log.c_str(), "joint_velocity_estimated"));
}

}  // namespace
}  // namespace dmpfield::test

using namespace dmpfield::test;
DMPFIELD_TEST_MAIN(cmocka_unit_test(sim_status_decodes_to_the_state_it_came_from),
                   cmocka_unit_test(drake_and_dmpfield_status_give_the_same_measurement),
                   cmocka_unit_test(velocity_command_arrives_as_sent),
                   cmocka_unit_test(nan_and_wrong_joint_count_are_rejected_with_the_field),
                   cmocka_unit_test(keyed_receiver_counts_each_reason_once))
