// SPDX-License-Identifier: BSD-3-Clause
#include "dmp_planner/drake_commander.hpp"

#include <algorithm>
#include <stdexcept>

#include "common/drake_iiwa.hpp"

namespace dmpfield::planner_node {

DrakeCommander::DrakeCommander(const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                               const Eigen::VectorXd& velocity_limits, double status_period)
    : lower_(lower.array() + nodes::kDrakeLimitMargin),
      upper_(upper.array() - nodes::kDrakeLimitMargin),
      max_step_(velocity_limits * status_period),
      position_(Eigen::VectorXd::Zero(lower.size())),
      last_(Eigen::VectorXd::Zero(lower.size())) {
  if (upper.size() != lower.size() || velocity_limits.size() != lower.size()) {
    throw std::invalid_argument("DrakeCommander: the limits differ in size");
  }
  if (!(status_period > 0.0) || (upper_.array() < lower_.array()).any()) {
    throw std::invalid_argument(
        "DrakeCommander: expected a status period > 0 and joint ranges wider than 2 degrees");
  }
}

void DrakeCommander::restart(const Eigen::VectorXd& measured) {
  position_ = measured;
  last_ = measured;
  started_ = true;
}

void DrakeCommander::integrate(const Eigen::VectorXd& v, double dt) { position_ += v * dt; }

int DrakeCommander::finish(double* joint_position) {
  int limited = 0;
  for (Eigen::Index j = 0; j < position_.size(); ++j) {
    const double low = std::max(lower_[j], last_[j] - max_step_[j]);
    const double high = std::min(upper_[j], last_[j] + max_step_[j]);
    // A last command outside the margin (a start there) may only move inward.
    const double value =
        std::clamp(position_[j], std::min(low, last_[j]), std::max(high, last_[j]));
    if (value != position_[j]) ++limited;
    position_[j] = value;
    last_[j] = value;
    joint_position[j] = value;
  }
  return limited;
}

}  // namespace dmpfield::planner_node
