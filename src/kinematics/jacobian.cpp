// SPDX-License-Identifier: BSD-3-Clause
#include "dmpfield/kinematics/jacobian.hpp"

namespace dmpfield {

void frame_jacobian(const SerialChain& chain, const ChainData& data, int frame,
                    const Eigen::Vector3d& p_FP,
                    Eigen::Ref<Eigen::Matrix<double, 6, Eigen::Dynamic>> J) {
  const Eigen::Vector3d p_WP = data.X_WF[frame] * p_FP;
  J.setZero();
  for (int j = 0; j < chain.num_joints() && chain.joint_frame(j) <= frame; ++j) {
    const Eigen::Isometry3d& X_WJ = data.X_WF[chain.joint_frame(j)];
    const Eigen::Vector3d a_W = X_WJ.linear() * chain.joint_axis(j);
    J.col(j).head<3>() = a_W.cross(p_WP - X_WJ.translation());
    J.col(j).tail<3>() = a_W;
  }
}

}  // namespace dmpfield
