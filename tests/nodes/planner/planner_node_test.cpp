// SPDX-License-Identifier: BSD-3-Clause
// dmp-planner's node logic in process, over LCM's memq:// provider (no network, no process):
// the node's own subscriptions dispatch the statuses a kinematic arm publishes, its commands
// drive that arm; an invalid status is rejected and counted; a late OBSTACLES message puts a
// moving obstacle where it is at receipt; PLANNER_OBSTACLES lists the configured and the live
// obstacles the planner acts on; PLANNER_STATE reports the whole-arm avoidance. (The messages it
// refuses: planner_node_refusals_test.cpp, the same ctest target planner_node.)
#include <cmath>
#include <cstdint>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "common/obstacle_messages.hpp"
#include "dmp_planner/planner_node.hpp"
#include "nodes/planner/planner_node_support.hpp"
#include "planner/planner_support.hpp"
#include "test_support.hpp"

namespace dmpfield::test {
namespace {

using planner_node::PlannerNode;

constexpr double kDt = 0.001;

// The arm as a perfect velocity source behind memq://: publishes IIWA_STATUS, takes IIWA_COMMAND.
class KinematicArm {
 public:
  KinematicArm(lcm::LCM& lcm, const Eigen::VectorXd& q) : lcm_(lcm), q_(q) {
    lcm_.subscribe("IIWA_COMMAND", &KinematicArm::on_command, this);
    status_.num_joints = static_cast<int>(q.size());
    status_.joint_position_measured.resize(q.size());
    status_.joint_velocity_estimated.assign(q.size(), 0.0);
    status_.joint_velocity_commanded.assign(q.size(), 0.0);
    status_.joint_torque_measured.assign(q.size(), 0.0);
  }

  void publish_status() {
    status_.utime = std::llround(time_ * 1e6);
    for (int j = 0; j < q_.size(); ++j) status_.joint_position_measured[j] = q_[j];
    stamp_.stamp(status_);
    lcm_.publish("IIWA_STATUS", &status_);
  }

  // Applies the command that answered the last status for one step of kDt.
  void step() {
    q_ += dq_ * kDt;
    time_ += kDt;
  }

  const Eigen::VectorXd& q() const { return q_; }
  const Eigen::VectorXd& dq() const { return dq_; }
  long long commands() const { return commands_; }
  long long mismatched() const { return mismatched_; }
  bool all_finite() const { return all_finite_; }

 private:
  void on_command(const lcm::ReceiveBuffer*, const std::string&, const iiwa_command_t* command) {
    ++commands_;
    if (command->status_utime != status_.utime) ++mismatched_;
    dq_ = Eigen::Map<const Eigen::VectorXd>(command->joint_velocity.data(), command->num_joints);
    all_finite_ = all_finite_ && dq_.allFinite();
  }

