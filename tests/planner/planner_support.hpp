// SPDX-License-Identifier: BSD-3-Clause
// Shared by the planner tests: configurations from config/ and a kinematic closed loop.
#pragma once

#include <cstdlib>
#include <string>

#include <vector>

#include "dmpfield/kinematics/forward_kinematics.hpp"
#include "dmpfield/planner/planner.hpp"
#include "iiwa_start.hpp"
#include "test_support.hpp"

namespace dmpfield::test {

// The arm as a perfect velocity source: q += q_dot dt after every tick.
struct KinematicRun {
  double max_velocity_ratio = 0.0;  // max |q_dot_i| / velocity limit_i
  double min_limit_margin = 1e9;    // rad, min distance of q to a position limit
  double min_clearance = 1e9;       // m, planner's measured clearance
  double min_arm_clearance = 1e9;   // m, planner's measured link clearance
  double max_tracking_error = 0.0;  // m, |p_desired - p| while running
  double time_done = -1.0;          // s on the planner clock, -1 if never done
  bool scaled = false;
  double max_command_step = 0.0;  // rad/s, max |q_dot_i(k) - q_dot_i(k-1)| over ticks k >= 1
  PlannerOutput last;
  Eigen::VectorXd q;  // rad, the joints at the end
};

inline KinematicRun run_kinematically(Planner& planner, Eigen::VectorXd q, double seconds) {
  KinematicRun run;
  const SerialChain& chain = planner.chain();
  Eigen::VectorXd dq = Eigen::VectorXd::Zero(chain.num_joints());
  const int ticks = static_cast<int>(seconds / planner.period());
  for (int k = 0; k < ticks; ++k) {
    const PlannerOutput& out = planner.tick(q, dq);
    if (k > 0) {
      run.max_command_step =
          std::max(run.max_command_step, (out.joint_velocity - dq).cwiseAbs().maxCoeff());
    }
    dq = out.joint_velocity;
    q += dq * planner.period();
    for (int i = 0; i < chain.num_joints(); ++i) {
      run.max_velocity_ratio =
          std::max(run.max_velocity_ratio, std::fabs(dq[i]) / chain.velocity_limits()[i]);
      run.min_limit_margin =
          std::min(run.min_limit_margin,
                   std::min(q[i] - chain.lower_limits()[i], chain.upper_limits()[i] - q[i]));
    }
    run.min_clearance = std::min(run.min_clearance, out.min_clearance);
    run.min_arm_clearance = std::min(run.min_arm_clearance, out.arm_clearance);
    run.scaled = run.scaled || out.velocity_scaled;
    if (out.state == PlannerState::kRunning) {
      run.max_tracking_error =
          std::max(run.max_tracking_error, (out.desired_position - out.measured_position).norm());
    }
    run.last = out;
    if (out.state == PlannerState::kDone && run.time_done < 0.0) run.time_done = planner.clock();
    if (out.state == PlannerState::kDone || out.state == PlannerState::kFault) break;
  }
  run.q = q;
  return run;
}

// `count` obstacles of radius 4 cm around the moving links of the chain at q, each 5 cm from a
// link's surface (inside the default influence distance, outside the safety distance), spread
// along the links and around them; with the planner's live-obstacle defaults.
inline std::vector<Obstacle> obstacles_near_the_arm(const Planner& planner,
                                                    const Eigen::VectorXd& q, int count) {
  const SerialChain& chain = planner.chain();
  ChainData data(chain);
  forward_kinematics(chain, data, q);
  std::vector<const LinkCapsule*> moving;
  for (const LinkCapsule& capsule : chain.capsules()) {
    if (capsule.frame >= chain.joint_frame(0)) moving.push_back(&capsule);
  }
  std::vector<Obstacle> obstacles;
  for (int k = 0; k < count; ++k) {
    const LinkCapsule& capsule = *moving[k % moving.size()];
    const Eigen::Isometry3d& X = frame_pose(data, capsule.frame);
    const double along = 0.5 + 0.4 * std::sin(1.7 * k);
    const Eigen::Vector3d axis = (X.linear() * (capsule.b - capsule.a)).normalized();
    const Eigen::Vector3d side = axis.unitOrthogonal();
    const Eigen::Vector3d direction = Eigen::AngleAxisd(2.4 * k, axis) * side;
    Obstacle obstacle = planner.obstacle_defaults();
    obstacle.radius = 0.04;
    obstacle.position = X * (capsule.a + along * (capsule.b - capsule.a)) +
                        (capsule.radius + 0.05 + obstacle.radius) * direction;
    obstacle.velocity = Eigen::Vector3d::Zero();
    obstacles.push_back(obstacle);
  }
  return obstacles;
}

}  // namespace dmpfield::test
