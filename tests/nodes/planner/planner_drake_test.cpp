// SPDX-License-Identifier: BSD-3-Clause
// dmp-planner's node on Drake's iiwa protocol, in process over memq://: an arm that takes each
// position command exactly (by the next status, 5 ms later) is driven to done with one command
// per status, its utime, num_torques 0, never a step above one status period of the velocity
// limits nor within 1 degree of a joint limit; after a gap in the status the commands start
// again from the measured pose. DrakeCommander's limits, and that it allocates nothing.
#include <cmath>
#include <cstdint>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "allocation_counter.hpp"
#include "common/drake_iiwa.hpp"
#include "dmp_planner/drake_commander.hpp"
#include "dmp_planner/planner_node.hpp"
#include "planner/planner_support.hpp"
#include "test_support.hpp"

namespace dmpfield::test {
namespace {

using planner_node::DrakeCommander;
using planner_node::PlannerNode;

constexpr double kPeriod = nodes::kDrakeStatusPeriod;

// Publishes drake.lcmt_iiwa_status bytes to the node; takes its commands as the next position.
class PositionArm {
 public:
  PositionArm(lcm::LCM& lcm, const Eigen::VectorXd& q) : q_(q) {
    lcm.subscribe("IIWA_COMMAND", &PositionArm::on_command, this);
    status_.num_joints = 7;
    for (std::vector<double>* array :
         {&status_.joint_position_measured, &status_.joint_velocity_estimated,
          &status_.joint_position_commanded, &status_.joint_position_ipo,
          &status_.joint_torque_measured, &status_.joint_torque_commanded,
          &status_.joint_torque_external}) {
      array->assign(7, 0.0);
    }
  }

  // The status at time t (s), fed to the node's handler at `now` (its monotonic clock).
  void send(PlannerNode& node, double t, double now) {
    status_.utime = std::llround(t * 1e6);
    for (int j = 0; j < 7; ++j) {
      status_.joint_position_measured[j] = q_[j];
      status_.joint_velocity_estimated[j] = v_[j];
    }
    std::vector<std::uint8_t> bytes(status_.getEncodedSize());
    status_.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
    node.handle_status(bytes.data(), static_cast<int>(bytes.size()), now);
  }

  void move_to(const Eigen::VectorXd& q) { q_ = q; }
  const Eigen::VectorXd& q() const { return q_; }
  const std::vector<::drake::lcmt_iiwa_command>& commands() const { return commands_; }
  std::int64_t utime() const { return status_.utime; }

 private:
  void on_command(const lcm::ReceiveBuffer*, const std::string&,
                  const ::drake::lcmt_iiwa_command* command) {
    commands_.push_back(*command);
    const Eigen::Map<const Eigen::VectorXd> next(command->joint_position.data(), 7);
    v_ = (next - q_) / kPeriod;
    q_ = next;
  }

