// SPDX-License-Identifier: BSD-3-Clause
// Drake's iiwa protocol as drake-iiwa-driver speaks it: one lcmt_iiwa_status every 5 ms, answered
// by one lcmt_iiwa_command of joint positions (position control); the driver keeps commands
// 1 degree inside the joint limits.
#pragma once

#include <array>
#include <cmath>
#include <vector>

#include <Eigen/Core>

#include "drake/lcmt_iiwa_status.hpp"

namespace dmpfield::nodes {

inline constexpr double kDrakeStatusPeriod = 0.005;              // s (200 Hz)
inline constexpr double kDrakeLimitMargin = 1.0 * M_PI / 180.0;  // rad inside each joint limit

// The seven per-joint arrays of a Drake status, for sizing them (reserve to receive, resize to
// send).
inline std::array<std::vector<double>*, 7> drake_status_arrays(::drake::lcmt_iiwa_status& status) {
  return {&status.joint_position_measured,  &status.joint_velocity_estimated,
          &status.joint_position_commanded, &status.joint_position_ipo,
          &status.joint_torque_measured,    &status.joint_torque_commanded,
          &status.joint_torque_external};
}

// Clamps each q[j] into [lower[j] + kDrakeLimitMargin, upper[j] - kDrakeLimitMargin]; returns the
// number of entries changed. q has lower.size() entries.
inline int clamp_to_drake_limits(double* q, const Eigen::VectorXd& lower,
                                 const Eigen::VectorXd& upper) {
  int clamped = 0;
  for (Eigen::Index j = 0; j < lower.size(); ++j) {
    const double low = lower[j] + kDrakeLimitMargin;
    const double high = upper[j] - kDrakeLimitMargin;
    const double value = q[j] < low ? low : (q[j] > high ? high : q[j]);
    if (value != q[j]) ++clamped;
    q[j] = value;
  }
  return clamped;
}

}  // namespace dmpfield::nodes
