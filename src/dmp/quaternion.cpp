// SPDX-License-Identifier: BSD-3-Clause
#include "dmpfield/dmp/quaternion.hpp"

#include <cmath>

namespace dmpfield {

Eigen::Vector3d quaternion_log(const Eigen::Quaterniond& q) {
  const Eigen::Vector3d u = q.vec();
  const double norm_u = u.norm();
  if (norm_u == 0.0) return Eigen::Vector3d::Zero();
  return std::atan2(norm_u, q.w()) / norm_u * u;
}

Eigen::Quaterniond quaternion_exp(const Eigen::Vector3d& r) {
  const double angle = r.norm();
  if (angle == 0.0) return Eigen::Quaterniond::Identity();
  const Eigen::Vector3d u = std::sin(angle) / angle * r;
  return Eigen::Quaterniond(std::cos(angle), u.x(), u.y(), u.z());
}

Eigen::Vector3d rotation_error(const Eigen::Quaterniond& to, const Eigen::Quaterniond& from) {
  Eigen::Quaterniond delta = to * from.conjugate();
  if (delta.w() < -1e-9) delta.coeffs() = -delta.coeffs();
  return 2.0 * quaternion_log(delta);
}

double angle_between(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  const Eigen::Quaterniond delta = a * b.conjugate();
  return 2.0 * std::atan2(delta.vec().norm(), std::fabs(delta.w()));
}

Eigen::Quaterniond slerp(const Eigen::Quaterniond& q0, const Eigen::Quaterniond& q1, double s) {
  return quaternion_exp(0.5 * s * rotation_error(q1, q0)) * q0;
}

}  // namespace dmpfield
