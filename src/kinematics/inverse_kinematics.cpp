// SPDX-License-Identifier: BSD-3-Clause
#include "dmpfield/kinematics/inverse_kinematics.hpp"

#include <sstream>
#include <stdexcept>

#include "dmpfield/kinematics/forward_kinematics.hpp"
#include "dmpfield/kinematics/jacobian.hpp"

namespace dmpfield {
namespace {

template <typename T>
[[noreturn]] void invalid(const char* name, T value, const char* expected) {
  std::ostringstream message;
  message << "IkOptions: " << name << " = " << value << "; expected " << expected;
  throw std::invalid_argument(message.str());
}

}  // namespace

void IkOptions::validate() const {
  if (max_iterations < 1) invalid("max_iterations", max_iterations, ">= 1");
  if (!(damping >= 0.0)) invalid("damping", damping, ">= 0");
  if (!(tolerance_position > 0.0)) invalid("tolerance_position", tolerance_position, "> 0 (m)");
  if (!(tolerance_orientation > 0.0)) {
    invalid("tolerance_orientation", tolerance_orientation, "> 0 (rad)");
  }
  if (!(max_step > 0.0)) invalid("max_step", max_step, "> 0 (rad)");
}

Eigen::Matrix<double, 6, 1> pose_error(const ChainData& data, int frame,
                                       const Eigen::Vector3d& p_FP,
                                       const Eigen::Isometry3d& X_W_target) {
  const Eigen::Isometry3d& X_WF = data.X_WF[frame];
  const Eigen::AngleAxisd rotation(X_W_target.linear() * X_WF.linear().transpose());
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = X_W_target.translation() - X_WF * p_FP;
  e.tail<3>() = rotation.angle() * rotation.axis();
  return e;
}

IkResult inverse_kinematics(const SerialChain& chain, ChainData& data, int frame,
                            const Eigen::Vector3d& p_FP, const Eigen::Isometry3d& X_W_target,
                            const IkOptions& options, Eigen::Ref<Eigen::VectorXd> q) {
  options.validate();
  if (frame < 0 || frame >= chain.num_frames()) {
    throw std::invalid_argument("inverse_kinematics: frame = " + std::to_string(frame) +
                                "; expected 0 <= frame < " + std::to_string(chain.num_frames()));
  }
  if (q.size() != chain.num_joints()) {
    throw std::invalid_argument("inverse_kinematics: q.size() = " + std::to_string(q.size()) +
                                "; expected " + std::to_string(chain.num_joints()));
  }

  IkResult result{false, 0, 0.0, 0.0, false};
  for (;;) {
    forward_kinematics(chain, data, q);
    Eigen::Matrix<double, 6, 1> e = pose_error(data, frame, p_FP, X_W_target);
    if (options.position_only) e.tail<3>().setZero();
    result.position_error = e.head<3>().norm();
    result.orientation_error = e.tail<3>().norm();
    result.converged = result.position_error < options.tolerance_position &&
                       result.orientation_error < options.tolerance_orientation;
    if (result.converged || result.iterations == options.max_iterations) break;

    frame_jacobian(chain, data, frame, p_FP, data.J);
    if (options.position_only) data.J.bottomRows<3>().setZero();
    if (damped_pinv_compute(data.J, options.damping, data.pinv) != PinvStatus::kOk) break;
    damped_pinv_apply(data.pinv, e, data.dq);
    const double step = data.dq.lpNorm<Eigen::Infinity>();
    if (step > options.max_step) data.dq *= options.max_step / step;
    q += data.dq;
    if (options.clamp_to_limits)
      q = q.cwiseMax(chain.lower_limits()).cwiseMin(chain.upper_limits());
    ++result.iterations;
  }
  result.within_limits = ((q - chain.lower_limits()).array() >= 0.0).all() &&
                         ((chain.upper_limits() - q).array() >= 0.0).all();
  return result;
}

}  // namespace dmpfield
