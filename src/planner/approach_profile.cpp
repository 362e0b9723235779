// SPDX-License-Identifier: BSD-3-Clause
#include "dmpfield/planner/approach_profile.hpp"

#include <algorithm>
#include <cmath>

namespace dmpfield {

ApproachProfile::ApproachProfile(int joints)
    : from_(Eigen::VectorXd::Zero(joints)),
      to_(Eigen::VectorXd::Zero(joints)),
      error_(Eigen::VectorXd::Zero(joints)) {}

void ApproachProfile::plan(const Eigen::Ref<const Eigen::VectorXd>& from,
                           const Eigen::Ref<const Eigen::VectorXd>& to,
                           const Eigen::VectorXd& velocity_limits, double speed_fraction) {
  from_ = from;
  to_ = to;
  double duration = 0.5;
  for (int i = 0; i < from_.size(); ++i) {
    const double peak = speed_fraction * velocity_limits[i];
    duration = std::max(duration, 1.875 * std::fabs(to_[i] - from_[i]) / peak);
  }
  duration_ = duration;
  time_ = 0.0;
}

ApproachProfile::Progress ApproachProfile::step(double dt,
                                                const Eigen::Ref<const Eigen::VectorXd>& q,
                                                double kp, double tolerance,
                                                Eigen::Ref<Eigen::VectorXd> velocity) {
  time_ += dt;
  const double u = std::min(time_ / duration_, 1.0);
  const double s = u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
  const double ds = 30.0 * u * u * (1.0 - u) * (1.0 - u) / duration_;
  error_ = from_ + s * (to_ - from_) - q;
  velocity = ds * (to_ - from_) + kp * error_;
  if (u >= 1.0 && (to_ - q).cwiseAbs().maxCoeff() < tolerance) return Progress::kArrived;
  if (time_ > duration_ + 10.0) return Progress::kTimedOut;
  return Progress::kMoving;
}

}  // namespace dmpfield
