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

class ChainData {
 public:
  explicit ChainData(const SerialChain& chain);

  // X_WF of every frame (num_frames()), valid after forward_kinematics.
  std::vector<Eigen::Isometry3d> X_WF;
  // Scratch of inverse_kinematics: 6 x N Jacobian, its damped pseudo-inverse, N-vectors.
  Eigen::Matrix<double, 6, Eigen::Dynamic> J;
  DampedPinvWorkspace pinv;
  Eigen::VectorXd dq;
};

}  // namespace dmpfield
