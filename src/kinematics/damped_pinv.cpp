// SPDX-License-Identifier: BSD-3-Clause
#include "dmpfield/kinematics/damped_pinv.hpp"

#include <stdexcept>
#include <string>

namespace dmpfield {

DampedPinvWorkspace::DampedPinvWorkspace(int num_joints) {
  if (num_joints < 1) {
    throw std::invalid_argument("DampedPinvWorkspace: num_joints = " + std::to_string(num_joints) +
                                "; expected >= 1");
  }
  J = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, num_joints);
}

PinvStatus damped_pinv_compute(const Eigen::Ref<const Eigen::Matrix<double, 6, Eigen::Dynamic>>& J,
                               double damping, DampedPinvWorkspace& ws) {
  ws.ready = false;
  if (J.cols() != ws.J.cols()) return PinvStatus::kSizeMismatch;
  ws.J = J;
  Eigen::Matrix<double, 6, 6> A;
  A.noalias() = J * J.transpose();
  A.diagonal().array() += damping * damping;
  ws.llt.compute(A);
  if (ws.llt.info() != Eigen::Success) return PinvStatus::kSingular;
  ws.ready = true;
  return PinvStatus::kOk;
}

PinvStatus damped_pinv_apply(const DampedPinvWorkspace& ws,
                             const Eigen::Ref<const Eigen::Matrix<double, 6, 1>>& v,
                             Eigen::Ref<Eigen::VectorXd> q_dot) {
  if (!ws.ready) return PinvStatus::kSingular;
  if (q_dot.size() != ws.J.cols()) return PinvStatus::kSizeMismatch;
  Eigen::Matrix<double, 6, 1> y = v;
  ws.llt.solveInPlace(y);
  q_dot.noalias() = ws.J.transpose() * y;
  return PinvStatus::kOk;
}

PinvStatus damped_pinv_null_space(const DampedPinvWorkspace& ws,
                                  const Eigen::Ref<const Eigen::VectorXd>& z,
                                  Eigen::Ref<Eigen::VectorXd> out) {
  if (!ws.ready) return PinvStatus::kSingular;
  if (z.size() != ws.J.cols() || out.size() != ws.J.cols()) return PinvStatus::kSizeMismatch;
  Eigen::Matrix<double, 6, 1> y;
  y.noalias() = ws.J * z;
  ws.llt.solveInPlace(y);
  out = z;
  out.noalias() -= ws.J.transpose() * y;
  return PinvStatus::kOk;
}

}  // namespace dmpfield
