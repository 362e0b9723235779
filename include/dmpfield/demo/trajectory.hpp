// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// Demonstrations: sampled trajectories that DMPs learn from (report 1.2).
#pragma once

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace dmpfield {

/// A demonstration in D dimensions: T samples at strictly increasing times t (s), positions y,
/// velocities dy and accelerations ddy (T x D each). Empty dy/ddy mean "not given": DMP learning
/// then takes them by finite differences (differentiate()).
struct Trajectory {
  Eigen::VectorXd t;    ///< s, T sample times
  Eigen::MatrixXd y;    ///< T x D positions (units of the DMP state, e.g. m)
  Eigen::MatrixXd dy;   ///< T x D velocities (units/s), or empty
  Eigen::MatrixXd ddy;  ///< T x D accelerations (units/s^2), or empty

  int size() const { return static_cast<int>(t.size()); }        ///< T, samples
  int dimensions() const { return static_cast<int>(y.cols()); }  ///< D
  /// s, t_last - t_0. Precondition: at least one sample.
  double duration() const { return t[t.size() - 1] - t[0]; }

  /// Throws std::invalid_argument unless there are >= 3 samples, t strictly increases, every
  /// matrix has T rows and D >= 1 columns (dy, ddy may be empty) and every value is finite.
  void validate() const;
  /// validate() without the finiteness of y, dy and ddy (the times' is checked): for a caller
  /// that reads every value anyway and calls validate() where a result is not finite.
  void validate_shape() const;
};

/// An orientation demonstration: unit quaternions q at times t, with world-frame angular velocity
/// omega and its derivative domega (T x 3, rad/s and rad/s^2; empty = by finite differences).
struct OrientationTrajectory {
  Eigen::VectorXd t;                  ///< s, T sample times
  std::vector<Eigen::Quaterniond> q;  ///< T orientations (unit quaternions, world frame)
  Eigen::MatrixX3d omega;             ///< T x 3 angular velocities (rad/s, world), or empty
  Eigen::MatrixX3d domega;            ///< T x 3 angular accelerations (rad/s^2, world), or empty

  int size() const { return static_cast<int>(t.size()); }  ///< T, samples
  /// s, t_last - t_0. Precondition: at least one sample.
  double duration() const { return t[t.size() - 1] - t[0]; }

  /// As Trajectory::validate(), and every quaternion is unit to 1e-5.
  void validate() const;
};

/// True when every entry of m is finite, in one branch-free pass over its storage (v * 0 is 0 for
/// a finite v and NaN otherwise; four partial sums, so that the loop vectorises without
/// reassociating). No allocation.
bool all_finite(const Eigen::MatrixXd& m);

/// Second-order finite differences on a possibly non-uniform grid (one-sided at the ends):
/// the derivative of each column of values (T x D) with respect to t.
Eigen::MatrixXd differentiate(const Eigen::VectorXd& t, const Eigen::MatrixXd& values);

/// The demonstration with dy and ddy filled by finite differences where they are empty.
Trajectory with_derivatives(Trajectory demo);

/// The orientation demonstration normalised, made sign-continuous (q_j flipped when
/// q_j . q_{j-1} < 0) and with omega = 2 log(q_{j+1} conj(q_{j-1})) / (t_{j+1} - t_{j-1}) and its
/// derivative filled by finite differences where they are empty.
OrientationTrajectory with_derivatives(OrientationTrajectory demo);

}  // namespace dmpfield
