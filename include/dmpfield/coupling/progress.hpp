// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// Whether a motion with obstacles arrives: the outcome of a DMP rollout (reached, stalled,
/// collided, timeout) and the "no progress" detector behind `stalled` (issue 17). A stall is the
/// DMP's mean speed below stall_speed for at least stall_time while its goal distance is above
/// goal_tolerance: y stays for stall_time within stall_speed * stall_time of the point where the
/// slow stretch began (an anchor moved to y whenever y leaves that ball). The mean, not |dy/dt|:
/// held in front of a sphere by the dynamic field the DMP chatters at +-0.08 m/s about a fixed
/// point (2-D head-on case of issue 17), which an instantaneous speed threshold never sees; a goal
/// inside an obstacle (surface_distance(goal) < 0 for the obstacles where they are at that step) is
/// a stall at once, at the first step it holds. update() allocates nothing and never throws.
#pragma once

#include <Eigen/Core>

#include "dmpfield/coupling/obstacle_field.hpp"

namespace dmpfield {

/// The thresholds of the detector, all > 0 and finite (validate()).
struct ProgressSettings {
  double stall_speed = 0.01;     ///< position units / s
  double stall_time = 0.5;       ///< s
  double goal_tolerance = 0.01;  ///< position units
  /// std::invalid_argument naming the member, its value and the expected range.
  void validate() const;
};

/// kReached: the goal distance at the end is <= goal_tolerance and no step was inside an
///   obstacle. kCollided: some step was inside an obstacle (surface distance < 0), whatever
///   followed. kStalled: not reached at the end and a stall was detected (the first one is
///   reported). kTimeout: neither (still moving, or slow for less than stall_time, at the end).
enum class Outcome { kReached, kStalled, kCollided, kTimeout };

/// "reached", "stalled", "collided", "timeout".
const char* to_string(Outcome outcome);

/// What happened and where: for kStalled the detected stall, for kCollided the first step inside
/// an obstacle, otherwise the last step.
struct OutcomeReport {
  Outcome outcome = Outcome::kTimeout;
  bool goal_blocked = false;   ///< the stall is a goal inside an obstacle
  double time = 0.0;           ///< s
  Eigen::VectorXd position;    ///< the DMP's position y then
  double goal_distance = 0.0;  ///< |y - g| then
  int obstacle = -1;           ///< index of the nearest obstacle then (to the goal when blocked)
  double clearance = kNoObstacle;  ///< its surface distance to y (to g when blocked)
};

class ProgressMonitor {
 public:
  /// For a position of `dimension` entries (>= 1, any number: a joint-space DMP has 7; the
  /// obstacles, when any, have the same). Throws std::invalid_argument for invalid settings or
  /// dimension < 1.
  ProgressMonitor(const ProgressSettings& settings, int dimension);
  /// One step at time t (s, increasing): the DMP's position y, its goal and the obstacles as
  /// they are at t (count >= 0; y, goal and obstacles of one dimension).
  void update(double t, const Eigen::Ref<const Eigen::VectorXd>& y,
              const Eigen::Ref<const Eigen::VectorXd>& goal, const Obstacle* obstacles, int count);
  /// The outcome after the last update (kTimeout with no update).
  OutcomeReport report() const;
  /// A stall has been detected (at once for a blocked goal).
  bool stalled() const { return stalled_; }
  /// The detected stall (meaningful while stalled()): report() without its copy, for loops that
  /// must not allocate.
  const OutcomeReport& stall() const { return stall_; }
  /// Forgets the detected stall and the current slow stretch (not a collision): the next updates
  /// look for a new stall from scratch. For a loop that goes on after a stall (the planner, once
  /// the DMP moves again). Allocates nothing.
  void restart() {
    stalled_ = false;
    slow_since_ = -1.0;
  }

 private:
  ProgressSettings settings_;
  bool updated_ = false;
  bool collided_ = false;
  bool stalled_ = false;
  double slow_since_ = -1.0;  // s, start of the current slow stretch; < 0 before the first step
  Eigen::VectorXd anchor_;    // y at slow_since_
  OutcomeReport collision_;
  OutcomeReport stall_;
  OutcomeReport last_;
};

}  // namespace dmpfield
