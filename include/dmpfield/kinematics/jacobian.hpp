// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// Geometric Jacobian of a point fixed in a frame of a SerialChain (Siciliano et al., Robotics,
/// section 3.1; Pinocchio's getFrameJacobian with LOCAL_WORLD_ALIGNED).
#pragma once

#include <Eigen/Core>

#include "dmpfield/kinematics/chain_data.hpp"
#include "dmpfield/kinematics/serial_chain.hpp"

namespace dmpfield {

/// J (6 x N, rows vx vy vz wx wy wz, world frame W) of the point P fixed in frame F at p_FP (m, in
/// F), so that [v_WP; w_WF] = J q_dot. Column j of a revolute joint moving F is
/// [a_W x (p_WP - o_W); a_W] with a_W its axis and o_W its origin in W; other columns are 0.
/// Preconditions (not checked): forward_kinematics(chain, data, q) called for the q of interest,
/// 0 <= frame < num_frames(), J.cols() == num_joints(). No allocation.
void frame_jacobian(const SerialChain& chain, const ChainData& data, int frame,
                    const Eigen::Vector3d& p_FP,
                    Eigen::Ref<Eigen::Matrix<double, 6, Eigen::Dynamic>> J);

}  // namespace dmpfield
