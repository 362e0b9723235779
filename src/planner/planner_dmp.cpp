// SPDX-License-Identifier: BSD-3-Clause
#include "dmpfield/planner/planner_dmp.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace dmpfield {

PlannerDmp learn_planner_dmp(ControlMode mode, const DmpParameters& parameters,
                             const std::optional<Trajectory>& position,
                             const std::optional<OrientationTrajectory>& orientation,
                             double time_scale, int joints) {
  const int dimensions = position ? position->dimensions() : 0;
  PlannerDmp learned;
  switch (mode) {
    case ControlMode::kPose:
      if (!position || dimensions != 3 || !orientation) {
        throw std::invalid_argument(
            "planner.mode pose needs a demonstration with a 3-D position and an orientation");
      }
      learned.pose = std::make_shared<const PoseDmp>(parameters, *position, *orientation);
      break;
    case ControlMode::kPosition:
      if (!position || dimensions != 3 || orientation) {
        throw std::invalid_argument(
            "planner.mode position needs a demonstration with a 3-D position only");
      }
      learned.dmp = std::make_shared<const DiscreteDmp>(parameters, *position);
      break;
    case ControlMode::kJoint:
      if (!position || dimensions != joints || orientation) {
        throw std::invalid_argument("planner.mode joint needs a demonstration of " +
                                    std::to_string(joints) + " joint positions, got " +
                                    std::to_string(dimensions) + " dimensions");
      }
      learned.dmp = std::make_shared<const DiscreteDmp>(parameters, *position);
      break;
  }
  learned.time_scale = time_scale;
  learned.path = position->y;
  learned.times = position->t;
  return learned;
}

PlannerDmp learn_rhythmic_planner_dmp(ControlMode mode, const RhythmicParameters& parameters,
                                      double period, const std::optional<Trajectory>& position,
                                      const std::optional<OrientationTrajectory>& orientation,
                                      double time_scale, double amplitude,
                                      const Eigen::VectorXd& anchor) {
  if (mode == ControlMode::kJoint) {
    throw std::invalid_argument(
        "a rhythmic DMP runs in planner.mode pose or position (of the control point), not joint");
  }
  if (!position || position->dimensions() != 3) {
    throw std::invalid_argument(
        "a rhythmic planner task needs a 3-D position demonstration (m, world frame)");
  }
  if (mode == ControlMode::kPosition && orientation) {
    throw std::invalid_argument(
        "planner.mode position needs a demonstration with a 3-D position only");
  }
  if (!(std::isfinite(amplitude) && amplitude >= 0.0)) {
    throw std::invalid_argument("rhythmic amplitude " + std::to_string(amplitude) +
                                ": expected a finite number >= 0");
  }
  if (anchor.size() != 0 && (anchor.size() != 3 || !anchor.allFinite())) {
    throw std::invalid_argument("rhythmic anchor: expected 3 finite numbers (m, world frame)");
  }
  PlannerDmp learned;
  learned.rhythmic = std::make_shared<const RhythmicDmp>(parameters, *position, period);
  learned.amplitude = amplitude;
  learned.anchor = anchor;
  if (mode == ControlMode::kPose && orientation && !orientation->q.empty()) {
    learned.held_orientation = orientation->q.front().normalized();
  }
  learned.time_scale = time_scale;
  learned.path = position->y;
  learned.times = position->t;
  return learned;
}

}  // namespace dmpfield
