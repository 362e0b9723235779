// SPDX-License-Identifier: BSD-3-Clause
#include "dmpfield/planner/planner_dmp.hpp"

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

}  // namespace dmpfield