  Eigen::VectorXd q_;
  Eigen::VectorXd v_ = Eigen::VectorXd::Zero(7);
  ::drake::lcmt_iiwa_status status_{};
  std::vector<::drake::lcmt_iiwa_command> commands_;
};

PlannerConfig drake_config(const std::string& file) {
  PlannerConfig config = load_planner_config(repo_path("config/" + file));
  config.planner.protocol = RobotProtocol::kDrake;
  return config;
}

void drake_node_drives_a_position_arm_to_done(void**) {
  lcm::LCM lcm("memq://");
  nodes::AsyncLog log;
  PlannerNode node(drake_config("iiwa_6dof_obstacle.yaml"), lcm, log);
  assert_int_equal(node.ticks_per_status(), 5);
  const SerialChain& chain = node.planner().chain();
  PositionArm arm(
      lcm,
      load_planner_config(repo_path("config/iiwa_6dof_obstacle.yaml")).planner.start_configuration);
  Eigen::VectorXd last = arm.q();
  double max_step_ratio = 0.0;
  double min_margin = INFINITY;
  int k = 0;
  for (; k < 8000 && node.planner().output().state != PlannerState::kDone; ++k) {
    arm.send(node, k * kPeriod, k * kPeriod);
    assert_true(node.status_pending());
    node.tick(k * kPeriod, 0.0);
    while (lcm.handleTimeout(0) > 0) {
    }
    assert_int_not_equal(node.planner().output().state, PlannerState::kFault);
    assert_int_equal(static_cast<int>(arm.commands().size()), k + 1);
    const ::drake::lcmt_iiwa_command& command = arm.commands().back();
    assert_int_equal(command.utime, arm.utime());
    assert_int_equal(command.num_joints, 7);
    assert_int_equal(command.num_torques, 0);
    for (int j = 0; j < 7; ++j) {
      const double q = command.joint_position[j];
      max_step_ratio =
          std::max(max_step_ratio, std::fabs(q - last[j]) / (chain.velocity_limits()[j] * kPeriod));
      min_margin = std::min({min_margin, q - chain.lower_limits()[j], chain.upper_limits()[j] - q});
      last[j] = q;
    }
  }
  std::fprintf(stderr,
               "done after %d statuses: goal %.2e m, max step %.3f of v_max T, min margin %.4f "
               "rad\n",
               k, node.planner().output().goal_position_error, max_step_ratio, min_margin);
  assert_int_equal(node.planner().output().state, PlannerState::kDone);
  ASSERT_BELOW(node.planner().output().goal_position_error, 2e-3);
  ASSERT_BELOW(max_step_ratio, 1.0 + 1e-12);
  assert_true(min_margin >= nodes::kDrakeLimitMargin - 1e-12);
  assert_int_equal(node.rejected(), 0);
}

void gap_in_status_restarts_from_the_measured_pose(void**) {
  lcm::LCM lcm("memq://");
  nodes::AsyncLog log;
  PlannerNode node(drake_config("iiwa_6dof.yaml"), lcm, log);
  PositionArm arm(lcm, Eigen::VectorXd::Zero(7));
  for (int k = 0; k < 100; ++k) {
    arm.send(node, k * kPeriod, k * kPeriod);
    node.tick(k * kPeriod, 0.0);
    while (lcm.handleTimeout(0) > 0) {
    }
  }
  // The arm was moved elsewhere while no status came for 0.5 s.
  Eigen::VectorXd moved = arm.q();
  moved[0] += 0.2;
  moved[3] -= 0.1;
  arm.move_to(moved);
  arm.send(node, 1.0, 1.0);
  node.tick(1.0, 0.0);
  while (lcm.handleTimeout(0) > 0) {
  }
  const Eigen::Map<const Eigen::VectorXd> command(arm.commands().back().joint_position.data(), 7);
  const Eigen::VectorXd limit = node.planner().chain().velocity_limits() * kPeriod;
  // From the measured pose: within one status period of the velocity limits of it.
  assert_true(((command - moved).cwiseAbs().array() <= limit.array() + 1e-12).all());
}

Eigen::VectorXd iiwa(double a, double b) {
  Eigen::VectorXd v(7);
  v << a, b, a, b, a, b, a;
  return v;
}

void commander_limits_the_step_and_the_margin(void**) {
  const Eigen::VectorXd lower = iiwa(-2.9, -2.0);
  const Eigen::VectorXd upper = -lower;
  const Eigen::VectorXd vmax = iiwa(1.5, 2.0);
  DrakeCommander commander(lower, upper, vmax, kPeriod);
  assert_false(commander.started());
  commander.restart(Eigen::VectorXd::Zero(7));
  // 10 rad/s for 5 ms on every joint: limited to vmax T.
  for (int k = 0; k < 5; ++k) commander.integrate(Eigen::VectorXd::Constant(7, 10.0), 1e-3);
  double q[7];
  assert_int_equal(commander.finish(q), 7);
  for (int j = 0; j < 7; ++j) ASSERT_NEAR(q[j], vmax[j] * kPeriod, 1e-12);
  // Within the step: unchanged.
  commander.integrate(Eigen::VectorXd::Constant(7, -1.0), 1e-3);
  assert_int_equal(commander.finish(q), 0);
  ASSERT_NEAR(q[0], vmax[0] * kPeriod - 1e-3, 1e-12);
  // Near the upper limit: clamped to the limit minus 1 degree.
  Eigen::VectorXd near = upper.array() - 0.02;
  commander.restart(near);
  commander.integrate(Eigen::VectorXd::Constant(7, 1.0), kPeriod);
  assert_int_equal(commander.finish(q), 7);
  for (int j = 0; j < 7; ++j) ASSERT_NEAR(q[j], upper[j] - nodes::kDrakeLimitMargin, 1e-12);
  // A start inside the margin: only inward, at most one step.
  Eigen::VectorXd inside = upper.array() - 0.001;
  commander.restart(inside);
  commander.integrate(Eigen::VectorXd::Constant(7, 0.5), kPeriod);  // outward: held
  commander.finish(q);
  for (int j = 0; j < 7; ++j) ASSERT_NEAR(q[j], inside[j], 1e-12);
  commander.integrate(Eigen::VectorXd::Constant(7, -100.0), kPeriod);  // inward: one step
  commander.finish(q);
  for (int j = 0; j < 7; ++j) ASSERT_NEAR(q[j], inside[j] - vmax[j] * kPeriod, 1e-12);
}

void commander_allocates_nothing(void**) {
  DrakeCommander commander(iiwa(-2.9, -2.0), iiwa(2.9, 2.0), iiwa(1.5, 2.0), kPeriod);
  const Eigen::VectorXd q0 = Eigen::VectorXd::Zero(7);
  const Eigen::VectorXd v = Eigen::VectorXd::Constant(7, 0.3);
  double q[7];
  const std::size_t before = allocations();
  commander.restart(q0);
  for (int k = 0; k < 1000; ++k) {
    commander.integrate(v, 1e-3);
    if (k % 5 == 4) commander.finish(q);
  }
  assert_int_equal(allocations() - before, 0);
  ASSERT_NEAR(q[0], 0.3, 1e-9);
}

}  // namespace
}  // namespace dmpfield::test

using namespace dmpfield::test;
DMPFIELD_TEST_MAIN(cmocka_unit_test(drake_node_drives_a_position_arm_to_done),
                   cmocka_unit_test(gap_in_status_restarts_from_the_measured_pose),
                   cmocka_unit_test(commander_limits_the_step_and_the_margin),
                   cmocka_unit_test(commander_allocates_nothing))
