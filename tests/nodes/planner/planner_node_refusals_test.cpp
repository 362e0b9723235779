// SPDX-License-Identifier: BSD-3-Clause
// dmp-planner's node refusing what it must not take, in process over memq://: stale, future and
// out-of-bounds OBSTACLES entries, another sender's update of an owned id, spheres and planes
// overlapping the arm at the measured pose (the overlap rule), and goals beyond the reach or
// outside planner.goal_workspace; each refusal counted, nothing applied. Its cases run in the test
// binary of planner_node_test.cpp (ctest planner_node.*).
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "common/obstacle_messages.hpp"
#include "dmp_planner/planner_node.hpp"
#include "dmp_planner/planner_rejections.hpp"
#include "dmpfield/kinematics/chain_data.hpp"
#include "dmpfield/kinematics/forward_kinematics.hpp"
#include "nodes/planner/planner_node_support.hpp"
#include "planner/planner_support.hpp"
#include "test_support.hpp"

namespace dmpfield::test {
namespace {

using planner_node::PlannerNode;

void stale_or_future_obstacle_messages_are_refused(void**) {
  lcm::LCM lcm("memq://");
  nodes::AsyncLog log;
  PlannerNode node(load_planner_config(repo_path("config/iiwa_6dof.yaml")), lcm, log);
  const std::int64_t receipt = 1700000000000000;
  const int before = node.planner().obstacles().size();
  const auto stale = encode(one_moving_obstacle(receipt - 2000000));   // 2 s old
  const auto future = encode(one_moving_obstacle(receipt + 1000000));  // 1 s ahead
  node.handle_obstacles(stale.data(), static_cast<int>(stale.size()), receipt);
  node.handle_obstacles(future.data(), static_cast<int>(future.size()), receipt);
  assert_int_equal(node.rejected(), 2);
  assert_int_equal(node.planner().obstacles().size(), before);
  double age = 0.0;
  assert_false(nodes::obstacles_age(one_moving_obstacle(receipt - 2000000), receipt, age).ok());
  // A stamp slightly ahead (clock skew within the bound) counts as age 0.
  assert_true(nodes::obstacles_age(one_moving_obstacle(receipt + 10000), receipt, age).ok());
  ASSERT_NEAR(age, 0.0, 0.0);
}

void obstacles_outside_the_bounds_are_refused(void**) {
  lcm::LCM lcm("memq://");
  nodes::AsyncLog log;
  PlannerNode node(load_planner_config(repo_path("config/iiwa_6dof.yaml")), lcm, log);
  const int before = node.planner().obstacles().size();
  obstacles_t message = one_moving_obstacle(0);
  const auto refused = [&](auto&& edit) {
    obstacles_t m = message;
    edit(m.obstacles[0]);
    const std::vector<std::uint8_t> bytes = encode(m);
    const long long rejected = node.rejected();
    node.handle_obstacles(bytes.data(), static_cast<int>(bytes.size()), 0);
    assert_int_equal(node.rejected(), rejected + 1);
    assert_int_equal(node.planner().obstacles().size(), before);
  };
  refused([](obstacle_t& o) { o.radius = 1e308; });
  refused([](obstacle_t& o) { o.radius = 100.0; });
  refused([](obstacle_t& o) { o.position[0] = 50.0; });
  refused([](obstacle_t& o) { o.position[2] = -5.0; });
  refused([](obstacle_t& o) { o.velocity[1] = 100.0; });
  nodes::MessageCheck check = nodes::check_obstacle_bounds(message.obstacles[0], {});
  assert_true(check.ok());
  message.obstacles[0].radius = 2.0;
  check = nodes::check_obstacle_bounds(message.obstacles[0], {});
  assert_string_equal(nodes::describe(check).c_str(), "radius = 2, expected at most 1");
  // Within the bounds the same entry is taken.
  message.obstacles[0].radius = 0.05;
  const std::vector<std::uint8_t> bytes = encode(message);
  node.handle_obstacles(bytes.data(), static_cast<int>(bytes.size()), 0);
  assert_int_equal(node.planner().obstacles().size(), before + 1);
}

// Obstacle ids belong to their sender: another sender cannot move, remove or REMOVE_ALL them
// (each refusal counted); the owner can.
void obstacle_ids_belong_to_their_sender(void**) {
  lcm::LCM lcm("memq://");
  nodes::AsyncLog log;
  PlannerNode node(load_planner_config(repo_path("config/iiwa_6dof.yaml")), lcm, log);
  nodes::SenderStamp owner;
  nodes::SenderStamp other;
  auto send = [&node](nodes::SenderStamp& sender, obstacles_t message) {
    sender.stamp(message);
    const std::vector<std::uint8_t> bytes = encode(message);
    node.handle_obstacles(bytes.data(), static_cast<int>(bytes.size()), 0);
  };
  send(owner, one_moving_obstacle(0));
  const ObstacleSet& set = node.planner().obstacles();
  assert_int_equal(set.size(), 1);
  obstacles_t moved = one_moving_obstacle(0);
  moved.obstacles[0].position[0] = 1.0;
  send(other, moved);
  assert_int_equal(node.rejected(), 1);
  int slot = -1;
  for (int s = 0; s < ObstacleSet::kCapacity; ++s) {
    if (set.active(s)) slot = s;
  }
  ASSERT_NEAR(set.at(slot, node.planner().clock()).position[0], 0.5, 1e-12);
  obstacles_t remove = one_moving_obstacle(0);
  remove.obstacles[0].action = obstacle_t::REMOVE;
  send(other, remove);
  assert_int_equal(node.rejected(), 2);
  obstacles_t remove_all = one_moving_obstacle(0);
  remove_all.obstacles[0].action = obstacle_t::REMOVE_ALL;
  send(other, remove_all);  // removes the other sender's own obstacles: none
  assert_int_equal(set.size(), 1);
  send(owner, moved);  // the owner may move it
  assert_int_equal(node.rejected(), 2);
  ASSERT_NEAR(set.at(slot, node.planner().clock()).position[0], 1.0, 1e-12);
  send(owner, remove_all);
  assert_int_equal(set.size(), 0);
  send(other, one_moving_obstacle(0));  // a free id again: the other sender takes it
  assert_int_equal(set.size(), 1);
  assert_int_equal(node.rejected(), 2);
}

// The overlap rule, as the simulator's: after a status, a sphere overlapping a link at the
// measured pose is refused and counted, the same sphere away from the arm is taken; a sphere
// above planner.obstacle_bounds.max_radius is refused.
void obstacle_overlapping_the_arm_is_refused(void**) {
  lcm::LCM lcm("memq://");
  nodes::AsyncLog log;
  PlannerConfig config = load_planner_config(repo_path("config/iiwa_6dof.yaml"));
  config.planner.obstacle_bounds.max_radius = 0.08;
  PlannerNode node(config, lcm, log);
  const Eigen::VectorXd q = config.planner.start_configuration;
  iiwa_status_t status{};
  status.num_joints = 7;
  status.joint_position_measured.assign(q.data(), q.data() + 7);
  status.joint_velocity_estimated.assign(7, 0.0);
  status.joint_velocity_commanded.assign(7, 0.0);
  status.joint_torque_measured.assign(7, 0.0);
  status.utime = 1000;
  nodes::SenderStamp().stamp(status);
  std::vector<std::uint8_t> status_bytes(status.getEncodedSize());
  status.encode(status_bytes.data(), 0, static_cast<int>(status_bytes.size()));
  node.handle_status(status_bytes.data(), static_cast<int>(status_bytes.size()), 0.001);
  ChainData data(node.planner().chain());
  forward_kinematics(node.planner().chain(), data, q);
  const Eigen::Vector3d flange = frame_pose(data, node.planner().chain().tip_frame()).translation();
  const int before = node.planner().obstacles().size();
  nodes::SenderStamp sender;
  auto send = [&](const Eigen::Vector3d& at, double radius) {
    obstacles_t message = one_moving_obstacle(0);
    for (int i = 0; i < 3; ++i) message.obstacles[0].position[i] = at[i];
    message.obstacles[0].velocity[0] = 0.0;
    message.obstacles[0].radius = radius;
    sender.stamp(message);
    const std::vector<std::uint8_t> bytes = encode(message);
    node.handle_obstacles(bytes.data(), static_cast<int>(bytes.size()), 0);
  };
  send(flange, 0.05);
  assert_int_equal(node.rejected(), 1);
  assert_int_equal(node.planner().obstacles().size(), before);
  send(flange + Eigen::Vector3d(0, 0, 1.0), 0.1);  // above the configured max_radius
  assert_int_equal(node.rejected(), 2);
  send(flange + Eigen::Vector3d(0, 0, 1.0), 0.05);
  assert_int_equal(node.rejected(), 2);
  assert_int_equal(node.planner().obstacles().size(), before + 1);
}

// What body writes on stderr (the node's AsyncLog writes there: destroy it inside body).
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

// The overlap rule for every shape (issue 18), after a status at the start pose: a plane through
// the arm's links is refused, counted as kOverlaps with the link in its reason; the table's plane
// under the base (which only the base touches), a box in front of the arm and a capsule beside it
// are taken; a box on the flange is refused like a sphere.
void solids_overlapping_the_arm_are_refused(void**) {
  const PlannerConfig config = load_planner_config(repo_path("config/iiwa_6dof.yaml"));
  const Eigen::VectorXd q = config.planner.start_configuration;
  const std::string log_text = captured_stderr([&] {
    lcm::LCM lcm("memq://");
    nodes::AsyncLog log;
    PlannerNode node(config, lcm, log);
    iiwa_status_t status{};
    status.num_joints = 7;
    status.joint_position_measured.assign(q.data(), q.data() + 7);
    status.joint_velocity_estimated.assign(7, 0.0);
    status.joint_velocity_commanded.assign(7, 0.0);
    status.joint_torque_measured.assign(7, 0.0);
    status.utime = 1000;
    nodes::SenderStamp().stamp(status);
    std::vector<std::uint8_t> status_bytes(status.getEncodedSize());
    status.encode(status_bytes.data(), 0, static_cast<int>(status_bytes.size()));
    node.handle_status(status_bytes.data(), static_cast<int>(status_bytes.size()), 0.001);
    ChainData data(node.planner().chain());
    forward_kinematics(node.planner().chain(), data, q);
    const Eigen::Vector3d flange =
        frame_pose(data, node.planner().chain().tip_frame()).translation();
    nodes::SenderStamp sender;
    int id = 20;
    auto send = [&](auto&& edit) {
      obstacles_t message = one_moving_obstacle(0);
      obstacle_t& o = message.obstacles[0];
      o.id = id++;
      o.velocity[0] = 0.0;
      edit(o);
      assert_true(nodes::check_obstacle(o).ok());
      sender.stamp(message);
      const std::vector<std::uint8_t> bytes = encode(message);
      node.handle_obstacles(bytes.data(), static_cast<int>(bytes.size()), 0);
    };
    const int overlaps = planner_node::obstacle_kind(nodes::ObstacleRefusal::kOverlaps);
    const auto plane_at = [](double z) {
      return [z](obstacle_t& o) {
        o.shape = obstacle_t::SHAPE_PLANE;
        o.radius = 0.0;
        o.position[0] = 0.0;
        o.position[1] = 0.0;
        o.position[2] = z;
        o.normal[2] = 1.0;
      };
    };
    // Half-way up to the flange: the links below it are inside the half-space.
    send(plane_at(0.5 * flange.z()));
    assert_int_equal(node.rejected(), 1);
    assert_int_equal(node.rejected(overlaps), 1);
    assert_int_equal(node.planner().obstacles().size(), 0);
    // The table top at the base's foot: taken (the base stands on it).
    send(plane_at(0.0));
    assert_int_equal(node.rejected(), 1);
    assert_int_equal(node.planner().obstacles().size(), 1);
    // A box 0.3 m in front of the flange (horizontally away from the base's axis).
    Eigen::Vector3d away(flange.x(), flange.y(), 0.0);
    away = away.norm() > 0.05 ? away.normalized() : Eigen::Vector3d::UnitX();
    const Eigen::Vector3d ahead = flange + 0.3 * away;
    send([&](obstacle_t& o) {
      o.shape = obstacle_t::SHAPE_BOX;
      o.radius = 0.0;
      for (int i = 0; i < 3; ++i) o.position[i] = ahead[i];
      o.half_extents[0] = 0.05;
      o.half_extents[1] = 0.1;
      o.half_extents[2] = 0.1;
      o.orientation[0] = std::cos(0.2);
      o.orientation[3] = std::sin(0.2);
    });
    assert_int_equal(node.rejected(), 1);
    assert_int_equal(node.planner().obstacles().size(), 2);
    // The same box on the flange: refused.
    send([&](obstacle_t& o) {
      o.shape = obstacle_t::SHAPE_BOX;
      o.radius = 0.0;
      for (int i = 0; i < 3; ++i) o.position[i] = flange[i];
      o.half_extents[0] = 0.05;
      o.half_extents[1] = 0.1;
      o.half_extents[2] = 0.1;
    });
    assert_int_equal(node.rejected(), 2);
    assert_int_equal(node.rejected(overlaps), 2);
    assert_int_equal(node.planner().obstacles().size(), 2);
  });
  // The reason names the plane's entry and the link it cuts (arm_overlap.hpp's describe).

  // (The second refusal of the kind from the same sender is within the log's rate: not logged.)
  if (log_text.find("(id 20): overlaps iiwa_link_") == std::string::npos) {
    std::fprintf(stderr, "log: %s\n", log_text.c_str());
    fail();
  }
}

// Hands node a PLANNER_GOAL at (x, y, z) (m, world), identity orientation, from a new sender.
void send_goal(PlannerNode& node, double x, double y, double z) {
  planner_goal_t goal{};
  goal.position[0] = x;
  goal.position[1] = y;
  goal.position[2] = z;
  goal.orientation[0] = 1.0;
  nodes::SenderStamp().stamp(goal);
  std::vector<std::uint8_t> bytes(goal.getEncodedSize());
  goal.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  node.handle_goal(bytes.data(), static_cast<int>(bytes.size()));
}

// A goal beyond the arm's reach from its shoulder is refused with the reason and counted; one
// within it is taken.
void goal_beyond_the_reach_is_refused(void**) {
  lcm::LCM lcm("memq://");
  nodes::AsyncLog log;
  PlannerNode node(load_planner_config(repo_path("config/iiwa_6dof.yaml")), lcm, log);
  auto send = [&node](double x, double y, double z) { send_goal(node, x, y, z); };
  send(5.0, 5.0, 5.0);
  assert_int_equal(node.rejected(), 1);
  send(0.0, 0.0, 1.7);  // straight up: 1.34 m from the shoulder, the iiwa 14 reaches 0.946 m
  assert_int_equal(node.rejected(), 2);
  send(0.4, 0.1, 0.8);
  assert_int_equal(node.rejected(), 2);
}

// planner.goal_workspace: a goal within the reach but outside the box is refused; the box is the
// configuration's.
void goal_outside_the_workspace_box_is_refused(void**) {
  lcm::LCM lcm("memq://");
  nodes::AsyncLog log;
  PlannerConfig config = load_planner_config(repo_path("config/iiwa_6dof.yaml"));
  config.planner.goal_workspace.max.z() = 0.7;
  PlannerNode node(config, lcm, log);
  auto send = [&node](double x, double y, double z) { send_goal(node, x, y, z); };
  send(0.4, 0.1, 0.8);  // within the reach, above the box
  assert_int_equal(node.rejected(), 1);
  send(0.4, 0.1, std::nan(""));
  assert_int_equal(node.rejected(), 2);
  send(0.4, 0.1, 0.6);
  assert_int_equal(node.rejected(), 2);
}

// Hands node a PLANNER_GOAL with a rhythmic command (STOP, AMPLITUDE) from a new sender.
void send_command(PlannerNode& node, std::int8_t command, double amplitude) {
  planner_goal_t goal{};
  goal.command = command;
  goal.amplitude = amplitude;
  nodes::SenderStamp().stamp(goal);
  std::vector<std::uint8_t> bytes(goal.getEncodedSize());
  goal.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  node.handle_goal(bytes.data(), static_cast<int>(bytes.size()));
}

// STOP and AMPLITUDE: refused (counted) for a discrete DMP and for an amplitude out of [0, 10];
// a rhythmic task takes them, and refuses an amplitude after its stop.
void rhythmic_commands_need_a_rhythmic_task(void**) {
  lcm::LCM lcm("memq://");
  nodes::AsyncLog log;
  PlannerNode discrete(load_planner_config(repo_path("config/iiwa_6dof.yaml")), lcm, log);
  send_command(discrete, planner_goal_t::STOP, 0.0);
  assert_int_equal(discrete.rejected(), 1);
  send_command(discrete, planner_goal_t::AMPLITUDE, 0.5);
  assert_int_equal(discrete.rejected(), 2);
  PlannerNode wiping(load_planner_config(repo_path("config/iiwa_wiping.yaml")), lcm, log);
  send_command(wiping, planner_goal_t::AMPLITUDE, 10.5);
  send_command(wiping, planner_goal_t::AMPLITUDE, std::nan(""));
  send_command(wiping, 3, 1.0);
  assert_int_equal(wiping.rejected(), 3);
  send_command(wiping, planner_goal_t::AMPLITUDE, 0.5);
  assert_int_equal(wiping.rejected(), 3);
  send_command(wiping, planner_goal_t::STOP, 0.0);
  assert_int_equal(wiping.rejected(), 3);
  send_command(wiping, planner_goal_t::AMPLITUDE, 1.0);  // after the stop
  assert_int_equal(wiping.rejected(), 4);
}

}  // namespace
}  // namespace dmpfield::test

using namespace dmpfield::test;
DMPFIELD_TEST_CASES(planner_node_refusal_cases,
                    cmocka_unit_test(stale_or_future_obstacle_messages_are_refused),
                    cmocka_unit_test(obstacles_outside_the_bounds_are_refused),
                    cmocka_unit_test(obstacle_ids_belong_to_their_sender),
                    cmocka_unit_test(goal_beyond_the_reach_is_refused),
                    cmocka_unit_test(goal_outside_the_workspace_box_is_refused),
                    cmocka_unit_test(rhythmic_commands_need_a_rhythmic_task),
                    cmocka_unit_test(obstacle_overlapping_the_arm_is_refused),
                    cmocka_unit_test(solids_overlapping_the_arm_are_refused))
