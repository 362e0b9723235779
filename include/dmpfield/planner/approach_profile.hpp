// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// The planner's approach: a joint-space move from where the arm is to the DMP's start
/// configuration, along a quintic (minimum-jerk) blend q_r(t) = q_0 + s(t/T) (q_1 - q_0), with
/// s(u) = u^3 (10 - 15 u + 6 u^2), tracked by q_dot = q_r_dot + kp (q_r - q). The duration T is
/// the shortest (at least 0.5 s) in which no joint's blend exceeds its share of the velocity
/// limit (the blend's peak speed is 1.875 |q_1 - q_0| / T).
/// Real-time use: buffers sized at construction; plan and step allocate nothing, never throw.
#pragma once

#include <Eigen/Core>

namespace dmpfield {

/// The approach's blend and its tracking, for N joints (the Planner holds one).
class ApproachProfile {
 public:
  /// Where step() leaves the move.
  enum class Progress {
    kMoving,    ///< the blend or the tracking is not done yet
    kArrived,   ///< the blend ended and |q_1 - q|_inf < tolerance
    kTimedOut,  ///< 10 s after the blend's end and still not arrived
  };

  /// For `joints` >= 1 joints; sizes every buffer (allocates here only). Nothing planned yet.
  explicit ApproachProfile(int joints);

  /// Plans the move from `from` to `to` (N, rad) for the velocity limits (N, rad/s, > 0) at
  /// `speed_fraction` (0, 1] of them, and restarts its clock. Preconditions: every vector has N
  /// finite entries. No allocation.
  void plan(const Eigen::Ref<const Eigen::VectorXd>& from,
            const Eigen::Ref<const Eigen::VectorXd>& to, const Eigen::VectorXd& velocity_limits,
            double speed_fraction);

  /// Advances the clock by dt (s) and writes the command for the measured q (N, rad) into
  /// `velocity` (N, rad/s): the blend's velocity plus kp (1/s) times its tracking error.
  /// tolerance (rad) decides kArrived. Precondition: plan() was called. No allocation.
  Progress step(double dt, const Eigen::Ref<const Eigen::VectorXd>& q, double kp, double tolerance,
                Eigen::Ref<Eigen::VectorXd> velocity);

  const Eigen::VectorXd& target() const { return to_; }  ///< rad, q_1
  /// rad, q_r - q of the last step (the tracking error).
  const Eigen::VectorXd& error() const { return error_; }
  double duration() const { return duration_; }  ///< s, T
  double time() const { return time_; }          ///< s since plan()

 private:
  Eigen::VectorXd from_;
  Eigen::VectorXd to_;
  Eigen::VectorXd error_;  // q_r - q
  double duration_ = 0.0;
  double time_ = 0.0;
};

}  // namespace dmpfield
