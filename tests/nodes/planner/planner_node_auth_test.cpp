// SPDX-License-Identifier: BSD-3-Clause
// dmp-planner's node with and without a key, in process (memq://, no network): a keyed planner
// takes IIWA_STATUS, OBSTACLES and PLANNER_GOAL only when signed with its key, fresh and not
// replayed (each refusal counted in messages_rejected), and signs its commands; an unkeyed one
// ignores the mac but still refuses a replayed obstacle or goal message; a key with the drake
// protocol is refused.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "common/message_auth.hpp"
#include "common/obstacle_messages.hpp"
#include "dmp_planner/planner_node.hpp"
#include "nodes/planner/resting_status.hpp"
#include "planner/planner_support.hpp"
#include "test_support.hpp"

namespace dmpfield::test {
namespace {

using nodes::MessageKey;
using planner_node::PlannerNode;

std::shared_ptr<const MessageKey> key_of(unsigned char first) {
  unsigned char bytes[32];
  for (int i = 0; i < 32; ++i) bytes[i] = static_cast<unsigned char>(first + 3 * i);
  return std::make_shared<const MessageKey>(bytes, sizeof(bytes));
}

// msg encoded and, with a key, signed for channel at unix time `at` (us; 0: now).
template <class Message>
std::vector<std::uint8_t> signed_bytes(const Message& msg, const char* channel,
                                       const MessageKey* key, std::int64_t at = 0) {
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(msg.getEncodedSize()));
  nodes::encode_signed(msg, bytes.data(), static_cast<int>(bytes.size()), channel, key,
                       at != 0 ? at : nodes::unix_utime_now());
  return bytes;
}

iiwa_status_t status_at(std::int64_t utime, nodes::SenderStamp& sender) {
  iiwa_status_t status = test::resting_status(utime);
  sender.stamp(status);
  return status;
}

obstacles_t far_obstacle(int id, nodes::SenderStamp& sender) {
  obstacles_t msg{};
  msg.num_obstacles = 1;
  msg.obstacles.resize(1);
  msg.obstacles[0].id = id;
  msg.obstacles[0].position[0] = 1.5;
  msg.obstacles[0].position[1] = 1.5;
  msg.obstacles[0].position[2] = 1.5;
  msg.obstacles[0].radius = 0.05;
  sender.stamp(msg);
  return msg;
}

planner_goal_t goal_message(nodes::SenderStamp& sender) {
  planner_goal_t goal{};
  goal.position[0] = 0.4;
  goal.position[1] = 0.1;
  goal.position[2] = 0.8;
  goal.orientation[0] = 1.0;
  sender.stamp(goal);
  return goal;
}

// Counts the IIWA_COMMAND messages on the node's LCM and how many verify with the key.
struct CommandTap {
  CommandTap(lcm::LCM& lcm, std::shared_ptr<const MessageKey> key)
      : verifier(std::move(key), false) {
    lcm.subscribe("IIWA_COMMAND", &CommandTap::on_command, this);
  }
  void on_command(const lcm::ReceiveBuffer* buffer, const std::string& channel) {
    ++commands;
    verified += verifier
                    .authenticate(channel.c_str(), buffer->data,
                                  static_cast<int>(buffer->data_size), nodes::unix_utime_now())
                    .ok();
  }
  nodes::MessageVerifier verifier;
  long long commands = 0;
  long long verified = 0;
};

void keyed_planner_takes_only_signed_fresh_messages(void**) {
  const auto key = key_of(5);
  const auto other = key_of(6);
  lcm::LCM lcm("memq://");
  nodes::AsyncLog log;
  PlannerNode node(load_planner_config(repo_path("config/iiwa_6dof.yaml")), lcm, log, {}, key);
  CommandTap tap(lcm, key);
  nodes::SenderStamp sim;
  const auto feed = [&node](const std::vector<std::uint8_t>& bytes, double now) {
    node.handle_status(bytes.data(), static_cast<int>(bytes.size()), now);
  };
  // A signed status is taken and answered with a signed command.
  const std::vector<std::uint8_t> first = signed_bytes(status_at(0, sim), "IIWA_STATUS", key.get());
  feed(first, 0.0);
  assert_true(node.status_pending());
  node.tick(0.0, 0.0);
  while (lcm.handleTimeout(0) > 0) {
  }
  assert_int_equal(tap.commands, 1);
  assert_int_equal(tap.verified, 1);
  // Unsigned, another key, one flipped bit, signed for another channel, 2 s old, and the first
  // one again: each refused and counted, none pending.
  std::vector<std::vector<std::uint8_t>> refused = {
      signed_bytes(status_at(1000, sim), "IIWA_STATUS", nullptr),
      signed_bytes(status_at(2000, sim), "IIWA_STATUS", other.get()),
      signed_bytes(status_at(3000, sim), "IIWA_STATUS", key.get()),
      signed_bytes(status_at(4000, sim), "IIWA_STATUS_2", key.get()),
      signed_bytes(status_at(5000, sim), "IIWA_STATUS", key.get(),
                   nodes::unix_utime_now() - 2000000),
      first};
  refused[2][40] ^= 0x10;
  long long rejected = node.rejected();
  for (const auto& bytes : refused) {
    feed(bytes, 0.001);
    assert_false(node.status_pending());
    assert_int_equal(node.rejected(), ++rejected);
  }
  feed(signed_bytes(status_at(6000, sim), "IIWA_STATUS", key.get()), 0.002);
  assert_true(node.status_pending());
  assert_int_equal(node.rejected(), rejected);

  // Obstacles: unsigned refused, signed taken, the signed one again refused.
  nodes::SenderStamp sender;
  const auto obstacles = [&node](const std::vector<std::uint8_t>& bytes) {
    node.handle_obstacles(bytes.data(), static_cast<int>(bytes.size()), nodes::unix_utime_now());
  };
  obstacles(signed_bytes(far_obstacle(1, sender), "OBSTACLES", nullptr));
  assert_int_equal(node.planner().obstacles().size(), 0);
  assert_int_equal(node.rejected(), ++rejected);
  const std::vector<std::uint8_t> signed_obstacle =
      signed_bytes(far_obstacle(2, sender), "OBSTACLES", key.get());
  obstacles(signed_obstacle);
  assert_int_equal(node.planner().obstacles().size(), 1);
  assert_int_equal(node.rejected(), rejected);
  obstacles(signed_obstacle);
  assert_int_equal(node.rejected(), ++rejected);

  // Goals: another key refused, signed taken, replayed refused.
  const std::vector<std::uint8_t> wrong =
      signed_bytes(goal_message(sender), "PLANNER_GOAL", other.get());
  node.handle_goal(wrong.data(), static_cast<int>(wrong.size()));
  assert_int_equal(node.rejected(), ++rejected);
  const std::vector<std::uint8_t> goal =
      signed_bytes(goal_message(sender), "PLANNER_GOAL", key.get());
  node.handle_goal(goal.data(), static_cast<int>(goal.size()));
  assert_int_equal(node.rejected(), rejected);
  node.handle_goal(goal.data(), static_cast<int>(goal.size()));
  assert_int_equal(node.rejected(), ++rejected);
}

void unkeyed_planner_ignores_the_mac_and_refuses_replayed_obstacles_and_goals(void**) {
  const auto key = key_of(5);
  lcm::LCM lcm("memq://");
  nodes::AsyncLog log;
  PlannerNode node(load_planner_config(repo_path("config/iiwa_6dof.yaml")), lcm, log);
  nodes::SenderStamp sim;
  const std::vector<std::uint8_t> status =
      signed_bytes(status_at(0, sim), "IIWA_STATUS", key.get());
  node.handle_status(status.data(), static_cast<int>(status.size()), 0.0);
  assert_true(node.status_pending());  // a signed message decodes as any other
  assert_int_equal(node.rejected(), 0);
  nodes::SenderStamp sender;
  const std::vector<std::uint8_t> obstacle =
      signed_bytes(far_obstacle(2, sender), "OBSTACLES", nullptr);
  node.handle_obstacles(obstacle.data(), static_cast<int>(obstacle.size()), 0);
  assert_int_equal(node.planner().obstacles().size(), 1);
  node.handle_obstacles(obstacle.data(), static_cast<int>(obstacle.size()), 0);  // replayed
  assert_int_equal(node.rejected(), 1);
  const std::vector<std::uint8_t> goal =
      signed_bytes(goal_message(sender), "PLANNER_GOAL", nullptr);
  node.handle_goal(goal.data(), static_cast<int>(goal.size()));
  assert_int_equal(node.rejected(), 1);
  node.handle_goal(goal.data(), static_cast<int>(goal.size()));  // replayed
  assert_int_equal(node.rejected(), 2);
}

void key_with_the_drake_protocol_is_refused(void**) {
  lcm::LCM lcm("memq://");
  nodes::AsyncLog log;
  PlannerConfig config = load_planner_config(repo_path("config/iiwa_6dof.yaml"));
  config.planner.protocol = RobotProtocol::kDrake;
  expect_throw<std::invalid_argument>([&] { PlannerNode node(config, lcm, log, {}, key_of(1)); },
                                      {"--protocol drake", "no field for a MAC"});
}

}  // namespace
}  // namespace dmpfield::test

using namespace dmpfield::test;
// clang-format off
DMPFIELD_TEST_MAIN(
    cmocka_unit_test(keyed_planner_takes_only_signed_fresh_messages),
    cmocka_unit_test(unkeyed_planner_ignores_the_mac_and_refuses_replayed_obstacles_and_goals),
    cmocka_unit_test(key_with_the_drake_protocol_is_refused))
// clang-format on
