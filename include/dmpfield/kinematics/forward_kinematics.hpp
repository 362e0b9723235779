// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// Forward kinematics of a SerialChain: world pose of every frame of the chain.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dmpfield/kinematics/chain_data.hpp"
#include "dmpfield/kinematics/serial_chain.hpp"

namespace dmpfield {

/// Fills data.X_WF with X_WF(f) = X_WF(f - 1) * X_PF(f) * R(a_j, q_j) for every frame, X_WF(0) = I
/// (W the base frame). q: joint positions (rad), size chain.num_joints() (not checked); data built
/// from chain. No allocation, no throw.
void forward_kinematics(const SerialChain& chain, ChainData& data,
                        const Eigen::Ref<const Eigen::VectorXd>& q);

/// X_WF of frame `frame` (pose in the base frame W; 0 <= frame < num_frames(), not checked) after
/// forward_kinematics. No allocation.
inline const Eigen::Isometry3d& frame_pose(const ChainData& data, int frame) {
  return data.X_WF[frame];
}

}  // namespace dmpfield
