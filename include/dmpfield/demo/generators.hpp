// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// Demonstration generators for the report's experiments.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dmpfield/demo/trajectory.hpp"

namespace dmpfield {

/// Samples of [0, duration] spaced by dt: round(duration / dt) + 1 samples, the last at `duration`.
/// Throws std::invalid_argument unless duration and dt are finite, dt > 0 and duration >= 2 dt.
Eigen::VectorXd sample_times(double duration, double dt);

/// Cubic "minimum acceleration" polynomial per dimension (report eq. 2.2) meeting position and
/// velocity at both ends; positions, velocities and accelerations are exact.
Trajectory min_accel_trajectory(const Eigen::VectorXd& start, const Eigen::VectorXd& goal,
                                const Eigen::VectorXd& start_velocity,
                                const Eigen::VectorXd& goal_velocity, double duration, double dt);

/// y_d(t) = offset_d + amplitude_d sin(2 pi frequency_d t + phase_d) per dimension (frequency in
/// Hz, phase in rad); the report's joint-space demonstration is amplitude 1, frequency 1 / (2 pi).
Trajectory sine_trajectory(const Eigen::VectorXd& amplitude, const Eigen::VectorXd& frequency,
                           const Eigen::VectorXd& phase, const Eigen::VectorXd& offset,
                           double duration, double dt);

/// Time law s(t) of a SLERP: linear (the report's eq. 2.8) or the cubic of eq. 2.2 at rest at both
/// ends (s = 3 u^2 - 2 u^3, u = t / T).
enum class SlerpTimeLaw { kLinear, kCubic };

/// q(t) = slerp(q0, q1, s(t)) on the shortest rotation with its exact world-frame angular velocity
/// s'(t) rho and acceleration s''(t) rho, rho = rotation_error(q1, q0).
OrientationTrajectory slerp_trajectory(const Eigen::Quaterniond& q0, const Eigen::Quaterniond& q1,
                                       double duration, double dt, SlerpTimeLaw law);

}  // namespace dmpfield
