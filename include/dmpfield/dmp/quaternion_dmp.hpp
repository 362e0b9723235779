// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// Orientation DMP with unit quaternions (report eq. 2.4-2.7 as fixed in EQUATIONS.md; Ude 2014):
///   tau d(eta)/dt = alpha_z (beta_z 2 log(g * conj(q)) - eta) + f_q(x) + C,  eta(0) = tau omega0
///   tau dq/dt     = 1/2 eta * q                                           q(0) = q0
/// eta is the scaled world-frame angular velocity (omega = eta / tau, rad/s); 2 log(g * conj(q)) is
/// the shortest rotation vector to the goal (rotation_error). f_q carries the factor x like f.
/// q is integrated on the sphere, q <- exp(h / (2 tau) eta) * q, and stays unit to 1e-12.
/// ForcingScaling does not apply to orientation: f_q is used as learned.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dmpfield/demo/trajectory.hpp"
#include "dmpfield/dmp/canonical_system.hpp"
#include "dmpfield/dmp/forcing_term.hpp"
#include "dmpfield/dmp/parameters.hpp"
#include "dmpfield/dmp/status.hpp"

namespace dmpfield {

/// The learned orientation model: constant after construction.
class QuaternionDmp {
 public:
  /// Learns with tau = T and g = q_T (the demonstration normalised and made sign-continuous):
  ///   f_q,target = T^2 domega_j - alpha_z (beta_z 2 log(g * conj(q_j)) - T omega_j).
  /// Throws std::invalid_argument on bad parameters or demonstration.
  QuaternionDmp(const DmpParameters& parameters, const OrientationTrajectory& demo);
  /// A model from known weights (N x 3, e.g. from a model file) and the demonstration's start and
  /// goal orientations, start angular velocity (rad/s, world) and duration T (s), as
  /// DiscreteDmp's. Throws std::invalid_argument (non-unit quaternion to 1e-5, sizes, values).
  QuaternionDmp(const DmpParameters& parameters, const Eigen::MatrixXd& weights,
                const Eigen::Quaterniond& start, const Eigen::Quaterniond& goal,
                const Eigen::Vector3d& start_velocity, double duration);

  /// The fit's targets f_q,target(t_j) (T x 3) of a demonstration with derivatives
  /// (with_derivatives), as the learning constructor computes them (see
  /// DiscreteDmp::forcing_targets).
  static Eigen::MatrixXd forcing_targets(const DmpParameters& parameters,
                                         const OrientationTrajectory& demo);

  const DmpParameters& parameters() const { return parameters_; }       ///< as given
  const ForcingTerm& forcing() const { return forcing_; }               ///< the learned f_q (3-D)
  double demo_duration() const { return demo_duration_; }               ///< T (s)
  const Eigen::Quaterniond& demo_start() const { return demo_start_; }  ///< q_0 of the demo
  const Eigen::Quaterniond& demo_goal() const { return demo_goal_; }    ///< q_T of the demo
  /// omega at t = 0 of the demo (rad/s, world frame).
  const Eigen::Vector3d& demo_start_velocity() const { return demo_start_velocity_; }

 private:
  struct Prepared;
  static Prepared prepare(const DmpParameters& parameters, const OrientationTrajectory& demo);
  explicit QuaternionDmp(Prepared prepared);

  DmpParameters parameters_;
  double demo_duration_;
  Eigen::Quaterniond demo_start_;
  Eigen::Quaterniond demo_goal_;
  Eigen::Vector3d demo_start_velocity_;
  ForcingTerm forcing_;
};

/// One rollout of a QuaternionDmp; step() allocates nothing and never throws.
class QuaternionDmpRollout {
 public:
  /// As DiscreteDmpRollout: the start angular velocity is the demonstration's divided by
  /// time_scale.
  explicit QuaternionDmpRollout(const QuaternionDmp& dmp, double time_scale = 1.0);

  /// Restarts at phase 1 from q0 (normalised) with angular velocity omega0 (rad/s, world frame).
  /// kInvalidArgument for a non-finite value or |q0| not within 1e-5 of 1.
  Status reset(const Eigen::Quaterniond& q0, const Eigen::Vector3d& omega0);
  /// Re-enters the motion at DMP time t (s, >= 0) from q0 (normalised) with angular velocity
  /// omega0, keeping the goal and tau (see DiscreteDmpRollout::resume).
  Status resume(double t, const Eigen::Quaterniond& q0, const Eigen::Vector3d& omega0);
  /// True when reset(q0, omega0) would succeed.
  bool valid_start(const Eigen::Quaterniond& q0, const Eigen::Vector3d& omega0) const;
  /// A new goal (normalised), also during a rollout; kInvalidArgument (and no change) when it is
  /// not finite or |goal| is not within 1e-5 of 1.
  Status set_goal(const Eigen::Quaterniond& goal);
  /// tau = time_scale * T from now on; the angular velocity is kept. kInvalidArgument when
  /// time_scale is not finite and > 0.
  Status set_time_scale(double time_scale);

  /// As DiscreteDmpRollout::step, also its phase stopping factor slowdown; the coupling is an
  /// angular acceleration term (3 values).
  Status step(double dt, const Eigen::Vector3d& coupling = Eigen::Vector3d::Zero(),
              double slowdown = 1.0);
  /// One sub-step at a shared phase x (see DiscreteDmpRollout::integrate).
  void integrate(double x, double h, const Eigen::Vector3d& coupling);
  /// integrate() with the gate g and activations at x given (shared with the position DMP),
  /// tau slowed by the phase stopping factor slowdown (see DiscreteDmpRollout::step).
  void integrate(double x, double h, double g, const BasisFunctions::Active& active,
                 const Eigen::Vector3d& coupling, double slowdown = 1.0);

  const QuaternionDmp& model() const { return dmp_; }                 ///< the learned model
  const Eigen::Quaterniond& orientation() const { return q_; }        ///< q, unit
  const Eigen::Vector3d& angular_velocity() const { return omega_; }  ///< rad/s, world frame
  /// rad/s^2, world frame, of the last sub-step.
  const Eigen::Vector3d& angular_acceleration() const { return domega_; }
  const Eigen::Quaterniond& goal() const { return goal_; }  ///< g, unit
  double phase() const { return x_; }                       ///< x, 1 at reset
  double time() const { return t_; }                        ///< s since reset (or resume's t)
  double tau() const { return tau_; }                       ///< s, time_scale * T

 private:
  const QuaternionDmp& dmp_;
  double alpha_z_;
  double beta_z_;
  double tau_;
  double x_ = 1.0;
  double t_ = 0.0;
  Eigen::Quaterniond q_;
  Eigen::Vector3d eta_;
  Eigen::Vector3d omega_;
  Eigen::Vector3d domega_;
  Eigen::Quaterniond goal_;
  PhaseDecay decay_;  ///< exp(-alpha_x h / tau) of the last step's dt and tau

  /// tau is the step's: tau_ times the phase stopping factor.
  void integrate_state(double h, const Eigen::Vector3d& f, const Eigen::Vector3d& coupling,
                       double tau);
};

}  // namespace dmpfield
