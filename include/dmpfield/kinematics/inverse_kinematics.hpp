// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// Damped least-squares inverse kinematics of the pose of a point fixed in a frame of a chain.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dmpfield/kinematics/chain_data.hpp"
#include "dmpfield/kinematics/serial_chain.hpp"

namespace dmpfield {

/// Settings of inverse_kinematics.
struct IkOptions {
  int max_iterations = 200;             ///< >= 1
  double damping = 1e-2;                ///< lambda of the damped pseudo-inverse, >= 0
  double tolerance_position = 1e-6;     ///< m, > 0
  double tolerance_orientation = 1e-6;  ///< rad, > 0
  double max_step = 0.5;                ///< rad, largest |dq|_inf per iteration, > 0
  bool clamp_to_limits = true;          ///< clamp q into [lower, upper] after every step
  bool position_only = false;           ///< track the position only (orientation error set to 0)

  /// Throws std::invalid_argument naming the first bad option, its value and the valid range.
  void validate() const;
};

/// What inverse_kinematics reached.
struct IkResult {
  bool converged;         ///< both errors below their tolerances
  int iterations;         ///< steps taken
  double position_error;  ///< |p_target - p_WP| (m) at the returned q
  /// Angle of R_target R_WF^T (rad) at the returned q; 0 when options.position_only.
  double orientation_error;
  bool within_limits;  ///< lower <= q <= upper for every joint at the returned q
};

/// Iterates q <- clamp(q + J^+ e) with e = [p_target - p_WP; log(R_target R_WF^T)] (world frame,
/// rotation vector), J = frame_jacobian(frame, p_FP) and J^+ its damped pseudo-inverse, until the
/// errors fall below the tolerances, max_iterations steps were taken or J J^T + damping^2 I is
/// singular. Each step is scaled down to |dq|_inf <= max_step. X_W_target: target pose of the point
/// P (the frame F's orientation, P's position), in the base frame W; p_FP in m, in F. q: size N, in
/// the seed, out the last iterate (rad). data is left at the returned q. Throws
/// std::invalid_argument for bad options, frame or q size; otherwise no allocation.
IkResult inverse_kinematics(const SerialChain& chain, ChainData& data, int frame,
                            const Eigen::Vector3d& p_FP, const Eigen::Isometry3d& X_W_target,
                            const IkOptions& options, Eigen::Ref<Eigen::VectorXd> q);

/// e = [p_target - p_WP; log(R_target R_WF^T)] of the last forward_kinematics, the error that
/// inverse_kinematics drives to 0 (world frame; m, rad). Precondition: 0 <= frame < num_frames()
/// (not checked). No allocation.
Eigen::Matrix<double, 6, 1> pose_error(const ChainData& data, int frame,
                                       const Eigen::Vector3d& p_FP,
                                       const Eigen::Isometry3d& X_W_target);

}  // namespace dmpfield
