// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// Mutable workspace of the kinematics algorithms for one SerialChain (Pinocchio's Data): every
/// buffer is sized at construction so that forward_kinematics, frame_jacobian and the damped
/// pseudo-inverse allocate nothing per call.
#pragma once

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dmpfield/kinematics/damped_pinv.hpp"
#include "dmpfield/kinematics/serial_chain.hpp"

namespace dmpfield {

/// The per-call state of one SerialChain: the frames' world poses and the scratch of
/// inverse_kinematics. One ChainData per thread of use; it holds no reference to the chain, but
/// must only be used with the chain (or an identical one) it was built from.
class ChainData {
 public:
  /// Sizes every buffer for `chain` (num_frames() poses, N = num_joints() columns), X_WF all
  /// identity. Allocates (here only, never per call of the algorithms).
  explicit ChainData(const SerialChain& chain);

  /// X_WF of every frame (num_frames() entries, indexed by frame): the pose of frame F in the
  /// base frame W, valid after forward_kinematics.
  std::vector<Eigen::Isometry3d> X_WF;
  /// Scratch of inverse_kinematics: the 6 x N Jacobian (world frame, rows vx vy vz wx wy wz).
  Eigen::Matrix<double, 6, Eigen::Dynamic> J;
  DampedPinvWorkspace pinv;  ///< scratch of inverse_kinematics: the damped pseudo-inverse of J
  Eigen::VectorXd dq;        ///< scratch of inverse_kinematics: the joint step (rad, size N)
};

}  // namespace dmpfield
