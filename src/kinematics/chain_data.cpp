// SPDX-License-Identifier: BSD-3-Clause
#include "dmpfield/kinematics/chain_data.hpp"

namespace dmpfield {

ChainData::ChainData(const SerialChain& chain)
    : X_WF(chain.num_frames(), Eigen::Isometry3d::Identity()),
      J(Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, chain.num_joints())),
      pinv(chain.num_joints()),
      dq(Eigen::VectorXd::Zero(chain.num_joints())) {}

}  // namespace dmpfield
