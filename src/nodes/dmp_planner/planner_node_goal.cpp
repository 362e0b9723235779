// SPDX-License-Identifier: BSD-3-Clause
// PlannerNode: the operators' requests, PLANNER_GOAL (a new goal inside the arm's reach and the
// goal workspace, the goal lines of the log) and OBSTACLES (live obstacles,
// common/obstacle_messages.hpp, with the simulator's overlap rule).
#include <cstdio>
#include <optional>
#include <string>

#include "common/channels.hpp"
#include "common/message_checks.hpp"
#include "common/obstacle_messages.hpp"
#include "dmp_planner/planner_node.hpp"
#include "dmp_planner/planner_node_impl.hpp"
#include "dmpfield/kinematics/arm_overlap.hpp"
#include "dmpfield/kinematics/chain_data.hpp"
#include "dmpfield/kinematics/forward_kinematics.hpp"

namespace dmpfield::planner_node {

// The arm's reach for goals: the shoulder (origin of the second joint's frame, on the first
// joint's axis for the iiwa) and the summed lengths from it to the flange along the chain, an
// upper bound of how far the flange gets from the shoulder.
GoalReach goal_reach(const SerialChain& chain) {
  ChainData data(chain);
  forward_kinematics(chain, data, Eigen::VectorXd::Zero(chain.num_joints()));
  const int shoulder = chain.joint_frame(chain.num_joints() > 1 ? 1 : 0);
  GoalReach reach{frame_pose(data, shoulder).translation(), 0.0};
  for (int f = shoulder + 1; f < chain.num_frames(); ++f) {
    reach.radius +=
        (frame_pose(data, f).translation() - frame_pose(data, f - 1).translation()).norm();
  }
  return reach;
}

// The planner's obstacles as the table apply_obstacles updates, with the overlap rule of the
// simulator (arm_overlap.hpp) at the latest measured pose: a sphere overlapping a link is
// refused (kOverlaps). Before the first status the pose is unknown and nothing is refused.
struct PlannerNode::ObstacleTable {
  PlannerNode& node;
  ObstacleUpdate update(int id, const Obstacle& obstacle, double lifetime, double now) {
    if (node.have_status_ && obstacle.position.size() == 3) {
      forward_kinematics(node.planner_.chain(), node.overlap_data_, node.q_);
      node.overlap_ = arm_overlap(node.planner_.chain(), node.overlap_data_, obstacle.position,
                                  obstacle.radius);
      if (node.overlap_.overlaps()) return ObstacleUpdate::kOverlaps;
    }
    return node.planner_.obstacles().update(id, obstacle, lifetime, now);
  }
  void remove(int id) { node.planner_.obstacles().remove(id); }
  std::string refusal(ObstacleUpdate update) const {
    if (update != ObstacleUpdate::kOverlaps) return to_string(update);
    return describe(node.planner_.chain(), node.overlap_);
  }
};

void PlannerNode::handle_obstacles(const void* data, int size, std::int64_t unix_utime) {
  const obstacles_t* message = obstacles_in_.receive(data, size, unix_utime);
  if (message == nullptr) return;
  ObstacleTable table{*this};
  nodes::apply_obstacles(*message, unix_utime, planner_.clock(), planner_.obstacle_defaults(),
                         bounds_, table, owners_,
                         [this, message](nodes::ObstacleRefusal refusal, auto reason) {
                           obstacles_in_.reject(obstacle_kind(refusal), message->sender_id, reason);
                         });
}

void PlannerNode::handle_goal(const void* data, int size, std::int64_t arrival_utime) {
  const std::int64_t receipt = arrival_utime > 0 ? arrival_utime : nodes::unix_utime_now();
  const planner_goal_t* goal = goal_in_.receive(data, size, receipt);
  if (goal == nullptr) return;
  const Eigen::Vector3d position(goal->position[0], goal->position[1], goal->position[2]);
  const double from_shoulder = (position - reach_.shoulder).norm();
  if (from_shoulder > reach_.radius) {
    goal_in_.reject(kGoalReach, goal->sender_id, [&] {
      char text[160];
      std::snprintf(text, sizeof(text),
                    "position [%g, %g, %g] is %.3f m from the shoulder, beyond the arm's reach "
                    "%.3f m",
                    position.x(), position.y(), position.z(), from_shoulder, reach_.radius);
      return std::string(text);
    });
    return;
  }
  for (int i = 0; i < 3; ++i) {
    if (!(position[i] >= goal_workspace_.min[i] && position[i] <= goal_workspace_.max[i])) {
      goal_in_.reject(kGoalWorkspace, goal->sender_id, [&] {
        char text[160];
        std::snprintf(text, sizeof(text),
                      "position[%d] = %g: outside the goal workspace [%g, %g] "
                      "(planner.goal_workspace)",
                      i, position[i], goal_workspace_.min[i], goal_workspace_.max[i]);
        return std::string(text);
      });
      return;
    }
  }
  std::optional<Eigen::Quaterniond> orientation;
  if (goal->has_orientation) {
    orientation = Eigen::Quaterniond(goal->orientation[0], goal->orientation[1],
                                     goal->orientation[2], goal->orientation[3])
                      .normalized();
  }
  if (planner_.set_goal(position, orientation) != Status::kOk) {
    goal_in_.reject(kGoalMode, goal->sender_id,
                    [] { return std::string("the planner's mode does not take this goal"); });
    return;
  }
  // Rapid goal changes are all taken at once; the log names a goal after a quiet second, and
  // the goals taken since in the next progress line (report, once a second).
  ++goals_taken_;
  latest_goal_ = position;
  if (last_goal_line_ < 0.0 || planner_.clock() - last_goal_line_ >= kGoalLinePeriod) {
    log_goals("new goal", orientation.has_value());
  }
}

void PlannerNode::log_goals(const char* what, bool with_orientation) {
  last_goal_line_ = planner_.clock();
  log_.print(stdout,
             "dmp-planner: t = %.3f s: %s [%.4f, %.4f, %.4f]%s (goals taken: %lld, %lld since the "
             "last line)\n",
             planner_.clock(), what, latest_goal_.x(), latest_goal_.y(), latest_goal_.z(),
             with_orientation ? " with orientation" : "", goals_taken_,
             goals_taken_ - goals_logged_);
  goals_logged_ = goals_taken_;
}

}  // namespace dmpfield::planner_node
