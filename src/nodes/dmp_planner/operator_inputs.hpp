// SPDX-License-Identifier: BSD-3-Clause
// dmp-planner's operator inputs, each received through common/receiver.hpp and checked before
// the Planner takes it (planner_node_goal.cpp):
// - GoalGate: PLANNER_GOAL, a new goal inside the arm's reach and planner.goal_workspace, and the
//   goal lines of the log (rapid goal changes are all taken; a line after a quiet second); its
//   STOP and AMPLITUDE commands to the rhythmic task (Planner::stop, set_amplitude);
// - ObstacleGate: OBSTACLES, live obstacles (common/obstacle_messages.hpp) inside
//   planner.obstacle_bounds, with the simulator's overlap rule at the measured pose.
#pragma once

#include <cstdint>
#include <memory>

#include <Eigen/Core>

#include "common/async_log.hpp"
#include "common/obstacle_messages.hpp"
#include "common/receiver.hpp"
#include "dmp_planner/arm_link.hpp"
#include "dmpfield/config/planner_config.hpp"
#include "dmpfield/kinematics/arm_overlap.hpp"
#include "dmpfield/kinematics/chain_data.hpp"
#include "dmpfield/obstacles_t.hpp"
#include "dmpfield/planner/planner.hpp"
#include "dmpfield/planner_goal_t.hpp"

namespace dmpfield::planner_node {

// The sphere a flange goal must lie in: centre the shoulder (m, world), radius the arm's reach.
struct GoalReach {
  Eigen::Vector3d shoulder;
  double radius;
};
// The arm's reach for goals.
GoalReach goal_reach(const SerialChain& chain);

class GoalGate {
 public:
  GoalGate(const NodeWiring& wiring, const Planner& planner, const WorkspaceBox& workspace);
  // PLANNER_GOAL's bytes, received at receipt_utime (us, Unix): given to the planner, or rejected.
  void receive(const void* data, int size, std::int64_t receipt_utime, Planner& planner);
  // For the progress line: names the latest goal when goals were taken since the last goal line.
  void log_latest(const Planner& planner);

 private:
  // PLANNER_GOAL's STOP or AMPLITUDE: to the planner's rhythmic task, or rejected (kGoalMode).
  void rhythmic_command(const planner_goal_t& goal, Planner& planner);
  // "new goal [x, y, z] (goals taken: N, K since the last line)" for the latest goal taken.
  void log_goals(const char* what, bool with_orientation, double clock);

  static constexpr double kLinePeriod = 1.0;  // s of the planner's clock between goal lines
  nodes::AsyncLog& log_;
  nodes::Receiver<planner_goal_t> in_;
  const GoalReach reach_;         // positions farther from the shoulder are refused
  const WorkspaceBox workspace_;  // planner.goal_workspace
  long long taken_ = 0;
  long long logged_ = 0;  // taken_ at the last goal line
  double last_line_ = -1.0;
  Eigen::Vector3d latest_ = Eigen::Vector3d::Zero();
};

class ObstacleGate {
 public:
  ObstacleGate(const NodeWiring& wiring, const Planner& planner,
               const nodes::ObstacleBounds& bounds);
  // OBSTACLES's bytes, received at unix_utime (us): each entry applied to the planner's
  // obstacles or rejected; the overlap rule uses the feed's measured pose (none before a status).
  void receive(const void* data, int size, std::int64_t unix_utime, Planner& planner,
               const StatusFeed& feed);

 private:
  struct Table;
  nodes::Receiver<obstacles_t> in_;
  nodes::ObstacleOwners owners_;  // which sender added each live obstacle id
  ChainData overlap_data_;        // the overlap rule's kinematics at the measured pose
  ArmOverlap overlap_;            // of the latest obstacle refused by it
  const nodes::ObstacleBounds bounds_;
};

}  // namespace dmpfield::planner_node