  lcm::LCM& lcm_;
  Eigen::VectorXd q_;
  Eigen::VectorXd dq_ = Eigen::VectorXd::Zero(7);
  double time_ = 0.0;
  iiwa_status_t status_{};
  nodes::SenderStamp stamp_;
  long long commands_ = 0;
  long long mismatched_ = 0;
  bool all_finite_ = true;
};

void node_drives_a_kinematic_arm_to_done_over_memq(void**) {
  lcm::LCM lcm("memq://");
  assert_true(lcm.good());
  nodes::AsyncLog log;
  PlannerNode node(load_planner_config(repo_path("config/iiwa_6dof.yaml")), lcm, log);
  node.subscribe();
  const SerialChain& chain = node.planner().chain();
  KinematicArm arm(lcm, Eigen::VectorXd::Zero(7));
  double max_ratio = 0.0;
  for (int k = 0; k < 40000 && node.planner().output().state != PlannerState::kDone; ++k) {
    arm.publish_status();
    while (lcm.handleTimeout(0) > 0) {
    }
    assert_true(node.status_pending());
    node.tick(k * kDt, 0.0);
    while (lcm.handleTimeout(0) > 0) {
    }
    assert_int_not_equal(node.planner().output().state, PlannerState::kFault);
    for (int j = 0; j < 7; ++j) {
      max_ratio = std::max(max_ratio, std::fabs(arm.dq()[j]) / chain.velocity_limits()[j]);
    }
    arm.step();
  }
  assert_int_equal(node.planner().output().state, PlannerState::kDone);
  assert_true(arm.all_finite());
  assert_int_equal(arm.mismatched(), 0);  // each command answers the status it followed
  assert_int_equal(arm.commands(), node.commands_sent());
  ASSERT_BELOW(max_ratio, 1.0);
  ASSERT_BELOW(node.planner().output().goal_position_error, 2e-3);
  assert_int_equal(node.rejected(), 0);
  // iiwa_6dof.yaml has no obstacle: every clearance is the one "no obstacle" value, +inf.
  assert_true(node.state().min_clearance == kNoObstacle);
  assert_true(node.state().arm_clearance == kNoObstacle);
  assert_int_equal(node.state().link_clearance.size(), node.state().num_links);
  for (double clearance : node.state().link_clearance) assert_true(clearance == kNoObstacle);
}

void invalid_status_is_rejected_counted_and_not_applied(void**) {
  lcm::LCM lcm("memq://");
  nodes::AsyncLog log;
  PlannerNode node(load_planner_config(repo_path("config/iiwa_6dof.yaml")), lcm, log);
  iiwa_status_t status{};
  status.num_joints = 7;
  status.joint_position_measured.assign(7, 0.0);
  status.joint_position_measured[3] = NAN;
  status.joint_velocity_estimated.assign(7, 0.0);
  status.joint_velocity_commanded.assign(7, 0.0);
  status.joint_torque_measured.assign(7, 0.0);
  std::vector<std::uint8_t> bytes(status.getEncodedSize());
  status.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  node.handle_status(bytes.data(), static_cast<int>(bytes.size()), 0.0);
  node.handle_status(bytes.data(), 5, 0.0);  // truncated
  assert_int_equal(node.rejected(), 2);
  assert_false(node.has_status());
  assert_false(node.status_pending());
}

void late_obstacle_message_places_the_obstacle_where_it_is_now(void**) {
  lcm::LCM lcm("memq://");
  nodes::AsyncLog log;
  PlannerNode node(load_planner_config(repo_path("config/iiwa_6dof.yaml")), lcm, log);
  const std::int64_t receipt = 1700000000000000;
  const std::vector<std::uint8_t> late = encode(one_moving_obstacle(receipt - 500000));  // 0.5 s
  node.handle_obstacles(late.data(), static_cast<int>(late.size()), receipt);
  assert_int_equal(node.rejected(), 0);
  const ObstacleSet& set = node.planner().obstacles();
  int slot = -1;
  for (int s = 0; s < ObstacleSet::kCapacity; ++s) {
    if (set.active(s)) slot = s;
  }
  assert_true(slot >= 0);
  const Obstacle now = set.at(slot, node.planner().clock());
  ASSERT_NEAR(now.position[0], 0.5 + 0.2 * 0.5, 1e-12);
  ASSERT_NEAR(now.position[2], 0.9, 1e-12);
  // Stamped "at receipt" (utime 0): no correction.
  const std::vector<std::uint8_t> unstamped = encode(one_moving_obstacle(0));
  node.handle_obstacles(unstamped.data(), static_cast<int>(unstamped.size()), receipt);
  ASSERT_NEAR(set.at(slot, node.planner().clock()).position[0], 0.5, 1e-12);
}

// Collects PLANNER_OBSTACLES messages.
struct ObstaclesListener {
  std::vector<obstacles_t> received;
  void on_message(const lcm::ReceiveBuffer*, const std::string&, const obstacles_t* message) {
    received.push_back(*message);
  }
};

void planner_obstacles_lists_configured_and_live_obstacles(void**) {
  lcm::LCM lcm("memq://");
  nodes::AsyncLog log;
  ObstaclesListener listener;
  lcm.subscribe("PLANNER_OBSTACLES", &ObstaclesListener::on_message, &listener);
  // config/iiwa_6dof_obstacle.yaml configures one sphere: r 0.05 m at [-0.006, 0.234, 0.94].
  PlannerNode node(load_planner_config(repo_path("config/iiwa_6dof_obstacle.yaml")), lcm, log);
  const std::int64_t now = 1700000000000000;
  node.publish_obstacles(now);
  assert_int_equal(lcm.handleTimeout(0), 1);
  assert_int_equal(listener.received.size(), 1);
  const obstacles_t& configured = listener.received.back();
  assert_int_equal(configured.utime, now);
  assert_int_equal(configured.num_obstacles, 1);
  assert_true(configured.obstacles[0].id < 0);  // configured obstacles have negative ids
  assert_int_equal(configured.obstacles[0].action, obstacle_t::ADD_OR_UPDATE);
  ASSERT_NEAR(configured.obstacles[0].position[1], 0.234, 1e-12);
  ASSERT_NEAR(configured.obstacles[0].radius, 0.05, 1e-12);  // the true radius, not inflated

  const std::vector<std::uint8_t> live = encode(one_moving_obstacle(now));
  node.handle_obstacles(live.data(), static_cast<int>(live.size()), now);
  node.publish_obstacles(now + 100000);
  assert_int_equal(lcm.handleTimeout(0), 1);
  const obstacles_t& both = listener.received.back();
  assert_int_equal(both.num_obstacles, 2);
  assert_int_equal(both.obstacles[1].id, 3);
  ASSERT_NEAR(both.obstacles[1].position[0], 0.5, 1e-12);
  ASSERT_NEAR(both.obstacles[1].velocity[0], 0.2, 1e-12);
  ASSERT_NEAR(both.obstacles[1].radius, 0.05, 1e-12);
  // The configured sphere's method is its own (dynamic); the live one's the default's.
  assert_int_equal(both.obstacles[0].field, obstacle_t::FIELD_DYNAMIC);

  // Each obstacle is reported with the method it acts with: a volumetric ellipsoid (its
  // semi-axes, the enclosing sphere's radius) and a modulation sphere (issue 17).
  obstacles_t methods = one_moving_obstacle(now);
  methods.num_obstacles = 2;
  methods.obstacles.resize(2);
  methods.obstacles[0].id = 4;
  methods.obstacles[0].field = obstacle_t::FIELD_VOLUMETRIC;
  methods.obstacles[0].semi_axes[0] = 0.04;
  methods.obstacles[0].semi_axes[1] = 0.08;
  methods.obstacles[0].semi_axes[2] = 0.06;
  methods.obstacles[1] = methods.obstacles[0];
  methods.obstacles[1].id = 5;
  methods.obstacles[1].position[1] = 0.3;
  methods.obstacles[1].field = obstacle_t::FIELD_MODULATION;
  for (double& a : methods.obstacles[1].semi_axes) a = 0.0;
  const std::vector<std::uint8_t> bytes = encode(methods);
  node.handle_obstacles(bytes.data(), static_cast<int>(bytes.size()), now);
  assert_int_equal(node.rejected(), 0);
  node.publish_obstacles(now + 200000);
  assert_int_equal(lcm.handleTimeout(0), 1);
  const obstacles_t& all = listener.received.back();
  assert_int_equal(all.num_obstacles, 4);
  assert_int_equal(all.obstacles[2].id, 4);
  assert_int_equal(all.obstacles[2].field, obstacle_t::FIELD_VOLUMETRIC);
  ASSERT_NEAR(all.obstacles[2].semi_axes[1], 0.08, 0.0);
  ASSERT_NEAR(all.obstacles[2].radius, 0.08, 0.0);
  assert_int_equal(all.obstacles[3].id, 5);
  assert_int_equal(all.obstacles[3].field, obstacle_t::FIELD_MODULATION);
  ASSERT_NEAR(all.obstacles[3].semi_axes[0], 0.0, 0.0);
}

// PLANNER_OBSTACLES carries each obstacle's solid back out (issue 18): a box's half-extents and
// orientation, a capsule's half-length, a plane's normal, the shape code; every entry passes the
// receivers' check_obstacle (the fields a shape does not use are 0).
void planner_obstacles_carry_each_shape(void**) {
  lcm::LCM lcm("memq://");
  nodes::AsyncLog log;
  ObstaclesListener listener;
  lcm.subscribe("PLANNER_OBSTACLES", &ObstaclesListener::on_message, &listener);
  PlannerNode node(load_planner_config(repo_path("config/iiwa_6dof.yaml")), lcm, log);
  const std::int64_t now = 1700000000000000;
  obstacles_t shapes = one_moving_obstacle(now);
  shapes.num_obstacles = 3;
  shapes.obstacles.resize(3);
  obstacle_t& box = shapes.obstacles[0];
  box.id = 10;
  box.shape = obstacle_t::SHAPE_BOX;
  box.radius = 0.01;
  box.half_extents[0] = 0.1;
  box.half_extents[1] = 0.2;
  box.half_extents[2] = 0.05;
  box.orientation[0] = std::cos(0.3);  // 0.6 rad about x
  box.orientation[1] = std::sin(0.3);
  obstacle_t& capsule = shapes.obstacles[1];
  capsule = box;
  capsule.id = 11;
  capsule.shape = obstacle_t::SHAPE_CAPSULE;
  capsule.radius = 0.04;
  capsule.half_length = 0.25;
  for (double& h : capsule.half_extents) h = 0.0;
  obstacle_t& plane = shapes.obstacles[2];
  plane = one_moving_obstacle(now).obstacles[0];
  plane.id = 12;
  plane.shape = obstacle_t::SHAPE_PLANE;
  plane.radius = 0.0;
  plane.position[2] = -0.2;
  plane.normal[1] = -0.6;
  plane.normal[2] = 0.8;
  const std::vector<std::uint8_t> bytes = encode(shapes);
  node.handle_obstacles(bytes.data(), static_cast<int>(bytes.size()), now);
  assert_int_equal(node.rejected(), 0);
  node.publish_obstacles(now);
  assert_int_equal(lcm.handleTimeout(0), 1);
  const obstacles_t& out = listener.received.back();
  assert_int_equal(out.num_obstacles, 3);
  for (int i = 0; i < 3; ++i) {
    const obstacle_t& sent = shapes.obstacles[i];
    const obstacle_t& back = out.obstacles[i];
    assert_int_equal(back.id, sent.id);
    assert_int_equal(back.shape, sent.shape);
    assert_true(nodes::check_obstacle(back).ok());
    ASSERT_NEAR(back.radius, sent.radius, 1e-15);
    ASSERT_NEAR(back.half_length, sent.half_length, 1e-15);
    for (int k = 0; k < 3; ++k) {
      ASSERT_NEAR(back.half_extents[k], sent.half_extents[k], 1e-15);
      ASSERT_NEAR(back.normal[k], sent.normal[k], 1e-15);
    }
    // The same rotation (q and -q are one): |<q_sent, q_back>| = 1.
    if (sent.shape != obstacle_t::SHAPE_PLANE) {
      double dot = 0.0;
      for (int k = 0; k < 4; ++k) dot += sent.orientation[k] * back.orientation[k];
      ASSERT_NEAR(std::fabs(dot), 1.0, 1e-12);
    } else {
      for (const double q : back.orientation) ASSERT_NEAR(q, 0.0, 0.0);
    }
  }
  ASSERT_NEAR(out.obstacles[0].velocity[0], 0.2, 0.0);  // the whole solid moves
}

// PLANNER_STATE carries the whole-arm avoidance every tick: in iiwa_link_in_the_way.yaml link 3
// is the closest link, its clearance is the smallest of the per-link ones and stays above the
// safety distance minus 5 mm, and the safety override with the flange's deviation is reported.
void planner_state_reports_the_arm_clearance_and_the_safety_override(void**) {
  lcm::LCM lcm("memq://");
  nodes::AsyncLog log;
  PlannerNode node(load_planner_config(repo_path("config/iiwa_link_in_the_way.yaml")), lcm, log);
  node.subscribe();
  struct Seen {
    long long states = 0;
    long long overrides = 0;
    double min_clearance = INFINITY;
    int closest_at_min = -1;
    double max_deviation = 0.0;
    bool consistent = true;
  } seen;
  lcm.subscribeFunction(
      "PLANNER_STATE",
      +[](const lcm::ReceiveBuffer*, const std::string&, const planner_state_t* state, Seen* s) {
        ++s->states;
        s->overrides += state->safety_override;
        s->max_deviation = std::max(s->max_deviation, state->flange_deviation);
        double smallest = 1e9;
        for (int f = 0; f < state->num_links; ++f) {
          smallest = std::min(smallest, state->link_clearance[f]);
        }
        s->consistent = s->consistent && state->num_links == 9 &&
                        smallest == state->arm_clearance &&
                        state->link_clearance[state->closest_link] == state->arm_clearance;
        if (state->arm_clearance < s->min_clearance) {
          s->min_clearance = state->arm_clearance;
          s->closest_at_min = state->closest_link;
        }
      },
      &seen);
  KinematicArm arm(lcm, node.planner().start_configuration());
  for (int k = 0; k < 20000 && node.planner().output().state != PlannerState::kDone; ++k) {
    arm.publish_status();
    while (lcm.handleTimeout(0) > 0) {
    }
    node.tick(k * kDt, 0.0);
    while (lcm.handleTimeout(0) > 0) {
    }
    arm.step();
  }
  assert_int_equal(node.planner().output().state, PlannerState::kDone);
  assert_true(seen.states > 10000);
  assert_true(seen.consistent);
  assert_int_equal(seen.closest_at_min, 3);
  ASSERT_BELOW(0.025, seen.min_clearance);
  assert_true(seen.overrides > 100);
  assert_true(seen.max_deviation > 1e-3);
}

}  // namespace
}  // namespace dmpfield::test

using namespace dmpfield::test;
DMPFIELD_TEST_MAIN_WITH(
    planner_node_refusal_cases, cmocka_unit_test(node_drives_a_kinematic_arm_to_done_over_memq),
    cmocka_unit_test(planner_state_reports_the_arm_clearance_and_the_safety_override),
    cmocka_unit_test(invalid_status_is_rejected_counted_and_not_applied),
    cmocka_unit_test(late_obstacle_message_places_the_obstacle_where_it_is_now),
    cmocka_unit_test(planner_obstacles_lists_configured_and_live_obstacles),
    cmocka_unit_test(planner_obstacles_carry_each_shape))
