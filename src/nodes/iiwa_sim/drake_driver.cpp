// SPDX-License-Identifier: BSD-3-Clause
#include "iiwa_sim/drake_driver.hpp"

#include <cmath>
#include <stdexcept>

#include "common/drake_iiwa.hpp"

namespace dmpfield::sim {

DrakeDriver::DrakeDriver(const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                         const Eigen::VectorXd& initial_q, double dt, double status_period)
    : lower_(lower),
      upper_(upper),
      dt_(dt),
      status_period_(status_period),
      command_(initial_q),
      reference_(initial_q),
      feedforward_(Eigen::VectorXd::Zero(initial_q.size())),
      targets_(Eigen::VectorXd::Zero(initial_q.size())) {
  if (lower.size() != initial_q.size() || upper.size() != initial_q.size()) {
    throw std::invalid_argument("DrakeDriver: limits and initial_q differ in size");
  }
  if (!(dt > 0.0) || !(status_period >= dt)) {
    throw std::invalid_argument("DrakeDriver: expected 0 < dt <= status_period");
  }
}

int DrakeDriver::accept(const double* joint_position) {
  for (Eigen::Index j = 0; j < command_.size(); ++j) command_[j] = joint_position[j];
  const int clamped = nodes::clamp_to_drake_limits(command_.data(), lower_, upper_);
  steps_left_ = static_cast<int>(std::lround(status_period_ / dt_));
  feedforward_ = (command_ - reference_) / (steps_left_ * dt_);
  commanded_ = true;
  return clamped;
}

const Eigen::VectorXd& DrakeDriver::velocity_targets(const Eigen::VectorXd& q) {
  // The error to where the reference is at the start of the step, plus the reference's motion
  // during the step.
  targets_ = kServoGain * (reference_ - q);
  if (steps_left_ > 0) {
    targets_ += feedforward_;
    if (--steps_left_ == 0) {
      reference_ = command_;
    } else {
      reference_ += feedforward_ * dt_;
    }
  }
  return targets_;
}

void DrakeDriver::fill_status(const SimState& state, ::drake::lcmt_iiwa_status& status) const {
  for (Eigen::Index j = 0; j < command_.size(); ++j) {
    status.joint_position_measured[j] = state.q[j];
    status.joint_velocity_estimated[j] = state.qd[j];
    status.joint_position_commanded[j] = command_[j];
    status.joint_position_ipo[j] = reference_[j];
    status.joint_torque_measured[j] = -state.tau[j];
    status.joint_torque_commanded[j] = -state.tau[j];
    status.joint_torque_external[j] = 0.0;
  }
}

}  // namespace dmpfield::sim
