// SPDX-License-Identifier: BSD-3-Clause
// GoalGate and ObstacleGate (operator_inputs.hpp): PLANNER_GOAL (a new goal inside the arm's
// reach and the goal workspace, the goal lines of the log) and OBSTACLES (live obstacles,
// common/obstacle_messages.hpp, with the simulator's overlap rule).
#include <cstdio>
#include <optional>
#include <string>

#include "common/channels.hpp"
#include "dmp_planner/operator_inputs.hpp"
#include "dmp_planner/planner_rejections.hpp"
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

GoalGate::GoalGate(const NodeWiring& wiring, const Planner& planner, const WorkspaceBox& workspace)
    : log_(wiring.log),
      in_(wiring.rejections, nodes::kPlannerGoalChannel, wiring.refusals.rejected, kGoalInvalid,
          wiring.bus.key(), true),
      reach_(goal_reach(planner.chain())),
      workspace_(workspace) {}

void GoalGate::receive(const void* data, int size, std::int64_t receipt_utime, Planner& planner) {
  const planner_goal_t* goal = in_.receive(data, size, receipt_utime);
  if (goal == nullptr) return;
  if (goal->command != planner_goal_t::GOAL) {
    rhythmic_command(*goal, planner);
    return;
  }
  const Eigen::Vector3d position(goal->position[0], goal->position[1], goal->position[2]);
  const double from_shoulder = (position - reach_.shoulder).norm();
  if (from_shoulder > reach_.radius) {
    in_.reject(kGoalReach, goal->sender_id, [&] {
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
    if (!(position[i] >= workspace_.min[i] && position[i] <= workspace_.max[i])) {
      in_.reject(kGoalWorkspace, goal->sender_id, [&] {
        char text[160];
        std::snprintf(text, sizeof(text),
                      "position[%d] = %g: outside the goal workspace [%g, %g] "
                      "(planner.goal_workspace)",
                      i, position[i], workspace_.min[i], workspace_.max[i]);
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
  if (planner.set_goal(position, orientation) != Status::kOk) {
    in_.reject(kGoalMode, goal->sender_id,
               [] { return std::string("the planner's mode does not take this goal"); });
    return;
  }
  // Rapid goal changes are all taken at once; the log names a goal after a quiet second, and
  // the goals taken since in the next progress line (log_latest, once a second).
  ++taken_;
  latest_ = position;
  if (last_line_ < 0.0 || planner.clock() - last_line_ >= kLinePeriod) {
    log_goals("new goal", orientation.has_value(), planner.clock());
  }
}

// STOP and AMPLITUDE (checked by check_planner_goal): the planner's rhythmic task takes them, or
// the message is refused (a discrete DMP, joint mode, an amplitude after the stop).
void GoalGate::rhythmic_command(const planner_goal_t& goal, Planner& planner) {
  const bool stop = goal.command == planner_goal_t::STOP;
  const Status status = stop ? planner.stop() : planner.set_amplitude(goal.amplitude);
  if (status != Status::kOk) {
    in_.reject(kGoalMode, goal.sender_id, [&] {
      return std::string(stop ? "STOP" : "AMPLITUDE") +
             ": the planner's DMP is not a running rhythmic task (a discrete DMP, or stopped)";
    });
    return;
  }
  if (stop) {
    log_.print(stdout, "dmp-planner: t = %.3f s: stop (PLANNER_GOAL): ending at the anchor\n",
               planner.clock());
  } else {
    log_.print(stdout, "dmp-planner: t = %.3f s: amplitude %.4g (PLANNER_GOAL)\n", planner.clock(),
               goal.amplitude);
  }
}

void GoalGate::log_latest(const Planner& planner) {
  if (taken_ > logged_) log_goals("latest of the goals taken", false, planner.clock());
}

void GoalGate::log_goals(const char* what, bool with_orientation, double clock) {
  last_line_ = clock;
  log_.print(stdout,
             "dmp-planner: t = %.3f s: %s [%.4f, %.4f, %.4f]%s (goals taken: %lld, %lld since the "
             "last line)\n",
             clock, what, latest_.x(), latest_.y(), latest_.z(),
             with_orientation ? " with orientation" : "", taken_, taken_ - logged_);
  logged_ = taken_;
}

// The planner's obstacles as the table apply_obstacles updates, with the overlap rule of the
// simulator (arm_overlap.hpp) at the latest measured pose: a solid of any shape overlapping a
// link is refused (kOverlaps; a plane through the arm's links too, while one under the base, the
// table it stands on, is not). Before the first status the pose is unknown and nothing is
// refused.
struct ObstacleGate::Table {
  ObstacleGate& gate;
  Planner& planner;
  const StatusFeed& feed;
  ObstacleUpdate update(int id, const Obstacle& obstacle, double lifetime, double now) {
    if (feed.has() && obstacle.position.size() == 3) {
      forward_kinematics(planner.chain(), gate.overlap_data_, feed.q());
      gate.overlap_ = arm_overlap(planner.chain(), gate.overlap_data_, obstacle_shape(obstacle));
      if (gate.overlap_.overlaps()) return ObstacleUpdate::kOverlaps;
    }
    return planner.obstacles().update(id, obstacle, lifetime, now);
  }
  void remove(int id) { planner.obstacles().remove(id); }
  std::string refusal(ObstacleUpdate update) const {
    if (update != ObstacleUpdate::kOverlaps) return to_string(update);
    return describe(planner.chain(), gate.overlap_);
  }
};

ObstacleGate::ObstacleGate(const NodeWiring& wiring, const Planner& planner,
                           const nodes::ObstacleBounds& bounds)
    : in_(wiring.rejections, nodes::kObstaclesChannel, wiring.refusals.rejected,
          obstacle_kind(nodes::ObstacleRefusal::kInvalid), wiring.bus.key(), true),
      overlap_data_(planner.chain()),
      bounds_(bounds) {
  in_.message().obstacles.reserve(ObstacleSet::kCapacity);
}

void ObstacleGate::receive(const void* data, int size, std::int64_t unix_utime, Planner& planner,
                           const StatusFeed& feed) {
  const obstacles_t* message = in_.receive(data, size, unix_utime);
  if (message == nullptr) return;
  Table table{*this, planner, feed};
  nodes::apply_obstacles(*message, unix_utime, planner.clock(), planner.obstacle_defaults(),
                         bounds_, table, owners_,
                         [this, message](nodes::ObstacleRefusal refusal, auto reason) {
                           in_.reject(obstacle_kind(refusal), message->sender_id, reason);
                         });
}

}  // namespace dmpfield::planner_node
