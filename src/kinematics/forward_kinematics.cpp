// SPDX-License-Identifier: BSD-3-Clause
#include "dmpfield/kinematics/forward_kinematics.hpp"

namespace dmpfield {

void forward_kinematics(const SerialChain& chain, ChainData& data,
                        const Eigen::Ref<const Eigen::VectorXd>& q) {
  data.X_WF[0] = chain.parent_transform(0);
  for (int f = 1; f < chain.num_frames(); ++f) {
    Eigen::Isometry3d& X_WF = data.X_WF[f];
    X_WF = data.X_WF[f - 1] * chain.parent_transform(f);
    const int j = chain.frame_joint(f);
    if (j >= 0) X_WF.linear() *= Eigen::AngleAxisd(q[j], chain.joint_axis(j)).toRotationMatrix();
  }
}

}  // namespace dmpfield
