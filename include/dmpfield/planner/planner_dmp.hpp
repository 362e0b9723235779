// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// The learned DMP a Planner runs, with the demonstrated path it re-enters on. Learned once
/// from in-memory demonstrations (no file reading); the Planner's per-run state (the rollouts)
/// refers to it, Pinocchio's Model/Data split.
#pragma once

#include <memory>
#include <optional>

#include <Eigen/Core>

#include "dmpfield/demo/trajectory.hpp"
#include "dmpfield/dmp/discrete_dmp.hpp"
#include "dmpfield/dmp/parameters.hpp"
#include "dmpfield/dmp/pose_dmp.hpp"
#include "dmpfield/dmp/rhythmic_dmp.hpp"
#include "dmpfield/planner/planner_settings.hpp"

namespace dmpfield {

/// One learned DMP per control mode: `pose` in ControlMode::kPose, `dmp` in kPosition (3-D, m,
/// world frame) and kJoint (N-D, rad). Immutable after learning; copies share the models.
struct PlannerDmp {
  std::shared_ptr<const PoseDmp> pose;     ///< pose mode, else null
  std::shared_ptr<const DiscreteDmp> dmp;  ///< position and joint modes, else null
  /// A rhythmic DMP of the control point's position (pose and position modes; `pose` and `dmp`
  /// are then null): the planner runs its cycles around the anchor (RhythmicTask,
  /// rhythmic_task.hpp) until planner.cycles or Planner::stop().
  std::shared_ptr<const RhythmicDmp> rhythmic;
  double amplitude = 1.0;  ///< rhythmic: the amplitude factor r it starts with (>= 0)
  Eigen::VectorXd anchor;  ///< rhythmic: m, world, the anchor g it starts with; empty: g_demo
  /// Rhythmic, pose mode: the orientation held during the cycles (the demonstration's first
  /// orientation); none: the flange's at the start configuration (or the measured one).
  std::optional<Eigen::Quaterniond> held_orientation;
  double time_scale = 1.0;  ///< tau = time_scale * T (T the demonstration's)
  /// The demonstrated positions, one sample per row (m, world; rad in joint mode), for resuming
  /// part-way along the motion.
  Eigen::MatrixXd path;
  /// s, the demonstration's times of `path`'s rows (not scaled by time_scale).
  Eigen::VectorXd times;
};

/// Learns the DMP of `mode` from a demonstration: pose needs a 3-D position and an orientation,
/// position a 3-D position only, joint `joints` positions (rad, one per joint of the chain) and
/// no orientation. time_scale > 0. Throws std::invalid_argument when the demonstration does not
/// fit the mode or the learning rejects it. Allocates (not real-time).
PlannerDmp learn_planner_dmp(ControlMode mode, const DmpParameters& parameters,
                             const std::optional<Trajectory>& position,
                             const std::optional<OrientationTrajectory>& orientation,
                             double time_scale, int joints);

/// Learns a rhythmic DMP of the control point's position (3-D, m, world) for `mode` (pose or
/// position; joint mode throws) from a periodic demonstration: `period` in s (NaN: estimated,
/// estimate_period), amplitude r >= 0 and anchor (3 values, m; empty: the demonstration's) to
/// start with. In pose mode the orientation, if given, is held at its first sample. Throws
/// std::invalid_argument when the demonstration or the values do not fit. Allocates.
PlannerDmp learn_rhythmic_planner_dmp(ControlMode mode, const RhythmicParameters& parameters,
                                      double period, const std::optional<Trajectory>& position,
                                      const std::optional<OrientationTrajectory>& orientation,
                                      double time_scale, double amplitude,
                                      const Eigen::VectorXd& anchor);

}  // namespace dmpfield
